//! The controller seam: what one robot can know when it chooses its force
//! ([`Me`], the neighbours it [`Heard`], its [`Goal`]), and the [`Law`] every
//! controller implements. The thesis' potential law stays on its own fast
//! path in the step (the pair kernel); every other law — and the potential
//! law itself when a communication model is on — is called once per robot
//! through this seam, with nothing else in reach: no other robot's state,
//! no grid, no clock.

pub mod flocking;
pub mod rigidity;
pub mod shape;
#[cfg(test)]
mod testbed;

use alloc::string::String;
use glam::DVec2;

use crate::base::math;

pub mod potential;
#[cfg(feature = "script")]
pub mod script;

/// One robot's own state and readings, as it knows them this step. All
/// positions are world coordinates in metres, velocities in m/s.
#[derive(Clone, Copy, Debug)]
pub struct Me<'a> {
    /// The robot's index among the followers (0-based).
    pub index: usize,
    /// Its control point: the centre of a holonomic robot, the holonomic
    /// point of a differential one (eq. 2.25). Control acts here.
    pub position: DVec2,
    /// The control point's velocity.
    pub velocity: DVec2,
    /// The body's centre, where the sensors sit.
    pub center: DVec2,
    /// Heading in radians from the x axis (0 for a holonomic robot).
    pub heading: f64,
    /// The radius about the control point that holds the whole body: R for
    /// a holonomic robot, R + L for a differential one.
    pub radius: f64,
    /// The body's own radius R (the rays start on its edge).
    pub body_radius: f64,
    /// Mass in kg.
    pub mass: f64,
    /// The largest control force in N.
    pub f_max: f64,
    /// The largest speed in m/s.
    pub v_max: f64,
    /// Each ray's bearing in radians, relative to the heading.
    pub bearings: &'a [f64],
    /// Each ray's reading in metres from the body's edge (the range on a miss).
    pub distances: &'a [f64],
    /// Whether each ray saw an obstacle.
    pub hits: &'a [bool],
    /// The sensors' range in metres.
    pub range: f64,
    /// The thesis' obstacle repulsion F_rep (eq. 3.3) of these readings, in N.
    pub repulsion: DVec2,
}

/// One ray of [`Me`]'s sensors, in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Unit direction.
    pub dir: DVec2,
    /// Distance in metres from the body's edge to what it saw (the range on a miss).
    pub distance: f64,
    /// Whether it saw an obstacle.
    pub hit: bool,
    /// Where it saw the obstacle (or where the ray ends, on a miss).
    pub point: DVec2,
}

impl Me<'_> {
    /// The rays, in the sensors' order. Directions have the sensor pass's
    /// own bits at heading 0 (`math::unit` of the bearing alone).
    pub fn rays(&self) -> impl Iterator<Item = Ray> + '_ {
        self.bearings.iter().zip(self.distances).zip(self.hits).map(
            move |((&bearing, &distance), &hit)| {
                let dir = math::unit(self.heading + bearing);
                Ray {
                    dir,
                    distance,
                    hit,
                    point: self.center + (self.body_radius + distance) * dir,
                }
            },
        )
    }
}

/// A neighbour as a robot heard it: what the neighbour sent, possibly
/// some steps ago (see the communication model).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Heard {
    /// The neighbour's index among the followers.
    pub index: usize,
    /// Its control point when it sent, in metres.
    pub position: DVec2,
    /// Its control point's velocity when it sent, in m/s.
    pub velocity: DVec2,
    /// The radius about its control point that holds its body, in metres.
    pub radius: f64,
    /// How many steps ago it sent this (the communication latency).
    pub age: u32,
}

/// What a robot follows: its attraction point (the leader, a point of the
/// leader's track log, or its group leader), as the thesis' one-way link has it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Goal {
    /// Where it is pulled to, in metres.
    pub position: DVec2,
    /// The velocity of the body it follows (the leader or the group leader), in m/s.
    pub velocity: DVec2,
    /// Whether it follows the operator's leader (false: a group leader).
    pub is_leader: bool,
    /// Whether the point is a logged track point rather than the body itself.
    pub on_track: bool,
}

/// Why a law could not give a force: a script's error, where it happened.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct LawError {
    /// What went wrong.
    pub message: String,
    /// The 1-based line in the law's source, when it has one.
    pub line: Option<u32>,
    /// The 1-based column, when it has one.
    pub column: Option<u32>,
}

impl core::fmt::Display for LawError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match (self.line, self.column) {
            (Some(l), Some(c)) => write!(f, "line {l}, column {c}: {}", self.message),
            (Some(l), None) => write!(f, "line {l}: {}", self.message),
            _ => f.write_str(&self.message),
        }
    }
}

/// A control law: one robot's force in N from what it knows. The step adds
/// the random force to it, filters the sum for safety when asked, clamps it
/// to f_max and integrates.
pub trait Law {
    /// The force on robot `me`. `heard` is ordered by neighbour index.
    ///
    /// # Errors
    /// When the law cannot give one (a script that fails or runs too long).
    fn control(&self, me: &Me, heard: &[Heard], goal: &Goal) -> Result<DVec2, LawError>;
}
