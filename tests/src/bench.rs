//! `formica bench`: a reproducible swarm — robots on a jittered lattice from a
//! seed, the leader driving a circle through it, a few obstacles when sensors
//! are on — warmed up, then timed step by step and stage by stage; with
//! several thread counts, one swarm per count, stepped in turn so each count
//! meets the same machine.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use formica_core::controls::{ControllerKind, SafetyFilter};
use formica_core::error::BuildError;
use formica_core::pairs::Backend;
use formica_core::readout::Account;
use formica_core::scenario::{self, ScenarioError};
use formica_core::sim::Simulation;
use formica_core::step::Runtime;
use formica_core::step::Stage;
use formica_core::swarm;
use serde::Serialize;

use crate::output::OutputError;

/// Why `formica bench` cannot run or report.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// `--steps 0`: nothing to time.
    #[error("--steps must be at least 1")]
    NoSteps,
    /// A link range that is no positive number.
    #[error("--d1 must be a positive number of metres, got {0}")]
    D1(f64),
    /// `--threads 0`, or no count at all.
    #[error("--threads takes counts of at least 1 (as 1,2), got {0:?}")]
    Threads(Vec<usize>),
    /// The thread pool cannot be made.
    #[error("a pool of {threads} threads: {why}")]
    Pool {
        /// The count asked for.
        threads: usize,
        /// Why rayon could not make it.
        why: String,
    },
    /// The `--script` file cannot be read.
    #[error(transparent)]
    Script(#[from] ScenarioError),
    /// A swarm the core refuses (too many robots, say).
    #[error(transparent)]
    Build(#[from] BuildError),
    /// The report does not serialise (never: it is plain data).
    #[error("the report: {0}")]
    Json(#[from] serde_json::Error),
    /// The report cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// `formica bench` options.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Robots (followers) in the swarm.
    #[arg(long)]
    pub robots: usize,
    /// Steps timed after the warm-up.
    #[arg(long, default_value_t = 20)]
    pub steps: u64,
    /// Steps run before timing.
    #[arg(long, default_value_t = 3)]
    pub warmup: u64,
    /// Range d1 of every link, metres.
    #[arg(long, default_value_t = 100.0)]
    pub d1: f64,
    /// Range sensors and obstacles.
    #[arg(long, value_enum, default_value_t = OnOff::On)]
    pub sensors: OnOff,
    /// Seed of the lattice jitter.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Threads the step runs on, or several counts (as 1,2): one swarm per
    /// count, stepped in turn, each reported; every count gives the same bits.
    #[arg(long, value_delimiter = ',', default_value = "1")]
    pub threads: Vec<usize>,
    /// Run the pair stage on the straightforward scalar baseline instead of the kernel.
    #[arg(long)]
    pub baseline: bool,
    /// The followers' control law.
    #[arg(long, value_enum, default_value_t = ControllerKind::Potential)]
    pub controller: ControllerKind,
    /// The safety filter over the law.
    #[arg(long, value_enum, default_value_t = SafetyFilter::None)]
    pub filter: SafetyFilter,
    /// The Rhai law of `--controller script` (for instance worlds/laws/follow.rhai).
    #[arg(long)]
    pub script: Option<PathBuf>,
    /// How much of each step the readout keeps: `lean` (what the step
    /// itself needs, as a headless run at scale would) or `full` (every
    /// force term and ray, as the page's inspector reads). The same bits.
    #[arg(long, value_enum, default_value_t = Keep::Lean)]
    pub account: Keep,
    /// Write the report as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// A switch on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OnOff {
    /// On.
    On,
    /// Off.
    Off,
}

/// How much of each step the readout keeps ([`Account`]), on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Keep {
    /// Every force term and ray.
    Full,
    /// What the step itself needs.
    Lean,
}

impl From<Keep> for Account {
    fn from(k: Keep) -> Self {
        match k {
            Keep::Full => Self::Full,
            Keep::Lean => Self::Lean,
        }
    }
}

/// What a bench run measured.
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    /// Robots (followers).
    pub robots: usize,
    /// Steps timed.
    pub steps: u64,
    /// Range d1, metres.
    pub d1: f64,
    /// Whether sensors and obstacles were on.
    pub sensors: bool,
    /// The control law.
    pub controller: ControllerKind,
    /// The safety filter.
    pub filter: SafetyFilter,
    /// How the pair links were found: `all_pairs` or `grid`.
    pub neighbours: &'static str,
    /// The pair kernel's backend.
    pub backend: String,
    /// Threads the step ran on.
    pub threads: usize,
    /// How much of each step the readout kept.
    pub account: Keep,
    /// Whole steps per second.
    pub steps_per_s: f64,
    /// Nanoseconds per robot per step.
    pub ns_per_robot_step: f64,
    /// Ordered pairs per second over the whole step: N(N−1)·steps / time.
    pub pairs_per_s: f64,
    /// Ordered pairs per second of the pair-force stage alone; `None` when
    /// the stage did not run (every controller but the thesis' kernel law).
    pub pair_stage_pairs_per_s: Option<f64>,
    /// Seconds per step of each stage, in order.
    pub stage_s: Vec<(&'static str, f64)>,
    /// Peak resident memory of the process, bytes (Linux; `None` elsewhere).
    pub peak_memory_bytes: Option<u64>,
    /// FNV-1a 64 over every position at every step, warm-up and timed, as
    /// `formica run` hashes a run: the same on every kernel backend and with
    /// the sensor pass on every core, so a faster run is seen to be the
    /// same run (`--baseline`, the scalar pass in its own order, has its own).
    pub trajectory_hash: String,
}

fn peak_memory() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Drives the leader on a circle of `radius` metres at the leader's speed.
fn circle_drive(sim: &mut Simulation, radius: f64) {
    let v = swarm::circle_command(sim.config().leader.speed, radius, sim.time());
    sim.set_leader_velocity(v);
}

/// Turns the timed steps are taken in when several thread counts are timed.
const TURNS: u64 = 4;

/// One swarm being timed: its simulation, the pool it steps on (none for
/// one thread) and what it has measured.
struct Timed {
    sim: Simulation,
    pool: Option<rayon::ThreadPool>,
    threads: usize,
    stage_s: [f64; Stage::ALL.len()],
    elapsed: f64,
    hash: formica_core::hash::Fnv1a64,
}

impl Timed {
    /// One step, timed stage by stage when `timed`, then hashed (untimed).
    fn step(&mut self, radius: f64, timed: bool) {
        circle_drive(&mut self.sim, radius);
        let Self {
            sim,
            pool,
            stage_s,
            elapsed,
            ..
        } = self;
        let start = Instant::now();
        let mut last = start;
        let mut step = || {
            sim.step_observed(&mut |stage| {
                let now = Instant::now();
                stage_s[stage as usize] += (now - last).as_secs_f64();
                last = now;
            });
        };
        match pool {
            Some(pool) => pool.install(step),
            None => step(),
        }
        if timed {
            *elapsed += start.elapsed().as_secs_f64();
        } else {
            *stage_s = [0.0; Stage::ALL.len()];
        }
        self.sim.hash_positions(&mut self.hash);
    }
}

/// Runs the bench: one report per thread count asked for.
///
/// # Errors
/// A robot count the core refuses, a thread count of 0, or a report that cannot be written.
pub fn bench(args: &BenchArgs) -> Result<Vec<BenchReport>, BenchError> {
    if args.steps == 0 {
        return Err(BenchError::NoSteps);
    }
    let sensors = args.sensors == OnOff::On;
    if !(args.d1.is_finite() && args.d1 > 0.0) {
        return Err(BenchError::D1(args.d1));
    }
    if args.threads.is_empty() || args.threads.contains(&0) {
        return Err(BenchError::Threads(args.threads.clone()));
    }
    // Before a placement is made for each: `--robots 1000000000` must not allocate first.
    swarm::check_count(args.robots)?;
    let mut config = swarm::config(args.d1, sensors);
    config.controller.kind = args.controller;
    config.safety.filter = args.filter;
    if let Some(script) = &args.script {
        config.controller.script = Some(script.to_string_lossy().into_owned());
        // `read_script` takes a path relative to a scenario file's folder;
        // a bare file name has the empty folder, so the path stays as given.
        scenario::read_script(&mut config, Path::new("bench"))?;
    }
    let mut runs = Vec::with_capacity(args.threads.len());
    let mut extent = 0.0;
    for &threads in &args.threads {
        let (world, e) = swarm::world(args.robots, sensors, args.seed);
        extent = e;
        let runtime = Runtime {
            backend: if args.baseline {
                Backend::Baseline
            } else {
                Backend::Auto
            },
            parallel: threads > 1,
            account: args.account.into(),
        };
        let sim = Simulation::with_runtime(&config, world, runtime)?;
        let pool = if threads > 1 {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| BenchError::Pool {
                    threads,
                    why: e.to_string(),
                })?;
            Some(pool)
        } else {
            None
        };
        runs.push(Timed {
            sim,
            pool,
            threads,
            stage_s: [0.0; Stage::ALL.len()],
            elapsed: 0.0,
            hash: formica_core::hash::Fnv1a64::new(),
        });
    }
    let radius = extent / 4.0;
    for run in &mut runs {
        for _ in 0..args.warmup {
            run.step(radius, false);
        }
    }
    // In turns of a quarter of the steps: a slow spell of the machine falls
    // on every count, and each turn is long enough to find its swarm in
    // the caches (step by step, two swarms would evict each other).
    let turn = args.steps.div_ceil(TURNS);
    let mut done = 0;
    while done < args.steps {
        let now = turn.min(args.steps - done);
        for run in &mut runs {
            for _ in 0..now {
                run.step(radius, true);
            }
        }
        done += now;
    }
    Ok(runs.iter().map(|run| report(args, sensors, run)).collect())
}

