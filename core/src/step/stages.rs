//! The step as named stages, run in order by [`crate::step::sim::Simulation::step`]:
//! leader, track log, navigation field, sense, choose attraction points,
//! judge links, base forces, pair forces, the robots a person steers,
//! integrate, and the new state's control points. Each is a function over flat arrays
//! that reads the parameters, the state and what earlier stages left in the
//! scratch buffers, and writes only its own outputs.
//!
//! Forces are computed from one snapshot (Jacobi), so the result does not
//! depend on robot order. Integration is semi-implicit (symplectic) Euler:
//! velocity first, then position with the new velocity — as cheap as forward
//! Euler, but its energy error stays bounded, so a dissipation-free formation
//! (Test 4) keeps its energy and a damped one loses it monotonically.

use glam::DVec2;

use crate::base::blocks::for_blocks;
use crate::base::config::{RobotKind, TrackingMode};
use crate::base::limits::MAX_SENSORS;
use crate::base::math;
use crate::model::body::psi;
use crate::model::formation::LEADER;
use crate::model::leader::Drive;
use crate::model::potential::{Potential, MIN_DISTANCE};
use crate::step::context::StepContext;
use crate::step::pairs;
use crate::step::params::Params;
use crate::step::readout::Readout;
use crate::step::scratch::Scratch;
use crate::step::state::State;

/// The stages of a step, in the order they run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// The census before the step: the pairs in reach counted against
    /// their bound, and the neighbour grid sorted for the pair pass.
    Census,
    /// [`crate::step::control::hear`].
    Hear,
    /// [`drive_leader`].
    Leader,
    /// [`log_track`].
    TrackLog,
    /// [`plan_navigation`].
    Navigation,
    /// [`sense`].
    Sense,
    /// [`choose_caps`].
    AttractionPoints,
    /// [`judge_links`].
    Links,
    /// [`base_forces`].
    BaseForces,
    /// [`pair_forces`].
    PairForces,
    /// [`crate::step::control::control`].
    Control,
    /// [`steer`].
    Steer,
    /// [`crate::step::control::safety`].
    Safety,
    /// [`integrate`].
    Integrate,
    /// [`control_points`].
    ControlPoints,
}

impl Stage {
    /// Every stage, in order.
    pub const ALL: [Self; 15] = [
        Self::Census,
        Self::Hear,
        Self::Leader,
        Self::TrackLog,
        Self::Navigation,
        Self::Sense,
        Self::AttractionPoints,
        Self::Links,
        Self::BaseForces,
        Self::PairForces,
        Self::Control,
        Self::Steer,
        Self::Safety,
        Self::Integrate,
        Self::ControlPoints,
    ];

    /// A short name, for reports.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Census => "census",
            Self::Hear => "hear",
            Self::Leader => "leader",
            Self::TrackLog => "track_log",
            Self::Navigation => "navigation",
            Self::Sense => "sense",
            Self::AttractionPoints => "attraction_points",
            Self::Links => "links",
            Self::BaseForces => "base_forces",
            Self::PairForces => "pair_forces",
            Self::Control => "control",
            Self::Steer => "steer",
            Self::Safety => "safety",
            Self::Integrate => "integrate",
            Self::ControlPoints => "control_points",
        }
    }
}

/// Stage 1: the leader follows its command, pushed off obstacles unless virtual.
pub fn drive_leader(ctx: &StepContext, s: &mut State) {
    let p = ctx.params;
    let lc = &p.config.leader;
    #[expect(
        clippy::cast_precision_loss,
        reason = "step counts stay far below 2^52"
    )]
    let time = s.step as f64 * p.config.dt;
    let waiting = matches!(s.leader.drive, Drive::Path { .. }) && time < lc.start_s;
    let v_cmd = if waiting {
        DVec2::ZERO
    } else {
        s.leader.command(lc.speed)
    };
    let before = s.leader.position;
    // The repulsion where the leader stands in the world as it is now: the
    // last step's sensing saw the same unless a stroke or a parameter
    // change came since, and a run resumed from a snapshot (which keeps no
    // readings) must push the leader as the run it was taken from does.
    let repulsion = if p.config.leader.is_virtual {
        DVec2::ZERO
    } else {
        p.leader_ring
            .repulsion_at(ctx.arena.grid(), before, p.config.robot.radius, 0.0)
    };
    s.leader.advance(
        v_cmd,
        repulsion,
        lc.response,
        p.config.robot.f_max,
        p.config.dt,
    );
    if !(s.leader.position.is_finite() && s.leader.velocity.is_finite()) {
        // A fault, counted like a robot's: the leader stays where it was, at rest.
        s.leader.position = before;
        s.leader.velocity = DVec2::ZERO;
        s.faults = s.faults.saturating_add(1);
    }
    // The world's edge is a wall for the leader too.
    let inside = s.leader.position.clamp(DVec2::ZERO, p.world_size);
    if inside != s.leader.position {
        if inside.x != s.leader.position.x {
            s.leader.velocity.x = 0.0;
        }
        if inside.y != s.leader.position.y {
            s.leader.velocity.y = 0.0;
        }
        s.leader.position = inside;
    }
}

