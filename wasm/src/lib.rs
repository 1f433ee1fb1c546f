//! formica-wasm: Formica in the browser. A thin wasm-bindgen layer over
//! formica-core: one [`Formica`] handle owns a recorded session, steps it,
//! draws it on a canvas, exposes its state as typed-array views over wasm
//! memory, and turns it into a share link and back. No model logic lives here.

mod authoring;
mod bench;
mod draw;
mod editors;
mod help;
mod lessons;
mod look;
mod plots;
mod presets;
mod tools;
mod webgl;
mod words;
mod worker;

pub use webgl::GlRenderer;

use formica_core::bitmap::{ClassMap, Palette};
use formica_core::config::Config;
use formica_core::history::History;
use formica_core::lang::Explain as _;
use formica_core::render::trails::Trails;
use formica_core::scenario;
use formica_core::session::Session;
use formica_core::view::{View, ViewOptions};
use formica_core::DVec2;
use serde::Serialize;
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

pub use bench::SwarmBench;
pub use help::param_help;
pub use lessons::{lesson_words, lessons, register_lesson};
pub use presets::PresetInfo;
pub use tools::{Overlay, Tool};
pub use words::set_language;
use words::{lang, pick, said};

/// The message of the last panic, kept for the page: after a panic the
/// module traps, and what JavaScript sees then is only "unreachable" or a
/// handle's "recursive use" error.
static LAST_PANIC: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);

/// Installs the panic hook: a bug shows as a readable console message, and
/// its message is kept for [`last_panic`].
#[wasm_bindgen(start)]
pub fn start() {
    std::panic::set_hook(Box::new(|info| {
        if let Ok(mut last) = LAST_PANIC.lock() {
            let message = info
                .payload()
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| info.payload().downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".to_owned());
            let at = info
                .location()
                .map_or_else(String::new, |l| format!(" at {}:{}", l.file(), l.line()));
            *last = Some(format!("{message}{at}"));
        }
        console_error_panic_hook::hook(info);
    }));
}

/// The message of the last panic since the last call, if there was one (the
/// page shows it when it rebuilds a run after a trap).
#[wasm_bindgen(js_name = lastPanic)]
#[must_use]
pub fn last_panic() -> Option<String> {
    LAST_PANIC.lock().ok().and_then(|mut last| last.take())
}

/// A library's error (serde's, the encoder's) as a JavaScript error, in
/// its own words; the core's go through [`said`], in the page's language.
fn js_err(e: impl core::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

/// The error that no `what` is called `name`.
fn no_such(what: &str, name: &str) -> JsError {
    JsError::new(&match lang() {
        formica_core::lang::Lang::En => format!("no {what} called `{name}`"),
        formica_core::lang::Lang::Pt => format!("não há {what} chamado `{name}`"),
    })
}

/// The error that no preset is called `name`.
fn no_preset(name: &str) -> JsError {
    no_such(pick("preset", "cenário predefinido"), name)
}

/// A serde_json message about a parameter's type, in the page's words: no
/// parser positions, no Rust type names.
fn in_words(message: &str) -> String {
    let message = message.split(" at line ").next().unwrap_or(message);
    let wanted = [
        ("expected u32", "must be a whole number, 0 or more"),
        ("expected u64", "must be a whole number, 0 or more"),
        ("expected u8", "must be a whole number from 0 to 255"),
        ("expected f64", "must be a number"),
        ("expected a boolean", "must be on or off"),
        ("expected a string", "must be text"),
    ];
    for (rust, words) in wanted {
        if message.contains(rust) {
            let got = message
                .strip_prefix("invalid type: ")
                .or_else(|| message.strip_prefix("invalid value: "))
                .and_then(|m| m.split(", expected").next());
            return match got {
                Some(got) => format!("{words} (got {})", got.replace('`', "")),
                None => words.to_string(),
            };
        }
    }
    message.to_string()
}

/// The preset scenarios, in the thesis' order.
#[wasm_bindgen]
#[must_use]
pub fn presets() -> Vec<PresetInfo> {
    presets::PRESETS.iter().map(PresetInfo::of).collect()
}

/// The thesis defaults of every parameter, as a plain object.
///
/// # Errors
/// Never in practice.
#[wasm_bindgen(js_name = defaultParams)]
pub fn default_params() -> Result<JsValue, JsError> {
    to_js(&Config::default())
}

/// The keys that take one of a few names: `{ "robot.kind": [...], ... }`.
///
/// # Errors
/// Never in practice.
#[wasm_bindgen(js_name = paramChoices)]
pub fn param_choices() -> Result<JsValue, JsError> {
    let map: std::collections::BTreeMap<&str, &[&str]> =
        formica_core::config::choices().into_iter().collect();
    // A plain object (not a JS Map), so the page can index it by key.
    map.serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(js_err)
}

/// The first letter upper case: core messages are clauses, the page shows sentences.
fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map_or_else(String::new, |f| f.to_uppercase().chain(c).collect())
}

