//! The leader: a holonomic vehicle whose velocity follows a command — a drag,
//! a key, a gamepad axis, or a scripted waypoint path — plus its own obstacle
//! repulsion unless it is virtual (sec. 2.3, 4.3).

use alloc::vec::Vec;
use glam::DVec2;

use crate::math;

/// Distance in metres at which a waypoint counts as reached.
pub const WAYPOINT_TOLERANCE: f64 = 0.3;

/// What drives the leader.
#[derive(Clone, Debug, PartialEq)]
pub enum Drive {
    /// Stand still (velocity command zero).
    Hold,
    /// Follow this velocity command, m/s (clamped to the leader's speed).
    Velocity(DVec2),
    /// Visit these waypoints in order at the cruise speed, then hold at the last.
    Path {
        /// Waypoints in metres.
        waypoints: Vec<DVec2>,
        /// Index of the next one.
        next: usize,
    },
}

impl Drive {
    /// The drive of a scenario's `[leader] path`: hold without waypoints.
    #[must_use]
    pub fn scripted(path: &[[f64; 2]]) -> Self {
        if path.is_empty() {
            Self::Hold
        } else {
            Self::Path {
                waypoints: path.iter().map(|w| DVec2::new(w[0], w[1])).collect(),
                next: 0,
            }
        }
    }
}

/// The leader's state.
#[derive(Clone, Debug, PartialEq)]
pub struct Leader {
    /// Position, metres.
    pub position: DVec2,
    /// Velocity, m/s.
    pub velocity: DVec2,
    /// Current drive.
    pub drive: Drive,
}

impl Leader {
    /// A leader at rest at `position`.
    #[must_use]
    pub fn new(position: DVec2, drive: Drive) -> Self {
        Self {
            position,
            velocity: DVec2::ZERO,
            drive,
        }
    }

    /// The velocity the drive asks for now, at most `speed`. Advances past reached waypoints.
    pub fn command(&mut self, speed: f64) -> DVec2 {
        match &mut self.drive {
            Drive::Hold => DVec2::ZERO,
            Drive::Velocity(v) => math::clamp_length(*v, speed),
            Drive::Path { waypoints, next } => {
                while *next < waypoints.len()
                    && math::length(waypoints[*next] - self.position) < WAYPOINT_TOLERANCE
                {
                    if *next + 1 == waypoints.len() {
                        break;
                    }
                    *next += 1;
                }
                let Some(target) = waypoints.get(*next) else {
                    return DVec2::ZERO;
                };
                let to = *target - self.position;
                let d = math::length(to);
                if d == 0.0 {
                    return DVec2::ZERO;
                }
                // Arrive: slow down over the last metres of the final leg only.
                let last = *next + 1 == waypoints.len();
                let v = if last { speed.min(d) } else { speed };
                to * (v / d)
            }
        }
    }

    /// Whether a path drive has reached its last waypoint (a non-path drive never finishes).
    #[must_use]
    pub fn path_done(&self) -> bool {
        match &self.drive {
            Drive::Path { waypoints, next } => waypoints.last().is_none_or(|w| {
                *next + 1 >= waypoints.len()
                    && math::length(*w - self.position) < WAYPOINT_TOLERANCE
            }),
            _ => false,
        }
    }

    /// One semi-implicit Euler step: u = response (v_cmd − v) + F_rep, |u| ≤ `f_max`.
    pub fn advance(&mut self, v_cmd: DVec2, repulsion: DVec2, response: f64, f_max: f64, dt: f64) {
        let u = math::clamp_length(response * (v_cmd - self.velocity) + repulsion, f_max);
        self.velocity += u * dt;
        self.position += self.velocity * dt;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_visits_waypoints_and_stops_at_the_last() {
        let waypoints = alloc::vec![DVec2::new(5.0, 0.0), DVec2::new(5.0, 5.0)];
        let mut l = Leader::new(DVec2::ZERO, Drive::Path { waypoints, next: 0 });
        let mut passed_first = false;
        for _ in 0..3000 {
            let v = l.command(1.0);
            l.advance(v, DVec2::ZERO, 4.0, 40.0, 0.01);
            passed_first |= (l.position - DVec2::new(5.0, 0.0)).length() < 0.35;
        }
        assert!(passed_first);
        assert!(
            (l.position - DVec2::new(5.0, 5.0)).length() < 0.05,
            "{}",
            l.position
        );
        assert!(l.path_done());
        assert!(l.velocity.length() < 0.05);
    }

    #[test]
    fn velocity_command_is_followed_and_clamped() {
        let mut l = Leader::new(DVec2::ZERO, Drive::Velocity(DVec2::new(10.0, 0.0)));
        for _ in 0..500 {
            let v = l.command(2.0);
            l.advance(v, DVec2::ZERO, 4.0, 40.0, 0.01);
        }
        assert!((l.velocity.x - 2.0).abs() < 1e-3 && l.velocity.y.abs() < 1e-12);
    }
}
