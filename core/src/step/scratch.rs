//! Per-step buffers: what one stage computes and a later one reads, kept
//! between steps so a step allocates nothing. What a reader may see of the
//! last step is its [`Readout`]; the rest (the kernel's lanes, the pair
//! census' count) is the step's own, crate-private, read by nothing outside the step.

use crate::step::pairs::PairLanes;
use crate::step::readout::Readout;

/// Buffers of one step.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    /// What the step leaves for readers.
    pub(crate) readout: Readout,
    /// The pair kernel's lanes.
    pub(crate) lanes: PairLanes,
    /// The pairs the last census counted (0 before one, and with all pairs).
    pub(crate) census_pairs: u64,
    /// The safety filter's half-planes, reused robot to robot.
    pub(crate) lines: alloc::vec::Vec<crate::model::safety::HalfPlane>,
    /// The neighbours within the safety filter's reach, reused robot to robot.
    pub(crate) near: alloc::vec::Vec<crate::model::control::Heard>,
    /// The forces the host gives the robots under the external law
    /// ([`crate::sim::Simulation::set_forces`]), held from step to step
    /// until it gives others: a step's input, kept here beside the other
    /// buffers rather than in the state, since no snapshot or link holds it.
    pub(crate) commands: alloc::vec::Vec<glam::DVec2>,
}

impl Scratch {
    /// Sizes every buffer `kept` keeps for `n` robots with `sensors` rays each.
    pub fn resize(&mut self, n: usize, sensors: usize, kept: crate::step::readout::Kept) {
        self.readout.resize(n, sensors, kept);
    }

    /// What the step leaves for readers.
    #[must_use]
    pub fn readout(&self) -> &Readout {
        &self.readout
    }

    /// The pair kernel's lanes, for the benchmarks of the kernel alone.
    #[cfg(feature = "internals")]
    #[must_use]
    pub fn lanes(&self) -> &PairLanes {
        &self.lanes
    }
}
