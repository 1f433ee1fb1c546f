//! Determinism: one scenario gives one trajectory, bit for bit. The golden
//! hashes below were recorded from this code on x86_64; the wasm build must
//! reproduce them (ARCHITECTURE.md, "Determinism"), and any change to the model's arithmetic shows
//! here first. Update them only for a deliberate change of the model.

#![expect(
    clippy::expect_used,
    reason = "a test fails loudly where its setup does"
)]

mod common;

use common::{scenario, sim};
use formica_headless::runner::trajectory_hash;

/// (scenario, steps, FNV-1a 64 of every position at every step).
const GOLDEN: [(&str, u64, u64); 3] = [
    ("test1.toml", 2000, GOLDEN_TEST1),
    ("test5.toml", 2000, GOLDEN_TEST5),
    ("test11.toml", 3000, GOLDEN_TEST11),
];
const GOLDEN_TEST1: u64 = 0x4e83_94f6_c4be_dd09;
const GOLDEN_TEST5: u64 = 0x0880_490c_3aee_3103;
const GOLDEN_TEST11: u64 = 0x6dba_adee_098f_1397;

#[test]
fn golden_trajectory_hashes_are_stable() {
    for (name, steps, golden) in GOLDEN {
        let hash = trajectory_hash(&mut sim(name), steps);
        assert_eq!(hash, golden, "{name}: trajectory hash {hash:#018x}");
    }
}

/// Every pair-kernel backend this machine runs (portable, SSE2, AVX) gives
/// the golden bits of every golden scenario.
#[test]
fn every_kernel_backend_gives_the_golden_hash() {
    use formica_core::pairs::Backend;
    for backend in [Backend::Portable, Backend::Sse2, Backend::Avx] {
        if !backend.available() {
            continue;
        }
        for (name, steps, golden) in GOLDEN {
            let mut s = sim(name);
            s.set_backend(backend);
            assert_eq!(
                trajectory_hash(&mut s, steps),
                golden,
                "{name} on {backend:?}"
            );
        }
    }
}

#[test]
fn the_same_run_twice_is_identical_and_the_seed_matters() {
    let a = trajectory_hash(&mut sim("test5.toml"), 500);
    let b = trajectory_hash(&mut sim("test5.toml"), 500);
    assert_eq!(a, b);
    let mut other = scenario("test5.toml");
    other.config.seed += 1;
    let c = trajectory_hash(&mut other.simulation().expect("valid"), 500);
    assert_ne!(a, c, "another seed, other random forces");
}

