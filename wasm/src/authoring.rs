//! "Save as lesson step": the page as it is now — its world as painted, the
//! parameters changed, the overlays and sections shown, the locks chosen,
//! the robot inspected — written as a lesson file a teacher edits. In free
//! play it is a new lesson of one step whose world is a share link; while a
//! lesson is played it is that lesson with one step more. The text is made
//! with the core's lesson names and read back by [`Lesson::parse`] before it
//! is handed out, so a saved file is always one `formica lesson check` reads.

use std::fmt::Write as _;

use formica_core::config::Config;
use formica_core::lesson::{Lesson, OVERLAYS, SECTIONS};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use wasm_bindgen::prelude::*;

use crate::lessons::{files, LessonWorld};
use crate::{js_err, Formica};

/// The keys of the parameters that are the scenario's identity, not a
/// setting a step can change (`formica lesson check` refuses them too).
const FIXED: &[&str] = &["name", "world"];

/// The step a draft adds, as the page shows it now.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct StepDraft {
    /// Parameters changed from the world's, by dotted key.
    pub(crate) set: Vec<(String, Value)>,
    /// Parameters changed to "none", which a lesson cannot set.
    pub(crate) cleared: Vec<String>,
    /// The page's sections shown.
    pub(crate) controls: Vec<String>,
    /// The overlays drawn.
    pub(crate) overlays: Vec<String>,
    /// The parameters locked.
    pub(crate) lock: Vec<String>,
    /// The robot inspected.
    pub(crate) inspect: Option<usize>,
}

/// The parameters of `now` that differ from `base`, by dotted key: a table
/// is compared key by key, anything else (a list too) whole.
pub(crate) fn changes(base: &Value, now: &Value) -> Changes {
    fn walk(
        base: Option<&Value>,
        now: &Value,
        key: &str,
        set: &mut Vec<(String, Value)>,
        cleared: &mut Vec<String>,
    ) {
        match (base, now) {
            (Some(Value::Object(a)), Value::Object(b)) => {
                for (k, v) in b {
                    let dotted = if key.is_empty() {
                        k.clone()
                    } else {
                        format!("{key}.{k}")
                    };
                    if key.is_empty() && FIXED.contains(&k.as_str()) {
                        continue;
                    }
                    walk(a.get(k), v, &dotted, set, cleared);
                }
            }
            (Some(a), b) if a == b => {}
            (_, Value::Null) => cleared.push(key.to_owned()),
            (_, b) => set.push((key.to_owned(), b.clone())),
        }
    }
    let (mut set, mut cleared) = (Vec::new(), Vec::new());
    walk(Some(base), now, "", &mut set, &mut cleared);
    (set, cleared)
}

