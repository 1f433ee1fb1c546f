//! Lessons: a scenario turned into a course a teacher hands out. A lesson is
//! one Markdown file with a TOML header between `+++` lines. The header holds
//! what is checked (the scenario, the steps with their settings, locks and
//! challenges); the Markdown holds every word a student reads, in sections
//! named by `{#id}` at the end of their heading — so a translation is the
//! same sections in another language and nothing else (`lessons/README.md`
//! is the format's guide).
//!
//! This module reads a lesson and checks what it can without a scenario: its
//! shape, its ids, that every step and challenge has its words, and that each
//! condition of a challenge compares a metric the run reports (or a dotted
//! parameter key, which the host checks against the scenario's parameters).

use alloc::collections::BTreeMap;
use alloc::format;
use alloc::string::{String, ToString};
use alloc::vec::Vec;
use core::fmt;

use serde::{Deserialize, Serialize};

use crate::exchange::scenario::line_of;
use crate::observe::metrics::Metrics;

/// The page's sections a step may show (`controls`), by the names its
/// embeds take (`?controls=run,overlays`).
pub const SECTIONS: &[&str] = &[
    "run",
    "controls",
    "tools",
    "overlays",
    "share",
    "params",
    "plots",
    "inspector",
    "view",
    "compare",
];

/// The overlays a step may draw, by the names links and embeds take.
pub const OVERLAYS: &[&str] = &[
    "links",
    "rays",
    "repulsion",
    "trails",
    "tracklog",
    "potential",
    "forces",
    "scale",
];

/// The lessons of `lessons/` built into the page's module, by id, in the
/// thesis' order: what `?lesson=ID` and `formica lesson ID --html` take
/// (the module's own list is held to this one by its tests).
pub const BUILT_IN: &[&str] = &[
    "potentials",
    "energy",
    "hierarchy",
    "differential",
    "u-trap",
    "tracklog",
    "controllers",
];

/// The languages a lesson's words come in besides English: `ID.pt.md`
/// beside `ID.md` holds its Portuguese.
pub const LANGUAGES: &[&str] = &["pt"];

/// Why a lesson file is refused: what is wrong, at its line of the file
/// when it has one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LessonError {
    /// The 1-based line of the file.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for LessonError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "line {line}: {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

impl LessonError {
    fn at(line: usize, message: impl Into<String>) -> Self {
        Self {
            line: Some(line),
            message: message.into(),
        }
    }
}

/// A lesson, read and checked.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Lesson {
    /// Its title.
    pub title: String,
    /// Where its world comes from.
    pub world: Source,
    /// The thesis' figures it follows (`"5.13"`), for its reader.
    pub figures: Vec<String>,
    /// The steps a student moves through, in order.
    pub steps: Vec<Step>,
    /// The words: every `{#id}` section of the Markdown, by id.
    pub sections: BTreeMap<String, Section>,
}

/// Where a lesson's world comes from.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Source {
    /// A scenario file, relative to the lesson's folder (the page opens a
    /// scenario of `worlds/` as the preset of its name).
    Scenario(String),
    /// A share link (its `#…` or `?s=…` part, or the whole address).
    Link(String),
}

/// One step of a lesson: the page as it is set at the step's start, and the
/// challenges the step asks for.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Step {
    /// Its id: the `{#id}` of its words.
    pub id: String,
    /// The page's sections shown (`run`, `controls`, `overlays`, …); `None`:
    /// as the page would show them.
    pub controls: Option<Vec<String>>,
    /// Parameter keys shown but not editable in this step.
    pub lock: Vec<String>,
    /// Parameters set at the step's start, by dotted key, over the scenario's.
    pub set: BTreeMap<String, serde_json::Value>,
    /// Overlays drawn (`links`, `track`, `field`, …); `None`: the page's own.
    pub overlays: Option<Vec<String>>,
    /// The robot the inspector opens on (0 = the first follower).
    pub inspect: Option<usize>,
    /// What the student is asked to do.
    pub challenges: Vec<Challenge>,
    /// The step's line in the file (its `id`), for the host's errors.
    pub line: usize,
}

/// A goal the run's numbers decide: met at the first moment every one of
/// its conditions holds at once.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Challenge {
    /// Its id: the `{#id}` of its words (and `{#id-hint}`, `{#id-done}`).
    pub id: String,
    /// What must hold, all at one moment.
    pub require: Vec<Condition>,
    /// The challenge's line in the file, for the host's errors.
    pub line: usize,
}

