//! Trails for drawing: each body's recent path, a point every few
//! centimetres, bounded in memory (a swarm keeps only the leader's).

use alloc::vec::Vec;

use crate::step::sim::Simulation;

/// Points kept per trail before the oldest half is dropped.
pub const TRAIL_CAP: usize = 4000;
/// Bodies up to which every body keeps a trail (beyond, the leader alone):
/// trails cost memory per body and a swarm's would cover the world.
pub const TRAIL_BODIES: usize = 500;
/// A new trail point every this many metres.
pub const TRAIL_SPACING: f32 = 0.1;

/// Every body's recent path, leader first.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trails {
    paths: Vec<Vec<[f32; 2]>>,
}

impl Trails {
    /// Forgets every trail.
    pub fn clear(&mut self) {
        self.paths.clear();
    }

    /// The paths, leader first, each oldest point first.
    #[must_use]
    pub fn paths(&self) -> &[Vec<[f32; 2]>] {
        &self.paths
    }

    /// Adds the bodies' current centres (leader first) where they moved far enough.
    #[expect(clippy::cast_possible_truncation, reason = "trails are drawn in f32")]
    pub fn record(&mut self, sim: &Simulation) {
        let bodies = sim.robot_count() + 1;
        let kept = if bodies > TRAIL_BODIES { 1 } else { bodies };
        let r = &sim.state().robots;
        let leader = sim.leader().position;
        let centres = core::iter::once([leader.x as f32, leader.y as f32])
            .chain((0..r.len()).map(|i| [r.x[i] as f32, r.y[i] as f32]))
            .take(kept);
        self.paths.resize_with(kept, Vec::new);
        for (path, p) in self.paths.iter_mut().zip(centres) {
            let far = path.last().is_none_or(|q| {
                crate::base::math::hypotf(p[0] - q[0], p[1] - q[1]) >= TRAIL_SPACING
            });
            if far {
                if path.len() >= TRAIL_CAP {
                    path.drain(..TRAIL_CAP / 2);
                }
                path.push(p);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::config::Config;
    use crate::world::bitmap::World;
    use crate::world::grid::ObstacleGrid;
    use glam::DVec2;

    fn sim(robots: usize) -> Simulation {
        let robots = crate::world::fixtures::lattice(robots, 40, 0.6, DVec2::new(1.0, 1.0));
        let world = World {
            grid: ObstacleGrid::new(400, 400, 0.1),
            leader: DVec2::new(30.0, 30.0),
            robots,
        };
        Simulation::new(&Config::default(), world).expect("valid")
    }

    #[test]
    fn a_trail_gets_a_point_each_time_its_body_has_moved_the_spacing() {
        let mut s = sim(2);
        let mut t = Trails::default();
        t.record(&s);
        t.record(&s);
        assert_eq!(
            t.paths().iter().map(Vec::len).collect::<Vec<_>>(),
            [1, 1, 1],
            "one point each, not two"
        );
        assert_eq!(t.paths()[0][0], [30.0, 30.0], "the leader's first");
        s.set_leader_velocity(DVec2::new(2.0, 0.0));
        for _ in 0..300 {
            s.step();
            t.record(&s);
        }
        let leader = &t.paths()[0];
        assert!(leader.len() > 5, "{} points", leader.len());
        for w in leader.windows(2) {
            assert!(
                crate::base::math::hypotf(w[1][0] - w[0][0], w[1][1] - w[0][1]) >= TRAIL_SPACING
            );
        }
        t.clear();
        assert!(t.paths().is_empty());
    }

    #[test]
    #[expect(clippy::cast_precision_loss, reason = "a few thousand points")]
    fn a_full_trail_drops_its_older_half_and_a_swarm_keeps_the_leaders_only() {
        let s = sim(1);
        let mut t = Trails::default();
        t.record(&s);
        t.paths[0] = (0..TRAIL_CAP).map(|i| [0.0, 0.1 * i as f32]).collect();
        t.record(&s);
        let leader = &t.paths()[0];
        assert_eq!(leader.len(), TRAIL_CAP / 2 + 1);
        assert_eq!(
            leader[0],
            [0.0, 0.1 * (TRAIL_CAP / 2) as f32],
            "the newer half kept"
        );
        assert_eq!(leader.last(), Some(&[30.0, 30.0]));
        let mut swarm = Trails::default();
        swarm.record(&sim(TRAIL_BODIES));
        assert_eq!(
            swarm.paths().len(),
            1,
            "{} bodies: the leader's trail only",
            TRAIL_BODIES + 1
        );
        let mut just = Trails::default();
        just.record(&sim(TRAIL_BODIES - 1));
        assert_eq!(just.paths().len(), TRAIL_BODIES);
    }
}