/// Stage 2: the track log records the leader.
pub fn log_track(s: &mut State) {
    s.track.record(s.leader.position);
}

/// Stage 3 (navigation only): the navigation field's wavefront advances by
/// its budget, starting anew when the leader has moved far enough while a
/// robot that follows it does not see it (only such a robot reads the
/// field: one in sight is pulled straight).
pub fn plan_navigation(ctx: &StepContext, s: &mut State, scratch: &Scratch) {
    if let (Some(free), Some(nav)) = (ctx.arena.free(), &mut s.navigator) {
        let r = &scratch.readout;
        let leader = s.leader.position;
        let robots = s.robots.len();
        let needed = || {
            (0..robots).any(|i| {
                ctx.params.topology.target[i] == LEADER
                    && !free.body.sees(DVec2::new(r.qx[i], r.qy[i]), leader)
            })
        };
        nav.plan(&free.body, leader, needed);
    }
}

/// Stage 10: every robot's control point and its velocity (Ψ of eq. 2.25 for a differential robot).
pub fn control_points(ctx: &StepContext, s: &State, out: &mut Scratch) {
    let p = ctx.params;
    let r = &s.robots;
    let o = &mut out.readout;
    let n = r.len();
    let view = (
        &mut o.qx[..n],
        &mut o.qy[..n],
        &mut o.qvx[..n],
        &mut o.qvy[..n],
    );
    for_blocks(ctx.runtime.parallel, view, |first, (qx, qy, qvx, qvy)| {
        for k in 0..qx.len() {
            let i = first + k;
            let (q, v) = match r.kind[i] {
                RobotKind::Holonomic => (DVec2::new(r.x[i], r.y[i]), DVec2::new(r.vx[i], r.vy[i])),
                RobotKind::Differential => {
                    let hp = psi(
                        &crate::model::body::DiffState {
                            center: DVec2::new(r.x[i], r.y[i]),
                            theta: r.theta[i],
                            v: r.v[i],
                            omega: r.omega[i],
                        },
                        p.hp_l,
                    );
                    (hp.position, hp.velocity)
                }
            };
            (qx[k], qy[k], qvx[k], qvy[k]) = (q.x, q.y, v.x, v.y);
        }
        0
    });
}

/// Stage 4: every robot and the leader read their range sensors; the readings give F_rep (eq. 3.3).
///
/// A robot with no obstacle within its reach (by `tiles`) reads a miss on
/// every ray without casting it — the same readings the cast would give.
pub fn sense(ctx: &StepContext, s: &State, out: &mut Scratch) {
    let p = ctx.params;
    let sensors = p.robot_ring.bearings.len();
    let r = &s.robots;
    let Readout {
        ray_distance,
        ray_hit,
        rep_x,
        rep_y,
        ..
    } = &mut out.readout;
    if sensors == 0 {
        rep_x.fill(0.0);
        rep_y.fill(0.0);
    } else {
        let n = r.len();
        // Rays the readout does not keep are read into one robot's worth of
        // room on the stack, and forgotten once they have given F_rep.
        let rays = (!ray_hit.is_empty()).then(|| Rays {
            sensors,
            distances: &mut ray_distance[..n * sensors],
            hits: &mut ray_hit[..n * sensors],
        });
        let view = (&mut rep_x[..n], &mut rep_y[..n], rays);
        for_blocks(
            ctx.runtime.parallel,
            view,
            |first, (rep_x, rep_y, mut rays)| {
                let mut room = ([0.0; MAX_SENSORS], [false; MAX_SENSORS]);
                for k in 0..rep_x.len() {
                    let i = first + k;
                    let (distances, hits) = match &mut rays {
                        Some(rays) => {
                            let span = k * sensors..(k + 1) * sensors;
                            (&mut rays.distances[span.clone()], &mut rays.hits[span])
                        }
                        None => (&mut room.0[..sensors], &mut room.1[..sensors]),
                    };
                    let rep =
                        sense_robot(ctx, DVec2::new(r.x[i], r.y[i]), r.theta[i], distances, hits);
                    (rep_x[k], rep_y[k]) = (rep.x, rep.y);
                }
                0
            },
        );
    }
    let radius = p.config.robot.radius;
    if p.config.leader.is_virtual {
        out.readout.leader_readings.clear();
        out.readout.leader_repulsion = DVec2::ZERO;
    } else {
        p.leader_ring.read(
            ctx.arena.grid(),
            s.leader.position,
            radius,
            0.0,
            &mut out.readout.leader_readings,
        );
        out.readout.leader_repulsion = p.leader_ring.total_repulsion(&out.readout.leader_readings);
    }
}

/// Below this many robots the sensor pass stays on one thread even when parallel.
pub const PARALLEL_MIN_ROBOTS: usize = crate::base::blocks::PARALLEL_MIN_ROBOTS;

