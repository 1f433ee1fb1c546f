//! The simulation's state as structure-of-arrays — one flat array per
//! quantity — plus the leader, the track log, the random stream and the step
//! count. Nothing here is derived: parameters live in [`crate::step::params`],
//! per-step buffers in [`crate::step::scratch`].

use alloc::vec::Vec;
use glam::DVec2;

use crate::base::config::RobotKind;
use crate::base::lang::{Explain, Lang};
use crate::base::rng::Rng;
use crate::model::body::{Body, DiffState};
use crate::model::leader::Leader;
use crate::model::tracklog::{Cap, TrackLog};

/// Every follower, one array per quantity, indexed by robot.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Robots {
    /// Locomotion.
    pub kind: Vec<RobotKind>,
    /// Hierarchy group painted, if any.
    pub group: Vec<Option<u8>>,
    /// Centre of the body disc (the wheel axis of a differential robot), x.
    pub x: Vec<f64>,
    /// Centre, y.
    pub y: Vec<f64>,
    /// Velocity of a holonomic robot's centre, x (0 for a differential robot).
    pub vx: Vec<f64>,
    /// Velocity of a holonomic robot's centre, y.
    pub vy: Vec<f64>,
    /// Heading θ of a differential robot, radians (0 for a holonomic robot).
    pub theta: Vec<f64>,
    /// Linear speed v of a differential robot along its heading.
    pub v: Vec<f64>,
    /// Angular speed ω of a differential robot.
    pub omega: Vec<f64>,
    /// Current attraction point of the link to the operator's leader.
    pub cap: Vec<Cap>,
}

impl Robots {
    /// Number of robots.
    #[must_use]
    pub fn len(&self) -> usize {
        self.kind.len()
    }

    /// Whether there is no robot.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.kind.is_empty()
    }

    /// Whether these robots, read from a snapshot, are `fresh`'s (the
    /// world's, as built): the same count, kinds and groups, every quantity
    /// one entry per robot.
    #[must_use]
    pub fn fits(&self, fresh: &Self) -> bool {
        let n = fresh.len();
        self.kind == fresh.kind
            && self.group == fresh.group
            && [
                &self.x,
                &self.y,
                &self.vx,
                &self.vy,
                &self.theta,
                &self.v,
                &self.omega,
            ]
            .iter()
            .all(|q| q.len() == n)
            && self.cap.len() == n
    }

    /// Room for `n` robots, exactly: a swarm built once is not given a
    /// doubling's slack in each of its arrays.
    #[must_use]
    pub fn with_capacity(n: usize) -> Self {
        Self {
            kind: Vec::with_capacity(n),
            group: Vec::with_capacity(n),
            x: Vec::with_capacity(n),
            y: Vec::with_capacity(n),
            vx: Vec::with_capacity(n),
            vy: Vec::with_capacity(n),
            theta: Vec::with_capacity(n),
            v: Vec::with_capacity(n),
            omega: Vec::with_capacity(n),
            cap: Vec::with_capacity(n),
        }
    }

    /// Adds a robot at rest.
    pub fn push(&mut self, kind: RobotKind, group: Option<u8>, center: DVec2, heading: f64) {
        self.kind.push(kind);
        self.group.push(group);
        self.x.push(center.x);
        self.y.push(center.y);
        self.vx.push(0.0);
        self.vy.push(0.0);
        self.theta.push(if kind == RobotKind::Differential {
            heading
        } else {
            0.0
        });
        self.v.push(0.0);
        self.omega.push(0.0);
        self.cap.push(Cap::Leader);
    }

    /// Robot `i` as a [`Body`], with holonomic-point offset `l`.
    #[must_use]
    pub fn body(&self, i: usize, l: f64) -> Body {
        body_of(
            self.kind[i],
            [
                self.x[i],
                self.y[i],
                self.vx[i],
                self.vy[i],
                self.theta[i],
                self.v[i],
                self.omega[i],
            ],
            l,
        )
    }

    /// Writes `body` back as robot `i`'s state (its kind does not change).
    pub fn set_body(&mut self, i: usize, body: &Body) {
        self.motion().set_body(i, body);
    }

    /// Every robot's motion, borrowed to be split into blocks of robots.
    pub(crate) fn motion(&mut self) -> Motion<'_> {
        Motion {
            kind: &self.kind,
            x: &mut self.x,
            y: &mut self.y,
            vx: &mut self.vx,
            vy: &mut self.vy,
            theta: &mut self.theta,
            v: &mut self.v,
            omega: &mut self.omega,
        }
    }
}

