//! A read-only, renderer-ready view of one step: flat `f32`/`u32` arrays, one
//! per quantity (structure of arrays), filled in place so a host can keep one
//! and expose it without copying (a canvas, a PNG figure, a readout).
//!
//! Bodies are indexed as in [`crate::model::formation`]: 0 is the leader, `i + 1` robot `i`.

use alloc::vec::Vec;

use crate::model::body::Body;
use crate::model::formation::{LinkClass, LEADER};
use crate::step::sim::Simulation;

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
    /// Per link: [`crate::model::formation::LinkClass`].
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

/// Which links a view lists.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LinkSelection {
    /// Every link while the formation has at most [`ALL_LINKS_UP_TO`] robots;
    /// beyond, the pair links between near neighbours (closer than
    /// [`NEAR_LINK_FACTOR`] × d0) up to [`NEAR_LINKS_UP_TO`] robots, and the
    /// one-way links up to [`ONE_WAY_LINKS_UP_TO`]: all N² lines would paint the
    /// formation solid and say nothing.
    #[default]
    Auto,
    /// Every one-way link and every pair link (O(N²) pairs).
    All,
    /// Only the one-way links (robot to leader or group leader).
    OneWay,
    /// No link.
    None,
}

/// The formation size up to which [`LinkSelection::Auto`] lists every pair
/// link: beyond it the lines cover the world and the listing costs O(N²).
pub const ALL_LINKS_UP_TO: usize = 100;
/// Up to this many robots [`LinkSelection::Auto`] lists the one-way links.
pub const ONE_WAY_LINKS_UP_TO: usize = 300;
/// Up to this many robots [`LinkSelection::Auto`] lists near-neighbour pair links.
pub const NEAR_LINKS_UP_TO: usize = 5000;
/// A pair link counts as near below this many times its d0.
pub const NEAR_LINK_FACTOR: f64 = 1.25;

/// What a view holds besides the bodies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ViewOptions {
    /// Which links.
    pub links: LinkSelection,
    /// Whether to list every sensor ray.
    pub rays: bool,
}

impl Default for ViewOptions {
    fn default() -> Self {
        Self {
            links: LinkSelection::Auto,
            rays: true,
        }
    }
}

/// The state of the pair link between robots `i` and `j`, `q` metres apart.
fn pair_state(sim: &Simulation, i: usize, j: usize, class: LinkClass, q: f64) -> LinkState {
    if q > sim.topology().potential(class).d1 {
        LinkState::OutOfRange
    } else if sim.drops_link(i, j) || sim.drops_link(j, i) {
        LinkState::Broken
    } else {
        LinkState::Active
    }
}