/// The readings of a run of robots, `sensors` rays each, to split into blocks of robots.
#[cfg_attr(
    not(feature = "parallel"),
    allow(dead_code, reason = "only the parallel feature splits")
)]
struct Rays<'a> {
    sensors: usize,
    distances: &'a mut [f64],
    hits: &'a mut [bool],
}

impl crate::base::blocks::Split for Rays<'_> {
    fn len(&self) -> usize {
        self.hits.len() / self.sensors
    }
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (d, d_rest) = self.distances.split_at_mut(mid * self.sensors);
        let (h, h_rest) = self.hits.split_at_mut(mid * self.sensors);
        let sensors = self.sensors;
        (
            Rays {
                sensors,
                distances: d,
                hits: h,
            },
            Rays {
                sensors,
                distances: d_rest,
                hits: h_rest,
            },
        )
    }
}

/// One robot's rays: writes its readings and returns its F_rep. The same
/// function serially and on every thread, so both give the same bits.
fn sense_robot(
    ctx: &StepContext,
    center: DVec2,
    theta: f64,
    distances: &mut [f64],
    hits: &mut [bool],
) -> DVec2 {
    let (p, grid, tiles) = (ctx.params, ctx.arena.grid(), ctx.arena.tiles());
    let ring = &p.robot_ring;
    if tiles.clear_around(center) {
        distances.fill(ring.range);
        hits.fill(false);
        return DVec2::ZERO;
    }
    let mut rep = DVec2::ZERO;
    for (k, &bearing) in ring.bearings.iter().enumerate() {
        // 0 + bearing is the bearing exactly: the cached direction has the same bits.
        let dir = if theta == 0.0 {
            p.ray_dirs[k]
        } else {
            math::unit(theta + bearing)
        };
        let origin = center + p.config.robot.radius * dir;
        // A ray whose box holds no obstacle misses: no need to cast it.
        let hit = if tiles.box_clear(origin, origin + ring.range * dir) {
            crate::world::grid::RayHit {
                distance: ring.range,
                hit: false,
            }
        } else {
            grid.raycast(origin, dir, ring.range)
        };
        distances[k] = hit.distance;
        hits[k] = hit.hit;
        rep += ring.repulsion_of(hit.distance, hit.hit, dir);
    }
    rep
}

/// Stage 5: each robot linked to the operator's leader picks its attraction point on the track log.
pub fn choose_caps(ctx: &StepContext, s: &mut State, scratch: &Scratch) {
    let (p, free) = (ctx.params, ctx.arena.free());
    let t = &p.config.tracking;
    let (leader, track) = (s.leader.position, &s.track);
    let r = &scratch.readout;
    for_blocks(
        ctx.runtime.parallel,
        &mut s.robots.cap[..],
        |first, caps| {
            for (k, cap) in caps.iter_mut().enumerate() {
                let i = first + k;
                if p.topology.target[i] != LEADER {
                    continue;
                }
                let q = DVec2::new(r.qx[i], r.qy[i]);
                let rep = DVec2::new(r.rep_x[i], r.rep_y[i]);
                *cap = match t.mode {
                    // Off follows the leader itself; navigation's field replaces the track log.
                    TrackingMode::Off | TrackingMode::Navigation => {
                        crate::model::tracklog::Cap::Leader
                    }
                    TrackingMode::V1 => track.search_v1(q, rep, leader, t.xi_max1),
                    TrackingMode::V2 => track.search_v2(q, rep, leader, *cap, t.xi_max1, t.xi_max2),
                    TrackingMode::V3 => match free {
                        Some(f) => {
                            let sees = |a: DVec2, b: DVec2, wide: bool| f.sees(a, b, wide);
                            let sight = crate::model::tracklog::Sight {
                                sees: &sees,
                                min_repulsion: t.v3_min_repulsion,
                                arrive: 2.0 * p.config.robot.radius,
                            };
                            track.search_v3(q, rep, leader, *cap, (t.xi_max1, t.xi_max2), &sight)
                        }
                        None => track.search_v2(q, rep, leader, *cap, t.xi_max1, t.xi_max2),
                    },
                };
            }
            0
        },
    );
}

/// Stage 6: the pair kernel's lanes — control points in `f32`, and for link
/// breaking (sec. 3.3.2) each robot's repulsion direction: the kernel drops
/// the link from i to j wherever j is not clear from i.
pub fn judge_links(ctx: &StepContext, scratch: &mut Scratch) {
    let p = ctx.params;
    let on = p.config.tracking.break_links;
    let Scratch { readout, lanes, .. } = scratch;
    let Readout {
        qx,
        qy,
        rep_x,
        rep_y,
        ..
    } = readout;
    let n = qx.len();
    let view = (
        &mut lanes.x[..n],
        &mut lanes.y[..n],
        &mut lanes.rx[..n],
        &mut lanes.ry[..n],
        &mut lanes.judges[..n],
    );
    for_blocks(
        ctx.runtime.parallel,
        view,
        |first, (x, y, rx, ry, judges)| {
            #[expect(
                clippy::cast_possible_truncation,
                reason = "the pair kernel works in f32"
            )]
            for k in 0..x.len() {
                let i = first + k;
                x[k] = qx[i] as f32;
                y[k] = qy[i] as f32;
                let len = math::sqrt(rep_x[i] * rep_x[i] + rep_y[i] * rep_y[i]);
                // Eq. 3.5 counts a robot without repulsion as clear in every direction.
                let judged = on && len > 0.0 && len.is_finite();
                let (ux, uy) = if judged {
                    (rep_x[i] / len, rep_y[i] / len)
                } else {
                    (0.0, 0.0)
                };
                rx[k] = ux as f32;
                ry[k] = uy as f32;
                judges[k] = if judged { 1.0 } else { 0.0 };
            }
            0
        },
    );
}