/// Steps between history samples: every 0.1 s of a thesis run, less often
/// for a swarm, whose energy and separation cost O(N) each.
fn history_interval(robots: usize) -> u64 {
    10 * (robots as u64 / 1000).max(1)
}

fn to_js(c: &Config) -> Result<JsValue, JsError> {
    let s = serde_wasm_bindgen::Serializer::json_compatible();
    serde::Serialize::serialize(c, &s).map_err(js_err)
}

fn palette(config: &Config) -> Palette {
    Palette::new(config.group_colours())
}

fn class_map(bitmap: &[u8], config: &Config) -> Result<ClassMap, JsError> {
    let (w, h, rgba) = scenario::decode_bitmap(bitmap).map_err(said)?;
    ClassMap::from_rgba(w, h, &rgba, &palette(config)).map_err(said)
}

/// The simulation behind the page.
#[wasm_bindgen]
pub struct Formica {
    session: Session,
    view: View,
    trails: Trails,
    /// The obstacle image for the 2D canvas and the generation it shows.
    obstacles: Option<(u64, HtmlCanvasElement)>,
    /// Changes whenever the obstacles do; unique across every run of the page.
    obstacles_generation: u64,
    /// What the view holds: rays only while the rays overlay is on.
    view_options: ViewOptions,
    /// How the world is looked at: camera, selection, fields, plots.
    look: look::Look,
    /// The run's samples for the plots.
    history: History,
    /// The energy and minimum separation of the state now, once worked out:
    /// the page reads them four times a second, and on a swarm each costs
    /// several steps, so a paused page or a frame without a step asks again
    /// for nothing. Cleared by every step and every change.
    energy_now: std::cell::Cell<Option<f64>>,
    separation_now: Option<f64>,
    /// The world hash, once worked out (a Swarm's world is 2.6 million
    /// pixels); cleared whenever the world may have changed.
    world_hash_now: std::cell::Cell<Option<u64>>,
    /// The lesson step being played, if one is: its challenges checked
    /// after every step.
    lesson: Option<lessons::LessonRun>,
}

#[wasm_bindgen]
impl Formica {
    fn from_session(session: Session) -> Self {
        let mut f = Self {
            history: History::new(history_interval(session.sim().robot_count())),
            session,
            view: View::default(),
            trails: Trails::default(),
            obstacles: None,
            obstacles_generation: look::next_generation(),
            view_options: ViewOptions::default(),
            look: look::Look::default(),
            energy_now: std::cell::Cell::new(None),
            separation_now: None,
            world_hash_now: std::cell::Cell::new(None),
            lesson: None,
        };
        f.refresh();
        f
    }

    /// The state changed: the readouts are worked out again when next asked.
    fn readouts_stale(&mut self) {
        self.energy_now.set(None);
        self.separation_now = None;
    }

