//! The lessons of `lessons/`, built into the module so that a lesson opens
//! with no server and offline, and the lesson player's side of a run: a
//! step's start (its world with the step's settings over it), the run's
//! metrics kept from that start, and its challenges checked after every step
//! as `formica lesson play` checks them.

use std::collections::BTreeMap;

use formica_core::lesson::{Lesson, Source};
use formica_core::metrics::MetricsRecorder;
use formica_core::scenario;
use formica_core::session::Session;
use formica_core::sim::Simulation;
use serde::Serialize;
use wasm_bindgen::prelude::*;

use crate::{class_map, js_err, presets, Formica};

/// One lesson's files: its own (English) and each translation's.
struct Built {
    id: &'static str,
    text: &'static str,
    translations: &'static [(&'static str, &'static str)],
}

macro_rules! lesson {
    ($id:literal) => {
        Built {
            id: $id,
            text: include_str!(concat!("../../lessons/", $id, ".md")),
            translations: &[("pt", include_str!(concat!("../../lessons/", $id, ".pt.md")))],
        }
    };
}

/// Every lesson, in the order of the thesis.
const LESSONS: &[Built] = &[
    lesson!("potentials"),
    lesson!("energy"),
    lesson!("hierarchy"),
    lesson!("differential"),
    lesson!("u-trap"),
    lesson!("tracklog"),
    lesson!("controllers"),
];

/// The lesson `id` in `lang` (`en`, or a translation's; another language
/// gives the English).
fn read(id: &str, lang: &str) -> Result<Lesson, String> {
    let built = LESSONS.iter().find(|l| l.id == id).ok_or_else(|| {
        let ids: Vec<_> = LESSONS.iter().map(|l| l.id).collect();
        format!("no lesson `{id}`: there are {}", ids.join(", "))
    })?;
    let lesson = Lesson::parse(built.text).map_err(|e| format!("lesson `{id}`: {e}"))?;
    match built.translations.iter().find(|(l, _)| *l == lang) {
        Some((_, words)) => lesson
            .translated(words)
            .map_err(|e| format!("lesson `{id}` in {lang}: {e}")),
        None => Ok(lesson),
    }
}

/// Markdown as HTML, its raw HTML left out: a lesson's words are text, and a
/// lesson a teacher wrote is no way to put a script on the page.
fn html(markdown: &str) -> String {
    use pulldown_cmark::{Event, Options, Parser};
    let events = Parser::new_ext(
        markdown,
        Options::ENABLE_TABLES | Options::ENABLE_STRIKETHROUGH,
    )
    .filter(|e| !matches!(e, Event::Html(_) | Event::InlineHtml(_)));
    let mut out = String::new();
    pulldown_cmark::html::push_html(&mut out, events);
    out
}

/// A lesson as the page shows it: its header, and each section's title and
/// HTML.
#[derive(Serialize)]
struct Shown<'a> {
    id: &'a str,
    lang: &'a str,
    title: &'a str,
    figures: &'a [String],
    steps: &'a [formica_core::lesson::Step],
    sections: BTreeMap<&'a str, ShownSection<'a>>,
}

#[derive(Serialize)]
struct ShownSection<'a> {
    title: &'a str,
    html: String,
}

/// A lesson in the list of lessons.
#[derive(Serialize)]
struct Listed<'a> {
    id: &'a str,
    title: String,
}

/// Every lesson's id and title in `lang`.
///
/// # Errors
/// None for the lessons built in (their tests read each); a lesson that did
/// not read would be named.
#[wasm_bindgen]
pub fn lessons(lang: &str) -> Result<JsValue, JsError> {
    let list = LESSONS
        .iter()
        .map(|l| {
            read(l.id, lang).map(|lesson| Listed {
                id: l.id,
                title: lesson.title,
            })
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| JsError::new(&e))?;
    serde_wasm_bindgen::to_value(&list).map_err(js_err)
}

/// The lesson `id` in `lang`, its words as HTML: `{ id, lang, title,
/// figures, steps, sections: { ID: { title, html } } }`.
///
/// # Errors
/// No lesson of that id.
#[wasm_bindgen(js_name = lessonWords)]
pub fn lesson_words(id: &str, lang: &str) -> Result<JsValue, JsError> {
    let lesson = read(id, lang).map_err(|e| JsError::new(&e))?;
    let lang = if LESSONS
        .iter()
        .any(|l| l.id == id && l.translations.iter().any(|(t, _)| *t == lang))
    {
        lang
    } else {
        "en"
    };
    let shown = Shown {
        id,
        lang,
        title: &lesson.title,
        figures: &lesson.figures,
        steps: &lesson.steps,
        sections: lesson
            .sections
            .iter()
            .map(|(id, s)| {
                (
                    id.as_str(),
                    ShownSection {
                        title: &s.title,
                        html: html(&s.body),
                    },
                )
            })
            .collect(),
    };
    // Plain objects, not `Map`s: the page reads `sections[id]`.
    shown
        .serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(js_err)
}

/// A step of a lesson being played: its challenges, the metrics from the
/// step's start, and when each challenge was first met.
pub(crate) struct LessonRun {
    step: formica_core::lesson::Step,
    recorder: MetricsRecorder,
    met: Vec<Option<f64>>,
}

impl LessonRun {
    /// Takes the step just taken into account (`params`: the run's
    /// parameters as JSON now).
    pub(crate) fn observe(&mut self, sim: &Simulation, params: &serde_json::Value) {
        self.recorder.observe(sim);
        if self.met.iter().all(Option::is_some) {
            return;
        }
        let metrics = self.recorder.finish(sim, 0);
        for (challenge, met) in self.step.challenges.iter().zip(&mut self.met) {
            if met.is_none() && challenge.met(&metrics, params) {
                *met = Some(sim.time());
            }
        }
    }
}

/// A challenge's state, for the page.
#[derive(Serialize)]
struct ChallengeState<'a> {
    id: &'a str,
    /// The simulated time it was first met at, s; `null` while not.
    met_at_s: Option<f64>,
}

