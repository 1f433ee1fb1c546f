//! The scenario's `[controller]`, `[safety]` and `[comms]` tables: which
//! control law the followers run, which safety filter stands between it and
//! the motors, and how the robots hear each other. Each table defaults to the
//! thesis' own model (the potential law, no filter, every neighbour heard at
//! once), so a scenario that names none of them runs as before.

use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;
use serde::{Deserialize, Serialize};

use crate::base::config::{self, domain, ConfigError};
use crate::base::lang::Lang;

/// The control law of the followers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(
    feature = "clap",
    derive(clap::ValueEnum),
    value(rename_all = "lowercase")
)]
pub enum ControllerKind {
    /// The thesis' interaction potentials (eq. 2.11 with eq. 3.4).
    #[default]
    Potential,
    /// Olfati-Saber (2006), the third of its algorithms, with obstacles:
    /// α-lattice, β-agents, γ-agent (`model::control::flocking`).
    Flocking,
    /// Distance-based formation control on a rigid graph (Krick, Broucke &
    /// Francis 2009; `model::control::rigidity`).
    Rigidity,
    /// A law the user writes in Rhai: `fn control(me, neighbours, leader)`.
    Script,
    /// Each robot's force given by the host before each step
    /// ([`crate::sim::Simulation::set_forces`]): a policy learning in
    /// Python, say. Zero for a robot given none. Not offered on the page
    /// (nothing there gives the forces), and a run under it has no share
    /// link: the forces are not in one.
    External,
}

/// A shape by name, built for the robot count (see `model::control::shape`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NamedShape {
    /// A V opening behind the leader.
    Wedge,
    /// Abreast, the leader in the middle.
    Line,
    /// In file behind the leader.
    Column,
    /// On a circle round the leader.
    Circle,
    /// A square grid behind the leader.
    Grid,
}

/// The rigidity law's desired shape: a name, or one slot per robot in metres
/// in the leader's frame (x ahead, y to the left; the leader at the origin).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Shape {
    /// A named shape, spaced by `controller.spacing_m`.
    Named(NamedShape),
    /// One `[x, y]` per robot.
    Slots(Vec<[f64; 2]>),
}

impl Default for Shape {
    fn default() -> Self {
        Self::Named(NamedShape::Wedge)
    }
}

/// Olfati-Saber's flocking gains and ranges (2006, sec. VIII's values, the
/// γ-agent's retuned for Formica's robots). The gains are accelerations:
/// the law's force is the robot's mass times the paper's u.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FlockingConfig {
    /// The lattice's distance d in metres; absent: `potential.vehicle.d0`.
    pub d: Option<f64>,
    /// The interaction range r as a multiple of d (the paper's κ = r/d).
    pub r_ratio: f64,
    /// The σ-norm's ε.
    pub epsilon: f64,
    /// The bump φ_h's h for the α-agents' adjacency.
    pub h_alpha: f64,
    /// The bump's h for the β-agents.
    pub h_beta: f64,
    /// φ's a (0 < a ≤ b). With a = b two robots merged at one lattice site
    /// stay merged (the repulsion fades at contact); a well below b splits
    /// them but softens the lattice.
    pub a: f64,
    /// φ's b.
    pub b: f64,
    /// Distance d′ to obstacles as a multiple of d.
    pub d_beta_ratio: f64,
    /// Gain of the α-lattice's gradient term.
    pub c1_alpha: f64,
    /// Gain of the α-agents' velocity consensus.
    pub c2_alpha: f64,
    /// Gain of the β-agents' gradient term.
    pub c1_beta: f64,
    /// Gain of the β-agents' velocity term.
    pub c2_beta: f64,
    /// Gain of the γ-agent's position feedback. 2 (not 1) with c2_gamma = 1
    /// (not 2√c1): the pull σ1 saturates at 1 away from the goal, so a
    /// flock spread over tens of metres is pulled weakly and c2 = 2√c1
    /// overdamps it. Measured on 10–40 robots started at random (d = 6 m,
    /// the goal moving at 1.1 m/s): neighbours within 5 % of d and speeds
    /// within 0.05 m/s of the goal's after 12–37 s against 18–79 s, the
    /// worst speed error after 80 s below 1e-4 m/s against 1e-2, at the
    /// price of a lattice pressed a little more (the closest robots 0.96–0.98 d
    /// apart against 0.99 d).
    pub c1_gamma: f64,
    /// Gain of the γ-agent's velocity feedback (see `c1_gamma`).
    pub c2_gamma: f64,
}

impl Default for FlockingConfig {
    fn default() -> Self {
        Self {
            d: None,
            r_ratio: 1.2,
            epsilon: 0.1,
            h_alpha: 0.2,
            h_beta: 0.9,
            a: 5.0,
            b: 5.0,
            d_beta_ratio: 0.6,
            c1_alpha: 3.0,
            c2_alpha: 2.0 * crate::base::math::sqrt(3.0),
            c1_beta: 30.0,
            c2_beta: 2.0 * crate::base::math::sqrt(30.0),
            c1_gamma: 2.0,
            c2_gamma: 1.0,
        }
    }
}