/// One comparison of a challenge: `reached_goal >= 4`, `tracking.mode == v3`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Condition {
    /// A metric's name ([`Metrics::NUMBERS`]) or a dotted parameter key.
    pub quantity: Quantity,
    /// How it is compared.
    pub op: Op,
    /// With what.
    pub value: Operand,
    /// The condition as written, for the student to read.
    pub text: String,
    /// Its line in the file.
    pub line: usize,
}

/// What a condition compares its quantity with.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Operand {
    /// A number.
    Number(f64),
    /// A word, for a parameter that holds one (`tracking.mode == v2`), with
    /// `==` or `!=` only.
    Word(String),
}

/// What a condition compares.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", content = "name", rename_all = "lowercase")]
pub enum Quantity {
    /// A metric of the run, by name.
    Metric(String),
    /// A parameter, by dotted key: a number, or a word compared with `==`
    /// or `!=`.
    Param(String),
}

/// A comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Op {
    /// `<`
    #[serde(rename = "<")]
    Less,
    /// `<=`
    #[serde(rename = "<=")]
    AtMost,
    /// `>`
    #[serde(rename = ">")]
    Greater,
    /// `>=`
    #[serde(rename = ">=")]
    AtLeast,
    /// `==`
    #[serde(rename = "==")]
    Equal,
    /// `!=`
    #[serde(rename = "!=")]
    NotEqual,
}

impl Op {
    /// Whether `a` compares so with `b`.
    #[must_use]
    pub fn holds(self, a: f64, b: f64) -> bool {
        match self {
            Self::Less => a < b,
            Self::AtMost => a <= b,
            Self::Greater => a > b,
            Self::AtLeast => a >= b,
            Self::Equal => a == b,
            Self::NotEqual => a != b,
        }
    }
}

/// A section of a lesson's words: the heading's text without its `{#id}`,
/// and the Markdown under it up to the next heading that has an id.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Section {
    /// The heading's text.
    pub title: String,
    /// The Markdown under it.
    pub body: String,
    /// The heading's level (1 for `#`).
    pub level: u8,
    /// The heading's line in the file.
    pub line: usize,
}

impl Condition {
    /// Reads `text` (`metric op number`) found at `line`.
    ///
    /// # Errors
    /// No comparison, an unknown metric, or no number after it.
    pub fn parse(text: &str, line: usize) -> Result<Self, LessonError> {
        // Two-character operators first, so `<=` is not read as `<`.
        const OPS: [(&str, Op); 6] = [
            ("<=", Op::AtMost),
            (">=", Op::AtLeast),
            ("==", Op::Equal),
            ("!=", Op::NotEqual),
            ("<", Op::Less),
            (">", Op::Greater),
        ];
        let found = OPS
            .iter()
            .filter_map(|&(sign, op)| text.find(sign).map(|at| (at, sign, op)))
            .min_by_key(|&(at, sign, _)| (at, core::cmp::Reverse(sign.len())));
        let Some((at, sign, op)) = found else {
            return Err(LessonError::at(
                line,
                format!("the condition “{text}” compares nothing: write it as `metric >= number` (<, <=, >, >=, ==, !=)"),
            ));
        };
        let name = text[..at].trim();
        let number = text[at + sign.len()..].trim();
        let quantity = if name.contains('.') {
            Quantity::Param(name.to_string())
        } else if Metrics::NUMBERS.contains(&name) {
            Quantity::Metric(name.to_string())
        } else {
            return Err(LessonError::at(
                line,
                format!(
                    "the condition “{text}” names `{name}`, which is no metric of a run: it takes {}, or a dotted parameter key",
                    Metrics::NUMBERS.join(", ")
                ),
            ));
        };
        let value = match number.parse::<f64>() {
            Ok(v) if v.is_finite() => Operand::Number(v),
            _ if matches!(quantity, Quantity::Param(_))
                && matches!(op, Op::Equal | Op::NotEqual)
                && is_word(number) =>
            {
                Operand::Word(number.to_string())
            }
            _ => {
                let takes = if matches!(quantity, Quantity::Param(_)) {
                    "which is no number (a word goes with == or != alone)"
                } else {
                    "which is no number"
                };
                return Err(LessonError::at(
                    line,
                    format!("the condition “{text}” compares `{name}` with “{number}”, {takes}"),
                ));
            }
        };
        Ok(Self {
            quantity,
            op,
            value,
            text: text.trim().to_string(),
            line,
        })
    }