/// A [`Body`] of `kind` from (x, y, vx, vy, θ, v, ω).
fn body_of(kind: RobotKind, [x, y, vx, vy, theta, v, omega]: [f64; 7], l: f64) -> Body {
    match kind {
        RobotKind::Holonomic => Body::Holonomic {
            position: DVec2::new(x, y),
            velocity: DVec2::new(vx, vy),
        },
        RobotKind::Differential => Body::Differential {
            state: DiffState {
                center: DVec2::new(x, y),
                theta,
                v,
                omega,
            },
            l,
        },
    }
}

/// The motion of a run of robots (their kinds read, the rest written),
/// borrowed from [`Robots`]: what integration changes, split into blocks.
pub(crate) struct Motion<'a> {
    kind: &'a [RobotKind],
    x: &'a mut [f64],
    y: &'a mut [f64],
    vx: &'a mut [f64],
    vy: &'a mut [f64],
    theta: &'a mut [f64],
    v: &'a mut [f64],
    omega: &'a mut [f64],
}

impl Motion<'_> {
    /// The run's `k`-th robot as a [`Body`], with holonomic-point offset `l`.
    pub(crate) fn body(&self, k: usize, l: f64) -> Body {
        body_of(
            self.kind[k],
            [
                self.x[k],
                self.y[k],
                self.vx[k],
                self.vy[k],
                self.theta[k],
                self.v[k],
                self.omega[k],
            ],
            l,
        )
    }

    /// Writes `body` back as the run's `k`-th robot (its kind does not change).
    pub(crate) fn set_body(&mut self, k: usize, body: &Body) {
        match body {
            Body::Holonomic { position, velocity } => {
                (self.x[k], self.y[k]) = (position.x, position.y);
                (self.vx[k], self.vy[k]) = (velocity.x, velocity.y);
            }
            Body::Differential { state, .. } => {
                (self.x[k], self.y[k]) = (state.center.x, state.center.y);
                (self.theta[k], self.v[k], self.omega[k]) = (state.theta, state.v, state.omega);
            }
        }
    }
}

impl crate::base::blocks::Split for Motion<'_> {
    fn len(&self) -> usize {
        self.kind.len()
    }
    fn split_at(self, mid: usize) -> (Self, Self) {
        let (kind, kind_b) = self.kind.split_at(mid);
        let (x, x_b) = self.x.split_at_mut(mid);
        let (y, y_b) = self.y.split_at_mut(mid);
        let (vx, vx_b) = self.vx.split_at_mut(mid);
        let (vy, vy_b) = self.vy.split_at_mut(mid);
        let (theta, theta_b) = self.theta.split_at_mut(mid);
        let (v, v_b) = self.v.split_at_mut(mid);
        let (omega, omega_b) = self.omega.split_at_mut(mid);
        (
            Motion {
                kind,
                x,
                y,
                vx,
                vy,
                theta,
                v,
                omega,
            },
            Motion {
                kind: kind_b,
                x: x_b,
                y: y_b,
                vx: vx_b,
                vy: vy_b,
                theta: theta_b,
                v: v_b,
                omega: omega_b,
            },
        )
    }
}