/// The rigidity law's gains, per kilogram: the law's force is the robot's
/// mass times −gain Σ (‖q_i − q_j‖² − d_ij²)(q_i − q_j) − damping (v_i − v_goal).
///
/// Near the shape an edge of length d is a spring of stiffness 2·gain·d²,
/// so what matters is gain·d². The defaults suit the thesis' d0 = 6 m and
/// still serve 2 m (Test 6): over wedges, lines, columns, circles, grids
/// and random slots of 4, 7 and 12 robots behind a leader at 1 m/s, each
/// robot moved up to a quarter of the spacing and the whole turned at
/// random, every pairwise distance within 1 % in a median 3.8 s (at
/// most 11 s) at 6 m and 4.0 s (at most 34 s) at 2 m. A higher gain at
/// 6 m saturates f_max and rings (gain 4, damping 2: one start never
/// settled); at 2 m a gain of 4 settles fastest (median 2.4 s).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RigidityConfig {
    /// Gain k of the distance error's gradient, N/(kg·m³).
    pub gain: f64,
    /// Damping c of the velocity relative to the leader's, 1/s (N·s/m per kg).
    pub damping: f64,
}

impl Default for RigidityConfig {
    fn default() -> Self {
        Self {
            gain: 2.0,
            damping: 5.0,
        }
    }
}

/// `[controller]`: the followers' control law and its parameters.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerConfig {
    /// Which law.
    pub kind: ControllerKind,
    /// Rigidity: the desired shape.
    pub shape: Shape,
    /// Rigidity: the spacing of a named shape in metres; absent: `potential.vehicle.d0`.
    pub spacing_m: Option<f64>,
    /// Script: the Rhai file, relative to the scenario file or absolute
    /// (read into `source` when the scenario is loaded).
    pub script: Option<String>,
    /// Script: the law's text itself (what the page and share links carry).
    pub source: Option<String>,
    /// Flocking's parameters.
    pub flocking: FlockingConfig,
    /// Rigidity's parameters.
    pub rigidity: RigidityConfig,
}

/// The safety filter between the controller and the motors.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[cfg_attr(
    feature = "clap",
    derive(clap::ValueEnum),
    value(rename_all = "lowercase")
)]
pub enum SafetyFilter {
    /// The controller's force goes to the motors as it is.
    #[default]
    None,
    /// Wang, Ames & Egerstedt (2017): barrier certificates, a QP per robot.
    Cbf,
    /// van den Berg et al. (2011): optimal reciprocal collision avoidance.
    Orca,
}

/// `[safety]`: the filter and its parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SafetyConfig {
    /// Which filter.
    pub filter: SafetyFilter,
    /// Clearance kept between bodies (and from obstacles), metres, beyond touching.
    pub margin_m: f64,
    /// ORCA's time horizon τ, seconds.
    pub tau_s: f64,
    /// ORCA: neighbours farther than this (metres between control points)
    /// are not considered — RVO2's `neighborDist`, without which a long
    /// horizon takes in hundreds of neighbours in a swarm.
    pub neighbor_dist_m: f64,
    /// ORCA: at most this many of the nearest neighbours are considered (RVO2's `maxNeighbors`).
    pub max_neighbors: u32,
    /// The barrier certificate's class-K gain γ (ḣ ≥ −γ h³). The default
    /// 0.1 is gentler than the paper's examples: at Formica's speeds and
    /// forces γ = 1 let the closest pair of a dense 12–16-robot antipodal
    /// ring dip to 0.27–0.51 m against a 0.55 m clearance, and γ = 0.1 kept
    /// every ring tried within 2 mm of it (the filter's tests).
    pub gamma: f64,
}

impl Default for SafetyConfig {
    fn default() -> Self {
        Self {
            filter: SafetyFilter::None,
            margin_m: 0.05,
            tau_s: 2.0,
            neighbor_dist_m: 3.0,
            max_neighbors: 10,
            gamma: 0.1,
        }
    }
}

/// `[comms]`: how a robot hears its neighbours. The default hears every
/// neighbour at once and never loses a message.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CommsConfig {
    /// Radio range in metres; absent: unlimited.
    pub range_m: Option<f64>,
    /// The long-run fraction of messages lost, in [0, 1].
    pub loss: f64,
    /// Mean length of a loss burst in steps (Gilbert–Elliott); absent: each
    /// message is lost independently.
    pub burst: Option<f64>,
    /// Steps between a message's sending and its hearing.
    pub latency_steps: u32,
}

impl CommsConfig {
    /// Whether this model differs from hearing everyone at once.
    #[must_use]
    pub fn is_ideal(&self) -> bool {
        self.range_m.is_none() && self.loss == 0.0 && self.latency_steps == 0
    }

