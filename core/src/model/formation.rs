//! Who is linked to whom, with which potential — the flat formation of
//! chapter 2 (every robot to the leader and to every other robot) or the
//! two-level hierarchy of sec. 2.5 / Test 6 — held in O(N) memory.
//!
//! No pair list is stored. Every robot has one one-way link (to the leader or
//! to its group's leader) and belongs to one *pair set*; two robots are linked
//! both ways exactly when they are in the same pair set, and the set says
//! which potential the pair uses. So a pair's link follows from the two
//! robots' groups, and the pair kernel decides it lane by lane.

use alloc::vec::Vec;

use crate::base::config::Config;
use crate::base::error::FormationError;
use crate::model::potential::Potential;
use crate::world::bitmap::Placement;

/// Index of a body: 0 is the operator's leader, `i + 1` is robot `i`.
pub type BodyIndex = usize;

/// The operator's leader.
pub const LEADER: BodyIndex = 0;

/// Which table a link takes its parameters from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum LinkClass {
    /// Vehicle–leader, level 1.
    VehicleLeader = 0,
    /// Vehicle–vehicle, level 1.
    VehicleVehicle = 1,
    /// Group leader to the operator's leader, level 2.
    GroupLeader = 2,
    /// Group leader to group leader, level 2.
    GroupVehicle = 3,
}

/// The pair set of robots in no hierarchy group (and of every robot without a hierarchy).
pub const UNGROUPED_SET: u8 = 254;
/// The pair set of the group leaders, linked to each other at level 2.
pub const GROUP_LEADERS_SET: u8 = 255;

/// The links of a formation, one entry per robot.
#[derive(Clone, Debug, PartialEq)]
pub struct Topology {
    /// Per robot: the body its one-way link follows (the leader or a group leader).
    pub target: Vec<BodyIndex>,
    /// Per robot: the class of that one-way link.
    pub leader_class: Vec<LinkClass>,
    /// Per robot: its pair set — a group index, [`UNGROUPED_SET`] or [`GROUP_LEADERS_SET`].
    pub pair_set: Vec<u8>,
    /// The potential of each [`LinkClass`], indexed by `class as usize`.
    pub potentials: [Potential; 4],
}

impl Topology {
    /// Number of robots.
    #[must_use]
    pub fn len(&self) -> usize {
        self.target.len()
    }

    /// Whether there is no robot.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.target.is_empty()
    }

    /// The class of the pair link of a pair set.
    #[must_use]
    pub fn pair_class(set: u8) -> LinkClass {
        if set == GROUP_LEADERS_SET {
            LinkClass::GroupVehicle
        } else {
            LinkClass::VehicleVehicle
        }
    }

    /// The class of the two-way link between robots `i` and `j`, if they are linked.
    #[must_use]
    pub fn pair(&self, i: usize, j: usize) -> Option<LinkClass> {
        let set = self.pair_set[i];
        (i != j && set == self.pair_set[j]).then(|| Self::pair_class(set))
    }

    /// The potential of a class.
    #[must_use]
    pub fn potential(&self, class: LinkClass) -> Potential {
        self.potentials[class as usize]
    }
}