/// `s` as a TOML basic string.
fn toml_string(s: &str) -> String {
    let mut out = String::from('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", u32::from(c));
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// A key part, bare when TOML takes it bare.
fn toml_key(part: &str) -> String {
    let bare = !part.is_empty()
        && part
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare {
        part.to_owned()
    } else {
        toml_string(part)
    }
}

/// `v` as an inline TOML value; `None` when it holds a null, which TOML has
/// no word for.
fn toml_value(v: &Value) -> Option<String> {
    Some(match v {
        Value::Null => return None,
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => match (n.as_i64(), n.as_u64(), n.as_f64()) {
            (Some(i), _, _) => i.to_string(),
            (None, Some(u), _) => u.to_string(),
            // Rust's shortest round-trip form, always with a `.` or an
            // exponent, so the value reads back as the same float.
            (None, None, Some(f)) => format!("{f:?}"),
            (None, None, None) => return None,
        },
        Value::String(s) => toml_string(s),
        Value::Array(items) => {
            let items: Option<Vec<_>> = items.iter().map(toml_value).collect();
            format!("[{}]", items?.join(", "))
        }
        Value::Object(map) => {
            let items: Option<Vec<_>> = map
                .iter()
                .map(|(k, v)| toml_value(v).map(|v| format!("{} = {v}", toml_key(k))))
                .collect();
            format!("{{ {} }}", items?.join(", "))
        }
    })
}

/// A list of words as a TOML array.
fn toml_list(words: &[String]) -> String {
    let items: Vec<_> = words.iter().map(|w| toml_string(w)).collect();
    format!("[{}]", items.join(", "))
}

/// The first of `stem`, `stem-2`, `stem-3`, … that `taken` does not hold.
fn fresh_id(stem: &str, taken: &[String]) -> String {
    // Among taken.len() + 1 candidates one is free.
    (1..=taken.len() + 1)
        .map(|n| {
            if n == 1 {
                stem.to_owned()
            } else {
                format!("{stem}-{n}")
            }
        })
        .find(|id| !taken.contains(id))
        .unwrap_or_else(|| stem.to_owned())
}

/// The `[[step]]` block of `draft`, with the ids `step` and `challenge`.
fn step_block(draft: &StepDraft, step: &str, challenge: &str) -> Result<String, String> {
    for name in &draft.controls {
        if !SECTIONS.contains(&name.as_str()) {
            return Err(format!("`{name}` is no section of the page"));
        }
    }
    for name in &draft.overlays {
        if !OVERLAYS.contains(&name.as_str()) {
            return Err(format!("`{name}` is no overlay"));
        }
    }
    let mut out = String::new();
    let _ = writeln!(out, "[[step]]");
    let _ = writeln!(
        out,
        "id = {}   # its words are the section {{#{step}}} below",
        toml_string(step)
    );
    let _ = writeln!(
        out,
        "# The page's sections shown: any of {}.",
        SECTIONS.join(", ")
    );
    let _ = writeln!(out, "controls = {}", toml_list(&draft.controls));
    let _ = writeln!(out, "# The overlays drawn: any of {}.", OVERLAYS.join(", "));
    let _ = writeln!(out, "overlays = {}", toml_list(&draft.overlays));
    let _ = writeln!(out, "# Parameters the student sees but cannot change.");
    let _ = writeln!(out, "lock = {}", toml_list(&draft.lock));
    match draft.inspect {
        Some(i) => {
            let _ = writeln!(
                out,
                "inspect = {i}   # the follower the inspector opens on, from 0"
            );
        }
        None => {
            let _ = writeln!(
                out,
                "# inspect = 0   # the follower the inspector opens on, from 0"
            );
        }
    }
    let _ = writeln!(
        out,
        "# The parameters at the step's start, over the world's: the ones changed\n# when this step was saved. Add, change or remove keys (dotted, as\n# `formica run --set` takes them)."
    );
    let _ = writeln!(out, "[step.set]");
    for (key, value) in &draft.set {
        let Some(text) = toml_value(value) else {
            continue;
        };
        let dotted: Vec<_> = key.split('.').map(toml_key).collect();
        let _ = writeln!(out, "{} = {text}", dotted.join("."));
    }
    for key in &draft.cleared {
        let _ = writeln!(
            out,
            "# `{key}` was changed to none, which a lesson cannot set: give the world with it unset."
        );
    }
    let _ = writeln!(
        out,
        "\n# What the step asks for: every condition must hold at one moment. A\n# condition compares a metric of the run (time_s, reached_goal,\n# robot_collisions, min_separation_m, formation_error_m, links_broken, …)\n# or a dotted parameter key with a number (or, with == and !=, a word).\n# `formica lesson play lesson.md --step {step} --set KEY=VALUE` tries it."
    );
    let _ = writeln!(out, "[[step.challenge]]");
    let _ = writeln!(
        out,
        "id = {}   # its words are {{#{challenge}}}, {{#{challenge}-hint}}, {{#{challenge}-done}}",
        toml_string(challenge)
    );
    let _ = writeln!(
        out,
        "require = [\"time_s >= 30\", \"robot_collisions == 0\"]"
    );
    Ok(out)
}

/// The Markdown sections of the step `step` and its challenge `challenge`.
fn step_words(step: &str, challenge: &str) -> String {
    format!(
        "# The step's title {{#{step}}}\n\nWhat the student reads in this step: what to look at, and what to\nchange or try.\n\n## The challenge's title {{#{challenge}}}\n\nWhat the student is asked to do.\n\n### Hint {{#{challenge}-hint}}\n\nA hint, shown when the student asks for one (or remove this section).\n\n### Done {{#{challenge}-done}}\n\nWhat meeting the challenge shows (or remove this section).\n"
    )
}

/// Checks that `text` reads as a lesson whose step `step` starts from
/// `base` with its settings.
fn verified(text: String, step: &str, base: &Config) -> Result<String, String> {
    let lesson =
        Lesson::parse(&text).map_err(|e| format!("the lesson made does not read ({e})"))?;
    let made = lesson
        .steps
        .iter()
        .find(|s| s.id == step)
        .ok_or_else(|| format!("the lesson made has no step `{step}`"))?;
    made.config(base)
        .map_err(|e| format!("the step made does not start ({e})"))?;
    Ok(text)
}

/// A new lesson of one step, `draft`, on the world of the share link `link`
/// (whose parameters are `base`).
pub(crate) fn new_lesson(
    title: &str,
    link: &str,
    draft: &StepDraft,
    base: &Config,
) -> Result<String, String> {
    let (step, challenge) = ("my-step", "my-challenge");
    let mut out = String::from("+++\n");
    let _ = writeln!(
        out,
        "# A lesson saved by Formica's \"Save as lesson step\". Edit it: its title,\n# the step's settings and its challenge here, the words below.\n# `formica lesson check lesson.md` names the line of anything wrong;\n# lessons/README.md is the format's guide."
    );
    let _ = writeln!(out, "title = {}", toml_string(title));
    let _ = writeln!(
        out,
        "# The world as painted when this was saved, as a share link. Or name a\n# scenario file instead: scenario = \"../worlds/NAME.toml\"."
    );
    let _ = writeln!(out, "link = {}", toml_string(link));
    let _ = writeln!(
        out,
        "# figures = [\"5.18\"]   # the thesis' figures it follows"
    );
    out.push('\n');
    out.push_str(&step_block(draft, step, challenge)?);
    out.push_str("+++\n\n# About this lesson {#info}\n\nWhat it is, how it works, things to notice and things to try.\n\n");
    out.push_str(&step_words(step, challenge));
    verified(out, step, base)
}

/// Where the header of the lesson file `text` ends: the start of its
/// closing `+++` line.
fn header_end(text: &str) -> Option<usize> {
    let mut at = 0;
    for (n, line) in text.split_inclusive('\n').enumerate() {
        if n > 0 && line.trim_end() == "+++" {
            return Some(at);
        }
        at += line.len();
    }
    None
}

/// The lesson file `text` with the step `draft` after its last (its world
/// is the lesson's, whose parameters are `base`).
pub(crate) fn with_step(text: &str, draft: &StepDraft, base: &Config) -> Result<String, String> {
    let lesson = Lesson::parse(text).map_err(|e| format!("the lesson does not read ({e})"))?;
    let mut taken: Vec<String> = lesson.sections.keys().cloned().collect();
    for s in &lesson.steps {
        taken.push(s.id.clone());
        taken.extend(s.challenges.iter().map(|c| c.id.clone()));
    }
    let step = fresh_id("my-step", &taken);
    taken.push(step.clone());
    let challenge = fresh_id("my-challenge", &taken);
    let end = header_end(text).ok_or("the lesson's header has no end")?;
    let (head, rest) = text.split_at(end);
    let mut out = head.to_owned();
    if !out.ends_with('\n') {
        out.push('\n');
    }
    out.push_str(
        "\n# A step added by \"Save as lesson step\". It starts from the lesson's world\n# (a lesson has one): strokes painted while saving it are not kept.\n",
    );
    out.push_str(&step_block(draft, &step, &challenge)?);
    out.push_str(rest);
    if !out.ends_with('\n') {
        out.push('\n');
    }
    out.push('\n');
    out.push_str(&step_words(&step, &challenge));
    verified(out, &step, base)
}

/// What the page says of itself when it saves a step.
#[derive(Deserialize)]
struct View {
    /// The sections shown.
    #[serde(default)]
    controls: Vec<String>,
    /// The overlays drawn.
    #[serde(default)]
    overlays: Vec<String>,
    /// The parameters to lock.
    #[serde(default)]
    lock: Vec<String>,
}

impl Formica {
    /// The parameters the saved step starts from before its settings, and
    /// the text of the lesson played (`None` in free play): the lesson's
    /// world's, or the run's start.
    fn draft_base(&self) -> Result<(Config, Option<String>), String> {
        let Some(run) = &self.lesson else {
            return Ok((self.session.shared().config, None));
        };
        let files = files(&run.id)?;
        let lesson = Lesson::parse(&files.text).map_err(|e| format!("lesson `{}`: {e}", run.id))?;
        let world =
            LessonWorld::of(&lesson, &format!("lesson `{}`", run.id)).map_err(|e| e.message)?;
        Ok((world.base().clone(), Some(files.text)))
    }

    /// The parameters changed now from where a saved step would start.
    fn draft_changes(&self) -> Result<Changes, String> {
        let (base, _) = self.draft_base()?;
        let base = serde_json::to_value(&base).map_err(|e| e.to_string())?;
        let now = serde_json::to_value(self.session.config()).map_err(|e| e.to_string())?;
        Ok(changes(&base, &now))
    }
}

/// The parameters a saved step sets (dotted key and value), and the optional
/// ones it leaves empty (set to nothing now).
type Changes = (Vec<(String, Value)>, Vec<String>);

#[wasm_bindgen]
impl Formica {
    /// The dotted keys of the parameters changed from where a saved step
    /// would start (the run's start; in a lesson, the lesson's world), and
    /// the locks of the lesson step played: the keys the page offers to lock.
    ///
    /// # Errors
    /// None in practice (plain data).
    #[wasm_bindgen(js_name = draftKeys)]
    pub fn draft_keys(&self) -> Result<JsValue, JsError> {
        let (set, _) = self.draft_changes().map_err(|e| JsError::new(&e))?;
        let changed: Vec<String> = set.into_iter().map(|(k, _)| k).collect();
        let locked: Vec<String> = self
            .lesson
            .as_ref()
            .map(|run| run.step.lock.clone())
            .unwrap_or_default();
        // Plain objects and arrays, not `Map`s: the page reads `.changed`.
        serde_json::json!({ "changed": changed, "locked": locked })
            .serialize(&serde_wasm_bindgen::Serializer::json_compatible())
            .map_err(js_err)
    }

    /// The page now as a lesson file (its text): in free play a lesson of
    /// one step on the world as painted (a share link), its `set` the
    /// parameters changed since the run's start; while a lesson is played,
    /// that lesson with this step after its last, its `set` the parameters
    /// changed from the lesson's world's. `view` is the page's side:
    /// `{ controls, overlays, lock }` (names and dotted keys).
    ///
    /// # Errors
    /// A view that names no section or overlay, or a lesson that does not
    /// read back (a bug), named.
    #[wasm_bindgen(js_name = lessonDraft)]
    pub fn lesson_draft(&self, view: JsValue) -> Result<String, JsError> {
        let view: View = serde_wasm_bindgen::from_value(view)
            .map_err(|e| JsError::new(&format!("the page's view: {e}")))?;
        let (base, lesson) = self.draft_base().map_err(|e| JsError::new(&e))?;
        let (set, cleared) = self.draft_changes().map_err(|e| JsError::new(&e))?;
        let draft = StepDraft {
            set,
            cleared,
            controls: view.controls,
            overlays: view.overlays,
            lock: view.lock,
            inspect: usize::try_from(self.selected()).ok(),
        };
        let made = if let Some(text) = lesson {
            with_step(&text, &draft, &base)
        } else {
            // The world as painted now, at step 0 under the run's start
            // parameters, with nothing recorded: the drive is the
            // student's to make.
            let shared = formica_core::share::Shared {
                steps: u64::from(base.steps),
                config: base.clone(),
                map: self.session.map().clone(),
                resume: None,
                events: Vec::new(),
            };
            let link = formica_core::share::encode(&shared);
            let name = &self.session.config().name;
            let title = if name.is_empty() {
                "My lesson".to_owned()
            } else {
                format!("My lesson on {name}")
            };
            new_lesson(&title, &link, &draft, &base)
        };
        made.map_err(|e| JsError::new(&e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> Config {
        Config::default()
    }

    fn draft() -> StepDraft {
        let mut now = serde_json::to_value(base()).expect("json");
        now["potential"]["leader"]["xi"] = serde_json::json!(2.5);
        now["tracking"]["mode"] = serde_json::json!("v3");
        let (set, cleared) = changes(&serde_json::to_value(base()).expect("json"), &now);
        StepDraft {
            set,
            cleared,
            controls: vec!["run".into(), "params".into()],
            overlays: vec!["links".into(), "tracklog".into()],
            lock: vec!["goal.radius".into()],
            inspect: Some(1),
        }
    }

    #[test]
    fn only_the_changed_parameters_are_set() {
        let d = draft();
        let keys: Vec<_> = d.set.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(keys, ["potential.leader.xi", "tracking.mode"]);
        assert!(d.cleared.is_empty());
    }

    #[test]
    fn a_new_lesson_reads_back_with_its_step() {
        let link = formica_core::share::encode(&formica_core::share::Shared {
            resume: None,
            steps: 100,
            config: base(),
            map: {
                let mut m = formica_core::bitmap::ClassMap::new(40, 30).expect("size");
                m.set(10, 10, formica_core::bitmap::PixelClass::Leader);
                m.set(20, 10, formica_core::bitmap::PixelClass::Robot);
                m
            },
            events: Vec::new(),
        });
        let text = new_lesson("A \"quoted\" title", &link, &draft(), &base()).expect("made");
        let lesson = Lesson::parse(&text).expect("reads");
        assert_eq!(lesson.title, "A \"quoted\" title");
        let step = &lesson.steps[0];
        assert_eq!(step.inspect, Some(1));
        assert_eq!(step.lock, ["goal.radius"]);
        assert_eq!(
            step.overlays.as_deref(),
            Some(&["links".to_owned(), "tracklog".to_owned()][..])
        );
        assert_eq!(
            step.set.get("potential.leader.xi"),
            Some(&serde_json::json!(2.5))
        );
        let config = step.config(&base()).expect("starts");
        assert_eq!(config.tracking.mode, formica_core::config::TrackingMode::V3);
        assert!(lesson.sections.contains_key("my-challenge-hint"));
    }

    #[test]
    fn a_step_is_added_after_a_lessons_last_with_fresh_ids() {
        let text = crate::lessons::files("u-trap").expect("built in").text;
        let made = with_step(&text, &draft(), &base()).expect("made");
        let lesson = Lesson::parse(&made).expect("reads");
        let before = Lesson::parse(&text).expect("reads");
        assert_eq!(lesson.steps.len(), before.steps.len() + 1);
        assert_eq!(&lesson.steps[..before.steps.len()], &before.steps[..]);
        let added = lesson.steps.last().expect("a step");
        assert_eq!(added.id, "my-step");
        assert_eq!(added.challenges[0].id, "my-challenge");
        // Saved twice, the ids move on.
        let again = with_step(&made, &draft(), &base()).expect("made");
        let lesson = Lesson::parse(&again).expect("reads");
        assert_eq!(
            lesson.steps.last().map(|s| s.id.as_str()),
            Some("my-step-2")
        );
    }

    #[test]
    fn a_view_naming_no_section_is_refused() {
        let mut d = draft();
        d.controls.push("everything".into());
        let e = with_step(
            &crate::lessons::files("u-trap").expect("built in").text,
            &d,
            &base(),
        )
        .expect_err("refused");
        assert!(e.contains("`everything` is no section"), "{e}");
    }

    #[test]
    fn values_are_written_as_toml_reads_them() {
        for v in [
            serde_json::json!(0.1),
            serde_json::json!(1e-7),
            serde_json::json!(-3),
            serde_json::json!("a \"b\"\n\\c"),
            serde_json::json!([1.5, 2]),
            serde_json::json!({ "a b": true, "c": [] }),
        ] {
            let text = format!("x = {}", toml_value(&v).expect("no null"));
            let read: toml::Table = text.parse().expect("TOML");
            let back = serde_json::to_value(&read["x"]).expect("json");
            assert_eq!(back, v, "{text}");
        }
        assert_eq!(toml_value(&serde_json::json!([1, null])), None);
    }
}