    /// Whether the condition holds for a run whose metrics are `metrics` and
    /// whose parameters (as JSON) are `params`. A metric with no value yet
    /// (no time to goal before the goal) or a parameter that is no number
    /// does not hold.
    #[must_use]
    pub fn holds(&self, metrics: &Metrics, params: &serde_json::Value) -> bool {
        let param = |key: &str| {
            key.split('.').try_fold(params, |at, part| match at {
                serde_json::Value::Array(items) => items.get(part.parse::<usize>().ok()?),
                other => other.get(part),
            })
        };
        match (&self.quantity, &self.value) {
            (Quantity::Metric(name), Operand::Number(v)) => metrics
                .number(name)
                .flatten()
                .is_some_and(|x| self.op.holds(x, *v)),
            (Quantity::Param(key), Operand::Number(v)) => param(key)
                .and_then(serde_json::Value::as_f64)
                .is_some_and(|x| self.op.holds(x, *v)),
            (Quantity::Param(key), Operand::Word(w)) => param(key)
                .and_then(serde_json::Value::as_str)
                .is_some_and(|x| (x == w) == (self.op == Op::Equal)),
            (Quantity::Metric(_), Operand::Word(_)) => false,
        }
    }
}

impl Step {
    /// The parameters this step starts from: `base` (the lesson world's)
    /// with the step's `set` over them, checked as a scenario's are. Each
    /// step starts from `base`, not from where the last step ended, so a
    /// step's reset is always the same start.
    ///
    /// # Errors
    /// A key `base` does not have, or a value it cannot hold, named.
    pub fn config(
        &self,
        base: &crate::base::config::Config,
    ) -> Result<crate::base::config::Config, LessonError> {
        let wrong = |key: &str, why: String| {
            LessonError::at(
                self.line,
                format!("the step `{}` sets `{key}`: {why}", self.id),
            )
        };
        let mut params = serde_json::to_value(base).map_err(|e| wrong("", e.to_string()))?;
        for (key, value) in &self.set {
            let mut at = &mut params;
            for part in key.split('.') {
                at = match at {
                    serde_json::Value::Object(map) if map.contains_key(part) => &mut map[part],
                    serde_json::Value::Array(items) => match part
                        .parse::<usize>()
                        .ok()
                        .and_then(|i| items.get_mut(i))
                    {
                        Some(item) => item,
                        None => {
                            return Err(wrong(key, format!("`{part}` is no element of its list")))
                        }
                    },
                    _ => return Err(wrong(key, format!("the scenario has no `{part}` there"))),
                };
            }
            *at = value.clone();
        }
        let config: crate::base::config::Config =
            serde_json::from_value(params).map_err(|e| wrong("", e.to_string()))?;
        config.validate().map_err(|e| wrong(&e.key, e.message))?;
        Ok(config)
    }
}

impl Challenge {
    /// Whether every condition holds now.
    #[must_use]
    pub fn met(&self, metrics: &Metrics, params: &serde_json::Value) -> bool {
        self.require.iter().all(|c| c.holds(metrics, params))
    }
}

/// The header as written, before it is checked.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    title: String,
    scenario: Option<String>,
    link: Option<String>,
    #[serde(default)]
    figures: Vec<String>,
    #[serde(default)]
    step: Vec<StepHeader>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StepHeader {
    id: toml::Spanned<String>,
    controls: Option<Vec<String>>,
    #[serde(default)]
    lock: Vec<String>,
    #[serde(default)]
    set: toml::Table,
    overlays: Option<Vec<String>>,
    inspect: Option<usize>,
    #[serde(default)]
    challenge: Vec<ChallengeHeader>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ChallengeHeader {
    id: toml::Spanned<String>,
    require: Vec<toml::Spanned<String>>,
}

/// A translation's header: its title alone (everything else is the lesson's).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TranslationHeader {
    title: String,
}

/// A part of a lesson file and the line of the file it starts on.
type Part<'a> = (&'a str, usize);

/// Splits a lesson file into its header and its Markdown.
fn split(text: &str) -> Result<(Part<'_>, Part<'_>), LessonError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text.split_inclusive('\n');
    let first = lines.next().unwrap_or("");
    if first.trim_end() != "+++" {
        return Err(LessonError::at(
            1,
            "a lesson starts with a line `+++`, then its TOML header, then `+++`",
        ));
    }
    let start = first.len();
    let mut at = start;
    for line in lines {
        if line.trim_end() == "+++" {
            let header = &text[start..at];
            let body = &text[at + line.len()..];
            let body_line = line_of(text, at + line.len());
            return Ok(((header, 2), (body, body_line)));
        }
        at += line.len();
    }
    Err(LessonError::at(
        1,
        "the header opened by `+++` on line 1 is never closed by another `+++`",
    ))
}