#[expect(
    clippy::cast_possible_truncation,
    reason = "the view is f32 for renderers"
)]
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

    /// Refills this view from `sim` with the default options, reusing its allocations.
    pub fn fill(&mut self, sim: &Simulation) {
        self.fill_with(sim, ViewOptions::default());
    }

    /// Refills this view from `sim`, reusing its allocations.
    #[expect(
        clippy::cast_possible_truncation,
        reason = "the view is f32 and u32 for renderers"
    )]
    pub fn fill_with(&mut self, sim: &Simulation, options: ViewOptions) {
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
        for (i, r) in sim.robots().enumerate() {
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
        self.fill_links(sim, options.links);
        self.rays_per_body = sim.config().obstacles.sensor_angles_deg.len() as u32;
        if options.rays {
            self.fill_rays(sim);
        }
        for (_, p) in sim.track().samples() {
            push2(&mut self.track, p);
        }
    }

    #[expect(
        clippy::cast_possible_truncation,
        reason = "body indices fit u32 (MAX_ROBOTS)"
    )]
    fn fill_links(&mut self, sim: &Simulation, selection: LinkSelection) {
        let n = sim.robot_count();
        let (one_way, pairs, near_only) = match selection {
            LinkSelection::Auto if n <= ALL_LINKS_UP_TO => (true, true, false),
            LinkSelection::Auto => (n <= ONE_WAY_LINKS_UP_TO, n <= NEAR_LINKS_UP_TO, true),
            LinkSelection::All => (true, true, false),
            LinkSelection::OneWay => (true, false, false),
            LinkSelection::None => (false, false, false),
        };
        let t = sim.topology();
        if one_way {
            for i in 0..n {
                let a = sim.body_position(i + 1);
                let b = sim.body_position(t.target[i]);
                let class = t.leader_class[i];
                self.link_ends.extend([(i + 1) as u32, t.target[i] as u32]);
                self.link_class.push(class as u32);
                let in_range = (a - b).length() <= t.potential(class).d1;
                self.link_state.push(if in_range {
                    LinkState::Active
                } else {
                    LinkState::OutOfRange
                } as u32);
            }
        }
        if pairs && near_only {
            self.fill_near_links(sim);
            return;
        }
        if pairs {
            for i in 0..n {
                for j in i + 1..n {
                    let Some(class) = t.pair(i, j) else { continue };
                    self.link_ends.extend([(i + 1) as u32, (j + 1) as u32]);
                    self.link_class.push(class as u32);
                    let q = (sim.body_position(i + 1) - sim.body_position(j + 1)).length();
                    self.link_state.push(pair_state(sim, i, j, class, q) as u32);
                }
            }
        }
    }

    /// The pair links shorter than [`NEAR_LINK_FACTOR`] × their d0, found with a cell list.
    #[expect(
        clippy::cast_possible_truncation,
        reason = "body indices fit u32 (MAX_ROBOTS)"
    )]
    fn fill_near_links(&mut self, sim: &Simulation) {
        let t = sim.topology();
        let n = sim.robot_count();
        let points: Vec<glam::DVec2> = (0..n).map(|i| sim.body_position(i + 1)).collect();
        let near = [LinkClass::VehicleVehicle, LinkClass::GroupVehicle]
            .map(|c| NEAR_LINK_FACTOR * t.potential(c).d0)
            .into_iter()
            .fold(0.0, f64::max);
        let mut cells = crate::world::cells::CellList::default();
        let mut found = Vec::new();
        crate::world::cells::closest_pairs(&mut cells, &points, near, &mut |a, b, d| {
            found.push((a, b, d));
        });
        found.sort_unstable_by_key(|&(a, b, _)| (a, b));
        for (i, j, d) in found {
            let Some(class) = t.pair(i, j) else { continue };
            if d >= NEAR_LINK_FACTOR * t.potential(class).d0 {
                continue;
            }
            self.link_ends.extend([(i + 1) as u32, (j + 1) as u32]);
            self.link_class.push(class as u32);
            self.link_state.push(pair_state(sim, i, j, class, d) as u32);
        }
    }

    #[expect(
        clippy::cast_possible_truncation,
        reason = "the view is f32 and u32 for renderers"
    )]
    fn fill_rays(&mut self, sim: &Simulation) {
        let mut rays =
            |body: usize, readings: &mut dyn Iterator<Item = crate::model::sensors::Reading>| {
                let mut any = false;
                for r in readings {
                    if !any {
                        self.ray_body.push(body as u32);
                        any = true;
                    }
                    push2(&mut self.ray_segment, r.origin);
                    push2(&mut self.ray_segment, r.origin + r.dir * r.distance);
                    self.ray_hit.push(u32::from(r.hit));
                    self.ray_distance.push(r.distance as f32);
                }
            };
        rays(LEADER, &mut sim.leader_readings().iter().copied());
        for i in 0..sim.robot_count() {
            rays(i + 1, &mut sim.readings(i));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::config::{Config, RobotKind};
    use crate::world::bitmap::{Placement, World};
    use crate::world::grid::ObstacleGrid;
    use glam::DVec2;

    /// The links of `selection`, no rays.
    fn links_only(links: LinkSelection) -> ViewOptions {
        ViewOptions { links, rays: false }
    }

    fn sim() -> Simulation {
        let mut grid = ObstacleGrid::new(100, 100, 0.1);
        grid.set(50, 50, true);
        let robots = [
            (2.0, 2.0, RobotKind::Holonomic),
            (8.0, 2.0, RobotKind::Differential),
        ]
        .map(|(x, y, kind)| crate::world::fixtures::robot(x, y, kind, None))
        .to_vec();
        let world = World {
            grid,
            leader: DVec2::new(5.0, 5.0),
            robots,
        };
        Simulation::new(&Config::default(), world).expect("valid")
    }

    /// Each link's state by its length against d1 (3 m here), one-way and
    /// pair alike, and each robot's group as index + 1 (0: none).
    #[test]
    fn links_are_active_within_d1_and_groups_count_from_one() {
        let mut c = Config::default();
        for link in [&mut c.potential.leader, &mut c.potential.vehicle] {
            (link.d0, link.d1) = (1.0, 3.0);
        }
        c.hierarchy = Some(crate::base::config::HierarchyConfig {
            groups: alloc::vec!["#0080ff".into()],
            ..crate::base::config::HierarchyConfig::default()
        });
        let mut robots: Vec<Placement> = [(7.0, 5.0), (7.0, 8.0), (7.0, 6.5)]
            .map(|(x, y)| crate::world::fixtures::holonomic(DVec2::new(x, y)))
            .to_vec();
        robots[2].group = Some(0);
        let world = World {
            robots,
            ..crate::world::fixtures::open(100, 100, DVec2::new(5.0, 5.0), &[])
        };
        let s = Simulation::new(&c, world).expect("valid");
        let mut v = View::default();
        v.fill_with(&s, links_only(LinkSelection::All));
        assert_eq!(v.group, [0, 0, 0, 1]);
        let (active, out) = (LinkState::Active as u32, LinkState::OutOfRange as u32);
        // One-way: 2 m and 3.6 m from the leader, the group's head 2.5 m off.
        assert_eq!(&v.link_ends[..6], &[1, 0, 2, 0, 3, 0]);
        assert_eq!(&v.link_state[..3], &[active, out, active]);
        // The two ungrouped robots are a pair exactly d1 apart: it holds.
        assert_eq!(&v.link_ends[6..], &[1, 2]);
        assert_eq!(&v.link_state[3..], &[active]);
        // Moved on to 4.9 m apart (each still within reach of the leader or
        // of the other's place), the pair is out of range.
        let far = crate::world::fixtures::open(
            100,
            100,
            DVec2::new(5.0, 5.0),
            &[DVec2::new(7.0, 5.0), DVec2::new(5.0, 9.5)],
        );
        let mut plain = c.clone();
        plain.hierarchy = None;
        let far = Simulation::new(&plain, far).expect("valid");
        let mut w = View::default();
        w.fill_with(&far, links_only(LinkSelection::All));
        assert_eq!(
            (&w.link_ends[4..], &w.link_state[2..]),
            (&[1, 2][..], &[out][..])
        );
        v.fill_with(&s, links_only(LinkSelection::OneWay));
        assert_eq!(v.link_state.len(), 3, "one-way links only");
        v.fill_with(&s, links_only(LinkSelection::None));
        assert!(v.link_state.is_empty());
    }

    /// A pair link is broken when either end drops it: here the robot 1 m
    /// from a wall does not see its partner, which lies towards the wall,
    /// while the partner (pushed the same way) sees it.
    #[test]
    fn a_link_dropped_by_one_end_is_broken() {
        let mut c = Config::default();
        c.tracking.break_links = true;
        let robots = [DVec2::new(8.0, 5.0), DVec2::new(8.6, 5.0)];
        let mut world = crate::world::fixtures::open(100, 100, DVec2::new(2.0, 5.0), &robots);
        for row in 0..100 {
            world.grid.set(90, row, true); // a wall at x = 9 m
        }
        let s = Simulation::new(&c, world).expect("valid");
        assert!(
            s.drops_link(0, 1) && !s.drops_link(1, 0),
            "the test's premise"
        );
        let mut v = View::default();
        v.fill_with(&s, links_only(LinkSelection::All));
        assert_eq!(&v.link_ends[4..], &[1, 2]);
        assert_eq!(v.link_state[2], LinkState::Broken as u32);
    }

    /// Automatically, up to [`ALL_LINKS_UP_TO`] robots every link is drawn;
    /// one more and only the one-way links and the near pairs are.
    #[test]
    fn automatic_links_are_all_of_them_up_to_the_bound() {
        let count = |n: usize, d0: f64| {
            let robots: Vec<DVec2> = (0..n)
                .map(|k| {
                    let (col, row) = (
                        u32::try_from(k % 20).expect("small"),
                        u32::try_from(k / 20).expect("small"),
                    );
                    DVec2::new(f64::from(col) * 2.0 + 1.0, f64::from(row) * 2.0 + 1.0)
                })
                .collect();
            let mut c = Config::default();
            c.potential.vehicle.d0 = d0;
            let s = Simulation::new(
                &c,
                crate::world::fixtures::open(500, 500, DVec2::splat(45.0), &robots),
            )
            .expect("valid");
            let mut v = View::default();
            v.fill(&s);
            v
        };
        assert_eq!(
            count(ALL_LINKS_UP_TO, 2.0).link_state.len(),
            100 + 100 * 99 / 2
        );
        let over = count(ALL_LINKS_UP_TO + 1, 2.0);
        let links = over.link_state.len();
        assert!(
            links > 101 && links < 101 + 101 * 100 / 2,
            "{links} links for 101 robots"
        );
        let one_way: Vec<u32> = (1..=101).flat_map(|i| [i, 0]).collect();
        assert_eq!(
            &over.link_ends[..202],
            &one_way[..],
            "the one-way links first"
        );
        // Then exactly the pairs closer than 1.25 d0, by brute force over the
        // lattice's sites, 2 m apart (no robot has moved): 2.5 m for d0 =
        // 2 m; and 12.5 m for d0 = 10 m, where 1.25 + d0 = 11.25 m would
        // leave out the sites 2·√32, 2·√34, 12 and 2·√37 m apart.
        let site =
            |k: u32| DVec2::new(f64::from(k % 20) * 2.0 + 1.0, f64::from(k / 20) * 2.0 + 1.0);
        let near = |within: f64| -> Vec<u32> {
            (0..101u32)
                .flat_map(|i| (i + 1..101).map(move |j| (i, j)))
                .filter(|&(i, j)| (site(i) - site(j)).length() < within)
                .flat_map(|(i, j)| [i + 1, j + 1])
                .collect()
        };
        assert_eq!(&over.link_ends[202..], &near(2.5)[..]);
        assert!(over.link_state[101..]
            .iter()
            .all(|&s| s == LinkState::Active as u32));
        let wide = count(ALL_LINKS_UP_TO + 1, 10.0);
        assert_eq!(&wide.link_ends[202..], &near(12.5)[..]);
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
        #[expect(
            clippy::cast_possible_truncation,
            reason = "the value fits the narrower type here"
        )]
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
        // Each segment runs from the ray's origin along its bearing for its
        // reading: the holonomic robot's first ray (−135°) down and to the left.
        for (k, seg) in v.ray_segment.chunks(4).enumerate() {
            let len = (seg[2] - seg[0]).hypot(seg[3] - seg[1]);
            assert!(
                (len - v.ray_distance[k]).abs() < 1e-4,
                "ray {k}: {len} against {}",
                v.ray_distance[k]
            );
        }
        let first = &v.ray_segment[32..36];
        let len = v.ray_distance[8];
        let half = 0.5f32.sqrt();
        assert!(len > 0.5, "the test's premise: {len}");
        assert!(
            ((first[2] - first[0]) / len + half).abs() < 1e-4,
            "{first:?}"
        );
        assert!(
            ((first[3] - first[1]) / len + half).abs() < 1e-4,
            "{first:?}"
        );
        assert!(!v.track.is_empty());
        // Refilling reuses the arrays and gives the same sizes.
        s.step();
        v.fill(&s);
        assert_eq!(v.center.len(), 6);
        assert_eq!(v.step, 11);
    }
}
