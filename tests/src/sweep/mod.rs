//! `formica sweep`: a scenario run over a grid of parameters and seeds on
//! every core, one CSV row per run; `--shard` for spreading a study over a
//! scheduler, `merge` to join its pieces, `plot` to see it as a heat map.

pub mod axis;
pub mod exec;
pub mod plot;
pub mod resume;
pub mod slurm;
pub mod study;
pub mod table;

use std::path::PathBuf;

use clap::{Args, Subcommand};

use crate::output::OutputError;
use exec::ExecError;
use plot::PlotError;
use resume::ResumeError;
use slurm::SlurmError;
use study::{Study, StudyError};
use table::{RowError, Table, TableError, TableWriter};

/// Why `formica sweep` (or its `merge` or `plot`) stops before its table.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// No scenario named.
    #[error("name a SCENARIO to sweep (or `formica sweep merge|plot …`)")]
    NoScenario,
    /// The study cannot be set up.
    #[error(transparent)]
    Study(#[from] StudyError),
    /// An output refused or not written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The Slurm scripts cannot be written.
    #[error(transparent)]
    Slurm(#[from] SlurmError),
    /// A `--shard` that is not `K/N`.
    #[error("--shard {0}: expected K/N with K from 0 to N−1, e.g. 0/4")]
    Shard(String),
    /// `--jobs 0`.
    #[error("--jobs 0: at least one run at a time")]
    NoJobs,
    /// `--threads 0`.
    #[error("--threads 0: a run steps on at least one thread")]
    NoThreads,
    /// The table to resume is not this study's, or does not read.
    #[error(transparent)]
    Resume(#[from] ResumeError),
    /// The runs cannot be carried out.
    #[error(transparent)]
    Exec(#[from] ExecError),
    /// A table does not read or write.
    #[error(transparent)]
    Table(#[from] TableError),
    /// A shard of another study's columns.
    #[error("{}: its columns differ from {}'s: not the same study", .path.display(), .first.display())]
    OtherColumns {
        /// The shard.
        path: PathBuf,
        /// The first shard, whose columns it differs from.
        first: PathBuf,
    },
    /// A shard's row that does not fit the others.
    #[error("{}: {fault}", .path.display())]
    MergeRow {
        /// The shard.
        path: PathBuf,
        /// What is wrong with the row.
        #[source]
        fault: RowError,
    },
    /// `merge` with no tables.
    #[error("name the tables to merge")]
    NoTables,
    /// The heat map cannot be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// `formica sweep` options and its two helpers.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SweepCommand {
    /// `merge` or `plot`; without one, run a sweep.
    #[command(subcommand)]
    pub helper: Option<SweepHelper>,
    /// The sweep to run.
    #[command(flatten)]
    pub run: SweepArgs,
}

/// What else `formica sweep` does.
#[derive(Debug, Subcommand)]
pub enum SweepHelper {
    /// Join the tables of a study's shards into one, saying which runs are missing.
    Merge(MergeArgs),
    /// Draw a heat map of a metric over two parameters.
    Plot(plot::PlotArgs),
}

/// `formica sweep SCENARIO` options.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Scenario file: .toml, .png or .bmp.
    pub scenario: Option<PathBuf>,
    /// A parameter and its values: KEY=A:B:COUNT (a range, both ends
    /// included), KEY=A:B:COUNT:log, or KEY=a,b,c. KEY is a scenario key in
    /// dotted form (potential.leader.xi, tracking.mode, leader.speed,
    /// goal.center.0). The grid is the product of every --param; the first
    /// varies slowest.
    #[arg(long = "param", value_name = "KEY=SPEC")]
    pub params: Vec<String>,
    /// How the study runs: seeds, steps, threads, shards, its table.
    #[command(flatten)]
    pub study: StudyArgs,
}

/// The options of every study, `formica sweep`'s and `formica arena`'s:
/// its seeds and steps, and how and where its runs are carried out.
#[derive(Debug, Args)]
pub struct StudyArgs {
    /// Seeds per point: each scenario's seed and the N−1 after it (the
    /// fastest-varying axis). A sweep may instead vary `seed` with --param.
    #[arg(long, value_name = "N")]
    pub seeds: Option<u64>,
    /// Steps each run takes (default: each point's `steps`).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Runs at once (default: every core, or the cores over --threads).
    #[arg(long, value_name = "J")]
    pub jobs: Option<usize>,
    /// Threads each run steps on (default 1: the runs share the cores, a
    /// core each). Every count gives the same rows.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// The table (CSV) to write (default: standard output).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Only the K-th of N slices of the grid (runs K, K+N, K+2N, …; K from 0).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Keep the rows already in --out and run only the others.
    #[arg(long, requires = "out")]
    pub resume: bool,
    /// Write a Slurm job array for this study into DIR (one shard a task,
    /// then a merge) instead of running it.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["shard", "resume", "out"])]
    pub slurm: Option<PathBuf>,
    /// Tasks of the --slurm job array (default: 16, or fewer for a small study).
    #[arg(long, value_name = "N", requires = "slurm")]
    pub tasks: Option<u64>,
}

/// `formica sweep merge` options.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shards' tables.
    #[arg(required = true)]
    pub tables: Vec<PathBuf>,
    /// The joined table.
    #[arg(long)]
    pub out: PathBuf,
}

/// What a command ended with: its message, and whether it is complete
/// (a merge with runs missing, or an interrupted sweep, is not).
#[derive(Debug, PartialEq, Eq)]
pub struct Outcome {
    /// For the terminal.
    pub message: String,
    /// How complete the table is.
    pub status: Status,
}

/// How complete a command's table is: each its own exit status, so a
/// script or a scheduler can tell them apart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Every run asked for is in the table.
    Done,
    /// A merge whose shards lack some runs (named in the message).
    RowsMissing,
    /// A sweep stopped by Ctrl-C or SIGTERM, the rows finished kept.
    Interrupted,
}

impl Status {
    /// The exit status: 0 done, 1 rows missing after a merge, 130 interrupted
    /// (128 + SIGINT, as a shell reports a process Ctrl-C stopped).
    #[must_use]
    pub fn exit_code(self) -> u8 {
        match self {
            Self::Done => 0,
            Self::RowsMissing => 1,
            Self::Interrupted => 130,
        }
    }
}

/// Runs `formica sweep …`.
///
/// # Errors
/// A [`SweepError`] naming what is wrong; its words fit one line.
pub fn command(cmd: &SweepCommand) -> Result<Outcome, SweepError> {
    match &cmd.helper {
        Some(SweepHelper::Merge(args)) => merge(args),
        Some(SweepHelper::Plot(args)) => Ok(plot::plot(args).map(|message| Outcome {
            message,
            status: Status::Done,
        })?),
        None => sweep(&cmd.run),
    }
}

/// `K/N` → (K, N), with 0 ≤ K < N.
fn parse_shard(text: &str) -> Result<(u64, u64), SweepError> {
    let bad = || SweepError::Shard(text.to_owned());
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let k: u64 = k.trim().parse().map_err(|_| bad())?;
    let n: u64 = n.trim().parse().map_err(|_| bad())?;
    if n == 0 || k >= n {
        return Err(bad());
    }
    Ok((k, n))
}

/// Runs a sweep, or writes its Slurm job array.
///
/// # Errors
/// A [`SweepError`] naming what is wrong.
pub fn sweep(args: &SweepArgs) -> Result<Outcome, SweepError> {
    let Some(scenario) = &args.scenario else {
        return Err(SweepError::NoScenario);
    };
    let how = &args.study;
    let study = Study::new(scenario, &args.params, how.seeds, how.steps)?;
    refuse_clashes(&study, how, &[])?;
    if let Some(dir) = &how.slurm {
        let mut command = vec!["sweep".to_owned(), slurm::absolute(scenario)?];
        for p in &args.params {
            command.extend(["--param".to_owned(), p.clone()]);
        }
        let job = slurm::Job::new("sweep", command, how);
        return Ok(Outcome {
            message: slurm::write(&study, &job, dir)?,
            status: Status::Done,
        });
    }
    run(&study, how)
}

/// Refuses a table (or `others`, each with its flag) on one of the study's
/// inputs, or two outputs on one file. A resumed table is read and written
/// on purpose; the scenarios never.
///
/// # Errors
/// The clash, naming the flag.
pub fn refuse_clashes(
    study: &Study,
    how: &StudyArgs,
    others: &[(&str, &std::path::Path)],
) -> Result<(), OutputError> {
    let mut outputs: Vec<(&str, &std::path::Path)> = how
        .out
        .as_deref()
        .map(|out| ("--out", out))
        .into_iter()
        .collect();
    outputs.extend_from_slice(others);
    crate::output::refuse_clashes(&study.inputs(), &outputs)
}

/// Carries out `study`'s runs as `how` says — its shard, on its threads,
/// into its table, resuming it — and says how it went.
///
/// # Errors
/// A [`SweepError`] naming what is wrong.
pub fn run(study: &Study, how: &StudyArgs) -> Result<Outcome, SweepError> {
    let (k, n) = how.shard.as_deref().map_or(Ok((0, 1)), parse_shard)?;
    let order: Vec<u64> = (k..study.runs())
        .step_by(usize::try_from(n).unwrap_or(usize::MAX))
        .collect();
    let threads = match how.threads {
        Some(0) => return Err(SweepError::NoThreads),
        t => t.unwrap_or(1),
    };
    let jobs = match how.jobs {
        Some(0) => return Err(SweepError::NoJobs),
        Some(j) => j,
        None => (std::thread::available_parallelism().map_or(1, std::num::NonZero::get) / threads)
            .max(1),
    };
    let existing = match (&how.out, how.resume) {
        (Some(path), true) => resume::existing(study, path)?,
        _ => None,
    };
    // Rows of other shards in a resumed table stay in it, untouched.
    let have = existing.as_ref().map_or(0, |t| {
        order.iter().filter(|r| t.rows.contains_key(r)).count()
    });
    let todo: Vec<u64> = order
        .iter()
        .copied()
        .filter(|r| existing.as_ref().is_none_or(|t| !t.rows.contains_key(r)))
        .collect();
    let stop = exec::stop_flag()?;
    let started = std::time::Instant::now();
    let mut out = match (&how.out, &existing) {
        (None, _) => TableWriter::new(Box::new(std::io::stdout()), &study.header())?,
        (Some(path), Some(_)) => resume::appending(path)?,
        (Some(path), None) => {
            let file = std::fs::File::create(path).map_err(|e| OutputError::write(path, e))?;
            TableWriter::new(Box::new(std::io::BufWriter::new(file)), &study.header())?
        }
    };
    let finished = exec::execute(study, &todo, (jobs, threads), &mut out, stop)?;
    drop(out);
    let written_to = how
        .out
        .as_ref()
        .map_or_else(|| "standard output".to_owned(), |p| p.display().to_string());
    if let (Some(path), Some(_)) = (&how.out, &existing) {
        if finished.written > 0 {
            resume::sort(path)?;
        }
    }
    let secs = started.elapsed().as_secs_f64();
    #[expect(
        clippy::cast_precision_loss,
        reason = "a count of runs, far below 2^52"
    )]
    let rate = finished.written as f64 / secs.max(1e-9);
    let shard = how
        .shard
        .as_ref()
        .map_or_else(String::new, |s| format!(" (shard {s})"));
    let rows = have + finished.written;
    if finished.interrupted {
        let next = if how.out.is_some() {
            "the same command with --resume runs the rest"
        } else {
            "with --out FILE, --resume could run the rest"
        };
        return Ok(Outcome {
            message: format!(
                "interrupted: {rows} of {} rows{shard} are in {written_to}; {next}",
                order.len()
            ),
            status: Status::Interrupted,
        });
    }
    Ok(Outcome {
        message: format!(
            "{} runs{shard} in {secs:.1} s ({rate:.2} runs/s, {} at a time), {rows} rows in {written_to}; study {}",
            finished.written,
            jobs.clamp(1, todo.len().max(1)),
            study.id()
        ),
        status: Status::Done,
    })
}

