//! A client's side of the lockstep, apart from any network: a core that
//! opens the room from its welcome, schedules each tick's inputs at their
//! steps, steps only as far as the room has confirmed, and says its hash at
//! every report step. `formica class-load`'s simulated students run it, and
//! so do the tests of the room; a browser client keeps the same rules
//! (docs/class.md).

use formica_core::session::Session;
use formica_core::share;

use super::protocol::{Down, Up};

/// Why a client cannot follow its room.
#[derive(Debug, thiserror::Error)]
pub enum Lost {
    /// The welcome's link does not open.
    #[error("the room's link does not open: {0}")]
    Link(String),
    /// A tick's input could not be scheduled (it came too late).
    #[error("an input cannot be applied: {0}")]
    Input(String),
    /// A tick came before any welcome.
    #[error("a tick came before the welcome")]
    NotWelcomed,
}

/// A lockstep client's core and clock.
#[derive(Default)]
pub struct Follower {
    session: Option<Session>,
    upto: u64,
    hash_every: u64,
    reported: u64,
}

impl Follower {
    /// A client that has not joined yet.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Its core, once welcomed.
    #[must_use]
    pub fn session(&self) -> Option<&Session> {
        self.session.as_ref()
    }

    /// The step its core is at (0 before the welcome).
    #[must_use]
    pub fn step(&self) -> u64 {
        self.session.as_ref().map_or(0, |s| s.sim().step_count())
    }

    /// The room's confirmed step, as last told.
    #[must_use]
    pub fn upto(&self) -> u64 {
        self.upto
    }

    /// Takes a message from the server: a welcome or a resync opens the room
    /// afresh, a tick schedules its inputs and moves the confirmed step on.
    /// Nothing steps here: [`Follower::catch_up`] does.
    ///
    /// # Errors
    /// A link that does not open, an input that came too late, a tick
    /// before the welcome.
    pub fn receive(&mut self, down: &Down) -> Result<(), Lost> {
        match down {
            Down::Welcome {
                link,
                upto,
                hash_every,
                ..
            } => {
                self.hash_every = (*hash_every).max(1);
                self.open(link, *upto)
            }
            Down::Resync { link, upto } => self.open(link, *upto),
            Down::Tick { upto, inputs } => {
                let session = self.session.as_mut().ok_or(Lost::NotWelcomed)?;
                for stamped in inputs {
                    session
                        .schedule(stamped.step, stamped.input.clone())
                        .map_err(|e| Lost::Input(e.to_string()))?;
                }
                self.upto = self.upto.max(*upto);
                Ok(())
            }
            _ => Ok(()),
        }
    }

    fn open(&mut self, link: &str, upto: u64) -> Result<(), Lost> {
        let shared = share::decode(link).map_err(|e| Lost::Link(e.to_string()))?;
        let session = Session::from_shared(shared).map_err(|e| Lost::Link(e.to_string()))?;
        self.reported = session.sim().step_count();
        self.session = Some(session);
        self.upto = upto;
        Ok(())
    }

    /// Steps the core up to the confirmed step, `most` steps at most (a
    /// frame's worth), and returns the hash reports due on the way.
    pub fn catch_up(&mut self, most: u64) -> Vec<Up> {
        let mut reports = Vec::new();
        let Some(session) = self.session.as_mut() else {
            return reports;
        };
        for _ in 0..most {
            if session.sim().step_count() >= self.upto {
                break;
            }
            // A halted run stays put on every client alike; so does its hash.
            let _ = session.step();
            let step = session.sim().step_count();
            if step % self.hash_every == 0 && step > self.reported {
                self.reported = step;
                reports.push(Up::Hash {
                    step,
                    hash: format!("{:016x}", session.hash()),
                });
            }
        }
        reports
    }
}
