//! A study: one scenario or several, the axes they are swept over and the
//! seeds, numbered run by run. Run `i` is the same point of the grid on every
//! machine and for every `--jobs` and `--shard`; the scenarios vary slowest,
//! then the axes (the first slowest), the seeds fastest.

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
    /// No scenario at all.
    #[error("name at least one SCENARIO")]
    NoScenario,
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
    /// What one of several scenarios refuses, with its file.
    #[error("{}: {source}", .path.display())]
    In {
        /// The scenario.
        path: PathBuf,
        /// What it refuses.
        source: Box<StudyError>,
    },
    /// Two scenarios of one file name: their rows could not be told apart.
    #[error("{} and {}: two scenarios of one file name, which the table tells them apart by; name each once, and rename one of two different files", .first.display(), .second.display())]
    SameName {
        /// The first.
        first: PathBuf,
        /// The second.
        second: PathBuf,
    },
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

/// One scenario of a study and what its points are built from.
#[derive(Debug)]
struct Source {
    scenario: Scenario,
    /// Its file name: its rows' `scenario_file`, and how its points' errors
    /// name it — the same words wherever the study runs (a Slurm task is
    /// given the absolute path), so a shard's rows equal the local run's.
    label: String,
    /// The scenario's parameters, as keys are resolved in.
    base: Value,
    /// The bitmap, decoded once: every point builds its world from it (the
    /// scale and the robots' radius and kind change what it means).
    bitmap: (u32, u32, Vec<u8>),
    /// The axes resolved in its parameters, the seed's included (last unless
    /// given as a `--param`, and counted from this scenario's own seed).
    axes: Vec<Axis>,
}

/// The grid of a sweep over one scenario or several.
#[derive(Debug)]
pub struct Study {
    sources: Vec<Source>,
    /// Whether each row names its scenario (a `scenario_file` column): a
    /// study over scenarios does, a sweep of one does not.
    named: bool,
    /// Steps each run takes, when `--steps` says (else the point's `steps`).
    steps: Option<u64>,
    /// The metrics' names, in the order of `formica run --json`.
    metrics: Vec<String>,
    id: String,
}

