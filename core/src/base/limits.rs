//! The bounds the core puts on what it is given, in one place: every input a
//! stranger can hand over (a bitmap, a scenario file, a share link) is checked
//! against these before any memory or time is spent on it, and a value over a
//! bound is refused with an [`Exceeded`] error that names the bound and the
//! value. worlds/README.md lists them for users.

use crate::base::lang::{Explain, Lang};
use alloc::format;
use alloc::string::String;

/// Largest bitmap side, pixels.
pub const MAX_SIDE: u32 = 4096;

/// Largest bitmap file read from disk, bytes.
pub const MAX_BITMAP_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// Most memory the image decoder may allocate for one bitmap, bytes
/// (a 4096 × 4096 RGBA image needs 64 MiB; the decoder's buffers fit in four times that).
pub const MAX_DECODED_BYTES: u64 = 256 * 1024 * 1024;

/// Largest scenario (TOML) file, bytes: a hand-edited file is a few kB.
pub const MAX_SCENARIO_FILE_BYTES: u64 = 1024 * 1024;

/// The most robots (followers, the leader not counted) a world may hold
/// natively: the harness, Python, the class server.
///
/// Memory grows linearly with the robot count: about 0.37 kB per robot at a
/// million with the thesis' eight sensors and every term kept, about
/// 0.26 kB under the lean account (BENCHMARKS.md, "A million robots"). The
/// pair kernel's `f32` lane indices stay exact far past it (below 2²⁴).
#[cfg(not(target_arch = "wasm32"))]
pub const MAX_ROBOTS: usize = 2_000_000;

/// The most robots a world may hold in the page (wasm32): a link or an
/// upload of more is refused before it is built, since the page keeps
/// every term for its inspector and draws every robot each frame, and a
/// browser gives a tab one 32-bit address space.
#[cfg(target_arch = "wasm32")]
pub const MAX_ROBOTS: usize = 250_000;

/// Most robot pairs the pair pass may examine in a step, estimated from
/// where the robots start ([`crate::step::params::pairs_examined`]): 10⁹ pairs is
/// about half a second a step on one core at the measured 2 × 10⁹ pairs/s
/// (BENCHMARKS.md), so a world linking 100 000 robots all to all is refused
/// rather than left to freeze a page. A shorter range d1 lets the grid find
/// neighbours and brings the count down.
pub const MAX_PAIRS_PER_STEP: u64 = 1_000_000_000;

/// Longest share link text, bytes, checked before anything is decoded
/// (browsers keep URLs of about 2 MB).
pub const MAX_LINK_BYTES: usize = 2 * 1024 * 1024;

/// Largest inflated body of a share link, bytes (a deflate bomb stops here).
pub const MAX_LINK_BODY_BYTES: usize = 64 * 1024 * 1024;

/// Most steps a share link, a scenario's `steps` or `--steps` may ask for:
/// 10⁶ steps is 2.8 hours of simulated time at the thesis' dt of 10 ms.
pub const MAX_STEPS: u64 = 1_000_000;

/// Most recorded inputs in one share link (a drive every step for
/// [`MAX_STEPS`] steps).
pub const MAX_EVENTS: usize = 1_000_000;

/// Most waypoints in a leader's path.
pub const MAX_WAYPOINTS: usize = 10_000;

/// Most range sensors in a robot's ring.
pub const MAX_SENSORS: usize = 64;

/// Most samples in the track log.
pub const MAX_LOG_LEN: usize = 100_000;

/// Most hierarchy groups.
pub const MAX_GROUPS: usize = 32;

/// Longest scenario name, characters.
pub const MAX_NAME_CHARS: usize = 200;

/// Largest sweep table read back (`--resume`, `sweep merge`, `sweep plot`),
/// bytes: a row of a thesis scenario is about 160 bytes, so this holds the
/// [`MAX_SWEEP_RUNS`] rows of a study with room for wide axes.
pub const MAX_TABLE_BYTES: u64 = 512 * 1024 * 1024;

/// Largest radius, in pixels, by which the obstacle grid is grown (the body
/// radius, and under Version III the radius plus `tracking.v3_margin`, over
/// `meters_per_pixel`). Growing the grid costs a disc of this radius per
/// painted pixel and a row of it per cell, so the bound keeps painting and
/// building fast on the largest bitmap; 32 pixels is a body 64 pixels across,
/// six times the resolution of the thesis' worlds (2.5 pixels at 0.1 m a
/// pixel). A finer world wants a smaller bitmap of the same arena, not more
/// pixels per body.
pub const MAX_GROWN_RADIUS_PX: u64 = 32;

