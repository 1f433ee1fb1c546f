//! The field's controllers through the seam, end to end: the rigidity law
//! reaches each named shape, a script that does nothing leaves the robots to
//! the random forces, and a script that never ends is an error naming its
//! line, in the CLI too.
mod common;

use common::{formica, scenario, scratch_in, world_path};
use formica_core::controls::{ControllerKind, NamedShape, Shape};
use formica_core::DVec2;
use formica_headless::runner::run;

/// Every named shape on Test 8's four robots (d0 = 6 m apart): the RMS
/// deviation of the graph's distances over the run's last quarter is
/// under 1 % of the spacing.
#[test]
fn the_rigidity_law_reaches_every_named_shape_to_one_percent() {
    for shape in [
        NamedShape::Wedge,
        NamedShape::Line,
        NamedShape::Column,
        NamedShape::Circle,
        NamedShape::Grid,
    ] {
        let mut s = scenario("test8.toml");
        s.config.controller.kind = ControllerKind::Rigidity;
        s.config.controller.shape = Shape::Named(shape);
        let spacing = s.config.potential.vehicle.d0;
        let steps = u64::from(s.config.steps);
        let mut sim = s.simulation().unwrap_or_else(|e| panic!("{shape:?}: {e}"));
        assert!(sim.desired_distances().is_some_and(|d| !d.is_empty()));
        let m = run(&mut sim, steps, false).metrics;
        let error = m.formation_error_m.unwrap_or(f64::INFINITY);
        assert!(error < 0.01 * spacing, "{shape:?}: {error} m off");
        assert_eq!(m.robot_collisions, 0, "{shape:?}");
    }
}

/// A law of `[0, 0]` on the Brownian swarm of Test 5: every robot moves by
/// the random force alone — as under the thesis' law with every link, the
/// repulsion and the dissipation switched off.
#[test]
fn a_script_returning_nothing_leaves_the_robots_to_the_random_forces() {
    let mut zero = scenario("test5.toml");
    zero.config.controller.kind = ControllerKind::Script;
    zero.config.controller.source =
        Some("fn control(me, neighbours, leader) { [0.0, 0.0] }".into());
    let mut alone = scenario("test5.toml");
    for link in [
        &mut alone.config.potential.leader,
        &mut alone.config.potential.vehicle,
    ] {
        link.xi = 0.0;
    }
    alone.config.obstacles.eta = 0.0;
    alone.config.robot.kappa = 0.0;
    let (mut a, mut b) = (
        zero.simulation().expect("builds"),
        alone.simulation().expect("builds"),
    );
    let start: Vec<_> = a.robots().map(|r| r.body.center()).collect();
    a.run(500);
    b.run(500);
    let mut moved = 0.0_f64;
    for (i, (ra, rb)) in a.robots().zip(b.robots()).enumerate() {
        let d = (ra.body.center() - rb.body.center()).length();
        assert!(d < 1e-9, "robot {i}: {d} m apart");
        moved = moved.max((ra.body.center() - start[i]).length());
    }
    assert!(
        moved > 0.1,
        "the test's premise: the random forces move them ({moved} m)"
    );
    assert!(a.halted().is_none());
}

/// A law that loops for ever exits 2 naming its line, within the
/// operations limit rather than the test's patience.
#[test]
fn an_endless_script_is_an_error_naming_its_line() {
    let law = scratch_in("controllers", "endless.rhai");
    std::fs::write(
        &law,
        "// a law that never ends\nfn control(me, neighbours, leader) {\n    loop { }\n}\n",
    )
    .expect("writes");
    let script = format!("controller.script={}", law.display());
    let test5 = world_path("test5.toml");
    let out = formica(&[
        "run",
        &test5.to_string_lossy(),
        "--set",
        "controller.kind=script",
        "--set",
        &script,
        "--steps",
        "10",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("line 3"), "{err}");
    let missing = format!(
        "controller.script={}",
        law.with_file_name("none.rhai").display()
    );
    let out = formica(&[
        "run",
        &test5.to_string_lossy(),
        "--set",
        "controller.kind=script",
        "--set",
        &missing,
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("none.rhai") && err.contains("controller.script"),
        "{err}"
    );
}

/// Test 5 (its random forces on) under `external` with every robot given
/// (3, −1) N runs bit for bit as under a script law returning that force:
/// the host's force goes through the seam as a law's does. A force never
/// given, or not finite, is zero; a huge one is clamped to f_max.
#[test]
fn the_external_law_gives_each_robot_the_force_the_host_sets() {
    let force = DVec2::new(3.0, -1.0);
    let mut by_host = scenario("test5.toml");
    by_host.config.controller.kind = ControllerKind::External;
    let mut by_law = scenario("test5.toml");
    by_law.config.controller.kind = ControllerKind::Script;
    by_law.config.controller.source =
        Some("fn control(me, neighbours, leader) { [3.0, -1.0] }".into());
    let mut host = by_host.simulation().expect("builds");
    let mut law = by_law.simulation().expect("builds");
    let n = host.robot_count();
    host.set_forces(vec![force; n]);
    assert_eq!(host.forces_given().len(), n);
    host.run(300);
    law.run(300);
    for (i, (a, b)) in host.robots().zip(law.robots()).enumerate() {
        assert_eq!(a.body, b.body, "robot {i}");
    }
    // None given, or not finite: the random force alone.
    let mut none = by_host.simulation().expect("builds");
    let mut bad = by_host.simulation().expect("builds");
    bad.set_forces(vec![DVec2::new(f64::NAN, 1.0); n]);
    none.run(50);
    bad.run(50);
    for (a, b) in none.robots().zip(bad.robots()) {
        assert_eq!(a.body, b.body);
    }
    // Beyond f_max: clamped; given to the first robot only, the others get none.
    let mut huge = by_host.simulation().expect("builds");
    huge.set_forces([DVec2::new(1.0e6, 0.0)]);
    huge.step();
    let f_max = by_host.config.robot.f_max;
    let u = huge.robot(0).control;
    assert!((u.length() - f_max).abs() < 1e-9 * f_max, "{u}");
    assert!(
        huge.robot(1).control.length() < f_max,
        "robot 1 got only noise"
    );
}
