//! The numbers a run is judged by, accumulated step by step and written as the
//! metrics JSON of `formica run --json`.

use std::collections::BTreeSet;

use formica_core::cells::CellList;
use formica_core::measure;
use formica_core::sim::Simulation;
use serde::Serialize;

use crate::clearance::ClearanceMeter;

/// The metrics JSON.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// Scenario name.
    pub scenario: String,
    /// Steps run.
    pub steps: u64,
    /// Simulated seconds.
    pub time_s: f64,
    /// Followers (the leader not counted).
    pub robots: usize,
    /// Followers inside the goal circle at the end; `None` without a goal.
    pub reached_goal: Option<usize>,
    /// Pairs of bodies (leader included unless virtual) whose discs overlapped at any step.
    pub robot_collisions: usize,
    /// Followers whose disc touched an obstacle pixel at any step.
    pub obstacle_collisions: usize,
    /// Smallest centre-to-centre distance between two bodies at any step, metres.
    pub min_separation_m: Option<f64>,
    /// Smallest gap between a follower's disc and an obstacle pixel at any step, metres.
    pub min_obstacle_clearance_m: Option<f64>,
    /// Total energy at the end.
    pub final_energy: f64,
    /// FNV-1a 64 over the bits of every position at every step, hex.
    pub trajectory_hash: String,
    /// Followers following the track log at the end.
    pub tracking_at_end: usize,
}

/// Accumulates metrics over a run.
#[derive(Clone, Debug)]
pub struct MetricsRecorder {
    colliding_pairs: BTreeSet<(usize, usize)>,
    obstacle_hits: BTreeSet<usize>,
    min_separation: f64,
    clearance: ClearanceMeter,
    cells: CellList,
}

impl MetricsRecorder {
    /// A recorder for `sim`'s world, observing its initial state.
    #[must_use]
    pub fn new(sim: &Simulation) -> Self {
        let mut r = Self {
            colliding_pairs: BTreeSet::new(),
            obstacle_hits: BTreeSet::new(),
            min_separation: f64::INFINITY,
            clearance: ClearanceMeter::new(sim.grid()),
            cells: CellList::default(),
        };
        r.observe(sim);
        r
    }

    /// Takes one step's state into account.
    pub fn observe(&mut self, sim: &Simulation) {
        let radius = sim.config().robot.radius;
        let pairs = &mut self.colliding_pairs;
        // The one definition of separation, shared with the page's readout and plots.
        let min = measure::min_separation(sim, &mut self.cells, &mut |a, b| {
            pairs.insert((a, b));
        });
        self.min_separation = self.min_separation.min(min);
        let grid = sim.grid();
        for (i, r) in sim.robots().enumerate() {
            let c = r.body.center();
            if grid.disc_touches_obstacle(c, radius) {
                self.obstacle_hits.insert(i);
            }
            self.clearance.observe(grid, c, radius);
        }
    }

    /// The metrics at the end of the run.
    #[must_use]
    pub fn finish(&self, sim: &Simulation, hash: u64) -> Metrics {
        let reached_goal = sim.config().goal.as_ref().map(|g| {
            let c = formica_core::DVec2::new(g.center[0], g.center[1]);
            sim.robots()
                .filter(|r| (r.body.center() - c).length() <= g.radius)
                .count()
        });
        let finite = |x: f64| x.is_finite().then_some(x);
        Metrics {
            scenario: sim.config().name.clone(),
            steps: sim.step_count(),
            time_s: sim.time(),
            robots: sim.robots().len(),
            reached_goal,
            robot_collisions: self.colliding_pairs.len(),
            obstacle_collisions: self.obstacle_hits.len(),
            min_separation_m: finite(self.min_separation),
            min_obstacle_clearance_m: finite(self.clearance.min),
            final_energy: sim.energy(),
            trajectory_hash: format!("{hash:016x}"),
            tracking_at_end: sim
                .robots()
                .filter(formica_core::sim::Robot::is_tracking)
                .count(),
        }
    }
}
