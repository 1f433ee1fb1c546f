//! The simulation: the formation's state and its fixed-step integration.
//!
//! Each step, in order: the leader moves under its command and its own
//! repulsion; the track log records it; every robot reads its sensors; each
//! robot picks its attraction point (track log) and which links to drop; then
//! every control force is computed from the same snapshot and every robot is
//! advanced. Integration is semi-implicit (symplectic) Euler: velocity first,
//! then position with the new velocity. It is explicit and as cheap as forward
//! Euler, but its energy error stays bounded instead of growing, so a
//! dissipation-free formation (Test 4) keeps its energy and a damped one loses
//! it monotonically, as the continuous model does.

use alloc::string::String;
use alloc::vec::Vec;
use glam::DVec2;

use crate::bitmap::World;
use crate::body::{Body, DiffState};
use crate::config::{Config, ConfigError, RobotKind, TrackingMode};
use crate::formation::{self, BodyIndex, Links, LEADER};
use crate::grid::ObstacleGrid;
use crate::hash::Fnv1a64;
use crate::leader::{Drive, Leader};
use crate::math;
use crate::potential::{Potential, MIN_DISTANCE};
use crate::rng::Rng;
use crate::sensors::{Reading, SensorRing};
use crate::tracklog::{has_clearance, Cap, TrackLog};

/// A follower robot.
#[derive(Clone, Debug, PartialEq)]
pub struct Robot {
    /// Body and its state.
    pub body: Body,
    /// Hierarchy group, if any.
    pub group: Option<u8>,
    /// Current attraction point for its link to the leader.
    pub cap: Cap,
    /// Sensor readings of the last step.
    pub readings: Vec<Reading>,
    /// Total repulsion F_rep of the last step.
    pub repulsion: DVec2,
    /// Control force u of the last step, after the clamp.
    pub control: DVec2,
}

impl Robot {
    /// Kind of locomotion.
    #[must_use]
    pub fn kind(&self) -> RobotKind {
        match self.body {
            Body::Holonomic { .. } => RobotKind::Holonomic,
            Body::Differential { .. } => RobotKind::Differential,
        }
    }

    /// Whether it is following the track log instead of the leader itself.
    #[must_use]
    pub fn is_tracking(&self) -> bool {
        self.cap != Cap::Leader
    }
}

/// Why a simulation cannot be built.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BuildError {
    /// A parameter out of its domain.
    Config(ConfigError),
    /// The world and the parameters do not fit together.
    World(String),
}

impl core::fmt::Display for BuildError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Config(e) => e.fmt(f),
            Self::World(e) => f.write_str(e),
        }
    }
}

/// The formation in its world.
#[derive(Clone, Debug)]
pub struct Simulation {
    config: Config,
    grid: ObstacleGrid,
    leader: Leader,
    leader_readings: Vec<Reading>,
    leader_repulsion: DVec2,
    robots: Vec<Robot>,
    links: Links,
    /// Per pair link: (i drops j, j drops i).
    broken: Vec<(bool, bool)>,
    track: TrackLog,
    robot_ring: SensorRing,
    leader_ring: SensorRing,
    rng: Rng,
    step: u64,
    forces: Vec<DVec2>,
}

fn ring(angles: &[f64], range: f64, eta: f64, d_l: f64) -> SensorRing {
    SensorRing {
        bearings: angles.iter().map(|a| math::radians(*a)).collect(),
        range,
        eta,
        d_l,
    }
}

/// Unit vector from `b` to `a`, with a fixed fallback when they coincide.
fn direction(a: DVec2, b: DVec2) -> (f64, DVec2) {
    let d = a - b;
    let len = math::length(d);
    if len < MIN_DISTANCE || !len.is_finite() {
        (MIN_DISTANCE, DVec2::X)
    } else {
        (len, d / len)
    }
}

