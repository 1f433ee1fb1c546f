//! The leader: a holonomic vehicle whose velocity follows a command — a drag,
//! a key, a gamepad axis, or a scripted waypoint path — plus its own obstacle
//! repulsion unless it is virtual (sec. 2.3, 4.3).

use alloc::vec::Vec;
use glam::DVec2;

use crate::base::math;

/// Distance in metres at which a waypoint counts as reached.
pub const WAYPOINT_TOLERANCE: f64 = 0.3;

/// What drives the leader.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Leader {
    /// Position, metres.
    pub position: DVec2,
    /// Velocity, m/s.
    pub velocity: DVec2,
    /// Current drive.
    pub drive: Drive,
    /// The waypoint of the scripted route it was heading for when another
    /// drive replaced the route: where [`Leader::resume_route`] takes it back to.
    pub route_next: usize,
}

impl Leader {
    /// A leader at rest at `position`.
    #[must_use]
    pub fn new(position: DVec2, drive: Drive) -> Self {
        Self {
            position,
            velocity: DVec2::ZERO,
            drive,
            route_next: 0,
        }
    }

    /// Replaces the drive; leaving a route remembers the waypoint it was
    /// heading for.
    pub fn set_drive(&mut self, drive: Drive) {
        if let Drive::Path { next, .. } = self.drive {
            self.route_next = next;
        }
        self.drive = drive;
    }

    /// Back on the route `path` (a scenario's `[leader] path`), heading for
    /// the waypoint it left it at — the first for a leader never on it, the
    /// last when the route has fewer waypoints now. An empty path holds.
    pub fn resume_route(&mut self, path: &[[f64; 2]]) {
        let mut drive = Drive::scripted(path);
        if let Drive::Path { next, waypoints } = &mut drive {
            *next = self.route_next.min(waypoints.len().saturating_sub(1));
        }
        self.set_drive(drive);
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

    fn path(points: &[[f64; 2]], next: usize, at: DVec2) -> Leader {
        let mut l = Leader::new(at, Drive::scripted(points));
        if let Drive::Path { next: n, .. } = &mut l.drive {
            *n = next;
        }
        l
    }

    #[test]
    fn a_path_heads_for_its_next_waypoint_at_cruise_speed_and_arrives_on_the_last() {
        assert_eq!(Drive::scripted(&[]), Drive::Hold);
        let mut hold = Leader::new(DVec2::ONE, Drive::Hold);
        assert_eq!(hold.command(3.0), DVec2::ZERO);
        assert!(!hold.path_done(), "only a path finishes");
        // Far from an inner waypoint: full speed towards it.
        let mut l = path(&[[4.0, 0.0], [4.0, 9.0]], 0, DVec2::ZERO);
        assert_eq!(l.command(2.0), DVec2::new(2.0, 0.0));
        // Within the tolerance of an inner waypoint: on to the next one, still at full speed
        // (the slowing is for the last leg only, even 0.5 m from an inner waypoint).
        let mut l = path(
            &[[4.0, 0.0], [4.0, 0.5], [4.0, 9.0]],
            0,
            DVec2::new(3.8, 0.0),
        );
        let v = l.command(2.0);
        assert_eq!(
            l.drive,
            Drive::Path {
                waypoints: alloc::vec![
                    DVec2::new(4.0, 0.0),
                    DVec2::new(4.0, 0.5),
                    DVec2::new(4.0, 9.0)
                ],
                next: 1
            }
        );
        assert!((v.length() - 2.0).abs() < 1e-12, "{v}");
        // On the last leg, 1.5 m away at 2 m/s: slowed to 1.5 m/s.
        let mut last = path(&[[4.0, 0.0], [4.0, 9.0]], 1, DVec2::new(4.0, 7.5));
        assert_eq!(last.command(2.0), DVec2::new(0.0, 1.5));
        assert!(!last.path_done(), "1.5 m short");
        // Exactly on the last waypoint: no command, and done.
        let mut on = path(&[[4.0, 0.0], [4.0, 9.0]], 1, DVec2::new(4.0, 9.0));
        assert_eq!(on.command(2.0), DVec2::ZERO);
        assert!(on.path_done());
        // Near the last waypoint but with an inner one still to visit: not done.
        let early = path(
            &[[4.0, 9.0], [0.0, 0.0], [4.0, 9.0]],
            0,
            DVec2::new(4.0, 9.1),
        );
        assert!(!early.path_done());
        // Exactly the tolerance away (0.3 m from a waypoint on y = 0, so the
        // distance is the constant itself) is not there yet.
        let gone = path(&[[1.0, 0.0]], 0, DVec2::new(1.0, WAYPOINT_TOLERANCE));
        assert!(
            !gone.path_done(),
            "at exactly the tolerance is not there yet"
        );
        let mut inner = path(
            &[[1.0, 0.0], [9.0, 0.0]],
            0,
            DVec2::new(1.0, WAYPOINT_TOLERANCE),
        );
        let v = inner.command(2.0);
        assert!(
            matches!(inner.drive, Drive::Path { next: 0, .. }) && v.x == 0.0,
            "still heading for the inner waypoint: {v}"
        );
        // A drive whose next waypoint is past the last one holds.
        let mut past = path(&[[1.0, 0.0]], 1, DVec2::ZERO);
        assert_eq!(past.command(2.0), DVec2::ZERO);
    }

    /// u = response (v_cmd − v) + F_rep, clamped to f_max; velocity first, then position.
    #[test]
    fn a_step_follows_the_command_through_the_response_plus_repulsion() {
        let mut l = Leader::new(DVec2::new(1.0, 1.0), Drive::Hold);
        l.velocity = DVec2::new(0.5, 0.0);
        l.advance(DVec2::new(1.5, 0.0), DVec2::new(0.0, 2.0), 4.0, 100.0, 0.25);
        // u = 4 (1, 0) + (0, 2) = (4, 2): v = (0.5 + 1, 0.5), x += v dt.
        assert_eq!(l.velocity, DVec2::new(1.5, 0.5));
        assert_eq!(l.position, DVec2::new(1.375, 1.125));
        // Clamped: u = (30, 40) has length 50; at f_max = 5 it is (3, 4).
        let mut c = Leader::new(DVec2::ZERO, Drive::Hold);
        c.advance(DVec2::new(3.0, 4.0), DVec2::ZERO, 10.0, 5.0, 1.0);
        assert_eq!(c.velocity, DVec2::new(3.0, 4.0));
    }
}
