//! The numbers a run is judged by, accumulated step by step: the metrics JSON
//! of `formica run --json` (and so every sweep and arena row), and what the
//! page checks a lesson's challenges against while it runs.

use alloc::collections::BTreeSet;
use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;

use serde::Serialize;

use crate::base::math;
use crate::observe::clearance::ClearanceMeter;
use crate::observe::measure;
use crate::step::sim::Simulation;
use crate::world::cells::CellList;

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
    /// Times a body's state turned non-finite and it was put back at rest
    /// where it was (ARCHITECTURE.md, "Faults"); 0 in every sound run.
    pub faults: u64,
    /// Why the run stopped before its steps, if it did: a step the core
    /// refused (the robots gathered past the bound on pairs a step may
    /// examine, `MAX_PAIRS_PER_STEP`), with the step; `None` for a whole run.
    pub halted: Option<String>,
    /// Followers following the track log at the end.
    pub tracking_at_end: usize,
    /// Switches of a follower's attraction point back to the leader while
    /// the straight segment to the leader crosses an obstacle: the false
    /// clearance of Fig. 5.17 and of Version II's cycle (sec. 5.2.2).
    pub blind_returns_to_leader: u64,
    /// Those of [`Self::blind_returns_to_leader`] made with no repulsion felt
    /// (F_rep = 0 counts as clearance in eq. 3.5): the cycle's trigger.
    pub blind_returns_without_repulsion: u64,
    /// Entries of followers into the scenario's `trap` region after the start
    /// (a robot that leaves it and is pulled back in counts each time);
    /// `None` without a trap.
    pub trap_entries: Option<u64>,
    /// RMS deviation of the formation's desired distances over the last
    /// quarter of the run, metres (`measure::formation_deviations`: the
    /// rigidity law's graph, or each linked pair of neighbours against its
    /// d0); `None` when no pair was near enough to count.
    pub formation_error_m: Option<f64>,
    /// ∫‖u‖² dt per follower, N²·s: the control force after the filter and the clamp.
    pub control_effort: f64,
    /// The distance a follower's centre travelled, metres, averaged over the followers.
    pub path_length_m: f64,
    /// The first time every follower was in the goal circle, seconds;
    /// `None` without a goal or if it never happened.
    pub time_to_goal_s: Option<f64>,
    /// Links lost between one step and the next: a neighbour a robot heard
    /// and then did not (out of range, or its message lost), or — on the
    /// thesis' kernel path with link breaking — a link dropped for want of
    /// clearance.
    pub links_broken: u64,
    /// Robot-steps whose force the safety filter changed.
    pub safety_interventions: u64,
    /// Robot-steps whose safety constraints could not all be met.
    pub safety_infeasible: u64,
}

/// A count as a number of a challenge's comparison.
#[expect(clippy::cast_precision_loss, reason = "counts stay far below 2^52")]
fn count(n: impl Into<u64>) -> f64 {
    n.into() as f64
}

