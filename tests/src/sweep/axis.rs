//! One axis of a sweep, `--param KEY=SPEC`: a key of the scenario and the
//! values it takes — a range `A:B:COUNT`, a log range `A:B:COUNT:log`, or a
//! list `a,b,c`.

use formica_core::limits::{Exceeded, Limit};
use serde_json::Value;

use crate::settings::{Key, SettingError};

/// A `--param` refused, quoted whole.
#[derive(Debug, thiserror::Error)]
#[error("--param {param}: {fault}")]
pub struct ParamError {
    /// The `--param` as given.
    pub param: String,
    /// What is wrong with it.
    #[source]
    pub fault: SpecError,
}

/// What is wrong with a `KEY=SPEC`.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// The key, or a value for it.
    #[error(transparent)]
    Setting(#[from] SettingError),
    /// Neither `A:B:COUNT` nor `A:B:COUNT:log`.
    #[error("a range is A:B:COUNT or A:B:COUNT:log")]
    RangeForm,
    /// A range's end that is no finite number.
    #[error("`{0}` is not a finite number")]
    End(String),
    /// A range's count that is no whole number.
    #[error("COUNT `{0}` is not a whole number")]
    Count(String),
    /// More points than a sweep may run.
    #[error(transparent)]
    Limit(#[from] Exceeded),
    /// A range between two ends with one point.
    #[error("a range from A to B needs COUNT of at least 2")]
    OnePoint,
    /// A log range reaching 0 or below.
    #[error("a log range needs A and B above 0")]
    LogNotPositive,
    /// One value twice on the axis.
    #[error("gives {cell} twice{}", if *.range { " (a whole-number key rounds a range's points): use fewer points" } else { "" })]
    Twice {
        /// The value, as its cell reads.
        cell: String,
        /// Whether it came of a range.
        range: bool,
    },
}

/// A key and the values a sweep gives it, in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// The key.
    pub key: Key,
    /// Its values.
    pub values: Vec<Value>,
}

impl Axis {
    /// Parses `KEY=SPEC` against the scenario's parameters `base`.
    ///
    /// # Errors
    /// An unknown key, a malformed spec, a value of the wrong type, or two
    /// equal values, with the `--param` quoted.
    pub fn parse(base: &Value, text: &str) -> Result<Self, ParamError> {
        Self::parse_spec(base, text).map_err(|fault| ParamError {
            param: text.to_owned(),
            fault,
        })
    }

    /// [`Axis::parse`] before its error is quoted.
    fn parse_spec(base: &Value, text: &str) -> Result<Self, SpecError> {
        let (name, spec) = crate::settings::split_assignment(text)?;
        let key = Key::resolve(base, name)?;
        let values = if spec.contains(':') {
            range(&key, spec)?
        } else {
            spec.split(',')
                .map(|v| key.parse(v))
                .collect::<Result<_, _>>()?
        };
        // A range's points lie between its ends and take the key's type
        // from it, so its ends stand for all of them; a list's values are
        // each as typed.
        let typed: &[Value] = match (spec.contains(':'), values.as_slice()) {
            (true, [first, .., last]) => &[first.clone(), last.clone()],
            _ => &values,
        };
        for v in typed {
            crate::settings::check_type(base, &key, v)?;
        }
        let mut seen = std::collections::BTreeSet::new();
        for v in &values {
            if !seen.insert(cell(v)) {
                return Err(SpecError::Twice {
                    cell: cell(v),
                    range: spec.contains(':'),
                });
            }
        }
        Ok(Self { key, values })
    }

    /// How many values `KEY=SPEC` gives, read off the spec without parsing
    /// a value (a range's COUNT, a list's commas): a grid too large is then
    /// refused before any time is spent on its values. A spec whose count
    /// cannot be read counts one; [`Axis::parse`] then says what is wrong.
    #[must_use]
    pub fn count(text: &str) -> u64 {
        let Ok((_, spec)) = crate::settings::split_assignment(text) else {
            return 1;
        };
        if spec.contains(':') {
            spec.split(':')
                .nth(2)
                .and_then(|c| c.trim().parse().ok())
                .unwrap_or(1)
        } else {
            spec.bytes().filter(|&b| b == b',').count() as u64 + 1
        }
    }

    /// The value at `i` as its table cell.
    #[must_use]
    pub fn cell(&self, i: usize) -> String {
        cell(&self.values[i])
    }
}

/// A value as written in a table cell: numbers in their shortest exact form,
/// words bare.
#[must_use]
pub fn cell(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        v => v.to_string(),
    }
}