    fn refresh(&mut self) {
        self.readouts_stale();
        self.world_hash_now.set(None);
        self.view.fill_with(self.session.sim(), self.view_options);
        self.trails.record(self.session.sim());
        self.history.observe(self.session.sim());
        self.look.world_changed();
    }

    /// A preset scenario by name (see [`presets`]).
    ///
    /// # Errors
    /// An unknown name.
    #[wasm_bindgen(js_name = fromPreset)]
    pub fn from_preset(name: &str) -> Result<Formica, JsError> {
        let p = presets::find(name).ok_or_else(|| no_preset(name))?;
        Self::from_scenario(p.toml, p.bitmap)
    }

    /// A scenario from TOML text and its bitmap's bytes (PNG or BMP).
    ///
    /// # Errors
    /// A bad scenario or a bad image, with the key or the reason.
    #[wasm_bindgen(js_name = fromScenario)]
    pub fn from_scenario(toml: &str, bitmap: &[u8]) -> Result<Formica, JsError> {
        let config =
            scenario::parse_config(toml, std::path::Path::new("scenario.toml")).map_err(js_err)?;
        let map = class_map(bitmap, &config)?;
        Ok(Self::from_session(Session::new(config, map).map_err(said)?))
    }

    /// A share link's scenario (the whole URL, its fragment, or the payload).
    ///
    /// # Errors
    /// A corrupt or foreign link.
    #[wasm_bindgen(js_name = fromLink)]
    pub fn from_link(link: &str) -> Result<Formica, JsError> {
        let shared = formica_core::share::decode(link).map_err(said)?;
        Ok(Self::from_session(
            Session::from_shared(shared).map_err(said)?,
        ))
    }

    /// A share link's scenario replayed under tracking mode `mode` (one of
    /// `paramChoices()["tracking.mode"]`): the compare view's second run.
    ///
    /// # Errors
    /// A corrupt link or an unknown mode, named.
    #[wasm_bindgen(js_name = compareFrom)]
    pub fn compare_from(link: &str, mode: &str) -> Result<Formica, JsError> {
        let mode: formica_core::config::TrackingMode =
            serde_json::from_value(serde_json::Value::String(mode.into()))
                .map_err(|_| no_such(pick("tracking mode", "modo de seguimento"), mode))?;
        let shared = formica_core::share::decode(link).map_err(said)?;
        Ok(Self::from_session(
            Session::from_shared(shared.with_tracking(mode)).map_err(said)?,
        ))
    }

    /// A share link's scenario replayed under tracking mode `mode`,
    /// controller `kind` and safety filter `filter` (names of
    /// `paramChoices()`'s `tracking.mode`, `controller.kind` and
    /// `safety.filter`): the compare view's second run across controllers
    /// and filters.
    ///
    /// # Errors
    /// A corrupt link or a name that is no mode, controller or filter, named.
    #[wasm_bindgen(js_name = compareVariant)]
    pub fn compare_variant(
        link: &str,
        mode: &str,
        kind: &str,
        filter: &str,
    ) -> Result<Formica, JsError> {
        fn named<T: serde::de::DeserializeOwned>(what: &str, name: &str) -> Result<T, JsError> {
            serde_json::from_value(serde_json::Value::String(name.into()))
                .map_err(|_| no_such(what, name))
        }
        let mode: formica_core::config::TrackingMode =
            named(pick("tracking mode", "modo de seguimento"), mode)?;
        let kind: formica_core::controls::ControllerKind =
            named(pick("controller", "controlador"), kind)?;
        let filter: formica_core::controls::SafetyFilter =
            named(pick("safety filter", "filtro de segurança"), filter)?;
        let shared = formica_core::share::decode(link).map_err(said)?;
        Ok(Self::from_session(
            Session::from_shared(shared.with_tracking(mode).with_controls(kind, filter))
                .map_err(said)?,
        ))
    }

