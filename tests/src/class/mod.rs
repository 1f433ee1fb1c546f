//! A class in one world: `formica serve --class` keeps rooms where every
//! student's browser steers one body of a shared world, in lockstep. The
//! core is bit-deterministic, so the server sends inputs, never state: it
//! orders them, stamps each with the step at which it applies, and confirms
//! steps a tick at a time; every client steps only as far as confirmed and
//! reports its trajectory hash, which the server's own core checks.
//!
//! - [`protocol`]: the messages, as JSON over WebSocket;
//! - [`room`]: one room's seats, clock and core, apart from the network;
//! - [`client`]: a client's side of the lockstep, apart from the network;
//! - [`load`]: `formica class-load`, simulated students against a server;
//! - [`server`]: the WebSocket, a task per room and per connection;
//! - [`store`]: rooms on disk, so a restart keeps them;
//! - [`tokens`]: room codes and tokens, and their entropy.

pub mod client;
pub mod load;
pub mod protocol;
pub mod room;
pub mod server;
pub mod store;
pub mod tokens;

use std::time::Duration;

/// The bounds a class server keeps to, so that one client — hostile or
/// broken — cannot slow the others or take the server down.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bounds {
    /// Rooms open at once.
    pub max_rooms: usize,
    /// Clients in one room (students, teacher and projectors).
    pub max_clients: usize,
    /// Messages a client may send in a second, on average.
    pub messages_per_second: u32,
    /// Messages a client may send at once above that rate.
    pub message_burst: u32,
    /// The largest message a student or a projector may send, bytes.
    pub max_student_bytes: usize,
    /// The largest message the teacher may send (a change of every
    /// parameter is a few kB), bytes.
    pub max_teacher_bytes: usize,
    /// Failed joins a minute from one address (a wrong code or token):
    /// past this its joins are refused until the minute is out.
    pub joins_per_minute: u32,
    /// A client that sends nothing for this long is closed.
    pub idle: Duration,
    /// Messages queued for a client that reads them too slowly: past this
    /// it is closed rather than let hold the room back.
    pub send_queue: usize,
    /// WebSockets open at once, over every room (each holds a socket: the
    /// system's usual 1 024 open files bound them anyway).
    pub max_sockets: usize,
    /// A room nobody is in for this long is closed, its files removed: a
    /// long-running server does not fill up with last week's classes.
    pub room_expiry: Duration,
}

impl Default for Bounds {
    /// A school: a few classes at once, of up to a few hundred students,
    /// each sending drives at a frame's pace.
    fn default() -> Self {
        Self {
            max_rooms: 64,
            max_clients: 250,
            messages_per_second: 60,
            message_burst: 120,
            max_student_bytes: 1024,
            max_teacher_bytes: 64 * 1024,
            joins_per_minute: 20,
            idle: Duration::from_secs(60),
            send_queue: 256,
            max_sockets: 900,
            room_expiry: Duration::from_secs(12 * 3600),
        }
    }
}
