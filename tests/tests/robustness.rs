//! A step never produces NaN or infinity: coinciding robots, a robot inside an
//! obstacle, a zero distance reading, hostile parameters.

use formica_core::bitmap::{Placement, World};
use formica_core::config::{Config, PotentialKind, RobotKind};
use formica_core::grid::ObstacleGrid;
use formica_core::sim::Simulation;
use formica_core::DVec2;

fn world(robots: &[(f64, f64, RobotKind)], wall: bool) -> World {
    let mut grid = ObstacleGrid::new(200, 200, 0.1);
    if wall {
        for row in 0..200 {
            for col in 100..110 {
                grid.set(col, row, true);
            }
        }
    }
    World {
        grid,
        leader: DVec2::new(5.0, 10.0),
        robots: robots
            .iter()
            .map(|&(x, y, kind)| Placement {
                position: DVec2::new(x, y),
                kind,
                group: None,
                pixel: (0, 0),
            })
            .collect(),
    }
}

fn assert_finite(sim: &Simulation, what: &str) {
    assert!(sim.leader().position.is_finite(), "{what}: leader");
    for (i, r) in sim.robots().enumerate() {
        assert!(
            r.body.control_point().is_finite() && r.body.control_velocity().is_finite(),
            "{what}: robot {i} {:?}",
            r.body
        );
        assert!(
            r.repulsion.is_finite() && r.control.is_finite(),
            "{what}: robot {i} forces"
        );
    }
    assert!(sim.energy().is_finite(), "{what}: energy");
}

#[test]
fn robots_on_the_same_point_separate_without_nan() {
    for kind in [
        PotentialKind::Log,
        PotentialKind::Spring,
        PotentialKind::Constant,
    ] {
        for body in [RobotKind::Holonomic, RobotKind::Differential] {
            let mut c = Config::default();
            c.potential.kind = kind;
            let w = world(
                &[(8.0, 8.0, body), (8.0, 8.0, body), (5.0, 10.0, body)],
                false,
            );
            let mut sim = Simulation::new(&c, w).expect("valid");
            for _ in 0..2000 {
                sim.step();
                assert_finite(&sim, &format!("{kind:?} {body:?}"));
            }
            let gap = (sim.robot(0).body.center() - sim.robot(1).body.center()).length();
            assert!(
                gap > 0.5,
                "{kind:?} {body:?}: coinciding robots pushed apart, gap {gap}"
            );
        }
    }
}

#[test]
fn robot_inside_an_obstacle_stays_finite() {
    let mut c = Config::default();
    c.leader.path = vec![[15.0, 10.0]];
    for body in [RobotKind::Holonomic, RobotKind::Differential] {
        let w = world(&[(10.5, 10.0, body), (10.02, 5.0, body)], true);
        let mut sim = Simulation::new(&c, w).expect("valid");
        assert!(
            sim.readings(0).any(|r| r.hit && r.distance == 0.0),
            "a zero reading"
        );
        for _ in 0..2000 {
            sim.step();
            assert_finite(&sim, &format!("{body:?} in a wall"));
        }
    }
}

#[test]
fn hostile_but_valid_parameters_stay_finite() {
    let mut c = Config::default();
    c.potential.leader.xi = 1e6;
    c.potential.vehicle.xi = 1e6;
    c.potential.leader.d0 = 0.01;
    c.obstacles.eta = 1e9;
    c.robot.f_max = 1e12;
    c.robot.v_max = 1e6;
    c.noise.force = [-1e3, 1e3];
    let w = world(
        &[
            (9.99, 10.0, RobotKind::Holonomic),
            (9.9, 10.0, RobotKind::Differential),
            (5.0, 10.000_001, RobotKind::Holonomic),
        ],
        true,
    );
    let mut sim = Simulation::new(&c, w).expect("valid");
    for _ in 0..2000 {
        sim.step();
        assert_finite(&sim, "hostile");
    }
}

#[test]
fn invalid_parameters_are_refused_by_name() {
    let mut c = Config::default();
    c.robot.mass = 0.0;
    let e = Simulation::new(&c, world(&[], false)).expect_err("zero mass");
    assert!(e.to_string().contains("robot.mass"), "{e}");
}