impl Metrics {
    /// The names of the numeric metrics, as a lesson's challenge compares
    /// them (`reached_goal >= 4`): every field but the scenario's name, the
    /// hash and the reason for a halt.
    pub const NUMBERS: &'static [&'static str] = &[
        "steps",
        "time_s",
        "robots",
        "reached_goal",
        "robot_collisions",
        "obstacle_collisions",
        "min_separation_m",
        "min_obstacle_clearance_m",
        "final_energy",
        "faults",
        "tracking_at_end",
        "blind_returns_to_leader",
        "blind_returns_without_repulsion",
        "trap_entries",
        "formation_error_m",
        "control_effort",
        "path_length_m",
        "time_to_goal_s",
        "links_broken",
        "safety_interventions",
        "safety_infeasible",
    ];

    /// The numeric metric `name`: `None` for a name not in [`Self::NUMBERS`],
    /// `Some(None)` for one with no value in this run (no goal, say).
    #[must_use]
    pub fn number(&self, name: &str) -> Option<Option<f64>> {
        let n = |x: usize| Some(count(x as u64));
        Some(match name {
            "steps" => Some(count(self.steps)),
            "time_s" => Some(self.time_s),
            "robots" => n(self.robots),
            "reached_goal" => self.reached_goal.and_then(n),
            "robot_collisions" => n(self.robot_collisions),
            "obstacle_collisions" => n(self.obstacle_collisions),
            "min_separation_m" => self.min_separation_m,
            "min_obstacle_clearance_m" => self.min_obstacle_clearance_m,
            "final_energy" => Some(self.final_energy),
            "faults" => Some(count(self.faults)),
            "tracking_at_end" => n(self.tracking_at_end),
            "blind_returns_to_leader" => Some(count(self.blind_returns_to_leader)),
            "blind_returns_without_repulsion" => Some(count(self.blind_returns_without_repulsion)),
            "trap_entries" => self.trap_entries.map(count),
            "formation_error_m" => self.formation_error_m,
            "control_effort" => Some(self.control_effort),
            "path_length_m" => Some(self.path_length_m),
            "time_to_goal_s" => self.time_to_goal_s,
            "links_broken" => Some(count(self.links_broken)),
            "safety_interventions" => Some(count(self.safety_interventions)),
            "safety_infeasible" => Some(count(self.safety_infeasible)),
            _ => return None,
        })
    }
}

/// Accumulates metrics over a run.
#[derive(Clone, Debug)]
pub struct MetricsRecorder {
    colliding_pairs: BTreeSet<(usize, usize)>,
    obstacle_hits: BTreeSet<usize>,
    min_separation: f64,
    clearance: ClearanceMeter,
    cells: CellList,
    /// Per follower: following the leader itself at the last step, and inside the trap.
    last: Vec<(bool, bool)>,
    blind_returns: u64,
    blind_without_repulsion: u64,
    trap_entries: u64,
    /// Per step observed: the sum of squared deviations and their count.
    deviations: Vec<(f64, usize)>,
    effort: f64,
    path: f64,
    centres: Vec<crate::DVec2>,
    time_to_goal: Option<f64>,
    links: LinkWatch,
}

/// A count as a real number (counts stay far below 2^52).
#[expect(clippy::cast_precision_loss, reason = "counts stay far below 2^52")]
fn count_f64(n: usize) -> f64 {
    n as f64
}

/// What a link break is measured against: last step's heard pairs, or
/// each robot's count of links dropped for want of clearance.
#[derive(Clone, Debug, Default)]
struct LinkWatch {
    heard: Vec<(usize, usize)>,
    dropped: Vec<usize>,
    broken: u64,
}

