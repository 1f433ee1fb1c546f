//! A study: one scenario, the axes it is swept over and the seeds, numbered
//! run by run. Run `i` is the same point of the grid on every machine and for
//! every `--jobs` and `--shard`; the first axis varies slowest, the seeds
//! fastest.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use formica_core::hash::Fnv1a64;
use formica_core::limits::{Exceeded, Limit};
use formica_core::scenario::{self, BitmapError, Scenario, ScenarioError};
use serde_json::Value;

use super::axis::{Axis, ParamError};
use super::table::{self, TableError};
use crate::settings::{self, Key, SettingError};

/// Why a study cannot be set up.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// More runs than a sweep may hold.
    #[error("the grid: {0}")]
    Grid(#[source] Exceeded),
    /// The scenario does not load.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A key of the scenario's own.
    #[error(transparent)]
    Setting(#[from] SettingError),
    /// A `--param` refused.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// One key on two axes.
    #[error("--param {param}: `{key}` is swept twice")]
    SweptTwice {
        /// The second `--param`.
        param: String,
        /// Its key.
        key: String,
    },
    /// Both `--steps` and a `steps` axis.
    #[error("--steps and --param steps=… both choose the steps: give one of them")]
    StepsTwice,
    /// Both `--seeds` and a `seed` axis.
    #[error("--seeds and --param seed=… both choose the seeds: give one of them")]
    SeedsTwice,
    /// `--seeds 0`.
    #[error("--seeds 0: a study needs at least one seed")]
    NoSeeds,
    /// More seeds than a sweep may run.
    #[error("--seeds: {0}")]
    Seeds(#[source] Exceeded),
    /// More steps than a run may take.
    #[error("--steps: {0}")]
    Steps(#[source] Exceeded),
    /// An input that cannot be read for the study's fingerprint, in the core's words.
    #[error("{}: {message}", .path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Why a point of the grid has no metrics: it is not a valid scenario. The
/// sweep writes it in the row's `error` cell and goes on.
#[derive(Debug, thiserror::Error)]
pub enum PointError {
    /// The values do not fit together (d1 under d0, say).
    #[error(transparent)]
    Setting(#[from] SettingError),
    /// The bitmap makes no world under the point's parameters.
    #[error("{}: {source}", .path.display())]
    World {
        /// The bitmap.
        path: PathBuf,
        /// What is wrong.
        source: BitmapError,
    },
    /// The world makes no simulation.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The metrics do not make cells (never for those a run produced).
    #[error(transparent)]
    Table(#[from] TableError),
}

/// The grid of a sweep over a scenario.
#[derive(Debug)]
pub struct Study {
    scenario: Scenario,
    /// The scenario's parameters, as keys are resolved in.
    base: Value,
    /// The bitmap, decoded once: every point builds its world from it (the
    /// scale and the robots' radius and kind change what it means).
    bitmap: (u32, u32, Vec<u8>),
    /// The axes, the seed's included (last unless given as a `--param`).
    axes: Vec<Axis>,
    /// Steps each run takes, when `--steps` says (else the point's `steps`).
    steps: Option<u64>,
    /// The metrics' names, in the order of `formica run --json`.
    metrics: Vec<String>,
    id: String,
}

impl Study {
    /// The study of `path` over `params` (`KEY=SPEC` each), with `seeds`
    /// seeds counted up from the scenario's own, taking `steps` steps a run.
    ///
    /// # Errors
    /// The scenario does not load, a `--param` does not parse, or the grid
    /// is over [`formica_core::limits::MAX_SWEEP_RUNS`].
    pub fn new(
        path: &Path,
        params: &[String],
        seeds: Option<u64>,
        steps: Option<u64>,
    ) -> Result<Self, StudyError> {
        // The size of the grid first, from the specs alone: a refusal costs
        // nothing, however many values the axes would have.
        let seeds_count = seeds.unwrap_or(1);
        params.iter().try_fold(seeds_count, |n, p| {
            let n = n.saturating_mul(Axis::count(p));
            Limit::SweepRuns
                .check(n)
                .map(|()| n)
                .map_err(StudyError::Grid)
        })?;
        let scenario = Scenario::load(path)?;
        let base = settings::parameters(&scenario.config)?;
        let mut axes = Vec::with_capacity(params.len() + 1);
        for p in params {
            let axis = Axis::parse(&base, p)?;
            if axes.iter().any(|a: &Axis| a.key.same_place(&axis.key)) {
                return Err(StudyError::SweptTwice {
                    param: p.clone(),
                    key: axis.key.name().to_owned(),
                });
            }
            axes.push(axis);
        }
        let seed_key = Key::resolve(&base, "seed")?;
        let seeded = axes.iter().any(|a| a.key.same_place(&seed_key));
        if steps.is_some() && axes.iter().any(|a| a.key.name() == "steps") {
            return Err(StudyError::StepsTwice);
        }
        match (seeded, seeds) {
            (true, Some(_)) => return Err(StudyError::SeedsTwice),
            (false, Some(0)) => return Err(StudyError::NoSeeds),
            (false, seeds) => {
                let first = scenario.config.seed;
                Limit::SweepRuns
                    .check(seeds.unwrap_or(1))
                    .map_err(StudyError::Seeds)?;
                let values = (0..seeds.unwrap_or(1))
                    .map(|k| Value::from(first.wrapping_add(k)))
                    .collect();
                axes.push(Axis {
                    key: seed_key,
                    values,
                });
            }
            (true, None) => {}
        }
        axes.iter().try_fold(1u64, |n, a| {
            let n = n.saturating_mul(a.values.len() as u64);
            Limit::SweepRuns
                .check(n)
                .map(|()| n)
                .map_err(StudyError::Grid)
        })?;
        if let Some(steps) = steps {
            Limit::Steps.check(steps).map_err(StudyError::Steps)?;
        }
        let bitmap = scenario::read_bitmap(&scenario.bitmap_path)?;
        let sim = scenario.simulation()?;
        let metrics = table::metric_names(&sim);
        let id = study_id(path, &scenario, &axes, steps)?;
        Ok(Self {
            scenario,
            base,
            bitmap,
            axes,
            steps,
            metrics,
            id,
        })
    }

    /// Runs in the whole grid.
    #[must_use]
    pub fn runs(&self) -> u64 {
        self.axes.iter().map(|a| a.values.len() as u64).product()
    }

    /// The files the study was read from: the scenario and its bitmap.
    #[must_use]
    pub fn inputs(&self) -> [&std::path::Path; 2] {
        [&self.scenario.path, &self.scenario.bitmap_path]
    }

    /// The study's fingerprint (16 hex digits): of the scenario file, the
    /// bitmap, every axis' values and `--steps`. Shards and resumed files of
    /// one study carry it, and files of another are refused.
    #[must_use]
    pub fn id(&self) -> &str {
        &self.id
    }

    /// The axes, the seed's included.
    #[must_use]
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// The table's header: `run`, `runs`, `study`, every axis, every metric, `error`.
    #[must_use]
    pub fn header(&self) -> Vec<String> {
        let mut h: Vec<String> = ["run", "runs", "study"].map(String::from).to_vec();
        h.extend(self.axes.iter().map(|a| a.key.name().to_owned()));
        h.extend(self.metrics.iter().cloned());
        h.push("error".into());
        h
    }

    /// Index of each axis' value at run `run` (the last axis fastest).
    #[must_use]
    pub fn point(&self, run: u64) -> Vec<usize> {
        let mut rest = run;
        let mut at = vec![0; self.axes.len()];
        for (slot, axis) in at.iter_mut().zip(&self.axes).rev() {
            let n = axis.values.len() as u64;
            #[expect(
                clippy::cast_possible_truncation,
                reason = "below an axis' length, which is a usize"
            )]
            let i = (rest % n) as usize;
            *slot = i;
            rest /= n;
        }
        at
    }

    /// Runs run `run`, returning its row; `None` when `stop` was raised
    /// before it finished (Ctrl-C).
    #[must_use]
    pub fn run(&self, run: u64, stop: &AtomicBool) -> Option<Vec<String>> {
        let at = self.point(run);
        let mut row = vec![run.to_string(), self.runs().to_string(), self.id.clone()];
        row.extend(self.axes.iter().zip(&at).map(|(a, &i)| a.cell(i)));
        match self.metrics_at(&at, stop) {
            Ok(Some(cells)) => {
                row.extend(cells);
                row.push(String::new());
            }
            Ok(None) => return None,
            Err(e) => {
                row.extend(self.metrics.iter().map(|_| String::new()));
                row.push(e.to_string());
            }
        }
        Some(row)
    }

    /// The scenario at the point `at`: its parameters with the axes' values set.
    ///
    /// # Errors
    /// A combination of values that is not a valid scenario (d1 under d0, say).
    pub fn scenario_at(&self, at: &[usize]) -> Result<Scenario, PointError> {
        let settings: Vec<(&Key, &Value)> = self
            .axes
            .iter()
            .zip(at)
            .map(|(a, &i)| (&a.key, &a.values[i]))
            .collect();
        let config = settings::configure(&self.base, &settings)?;
        let (w, h, rgba) = &self.bitmap;
        let world = scenario::world_from_image(*w, *h, rgba, &config).map_err(|source| {
            PointError::World {
                path: self.scenario.bitmap_path.clone(),
                source,
            }
        })?;
        Ok(Scenario {
            path: self.scenario.path.clone(),
            config,
            world,
            bitmap_path: self.scenario.bitmap_path.clone(),
        })
    }

    fn metrics_at(
        &self,
        at: &[usize],
        stop: &AtomicBool,
    ) -> Result<Option<Vec<String>>, PointError> {
        let scenario = self.scenario_at(at)?;
        let mut sim = scenario.simulation()?;
        let steps = self.steps.unwrap_or(u64::from(scenario.config.steps));
        let mut interrupted = |_: &formica_core::sim::Simulation| {
            if stop.load(Ordering::Relaxed) {
                Err(())
            } else {
                Ok(())
            }
        };
        match crate::runner::run_observed(&mut sim, steps, false, &mut interrupted) {
            Ok(outcome) => Ok(table::metric_cells(&outcome.metrics).map(Some)?),
            Err(crate::runner::RunError::Observe(())) => Ok(None),
            Err(crate::runner::RunError::Step(never)) => match never {},
        }
    }
}

/// The fingerprint of a study (see [`Study::id`]).
fn study_id(
    path: &Path,
    scenario: &Scenario,
    axes: &[Axis],
    steps: Option<u64>,
) -> Result<String, StudyError> {
    let read = |p: &Path, limit: Limit| {
        formica_core::capped::read(p, limit).map_err(|message| StudyError::Read {
            path: p.to_path_buf(),
            message,
        })
    };
    let mut h = Fnv1a64::new();
    h.write(b"formica sweep 1\0");
    // Rows of another release are not mixed in (a rebuild of the same
    // release is trusted to give the same bits, as the determinism tests pin).
    h.write(env!("CARGO_PKG_VERSION").as_bytes());
    h.write(b"\0");
    // A bare bitmap is its own scenario.
    let own = if path == scenario.bitmap_path {
        Limit::BitmapFileBytes
    } else {
        Limit::ScenarioFileBytes
    };
    h.write(&read(path, own)?);
    h.write(b"\0");
    h.write(&read(&scenario.bitmap_path, Limit::BitmapFileBytes)?);
    for a in axes {
        h.write(b"\0axis\0");
        h.write(a.key.name().as_bytes());
        for i in 0..a.values.len() {
            h.write(b"\0");
            h.write(a.cell(i).as_bytes());
        }
    }
    h.write(b"\0steps\0");
    h.write(steps.map(|s| s.to_string()).unwrap_or_default().as_bytes());
    Ok(format!("{:016x}", h.finish()))
}