impl Simulation {
    /// A simulation of `world` under `config`.
    ///
    /// # Errors
    /// An invalid parameter, or hierarchy groups the world does not paint.
    pub fn new(config: &Config, world: World) -> Result<Self, BuildError> {
        config.validate().map_err(BuildError::Config)?;
        let links = formation::build(config, &world.robots).map_err(BuildError::World)?;
        let r = &config.robot;
        let heading = math::radians(r.heading_deg);
        let robots = world
            .robots
            .iter()
            .map(|p| {
                let body = match p.kind {
                    RobotKind::Holonomic => Body::Holonomic {
                        position: p.position,
                        velocity: DVec2::ZERO,
                    },
                    RobotKind::Differential => Body::Differential {
                        state: DiffState {
                            center: p.position,
                            theta: heading,
                            v: 0.0,
                            omega: 0.0,
                        },
                        l: r.hp_alpha * r.radius,
                    },
                };
                Robot {
                    body,
                    group: p.group,
                    cap: Cap::Leader,
                    readings: Vec::new(),
                    repulsion: DVec2::ZERO,
                    control: DVec2::ZERO,
                }
            })
            .collect::<Vec<_>>();
        let drive = Drive::scripted(&config.leader.path);
        let o = &config.obstacles;
        let t = &config.tracking;
        let mut sim = Self {
            grid: world.grid,
            leader: Leader::new(world.leader, drive),
            leader_readings: Vec::new(),
            leader_repulsion: DVec2::ZERO,
            broken: alloc::vec![(false, false); links.pairs.len()],
            forces: alloc::vec![DVec2::ZERO; robots.len()],
            robots,
            links,
            track: TrackLog::new(t.log_len as usize, t.log_spacing),
            robot_ring: ring(&o.sensor_angles_deg, o.sensor_range, o.eta, o.d_l),
            leader_ring: ring(
                &o.sensor_angles_deg,
                o.sensor_range,
                config.leader.eta,
                config.leader.d_l,
            ),
            rng: Rng::new(config.seed),
            step: 0,
            config: config.clone(),
        };
        sim.track.record(sim.leader.position);
        sim.sense();
        Ok(sim)
    }

    /// The parameters in force.
    #[must_use]
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The obstacle grid.
    #[must_use]
    pub fn grid(&self) -> &ObstacleGrid {
        &self.grid
    }

    /// The obstacle grid, for live editing (painting obstacles while running).
    pub fn grid_mut(&mut self) -> &mut ObstacleGrid {
        &mut self.grid
    }

    /// Applies new parameters to the running formation: links, sensors,
    /// limits and tracking change at once; bodies keep their state. The
    /// seed only matters at the start and the random stream goes on.
    ///
    /// # Errors
    /// An invalid parameter or a hierarchy the robots do not fit; then nothing changes.
    pub fn reconfigure(&mut self, config: &Config) -> Result<(), BuildError> {
        config.validate().map_err(BuildError::Config)?;
        let placements: Vec<crate::bitmap::Placement> = self
            .robots
            .iter()
            .map(|r| crate::bitmap::Placement {
                position: r.body.center(),
                kind: r.kind(),
                group: r.group,
                pixel: (0, 0),
            })
            .collect();
        let links = formation::build(config, &placements).map_err(BuildError::World)?;
        let o = &config.obstacles;
        self.robot_ring = ring(&o.sensor_angles_deg, o.sensor_range, o.eta, o.d_l);
        self.leader_ring = ring(
            &o.sensor_angles_deg,
            o.sensor_range,
            config.leader.eta,
            config.leader.d_l,
        );
        self.broken = alloc::vec![(false, false); links.pairs.len()];
        self.links = links;
        let t = &config.tracking;
        self.track.reconfigure(t.log_len as usize, t.log_spacing);
        let l = config.robot.hp_alpha * config.robot.radius;
        for r in &mut self.robots {
            // The body keeps its centre; its holonomic point moves to the new offset.
            if let Body::Differential { l: old, .. } = &mut r.body {
                *old = l;
            }
        }
        if config.leader.path != self.config.leader.path {
            self.leader.drive = Drive::scripted(&config.leader.path);
        }
        self.config = config.clone();
        self.sense();
        Ok(())
    }

    /// The leader.
    #[must_use]
    pub fn leader(&self) -> &Leader {
        &self.leader
    }

    /// The leader's sensor readings (empty for a virtual leader).
    #[must_use]
    pub fn leader_readings(&self) -> &[Reading] {
        &self.leader_readings
    }

    /// The leader's obstacle repulsion.
    #[must_use]
    pub fn leader_repulsion(&self) -> DVec2 {
        self.leader_repulsion
    }

    /// The followers.
    #[must_use]
    pub fn robots(&self) -> &[Robot] {
        &self.robots
    }

    /// The links.
    #[must_use]
    pub fn links(&self) -> &Links {
        &self.links
    }

    /// Per pair link, whether (i drops j, j drops i).
    #[must_use]
    pub fn broken(&self) -> &[(bool, bool)] {
        &self.broken
    }

    /// The leader's track log.
    #[must_use]
    pub fn track(&self) -> &TrackLog {
        &self.track
    }

    /// Steps taken.
    #[must_use]
    pub fn step_count(&self) -> u64 {
        self.step
    }

    /// Simulated time in seconds.
    #[must_use]
    pub fn time(&self) -> f64 {
        #[allow(clippy::cast_precision_loss)]
        let steps = self.step as f64;
        steps * self.config.dt
    }