/// Joins shard tables.
///
/// # Errors
/// A table that cannot be read, or tables of different studies.
pub fn merge(args: &MergeArgs) -> Result<Outcome, SweepError> {
    let inputs: Vec<&std::path::Path> = args.tables.iter().map(PathBuf::as_path).collect();
    crate::output::refuse_clashes(&inputs, &[("--out", &args.out)])?;
    let mut joined: Option<Table> = None;
    for path in &args.tables {
        let table = Table::read(path)?;
        match &mut joined {
            None => joined = Some(table),
            Some(j) => {
                if j.header != table.header {
                    return Err(SweepError::OtherColumns {
                        path: path.clone(),
                        first: args.tables[0].clone(),
                    });
                }
                for row in table.rows.into_values() {
                    j.insert(row).map_err(|fault| SweepError::MergeRow {
                        path: path.clone(),
                        fault,
                    })?;
                }
            }
        }
    }
    let Some(joined) = joined else {
        return Err(SweepError::NoTables);
    };
    let whole = crate::output::Output::create(&args.out)?;
    let mut out = TableWriter::new(
        Box::new(std::io::BufWriter::new(whole.handle()?)),
        &joined.header,
    )?;
    for row in joined.rows.values() {
        out.row(row)?;
    }
    drop(out);
    whole.commit()?;
    let Some(runs) = joined.runs else {
        return Ok(Outcome {
            message: format!(
                "no rows in the tables: {} holds only the header",
                args.out.display()
            ),
            status: Status::RowsMissing,
        });
    };
    let (missing, which) = table::missing_runs(runs, &joined.rows);
    let study = joined.study.as_deref().unwrap_or_default();
    if missing > 0 {
        return Ok(Outcome {
            message: format!(
                "{} of {runs} runs of study {study} in {}; missing {missing}: {which}",
                joined.rows.len(),
                args.out.display()
            ),
            status: Status::RowsMissing,
        });
    }
    Ok(Outcome {
        message: format!("all {runs} runs of study {study} in {}", args.out.display()),
        status: Status::Done,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_count_from_zero_below_n() {
        assert_eq!(parse_shard("0/4").ok(), Some((0, 4)));
        assert_eq!(parse_shard("3/4").ok(), Some((3, 4)));
        for bad in ["4/4", "1/0", "x/2", "2", "-1/3"] {
            assert!(
                parse_shard(bad).is_err_and(|e| e.to_string().contains("K from 0 to N−1")),
                "{bad}"
            );
        }
    }
}
