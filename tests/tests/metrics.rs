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

/// A run the core stops (a swarm gathered past the bound on pairs a step
/// may examine) ends there, and its metrics say at which step and why.
#[test]
fn a_halted_run_ends_where_it_stopped_and_says_why() {
    let mut sim = crowd(300, 30.0, 4);
    let mut c = sim.config().clone();
    c.potential.leader.xi = 20.0;
    c.potential.leader.d0 = 0.2;
    c.potential.leader.d1 = 60.0;
    c.potential.vehicle.xi = 0.01;
    c.potential.vehicle.d0 = 0.3;
    c.potential.vehicle.d1 = 1.5;
    sim.reconfigure(&c).expect("valid");
    sim.step();
    let start = sim.pairs_in_reach().expect("the neighbour grid");
    sim.set_pair_limit(2 * start);
    let outcome = formica_headless::runner::try_run(&mut sim, 3000, false).expect("runs");
    let m = outcome.metrics;
    let halted = m.halted.expect("stopped");
    assert!(m.steps < 3000, "ended early, at step {}", m.steps);
    assert!(
        halted.starts_with(&format!("step {} was not taken: ", m.steps + 1))
            && halted.contains("MAX_PAIRS_PER_STEP"),
        "{halted}"
    );
}

/// Robots at `points` in an open 40 m × 40 m world, the leader virtual at
/// `leader`, no sensors.
fn placed(points: &[DVec2], leader: DVec2, configure: impl FnOnce(&mut Config)) -> Simulation {
    let robots = points
        .iter()
        .map(|&position| Placement {
            position,
            kind: RobotKind::Holonomic,
            group: None,
            pixel: (0, 0),
        })
        .collect();
    let world = World {
        grid: ObstacleGrid::new(400, 400, 0.1),
        leader,
        robots,
    };
    let mut c = Config::default();
    c.obstacles.sensor_angles_deg.clear();
    c.leader.is_virtual = true;
    configure(&mut c);
    Simulation::new(&c, world).expect("valid")
}

/// The formation error counts each linked pair within 1.2 d0 against d0:
/// a row spaced 2.2 m under d0 = 2 m is 0.2 m off (the pairs 4.4 m apart are
/// not neighbours), one spaced at d0 is on it, and a lone robot has no pair.
#[test]
fn the_formation_error_is_the_neighbours_rms_deviation_from_d0() {
    let row = |spacing: f64| -> Vec<DVec2> {
        (0..4)
            .map(|k| DVec2::new(10.0 + spacing * f64::from(k), 20.0))
            .collect()
    };
    let d0 = |c: &mut Config| c.potential.vehicle.d0 = 2.0;
    for (spacing, want) in [(2.2, 0.2), (2.0, 0.0), (1.7, 0.3)] {
        let sim = placed(&row(spacing), DVec2::new(30.0, 30.0), d0);
        let m = MetricsRecorder::new(&sim).finish(&sim, 0);
        let got = m.formation_error_m.expect("three neighbour pairs");
        assert!((got - want).abs() < 1e-12, "spacing {spacing}: {got}");
    }
    let alone = placed(&[DVec2::new(5.0, 5.0)], DVec2::new(30.0, 30.0), d0);
    let m = MetricsRecorder::new(&alone).finish(&alone, 0);
    assert_eq!(m.formation_error_m, None);
}

/// A steady push of (3, 3) N on a lone robot with no link force: the
/// control effort is |u|² = 18 N² a second, and the path is what it moved.
#[test]
fn effort_and_path_are_the_runs_own() {
    let mut sim = placed(&[DVec2::new(5.0, 5.0)], DVec2::new(30.0, 30.0), |c| {
        c.noise.force = [3.0, 3.0];
        c.potential.leader.xi = 0.0;
        c.robot.kappa = 0.0;
    });
    let mut recorder = MetricsRecorder::new(&sim);
    let start = sim.robot(0).body.center();
    let steps = 100;
    for _ in 0..steps {
        sim.step();
        recorder.observe(&sim);
    }
    let m = recorder.finish(&sim, 0);
    let want = 18.0 * f64::from(steps) * sim.config().dt;
    assert!(
        (m.control_effort - want).abs() < 1e-9,
        "{} against {want}",
        m.control_effort
    );
    let straight = (sim.robot(0).body.center() - start).length();
    assert!(straight > 0.1, "the test's premise: it moved {straight} m");
    assert!(
        (m.path_length_m - straight).abs() < 1e-9,
        "{} against {straight}",
        m.path_length_m
    );
    assert_eq!(m.time_to_goal_s, None, "no goal");
}

/// The time to the goal is the first step every follower is inside it.
#[test]
fn the_time_to_goal_is_when_the_last_follower_arrives() {
    let mut sim = placed(
        &[DVec2::new(5.0, 5.0), DVec2::new(6.0, 5.0)],
        DVec2::new(30.0, 5.0),
        |c| {
            c.goal = Some(formica_core::config::GoalConfig {
                center: [12.0, 5.0],
                radius: 2.0,
            });
        },
    );
    let mut recorder = MetricsRecorder::new(&sim);
    let mut first = None;
    for _ in 0..3000 {
        sim.step();
        recorder.observe(&sim);
        let inside = sim
            .robots()
            .all(|r| (r.body.center() - DVec2::new(12.0, 5.0)).length() <= 2.0);
        if inside && first.is_none() {
            first = Some(sim.time());
        }
    }
    assert!(first.is_some(), "the test's premise: both arrive");
    assert_eq!(recorder.finish(&sim, 0).time_to_goal_s, first);
}

/// `Metrics::number`, what a lesson's challenge compares, names every numeric
/// metric of the JSON and gives the JSON's value for each — so a metric added
/// to the JSON and forgotten there fails here.
#[test]
fn every_numeric_metric_is_named_for_the_challenges() {
    let mut sim = crowd(40, 30.0, 4);
    let mut recorder = MetricsRecorder::new(&sim);
    for _ in 0..20 {
        sim.step();
        recorder.observe(&sim);
    }
    let metrics = recorder.finish(&sim, 7);
    let json = serde_json::to_value(&metrics).expect("plain data");
    let fields = json.as_object().expect("a table");
    let mut numeric = Vec::new();
    for (key, value) in fields {
        if matches!(key.as_str(), "scenario" | "trajectory_hash" | "halted") {
            assert!(metrics.number(key).is_none(), "{key} is no number");
            continue;
        }
        assert!(value.is_number() || value.is_null(), "{key}: {value}");
        assert_eq!(
            metrics.number(key),
            Some(value.as_f64()),
            "{key} reads as in the JSON"
        );
        numeric.push(key.as_str());
    }
    let mut named = formica_headless::metrics::Metrics::NUMBERS.to_vec();
    named.sort_unstable();
    numeric.sort_unstable();
    assert_eq!(named, numeric);
    assert_eq!(metrics.number("no_such_metric"), None);
}
