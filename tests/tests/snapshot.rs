//! Snapshots: a run saved at a step as a share link of version 5 and opened
//! again goes on as the run that never stopped — the same trajectory hash
//! and the same state, bit for bit — for every controller, filter and
//! communication model of the golden table, for navigation with its
//! wavefront mid-way, and with drives, strokes, parameter changes and a
//! steered robot before and after the snapshot. A snapshot that does not fit
//! its world is refused by name.
#![expect(
    clippy::expect_used,
    reason = "tests: a failed expectation is a failed test"
)]

mod common;

use formica_core::bitmap::PixelClass;
use formica_core::config::Config;
use formica_core::lang::{Explain, Lang};
use formica_core::session::{ReplayError, Session, SessionError};
use formica_core::share::{self, Shared};
use formica_core::state::Misfit;
use formica_core::DVec2;

/// The controllers', filters' and communication model's golden table
/// (also `tests/determinism.rs`'s and the browser's).
const CONTROLS: &[(&str, &str, u64, &str)] = include!("../golden/controls.rs");

/// More runs whose state a snapshot must carry: the thesis' kernel law with
/// each tracking version, navigation whose wavefront is time-sliced (a few
/// cells a step, so one is under way at most steps), differential robots, a
/// hierarchy, random forces.
/// A change to a scenario's parameters.
type Tweak = fn(&mut Config);

const MORE: &[(&str, Tweak, u64)] = &[
    ("test1.toml", |_| {}, 1200),
    ("test11.toml", |_| {}, 1200),
    ("test11.toml", navigation, 1200),
    ("test11.toml", navigation_in_slices, 1200),
    ("test6.toml", |_| {}, 1200),
    ("test9.toml", |_| {}, 1200),
    ("test12.toml", |_| {}, 1200),
    ("bottle.toml", |_| {}, 1200),
];

fn navigation(c: &mut Config) {
    c.tracking.mode = formica_core::config::TrackingMode::Navigation;
}

fn navigation_in_slices(c: &mut Config) {
    navigation(c);
    c.tracking.nav_cells_per_step = 300;
}

/// A scenario of `worlds/` with `tables` appended to its text.
fn shared(name: &str, tables: &str) -> Shared {
    let path = common::world_path(name);
    let mut s = share_of(&path);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    s.config = formica_core::scenario::parse_config(&format!("{text}\n{tables}"), &path)
        .unwrap_or_else(|e| panic!("{name} with {tables}: {e}"));
    s
}

fn share_of(path: &std::path::Path) -> Shared {
    formica_core::scenario::load_shared(path).unwrap_or_else(|e| panic!("{e}"))
}

/// What a person does before step `k`: a drag that changes every 97 steps,
/// an obstacle stroke, a parameter change, and a robot steered and let go.
fn act(s: &mut Session, k: u64) {
    if k % 97 == 0 {
        #[expect(clippy::cast_precision_loss, reason = "small step counts")]
        let a = k as f64 / 150.0;
        s.drive(DVec2::new(0.8 * a.cos(), 0.8 * a.sin()));
    }
    if k == 350 {
        let (w, h) = (s.map().width(), s.map().height());
        s.paint(f64::from(w) * 0.6, f64::from(h) * 0.3, 4.0, true);
    }
    if k == 500 {
        let mut c: Config = s.config().clone();
        c.potential.vehicle.xi *= 1.1;
        s.set_config(c).expect("a valid change");
    }
    if k == 620 {
        s.steer(0, DVec2::new(0.3, -0.2));
    }
    if k == 900 {
        s.release(0);
    }
}

/// Runs `s` from its step to `end`, acting before each step.
fn run_to(s: &mut Session, end: u64) {
    while s.sim().step_count() < end {
        act(s, s.sim().step_count());
        s.step().expect("a step");
    }
}

/// The run opened again from its snapshot at its step, through the link's
/// text — or, for a link over the length limit (a navigation field the
/// world changed under is written whole, megabytes on Test 11), through the
/// snapshot's bytes, as a host that carries it by other means would.
fn reopened(s: &Session) -> Session {
    let mut shared = s.snapshot();
    let link = share::encode_quick(&shared);
    if link.len() <= formica_core::limits::MAX_LINK_BYTES {
        shared = share::decode(&link).unwrap_or_else(|e| panic!("the snapshot link reads: {e}"));
    } else {
        let snap = shared.resume.take().expect("a snapshot");
        let bytes = formica_core::snapshot::to_bytes(&snap);
        let back = formica_core::snapshot::from_bytes(&bytes).expect("the bytes read");
        shared.resume = Some(Box::new(back));
    }
    Session::from_shared(shared).unwrap_or_else(|e| panic!("the snapshot opens: {e}"))
}

