//! `formica lesson check FILE…`: a lesson file read and checked against its
//! world — its scenario loads (or its link opens), each step's settings are
//! keys of that scenario holding values they can take, its locks and the
//! parameters its challenges compare are real keys, the robot it inspects
//! exists, and its translations have every section.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use formica_core::config::Config;
use formica_core::lesson::Step;
use formica_core::lesson::{Lesson, LessonError, Operand, Quantity, Source, LANGUAGES};
use formica_core::limits::Limit;
use formica_core::metrics::MetricsRecorder;
use formica_core::scenario::ScenarioError;
use formica_core::session::Session;
use formica_core::share::Shared;

use crate::settings::{self, Key, KeyType};

/// `formica lesson` and its helpers; `formica lesson ID --html OUT.html`
/// writes a lesson as one page (the [`crate::offline`] module).
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct LessonCommand {
    /// What to do.
    #[command(subcommand)]
    pub action: Option<LessonAction>,
    /// A built-in lesson's id (u-trap, potentials, …) or a lesson file
    /// (ID.md, its ID.pt.md beside it), to write with --html.
    #[arg(value_name = "ID", required = true, requires = "html")]
    pub lesson: Option<String>,
    /// Write the lesson as one self-contained HTML file here: the page, its
    /// module and the lesson, to open from file:// with no network.
    #[arg(long, value_name = "OUT.html")]
    pub html: Option<PathBuf>,
    /// The page's folder, with its built module in pkg/ (default: web).
    #[arg(long, value_name = "DIR", default_value = "web")]
    pub web: PathBuf,
}