/// Unit vector from `b` to `a`, with a fixed fallback when they coincide.
#[must_use]
pub fn direction(a: DVec2, b: DVec2) -> (f64, DVec2) {
    let d = a - b;
    let len = math::length(d);
    if len < MIN_DISTANCE || !len.is_finite() {
        (MIN_DISTANCE, DVec2::X)
    } else {
        (len, d / len)
    }
}

/// The leader link's potential while a robot follows the track log: d0 = 0, stronger ξ.
#[must_use]
pub fn tracking_potential(p: &Params, base: Potential) -> Potential {
    Potential {
        d0: 0.0,
        xi: base.xi * p.config.tracking.track_xi_scale,
        ..base
    }
}

/// Where robot `i`'s one-way link pulls it now.
#[must_use]
pub fn attraction_point(p: &Params, s: &State, scratch: &Scratch, i: usize) -> DVec2 {
    link_target(p, s, &scratch.readout.qx, &scratch.readout.qy, i)
}

/// [`attraction_point`] from the control points (`qx`, `qy`).
fn link_target(p: &Params, s: &State, qx: &[f64], qy: &[f64], i: usize) -> DVec2 {
    match p.topology.target[i] {
        LEADER => s.track.position(s.robots.cap[i], s.leader.position),
        t => DVec2::new(qx[t - 1], qy[t - 1]),
    }
}

/// Stage 7: the force of every robot besides its pair links (eq. 2.11, with
/// repulsion as eq. 3.4 adds it): repulsion, dissipation, noise and its one-way link, in `f64`. In
/// navigation mode the link to the leader pulls down the navigation field,
/// with the link's force at the geodesic distance (eq. 6.1, with the link's
/// own potential as φ's profile).
pub fn base_forces(ctx: &StepContext, s: &mut State, scratch: &mut Scratch) {
    let (p, free) = (ctx.params, ctx.arena.free());
    let rc = &p.config.robot;
    let [lo, hi] = p.config.noise.force;
    // [0, 0] is no noise (and draws nothing); any other interval, even
    // one of a single value (a steady push, a wind), is drawn from — first,
    // robot by robot, from the one stream, so the draws do not depend on
    // how the robots are split among threads.
    let noisy = lo != 0.0 || hi != 0.0;
    let r = &mut scratch.readout;
    let n = s.robots.len();
    if noisy {
        for i in 0..n {
            (r.noise_x[i], r.noise_y[i]) = (s.rng.uniform(lo, hi), s.rng.uniform(lo, hi));
        }
    } else {
        r.noise_x.fill(0.0);
        r.noise_y.fill(0.0);
    }
    let s = &*s;
    let Readout {
        qx,
        qy,
        qvx,
        qvy,
        rep_x,
        rep_y,
        noise_x,
        noise_y,
        fx,
        fy,
        attr_x,
        attr_y,
        damp_x,
        damp_y,
        ..
    } = r;
    let (qx, qy) = (&qx[..], &qy[..]);
    let terms = (!attr_x.is_empty()).then(|| {
        (
            &mut attr_x[..n],
            &mut attr_y[..n],
            &mut damp_x[..n],
            &mut damp_y[..n],
        )
    });
    let view = (&mut fx[..n], &mut fy[..n], terms);
    // Eq. 3.4 writes −F_rep, but F_rep of eq. 3.3 already points away from the
    // obstacle (ê = θ ± π): obstacles must repel, so F_rep is added here.
    for_blocks(ctx.runtime.parallel, view, |first, (fx, fy, mut terms)| {
        for k in 0..fx.len() {
            let i = first + k;
            // Each term is kept for the inspector; the sum is formed in the same
            // order as ever (repulsion, dissipation, noise, link), so the bits of
            // the total do not depend on the keeping.
            let damp = -(rc.kappa * DVec2::new(qvx[i], qvy[i]));
            let mut f = DVec2::new(rep_x[i], rep_y[i]) + damp;
            if noisy {
                f += DVec2::new(noise_x[i], noise_y[i]);
            }
            let base = p.topology.potential(p.topology.leader_class[i]);
            let potential = if s.robots.cap[i].is_leader() {
                base
            } else {
                tracking_potential(p, base)
            };
            let q = DVec2::new(qx[i], qy[i]);
            let pull = match (free, &s.navigator) {
                (Some(free), Some(nav)) if p.topology.target[i] == LEADER => {
                    nav.pull(&free.body, q, s.leader.position)
                }
                _ => None,
            };
            let attr = if let Some(pull) = pull {
                potential.force(pull.distance) * pull.towards
            } else {
                let (dist, dir) = direction(q, link_target(p, s, qx, qy, i));
                -(potential.force(dist) * dir)
            };
            f += attr;
            (fx[k], fy[k]) = (f.x, f.y);
            if let Some((ax, ay, dx, dy)) = &mut terms {
                (ax[k], ay[k]) = (attr.x, attr.y);
                (dx[k], dy[k]) = (damp.x, damp.y);
            }
        }
        0
    });
}