/// Builds the links of `robots` under `config`.
///
/// # Errors
/// A hierarchy group colour that no robot is painted in.
pub fn build(config: &Config, robots: &[Placement]) -> Result<Topology, FormationError> {
    let p = &config.potential;
    #[expect(
        clippy::cast_precision_loss,
        reason = "robot counts are far below 2^52"
    )]
    let n = (robots.len() + 1) as f64;
    let scale = if p.normalize && n > 1.0 {
        1.0 / (n * (n - 1.0))
    } else {
        1.0
    };
    let vl = Potential::new(p.kind, p.leader, p.bump_a_fraction, scale);
    let vv = Potential::new(p.kind, p.vehicle, p.bump_a_fraction, scale);
    let (gl, gv) = config.hierarchy.as_ref().map_or((vl, vv), |h| {
        (
            Potential::new(p.kind, h.leader, p.bump_a_fraction, scale),
            Potential::new(p.kind, h.vehicle, p.bump_a_fraction, scale),
        )
    });
    let mut t = Topology {
        target: alloc::vec![LEADER; robots.len()],
        leader_class: alloc::vec![LinkClass::VehicleLeader; robots.len()],
        pair_set: alloc::vec![UNGROUPED_SET; robots.len()],
        potentials: [vl, vv, gl, gv],
    };
    let Some(h) = &config.hierarchy else {
        return Ok(t);
    };
    // A group's topmost robot (scan order) leads it: it joins the group
    // leaders' set and follows the operator; the rest follow it and form
    // their group's set. Robots in no group follow the operator directly.
    for (g, colour) in h.groups.iter().enumerate() {
        let mut members =
            (0..robots.len()).filter(|&i| robots[i].group.map(usize::from) == Some(g));
        let Some(head) = members.next() else {
            return Err(FormationError::EmptyGroup {
                colour: colour.clone(),
            });
        };
        t.pair_set[head] = GROUP_LEADERS_SET;
        t.leader_class[head] = LinkClass::GroupLeader;
        for m in members {
            t.target[m] = head + 1;
            #[expect(
                clippy::cast_possible_truncation,
                reason = "at most 32 groups (validated)"
            )]
            let set = g as u8;
            t.pair_set[m] = set;
        }
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::config::{HierarchyConfig, LinkParams, PotentialKind, RobotKind};
    use alloc::string::ToString;

    fn robots(groups: &[Option<u8>]) -> Vec<Placement> {
        groups
            .iter()
            .enumerate()
            .map(|(i, &group)| {
                #[expect(clippy::cast_precision_loss, reason = "a few robots")]
                crate::world::fixtures::robot(i as f64, 0.0, RobotKind::Holonomic, group)
            })
            .collect()
    }

    fn link(xi: f64, d0: f64, d1: f64) -> LinkParams {
        LinkParams { xi, d0, d1 }
    }

    #[test]
    fn a_flat_formation_links_every_robot_to_the_leader_and_to_each_other() {
        let mut config = Config::default();
        config.potential.kind = PotentialKind::Spring;
        config.potential.leader = link(2.0, 1.0, 5.0);
        config.potential.vehicle = link(3.0, 1.5, 6.0);
        let t = build(&config, &robots(&[None, None, None])).expect("flat");
        assert_eq!((t.len(), t.is_empty()), (3, false));
        assert_eq!(t.target, [LEADER; 3]);
        assert_eq!(t.leader_class, [LinkClass::VehicleLeader; 3]);
        assert_eq!(t.pair(0, 2), Some(LinkClass::VehicleVehicle));
        assert_eq!(t.pair(1, 1), None, "no robot is linked to itself");
        let vl = Potential::new(PotentialKind::Spring, link(2.0, 1.0, 5.0), None, 1.0);
        let vv = Potential::new(PotentialKind::Spring, link(3.0, 1.5, 6.0), None, 1.0);
        assert_eq!(
            t.potentials,
            [vl, vv, vl, vv],
            "without a hierarchy level 2 is level 1"
        );
        assert_eq!(t.potential(LinkClass::VehicleVehicle), vv);
        assert!(build(&config, &[]).expect("no robots").is_empty());
    }

    #[test]
    fn normalising_scales_xi_by_one_over_n_times_n_minus_one_counting_the_leader() {
        let mut config = Config::default();
        config.potential.normalize = true;
        config.potential.leader = link(24.0, 1.0, 5.0);
        let t = build(&config, &robots(&[None, None, None])).expect("flat");
        // N = 4 bodies: ξ / 12.
        assert_eq!(t.potential(LinkClass::VehicleLeader).xi, 2.0);
        let alone = build(&config, &[]).expect("the leader alone");
        assert_eq!(alone.potentials[0].xi, 24.0, "no pairs, nothing to scale");
    }

    #[test]
    fn a_hierarchy_makes_each_groups_first_robot_its_head() {
        let mut config = Config::default();
        config.hierarchy = Some(HierarchyConfig {
            groups: alloc::vec!["#ff8000".to_string(), "#0080ff".to_string()],
            leader: link(0.5, 12.0, 100.0),
            vehicle: link(0.7, 13.0, 90.0),
        });
        // Robots: 0 in no group, 1 and 3 in group 1, 2 and 4 in group 0.
        let t = build(
            &config,
            &robots(&[None, Some(1), Some(0), Some(1), Some(0)]),
        )
        .expect("two groups");
        assert_eq!(t.target, [LEADER, LEADER, LEADER, 2, 3]);
        assert_eq!(
            t.leader_class,
            [
                LinkClass::VehicleLeader,
                LinkClass::GroupLeader,
                LinkClass::GroupLeader,
                LinkClass::VehicleLeader,
                LinkClass::VehicleLeader
            ]
        );
        assert_eq!(
            t.pair_set,
            [UNGROUPED_SET, GROUP_LEADERS_SET, GROUP_LEADERS_SET, 1, 0]
        );
        assert_eq!(
            t.pair(1, 2),
            Some(LinkClass::GroupVehicle),
            "the heads, at level 2"
        );
        assert_eq!(t.pair(3, 4), None, "members of two groups");
        assert_eq!(t.pair(0, 3), None, "an ungrouped robot and a member");
        let level2 = Potential::new(PotentialKind::Log, link(0.7, 13.0, 90.0), None, 1.0);
        assert_eq!(t.potential(LinkClass::GroupVehicle), level2);
        assert_eq!(t.potential(LinkClass::GroupLeader).d0, 12.0);
        let mut one_empty = config.clone();
        if let Some(h) = &mut one_empty.hierarchy {
            h.groups.push("#123456".to_string());
        }
        assert_eq!(
            build(&one_empty, &robots(&[Some(0), Some(1)])),
            Err(FormationError::EmptyGroup {
                colour: "#123456".to_string()
            })
        );
    }
}