    /// Checks every key against its domain.
    ///
    /// # Errors
    /// The first key out of its domain.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if let Some(r) = self.range_m {
            if !(r.is_finite() && r > 0.0) {
                return Err(ConfigError::outside("comms.range_m", r, domain::POSITIVE));
            }
        }
        if !(0.0..=1.0).contains(&self.loss) {
            return Err(ConfigError::outside(
                "comms.loss",
                self.loss,
                domain::CLOSED_UNIT,
            ));
        }
        if let Some(b) = self.burst {
            // A chain with loss p and mean burst b leaves the good state with
            // probability p / (b (1 − p)), which must be a probability.
            let p = self.loss;
            let least = if p < 1.0 { p / (1.0 - p) } else { 1.0 };
            if !(b.is_finite() && b >= 1.0 && b >= least) {
                return Err(ConfigError::new(
                    "comms.burst",
                    format!(
                        "must be a finite number of at least 1 step and at least \
                         loss / (1 − loss) = {least} for this loss, got {b}"
                    ),
                    format!(
                        "tem de ser um número finito de pelo menos 1 passo e pelo menos \
                         loss / (1 − loss) = {} para esta perda, mas é {}",
                        Lang::Pt.number(least),
                        Lang::Pt.number(b)
                    ),
                ));
            }
        }
        crate::base::limits::Limit::LatencySteps
            .check(u64::from(self.latency_steps))
            .map_err(|e| ConfigError::exceeded("comms.latency_steps", &e))?;
        Ok(())
    }
}

impl SafetyConfig {
    /// Checks every key against its domain.
    ///
    /// # Errors
    /// The first key out of its domain.
    pub fn validate(&self) -> Result<(), ConfigError> {
        config::non_negative("safety.margin_m", self.margin_m)?;
        if self.max_neighbors == 0 {
            return Err(config::at_least_one("safety.max_neighbors"));
        }
        for (key, v) in [
            ("safety.tau_s", self.tau_s),
            ("safety.gamma", self.gamma),
            ("safety.neighbor_dist_m", self.neighbor_dist_m),
        ] {
            config::positive(key, v)?;
        }
        Ok(())
    }
}

impl ControllerConfig {
    /// Checks every key against its domain (a script's text is checked when it is compiled).
    ///
    /// # Errors
    /// The first key out of its domain.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if let Some(s) = self.spacing_m {
            config::positive("controller.spacing_m", s)?;
        }
        if let Shape::Slots(slots) = &self.shape {
            for (k, [x, y]) in slots.iter().enumerate() {
                if !(x.is_finite() && y.is_finite()) {
                    return Err(slot_not_finite(k + 1, *x, *y));
                }
            }
        }
        let f = &self.flocking;
        if let Some(d) = f.d {
            config::positive("controller.flocking.d", d)?;
        }
        for (key, v) in [
            ("controller.flocking.epsilon", f.epsilon),
            ("controller.flocking.a", f.a),
            ("controller.flocking.b", f.b),
            ("controller.flocking.d_beta_ratio", f.d_beta_ratio),
        ] {
            config::positive(key, v)?;
        }
        if !(f.r_ratio.is_finite() && f.r_ratio > 1.0) {
            return Err(ConfigError::new(
                "controller.flocking.r_ratio",
                format!("must be above 1 (r > d), got {}", f.r_ratio),
                format!(
                    "tem de ser maior do que 1 (r > d), mas é {}",
                    Lang::Pt.number(f.r_ratio)
                ),
            ));
        }
        if f.a > f.b {
            return Err(ConfigError::new(
                "controller.flocking.a",
                format!("must be at most b = {}, got {}", f.b, f.a),
                format!(
                    "tem de ser no máximo b = {}, mas é {}",
                    Lang::Pt.number(f.b),
                    Lang::Pt.number(f.a)
                ),
            ));
        }
        for (key, h) in [
            ("controller.flocking.h_alpha", f.h_alpha),
            ("controller.flocking.h_beta", f.h_beta),
        ] {
            config::check(key, h, h > 0.0 && h < 1.0, domain::OPEN_UNIT)?;
        }
        for (key, v) in [
            ("controller.flocking.c1_alpha", f.c1_alpha),
            ("controller.flocking.c2_alpha", f.c2_alpha),
            ("controller.flocking.c1_beta", f.c1_beta),
            ("controller.flocking.c2_beta", f.c2_beta),
            ("controller.flocking.c1_gamma", f.c1_gamma),
            ("controller.flocking.c2_gamma", f.c2_gamma),
            ("controller.rigidity.gain", self.rigidity.gain),
            ("controller.rigidity.damping", self.rigidity.damping),
        ] {
            config::non_negative(key, v)?;
        }
        Ok(())
    }
}

/// The error on `controller.shape` that slot `k` (1-based) is not finite.
#[must_use]
pub fn slot_not_finite(k: usize, x: f64, y: f64) -> ConfigError {
    ConfigError::new(
        "controller.shape",
        format!("slot {k} is [{x}, {y}]: not finite"),
        format!(
            "a posição {k} é [{}; {}]: não é finita",
            Lang::Pt.number(x),
            Lang::Pt.number(y)
        ),
    )
}
