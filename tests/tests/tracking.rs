//! The thesis' open tracking failures reproduced with numbers, and fixed:
//! Version I's false clearance of Fig. 5.17 (`test10-near`), Version II's
//! cycle of sec. 5.2.2 (`bottle-1`), Version III and the navigation field on
//! every world of `worlds/`, and the choices inside the step that earlier
//! tests could not tell apart (Version I for II, ξ_max1 for ξ_max2, link
//! breaking on or off).
#![expect(
    clippy::expect_used,
    reason = "tests: a failed expectation is a failed test"
)]

mod common;

use common::{scenario, world_path};
use formica_core::config::TrackingMode;
use formica_headless::metrics::Metrics;
use formica_headless::runner::run;

/// The run of `name` under `mode`, for the scenario's steps.
fn outcome(name: &str, mode: TrackingMode) -> Metrics {
    let mut sc = scenario(name);
    sc.config.tracking.mode = mode;
    let mut s = sc.simulation().expect("builds");
    let steps = u64::from(s.config().steps);
    run(&mut s, steps, false).metrics
}

fn all_in_goal(m: &Metrics) -> bool {
    m.reached_goal == Some(m.robots)
}

#[test]
fn version_one_is_trapped_by_the_false_clearance_of_fig_5_17() {
    let v1 = outcome("test10-near.toml", TrackingMode::V1);
    assert_eq!(v1.reached_goal, Some(0), "{v1:?}");
    // It went back to the leader through the wall with repulsion felt: the cone passed.
    assert!(
        v1.blind_returns_to_leader > v1.blind_returns_without_repulsion,
        "{v1:?}"
    );
    let v2 = outcome("test10-near.toml", TrackingMode::V2);
    assert_eq!(
        v2.reached_goal,
        Some(0),
        "Version II fails here too: {v2:?}"
    );
    for mode in [TrackingMode::V3, TrackingMode::Navigation] {
        let m = outcome("test10-near.toml", mode);
        assert!(all_in_goal(&m), "{mode:?}: {m:?}");
        assert_eq!(m.blind_returns_to_leader, 0, "{mode:?}");
        assert_eq!((m.robot_collisions, m.obstacle_collisions), (0, 0));
    }
}

#[test]
fn version_two_cycles_in_the_bottle_and_version_three_gets_out() {
    let v2 = outcome("bottle-1.toml", TrackingMode::V2);
    assert_eq!(v2.reached_goal, Some(0), "{v2:?}");
    // Sec. 5.2.2: back to the leader with no repulsion while the wall is in
    // the way, and pulled back into the trap, again and again.
    assert!(v2.blind_returns_without_repulsion >= 3, "{v2:?}");
    assert!(v2.trap_entries >= Some(3), "{v2:?}");
    for mode in [TrackingMode::V3, TrackingMode::Navigation] {
        let m = outcome("bottle-1.toml", mode);
        assert!(all_in_goal(&m), "{mode:?}: {m:?}");
        assert_eq!(m.trap_entries, Some(0), "{mode:?}: {m:?}");
        assert_eq!(m.blind_returns_without_repulsion, 0, "{mode:?}");
    }
}

/// Every scenario of `worlds/` with a goal (the swarms aside: they are benchmarks).
fn goal_worlds() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(world_path(""))
        .expect("worlds/")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| {
            std::path::Path::new(n)
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
                && !n.starts_with("swarm")
        })
        .filter(|n| scenario(n).config.goal.is_some())
        .collect();
    names.sort();
    names
}

#[test]
fn the_navigation_field_brings_every_robot_to_the_goal_on_every_world() {
    let worlds = goal_worlds();
    assert!(worlds.len() >= 12, "{worlds:?}");
    for name in &worlds {
        let m = outcome(name, TrackingMode::Navigation);
        assert!(all_in_goal(&m), "{name}: {m:?}");
        assert_eq!(
            (m.robot_collisions, m.obstacle_collisions),
            (0, 0),
            "{name}"
        );
    }
}

#[test]
fn version_three_brings_every_robot_home_except_where_no_track_can() {
    for name in goal_worlds() {
        let m = outcome(&name, TrackingMode::V3);
        assert_eq!(
            (m.robot_collisions, m.obstacle_collisions),
            (0, 0),
            "{name}"
        );
        match name.as_str() {
            // The leader never passes on the robot's side of the L: no point
            // of its track is ever in the robot's sight.
            "test10.toml" => assert_eq!(m.reached_goal, Some(0), "{m:?}"),
            // Three robots 6 m apart (d0) and a neck 3 m wide: at the neck each
            // is pushed back against the wall by the others.
            "bottle.toml" => {
                let n = m.reached_goal.expect("a goal");
                assert!((1..3).contains(&n), "{m:?}");
            }
            _ => assert!(all_in_goal(&m), "{name}: {m:?}"),
        }
    }
}

