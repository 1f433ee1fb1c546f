//! The lessons of `lessons/`, built into the module so that a lesson opens
//! with no server and offline; the lessons a teacher hands the page as text
//! (a dropped `.md` file, the lesson `formica lesson --html` embeds),
//! registered beside them; and the lesson player's side of a run: a step's
//! start (its world with the step's settings over it), the run's metrics
//! kept from that start, and its challenges checked after every step as
//! `formica lesson play` checks them.

use std::cell::RefCell;
use std::collections::BTreeMap;

use formica_core::config::Config;
use formica_core::lesson::{Lesson, Source, LANGUAGES};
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

/// A lesson's files as text: its own (English) and each translation's.
#[derive(Clone)]
pub(crate) struct Files {
    /// The lesson file.
    pub(crate) text: String,
    /// `(language, text)` of each translation.
    pub(crate) translations: Vec<(String, String)>,
}

thread_local! {
    /// The lessons registered by [`register_lesson`], by id. The module runs
    /// on the page's one thread, so a thread-local is the whole registry.
    static REGISTERED: RefCell<Vec<(String, Files)>> = const { RefCell::new(Vec::new()) };
}

/// The files of the lesson `id`: built in, or registered.
pub(crate) fn files(id: &str) -> Result<Files, String> {
    if let Some(built) = LESSONS.iter().find(|l| l.id == id) {
        return Ok(Files {
            text: built.text.to_owned(),
            translations: built
                .translations
                .iter()
                .map(|&(l, t)| (l.to_owned(), t.to_owned()))
                .collect(),
        });
    }
    REGISTERED
        .with(|r| {
            r.borrow()
                .iter()
                .find(|(known, _)| known == id)
                .map(|(_, f)| f.clone())
        })
        .ok_or_else(|| {
            let ids: Vec<_> = LESSONS.iter().map(|l| l.id).collect();
            let ids = ids.join(", ");
            match crate::words::lang() {
                formica_core::lang::Lang::En => format!("no lesson `{id}`: there are {ids}"),
                formica_core::lang::Lang::Pt => format!("não há a lição `{id}`: há {ids}"),
            }
        })
}

/// The lesson `id` in `lang` (`en`, or a translation's; another language
/// gives the English), and the language it is in.
fn read_in(id: &str, lang: &str) -> Result<(Lesson, &'static str), String> {
    let files = files(id)?;
    let lesson = Lesson::parse(&files.text).map_err(|e| format!("lesson `{id}`: {e}"))?;
    let found = LANGUAGES
        .iter()
        .find(|&&l| l == lang && files.translations.iter().any(|(t, _)| t == l));
    match (found, files.translations.iter().find(|(l, _)| l == lang)) {
        (Some(&lang), Some((_, words))) => lesson
            .translated(words)
            .map(|l| (l, lang))
            .map_err(|e| format!("lesson `{id}` in {lang}: {e}")),
        _ => Ok((lesson, "en")),
    }
}

/// The lesson `id` in `lang` (see [`read_in`]).
fn read(id: &str, lang: &str) -> Result<Lesson, String> {
    read_in(id, lang).map(|(lesson, _)| lesson)
}

/// The id a registered lesson gets: `file-` and a digest of its text, so
/// the same file gets the same id on every page (its progress is kept under
/// it) and cannot take a built-in lesson's.
fn registered_id(text: &str) -> String {
    let mut h = formica_core::hash::Fnv1a64::new();
    h.write(text.as_bytes());
    format!("file-{:012x}", h.finish() & 0xffff_ffff_ffff)
}

/// Registers a lesson given as text (its file), with its translations,
/// checked as a lesson file is: each step's settings, its world and its
/// translations. Returns its id, which [`Formica::from_lesson`] and
/// [`lesson_words`] take.
pub(crate) fn register(text: &str, translations: Vec<(String, String)>) -> Result<String, String> {
    let lesson = Lesson::parse(text).map_err(|e| format!("the lesson file: {e}"))?;
    for (lang, words) in &translations {
        if !LANGUAGES.contains(&lang.as_str()) {
            return Err(format!(
                "a translation into `{lang}`: lessons come in {}",
                LANGUAGES.join(", ")
            ));
        }
        lesson
            .translated(words)
            .map_err(|e| format!("the lesson's translation into {lang}: {e}"))?;
    }
    let world = LessonWorld::of(&lesson, "the lesson file").map_err(|e| e.message)?;
    for step in &lesson.steps {
        step.config(world.base())
            .map_err(|e| format!("the lesson file: {e}"))?;
    }
    let id = registered_id(text);
    let files = Files {
        text: text.to_owned(),
        translations,
    };
    REGISTERED.with(|r| {
        let mut r = r.borrow_mut();
        r.retain(|(known, _)| *known != id);
        r.push((id.clone(), files));
    });
    Ok(id)
}

