//! The controller's stages: *hear* (the communication model's lists),
//! *control* (every law but the thesis' kernel path, called per robot
//! through the seam of [`crate::model::control`]) and *safety* (the filter
//! between any law and the motors). The thesis' law with every neighbour
//! heard at once keeps its own stages (links, base forces, pair forces), so
//! its bits do not change.

use alloc::boxed::Box;
use glam::DVec2;

use crate::base::config::{Config, ConfigError, RobotKind};
use crate::base::controls::{ControllerKind, SafetyFilter};
use crate::base::limits::Exceeded;
use crate::base::math;
use crate::model::control::flocking::Flocking;
use crate::model::control::potential::PotentialLaw;
use crate::model::control::rigidity::Rigidity;
#[cfg(feature = "script")]
use crate::model::control::script::ScriptLaw;
use crate::model::control::shape::Peer;
use crate::model::control::{Goal, Heard, Law, Me};
use crate::model::formation::{Topology, LEADER};
use crate::model::safety::{filter, FilterParams};
use crate::step::comms::Listen;
use crate::step::context::StepContext;
use crate::step::readout::Readout;
use crate::step::scratch::Scratch;
use crate::step::state::{Halt, State};

/// The followers' law, built once from the scenario.
#[derive(Clone, Debug)]
pub enum Controller {
    /// The thesis' law on the pair kernel: every neighbour heard at once.
    Kernel,
    /// The thesis' law through the seam, over the neighbours heard.
    Potential(Box<PotentialLaw>),
    /// Olfati-Saber's flocking.
    Flocking(Box<Flocking>),
    /// Distance-based formation control on a rigid graph.
    Rigidity(Box<Rigidity>),
    /// A law written in Rhai, and how far away a neighbour matters to it.
    #[cfg(feature = "script")]
    Script(Box<ScriptLaw>, f64),
    /// The host's forces ([`crate::sim::Simulation::set_forces`]). Nobody
    /// listens for it (the host knows where every robot is); a safety
    /// filter listens for itself.
    External,
}

impl Controller {
    /// The law `config` asks for, for `topology`'s robots.
    ///
    /// # Errors
    /// A law the scenario cannot build (its key named): a shape that does
    /// not fit the robots, a script that does not compile.
    pub fn new(config: &Config, topology: &Topology) -> Result<Self, ConfigError> {
        let t = &config.tracking;
        match config.controller.kind {
            ControllerKind::Potential if config.comms.is_ideal() => Ok(Self::Kernel),
            ControllerKind::Potential => Ok(Self::Potential(Box::new(PotentialLaw {
                topology: topology.clone(),
                kappa: config.robot.kappa,
                track_xi_scale: t.track_xi_scale,
                break_links: t.break_links,
                xi_max: t.xi_max1,
            }))),
            ControllerKind::Flocking => Ok(Self::Flocking(Box::new(Flocking::from_config(config)))),
            ControllerKind::Rigidity => Ok(Self::Rigidity(Box::new(Rigidity::from_config(
                config,
                topology.len(),
            )?))),
            ControllerKind::Script => script(config),
            ControllerKind::External => Ok(Self::External),
        }
    }

    /// The law called per robot, unless the kernel runs or the host
    /// gives the forces.
    fn law(&self) -> Option<&dyn Law> {
        match self {
            Self::Kernel | Self::External => None,
            Self::Potential(l) => Some(&**l),
            Self::Flocking(l) => Some(&**l),
            Self::Rigidity(l) => Some(&**l),
            #[cfg(feature = "script")]
            Self::Script(l, _) => Some(&**l),
        }
    }

    /// How far away a neighbour matters to the law, metres (the rigidity
    /// law listens for its graph instead).
    #[must_use]
    pub fn reach(&self) -> f64 {
        match self {
            Self::Kernel | Self::Rigidity(_) => 0.0,
            Self::Potential(l) => {
                let t = &l.topology;
                t.potentials.iter().map(|p| p.d1).fold(0.0, f64::max)
            }
            Self::Flocking(l) => l.r(),
            #[cfg(feature = "script")]
            Self::Script(_, reach) => *reach,
            Self::External => 0.0,
        }
    }

