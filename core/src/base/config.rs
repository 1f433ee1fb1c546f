//! The scenario schema: every parameter of a run as plain serde structs, with
//! the thesis defaults and validation. TOML files, the browser and share links
//! all go through these types, so they can never disagree on a key.

use alloc::format;
use alloc::string::String;
use alloc::vec;
use alloc::vec::Vec;
use serde::{Deserialize, Serialize};

use crate::base::lang::{Explain, Lang, Phrase};
use crate::base::limits::Limit;

/// Smallest `meters_per_pixel`: a micrometre a pixel, a micro-robot's arena.
pub const MIN_METERS_PER_PIXEL: f64 = 1e-6;

/// Largest `meters_per_pixel`: a kilometre a pixel, a map for aerial swarms.
/// The largest bitmap then spans 4 000 km, where the pair kernel's `f32`
/// positions are already a quarter metre apart.
pub const MAX_METERS_PER_PIXEL: f64 = 1e3;

/// Smallest repulsion range `d_l` (obstacles and leader): a millimetre,
/// the closest reading the sensors take (`sensors::MIN_READING`). A ray
/// that reads closer is taken as this close, so with a shorter `d_l`
/// eq. 3.3's excess 1/d − 1/d_l would turn negative and pull a robot into
/// the wall it reads.
pub const MIN_D_L: f64 = 1e-3;

/// A whole scenario: world, integration, and every model parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Human name of the scenario.
    pub name: String,
    /// Bitmap of the world, relative to the scenario file (black obstacles, red leader, green robots).
    pub world: Option<String>,
    /// Size of one bitmap pixel in metres.
    pub meters_per_pixel: f64,
    /// Fixed time step in seconds.
    pub dt: f64,
    /// Steps a batch run takes.
    pub steps: u32,
    /// Seed of the random forces.
    pub seed: u64,
    /// The follower robots.
    pub robot: RobotConfig,
    /// The interaction potentials.
    pub potential: PotentialConfig,
    /// Obstacle sensing and repulsion of the followers.
    pub obstacles: ObstacleConfig,
    /// The leader.
    pub leader: LeaderConfig,
    /// Following the leader's track log.
    pub tracking: TrackingConfig,
    /// Random forces.
    pub noise: NoiseConfig,
    /// Target area, for metrics.
    pub goal: Option<GoalConfig>,
    /// A trap region, for metrics: entries into it are counted.
    pub trap: Option<TrapConfig>,
    /// Two-level hierarchy of groups (Test 6).
    pub hierarchy: Option<HierarchyConfig>,
    /// The followers' control law.
    pub controller: crate::base::controls::ControllerConfig,
    /// The safety filter over the control law.
    pub safety: crate::base::controls::SafetyConfig,
    /// How robots hear each other.
    pub comms: crate::base::controls::CommsConfig,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            name: String::from("untitled"),
            world: None,
            meters_per_pixel: 0.1,
            dt: 0.01,
            steps: 3000,
            seed: 1,
            robot: RobotConfig::default(),
            potential: PotentialConfig::default(),
            obstacles: ObstacleConfig::default(),
            leader: LeaderConfig::default(),
            tracking: TrackingConfig::default(),
            noise: NoiseConfig::default(),
            goal: None,
            trap: None,
            hierarchy: None,
            controller: crate::base::controls::ControllerConfig::default(),
            safety: crate::base::controls::SafetyConfig::default(),
            comms: crate::base::controls::CommsConfig::default(),
        }
    }
}

/// Locomotion of a robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RobotKind {
    /// Omnidirectional, unit-mass double integrator at its centre (eq. 2.10).
    Holonomic,
    /// Differential drive controlled through its holonomic point (eq. 2.21–2.28).
    Differential,
}

/// Follower robots. `kind` is the kind of the robots painted green; blue pixels are always differential.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotConfig {
    /// Kind of the green-pixel robots.
    pub kind: RobotKind,
    /// Body radius R in metres.
    pub radius: f64,
    /// Mass in kg.
    pub mass: f64,
    /// Moment of inertia J in kg·m² (differential robots).
    pub inertia: f64,
    /// Holonomic point offset L = α·R, α in (0, 1] (differential robots).
    pub hp_alpha: f64,
    /// Largest control force |u| in N.
    pub f_max: f64,
    /// Largest speed in m/s.
    pub v_max: f64,
    /// Dissipation κ: the control force includes −κ·v.
    pub kappa: f64,
    /// Initial heading of differential robots, degrees from the x axis.
    pub heading_deg: f64,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            kind: RobotKind::Holonomic,
            radius: 0.25,
            mass: 1.0,
            // A uniform disc: J = m R² / 2.
            inertia: 0.031_25,
            hp_alpha: 1.0,
            f_max: 40.0,
            v_max: 6.0,
            kappa: 2.0,
            heading_deg: 0.0,
        }
    }
}

/// Shape of the interaction potential.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PotentialKind {
    /// V_I1, the spring (eq. 2.12–2.14).
    Spring,
    /// V_I2, constant force magnitude (eq. 2.17–2.18).
    Constant,
    /// V_I3, Leonard & Fiorelli's logarithmic potential (eq. 2.19–2.20).
    Log,
}

/// ξ, d0, d1 of one link class.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LinkParams {
    /// Scaling ξ.
    pub xi: f64,
    /// Desired distance d0 in metres.
    pub d0: f64,
    /// Range d1 in metres: no interaction beyond.
    pub d1: f64,
}

impl Default for LinkParams {
    /// Table 4.10 (Test 8), the first obstacle test.
    fn default() -> Self {
        Self {
            xi: 0.05,
            d0: 6.0,
            d1: 100.0,
        }
    }
}

/// Interaction potentials of both link classes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PotentialConfig {
    /// Potential shape for every link.
    pub kind: PotentialKind,
    /// Bump start a as a fraction of d1 (eq. 2.15, b = d1); absent: no bump.
    pub bump_a_fraction: Option<f64>,
    /// Scale ξ by 1/(N(N−1)), N counting the leader (Test 1).
    pub normalize: bool,
    /// Vehicle–leader links.
    pub leader: LinkParams,
    /// Vehicle–vehicle links.
    pub vehicle: LinkParams,
}

impl Default for PotentialConfig {
    fn default() -> Self {
        Self {
            kind: PotentialKind::Log,
            bump_a_fraction: None,
            normalize: false,
            leader: LinkParams::default(),
            vehicle: LinkParams::default(),
        }
    }
}

/// Range sensors and obstacle repulsion of the followers (Table 4.9).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObstacleConfig {
    /// Repulsion scale η.
    pub eta: f64,
    /// Repulsion range d_l in metres.
    pub d_l: f64,
    /// Sensor bearings in degrees, relative to the robot's heading.
    pub sensor_angles_deg: Vec<f64>,
    /// Sensor range in metres.
    pub sensor_range: f64,
}