/// Every run of the table, stopped at several steps (the first, mid-way
/// before and after the inputs, near the end), saved, opened again and run
/// to its end, ends with the hash and the state of the run never stopped.
#[test]
fn a_run_reopened_from_its_snapshot_goes_on_bit_for_bit() {
    let runs = CONTROLS
        .iter()
        .map(|&(n, t, steps, _)| (n, shared(n, t), steps))
        .chain(MORE.iter().map(|&(n, tweak, steps)| {
            let mut s = share_of(&common::world_path(n));
            tweak(&mut s.config);
            (n, s, steps)
        }));
    let mut wrong = Vec::new();
    for (name, start, steps) in runs {
        let tables = start.config.controller.kind;
        let start = Session::from_shared(start).expect("opens");
        let mut straight = start.clone();
        run_to(&mut straight, steps);
        for at in [1, 420, 640, steps - 3] {
            let mut first = start.clone();
            run_to(&mut first, at);
            let mut resumed = reopened(&first);
            assert_eq!(
                resumed.sim().step_count(),
                at,
                "{name}: the snapshot's step"
            );
            assert_eq!(resumed.hash(), first.hash(), "{name}: the digest so far");
            run_to(&mut resumed, steps);
            if resumed.hash() != straight.hash() || resumed.sim().state() != straight.sim().state()
            {
                wrong.push(format!("{name} ({tables:?}) from step {at}"));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "resumed runs that differ:\n{}",
        wrong.join("\n")
    );
}

/// With no input at all, a resumed run of the golden table ends at its golden hash.
#[test]
fn a_resumed_golden_run_ends_at_its_golden_hash() {
    for &(name, tables, steps, golden) in CONTROLS {
        let mut s = Session::from_shared(shared(name, tables)).expect("opens");
        s.run_steps(steps / 2).expect("steps");
        let mut resumed = reopened(&s);
        resumed.run_steps(steps - steps / 2).expect("steps");
        assert_eq!(
            format!("{:016x}", resumed.hash()),
            golden,
            "{name} with {tables:?}"
        );
    }
}

/// A link of a run with a snapshot rewinds to the snapshot, not to step 0,
/// and says so as a link again: the snapshot and the inputs since.
#[test]
fn a_snapshot_link_rewinds_to_its_snapshot_and_shares_it_again() {
    let mut s = Session::from_shared(shared("test5.toml", "")).expect("opens");
    run_to(&mut s, 400);
    let mut resumed = reopened(&s);
    run_to(&mut resumed, 700);
    let end = resumed.hash();
    resumed.rewind().expect("rewinds");
    assert_eq!(resumed.sim().step_count(), 400);
    resumed.run_steps(300).expect("replays");
    assert_eq!(resumed.hash(), end, "the replay from the snapshot");
    let again = share::decode(&share::encode(&resumed.shared())).expect("reads");
    assert!(
        again.resume.is_some(),
        "the link still starts from the snapshot"
    );
    let mut third = Session::from_shared(again).expect("opens");
    third.run_steps(300).expect("replays");
    assert_eq!(third.hash(), end);
}

/// A snapshot opened with a world or parameters it does not fit is refused,
/// naming what does not fit, and so is a recording that starts before it.
#[test]
fn a_snapshot_that_does_not_fit_its_world_is_refused_by_name() {
    let mut s = Session::from_shared(shared("test5.toml", "")).expect("opens");
    s.run_steps(50).expect("steps");
    let snap = s.snapshot();
    let refused = |mut bad: Shared| {
        Session::from_shared({
            let b = share::decode(&share::encode(&bad)).expect("the link itself reads");
            bad = b;
            bad
        })
        .expect_err("refused")
    };
    // Another world: test1's robots are not test5's.
    let mut other = snap.clone();
    other.map = share_of(&common::world_path("test1.toml")).map;
    other.config.meters_per_pixel = share_of(&common::world_path("test1.toml"))
        .config
        .meters_per_pixel;
    assert_eq!(refused(other), SessionError::Snapshot(Misfit::Robots));
    // Another track log.
    let mut log = snap.clone();
    log.config.tracking.log_len += 1;
    assert_eq!(refused(log), SessionError::Snapshot(Misfit::TrackLog));
    // Navigation turned on: the snapshot has no field for it.
    let mut nav = snap.clone();
    nav.config.tracking.mode = formica_core::config::TrackingMode::Navigation;
    assert_eq!(refused(nav), SessionError::Snapshot(Misfit::Navigation));
    // Latency: the snapshot's radio kept no frames.
    let mut late = snap.clone();
    late.config.comms.latency_steps = 3;
    assert_eq!(refused(late), SessionError::Snapshot(Misfit::Comms));
    // A steered robot past the last.
    let mut steer = snap.clone();
    if let Some(r) = &mut steer.resume {
        r.state.steered.push((10_000, DVec2::ONE));
    }
    assert_eq!(refused(steer), SessionError::Snapshot(Misfit::Steered));
    // A robot far outside the world, and one with no finite speed.
    for (x, vx) in [(1e9, 0.0), (1.0, f64::NAN)] {
        let mut far = snap.clone();
        if let Some(r) = &mut far.resume {
            (r.state.robots.x[0], r.state.robots.vx[0]) = (x, vx);
        }
        assert_eq!(refused(far), SessionError::Snapshot(Misfit::Bodies));
    }
    // A recording that ends before its snapshot, or has an input before it.
    let mut short = snap.clone();
    short.steps = 10;
    assert_eq!(refused(short), SessionError::Snapshot(Misfit::PastEnd));
    let mut early = snap.clone();
    early.events.push((20, share::Event::Route));
    assert!(matches!(
        refused(early),
        SessionError::Replay {
            event: 0,
            step: 20,
            reason: ReplayError::BeforeSnapshot { start: 50 }
        }
    ));
    // The words name it, in both languages.
    let e = SessionError::Snapshot(Misfit::Comms);
    assert!(e.to_string().contains("communication model"), "{e}");
    assert!(
        e.explain(Lang::Pt).contains("comunicação"),
        "{}",
        e.explain(Lang::Pt)
    );
}

/// A snapshot's bytes cut short or with bytes over are not a snapshot.
#[test]
fn snapshot_bytes_cut_short_or_with_more_are_refused() {
    let mut s = Session::from_shared(shared("test5.toml", "")).expect("opens");
    s.run_steps(20).expect("steps");
    let snap = s.snapshot().resume.expect("a snapshot");
    let bytes = formica_core::snapshot::to_bytes(&snap);
    assert_eq!(
        formica_core::snapshot::from_bytes(&bytes).expect("reads"),
        *snap
    );
    assert!(formica_core::snapshot::from_bytes(&bytes[..bytes.len() / 2]).is_err());
    let mut more = bytes.clone();
    more.push(0);
    assert!(formica_core::snapshot::from_bytes(&more).is_err());
}

/// Every byte of a snapshot set to three other values: whatever reads back
/// as a snapshot either does not fit and is refused by name, or opens and
/// steps. Nothing panics (a hostile link's snapshot is its bytes).
#[test]
fn no_change_to_a_snapshot_s_bytes_makes_a_step_panic() {
    // A small world, so each of the many openings is quick: a leader, three
    // robots, a wall; a short track log, a lossy radio with latency, and
    // navigation with a wavefront under way.
    let mut map = formica_core::bitmap::ClassMap::new(60, 40).expect("a size");
    map.set(30, 20, PixelClass::Leader);
    for (c, r) in [(20, 12), (22, 28), (40, 30)] {
        map.set(c, r, PixelClass::Robot);
    }
    map.paint_disc(45.0, 12.0, 4.0, PixelClass::Obstacle);
    let mut config = Config::default();
    config.tracking.log_len = 12;
    config.comms.latency_steps = 2;
    config.comms.loss = 0.2;
    config.comms.burst = Some(3.0);
    config.comms.range_m = Some(30.0);
    navigation(&mut config);
    config.tracking.nav_cells_per_step = 50;
    let mut s = Session::new(config, map).expect("opens");
    run_to(&mut s, 630);
    let mut shared = s.snapshot();
    let snap = shared.resume.take().expect("a snapshot");
    let bytes = formica_core::snapshot::to_bytes(&snap);
    let (mut opened, mut refused) = (0, 0);
    for at in 0..bytes.len() {
        for value in [0x00, 0xff, bytes[at] ^ 0x55] {
            let mut b = bytes.clone();
            b[at] = value;
            let Ok(back) = formica_core::snapshot::from_bytes(&b) else {
                continue;
            };
            let mut one = shared.clone();
            one.resume = Some(Box::new(back));
            match Session::from_shared(one) {
                Ok(mut session) => {
                    opened += 1;
                    for _ in 0..3 {
                        let _ = session.step();
                    }
                }
                Err(e) => {
                    refused += 1;
                    assert!(!e.to_string().is_empty());
                }
            }
        }
    }
    assert!(
        opened > 0 && refused > 0,
        "opened {opened}, refused {refused}"
    );
}