    /// The robots robot `i` listens for wherever they are (a fixed graph).
    #[must_use]
    pub fn graph(&self, i: usize) -> &[usize] {
        match self {
            Self::Rigidity(l) => l.formation().robot_neighbours(i),
            _ => &[],
        }
    }

    /// The distances the law means to hold between robots, as (robot,
    /// robot, metres), when it holds a fixed set (the rigidity law's graph).
    #[must_use]
    pub fn desired_distances(&self) -> Option<alloc::vec::Vec<(usize, usize, f64)>> {
        let Self::Rigidity(l) = self else {
            return None;
        };
        Some(
            l.formation()
                .edges()
                .iter()
                .filter_map(|e| match (e.a, e.b) {
                    (Peer::Robot(a), Peer::Robot(b)) => Some((a, b, e.distance)),
                    _ => None,
                })
                .collect(),
        )
    }

    /// Whether the step runs the kernel's stages rather than the seam's.
    #[must_use]
    pub fn is_kernel(&self) -> bool {
        matches!(self, Self::Kernel)
    }

    /// Whether the host gives the forces.
    #[must_use]
    pub fn is_external(&self) -> bool {
        matches!(self, Self::External)
    }
}

/// The script law of `config`: its text compiled, heard within the radio's
/// range or else the vehicle link's d1.
fn script(config: &Config) -> Result<Controller, ConfigError> {
    #[cfg(feature = "script")]
    {
        let Some(source) = config.controller.source.as_deref() else {
            // Named on the kind: a script law was chosen without a law to run.
            return Err(ConfigError::new(
                "controller.kind",
                "the script law needs its text: set controller.script to a \
                 Rhai file, or controller.source to the law itself"
                    .into(),
                "a lei em script precisa do seu texto: indique em controller.script um \
                 ficheiro Rhai, ou em controller.source a própria lei"
                    .into(),
            ));
        };
        let law = ScriptLaw::compile(source).map_err(|e| {
            let key = if config.controller.script.is_some() {
                "controller.script"
            } else {
                "controller.source"
            };
            // Rhai's own words, in English in either language.
            ConfigError::new(key, alloc::format!("{e}"), alloc::format!("{e}"))
        })?;
        let reach = config.comms.range_m.unwrap_or(config.potential.vehicle.d1);
        Ok(Controller::Script(Box::new(law), reach))
    }
    #[cfg(not(feature = "script"))]
    {
        let _ = config;
        Err(ConfigError::new(
            "controller.kind",
            "this build of Formica has no script support (the core's `script` feature)".into(),
            "esta versão do Formica não suporta scripts (a funcionalidade `script` do núcleo)"
                .into(),
        ))
    }
}

/// Robot `i` as it knows itself, from the state and this step's readout.
fn me<'a>(ctx: &StepContext<'a>, s: &State, r: &'a Readout, i: usize) -> Me<'a> {
    let p = ctx.params;
    let rc = &p.config.robot;
    let sensors = p.robot_ring.bearings.len();
    let rays = i * sensors..(i + 1) * sensors;
    let offset = match s.robots.kind[i] {
        RobotKind::Holonomic => 0.0,
        RobotKind::Differential => p.hp_l,
    };
    Me {
        index: i,
        position: DVec2::new(r.qx[i], r.qy[i]),
        velocity: DVec2::new(r.qvx[i], r.qvy[i]),
        center: DVec2::new(s.robots.x[i], s.robots.y[i]),
        heading: s.robots.theta[i],
        radius: rc.radius + offset,
        body_radius: rc.radius,
        mass: rc.mass,
        f_max: rc.f_max,
        v_max: rc.v_max,
        bearings: &p.robot_ring.bearings,
        distances: &r.ray_distance[rays.clone()],
        hits: &r.ray_hit[rays],
        range: p.robot_ring.range,
        repulsion: DVec2::new(r.rep_x[i], r.rep_y[i]),
    }
}

