//! Parameters set and read from Python by the dotted keys of `formica run
//! --set` (`potential.leader.xi`), through the harness's own resolver, so a
//! key Python refuses is a key the command line refuses, in the same words.
//! A keyword argument may spell the dots as double underscores
//! (`potential__leader__xi=2.5`), since Python names cannot hold dots.

use formica_core::config::Config;
use formica_headless::settings::{self, Key};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};
use serde_json::Value;

use crate::errors;

/// A keyword's name as the dotted key it stands for.
#[must_use]
pub fn dotted(name: &str) -> String {
    name.replace("__", ".")
}

/// `value` as a value of `key`: a string is read as `--set` reads its text,
/// a float exactly, an integer or a bool as written, and a list or a dict
/// as the JSON it is.
fn value_of(py: Python<'_>, key: &Key, value: &Bound<'_, PyAny>) -> PyResult<Value> {
    let refused = |e: settings::SettingError| errors::setting(py, Some(key.name()), &e);
    if value.is_instance_of::<PyBool>() {
        let b: bool = value.extract()?;
        return key.parse(if b { "true" } else { "false" }).map_err(refused);
    }
    if value.is_instance_of::<PyInt>() {
        // Text, so a seed past 2^53 keeps every digit.
        return key.parse(&value.str()?.to_cow()?).map_err(refused);
    }
    if value.is_instance_of::<PyFloat>() {
        return key.from_f64(value.extract::<f64>()?).map_err(refused);
    }
    if value.is_instance_of::<PyString>() {
        return key.parse(&value.extract::<String>()?).map_err(refused);
    }
    // numpy scalars and the like: a number if it is one.
    if let Ok(x) = value.extract::<f64>() {
        return key.from_f64(x).map_err(refused);
    }
    pythonize::depythonize::<Value>(value).map_err(|e| {
        errors::setting_text(
            py,
            key.name(),
            &format!("cannot be set to a {}: {e}", type_name(value)),
        )
    })
}

fn type_name(value: &Bound<'_, PyAny>) -> String {
    value
        .get_type()
        .name()
        .map_or_else(|_| "value".into(), |n| n.to_string())
}

/// `config` with every `(dotted key, value)` set, checked as a scenario
/// file is: each key known, each value of its key's type, the whole in
/// its domain.
///
/// # Errors
/// `formica.SettingError` naming the first key refused.
pub fn apply(
    py: Python<'_>,
    config: &Config,
    sets: &[(String, Bound<'_, PyAny>)],
) -> PyResult<Config> {
    let base = settings::parameters(config).map_err(|e| errors::setting(py, None, &e))?;
    let mut pairs = Vec::with_capacity(sets.len());
    for (name, value) in sets {
        let key = Key::resolve(&base, name).map_err(|e| errors::setting(py, Some(name), &e))?;
        let value = value_of(py, &key, value)?;
        pairs.push((key, value));
    }
    let refs: Vec<(&Key, &Value)> = pairs.iter().map(|(k, v)| (k, v)).collect();
    // A value that fits its key but not the others (d1 below d0) is named
    // by the key the check names.
    settings::configure(&base, &refs).map_err(|e| errors::setting(py, None, &e))
}

/// The keyword arguments as `(dotted key, value)` pairs, in their order.
///
/// # Errors
/// A keyword that is not a string (never from Python's own `**`).
pub fn from_kwargs<'py>(
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Vec<(String, Bound<'py, PyAny>)>> {
    let Some(kwargs) = kwargs else {
        return Ok(Vec::new());
    };
    kwargs
        .iter()
        .map(|(k, v)| Ok((dotted(&k.extract::<String>()?), v)))
        .collect()
}

/// The value at a dotted key of `config`, as Python has it.
///
/// # Errors
/// An unknown key.
pub fn get<'py>(py: Python<'py>, config: &Config, name: &str) -> PyResult<Bound<'py, PyAny>> {
    let base = settings::parameters(config).map_err(|e| errors::setting(py, None, &e))?;
    // A whole table or list reads too (`obstacles.sensor_angles_deg`),
    // which a key to set must not name; a name that is neither is refused
    // in the resolver's words, with the keys there are.
    let found = name.split('.').try_fold(&base, |at, step| match at {
        Value::Object(fields) => fields.get(step),
        Value::Array(items) => step.parse::<usize>().ok().and_then(|i| items.get(i)),
        _ => None,
    });
    let value = match found {
        Some(v) if !name.is_empty() => v,
        _ => {
            let key = Key::resolve(&base, name).map_err(|e| errors::setting(py, Some(name), &e))?;
            key.value_in(&base)
        }
    };
    pythonize::pythonize(py, value).map_err(|e| errors::setting_text(py, name, &e.to_string()))
}

/// Every parameter as a nested dict, the scenario file's tables as dicts.
///
/// # Errors
/// Never for a run that built (its parameters are plain data).
pub fn all<'py>(py: Python<'py>, config: &Config) -> PyResult<Bound<'py, PyAny>> {
    let base = settings::parameters(config).map_err(|e| errors::setting(py, None, &e))?;
    pythonize::pythonize(py, &base).map_err(|e| errors::setting_text(py, "", &e.to_string()))
}
