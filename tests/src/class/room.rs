//! One room's lockstep, apart from any network: the seats and their
//! tokens, the inputs clients send, ordered and stamped with the step at
//! which they apply, the room's clock that confirms steps a tick at a time,
//! and the server's own core, stepped to every confirmed step, whose hashes
//! the clients' are checked against.
//!
//! The rule that keeps every client equal: an input that arrives between
//! two ticks is stamped with the step the room has confirmed so far — the
//! first step no client may have taken yet — and goes out with the next
//! tick, which confirms steps past it. A client steps only up to the last
//! confirmed step, so it always holds every input of every step it takes.

use std::collections::VecDeque;

use formica_core::config::Config;
use formica_core::formation::LinkClass;
use formica_core::lang::{Explain, Lang};
use formica_core::session::{quantised, world_shaping_change, Session};
use formica_core::share::{self, Event, Shared};

use super::protocol::{Down, Role, SeatView, Stamped, Target, Up};
use super::store::{Meta, Saved, SeatRecord};
use super::tokens;

/// Steps between the hashes clients report: one a second at the thesis'
/// `dt` of 0.01 s.
pub const HASH_EVERY: u64 = 100;

/// Hashes the server keeps, one per [`HASH_EVERY`] steps: a client's report
/// older than this is not judged.
const HASHES_KEPT: usize = 64;

/// The fastest a seat may be driven, m/s: far above any robot's `v_max`, so
/// a real drag is never cut, and a hostile value is refused.
pub const MAX_DRIVE: f64 = 100.0;

/// One seat: a body of the world a student drives.
#[derive(Clone, Debug)]
pub struct Seat {
    /// What it drives.
    pub target: Target,
    /// The token that drives it, once a student took it.
    pub token: Option<String>,
    /// The student's name.
    pub name: Option<String>,
    /// Whether its student is connected now.
    pub connected: bool,
    /// The last round trip measured, ms.
    pub latency_ms: Option<f64>,
    /// Whether its last hash report matched.
    pub in_sync: Option<bool>,
}

/// Why a message was refused: a sentence for the client.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct Refused(pub String);

/// What a hash report says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The client's hash is the room's.
    Equal,
    /// It is not: the client must start again from the room's state.
    Differs,
    /// The room keeps no hash of that step (too old, not a report step,
    /// or not yet reached): nothing is judged.
    Unjudged,
}

/// A room: its scenario, its seats, its clock and its core.
pub struct Room {
    code: String,
    teacher: String,
    start: Shared,
    session: Session,
    seats: Vec<Seat>,
    upto: u64,
    due: Vec<(Option<u32>, Option<u64>, Event)>,
    paused: bool,
    steps_per_tick: u64,
    hashes: VecDeque<(u64, u64)>,
    desyncs: u64,
}

/// The seats of a world: the operator's leader, then each hierarchy
/// group's head, then every other follower, in the world's order.
fn seats_of(session: &Session) -> Vec<Seat> {
    let seat = |target| Seat {
        target,
        token: None,
        name: None,
        connected: false,
        latency_ms: None,
        in_sync: None,
    };
    let classes = &session.sim().topology().leader_class;
    let robots = u32::try_from(classes.len()).unwrap_or(u32::MAX);
    let heads = (0..robots).filter(|&r| classes[r as usize] == LinkClass::GroupLeader);
    let rest = (0..robots).filter(|&r| classes[r as usize] != LinkClass::GroupLeader);
    std::iter::once(seat(Target::Leader))
        .chain(heads.chain(rest).map(|robot| seat(Target::Robot { robot })))
        .collect()
}

impl Room {
    /// A room called `code`, taught by the holder of `teacher`, on the
    /// scenario of `start` (a share link's contents; its inputs, if any,
    /// are the room's first), its clock confirming `steps_per_tick` steps
    /// a tick.
    ///
    /// # Errors
    /// When the scenario does not build, in its words.
    pub fn new(
        code: String,
        teacher: String,
        start: Shared,
        steps_per_tick: u64,
    ) -> Result<Self, Refused> {
        let session = Session::from_shared(start.clone()).map_err(|e| Refused(e.to_string()))?;
        let seats = seats_of(&session);
        let mut room = Self {
            code,
            teacher,
            start,
            session,
            seats,
            upto: 0,
            due: Vec::new(),
            paused: false,
            steps_per_tick: steps_per_tick.max(1),
            hashes: VecDeque::new(),
            desyncs: 0,
        };
        room.keep_hash();
        Ok(room)
    }

