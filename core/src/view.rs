//! A read-only, renderer-ready view of one step: flat `f32`/`u32` arrays, one
//! per quantity (structure of arrays), filled in place so a host can keep one
//! and expose it without copying (a canvas, a PNG figure, a readout).
//!
//! Bodies are indexed as in [`crate::formation`]: 0 is the leader, `i + 1` robot `i`.

use alloc::vec::Vec;

use crate::body::Body;
use crate::formation::LEADER;
use crate::sim::Simulation;

/// What a body is, in [`View::body_kind`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum BodyKind {
    /// The operator's leader, with a body.
    Leader = 0,
    /// A holonomic robot.
    Holonomic = 1,
    /// A differential-drive robot.
    Differential = 2,
    /// The operator's leader, virtual.
    VirtualLeader = 3,
}

/// State of a link, in [`View::link_state`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum LinkState {
    /// Exerting force both ways.
    Active = 0,
    /// Dropped by one or both ends for lack of clearance.
    Broken = 1,
    /// Beyond d1: no force.
    OutOfRange = 2,
}

/// Everything a renderer needs for one step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct View {
    /// Simulated time, seconds.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Body radius, metres.
    pub radius: f32,
    /// Per body: centre x, y.
    pub center: Vec<f32>,
    /// Per body: control point x, y (the HP of a differential robot).
    pub control: Vec<f32>,
    /// Per body: heading, radians.
    pub heading: Vec<f32>,
    /// Per body: [`BodyKind`].
    pub body_kind: Vec<u32>,
    /// Per body: hierarchy group + 1, or 0 outside any group (and for the leader).
    pub group: Vec<u32>,
    /// Per body: obstacle repulsion x, y.
    pub repulsion: Vec<f32>,
    /// Per body: attraction point x, y (its own position for the leader).
    pub cap: Vec<f32>,
    /// Per body: 1 while following the track log.
    pub tracking: Vec<u32>,
    /// Per link: the two body indices.
    pub link_ends: Vec<u32>,
    /// Per link: [`crate::formation::LinkClass`].
    pub link_class: Vec<u32>,
    /// Per link: [`LinkState`].
    pub link_state: Vec<u32>,
    /// Sensors per body (every body has this many rays, or 0 for a virtual leader).
    pub rays_per_body: u32,
    /// Per ray: origin x, y, end x, y (end at the reading).
    pub ray_segment: Vec<f32>,
    /// Per ray: 1 if it saw an obstacle.
    pub ray_hit: Vec<u32>,
    /// Per ray: the reading, metres.
    pub ray_distance: Vec<f32>,
    /// Which body each ray block belongs to (leader rays absent when virtual).
    pub ray_body: Vec<u32>,
    /// Track log points x, y, newest first.
    pub track: Vec<f32>,
}

#[allow(clippy::cast_possible_truncation)]
fn push2(out: &mut Vec<f32>, v: glam::DVec2) {
    out.push(v.x as f32);
    out.push(v.y as f32);
}

impl View {
    /// Number of bodies (leader + robots).
    #[must_use]
    pub fn bodies(&self) -> usize {
        self.body_kind.len()
    }