/// The points of `A:B:COUNT` or `A:B:COUNT:log`, both ends included.
fn range(key: &Key, spec: &str) -> Result<Vec<Value>, SpecError> {
    let parts: Vec<&str> = spec.split(':').map(str::trim).collect();
    let log = match parts.as_slice() {
        [_, _, _] => false,
        [_, _, _, "log"] => true,
        _ => return Err(SpecError::RangeForm),
    };
    let end = |t: &str| {
        t.parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| SpecError::End(t.to_owned()))
    };
    let (a, b) = (end(parts[0])?, end(parts[1])?);
    let count: u64 = parts[2]
        .parse()
        .map_err(|_| SpecError::Count(parts[2].to_owned()))?;
    Limit::SweepRuns.check(count)?;
    if count < 2 && a != b {
        return Err(SpecError::OnePoint);
    }
    if log && !(a > 0.0 && b > 0.0) {
        return Err(SpecError::LogNotPositive);
    }
    let n = count.max(1);
    let last = n - 1;
    (0..n)
        .map(|i| {
            #[expect(
                clippy::cast_precision_loss,
                reason = "i and last are at most MAX_SWEEP_RUNS, exact in f64"
            )]
            let t = if last == 0 {
                0.0
            } else {
                i as f64 / last as f64
            };
            // The ends exactly as written; inner points from the nearer end.
            let x = if i == 0 {
                a
            } else if i == last {
                b
            } else if log {
                tidy((a.ln() + (b.ln() - a.ln()) * t).exp())
            } else {
                tidy(a + (b - a) * t)
            };
            key.from_f64(x).map_err(SpecError::from)
        })
        .collect()
}

/// `x` to 12 significant digits, so that a range's inner points read as
/// typed (`0.1:1000:5:log` gives 10, not 10.000000000000002); the run uses
/// the value exactly as its cell reads.
fn tidy(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    #[expect(
        clippy::cast_possible_truncation,
        reason = "log10 of a finite f64 is within ±324"
    )]
    let digits = 11 - x.abs().log10().floor() as i32;
    if digits.abs() > 300 {
        return x;
    }
    let scale = 10f64.powi(digits.abs());
    if digits >= 0 {
        (x * scale).round() / scale
    } else {
        (x / scale).round() * scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use formica_core::config::Config;

    fn axis(text: &str) -> Result<Axis, ParamError> {
        let base = crate::settings::parameters(&Config::default()).unwrap_or_default();
        Axis::parse(&base, text)
    }

    fn cells(text: &str) -> Vec<String> {
        axis(text).map_or_else(
            |e| vec![e.to_string()],
            |a| (0..a.values.len()).map(|i| a.cell(i)).collect(),
        )
    }

    #[test]
    fn ranges_include_both_ends() {
        assert_eq!(
            cells("potential.leader.xi=1:2:5"),
            ["1.0", "1.25", "1.5", "1.75", "2.0"]
        );
        assert_eq!(cells("leader.speed=0:1:11")[3], "0.3");
        assert_eq!(cells("leader.speed=0:0.7:8")[3], "0.3");
        assert_eq!(cells("dt=0.01:0.01:1"), ["0.01"]);
    }

    #[test]
    fn log_ranges_are_even_in_the_logarithm() {
        let c = cells("potential.leader.xi=0.1:1000:5:log");
        assert_eq!(c.first().map(String::as_str), Some("0.1"));
        assert_eq!(c.last().map(String::as_str), Some("1000.0"));
        assert_eq!(c, ["0.1", "1.0", "10.0", "100.0", "1000.0"]);
        assert!(cells("robot.kappa=0:1:3:log")[0].contains("above 0"));
    }

    #[test]
    fn lists_take_the_key_type() {
        assert_eq!(
            cells("tracking.mode=v1,v2,navigation"),
            ["v1", "v2", "navigation"]
        );
        assert_eq!(cells("tracking.break_links=true,false"), ["true", "false"]);
        assert_eq!(cells("steps=100,200"), ["100", "200"]);
        assert_eq!(
            cells("tracking.log_len=10:1000:3:log"),
            ["10", "100", "1000"]
        );
    }

    #[test]
    fn bad_specs_say_what_is_wrong_quoting_the_param() {
        let e = |t: &str| axis(t).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e("potential.leader.xi").contains("expected KEY=VALUE"));
        assert!(
            e("potential.leader.xii=1,2").contains("--param potential.leader.xii=1,2: unknown key")
        );
        assert!(e("potential.leader.xi=1:2").contains("A:B:COUNT"));
        assert!(e("potential.leader.xi=1:2:x").contains("COUNT `x`"));
        assert!(e("potential.leader.xi=1:2:1").contains("at least 2"));
        assert!(e("potential.leader.xi=1:2:2000000").contains("MAX_SWEEP_RUNS"));
        assert!(e("potential.leader.xi=1:inf:3").contains("not a finite number"));
        assert!(e("potential.leader.xi=1,x").contains("takes a finite number, not `x`"));
        assert!(e("tracking.mode=1:2:3").contains("list its values"));
        assert!(e("tracking.mode=v1,v7").contains("unknown variant `v7`"));
        assert!(e("potential.leader.xi=1,1").contains("gives 1.0 twice"));
        assert!(e("steps=1:3:5").contains("twice"));
    }
}
