//! Helpers shared by the integration tests: loading the thesis scenarios of
//! `worlds/`, running the `formica` binary, scratch files.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

use formica_core::scenario::Scenario;
use formica_core::sim::Simulation;

/// Path of a file in `worlds/`.
pub fn world_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../worlds")
        .join(name)
}

/// Runs the `formica` binary with `args`, to its end.
pub fn formica(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_formica"))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("formica runs: {e}"))
}

/// The path of `name` in the scratch folder `dir` of the integration tests.
pub fn scratch_in(dir: &str, name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("scratch dir: {e}"));
    dir.join(name)
}

/// A scenario of `worlds/`.
pub fn scenario(name: &str) -> Scenario {
    Scenario::load(&world_path(name)).unwrap_or_else(|e| panic!("{e}"))
}

/// A simulation of a scenario of `worlds/`.
pub fn sim(name: &str) -> Simulation {
    scenario(name)
        .simulation()
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Distances from every robot's control point to the leader.
pub fn leader_distances(sim: &Simulation) -> Vec<f64> {
    let l = sim.leader().position;
    sim.robots()
        .map(|r| (r.body.control_point() - l).length())
        .collect()
}

/// Largest control-point speed of any robot.
pub fn max_speed(sim: &Simulation) -> f64 {
    sim.robots()
        .map(|r| r.body.control_velocity().length())
        .fold(0.0, f64::max)
}