/// The thesis' eight sensor bearings, −135° … 180° every 45° (sec. 4.3).
#[must_use]
pub fn thesis_sensor_angles() -> Vec<f64> {
    vec![-135.0, -90.0, -45.0, 0.0, 45.0, 90.0, 135.0, 180.0]
}

impl Default for ObstacleConfig {
    fn default() -> Self {
        Self {
            eta: 40.0,
            d_l: 2.0,
            sensor_angles_deg: thesis_sensor_angles(),
            sensor_range: 4.0,
        }
    }
}

/// The leader: a holonomic vehicle following a velocity command.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LeaderConfig {
    /// Repulsion scale η of the leader.
    pub eta: f64,
    /// Repulsion range d_l of the leader in metres.
    pub d_l: f64,
    /// Cruise speed along a path, and the fastest command, in m/s.
    pub speed: f64,
    /// A virtual leader has no body: it ignores obstacles.
    #[serde(rename = "virtual")]
    pub is_virtual: bool,
    /// Scripted waypoints in metres; empty: the leader holds still until driven.
    pub path: Vec<[f64; 2]>,
    /// Gain in 1/s with which the leader's velocity follows its command.
    pub response: f64,
    /// Seconds the leader waits before starting along its path.
    pub start_s: f64,
}

impl Default for LeaderConfig {
    fn default() -> Self {
        Self {
            eta: 100.0,
            d_l: 4.0,
            speed: 1.0,
            is_virtual: false,
            path: Vec::new(),
            response: 4.0,
            start_s: 0.0,
        }
    }
}

/// Which track-log algorithm the followers use. With the `clap` feature
/// it is a command-line value too, under the same lowercase names as in a
/// scenario file, so a new mode is one edit here.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(
    feature = "clap",
    derive(clap::ValueEnum),
    value(rename_all = "lowercase")
)]
pub enum TrackingMode {
    /// Always attracted to the leader itself.
    Off,
    /// Algorithm 1: search back from the leader for the first point with clearance.
    V1,
    /// Algorithm 4: roll from the last CAP up towards the leader, then back.
    V2,
    /// Version III: Version II whose clearance also needs a free line of
    /// sight on the grid, with hysteresis and a repulsion threshold.
    V3,
    /// A geodesic (obstacle-avoiding) field to the leader: no local minimum.
    Navigation,
}

/// Following the leader's logged track (sec. 3.3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackingConfig {
    /// Algorithm.
    pub mode: TrackingMode,
    /// Samples kept in the log.
    pub log_len: u32,
    /// Distance in metres the leader travels between samples.
    pub log_spacing: f64,
    /// Clearance threshold ξ_max1 (Version I uses it as its ξ_max; Version II while rolling up).
    pub xi_max1: f64,
    /// Clearance threshold ξ_max2 (Version II while rolling back).
    pub xi_max2: f64,
    /// Drop a vehicle link while the other robot has no clearance (sec. 3.3.2).
    pub break_links: bool,
    /// While tracking, the leader link's ξ is multiplied by this (and its d0 set to 0).
    pub track_xi_scale: f64,
    /// Version III: how much wider than the body (metres) the line of sight
    /// back to the leader must be before a tracking robot returns to it.
    pub v3_margin: f64,
    /// Version III: a repulsion weaker than this (N) does not shape the clearance cone.
    pub v3_min_repulsion: f64,
    /// Navigation: the leader moves this far (metres) before the field is recomputed.
    pub nav_replan_m: f64,
    /// Navigation: grid cells the field's wavefront settles per step.
    pub nav_cells_per_step: u32,
}

impl Default for TrackingConfig {
    fn default() -> Self {
        Self {
            mode: TrackingMode::Off,
            log_len: 400,
            log_spacing: 0.25,
            xi_max1: -0.8,
            xi_max2: -0.4,
            break_links: false,
            track_xi_scale: 4.0,
            v3_margin: 0.3,
            v3_min_repulsion: 0.5,
            nav_replan_m: 0.5,
            nav_cells_per_step: 20_000,
        }
    }
}

/// Random forces (Test 5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NoiseConfig {
    /// Each force component is uniform in `[min, max]` N; `[0, 0]` is none,
    /// and `[c, c]` a steady push of c N along each axis.
    pub force: [f64; 2],
}

impl Default for NoiseConfig {
    fn default() -> Self {
        Self { force: [0.0, 0.0] }
    }
}

/// A target circle, for the `reached_goal` metric.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalConfig {
    /// Centre in metres.
    pub center: [f64; 2],
    /// Radius in metres.
    pub radius: f64,
}

/// A rectangle where robots get trapped, for the `trap_entries` metric.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrapConfig {
    /// Lower-left corner in metres.
    pub min: [f64; 2],
    /// Upper-right corner in metres.
    pub max: [f64; 2],
}

/// Groups painted in extra colours, and the level-2 links between their leaders.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HierarchyConfig {
    /// One `#rrggbb` colour per group; the group's first robot (scan order) leads it.
    pub groups: Vec<String>,
    /// Level 2: group leader to the operator's leader.
    pub leader: LinkParams,
    /// Level 2: group leader to group leader.
    pub vehicle: LinkParams,
}

impl Default for HierarchyConfig {
    /// Table 4.6, level 2.
    fn default() -> Self {
        let level2 = LinkParams {
            xi: 0.5,
            d0: 12.0,
            d1: 100.0,
        };
        Self {
            groups: Vec::new(),
            leader: level2,
            vehicle: level2,
        }
    }
}

/// The keys whose values are one of a few names, and those names, for editors
/// that offer a choice (the serde names of [`RobotKind`], [`PotentialKind`],
/// [`TrackingMode`], the controller's kind and the safety filter).
#[must_use]
pub fn choices() -> [(&'static str, &'static [&'static str]); 5] {
    [
        ("robot.kind", &["holonomic", "differential"]),
        ("potential.kind", &["spring", "constant", "log"]),
        ("tracking.mode", &["off", "v1", "v2", "v3", "navigation"]),
        (
            "controller.kind",
            &["potential", "flocking", "rigidity", "script"],
        ),
        ("safety.filter", &["none", "cbf", "orca"]),
    ]
}

/// A parameter that is out of its domain: which key, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ConfigError {
    /// Dotted key, e.g. `robot.radius`.
    pub key: String,
    /// What is wrong with it, in English.
    pub message: String,
    /// The same in European Portuguese.
    pub pt: String,
}

impl ConfigError {
    /// The error on `key`, said in English (`en`) and Portuguese (`pt`).
    #[must_use]
    pub fn new(key: impl Into<String>, en: String, pt: String) -> Self {
        Self {
            key: key.into(),
            message: en,
            pt,
        }
    }

    /// The error on `key` that `value` is outside `domain` ("must be
    /// `domain`, got `value`").
    #[must_use]
    pub fn outside(key: impl Into<String>, value: f64, domain: Phrase) -> Self {
        Self::new(
            key,
            format!("must be {}, got {value}", domain.en),
            format!("tem de ser {}, mas é {}", domain.pt, Lang::Pt.number(value)),
        )
    }

    /// The error on `key` that its count is over `limit`.
    #[must_use]
    pub fn exceeded(key: impl Into<String>, e: &crate::base::limits::Exceeded) -> Self {
        Self::new(key, e.explain(Lang::En), e.explain(Lang::Pt))
    }
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.explain(Lang::En))
    }
}

