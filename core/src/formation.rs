//! Who is linked to whom, with which potential: the flat formation of
//! chapter 2 (every robot to the leader and to every other robot) or the
//! two-level hierarchy of sec. 2.5 / Test 6.

use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;

use crate::bitmap::Placement;
use crate::config::Config;
use crate::potential::Potential;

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

/// A one-way link: robot `follower` is attracted to body `target`, which ignores it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeaderLink {
    /// Robot index.
    pub follower: usize,
    /// Body followed: the leader, or a group leader.
    pub target: BodyIndex,
    /// Parameters.
    pub potential: Potential,
    /// Class, for drawing.
    pub class: LinkClass,
}

/// A two-way link between robots `i < j`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairLink {
    /// First robot.
    pub i: usize,
    /// Second robot.
    pub j: usize,
    /// Parameters.
    pub potential: Potential,
    /// Class, for drawing.
    pub class: LinkClass,
}

/// Every link of a formation.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Links {
    /// One per robot: what it follows.
    pub leader: Vec<LeaderLink>,
    /// Robot–robot links.
    pub pairs: Vec<PairLink>,
}

fn all_pairs(members: &[usize], potential: Potential, class: LinkClass, out: &mut Vec<PairLink>) {
    for (a, &i) in members.iter().enumerate() {
        for &j in &members[a + 1..] {
            out.push(PairLink {
                i: i.min(j),
                j: i.max(j),
                potential,
                class,
            });
        }
    }
}

/// Builds the links of `robots` under `config`.
///
/// # Errors
/// A hierarchy group colour that no robot is painted in.
pub fn build(config: &Config, robots: &[Placement]) -> Result<Links, String> {
    let p = &config.potential;
    #[allow(clippy::cast_precision_loss)]
    let n = (robots.len() + 1) as f64;
    let scale = if p.normalize && n > 1.0 {
        1.0 / (n * (n - 1.0))
    } else {
        1.0
    };
    let vl = Potential::new(p.kind, p.leader, p.bump_a_fraction, scale);
    let vv = Potential::new(p.kind, p.vehicle, p.bump_a_fraction, scale);
    let mut links = Links::default();
    let Some(h) = &config.hierarchy else {
        for i in 0..robots.len() {
            links.leader.push(LeaderLink {
                follower: i,
                target: crate::formation::LEADER,
                potential: vl,
                class: LinkClass::VehicleLeader,
            });
        }
        let everyone: Vec<usize> = (0..robots.len()).collect();
        all_pairs(&everyone, vv, LinkClass::VehicleVehicle, &mut links.pairs);
        return Ok(links);
    };
    let gl = Potential::new(p.kind, h.leader, p.bump_a_fraction, scale);
    let gv = Potential::new(p.kind, h.vehicle, p.bump_a_fraction, scale);
    let mut group_leaders = Vec::new();
    let mut links_of_followers = Vec::new();
    for (g, colour) in h.groups.iter().enumerate() {
        let members: Vec<usize> = (0..robots.len())
            .filter(|&i| robots[i].group.map(usize::from) == Some(g))
            .collect();
        let Some((&head, rest)) = members.split_first() else {
            return Err(format!(
                "hierarchy group {colour} has no robot painted in its colour"
            ));
        };
        group_leaders.push(head);
        for &m in rest {
            links_of_followers.push(LeaderLink {
                follower: m,
                target: head + 1,
                potential: vl,
                class: LinkClass::VehicleLeader,
            });
        }
        all_pairs(rest, vv, LinkClass::VehicleVehicle, &mut links.pairs);
    }
    // Robots in no group form one more group, led by the operator's leader.
    let ungrouped: Vec<usize> = (0..robots.len())
        .filter(|&i| robots[i].group.is_none())
        .collect();
    for &m in &ungrouped {
        links_of_followers.push(LeaderLink {
            follower: m,
            target: LEADER,
            potential: vl,
            class: LinkClass::VehicleLeader,
        });
    }
    all_pairs(&ungrouped, vv, LinkClass::VehicleVehicle, &mut links.pairs);
    for &g in &group_leaders {
        links.leader.push(LeaderLink {
            follower: g,
            target: LEADER,
            potential: gl,
            class: LinkClass::GroupLeader,
        });
    }
    all_pairs(
        &group_leaders,
        gv,
        LinkClass::GroupVehicle,
        &mut links.pairs,
    );
    links.leader.extend(links_of_followers);
    links.leader.sort_by_key(|l| l.follower);
    Ok(links)
}