/// Reads `header` (which starts at `first_line` of the file) as TOML.
fn read_header<T: serde::de::DeserializeOwned>(
    header: &str,
    first_line: usize,
) -> Result<T, LessonError> {
    toml::from_str(header).map_err(|e| LessonError {
        line: e.span().map(|s| line_of(header, s.start) + first_line - 1),
        message: e.message().trim().to_string(),
    })
}

/// A heading's level, text and id when the line is a heading that ends in
/// `{#id}`.
fn heading(line: &str) -> Option<(u8, &str, &str)> {
    let hashes = line.bytes().take_while(|&b| b == b'#').count();
    if !(1..=6).contains(&hashes) || !line[hashes..].starts_with(' ') {
        return None;
    }
    let rest = line[hashes..].trim();
    let open = rest.rfind("{#")?;
    let id = rest[open + 2..].strip_suffix('}')?;
    let level = u8::try_from(hashes).ok()?;
    Some((level, rest[..open].trim(), id))
}

/// The `{#id}` sections of `body` (which starts at `first_line`). Headings
/// inside fenced code blocks are text.
fn sections(body: &str, first_line: usize) -> Result<BTreeMap<String, Section>, LessonError> {
    let mut out: BTreeMap<String, Section> = BTreeMap::new();
    let mut current: Option<(String, Section)> = None;
    let mut fenced = false;
    for (n, raw) in body.lines().enumerate() {
        let line = first_line + n;
        let trimmed = raw.trim_start();
        if trimmed.starts_with("```") || trimmed.starts_with("~~~") {
            fenced = !fenced;
        }
        let found = if fenced { None } else { heading(raw) };
        if let Some((level, title, id)) = found {
            if !is_id(id) {
                return Err(LessonError::at(
                    line,
                    format!(
                        "`{{#{id}}}` is no id: use letters, digits and `-`, starting with a letter"
                    ),
                ));
            }
            if let Some(other) = out.get(id) {
                return Err(LessonError::at(
                    line,
                    format!(
                        "a second section `{{#{id}}}` (the first is on line {})",
                        other.line
                    ),
                ));
            }
            if let Some((done, section)) = current.take() {
                out.insert(done, section);
            }
            current = Some((
                id.to_string(),
                Section {
                    title: title.to_string(),
                    body: String::new(),
                    level,
                    line,
                },
            ));
        } else if let Some((_, section)) = current.as_mut() {
            section.body.push_str(raw);
            section.body.push('\n');
        } else if !raw.trim().is_empty() {
            return Err(LessonError::at(
                line,
                "text before the first section: every word belongs to a section whose heading ends in `{#id}`",
            ));
        }
    }
    if let Some((done, section)) = current {
        out.insert(done, section);
    }
    for section in out.values_mut() {
        section.body = section.body.trim().to_string();
    }
    Ok(out)
}

/// Whether `text` is a word a parameter may hold: letters, digits, `_` and `-`.
fn is_word(text: &str) -> bool {
    !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// Whether `id` is an id: a letter, then letters, digits and `-`.
fn is_id(id: &str) -> bool {
    id.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && id.chars().all(|c| c.is_ascii_alphanumeric() || c == '-')
}

/// `table` flattened to dotted keys (`{ tracking = { mode = "v2" } }` and
/// `{ "tracking.mode" = "v2" }` both give `tracking.mode`).
fn flatten(table: toml::Table, prefix: &str, out: &mut BTreeMap<String, serde_json::Value>) {
    for (key, value) in table {
        let key = if prefix.is_empty() {
            key
        } else {
            format!("{prefix}.{key}")
        };
        match value {
            toml::Value::Table(inner) => flatten(inner, &key, out),
            other => {
                let json = serde_json::to_value(other).unwrap_or(serde_json::Value::Null);
                out.insert(key, json);
            }
        }
    }
}

/// Whether `line` sets `name` as a TOML key: `name =`, `"name" =`, or
/// `….name =` in a dotted or inline key, not a word inside a value.
fn sets_key(line: &str, name: &str) -> bool {
    line.match_indices(name).any(|(at, _)| {
        let before = line[..at].chars().next_back();
        let after = line[at + name.len()..].trim_start_matches('"').trim_start();
        !before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            && after.starts_with('=')
            && !after.starts_with("==")
    })
}

/// Reads the header's steps and challenges, each id claimed once.
struct HeaderReader<'a> {
    /// The whole file.
    file: &'a str,
    /// The header's text.
    header: &'a str,
    /// The header's first line in the file.
    first_line: usize,
    /// Every id claimed so far, with its line.
    ids: BTreeMap<String, usize>,
}

