//! The inspector's account of one robot: every force term of its last step
//! (its one-way link, each vehicle link, obstacle repulsion, dissipation,
//! noise, the total and the clamped control force), its sensor readings, its
//! attraction point, and the clearance cone of eq. 3.5 with the directions
//! the cone was asked about — what a teacher points at to say *why* a robot
//! moves as it does.

use alloc::vec::Vec;
use glam::DVec2;

use crate::base::math;
use crate::model::formation::{BodyIndex, LinkClass};
use crate::model::sensors::Reading;
use crate::model::tracklog::has_clearance;
use crate::step::sim::Simulation;

/// One vehicle link's pull on the inspected robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkForce {
    /// The other end (a body index: robot `j` is `j + 1`).
    pub other: BodyIndex,
    /// The force on the inspected robot, newtons.
    pub force: DVec2,
}

/// The clearance test of eq. 3.5 as the robot applied it: the cone around
/// its repulsion direction F̂_rep of half-angle arccos ξ_max. A point is
/// "clear" when the direction to it lies inside the cone — whatever lies on
/// the way, which is how the thesis' Fig. 5.17 goes wrong.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clearance {
    /// Unit direction of the repulsion F̂_rep (the cone's axis).
    pub axis: DVec2,
    /// The threshold ξ_max1 the leader and the link searches use.
    pub xi_max: f64,
    /// Half-angle of the cone, radians (arccos ξ_max).
    pub half_angle: f64,
    /// Unit direction from the robot to the leader.
    pub to_leader: DVec2,
    /// Whether the leader counts as clear.
    pub leader_clear: bool,
}

/// Everything the inspector shows of one robot.
#[derive(Clone, Debug, PartialEq)]
pub struct Inspection {
    /// The robot's index.
    pub robot: usize,
    /// Its body centre now.
    pub center: DVec2,
    /// Its control point now (the HP of a differential robot).
    pub control: DVec2,
    /// Its control point's speed, m/s.
    pub speed: f64,
    /// Distance from its control point to the leader, metres.
    pub leader_distance: f64,
    /// Where its one-way link pulls it (the leader, a track-log point, or its group leader).
    pub attraction_point: DVec2,
    /// Whether it follows the track log rather than the leader itself.
    pub tracking: bool,
    /// Class of its one-way link.
    pub link_class: LinkClass,
    /// Force of the one-way link.
    pub attraction: DVec2,
    /// Each vehicle link that pulled it, strongest first.
    pub links: Vec<LinkForce>,
    /// Vehicle links it dropped for lack of clearance (sec. 3.3.2).
    pub dropped_links: usize,
    /// Sum of the vehicle links.
    pub links_total: DVec2,
    /// Obstacle repulsion F_rep (eq. 3.3).
    pub repulsion: DVec2,
    /// Dissipation −κ q̇.
    pub dissipation: DVec2,
    /// Random force.
    pub noise: DVec2,
    /// The total before the clamp.
    pub total: DVec2,
    /// The control force u after the clamp to f_max.
    pub clamped: DVec2,
    /// f_max.
    pub f_max: f64,
    /// Its sensor readings.
    pub readings: Vec<Reading>,
    /// The clearance cone, when it felt repulsion (without, eq. 3.5 calls every direction clear).
    pub clearance: Option<Clearance>,
}

/// The most vehicle links an inspection lists one by one (the sum counts them all).
pub const MAX_LISTED_LINKS: usize = 64;