impl Explain for ConfigError {
    fn explain(&self, lang: Lang) -> String {
        match lang {
            Lang::En => format!("key `{}`: {}", self.key, self.message),
            Lang::Pt => format!("chave `{}`: {}", self.key, self.pt),
        }
    }
}

/// The domains values are checked against, in both languages.
pub mod domain {
    use crate::base::lang::Phrase;

    /// `x > 0`, finite.
    pub const POSITIVE: Phrase = Phrase {
        en: "a finite number above 0",
        pt: "um número finito acima de 0",
    };
    /// `x ≥ 0`, finite.
    pub const NON_NEGATIVE: Phrase = Phrase {
        en: "a finite number ≥ 0",
        pt: "um número finito ≥ 0",
    };
    /// Any finite number.
    pub const FINITE: Phrase = Phrase {
        en: "finite",
        pt: "finito",
    };
    /// A repulsion range (at least [`super::MIN_D_L`]).
    pub const REPULSION_RANGE: Phrase = Phrase {
        en: "a finite number of at least 0.001 m (the closest reading the sensors take)",
        pt: "um número finito de pelo menos 0,001 m (a leitura mais próxima que os sensores fazem)",
    };
    /// `(0, 1)`.
    pub const OPEN_UNIT: Phrase = Phrase {
        en: "in (0, 1)",
        pt: "um valor em (0, 1)",
    };
    /// `(0, 1]`.
    pub const HALF_OPEN_UNIT: Phrase = Phrase {
        en: "in (0, 1]",
        pt: "um valor em (0, 1]",
    };
    /// `[0, 1]`.
    pub const CLOSED_UNIT: Phrase = Phrase {
        en: "in [0, 1]",
        pt: "um valor em [0, 1]",
    };
    /// `[-1, 1]`.
    pub const SIGNED_UNIT: Phrase = Phrase {
        en: "in [-1, 1]",
        pt: "um valor em [-1, 1]",
    };
    /// An integer count of at least one.
    pub const AT_LEAST_ONE: Phrase = Phrase {
        en: "at least 1",
        pt: "pelo menos 1",
    };
    /// Every domain above, for the tests that read them.
    pub const ALL: [Phrase; 9] = [
        POSITIVE,
        NON_NEGATIVE,
        FINITE,
        REPULSION_RANGE,
        OPEN_UNIT,
        HALF_OPEN_UNIT,
        CLOSED_UNIT,
        SIGNED_UNIT,
        AT_LEAST_ONE,
    ];
}

/// `Ok` when `ok`, else an error on `key` saying the value must be `domain`.
pub(crate) fn check(key: &str, value: f64, ok: bool, domain: Phrase) -> Result<(), ConfigError> {
    if ok {
        Ok(())
    } else {
        Err(ConfigError::outside(key, value, domain))
    }
}

/// `Ok` when `count` is within `limit`, else an error on `key` naming the limit.
fn within(key: &str, limit: Limit, count: usize) -> Result<(), ConfigError> {
    limit
        .check_count(count)
        .map_err(|e| ConfigError::exceeded(key, &e))
}

/// `Ok` when `value` is finite and above 0.
pub(crate) fn positive(key: &str, value: f64) -> Result<(), ConfigError> {
    check(
        key,
        value,
        value.is_finite() && value > 0.0,
        domain::POSITIVE,
    )
}

/// A repulsion range: finite and at least [`MIN_D_L`].
fn repulsion_range(key: &str, value: f64) -> Result<(), ConfigError> {
    check(
        key,
        value,
        value.is_finite() && value >= MIN_D_L,
        domain::REPULSION_RANGE,
    )
}

/// `Ok` when `value` is finite and at least 0.
pub(crate) fn non_negative(key: &str, value: f64) -> Result<(), ConfigError> {
    check(
        key,
        value,
        value.is_finite() && value >= 0.0,
        domain::NON_NEGATIVE,
    )
}

fn finite(key: &str, value: f64) -> Result<(), ConfigError> {
    check(key, value, value.is_finite(), domain::FINITE)
}

/// The error on `key` that a count is 0.
pub(crate) fn at_least_one(key: &str) -> ConfigError {
    ConfigError::new(
        key,
        format!("must be {}", domain::AT_LEAST_ONE.en),
        format!("tem de ser {}", domain::AT_LEAST_ONE.pt),
    )
}

fn link(key: &str, p: &LinkParams, kind: PotentialKind) -> Result<(), ConfigError> {
    non_negative(&format!("{key}.xi"), p.xi)?;
    if kind == PotentialKind::Log {
        positive(&format!("{key}.d0"), p.d0)?;
    } else {
        non_negative(&format!("{key}.d0"), p.d0)?;
    }
    positive(&format!("{key}.d1"), p.d1)?;
    if p.d1 <= p.d0 {
        return Err(ConfigError::new(
            format!("{key}.d1"),
            format!("must be above d0 = {}, got {}", p.d0, p.d1),
            format!(
                "tem de ser maior do que d0 = {}, mas é {}",
                Lang::Pt.number(p.d0),
                Lang::Pt.number(p.d1)
            ),
        ));
    }
    Ok(())
}

/// Parses `#rrggbb` into its three channels.
///
/// # Errors
/// When the text is not a `#` followed by six hex digits (an error on
/// `hierarchy.groups`, where colours are named).
pub fn parse_hex_color(text: &str) -> Result<[u8; 3], ConfigError> {
    let bad = || {
        ConfigError::new(
            "hierarchy.groups",
            format!("`{text}` is not a colour of the form #rrggbb"),
            format!("`{text}` não é uma cor da forma #rrggbb"),
        )
    };
    let digits = text.strip_prefix('#').unwrap_or(text);
    if digits.len() != 6 || !digits.chars().all(|c| c.is_ascii_hexdigit()) {
        return Err(bad());
    }
    let channel = |i: usize| u8::from_str_radix(&digits[i..i + 2], 16).map_err(|_| bad());
    Ok([channel(0)?, channel(2)?, channel(4)?])
}