/// Everything that evolves.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct State {
    /// The operator's leader.
    pub leader: Leader,
    /// The followers.
    pub robots: Robots,
    /// The leader's logged track.
    pub track: TrackLog,
    /// The random forces' stream.
    pub rng: Rng,
    /// Steps taken.
    pub step: u64,
    /// Robots whose state became non-finite and was put back at rest where it last was.
    pub faults: u64,
    /// The navigation field and its wavefront (only in `tracking.mode = "navigation"`):
    /// state, because its time-sliced computation runs on from step to step.
    pub navigator: Option<crate::world::navigation::Navigator>,
    /// Why the run stopped: a step refused because the robots gathered
    /// so closely that the next pass would examine more pairs (or hear more
    /// neighbours) than the bound, or a control law that failed. Cleared by
    /// a change of parameters, which may resolve it.
    pub halted: Option<Halt>,
    /// The communication model's memory (latency frames, losing links).
    pub comms: crate::step::comms::Comms,
    /// What the safety filter did over the run.
    pub safety: SafetyCounts,
    /// The robots a person steers, with the velocity each is commanded
    /// (m/s), in robot order: [`crate::step::stages::steer`] gives them a
    /// force that tracks it in place of their law's.
    pub steered: Vec<(usize, DVec2)>,
}

impl State {
    /// Whether this state, read from a snapshot, can go on in the world
    /// (`world` metres wide and high) and under the parameters `fresh` was
    /// built from (a state at step 0 of them): the world's robots, a track log, navigation field and
    /// radio memory of the same shape, steered robots that exist. A state
    /// that fits cannot make a step index out of its arrays, and its
    /// bodies stand in the world with finite speeds, as a run's do; its
    /// other numbers are its own (its counters saturate).
    ///
    /// # Errors
    /// What does not fit, in words.
    pub fn fits(&self, fresh: &Self, world: DVec2) -> Result<(), Misfit> {
        if !self.robots.fits(&fresh.robots) {
            return Err(Misfit::Robots);
        }
        // A run keeps every body in its world and every speed finite (a
        // fault puts one back at rest); a snapshot's must be so too, and a
        // world's width of margin leaves room for a body at its edge.
        let inside = |x: f64, y: f64| {
            (-world.x..=2.0 * world.x).contains(&x) && (-world.y..=2.0 * world.y).contains(&y)
        };
        let r = &self.robots;
        let l = &self.leader;
        if !inside(l.position.x, l.position.y)
            || !l.velocity.is_finite()
            || (0..r.len()).any(|i| {
                !inside(r.x[i], r.y[i])
                    || ![r.vx[i], r.vy[i], r.theta[i], r.v[i], r.omega[i]]
                        .iter()
                        .all(|q| q.is_finite())
            })
        {
            return Err(Misfit::Bodies);
        }
        if !self.track.fits(&fresh.track) {
            return Err(Misfit::TrackLog);
        }
        let navigator = match (&self.navigator, &fresh.navigator) {
            (Some(a), Some(b)) => a.fits(b),
            (a, b) => a.is_none() && b.is_none(),
        };
        if !navigator {
            return Err(Misfit::Navigation);
        }
        if !self.comms.fits(&fresh.comms) {
            return Err(Misfit::Comms);
        }
        let n = self.robots.len();
        if !self.steered.windows(2).all(|w| w[0].0 < w[1].0)
            || self.steered.iter().any(|&(i, v)| i >= n || !v.is_finite())
        {
            return Err(Misfit::Steered);
        }
        if let Some(Halt::Law { robot, .. }) = &self.halted {
            if *robot >= n {
                return Err(Misfit::Robots);
            }
        }
        if let crate::model::leader::Drive::Path { waypoints, next } = &self.leader.drive {
            if *next > waypoints.len() {
                return Err(Misfit::Route);
            }
        }
        Ok(())
    }
}

/// What of a snapshot's state does not fit the world it was opened in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Misfit {
    /// Another count, kind or group of robots, or a quantity not one per robot.
    Robots,
    /// A body outside its world, or a speed or heading that is no finite number.
    Bodies,
    /// A track log of another capacity or spacing, or samples out of order.
    TrackLog,
    /// A navigation field of another grid or tuning, or none where one runs.
    Navigation,
    /// The communication model's frames or losing links of another shape.
    Comms,
    /// A steered robot that does not exist, twice, or with no finite velocity.
    Steered,
    /// A route's next waypoint past its end.
    Route,
    /// A snapshot past the step its recording ends at.
    PastEnd,
    /// A run taken on elsewhere that comes back at a step before this
    /// one's ([`crate::exchange::session::Session::adopt`]).
    Earlier,
}

