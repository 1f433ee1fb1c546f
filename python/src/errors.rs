//! The package's exceptions — one base, `formica.FormicaError`, and one kind
//! per refusal — and the core's errors turned into them, in the core's own
//! words. Every fault a user can cause arrives in Python as one of these;
//! none as a panic.

use formica_core::scenario::ScenarioError as CoreScenarioError;
use formica_core::session::SessionError;
use formica_core::share::ShareError;
use formica_headless::settings::SettingError as CoreSettingError;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

pyo3::create_exception!(
    formica,
    FormicaError,
    PyException,
    "Base of every error Formica raises."
);
pyo3::create_exception!(
    formica,
    ScenarioError,
    FormicaError,
    "A scenario that does not load: a .toml file, TOML text or a bitmap. \
     `file`, `line` and `key` say where, when known; `message` what is wrong."
);
pyo3::create_exception!(
    formica,
    SettingError,
    FormicaError,
    "A parameter refused: an unknown dotted key, or a value the key cannot \
     hold or that does not fit the other parameters. `key` names it."
);
pyo3::create_exception!(
    formica,
    LinkError,
    FormicaError,
    "A share link that does not decode, or that makes no run."
);
pyo3::create_exception!(
    formica,
    LawError,
    FormicaError,
    "The control law failed at a step (a script's error or its operations \
     limit). `step` and `robot` say where; the run stops there."
);
pyo3::create_exception!(
    formica,
    LimitError,
    FormicaError,
    "More than a bound allows: steps, robots, pairs, runs of a sweep."
);
pyo3::create_exception!(
    formica,
    EditError,
    FormicaError,
    "A paint or a drive that leaves no valid world (removing the leader, a \
     robot in a wall), or a brush not known. Nothing changes."
);
pyo3::create_exception!(
    formica,
    SweepError,
    FormicaError,
    "A sweep that cannot run: its scenario, a parameter's values, its size."
);

/// Sets `attrs` on the exception `err` carries, so `except` clauses can
/// read the key or the file rather than parse the message.
fn with_attrs(py: Python<'_>, err: PyErr, attrs: &[(&str, Option<Py<PyAny>>)]) -> PyErr {
    let value = err.value(py);
    for (name, attr) in attrs {
        // An attribute that cannot be set leaves the message, which says it all.
        let _ = match attr {
            Some(v) => value.setattr(*name, v),
            None => value.setattr(*name, py.None()),
        };
    }
    err
}

fn py_str(py: Python<'_>, s: &str) -> Option<Py<PyAny>> {
    s.into_pyobject(py).ok().map(|s| s.into_any().unbind())
}

/// A scenario file's, a TOML text's or a bitmap's refusal.
pub fn scenario(py: Python<'_>, e: &CoreScenarioError) -> PyErr {
    let line = e
        .line
        .and_then(|l| l.into_pyobject(py).ok())
        .map(|l| l.into_any().unbind());
    with_attrs(
        py,
        ScenarioError::new_err(e.to_string()),
        &[
            ("file", py_str(py, &e.file.display().to_string())),
            ("line", line),
            ("key", e.key.as_deref().and_then(|k| py_str(py, k))),
            ("message", py_str(py, &e.message)),
        ],
    )
}

/// A scenario refused in words of its own (a world that does not build).
pub fn scenario_text(py: Python<'_>, why: &str) -> PyErr {
    with_attrs(
        py,
        ScenarioError::new_err(why.to_owned()),
        &[
            ("file", None),
            ("line", None),
            ("key", None),
            ("message", py_str(py, why)),
        ],
    )
}

/// A setting refused; `key` is the dotted key as given.
pub fn setting(py: Python<'_>, key: Option<&str>, e: &CoreSettingError) -> PyErr {
    let message = match key {
        Some(k) => format!("{k}: {e}"),
        None => e.to_string(),
    };
    with_attrs(
        py,
        SettingError::new_err(message),
        &[("key", key.and_then(|k| py_str(py, k)))],
    )
}

/// A setting refused for a reason of this package's (a value of a type no
/// key holds).
pub fn setting_text(py: Python<'_>, key: &str, why: &str) -> PyErr {
    with_attrs(
        py,
        SettingError::new_err(format!("{key}: {why}")),
        &[("key", py_str(py, key))],
    )
}

/// A link that does not decode.
pub fn link(e: &ShareError) -> PyErr {
    LinkError::new_err(format!("the link: {e}"))
}

/// A session's refusal: a link's run that does not start, a paint that
/// leaves no world, a parameter change that does not apply.
pub fn session(e: &SessionError) -> PyErr {
    match e {
        SessionError::Limit(l) => LimitError::new_err(l.to_string()),
        SessionError::Config(c) => SettingError::new_err(format!("{}: {}", c.key, c.message)),
        _ => EditError::new_err(e.to_string()),
    }
}

/// The control law's failure at `step`.
pub fn law(py: Python<'_>, step: u64, robot: usize, why: &str) -> PyErr {
    let num = |n: u64| n.into_pyobject(py).ok().map(|n| n.into_any().unbind());
    with_attrs(
        py,
        LawError::new_err(format!("step {step}: {why}")),
        &[("step", num(step)), ("robot", num(robot as u64))],
    )
}

/// Registers the exceptions on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("FormicaError", py.get_type::<FormicaError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("SettingError", py.get_type::<SettingError>())?;
    m.add("LinkError", py.get_type::<LinkError>())?;
    m.add("LawError", py.get_type::<LawError>())?;
    m.add("LimitError", py.get_type::<LimitError>())?;
    m.add("EditError", py.get_type::<EditError>())?;
    m.add("SweepError", py.get_type::<SweepError>())?;
    Ok(())
}