/// What robot `i` follows: its attraction point, or under navigation the
/// point as far down the field's descent as the geodesic distance.
fn goal(ctx: &StepContext, s: &State, r: &Readout, i: usize) -> Goal {
    let p = ctx.params;
    let target = p.topology.target[i];
    let q = DVec2::new(r.qx[i], r.qy[i]);
    let pull = match (ctx.arena.free(), &s.navigator) {
        (Some(free), Some(nav)) if target == LEADER => nav.pull(&free.body, q, s.leader.position),
        _ => None,
    };
    let (position, velocity) = match target {
        LEADER => (
            pull.map_or_else(
                || s.track.position(s.robots.cap[i], s.leader.position),
                |pull| q + pull.distance * pull.towards,
            ),
            s.leader.velocity,
        ),
        t => (
            DVec2::new(r.qx[t - 1], r.qy[t - 1]),
            DVec2::new(r.qvx[t - 1], r.qvy[t - 1]),
        ),
    };
    Goal {
        position,
        velocity,
        is_leader: target == LEADER,
        on_track: !s.robots.cap[i].is_leader(),
    }
}

/// Stage *hear*: who hears whom this step, when anyone listens — a law
/// through the seam, or a safety filter. Runs before the step changes
/// anything, so a refusal leaves the state as it was.
///
/// # Errors
/// When more neighbours would be heard than the bound.
pub fn hear(ctx: &StepContext, s: &mut State, scratch: &mut Scratch) -> Result<(), Exceeded> {
    let p = ctx.params;
    let Readout {
        qx,
        qy,
        qvx,
        qvy,
        hearing,
        ..
    } = &mut scratch.readout;
    if !p.listens() {
        hearing.clear();
        return Ok(());
    }
    let rc = &p.config.robot;
    let graph = |i: usize| p.controller.graph(i);
    let listen = Listen {
        config: &p.config.comms,
        seed: p.config.seed,
        step: s.step,
        reach: p.listen_reach(max_speed(qvx, qvy)),
        graph: &graph,
        kinds: &s.robots.kind,
        radius: rc.radius,
        hp_l: p.hp_l,
    };
    let now = (0..qx.len()).map(|i| (DVec2::new(qx[i], qy[i]), DVec2::new(qvx[i], qvy[i])));
    s.comms.listen(&listen, now, hearing)
}

/// Stage *control*: every robot's force from its law, plus the random
/// force, when the law runs through the seam. A law that fails on a robot
/// gives that robot nothing but the random force this step, and the run
/// stops after the step, saying which robot and why.
pub fn control(ctx: &StepContext, s: &mut State, scratch: &mut Scratch) {
    let p = ctx.params;
    let law = p.controller.law();
    let external = p.controller.is_external();
    if law.is_none() && !external {
        return;
    }
    let [lo, hi] = p.config.noise.force;
    let noisy = lo != 0.0 || hi != 0.0;
    for i in 0..s.robots.len() {
        let r = &scratch.readout;
        // Once the law has failed the run stops after this step: the
        // other robots are not made to fail too (an endless law would
        // spend its operations limit on every one of them).
        let f = match law {
            _ if s.halted.is_some() => Ok(DVec2::ZERO),
            Some(law) => law.control(&me(ctx, s, r, i), r.hearing.of(i), &goal(ctx, s, r, i)),
            // The host's force, or none; a force that is not finite is none.
            None => Ok(scratch
                .commands
                .get(i)
                .copied()
                .filter(|f| f.is_finite())
                .unwrap_or(DVec2::ZERO)),
        };
        let f = match f {
            Ok(f) => f,
            Err(error) => {
                if s.halted.is_none() {
                    s.halted = Some(Halt::Law { robot: i, error });
                }
                DVec2::ZERO
            }
        };
        let noise = if noisy {
            DVec2::new(s.rng.uniform(lo, hi), s.rng.uniform(lo, hi))
        } else {
            DVec2::ZERO
        };
        let r = &mut scratch.readout;
        if r.kept.law {
            (r.law_x[i], r.law_y[i]) = (f.x, f.y);
        }
        if r.kept.noise {
            (r.noise_x[i], r.noise_y[i]) = (noise.x, noise.y);
        }
        if r.kept.terms {
            (r.attr_x[i], r.attr_y[i], r.damp_x[i], r.damp_y[i]) = (0.0, 0.0, 0.0, 0.0);
        }
        let total = if noisy { f + noise } else { f };
        (r.fx[i], r.fy[i]) = (total.x, total.y);
    }
}