    /// The room's code.
    #[must_use]
    pub fn code(&self) -> &str {
        &self.code
    }

    /// The confirmed step.
    #[must_use]
    pub fn upto(&self) -> u64 {
        self.upto
    }

    /// Whether the clock is stopped.
    #[must_use]
    pub fn paused(&self) -> bool {
        self.paused
    }

    /// The seats.
    #[must_use]
    pub fn seats(&self) -> &[Seat] {
        &self.seats
    }

    /// The server's core.
    #[must_use]
    pub fn session(&self) -> &Session {
        &self.session
    }

    /// Hash mismatches seen.
    #[must_use]
    pub fn desyncs(&self) -> u64 {
        self.desyncs
    }

    /// Whether `token` is the teacher's.
    #[must_use]
    pub fn is_teacher(&self, token: Option<&str>) -> bool {
        token.is_some_and(|t| tokens::same(t, &self.teacher))
    }

    /// The seat `token` drives, if any.
    #[must_use]
    pub fn seat_of(&self, token: &str) -> Option<u32> {
        let at = self
            .seats
            .iter()
            .position(|s| s.token.as_deref().is_some_and(|t| tokens::same(token, t)))?;
        u32::try_from(at).ok()
    }

    /// A student joins: with `token`, the seat it drives; without, the
    /// first seat nobody has taken, with a new token.
    ///
    /// # Errors
    /// A token that drives no seat here, or no seat left.
    pub fn join_student(
        &mut self,
        token: Option<&str>,
        name: Option<String>,
    ) -> Result<(u32, String), Refused> {
        let at = match token {
            Some(t) => self.seat_of(t).ok_or_else(|| {
                Refused("that seat token drives no seat in this room (it was freed or is from another room)".into())
            })? as usize,
            None => self
                .seats
                .iter()
                .position(|s| s.token.is_none())
                .ok_or_else(|| Refused("every seat in this room is taken".into()))?,
        };
        let seat = &mut self.seats[at];
        if seat.token.is_none() {
            seat.token = Some(tokens::token().map_err(|e| Refused(e.to_string()))?);
        }
        if name.is_some() {
            seat.name = name.map(|n| n.chars().filter(|c| !c.is_control()).take(40).collect());
        }
        seat.connected = true;
        let token = seat.token.clone().unwrap_or_default();
        Ok((u32::try_from(at).unwrap_or(u32::MAX), token))
    }

    /// Seat `seat`'s student went away (it keeps the seat, to come back
    /// to): its robot goes back to its law, its leader stops.
    pub fn left(&mut self, seat: u32) {
        if let Some(s) = self.seats.get_mut(seat as usize) {
            s.connected = false;
            self.release(seat);
        }
    }

    /// The teacher frees seat `seat`: its token drives nothing any more,
    /// and the next student to join takes it.
    pub fn free(&mut self, seat: u32) {
        if let Some(s) = self.seats.get_mut(seat as usize) {
            s.token = None;
            s.name = None;
            s.in_sync = None;
            s.latency_ms = None;
            self.release(seat);
        }
    }

    fn release(&mut self, seat: u32) {
        let input = match self.seats.get(seat as usize).map(|s| s.target) {
            Some(Target::Leader) => Event::Drive { vx: 0.0, vy: 0.0 },
            Some(Target::Robot { robot }) => Event::Release { robot },
            None => return,
        };
        self.queue(Some(seat), None, input);
    }

    /// Queues an input for the next tick; a seat's new drive replaces one
    /// it sent since the last tick, so a fast drag costs one input a tick.
    fn queue(&mut self, seat: Option<u32>, seq: Option<u64>, input: Event) {
        let drives = |i: &Event| {
            matches!(
                i,
                Event::Drive { .. } | Event::Steer { .. } | Event::Release { .. }
            )
        };
        if seat.is_some() && drives(&input) {
            if let Some(slot) = self
                .due
                .iter_mut()
                .find(|(s, _, i)| *s == seat && drives(i))
            {
                *slot = (seat, seq, input);
                return;
            }
        }
        self.due.push((seat, seq, input));
    }