    /// What the safety filter did over the run, in robot-steps:
    /// `[interventions, infeasible]` (forces it changed, and constraints it
    /// could not all meet).
    #[wasm_bindgen(js_name = safetyCounts)]
    #[must_use]
    pub fn safety_counts(&self) -> Vec<f64> {
        let c = self.session.sim().state().safety;
        #[allow(clippy::cast_precision_loss)] // robot-steps far below 2^53
        let out = vec![c.interventions as f64, c.infeasible as f64];
        out
    }

    /// Who heard whom in the last step, as line segments
    /// `[x0, y0, x1, y1, …]` in metres from a robot's control point to where
    /// it heard a neighbour (where that neighbour was when it sent). With a
    /// robot selected, its own row and its neighbours' rows; otherwise every
    /// row, robot by robot, until `cap` segments (so a swarm of 10 000 draws
    /// a bounded number of lines).
    #[wasm_bindgen(js_name = heardLines)]
    #[must_use]
    pub fn heard_lines(&self, cap: u32) -> Vec<f64> {
        let r = self.session.sim().readout();
        let cap = cap as usize;
        let mut out = Vec::new();
        let row = |i: usize, out: &mut Vec<f64>| {
            let (Some(&x), Some(&y)) = (r.qx.get(i), r.qy.get(i)) else {
                return;
            };
            for h in r.hearing.of(i) {
                if out.len() / 4 >= cap {
                    return;
                }
                out.extend_from_slice(&[x, y, h.position.x, h.position.y]);
            }
        };
        if let Ok(i) = usize::try_from(self.selected()) {
            row(i, &mut out);
            for h in r.hearing.of(i) {
                row(h.index, &mut out);
            }
        } else {
            for i in 0..r.qx.len() {
                if out.len() / 4 >= cap {
                    break;
                }
                row(i, &mut out);
            }
        }
        out
    }

    /// The tracking mode in force, by its scenario name (`v2`, `navigation`, …).
    #[wasm_bindgen(js_name = trackingMode)]
    #[must_use]
    pub fn tracking_mode(&self) -> String {
        serde_json::to_value(self.session.config().tracking.mode)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default()
    }

    /// Robots inside the goal circle now (0 without a goal).
    #[wasm_bindgen(js_name = inGoal)]
    #[must_use]
    pub fn in_goal(&self) -> u32 {
        let n = formica_core::measure::robots_in_goal(self.session.sim()).unwrap_or(0);
        u32::try_from(n).unwrap_or(u32::MAX)
    }

    /// A world bitmap (PNG/BMP bytes) with the thesis defaults, as a bare
    /// bitmap opens in `formica run`: nothing carries over from another scenario.
    ///
    /// # Errors
    /// A broken image or a world that is not one (no leader, too many robots).
    #[wasm_bindgen(js_name = fromBitmap)]
    pub fn from_bitmap(bitmap: &[u8]) -> Result<Formica, JsError> {
        let config = Config::default();
        let map = class_map(bitmap, &config)?;
        Ok(Self::from_session(Session::new(config, map).map_err(said)?))
    }

    /// Cuts the replayed recording here: the user takes over the drive.
    #[wasm_bindgen(js_name = takeOver)]
    pub fn take_over(&mut self) {
        self.session.take_over();
    }

    /// Loads a new world bitmap (PNG/BMP bytes), keeping the parameters.
    ///
    /// # Errors
    /// A broken image or a world without exactly one leader; the old world stays.
    #[wasm_bindgen(js_name = loadBitmap)]
    pub fn load_bitmap(&mut self, bitmap: &[u8]) -> Result<(), JsError> {
        let config = self.session.config().clone();
        let map = class_map(bitmap, &config)?;
        self.session.restart(config, map).map_err(said)?;
        self.trails.clear();
        self.obstacles_changed();
        self.refresh();
        Ok(())
    }