/// Stage *safety*: the filter between the force (the law's plus the
/// random force) and the motors. Each robot's force becomes the one nearest
/// it that the filter allows against the neighbours it heard within the
/// filter's reach, the leader (a body that does not cooperate, unless
/// virtual) and its rays' hits; `fx`, `fy` then hold the filtered force and
/// `safety_x`, `safety_y` what the filter changed. Without a filter nothing
/// is touched.
pub fn safety(ctx: &StepContext, s: &mut State, scratch: &mut Scratch) {
    let p = ctx.params;
    let kind = p.config.safety.filter;
    if kind == SafetyFilter::None {
        return;
    }
    let fp = FilterParams::new(&p.config.safety, p.config.dt);
    let leader = (!p.config.leader.is_virtual).then_some(Heard {
        index: usize::MAX,
        position: s.leader.position,
        velocity: s.leader.velocity,
        radius: p.config.robot.radius,
        age: 0,
    });
    let reach = p.safety_reach(max_speed(&scratch.readout.qvx, &scratch.readout.qvy));
    let (mut lines, mut near) = (
        core::mem::take(&mut scratch.lines),
        core::mem::take(&mut scratch.near),
    );
    for i in 0..s.robots.len() {
        let r = &scratch.readout;
        let nominal = DVec2::new(r.fx[i], r.fy[i]);
        let out = {
            let me = me(ctx, s, r, i);
            near.clear();
            near.extend(
                r.hearing
                    .of(i)
                    .iter()
                    .filter(|h| math::length(h.position - me.position) <= reach),
            );
            if kind == SafetyFilter::Orca {
                nearest(
                    &mut near,
                    me.position,
                    p.config.safety.max_neighbors as usize,
                );
            }
            filter(kind, &me, &near, leader.as_ref(), nominal, &fp, &mut lines)
        };
        s.safety.interventions = s
            .safety
            .interventions
            .saturating_add(u64::from(out.intervened));
        s.safety.infeasible = s
            .safety
            .infeasible
            .saturating_add(u64::from(out.infeasible));
        let r = &mut scratch.readout;
        let change = out.force - nominal;
        if r.kept.safety {
            (r.safety_x[i], r.safety_y[i]) = (change.x, change.y);
        }
        (r.fx[i], r.fy[i]) = (out.force.x, out.force.y);
    }
    (scratch.lines, scratch.near) = (lines, near);
}

/// Keeps the `k` neighbours nearest `q` (ties by index), in index order:
/// RVO2's `maxNeighbors`.
fn nearest(near: &mut alloc::vec::Vec<Heard>, q: DVec2, k: usize) {
    if near.len() <= k {
        return;
    }
    let key = |h: &Heard| (math::length(h.position - q), h.index);
    near.sort_unstable_by(|a, b| {
        key(a)
            .partial_cmp(&key(b))
            .unwrap_or(core::cmp::Ordering::Equal)
    });
    near.truncate(k);
    near.sort_unstable_by_key(|h| h.index);
}

/// The fastest control point now, m/s: how far a neighbour can matter to
/// a safety filter depends on the speeds the robots have, not the fastest
/// they could have.
#[must_use]
pub fn max_speed(qvx: &[f64], qvy: &[f64]) -> f64 {
    qvx.iter()
        .zip(qvy)
        .map(|(x, y)| math::length(DVec2::new(*x, *y)))
        .fold(0.0, f64::max)
}