impl Simulation {
    /// The inspector's account of robot `i`'s last step, or `None` when there
    /// is no such robot or the lean account keeps no terms. Before the first
    /// step every force is zero.
    #[must_use]
    pub fn inspect(&self, i: usize) -> Option<Inspection> {
        if i >= self.robot_count() || !self.readout().kept.terms {
            return None;
        }
        let s = self.readout();
        let p = self.params();
        let robot = self.robot(i);
        let v2 = |x: &[f64], y: &[f64]| DVec2::new(x[i], y[i]);
        let pair = self.pair_links(i);
        let mut links: Vec<LinkForce> = pair
            .kept
            .iter()
            .map(|&(other, force)| LinkForce { other, force })
            .collect();
        let links_total = links.iter().fold(DVec2::ZERO, |sum, l| sum + l.force);
        let dropped_links = pair.dropped;
        links.sort_by(|a, b| b.force.length().total_cmp(&a.force.length()));
        links.truncate(MAX_LISTED_LINKS);
        let control = robot.body.control_point();
        let leader = self.leader().position;
        let repulsion = robot.repulsion;
        let rep_len = math::length(repulsion);
        let xi_max = p.config.tracking.xi_max1;
        let clearance = (rep_len > 0.0 && rep_len.is_finite()).then(|| {
            let (_, to_leader) = crate::step::stages::direction(leader, control);
            Clearance {
                axis: repulsion / rep_len,
                xi_max,
                half_angle: crate::base::math::acos(xi_max.clamp(-1.0, 1.0)),
                to_leader,
                leader_clear: has_clearance(control, repulsion, leader, xi_max),
            }
        });
        Some(Inspection {
            robot: i,
            center: robot.body.center(),
            control,
            speed: math::length(robot.body.control_velocity()),
            leader_distance: math::length(leader - control),
            attraction_point: self.attraction_point(i),
            tracking: robot.is_tracking(),
            link_class: self.topology().leader_class[i],
            attraction: v2(&s.attr_x, &s.attr_y),
            links,
            dropped_links,
            links_total,
            repulsion,
            dissipation: v2(&s.damp_x, &s.damp_y),
            noise: v2(&s.noise_x, &s.noise_y),
            total: v2(&s.fx, &s.fy),
            clamped: v2(&s.ux, &s.uy),
            f_max: p.config.robot.f_max,
            readings: self.readings(i).collect(),
            clearance,
        })
    }