    /// A student's message, from seat `seat`.
    ///
    /// # Errors
    /// A velocity that is not a finite number within [`MAX_DRIVE`], or a
    /// message only the teacher may send.
    pub fn from_student(&mut self, seat: u32, up: &Up) -> Result<(), Refused> {
        match up {
            Up::Drive { vx, vy, seq } => {
                if !(vx.is_finite() && vy.is_finite() && vx.hypot(*vy) <= MAX_DRIVE) {
                    return Err(Refused(format!(
                        "a drive must be finite and at most {MAX_DRIVE} m/s, got ({vx}, {vy})"
                    )));
                }
                let (vx, vy) = (quantised(*vx), quantised(*vy));
                let input = match self.seats.get(seat as usize).map(|s| s.target) {
                    Some(Target::Leader) => Event::Drive { vx, vy },
                    Some(Target::Robot { robot }) => Event::Steer { robot, vx, vy },
                    None => return Err(Refused(format!("no seat {seat}"))),
                };
                self.queue(Some(seat), *seq, input);
                Ok(())
            }
            Up::Release => {
                self.release(seat);
                Ok(())
            }
            Up::Params { .. }
            | Up::Paint { .. }
            | Up::Pause { .. }
            | Up::Reset
            | Up::Free { .. }
            | Up::Kick { .. }
            | Up::Close => Err(Refused("only the room's teacher may do that".into())),
            Up::Create { .. } | Up::Join { .. } | Up::Hash { .. } | Up::Ping { .. } => Ok(()),
        }
    }

    /// The teacher's change of the world or the parameters, or a drive of
    /// the leader (the teacher holds no seat; their drive is the leader's).
    ///
    /// # Errors
    /// Parameters that do not parse, are out of their domain or would
    /// reshape the world (those need a new room), a stroke off the world;
    /// in words, and nothing changes.
    pub fn from_teacher(&mut self, up: &Up) -> Result<(), Refused> {
        match up {
            Up::Params { params } => {
                let text = params.to_string();
                let mut de = serde_json::Deserializer::from_str(&text);
                let config: Config = serde_path_to_error::deserialize(&mut de)
                    .map_err(|e| Refused(format!("key `{}`: {}", e.path(), e.inner())))?;
                config
                    .validate()
                    .map_err(|e| Refused(e.explain(Lang::En)))?;
                if let Some(key) = world_shaping_change(self.session.config(), &config) {
                    return Err(Refused(format!(
                        "`{key}` changes what the world's pixels mean: start a new room for it"
                    )));
                }
                self.queue(None, None, Event::Config(Box::new(config)));
                Ok(())
            }
            Up::Paint {
                x,
                y,
                radius,
                obstacle,
            } => {
                let mpp = self.session.config().meters_per_pixel;
                let height = f64::from(self.session.map().height());
                let (col, row, r) = (x / mpp, height - y / mpp, radius / mpp);
                let fits = |v: f64, max: f64| v.is_finite() && (-1.0..=max + 1.0).contains(&v);
                let width = f64::from(self.session.map().width());
                if !(fits(col, width) && fits(row, height) && r.is_finite() && r > 0.0 && r <= 64.0)
                {
                    return Err(Refused(
                        "a stroke must lie on the world, with a radius of 1 to 64 pixels".into(),
                    ));
                }
                #[expect(clippy::cast_possible_truncation, reason = "pixels of a bounded world")]
                let input = Event::Paint {
                    col: col as f32,
                    row: row as f32,
                    radius: r as f32,
                    class: u8::from(*obstacle),
                };
                self.queue(None, None, input);
                Ok(())
            }
            Up::Drive { .. } | Up::Release => self.from_student(0, up),
            Up::Pause { paused } => {
                self.paused = *paused;
                Ok(())
            }
            Up::Free { seat } => {
                self.free(*seat);
                Ok(())
            }
            Up::Reset
            | Up::Kick { .. }
            | Up::Close
            | Up::Create { .. }
            | Up::Join { .. }
            | Up::Hash { .. }
            | Up::Ping { .. } => Ok(()),
        }
    }

    /// The room starts over from its scenario: step 0, the inputs gone,
    /// the seats kept.
    ///
    /// # Errors
    /// Never in practice (the scenario built once).
    pub fn reset(&mut self) -> Result<(), Refused> {
        self.session =
            Session::from_shared(self.start.clone()).map_err(|e| Refused(e.to_string()))?;
        self.upto = 0;
        self.due.clear();
        self.hashes.clear();
        self.keep_hash();
        for s in &mut self.seats {
            s.in_sync = None;
        }
        Ok(())
    }

