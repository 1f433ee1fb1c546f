//! Scenario keys set by their dotted names (`potential.leader.xi=2.5`):
//! `formica run --set` and every point of `formica sweep` go through here, so
//! a sweep's row is the single run with the same settings.
//!
//! A key is resolved against the scenario's own parameters serialised as JSON
//! (every field is present there, unset options as `null`), so an unknown key
//! is refused before anything runs, with the keys its table does have; the
//! value's type is the one the key already holds.

use formica_core::config::Config;
use serde_json::{Number, Value};

/// One step of a dotted key: a table's field or a list's element.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Step {
    Field(String),
    Index(usize),
}

/// What a key holds, and so how its values are read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KeyType {
    /// A whole number (`steps`, `seed`, `tracking.log_len`).
    Integer,
    /// A real number.
    Number,
    /// A word from a fixed set (`tracking.mode`).
    Word,
    /// `true` or `false`.
    Bool,
    /// An option the scenario leaves unset: a number, a truth value or a word.
    Unset,
}

/// A dotted key resolved against a scenario's parameters.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Key {
    name: String,
    path: Vec<Step>,
    kind: KeyType,
}

impl Key {
    /// Resolves `name` (e.g. `potential.leader.xi`, `goal.center.0`) in `base`,
    /// the scenario's parameters as JSON ([`parameters`]).
    ///
    /// # Errors
    /// An empty or unknown key, a key naming a table or a list rather than a
    /// value, or one inside an option the scenario does not set.
    pub fn resolve(base: &Value, name: &str) -> Result<Self, String> {
        if name.is_empty() {
            return Err("an empty key: name one such as potential.leader.xi".into());
        }
        if matches!(name, "world" | "name") {
            return Err(format!(
                "`{name}` is not a parameter a run can vary (it names the scenario)"
            ));
        }
        let mut at = base;
        let mut path = Vec::new();
        let mut seen = String::new();
        for part in name.split('.') {
            let step = match at {
                Value::Object(map) => {
                    let Some(next) = map.get(part) else {
                        let keys: Vec<&str> = map.keys().map(String::as_str).collect();
                        let table = if seen.is_empty() {
                            "the scenario".to_owned()
                        } else {
                            format!("`{seen}`")
                        };
                        return Err(format!(
                            "unknown key `{name}`: {table} has {}",
                            keys.join(", ")
                        ));
                    };
                    at = next;
                    Step::Field(part.to_owned())
                }
                Value::Array(items) => {
                    let index = part.parse::<usize>().ok().filter(|&i| i < items.len());
                    let Some(index) = index else {
                        return Err(format!(
                            "unknown key `{name}`: `{seen}` is a list of {} values, numbered from 0",
                            items.len()
                        ));
                    };
                    at = &items[index];
                    Step::Index(index)
                }
                Value::Null => {
                    return Err(format!(
                        "`{seen}` is not set in this scenario: add it to the scenario first to vary `{name}`"
                    ))
                }
                _ => return Err(format!("unknown key `{name}`: `{seen}` is a value, not a table")),
            };
            path.push(step);
            if !seen.is_empty() {
                seen.push('.');
            }
            seen.push_str(part);
        }
        let kind = match at {
            Value::Number(n) if n.is_f64() => KeyType::Number,
            Value::Number(_) => KeyType::Integer,
            Value::String(_) => KeyType::Word,
            Value::Bool(_) => KeyType::Bool,
            Value::Null => KeyType::Unset,
            Value::Object(map) => {
                let keys: Vec<&str> = map.keys().map(String::as_str).collect();
                return Err(format!(
                    "`{name}` is a table: name one of its keys ({})",
                    keys.join(", ")
                ));
            }
            Value::Array(items) => {
                return Err(format!(
                    "`{name}` is a list of {} values: name one, as `{name}.0`",
                    items.len()
                ))
            }
        };
        Ok(Self {
            name: name.to_owned(),
            path,
            kind,
        })
    }

    /// Whether `other` names the same parameter (`goal.center.0` and
    /// `goal.center.00` do).
    #[must_use]
    pub fn same_place(&self, other: &Self) -> bool {
        self.path == other.path
    }

    /// The dotted name, as given.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// What the key holds.
    #[must_use]
    pub fn kind(&self) -> KeyType {
        self.kind
    }