impl core::fmt::Display for Misfit {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.explain(Lang::En))
    }
}

impl Explain for Misfit {
    fn explain(&self, lang: Lang) -> alloc::string::String {
        let (en, pt) = match self {
            Self::Robots => (
                "its robots are not the world's",
                "os seus robôs não são os do mundo",
            ),
            Self::Bodies => (
                "a body stands outside the world or moves at no finite speed",
                "um corpo está fora do mundo ou move-se a uma velocidade que não é finita",
            ),
            Self::TrackLog => (
                "its leader's track log is not one these parameters keep",
                "o registo do percurso do líder não é um que estes parâmetros guardem",
            ),
            Self::Navigation => (
                "its navigation field is not one of this world and these parameters",
                "o seu campo de navegação não é deste mundo e destes parâmetros",
            ),
            Self::Comms => (
                "its communication model's memory is not one of these robots and this latency",
                "a memória do modelo de comunicação não é destes robôs e desta latência",
            ),
            Self::Steered => (
                "it steers a robot that is not there",
                "conduz um robô que não existe",
            ),
            Self::Route => (
                "its leader heads past the end of its route",
                "o seu líder segue para lá do fim do seu percurso",
            ),
            Self::PastEnd => (
                "its step is past the end of the recording",
                "o seu passo está para lá do fim da gravação",
            ),
            Self::Earlier => (
                "its step is before the run's",
                "o seu passo é anterior ao da execução",
            ),
        };
        match lang {
            Lang::En => alloc::format!("the snapshot does not fit its world: {en}"),
            Lang::Pt => alloc::format!("o instantâneo não cabe no seu mundo: {pt}"),
        }
    }
}

/// What the safety filter did over a run, in robot-steps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SafetyCounts {
    /// Robot-steps whose force the filter changed.
    pub interventions: u64,
    /// Robot-steps whose constraints could not all be met (the filter then
    /// gave the force that violates them least).
    pub infeasible: u64,
}

/// Why a run stopped.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Halt {
    /// A bound: the step was not taken.
    Limit(crate::base::limits::Exceeded),
    /// The control law failed on a robot: the step was taken with that
    /// robot given only the random force, and the run stops after it.
    Law {
        /// The robot (0-based among the followers).
        robot: usize,
        /// What went wrong, where.
        error: crate::model::control::LawError,
    },
}

impl core::fmt::Display for Halt {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.explain(Lang::En))
    }
}

impl Explain for Halt {
    fn explain(&self, lang: Lang) -> alloc::string::String {
        match (self, lang) {
            (Self::Limit(e), _) => e.explain(lang),
            // The law's error is Rhai's words, in English either way.
            (Self::Law { robot, error }, Lang::En) => {
                alloc::format!("the control law failed on robot {}: {error}", robot + 1)
            }
            (Self::Law { robot, error }, Lang::Pt) => {
                alloc::format!("a lei de controlo falhou no robô {}: {error}", robot + 1)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pushed robot is at rest, follows the leader itself, and keeps the
    /// heading only if it has one (a differential robot).
    #[test]
    fn a_robot_is_pushed_at_rest_with_a_heading_only_if_differential() {
        let mut r = Robots::default();
        assert!(r.is_empty());
        r.push(RobotKind::Differential, Some(2), DVec2::new(1.0, 2.0), 0.5);
        r.push(RobotKind::Holonomic, None, DVec2::new(3.0, 4.0), 0.5);
        assert!(!r.is_empty());
        assert_eq!(r.len(), 2);
        assert_eq!(r.theta, [0.5, 0.0]);
        assert_eq!((r.x[1], r.y[1], r.group[0]), (3.0, 4.0, Some(2)));
        assert_eq!((r.vx[1], r.vy[1], r.v[0], r.omega[0]), (0.0, 0.0, 0.0, 0.0));
        assert_eq!(r.cap, [Cap::Leader; 2]);
    }
}