/// Runs `name` step by step and checks, at every step, that each robot's
/// attraction point is what Version II's search gives with the step's own
/// inputs — ξ_max1 rolling up, ξ_max2 rolling back — and counts the steps at
/// which Version I, or the two thresholds swapped, would have chosen
/// otherwise: a step that ran either instead could not pass.
#[test]
fn the_step_runs_version_two_with_each_threshold_in_its_place() {
    let mut s = common::sim("test11.toml");
    let t = s.config().tracking.clone();
    assert_eq!(t.mode, TrackingMode::V2);
    assert_ne!(t.xi_max1, t.xi_max2);
    let (mut v1_differs, mut swap_differs, mut checked) = (0, 0, 0);
    for _ in 0..4000 {
        let before: Vec<_> = s
            .robots()
            .map(|r| (r.body.control_point(), r.cap))
            .collect();
        s.step();
        let leader = s.leader().position;
        for (i, &(q, last)) in before.iter().enumerate() {
            let r = s.robot(i);
            let v2 = s
                .track()
                .search_v2(q, r.repulsion, leader, last, t.xi_max1, t.xi_max2);
            assert_eq!(r.cap, v2, "robot {i} at step {}", s.step_count());
            checked += 1;
            if s.track().search_v1(q, r.repulsion, leader, t.xi_max1) != v2 {
                v1_differs += 1;
            }
            if s.track()
                .search_v2(q, r.repulsion, leader, last, t.xi_max2, t.xi_max1)
                != v2
            {
                swap_differs += 1;
            }
        }
    }
    assert!(checked > 10_000);
    assert!(v1_differs > 0, "Version I would choose the same everywhere");
    assert!(
        swap_differs > 0,
        "swapped thresholds would choose the same everywhere"
    );
}

/// Link breaking (sec. 3.3.2) changes the run: with it on, robots by the
/// U's walls drop links (drawn broken), and the trajectory differs from the
/// same run with it off.
#[test]
fn link_breaking_drops_links_and_changes_the_run() {
    let run_with = |breaking: bool| {
        let mut sc = scenario("test11.toml");
        sc.config.tracking.break_links = breaking;
        let mut s = sc.simulation().expect("builds");
        let mut broken = 0usize;
        let mut view = formica_core::view::View::default();
        for _ in 0..3000 {
            s.step();
            view.fill(&s);
            broken += view
                .link_state
                .iter()
                .filter(|&&st| st == formica_core::view::LinkState::Broken as u32)
                .count();
        }
        let mut h = formica_core::hash::Fnv1a64::new();
        s.hash_positions(&mut h);
        (broken, h.finish())
    };
    let (on_broken, on_hash) = run_with(true);
    let (off_broken, off_hash) = run_with(false);
    assert!(on_broken > 100, "links drawn broken: {on_broken}");
    assert_eq!(off_broken, 0);
    assert_ne!(on_hash, off_hash, "breaking links changes the trajectory");
}

/// Test 11 succeeds at the leader speed chosen for it (3 m/s); at 6 m/s the
/// leader outruns the robots round the U and Version II leaves them behind,
/// while Version III and the navigation field bring every one of them.
#[test]
fn a_fast_leader_leaves_version_two_behind_but_not_three_or_navigation() {
    let fast = |mode: TrackingMode| {
        let mut sc = scenario("test11.toml");
        sc.config.leader.speed = 6.0;
        sc.config.tracking.mode = mode;
        let mut s = sc.simulation().expect("builds");
        let steps = u64::from(s.config().steps);
        run(&mut s, steps, false).metrics
    };
    assert!(all_in_goal(&outcome("test11.toml", TrackingMode::V2)));
    let v2 = fast(TrackingMode::V2);
    assert!(v2.reached_goal < Some(v2.robots), "{v2:?}");
    for mode in [TrackingMode::V3, TrackingMode::Navigation] {
        let m = fast(mode);
        assert!(all_in_goal(&m), "{mode:?}: {m:?}");
        assert_eq!(
            (m.robot_collisions, m.obstacle_collisions),
            (0, 0),
            "{mode:?}"
        );
    }
}

/// The step runs Version III's search with the step's own inputs — sight on
/// the grown grid, the repulsion threshold, and "resting" within two body
/// radii of the CAP — at every step of the trap worlds where it matters, and
/// a resting radius of 2 m + R or 2 m / R would have chosen otherwise at some
/// step: a step with either could not pass.
#[test]
fn the_step_runs_version_three_with_its_resting_radius() {
    let (mut plus_differs, mut over_differs, mut checked) = (0, 0, 0);
    for name in [
        "bottle-1.toml",
        "bottle.toml",
        "test10-near.toml",
        "dead-end.toml",
    ] {
        let mut sc = scenario(name);
        sc.config.tracking.mode = TrackingMode::V3;
        let mut s = sc.simulation().expect("builds");
        let t = s.config().tracking.clone();
        let r = s.config().robot.radius;
        for _ in 0..s.config().steps {
            let before: Vec<_> = s
                .robots()
                .map(|b| (b.body.control_point(), b.cap))
                .collect();
            s.step();
            let leader = s.leader().position;
            let free = s.free_space().expect("Version III keeps its free space");
            let sees = |a, b, wide| free.sees(a, b, wide);
            let search = |q, rep, last, arrive| {
                let sight = formica_core::tracklog::Sight {
                    sees: &sees,
                    min_repulsion: t.v3_min_repulsion,
                    arrive,
                };
                s.track()
                    .search_v3(q, rep, leader, last, (t.xi_max1, t.xi_max2), &sight)
            };
            for (i, &(q, last)) in before.iter().enumerate() {
                let rep = s.robot(i).repulsion;
                let v3 = search(q, rep, last, 2.0 * r);
                assert_eq!(
                    s.robot(i).cap,
                    v3,
                    "{name}: robot {i} at step {}",
                    s.step_count()
                );
                checked += 1;
                plus_differs += usize::from(search(q, rep, last, 2.0 + r) != v3);
                over_differs += usize::from(search(q, rep, last, 2.0 / r) != v3);
            }
        }
    }
    assert!(checked >= 30_000);
    assert!(
        plus_differs > 0 && over_differs > 0,
        "{plus_differs} {over_differs}"
    );
}