impl Config {
    /// The colours of the hierarchy groups, in order (none without a
    /// hierarchy; a colour that does not parse is left out — [`Config::validate`]
    /// refuses it).
    #[must_use]
    pub fn group_colours(&self) -> Vec<[u8; 3]> {
        self.hierarchy.as_ref().map_or_else(Vec::new, |h| {
            h.groups
                .iter()
                .filter_map(|g| parse_hex_color(g).ok())
                .collect()
        })
    }

    /// The radius in pixels the obstacle grid is grown by — the body radius,
    /// and under Version III the radius plus its margin — within
    /// [`crate::base::limits::MAX_GROWN_RADIUS_PX`], whatever the mode: a body is
    /// drawn, placed and sensed on the bitmap, and one wider than 64 pixels
    /// asks for a coarser bitmap of the same arena.
    fn grown_radius_within_bound(&self) -> Result<(), ConfigError> {
        let (r, mpp) = (self.robot.radius, self.meters_per_pixel);
        let (keys, radius) = if self.tracking.mode == TrackingMode::V3 {
            (
                "(robot.radius + tracking.v3_margin) / meters_per_pixel",
                r + self.tracking.v3_margin,
            )
        } else {
            ("robot.radius / meters_per_pixel", r)
        };
        let pixels = radius / mpp;
        if pixels.is_finite() && pixels <= Limit::GrownRadiusPixels.max_f64() {
            return Ok(());
        }
        let shown = if pixels < 1e6 {
            format!("{pixels:.1}")
        } else {
            format!("{pixels:.3e}")
        };
        let (max, name) = (
            Limit::GrownRadiusPixels.max(),
            Limit::GrownRadiusPixels.name(),
        );
        Err(ConfigError::new(
            if self.tracking.mode == TrackingMode::V3 && self.tracking.v3_margin > r {
                "tracking.v3_margin"
            } else {
                "robot.radius"
            },
            format!(
                "{keys} is {shown} pixels, over the limit of {max} ({name}): the obstacle \
                 grid is grown by this radius; use a coarser meters_per_pixel or a smaller body"
            ),
            format!(
                "`{keys}` é {} píxeis, acima do limite de {max} ({name}): a grelha de \
                 obstáculos é alargada por este raio; use um meters_per_pixel maior ou um corpo menor",
                Lang::Pt.decimal(shown.clone())
            ),
        ))
    }

