//! The pairwise metrics of a swarm come from the cell list, not from every
//! pair: they must be the very numbers the brute-force pass gives.
#![expect(
    clippy::expect_used,
    reason = "tests: a failed expectation is a failed test"
)]

use formica_core::bitmap::{Placement, World};
use formica_core::config::{Config, RobotKind};
use formica_core::grid::ObstacleGrid;
use formica_core::rng::Rng;
use formica_core::sim::Simulation;
use formica_core::DVec2;
use formica_headless::metrics::MetricsRecorder;

fn crowd(n: usize, side: f64, seed: u64) -> Simulation {
    let mut rng = Rng::new(seed);
    let robots = (0..n)
        .map(|_| Placement {
            position: DVec2::new(rng.uniform(1.0, side - 1.0), rng.uniform(1.0, side - 1.0)),
            kind: RobotKind::Holonomic,
            group: None,
            pixel: (0, 0),
        })
        .collect();
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "the value fits the narrower type here; the value is not negative here"
    )]
    let px = (side / 0.5) as u32;
    let world = World {
        grid: ObstacleGrid::new(px, px, 0.5),
        leader: DVec2::splat(side / 2.0),
        robots,
    };
    let mut c = Config::default();
    c.obstacles.sensor_angles_deg.clear();
    Simulation::new(&c, world).expect("valid")
}

fn brute_force(sim: &Simulation) -> (f64, usize) {
    let mut centres = vec![sim.leader().position];
    centres.extend(sim.robots().map(|r| r.body.center()));
    let r2 = 2.0 * sim.config().robot.radius;
    let (mut min, mut hits) = (f64::INFINITY, 0);
    for a in 0..centres.len() {
        for b in a + 1..centres.len() {
            let d = (centres[a] - centres[b]).length();
            min = min.min(d);
            hits += usize::from(d < r2);
        }
    }
    (min, hits)
}

#[test]
fn cell_list_metrics_equal_the_brute_force_ones() {
    // Dense (many overlaps), sparse (closest pair far beyond the first cell), and in between.
    for (n, side, seed) in [(3000, 60.0, 1), (800, 4000.0, 2), (1500, 300.0, 3)] {
        let sim = crowd(n, side, seed);
        let metrics = MetricsRecorder::new(&sim).finish(&sim, 0);
        let (min, hits) = brute_force(&sim);
        assert_eq!(
            metrics.min_separation_m,
            Some(min),
            "{n} robots in {side} m"
        );
        assert_eq!(metrics.robot_collisions, hits, "{n} robots in {side} m");
        assert!(
            n < 1000 || hits > 0 || side > 100.0,
            "the dense crowd has overlaps"
        );
    }
}
