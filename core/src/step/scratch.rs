//! Per-step buffers: what one stage computes and a later one reads, kept
//! between steps so a step allocates nothing. After a step they hold that
//! step's sensor readings, repulsions, force terms and control forces, for
//! readouts and the inspector.

use alloc::vec::Vec;
use glam::DVec2;

use crate::model::sensors::Reading;
use crate::step::pairs::PairLanes;

/// Buffers of one step, indexed by robot (rays: robot × sensor).
#[derive(Clone, Debug, Default)]
pub struct Scratch {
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
    /// The pair kernel's lanes.
    pub lanes: PairLanes,
    /// The neighbour grid over this step's control points, rebuilt before
    /// the step to count the pairs its pass would examine (`Simulation::step`).
    pub census: crate::world::cells::CellList,
    /// The control points in `f32`, as the pair kernel sees them, for the census.
    pub census_x: Vec<f32>,
    /// The census' y.
    pub census_y: Vec<f32>,
    /// The pairs the last census counted (0 before one, and with all pairs).
    pub census_pairs: u64,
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
    /// Total force before the clamp, x.
    pub fx: Vec<f64>,
    /// Total force before the clamp, y.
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

impl Scratch {
    /// Sizes every buffer for `n` robots with `sensors` rays each.
    pub fn resize(&mut self, n: usize, sensors: usize) {
        for v in [
            &mut self.qx,
            &mut self.qy,
            &mut self.qvx,
            &mut self.qvy,
            &mut self.rep_x,
            &mut self.rep_y,
            &mut self.attr_x,
            &mut self.attr_y,
            &mut self.damp_x,
            &mut self.damp_y,
            &mut self.noise_x,
            &mut self.noise_y,
            &mut self.fx,
            &mut self.fy,
            &mut self.ux,
            &mut self.uy,
        ] {
            v.resize(n, 0.0);
        }
        self.ray_distance.resize(n * sensors, 0.0);
        self.ray_hit.resize(n * sensors, false);
    }
}
