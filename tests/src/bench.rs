//! `formica bench`: a reproducible swarm — robots on a jittered lattice from a
//! seed, the leader driving a circle through it, a few obstacles when sensors
//! are on — warmed up, then timed step by step and stage by stage.

use std::path::PathBuf;
use std::time::Instant;

use formica_core::bitmap::{Placement, World};
use formica_core::config::{Config, RobotKind};
use formica_core::grid::ObstacleGrid;
use formica_core::rng::Rng;
use formica_core::sim::Simulation;
use formica_core::step::Stage;
use formica_core::DVec2;
use serde::Serialize;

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
    /// How the pair links were found: `all_pairs` or `grid`.
    pub neighbours: &'static str,
    /// The pair kernel's backend.
    pub backend: String,
    /// Whole steps per second.
    pub steps_per_s: f64,
    /// Nanoseconds per robot per step.
    pub ns_per_robot_step: f64,
    /// Ordered pairs per second over the whole step: N(N−1)·steps / time.
    pub pairs_per_s: f64,
    /// Ordered pairs per second of the pair-force stage alone.
    pub pair_stage_pairs_per_s: f64,
    /// Seconds per step of each stage, in order.
    pub stage_s: Vec<(&'static str, f64)>,
    /// Peak resident memory of the process, bytes (Linux; `None` elsewhere).
    pub peak_memory_bytes: Option<u64>,
}

/// Lattice spacing, metres: the swarm is one robot per square metre.
const SPACING: f64 = 1.0;
/// Free margin round the lattice, metres.
const MARGIN: f64 = 12.0;

/// The bench world: `n` robots on a jittered square lattice, the leader at its
/// centre, and with sensors on a ring of square obstacles inside it.
#[must_use]
pub fn swarm_world(n: usize, sensors: bool, seed: u64) -> (World, f64) {
    #[expect(clippy::cast_precision_loss, reason = "robot counts are small")]
    let side = (n as f64).sqrt().ceil();
    let extent = side * SPACING + 2.0 * MARGIN;
    // Pixels of 0.25 m keep a 100 000-robot arena at about 1 300 × 1 300 pixels.
    let mpp = 0.25;
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a positive size"
    )]
    let pixels = (extent / mpp).ceil() as u32;
    let mut grid = ObstacleGrid::new(pixels, pixels, mpp);
    let centre = DVec2::splat(extent / 2.0);
    let mut blocks = Vec::new();
    if sensors {
        // Eight 3 m boxes on a circle through the lattice.
        for k in 0..8 {
            let a = f64::from(k) * core::f64::consts::FRAC_PI_4;
            let c = centre + 0.3 * side * SPACING * DVec2::new(a.cos(), a.sin());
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
    let mut robots = Vec::with_capacity(n);
    let origin = DVec2::splat(MARGIN + 0.5 * SPACING);
    let mut k = 0u64;
    while robots.len() < n {
        #[expect(clippy::cast_precision_loss, reason = "lattice indices are small")]
        let cell = DVec2::new((k % side as u64) as f64, (k / side as u64) as f64);
        k += 1;
        let jitter = DVec2::new(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
        let p = origin + cell * SPACING + jitter;
        // Leave the obstacles and the leader's spot free.
        let blocked = blocks
            .iter()
            .any(|&(c, h)| (p - c).abs().max_element() < h + 0.6);
        if blocked || (p - centre).length() < 1.0 {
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
pub fn swarm_config(d1: f64, sensors: bool) -> Config {
    let mut c = Config::default();
    c.name = "bench".into();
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

fn peak_memory() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Drives the leader on a circle of `radius` metres at the leader's speed.
fn circle_drive(sim: &mut Simulation, radius: f64) {
    let speed = sim.config().leader.speed;
    let w = speed / radius;
    let a = w * sim.time();
    sim.set_leader_velocity(speed * DVec2::new(-a.sin(), a.cos()));
}

/// Runs the bench.
///
/// # Errors
/// A robot count the core refuses, or a report that cannot be written.
pub fn bench(args: &BenchArgs) -> Result<BenchReport, String> {
    if args.steps == 0 {
        return Err("--steps must be at least 1".into());
    }
    let sensors = args.sensors == OnOff::On;
    if !(args.d1.is_finite() && args.d1 > 0.0) {
        return Err(format!(
            "--d1 must be a positive number of metres, got {}",
            args.d1
        ));
    }
    let (world, extent) = swarm_world(args.robots, sensors, args.seed);
    let config = swarm_config(args.d1, sensors);
    let mut sim = Simulation::new(&config, world).map_err(|e| e.to_string())?;
    let radius = extent / 4.0;
    for _ in 0..args.warmup {
        circle_drive(&mut sim, radius);
        sim.step();
    }
    let mut stage_s = [0.0f64; Stage::ALL.len()];
    let start = Instant::now();
    for _ in 0..args.steps {
        circle_drive(&mut sim, radius);
        let mut last = Instant::now();
        sim.step_observed(&mut |stage| {
            let now = Instant::now();
            stage_s[stage as usize] += (now - last).as_secs_f64();
            last = now;
        });
    }
    let elapsed = start.elapsed().as_secs_f64();
    #[expect(clippy::cast_precision_loss, reason = "counts are far below 2^52")]
    let (n, steps) = (sim.robot_count() as f64, args.steps as f64);
    let ordered_pairs = n * (n - 1.0) * steps;
    let pair_s = stage_s[Stage::PairForces as usize];
    Ok(BenchReport {
        robots: sim.robot_count(),
        steps: args.steps,
        d1: args.d1,
        sensors,
        neighbours: sim.params().pair.neighbours.name(),
        backend: format!("{:?}", sim.params().backend.resolve()),
        steps_per_s: steps / elapsed,
        ns_per_robot_step: elapsed * 1e9 / (steps * n.max(1.0)),
        pairs_per_s: ordered_pairs / elapsed,
        pair_stage_pairs_per_s: ordered_pairs / pair_s,
        stage_s: Stage::ALL
            .iter()
            .map(|s| (s.name(), stage_s[*s as usize] / steps))
            .collect(),
        peak_memory_bytes: peak_memory(),
    })
}

impl BenchReport {
    /// The human summary.
    #[must_use]
    pub fn summary(&self) -> String {
        let mut out = format!(
            "bench: {} robots, {} steps, d1 {} m, sensors {}, {} on {}\n  {:.2} steps/s, {:.1} ns per robot-step, {:.3e} pairs/s (pair stage alone {:.3e})\n  stages (ms/step):",
            self.robots,
            self.steps,
            self.d1,
            if self.sensors { "on" } else { "off" },
            self.neighbours,
            self.backend,
            self.steps_per_s,
            self.ns_per_robot_step,
            self.pairs_per_s,
            self.pair_stage_pairs_per_s
        );
        for (name, s) in &self.stage_s {
            out.push_str(&format!(" {name} {:.3}", s * 1e3));
        }
        if let Some(m) = self.peak_memory_bytes {
            #[expect(clippy::cast_precision_loss, reason = "a readout")]
            out.push_str(&format!("\n  peak memory {:.1} MB", m as f64 / 1e6));
        }
        out.push('\n');
        out
    }
}
