//! The class's messages, as JSON text frames over one WebSocket per client:
//! what a client sends ([`Up`]), what the server sends ([`Down`]), and the
//! inputs the server orders and stamps ([`Stamped`]: a share link's event). Every
//! client's core applies the same stamped inputs at the same steps, so the
//! inputs are all that crosses the wire — never the state.

use formica_core::share::Event;
use serde::{Deserialize, Serialize};

/// Who a client is in its room.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The room's teacher: changes the world and the parameters, pauses,
    /// resets, hands seats over and removes students.
    Teacher,
    /// A student: drives its seat's leader or robot.
    Student,
    /// A view for the projector: drives nothing.
    Observer,
}

/// A message from a client.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "t", rename_all = "snake_case", deny_unknown_fields)]
pub enum Up {
    /// Opens a new room on the scenario of a share link (the page's
    /// `shareLink()`), whose teacher the sender becomes: the welcome
    /// carries the room's code and the teacher token.
    Create {
        /// The share link payload.
        link: String,
    },
    /// Joins room `room` as `role`. A teacher gives the teacher token; a
    /// student gives its seat token to take its seat back after a
    /// reconnect, or none for a new seat.
    Join {
        /// The room's code.
        room: String,
        /// As whom.
        role: Role,
        /// The teacher token, or a seat token.
        #[serde(default)]
        token: Option<String>,
        /// A name to show the teacher (a student's).
        #[serde(default)]
        name: Option<String>,
    },
    /// The seat's leader or robot is driven at this velocity, m/s.
    Drive {
        /// x component.
        vx: f64,
        /// y component.
        vy: f64,
        /// The sender's own number for it, echoed in its [`Stamped`].
        #[serde(default)]
        seq: Option<u64>,
    },
    /// The seat lets go: its robot goes back to its law, its leader stops.
    Release,
    /// The teacher: new parameters, the scenario's keys as JSON.
    Params {
        /// Every key, as the page's `params()` gives them.
        params: serde_json::Value,
    },
    /// The teacher: a disc painted on the world, in metres.
    Paint {
        /// Centre, x.
        x: f64,
        /// Centre, y.
        y: f64,
        /// Radius.
        radius: f64,
        /// An obstacle, or free space.
        obstacle: bool,
    },
    /// The teacher: the room's clock stops or runs on.
    Pause {
        /// Stopped.
        paused: bool,
    },
    /// The teacher: the room starts over from its scenario.
    Reset,
    /// The teacher: seat `seat`'s token is renewed, so the next student to
    /// join takes it and the one who held it is out of it.
    Free {
        /// The seat.
        seat: u32,
    },
    /// The teacher: the client in seat `seat` leaves the room and its seat
    /// is freed.
    Kick {
        /// The seat.
        seat: u32,
    },
    /// The teacher: the class is over. Every client is closed, and the
    /// room is gone, its files on disk too.
    Close,
    /// The client's trajectory hash (hex) on reaching step `step`.
    Hash {
        /// The step.
        step: u64,
        /// [`formica_core::session::Session::hash`], as 16 hex digits.
        hash: String,
    },
    /// Asks for a [`Down::Pong`], to measure the round trip.
    Ping {
        /// Echoed back.
        id: u64,
    },
}

/// What one seat drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Target {
    /// The operator's leader.
    Leader,
    /// Follower `robot` (0-based), a hierarchy group's head.
    Robot {
        /// The follower.
        robot: u32,
    },
}

/// An input the server ordered, stamped with the step before which it
/// applies: a share link's event, as JSON (its velocities and strokes are
/// `f32`, as a link stores them, so every core applies the same bits).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stamped {
    /// The step it applies at (before that step is taken).
    pub step: u64,
    /// The seat that sent it (none for the teacher's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seat: Option<u32>,
    /// The sender's own number for it, echoed so it can time the trip.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seq: Option<u64>,
    /// The input.
    pub input: Event,
}

/// One seat, as the teacher sees it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeatView {
    /// The seat's number.
    pub seat: u32,
    /// What it drives.
    pub target: Target,
    /// The student's name, if one holds it.
    pub name: Option<String>,
    /// Whether a student holds it (its token works), connected or not.
    #[serde(default)]
    pub taken: bool,
    /// Whether its student is connected now.
    pub connected: bool,
    /// The student's last measured round trip, milliseconds.
    pub latency_ms: Option<f64>,
    /// Whether its last hash matched the server's (`None` before any).
    pub in_sync: Option<bool>,
}

/// A message from the server.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "t", rename_all = "snake_case")]
pub enum Down {
    /// The room, as a client joins it or resyncs: its start and every input
    /// since as a share link (the page opens it as any link), and how far
    /// the room's clock has gone.
    Welcome {
        /// The room's code.
        room: String,
        /// As whom the client joined.
        role: Role,
        /// Its seat, if a student.
        seat: Option<u32>,
        /// What the seat drives.
        target: Option<Target>,
        /// The token to rejoin with (a student's seat token).
        token: Option<String>,
        /// The share link payload: the room's start and every input so far.
        link: String,
        /// Steps the room's clock has confirmed: the client may step up to here.
        upto: u64,
        /// Whether the room's clock is stopped.
        paused: bool,
        /// Steps between hash reports.
        hash_every: u64,
    },
    /// The room's clock moved on: step up to `upto`, applying `inputs`
    /// (stamped at steps after the last tick's `upto`) on the way.
    Tick {
        /// The confirmed step.
        upto: u64,
        /// The inputs since the last tick.
        inputs: Vec<Stamped>,
    },
    /// The client's state left the room's: start again from this
    /// [`Down::Welcome`]'s contents.
    Resync {
        /// The share link payload.
        link: String,
        /// The confirmed step.
        upto: u64,
    },
    /// To the teacher: the seats, who holds them, their latency and sync.
    Seats {
        /// Every seat.
        seats: Vec<SeatView>,
        /// Hash mismatches seen since the room began.
        desyncs: u64,
    },
    /// The clock stopped or runs again.
    Paused {
        /// Stopped.
        paused: bool,
    },
    /// The answer to [`Up::Ping`].
    Pong {
        /// The ping's id.
        id: u64,
    },
    /// A refusal that leaves the client connected (a student's teacher-only
    /// message, a value out of range).
    Refused {
        /// Why, in words.
        why: String,
    },
    /// The server closes the connection, and why.
    Bye {
        /// Why, in words.
        why: String,
        /// Whether the client should come back by itself (it fell behind,
        /// went quiet, or the server is stopping) rather than stay out (it
        /// was refused, kicked, or the class is over).
        #[serde(default)]
        retry: bool,
    },
}
