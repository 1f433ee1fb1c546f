//! Share links: a whole scenario — the world's class map, every parameter and
//! the recorded inputs — in one URL-safe string. Layout, before compression:
//!
//! ```text
//! "FMC"  config-json  width height codes[width·height]  [snapshot]  steps  events
//! ```
//!
//! with unsigned LEB128 varints for lengths and counts, little-endian `f32`s,
//! each event as (step delta, tag, payload). The body is deflated; the link
//! text is base64url of one version byte followed by the deflated body.
//!
//! Versions: 1 has the events drive (tag 0), parameters (1) and paint (2);
//! 2 adds the leader's return to its route (3) and is otherwise the same
//! layout; 3 lets the parameters hold the `[controller]`, `[safety]` and
//! `[comms]` tables (the layout is the same again). A link is written in the
//! lowest version that holds it — those tables are left out of the JSON
//! while they are the defaults, and a link without a return to the route
//! and without other controls still opens in a Formica that reads only
//! version 1 — and every older link opens here. A script law travels as
//! its text (`controller.source`), never as the path it was read from.
//! Version 5 starts from a [`Snapshot`] (its length, then its bytes, after
//! the world's codes): the run goes on from the snapshot's step in the world
//! and parameters the link holds, which are those in force at that step,
//! and the events are the inputs from that step on. A link with no
//! snapshot is never written as version 5.

use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;
use base64::Engine as _;

use crate::base::config::{Config, ConfigError};
use crate::base::lang::{Explain, Lang};
use crate::base::limits::{Exceeded, Limit};
use crate::exchange::snapshot::{self, Snapshot};
use crate::world::bitmap::{ClassMap, WorldError};

/// The newest format version, the highest this build reads (it reads every
/// version from 1 up).
pub const VERSION: u8 = 5;
/// The first version with [`Event::Route`]; a link without one is written as version 1.
const ROUTE_VERSION: u8 = 2;
/// The first version whose parameters may hold the control tables.
const CONTROLS_VERSION: u8 = 3;
/// The first version with [`Event::Steer`] and [`Event::Release`].
const STEER_VERSION: u8 = 4;
/// The first version that may start from a snapshot.
const SNAPSHOT_VERSION: u8 = 5;
/// The body's magic.
const MAGIC: &[u8; 3] = b"FMC";

/// One recorded input, applied before the step it is stamped with. As JSON
/// (the class's messages) it is an object tagged by `kind`: `{"kind":
/// "drive", "vx": 1.0, "vy": 0.0}`, a parameter change's keys beside its tag.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Event {
    /// A leader velocity command, m/s (stored as `f32`, so replay is exact).
    Drive {
        /// x component.
        vx: f32,
        /// y component.
        vy: f32,
    },
    /// New parameters (boxed: a config is large, drives are many).
    Config(alloc::boxed::Box<Config>),
    /// A disc painted on the class map: pixel centre, radius in pixels, class code.
    Paint {
        /// Column, pixels.
        col: f32,
        /// Row, pixels.
        row: f32,
        /// Radius, pixels.
        radius: f32,
        /// Class code ([`crate::world::bitmap::PixelClass::code`]).
        class: u8,
    },
    /// The leader goes back to its scripted route (`[leader] path`), heading
    /// for the waypoint it was heading for when a drive took it off the route
    /// (from version 2 of the format).
    Route,
    /// A person steers follower `robot` (0-based) at this velocity, m/s, in
    /// place of its law (from version 4; stored as `f32`, as drives are).
    Steer {
        /// The follower.
        robot: u32,
        /// x component.
        vx: f32,
        /// y component.
        vy: f32,
    },
    /// Follower `robot` goes back to its control law (from version 4).
    Release {
        /// The follower.
        robot: u32,
    },
}

/// Everything a link carries.
#[derive(Clone, Debug, PartialEq)]
pub struct Shared {
    /// Parameters at the start.
    pub config: Config,
    /// The world at the start.
    pub map: ClassMap,
    /// The run the link starts from, when it starts past step 0 (version 5):
    /// `config` and `map` are then those in force at its step.
    pub resume: Option<alloc::boxed::Box<Snapshot>>,
    /// Steps recorded (the step the recording ends at, counted from step 0
    /// of the run, not from the snapshot).
    pub steps: u64,
    /// Inputs, stamped with the step before which they apply, in order.
    pub events: Vec<(u64, Event)>,
}

impl Shared {
    /// The same start and inputs under another tracking mode: the start's
    /// parameters and every recorded parameter change take `mode`, so a
    /// replay runs the same world and drive with only the tracking changed
    /// (the page's compare view).
    #[must_use]
    pub fn with_tracking(mut self, mode: crate::base::config::TrackingMode) -> Self {
        self.config.tracking.mode = mode;
        for (_, e) in &mut self.events {
            if let Event::Config(c) = e {
                c.tracking.mode = mode;
            }
        }
        self
    }