/// Stage 8: every pair link's force, by the pair kernel, added to the base
/// forces. Under Version III with link breaking a robot also drops every link
/// to a robot it does not see on the grid — with or without repulsion, since
/// no repulsion is no clearance there: the link's force, as the kernel would
/// give it, is taken back out.
pub fn pair_forces(ctx: &StepContext, scratch: &mut Scratch) {
    let p = ctx.params;
    pairs::accumulate_split(
        &mut scratch.lanes,
        &p.pair,
        ctx.runtime.backend,
        ctx.runtime.split(),
    );
    let (r, lanes) = (&mut scratch.readout, &scratch.lanes);
    let n = r.fx.len();
    let view = (&mut r.fx[..n], &mut r.fy[..n]);
    for_blocks(ctx.runtime.parallel, view, |first, (fx, fy)| {
        for k in 0..fx.len() {
            fx[k] += f64::from(lanes.fx[first + k]);
            fy[k] += f64::from(lanes.fy[first + k]);
        }
        0
    });
    let t = &p.config.tracking;
    if !(t.mode == TrackingMode::V3 && t.break_links && ctx.arena.free().is_some()) {
        return;
    }
    // O(N²) sight checks: Version III is for formations, not swarms.
    let n = scratch.readout.fx.len();
    for i in 0..n {
        let q = |k: usize| DVec2::new(scratch.readout.qx[k], scratch.readout.qy[k]);
        for j in 0..n {
            // The cheap test first: only a pair that pulls is cast for sight.
            let Some([fx, fy]) = pairs::pair_force(&scratch.lanes, &p.pair, i, j) else {
                continue;
            };
            if drops_unseen(ctx, &scratch.lanes, i, q(i), q(j)) {
                scratch.readout.fx[i] -= f64::from(fx);
                scratch.readout.fy[i] -= f64::from(fy);
            }
        }
    }
}

/// Whether robot `i` at `qi` drops its link to the robot at `qj` for want of
/// line of sight: Version III with link breaking and the corridor between
/// them blocked.
#[must_use]
pub fn drops_unseen(
    ctx: &StepContext,
    lanes: &pairs::PairLanes,
    i: usize,
    qi: DVec2,
    qj: DVec2,
) -> bool {
    let t = &ctx.params.config.tracking;
    match ctx.arena.free() {
        Some(f) if t.mode == TrackingMode::V3 && t.break_links => {
            i < lanes.len() && !f.sees(qi, qj, false)
        }
        _ => false,
    }
}

/// The robots a person steers (a class's students, each at a group's head):
/// each one's force becomes the first-order tracking of its commanded
/// velocity, at the leader's gain (`leader.response`, eq. of the leader's
/// own drive with the robot's mass), plus its obstacle repulsion — its law's
/// pull is set aside, its sensors still keep it off the walls, and the
/// safety filter after this stage still guards it as any law's output.
pub fn steer(ctx: &StepContext, s: &State, scratch: &mut Scratch) {
    let p = ctx.params;
    let (mass, gain) = (p.config.robot.mass, p.config.leader.response);
    let r = &mut scratch.readout;
    for &(i, v) in &s.steered {
        let q_dot = DVec2::new(r.qvx[i], r.qvy[i]);
        let f = mass * gain * (v - q_dot) + DVec2::new(r.rep_x[i], r.rep_y[i]);
        (r.fx[i], r.fy[i]) = (f.x, f.y);
    }
}

/// Stage 9: clamp every force to f_max and advance every robot one step.
/// A robot whose state turns non-finite is put back at rest where it was and
/// counted as a fault; one that would leave the world stops at its edge.
pub fn integrate(ctx: &StepContext, s: &mut State, scratch: &mut Scratch) {
    let p = ctx.params;
    let rc = &p.config.robot;
    let dt = p.config.dt;
    let r = &mut scratch.readout;
    let n = s.robots.len();
    let view = (
        s.robots.motion(),
        &r.fx[..n],
        &r.fy[..n],
        &mut r.ux[..n],
        &mut r.uy[..n],
    );
    let faults = for_blocks(ctx.runtime.parallel, view, |_, (mut m, fx, fy, ux, uy)| {
        let mut faults = 0;
        for k in 0..fx.len() {
            let u = math::clamp_length(DVec2::new(fx[k], fy[k]), rc.f_max);
            (ux[k], uy[k]) = (u.x, u.y);
            let before = m.body(k, p.hp_l);
            let mut body = before;
            body.advance(u / rc.mass, dt, rc.v_max, rc.mass, rc.inertia);
            if !(body.control_point().is_finite() && body.control_velocity().is_finite()) {
                body = before.at_rest();
                faults += 1;
            }
            if let Some(inside) = body.kept_inside(p.world_size) {
                body = inside;
            }
            m.set_body(k, &body);
        }
        faults
    });
    s.faults = s.faults.saturating_add(faults);
}