impl HeaderReader<'_> {
    /// The file's line of a span of the header.
    fn line(&self, span: core::ops::Range<usize>) -> usize {
        line_of(self.header, span.start) + self.first_line - 1
    }

    /// Claims a step's or challenge's id: an id, and not used before.
    fn claim(&mut self, id: &toml::Spanned<String>) -> Result<(String, usize), LessonError> {
        let line = self.line(id.span());
        let name = id.get_ref().clone();
        if !is_id(&name) || name == "info" || name.ends_with("-hint") || name.ends_with("-done") {
            return Err(LessonError::at(
                line,
                format!("`{name}` is no id of a step or challenge: use letters, digits and `-`, starting with a letter (not `info`, nor ending in `-hint` or `-done`)"),
            ));
        }
        if let Some(first) = self.ids.insert(name.clone(), line) {
            return Err(LessonError::at(
                line,
                format!("the id `{name}` is used twice (first on line {first})"),
            ));
        }
        Ok((name, line))
    }

    /// A challenge, its conditions read.
    fn challenge(&mut self, challenge: &ChallengeHeader) -> Result<Challenge, LessonError> {
        let (id, line) = self.claim(&challenge.id)?;
        if challenge.require.is_empty() {
            return Err(LessonError::at(
                line,
                format!("the challenge `{id}` requires nothing: give it `require = [\"metric >= number\", …]`"),
            ));
        }
        let require = challenge
            .require
            .iter()
            .map(|c| Condition::parse(c.get_ref(), self.line(c.span())))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Challenge { id, require, line })
    }

    /// A step, its names of sections and overlays checked.
    fn step(&mut self, step: StepHeader) -> Result<Step, LessonError> {
        let (id, line) = self.claim(&step.id)?;
        let challenges = step
            .challenge
            .into_iter()
            .map(|c| self.challenge(&c))
            .collect::<Result<Vec<_>, _>>()?;
        for (field, names, known) in [
            ("controls", &step.controls, SECTIONS),
            ("overlays", &step.overlays, OVERLAYS),
        ] {
            if let Some(bad) = names
                .iter()
                .flatten()
                .find(|n| !known.contains(&n.as_str()))
            {
                return Err(LessonError::at(
                    Lesson::line_of_key(self.file, field, line),
                    format!(
                        "the step `{id}` {field}: `{bad}` is none of {}",
                        known.join(", ")
                    ),
                ));
            }
        }
        let mut set = BTreeMap::new();
        flatten(step.set, "", &mut set);
        Ok(Step {
            id,
            controls: step.controls,
            lock: step.lock,
            set,
            overlays: step.overlays,
            inspect: step.inspect,
            challenges,
            line,
        })
    }
}

impl Lesson {
    /// Reads a lesson file's text.
    ///
    /// # Errors
    /// A header that is not the lesson's TOML, no world or two, a step or
    /// challenge without an id or with one used twice, a condition that
    /// compares no metric, a step or challenge with no words, or a section
    /// that nothing names — each at its line.
    pub fn parse(text: &str) -> Result<Self, LessonError> {
        let ((header_text, header_line), (body, body_line)) = split(text)?;
        let header: Header = read_header(header_text, header_line)?;
        let world = match (header.scenario, header.link) {
            (Some(s), None) => Source::Scenario(s),
            (None, Some(l)) => Source::Link(l),
            _ => {
                return Err(LessonError::at(
                    header_line,
                    "a lesson names its world once: `scenario = \"…toml\"` or `link = \"…\"`",
                ))
            }
        };
        let mut reader = HeaderReader {
            file: text,
            header: header_text,
            first_line: header_line,
            ids: BTreeMap::new(),
        };
        let steps = header
            .step
            .into_iter()
            .map(|step| reader.step(step))
            .collect::<Result<Vec<_>, _>>()?;
        if steps.is_empty() {
            return Err(LessonError::at(
                header_line,
                "a lesson has at least one step: add `[[step]]` with an `id`",
            ));
        }
        let sections = sections(body, body_line)?;
        let lesson = Self {
            title: header.title,
            world,
            figures: header.figures,
            steps,
            sections,
        };
        lesson.check_words()?;
        Ok(lesson)
    }