#[wasm_bindgen]
impl Formica {
    /// Step `step` (from 0) of the lesson `id`, at its start: the lesson's
    /// world with the step's settings over the scenario's parameters.
    /// Calling it again is the step's reset.
    ///
    /// # Errors
    /// No such lesson or step, or a world that does not build.
    #[wasm_bindgen(js_name = fromLesson)]
    pub fn from_lesson(id: &str, step: u32) -> Result<Formica, JsError> {
        let lesson = read(id, "en").map_err(|e| JsError::new(&e))?;
        let count = lesson.steps.len();
        let step = usize::try_from(step)
            .ok()
            .and_then(|i| lesson.steps.get(i))
            .ok_or_else(|| {
                JsError::new(&format!(
                    "lesson `{id}` has steps 0 to {}",
                    count.saturating_sub(1)
                ))
            })?
            .clone();
        let session = match &lesson.world {
            Source::Scenario(path) => {
                let name = std::path::Path::new(path)
                    .file_stem()
                    .and_then(|s| s.to_str())
                    .unwrap_or("");
                let p = presets::find(name).ok_or_else(|| {
                    JsError::new(&format!(
                        "lesson `{id}`: its scenario {path} is no preset of the page"
                    ))
                })?;
                let base =
                    scenario::parse_config(p.toml, std::path::Path::new(path)).map_err(js_err)?;
                let config = step.config(&base).map_err(js_err)?;
                let map = class_map(p.bitmap, &config)?;
                Session::new(config, map).map_err(js_err)?
            }
            Source::Link(link) => {
                let mut shared = formica_core::share::decode(link).map_err(js_err)?;
                shared.config = step.config(&shared.config).map_err(js_err)?;
                Session::from_shared(shared).map_err(js_err)?
            }
        };
        let mut f = Self::from_session(session);
        f.lesson = Some(LessonRun {
            met: vec![None; step.challenges.len()],
            recorder: MetricsRecorder::new(f.session.sim()),
            step,
        });
        Ok(f)
    }

    /// The challenges of the lesson step being played, in order: `[{ id,
    /// met_at_s }]` (empty when no lesson is played).
    ///
    /// # Errors
    /// None in practice (plain data).
    #[wasm_bindgen(js_name = lessonStatus)]
    pub fn lesson_status(&self) -> Result<JsValue, JsError> {
        let states: Vec<_> = self
            .lesson
            .iter()
            .flat_map(|run| {
                run.step
                    .challenges
                    .iter()
                    .zip(&run.met)
                    .map(|(c, &met_at_s)| ChallengeState {
                        id: &c.id,
                        met_at_s,
                    })
            })
            .collect();
        serde_wasm_bindgen::to_value(&states).map_err(js_err)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_render_without_their_raw_html() {
        let out = html("Some *words*.\n\n<script>alert(1)</script>\n\nA <b>bold</b> claim.");
        assert!(out.contains("<em>words</em>"), "{out}");
        assert!(!out.contains("<script") && !out.contains("<b>"), "{out}");
    }

    #[test]
    fn every_lesson_reads_in_every_language() {
        for built in LESSONS {
            let en = read(built.id, "en").expect("reads");
            for (lang, _) in built.translations {
                let there = read(built.id, lang).expect("reads");
                assert_ne!(there.title, en.title, "{} in {lang}", built.id);
                assert_eq!(there.steps, en.steps);
            }
        }
        assert!(read("no-such", "en").is_err());
    }

    #[test]
    fn every_lesson_of_the_folder_is_built_in() {
        let folder = concat!(env!("CARGO_MANIFEST_DIR"), "/../lessons");
        let mut on_disk: Vec<String> = std::fs::read_dir(folder)
            .expect("lessons/")
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter_map(|n| n.strip_suffix(".md").map(str::to_owned))
            .filter(|stem| !stem.contains('.') && stem != "README")
            .collect();
        on_disk.sort();
        let mut built: Vec<String> = LESSONS.iter().map(|l| l.id.to_owned()).collect();
        built.sort();
        assert_eq!(built, on_disk, "add each lesson of lessons/ to LESSONS");
    }
}