#[cfg(test)]
mod tests {
    use super::{choose_caps, direction, judge_links, tracking_potential, Stage};
    use crate::base::config::{Config, TrackingMode};
    use crate::model::potential::MIN_DISTANCE;
    use crate::model::tracklog::Cap;
    use crate::step::sim::Simulation;
    use crate::world::bitmap::World;
    use crate::DVec2;
    use alloc::string::String;

    /// An open world of 20 m × 10 m, leader at (10, 5), robots at `robots`.
    fn open(c: &Config, robots: &[DVec2]) -> Simulation {
        let world = crate::world::fixtures::open(200, 100, DVec2::new(10.0, 5.0), robots);
        Simulation::new(c, world).expect("valid")
    }

    /// [`open`]'s world under a hierarchy of one group, whose members are
    /// the first `members` robots (the first of them its head).
    fn one_group(c: &mut Config, robots: &[DVec2], members: usize) -> World {
        c.hierarchy = Some(crate::base::config::HierarchyConfig {
            groups: alloc::vec![alloc::string::String::from("#0080ff")],
            ..crate::base::config::HierarchyConfig::default()
        });
        let mut world = crate::world::fixtures::open(200, 100, DVec2::new(10.0, 5.0), robots);
        for r in &mut world.robots[..members] {
            r.group = Some(0);
        }
        world
    }

    /// One ray, straight ahead, 0.75 m from the body's edge to a wall: F_rep
    /// is eq. 3.3 of that distance, measured from the edge, not the centre.
    #[test]
    fn a_ray_reads_from_the_bodys_edge() {
        let mut c = Config::default();
        c.obstacles.sensor_angles_deg = alloc::vec![0.0];
        let mut world =
            crate::world::fixtures::open(200, 100, DVec2::new(3.0, 5.0), &[DVec2::new(11.0, 5.0)]);
        for row in 0..100 {
            world.grid.set(120, row, true); // the wall's face at x = 12 m
        }
        let sim = Simulation::new(&c, world).expect("valid");
        let want =
            sim.params()
                .robot_ring
                .repulsion_of(12.0 - 11.0 - c.robot.radius, true, DVec2::X);
        let got = sim.robot(0).repulsion;
        assert!(want.x < 0.0, "the test's premise: the wall is in d_l");
        assert!(
            (got - want).length() < 1e-9 * want.length(),
            "{got} against {want}"
        );
    }

    /// A ray is left uncast only when the box from its origin to its end
    /// holds no obstacle: near the world's corner the box of the origin
    /// scaled by the ray (down to y = 0, short of x = 4.5 m) would be
    /// clear, but the ray itself reaches a post 3.75 m on.
    #[test]
    fn a_ray_is_skipped_only_when_its_own_box_is_clear() {
        let mut c = Config::default();
        c.obstacles.sensor_angles_deg = alloc::vec![0.0];
        // 88 rows: four whole tiles of 22 pixels, none cut by the bottom edge.
        let mut world =
            crate::world::fixtures::open(200, 88, DVec2::new(10.0, 6.0), &[DVec2::new(0.5, 5.0)]);
        for row in 35..=39 {
            world.grid.set(45, row, true); // a post at x = 4.5 m around y = 5 m
        }
        let sim = Simulation::new(&c, world).expect("valid");
        let s = sim.scratch();
        assert!(s.readout.ray_hit[0], "the post is within the range");
        let d = 4.5 - 0.5 - c.robot.radius;
        assert!(
            (s.readout.ray_distance[0] - d).abs() < 1e-9,
            "{} m",
            s.readout.ray_distance[0]
        );
    }

    /// While a robot follows the track log its leader link has d0 = 0 and
    /// ξ scaled by `track_xi_scale`; the rest of the link is its own.
    #[test]
    fn the_tracking_link_pulls_to_the_point_itself_and_harder() {
        let mut c = Config::default();
        c.tracking.track_xi_scale = 3.0;
        let sim = open(&c, &[DVec2::new(8.0, 5.0)]);
        let base = crate::model::potential::Potential {
            kind: crate::base::config::PotentialKind::Spring,
            xi: 5.0,
            d0: 2.0,
            d1: 9.0,
            bump_a: Some(7.0),
        };
        let want = crate::model::potential::Potential {
            xi: 15.0,
            d0: 0.0,
            ..base
        };
        assert_eq!(tracking_potential(sim.params(), base), want);
    }

