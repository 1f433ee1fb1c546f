//! What the last step leaves for its readers — each robot's control point,
//! sensor readings, repulsion and force terms, and the leader's readings —
//! filled by the stages as they go and read by the inspector, the energy, the
//! view and the plots. The step's own temporaries live apart, in
//! [`crate::step::scratch`], where nothing outside the step reads them.
//!
//! Under the lean [`Account`] the readout keeps only what the step itself
//! hands from stage to stage; the terms only readers read stay empty, which
//! is most of a robot's memory in a swarm of a million.

use alloc::vec::Vec;
use glam::DVec2;

use crate::model::formation::BodyIndex;
use crate::model::sensors::Reading;

/// How much of each step the readout keeps. Either gives the same bits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Account {
    /// Every force term and every ray of every robot, for the inspector,
    /// the view and the plots.
    #[default]
    Full,
    /// Only what the step hands from stage to stage: the control points, the
    /// repulsion, the force and the control force (and the rays, while a
    /// control law or a safety filter reads them). For headless runs at
    /// scale: the inspector has nothing to show then.
    Lean,
}

/// Which of the readout's buffers that not every step needs are sized; the
/// others stay empty.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[expect(
    clippy::struct_excessive_bools,
    reason = "one independent yes or no per buffer, read where each is written"
)]
pub struct Kept {
    /// The one-way link's force and the dissipation (`attr_*`, `damp_*`).
    pub terms: bool,
    /// The random force (`noise_*`): with the full account, or while the
    /// forces are drawn (they are drawn into it before the robots' blocks).
    pub noise: bool,
    /// The control law's force (`law_*`): with the full account, while a
    /// law runs through the seam.
    pub law: bool,
    /// The safety filter's change (`safety_*`): with the full account,
    /// while a filter runs.
    pub safety: bool,
    /// The rays (`ray_distance`, `ray_hit`): with the full account, or while
    /// a control law or a safety filter reads them.
    pub rays: bool,
}

impl Kept {
    /// What `account` keeps of a step under these parameters.
    #[must_use]
    pub fn of(account: Account, p: &crate::step::params::Params) -> Self {
        let full = account == Account::Full;
        let law = !p.controller.is_kernel();
        let filter = p.config.safety.filter != crate::base::controls::SafetyFilter::None;
        let [lo, hi] = p.config.noise.force;
        Self {
            terms: full,
            noise: full || lo != 0.0 || hi != 0.0,
            law: full && law,
            safety: full && filter,
            rays: full || law || filter,
        }
    }
}

/// The last step's account, indexed by robot (rays: robot × sensor). A
/// buffer that [`Kept`] leaves out is empty.
#[derive(Clone, Debug, Default)]
pub struct Readout {
    /// Which optional buffers are sized.
    pub kept: Kept,
    /// Control point (the HP of a differential robot), x.
    pub qx: Vec<f64>,
    /// Control point, y.
    pub qy: Vec<f64>,
    /// Control point velocity, x.
    pub qvx: Vec<f64>,
    /// Control point velocity, y.
    pub qvy: Vec<f64>,
    /// Per ray: the reading in metres (the range when nothing was seen).
    pub ray_distance: Vec<f64>,
    /// Per ray: whether an obstacle was seen.
    pub ray_hit: Vec<bool>,
    /// Obstacle repulsion F_rep, x.
    pub rep_x: Vec<f64>,
    /// Obstacle repulsion F_rep, y.
    pub rep_y: Vec<f64>,
    /// The one-way link's force (to the leader, its attraction point or the group leader), x.
    pub attr_x: Vec<f64>,
    /// The one-way link's force, y.
    pub attr_y: Vec<f64>,
    /// Dissipation −κ q̇, x.
    pub damp_x: Vec<f64>,
    /// Dissipation, y.
    pub damp_y: Vec<f64>,
    /// Random force, x.
    pub noise_x: Vec<f64>,
    /// Random force, y.
    pub noise_y: Vec<f64>,
    /// The control law's force, when it runs through the seam (every law
    /// but the thesis' kernel path), x.
    pub law_x: Vec<f64>,
    /// The law's force, y.
    pub law_y: Vec<f64>,
    /// What the safety filter changed of the force (filtered − nominal), x.
    pub safety_x: Vec<f64>,
    /// The safety filter's change, y.
    pub safety_y: Vec<f64>,
    /// Who heard whom (empty when nobody listens).
    pub hearing: crate::step::comms::Hearing,
    /// Total force before the safety filter and the clamp, x.
    pub fx: Vec<f64>,
    /// Total force before the safety filter and the clamp, y.
    pub fy: Vec<f64>,
    /// Control force u after the clamp, x.
    pub ux: Vec<f64>,
    /// Control force u after the clamp, y.
    pub uy: Vec<f64>,
    /// The leader's readings (empty for a virtual leader).
    pub leader_readings: Vec<Reading>,
    /// The leader's repulsion.
    pub leader_repulsion: DVec2,
}

/// `v` holding `len` entries (new ones `fill`), or no memory at all when `len` is 0.
fn size<T: Clone>(v: &mut Vec<T>, len: usize, fill: T) {
    if len == 0 {
        *v = Vec::new();
    } else {
        v.resize(len, fill);
        v.shrink_to_fit();
    }
}

impl Readout {
    /// Sizes every buffer `kept` keeps for `n` robots with `sensors` rays
    /// each, and frees the others.
    pub fn resize(&mut self, n: usize, sensors: usize, kept: Kept) {
        self.kept = kept;
        let only = |keep: bool| if keep { n } else { 0 };
        for (v, len) in [
            (&mut self.qx, n),
            (&mut self.qy, n),
            (&mut self.qvx, n),
            (&mut self.qvy, n),
            (&mut self.rep_x, n),
            (&mut self.rep_y, n),
            (&mut self.fx, n),
            (&mut self.fy, n),
            (&mut self.ux, n),
            (&mut self.uy, n),
            (&mut self.attr_x, only(kept.terms)),
            (&mut self.attr_y, only(kept.terms)),
            (&mut self.damp_x, only(kept.terms)),
            (&mut self.damp_y, only(kept.terms)),
            (&mut self.noise_x, only(kept.noise)),
            (&mut self.noise_y, only(kept.noise)),
            (&mut self.law_x, only(kept.law)),
            (&mut self.law_y, only(kept.law)),
            (&mut self.safety_x, only(kept.safety)),
            (&mut self.safety_y, only(kept.safety)),
        ] {
            size(v, len, 0.0);
        }
        let rays = if kept.rays { n * sensors } else { 0 };
        size(&mut self.ray_distance, rays, 0.0);
        size(&mut self.ray_hit, rays, false);
    }
}

/// One robot's pair links in the last step (see `Simulation::pair_links`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PairLinks {
    /// Each link that pulled or pushed: the other body and its force on the robot.
    pub kept: Vec<(BodyIndex, DVec2)>,
    /// Links within range the robot dropped for lack of clearance.
    pub dropped: usize,
}