    /// Drives the leader with a velocity command in m/s (a drag, keys, a stick).
    pub fn set_leader_velocity(&mut self, v: DVec2) {
        self.leader.drive = if v.is_finite() {
            Drive::Velocity(v)
        } else {
            Drive::Hold
        };
    }

    /// Replaces the leader's drive.
    pub fn set_drive(&mut self, drive: Drive) {
        self.leader.drive = drive;
    }

    /// Position of a body (0 the leader).
    #[must_use]
    pub fn body_position(&self, b: BodyIndex) -> DVec2 {
        if b == LEADER {
            self.leader.position
        } else {
            self.robots[b - 1].body.control_point()
        }
    }

    /// Where robot `i`'s leader link pulls it now.
    #[must_use]
    pub fn attraction_point(&self, i: usize) -> DVec2 {
        let link = self.links.leader.iter().find(|l| l.follower == i);
        match link {
            Some(l) if l.target == LEADER => self
                .track
                .position(self.robots[i].cap, self.leader.position),
            Some(l) => self.body_position(l.target),
            None => self.robots[i].body.control_point(),
        }
    }

    fn sense(&mut self) {
        let radius = self.config.robot.radius;
        for r in &mut self.robots {
            self.robot_ring.read(
                &self.grid,
                r.body.center(),
                radius,
                r.body.heading(),
                &mut r.readings,
            );
            r.repulsion = self.robot_ring.total_repulsion(&r.readings);
        }
        if self.config.leader.is_virtual {
            self.leader_readings.clear();
            self.leader_repulsion = DVec2::ZERO;
        } else {
            self.leader_ring.read(
                &self.grid,
                self.leader.position,
                radius,
                0.0,
                &mut self.leader_readings,
            );
            self.leader_repulsion = self.leader_ring.total_repulsion(&self.leader_readings);
        }
    }

    fn choose_caps(&mut self) {
        let t = &self.config.tracking;
        let leader = self.leader.position;
        for link in &self.links.leader {
            if link.target != LEADER {
                continue;
            }
            let r = &self.robots[link.follower];
            let q = r.body.control_point();
            let cap = match t.mode {
                TrackingMode::Off => Cap::Leader,
                TrackingMode::V1 => self.track.search_v1(q, r.repulsion, leader, t.xi_max1),
                TrackingMode::V2 => {
                    self.track
                        .search_v2(q, r.repulsion, leader, r.cap, t.xi_max1, t.xi_max2)
                }
            };
            self.robots[link.follower].cap = cap;
        }
    }

    fn judge_links(&mut self) {
        let on = self.config.tracking.break_links;
        let xi = self.config.tracking.xi_max1;
        for (k, pair) in self.links.pairs.iter().enumerate() {
            self.broken[k] = if on {
                let (a, b) = (&self.robots[pair.i], &self.robots[pair.j]);
                let (qa, qb) = (a.body.control_point(), b.body.control_point());
                (
                    !has_clearance(qa, a.repulsion, qb, xi),
                    !has_clearance(qb, b.repulsion, qa, xi),
                )
            } else {
                (false, false)
            };
        }
    }

    /// The leader link's potential while robot `i` follows the track log: d0 = 0, stronger ξ.
    fn tracking_potential(&self, base: Potential) -> Potential {
        Potential {
            d0: 0.0,
            xi: base.xi * self.config.tracking.track_xi_scale,
            ..base
        }
    }

    /// Advances the simulation one fixed step.
    pub fn step(&mut self) {
        let dt = self.config.dt;
        let lc = &self.config.leader;
        let waiting = matches!(self.leader.drive, Drive::Path { .. }) && self.time() < lc.start_s;
        let v_cmd = if waiting {
            DVec2::ZERO
        } else {
            self.leader.command(lc.speed)
        };
        self.leader.advance(
            v_cmd,
            self.leader_repulsion,
            lc.response,
            self.config.robot.f_max,
            dt,
        );
        if !self.leader.position.is_finite() {
            self.leader.position = DVec2::ZERO;
            self.leader.velocity = DVec2::ZERO;
        }
        self.track.record(self.leader.position);
        self.sense();
        self.choose_caps();
        self.judge_links();

        let rc = &self.config.robot;
        let [lo, hi] = self.config.noise.force;
        // Eq. 3.4 writes −F_rep, but F_rep of eq. 3.3 already points away from the
        // obstacle (ê = θ ± π): obstacles must repel, so F_rep is added here.
        for (f, r) in self.forces.iter_mut().zip(&self.robots) {
            *f = r.repulsion - rc.kappa * r.body.control_velocity();
            if hi > lo {
                *f += DVec2::new(self.rng.uniform(lo, hi), self.rng.uniform(lo, hi));
            }
        }
        for link in &self.links.leader {
            let r = &self.robots[link.follower];
            let (target, potential) = if link.target == LEADER {
                let p = self.track.position(r.cap, self.leader.position);
                let pot = if r.is_tracking() {
                    self.tracking_potential(link.potential)
                } else {
                    link.potential
                };
                (p, pot)
            } else {
                (
                    self.robots[link.target - 1].body.control_point(),
                    link.potential,
                )
            };
            let (q, dir) = direction(r.body.control_point(), target);
            self.forces[link.follower] -= potential.force(q) * dir;
        }
        for (pair, &(i_drops, j_drops)) in self.links.pairs.iter().zip(&self.broken) {
            let (q, dir) = direction(
                self.robots[pair.i].body.control_point(),
                self.robots[pair.j].body.control_point(),
            );
            let f = pair.potential.force(q) * dir;
            if !i_drops {
                self.forces[pair.i] -= f;
            }
            if !j_drops {
                self.forces[pair.j] += f;
            }
        }
        for (r, f) in self.robots.iter_mut().zip(&self.forces) {
            let u = math::clamp_length(*f, rc.f_max);
            r.control = u;
            r.body
                .advance(u / rc.mass, dt, rc.v_max, rc.mass, rc.inertia);
            if !r.body.control_point().is_finite() {
                // Defensive: never let a non-finite state spread to the formation.
                r.body = Body::Holonomic {
                    position: r.body.center(),
                    velocity: DVec2::ZERO,
                };
            }
        }
        self.step += 1;
    }

