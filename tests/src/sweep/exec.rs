//! Running a study's runs on every core: J workers on a rayon pool take runs
//! in order from a shared counter (each run stepping on a pool of its
//! worker's own when it has more than one thread), and this thread writes
//! their rows in run order as they come in, whatever J is. Ctrl-C (or SIGTERM) stops the
//! workers between two steps; the rows finished by then are written.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Arc, OnceLock};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::study::Study;
use super::table::{TableError, TableWriter};

/// Why a study's runs cannot be carried out.
#[derive(Debug, thiserror::Error)]
pub enum ExecError {
    /// The Ctrl-C handler cannot be installed (shared: it is tried once a process).
    #[error("cannot watch for Ctrl-C: {0}")]
    Signal(#[source] Arc<ctrlc::Error>),
    /// The worker threads cannot start.
    #[error("cannot start {jobs} threads: {source}")]
    Threads {
        /// Threads asked for.
        jobs: usize,
        /// rayon's words.
        source: rayon::ThreadPoolBuildError,
    },
    /// A row cannot be written.
    #[error(transparent)]
    Table(#[from] TableError),
}

/// Raised by the first Ctrl-C or SIGTERM; a second one ends the process at once.
static STOP: AtomicBool = AtomicBool::new(false);

/// The flag the runs watch, with the signal handler installed (once per process).
///
/// # Errors
/// The handler cannot be installed.
pub fn stop_flag() -> Result<&'static AtomicBool, ExecError> {
    static INSTALLED: OnceLock<Result<(), Arc<ctrlc::Error>>> = OnceLock::new();
    INSTALLED
        .get_or_init(|| {
            ctrlc::set_handler(|| {
                if STOP.swap(true, Ordering::SeqCst) {
                    std::process::exit(130);
                }
            })
            .map_err(Arc::new)
        })
        .clone()
        .map_err(ExecError::Signal)?;
    Ok(&STOP)
}

/// How a set of runs ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Finished {
    /// Rows computed and written.
    pub written: usize,
    /// Whether a stop cut the runs short (some of them were not written).
    pub interrupted: bool,
}

/// Runs `todo` (run numbers, ascending) of `study`, `jobs` at a time each
/// on `threads` threads, and writes their rows to `out` in that order: a
/// row as soon as every row before it is. After a stop, the rows that
/// finished are written, in order, with gaps where runs did not finish.
///
/// # Errors
/// A thread pool cannot start, or the table cannot be written.
pub fn execute(
    study: &Study,
    todo: &[u64],
    (jobs, threads): (usize, usize),
    out: &mut TableWriter,
    stop: &AtomicBool,
) -> Result<Finished, ExecError> {
    // More threads than runs would only wait.
    let jobs = jobs.clamp(1, todo.len().max(1));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .thread_name(|i| format!("sweep-{i}"))
        .build()
        .map_err(|source| ExecError::Threads { jobs, source })?;
    // A pool of its own for each worker whose runs step on several threads.
    let steppers = (0..jobs)
        .map(|w| {
            (threads > 1)
                .then(|| {
                    rayon::ThreadPoolBuilder::new()
                        .num_threads(threads)
                        .thread_name(move |i| format!("sweep-{w}-step-{i}"))
                        .build()
                        .map_err(|source| ExecError::Threads {
                            jobs: threads,
                            source,
                        })
                })
                .transpose()
        })
        .collect::<Result<Vec<_>, _>>()?;
    let progress = progress_bar(todo.len() as u64);
    let next = AtomicUsize::new(0);
    let mut done: BTreeMap<u64, Vec<String>> = BTreeMap::new();
    let mut written = 0;
    let mut cursor = 0; // position in `todo` of the next row to write
    let mut write_ready = |done: &mut BTreeMap<u64, Vec<String>>, all: bool| {
        while let Some(&run) = todo.get(cursor) {
            match done.remove(&run) {
                Some(row) => {
                    out.row(&row)?;
                    written += 1;
                }
                None if all => {}
                None => break,
            }
            cursor += 1;
        }
        Ok::<(), TableError>(())
    };
    let (tx, rx) = mpsc::channel::<(u64, Vec<String>)>();
    let mut failure = None;
    pool.in_place_scope(|scope| {
        for stepper in &steppers {
            let tx = tx.clone();
            let next = &next;
            scope.spawn(move |_| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(&run) = todo.get(k) else { break };
                if stop.load(Ordering::Relaxed) {
                    break;
                }
                let row = match stepper {
                    Some(pool) => pool.install(|| study.run(run, stop, true)),
                    None => study.run(run, stop, false),
                };
                match row {
                    Some(row) => {
                        if tx.send((run, row)).is_err() {
                            break;
                        }
                    }
                    None => break,
                }
            });
        }
        drop(tx);
        for (run, row) in rx {
            progress.inc(1);
            done.insert(run, row);
            if failure.is_none() {
                if let Err(e) = write_ready(&mut done, false) {
                    // The workers stop at their next step; nothing more is written.
                    stop.store(true, Ordering::SeqCst);
                    failure = Some(e);
                }
            }
        }
    });
    progress.finish_and_clear();
    if let Some(e) = failure {
        return Err(e.into());
    }
    write_ready(&mut done, true)?;
    Ok(Finished {
        written,
        // A stop that came after the last run finished cut nothing short.
        interrupted: written < todo.len(),
    })
}

/// A progress bar with an ETA on stderr; indicatif draws nothing when stderr
/// is not a terminal, so a piped or scheduled sweep is quiet.
fn progress_bar(len: u64) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(
        "{elapsed_precise} [{wide_bar}] {pos}/{len} runs, {rate}, ETA {eta}",
    ) {
        let style = style.with_key(
            "rate",
            |state: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                let _ = write!(w, "{:.1} runs/s", state.per_sec());
            },
        );
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}