/// Registers a lesson given as text — a teacher's file — beside the built-in
/// ones: `translations` is `{ pt: text }` (or `undefined`). Returns the id
/// `Formica.fromLesson` and `lessonWords` take.
///
/// # Errors
/// A lesson file that does not read or check (named with its line), a
/// translation that does not match it, or a world the page cannot open.
#[wasm_bindgen(js_name = registerLesson)]
pub fn register_lesson(text: &str, translations: JsValue) -> Result<String, JsError> {
    let translations: BTreeMap<String, String> =
        if translations.is_undefined() || translations.is_null() {
            BTreeMap::new()
        } else {
            serde_wasm_bindgen::from_value(translations)
                .map_err(|e| JsError::new(&format!("the translations: {e}")))?
        };
    register(text, translations.into_iter().collect()).map_err(|e| JsError::new(&e))
}

/// Why a lesson's world does not open, in the page's words.
pub(crate) struct WorldError {
    pub(crate) message: String,
}

/// A lesson's world before a step's settings: a preset of the page (its
/// parameters and its bitmap, classified under the step's parameters) or a
/// share link's contents.
pub(crate) enum LessonWorld {
    /// A scenario of `worlds/` the page has as a preset.
    Preset { base: Config, bitmap: &'static [u8] },
    /// A share link.
    Link(formica_core::share::Shared),
}

impl LessonWorld {
    /// The world of `lesson` (`what` names it in errors).
    pub(crate) fn of(lesson: &Lesson, what: &str) -> Result<Self, WorldError> {
        let wrong = |e: String| WorldError {
            message: format!("{what}: {e}"),
        };
        match &lesson.world {
            Source::Scenario(path) => {
                let name = std::path::Path::new(path)
                    .file_stem()
                    .and_then(|s| s.to_str())
                    .unwrap_or("");
                let p = presets::find(name).ok_or_else(|| {
                    wrong(format!("its scenario {path} is no preset of the page: give the world as a share link (`link = \"…\"`) instead"))
                })?;
                let base = scenario::parse_config(p.toml, std::path::Path::new(path))
                    .map_err(|e| wrong(e.to_string()))?;
                Ok(Self::Preset {
                    base,
                    bitmap: p.bitmap,
                })
            }
            Source::Link(link) => formica_core::share::decode(link)
                .map(Self::Link)
                .map_err(|e| wrong(format!("its link: {e}"))),
        }
    }

    /// The parameters before any step's settings.
    pub(crate) fn base(&self) -> &Config {
        match self {
            Self::Preset { base, .. } => base,
            Self::Link(shared) => &shared.config,
        }
    }

    /// A session of this world under `config` (a step's parameters).
    fn session(self, config: Config) -> Result<Session, JsError> {
        match self {
            Self::Preset { bitmap, .. } => {
                let map = class_map(bitmap, &config)?;
                Session::new(config, map).map_err(crate::said)
            }
            Self::Link(mut shared) => {
                shared.config = config;
                Session::from_shared(shared).map_err(crate::said)
            }
        }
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
    let (lesson, lang) = read_in(id, lang).map_err(|e| JsError::new(&e))?;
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
    /// The lesson's id.
    pub(crate) id: String,
    /// The step played.
    pub(crate) step: formica_core::lesson::Step,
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
        let world = LessonWorld::of(&lesson, &format!("lesson `{id}`"))
            .map_err(|e| JsError::new(&e.message))?;
        let config = step.config(world.base()).map_err(js_err)?;
        let session = world.session(config)?;
        let mut f = Self::from_session(session);
        f.lesson = Some(LessonRun {
            id: id.to_owned(),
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
        let ids: Vec<&str> = LESSONS.iter().map(|l| l.id).collect();
        assert_eq!(
            ids,
            formica_core::lesson::BUILT_IN,
            "the core's list, in order"
        );
    }

    #[test]
    fn a_lesson_given_as_text_is_registered_and_read() {
        let text = files("u-trap").expect("built in").text;
        let pt = files("u-trap").expect("built in").translations;
        let id = register(&text, pt.clone()).expect("registers");
        assert!(id.starts_with("file-"), "{id}");
        assert_eq!(
            register(&text, pt).expect("again"),
            id,
            "the same file, the same id"
        );
        let (lesson, lang) = read_in(&id, "pt").expect("reads");
        assert_eq!(lang, "pt");
        assert!(lesson.title.starts_with("A armadilha"), "{}", lesson.title);
        assert_eq!(read_in(&id, "de").expect("reads").1, "en");
        let broken = register(
            &text.replace("id = \"escape\"", "id = \"trapped\""),
            Vec::new(),
        )
        .expect_err("refused");
        assert!(broken.contains("line "), "{broken}");
        let elsewhere =
            register(&text.replace("test11.toml", "mine.toml"), Vec::new()).expect_err("refused");
        assert!(elsewhere.contains("no preset of the page"), "{elsewhere}");
        let wrong = register(&text, vec![("de".into(), text.clone())]).expect_err("refused");
        assert!(wrong.contains("`de`"), "{wrong}");
    }
}
