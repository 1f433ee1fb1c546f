//! Obstacle avoidance and the track log against the thesis' Tests 8–12:
//! no collisions, the U trap with and without Version II, Version I's false
//! clearance, non-holonomic robots following the track.

mod common;

use common::{scenario, sim};
use formica_core::tracklog::Cap;
use formica_headless::runner::run;

fn outcome(name: &str) -> formica_headless::metrics::Metrics {
    let mut s = sim(name);
    let steps = u64::from(s.config().steps);
    run(&mut s, steps, false).metrics
}

#[test]
fn obstacle_runs_have_no_collisions() {
    for name in [
        "test8.toml",
        "test8-1.toml",
        "test8-trap.toml",
        "test9.toml",
        "test10.toml",
        "test11.toml",
        "test12.toml",
    ] {
        let m = outcome(name);
        assert_eq!(
            m.obstacle_collisions, 0,
            "{name}: robots touched obstacles: {m:?}"
        );
        assert_eq!(
            m.robot_collisions, 0,
            "{name}: robots touched each other: {m:?}"
        );
        assert!(
            m.min_obstacle_clearance_m.is_some_and(|c| c > 0.0),
            "{name}: {m:?}"
        );
    }
}

#[test]
fn obstacle_fields_are_crossed_to_the_goal() {
    for name in ["test8.toml", "test8-1.toml", "test9.toml"] {
        let m = outcome(name);
        assert_eq!(m.reached_goal, Some(m.robots), "{name}: {m:?}");
    }
}

#[test]
fn plain_repulsion_stays_trapped_where_version_two_escapes() {
    let plain = outcome("test8-trap.toml");
    assert_eq!(
        plain.reached_goal,
        Some(0),
        "plain repulsion leaves the formation in the U trap: {plain:?}"
    );
    let tracked = outcome("test11.toml");
    assert_eq!(
        tracked.reached_goal,
        Some(tracked.robots),
        "Version II brings every robot to the goal: {tracked:?}"
    );
    // The same world and parameters, only the tracking differs.
    let (a, b) = (scenario("test8-trap.toml"), scenario("test11.toml"));
    assert_eq!(a.world, b.world);
    assert_eq!(a.config.potential, b.config.potential);
}

#[test]
fn version_one_takes_points_behind_the_wall_for_clear_and_stays_behind() {
    let mut s = sim("test10.toml");
    let (mut false_clear, mut switches) = (0, 0);
    let mut last = Cap::Leader;
    for _ in 0..s.config().steps {
        s.step();
        let r = &s.robot(0);
        if r.cap != last {
            switches += 1;
            last = r.cap;
        }
        // The CAP passed the clearance test, yet the straight way to it crosses the wall.
        let q = r.body.control_point();
        let p = s.attraction_point(0);
        let d = (p - q).length();
        if d > 0.0 && s.grid().raycast(q, (p - q) / d, d).hit {
            false_clear += 1;
        }
    }
    let goal = s.config().goal.clone().expect("goal");
    let end = s.robot(0).body.center();
    let to_goal = (end - formica_core::DVec2::new(goal.center[0], goal.center[1])).length();
    assert!(
        to_goal > goal.radius,
        "the robot stays behind the wall, {to_goal} m from the goal"
    );
    assert!(
        false_clear > 1000,
        "steps with a CAP behind the wall: {false_clear}"
    );
    assert!(switches > 10, "the CAP keeps switching: {switches}");
}

#[test]
fn differential_robots_follow_the_track_log_out_of_the_trap() {
    let m = outcome("test12.toml");
    assert_eq!(m.robots, 3);
    assert_eq!(m.reached_goal, Some(3), "{m:?}");
    let mut plain = scenario("test12.toml");
    plain.config.tracking.mode = formica_core::config::TrackingMode::Off;
    let mut s = plain.simulation().expect("valid");
    let steps = u64::from(plain.config.steps);
    let m = run(&mut s, steps, false).metrics;
    assert!(
        m.reached_goal.is_some_and(|n| n < 3),
        "without the track log they stay trapped: {m:?}"
    );
}

/// Direction reversals of differential robots' wheels after `settle` steps, over `steps` steps.
fn late_reversals(name: &str, settle: u64, steps: u64) -> usize {
    let mut s = sim(name);
    s.run(settle);
    let mut last: Vec<f64> = vec![0.0; s.robots().len()];
    let mut reversals = 0;
    for _ in 0..steps {
        s.step();
        for (r, l) in s.robots().zip(&mut last) {
            if let formica_core::body::Body::Differential { state, .. } = r.body {
                if state.v * *l < 0.0 {
                    reversals += 1;
                }
                if state.v.abs() > 1e-3 {
                    *l = state.v;
                }
            }
        }
    }
    reversals
}

#[test]
fn test9_non_holonomic_robots_oscillate_until_the_thesis_adjustments() {
    // The leader ends its path at about 60 s; from 60 s to 120 s the formation should rest.
    let raw = late_reversals("test9-oscillation.toml", 6000, 6000);
    let adjusted = late_reversals("test9.toml", 6000, 6000);
    assert!(
        raw > 100,
        "with Test 8's parameters the robots keep reversing: {raw}"
    );
    assert!(
        adjusted < 5,
        "v_max 2, κ 5 and Table 5.1 settle them: {adjusted}"
    );
}