/// What `run` measured.
fn report(args: &BenchArgs, sensors: bool, run: &Timed) -> BenchReport {
    let sim = &run.sim;
    #[expect(clippy::cast_precision_loss, reason = "counts are far below 2^52")]
    let (n, steps) = (sim.robot_count() as f64, args.steps as f64);
    let ordered_pairs = n * (n - 1.0) * steps;
    let pair_s = run.stage_s[Stage::PairForces as usize];
    let elapsed = run.elapsed;
    BenchReport {
        robots: sim.robot_count(),
        steps: args.steps,
        d1: args.d1,
        sensors,
        controller: args.controller,
        filter: args.filter,
        neighbours: if args.baseline {
            "all_pairs"
        } else {
            sim.params().pair.neighbours.name()
        },
        backend: format!("{:?}", sim.runtime().backend.resolve()),
        threads: run.threads,
        account: args.account,
        steps_per_s: steps / elapsed,
        ns_per_robot_step: elapsed * 1e9 / (steps * n.max(1.0)),
        pairs_per_s: ordered_pairs / elapsed,
        pair_stage_pairs_per_s: (pair_s > 0.0).then(|| ordered_pairs / pair_s),
        stage_s: Stage::ALL
            .iter()
            .map(|s| (s.name(), run.stage_s[*s as usize] / steps))
            .collect(),
        peak_memory_bytes: peak_memory(),
        trajectory_hash: format!("{:016x}", run.hash.finish()),
    }
}