    /// The room's clock moves one tick: the inputs since the last one are
    /// stamped with the step confirmed so far, the core steps past them,
    /// and the tick confirms the steps up to its end. `None` while paused.
    pub fn tick(&mut self) -> Option<Down> {
        if self.paused {
            return None;
        }
        let mut inputs = Vec::with_capacity(self.due.len());
        for (seat, seq, input) in std::mem::take(&mut self.due) {
            // The core checks what it schedules: an input it refuses (too
            // many for a link) is dropped here, for every client alike.
            if self.session.schedule(self.upto, input.clone()).is_ok() {
                inputs.push(Stamped {
                    step: self.upto,
                    seat,
                    seq,
                    input,
                });
            }
        }
        for _ in 0..self.steps_per_tick {
            let before = self.session.sim().step_count();
            let _ = self.session.step();
            if self.session.sim().step_count() == before {
                // A halted run (a bound) stays where it is on every client
                // alike, so the clock stops there too: no client is left
                // behind a step it can never take. A reset starts it again.
                break;
            }
            self.upto += 1;
            self.keep_hash();
        }
        Some(Down::Tick {
            upto: self.upto,
            inputs,
        })
    }

    fn keep_hash(&mut self) {
        if self.upto % HASH_EVERY == 0 {
            if self.hashes.len() == HASHES_KEPT {
                self.hashes.pop_front();
            }
            self.hashes.push_back((self.upto, self.session.hash()));
        }
    }

    /// A client's hash `hash` (16 hex digits) on reaching `step`, judged
    /// against the room's; a seat's report is kept for the teacher to see.
    pub fn judge(&mut self, seat: Option<u32>, step: u64, hash: &str) -> Verdict {
        let Some(&(_, ours)) = self.hashes.iter().find(|(s, _)| *s == step) else {
            return Verdict::Unjudged;
        };
        let equal = u64::from_str_radix(hash, 16).is_ok_and(|h| h == ours);
        if let Some(s) = seat.and_then(|s| self.seats.get_mut(s as usize)) {
            s.in_sync = Some(equal);
        }
        if equal {
            Verdict::Equal
        } else {
            self.desyncs += 1;
            Verdict::Differs
        }
    }

    /// Seat `seat`'s round trip, measured by a ping.
    pub fn measured(&mut self, seat: u32, ms: f64) {
        if let Some(s) = self.seats.get_mut(seat as usize) {
            s.latency_ms = Some(ms);
        }
    }

    /// What a client joining as `role` (in `seat`, with `token`) is sent:
    /// the room so far as a share link, and its clock.
    #[must_use]
    pub fn welcome(&self, role: Role, seat: Option<u32>, token: Option<String>) -> Down {
        Down::Welcome {
            room: self.code.clone(),
            role,
            seat,
            target: seat
                .and_then(|s| self.seats.get(s as usize))
                .map(|s| s.target),
            token,
            link: self.link(),
            upto: self.upto,
            paused: self.paused,
            hash_every: HASH_EVERY,
        }
    }

    /// The room's settings and seats, as the store keeps them.
    #[must_use]
    pub fn meta(&self) -> Meta {
        Meta {
            code: self.code.clone(),
            teacher: self.teacher.clone(),
            steps_per_tick: self.steps_per_tick,
            paused: self.paused,
            seats: self
                .seats
                .iter()
                .map(|s| SeatRecord {
                    target: s.target,
                    token: s.token.clone(),
                    name: s.name.clone(),
                })
                .collect(),
        }
    }

    /// The scenario the room started from, as a share link.
    #[must_use]
    pub fn start_link(&self) -> String {
        share::encode(&self.start)
    }