    /// A robot of a hierarchy group is pulled to its group leader's control
    /// point; the group leader, to the operator's leader; and the link's
    /// dissipation opposes each control point's velocity (−κ q̇).
    #[test]
    fn a_group_robot_follows_its_group_leader_and_damping_opposes_motion() {
        let mut c = Config::default();
        let world = one_group(
            &mut c,
            &[
                DVec2::new(6.0, 5.0),
                DVec2::new(4.0, 3.0),
                DVec2::new(14.0, 7.0),
            ],
            2,
        );
        let mut sim = Simulation::new(&c, world).expect("valid");
        assert_eq!(sim.topology().target, [0, 1, 0], "the test's premise");
        assert_eq!(
            sim.attraction_point(1),
            DVec2::new(6.0, 5.0),
            "its group leader"
        );
        assert_eq!(sim.attraction_point(0), DVec2::new(10.0, 5.0), "the leader");
        sim.set_leader_velocity(DVec2::new(1.0, 0.5));
        sim.run(30);
        let qv: alloc::vec::Vec<DVec2> = (0..3)
            .map(|i| DVec2::new(sim.readout().qvx[i], sim.readout().qvy[i]))
            .collect();
        sim.step();
        let kappa = c.robot.kappa;
        for (i, v) in qv.iter().enumerate() {
            let damp = DVec2::new(sim.readout().damp_x[i], sim.readout().damp_y[i]);
            assert!(v.length() > 1e-3, "robot {i} moves");
            assert_eq!(damp, -(kappa * *v), "robot {i}");
        }
    }

    /// Off the track log a robot's one-way link pulls it straight at its
    /// target, with the link's force at their distance (eq. 2.13's −f q̂).
    #[test]
    fn the_one_way_link_pulls_straight_at_the_leader() {
        let c = Config::default();
        let mut sim = open(&c, &[DVec2::new(2.0, 3.0)]);
        let q = DVec2::new(sim.readout().qx[0], sim.readout().qy[0]);
        sim.step();
        let link = sim.topology().potential(sim.topology().leader_class[0]);
        // 10 m from the leader at (10, 5), past d0 = 6 m: attracted.
        let d = (DVec2::new(10.0, 5.0) - q).length();
        let want = link.force(d) * (DVec2::new(10.0, 5.0) - q) / d;
        let attr = DVec2::new(sim.readout().attr_x[0], sim.readout().attr_y[0]);
        assert!(want.x > 0.0 && want.y > 0.0, "the test's premise: {want}");
        assert!((attr - want).length() < 1e-12, "{attr} against {want}");
    }

    /// Under navigation the link to the operator's leader pulls down the
    /// field, with the link's force at the geodesic distance; a group's
    /// robot still follows its group leader in a straight line.
    #[test]
    fn under_navigation_only_links_to_the_leader_pull_down_the_field() {
        let mut c = Config::default();
        c.tracking.mode = TrackingMode::Navigation;
        let mut world = one_group(&mut c, &[DVec2::new(4.0, 5.0), DVec2::new(2.0, 3.0)], 2);
        for row in 20..90 {
            world.grid.set(70, row, true); // a wall at x = 7 m, y = 1…8 m
        }
        let mut sim = Simulation::new(&c, world).expect("valid");
        assert_eq!(sim.topology().target, [0, 1], "the test's premise");
        let q = |sim: &Simulation, i: usize| DVec2::new(sim.readout().qx[i], sim.readout().qy[i]);
        let (q0, q1) = (q(&sim, 0), q(&sim, 1));
        sim.step();
        // The leader's stage runs first: the pull is to where it is now.
        let attr = |i: usize| DVec2::new(sim.readout().attr_x[i], sim.readout().attr_y[i]);
        let t = sim.topology();
        let free = sim.free_space().expect("navigation has its free space");
        let nav = sim.state().navigator.as_ref().expect("a field");
        let pull = nav
            .pull(&free.body, q0, sim.leader().position)
            .expect("a way round");
        let want = t.potential(t.leader_class[0]).force(pull.distance) * pull.towards;
        assert!(pull.distance > 6.5, "round the wall: {}", pull.distance);
        assert!(
            (attr(0) - want).length() < 1e-12,
            "{} against {want}",
            attr(0)
        );
        let d = (q0 - q1).length();
        let straight = t.potential(t.leader_class[1]).force(d) * (q0 - q1) / d;
        assert!(
            (attr(1) - straight).length() < 1e-12,
            "{} against {straight}",
            attr(1)
        );
        assert!(
            straight.length() > 1e-6 && want.length() > 1e-6,
            "both pull"
        );
    }