    /// Refills this view from `sim`, reusing its allocations.
    #[allow(clippy::cast_possible_truncation)]
    pub fn fill(&mut self, sim: &Simulation) {
        self.time = sim.time();
        self.step = sim.step_count();
        self.radius = sim.config().robot.radius as f32;
        for v in [
            &mut self.center,
            &mut self.control,
            &mut self.heading,
            &mut self.repulsion,
            &mut self.cap,
            &mut self.ray_segment,
            &mut self.ray_distance,
            &mut self.track,
        ] {
            v.clear();
        }
        for v in [
            &mut self.body_kind,
            &mut self.group,
            &mut self.tracking,
            &mut self.link_ends,
            &mut self.link_class,
            &mut self.link_state,
            &mut self.ray_hit,
            &mut self.ray_body,
        ] {
            v.clear();
        }
        let leader = sim.leader();
        push2(&mut self.center, leader.position);
        push2(&mut self.control, leader.position);
        self.heading.push(0.0);
        self.body_kind.push(if sim.config().leader.is_virtual {
            BodyKind::VirtualLeader
        } else {
            BodyKind::Leader
        } as u32);
        self.group.push(0);
        push2(&mut self.repulsion, sim.leader_repulsion());
        push2(&mut self.cap, leader.position);
        self.tracking.push(0);
        for (i, r) in sim.robots().iter().enumerate() {
            push2(&mut self.center, r.body.center());
            push2(&mut self.control, r.body.control_point());
            self.heading.push(r.body.heading() as f32);
            self.body_kind.push(match r.body {
                Body::Holonomic { .. } => BodyKind::Holonomic,
                Body::Differential { .. } => BodyKind::Differential,
            } as u32);
            self.group.push(r.group.map_or(0, |g| u32::from(g) + 1));
            push2(&mut self.repulsion, r.repulsion);
            push2(&mut self.cap, sim.attraction_point(i));
            self.tracking.push(u32::from(r.is_tracking()));
        }
        let links = sim.links();
        for l in &links.leader {
            let a = sim.body_position(l.follower + 1);
            let b = sim.body_position(l.target);
            self.link_ends.push((l.follower + 1) as u32);
            self.link_ends.push(l.target as u32);
            self.link_class.push(l.class as u32);
            let in_range = (a - b).length() <= l.potential.d1;
            self.link_state.push(if in_range {
                LinkState::Active
            } else {
                LinkState::OutOfRange
            } as u32);
        }
        for (p, &(x, y)) in links.pairs.iter().zip(sim.broken()) {
            self.link_ends.push((p.i + 1) as u32);
            self.link_ends.push((p.j + 1) as u32);
            self.link_class.push(p.class as u32);
            let q = (sim.body_position(p.i + 1) - sim.body_position(p.j + 1)).length();
            let state = if q > p.potential.d1 {
                LinkState::OutOfRange
            } else if x || y {
                LinkState::Broken
            } else {
                LinkState::Active
            };
            self.link_state.push(state as u32);
        }
        self.rays_per_body = sim.config().obstacles.sensor_angles_deg.len() as u32;
        let mut rays = |body: usize, readings: &[crate::sensors::Reading]| {
            if readings.is_empty() {
                return;
            }
            self.ray_body.push(body as u32);
            for r in readings {
                push2(&mut self.ray_segment, r.origin);
                push2(&mut self.ray_segment, r.origin + r.dir * r.distance);
                self.ray_hit.push(u32::from(r.hit));
                self.ray_distance.push(r.distance as f32);
            }
        };
        rays(LEADER, sim.leader_readings());
        for (i, r) in sim.robots().iter().enumerate() {
            rays(i + 1, &r.readings);
        }
        for (_, p) in sim.track().samples() {
            push2(&mut self.track, p);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bitmap::{Placement, World};
    use crate::config::{Config, RobotKind};
    use crate::grid::ObstacleGrid;
    use glam::DVec2;

    fn sim() -> Simulation {
        let mut grid = ObstacleGrid::new(100, 100, 0.1);
        grid.set(50, 50, true);
        let robots = [
            (2.0, 2.0, RobotKind::Holonomic),
            (8.0, 2.0, RobotKind::Differential),
        ]
        .map(|(x, y, kind)| Placement {
            position: DVec2::new(x, y),
            kind,
            group: None,
            pixel: (0, 0),
        })
        .to_vec();
        let world = World {
            grid,
            leader: DVec2::new(5.0, 5.0),
            robots,
        };
        Simulation::new(&Config::default(), world).expect("valid")
    }

    #[test]
    fn view_holds_every_body_link_and_ray_in_flat_arrays() {
        let mut s = sim();
        s.run(10);
        let mut v = View::default();
        v.fill(&s);
        assert_eq!(v.bodies(), 3);
        assert_eq!(v.center.len(), 6);
        assert_eq!(
            v.body_kind,
            [
                BodyKind::Leader as u32,
                BodyKind::Holonomic as u32,
                BodyKind::Differential as u32
            ]
        );
        #[allow(clippy::cast_possible_truncation)]
        let leader = [s.leader().position.x as f32, s.leader().position.y as f32];
        assert_eq!(&v.center[..2], &leader);
        // The differential robot's control point is its HP, ahead of its centre.
        assert!((v.control[4] - v.center[4]).hypot(v.control[5] - v.center[5]) > 0.2);
        // Two leader links and one pair link, ends as body indices.
        assert_eq!(v.link_ends, [1, 0, 2, 0, 1, 2]);
        assert_eq!(v.link_class, [0, 0, 1]);
        // Eight rays for each of the three bodies.
        assert_eq!(v.rays_per_body, 8);
        assert_eq!(v.ray_body, [0, 1, 2]);
        assert_eq!(v.ray_segment.len(), 3 * 8 * 4);
        assert!(!v.track.is_empty());
        // Refilling reuses the arrays and gives the same sizes.
        s.step();
        v.fill(&s);
        assert_eq!(v.center.len(), 6);
        assert_eq!(v.step, 11);
    }
}
