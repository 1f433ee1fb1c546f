//! What the page's two controller editors ask the core: whether a script
//! law compiles (and where it does not), why a run stopped (a law that
//! failed on a robot, with its place in the text), and the slots and rigid
//! graph a rigidity shape resolves to for this run's robots and spacing.
//!
//! Everything here reads user text or values, so nothing unwraps: a law
//! that does not compile, a shape that is not one and a shape the core
//! refuses come back as values or as `JsError`s in words.

use formica_core::control::rigidity::Rigidity;
use formica_core::control::script::ScriptLaw;
use formica_core::control::shape::Peer;
use formica_core::control::LawError;
use formica_core::controls::Shape;
use formica_core::state::Halt;
use serde::Serialize;
use wasm_bindgen::prelude::*;

use crate::{js_err, Formica};

/// A law's error as the page shows it: what, and where (1-based; `null`
/// when the core knows no place). `robot` is the follower it failed on
/// (0-based) for a law that failed while running, `null` otherwise.
#[derive(Serialize)]
struct LawErrorJs<'a> {
    robot: Option<usize>,
    message: &'a str,
    line: Option<u32>,
    column: Option<u32>,
}

impl<'a> LawErrorJs<'a> {
    fn of(robot: Option<usize>, e: &'a LawError) -> Self {
        Self {
            robot,
            message: &e.message,
            line: e.line,
            column: e.column,
        }
    }
}

/// A shape resolved: one `[x, y]` per robot in the leader's frame, and the
/// graph's edges as vertex pairs (0 the leader, k + 1 robot k) with their
/// desired distances.
#[derive(Serialize)]
struct ShapeJs {
    slots: Vec<[f64; 2]>,
    edges: Vec<(usize, usize, f64)>,
}

fn to_js(value: &impl Serialize) -> Result<JsValue, JsError> {
    value
        .serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(js_err)
}

/// The graph's vertex of a peer: 0 the leader, robot i is i + 1.
fn vertex(peer: Peer) -> usize {
    match peer {
        Peer::Leader => 0,
        Peer::Robot(i) => i + 1,
    }
}

/// What `shapeSlots` says of a value that is no shape.
const NOT_A_SHAPE: formica_core::lang::Phrase = formica_core::lang::Phrase {
    en: "controller.shape must be a shape's name (wedge, line, column, circle, grid) \
         or a list of [x, y] slots in metres",
    pt: "controller.shape tem de ser o nome de uma forma (wedge, line, column, circle, grid) \
         ou uma lista de posições [x, y] em metros",
};
#[wasm_bindgen]
impl Formica {
    /// Compiles a script law's text as the core would run it: `null` when it
    /// compiles, else `{ robot: null, message, line, column }` (a syntax
    /// error, no `control` function, a refused call, a source too long).
    ///
    /// # Errors
    /// Never in practice.
    #[wasm_bindgen(js_name = checkLaw)]
    pub fn check_law(source: &str) -> Result<JsValue, JsError> {
        match ScriptLaw::compile(source) {
            Ok(_) => Ok(JsValue::NULL),
            Err(e) => to_js(&LawErrorJs::of(None, &e)),
        }
    }

    /// Why the run stopped stepping, or `null` while it runs: a law that
    /// failed on a robot is `{ robot, message, line, column }` (the robot
    /// 0-based among the followers); a step over a bound is `{ robot: null,
    /// message, line: null, column: null }`. A change of parameters, a
    /// rewind or a start over clears it.
    ///
    /// # Errors
    /// Never in practice.
    pub fn halted(&self) -> Result<JsValue, JsError> {
        match self.session.sim().halted() {
            None => Ok(JsValue::NULL),
            Some(Halt::Law { robot, error }) => to_js(&LawErrorJs::of(Some(*robot), error)),
            Some(halt @ Halt::Limit(_)) => to_js(&LawErrorJs {
                robot: None,
                message: &formica_core::lang::Explain::explain(halt, crate::words::lang()),
                line: None,
                column: None,
            }),
        }
    }

    /// The followers, as the rigidity law counts them (one slot each).
    #[wasm_bindgen(js_name = robotCount)]
    #[must_use]
    pub fn robot_count(&self) -> u32 {
        u32::try_from(self.session.sim().robot_count()).unwrap_or(u32::MAX)
    }

    /// The slots and rigid graph the rigidity law builds from `shape` (a
    /// shape's name such as `"wedge"`, or a list of `[x, y]` in metres) for
    /// this run's robots, spaced as the parameters in force say
    /// (`controller.spacing_m`, else the vehicle potential's d0):
    /// `{ slots: [[x, y], …], edges: [[a, b, metres], …] }`.
    ///
    /// # Errors
    /// A value that is no shape, or one the core refuses (not one slot per
    /// robot, two slots in one place, a slot on the leader), in the
    /// core's words.
    #[wasm_bindgen(js_name = shapeSlots)]
    pub fn shape_slots(&self, shape: &JsValue) -> Result<JsValue, JsError> {
        // Through JSON text, as `setParams` reads its parameters.
        let text: String = js_sys::JSON::stringify(shape)
            .map_err(|_| JsError::new(NOT_A_SHAPE.get(crate::words::lang())))?
            .into();
        let shape: Shape = serde_json::from_str(&text)
            .map_err(|_| JsError::new(NOT_A_SHAPE.get(crate::words::lang())))?;
        let config = self.session.config();
        let mut controller = config.controller.clone();
        controller.shape = shape;
        let law = Rigidity::new(
            &controller,
            self.session.sim().robot_count(),
            config.potential.vehicle.d0,
        )
        .map_err(crate::said)?;
        let formation = law.formation();
        to_js(&ShapeJs {
            slots: formation.slots().iter().map(|p| [p.x, p.y]).collect(),
            edges: formation
                .edges()
                .iter()
                .map(|e| (vertex(e.a), vertex(e.b), e.distance))
                .collect(),
        })
    }
}