    /// Advances `n` steps.
    ///
    /// # Errors
    /// A replayed input that does not apply (a link's inputs are checked when
    /// it is opened, so not met in practice); the steps before it stand.
    pub fn step(&mut self, n: u32) -> Result<(), JsError> {
        let revision = self.session.world_revision();
        let mut result = Ok(());
        // A lesson's challenges may compare parameters: the page changes them
        // between calls (a replayed link's change is seen from the next call).
        let params = if self.lesson.is_some() {
            serde_json::to_value(self.session.config()).unwrap_or_default()
        } else {
            serde_json::Value::Null
        };
        for _ in 0..n {
            if let Err(e) = self.session.step() {
                result = Err(said(e));
                break;
            }
            self.trails.record(self.session.sim());
            self.history.observe(self.session.sim());
            if let Some(run) = &mut self.lesson {
                run.observe(self.session.sim(), &params);
            }
        }
        self.after_steps(revision);
        result
    }

    /// What follows steps taken here or by a worker, the world having had
    /// `revision` before them.
    fn after_steps(&mut self, revision: u64) {
        if self.session.world_revision() != revision {
            // A replayed stroke changed the world: draw it, sample the fields again.
            self.obstacles_changed();
            self.world_hash_now.set(None);
        }
        self.readouts_stale();
        self.view.fill_with(self.session.sim(), self.view_options);
    }

    /// Drives the leader with a velocity command in m/s (drag, keys, gamepad).
    pub fn drive(&mut self, vx: f64, vy: f64) {
        self.session.drive(DVec2::new(vx, vy));
    }

