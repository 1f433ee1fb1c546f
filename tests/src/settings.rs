//! Scenario keys set by their dotted names (`potential.leader.xi=2.5`):
//! `formica run --set` and every point of `formica sweep` go through here, so
//! a sweep's row is the single run with the same settings.
//!
//! A key is resolved against the scenario's own parameters serialised as JSON
//! (every field is present there, unset options as `null`), so an unknown key
//! is refused before anything runs, with the keys its table does have; the
//! value's type is the one the key already holds.

use formica_core::config::{Config, ConfigError};
use serde_json::{Number, Value};

/// Why a dotted key or its value is refused.
#[derive(Debug, thiserror::Error)]
pub enum SettingError {
    /// No key at all.
    #[error("an empty key: name one such as potential.leader.xi")]
    EmptyKey,
    /// A key that names the scenario rather than a parameter.
    #[error("`{0}` is not a parameter a run can vary (it names the scenario)")]
    Fixed(String),
    /// A field the table does not have.
    #[error("unknown key `{name}`: {} has {}", table_words(.table), .keys.join(", "))]
    UnknownField {
        /// The key, as given.
        name: String,
        /// The table searched (empty: the scenario itself).
        table: String,
        /// The fields it has.
        keys: Vec<String>,
    },
    /// An element past a list's end, or not a number.
    #[error("unknown key `{name}`: `{list}` is a list of {len} values, numbered from 0")]
    UnknownElement {
        /// The key, as given.
        name: String,
        /// The list.
        list: String,
        /// Its length.
        len: usize,
    },
    /// A step below a value.
    #[error("unknown key `{name}`: `{value}` is a value, not a table")]
    BelowAValue {
        /// The key, as given.
        name: String,
        /// The value it goes below.
        value: String,
    },
    /// A key inside an option the scenario leaves unset.
    #[error(
        "`{option}` is not set in this scenario: add it to the scenario first to vary `{name}`"
    )]
    NotSet {
        /// The key, as given.
        name: String,
        /// The option not set.
        option: String,
    },
    /// A key that names a table.
    #[error("`{name}` is a table: name one of its keys ({})", .keys.join(", "))]
    IsATable {
        /// The key, as given.
        name: String,
        /// The table's fields.
        keys: Vec<String>,
    },
    /// A key that names a list.
    #[error("`{name}` is a list of {len} values: name one, as `{name}.0`")]
    IsAList {
        /// The key, as given.
        name: String,
        /// Its length.
        len: usize,
    },
    /// Text that is not a value of the key's type.
    #[error("`{name}` takes {takes}, not `{text}`")]
    BadText {
        /// The key.
        name: String,
        /// What it takes, in words.
        takes: &'static str,
        /// The text given.
        text: String,
    },
    /// A number that the key cannot hold.
    #[error("`{name}` takes {takes}, not {value}")]
    BadNumber {
        /// The key.
        name: String,
        /// What it takes, in words.
        takes: &'static str,
        /// The number.
        value: f64,
    },
    /// A range of numbers for a key that holds no number.
    #[error("`{name}` takes {takes}, not a range of numbers: list its values (a,b,c)")]
    NotARange {
        /// The key.
        name: String,
        /// What it takes, in words.
        takes: &'static str,
    },
    /// A value of the wrong type once set, as a scenario file's would be.
    #[error("key `{key}`: {source}")]
    Type {
        /// The dotted path serde reports.
        key: String,
        /// serde's words.
        source: serde_json::Error,
    },
    /// A value out of its domain, as [`Config::validate`] finds it.
    #[error(transparent)]
    Domain(#[from] ConfigError),
    /// The scenario's parameters would not serialise (never for one that loaded).
    #[error("the scenario's parameters: {0}")]
    Parameters(serde_json::Error),
    /// No `=` in `KEY=VALUE`.
    #[error("`{0}`: expected KEY=VALUE, e.g. potential.leader.xi=2.5")]
    NoAssignment(String),
}

/// The table a key was searched in, as its error says it.
fn table_words(table: &str) -> String {
    if table.is_empty() {
        "the scenario".to_owned()
    } else {
        format!("`{table}`")
    }
}

