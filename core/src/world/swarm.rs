//! The benchmark swarm: robots on a jittered square lattice one metre apart,
//! drawn from a seed, the leader at its centre and — with sensors on — a ring
//! of square obstacles inside it, plus the circle the leader drives. Native
//! `formica bench` and the page's bench build exactly this scenario.

use alloc::vec::Vec;

use crate::base::config::{Config, RobotKind};
use crate::base::math;
use crate::base::rng::Rng;
use crate::world::bitmap::{Placement, World};
use crate::world::grid::ObstacleGrid;
use crate::DVec2;

/// Lattice spacing, metres: the swarm is one robot per square metre.
const SPACING: f64 = 1.0;
/// Free margin round the lattice, metres.
const MARGIN: f64 = 12.0;

/// Refuses a robot count over [`crate::base::limits::MAX_ROBOTS`] before anything is
/// built for it, with the words of [`crate::base::error::BuildError::Limit`].
///
/// # Errors
/// More robots than the limit.
pub fn check_count(n: usize) -> Result<(), crate::base::error::BuildError> {
    crate::base::limits::Limit::Robots
        .check_count(n)
        .map_err(crate::base::error::BuildError::Limit)
}

/// The bench world: `n` robots on a jittered square lattice, the leader at its
/// centre, and with sensors on a ring of square obstacles inside it.
#[must_use]
pub fn world(n: usize, sensors: bool, seed: u64) -> (World, f64) {
    #[expect(clippy::cast_precision_loss, reason = "robot counts are small")]
    let side = math::ceil(math::sqrt(n as f64));
    let extent = side * SPACING + 2.0 * MARGIN;
    // Pixels of 0.25 m keep a 100 000-robot arena at about 1 300 × 1 300 pixels.
    let mpp = 0.25;
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a positive size"
    )]
    let pixels = math::ceil(extent / mpp) as u32;
    let mut grid = ObstacleGrid::new(pixels, pixels, mpp);
    let centre = DVec2::splat(extent / 2.0);
    let mut blocks = Vec::new();
    if sensors {
        // Eight 3 m boxes on a circle through the lattice.
        for k in 0..8 {
            let a = f64::from(k) * core::f64::consts::FRAC_PI_4;
            let c = centre + 0.3 * side * SPACING * DVec2::new(math::cos(a), math::sin(a));
            blocks.push((c, 1.5));
        }
        for &(c, h) in &blocks {
            let (c0, r1) = grid.pixel_at(c - DVec2::splat(h));
            let (c1, r0) = grid.pixel_at(c + DVec2::splat(h));
            for row in r0.max(0)..=r1 {
                for col in c0.max(0)..=c1 {
                    #[expect(
                        clippy::cast_possible_truncation,
                        clippy::cast_sign_loss,
                        reason = "clamped to the grid"
                    )]
                    grid.set(col as u32, row as u32, true);
                }
            }
        }
    }
    let mut rng = Rng::new(seed);
    let mut robots = Vec::with_capacity(n.min(crate::base::limits::MAX_ROBOTS + 1));
    let origin = DVec2::splat(MARGIN + 0.5 * SPACING);
    let mut k = 0u64;
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a positive whole side, at most a few thousand"
    )]
    let side_n = side as u64;
    while robots.len() < n {
        #[expect(clippy::cast_precision_loss, reason = "lattice indices are small")]
        let cell = DVec2::new((k % side_n) as f64, (k / side_n) as f64);
        k += 1;
        let jitter = DVec2::new(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
        let p = origin + cell * SPACING + jitter;
        // Leave the obstacles and the leader's spot free.
        let blocked = blocks
            .iter()
            .any(|&(c, h)| (p - c).abs().max_element() < h + 0.6);
        if blocked || math::length(p - centre) < 1.0 {
            if k > 4 * n as u64 + 16 {
                break;
            }
            continue;
        }
        robots.push(Placement {
            position: p,
            kind: RobotKind::Holonomic,
            group: None,
            pixel: (0, 0),
        });
    }
    (
        World {
            grid,
            leader: centre,
            robots,
        },
        extent,
    )
}

/// The bench parameters: thesis defaults, every link with range `d1` (and d0 at most d1/2).
#[must_use]
pub fn config(d1: f64, sensors: bool) -> Config {
    let mut c = Config::default();
    c.name = "swarm".into();
    c.potential.leader.d1 = d1;
    c.potential.vehicle.d1 = d1;
    // Thesis defaults have d0 = 6 m; a shorter range must stay above it.
    c.potential.vehicle.d0 = c.potential.vehicle.d0.min(d1 * 0.5);
    c.potential.leader.d0 = c.potential.leader.d0.min(d1 * 0.5);
    c.leader.speed = 2.0;
    if !sensors {
        c.obstacles.sensor_angles_deg.clear();
    }
    c
}