impl LinkWatch {
    fn observe(&mut self, sim: &Simulation) {
        let hearing = &sim.readout().hearing;
        if !hearing.heard.is_empty() || !self.heard.is_empty() {
            let now: Vec<(usize, usize)> = (0..sim.robot_count())
                .flat_map(|i| hearing.of(i).iter().map(move |h| (i, h.index)))
                .collect();
            let kept = now.iter().collect::<BTreeSet<_>>();
            self.broken += self.heard.iter().filter(|p| !kept.contains(p)).count() as u64;
            self.heard = now;
        } else if sim.config().tracking.break_links && sim.step_count() > 0 {
            let now: Vec<usize> = (0..sim.robot_count())
                .map(|i| sim.pair_links(i).dropped)
                .collect();
            for (i, &d) in now.iter().enumerate() {
                let before = self.dropped.get(i).copied().unwrap_or(0);
                self.broken += d.saturating_sub(before) as u64;
            }
            self.dropped = now;
        }
    }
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
            last: Vec::new(),
            blind_returns: 0,
            blind_without_repulsion: 0,
            trap_entries: 0,
            deviations: Vec::new(),
            effort: 0.0,
            path: 0.0,
            centres: sim.robots().map(|r| r.body.center()).collect(),
            time_to_goal: None,
            links: LinkWatch::default(),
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
        self.observe_tracking(sim);
        self.observe_scores(sim);
    }

    /// The controllers' scores: deviations, effort, path, goal, links.
    fn observe_scores(&mut self, sim: &Simulation) {
        let (mut sum, mut count) = (0.0, 0);
        measure::formation_deviations(sim, &mut self.cells, &mut |_, _, e| {
            sum += e * e;
            count += 1;
        });
        self.deviations.push((sum, count));
        if sim.step_count() > 0 {
            let r = sim.readout();
            let dt = sim.config().dt;
            let n = count_f64(sim.robot_count().max(1));
            let effort: f64 = r.ux.iter().zip(&r.uy).map(|(x, y)| x * x + y * y).sum();
            self.effort += effort * dt / n;
        }
        for (i, robot) in sim.robots().enumerate() {
            let c = robot.body.center();
            if let Some(before) = self.centres.get_mut(i) {
                self.path += (c - *before).length();
                *before = c;
            }
        }
        let everyone = sim.robot_count();
        if self.time_to_goal.is_none()
            && everyone > 0
            && measure::robots_in_goal(sim) == Some(everyone)
        {
            self.time_to_goal = Some(sim.time());
        }
        self.links.observe(sim);
    }

    /// Counts the tracking events: blind returns to the leader and trap entries.
    fn observe_tracking(&mut self, sim: &Simulation) {
        let leader = sim.leader().position;
        let trap = sim.config().trap.clone();
        let inside = |p: crate::DVec2| {
            trap.as_ref().is_some_and(|t| {
                p.x >= t.min[0] && p.x <= t.max[0] && p.y >= t.min[1] && p.y <= t.max[1]
            })
        };
        let mut now = Vec::with_capacity(sim.robot_count());
        for (i, r) in sim.robots().enumerate() {
            let q = r.body.control_point();
            let state = (r.cap.is_leader(), inside(q));
            if let Some(&(was_leader, was_inside)) = self.last.get(i) {
                if state.0
                    && !was_leader
                    && sim.topology().target[i] == crate::model::formation::LEADER
                {
                    let d = leader - q;
                    let len = d.length();
                    let blocked = len > 0.0 && sim.grid().raycast(q, d / len, len).hit;
                    if blocked {
                        self.blind_returns += 1;
                        if r.repulsion == crate::DVec2::ZERO {
                            self.blind_without_repulsion += 1;
                        }
                    }
                }
                if state.1 && !was_inside {
                    self.trap_entries += 1;
                }
            }
            now.push(state);
        }
        self.last = now;
    }

    /// The RMS deviation over the last quarter of the steps observed (at least one).
    fn formation_error(&self) -> Option<f64> {
        let quarter = self.deviations.len().div_ceil(4);
        let tail = &self.deviations[self.deviations.len() - quarter..];
        let (sum, count) = tail
            .iter()
            .fold((0.0, 0), |(s, c), &(ds, dc)| (s + ds, c + dc));
        (count > 0).then(|| math::sqrt(sum / count_f64(count)))
    }

    /// The metrics at the end of the run.
    #[must_use]
    pub fn finish(&self, sim: &Simulation, hash: u64) -> Metrics {
        let reached_goal = measure::robots_in_goal(sim);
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
            faults: sim.faults(),
            halted: sim
                .halted()
                .map(|e| format!("step {} was not taken: {e}", sim.step_count() + 1)),
            tracking_at_end: sim
                .robots()
                .filter(crate::step::sim::Robot::is_tracking)
                .count(),
            blind_returns_to_leader: self.blind_returns,
            blind_returns_without_repulsion: self.blind_without_repulsion,
            trap_entries: sim.config().trap.as_ref().map(|_| self.trap_entries),
            formation_error_m: self.formation_error(),
            control_effort: self.effort,
            path_length_m: self.path / count_f64(sim.robot_count().max(1)),
            time_to_goal_s: self.time_to_goal,
            links_broken: self.links.broken,
            safety_interventions: sim.state().safety.interventions,
            safety_infeasible: sim.state().safety.infeasible,
        }
    }
}
