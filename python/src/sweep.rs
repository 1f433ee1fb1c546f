//! `formica.sweep_csv`: a scenario over a grid of parameters and seeds, run
//! by the harness's own study on every core with the GIL released, its
//! table written by the same writer as `formica sweep`'s — so the text is
//! the command's, byte for byte. Ctrl-C stops the runs between two steps.

use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use formica_headless::sweep::exec::{self, ExecError};
use formica_headless::sweep::study::Study;
use formica_headless::sweep::table::TableWriter;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyString};

use crate::errors::{self, SweepError};

/// The table's bytes, written by the worker thread and read back here.
#[derive(Clone, Default)]
struct Buffer(Arc<Mutex<Vec<u8>>>);

impl Write for Buffer {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.0
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .extend_from_slice(bytes);
        Ok(bytes.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// One value of an axis as `--param` writes it: `true`/`false`, a number
/// as Python prints it (the shortest text that reads back to the same
/// float), a word as it is.
fn cell(value: &Bound<'_, PyAny>) -> PyResult<String> {
    if value.is_instance_of::<PyBool>() {
        return Ok(if value.extract::<bool>()? {
            "true"
        } else {
            "false"
        }
        .into());
    }
    let text = value.str()?.to_cow()?.into_owned();
    // numpy's bool prints as Python's.
    Ok(match text.as_str() {
        "True" => "true".into(),
        "False" => "false".into(),
        _ => text,
    })
}

/// `params` as `KEY=SPEC` strings: a string value is a spec as the command
/// line takes it (`0.5:2.5:5`, `1:100:5:log`, `v1,v3`); any other iterable
/// lists the values.
fn specs(params: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<String>> {
    let Some(params) = params else {
        return Ok(Vec::new());
    };
    let mut out = Vec::with_capacity(params.len());
    for (key, values) in params.iter() {
        let key = crate::settings::dotted(&key.extract::<String>()?);
        let spec = if values.is_instance_of::<PyString>() {
            values.extract::<String>()?
        } else {
            let Ok(iter) = values.try_iter() else {
                return Err(SweepError::new_err(format!(
                    "params[{key:?}]: expected a list of values or a spec such as \"0.5:2.5:5\""
                )));
            };
            let cells = iter.map(|v| cell(&v?)).collect::<PyResult<Vec<String>>>()?;
            if cells.is_empty() {
                return Err(SweepError::new_err(format!("params[{key:?}]: no values")));
            }
            cells.join(",")
        };
        out.push(format!("{key}={spec}"));
    }
    Ok(out)
}

/// Runs a sweep and returns its table as CSV text, exactly as ``formica
/// sweep`` writes it: one row a run, the first parameter varying slowest
/// and the seeds fastest; a run that fails says why in its ``error`` column.
///
/// ``params`` maps dotted keys to a list of values or to a spec string of
/// the command line (``"0.5:2.5:5"``, ``"1:100:5:log"``). ``seeds`` runs each
/// point with the scenario's seed and the ``seeds − 1`` after it; ``steps``
/// overrides each run's length; ``jobs`` runs at once (default: every core).
#[pyfunction]
#[pyo3(signature = (scenario, params = None, *, seeds = None, steps = None, jobs = None))]
#[expect(
    clippy::needless_pass_by_value,
    reason = "PyO3 hands arguments over by value"
)]
pub fn sweep_csv(
    py: Python<'_>,
    scenario: PathBuf,
    params: Option<&Bound<'_, PyDict>>,
    seeds: Option<u64>,
    steps: Option<u64>,
    jobs: Option<usize>,
) -> PyResult<String> {
    let specs = specs(params)?;
    let study = Study::new(&scenario, &specs, seeds, steps)
        .map_err(|e| SweepError::new_err(e.to_string()))?;
    let jobs = match jobs {
        Some(0) => return Err(SweepError::new_err("jobs: at least 1")),
        Some(j) => j,
        None => std::thread::available_parallelism().map_or(1, std::num::NonZero::get),
    };
    let todo: Vec<u64> = (0..study.runs()).collect();
    let header = study.header();
    let buffer = Buffer::default();
    let stop = AtomicBool::new(false);
    let finished = std::thread::scope(|scope| {
        let out = buffer.clone();
        let (study, todo, stop) = (&study, &todo, &stop);
        let worker = scope.spawn(move || -> Result<exec::Finished, ExecError> {
            let mut table = TableWriter::new(Box::new(out), &header)?;
            exec::execute(study, todo, (jobs, 1), &mut table, stop)
        });
        loop {
            if worker.is_finished() {
                return worker
                    .join()
                    .map_err(|_| errors::FormicaError::new_err("a sweep's worker failed"));
            }
            py.detach(|| std::thread::sleep(Duration::from_millis(20)));
            if let Err(interrupt) = py.check_signals() {
                // The runs stop at their next step; the interrupt is raised.
                stop.store(true, Ordering::SeqCst);
                let _ = worker.join();
                return Err(interrupt);
            }
        }
    })?;
    finished.map_err(|e| SweepError::new_err(e.to_string()))?;
    let bytes = std::mem::take(&mut *buffer.0.lock().unwrap_or_else(PoisonError::into_inner));
    String::from_utf8(bytes).map_err(|_| SweepError::new_err("the table is not UTF-8 text"))
}