/// Most grid cells Version III's link breaking may cast through in a step:
/// every linked pair's line of sight is cast through the grown grid, across
/// up to √2·d1 / `meters_per_pixel` cells (and never more than the bitmap's
/// width plus height), so the bound is on pairs × cells a cast, not on pairs
/// alone — 10⁷ pairs each crossing thousands of cells are 10¹⁰ cell visits
/// a step. Version III's sight is for formations, not swarms.
pub const MAX_SIGHT_CELLS: u64 = 50_000_000;

/// Most neighbours all robots together may hear in a step (the entries of
/// the communication model's lists, each about 60 bytes): 4 × 10⁶ is
/// 400 neighbours each for 10 000 robots, in about 240 MB. A controller or
/// filter whose reach takes in far more wants a shorter range.
pub const MAX_HEARD_PER_STEP: u64 = 4_000_000;

/// Most steps of communication latency: the robots' states of that many
/// steps are kept (10 s at the thesis' dt of 10 ms).
pub const MAX_LATENCY_STEPS: u64 = 1000;

/// Most runs one parameter sweep may hold (the product of its axes and
/// seeds): a million runs of a thesis scenario is days of a large machine,
/// and the bound keeps a typo (`1:2:1e9`) from allocating the grid.
pub const MAX_SWEEP_RUNS: u64 = 1_000_000;

/// One of the bounds above.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Limit {
    /// [`MAX_SIDE`].
    BitmapSide,
    /// [`MAX_BITMAP_FILE_BYTES`].
    BitmapFileBytes,
    /// [`MAX_DECODED_BYTES`].
    DecodedBytes,
    /// [`MAX_SCENARIO_FILE_BYTES`].
    ScenarioFileBytes,
    /// [`MAX_ROBOTS`].
    Robots,
    /// [`MAX_PAIRS_PER_STEP`].
    PairsPerStep,
    /// [`MAX_LINK_BYTES`].
    LinkBytes,
    /// [`MAX_LINK_BODY_BYTES`].
    LinkBodyBytes,
    /// [`MAX_STEPS`].
    Steps,
    /// [`MAX_EVENTS`].
    Events,
    /// [`MAX_WAYPOINTS`].
    Waypoints,
    /// [`MAX_SENSORS`].
    Sensors,
    /// [`MAX_LOG_LEN`].
    LogLen,
    /// [`MAX_GROUPS`].
    Groups,
    /// [`MAX_NAME_CHARS`].
    NameChars,
    /// [`MAX_SWEEP_RUNS`].
    SweepRuns,
    /// [`MAX_TABLE_BYTES`].
    TableBytes,
    /// [`MAX_GROWN_RADIUS_PX`].
    GrownRadiusPixels,
    /// [`MAX_SIGHT_CELLS`].
    SightCells,
    /// [`MAX_HEARD_PER_STEP`].
    HeardPerStep,
    /// [`MAX_LATENCY_STEPS`].
    LatencySteps,
}

impl Limit {
    /// Every bound, for documentation and tests.
    pub const ALL: [Self; 21] = [
        Self::BitmapSide,
        Self::BitmapFileBytes,
        Self::DecodedBytes,
        Self::ScenarioFileBytes,
        Self::Robots,
        Self::PairsPerStep,
        Self::LinkBytes,
        Self::LinkBodyBytes,
        Self::Steps,
        Self::Events,
        Self::Waypoints,
        Self::Sensors,
        Self::LogLen,
        Self::Groups,
        Self::NameChars,
        Self::SweepRuns,
        Self::TableBytes,
        Self::GrownRadiusPixels,
        Self::SightCells,
        Self::HeardPerStep,
        Self::LatencySteps,
    ];

    /// The largest value allowed.
    #[must_use]
    pub const fn max(self) -> u64 {
        match self {
            Self::BitmapSide => MAX_SIDE as u64,
            Self::BitmapFileBytes => MAX_BITMAP_FILE_BYTES,
            Self::DecodedBytes => MAX_DECODED_BYTES,
            Self::ScenarioFileBytes => MAX_SCENARIO_FILE_BYTES,
            Self::Robots => MAX_ROBOTS as u64,
            Self::PairsPerStep => MAX_PAIRS_PER_STEP,
            Self::LinkBytes => MAX_LINK_BYTES as u64,
            Self::LinkBodyBytes => MAX_LINK_BODY_BYTES as u64,
            Self::Steps => MAX_STEPS,
            Self::Events => MAX_EVENTS as u64,
            Self::Waypoints => MAX_WAYPOINTS as u64,
            Self::Sensors => MAX_SENSORS as u64,
            Self::LogLen => MAX_LOG_LEN as u64,
            Self::Groups => MAX_GROUPS as u64,
            Self::NameChars => MAX_NAME_CHARS as u64,
            Self::SweepRuns => MAX_SWEEP_RUNS,
            Self::TableBytes => MAX_TABLE_BYTES,
            Self::GrownRadiusPixels => MAX_GROWN_RADIUS_PX,
            Self::SightCells => MAX_SIGHT_CELLS,
            Self::HeardPerStep => MAX_HEARD_PER_STEP,
            Self::LatencySteps => MAX_LATENCY_STEPS,
        }
    }