    /// A room as the store saved it: its scenario, its seats, its snapshot
    /// if it has one, and every tick past it that reached the disk
    /// replayed, so it stands at the last confirmed step saved.
    ///
    /// # Errors
    /// A scenario that does not open, seats that are not this world's, or
    /// a tick whose inputs cannot be applied, in words.
    pub fn restore(saved: &Saved) -> Result<Self, Refused> {
        let start = share::decode(&saved.start).map_err(|e| Refused(e.to_string()))?;
        let meta = &saved.meta;
        let mut room = Self::new(
            meta.code.clone(),
            meta.teacher.clone(),
            start,
            meta.steps_per_tick,
        )?;
        if meta.seats.len() != room.seats.len()
            || meta
                .seats
                .iter()
                .zip(&room.seats)
                .any(|(m, s)| m.target != s.target)
        {
            return Err(Refused("the saved seats are not this world's".into()));
        }
        for (seat, record) in room.seats.iter_mut().zip(&meta.seats) {
            seat.token.clone_from(&record.token);
            seat.name.clone_from(&record.name);
        }
        room.paused = meta.paused;
        if let Some(link) = &saved.snapshot {
            let shared = share::decode(link).map_err(|e| Refused(e.to_string()))?;
            room.session = Session::from_shared(shared).map_err(|e| Refused(e.to_string()))?;
            room.upto = room.session.sim().step_count();
            room.hashes.clear();
            room.keep_hash();
        }
        // Ticks the snapshot holds (a kill between writing it and emptying
        // the log) are skipped.
        let from = room.upto;
        for tick in saved.ticks.iter().filter(|t| t.upto > from) {
            for stamped in &tick.inputs {
                room.session
                    .schedule(stamped.step, stamped.input.clone())
                    .map_err(|e| Refused(e.to_string()))?;
            }
            while room.upto < tick.upto {
                let _ = room.session.step();
                room.upto += 1;
                room.keep_hash();
            }
        }
        Ok(room)
    }

    /// The room at its confirmed step, as a share link that starts there
    /// (a snapshot: a joining client does not replay the room's past), or
    /// `None` when it is over the links' length limit (a navigation field
    /// the world changed under is written whole, for a few steps).
    #[must_use]
    pub fn snapshot_link(&self) -> Option<String> {
        let link = share::encode_quick(&self.session.snapshot());
        (link.len() <= formica_core::limits::MAX_LINK_BYTES).then_some(link)
    }

    /// The room starts its recording again from a snapshot at its
    /// confirmed step, which it returns as a link: what it remembers of
    /// its inputs (its link when no snapshot fits one, and the count
    /// [`formica_core::limits::MAX_EVENTS`] bounds) is then only what came
    /// since. The run goes on bit for bit (a snapshot is the whole state).
    /// `None`, and nothing changes, when no snapshot fits a link now.
    pub fn rebase(&mut self) -> Option<String> {
        let link = self.snapshot_link()?;
        let shared = share::decode(&link).ok()?;
        self.session = Session::from_shared(shared).ok()?;
        Some(link)
    }

    /// What a joining client opens: the room's snapshot, or the room from
    /// its start to the confirmed step when no snapshot fits a link.
    #[must_use]
    pub fn link(&self) -> String {
        self.snapshot_link()
            .unwrap_or_else(|| share::encode_quick(&self.session.shared()))
    }