    /// The robot whose body is nearest world point `p`, if one is within
    /// `reach` metres of its edge; of robots equally near, the first.
    #[must_use]
    pub fn robot_at(&self, p: DVec2, reach: f64) -> Option<usize> {
        let r = self.config().robot.radius;
        let st = &self.state().robots;
        let mut best: Option<(usize, f64)> = None;
        for i in 0..st.len() {
            let d = math::length(DVec2::new(st.x[i], st.y[i]) - p);
            if d <= r + reach && best.is_none_or(|(_, b)| d < b) {
                best = Some((i, d));
            }
        }
        best.map(|(i, _)| i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::config::{Config, RobotKind};
    use crate::world::bitmap::{Placement, World};
    use crate::world::grid::ObstacleGrid;

    /// A holonomic robot at (x, y), in `group` if any.
    fn at(x: f64, y: f64, group: Option<u8>) -> Placement {
        crate::world::fixtures::robot(x, y, RobotKind::Holonomic, group)
    }

    /// A world 20 m wide and `rows` pixels (of 0.1 m) tall with a wall at
    /// x ∈ [12, 13) m from top to bottom, and the leader at (8, 5).
    fn walled(rows: u32, robots: Vec<Placement>) -> World {
        let mut grid = ObstacleGrid::new(200, rows, 0.1);
        for row in 0..rows {
            for col in 120..130 {
                grid.set(col, row, true);
            }
        }
        World {
            grid,
            leader: DVec2::new(8.0, 5.0),
            robots,
        }
    }

    /// Five robots near a wall, noise on, link breaking on.
    fn sim() -> Simulation {
        let robots = [(11.2, 5.0), (6.0, 3.0), (6.0, 7.0), (4.0, 5.0), (10.0, 8.0)];
        let world = walled(100, robots.iter().map(|&(x, y)| at(x, y, None)).collect());
        let mut c = Config::default();
        c.noise.force = [-0.5, 0.5];
        c.tracking.break_links = true;
        Simulation::new(&c, world).expect("valid")
    }

    #[test]
    fn the_terms_add_up_to_the_force_the_step_used() {
        let mut s = sim();
        s.run(30);
        for i in 0..s.robot_count() {
            let ins = s.inspect(i).expect("a robot");
            let sum =
                ins.attraction + ins.links_total + ins.repulsion + ins.dissipation + ins.noise;
            let err = (sum - ins.total).length();
            // The kernel and the inspector's plain arithmetic differ by f32 rounding.
            assert!(
                err <= 1e-4 * ins.total.length().max(1.0),
                "robot {i}: {sum} vs {}",
                ins.total
            );
            assert!(ins.clamped.length() <= ins.f_max * (1.0 + 1e-12));
            assert!(ins.noise.length() > 0.0, "noise is on");
            assert_eq!(
                ins.readings.len(),
                s.config().obstacles.sensor_angles_deg.len()
            );
        }
        // The robot by the wall feels it, and its cone points away from it (−x).
        let wall = s.inspect(0).expect("robot 0");
        assert!(wall.repulsion.length() > 0.0);
        let cone = wall.clearance.expect("repulsion felt");
        assert!(cone.axis.x < -0.5, "axis {}", cone.axis);
        assert!((crate::base::math::cos(cone.half_angle) - cone.xi_max).abs() < 1e-12);
        // A robot in the open feels no repulsion and has no cone.
        let open = s.inspect(3).expect("robot 3");
        assert_eq!(open.repulsion, DVec2::ZERO);
        assert!(open.clearance.is_none());
        assert!(s.inspect(5).is_none());
    }

    /// A wall at x ∈ [12, 13) m with robots 0 and 5 behind it (at 13.8 m and
    /// 14.4 m, the leader at 8 m), robot 1 in front (3.35 m from robot 0:
    /// beyond √(2 d1), within d1); vehicle links hold 2 m apart and reach 5 m.
    fn behind_the_wall() -> Simulation {
        let robots = [
            (13.8, 5.0),
            (10.6, 4.0),
            (5.0, 3.0),
            (5.0, 7.0),
            (3.0, 5.0),
            (14.4, 11.0),
        ];
        let world = walled(200, robots.iter().map(|&(x, y)| at(x, y, None)).collect());
        let mut c = Config::default();
        c.tracking.break_links = true;
        c.potential.vehicle.d0 = 2.0;
        c.potential.vehicle.d1 = 5.0;
        Simulation::new(&c, world).expect("valid")
    }

    #[test]
    fn the_cone_judges_the_leader_and_the_links_in_reach() {
        let mut s = behind_the_wall();
        s.run(5);
        let behind = s.inspect(0).expect("robot 0");
        let cone = behind.clearance.expect("the wall pushes it");
        assert!(
            cone.axis.x > 0.9,
            "pushed away from the wall: {}",
            cone.axis
        );
        assert!((cone.axis.length() - 1.0).abs() < 1e-12, "a unit axis");
        assert!(
            (cone.to_leader - DVec2::NEG_X).length() < 1e-3,
            "{}",
            cone.to_leader
        );
        assert!(!cone.leader_clear, "the leader lies against the push");
        // Its one link in reach (robot 1, 3.35 m off, across the wall) is
        // dropped; the other four are beyond d1 and not counted (robot 5
        // is 0.6 m off in x but 6 m in y).
        assert_eq!((behind.links.len(), behind.dropped_links), (0, 1));
        let front = s.inspect(1).expect("robot 1");
        let cone = front.clearance.expect("the wall pushes it too");
        assert!(cone.axis.x < -0.9 && cone.leader_clear);
        // Robot 2 feels no wall: it keeps both links in reach (robots 3 and 4,
        // 4 m and 2.8 m off), listed strongest first, and drops none.
        let open = s.inspect(2).expect("robot 2");
        assert!(open.clearance.is_none());
        let mut others: Vec<usize> = open.links.iter().map(|l| l.other).collect();
        others.sort_unstable();
        assert_eq!((others, open.dropped_links), (alloc::vec![4, 5], 0));
        let strengths: Vec<f64> = open.links.iter().map(|l| l.force.length()).collect();
        assert!(strengths[0] > strengths[1], "{strengths:?}");
        let sum: DVec2 = open.links.iter().map(|l| l.force).sum();
        assert_eq!(open.links_total, sum);
        // The state it reports is the robot's own.
        for i in 0..s.robot_count() {
            let (ins, robot) = (s.inspect(i).expect("a robot"), s.robot(i));
            assert_eq!((ins.robot, ins.center), (i, robot.body.center()));
            assert_eq!(ins.control, robot.body.control_point());
            assert_eq!(ins.speed, robot.body.control_velocity().length());
            assert_eq!(ins.attraction_point, s.attraction_point(i));
            assert_eq!(ins.tracking, robot.is_tracking());
        }
    }

    /// Two groups under a hierarchy: group 0 led by robot 0 behind the wall,
    /// group 1 by robot 2 in front of it, 7.8 m apart — beyond the groups'
    /// own links (5 m) but within the group leaders' (100 m).
    #[test]
    fn group_leaders_judge_their_links_by_their_own_range_and_ignore_other_sets() {
        let robots = [(13.8, 5.0, 0), (14.6, 8.0, 0), (6.0, 5.0, 1), (5.0, 8.0, 1)];
        let world = walled(
            100,
            robots.iter().map(|&(x, y, g)| at(x, y, Some(g))).collect(),
        );
        let mut c = Config::default();
        c.tracking.break_links = true;
        c.potential.vehicle.d0 = 2.0;
        c.potential.vehicle.d1 = 5.0;
        c.hierarchy = Some(crate::base::config::HierarchyConfig {
            groups: alloc::vec!["#0000ff".into(), "#ffff00".into()],
            ..crate::base::config::HierarchyConfig::default()
        });
        let mut s = Simulation::new(&c, world).expect("valid");
        s.run(5);
        let head = s.inspect(0).expect("robot 0");
        assert_eq!(head.link_class, LinkClass::GroupLeader);
        assert!(head.clearance.is_some_and(|c| c.axis.x > 0.9));
        // Its link to the other group's leader, across the wall, is dropped;
        // its own group's robot 3.1 m off is in another pair set: no link.
        assert_eq!((head.links.len(), head.dropped_links), (0, 1));
        let other = s.inspect(2).expect("robot 2");
        assert_eq!((other.links.len(), other.dropped_links), (1, 0));
        assert_eq!(other.links[0].other, 1, "the other group's leader");
    }

    #[test]
    fn past_sixty_four_links_the_strongest_are_listed_and_the_sum_has_them_all() {
        #[expect(clippy::cast_precision_loss, reason = "a few robots")]
        let robots = (0..MAX_LISTED_LINKS + 6)
            .map(|i| {
                at(
                    2.0 + 0.7 * (i % 10) as f64,
                    2.0 + 0.7 * (i / 10) as f64,
                    None,
                )
            })
            .collect();
        let world = World {
            grid: ObstacleGrid::new(200, 200, 0.1),
            leader: DVec2::new(15.0, 15.0),
            robots,
        };
        let mut s = Simulation::new(&Config::default(), world).expect("valid");
        s.run(3);
        let ins = s.inspect(0).expect("robot 0");
        assert_eq!(ins.links.len(), MAX_LISTED_LINKS);
        let listed: DVec2 = ins.links.iter().map(|l| l.force).sum();
        let sum = ins.attraction + ins.links_total + ins.repulsion + ins.dissipation + ins.noise;
        assert!((sum - ins.total).length() <= 1e-4 * ins.total.length().max(1.0));
        assert!(
            (ins.links_total - listed).length() > 1e-6,
            "the sum counts the unlisted"
        );
        assert!(ins
            .links
            .windows(2)
            .all(|w| w[0].force.length() >= w[1].force.length()));
    }

    #[test]
    fn a_click_picks_the_nearest_robot_within_reach_of_its_edge() {
        let s = behind_the_wall();
        let r = s.config().robot.radius;
        // Robots 2 and 3 sit at (5, 3) and (5, 7): from (5, 4.5) robot 2 is
        // nearer, and both are within reach.
        assert_eq!(s.robot_at(DVec2::new(5.0, 4.5), 3.0), Some(2));
        assert_eq!(s.robot_at(DVec2::new(5.0, 5.5), 3.0), Some(3));
        assert_eq!(
            s.robot_at(DVec2::new(5.0, 5.0), 3.0),
            Some(2),
            "a tie: the first"
        );
        // Reach is measured from the body's edge.
        assert_eq!(s.robot_at(DVec2::new(5.0, 3.0 - r - 0.5), 0.5), Some(2));
        assert_eq!(s.robot_at(DVec2::new(5.0, 3.0 - r - 0.51), 0.5), None);
    }

    #[test]
    fn before_the_first_step_every_force_is_zero_and_clicks_find_robots() {
        let s = sim();
        let ins = s.inspect(1).expect("robot 1");
        assert!(ins.links.is_empty());
        assert_eq!(ins.total, DVec2::ZERO);
        assert!((ins.leader_distance - DVec2::new(2.0, 2.0).length()).abs() < 1e-9);
        assert_eq!(s.robot_at(DVec2::new(6.1, 3.1), 0.1), Some(1));
        assert_eq!(s.robot_at(DVec2::new(1.0, 1.0), 0.1), None);
    }
}