/// What `formica lesson` does.
#[derive(Debug, clap::Subcommand)]
pub enum LessonAction {
    /// Check lesson files: they read, their world loads, their settings,
    /// locks and challenges name real keys and metrics, their translations
    /// are whole. Errors name the file and line.
    Check {
        /// Lesson files (`lessons/*.md`; a translation `ID.pt.md` beside
        /// one is checked with it).
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// Play one step of a lesson as a student would who changed the
    /// parameters `--set` names, and say when each of its challenges was met.
    Play {
        /// The lesson file.
        file: PathBuf,
        /// The step's id.
        #[arg(long)]
        step: String,
        /// A parameter the student changes at the step's start (dotted, as
        /// in `formica run --set`); may be given again.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Steps to run (default: the scenario's `steps`).
        #[arg(long)]
        steps: Option<u64>,
    },
}

/// A lesson that passed its checks, and what was found beside it.
#[derive(Debug)]
pub struct Checked {
    /// The lesson.
    pub lesson: Lesson,
    /// The languages its words were found in besides English.
    pub languages: Vec<&'static str>,
    /// Its world.
    pub start: Start,
}

/// An error at `line` of the lesson `file`.
fn at(file: &Path, line: usize, message: impl Into<String>) -> ScenarioError {
    ScenarioError {
        file: file.to_path_buf(),
        line: Some(line),
        key: None,
        message: message.into(),
    }
}

fn from_lesson(file: &Path, e: LessonError) -> ScenarioError {
    ScenarioError {
        file: file.to_path_buf(),
        line: e.line,
        key: None,
        message: e.message,
    }
}

/// The text of a lesson file, read within the scenario file limit.
fn read_text(path: &Path) -> Result<String, ScenarioError> {
    let bytes = formica_core::capped::read(path, Limit::ScenarioFileBytes)
        .map_err(|e| ScenarioError::file(path, e))?;
    String::from_utf8(bytes).map_err(|_| ScenarioError::file(path, "is not UTF-8 text"))
}

/// The path of `file`'s translation into `language`: `ID.pt.md` beside `ID.md`.
#[must_use]
pub fn translation_path(file: &Path, language: &str) -> PathBuf {
    let stem = file.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    file.with_file_name(format!("{stem}.{language}.md"))
}

/// A lesson's world at its start: the parameters and the painted map a
/// session starts from, and the recorded inputs of a link.
#[derive(Clone, Debug)]
pub struct Start {
    /// What the session starts from (a scenario's has no inputs).
    pub shared: Shared,
    /// Followers in the world.
    pub robots: usize,
}

/// The world of `lesson` (read from `text`, the file `file`).
fn world_of(file: &Path, text: &str, lesson: &Lesson) -> Result<Start, ScenarioError> {
    let line = |key: &str| {
        text.lines()
            .position(|l| l.trim_start().starts_with(key))
            .map_or(1, |n| n + 1)
    };
    let shared = match &lesson.world {
        Source::Scenario(path) => {
            let full = file.parent().unwrap_or(Path::new(".")).join(path);
            let bad = |e: ScenarioError| at(file, line("scenario"), format!("its scenario: {e}"));
            let shared = formica_core::scenario::load_shared(&full).map_err(bad)?;
            Shared {
                steps: u64::from(shared.config.steps),
                ..shared
            }
        }
        Source::Link(link) => formica_core::share::decode(link)
            .map_err(|e| at(file, line("link"), format!("its link: {e}")))?,
    };
    let session = Session::from_shared(shared.clone()).map_err(|e| {
        at(
            file,
            line("scenario").min(line("link")),
            format!("its world: {e}"),
        )
    })?;
    Ok(Start {
        robots: session.sim().robot_count(),
        shared,
    })
}

/// Reads and checks the lesson at `file`.
///
/// # Errors
/// The first thing wrong, with the file and line.
pub fn check(file: &Path) -> Result<Checked, ScenarioError> {
    let text = read_text(file)?;
    let lesson = Lesson::parse(&text).map_err(|e| from_lesson(file, e))?;
    let start = world_of(file, &text, &lesson)?;
    let robots = start.robots;
    let base = settings::parameters(&start.shared.config)
        .map_err(|e| ScenarioError::file(file, e.to_string()))?;
    for step in &lesson.steps {
        let line_of = |key: &str| Lesson::line_of_key(&text, key, step.line);
        let mut keys = Vec::new();
        for (name, value) in &step.set {
            let wrong = |e: settings::SettingError| {
                at(
                    file,
                    line_of(name),
                    format!("the step `{}` sets {e}", step.id),
                )
            };
            let key = Key::resolve(&base, name).map_err(wrong)?;
            settings::check_type(&base, &key, value).map_err(wrong)?;
            keys.push((key, value));
        }
        let pairs: Vec<_> = keys.iter().map(|(k, v)| (k, *v)).collect();
        settings::configure(&base, &pairs).map_err(|e| {
            at(
                file,
                step.line,
                format!("the step `{}`'s settings together: {e}", step.id),
            )
        })?;
        for name in &step.lock {
            Key::resolve(&base, name).map_err(|e| {
                at(
                    file,
                    line_of("lock"),
                    format!("the step `{}` locks {e}", step.id),
                )
            })?;
        }
        if let Some(i) = step.inspect.filter(|&i| i >= robots) {
            return Err(at(
                file,
                line_of("inspect"),
                format!(
                    "the step `{}` inspects robot {i}, but its world has {robots} followers (numbered from 0)",
                    step.id
                ),
            ));
        }
        for challenge in &step.challenges {
            for condition in &challenge.require {
                let Quantity::Param(name) = &condition.quantity else {
                    continue;
                };
                let wrong = |why: String| {
                    at(
                        file,
                        condition.line,
                        format!("the challenge `{}` compares {why}", challenge.id),
                    )
                };
                let key = Key::resolve(&base, name).map_err(|e| wrong(e.to_string()))?;
                match (&condition.value, key.kind()) {
                    (Operand::Number(_), KeyType::Number | KeyType::Integer) => {}
                    (Operand::Word(word), KeyType::Word) => {
                        // A word the key cannot hold would never match: refuse it.
                        key.parse(word)
                            .and_then(|v| settings::check_type(&base, &key, &v))
                            .map_err(|e| wrong(e.to_string()))?;
                    }
                    (Operand::Number(_), _) => {
                        return Err(wrong(format!("`{name}`, which holds no number")));
                    }
                    (Operand::Word(_), _) => {
                        return Err(wrong(format!("`{name}` with a word, but it holds none")));
                    }
                }
            }
        }
    }
    let mut languages = Vec::new();
    for &language in LANGUAGES {
        let path = translation_path(file, language);
        if path.exists() {
            let words = read_text(&path)?;
            lesson
                .translated(&words)
                .map_err(|e| from_lesson(&path, e))?;
            languages.push(language);
        }
    }
    Ok(Checked {
        lesson,
        languages,
        start,
    })
}

/// `n` and `noun`, plural unless one.
fn counted(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// Runs `formica lesson`, returning what it prints.
///
/// # Errors
/// The first lesson refused, named with its file and line.
pub fn command(action: &LessonAction) -> Result<String, ScenarioError> {
    match action {
        LessonAction::Check { files } => {
            let mut out = String::new();
            for file in files {
                let checked = check(file)?;
                let challenges = checked.lesson.challenges().count();
                let words = if checked.languages.is_empty() {
                    "in English only".to_owned()
                } else {
                    format!("in English and {}", checked.languages.join(", "))
                };
                let _ = writeln!(
                    out,
                    "{}: “{}”: {}, {}, {}, {words}",
                    file.display(),
                    checked.lesson.title,
                    counted(checked.lesson.steps.len(), "step"),
                    counted(challenges, "challenge"),
                    counted(checked.start.robots, "follower"),
                );
            }
            Ok(out)
        }
        LessonAction::Play {
            file,
            step,
            set,
            steps,
        } => {
            let mut out = String::new();
            for m in play(file, step, set, *steps)? {
                let _ = match m.at_s {
                    Some(t) => writeln!(out, "{}: met at {t:.2} s", m.id),
                    None => writeln!(out, "{}: not met", m.id),
                };
            }
            Ok(out)
        }
    }
}

/// When a challenge was first met in a played step.
#[derive(Clone, Debug, PartialEq)]
pub struct Met {
    /// The challenge's id.
    pub id: String,
    /// The simulated time it was first met at, seconds; `None`: never.
    pub at_s: Option<f64>,
}

/// The parameters a step starts from: the world's, with the step's `set`
/// over them, then the student's `changes`.
///
/// # Errors
/// A change that names no key or a value it cannot hold.
pub fn step_config(
    start: &Start,
    step: &Step,
    changes: &[String],
) -> Result<Config, settings::SettingError> {
    let base = settings::parameters(&start.shared.config)?;
    let mut keys = Vec::new();
    for (name, value) in &step.set {
        keys.push((Key::resolve(&base, name)?, value.clone()));
    }
    for text in changes {
        let (name, value) = settings::split_assignment(text)?;
        let key = Key::resolve(&base, name)?;
        let value = key.parse(value)?;
        keys.push((key, value));
    }
    let pairs: Vec<_> = keys.iter().map(|(k, v)| (k, v)).collect();
    settings::configure(&base, &pairs)
}

/// Plays step `step_id` of the lesson at `file` for `steps` steps (the
/// scenario's by default) with the student's `changes`, checking every
/// challenge of the step after every step as the page does.
///
/// # Errors
/// A lesson that does not check, no such step, or a change refused.
pub fn play(
    file: &Path,
    step_id: &str,
    changes: &[String],
    steps: Option<u64>,
) -> Result<Vec<Met>, ScenarioError> {
    let checked = check(file)?;
    let Some(step) = checked.lesson.steps.iter().find(|s| s.id == step_id) else {
        let ids: Vec<_> = checked.lesson.steps.iter().map(|s| s.id.as_str()).collect();
        return Err(ScenarioError::file(
            file,
            format!("no step `{step_id}`: the lesson has {}", ids.join(", ")),
        ));
    };
    let config = step_config(&checked.start, step, changes)
        .map_err(|e| ScenarioError::file(file, format!("--set: {e}")))?;
    let steps = steps.unwrap_or(u64::from(config.steps));
    let mut shared = checked.start.shared;
    shared.config = config;
    let mut session =
        Session::from_shared(shared).map_err(|e| ScenarioError::file(file, e.to_string()))?;
    let params = settings::parameters(session.config())
        .map_err(|e| ScenarioError::file(file, e.to_string()))?;
    let mut recorder = MetricsRecorder::new(session.sim());
    let mut met: Vec<Met> = step
        .challenges
        .iter()
        .map(|c| Met {
            id: c.id.clone(),
            at_s: None,
        })
        .collect();
    for _ in 0..steps {
        session
            .step()
            .map_err(|e| ScenarioError::file(file, e.to_string()))?;
        recorder.observe(session.sim());
        let metrics = recorder.finish(session.sim(), 0);
        for (challenge, m) in step.challenges.iter().zip(&mut met) {
            if m.at_s.is_none() && challenge.met(&metrics, &params) {
                m.at_s = Some(session.sim().time());
            }
        }
        if met.iter().all(|m| m.at_s.is_some()) || session.sim().halted().is_some() {
            break;
        }
    }
    Ok(met)
}