    /// The seats as the teacher sees them.
    #[must_use]
    pub fn seat_views(&self) -> Down {
        Down::Seats {
            seats: self
                .seats
                .iter()
                .enumerate()
                .map(|(i, s)| SeatView {
                    seat: u32::try_from(i).unwrap_or(u32::MAX),
                    target: s.target,
                    name: s.name.clone(),
                    taken: s.token.is_some(),
                    connected: s.connected,
                    latency_ms: s.latency_ms,
                    in_sync: s.in_sync,
                })
                .collect(),
            desyncs: self.desyncs,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::class::client::Follower;
    use std::path::Path;

    /// A worlds/ scenario as a room's start.
    fn scenario(name: &str) -> Shared {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../worlds");
        formica_core::scenario::load_shared(&root.join(format!("{name}.toml"))).expect("loads")
    }

    fn room(name: &str) -> Room {
        Room::new("ABCD2345".into(), "teacher-token".into(), scenario(name), 5).expect("builds")
    }

    /// The room's recording started again from its snapshot, and shorter for it.
    fn rebase(room: &mut Room) {
        let before = room.session().shared().events.len();
        assert!(room.rebase().is_some(), "a snapshot of a small world fits");
        let after = room.session().shared().events.len();
        assert!(
            after < before,
            "the recording starts again: {before} → {after}"
        );
    }

    /// Every client that follows the room's ticks — from the start, or
    /// joining late — has the room's hash at every report step, whatever
    /// the students and the teacher send.
    #[test]
    fn every_client_keeps_the_room_s_trajectory_bit_for_bit() {
        let mut room = room("test6");
        let (a, _) = room.join_student(None, Some("Ana".into())).expect("a seat");
        let (b, _) = room
            .join_student(None, Some("Bruno".into()))
            .expect("a seat");
        assert_eq!((a, b), (0, 1));
        assert_eq!(
            room.seats()[1].target,
            Target::Robot { robot: 0 },
            "a group head"
        );
        let mut clients = vec![Follower::new(), Follower::new()];
        for c in &mut clients {
            c.receive(&room.welcome(Role::Student, None, None))
                .expect("opens");
        }
        let mut late = Follower::new();
        let mut late_from = 0;
        let mut reports = 0;
        for tick in 0..120u32 {
            let t = f64::from(tick) / 10.0;
            room.from_student(
                a,
                &Up::Drive {
                    vx: t.cos(),
                    vy: t.sin(),
                    seq: None,
                },
            )
            .expect("drives");
            room.from_student(
                b,
                &Up::Drive {
                    vx: -1.0,
                    vy: 0.3,
                    seq: None,
                },
            )
            .expect("drives");
            if tick == 40 {
                room.from_teacher(&Up::Paint {
                    x: 30.0,
                    y: 20.0,
                    radius: 1.0,
                    obstacle: true,
                })
                .expect("paints");
                let mut params = serde_json::to_value(room.session().config()).expect("json");
                params["potential"]["vehicle"]["xi"] = serde_json::json!(0.9);
                room.from_teacher(&Up::Params { params })
                    .expect("a live change");
            }
            if tick == 60 {
                room.from_student(b, &Up::Release).expect("lets go");
            }
            if tick == 50 || tick == 90 {
                rebase(&mut room);
            }
            let down = room.tick().expect("running");
            if tick == 70 {
                late.receive(&room.welcome(Role::Observer, None, None))
                    .expect("opens");
                late_from = room.upto();
                assert_eq!(
                    late.step(),
                    late_from,
                    "a late joiner starts at the room's step"
                );
            } else if tick > 70 {
                late.receive(&down).expect("in time");
            }
            for c in &mut clients {
                c.receive(&down).expect("in time");
            }
            for c in clients.iter_mut().chain(std::iter::once(&mut late)) {
                for up in c.catch_up(u64::MAX) {
                    let Up::Hash { step, hash } = up else {
                        continue;
                    };
                    assert_eq!(room.judge(None, step, &hash), Verdict::Equal, "step {step}");
                    reports += 1;
                }
            }
        }
        assert_eq!(room.upto(), 600);
        for c in clients.iter().chain(std::iter::once(&late)) {
            assert_eq!(c.step(), 600);
            assert_eq!(c.session().map(Session::hash), Some(room.session().hash()));
        }
        // The late joiner reports the report steps after its welcome's.
        let late_reports = 6 - late_from / HASH_EVERY;
        assert_eq!(
            reports,
            2 * 6 + late_reports,
            "each client reports once a second"
        );
        assert_eq!(room.desyncs(), 0);
    }

    #[test]
    fn a_wrong_hash_is_a_desync_and_an_unknown_step_is_not_judged() {
        let mut room = room("test1");
        for _ in 0..20 {
            room.tick();
        }
        let ours = format!("{:016x}", {
            let mut c = Follower::new();
            c.receive(&room.welcome(Role::Observer, None, None))
                .expect("opens");
            while c.step() < 100 {
                c.catch_up(1);
            }
            c.session().map(Session::hash).unwrap_or_default()
        });
        assert_eq!(room.judge(Some(0), 100, &ours), Verdict::Equal);
        assert_eq!(
            room.judge(Some(0), 100, "0000000000000000"),
            Verdict::Differs
        );
        assert_eq!(room.judge(Some(0), 100, "not hex"), Verdict::Differs);
        assert_eq!(room.seats()[0].in_sync, Some(false));
        assert_eq!(
            room.judge(None, 101, &ours),
            Verdict::Unjudged,
            "no report step"
        );
        assert_eq!(
            room.judge(None, 10_000, &ours),
            Verdict::Unjudged,
            "not reached"
        );
        assert_eq!(room.desyncs(), 2);
    }

    #[test]
    fn a_seat_token_drives_its_own_seat_only_and_a_student_never_teaches() {
        let mut room = room("test6");
        let (a, token_a) = room.join_student(None, None).expect("a seat");
        let (b, token_b) = room.join_student(None, None).expect("a seat");
        assert_ne!(token_a, token_b);
        assert_eq!(room.seat_of(&token_a), Some(a));
        assert_eq!(room.seat_of(&token_b), Some(b));
        // A reconnect with the token gets the same seat back.
        room.left(a);
        assert!(!room.seats()[a as usize].connected);
        assert_eq!(room.join_student(Some(&token_a), None).map(|j| j.0), Ok(a));
        assert!(room
            .join_student(Some("0123456789abcdef0123456789abcdef"), None)
            .is_err());
        assert!(!room.is_teacher(Some(&token_a)));
        assert!(!room.is_teacher(None));
        assert!(room.is_teacher(Some("teacher-token")));
        for up in [
            Up::Pause { paused: true },
            Up::Reset,
            Up::Kick { seat: b },
            Up::Free { seat: b },
            Up::Paint {
                x: 1.0,
                y: 1.0,
                radius: 1.0,
                obstacle: true,
            },
            Up::Params {
                params: serde_json::json!({}),
            },
        ] {
            assert!(room.from_student(a, &up).is_err(), "{up:?}");
        }
        // Freed, a seat's old token drives nothing, and the next student takes it.
        room.free(b);
        assert_eq!(room.seat_of(&token_b), None);
        let (again, token) = room.join_student(None, None).expect("the freed seat");
        assert_eq!(again, b);
        assert_ne!(token, token_b);
    }

    #[test]
    fn drives_out_of_bounds_are_refused_and_a_fast_drag_costs_one_input_a_tick() {
        let mut room = room("test1");
        let (a, _) = room.join_student(None, None).expect("a seat");
        for bad in [f64::NAN, f64::INFINITY, 1e9] {
            assert!(room
                .from_student(
                    a,
                    &Up::Drive {
                        vx: bad,
                        vy: 0.0,
                        seq: None
                    }
                )
                .is_err());
        }
        for k in 0..30u32 {
            room.from_student(
                a,
                &Up::Drive {
                    vx: f64::from(k) * 0.01,
                    vy: 0.0,
                    seq: Some(u64::from(k)),
                },
            )
            .expect("drives");
        }
        let Some(Down::Tick { inputs, upto }) = room.tick() else {
            panic!("a tick")
        };
        assert_eq!(upto, 5);
        assert_eq!(inputs.len(), 1);
        assert_eq!(inputs[0].step, 0);
        assert_eq!(
            inputs[0].input,
            Event::Drive {
                vx: quantised(0.29),
                vy: 0.0
            }
        );
        assert_eq!(
            (inputs[0].seat, inputs[0].seq),
            (Some(a), Some(29)),
            "the last one's"
        );
        // Stamped at the step confirmed before the tick: 5, for the next.
        room.from_student(a, &Up::Release).expect("lets go");
        let Some(Down::Tick { inputs, .. }) = room.tick() else {
            panic!("a tick")
        };
        assert_eq!(inputs[0].step, 5);
    }

    #[test]
    fn the_teacher_pauses_resets_and_cannot_reshape_the_world() {
        let mut room = room("test1");
        room.from_teacher(&Up::Pause { paused: true })
            .expect("pauses");
        assert_eq!(room.tick(), None);
        room.from_teacher(&Up::Pause { paused: false })
            .expect("runs");
        room.tick();
        assert_eq!(room.upto(), 5);
        let mut params = serde_json::to_value(room.session().config()).expect("json");
        params["meters_per_pixel"] = serde_json::json!(0.5);
        let refused = room
            .from_teacher(&Up::Params { params })
            .expect_err("reshapes");
        assert!(refused.0.contains("meters_per_pixel"), "{refused}");
        let mut params = serde_json::to_value(room.session().config()).expect("json");
        params["robot"]["radius"] = serde_json::json!(-1.0);
        assert!(room.from_teacher(&Up::Params { params }).is_err());
        assert!(room
            .from_teacher(&Up::Paint {
                x: -50.0,
                y: 1.0,
                radius: 1.0,
                obstacle: true
            })
            .is_err());
        room.reset().expect("resets");
        assert_eq!(room.upto(), 0);
        assert_eq!(room.session().sim().step_count(), 0);
    }

    /// A room saved tick by tick comes back at its last saved step, with the
    /// same trajectory and the same seats.
    /// A run that halts (here a law that fails) stops the room's clock
    /// where it stopped, so no client waits behind a step nobody can take;
    /// a client from the welcome stands at that step; a reset runs again.
    #[test]
    fn a_halted_room_s_clock_stops_where_its_run_stopped() {
        let mut room = room("test1");
        let _ = room.tick();
        let mut params = serde_json::to_value(room.session.config()).expect("json");
        params["controller"]["kind"] = "script".into();
        params["controller"]["source"] =
            "fn control(me, neighbours, leader) { throw \"stop\"; }".into();
        room.from_teacher(&Up::Params { params }).expect("a law");
        for _ in 0..4 {
            let _ = room.tick();
        }
        assert!(room.session.sim().halted().is_some(), "the law failed");
        let halted_at = room.upto();
        assert_eq!(halted_at, room.session.sim().step_count());
        assert!(
            halted_at < 10,
            "the clock stopped with the law's first step, not at {halted_at}"
        );
        let _ = room.tick();
        assert_eq!(room.upto(), halted_at, "the clock stays");
        let mut client = Follower::new();
        client
            .receive(&room.welcome(Role::Observer, None, None))
            .expect("welcomed");
        let _ = client.catch_up(1000);
        assert_eq!(client.step(), halted_at);
        room.reset().expect("starts over");
        let _ = room.tick();
        assert_eq!(room.upto(), 5, "the room's scenario runs again");
    }

    #[test]
    fn a_restored_room_stands_where_its_saved_ticks_end() {
        let mut room = room("test6");
        let (a, token) = room.join_student(None, Some("Ana".into())).expect("a seat");
        let mut ticks = Vec::new();
        for k in 0..50u32 {
            room.from_student(
                a,
                &Up::Drive {
                    vx: f64::from(k % 7) * 0.2,
                    vy: -0.4,
                    seq: None,
                },
            )
            .expect("drives");
            if let Some(Down::Tick { upto, inputs }) = room.tick() {
                ticks.push(crate::class::store::TickRecord { upto, inputs });
            }
        }
        let saved = Saved {
            meta: room.meta(),
            start: room.start_link(),
            snapshot: None,
            ticks,
        };
        let back = Room::restore(&saved).expect("restores");
        assert_eq!(back.upto(), 250);
        assert_eq!(back.session().hash(), room.session().hash());
        assert_eq!(back.seat_of(&token), Some(a));
        assert_eq!(back.seats()[a as usize].name.as_deref(), Some("Ana"));
        let mut wrong = saved;
        wrong.meta.seats.pop();
        assert!(Room::restore(&wrong).is_err());
    }

    /// A room saved as a snapshot and the ticks after it comes back where
    /// the room stands, with its hash; ticks the snapshot already holds are
    /// skipped; a client welcomed by the snapshot starts at its step.
    #[test]
    fn a_room_restored_from_its_snapshot_and_later_ticks_is_the_room() {
        let mut room = room("test6");
        let (a, _) = room.join_student(None, None).expect("a seat");
        let mut ticks = Vec::new();
        let mut snapshot = None;
        for k in 0..60u32 {
            room.from_student(
                a,
                &Up::Drive {
                    vx: f64::from(k % 5) * 0.3,
                    vy: 0.2,
                    seq: None,
                },
            )
            .expect("drives");
            if let Some(Down::Tick { upto, inputs }) = room.tick() {
                ticks.push(crate::class::store::TickRecord { upto, inputs });
            }
            if k == 30 {
                snapshot = room.snapshot_link();
            }
        }
        let saved = Saved {
            meta: room.meta(),
            start: room.start_link(),
            snapshot,
            // Every tick, those the snapshot holds too.
            ticks,
        };
        let back = Room::restore(&saved).expect("restores");
        assert_eq!(back.upto(), room.upto());
        assert_eq!(back.session().hash(), room.session().hash());
        let mut client = Follower::new();
        client
            .receive(&room.welcome(Role::Observer, None, None))
            .expect("opens");
        assert_eq!(
            client.step(),
            room.upto(),
            "the welcome starts at the room's step"
        );
        assert_eq!(
            client.session().map(Session::hash),
            Some(room.session().hash())
        );
    }
}
