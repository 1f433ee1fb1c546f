//! The limits a server keeps to, so that a classroom's worth of clients — or
//! one hostile one — cannot take it down: how many connections, how long a
//! request may take to arrive, how long a connection may sit still.

use std::time::Duration;

/// The limits of one server.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Connections served at once. Each holds a socket and, while it
    /// downloads, a file and a chunk. Past this, new connections wait in the
    /// system's accept queue until one closes: a waiting client is served
    /// late, not refused, and the idle ones ahead of it are closed by the
    /// timeouts below.
    pub max_connections: u32,
    /// Time for a request's head (request line and headers) to arrive,
    /// counted from when the connection is ready for it: from the connect
    /// for the first request, from the end of the last answer for the next.
    /// It closes a client that sends nothing, a keep-alive connection left
    /// idle, and a slowloris trickling its headers a byte at a time.
    pub header_timeout: Duration,
    /// Time a connection may go with no byte moving either way: a client
    /// that stops reading a download (holding its file and chunk) is cut.
    pub stall_timeout: Duration,
    /// Largest request head, and hyper's buffer for a connection's output:
    /// the bound on what one connection holds beyond its file chunk (hyper
    /// takes no less than 8 KiB).
    pub max_head_bytes: usize,
    /// On Ctrl-C, time for downloads under way to finish before the
    /// process ends anyway.
    pub shutdown_grace: Duration,
}

impl Default for Limits {
    /// A classroom: 30 browsers open at most 6 connections each, so 512 is
    /// room to spare (and, with a file each, stays within a system's usual
    /// 1 024 open files).
    fn default() -> Self {
        Self {
            max_connections: 512,
            header_timeout: Duration::from_secs(10),
            stall_timeout: Duration::from_secs(30),
            max_head_bytes: 16 * 1024,
            shutdown_grace: Duration::from_secs(5),
        }
    }
}