    /// Reads `text` as a value of this key.
    ///
    /// # Errors
    /// Text that is not a value of the key's type.
    pub fn parse(&self, text: &str) -> Result<Value, String> {
        let text = text.trim();
        let bad = |what: &str| format!("`{}` takes {what}, not `{text}`", self.name);
        match self.kind {
            KeyType::Integer => text
                .parse::<i64>()
                .map(Value::from)
                .or_else(|_| text.parse::<u64>().map(Value::from))
                .map_err(|_| bad("a whole number")),
            KeyType::Number => number(text).ok_or_else(|| bad("a finite number")),
            KeyType::Bool => text
                .parse::<bool>()
                .map(Value::Bool)
                .map_err(|_| bad("true or false")),
            KeyType::Word => {
                if text.is_empty() {
                    Err(bad("a word"))
                } else {
                    Ok(Value::String(text.to_owned()))
                }
            }
            KeyType::Unset => Ok(number(text)
                .or_else(|| text.parse::<bool>().ok().map(Value::Bool))
                .unwrap_or_else(|| Value::String(text.to_owned()))),
        }
    }

    /// A real number as a value of this key: whole-number keys take it
    /// rounded (a range's points between whole numbers).
    ///
    /// # Errors
    /// A key that holds no number, or a number that is not finite.
    pub fn from_f64(&self, x: f64) -> Result<Value, String> {
        match self.kind {
            KeyType::Integer => {
                let rounded = x.round();
                if rounded.is_finite() && rounded.abs() < 9.0e15 {
                    #[expect(
                        clippy::cast_possible_truncation,
                        reason = "rounded and well inside i64's exact range, checked above"
                    )]
                    Ok(Value::from(rounded as i64))
                } else {
                    Err(format!("`{}` takes a whole number, not {x}", self.name))
                }
            }
            KeyType::Number | KeyType::Unset => Number::from_f64(x)
                .map(Value::Number)
                .ok_or_else(|| format!("`{}` takes a finite number, not {x}", self.name)),
            KeyType::Word | KeyType::Bool => Err(format!(
                "`{}` takes {}, not a range of numbers: list its values (a,b,c)",
                self.name,
                if self.kind == KeyType::Bool {
                    "true or false"
                } else {
                    "a word"
                }
            )),
        }
    }

    /// The value at this key in `params` (of the scenario it was resolved in;
    /// `null` where another scenario lacks it).
    #[must_use]
    pub fn value_in<'a>(&self, params: &'a Value) -> &'a Value {
        self.path.iter().fold(params, |at, step| match step {
            Step::Field(f) => &at[f.as_str()],
            Step::Index(i) => &at[*i],
        })
    }

    /// Puts `value` at this key in `params`.
    fn set(&self, params: &mut Value, value: Value) {
        let mut at = params;
        for step in &self.path {
            at = match step {
                Step::Field(f) => &mut at[f.as_str()],
                Step::Index(i) => &mut at[*i],
            };
        }
        *at = value;
    }
}

fn number(text: &str) -> Option<Value> {
    text.parse::<f64>()
        .ok()
        .and_then(Number::from_f64)
        .map(Value::Number)
}

/// A scenario's parameters as the JSON tree keys are resolved in.
///
/// # Errors
/// Never for a scenario that loaded (its parameters are plain data).
pub fn parameters(config: &Config) -> Result<Value, String> {
    serde_json::to_value(config).map_err(|e| format!("the scenario's parameters: {e}"))
}

/// `base` with every `(key, value)` set, checked like a scenario file: the
/// type of each value and the domain of every parameter.
///
/// # Errors
/// The first key whose value does not fit, named.
pub fn configure(base: &Value, settings: &[(&Key, &Value)]) -> Result<Config, String> {
    let config = read_settings(base, settings)?;
    config.validate().map_err(|e| e.to_string())?;
    Ok(config)
}

/// `Ok` when `value` is of the type `key` takes (a word the key knows, a
/// number where a number goes), whatever the other parameters; the domain
/// may still depend on them (d1 above d0), so it is not checked here.
///
/// # Errors
/// A value the key cannot hold.
pub fn check_type(base: &Value, key: &Key, value: &Value) -> Result<(), String> {
    read_settings(base, &[(key, value)]).map(|_| ())
}

