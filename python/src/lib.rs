//! `formica._formica`, the native half of the `formica` Python package: the
//! core and the harness behind `Simulation`, `run`, `sweep_csv` and the
//! environments' batch of worlds, `Worlds`, with their errors as Python
//! exceptions. The
//! package's Python half (`python/formica/`) re-exports them, turns a
//! sweep's table into a DataFrame and holds the learning environments.

mod arrays;
mod errors;
mod load;
mod settings;
mod simulation;
mod sweep;
mod worlds;

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Runs a scenario to its end (its ``steps``) and returns its metrics: the
/// dict ``formica run SCENARIO --json`` writes, bit for bit. ``scenario`` is
/// anything ``Simulation`` takes; ``sets`` are dotted scenario keys (or
/// with ``__`` for the dots), as ``formica run --set``. A run that a bound
/// stops early returns its metrics with ``halted`` saying why; a control
/// law that fails raises ``LawError``.
#[pyfunction]
#[pyo3(signature = (scenario, *, base = None, **sets))]
fn run<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    base: Option<PathBuf>,
    sets: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut sim = simulation::Simulation::new(py, scenario, base, false, sets)?;
    let steps = sim.run_length();
    sim.run_to(py, steps)?;
    sim.metrics(py)
}

/// The native module.
#[pymodule]
mod _formica {
    use pyo3::prelude::*;

    #[pymodule_export]
    use super::run;
    #[pymodule_export]
    use super::simulation::Simulation;
    #[pymodule_export]
    use super::sweep::sweep_csv;
    #[pymodule_export]
    use super::worlds::Worlds;

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        super::errors::register(m)?;
        m.add("__version__", env!("CARGO_PKG_VERSION"))?;
        m.add("MAX_STEPS", formica_core::limits::MAX_STEPS)?;
        Ok(())
    }
}