    /// Every step and challenge has its section, and every section belongs
    /// to one (or is `info`, or a challenge's `-hint` or `-done`).
    fn check_words(&self) -> Result<(), LessonError> {
        for step in &self.steps {
            if !self.sections.contains_key(&step.id) {
                return Err(LessonError::at(
                    step.line,
                    format!(
                        "the step `{}` has no words: add a heading ending in `{{#{}}}`",
                        step.id, step.id
                    ),
                ));
            }
            for c in &step.challenges {
                if !self.sections.contains_key(&c.id) {
                    return Err(LessonError::at(
                        c.line,
                        format!(
                            "the challenge `{}` has no words: add a heading ending in `{{#{}}}`",
                            c.id, c.id
                        ),
                    ));
                }
            }
        }
        let challenge = |id: &str| self.challenges().any(|c| c.id == id);
        for (id, section) in &self.sections {
            let known = id == "info"
                || self.steps.iter().any(|s| &s.id == id)
                || challenge(id)
                || id.strip_suffix("-hint").is_some_and(challenge)
                || id.strip_suffix("-done").is_some_and(challenge);
            if !known {
                return Err(LessonError::at(
                    section.line,
                    format!("no step or challenge is called `{id}`: a section is `{{#info}}`, a step's or a challenge's id, or a challenge's id with `-hint` or `-done`"),
                ));
            }
        }
        Ok(())
    }

    /// Every challenge of every step, in order.
    pub fn challenges(&self) -> impl Iterator<Item = &Challenge> {
        self.steps.iter().flat_map(|s| s.challenges.iter())
    }

    /// This lesson in the words of `translation`, a file of the same
    /// sections in another language whose header holds only its `title`.
    ///
    /// # Errors
    /// A translation that misses a section of the lesson, has one the lesson
    /// does not, or whose header is more than a title — each at its line.
    pub fn translated(&self, translation: &str) -> Result<Self, LessonError> {
        let ((header_text, header_line), (body, body_line)) = split(translation)?;
        let header: TranslationHeader = read_header(header_text, header_line)?;
        let sections = sections(body, body_line)?;
        if let Some(id) = self.sections.keys().find(|id| !sections.contains_key(*id)) {
            return Err(LessonError {
                line: None,
                message: format!("the translation has no section `{{#{id}}}`"),
            });
        }
        if let Some((id, s)) = sections
            .iter()
            .find(|(id, _)| !self.sections.contains_key(*id))
        {
            return Err(LessonError::at(
                s.line,
                format!("the lesson has no section `{{#{id}}}`"),
            ));
        }
        Ok(Self {
            title: header.title,
            sections,
            ..self.clone()
        })
    }

