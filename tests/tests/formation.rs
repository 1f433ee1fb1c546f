//! The formation framework of chapter 2 against the thesis' Tests 1–7: the
//! potentials' equilibria, Lyapunov decrease, conservation without
//! dissipation and chaos, Brownian cohesion, the hierarchy, non-holonomic robots.

mod common;

use common::{leader_distances, max_speed, scenario, sim};
use formica_core::config::{PotentialKind, TrackingMode};
use formica_core::sim::Simulation;
use formica_core::DVec2;

/// Three robots around a leader with d0(vehicle) = √3 · d0(leader): an
/// equilateral triangle centred on the leader has every link at its d0.
fn triangle(kind: PotentialKind) -> Simulation {
    let mut s = scenario("test1-3.toml");
    s.config.potential.kind = kind;
    if kind == PotentialKind::Spring {
        // The same stiffness at d0 as V_I3 (df/dq = 3 ξ d0 there), so both
        // respond alike, as the thesis found.
        for p in [
            &mut s.config.potential.leader,
            &mut s.config.potential.vehicle,
        ] {
            p.xi *= 3.0 * p.d0;
        }
    }
    s.simulation().unwrap_or_else(|e| panic!("{e}"))
}

fn pair_distances(sim: &Simulation) -> Vec<f64> {
    let rs: Vec<_> = sim.robots().collect();
    let mut d = Vec::new();
    for i in 0..rs.len() {
        for j in i + 1..rs.len() {
            d.push((rs[i].body.control_point() - rs[j].body.control_point()).length());
        }
    }
    d.sort_by(f64::total_cmp);
    d
}

#[test]
fn spring_and_log_settle_to_the_same_equilibrium_with_every_link_at_d0() {
    let mut shapes = Vec::new();
    for kind in [PotentialKind::Spring, PotentialKind::Log] {
        let mut s = triangle(kind);
        s.run(8000);
        let d0_l = s.config().potential.leader.d0;
        let d0_v = s.config().potential.vehicle.d0;
        for d in leader_distances(&s) {
            assert!(
                (d - d0_l).abs() < 0.02 * d0_l,
                "{kind:?}: leader distance {d} vs d0 {d0_l}"
            );
        }
        for d in pair_distances(&s) {
            assert!(
                (d - d0_v).abs() < 0.02 * d0_v,
                "{kind:?}: robot distance {d} vs d0 {d0_v}"
            );
        }
        assert!(
            max_speed(&s) < 1e-3,
            "{kind:?} settled: speed {}",
            max_speed(&s)
        );
        shapes.push(pair_distances(&s));
    }
    for (a, b) in shapes[0].iter().zip(&shapes[1]) {
        assert!((a - b).abs() < 0.01 * a, "same equilibrium: {a} vs {b}");
    }
}

#[test]
fn constant_potential_never_settles() {
    let mut s = triangle(PotentialKind::Constant);
    s.run(8000);
    let mut fastest: f64 = 0.0;
    let mut largest_force: f64 = 0.0;
    for _ in 0..500 {
        s.step();
        fastest = fastest.max(max_speed(&s));
        largest_force =
            largest_force.max(s.robots().map(|r| r.control.length()).fold(0.0, f64::max));
    }
    let xi = s.config().potential.vehicle.xi;
    assert!(
        fastest > 1e-3,
        "V_I2 still moving after 80 s: speed {fastest}"
    );
    assert!(
        largest_force > 0.5 * xi,
        "V_I2's force never vanishes: {largest_force}"
    );
    // The same run with V_I3 comes to rest.
    let mut log = triangle(PotentialKind::Log);
    log.run(8500);
    assert!(max_speed(&log) < fastest / 10.0);
}