/// A table's fields, for an error naming them.
fn fields(map: &serde_json::Map<String, Value>) -> Vec<String> {
    map.keys().cloned().collect()
}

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
    pub fn resolve(base: &Value, name: &str) -> Result<Self, SettingError> {
        if name.is_empty() {
            return Err(SettingError::EmptyKey);
        }
        if matches!(name, "world" | "name") {
            return Err(SettingError::Fixed(name.to_owned()));
        }
        let mut at = base;
        let mut path = Vec::new();
        let mut seen = String::new();
        for part in name.split('.') {
            let step = match at {
                Value::Object(map) => {
                    let Some(next) = map.get(part) else {
                        return Err(SettingError::UnknownField {
                            name: name.to_owned(),
                            table: seen,
                            keys: fields(map),
                        });
                    };
                    at = next;
                    Step::Field(part.to_owned())
                }
                Value::Array(items) => {
                    let index = part.parse::<usize>().ok().filter(|&i| i < items.len());
                    let Some(index) = index else {
                        return Err(SettingError::UnknownElement {
                            name: name.to_owned(),
                            list: seen,
                            len: items.len(),
                        });
                    };
                    at = &items[index];
                    Step::Index(index)
                }
                Value::Null => {
                    return Err(SettingError::NotSet {
                        name: name.to_owned(),
                        option: seen,
                    })
                }
                _ => {
                    return Err(SettingError::BelowAValue {
                        name: name.to_owned(),
                        value: seen,
                    })
                }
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
                return Err(SettingError::IsATable {
                    name: name.to_owned(),
                    keys: fields(map),
                });
            }
            Value::Array(items) => {
                return Err(SettingError::IsAList {
                    name: name.to_owned(),
                    len: items.len(),
                })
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
    pub fn parse(&self, text: &str) -> Result<Value, SettingError> {
        let text = text.trim();
        let bad = |takes: &'static str| SettingError::BadText {
            name: self.name.clone(),
            takes,
            text: text.to_owned(),
        };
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
    pub fn from_f64(&self, x: f64) -> Result<Value, SettingError> {
        let bad = |takes: &'static str| SettingError::BadNumber {
            name: self.name.clone(),
            takes,
            value: x,
        };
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
                    Err(bad("a whole number"))
                }
            }
            KeyType::Number | KeyType::Unset => Number::from_f64(x)
                .map(Value::Number)
                .ok_or_else(|| bad("a finite number")),
            KeyType::Word | KeyType::Bool => Err(SettingError::NotARange {
                name: self.name.clone(),
                takes: if self.kind == KeyType::Bool {
                    "true or false"
                } else {
                    "a word"
                },
            }),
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
pub fn parameters(config: &Config) -> Result<Value, SettingError> {
    serde_json::to_value(config).map_err(SettingError::Parameters)
}

/// `base` with every `(key, value)` set, checked like a scenario file: the
/// type of each value and the domain of every parameter.
///
/// # Errors
/// The first key whose value does not fit, named.
pub fn configure(base: &Value, settings: &[(&Key, &Value)]) -> Result<Config, SettingError> {
    let config = read_settings(base, settings)?;
    config.validate()?;
    Ok(config)
}

/// `Ok` when `value` is of the type `key` takes (a word the key knows, a
/// number where a number goes), whatever the other parameters; the domain
/// may still depend on them (d1 above d0), so it is not checked here.
///
/// # Errors
/// A value the key cannot hold.
pub fn check_type(base: &Value, key: &Key, value: &Value) -> Result<(), SettingError> {
    read_settings(base, &[(key, value)]).map(|_| ())
}

fn read_settings(base: &Value, settings: &[(&Key, &Value)]) -> Result<Config, SettingError> {
    let mut params = base.clone();
    for (key, value) in settings {
        key.set(&mut params, (*value).clone());
    }
    serde_path_to_error::deserialize(params).map_err(|e| SettingError::Type {
        key: e.path().to_string(),
        source: e.into_inner(),
    })
}

/// Parses `KEY=VALUE` into its key and the text after `=`.
///
/// # Errors
/// No `=`.
pub fn split_assignment(text: &str) -> Result<(&str, &str), SettingError> {
    text.split_once('=')
        .map(|(k, v)| (k.trim(), v))
        .ok_or_else(|| SettingError::NoAssignment(text.to_owned()))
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
        let kind = |name: &str| Key::resolve(&base, name).map(|k| k.kind()).ok();
        assert_eq!(kind("potential.leader.xi"), Some(KeyType::Number));
        assert_eq!(kind("steps"), Some(KeyType::Integer));
        assert_eq!(kind("tracking.mode"), Some(KeyType::Word));
        assert_eq!(kind("tracking.break_links"), Some(KeyType::Bool));
        assert_eq!(kind("leader.virtual"), Some(KeyType::Bool));
        assert_eq!(kind("potential.bump_a_fraction"), Some(KeyType::Unset));
        assert_eq!(kind("noise.force.1"), Some(KeyType::Number));
    }

    #[test]
    fn unknown_keys_name_what_the_table_has() {
        let base = base();
        let err = |name: &str| {
            Key::resolve(&base, name)
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default()
        };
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
            xi.as_ref().and_then(|k| k.parse("2.5").ok()),
            Some(Value::from(2.5))
        );
        assert!(xi.as_ref().is_some_and(|k| k.parse("NaN").is_err()));
        assert!(xi.as_ref().is_some_and(|k| k.parse("two").is_err()));
        let steps = key("steps");
        assert_eq!(
            steps.as_ref().and_then(|k| k.parse("40").ok()),
            Some(Value::from(40))
        );
        assert!(steps.as_ref().is_some_and(|k| k.parse("4.5").is_err()));
        assert_eq!(
            steps.as_ref().and_then(|k| k.from_f64(4.6).ok()),
            Some(Value::from(5))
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
        assert!(e.is_some_and(|e| e.to_string().contains("tracking.mode")));
        let e = configure(&base, &[(&xi, &Value::from(-1.0))]).err();
        assert!(e.is_some_and(|e| e.to_string().contains("potential.leader.xi")));
    }
}