    /// Each robot's repulsion direction, for link breaking: the unit vector
    /// of F_rep; no judgement without repulsion, with a non-finite one, or
    /// with link breaking off.
    #[test]
    fn links_are_judged_along_the_unit_repulsion() {
        let mut c = Config::default();
        c.tracking.break_links = true;
        let robots = [
            DVec2::new(8.0, 5.0),
            DVec2::new(12.0, 5.0),
            DVec2::new(10.0, 7.0),
        ];
        let sim = open(&c, &robots);
        let mut scratch = sim.scratch().clone();
        scratch.readout.rep_x[..3].copy_from_slice(&[3.0, 0.0, f64::INFINITY]);
        scratch.readout.rep_y[..3].copy_from_slice(&[-4.0, 0.0, 0.0]);
        judge_links(&sim.context(), &mut scratch);
        let l = &scratch.lanes;
        assert_eq!((l.rx[0], l.ry[0], l.judges[0]), (0.6, -0.8, 1.0));
        for i in 1..3 {
            assert_eq!(
                (l.rx[i], l.ry[i], l.judges[i]),
                (0.0, 0.0, 0.0),
                "robot {i}"
            );
        }
        assert_eq!((l.x[1], l.y[1]), (12.0, 5.0), "the control points, in f32");
        c.tracking.break_links = false;
        let sim = open(&c, &robots);
        let mut off = scratch.clone();
        judge_links(&sim.context(), &mut off);
        assert_eq!(off.lanes.judges[0], 0.0, "link breaking off");
    }

    /// Version III's deadlock rule in the stage: a robot closer than two body
    /// radii to its CAP rests on it and is no longer held by the cone, so it
    /// rolls on up the track; one further off, pushed away from every newer
    /// point, keeps its CAP — unless the push is weaker than
    /// `v3_min_repulsion`.
    #[test]
    fn under_version_three_a_robot_resting_on_its_cap_rolls_on() {
        let mut c = Config::default();
        c.tracking.mode = TrackingMode::V3;
        let mut sim = open(&c, &[DVec2::new(2.0, 5.0)]);
        // The leader drives from (10, 5) to (15, 5): samples every 0.25 m.
        sim.set_leader_velocity(DVec2::new(2.0, 0.0));
        sim.run(250);
        let (oldest, at) = sim.track().samples().last().expect("a log");
        assert_eq!(at, DVec2::new(10.0, 5.0));
        assert!(sim.free_space().is_some(), "Version III has its free space");
        // Pushed towards −x, away from every newer point.
        let cap_from = |x: f64, push: f64| {
            let mut state = sim.state().clone();
            let mut scratch = sim.scratch().clone();
            state.robots.cap[0] = Cap::Sample(oldest);
            (scratch.readout.qx[0], scratch.readout.qy[0]) = (x, 5.0);
            (scratch.readout.rep_x[0], scratch.readout.rep_y[0]) = (-push, 0.0);
            choose_caps(&sim.context(), &mut state, &scratch);
            state.robots.cap[0]
        };
        // 2 r = 0.5 m: 0.4 m off the CAP it rests there; 0.5 m or 0.8 m off
        // it does not.
        assert_eq!(
            cap_from(9.6, 5.0),
            Cap::Leader,
            "resting: the cone no longer holds it"
        );
        assert_eq!(
            cap_from(9.5, 5.0),
            Cap::Sample(oldest),
            "0.5 m off: held by the cone"
        );
        assert_eq!(
            cap_from(9.2, 5.0),
            Cap::Sample(oldest),
            "0.8 m off: held by the cone"
        );
        // A push weaker than v3_min_repulsion = 0.5 N leaves the cone out; one
        // of exactly 0.5 N does not.
        assert_eq!(cap_from(9.2, 0.499), Cap::Leader, "a weak push");
        assert_eq!(cap_from(9.2, 0.5), Cap::Sample(oldest), "0.5 N holds it");
    }

    #[test]
    fn direction_falls_back_only_below_the_minimum_distance() {
        let a = DVec2::new(3.0, 4.0);
        assert_eq!(
            direction(a, a),
            (MIN_DISTANCE, DVec2::X),
            "coincident bodies"
        );
        let near = a + DVec2::new(0.0, MIN_DISTANCE / 2.0);
        assert_eq!(
            direction(near, a),
            (MIN_DISTANCE, DVec2::X),
            "closer than the minimum"
        );
        let inf = DVec2::new(f64::INFINITY, 0.0);
        assert_eq!(direction(inf, a), (MIN_DISTANCE, DVec2::X), "not finite");
        // At exactly the minimum, a real direction.
        let at = DVec2::new(0.0, MIN_DISTANCE);
        assert_eq!(
            crate::base::math::length(at),
            MIN_DISTANCE,
            "the test's premise"
        );
        assert_eq!(direction(at, DVec2::ZERO), (MIN_DISTANCE, DVec2::Y));
        assert_eq!(
            direction(DVec2::new(0.0, 2.0), DVec2::ZERO),
            (2.0, DVec2::Y)
        );
    }

    #[test]
    fn each_stage_reports_under_its_own_name_in_snake_case() {
        for stage in Stage::ALL {
            let mut snake = String::new();
            for (i, c) in alloc::format!("{stage:?}").chars().enumerate() {
                if c.is_ascii_uppercase() && i > 0 {
                    snake.push('_');
                }
                snake.push(c.to_ascii_lowercase());
            }
            assert_eq!(stage.name(), snake, "{stage:?}");
        }
    }
}