    /// Advances `n` steps.
    pub fn run(&mut self, n: u64) {
        for _ in 0..n {
            self.step();
        }
    }

    /// Total energy E = Σ ½ m |q̇|² + Σ pair V + Σ leader-link V (pairs once),
    /// with the links' own parameters (not the tracking ones).
    #[must_use]
    pub fn energy(&self) -> f64 {
        let m = self.config.robot.mass;
        let kinetic: f64 = self
            .robots
            .iter()
            .map(|r| 0.5 * m * r.body.control_velocity().length_squared())
            .sum();
        let leader: f64 = self
            .links
            .leader
            .iter()
            .map(|l| {
                l.potential.energy(
                    direction(
                        self.robots[l.follower].body.control_point(),
                        self.body_position(l.target),
                    )
                    .0,
                )
            })
            .sum();
        let pairs: f64 = self
            .links
            .pairs
            .iter()
            .map(|p| {
                p.potential.energy(
                    direction(
                        self.robots[p.i].body.control_point(),
                        self.robots[p.j].body.control_point(),
                    )
                    .0,
                )
            })
            .sum();
        kinetic + leader + pairs
    }

    /// Feeds the bits of every body's position (leader first) to `h`.
    pub fn hash_positions(&self, h: &mut Fnv1a64) {
        h.write_f64(self.leader.position.x);
        h.write_f64(self.leader.position.y);
        for r in &self.robots {
            let c = r.body.center();
            h.write_f64(c.x);
            h.write_f64(c.y);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bitmap::Placement;

    fn walled(is_virtual: bool) -> Simulation {
        let mut grid = ObstacleGrid::new(200, 100, 0.1);
        for row in 0..100 {
            grid.set(120, row, true); // a wall at x = 12 m
        }
        let mut c = Config::default();
        c.leader.is_virtual = is_virtual;
        c.leader.speed = 2.0;
        let robots = alloc::vec![Placement {
            position: DVec2::new(3.0, 5.0),
            kind: RobotKind::Holonomic,
            group: None,
            pixel: (0, 0)
        }];
        Simulation::new(
            &c,
            World {
                grid,
                leader: DVec2::new(6.0, 5.0),
                robots,
            },
        )
        .expect("valid")
    }

    #[test]
    fn velocity_command_drives_the_leader_and_obstacles_stop_it_unless_virtual() {
        let mut real = walled(false);
        let mut ghost = walled(true);
        for s in [&mut real, &mut ghost] {
            s.set_leader_velocity(DVec2::new(2.0, 0.0));
            s.run(1500);
        }
        let x = real.leader().position.x;
        assert!(
            x > 8.0 && x < 12.0 - real.config().robot.radius,
            "the leader is held off the wall: x = {x}"
        );
        assert!(
            ghost.leader().position.x > 20.0,
            "a virtual leader passes through: {}",
            ghost.leader().position.x
        );
        assert!(
            real.robots()[0].body.center().x > 3.5,
            "the follower followed"
        );
    }

    #[test]
    fn non_finite_command_holds_the_leader() {
        let mut s = walled(false);
        s.set_leader_velocity(DVec2::new(f64::NAN, 1.0));
        s.run(100);
        assert!(s.leader().position.is_finite());
        assert_eq!(s.leader().drive, Drive::Hold);
    }
}