    /// The same start and inputs under another controller and safety filter:
    /// the start's parameters and every recorded parameter change take `kind`
    /// and `filter` (each law's and filter's own parameters are kept), so a
    /// replay runs the same world and drive with only the control changed
    /// (the page's compare view across controllers and filters).
    #[must_use]
    pub fn with_controls(
        mut self,
        kind: crate::base::controls::ControllerKind,
        filter: crate::base::controls::SafetyFilter,
    ) -> Self {
        self.config.controller.kind = kind;
        self.config.safety.filter = filter;
        for (_, e) in &mut self.events {
            if let Event::Config(c) = e {
                c.controller.kind = kind;
                c.safety.filter = filter;
            }
        }
        self
    }
}

/// Why a link cannot be read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ShareError {
    /// Not base64url text.
    Encoding,
    /// Written by a version this build does not read.
    Version(u8),
    /// The deflated body is corrupt or too large.
    Compression,
    /// The body is not a Formica scenario's (its first bytes are not ours).
    Foreign,
    /// The body ends early or has bytes of the wrong kind (the field read).
    Corrupt(&'static str),
    /// The parameters inside are not JSON of the schema (serde's words).
    Parameters(String),
    /// The parameters inside are out of their domain.
    Config(ConfigError),
    /// Longer, larger or asking for more than the limits allow.
    Limit(Exceeded),
    /// The world inside is not valid.
    World(WorldError),
}

impl core::fmt::Display for ShareError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.explain(Lang::En))
    }
}

impl Explain for ShareError {
    fn explain(&self, lang: Lang) -> String {
        let pt = lang == Lang::Pt;
        match self {
            Self::Encoding => lang
                .pick(
                    "the link is not valid base64url text",
                    "a ligação não é texto base64url válido",
                )
                .into(),
            Self::Version(v) if pt => format!(
                "a ligação tem a versão de formato {v}; este Formica lê as versões 1 a {VERSION}"
            ),
            Self::Version(v) => format!(
                "the link has format version {v}; this Formica reads versions 1 to {VERSION}"
            ),
            Self::Compression => lang
                .pick(
                    "the link's data is corrupt (it does not inflate)",
                    "os dados da ligação estão corrompidos (não se descomprimem)",
                )
                .into(),
            Self::Foreign => lang
                .pick(
                    "the link's data is not a Formica scenario",
                    "os dados da ligação não são um cenário do Formica",
                )
                .into(),
            // `what` names a field of the format, kept as written.
            Self::Corrupt(what) if pt => {
                format!("os dados da ligação estão corrompidos (no campo `{what}`)")
            }
            Self::Corrupt(what) => format!("the link's data is corrupt: {what}"),
            // serde's words, in English either way.
            Self::Parameters(e) if pt => format!("os parâmetros da ligação são inválidos: {e}"),
            Self::Parameters(e) => format!("the link's parameters are invalid: {e}"),
            Self::Config(e) if pt => format!(
                "os parâmetros da ligação são inválidos: {}",
                e.explain(lang)
            ),
            Self::Config(e) => format!("the link's parameters are invalid: {e}"),
            Self::Limit(e) if pt => format!("a ligação é demasiado grande: {}", e.explain(lang)),
            Self::Limit(e) => format!("the link is too large: {e}"),
            Self::World(e) if pt => format!("o mundo da ligação é inválido: {}", e.explain(lang)),
            Self::World(e) => format!("the link's world is invalid: {e}"),
        }
    }
}

impl core::error::Error for ShareError {}

impl From<ConfigError> for ShareError {
    fn from(e: ConfigError) -> Self {
        Self::Config(e)
    }
}

impl From<Exceeded> for ShareError {
    fn from(e: Exceeded) -> Self {
        Self::Limit(e)
    }
}

fn put_varint(out: &mut Vec<u8>, mut v: u64) {
    loop {
        let byte = (v & 0x7f) as u8;
        v >>= 7;
        if v == 0 {
            out.push(byte);
            return;
        }
        out.push(byte | 0x80);
    }
}

fn put_bytes(out: &mut Vec<u8>, bytes: &[u8]) {
    put_varint(out, bytes.len() as u64);
    out.extend_from_slice(bytes);
}

fn put_f32(out: &mut Vec<u8>, x: f32) {
    out.extend_from_slice(&x.to_bits().to_le_bytes());
}