    /// [`Limit::max`] as a real number, for bounds on measured sizes.
    #[must_use]
    pub const fn max_f64(self) -> f64 {
        #[expect(
            clippy::cast_precision_loss,
            reason = "every bound is far below 2^52, exact in f64"
        )]
        let max = self.max() as f64;
        max
    }

    /// The constant's name in this module.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::BitmapSide => "MAX_SIDE",
            Self::BitmapFileBytes => "MAX_BITMAP_FILE_BYTES",
            Self::DecodedBytes => "MAX_DECODED_BYTES",
            Self::ScenarioFileBytes => "MAX_SCENARIO_FILE_BYTES",
            Self::Robots => "MAX_ROBOTS",
            Self::PairsPerStep => "MAX_PAIRS_PER_STEP",
            Self::LinkBytes => "MAX_LINK_BYTES",
            Self::LinkBodyBytes => "MAX_LINK_BODY_BYTES",
            Self::Steps => "MAX_STEPS",
            Self::Events => "MAX_EVENTS",
            Self::Waypoints => "MAX_WAYPOINTS",
            Self::Sensors => "MAX_SENSORS",
            Self::LogLen => "MAX_LOG_LEN",
            Self::Groups => "MAX_GROUPS",
            Self::NameChars => "MAX_NAME_CHARS",
            Self::SweepRuns => "MAX_SWEEP_RUNS",
            Self::TableBytes => "MAX_TABLE_BYTES",
            Self::GrownRadiusPixels => "MAX_GROWN_RADIUS_PX",
            Self::SightCells => "MAX_SIGHT_CELLS",
            Self::HeardPerStep => "MAX_HEARD_PER_STEP",
            Self::LatencySteps => "MAX_LATENCY_STEPS",
        }
    }

    /// What is counted, in words.
    #[must_use]
    pub const fn what(self) -> &'static str {
        self.what_in(Lang::En)
    }

    /// What is counted, in `lang`'s words.
    #[must_use]
    pub const fn what_in(self, lang: Lang) -> &'static str {
        let (en, pt) = match self {
            Self::BitmapSide => ("pixels along a bitmap side", "píxeis num lado do bitmap"),
            Self::BitmapFileBytes => ("bytes in a bitmap file", "bytes num ficheiro de bitmap"),
            Self::DecodedBytes => (
                "bytes to decode a bitmap",
                "bytes para descodificar um bitmap",
            ),
            Self::ScenarioFileBytes => {
                ("bytes in a scenario file", "bytes num ficheiro de cenário")
            }
            Self::Robots => ("robots", "robôs"),
            Self::PairsPerStep => (
                "robot pairs in reach of each other",
                "pares de robôs ao alcance um do outro",
            ),
            Self::LinkBytes => (
                "characters in a share link",
                "caracteres numa ligação de partilha",
            ),
            Self::LinkBodyBytes => (
                "bytes in a share link's inflated data",
                "bytes nos dados descomprimidos de uma ligação de partilha",
            ),
            Self::Steps => ("steps", "passos"),
            Self::Events => (
                "recorded inputs in a share link",
                "ações gravadas numa ligação de partilha",
            ),
            Self::Waypoints => (
                "waypoints in the leader's path",
                "pontos de passagem no caminho do líder",
            ),
            Self::Sensors => ("range sensors", "sensores de distância"),
            Self::LogLen => ("track log samples", "amostras do registo do rasto"),
            Self::Groups => ("hierarchy groups", "grupos da hierarquia"),
            Self::NameChars => (
                "characters in a scenario name",
                "caracteres no nome de um cenário",
            ),
            Self::SweepRuns => ("runs in a sweep", "execuções num varrimento"),
            Self::TableBytes => ("bytes in a sweep table", "bytes numa tabela de varrimento"),
            Self::GrownRadiusPixels => (
                "pixels of radius to grow the obstacle grid by",
                "píxeis de raio com que alargar a grelha de obstáculos",
            ),
            Self::SightCells => (
                "grid cells to cast through for line of sight each step",
                "células da grelha a percorrer por passo para a linha de vista",
            ),
            Self::HeardPerStep => ("neighbours heard in a step", "vizinhos ouvidos num passo"),
            Self::LatencySteps => (
                "steps of communication latency",
                "passos de latência da comunicação",
            ),
        };
        lang.pick(en, pt)
    }

    /// `Ok` when `value` is within the bound, else the error naming it.
    ///
    /// # Errors
    /// [`Exceeded`] when `value` is over [`Limit::max`].
    pub fn check(self, value: u64) -> Result<(), Exceeded> {
        if value > self.max() {
            Err(Exceeded { limit: self, value })
        } else {
            Ok(())
        }
    }

    /// [`Limit::check`] for a count.
    ///
    /// # Errors
    /// [`Exceeded`] when `count` is over [`Limit::max`].
    pub fn check_count(self, count: usize) -> Result<(), Exceeded> {
        self.check(u64::try_from(count).unwrap_or(u64::MAX))
    }
}