/// The velocity command that drives the leader round a circle of `radius`
/// metres at `speed` m/s, at simulated time `time`.
#[must_use]
pub fn circle_command(speed: f64, radius: f64, time: f64) -> DVec2 {
    let a = speed / radius * time;
    speed * DVec2::new(-math::sin(a), math::cos(a))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_swarm_has_the_robots_asked_for_off_the_obstacles() {
        let (w, extent) = world(1000, true, 3);
        assert_eq!(w.robots.len(), 1000);
        assert!(extent > 31.0);
        let r = config(100.0, true).robot.radius;
        assert!(w
            .robots
            .iter()
            .all(|p| !w.grid.disc_touches_obstacle(p.position, r)));
        let (again, _) = world(1000, true, 3);
        assert_eq!(again.robots, w.robots, "the same seed, the same swarm");
        // Robots take the sites in scan order, 32 to a row, and a site is
        // skipped only within 0.6 m (plus the 0.2 m jitter) of a 3 m box on
        // the 0.3 · 32 m circle, or within 1 m (plus jitter) of the leader.
        let origin = DVec2::splat(MARGIN + 0.5 * SPACING);
        let boxes: Vec<DVec2> = (0..8)
            .map(|k| {
                let a = f64::from(k) * core::f64::consts::FRAC_PI_4;
                w.leader + 9.6 * DVec2::new(math::cos(a), math::sin(a))
            })
            .collect();
        let mut next = 0u32;
        for p in &w.robots {
            let site = ((p.position - origin) / SPACING).round().as_uvec2();
            let k = site.y * 32 + site.x;
            assert!(k >= next, "site {site} out of order");
            for skipped in next..k {
                let at = origin + SPACING * glam::UVec2::new(skipped % 32, skipped / 32).as_dvec2();
                let by_box = boxes
                    .iter()
                    .any(|&c| (at - c).abs().max_element() < 1.5 + 0.6 + 0.2);
                let by_leader = (at - w.leader).length() < 1.0 + 0.3;
                assert!(by_box || by_leader, "site {skipped} at {at} skipped");
            }
            next = k + 1;
        }
        // Tiny swarms, their lattice under the boxes: every robot is placed.
        for n in 1..4 {
            assert_eq!(world(n, true, 1).0.robots.len(), n, "{n} robots");
        }
    }

    /// The bench world is drawn the same in every version, so that benches
    /// compare: its robots keep the seed's draws, and its boxes the pixels
    /// `centre + r (cos, sin)` gives, f64 rounding and all. With 1 025 robots (a 33 × 33 lattice, 57 m, 228
    /// pixels of 0.25 m) the circle has r = 9.9 m about 28.5 m. The top box's
    /// x is 28.5 + 9.9 cos(π/2) = 28.5 + 6·10⁻¹⁶, which rounds to 28.5:
    /// columns (27 / 0.25 =) 108 to 120. The bottom box's is 28.5 + 9.9 ·
    /// cos(3π/2), and cos(3π/2) is −1.8·10⁻¹⁶ in f64, which rounds the x
    /// down a step, to 28.499 999 999 999 996: columns 107 to 119.
    #[test]
    fn the_bench_world_keeps_its_boxes_pixels_and_its_draws() {
        let (w, extent) = world(1025, true, 1);
        assert_eq!((extent, w.grid.width()), (57.0, 228));
        assert_eq!(w.robots.len(), 1025, "every robot placed");
        // The first site is the lattice's corner, (12.5, 12.5) m, and its
        // robot is jittered by the seed's first two draws, added.
        let mut rng = Rng::new(1);
        let jitter = DVec2::new(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
        assert_eq!(w.robots[0].position, DVec2::splat(12.5) + jitter);
        // Rows 68–80 hold the top box (y 38.4 ± 1.5 m), rows 147–159 the bottom one.
        let (top, bottom) = (74, 153);
        for (col, on_top, on_bottom) in [
            (107, false, true),
            (108, true, true),
            (119, true, true),
            (120, true, false),
        ] {
            assert_eq!(
                w.grid.is_obstacle(col, top),
                on_top,
                "column {col}, top box"
            );
            assert_eq!(
                w.grid.is_obstacle(col, bottom),
                on_bottom,
                "column {col}, bottom box"
            );
        }
    }

    #[test]
    fn the_lattice_is_jittered_round_its_sites_with_the_leader_alone_at_the_centre() {
        let (w, extent) = world(400, false, 5);
        assert_eq!(extent, 20.0 * SPACING + 2.0 * MARGIN, "a 20 × 20 lattice");
        assert_eq!(w.leader, DVec2::splat(extent / 2.0));
        assert!(
            w.grid.cells().iter().all(|&o| !o),
            "no obstacles without sensors"
        );
        let side = f64::from(w.grid.width()) * w.grid.meters_per_pixel();
        assert!(
            side >= extent && side < extent + 0.25,
            "{side} for {extent}"
        );
        let mut sites = alloc::collections::BTreeSet::new();
        let mut spread = (DVec2::ZERO, DVec2::ZERO);
        for p in &w.robots {
            let site = (p.position - DVec2::splat(MARGIN + 0.5 * SPACING)) / SPACING;
            let off = (site - site.round()) * SPACING;
            // Row by row, 20 sites a row, each robot on a site of its own.
            #[expect(clippy::cast_possible_truncation, reason = "small sites")]
            let (col, row) = (site.x.round() as i64, site.y.round() as i64);
            assert!((0..20).contains(&col) && row >= 0, "site ({col}, {row})");
            assert!(sites.insert((col, row)), "site ({col}, {row}) twice");
            spread = (spread.0.min(off), spread.1.max(off));
            assert!(
                off.abs().max_element() <= 0.2,
                "{} is {off} off its site",
                p.position
            );
            assert!((p.position - w.leader).length() >= 1.0);
        }
        // The jitter runs both ways along both axes.
        assert!(
            spread.0.max_element() < -0.15 && spread.1.min_element() > 0.15,
            "{spread:?}"
        );
        // The first site is half a spacing inside the margin, in the corner.
        let first = w.robots[0].position - DVec2::splat(MARGIN + 0.5 * SPACING);
        assert!(
            first.abs().max_element() <= 0.2,
            "{first} off the first site"
        );
        // The sites skipped at the centre are made up past the last row.
        assert_eq!(w.robots.len(), 400);
        let (blocked, _) = world(400, true, 5);
        let painted = blocked.grid.cells().iter().filter(|&&o| o).count();
        // Eight boxes of 3 m: 13 × 13 pixels of 0.25 m each, centred on a
        // circle of 0.3 · 20 = 6 m round the leader, one every 45°.
        assert_eq!(painted, 8 * 13 * 13);
        for k in 0..8 {
            let a = f64::from(k) * core::f64::consts::FRAC_PI_4;
            let on = blocked.leader + 6.0 * DVec2::new(math::cos(a), math::sin(a));
            assert!(
                blocked.grid.disc_touches_obstacle(on, 0.01),
                "box {k} at {on}"
            );
        }
        let between = blocked.leader + 6.0 * DVec2::new(math::cos(0.4), math::sin(0.4));
        assert!(
            !blocked.grid.disc_touches_obstacle(between, 0.01),
            "none between"
        );
    }

    #[test]
    fn the_bench_parameters_and_the_circle_drive() {
        let c = config(4.0, false);
        assert_eq!((c.potential.leader.d1, c.potential.vehicle.d1), (4.0, 4.0));
        assert_eq!((c.potential.leader.d0, c.potential.vehicle.d0), (2.0, 2.0));
        assert!(c.obstacles.sensor_angles_deg.is_empty());
        assert_eq!((c.leader.speed, c.name.as_str()), (2.0, "swarm"));
        let wide = config(100.0, true);
        assert_eq!(
            wide.potential.vehicle.d0,
            Config::default().potential.vehicle.d0
        );
        assert!(!wide.obstacles.sensor_angles_deg.is_empty());
        assert_eq!(circle_command(3.0, 10.0, 0.0), DVec2::new(-0.0, 3.0));
        // A quarter turn after π r / (2 v) seconds: heading −x.
        let quarter = circle_command(3.0, 10.0, core::f64::consts::PI * 10.0 / 6.0);
        assert!(
            (quarter - DVec2::new(-3.0, 0.0)).length() < 1e-12,
            "{quarter}"
        );
        assert!(check_count(crate::base::limits::MAX_ROBOTS).is_ok());
        assert!(check_count(crate::base::limits::MAX_ROBOTS + 1).is_err());
    }
}