/// Whether `c` sets a control table away from its defaults (the script's
/// path aside, which a link never carries).
fn has_controls(c: &Config) -> bool {
    let controller = crate::base::controls::ControllerConfig {
        script: None,
        ..c.controller.clone()
    };
    controller != crate::base::controls::ControllerConfig::default()
        || c.safety != crate::base::controls::SafetyConfig::default()
        || c.comms != crate::base::controls::CommsConfig::default()
}

fn config_json(c: &Config) -> Vec<u8> {
    // Serialising plain structs of numbers, strings and vectors cannot fail.
    let json = |v: &dyn erased::Json| v.to_json();
    if has_controls(c) {
        let mut c = c.clone();
        c.controller.script = None;
        return json(&c).into_bytes();
    }
    // The control tables close the struct: while they are the defaults,
    // the JSON ends with them and they are cut off, keeping every other
    // key where an older reader expects it.
    let text = json(c);
    let tail = alloc::format!(
        ",\"controller\":{},\"safety\":{},\"comms\":{}}}",
        json(&c.controller),
        json(&c.safety),
        json(&c.comms)
    );
    match text.strip_suffix(tail.as_str()) {
        Some(head) => alloc::format!("{head}}}").into_bytes(),
        None => text.into_bytes(),
    }
}

/// JSON text of any of the config's serialisable parts.
mod erased {
    /// A value that serialises (the config or one of its tables).
    pub trait Json {
        /// Its JSON text (empty if it could not serialise, which plain data cannot fail to).
        fn to_json(&self) -> alloc::string::String;
    }

    impl<T: serde::Serialize> Json for T {
        fn to_json(&self) -> alloc::string::String {
            serde_json::to_string(self).unwrap_or_default()
        }
    }
}

/// Encodes `shared` as link text (no `#`), compressed as small as deflate
/// makes it.
#[must_use]
pub fn encode(shared: &Shared) -> String {
    encode_at(shared, 9)
}

/// [`encode`] at deflate's fastest level: for links made often and read at
/// once (a class room's welcome of every joining client), where a room's
/// long recording must not hold its clock up. Any link reads the same.
#[must_use]
pub fn encode_quick(shared: &Shared) -> String {
    encode_at(shared, 1)
}

fn encode_at(shared: &Shared, level: u8) -> String {
    let mut body = Vec::new();
    body.extend_from_slice(MAGIC);
    put_bytes(&mut body, &config_json(&shared.config));
    put_varint(&mut body, u64::from(shared.map.width()));
    put_varint(&mut body, u64::from(shared.map.height()));
    body.extend_from_slice(&shared.map.codes());
    if let Some(resume) = &shared.resume {
        put_bytes(&mut body, &snapshot::to_bytes(resume));
    }
    put_varint(&mut body, shared.steps);
    put_varint(&mut body, shared.events.len() as u64);
    let mut last = 0;
    for (step, event) in &shared.events {
        put_varint(&mut body, step.saturating_sub(last));
        last = *step;
        match event {
            Event::Drive { vx, vy } => {
                body.push(0);
                put_f32(&mut body, *vx);
                put_f32(&mut body, *vy);
            }
            Event::Config(c) => {
                body.push(1);
                put_bytes(&mut body, &config_json(c));
            }
            Event::Paint {
                col,
                row,
                radius,
                class,
            } => {
                body.push(2);
                put_f32(&mut body, *col);
                put_f32(&mut body, *row);
                put_f32(&mut body, *radius);
                body.push(*class);
            }
            Event::Route => body.push(3),
            Event::Steer { robot, vx, vy } => {
                body.push(4);
                put_varint(&mut body, u64::from(*robot));
                put_f32(&mut body, *vx);
                put_f32(&mut body, *vy);
            }
            Event::Release { robot } => {
                body.push(5);
                put_varint(&mut body, u64::from(*robot));
            }
        }
    }
    let controls = has_controls(&shared.config)
        || shared
            .events
            .iter()
            .any(|(_, e)| matches!(e, Event::Config(c) if has_controls(c)));
    let steers = shared
        .events
        .iter()
        .any(|(_, e)| matches!(e, Event::Steer { .. } | Event::Release { .. }));
    let version = if shared.resume.is_some() {
        SNAPSHOT_VERSION
    } else if steers {
        STEER_VERSION
    } else if controls {
        CONTROLS_VERSION
    } else if shared.events.iter().any(|(_, e)| *e == Event::Route) {
        ROUTE_VERSION
    } else {
        1
    };
    let mut bytes = alloc::vec![version];
    bytes.extend_from_slice(&miniz_oxide::deflate::compress_to_vec(&body, level));
    base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(bytes)
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize, what: &'static str) -> Result<&[u8], ShareError> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or(ShareError::Corrupt(what))?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn varint(&mut self, what: &'static str) -> Result<u64, ShareError> {
        let mut v = 0u64;
        for shift in (0..64).step_by(7) {
            let b = self.take(1, what)?[0];
            v |= u64::from(b & 0x7f) << shift;
            if b & 0x80 == 0 {
                return Ok(v);
            }
        }
        Err(ShareError::Corrupt(what))
    }

    fn len(&mut self, what: &'static str) -> Result<usize, ShareError> {
        usize::try_from(self.varint(what)?).map_err(|_| ShareError::Corrupt(what))
    }

    /// A follower's index: a varint that fits `u32`.
    fn robot(&mut self, what: &'static str) -> Result<u32, ShareError> {
        u32::try_from(self.varint(what)?).map_err(|_| ShareError::Corrupt(what))
    }

    fn f32(&mut self, what: &'static str) -> Result<f32, ShareError> {
        let b = self.take(4, what)?;
        Ok(f32::from_bits(u32::from_le_bytes([b[0], b[1], b[2], b[3]])))
    }

    fn config(&mut self, what: &'static str) -> Result<Config, ShareError> {
        let n = self.len(what)?;
        let json = self.take(n, what)?;
        let c: Config = serde_json::from_slice(json)
            .map_err(|e| ShareError::Parameters(alloc::format!("{e}")))?;
        c.validate()?;
        Ok(c)
    }
}

