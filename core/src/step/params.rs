//! The parameters of a run ready for the step: the scenario's configuration
//! plus what is derived from it once — the formation's topology, the pair
//! kernel's `f32` parameters, the sensor rings — and never changed by a step.

use crate::base::config::Config;
use crate::base::controls::SafetyFilter;
use crate::base::error::BuildError;
use crate::base::math;
use crate::model::formation::{self, Topology};
use crate::model::sensors::SensorRing;
use crate::step::pairs::{Neighbours, PairParams};

/// Read-only during a step.
#[derive(Clone, Debug)]
pub struct Params {
    /// The scenario's parameters.
    pub config: Config,
    /// Who is linked to whom.
    pub topology: Topology,
    /// The pair kernel's parameters.
    pub pair: PairParams,
    /// The followers' sensors and repulsion.
    pub robot_ring: SensorRing,
    /// The leader's sensors and repulsion.
    pub leader_ring: SensorRing,
    /// Holonomic-point offset L = α R of differential robots.
    pub hp_l: f64,
    /// The world's size, metres: its edge is a wall for the bodies.
    pub world_size: glam::DVec2,
    /// The followers' control law.
    pub controller: crate::step::control::Controller,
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

/// The most grid cells one line-of-sight cast between two linked robots
/// crosses: the pair is within `reach` metres, so at most √2·reach /
/// `meters_per_pixel` cells apart along both axes together (plus the two
/// end cells), and never more than the arena's width plus height in cells.
#[must_use]
#[expect(
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss,
    reason = "clamped to the arena's cells, at most 2 × MAX_SIDE + 2"
)]
pub fn sight_cells_per_cast(reach: f64, meters_per_pixel: f64, arena: glam::DVec2) -> u64 {
    let across = (arena.x + arena.y) / meters_per_pixel + 2.0;
    let span = core::f64::consts::SQRT_2 * reach / meters_per_pixel + 2.0;
    let cells = if span.is_finite() {
        span.min(across)
    } else {
        across
    };
    math::ceil(cells.max(0.0)) as u64
}