    /// Checks every parameter against its domain.
    ///
    /// # Errors
    /// The first key whose value is out of range, with the reason.
    #[expect(
        clippy::too_many_lines,
        reason = "one check per key, in the schema's order"
    )]
    pub fn validate(&self) -> Result<(), ConfigError> {
        within("name", Limit::NameChars, self.name.chars().count())?;
        if let Some((at, c)) = self.name.chars().enumerate().find(|(_, c)| c.is_control()) {
            let (code, at) = (u32::from(c), at + 1);
            return Err(ConfigError::new(
                "name",
                format!("must not hold control characters: U+{code:04X} at character {at}"),
                format!("não pode conter caracteres de controlo: U+{code:04X} no carácter {at}"),
            ));
        }
        within("steps", Limit::Steps, self.steps as usize)?;
        positive("meters_per_pixel", self.meters_per_pixel)?;
        if !(MIN_METERS_PER_PIXEL..=MAX_METERS_PER_PIXEL).contains(&self.meters_per_pixel) {
            let got = format!("{:e}", self.meters_per_pixel);
            return Err(ConfigError::new(
                "meters_per_pixel",
                format!(
                    "must be in [{MIN_METERS_PER_PIXEL:e}, {MAX_METERS_PER_PIXEL}] m \
                     (a micrometre to a kilometre a pixel), got {got}"
                ),
                format!(
                    "tem de estar em [{}; {MAX_METERS_PER_PIXEL}] m \
                     (de um micrómetro a um quilómetro por píxel), mas é {}",
                    Lang::Pt.decimal(format!("{MIN_METERS_PER_PIXEL:e}")),
                    Lang::Pt.decimal(got.clone())
                ),
            ));
        }
        positive("dt", self.dt)?;
        if self.dt > 1.0 {
            return Err(ConfigError::new(
                "dt",
                format!("must be at most 1 s, got {}", self.dt),
                format!(
                    "tem de ser no máximo 1 s, mas é {}",
                    Lang::Pt.number(self.dt)
                ),
            ));
        }
        let r = &self.robot;
        positive("robot.radius", r.radius)?;
        positive("robot.mass", r.mass)?;
        positive("robot.inertia", r.inertia)?;
        positive("robot.hp_alpha", r.hp_alpha)?;
        if r.hp_alpha > 1.0 {
            return Err(ConfigError::outside(
                "robot.hp_alpha",
                r.hp_alpha,
                domain::HALF_OPEN_UNIT,
            ));
        }
        positive("robot.f_max", r.f_max)?;
        positive("robot.v_max", r.v_max)?;
        non_negative("robot.kappa", r.kappa)?;
        finite("robot.heading_deg", r.heading_deg)?;
        let p = &self.potential;
        link("potential.leader", &p.leader, p.kind)?;
        link("potential.vehicle", &p.vehicle, p.kind)?;
        if let Some(a) = p.bump_a_fraction {
            if !(a.is_finite() && a > 0.0 && a < 1.0) {
                return Err(ConfigError::outside(
                    "potential.bump_a_fraction",
                    a,
                    domain::OPEN_UNIT,
                ));
            }
        }
        let o = &self.obstacles;
        non_negative("obstacles.eta", o.eta)?;
        repulsion_range("obstacles.d_l", o.d_l)?;
        positive("obstacles.sensor_range", o.sensor_range)?;
        within(
            "obstacles.sensor_angles_deg",
            Limit::Sensors,
            o.sensor_angles_deg.len(),
        )?;
        for a in &o.sensor_angles_deg {
            finite("obstacles.sensor_angles_deg", *a)?;
        }
        let l = &self.leader;
        non_negative("leader.eta", l.eta)?;
        repulsion_range("leader.d_l", l.d_l)?;
        positive("leader.speed", l.speed)?;
        positive("leader.response", l.response)?;
        non_negative("leader.start_s", l.start_s)?;
        within("leader.path", Limit::Waypoints, l.path.len())?;
        for w in &l.path {
            finite("leader.path", w[0])?;
            finite("leader.path", w[1])?;
        }
        let t = &self.tracking;
        if t.log_len == 0 {
            return Err(at_least_one("tracking.log_len"));
        }
        within("tracking.log_len", Limit::LogLen, t.log_len as usize)?;
        positive("tracking.log_spacing", t.log_spacing)?;
        for (key, xi) in [
            ("tracking.xi_max1", t.xi_max1),
            ("tracking.xi_max2", t.xi_max2),
        ] {
            if !(-1.0..=1.0).contains(&xi) {
                return Err(ConfigError::outside(key, xi, domain::SIGNED_UNIT));
            }
        }
        positive("tracking.track_xi_scale", t.track_xi_scale)?;
        non_negative("tracking.v3_margin", t.v3_margin)?;
        if t.v3_margin > o.sensor_range {
            return Err(ConfigError::new(
                "tracking.v3_margin",
                format!(
                    "must be at most obstacles.sensor_range ({} m), got {} m: the margin \
                     widens the corridor a robot must find clear, and it cannot judge \
                     clear space beyond what its sensors reach",
                    o.sensor_range, t.v3_margin
                ),
                format!(
                    "tem de ser no máximo obstacles.sensor_range ({} m), mas é {} m: a margem \
                     alarga o corredor que um robô tem de encontrar livre, e ele não consegue \
                     avaliar o espaço livre para lá do alcance dos sensores",
                    Lang::Pt.number(o.sensor_range),
                    Lang::Pt.number(t.v3_margin)
                ),
            ));
        }
        self.grown_radius_within_bound()?;
        non_negative("tracking.v3_min_repulsion", t.v3_min_repulsion)?;
        positive("tracking.nav_replan_m", t.nav_replan_m)?;
        if t.nav_cells_per_step == 0 {
            return Err(at_least_one("tracking.nav_cells_per_step"));
        }
        let [lo, hi] = self.noise.force;
        finite("noise.force", lo)?;
        finite("noise.force", hi)?;
        if lo > hi {
            return Err(ConfigError::new(
                "noise.force",
                format!("min {lo} is above max {hi}"),
                format!(
                    "o mínimo {} é maior do que o máximo {}",
                    Lang::Pt.number(lo),
                    Lang::Pt.number(hi)
                ),
            ));
        }
        if let Some(g) = &self.goal {
            finite("goal.center", g.center[0])?;
            finite("goal.center", g.center[1])?;
            positive("goal.radius", g.radius)?;
        }
        if let Some(t) = &self.trap {
            for v in t.min.iter().chain(&t.max) {
                finite("trap", *v)?;
            }
            if t.min[0] >= t.max[0] || t.min[1] >= t.max[1] {
                return Err(ConfigError::new(
                    "trap",
                    format!("min {:?} must lie below and left of max {:?}", t.min, t.max),
                    format!(
                        "o mínimo {} tem de ficar abaixo e à esquerda do máximo {}",
                        Lang::Pt.decimal(format!("{:?}", t.min)).replace(", ", "; "),
                        Lang::Pt.decimal(format!("{:?}", t.max)).replace(", ", "; ")
                    ),
                ));
            }
        }
        if let Some(h) = &self.hierarchy {
            within("hierarchy.groups", Limit::Groups, h.groups.len())?;
            if h.groups.is_empty() {
                return Err(ConfigError::new(
                    "hierarchy.groups",
                    "names no group colour".into(),
                    "não indica nenhuma cor de grupo".into(),
                ));
            }
            for g in &h.groups {
                parse_hex_color(g)?;
            }
            link("hierarchy.leader", &h.leader, p.kind)?;
            link("hierarchy.vehicle", &h.vehicle, p.kind)?;
        }
        self.controller.validate()?;
        self.safety.validate()?;
        self.comms.validate()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::string::ToString;

    #[test]
    fn defaults_are_valid_and_follow_the_thesis_tables() {
        let c = Config::default();
        assert_eq!(c.validate(), Ok(()));
        assert_eq!(c.obstacles.eta, 40.0);
        assert_eq!(c.obstacles.d_l, 2.0);
        assert_eq!(c.leader.eta, 100.0);
        assert_eq!(c.leader.d_l, 4.0);
        assert_eq!(c.obstacles.sensor_angles_deg.len(), 8);
    }

    /// Every count a scenario sets is bounded: the limit itself is valid,
    /// one more is refused on its key with the limit's name.
    #[test]
    fn counts_are_valid_up_to_their_limit_and_refused_one_over() {
        use crate::base::limits::{
            MAX_GROUPS, MAX_LOG_LEN, MAX_NAME_CHARS, MAX_SENSORS, MAX_STEPS, MAX_WAYPOINTS,
        };
        type Set = fn(&mut Config, usize);
        let cases: [(&str, &str, usize, Set); 6] = [
            (
                "obstacles.sensor_angles_deg",
                "MAX_SENSORS",
                MAX_SENSORS,
                |c, n| {
                    c.obstacles.sensor_angles_deg = vec![0.0; n];
                },
            ),
            ("leader.path", "MAX_WAYPOINTS", MAX_WAYPOINTS, |c, n| {
                c.leader.path = vec![[1.0, 1.0]; n];
            }),
            ("tracking.log_len", "MAX_LOG_LEN", MAX_LOG_LEN, |c, n| {
                c.tracking.log_len = u32::try_from(n).unwrap_or(u32::MAX);
            }),
            ("name", "MAX_NAME_CHARS", MAX_NAME_CHARS, |c, n| {
                c.name = "é".repeat(n);
            }),
            (
                "steps",
                "MAX_STEPS",
                usize::try_from(MAX_STEPS).unwrap_or(0),
                |c, n| {
                    c.steps = u32::try_from(n).unwrap_or(u32::MAX);
                },
            ),
            ("hierarchy.groups", "MAX_GROUPS", MAX_GROUPS, |c, n| {
                c.hierarchy = Some(HierarchyConfig {
                    groups: (0..n)
                        .map(|i| format!("#{:06x}", 0x07_0503 * (i + 1)))
                        .collect(),
                    ..HierarchyConfig::default()
                });
            }),
        ];
        for (key, name, limit, set) in cases {
            let mut c = Config::default();
            set(&mut c, limit);
            assert_eq!(c.validate(), Ok(()), "{key} at its limit {limit}");
            set(&mut c, limit + 1);
            let e = c.validate().expect_err("one over the limit");
            assert_eq!(e.key, key);
            assert!(e.message.contains(name), "{key}: {e}");
        }
    }

    #[test]
    fn out_of_domain_values_name_their_key() {
        let mut c = Config::default();
        c.robot.radius = -1.0;
        assert_eq!(c.validate().map_err(|e| e.key), Err("robot.radius".into()));
        let mut c = Config::default();
        c.potential.vehicle.d1 = 1.0;
        assert_eq!(
            c.validate().map_err(|e| e.key),
            Err("potential.vehicle.d1".into())
        );
        let mut c = Config::default();
        c.noise.force = [3.0, -3.0];
        assert_eq!(c.validate().map_err(|e| e.key), Err("noise.force".into()));
        let mut c = Config::default();
        c.dt = f64::NAN;
        assert_eq!(c.validate().map_err(|e| e.key), Err("dt".into()));
    }

    #[test]
    fn the_choices_are_every_variant_by_its_serde_name() {
        use crate::base::controls::{ControllerKind, SafetyFilter};
        /// The serde names of `variants`, listed so that a new variant breaks
        /// the build here (each match is exhaustive).
        fn names<T: Serialize>(variants: &[T]) -> Vec<String> {
            variants
                .iter()
                .map(|v| match serde_json::to_value(v) {
                    Ok(serde_json::Value::String(s)) => s,
                    other => panic!("not a name: {other:?}"),
                })
                .collect()
        }
        let robot = |k: RobotKind| match k {
            RobotKind::Holonomic | RobotKind::Differential => k,
        };
        let potential = |k: PotentialKind| match k {
            PotentialKind::Spring | PotentialKind::Constant | PotentialKind::Log => k,
        };
        let mode = |m: TrackingMode| match m {
            TrackingMode::Off
            | TrackingMode::V1
            | TrackingMode::V2
            | TrackingMode::V3
            | TrackingMode::Navigation => m,
        };
        // `external` is left out of the choices on purpose: its forces come
        // from a host's program, which no editor offering a menu has.
        let controller = |k: ControllerKind| match k {
            ControllerKind::Potential
            | ControllerKind::Flocking
            | ControllerKind::Rigidity
            | ControllerKind::Script => k,
            ControllerKind::External => panic!("external is not a choice"),
        };
        let filter = |f: SafetyFilter| match f {
            SafetyFilter::None | SafetyFilter::Cbf | SafetyFilter::Orca => f,
        };
        let want = [
            (
                "robot.kind",
                names(&[RobotKind::Holonomic, RobotKind::Differential].map(robot)),
            ),
            (
                "potential.kind",
                names(
                    &[
                        PotentialKind::Spring,
                        PotentialKind::Constant,
                        PotentialKind::Log,
                    ]
                    .map(potential),
                ),
            ),
            (
                "tracking.mode",
                names(
                    &[
                        TrackingMode::Off,
                        TrackingMode::V1,
                        TrackingMode::V2,
                        TrackingMode::V3,
                        TrackingMode::Navigation,
                    ]
                    .map(mode),
                ),
            ),
            (
                "controller.kind",
                names(
                    &[
                        ControllerKind::Potential,
                        ControllerKind::Flocking,
                        ControllerKind::Rigidity,
                        ControllerKind::Script,
                    ]
                    .map(controller),
                ),
            ),
            (
                "safety.filter",
                names(&[SafetyFilter::None, SafetyFilter::Cbf, SafetyFilter::Orca].map(filter)),
            ),
        ];
        let got: Vec<(&str, Vec<String>)> = choices()
            .into_iter()
            .map(|(k, v)| (k, v.iter().map(|s| String::from(*s)).collect()))
            .collect();
        assert_eq!(got, want.to_vec());
    }

    #[test]
    fn every_offered_choice_is_a_valid_value() {
        for (key, names) in choices() {
            for name in names {
                let (table, field) = key.split_once('.').expect("a dotted key");
                let json = alloc::format!("{{\"{table}\": {{\"{field}\": \"{name}\"}}}}");
                let c: Result<Config, _> = serde_json::from_str(&json);
                assert!(c.is_ok(), "{key} = {name}: {c:?}");
            }
        }
    }

    #[test]
    fn hex_colours_parse_and_reject_garbage() {
        assert_eq!(parse_hex_color("#ff8000"), Ok([255, 128, 0]));
        assert!(parse_hex_color("#ff80").is_err());
        assert!(parse_hex_color("#gg8000").is_err());
    }

    /// Under a millimetre a reading is taken as a millimetre away, so under
    /// a shorter repulsion range eq. 3.3 would pull a robot into the wall:
    /// 0.5 mm (and NaN) is refused by its key, the message naming the bound.
    #[test]
    fn a_repulsion_range_under_the_closest_reading_is_refused_by_its_key() {
        for key in ["obstacles.d_l", "leader.d_l"] {
            let set = |c: &mut Config, v: f64| {
                if key == "leader.d_l" {
                    c.leader.d_l = v;
                } else {
                    c.obstacles.d_l = v;
                }
            };
            let mut c = Config::default();
            set(&mut c, 5e-4);
            let e = c.validate().expect_err("half a millimetre");
            assert_eq!(e.key, key);
            assert!(e.message.contains("at least 0.001 m"), "{e}");
            set(&mut c, f64::NAN);
            assert_eq!(c.validate().map_err(|e| e.key), Err(key.into()));
        }
    }

    /// Each domain's edges: the value at the edge and just past it, and the
    /// key the refusal names (`None`: valid).
    #[test]
    #[expect(clippy::too_many_lines, reason = "one row per domain edge")]
    fn every_domain_edge_is_where_the_documentation_puts_it() {
        type Edit = fn(&mut Config);
        let cases: &[(&str, Edit, Option<&str>)] = &[
            ("dt at 1 s", |c| c.dt = 1.0, None),
            ("dt over 1 s", |c| c.dt = 1.000_001, Some("dt")),
            ("dt at 0", |c| c.dt = 0.0, Some("dt")),
            (
                "meters_per_pixel ∞",
                |c| c.meters_per_pixel = f64::INFINITY,
                Some("meters_per_pixel"),
            ),
            (
                "radius at 0",
                |c| c.robot.radius = 0.0,
                Some("robot.radius"),
            ),
            ("mass at 0", |c| c.robot.mass = 0.0, Some("robot.mass")),
            (
                "inertia NaN",
                |c| c.robot.inertia = f64::NAN,
                Some("robot.inertia"),
            ),
            ("hp_alpha at 1", |c| c.robot.hp_alpha = 1.0, None),
            (
                "hp_alpha over 1",
                |c| c.robot.hp_alpha = 1.01,
                Some("robot.hp_alpha"),
            ),
            ("f_max at 0", |c| c.robot.f_max = 0.0, Some("robot.f_max")),
            (
                "v_max ∞",
                |c| c.robot.v_max = f64::INFINITY,
                Some("robot.v_max"),
            ),
            ("kappa at 0", |c| c.robot.kappa = 0.0, None),
            (
                "kappa below 0",
                |c| c.robot.kappa = -1e-9,
                Some("robot.kappa"),
            ),
            (
                "kappa ∞",
                |c| c.robot.kappa = f64::INFINITY,
                Some("robot.kappa"),
            ),
            (
                "heading ∞",
                |c| c.robot.heading_deg = f64::INFINITY,
                Some("robot.heading_deg"),
            ),
            ("xi at 0", |c| c.potential.leader.xi = 0.0, None),
            (
                "xi below 0",
                |c| c.potential.leader.xi = -0.5,
                Some("potential.leader.xi"),
            ),
            (
                "log d0 at 0",
                |c| c.potential.leader.d0 = 0.0,
                Some("potential.leader.d0"),
            ),
            (
                "spring d0 at 0",
                |c| {
                    c.potential.kind = PotentialKind::Spring;
                    c.potential.leader.d0 = 0.0;
                },
                None,
            ),
            (
                "spring d0 below 0",
                |c| {
                    c.potential.kind = PotentialKind::Spring;
                    c.potential.leader.d0 = -1.0;
                },
                Some("potential.leader.d0"),
            ),
            (
                "d1 at d0",
                |c| c.potential.leader.d1 = c.potential.leader.d0,
                Some("potential.leader.d1"),
            ),
            (
                "d1 just above d0",
                |c| c.potential.leader.d1 = c.potential.leader.d0 * 1.001,
                None,
            ),
            (
                "d1 ∞",
                |c| c.potential.vehicle.d1 = f64::INFINITY,
                Some("potential.vehicle.d1"),
            ),
            (
                "bump at 0",
                |c| c.potential.bump_a_fraction = Some(0.0),
                Some("potential.bump_a_fraction"),
            ),
            (
                "bump at 1",
                |c| c.potential.bump_a_fraction = Some(1.0),
                Some("potential.bump_a_fraction"),
            ),
            (
                "bump NaN",
                |c| c.potential.bump_a_fraction = Some(f64::NAN),
                Some("potential.bump_a_fraction"),
            ),
            (
                "bump inside",
                |c| c.potential.bump_a_fraction = Some(0.999),
                None,
            ),
            ("eta at 0", |c| c.obstacles.eta = 0.0, None),
            (
                "eta below 0",
                |c| c.obstacles.eta = -1.0,
                Some("obstacles.eta"),
            ),
            ("d_l at 0", |c| c.obstacles.d_l = 0.0, Some("obstacles.d_l")),
            ("d_l at a millimetre", |c| c.obstacles.d_l = 1e-3, None),
            (
                "d_l under a millimetre",
                |c| c.obstacles.d_l = 0.99e-3,
                Some("obstacles.d_l"),
            ),
            ("leader d_l at a millimetre", |c| c.leader.d_l = 1e-3, None),
            (
                "leader d_l under a millimetre",
                |c| c.leader.d_l = 5e-4,
                Some("leader.d_l"),
            ),
            (
                "range at 0",
                |c| c.obstacles.sensor_range = 0.0,
                Some("obstacles.sensor_range"),
            ),
            (
                "no sensors",
                |c| c.obstacles.sensor_angles_deg.clear(),
                None,
            ),
            (
                "a sensor at ∞",
                |c| c.obstacles.sensor_angles_deg.push(f64::INFINITY),
                Some("obstacles.sensor_angles_deg"),
            ),
            (
                "leader eta below 0",
                |c| c.leader.eta = -1.0,
                Some("leader.eta"),
            ),
            (
                "leader d_l at 0",
                |c| c.leader.d_l = 0.0,
                Some("leader.d_l"),
            ),
            (
                "leader speed at 0",
                |c| c.leader.speed = 0.0,
                Some("leader.speed"),
            ),
            (
                "leader response at 0",
                |c| c.leader.response = 0.0,
                Some("leader.response"),
            ),
            ("start at 0", |c| c.leader.start_s = 0.0, None),
            (
                "start below 0",
                |c| c.leader.start_s = -1.0,
                Some("leader.start_s"),
            ),
            (
                "a waypoint's x ∞",
                |c| c.leader.path = alloc::vec![[f64::INFINITY, 0.0]],
                Some("leader.path"),
            ),
            (
                "a waypoint's y NaN",
                |c| c.leader.path = alloc::vec![[0.0, f64::NAN]],
                Some("leader.path"),
            ),
            (
                "log of 0",
                |c| c.tracking.log_len = 0,
                Some("tracking.log_len"),
            ),
            ("log of 1", |c| c.tracking.log_len = 1, None),
            (
                "spacing at 0",
                |c| c.tracking.log_spacing = 0.0,
                Some("tracking.log_spacing"),
            ),
            ("xi_max1 at -1", |c| c.tracking.xi_max1 = -1.0, None),
            (
                "xi_max1 below -1",
                |c| c.tracking.xi_max1 = -1.01,
                Some("tracking.xi_max1"),
            ),
            ("xi_max2 at 1", |c| c.tracking.xi_max2 = 1.0, None),
            (
                "xi_max2 over 1",
                |c| c.tracking.xi_max2 = 1.01,
                Some("tracking.xi_max2"),
            ),
            (
                "xi_max2 NaN",
                |c| c.tracking.xi_max2 = f64::NAN,
                Some("tracking.xi_max2"),
            ),
            (
                "track scale at 0",
                |c| c.tracking.track_xi_scale = 0.0,
                Some("tracking.track_xi_scale"),
            ),
            ("margin at 0", |c| c.tracking.v3_margin = 0.0, None),
            (
                "margin at the sensor range",
                |c| c.tracking.v3_margin = c.obstacles.sensor_range,
                None,
            ),
            (
                "margin past the sensor range",
                |c| c.tracking.v3_margin = c.obstacles.sensor_range * 1.001,
                Some("tracking.v3_margin"),
            ),
            (
                "Version III grown by 32 pixels",
                |c| {
                    c.tracking.mode = TrackingMode::V3;
                    c.tracking.v3_margin = 2.95;
                },
                None,
            ),
            (
                "Version III grown past 32 pixels by its margin",
                |c| {
                    c.tracking.mode = TrackingMode::V3;
                    c.tracking.v3_margin = 3.0;
                },
                Some("tracking.v3_margin"),
            ),
            (
                "a body of 32 pixels' radius",
                |c| c.robot.radius = 3.2,
                None,
            ),
            (
                "a body past 32 pixels' radius",
                |c| c.robot.radius = 3.21,
                Some("robot.radius"),
            ),
            (
                "a micrometre a pixel",
                |c| {
                    c.meters_per_pixel = 1e-6;
                    c.robot.radius = 1e-6;
                },
                None,
            ),
            (
                "under a micrometre a pixel",
                |c| {
                    c.meters_per_pixel = 0.99e-6;
                    c.robot.radius = 1e-6;
                },
                Some("meters_per_pixel"),
            ),
            ("a kilometre a pixel", |c| c.meters_per_pixel = 1e3, None),
            (
                "over a kilometre a pixel",
                |c| c.meters_per_pixel = 1.001e3,
                Some("meters_per_pixel"),
            ),
            (
                "a name of words",
                |c| c.name = "Test 11 — ξ ≤ 0.5".into(),
                None,
            ),
            (
                "a name with an escape",
                |c| c.name = "\u{1b}]0;x\u{7}".into(),
                Some("name"),
            ),
            (
                "a name with a newline",
                |c| c.name = "a\nb".into(),
                Some("name"),
            ),
            (
                "margin below 0",
                |c| c.tracking.v3_margin = -0.1,
                Some("tracking.v3_margin"),
            ),
            (
                "min repulsion below 0",
                |c| c.tracking.v3_min_repulsion = -0.1,
                Some("tracking.v3_min_repulsion"),
            ),
            (
                "replan at 0",
                |c| c.tracking.nav_replan_m = 0.0,
                Some("tracking.nav_replan_m"),
            ),
            (
                "no cells a step",
                |c| c.tracking.nav_cells_per_step = 0,
                Some("tracking.nav_cells_per_step"),
            ),
            (
                "one cell a step",
                |c| c.tracking.nav_cells_per_step = 1,
                None,
            ),
            ("noise of one value", |c| c.noise.force = [2.0, 2.0], None),
            (
                "noise min ∞",
                |c| c.noise.force = [f64::NEG_INFINITY, 2.0],
                Some("noise.force"),
            ),
            (
                "noise max NaN",
                |c| c.noise.force = [0.0, f64::NAN],
                Some("noise.force"),
            ),
            (
                "goal at ∞",
                |c| {
                    c.goal = Some(GoalConfig {
                        center: [f64::INFINITY, 0.0],
                        radius: 1.0,
                    });
                },
                Some("goal.center"),
            ),
            (
                "goal y NaN",
                |c| {
                    c.goal = Some(GoalConfig {
                        center: [0.0, f64::NAN],
                        radius: 1.0,
                    });
                },
                Some("goal.center"),
            ),
            (
                "goal of radius 0",
                |c| {
                    c.goal = Some(GoalConfig {
                        center: [0.0, 0.0],
                        radius: 0.0,
                    });
                },
                Some("goal.radius"),
            ),
            (
                "a goal",
                |c| {
                    c.goal = Some(GoalConfig {
                        center: [0.0, 0.0],
                        radius: 1.0,
                    });
                },
                None,
            ),
            (
                "a trap",
                |c| {
                    c.trap = Some(TrapConfig {
                        min: [0.0, 0.0],
                        max: [1.0, 1.0],
                    });
                },
                None,
            ),
            (
                "a trap of no width",
                |c| {
                    c.trap = Some(TrapConfig {
                        min: [1.0, 0.0],
                        max: [1.0, 1.0],
                    });
                },
                Some("trap"),
            ),
            (
                "a trap of no height",
                |c| {
                    c.trap = Some(TrapConfig {
                        min: [0.0, 1.0],
                        max: [1.0, 1.0],
                    });
                },
                Some("trap"),
            ),
            (
                "a trap at ∞",
                |c| {
                    c.trap = Some(TrapConfig {
                        min: [0.0, 0.0],
                        max: [1.0, f64::INFINITY],
                    });
                },
                Some("trap"),
            ),
            (
                "a hierarchy",
                |c| {
                    c.hierarchy = Some(HierarchyConfig {
                        groups: alloc::vec!["#102030".into()],
                        ..HierarchyConfig::default()
                    });
                },
                None,
            ),
            (
                "a hierarchy of no group",
                |c| c.hierarchy = Some(HierarchyConfig::default()),
                Some("hierarchy.groups"),
            ),
            (
                "a group that is no colour",
                |c| {
                    c.hierarchy = Some(HierarchyConfig {
                        groups: alloc::vec!["#10203".into()],
                        ..HierarchyConfig::default()
                    });
                },
                Some("hierarchy.groups"),
            ),
            (
                "a level-2 d1 below d0",
                |c| {
                    let mut h = HierarchyConfig {
                        groups: alloc::vec!["#102030".into()],
                        ..HierarchyConfig::default()
                    };
                    h.vehicle.d1 = 1.0;
                    c.hierarchy = Some(h);
                },
                Some("hierarchy.vehicle.d1"),
            ),
            (
                "a level-2 leader ξ below 0",
                |c| {
                    let mut h = HierarchyConfig {
                        groups: alloc::vec!["#102030".into()],
                        ..HierarchyConfig::default()
                    };
                    h.leader.xi = -1.0;
                    c.hierarchy = Some(h);
                },
                Some("hierarchy.leader.xi"),
            ),
        ];
        for (what, edit, key) in cases {
            let mut c = Config::default();
            edit(&mut c);
            assert_eq!(
                c.validate().map_err(|e| e.key).err().as_deref(),
                *key,
                "{what}"
            );
        }
    }

    #[test]
    fn an_error_reads_as_its_key_and_reason() {
        let mut c = Config::default();
        c.robot.mass = -2.0;
        let e = c.validate().expect_err("a negative mass");
        assert_eq!(
            e.to_string(),
            "key `robot.mass`: must be a finite number above 0, got -2"
        );
        c.robot.mass = 1.0;
        c.robot.kappa = -1.0;
        let e = c.validate().expect_err("a negative κ");
        assert_eq!(e.message, "must be a finite number ≥ 0, got -1");
        c.robot.kappa = 0.0;
        c.robot.heading_deg = f64::NAN;
        assert_eq!(
            c.validate().expect_err("NaN").message,
            "must be finite, got NaN"
        );
    }

    #[test]
    fn group_colours_are_the_hierarchys_in_order() {
        let mut c = Config::default();
        assert!(c.group_colours().is_empty());
        c.hierarchy = Some(HierarchyConfig {
            groups: alloc::vec!["#ff8000".into(), "oops".into(), "#0000ff".into()],
            ..HierarchyConfig::default()
        });
        assert_eq!(c.group_colours(), [[255, 128, 0], [0, 0, 255]]);
        assert_eq!(
            parse_hex_color("ff8000"),
            Ok([255, 128, 0]),
            "the # is optional"
        );
        assert_eq!(
            parse_hex_color("#ff80€").map_err(|e| e.message),
            Err("`#ff80€` is not a colour of the form #rrggbb".into())
        );
    }
}