#[test]
fn energy_never_increases_with_dissipation_and_a_static_leader() {
    // Scenarios where no force or speed clamp acts: a clamp can feed energy in.
    // Test 2 cuts its short vehicle links off at d1 without the bump, a jump in V;
    // with the bump V is continuous and the decrease holds there too.
    for name in ["test1.toml", "test1-3.toml", "test1-45.toml", "test2.toml"] {
        let mut sc = scenario(name);
        if name == "test2.toml" {
            sc.config.potential.bump_a_fraction = Some(0.8);
        }
        let mut s = sc.simulation().expect("valid");
        let mut last = s.energy();
        let start = last;
        for step in 0..3000 {
            s.step();
            let e = s.energy();
            assert!(
                e <= last + 1e-9 * start.abs().max(1.0),
                "{name} step {step}: energy rose from {last} to {e}"
            );
            last = e;
        }
        assert!(
            last < 0.5 * start,
            "{name}: energy {start} → {last} is dissipated"
        );
    }
}

#[test]
fn test2_robots_settle_on_the_leader_circle() {
    let mut s = sim("test2.toml");
    s.run(6000);
    let d0 = s.config().potential.leader.d0;
    for d in leader_distances(&s) {
        assert!(
            (d - d0).abs() < 0.03 * d0,
            "distance {d} to the leader, circle d0 = {d0}"
        );
    }
}

#[test]
fn test4_without_dissipation_conserves_energy_and_is_chaotic() {
    let base = scenario("test4.toml");
    let mut a = base.simulation().expect("valid");
    let e0 = a.energy();
    let mut worst: f64 = 0.0;
    for _ in 0..base.config.steps {
        a.step();
        worst = worst.max((a.energy() - e0).abs());
    }
    // Semi-implicit Euler keeps the energy error bounded, O(dt); close
    // encounters under V_I3 are the stiffest moments.
    assert!(
        worst < 5e-3 * e0.abs(),
        "energy drift {worst} of {e0} with dt {}",
        base.config.dt
    );
    let mut nudged = base.clone();
    nudged.world.robots[0].position.x += 1e-9;
    let mut b = nudged.simulation().expect("valid");
    b.run(u64::from(base.config.steps));
    let gap = (a.robot(0).body.center() - b.robot(0).body.center()).length();
    assert!(
        gap > 1.0,
        "1e-9 m apart at the start, {gap} m apart after {} s",
        a.time()
    );
}

#[test]
fn test5_brownian_swarm_stays_cohesive_and_keeps_moving() {
    let mut noisy = sim("test5.toml");
    let mut calm_scenario = scenario("test5.toml");
    calm_scenario.config.noise.force = [0.0, 0.0];
    let mut calm = calm_scenario.simulation().expect("valid");
    calm.run(6000);
    let calm_radius = leader_distances(&calm).into_iter().fold(0.0, f64::max);
    noisy.run(2000);
    let mut last: Vec<DVec2> = noisy.robots().map(|r| r.body.center()).collect();
    let mut travelled = vec![0.0; last.len()];
    let mut widest: f64 = 0.0;
    for _ in 0..4000 {
        noisy.step();
        widest = widest.max(leader_distances(&noisy).into_iter().fold(0.0, f64::max));
        for ((r, l), t) in noisy.robots().zip(&mut last).zip(&mut travelled) {
            *t += (r.body.center() - *l).length();
            *l = r.body.center();
        }
    }
    assert!(
        widest < 1.5 * calm_radius,
        "swarm radius {widest} vs {calm_radius} at rest"
    );
    let least = travelled.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        least > 1.0,
        "every robot wanders: the least travelled {least} m in 40 s"
    );
    let calm_speed = max_speed(&calm);
    assert!(
        calm_speed < 1e-3,
        "without noise the swarm is at rest: {calm_speed}"
    );
}