/// What the step stores of each robot's rays (drawn by the page, read by the
/// inspector) is that robot's own ring, read where the robot stood.
#[test]
fn every_robot_keeps_the_readings_of_its_own_rays() {
    // Holonomic robots (heading 0: the cached ray directions) and
    // differential ones (turned: directions from their headings).
    for world in ["test8.toml", "test9.toml"] {
        own_readings(world);
    }
}

/// The same on a world of scattered obstacle pixels, with robots on a
/// lattice through it and turned every way: rays of every length and
/// bearing, started every distance from an obstacle, against every shortcut
/// the sensor pass takes (tiles with no obstacle, rays whose box is clear).
#[test]
fn readings_are_the_rays_own_among_scattered_obstacles() {
    use formica_core::bitmap::{Placement, World};
    use formica_core::config::{Config, RobotKind};
    use formica_core::grid::ObstacleGrid;
    use formica_core::DVec2;
    let mut grid = ObstacleGrid::new(400, 400, 0.1);
    let mut x: u64 = 12345;
    let mut next = || {
        x = x
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        x >> 33
    };
    for _ in 0..1500 {
        let (c, r) = (next() % 400, next() % 400);
        grid.set(
            u32::try_from(c).expect("small"),
            u32::try_from(r).expect("small"),
            true,
        );
    }
    let mut robots = Vec::new();
    for k in 0..1600u32 {
        let p = DVec2::new(f64::from(k % 40) + 0.5, f64::from(k / 40) + 0.5);
        if !grid.disc_touches_obstacle(p, 0.3) {
            let kind = if k % 3 == 0 {
                RobotKind::Differential
            } else {
                RobotKind::Holonomic
            };
            robots.push(Placement {
                position: p,
                kind,
                group: None,
                pixel: (0, 0),
            });
        }
    }
    let mut c = Config::default();
    c.robot.heading_deg = 33.0;
    c.potential.leader.d1 = 2.0;
    c.potential.vehicle.d1 = 2.0;
    c.potential.leader.d0 = 1.0;
    c.potential.vehicle.d0 = 1.0;
    let world = World {
        grid,
        leader: DVec2::new(20.3, 20.3),
        robots,
    };
    let mut s = formica_core::sim::Simulation::new(&c, world).expect("a valid world");
    assert!(s.robot_count() > 1000, "{} robots", s.robot_count());
    check_readings(&mut s, "scattered", 3);

    // Near the world's origin, where a box drawn from the wrong corner (the
    // origin scaled instead of offset) would leave out a block that the 45°
    // ray meets 3.5 m on, a tile away.
    let mut grid = ObstacleGrid::new(200, 100, 0.1);
    for col in 30..33 {
        for row in 41..44 {
            grid.set(col, row, true); // a block round (3.1 m, 5.7 m)
        }
    }
    let robots = vec![Placement {
        position: DVec2::new(0.4, 3.0),
        kind: RobotKind::Holonomic,
        group: None,
        pixel: (0, 0),
    }];
    let world = World {
        grid,
        leader: DVec2::new(15.0, 5.0),
        robots,
    };
    let mut s = formica_core::sim::Simulation::new(&Config::default(), world).expect("valid");
    check_readings(&mut s, "corner", 1);
    let bearing_45 = 4; // the thesis' ring: −135°, −90°, −45°, 0°, 45°, …
    assert!(
        s.readout().ray_hit[bearing_45],
        "the 45° ray meets the block"
    );
}

fn own_readings(world: &str) {
    let mut s = sim(world);
    check_readings(&mut s, world, 600);
}

/// Steps `s` for `steps` steps, comparing every robot's stored readings with
/// its ring read where it stood, every 50th step and the last.
fn check_readings(s: &mut formica_core::sim::Simulation, world: &str, steps: usize) {
    let ring = s.params().robot_ring.clone();
    let sensors = ring.bearings.len();
    let radius = s.config().robot.radius;
    let mut hits = 0;
    let mut readings = Vec::new();
    for step in 0..steps {
        let before: Vec<_> = s
            .robots()
            .map(|r| (r.body.center(), r.body.heading()))
            .collect();
        s.step();
        if step % 50 != 49 && step + 1 != steps {
            continue;
        }
        let readout = s.readout();
        for (i, &(center, heading)) in before.iter().enumerate() {
            ring.read(s.grid(), center, radius, heading, &mut readings);
            let span = i * sensors..(i + 1) * sensors;
            let distances: Vec<f64> = readings.iter().map(|r| r.distance).collect();
            let seen: Vec<bool> = readings.iter().map(|r| r.hit).collect();
            assert_eq!(
                readout.ray_distance[span.clone()],
                distances[..],
                "robot {i}, step {step}"
            );
            assert_eq!(readout.ray_hit[span], seen[..], "robot {i}, step {step}");
            hits += seen.iter().filter(|h| **h).count();
        }
    }
    assert!(hits >= 3, "{world}: rays see the obstacles: {hits} hits");
}