/// `f` run on a rayon pool of `threads` threads, with the step told it may
/// use them (one thread: the serial step).
fn on_threads<T: Send>(threads: usize, f: impl FnOnce(bool) -> T + Send) -> T {
    if threads == 1 {
        return f(false);
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a pool");
    pool.install(|| f(true))
}

/// The step on every thread count gives the bits of the serial step: a
/// swarm large enough for every per-robot stage to run in blocks and the
/// pair pass in bands of cell rows, with obstacles felt, random forces
/// drawn, link breaking on, and a third of the robots differential.
#[test]
fn the_step_on_every_thread_count_gives_the_serial_bits() {
    use formica_core::sim::Simulation;
    use formica_core::swarm;
    let run = |parallel: bool| {
        // An odd count: the blocks are not all the same length.
        let (mut world, _) = swarm::world(5001, true, 9);
        for r in world.robots.iter_mut().step_by(3) {
            r.kind = formica_core::config::RobotKind::Differential;
        }
        let mut config = swarm::config(5.0, true);
        config.noise.force = [-0.3, 0.3];
        config.tracking.break_links = true;
        let mut sim = Simulation::new(&config, world).expect("valid");
        sim.set_parallel(parallel);
        let mut h = formica_core::hash::Fnv1a64::new();
        for _ in 0..30 {
            sim.set_leader_velocity(formica_core::DVec2::new(2.0, 0.5));
            sim.step();
            sim.hash_positions(&mut h);
        }
        let r = sim.readout();
        (
            h.finish(),
            r.rep_x.iter().filter(|x| **x != 0.0).count(),
            sim.params().pair.neighbours.name(),
        )
    };
    let serial = on_threads(1, run);
    assert!(serial.1 > 50, "robots feel the obstacles: {}", serial.1);
    assert_eq!(serial.2, "grid", "the pair pass runs on the neighbour grid");
    for threads in [2, 3, 4] {
        assert_eq!(on_threads(threads, run), serial, "{threads} threads");
    }
}

/// The golden scenarios keep their golden hashes with the step on two and
/// three threads.
#[test]
fn golden_hashes_hold_on_every_thread_count() {
    for threads in [2, 3] {
        for (name, steps, golden) in GOLDEN {
            let hash = on_threads(threads, |parallel| {
                let mut s = sim(name);
                s.set_parallel(parallel);
                trajectory_hash(&mut s, steps)
            });
            assert_eq!(hash, golden, "{name} on {threads} threads");
        }
    }
}

/// The controllers', filters' and communication model's golden table,
/// shared with the browser's test (`wasm/tests/web.rs`).
const CONTROLS: &[(&str, &str, u64, &str)] = include!("../golden/controls.rs");

/// Each row of [`CONTROLS`]: the scenario with its tables appended, built
/// from its text and bitmap as the page builds one, gives its golden hash.
#[test]
fn every_controller_and_filter_gives_its_golden_hash() {
    let mut wrong = Vec::new();
    for &(name, tables, steps, golden) in CONTROLS {
        let path = common::world_path(name);
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let config = formica_core::scenario::parse_config(&format!("{text}\n{tables}"), &path)
            .unwrap_or_else(|e| panic!("{name} with {tables}: {e}"));
        let world = formica_core::scenario::load_world(
            &path.with_file_name(config.world.clone().unwrap_or_default()),
            &config,
        )
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        let mut sim = formica_core::sim::Simulation::new(&config, world)
            .unwrap_or_else(|e| panic!("{name} with {tables}: {e}"));
        let hash = format!("{:016x}", trajectory_hash(&mut sim, steps));
        assert!(
            sim.halted().is_none(),
            "{name} with {tables}: {:?}",
            sim.halted()
        );
        if hash != golden {
            wrong.push(format!("{name} with {tables:?}: {hash}"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The golden scenarios keep their golden hashes when the readout keeps
/// only what the step itself needs.
#[test]
fn golden_hashes_hold_under_the_lean_account() {
    for (name, steps, golden) in GOLDEN {
        let mut s = sim(name);
        s.set_account(formica_core::readout::Account::Lean);
        assert_eq!(trajectory_hash(&mut s, steps), golden, "{name}, lean");
    }
}

/// Under every law and filter, with random forces and obstacles, the lean
/// account gives the full account's bits; it keeps the rays only while a
/// law or a filter reads them, and nothing the inspector shows; switching
/// to it and back in the middle of a run changes nothing either.
#[test]
fn the_lean_account_gives_the_full_bits_and_keeps_only_what_the_step_reads() {
    use formica_core::controls::{ControllerKind, SafetyFilter};
    use formica_core::readout::Account;
    use formica_core::sim::Simulation;
    use formica_core::swarm;
    let build = |law: ControllerKind, filter: SafetyFilter| {
        let (world, _) = swarm::world(600, true, 4);
        let mut config = swarm::config(5.0, true);
        config.noise.force = [-0.2, 0.2];
        config.controller.kind = law;
        config.safety.filter = filter;
        Simulation::new(&config, world).expect("valid")
    };
    let steps = |sim: &mut Simulation, from: u64, to: u64, h: &mut formica_core::hash::Fnv1a64| {
        for k in from..to {
            #[expect(clippy::cast_precision_loss, reason = "a small step count")]
            let turn = k as f64 * 0.05;
            sim.set_leader_velocity(formica_core::DVec2::new(turn.cos(), turn.sin()));
            sim.step();
            sim.hash_positions(h);
        }
    };
    for (law, filter) in [
        (ControllerKind::Potential, SafetyFilter::None),
        (ControllerKind::Potential, SafetyFilter::Cbf),
        (ControllerKind::Flocking, SafetyFilter::None),
        (ControllerKind::Flocking, SafetyFilter::Orca),
    ] {
        let case = format!("{law:?} with {filter:?}");
        let mut full = build(law, filter);
        let mut h_full = formica_core::hash::Fnv1a64::new();
        steps(&mut full, 0, 40, &mut h_full);
        let mut lean = build(law, filter);
        lean.set_account(Account::Lean);
        let mut h_lean = formica_core::hash::Fnv1a64::new();
        steps(&mut lean, 0, 40, &mut h_lean);
        assert_eq!(h_lean.finish(), h_full.finish(), "{case}");
        let (n, sensors) = (lean.robot_count(), lean.params().robot_ring.bearings.len());
        let (f, l) = (full.readout(), lean.readout());
        let reads_rays = law != ControllerKind::Potential || filter != SafetyFilter::None;
        assert_eq!(f.ray_distance.len(), n * sensors, "{case}");
        let lean_rays = if reads_rays { n * sensors } else { 0 };
        assert_eq!(l.ray_distance.len(), lean_rays, "{case}");
        assert_eq!(l.ray_hit.len(), lean_rays, "{case}");
        assert_eq!(lean.readings(0).count(), lean_rays / n, "{case}");
        assert!(l.attr_x.is_empty() && l.damp_y.is_empty(), "{case}");
        assert!(l.law_x.is_empty() && l.safety_y.is_empty(), "{case}");
        assert_eq!(
            l.noise_x.len(),
            n,
            "{case}: the random forces are drawn into it"
        );
        assert_eq!(f.attr_x.len(), n, "{case}");
        let law_kept = if law == ControllerKind::Potential {
            0
        } else {
            n
        };
        assert_eq!(f.law_x.len(), law_kept, "{case}");
        let filter_kept = if filter == SafetyFilter::None { 0 } else { n };
        assert_eq!(f.safety_x.len(), filter_kept, "{case}");
        assert_eq!((l.fx.len(), l.ux.len(), l.rep_x.len()), (n, n, n), "{case}");
        assert!(lean.inspect(0).is_none(), "{case}: nothing to inspect");
        assert!(full.inspect(0).is_some(), "{case}");
        // Lean for a while in the middle of a run, then full again.
        let mut switched = build(law, filter);
        let mut h_switched = formica_core::hash::Fnv1a64::new();
        steps(&mut switched, 0, 10, &mut h_switched);
        switched.set_account(Account::Lean);
        steps(&mut switched, 10, 25, &mut h_switched);
        switched.set_account(Account::Full);
        steps(&mut switched, 25, 40, &mut h_switched);
        assert_eq!(h_switched.finish(), h_full.finish(), "{case}, switched");
        assert_eq!(
            switched.inspect(7).map(|i| i.total),
            full.inspect(7).map(|i| i.total),
            "{case}: the terms are back after a step"
        );
    }
}