#[test]
fn test6_hierarchy_keeps_group_and_level_two_spacing() {
    let mut s = sim("test6.toml");
    s.run(8000);
    let t = s.topology();
    // (follower, target) of every one-way link.
    let one_way: Vec<(usize, usize)> = t.target.iter().copied().enumerate().collect();
    let level2: Vec<_> = one_way.iter().filter(|l| l.1 == 0).collect();
    assert_eq!(level2.len(), 4, "four group leaders follow the operator");
    let d0_2 = s.config().hierarchy.as_ref().expect("hierarchy").leader.d0;
    // Five bodies cannot all be d0 apart in the plane: the level-2 distances
    // straddle d0, their mean near it, none collapsed.
    let mut level2_bodies: Vec<usize> = level2.iter().map(|l| l.0 + 1).collect();
    level2_bodies.push(0);
    let mut distances = Vec::new();
    for (k, &a) in level2_bodies.iter().enumerate() {
        for &b in &level2_bodies[k + 1..] {
            distances.push((s.body_position(a) - s.body_position(b)).length());
        }
    }
    #[expect(clippy::cast_precision_loss, reason = "a handful of distances")]
    let mean2 = distances.iter().sum::<f64>() / distances.len() as f64;
    let min2 = distances.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        (mean2 - d0_2).abs() < 0.1 * d0_2,
        "level-2 mean distance {mean2}, d0 {d0_2}"
    );
    assert!(min2 > 0.6 * d0_2, "level-2 closest pair {min2}, d0 {d0_2}");
    let d0_1 = s.config().potential.leader.d0;
    let mut own = Vec::new();
    for &&(follower, target) in &one_way.iter().filter(|l| l.1 != 0).collect::<Vec<_>>() {
        let me = s.body_position(follower + 1);
        let d = (me - s.body_position(target)).length();
        own.push(d);
        // Closer to its own group leader than to any other.
        for g in &level2 {
            if g.0 + 1 != target {
                assert!(
                    (me - s.body_position(g.0 + 1)).length() > 2.0 * d,
                    "robot {follower} strays to another group"
                );
            }
        }
    }
    #[expect(clippy::cast_precision_loss, reason = "a handful of distances")]
    let mean = own.iter().sum::<f64>() / own.len() as f64;
    assert!(
        (mean - d0_1).abs() < 0.5 * d0_1,
        "members' mean distance {mean} to their group leader, d0 {d0_1}"
    );
}

/// A group member's one-way link pulls it to its own group head's control
/// point (the head's holonomic point), never another robot's — and along
/// the line to it, in navigation mode too (the field is the leader link's).
#[test]
fn test6_members_are_pulled_to_their_own_heads() {
    for mode in [TrackingMode::Off, TrackingMode::Navigation] {
        let mut scenario = common::scenario("test6.toml");
        scenario.config.tracking.mode = mode;
        let mut s = scenario.simulation().unwrap_or_else(|e| panic!("{e}"));
        s.run(199);
        // The control points the next step's forces start from.
        let q: Vec<DVec2> = (0..s.robot_count())
            .map(|i| DVec2::new(s.readout().qx[i], s.readout().qy[i]))
            .collect();
        s.step();
        let mut members = 0;
        for i in 0..s.robot_count() {
            let t = s.topology().target[i];
            if t == formica_core::formation::LEADER {
                continue;
            }
            members += 1;
            let head = s.robot(t - 1).body.control_point();
            assert_eq!(
                s.attraction_point(i),
                head,
                "{mode:?}: robot {i} pulled to robot {}",
                t - 1
            );
            let to_head = q[t - 1] - q[i];
            let attr = DVec2::new(s.readout().attr_x[i], s.readout().attr_y[i]);
            let across = attr.perp_dot(to_head).abs();
            assert!(
                across <= 1e-9 * attr.length() * to_head.length(),
                "{mode:?}: robot {i}'s link force {attr} is not along the line to its head {to_head}"
            );
        }
        assert!(members >= 4, "the hierarchy has members: {members}");
    }
}

#[test]
fn test7_differential_formation_settles_and_headings_follow_travel() {
    let mut s = sim("test7.toml");
    s.run(4000);
    assert!(
        max_speed(&s) < 0.05,
        "20 differential robots at rest: {}",
        max_speed(&s)
    );
    let mut moving = sim("test7b.toml");
    moving.run(2500);
    let mut aligned = 0;
    let mut total = 0;
    for _ in 0..1000 {
        moving.step();
        for r in moving.robots() {
            let v = r.body.control_velocity();
            if v.length() > 0.3 {
                total += 1;
                let h = DVec2::new(r.body.heading().cos(), r.body.heading().sin());
                if h.dot(v / v.length()) > 0.9 {
                    aligned += 1;
                }
            }
        }
    }
    assert!(total > 1000, "the formation moves: {total}");
    assert!(
        aligned * 10 >= total * 9,
        "heading along travel in {aligned} of {total} samples"
    );
}
