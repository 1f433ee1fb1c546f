//! Runs a simulation for a number of steps, hashing every position and
//! recording the trajectory and the metrics as it goes.

use formica_core::hash::Fnv1a64;
use formica_core::session::Session;
use formica_core::sim::Simulation;
use formica_core::state::Halt;

use crate::metrics::{Metrics, MetricsRecorder};

/// Every body's centre and heading at every step: body 0 is the leader.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// Bodies per frame.
    pub bodies: usize,
    /// Frames, each `bodies` × (x, y, heading); frame 0 is the initial state.
    pub frames: Vec<Vec<[f64; 3]>>,
}

impl Trajectory {
    /// Appends `sim`'s bodies now as a frame.
    pub fn record(&mut self, sim: &Simulation) {
        let mut frame = Vec::with_capacity(self.bodies);
        let l = sim.leader().position;
        frame.push([l.x, l.y, 0.0]);
        for r in sim.robots() {
            let c = r.body.center();
            frame.push([c.x, c.y, r.body.heading()]);
        }
        self.frames.push(frame);
    }

    /// Path of one body over the run.
    pub fn path(&self, body: usize) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.frames
            .iter()
            .filter_map(move |f| f.get(body).map(|p| (p[0], p[1])))
    }
}

/// The outcome of a run.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// Metrics.
    pub metrics: Metrics,
    /// Trajectory (empty unless asked for).
    pub trajectory: Trajectory,
}

/// Something that advances a simulation one step at a time: a bare
/// simulation, or a session replaying recorded inputs.
pub trait Stepper {
    /// Why a step cannot be taken.
    type Error;
    /// One step.
    ///
    /// # Errors
    /// The stepper's own: a session's replayed input that does not apply.
    fn advance(&mut self) -> Result<(), Self::Error>;
    /// The simulation being advanced.
    fn simulation(&self) -> &Simulation;
}

impl Stepper for Simulation {
    type Error = core::convert::Infallible;
    fn advance(&mut self) -> Result<(), Self::Error> {
        self.step();
        Ok(())
    }
    fn simulation(&self) -> &Simulation {
        self
    }
}

impl Stepper for Session {
    type Error = formica_core::session::SessionError;
    fn advance(&mut self) -> Result<(), Self::Error> {
        self.step()
    }
    fn simulation(&self) -> &Simulation {
        self.sim()
    }
}

/// Why [`run_observed`] stopped early.
#[derive(Debug)]
pub enum RunError<S, O> {
    /// A step failed.
    Step(S),
    /// The observer failed.
    Observe(O),
}

/// Runs `stepper`, which cannot fail, for `steps` steps; `record` keeps the trajectory.
pub fn run<S: Stepper<Error = core::convert::Infallible>>(
    stepper: &mut S,
    steps: u64,
    record: bool,
) -> RunOutcome {
    match try_run(stepper, steps, record) {
        Ok(outcome) => outcome,
        Err(never) => match never {},
    }
}

/// Runs `stepper` for `steps` steps; `record` keeps the trajectory.
///
/// # Errors
/// The first step that fails.
pub fn try_run<S: Stepper>(
    stepper: &mut S,
    steps: u64,
    record: bool,
) -> Result<RunOutcome, S::Error> {
    run_observed::<S, core::convert::Infallible>(stepper, steps, record, &mut |_| Ok(())).map_err(
        |e| match e {
            RunError::Step(e) => e,
            RunError::Observe(never) => match never {},
        },
    )
}

/// [`try_run`], calling `observe` with the initial state and after every step
/// (a GIF writer, say); its first error stops the run.
///
/// # Errors
/// The first failing step, or the first error of `observe`.
pub fn run_observed<S: Stepper, E>(
    stepper: &mut S,
    steps: u64,
    record: bool,
    observe: &mut dyn FnMut(&Simulation) -> Result<(), E>,
) -> Result<RunOutcome, RunError<S::Error, E>> {
    let mut hash = Fnv1a64::new();
    let mut recorder = MetricsRecorder::new(stepper.simulation());
    let sim = stepper.simulation();
    let mut trajectory = Trajectory {
        bodies: sim.robots().len() + 1,
        frames: Vec::new(),
    };
    if record {
        trajectory.record(sim);
    }
    observe(sim).map_err(RunError::Observe)?;
    for _ in 0..steps {
        stepper.advance().map_err(RunError::Step)?;
        let sim = stepper.simulation();
        if matches!(sim.halted(), Some(Halt::Limit(_))) {
            break; // the step was refused, and every one after it would be
        }
        sim.hash_positions(&mut hash);
        recorder.observe(sim);
        if record {
            trajectory.record(sim);
        }
        observe(sim).map_err(RunError::Observe)?;
        if sim.halted().is_some() {
            break; // the law failed: this step was taken, no other will be
        }
    }
    Ok(RunOutcome {
        metrics: recorder.finish(stepper.simulation(), hash.finish()),
        trajectory,
    })
}

/// Just the trajectory hash of `steps` steps.
pub fn trajectory_hash(sim: &mut Simulation, steps: u64) -> u64 {
    let mut hash = Fnv1a64::new();
    for _ in 0..steps {
        sim.step();
        sim.hash_positions(&mut hash);
    }
    hash.finish()
}
