//! Trails for drawing: each body's recent path, a point every few
//! centimetres, bounded in memory (a swarm keeps only the leader's).

use alloc::vec::Vec;

use crate::sim::Simulation;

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
            let far = path
                .last()
                .is_none_or(|q| libm::hypotf(p[0] - q[0], p[1] - q[1]) >= TRAIL_SPACING);
            if far {
                if path.len() >= TRAIL_CAP {
                    path.drain(..TRAIL_CAP / 2);
                }
                path.push(p);
            }
        }
    }
}