impl BenchReport {
    /// The human summary.
    #[must_use]
    pub fn summary(&self) -> String {
        let mut out = format!(
            "bench: {} robots, {} steps, d1 {} m, sensors {}, controller {:?}, filter {:?}, {} on {}, {} thread{}, {} account\n  {:.2} steps/s, {:.1} ns per robot-step, {:.3e} pairs/s ({})\n  stages (ms/step):",
            self.robots,
            self.steps,
            self.d1,
            if self.sensors { "on" } else { "off" },
            self.controller,
            self.filter,
            self.neighbours,
            self.backend,
            self.threads,
            if self.threads == 1 { "" } else { "s" },
            match self.account {
                Keep::Full => "full",
                Keep::Lean => "lean",
            },
            self.steps_per_s,
            self.ns_per_robot_step,
            self.pairs_per_s,
            self.pair_stage_pairs_per_s.map_or_else(
                || "the pair stage did not run".to_owned(),
                |p| format!("pair stage alone {p:.3e}")
            )
        );
        for (name, s) in &self.stage_s {
            let _ = write!(out, " {name} {:.3}", s * 1e3);
        }
        let _ = write!(out, "\n  trajectory hash {}", self.trajectory_hash);
        if let Some(m) = self.peak_memory_bytes {
            #[expect(clippy::cast_precision_loss, reason = "a readout")]
            let _ = write!(out, "\n  peak memory {:.1} MB", m as f64 / 1e6);
        }
        out.push('\n');
        out
    }
}
