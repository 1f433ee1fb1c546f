//! The parameters of a run ready for the step: the scenario's configuration
//! plus what is derived from it once — the formation's topology, the pair
//! kernel's `f32` parameters, the sensor rings — and never changed by a step.

use crate::config::Config;
use crate::error::BuildError;
use crate::formation::{self, Topology};
use crate::math;
use crate::pairs::{Backend, Neighbours, PairParams};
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
    /// The world's size, metres: its edge is a wall for the bodies.
    pub world_size: glam::DVec2,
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

/// Robot pairs the pair pass examines in a step with the robots where
/// `placements` stand: every pair for the all-pairs pass; for the grid, the
/// pairs within each cell of side `reach` and between neighbouring cells.
/// An estimate from the start — a formation that gathers later examines more.
#[must_use]
pub fn pairs_examined(
    placements: &[crate::bitmap::Placement],
    neighbours: Neighbours,
    reach: f64,
) -> u64 {
    let n = placements.len() as u64;
    let all = n * n.saturating_sub(1) / 2;
    if neighbours == Neighbours::AllPairs || !(reach.is_finite() && reach > 0.0) {
        return all;
    }
    let mut cells = alloc::collections::BTreeMap::<(i64, i64), u64>::new();
    for p in placements {
        #[expect(
            clippy::cast_possible_truncation,
            reason = "cell indices of a bounded world"
        )]
        let key = (
            math::floor(p.position.x / reach) as i64,
            math::floor(p.position.y / reach) as i64,
        );
        *cells.entry(key).or_default() += 1;
    }
    let mut pairs = 0u64;
    for (&(cx, cy), &k) in &cells {
        pairs = pairs.saturating_add(k * (k - 1) / 2);
        // Each neighbouring pair of cells once: the four ahead of this one.
        for (dx, dy) in [(1, 0), (-1, 1), (0, 1), (1, 1)] {
            if let Some(&m) = cells.get(&(cx + dx, cy + dy)) {
                pairs = pairs.saturating_add(k * m);
            }
        }
    }
    pairs.min(all)
}

impl Params {
    /// How far from a robot's centre its rays reach: body radius plus range.
    #[must_use]
    pub fn sensor_reach(&self) -> f64 {
        self.config.robot.radius + self.config.obstacles.sensor_range
    }

    /// The parameters of `config` for robots placed as `placements` in an arena of `arena` metres.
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
        let pair = PairParams::new(
            &topology,
            config.tracking.xi_max1,
            config.tracking.break_links,
            arena,
        );
        let t = &config.tracking;
        let sight_links = t.mode == crate::config::TrackingMode::V3 && t.break_links;
        let neighbours = if sight_links {
            // Version III's link sight looks at every pair (step::drops_unseen).
            Neighbours::AllPairs
        } else {
            pair.neighbours
        };
        let reach = f64::from(pair.rows[0].d1.max(pair.rows[1].d1));
        crate::limits::Limit::PairsPerStep
            .check(pairs_examined(placements, neighbours, reach))
            .map_err(BuildError::Limit)?;
        Ok(Self {
            pair,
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
            world_size: arena,
            ray_dirs: o
                .sensor_angles_deg
                .iter()
                .map(|a| math::unit(math::radians(*a)))
                .collect(),
            config: config.clone(),
        })
    }
}