/// The column naming each row's scenario in a study over scenarios (the
/// metrics' own `scenario` is the name inside the file, and empty on a row
/// that did not run).
pub const SCENARIO_COLUMN: &str = "scenario_file";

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
        Self::build(&[path.to_path_buf()], false, params, seeds, steps)
    }

    /// The study of every scenario of `paths` over the same `params`, each
    /// with `seeds` seeds counted up from its own: the scenarios are the
    /// slowest axis, and each row names its scenario in [`SCENARIO_COLUMN`].
    ///
    /// # Errors
    /// As [`Study::new`], the file named; or two scenarios of one file name.
    pub fn over(
        paths: &[PathBuf],
        params: &[String],
        seeds: Option<u64>,
        steps: Option<u64>,
    ) -> Result<Self, StudyError> {
        Self::build(paths, true, params, seeds, steps)
    }

    fn build(
        paths: &[PathBuf],
        named: bool,
        params: &[String],
        seeds: Option<u64>,
        steps: Option<u64>,
    ) -> Result<Self, StudyError> {
        if paths.is_empty() {
            return Err(StudyError::NoScenario);
        }
        // The size of the grid first, from the specs alone: a refusal costs
        // nothing, however many values the axes would have.
        params.iter().try_fold(
            seeds.unwrap_or(1).saturating_mul(paths.len() as u64),
            |n, p| {
                let n = n.saturating_mul(Axis::count(p));
                Limit::SweepRuns
                    .check(n)
                    .map(|()| n)
                    .map_err(StudyError::Grid)
            },
        )?;
        if let Some(steps) = steps {
            Limit::Steps.check(steps).map_err(StudyError::Steps)?;
        }
        let mut sources: Vec<Source> = Vec::with_capacity(paths.len());
        let mut metrics = Vec::new();
        for path in paths {
            let label = file_name(path);
            if let Some(other) = sources.iter().find(|s| s.label == label) {
                return Err(StudyError::SameName {
                    first: other.scenario.path.clone(),
                    second: path.clone(),
                });
            }
            // With several scenarios, whatever one of them refuses names it.
            let named_file = |e: StudyError| match e {
                e @ StudyError::Scenario(_) => e,
                e if paths.len() > 1 => StudyError::In {
                    path: path.clone(),
                    source: Box::new(e),
                },
                e => e,
            };
            let source = Source::load(path, label, params, seeds, steps).map_err(named_file)?;
            if metrics.is_empty() {
                metrics = table::metric_names(&source.scenario.simulation()?);
            } else {
                // Every scenario must build as it stands, as the first did.
                source.scenario.simulation()?;
            }
            sources.push(source);
        }
        let study = Self {
            id: study_id(&sources, named, steps)?,
            sources,
            named,
            steps,
            metrics,
        };
        Limit::SweepRuns
            .check(study.runs())
            .map_err(StudyError::Grid)?;
        Ok(study)
    }

    /// Runs of one scenario (every scenario has as many).
    fn per_scenario(&self) -> u64 {
        self.sources.first().map_or(0, |s| {
            s.axes
                .iter()
                .map(|a| a.values.len() as u64)
                .fold(1, u64::saturating_mul)
        })
    }

    /// Runs in the whole grid.
    #[must_use]
    pub fn runs(&self) -> u64 {
        self.per_scenario()
            .saturating_mul(self.sources.len() as u64)
    }

    /// The files the study was read from: each scenario and its bitmap.
    #[must_use]
    pub fn inputs(&self) -> Vec<&Path> {
        self.sources
            .iter()
            .flat_map(|s| [s.scenario.path.as_path(), s.scenario.bitmap_path.as_path()])
            .collect()
    }

    /// The study's fingerprint (16 hex digits): of the scenario files, the
    /// bitmaps, every axis' values and `--steps`. Shards and resumed files of
    /// one study carry it, and files of another are refused.
    #[must_use]
    pub fn id(&self) -> &str {
        &self.id
    }

    /// The table's header: `run`, `runs`, `study`, [`SCENARIO_COLUMN`] in a
    /// study over scenarios, every axis, every metric, `error`.
    #[must_use]
    pub fn header(&self) -> Vec<String> {
        let mut h: Vec<String> = ["run", "runs", "study"].map(String::from).to_vec();
        if self.named {
            h.push(SCENARIO_COLUMN.into());
        }
        if let Some(first) = self.sources.first() {
            h.extend(first.axes.iter().map(|a| a.key.name().to_owned()));
        }
        h.extend(self.metrics.iter().cloned());
        h.push("error".into());
        h
    }

    /// The point of run `run`: its scenario's index, and the index of each
    /// axis' value (the last axis fastest).
    #[must_use]
    pub fn point(&self, run: u64) -> (usize, Vec<usize>) {
        let per = self.per_scenario().max(1);
        #[expect(
            clippy::cast_possible_truncation,
            reason = "below the count of scenarios, which is a usize"
        )]
        let scenario = (run / per) as usize;
        let mut rest = run % per;
        let axes = &self.sources[scenario.min(self.sources.len() - 1)].axes;
        let mut at = vec![0; axes.len()];
        for (slot, axis) in at.iter_mut().zip(axes).rev() {
            let n = axis.values.len() as u64;
            #[expect(
                clippy::cast_possible_truncation,
                reason = "below an axis' length, which is a usize"
            )]
            let i = (rest % n) as usize;
            *slot = i;
            rest /= n;
        }
        (scenario, at)
    }

    /// Runs run `run`, returning its row; `None` when `stop` was raised
    /// before it finished (Ctrl-C). `parallel`: the step may use every
    /// thread of the rayon pool it runs in (the same row either way).
    #[must_use]
    pub fn run(&self, run: u64, stop: &AtomicBool, parallel: bool) -> Option<Vec<String>> {
        let (s, at) = self.point(run);
        let source = &self.sources[s];
        let mut row = vec![run.to_string(), self.runs().to_string(), self.id.clone()];
        if self.named {
            row.push(source.label.clone());
        }
        row.extend(source.axes.iter().zip(&at).map(|(a, &i)| a.cell(i)));
        match self.metrics_at(s, &at, stop, parallel) {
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

    /// Scenario `s` at the point `at`: its parameters with the axes' values
    /// set. Its files go by their names alone, so that an error reads the
    /// same wherever the study runs.
    ///
    /// # Errors
    /// A combination of values that is not a valid scenario (d1 under d0, say).
    pub fn scenario_at(&self, s: usize, at: &[usize]) -> Result<Scenario, PointError> {
        let source = &self.sources[s];
        let settings: Vec<(&Key, &Value)> = source
            .axes
            .iter()
            .zip(at)
            .map(|(a, &i)| (&a.key, &a.values[i]))
            .collect();
        let mut config = settings::configure(&source.base, &settings)?;
        scenario::read_script(&mut config, &source.scenario.path)?;
        let bitmap_path = PathBuf::from(file_name(&source.scenario.bitmap_path));
        let (w, h, rgba) = &source.bitmap;
        let world = scenario::world_from_image(*w, *h, rgba, &config).map_err(|source| {
            PointError::World {
                path: bitmap_path.clone(),
                source,
            }
        })?;
        Ok(Scenario {
            path: PathBuf::from(&source.label),
            config,
            world,
            bitmap_path,
        })
    }

    fn metrics_at(
        &self,
        s: usize,
        at: &[usize],
        stop: &AtomicBool,
        parallel: bool,
    ) -> Result<Option<Vec<String>>, PointError> {
        let scenario = self.scenario_at(s, at)?;
        let mut sim = scenario.simulation()?;
        sim.set_parallel(parallel);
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

impl Source {
    /// Loads the scenario at `path` and resolves the study's axes in it.
    fn load(
        path: &Path,
        label: String,
        params: &[String],
        seeds: Option<u64>,
        steps: Option<u64>,
    ) -> Result<Self, StudyError> {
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
        let bitmap = scenario::read_bitmap(&scenario.bitmap_path)?;
        Ok(Self {
            scenario,
            label,
            base,
            bitmap,
            axes,
        })
    }
}

/// The last part of `path`, or all of it when it has none.
fn file_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// The fingerprint of a study (see [`Study::id`]). A sweep of one scenario
/// hashes as it always has, so its tables resume across this change.
fn study_id(sources: &[Source], named: bool, steps: Option<u64>) -> Result<String, StudyError> {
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
    for (k, s) in sources.iter().enumerate() {
        if k > 0 {
            h.write(b"\0next\0");
        }
        if named {
            h.write(b"scenario\0");
            h.write(s.label.as_bytes());
            h.write(b"\0");
        }
        let sc = &s.scenario;
        // A bare bitmap is its own scenario.
        let own = if sc.path == sc.bitmap_path {
            Limit::BitmapFileBytes
        } else {
            Limit::ScenarioFileBytes
        };
        h.write(&read(&sc.path, own)?);
        h.write(b"\0");
        h.write(&read(&sc.bitmap_path, Limit::BitmapFileBytes)?);
    }
    for s in sources {
        for a in &s.axes {
            h.write(b"\0axis\0");
            h.write(a.key.name().as_bytes());
            for i in 0..a.values.len() {
                h.write(b"\0");
                h.write(a.cell(i).as_bytes());
            }
        }
    }
    h.write(b"\0steps\0");
    h.write(steps.map(|s| s.to_string()).unwrap_or_default().as_bytes());
    Ok(format!("{:016x}", h.finish()))
}