    /// Schedules an input a class server ordered: `input` is a share link's
    /// event as JSON, tagged by `kind` (docs/class.md), applied before step
    /// `step` is taken. A lockstep client schedules every tick's inputs so
    /// and steps only to the step the room confirmed.
    ///
    /// # Errors
    /// A step that is no whole number, an input that is no event, or one
    /// that comes too late (a step this run has passed), in words.
    pub fn schedule(&mut self, step: f64, input: &str) -> Result<(), JsError> {
        if !(step.is_finite() && step >= 0.0 && step.fract() == 0.0 && step < 9.0e15) {
            return Err(JsError::new(&match lang() {
                formica_core::lang::Lang::En => {
                    format!("an input's step must be a whole number of steps, not {step}")
                }
                formica_core::lang::Lang::Pt => {
                    format!(
                        "o passo de uma entrada tem de ser um número inteiro de passos, não {step}"
                    )
                }
            }));
        }
        let event: formica_core::share::Event = serde_json::from_str(input).map_err(|e| {
            JsError::new(&match lang() {
                formica_core::lang::Lang::En => format!("a class input is no event: {e}"),
                formica_core::lang::Lang::Pt => {
                    format!("uma entrada da turma não é um evento: {e}")
                }
            })
        })?;
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "checked above: a whole number from 0 below 2^53"
        )]
        let step = step as u64;
        self.session.schedule(step, event).map_err(said)
    }

    /// Every parameter in force, as a plain object.
    ///
    /// # Errors
    /// Never in practice.
    pub fn params(&self) -> Result<JsValue, JsError> {
        to_js(self.session.config())
    }

    /// Applies parameters (a plain object of the scenario's keys) live.
    ///
    /// # Errors
    /// An unknown key, a wrong type or a value out of range, named; nothing changes then.
    #[wasm_bindgen(js_name = setParams)]
    pub fn set_params(&mut self, params: &JsValue) -> Result<(), JsError> {
        // Through JSON text rather than serde-wasm-bindgen's deserializer, which
        // skips unknown keys: a misspelt key must be an error here as in TOML.
        let text: String = js_sys::JSON::stringify(params)
            .map_err(|_| {
                JsError::new(pick(
                    "parameters must be a plain object",
                    "os parâmetros têm de ser um objeto simples",
                ))
            })?
            .into();
        let mut de = serde_json::Deserializer::from_str(&text);
        let config: Config = serde_path_to_error::deserialize(&mut de).map_err(|e| {
            let key = e.path().to_string();
            let why = in_words(&e.into_inner().to_string());
            JsError::new(&match lang() {
                formica_core::lang::Lang::En => format!("key `{key}`: {why}"),
                formica_core::lang::Lang::Pt => format!("chave `{key}`: {why}"),
            })
        })?;
        self.session.set_config(config).map_err(said)?;
        if self.session.sim().step_count() == 0 {
            // A world-shaping change restarted the run.
            self.trails.clear();
        }
        self.obstacles_changed();
        self.refresh();
        Ok(())
    }

    /// Paints with `tool` at world point (`x`, `y`) metres, a disc of
    /// `radius` metres: obstacles and the eraser change the running world;
    /// the body tools edit the bodies and restart the run.
    ///
    /// # Errors
    /// The drive tool (it does not paint), or an edit that would leave no
    /// valid world, in words (nothing changes then).
    pub fn paint(&mut self, tool: Tool, x: f64, y: f64, radius: f64) -> Result<(), JsError> {
        let brush = tool.brush().ok_or_else(|| {
            JsError::new(pick(
                "the Drive tool drives the leader; it does not paint",
                "a ferramenta Conduzir conduz o líder; não pinta",
            ))
        })?;
        let restarts = !matches!(tool, Tool::Obstacle | Tool::Erase);
        self.session
            .paint_at(brush, DVec2::new(x, y), radius)
            .map_err(|e| JsError::new(&capitalised(&e.explain(lang()))))?;
        if restarts {
            self.trails.clear();
            self.look.deselect_missing(self.session.sim());
        }
        self.obstacles_changed();
        self.refresh();
        Ok(())
    }

    /// The world as it is painted now, as PNG bytes (`formica run` reads it as is).
    ///
    /// # Errors
    /// Never in practice.
    #[wasm_bindgen(js_name = worldPng)]
    pub fn world_png(&self) -> Result<Vec<u8>, JsError> {
        let map = self.session.map();
        scenario::encode_png(map.width(), map.height(), self.session.map_rgba()).map_err(js_err)
    }

    /// The share-link payload (for `#s=`): start world, parameters, every input.
    #[wasm_bindgen(js_name = shareLink)]
    #[must_use]
    pub fn share_link(&self) -> String {
        formica_core::share::encode(&self.session.shared())
    }

    /// The run now as a share-link payload that starts here (format
    /// version 5): the world and parameters in force, a snapshot of the
    /// run at this step and only the inputs still to come. Opened with
    /// [`Formica::from_link`], it goes on as this run does, without
    /// replaying the past. A snapshot too large for a link (a navigation
    /// field the world changed under is written whole) is refused by name.
    ///
    /// # Errors
    /// A link over the length limit.
    #[wasm_bindgen(js_name = snapshotLink)]
    pub fn snapshot_link(&self) -> Result<String, JsError> {
        let link = formica_core::share::encode(&self.session.snapshot());
        formica_core::limits::Limit::LinkBytes
            .check_count(link.len())
            .map_err(said)?;
        Ok(link)
    }

    /// Panics on purpose. A panic is a bug, so no other export can be made to
    /// panic at will; this one is how the browser tests check that the page
    /// survives one (it rebuilds the run from its last good state).
    ///
    /// # Panics
    /// Always: that is what it is for.
    #[wasm_bindgen(js_name = panicForTest)]
    pub fn panic_for_test(&mut self) {
        panic!("a panic on purpose, to test the page's recovery");
    }

    /// Back to the start of the recording, ready to replay it (the page's
    /// *Replay from the start*): the start world and parameters, with every
    /// recorded input — drive, strokes, parameter changes — armed for its step.
    ///
    /// # Errors
    /// Never in practice (the start built once); the run stays as it was then.
    pub fn rewind(&mut self) -> Result<(), JsError> {
        self.session.rewind().map_err(said)?;
        self.restarted();
        Ok(())
    }

    /// Starts over from the world as painted now, under the parameters in
    /// force, with nothing recorded (the page's *Start over*).
    ///
    /// # Errors
    /// Never in practice (the world and parameters are the running ones);
    /// the run stays as it was then.
    #[wasm_bindgen(js_name = startOver)]
    pub fn start_over(&mut self) -> Result<(), JsError> {
        self.session.start_over().map_err(said)?;
        self.restarted();
        Ok(())
    }

    /// After the session began again at step 0: the trails and the obstacle
    /// image start again too (the history starts a new run by itself).
    /// The obstacles changed (painted, a new world): their images are stale.
    fn obstacles_changed(&mut self) {
        self.obstacles_generation = look::next_generation();
        self.look.world_changed();
    }

    fn restarted(&mut self) {
        self.trails.clear();
        self.obstacles_changed();
        self.refresh();
    }

    /// Sends the leader back along its route, to the waypoint it was heading
    /// for when a drive took it off (recorded, so a link replays it).
    #[wasm_bindgen(js_name = resumeRoute)]
    pub fn resume_route(&mut self) {
        self.session.resume_route();
    }

    /// Whether the scenario gives the leader a route (`[leader] path`).
    #[wasm_bindgen(js_name = hasRoute)]
    #[must_use]
    pub fn has_route(&self) -> bool {
        self.session.has_route()
    }

    /// Whether the leader follows its route now.
    #[wasm_bindgen(js_name = onRoute)]
    #[must_use]
    pub fn on_route(&self) -> bool {
        self.session.on_route()
    }

    /// Whether a recorded drive remains to be replayed: while it does, the
    /// replay drives the leader and a user's drive takes over.
    #[wasm_bindgen(js_name = replayingDrive)]
    #[must_use]
    pub fn replaying_drive(&self) -> bool {
        self.session.replaying_drive()
    }

    /// Whether a share link made now would end at the step the run is at
    /// (no recorded input waits further on): only then do the hashes shown
    /// now say how its replay must end.
    #[wasm_bindgen(js_name = atRecordingEnd)]
    #[must_use]
    pub fn at_recording_end(&self) -> bool {
        self.session.end_step() == self.session.sim().step_count()
    }

    /// The world hash as 16 hex digits: FNV-1a 64 of the world as painted
    /// now — the number `formica run --url` prints as the world hash.
    #[wasm_bindgen(js_name = worldHash)]
    #[must_use]
    pub fn world_hash(&self) -> String {
        let h = self.world_hash_now.get().unwrap_or_else(|| {
            let h = self.session.world_hash();
            self.world_hash_now.set(Some(h));
            h
        });
        format!("{h:016x}")
    }

    /// The step the replayed recording ends at, or 0 when there is none to
    /// reach (no recording, past its end, or taken over).
    #[wasm_bindgen(js_name = replayEnd)]
    #[must_use]
    pub fn replay_end(&self) -> f64 {
        #[expect(
            clippy::cast_precision_loss,
            reason = "step counts stay far below 2^52"
        )]
        let end = self.session.replay_end().map_or(0.0, |e| e as f64);
        end
    }

    /// The parameters of the preset called `name`, as a plain object.
    ///
    /// # Errors
    /// An unknown name.
    #[wasm_bindgen(js_name = presetParams)]
    pub fn preset_params(name: &str) -> Result<JsValue, JsError> {
        let p = presets::find(name).ok_or_else(|| no_preset(name))?;
        let config = scenario::parse_config(p.toml, std::path::Path::new("scenario.toml"))
            .map_err(js_err)?;
        to_js(&config)
    }

    /// Whether recorded inputs are still being replayed.
    #[must_use]
    pub fn replaying(&self) -> bool {
        self.session.replaying()
    }

    /// Simulated seconds.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.session.sim().time()
    }

    /// Steps taken.
    #[expect(
        clippy::cast_precision_loss,
        reason = "counts and indices stay far below 2^52"
    )]
    #[must_use]
    pub fn steps(&self) -> f64 {
        self.session.sim().step_count() as f64
    }

    /// The fixed time step, s.
    #[must_use]
    pub fn dt(&self) -> f64 {
        self.session.config().dt
    }

    /// Total energy (worked out once per state).
    #[must_use]
    pub fn energy(&self) -> f64 {
        if let Some(e) = self.energy_now.get() {
            return e;
        }
        let e = self.session.sim().energy();
        self.energy_now.set(Some(e));
        e
    }

    /// Smallest centre-to-centre distance between two bodies now, metres
    /// (the leader counts unless virtual; `Infinity` with one body).
    #[wasm_bindgen(js_name = minSeparation)]
    pub fn min_separation(&mut self) -> f64 {
        if let Some(d) = self.separation_now {
            return d;
        }
        let d = formica_core::measure::min_separation(
            self.session.sim(),
            &mut self.look.cells,
            &mut |_, _| {},
        );
        self.separation_now = Some(d);
        d
    }

    /// Robots following the track log now.
    #[wasm_bindgen(js_name = trackingCount)]
    #[must_use]
    pub fn tracking_count(&self) -> u32 {
        self.view.tracking.iter().sum()
    }

    /// FNV-1a 64 of every position at every step, as 16 hex digits — the same
    /// number `formica run` prints for the same scenario and inputs.
    #[must_use]
    pub fn hash(&self) -> String {
        format!("{:016x}", self.session.hash())
    }

    /// World width in metres.
    #[wasm_bindgen(js_name = worldWidth)]
    #[must_use]
    pub fn world_width(&self) -> f64 {
        self.session.sim().grid().size().x
    }

    /// World height in metres.
    #[wasm_bindgen(js_name = worldHeight)]
    #[must_use]
    pub fn world_height(&self) -> f64 {
        self.session.sim().grid().size().y
    }

    /// Scenario name.
    #[must_use]
    pub fn name(&self) -> String {
        self.session.config().name.clone()
    }

    /// Where each state array lives in wasm memory, one call per frame:
    /// `[ptr, len]` pairs in the order of [`Formica::layout_names`]. JS makes
    /// `Float32Array`/`Uint32Array` views over `memory.buffer` from them, and
    /// makes them again when the memory grows.
    #[must_use]
    pub fn layout(&self) -> Vec<u32> {
        let v = &self.view;
        #[expect(
            clippy::cast_possible_truncation,
            reason = "the value fits the narrower type here"
        )]
        let entry = |ptr: *const u8, len: usize| [ptr as usize as u32, len as u32];
        let f = |x: &Vec<f32>| entry(x.as_ptr().cast(), x.len());
        let u = |x: &Vec<u32>| entry(x.as_ptr().cast(), x.len());
        let parts = [
            f(&v.center),
            f(&v.control),
            f(&v.heading),
            f(&v.repulsion),
            f(&v.cap),
            f(&v.ray_segment),
            f(&v.ray_distance),
            f(&v.track),
            u(&v.body_kind),
            u(&v.group),
            u(&v.tracking),
            u(&v.link_ends),
            u(&v.link_class),
            u(&v.link_state),
            u(&v.ray_hit),
            u(&v.ray_body),
        ];
        parts.iter().flatten().copied().collect()
    }

    /// Names of the arrays of [`Formica::layout`]: the first eight are `f32`, the rest `u32`.
    #[wasm_bindgen(js_name = layoutNames)]
    pub fn layout_names() -> Vec<String> {
        [
            "center",
            "control",
            "heading",
            "repulsion",
            "cap",
            "raySegment",
            "rayDistance",
            "track",
            "bodyKind",
            "group",
            "tracking",
            "linkEnds",
            "linkClass",
            "linkState",
            "rayHit",
            "rayBody",
        ]
        .map(String::from)
        .to_vec()
    }
}