/// Decodes link text: the part after `#s=`, or a whole URL containing it.
///
/// # Errors
/// See [`ShareError`]; nothing in the text can make this panic, and nothing
/// is decoded from a text longer than [`crate::base::limits::MAX_LINK_BYTES`].
pub fn decode(text: &str) -> Result<Shared, ShareError> {
    Limit::LinkBytes.check_count(text.len())?;
    let text = text.trim();
    let payload = text.rsplit_once("s=").map_or(text, |(_, p)| p);
    let payload = payload.split(['&', '#']).next().unwrap_or(payload);
    let bytes = base64::engine::general_purpose::URL_SAFE_NO_PAD
        .decode(payload)
        .map_err(|_| ShareError::Encoding)?;
    let (&version, deflated) = bytes.split_first().ok_or(ShareError::Encoding)?;
    if !(1..=VERSION).contains(&version) {
        return Err(ShareError::Version(version));
    }
    let body = miniz_oxide::inflate::decompress_to_vec_with_limit(
        deflated,
        crate::base::limits::MAX_LINK_BODY_BYTES,
    )
    .map_err(|e| match e.status {
        miniz_oxide::inflate::TINFLStatus::HasMoreOutput => ShareError::Limit(Exceeded {
            limit: Limit::LinkBodyBytes,
            value: crate::base::limits::MAX_LINK_BODY_BYTES as u64 + 1,
        }),
        _ => ShareError::Compression,
    })?;
    let mut r = Reader {
        bytes: &body,
        at: 0,
    };
    if r.take(3, "magic")? != MAGIC {
        return Err(ShareError::Foreign);
    }
    let config = r.config("parameters")?;
    let width = u32::try_from(r.varint("width")?).map_err(|_| ShareError::Corrupt("width"))?;
    let height = u32::try_from(r.varint("height")?).map_err(|_| ShareError::Corrupt("height"))?;
    let n = usize::try_from(u64::from(width) * u64::from(height))
        .map_err(|_| ShareError::Corrupt("size"))?;
    if width == 0
        || height == 0
        || width > crate::world::bitmap::MAX_SIDE
        || height > crate::world::bitmap::MAX_SIDE
    {
        return Err(ShareError::World(WorldError::BadSize { width, height }));
    }
    let codes = r.take(n, "world pixels")?;
    let map = ClassMap::from_codes(width, height, codes).map_err(ShareError::World)?;
    let resume = if version >= SNAPSHOT_VERSION {
        let n = r.len("snapshot")?;
        let bytes = r.take(n, "snapshot")?;
        let s = snapshot::from_bytes(bytes).map_err(|_| ShareError::Corrupt("snapshot"))?;
        Some(alloc::boxed::Box::new(s))
    } else {
        None
    };
    let steps = r.varint("steps")?;
    Limit::Steps.check(steps)?;
    let count = r.len("event count")?;
    Limit::Events.check_count(count)?;
    let mut events = Vec::with_capacity(count.min(1 << 16));
    let mut step = 0u64;
    for _ in 0..count {
        step = step
            .checked_add(r.varint("event step")?)
            .ok_or(ShareError::Corrupt("event step"))?;
        let event = match r.take(1, "event tag")?[0] {
            0 => Event::Drive {
                vx: r.f32("drive")?,
                vy: r.f32("drive")?,
            },
            1 => Event::Config(alloc::boxed::Box::new(r.config("parameter change")?)),
            2 => Event::Paint {
                col: r.f32("paint")?,
                row: r.f32("paint")?,
                radius: r.f32("paint")?,
                class: r.take(1, "paint")?[0],
            },
            3 if version >= ROUTE_VERSION => Event::Route,
            4 if version >= STEER_VERSION => Event::Steer {
                robot: r.robot("steer")?,
                vx: r.f32("steer")?,
                vy: r.f32("steer")?,
            },
            5 if version >= STEER_VERSION => Event::Release {
                robot: r.robot("release")?,
            },
            _ => return Err(ShareError::Corrupt("unknown event")),
        };
        events.push((step, event));
    }
    if r.at != body.len() {
        return Err(ShareError::Corrupt("trailing bytes"));
    }
    Ok(Shared {
        config,
        map,
        resume,
        steps,
        events,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::bitmap::PixelClass;

    /// The link's own bounds, just inside and just outside: its length
    /// (checked before anything is decoded), its steps and its inputs.
    #[test]
    fn link_bounds_hold_just_inside_and_refuse_just_outside() {
        use crate::base::limits::{Limit, MAX_EVENTS, MAX_LINK_BYTES, MAX_STEPS};
        let limit_of = |r: Result<Shared, ShareError>| match r {
            Err(ShareError::Limit(e)) => Some(e.limit),
            _ => None,
        };
        let long = "A".repeat(MAX_LINK_BYTES);
        assert_eq!(
            limit_of(decode(&long)),
            None,
            "at the length limit it is decoded (and is no link)"
        );
        assert_eq!(limit_of(decode(&(long + "A"))), Some(Limit::LinkBytes));
        let mut s = sample();
        s.steps = MAX_STEPS;
        assert_eq!(decode(&encode(&s)).map(|d| d.steps), Ok(MAX_STEPS));
        s.steps = MAX_STEPS + 1;
        assert_eq!(limit_of(decode(&encode(&s))), Some(Limit::Steps));
        let mut s = sample();
        s.steps = 10;
        s.events = alloc::vec![(0, Event::Drive { vx: 1.0, vy: 0.0 }); MAX_EVENTS];
        assert_eq!(decode(&encode(&s)).map(|d| d.events.len()), Ok(MAX_EVENTS));
        s.events.push((0, Event::Drive { vx: 1.0, vy: 0.0 }));
        assert_eq!(limit_of(decode(&encode(&s))), Some(Limit::Events));
    }

    fn sample() -> Shared {
        let mut map = ClassMap::new(40, 30).expect("size");
        map.set(3, 3, PixelClass::Leader);
        map.set(10, 10, PixelClass::Robot);
        map.paint_disc(20.0, 15.0, 4.0, PixelClass::Obstacle);
        let mut config = Config::default();
        config.leader.speed = 0.1 + 0.2; // not exactly representable: must survive
        let mut changed = config.clone();
        changed.potential.leader.xi = 1.0 / 3.0;
        Shared {
            config,
            map,
            resume: None,
            steps: 500,
            events: alloc::vec![
                (0, Event::Drive { vx: 0.5, vy: -0.25 }),
                (120, Event::Config(alloc::boxed::Box::new(changed))),
                (
                    121,
                    Event::Paint {
                        col: 5.5,
                        row: 6.5,
                        radius: 2.0,
                        class: 1
                    }
                ),
                (400, Event::Drive { vx: 0.0, vy: 0.0 }),
            ],
        }
    }

    #[test]
    fn links_round_trip_exactly() {
        let s = sample();
        let text = encode(&s);
        assert!(
            text.bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_'),
            "URL-safe: {text}"
        );
        assert_eq!(decode(&text), Ok(s.clone()));
        assert_eq!(
            decode(&alloc::format!("http://127.0.0.1:8000/#s={text}")),
            Ok(s)
        );
    }

    #[test]
    fn corrupt_links_are_errors_not_panics() {
        let text = encode(&sample());
        assert_eq!(decode("not base64 !!"), Err(ShareError::Encoding));
        assert_eq!(decode(""), Err(ShareError::Encoding));
        let mut other = base64::engine::general_purpose::URL_SAFE_NO_PAD
            .decode(&text)
            .expect("b64");
        other[0] = 9;
        assert_eq!(
            decode(&base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(&other)),
            Err(ShareError::Version(9))
        );
        // Every truncation and many bit flips give an error, never a panic.
        for cut in 1..text.len() {
            let _ = decode(&text[..cut]);
        }
        let raw = base64::engine::general_purpose::URL_SAFE_NO_PAD
            .decode(&text)
            .expect("b64");
        for i in 1..raw.len() {
            let mut flipped = raw.clone();
            flipped[i] ^= 0x5a;
            let _ = decode(&base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(&flipped));
        }
    }

    /// Every refusal in words: what is wrong with the link, and for a body
    /// that inflates past [`crate::base::limits::MAX_LINK_BODY_BYTES`] (the
    /// hostile corpus' 80 MiB of zeros, deflated), the limit by name.
    #[test]
    fn every_refusal_says_what_is_wrong_with_the_link() {
        use alloc::string::ToString;
        let bomb = include_str!("../../../tests/hostile/bad/deflate-bomb.link");
        let e = decode(bomb).expect_err("too large");
        assert_eq!(
            e,
            ShareError::Limit(Exceeded {
                limit: Limit::LinkBodyBytes,
                value: crate::base::limits::MAX_LINK_BODY_BYTES as u64 + 1
            })
        );
        assert!(e.to_string().starts_with("the link is too large: "), "{e}");
        assert!(e.to_string().contains("MAX_LINK_BODY_BYTES"), "{e}");
        let words = |e: ShareError| e.to_string();
        assert_eq!(
            words(ShareError::Encoding),
            "the link is not valid base64url text"
        );
        assert_eq!(
            words(ShareError::Version(9)),
            "the link has format version 9; this Formica reads versions 1 to 5"
        );
        assert_eq!(
            words(ShareError::Compression),
            "the link's data is corrupt (it does not inflate)"
        );
        assert_eq!(
            words(ShareError::Corrupt("width")),
            "the link's data is corrupt: width"
        );
        assert_eq!(
            words(ShareError::Parameters("expected a map".into())),
            "the link's parameters are invalid: expected a map"
        );
        let mut c = Config::default();
        c.dt = 0.0;
        let config = c.validate().expect_err("dt = 0");
        let in_words = config.to_string();
        assert_eq!(
            words(ShareError::Config(config)),
            alloc::format!("the link's parameters are invalid: {in_words}")
        );
        let world = crate::world::bitmap::WorldError::NoLeader;
        let in_words = world.to_string();
        assert_eq!(
            words(ShareError::World(world)),
            alloc::format!("the link's world is invalid: {in_words}")
        );
    }

    /// A world side past [`crate::world::bitmap::MAX_SIDE`] is named as the world's
    /// size before any pixel is read (a body that short has none to read).
    #[test]
    fn a_side_past_the_limit_is_a_bad_size_not_missing_pixels() {
        let link = |width: u64, height: u64| {
            let mut body = b"FMC".to_vec();
            put_bytes(
                &mut body,
                &serde_json::to_vec(&Config::default()).expect("json"),
            );
            put_varint(&mut body, width);
            put_varint(&mut body, height);
            let mut bytes = alloc::vec![VERSION];
            bytes.extend_from_slice(&miniz_oxide::deflate::compress_to_vec(&body, 6));
            base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(bytes)
        };
        let max = u64::from(crate::world::bitmap::MAX_SIDE);
        for (w, h) in [(max + 1, 1), (1, max + 1), (0, 5), (5, 0)] {
            let (width, height) = (
                u32::try_from(w).expect("small"),
                u32::try_from(h).expect("small"),
            );
            assert_eq!(
                decode(&link(w, h)),
                Err(ShareError::World(WorldError::BadSize { width, height })),
                "{w} × {h}"
            );
        }
        for (w, h) in [(max, 1), (1, max)] {
            assert_eq!(
                decode(&link(w, h)),
                Err(ShareError::Corrupt("world pixels")),
                "{w} × {h}"
            );
        }
    }

    /// The body's bytes are the layout the module documents — so links made
    /// by an earlier build keep opening: a version byte, then deflated
    /// "FMC", the parameters' JSON, the map's size and codes, the steps and
    /// the events as (step delta, tag, payload), with LEB128 varints.
    #[test]
    fn the_body_is_the_documented_layout() {
        let mut map = ClassMap::new(3, 2).expect("size");
        map.set(0, 0, PixelClass::Leader);
        map.set(2, 1, PixelClass::Robot);
        let config = Config::default();
        let shared = Shared {
            config: config.clone(),
            map,
            resume: None,
            steps: 300,
            events: alloc::vec![
                (5, Event::Drive { vx: 1.5, vy: -2.0 }),
                (
                    7,
                    Event::Paint {
                        col: 0.5,
                        row: 1.0,
                        radius: 2.0,
                        class: 1
                    }
                ),
            ],
        };
        let bytes = base64::engine::general_purpose::URL_SAFE_NO_PAD
            .decode(encode(&shared))
            .expect("base64url");
        assert_eq!(bytes[0], 1, "without a return to the route: version 1");
        let body = miniz_oxide::inflate::decompress_to_vec(&bytes[1..]).expect("deflated");
        // The config's JSON in field order, without the control tables that
        // close it (they are the defaults, and a version-1 link has none).
        let full = serde_json::to_string(&config).expect("json");
        let cut = full
            .find(",\"controller\":")
            .expect("the tables close the struct");
        let json = alloc::format!("{}}}", &full[..cut]).into_bytes();
        assert_eq!(serde_json::from_slice::<Config>(&json).ok(), Some(config));
        let mut want = b"FMC".to_vec();
        // The JSON's length as a varint: seven bits a byte, low first, high bit "more".
        let mut n = json.len();
        while n >= 0x80 {
            want.push(u8::try_from(n & 0x7f).expect("seven bits") | 0x80);
            n >>= 7;
        }
        want.push(u8::try_from(n).expect("seven bits"));
        want.extend_from_slice(&json);
        want.extend_from_slice(&[3, 2, 2, 0, 0, 0, 0, 3]); // 3 × 2, codes row by row
        want.extend_from_slice(&[0xac, 0x02]); // 300 steps
        want.push(2); // two events
        want.extend_from_slice(&[5, 0]); // at step 5, a drive
        want.extend_from_slice(&1.5_f32.to_le_bytes());
        want.extend_from_slice(&(-2.0_f32).to_le_bytes());
        want.extend_from_slice(&[2, 2]); // 2 steps later, a paint
        for x in [0.5_f32, 1.0, 2.0] {
            want.extend_from_slice(&x.to_le_bytes());
        }
        want.push(1);
        assert_eq!(body, want);
    }

    #[test]
    fn a_long_varint_and_a_tracking_mode_for_every_change() {
        let mut s = sample();
        s.steps = crate::base::limits::MAX_STEPS; // three varint bytes
        s.events
            .push((u64::from(u32::MAX) + 7, Event::Drive { vx: 1.0, vy: 1.0 }));
        let back = decode(&encode(&s));
        assert_eq!(
            back.as_ref().map(|b| b.steps),
            Ok(crate::base::limits::MAX_STEPS)
        );
        assert_eq!(back.map(|b| b.events), Ok(s.events.clone()));
        let nav = s.with_tracking(crate::base::config::TrackingMode::Navigation);
        assert_eq!(
            nav.config.tracking.mode,
            crate::base::config::TrackingMode::Navigation
        );
        for (_, e) in &nav.events {
            if let Event::Config(c) = e {
                assert_eq!(
                    c.tracking.mode,
                    crate::base::config::TrackingMode::Navigation
                );
            }
        }
    }

    #[test]
    fn with_controls_sets_the_controller_and_filter_of_the_start_and_every_change() {
        use crate::base::controls::{ControllerKind, SafetyFilter};
        let mut s = sample();
        let mut changed = s.config.clone();
        changed.robot.kappa = 3.0;
        s.events
            .push((5, Event::Config(alloc::boxed::Box::new(changed))));
        let before = s.clone();
        let b = s.with_controls(ControllerKind::Rigidity, SafetyFilter::Cbf);
        assert_eq!(b.config.controller.kind, ControllerKind::Rigidity);
        assert_eq!(b.config.safety.filter, SafetyFilter::Cbf);
        let mut configs = 0;
        for ((_, e), (_, was)) in b.events.iter().zip(&before.events) {
            if let (Event::Config(c), Event::Config(was)) = (e, was) {
                configs += 1;
                assert_eq!(c.controller.kind, ControllerKind::Rigidity);
                assert_eq!(c.safety.filter, SafetyFilter::Cbf);
                assert_eq!(
                    c.robot.kappa, was.robot.kappa,
                    "the change's own edit is kept"
                );
            }
        }
        assert_eq!(configs, 2, "the sample's change and the one added here");
        assert_eq!(b.steps, before.steps);
        assert_eq!(b.config.safety.margin_m, before.config.safety.margin_m);
        assert_eq!(b.config.tracking.mode, before.config.tracking.mode);
    }

    /// A return to the route is tag 3 of version 2; a link without one is
    /// still written as version 1, a version-1 link of the hostile corpus
    /// (written by `make.py`, not by this code) still opens, and a version-1
    /// body holding tag 3 is refused as the unknown event it was then.
    #[test]
    fn a_return_to_the_route_is_version_2_and_version_1_links_still_open() {
        let version_of = |s: &Shared| {
            base64::engine::general_purpose::URL_SAFE_NO_PAD
                .decode(encode(s))
                .expect("base64url")[0]
        };
        let plain = sample();
        assert_eq!(version_of(&plain), 1);
        let mut routed = sample();
        routed.events.push((450, Event::Route));
        assert_eq!(version_of(&routed), 2);
        assert_eq!(decode(&encode(&routed)), Ok(routed.clone()));
        let old = decode(include_str!("../../../tests/hostile/odd/small.link")).expect("opens");
        assert!(old.map.width() > 0 && old.steps > 0, "{old:?}");
        // The version-2 link's bytes relabelled as version 1.
        let mut bytes = base64::engine::general_purpose::URL_SAFE_NO_PAD
            .decode(encode(&routed))
            .expect("base64url");
        bytes[0] = 1;
        assert_eq!(
            decode(&base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(&bytes)),
            Err(ShareError::Corrupt("unknown event"))
        );
        bytes[0] = VERSION + 1;
        assert_eq!(
            decode(&base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(&bytes)),
            Err(ShareError::Version(VERSION + 1))
        );
    }

    /// A link whose parameters set a controller, a filter or comms is
    /// version 3 and carries them, the script's text but never its path;
    /// one that sets none leaves the tables out, so older readers open it.
    #[test]
    fn the_control_tables_are_version_3_and_only_when_set() {
        use crate::base::controls::{ControllerKind, SafetyFilter};
        let version_of = |s: &Shared| {
            base64::engine::general_purpose::URL_SAFE_NO_PAD
                .decode(encode(s))
                .expect("base64url")[0]
        };
        let body_of = |s: &Shared| {
            let bytes = base64::engine::general_purpose::URL_SAFE_NO_PAD
                .decode(encode(s))
                .expect("base64url");
            miniz_oxide::inflate::decompress_to_vec(&bytes[1..]).expect("inflates")
        };
        let contains =
            |hay: &[u8], needle: &str| hay.windows(needle.len()).any(|w| w == needle.as_bytes());
        let plain = sample();
        assert!(
            !contains(&body_of(&plain), "\"controller\""),
            "no tables while default"
        );
        let mut scripted = sample();
        scripted.config.controller.kind = ControllerKind::Script;
        scripted.config.controller.script = Some("laws/mine.rhai".into());
        scripted.config.controller.source = Some("fn control(me, n, l) { [0.0, 0.0] }".into());
        assert_eq!(version_of(&scripted), 3);
        let body = body_of(&scripted);
        assert!(contains(&body, "fn control(me, n, l)"), "the text travels");
        assert!(!contains(&body, "laws/mine.rhai"), "the path does not");
        let back = decode(&encode(&scripted)).expect("opens");
        assert_eq!(
            back.config.controller.source,
            scripted.config.controller.source
        );
        assert_eq!(back.config.controller.script, None);
        let mut filtered = sample();
        let mut later = filtered.config.clone();
        later.safety.filter = SafetyFilter::Orca;
        later.comms.latency_steps = 3;
        filtered
            .events
            .push((450, Event::Config(alloc::boxed::Box::new(later))));
        assert_eq!(
            version_of(&filtered),
            3,
            "a change to the tables later counts"
        );
        assert_eq!(decode(&encode(&filtered)), Ok(filtered));
    }

    /// A link that starts from a snapshot is version 5 and reads back the
    /// same, snapshot and all; its snapshot cut to nonsense is named.
    #[test]
    fn a_snapshot_link_is_version_5_and_reads_back_whole() {
        let mut session = crate::exchange::session::Session::from_shared(sample()).expect("opens");
        session.run_steps(200).expect("steps");
        let snap = session.snapshot();
        let text = encode(&snap);
        let bytes = base64::engine::general_purpose::URL_SAFE_NO_PAD
            .decode(&text)
            .expect("base64url");
        assert_eq!(bytes[0], 5);
        let back = decode(&text).expect("opens");
        assert_eq!(back, snap);
        assert_eq!(back.resume.as_ref().map(|r| r.state.step), Some(200));
        // The same link with the snapshot's bytes cut in half.
        let mut body = miniz_oxide::inflate::decompress_to_vec(&bytes[1..]).expect("inflates");
        let config = config_json(&snap.config);
        let at = 3 + varint_len(config.len() as u64) + config.len();
        let at =
            at + varint_len(u64::from(snap.map.width())) + varint_len(u64::from(snap.map.height()));
        let at = at + snap.map.codes().len();
        let mut r = Reader { bytes: &body, at };
        let n = r.len("snapshot").expect("a length");
        let cut = n / 2;
        let mut short = Vec::new();
        put_varint(&mut short, cut as u64);
        short.extend_from_slice(&body[r.at..r.at + cut]);
        short.extend_from_slice(&body[r.at + n..]);
        body.truncate(at);
        body.extend_from_slice(&short);
        let mut link = alloc::vec![5u8];
        link.extend_from_slice(&miniz_oxide::deflate::compress_to_vec(&body, 6));
        let text = base64::engine::general_purpose::URL_SAFE_NO_PAD.encode(link);
        assert_eq!(decode(&text), Err(ShareError::Corrupt("snapshot")));
    }

    fn varint_len(v: u64) -> usize {
        let mut out = Vec::new();
        put_varint(&mut out, v);
        out.len()
    }
}
