//! What every stage of a step reads and none changes, bundled as Box2D's
//! `b2StepContext` bundles a step's inputs: the parameters derived from the
//! scenario, the arena, and the host's run-time choices (which code runs the
//! pair pass, whether the stages may use threads, how much of each step the
//! readout keeps), which are no part of the scenario and never change its bits.

use crate::step::pairs::{Backend, Split};
use crate::step::params::Params;
use crate::step::readout::Account;
use crate::world::arena::Arena;

/// The host's choices of how a step runs; every choice gives the same bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Runtime {
    /// Which code runs the pair pass.
    pub backend: Backend,
    /// Whether the sensor pass may use every core (only with the `parallel`
    /// feature; the bits are the same either way).
    pub parallel: bool,
    /// How much of each step the readout keeps.
    pub account: Account,
}

impl Default for Runtime {
    /// The fastest pair pass this machine has, on one thread, keeping every term.
    fn default() -> Self {
        Self {
            backend: Backend::Auto,
            parallel: false,
            account: Account::Full,
        }
    }
}

/// Bands of cell rows per thread in a parallel pair pass: more than one, so
/// a thread that finishes early takes another band.
pub const BANDS_PER_THREAD: usize = 2;

impl Runtime {
    /// How the pair pass may split: [`BANDS_PER_THREAD`] bands a thread of
    /// rayon's pool when parallel, whole otherwise.
    #[must_use]
    pub fn split(&self) -> Split {
        #[cfg(feature = "parallel")]
        if self.parallel {
            return Split {
                bands: BANDS_PER_THREAD * rayon::current_num_threads(),
                parallel: true,
            };
        }
        Split::WHOLE
    }
}

/// A step's read-only inputs: each stage takes this, and the state and
/// scratch it works on.
#[derive(Clone, Copy, Debug)]
pub struct StepContext<'a> {
    /// The scenario's parameters and what is derived from them.
    pub params: &'a Params,
    /// The obstacle grid, its tiles and its free space.
    pub arena: &'a Arena,
    /// How the step runs.
    pub runtime: Runtime,
}