/// A value over one of the bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Exceeded {
    /// The bound.
    pub limit: Limit,
    /// The value asked for.
    pub value: u64,
}

impl core::fmt::Display for Exceeded {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.explain(Lang::En))
    }
}

impl Explain for Exceeded {
    fn explain(&self, lang: Lang) -> String {
        let (value, what, max, name) = (
            self.value,
            self.limit.what_in(lang),
            self.limit.max(),
            self.limit.name(),
        );
        match lang {
            Lang::En => format!("{value} {what}, over the limit of {max} ({name})"),
            Lang::Pt => format!("{value} {what}, acima do limite de {max} ({name})"),
        }
    }
}

impl core::error::Error for Exceeded {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_bound_takes_its_maximum_and_refuses_one_more_naming_itself() {
        for limit in Limit::ALL {
            assert_eq!(limit.check(limit.max()), Ok(()), "{limit:?}");
            let over = limit.check(limit.max() + 1).expect_err("one more");
            assert_eq!(over.value, limit.max() + 1);
            let text = alloc::format!("{over}");
            assert!(
                text.contains(limit.name()) && text.contains(&alloc::format!("{}", limit.max())),
                "{text}"
            );
        }
    }

    /// The table of bounds users read (worlds/README.md) holds every bound
    /// under its name, at the value the code enforces.
    #[test]
    fn the_documented_table_is_what_the_code_enforces() {
        let readme = include_str!("../../../worlds/README.md");
        let mut documented = alloc::collections::BTreeMap::new();
        for line in readme.lines() {
            let cells: alloc::vec::Vec<&str> = line.split('|').map(str::trim).collect();
            let [_, name, value, ..] = cells[..] else {
                continue;
            };
            let Some(name) = name.strip_prefix("`MAX_").and_then(|n| n.strip_suffix('`')) else {
                continue;
            };
            let number: alloc::string::String = value
                .chars()
                .take_while(|c| c.is_ascii_digit() || *c == ' ' || *c == '⁹')
                .collect();
            let unit = value[number.len()..].trim();
            let amount: u64 = if number.trim() == "10⁹" {
                1_000_000_000
            } else {
                number.replace(' ', "").parse().expect("a number")
            };
            let scale = match unit {
                "MiB" => 1024 * 1024,
                _ => 1,
            };
            documented.insert(alloc::format!("MAX_{name}"), amount * scale);
        }
        assert_eq!(documented.len(), Limit::ALL.len(), "{documented:?}");
        for limit in Limit::ALL {
            assert_eq!(
                documented.get(limit.name()),
                Some(&limit.max()),
                "{}",
                limit.name()
            );
        }
    }

    #[test]
    fn a_refusal_reads_as_the_value_what_it_counts_and_the_bound() {
        let e = Limit::Robots.check_count(2_000_001).expect_err("one over");
        assert_eq!(
            alloc::format!("{e}"),
            "2000001 robots, over the limit of 2000000 (MAX_ROBOTS)"
        );
        let e = Limit::Sensors.check(65).expect_err("one over");
        assert_eq!(
            alloc::format!("{e}"),
            "65 range sensors, over the limit of 64 (MAX_SENSORS)"
        );
        let whats: alloc::collections::BTreeSet<_> = Limit::ALL.iter().map(|l| l.what()).collect();
        let names: alloc::collections::BTreeSet<_> = Limit::ALL.iter().map(|l| l.name()).collect();
        assert_eq!(
            (whats.len(), names.len()),
            (Limit::ALL.len(), Limit::ALL.len()),
            "one of each"
        );
    }
}