fn read_settings(base: &Value, settings: &[(&Key, &Value)]) -> Result<Config, String> {
    let mut params = base.clone();
    for (key, value) in settings {
        key.set(&mut params, (*value).clone());
    }
    serde_path_to_error::deserialize(params).map_err(|e| {
        let path = e.path().to_string();
        format!("key `{path}`: {}", e.into_inner())
    })
}

/// Parses `KEY=VALUE` into its key and the text after `=`.
///
/// # Errors
/// No `=`.
pub fn split_assignment(text: &str) -> Result<(&str, &str), String> {
    text.split_once('=')
        .map(|(k, v)| (k.trim(), v))
        .ok_or_else(|| format!("`{text}`: expected KEY=VALUE, e.g. potential.leader.xi=2.5"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> Value {
        parameters(&Config::default()).unwrap_or(Value::Null)
    }

    #[test]
    fn keys_resolve_to_the_type_they_hold() {
        let base = base();
        let kind = |name: &str| Key::resolve(&base, name).map(|k| k.kind());
        assert_eq!(kind("potential.leader.xi"), Ok(KeyType::Number));
        assert_eq!(kind("steps"), Ok(KeyType::Integer));
        assert_eq!(kind("tracking.mode"), Ok(KeyType::Word));
        assert_eq!(kind("tracking.break_links"), Ok(KeyType::Bool));
        assert_eq!(kind("leader.virtual"), Ok(KeyType::Bool));
        assert_eq!(kind("potential.bump_a_fraction"), Ok(KeyType::Unset));
        assert_eq!(kind("noise.force.1"), Ok(KeyType::Number));
    }

    #[test]
    fn unknown_keys_name_what_the_table_has() {
        let base = base();
        let err = |name: &str| Key::resolve(&base, name).err().unwrap_or_default();
        let e = err("potential.leader.xii");
        assert!(e.contains("unknown key `potential.leader.xii`"), "{e}");
        assert!(
            e.contains("`potential.leader` has") && e.contains("xi"),
            "{e}"
        );
        assert!(err("potential.leader").contains("is a table"));
        assert!(err("noise.force").contains("name one, as `noise.force.0`"));
        assert!(err("noise.force.2").contains("a list of 2 values"));
        assert!(err("goal.radius").contains("`goal` is not set"));
        assert!(err("world").contains("not a parameter"));
        assert!(err("").contains("empty key"));
        assert!(err("dt.x").contains("a value, not a table"));
    }

    #[test]
    fn values_are_read_as_the_key_types() {
        let base = base();
        let key = |name: &str| Key::resolve(&base, name).ok();
        let xi = key("potential.leader.xi");
        assert_eq!(
            xi.as_ref().map(|k| k.parse("2.5")),
            Some(Ok(Value::from(2.5)))
        );
        assert!(xi.as_ref().is_some_and(|k| k.parse("NaN").is_err()));
        assert!(xi.as_ref().is_some_and(|k| k.parse("two").is_err()));
        let steps = key("steps");
        assert_eq!(
            steps.as_ref().map(|k| k.parse("40")),
            Some(Ok(Value::from(40)))
        );
        assert!(steps.as_ref().is_some_and(|k| k.parse("4.5").is_err()));
        assert_eq!(
            steps.as_ref().map(|k| k.from_f64(4.6)),
            Some(Ok(Value::from(5)))
        );
        let mode = key("tracking.mode");
        assert!(mode.as_ref().is_some_and(|k| k.from_f64(1.0).is_err()));
    }

    #[test]
    fn configure_sets_the_values_and_checks_them_like_a_file() {
        let base = base();
        let xi = Key::resolve(&base, "potential.leader.xi").ok();
        let mode = Key::resolve(&base, "tracking.mode").ok();
        let (Some(xi), Some(mode)) = (xi, mode) else {
            panic!("the keys resolve");
        };
        let config = configure(
            &base,
            &[(&xi, &Value::from(7.5)), (&mode, &Value::from("v2"))],
        );
        let config = config.unwrap_or_default();
        assert_eq!(config.potential.leader.xi, 7.5);
        assert_eq!(config.tracking.mode, formica_core::config::TrackingMode::V2);
        let e = configure(&base, &[(&mode, &Value::from("v9"))]).err();
        assert!(e.is_some_and(|e| e.contains("tracking.mode")));
        let e = configure(&base, &[(&xi, &Value::from(-1.0))]).err();
        assert!(e.is_some_and(|e| e.contains("potential.leader.xi")));
    }
}