/// Robot pairs the pair pass examines in a step with the robots where
/// `placements` stand: every pair for the all-pairs pass; for the grid, the
/// pairs within each cell of side `reach` and between neighbouring cells.
/// An estimate from the start — a formation that gathers later examines more.
#[must_use]
pub fn pairs_examined(
    placements: &[crate::world::bitmap::Placement],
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
    /// Whether anyone listens to the communication model this step: a law
    /// through the seam (but the host's, which knows every robot), or a
    /// safety filter.
    #[must_use]
    pub fn listens(&self) -> bool {
        let law_listens = !(self.controller.is_kernel() || self.controller.is_external());
        law_listens || self.config.safety.filter != SafetyFilter::None
    }

    /// How far away a neighbour matters to whoever listens, metres, while
    /// no control point moves faster than `speed` m/s.
    #[must_use]
    pub fn listen_reach(&self, speed: f64) -> f64 {
        self.controller.reach().max(self.safety_reach(speed))
    }

    /// How far away a neighbour can still constrain the safety filter,
    /// metres (0 without one), while no control point moves faster than
    /// `speed` m/s (at most v_max): the filters' conditions depend on the
    /// velocities the robots have, so a slow swarm need hear only its near
    /// neighbours even under ORCA's long horizon.
    #[must_use]
    pub fn safety_reach(&self, speed: f64) -> f64 {
        let rc = &self.config.robot;
        let fp = crate::model::safety::FilterParams::new(&self.config.safety, self.config.dt);
        // The radius about the control point that holds any body: a
        // differential robot's HP sits L ahead of its centre.
        let radius = rc.radius + self.hp_l;
        let speed = if speed.is_finite() {
            speed.min(rc.v_max)
        } else {
            rc.v_max
        };
        let sc = &self.config.safety;
        let reach = crate::model::safety::reach(sc.filter, &fp, radius, speed, rc.f_max / rc.mass);
        if sc.filter == SafetyFilter::Orca {
            reach.min(sc.neighbor_dist_m)
        } else {
            reach
        }
    }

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
        placements: &[crate::world::bitmap::Placement],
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
        let sight_links = t.mode == crate::base::config::TrackingMode::V3 && t.break_links;
        let neighbours = if sight_links {
            // Version III's link sight looks at every pair (step::drops_unseen).
            Neighbours::AllPairs
        } else {
            pair.neighbours
        };
        let reach = f64::from(pair.rows[0].d1.max(pair.rows[1].d1));
        if sight_links {
            let n = placements.len() as u64;
            let cells = sight_cells_per_cast(reach, config.meters_per_pixel, arena);
            crate::base::limits::Limit::SightCells
                .check((n * n.saturating_sub(1) / 2).saturating_mul(cells))
                .map_err(|e| {
                    BuildError::Config(crate::base::config::ConfigError::new(
                        "tracking.break_links",
                        alloc::format!(
                            "with tracking.mode = \"v3\" every linked pair's line of sight is \
                             cast each step, up to {cells} cells each: {n} robots make {e}; \
                             turn link breaking off, shorten d1 or use another mode for a swarm"
                        ),
                        alloc::format!(
                            "com tracking.mode = \"v3\" a linha de vista de cada par ligado é \
                             traçada a cada passo, até {cells} células cada: {n} robôs fazem {}; \
                             desligue a quebra de ligações, encurte d1 ou use outro modo para um enxame",
                            crate::base::lang::Explain::explain(&e, crate::base::lang::Lang::Pt)
                        ),
                    ))
                })?;
        }
        crate::base::limits::Limit::PairsPerStep
            .check(pairs_examined(placements, neighbours, reach))
            .map_err(BuildError::Limit)?;
        let controller =
            crate::step::control::Controller::new(config, &topology).map_err(BuildError::Config)?;
        Ok(Self {
            pair,
            controller,
            topology,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::bitmap::Placement;
    use glam::DVec2;

    fn placed(points: &[DVec2]) -> alloc::vec::Vec<Placement> {
        points
            .iter()
            .map(|&p| crate::world::fixtures::holonomic(p))
            .collect()
    }

    /// The pairs the neighbour grid examines: those whose cells of side
    /// `reach` touch (the same cell or one of its eight neighbours), by
    /// brute force.
    #[test]
    fn pairs_examined_counts_the_pairs_of_touching_cells() {
        let mut rng = crate::base::rng::Rng::new(2);
        let points: alloc::vec::Vec<DVec2> = (0..300)
            .map(|_| DVec2::new(rng.uniform(-20.0, 60.0), rng.uniform(0.0, 40.0)))
            .collect();
        let robots = placed(&points);
        for reach in [1.5, 4.0, 25.0] {
            let cell = |p: DVec2| ((p.x / reach).floor(), (p.y / reach).floor());
            let mut want = 0u64;
            for a in 0..points.len() {
                for b in a + 1..points.len() {
                    let (ca, cb) = (cell(points[a]), cell(points[b]));
                    if (ca.0 - cb.0).abs() <= 1.0 && (ca.1 - cb.1).abs() <= 1.0 {
                        want += 1;
                    }
                }
            }
            assert_eq!(
                pairs_examined(&robots, Neighbours::Grid, reach),
                want,
                "reach {reach}"
            );
        }
        let all = 300 * 299 / 2;
        assert_eq!(pairs_examined(&robots, Neighbours::AllPairs, 1.5), all);
        assert_eq!(
            pairs_examined(&robots, Neighbours::Grid, f64::INFINITY),
            all
        );
        assert_eq!(pairs_examined(&robots, Neighbours::Grid, 0.0), all);
        assert_eq!(
            pairs_examined(&robots, Neighbours::Grid, 1e6),
            all,
            "one cell"
        );
        assert_eq!(pairs_examined(&[], Neighbours::Grid, 1.0), 0);
    }

    #[test]
    fn the_step_parameters_come_from_the_scenario() {
        let mut config = Config::default();
        config.robot.radius = 0.4;
        config.robot.hp_alpha = 0.5;
        config.obstacles.sensor_range = 3.0;
        config.obstacles.sensor_angles_deg = alloc::vec![0.0, 90.0];
        config.obstacles.eta = 7.0;
        config.obstacles.d_l = 1.5;
        config.leader.eta = 11.0;
        config.leader.d_l = 2.5;
        let p =
            Params::new(&config, &placed(&[DVec2::ONE]), DVec2::new(30.0, 20.0)).expect("valid");
        assert_eq!(p.sensor_reach(), 3.4);
        assert_eq!(p.hp_l, 0.2);
        assert_eq!(p.world_size, DVec2::new(30.0, 20.0));
        assert_eq!(
            (p.robot_ring.eta, p.robot_ring.d_l, p.robot_ring.range),
            (7.0, 1.5, 3.0)
        );
        assert_eq!(
            (p.leader_ring.eta, p.leader_ring.d_l, p.leader_ring.range),
            (11.0, 2.5, 3.0)
        );
        assert_eq!(p.robot_ring.bearings, [0.0, core::f64::consts::FRAC_PI_2]);
        assert_eq!(p.ray_dirs[0], DVec2::X);
        assert!((p.ray_dirs[1] - DVec2::Y).length() < 1e-15);
        config.robot.mass = 0.0;
        assert!(matches!(
            Params::new(&config, &[], DVec2::ONE),
            Err(BuildError::Config(e)) if e.key == "robot.mass"
        ));
    }

    /// A cast between robots within reach crosses at most √2·reach/mpp + 2
    /// cells, and no more than the arena's width plus height plus 2.
    #[test]
    fn a_sight_cast_crosses_at_most_the_reach_or_the_arena() {
        let arena = DVec2::new(20.0, 10.0);
        // √2 · 10 / 0.1 + 2 = 143.42…: 144 cells.
        assert_eq!(sight_cells_per_cast(10.0, 0.1, arena), 144);
        // A reach past the arena: (200 + 100) + 2 cells.
        assert_eq!(sight_cells_per_cast(1000.0, 0.1, arena), 302);
        assert_eq!(sight_cells_per_cast(f64::INFINITY, 0.1, arena), 302);
    }
}
