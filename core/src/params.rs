//! The parameters of a run ready for the step: the scenario's configuration
//! plus what is derived from it once — the formation's topology, the pair
//! kernel's `f32` parameters, the sensor rings — and never changed by a step.

use crate::config::Config;
use crate::error::BuildError;
use crate::formation::{self, Topology};
use crate::math;
use crate::pairs::{Backend, PairParams};
use crate::sensors::SensorRing;

/// Read-only during a step.
#[derive(Clone, Debug)]
pub struct Params {
    /// The scenario's parameters.
    pub config: Config,
    /// Who is linked to whom.
    pub topology: Topology,
    /// The pair kernel's parameters.
    pub pair: PairParams,
    /// Which code runs the pair pass.
    pub backend: Backend,
    /// Whether the sensor pass may use every core (only with the `parallel`
    /// feature; the bits are the same either way).
    pub parallel: bool,
    /// The followers' sensors and repulsion.
    pub robot_ring: SensorRing,
    /// The leader's sensors and repulsion.
    pub leader_ring: SensorRing,
    /// Holonomic-point offset L = α R of differential robots.
    pub hp_l: f64,
    /// Unit ray directions at heading 0 (every holonomic robot), one per bearing:
    /// `math::unit(bearing)`, the same bits the step would compute.
    pub ray_dirs: alloc::vec::Vec<glam::DVec2>,
}

fn ring(angles: &[f64], range: f64, eta: f64, d_l: f64) -> SensorRing {
    SensorRing {
        bearings: angles.iter().map(|a| math::radians(*a)).collect(),
        range,
        eta,
        d_l,
    }
}

impl Params {
    /// How far from a robot's centre its rays reach: body radius plus range.
    #[must_use]
    pub fn sensor_reach(&self) -> f64 {
        self.config.robot.radius + self.config.obstacles.sensor_range
    }

    /// The parameters of `config` for robots placed as `placements` in an arena of `arena` metres.in an arena of `arena` metres.
    ///
    /// # Errors
    /// An invalid parameter, or hierarchy groups the robots do not fill.
    pub fn new(
        config: &Config,
        placements: &[crate::bitmap::Placement],
        arena: glam::DVec2,
    ) -> Result<Self, BuildError> {
        config.validate().map_err(BuildError::Config)?;
        let topology = formation::build(config, placements).map_err(BuildError::Formation)?;
        let o = &config.obstacles;
        Ok(Self {
            pair: PairParams::new(
                &topology,
                config.tracking.xi_max1,
                config.tracking.break_links,
                arena,
            ),
            topology,
            backend: Backend::Auto,
            parallel: false,
            robot_ring: ring(&o.sensor_angles_deg, o.sensor_range, o.eta, o.d_l),
            leader_ring: ring(
                &o.sensor_angles_deg,
                o.sensor_range,
                config.leader.eta,
                config.leader.d_l,
            ),
            hp_l: config.robot.hp_alpha * config.robot.radius,
            ray_dirs: o
                .sensor_angles_deg
                .iter()
                .map(|a| math::unit(math::radians(*a)))
                .collect(),
            config: config.clone(),
        })
    }
}