    /// The line in `text` (this lesson's file) where `key` — a field of a
    /// step such as `lock`, or a dotted key of its `set` — is given, in the
    /// step at `step_line` or after: for a host's errors about it. The TOML
    /// reader keeps no place for a table's keys, so the line is found by the
    /// key's last part; the step's own line when it is not found.
    #[must_use]
    pub fn line_of_key(text: &str, key: &str, step_line: usize) -> usize {
        let last = key.rsplit('.').next().unwrap_or(key);
        text.lines()
            .enumerate()
            .skip(step_line.saturating_sub(1))
            .find(|(_, l)| sets_key(l, last))
            .map_or(step_line, |(n, _)| n + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    const GOOD: &str = r#"+++
title = "The U trap"
scenario = "../worlds/test11.toml"
figures = ["5.13"]

[[step]]
id = "watch"
controls = ["run", "overlays"]
lock = ["tracking.version"]
set = { tracking = { mode = "v2" }, "potential.leader.xi" = 2.5 }
inspect = 1

[[step.challenge]]
id = "out"
require = ["reached_goal >= 4", "links_broken == 0"]

[[step]]
id = "break"

[[step.challenge]]
id = "fail"
require = ["tracking.version <= 2", "time_to_goal_s<30"]
+++

# What it is {#info}
## Things to notice
Headings without an id stay in their section.

# Watch {#watch}
Drive the leader.
```
# not a heading {#nope}
```

## Out of the U {#out}
Bring all four out.

### Hint {#out-hint}
The track.

# Break it {#break}
## Fail {#fail}
Go.
"#;

    fn error(text: &str) -> LessonError {
        Lesson::parse(text).expect_err("refused")
    }

    #[test]
    fn a_lesson_reads_with_its_steps_challenges_and_words() {
        let lesson = Lesson::parse(GOOD).expect("reads");
        assert_eq!(lesson.title, "The U trap");
        assert_eq!(
            lesson.world,
            Source::Scenario("../worlds/test11.toml".into())
        );
        assert_eq!(lesson.steps.len(), 2);
        let watch = &lesson.steps[0];
        assert_eq!(watch.line, 7);
        assert_eq!(
            watch.set.get("tracking.mode"),
            Some(&serde_json::json!("v2"))
        );
        assert_eq!(
            watch.set.get("potential.leader.xi"),
            Some(&serde_json::json!(2.5))
        );
        assert_eq!(watch.inspect, Some(1));
        let out = &watch.challenges[0];
        assert_eq!((out.id.as_str(), out.line), ("out", 14));
        assert_eq!(out.require[0].op, Op::AtLeast);
        assert_eq!(
            out.require[1].quantity,
            Quantity::Metric("links_broken".into())
        );
        let fail = &lesson.steps[1].challenges[0];
        assert_eq!(
            fail.require[0].quantity,
            Quantity::Param("tracking.version".into())
        );
        assert_eq!(
            (fail.require[1].op, &fail.require[1].value),
            (Op::Less, &Operand::Number(30.0))
        );
        let info = &lesson.sections["info"];
        assert_eq!(
            (info.title.as_str(), info.level, info.line),
            ("What it is", 1, 25)
        );
        assert!(info.body.contains("## Things to notice"));
        assert!(
            lesson.sections["watch"].body.contains("{#nope}"),
            "fenced text is text"
        );
        assert!(!lesson.sections.contains_key("nope"));
        assert_eq!(lesson.sections["out-hint"].body, "The track.");
    }

    #[test]
    fn a_broken_lesson_is_refused_at_its_line() {
        let cases: [(String, Option<usize>, &str); 9] = [
            (
                "title = \"x\"\n".into(),
                Some(1),
                "starts with a line `+++`",
            ),
            ("+++\ntitle = \"x\"\n".into(), Some(1), "never closed"),
            (
                GOOD.replace("figures =", "figure ="),
                Some(4),
                "unknown field",
            ),
            (
                GOOD.replace("id = \"break\"", "id = \"watch\""),
                Some(18),
                "used twice (first on line 7)",
            ),
            (
                GOOD.replace("\"links_broken == 0\"", "\"links == 0\""),
                Some(15),
                "no metric of a run",
            ),
            (
                GOOD.replace("reached_goal >= 4", "reached_goal four"),
                Some(15),
                "compares nothing",
            ),
            (
                GOOD.replace("\"time_to_goal_s<30\"", "\"time_to_goal_s < soon\""),
                Some(22),
                "no number",
            ),
            (
                GOOD.replace("{#out}", ""),
                Some(14),
                "the challenge `out` has no words",
            ),
            (
                GOOD.replace("{#out-hint}", "{#in-hint}"),
                Some(38),
                "no step or challenge is called `in-hint`",
            ),
        ];
        for (text, line, says) in cases {
            let e = error(&text);
            assert_eq!(e.line, line, "{e}");
            assert!(e.message.contains(says), "{e} should say {says}");
        }
        let e = error(&GOOD.replace("\"overlays\"]", "\"overlay\"]"));
        assert_eq!(e.line, Some(8), "{e}");
        assert!(
            e.message.contains("`overlay` is none of run, controls"),
            "{e}"
        );
        let two_worlds = GOOD.replace("figures", "link = \"#s=x\"\nfigures");
        assert!(error(&two_worlds).message.contains("names its world once"));
        let no_steps = "+++\ntitle = \"x\"\nscenario = \"a.toml\"\n+++\n# x {#info}\n";
        assert!(error(no_steps).message.contains("at least one step"));
        let loose = GOOD.replace("# What it is {#info}", "Loose words.\n# What it is {#info}");
        assert!(error(&loose).message.contains("before the first section"));
    }

    #[test]
    fn a_step_sets_its_parameters_over_the_worlds() {
        let lesson = Lesson::parse(GOOD).expect("reads");
        let base = crate::base::config::Config::default();
        let config = lesson.steps[0].config(&base).expect("sets");
        assert_eq!(config.tracking.mode, crate::base::config::TrackingMode::V2);
        assert_eq!(config.potential.leader.xi, 2.5);
        assert_eq!(lesson.steps[1].config(&base).expect("nothing set"), base);
        let bad =
            Lesson::parse(&GOOD.replace("mode = \"v2\" }", "mood = \"v2\" }")).expect("reads");
        let e = bad.steps[0].config(&base).expect_err("no such key");
        assert!(
            e.message.contains("`tracking.mood`") && e.line == Some(7),
            "{e}"
        );
        let bad =
            Lesson::parse(&GOOD.replace("mode = \"v2\" }", "mode = \"v7\" }")).expect("reads");
        let e = bad.steps[0].config(&base).expect_err("no such mode");
        assert!(e.message.contains("v7"), "{e}");
    }

    #[test]
    fn a_translation_replaces_the_words_and_must_have_every_section() {
        let lesson = Lesson::parse(GOOD).expect("reads");
        let pt = "+++\ntitle = \"A armadilha em U\"\n+++\n# O que é {#info}\nx\n# Observe {#watch}\n## Saia do U {#out}\n### Dica {#out-hint}\n# Quebre {#break}\n## Falhe {#fail}\n";
        let translated = lesson.translated(pt).expect("complete");
        assert_eq!(translated.title, "A armadilha em U");
        assert_eq!(translated.sections["out"].title, "Saia do U");
        assert_eq!(translated.steps, lesson.steps);
        let missing = lesson
            .translated(&pt.replace("### Dica {#out-hint}\n", ""))
            .expect_err("a gap");
        assert!(missing.message.contains("`{#out-hint}`"), "{missing}");
        let extra = lesson
            .translated(&format!("{pt}# Mais {{#more}}\n"))
            .expect_err("extra");
        assert_eq!(extra.line, Some(11), "{extra}");
        let header = lesson
            .translated(&pt.replace("title", "scenario = \"x\"\ntitle"))
            .expect_err("header");
        assert!(header.message.contains("unknown field"), "{header}");
    }

    #[test]
    fn a_condition_holds_on_the_metrics_and_parameters_it_names() {
        let metrics = Metrics {
            scenario: String::new(),
            steps: 100,
            time_s: 1.0,
            robots: 4,
            reached_goal: Some(4),
            robot_collisions: 0,
            obstacle_collisions: 0,
            min_separation_m: None,
            min_obstacle_clearance_m: None,
            final_energy: 0.0,
            trajectory_hash: String::new(),
            faults: 0,
            halted: None,
            tracking_at_end: 0,
            blind_returns_to_leader: 0,
            blind_returns_without_repulsion: 0,
            trap_entries: None,
            formation_error_m: None,
            control_effort: 0.0,
            path_length_m: 0.0,
            time_to_goal_s: None,
            links_broken: 2,
            safety_interventions: 0,
            safety_infeasible: 0,
        };
        let params = serde_json::json!({ "tracking": { "version": 2, "mode": "v2" }, "goal": { "center": [3.0, 4.0] } });
        let holds = |text: &str| {
            Condition::parse(text, 1)
                .expect("reads")
                .holds(&metrics, &params)
        };
        assert!(holds("reached_goal >= 4"));
        assert!(!holds("reached_goal > 4"));
        assert!(holds("links_broken != 0") && !holds("links_broken == 0"));
        assert!(!holds("time_to_goal_s < 1e9"), "no value yet: not met");
        assert!(holds("tracking.version == 2") && holds("goal.center.1 >= 4"));
        assert!(!holds("tracking.nothing == 2"), "no such key: not met");
        assert!(holds("tracking.mode == v2") && !holds("tracking.mode != v2"));
        assert!(!holds("tracking.mode == v3") && holds("tracking.mode != v3"));
        for (text, says) in [
            ("tracking.mode >= v2", "a word goes with == or != alone"),
            ("links_broken == none", "which is no number"),
        ] {
            let e = Condition::parse(text, 3).expect_err("refused");
            assert!(e.message.contains(says) && e.line == Some(3), "{e}");
        }
        let c = Challenge {
            id: "c".into(),
            require: vec![
                Condition::parse("reached_goal >= 4", 1).expect("reads"),
                Condition::parse("links_broken == 0", 1).expect("reads"),
            ],
            line: 1,
        };
        assert!(!c.met(&metrics, &params), "every condition at once");
    }
}
