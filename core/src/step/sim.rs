//! The simulation: parameters, arena, run-time choices, state and per-step
//! scratch kept apart (as Box2D v3 keeps its world apart from the step
//! context), and the step that runs the stages of [`crate::step::stages`] in
//! order over them, each given one [`StepContext`].

use alloc::vec::Vec;
use glam::DVec2;

use crate::base::config::{Config, RobotKind};
use crate::base::hash::Fnv1a64;
use crate::base::math;
use crate::base::rng::Rng;
use crate::model::body::Body;
use crate::model::formation::{BodyIndex, LinkClass, Topology, LEADER};
use crate::model::leader::{Drive, Leader};
use crate::model::potential::EnergyCurve;
use crate::model::sensors::Reading;
use crate::model::tracklog::{Cap, TrackLog};
use crate::step::context::{Runtime, StepContext};
use crate::step::control;
use crate::step::pairs::Backend;
use crate::step::params::Params;
use crate::step::readout::{Account, Kept, PairLinks, Readout};
use crate::step::scratch::Scratch;
use crate::step::stages::{self, Stage};
use crate::step::state::{Halt, Misfit, Robots, State};
use crate::world::arena::Arena;
use crate::world::bitmap::{Placement, World};
use crate::world::grid::ObstacleGrid;
use crate::world::inflate::FreeSpace;
use crate::world::navigation::Navigator;
use crate::world::tiles::ObstacleTiles;

pub use crate::base::error::BuildError;

/// A snapshot of one follower, assembled from the flat arrays.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Robot {
    /// Body and its state.
    pub body: Body,
    /// Hierarchy group, if any.
    pub group: Option<u8>,
    /// Current attraction point for its link to the leader.
    pub cap: Cap,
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
        !self.cap.is_leader()
    }
}

/// The energy of a formation, split.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    /// Σ ½ m |q̇|² over the robots' control points.
    pub kinetic: f64,
    /// Every link's potential, each pair once.
    pub potential: f64,
}

/// The formation in its world.
#[derive(Clone, Debug)]
pub struct Simulation {
    params: Params,
    /// The obstacle grid with its tiles and free space, kept current by [`Self::paint`].
    arena: Arena,
    /// The host's choices of how a step runs.
    runtime: Runtime,
    state: State,
    scratch: Scratch,
    /// The most pairs a step may examine (see [`Self::set_pair_limit`]).
    pair_limit: u64,
}

impl Simulation {
    /// A simulation of `world` under `config`.
    ///
    /// # Errors
    /// An invalid parameter, more robots than [`crate::base::limits::MAX_ROBOTS`], or hierarchy
    /// groups the world does not paint.
    pub fn new(config: &Config, world: World) -> Result<Self, BuildError> {
        Self::with_runtime(config, world, Runtime::default())
    }

    /// [`Self::new`], run as `runtime` says from the start: a lean account
    /// never sizes the buffers it does not keep, so a swarm of a million
    /// does not hold them even while it is built.
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn with_runtime(
        config: &Config,
        world: World,
        runtime: Runtime,
    ) -> Result<Self, BuildError> {
        crate::base::limits::Limit::Robots
            .check_count(world.robots.len())
            .map_err(BuildError::Limit)?;
        let params = Params::new(config, &world.robots, world.grid.size())?;
        let heading = math::radians(config.robot.heading_deg);
        let World {
            grid,
            leader,
            robots: placements,
        } = world;
        let mut robots = Robots::with_capacity(placements.len());
        for p in &placements {
            robots.push(p.kind, p.group, p.position, heading);
        }
        // The placements are done with: a swarm of a million need not hold
        // them beside its state while its buffers are sized.
        drop(placements);
        let t = &config.tracking;
        let state = State {
            leader: Leader::new(leader, Drive::scripted(&config.leader.path)),
            robots,
            track: TrackLog::new(t.log_len as usize, t.log_spacing),
            rng: Rng::new(config.seed),
            step: 0,
            faults: 0,
            navigator: None,
            halted: None,
            comms: crate::step::comms::Comms::default(),
            safety: crate::step::state::SafetyCounts::default(),
            steered: Vec::new(),
        };
        let arena = Arena::new(grid, params.sensor_reach(), config).map_err(BuildError::Limit)?;
        let mut sim = Self {
            arena,
            runtime,
            params,
            state,
            scratch: Scratch::default(),
            pair_limit: crate::base::limits::MAX_PAIRS_PER_STEP,
        };
        sim.state.track.record(sim.state.leader.position);
        sim.renavigate();
        sim.refresh();
        sim.recomm();
        Ok(sim)
    }

    /// A navigation field for the mode in force (none outside navigation),
    /// computed whole from the leader now; the tuning keys apply at once.
    fn renavigate(&mut self) {
        let t = &self.params.config.tracking;
        let wanted = t.mode == crate::base::config::TrackingMode::Navigation;
        match (&mut self.state.navigator, self.arena.free(), wanted) {
            (Some(nav), Some(_), true) => {
                nav.budget = t.nav_cells_per_step as usize;
                nav.replan_m = t.nav_replan_m;
            }
            (None, Some(free), true) => {
                self.state.navigator = Some(Navigator::new(
                    &free.body,
                    self.state.leader.position,
                    t.nav_cells_per_step as usize,
                    t.nav_replan_m,
                ));
            }
            _ => self.state.navigator = None,
        }
    }

    /// A communication model for the latency in force, from the robots as
    /// they stand, when the one kept was built for another latency or
    /// another robot count.
    fn recomm(&mut self) {
        let latency = self.params.config.comms.latency_steps;
        let n = self.state.robots.len();
        let c = &self.state.comms;
        if c.latency() == latency as usize && c.robots() == n && self.state.step > 0 {
            return;
        }
        let r = &self.scratch.readout;
        let q: Vec<DVec2> = (0..n).map(|i| DVec2::new(r.qx[i], r.qy[i])).collect();
        self.state.comms = crate::step::comms::Comms::new(latency, &q);
    }

    /// Goes on from `state`, a snapshot of a run of this world under these
    /// parameters: the bodies, the track log, the random stream, the
    /// navigation wavefront and the radio's memory become the snapshot's,
    /// and the next step is the one the snapshot's run took next.
    ///
    /// # Errors
    /// A state that does not fit this world ([`State::fits`]); nothing
    /// changes then.
    pub fn resume(&mut self, mut state: State) -> Result<(), Misfit> {
        if let (Some(nav), Some(free)) = (&mut state.navigator, self.arena.free()) {
            nav.rebuild(&free.body);
        }
        state.fits(&self.state, self.params.world_size)?;
        self.state = state;
        self.refresh();
        Ok(())
    }

    /// The free space of Version III and navigation, if the mode uses it.
    #[must_use]
    pub fn free_space(&self) -> Option<&FreeSpace> {
        self.arena.free()
    }

    /// What every stage reads: the parameters, the arena, the run-time choices.
    #[must_use]
    pub fn context(&self) -> StepContext<'_> {
        StepContext {
            params: &self.params,
            arena: &self.arena,
            runtime: self.runtime,
        }
    }

    /// Sizes the scratch for the parameters in force and runs the stages that
    /// only observe (control points, sensors), so readouts are current.
    fn refresh(&mut self) {
        let n = self.state.robots.len();
        let kept = Kept::of(self.runtime.account, &self.params);
        self.scratch
            .resize(n, self.params.robot_ring.bearings.len(), kept);
        self.scratch.lanes.reset(&self.params.topology);
        let ctx = StepContext {
            params: &self.params,
            arena: &self.arena,
            runtime: self.runtime,
        };
        stages::control_points(&ctx, &self.state, &mut self.scratch);
        stages::sense(&ctx, &self.state, &mut self.scratch);
    }

    /// The parameters in force.
    #[must_use]
    pub fn config(&self) -> &Config {
        &self.params.config
    }

    /// The parameters with everything derived from them.
    #[must_use]
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Chooses the code that runs the pair pass (every backend gives the same bits).
    pub fn set_backend(&mut self, backend: Backend) {
        self.runtime.backend = backend;
    }

    /// Lets the sensor pass use every core (with the `parallel` feature; the
    /// result is the same bits as on one thread).
    pub fn set_parallel(&mut self, parallel: bool) {
        self.runtime.parallel = parallel;
    }

    /// Chooses how much of each step the readout keeps (either gives the
    /// same bits). Under [`Account::Lean`] the force terms and the rays
    /// only readers read are freed and no longer kept: [`Self::inspect`]
    /// has nothing to show and [`Self::readings`] reads nothing, until the
    /// full account is chosen again and a step has run.
    pub fn set_account(&mut self, account: Account) {
        if self.runtime.account != account {
            self.runtime.account = account;
            self.refresh();
        }
    }

    /// How much of each step the readout keeps.
    #[must_use]
    pub fn account(&self) -> Account {
        self.runtime.account
    }

    /// The host's choices of how a step runs (pair backend, threads).
    #[must_use]
    pub fn runtime(&self) -> Runtime {
        self.runtime
    }

    /// The state: leader, robots, track log.
    #[must_use]
    pub fn state(&self) -> &State {
        &self.state
    }

    /// What the last step leaves for readers: control points, readings,
    /// repulsions, every force term.
    #[must_use]
    pub fn readout(&self) -> &Readout {
        &self.scratch.readout
    }

    /// The step's own buffers, for the core's tests and for benchmarks that
    /// re-run a stage (the `internals` feature); readers of the last step
    /// take [`Self::readout`].
    #[cfg(any(test, feature = "internals"))]
    #[must_use]
    pub fn scratch(&self) -> &Scratch {
        &self.scratch
    }

    /// Robot `i`'s pair links in the last step: the force of each it kept
    /// (as the kernel computed it, within rounding) and how many within range
    /// it dropped for lack of clearance. Empty before the first step.
    #[must_use]
    pub fn pair_links(&self, i: usize) -> PairLinks {
        let mut links = PairLinks::default();
        if self.step_count() == 0 || i >= self.robot_count() {
            return links;
        }
        let (lanes, pair) = (&self.scratch.lanes, &self.params.pair);
        for j in 0..self.robot_count() {
            if j == i || self.topology().pair(i, j).is_none() {
                continue;
            }
            match crate::step::pairs::pair_force(lanes, pair, i, j) {
                Some([fx, fy]) => links
                    .kept
                    .push((j + 1, DVec2::new(f64::from(fx), f64::from(fy)))),
                None if lanes.judges[i] != 0.0
                    && crate::step::pairs::within_reach(lanes, pair, i, j) =>
                {
                    links.dropped += 1;
                }
                None => {}
            }
        }
        links
    }

    /// The obstacle grid.
    #[must_use]
    pub fn grid(&self) -> &ObstacleGrid {
        self.arena.grid()
    }

    /// The obstacle grid with its derived tiles and free space.
    #[must_use]
    pub fn arena(&self) -> &Arena {
        &self.arena
    }

    /// The obstacle tiles derived from the grid.
    pub(crate) fn tiles(&self) -> &ObstacleTiles {
        self.arena.tiles()
    }

    /// Marks or clears obstacle pixel (col, row) of the running world
    /// (outside the bitmap is ignored), keeping the sensor tiles current.
    pub fn paint(&mut self, col: u32, row: u32, obstacle: bool) {
        if self.arena.paint(col, row, obstacle) {
            if let Some(n) = &mut self.state.navigator {
                n.world_changed();
            }
        }
    }

    /// Applies new parameters to the running formation: links, sensors,
    /// limits and tracking change at once; bodies keep their state. The
    /// seed only matters at the start and the random stream goes on.
    ///
    /// # Errors
    /// An invalid parameter or a hierarchy the robots do not fit; then nothing changes.
    pub fn reconfigure(&mut self, config: &Config) -> Result<(), BuildError> {
        let r = &self.state.robots;
        let placements: Vec<Placement> = (0..r.len())
            .map(|i| Placement {
                position: DVec2::new(r.x[i], r.y[i]),
                kind: r.kind[i],
                group: r.group[i],
                pixel: (0, 0),
            })
            .collect();
        let params = Params::new(config, &placements, self.arena.grid().size())?;
        // Everything that can fail comes before the first change.
        let rework = self
            .arena
            .rework(params.sensor_reach(), config)
            .map_err(BuildError::Limit)?;
        let t = &config.tracking;
        self.state
            .track
            .reconfigure(t.log_len as usize, t.log_spacing);
        if config.leader.path != self.params.config.leader.path {
            self.state.leader.drive = Drive::scripted(&config.leader.path);
            self.state.leader.route_next = 0;
        }
        // Bodies keep their centres; a differential robot's HP moves to the new offset.
        if self.arena.apply(rework) {
            self.state.navigator = None;
        }
        self.state.halted = None;
        self.params = params;
        self.renavigate();
        self.refresh();
        self.recomm();
        Ok(())
    }

    /// The leader.
    #[must_use]
    pub fn leader(&self) -> &Leader {
        &self.state.leader
    }

    /// The leader's sensor readings (empty for a virtual leader).
    #[must_use]
    pub fn leader_readings(&self) -> &[Reading] {
        &self.scratch.readout.leader_readings
    }

    /// The leader's obstacle repulsion.
    #[must_use]
    pub fn leader_repulsion(&self) -> DVec2 {
        self.scratch.readout.leader_repulsion
    }

    /// Number of followers.
    #[must_use]
    pub fn robot_count(&self) -> usize {
        self.state.robots.len()
    }

    /// Follower `i`.
    ///
    /// # Panics
    /// When `i` is not below [`Self::robot_count`].
    #[must_use]
    pub fn robot(&self, i: usize) -> Robot {
        let r = &self.state.robots;
        let s = &self.scratch;
        Robot {
            body: r.body(i, self.params.hp_l),
            group: r.group[i],
            cap: r.cap[i],
            repulsion: DVec2::new(s.readout.rep_x[i], s.readout.rep_y[i]),
            control: DVec2::new(s.readout.ux[i], s.readout.uy[i]),
        }
    }

    /// Every follower, in index order.
    #[must_use]
    pub fn robots(&self) -> impl ExactSizeIterator<Item = Robot> + '_ {
        (0..self.robot_count()).map(|i| self.robot(i))
    }

    /// Follower `i`'s sensor readings of the last step (none while the
    /// lean account does not keep the rays).
    #[must_use]
    pub fn readings(&self, i: usize) -> impl ExactSizeIterator<Item = Reading> + '_ {
        let ring = &self.params.robot_ring;
        let n = ring.bearings.len();
        let kept = if self.scratch.readout.kept.rays { n } else { 0 };
        let center = DVec2::new(self.state.robots.x[i], self.state.robots.y[i]);
        let heading = self.state.robots.theta[i];
        let radius = self.params.config.robot.radius;
        ring.bearings[..kept]
            .iter()
            .enumerate()
            .map(move |(k, &b)| {
                let dir = math::unit(heading + b);
                Reading {
                    origin: center + radius * dir,
                    dir,
                    distance: self.scratch.readout.ray_distance[i * n + k],
                    hit: self.scratch.readout.ray_hit[i * n + k],
                }
            })
    }

    /// Who is linked to whom.
    #[must_use]
    pub fn topology(&self) -> &Topology {
        &self.params.topology
    }

    /// Whether robot `i` drops its link to robot `j` now for lack of clearance
    /// (sec. 3.3.2), judged in `f64` from the last step's repulsion.
    #[must_use]
    pub fn drops_link(&self, i: usize, j: usize) -> bool {
        if !self.params.config.tracking.break_links {
            return false;
        }
        let s = &self.scratch;
        let qi = DVec2::new(s.readout.qx[i], s.readout.qy[i]);
        let qj = DVec2::new(s.readout.qx[j], s.readout.qy[j]);
        let rep = DVec2::new(s.readout.rep_x[i], s.readout.rep_y[i]);
        !crate::model::tracklog::has_clearance(qi, rep, qj, self.params.config.tracking.xi_max1)
            || stages::drops_unseen(&self.context(), &s.lanes, i, qi, qj)
    }

    /// The leader's track log.
    #[must_use]
    pub fn track(&self) -> &TrackLog {
        &self.state.track
    }

    /// Steps taken.
    #[must_use]
    pub fn step_count(&self) -> u64 {
        self.state.step
    }

    /// Robots whose state turned non-finite and were put back at rest, over the run.
    #[must_use]
    pub fn faults(&self) -> u64 {
        self.state.faults
    }

    /// Simulated time in seconds.
    #[must_use]
    pub fn time(&self) -> f64 {
        #[expect(
            clippy::cast_precision_loss,
            reason = "step counts stay far below 2^52"
        )]
        let steps = self.state.step as f64;
        steps * self.params.config.dt
    }

    /// Drives the leader with a velocity command in m/s (a drag, keys, a stick).
    pub fn set_leader_velocity(&mut self, v: DVec2) {
        self.state.leader.set_drive(if v.is_finite() {
            Drive::Velocity(v)
        } else {
            Drive::Hold
        });
    }

    /// Has a person steer robot `i` (0-based among the followers) at
    /// velocity `v` (m/s), in place of its control law, or hands it back to
    /// its law with `None` (and for a `v` that is not finite). A robot that
    /// does not exist is left alone.
    pub fn steer(&mut self, i: usize, v: Option<DVec2>) {
        if i >= self.state.robots.len() {
            return;
        }
        let steered = &mut self.state.steered;
        let at = steered.partition_point(|(r, _)| *r < i);
        let here = steered.get(at).is_some_and(|(r, _)| *r == i);
        match (v.filter(|v| v.is_finite()), here) {
            (Some(v), true) => steered[at].1 = v,
            (Some(v), false) => steered.insert(at, (i, v)),
            (None, true) => {
                steered.remove(at);
            }
            (None, false) => {}
        }
    }

    /// The robots a person steers now, with their commanded velocities.
    #[must_use]
    pub fn steered(&self) -> &[(usize, DVec2)] {
        &self.state.steered
    }

    /// Gives every robot its force for the next steps, in newtons, robot
    /// `i` the `i`-th (a robot past the end gets none, zero): the law of
    /// `controller.kind = "external"`, held until given again. As any
    /// law's, the force gets the random force added, passes the safety
    /// filter and is clamped to f_max; a force that is not finite counts
    /// as none. Under another law the forces wait unused.
    pub fn set_forces(&mut self, forces: impl IntoIterator<Item = DVec2>) {
        let commands = &mut self.scratch.commands;
        commands.clear();
        commands.extend(forces.into_iter().take(self.state.robots.len()));
    }

    /// The forces [`Self::set_forces`] gave, robot by robot.
    #[must_use]
    pub fn forces_given(&self) -> &[DVec2] {
        &self.scratch.commands
    }

    /// Replaces the leader's drive.
    pub fn set_drive(&mut self, drive: Drive) {
        self.state.leader.set_drive(drive);
    }

    /// Sends the leader back along its scripted route (`[leader] path`),
    /// to the waypoint it was heading for when a drive took it off.
    pub fn resume_route(&mut self) {
        self.state
            .leader
            .resume_route(&self.params.config.leader.path);
    }

    /// Position of a body's control point (0 the leader).
    #[must_use]
    pub fn body_position(&self, b: BodyIndex) -> DVec2 {
        if b == LEADER {
            self.state.leader.position
        } else {
            DVec2::new(
                self.scratch.readout.qx[b - 1],
                self.scratch.readout.qy[b - 1],
            )
        }
    }

    /// Where robot `i`'s one-way link pulls it now.
    #[must_use]
    pub fn attraction_point(&self, i: usize) -> DVec2 {
        stages::attraction_point(&self.params, &self.state, &self.scratch, i)
    }

    /// Advances the simulation one fixed step, stage by stage.
    pub fn step(&mut self) {
        self.step_observed(&mut |_| {});
    }

    /// [`Self::step`], calling `done` after each stage (a host can time them;
    /// the core has no clock).
    ///
    /// A step whose pair pass would examine more pairs than the bound
    /// ([`Self::set_pair_limit`], at most [`crate::base::limits::MAX_PAIRS_PER_STEP`])
    /// is not taken: the run stops there, [`Self::halted`] says why, and
    /// every later step is refused too until a change of parameters.
    pub fn step_observed(&mut self, done: &mut dyn FnMut(Stage)) {
        if self.state.halted.is_some() {
            return;
        }
        if let Err(e) = self.census() {
            self.state.halted = Some(Halt::Limit(e));
            return;
        }
        done(Stage::Census);
        let ctx = StepContext {
            params: &self.params,
            arena: &self.arena,
            runtime: self.runtime,
        };
        let (s, scratch) = (&mut self.state, &mut self.scratch);
        if let Err(e) = control::hear(&ctx, s, scratch) {
            s.halted = Some(Halt::Limit(e));
            return;
        }
        done(Stage::Hear);
        stages::drive_leader(&ctx, s);
        done(Stage::Leader);
        stages::log_track(s);
        done(Stage::TrackLog);
        stages::plan_navigation(&ctx, s, scratch);
        done(Stage::Navigation);
        stages::sense(&ctx, s, scratch);
        done(Stage::Sense);
        stages::choose_caps(&ctx, s, scratch);
        done(Stage::AttractionPoints);
        if ctx.params.controller.is_kernel() {
            stages::judge_links(&ctx, scratch);
            done(Stage::Links);
            stages::base_forces(&ctx, s, scratch);
            done(Stage::BaseForces);
            stages::pair_forces(&ctx, scratch);
            done(Stage::PairForces);
        } else {
            control::control(&ctx, s, scratch);
            done(Stage::Control);
        }
        stages::steer(&ctx, s, scratch);
        done(Stage::Steer);
        control::safety(&ctx, s, scratch);
        done(Stage::Safety);
        stages::integrate(&ctx, s, scratch);
        done(Stage::Integrate);
        stages::control_points(&ctx, s, scratch);
        s.step += 1;
        // The grid sorted ahead was this step's: the next census sorts anew.
        scratch.lanes.forget_sorted_ahead();
        done(Stage::ControlPoints);
    }

    /// The distances the control law means to hold, as (robot, robot,
    /// metres), when it holds a fixed set of them (the rigidity law's
    /// graph); `None` for a law whose neighbours are whoever is near.
    #[must_use]
    pub fn desired_distances(&self) -> Option<Vec<(usize, usize, f64)>> {
        self.params.controller.desired_distances()
    }

    /// The pairs the coming pass examines, within the bound. All pairs are
    /// a fixed count, checked when the parameters were built; the neighbour
    /// grid's count changes as the robots move, so it is taken from the
    /// control points the pass will sort — the same cells, so the same count.
    fn census(&mut self) -> Result<(), crate::base::limits::Exceeded> {
        let pair = &self.params.pair;
        if pair.neighbours != crate::step::pairs::Neighbours::Grid {
            return Ok(());
        }
        let s = &mut self.scratch;
        let parallel = self.runtime.parallel;
        let cells = s.lanes.sort_ahead(
            &s.readout.qx,
            &s.readout.qy,
            pair.rows[0].d1.max(pair.rows[1].d1),
            parallel,
        );
        let pairs = cells.pairs_visited_on(parallel);
        s.census_pairs = pairs;
        if pairs > self.pair_limit {
            return Err(crate::base::limits::Exceeded {
                limit: crate::base::limits::Limit::PairsPerStep,
                value: pairs,
            });
        }
        Ok(())
    }

    /// The pairs the neighbour grid's pass examined in the last step (or
    /// would have, in a refused one); `None` when every pair is visited,
    /// a fixed count.
    #[must_use]
    pub fn pairs_in_reach(&self) -> Option<u64> {
        (self.params.pair.neighbours == crate::step::pairs::Neighbours::Grid)
            .then_some(self.scratch.census_pairs)
    }

    /// Why the run stopped, if it did (see [`Self::step_observed`]).
    #[must_use]
    pub fn halted(&self) -> Option<&Halt> {
        self.state.halted.as_ref()
    }

    /// Lowers the bound on the pairs one step may examine (a host may ask
    /// for less than [`crate::base::limits::MAX_PAIRS_PER_STEP`], never more).
    pub fn set_pair_limit(&mut self, pairs: u64) {
        self.pair_limit = pairs.min(crate::base::limits::MAX_PAIRS_PER_STEP);
    }

    /// Advances `n` steps.
    pub fn run(&mut self, n: u64) {
        for _ in 0..n {
            self.step();
        }
    }

    /// Total energy E = Σ ½ m |q̇|² + Σ pair V + Σ leader-link V (pairs once),
    /// with the links' own parameters (not the tracking ones): the Lyapunov
    /// function of sec. 2.3. O(N²) in the pairs up to
    /// [`crate::world::cells::ALL_PAIRS_UP_TO`] robots, O(N) beyond.
    #[must_use]
    pub fn energy(&self) -> f64 {
        let e = self.energy_parts();
        e.kinetic + e.potential
    }

    /// [`Self::energy`]'s kinetic and potential parts.
    #[must_use]
    pub fn energy_parts(&self) -> Energy {
        let m = self.params.config.robot.mass;
        let s = &self.scratch;
        let t = &self.params.topology;
        let n = self.robot_count();
        let q = |i: usize| DVec2::new(s.readout.qx[i], s.readout.qy[i]);
        let mut kinetic = 0.0;
        let mut links = 0.0;
        for i in 0..n {
            kinetic += 0.5
                * m
                * (s.readout.qvx[i] * s.readout.qvx[i] + s.readout.qvy[i] * s.readout.qvy[i]);
            let target = self.body_position(t.target[i]);
            links += t
                .potential(t.leader_class[i])
                .energy(stages::direction(q(i), target).0);
        }
        let mut pairs = 0.0;
        if n <= crate::world::cells::ALL_PAIRS_UP_TO {
            for i in 0..n {
                for j in i + 1..n {
                    if let Some(class) = t.pair(i, j) {
                        pairs += t.potential(class).energy(stages::direction(q(i), q(j)).0);
                    }
                }
            }
        } else {
            pairs = self.pair_energy_by_cells();
        }
        Energy {
            kinetic,
            potential: links + pairs,
        }
    }

    /// The pair energy of a large formation in O(N): the pairs the cell list
    /// visits (every pair within d1, and some beyond) are summed; every other
    /// pair is beyond d1, where a potential is constant (0 without the bump),
    /// so those add their count times that constant.
    fn pair_energy_by_cells(&self) -> f64 {
        let s = &self.scratch;
        let t = &self.params.topology;
        let n = self.robot_count();
        let mut list = crate::world::cells::CellList::default();
        #[expect(clippy::cast_possible_truncation, reason = "cells sort in f32")]
        let (xs, ys): (Vec<f32>, Vec<f32>) = (0..n)
            .map(|i| (s.readout.qx[i] as f32, s.readout.qy[i] as f32))
            .unzip();
        let d1 = t
            .potential(crate::model::formation::LinkClass::VehicleVehicle)
            .d1
            .max(
                t.potential(crate::model::formation::LinkClass::GroupVehicle)
                    .d1,
            );
        #[expect(clippy::cast_possible_truncation, reason = "cells sort in f32")]
        list.rebuild(&xs, &ys, d1 as f32);
        // Pairs visited per pair set, and in all per set.
        let mut visited = [0u64; 256];
        let mut members = [0u64; 256];
        for &set in &t.pair_set {
            members[usize::from(set)] += 1;
        }
        // Each class's curve once: a candidate pair past the bump costs a
        // quadrature, and past d1 (most candidates of a cell of side d1) none.
        let curves = [
            LinkClass::VehicleLeader,
            LinkClass::VehicleVehicle,
            LinkClass::GroupLeader,
            LinkClass::GroupVehicle,
        ]
        .map(|class| EnergyCurve::new(t.potential(class)));
        let mut sum = 0.0;
        list.for_each_candidate_pair(&mut |i, j| {
            if let Some(class) = t.pair(i, j) {
                let (qi, qj) = (
                    DVec2::new(s.readout.qx[i], s.readout.qy[i]),
                    DVec2::new(s.readout.qx[j], s.readout.qy[j]),
                );
                sum += curves[class as usize].energy(stages::direction(qi, qj).0);
                visited[usize::from(t.pair_set[i])] += 1;
            }
        });
        for set in 0..256 {
            let all = members[set] * members[set].saturating_sub(1) / 2;
            let far = all - visited[set];
            if far > 0 {
                #[expect(clippy::cast_possible_truncation, reason = "set indices are u8")]
                let class = Topology::pair_class(set as u8);
                #[expect(clippy::cast_precision_loss, reason = "pair counts far below 2^52")]
                let far = far as f64;
                sum += far * curves[class as usize].energy(f64::INFINITY);
            }
        }
        sum
    }

    /// Feeds the bits of every body's position (leader first) to `h`.
    pub fn hash_positions(&self, h: &mut Fnv1a64) {
        h.write_f64(self.state.leader.position.x);
        h.write_f64(self.state.leader.position.y);
        let r = &self.state.robots;
        for i in 0..r.len() {
            h.write_f64(r.x[i]);
            h.write_f64(r.y[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walled(is_virtual: bool) -> Simulation {
        let mut c = Config::default();
        c.leader.is_virtual = is_virtual;
        walled_with(c)
    }

    fn walled_with(mut c: Config) -> Simulation {
        let mut grid = ObstacleGrid::new(200, 100, 0.1);
        for row in 0..100 {
            grid.set(120, row, true); // a wall at x = 12 m
        }
        c.leader.speed = 2.0;
        let robots = alloc::vec![crate::world::fixtures::robot(3.0, 5.0, c.robot.kind, None)];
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

    /// Painting keeps every derived grid what building the world afresh
    /// would give, whatever the order; the same paint twice is one change;
    /// outside the bitmap nothing happens; and the navigation field restarts.
    #[test]
    fn painting_keeps_the_tiles_and_the_free_space_current() {
        let mut c = Config::default();
        c.tracking.mode = crate::base::config::TrackingMode::Navigation;
        c.tracking.nav_cells_per_step = 1000; // a wavefront over several steps
        let mut s = walled_with(c.clone());
        s.run(3);
        assert!(s.state().navigator.as_ref().is_some_and(|n| !n.computing()));
        let mut want = s.grid().clone();
        for (col, row, obstacle) in [(50, 50, true), (50, 50, true), (51, 50, true)] {
            s.paint(col, row, obstacle);
        }
        s.paint(50, 50, false);
        for obstacle in [true, false] {
            s.paint(500, 50, obstacle);
            s.paint(50, 500, obstacle);
            s.paint(199, 100, obstacle); // one row past the last
        }
        want.set(51, 50, true);
        assert_eq!(s.grid(), &want);
        assert_eq!(
            s.tiles(),
            &ObstacleTiles::new(&want, s.params().sensor_reach())
        );
        assert_eq!(
            s.free_space(),
            FreeSpace::for_config(&want, &c)
                .expect("a small radius")
                .as_ref()
        );
        s.step();
        assert!(
            s.state()
                .navigator
                .as_ref()
                .is_some_and(Navigator::computing),
            "a new wavefront after the paint"
        );
    }

    /// Re-tuning keeps the running navigation field and gives it the new
    /// budget and replanning distance at once.
    #[test]
    fn retuning_navigation_keeps_its_field_and_takes_the_new_keys() {
        let mut c = Config::default();
        c.tracking.mode = crate::base::config::TrackingMode::Navigation;
        let mut s = walled_with(c.clone());
        s.run(3);
        let settled = s.state().navigator.as_ref().map(|n| n.settled);
        c.tracking.nav_cells_per_step = 1234;
        c.tracking.nav_replan_m = 0.75;
        s.reconfigure(&c).expect("valid");
        let nav = s.state().navigator.as_ref().expect("still navigating");
        assert_eq!((nav.budget, nav.replan_m), (1234, 0.75));
        assert_eq!(Some(nav.settled), settled, "the same field, not a new one");
        c.tracking.mode = crate::base::config::TrackingMode::V2;
        s.reconfigure(&c).expect("valid");
        assert!(s.state().navigator.is_none());
    }

    /// Each robot's readings are its own rays, turned with its heading:
    /// robot 0 in the open reads nothing, robot 1 by the wall at x = 12 m
    /// reads it where each ray meets the wall's plane.
    #[test]
    fn each_robots_readings_are_its_own_rays() {
        let mut grid = ObstacleGrid::new(200, 100, 0.1);
        for row in 0..100 {
            grid.set(120, row, true);
        }
        // Differential robots, turned by their heading, so that the ring is
        // not symmetric about the wall's normal.
        let at = |x: f64| crate::world::fixtures::robot(x, 5.0, RobotKind::Differential, None);
        let world = World {
            grid,
            leader: DVec2::new(8.0, 5.0),
            robots: alloc::vec![at(6.0), at(10.5)],
        };
        let mut c = Config::default();
        c.robot.heading_deg = 30.0;
        let s = Simulation::new(&c, world).expect("valid");
        let range = s.config().obstacles.sensor_range;
        assert!(s.readings(0).all(|r| !r.hit));
        let mut hits = 0;
        for r in s.readings(1) {
            let to_wall = (12.0 - r.origin.x) / r.dir.x;
            let seen = r.dir.x > 0.0 && to_wall <= range;
            assert_eq!(r.hit, seen, "{r:?}");
            if r.hit {
                assert!((r.distance - to_wall).abs() < 1e-9, "{r:?}");
                hits += 1;
            }
            let from_centre = r.origin - DVec2::new(10.5, 5.0);
            assert!((from_centre.length() - s.config().robot.radius).abs() < 1e-12);
            assert!((from_centre.normalize() - r.dir).length() < 1e-12);
        }
        assert!(hits >= 3, "{hits} rays see the wall");
    }

    /// A new configuration takes effect at once — a new leader path drives
    /// the leader, a longer sensor range regrows the tiles, navigation
    /// builds its free space — and a bad one changes nothing.
    #[test]
    fn reconfiguring_applies_what_changed_and_refuses_a_bad_config() {
        let mut s = walled(false);
        let mut c = s.config().clone();
        c.leader.path = alloc::vec![[9.0, 5.0]];
        c.obstacles.sensor_range = 6.0;
        c.tracking.mode = crate::base::config::TrackingMode::Navigation;
        s.reconfigure(&c).expect("valid");
        assert_eq!(s.leader().drive, Drive::scripted(&[[9.0, 5.0]]));
        assert_eq!(
            s.tiles(),
            &ObstacleTiles::new(s.grid(), s.params().sensor_reach())
        );
        assert_eq!(
            s.free_space(),
            FreeSpace::for_config(s.grid(), &c)
                .expect("a small radius")
                .as_ref()
        );
        assert!(s.free_space().is_some() && s.state().navigator.is_some());
        // The same path again leaves a drive that has moved on alone.
        s.run(200);
        let drive = s.leader().drive.clone();
        s.reconfigure(&c).expect("valid");
        assert_eq!(s.leader().drive, drive);
        let mut bad = c.clone();
        bad.robot.radius = -1.0;
        assert!(s.reconfigure(&bad).is_err());
        assert_eq!(s.config(), &c, "nothing changed");
    }

    #[test]
    fn time_drive_and_body_positions_are_the_states_own() {
        let mut s = walled(false);
        assert_eq!((s.time(), s.faults()), (0.0, 0));
        s.set_drive(Drive::scripted(&[[9.0, 5.0], [9.0, 8.0]]));
        assert_eq!(s.leader().drive, Drive::scripted(&[[9.0, 5.0], [9.0, 8.0]]));
        s.run(250);
        assert!(
            (s.time() - 250.0 * s.config().dt).abs() < 1e-12,
            "{}",
            s.time()
        );
        assert!(s.leader().position.x > 7.0, "the path drives the leader");
        assert_eq!(s.body_position(LEADER), s.leader().position);
        assert_eq!(s.body_position(1), s.robot(0).body.control_point());
        // The track log followed it, one sample per 0.25 m: the newest
        // within a spacing of the leader, the oldest its start.
        let spacing = s.config().tracking.log_spacing;
        let newest = s.track().samples().next().map(|(_, p)| p);
        let oldest = s.track().samples().last().map(|(_, p)| p);
        assert!(newest.is_some_and(|p| (p - s.leader().position).length() < spacing));
        assert_eq!(oldest, Some(DVec2::new(6.0, 5.0)));
        let travelled = s.leader().position.x - 6.0;
        let samples = u32::try_from(s.track().len()).expect("a short log");
        assert!(
            f64::from(samples) >= travelled / spacing - 1.0,
            "{samples} samples"
        );
    }

    #[test]
    fn the_pair_backend_and_the_parallel_sensors_are_the_callers_choice() {
        let mut s = walled(false);
        s.set_backend(Backend::Portable);
        s.set_parallel(true);
        assert_eq!(
            s.runtime(),
            Runtime {
                backend: Backend::Portable,
                parallel: true,
                account: Account::Full,
            }
        );
        s.set_backend(Backend::Baseline);
        s.set_parallel(false);
        assert_eq!(
            (s.runtime().backend, s.runtime().parallel),
            (Backend::Baseline, false)
        );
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
        // Through the wall at 12 m, and stopped by the world's edge at 20 m.
        assert_eq!(
            ghost.leader().position.x,
            20.0,
            "a virtual leader passes through the wall to the edge"
        );
        assert!(real.robot(0).body.center().x > 3.5, "the follower followed");
        assert!(
            real.leader_repulsion().x < 0.0,
            "the wall pushes the leader back"
        );
        assert_eq!(
            ghost.leader_repulsion(),
            DVec2::ZERO,
            "a virtual leader feels none"
        );
    }

    #[test]
    fn a_path_leader_waits_start_s_seconds_of_simulated_time() {
        let mut c = Config::default();
        // 1/64 s: step 96 starts at exactly 1.5 s, with no rounding.
        c.dt = 0.015_625;
        c.leader.path = alloc::vec![[6.0, 5.0], [9.0, 5.0]];
        c.leader.start_s = 1.5;
        let mut s = walled_with(c);
        let start = s.leader().position;
        s.run(96);
        assert_eq!(s.leader().position, start, "still waiting before 1.5 s");
        s.run(1);
        assert!(s.leader().position.x > start.x, "off at exactly 1.5 s");
        s.run(10);
        let moved = s.leader().position.x - start.x;
        assert!(
            moved > 0.0 && moved < 0.3,
            "on its way after 1.5 s: {moved} m"
        );
    }

    #[test]
    fn at_the_world_edge_the_leader_slides_along_it() {
        let mut s = walled(true);
        // Down and to the right at 2 m/s (√2 along each axis): the bottom
        // edge (y = 0) stops the fall after 3.5 s, not the run along it.
        s.set_leader_velocity(DVec2::new(2.0, -2.0));
        s.run(800);
        let p = s.leader().position;
        assert_eq!(p.y, 0.0, "held at the edge");
        assert!(p.x > 16.0, "still going along it: x = {}", p.x);
        assert_eq!(s.leader().velocity.y, 0.0, "no speed into the edge");
        assert!(s.leader().velocity.x > 1.3, "{}", s.leader().velocity.x);
    }

    #[test]
    fn a_noise_interval_of_one_value_is_a_steady_push() {
        let mut c = Config::default();
        c.noise.force = [1.5, 1.5];
        let mut s = walled_with(c);
        s.step();
        assert_eq!((s.readout().noise_x[0], s.readout().noise_y[0]), (1.5, 1.5));
        let mut quiet = walled(false);
        let rng = quiet.state().rng.clone();
        quiet.step();
        assert_eq!(
            (quiet.readout().noise_x[0], quiet.readout().noise_y[0]),
            (0.0, 0.0)
        );
        assert_eq!(quiet.state().rng, rng, "[0, 0] draws nothing");
        // An interval with one end at zero is noise all the same.
        for [lo, hi] in [[0.0, 2.0], [-1.0, 0.0]] {
            let mut c = Config::default();
            c.noise.force = [lo, hi];
            let mut s = walled_with(c);
            s.step();
            let n = (s.readout().noise_x[0], s.readout().noise_y[0]);
            assert!(n != (0.0, 0.0), "[{lo}, {hi}]: {n:?}");
            assert!(
                [n.0, n.1].iter().all(|v| (lo..=hi).contains(v)),
                "[{lo}, {hi}]: {n:?}"
            );
        }
    }

    /// Version III with link breaking: a robot that does not see another
    /// across a wall feels nothing of their link — its force is the one it
    /// would feel were the other robot not there at all. The wall is beyond
    /// the sensors' reach, so no repulsion is felt and eq. 3.5 alone would
    /// call the link clear: only the line of sight drops it. A link in sight
    /// stays whole.
    #[test]
    fn version_three_drops_the_force_of_a_link_it_cannot_see() {
        // B beyond the wall (the link's force has both components), or on
        // A's side in plain sight.
        let (hidden, seen) = (DVec2::new(15.0, 6.5), DVec2::new(5.0, 9.5));
        let run = |b: Option<DVec2>, break_links: bool, mode: crate::base::config::TrackingMode| {
            let mut c = Config::default();
            c.tracking.mode = mode;
            c.tracking.break_links = break_links;
            let robots: alloc::vec::Vec<DVec2> =
                core::iter::once(DVec2::new(5.0, 5.0)).chain(b).collect();
            // Leader above the wall: both see it.
            let mut world = crate::world::fixtures::open(200, 100, DVec2::new(10.0, 9.0), &robots);
            for row in 30..70 {
                world.grid.set(100, row, true); // a wall at x = 10 m, y = 3…7 m
            }
            let mut s = Simulation::new(&c, world).expect("valid");
            s.step();
            assert_eq!(
                s.readout().rep_x[0],
                0.0,
                "the wall is out of the sensors' reach"
            );
            s
        };
        let v3 = crate::base::config::TrackingMode::V3;
        let force_on_a = |b: Option<DVec2>, break_links: bool| {
            let s = run(b, break_links, v3);
            DVec2::new(s.readout().fx[0], s.readout().fy[0])
        };
        // What the page shows as a broken link: only Version III looks at sight.
        assert!(run(Some(hidden), true, v3).drops_link(0, 1));
        assert!(!run(Some(seen), true, v3).drops_link(0, 1), "in sight");
        let navigation = crate::base::config::TrackingMode::Navigation;
        assert!(
            !run(Some(hidden), true, navigation).drops_link(0, 1),
            "eq. 3.5: no repulsion is clear"
        );
        let alone = force_on_a(None, true);
        let dropped = force_on_a(Some(hidden), true);
        assert!(
            (dropped - alone).length() <= 1e-6 * alone.length(),
            "the unseen link is dropped: {dropped} against {alone} alone"
        );
        let kept = force_on_a(Some(hidden), false);
        let pull = kept - force_on_a(None, false);
        assert!(
            pull.x.abs() > 1e-3 && pull.y.abs() > 1e-3,
            "without link breaking the link pulls: {pull}"
        );
        // A link in sight is kept with link breaking on, to the bit.
        let in_sight = force_on_a(Some(seen), true);
        assert!(
            (in_sight - alone).length() > 1e-3,
            "the link in sight pulls"
        );
        assert_eq!(in_sight, force_on_a(Some(seen), false));
    }

    #[test]
    fn a_robot_gone_non_finite_is_counted_and_put_back_at_rest() {
        // A differential robot: a non-finite speed is not clamped away.
        let mut c = Config::default();
        c.robot.kind = RobotKind::Differential;
        let mut s = walled_with(c);
        s.run(10);
        let before = s.robot(0).body.center();
        s.state.robots.v[0] = f64::NAN;
        s.step();
        assert_eq!(s.faults(), 1);
        assert_eq!(s.robot(0).body.center(), before, "kept where it was");
        assert_eq!(s.robot(0).body.control_velocity(), DVec2::ZERO, "at rest");
        s.step();
        assert_eq!(s.faults(), 1, "a sound step counts nothing");
        // A holonomic robot whose position alone went bad (its velocity is
        // clamped finite): a fault all the same, and at rest.
        let mut s = walled(false);
        s.run(10);
        s.state.robots.x[0] = f64::NAN;
        let ctx = StepContext {
            params: &s.params,
            arena: &s.arena,
            runtime: s.runtime,
        };
        stages::integrate(&ctx, &mut s.state, &mut s.scratch);
        assert_eq!(s.faults(), 1);
        assert_eq!(s.robot(0).body.control_velocity(), DVec2::ZERO, "at rest");
    }

    #[test]
    fn a_heavier_robot_is_pushed_less() {
        let first_speed = |mass: f64| {
            let mut c = Config::default();
            c.robot.mass = mass;
            let mut s = walled_with(c);
            s.step();
            let u = DVec2::new(s.readout().ux[0], s.readout().uy[0]);
            (u, s.robot(0).body.control_velocity())
        };
        let (u1, v1) = first_speed(1.0);
        let (u2, v2) = first_speed(2.0);
        assert_eq!(u1, u2, "the same force on both at the start");
        assert!(u1.length() > 0.0);
        // From rest, one step: v = u / m · dt.
        assert!((v1 - 2.0 * v2).length() < 1e-12, "{v1} against twice {v2}");
    }

    /// A leader whose step turns non-finite stays where it was, at rest, and
    /// the fault is counted like a robot's. No input reaches the branch (a
    /// non-finite push is clamped to a finite one), so the state is spoiled
    /// by hand: a NaN velocity, an infinite one, a NaN position.
    #[test]
    fn a_leader_gone_non_finite_is_counted_and_put_back_at_rest() {
        let mut s = walled(false);
        s.set_leader_velocity(DVec2::new(1.0, 0.0));
        s.run(10);
        let (before, faults) = (s.leader().position, s.faults());
        for (k, spoiled) in [DVec2::new(f64::NAN, 0.0), DVec2::new(0.0, f64::INFINITY)]
            .into_iter()
            .enumerate()
        {
            s.state.leader.velocity = spoiled;
            let ctx = StepContext {
                params: &s.params,
                arena: &s.arena,
                runtime: s.runtime,
            };
            stages::drive_leader(&ctx, &mut s.state);
            assert_eq!(s.leader().position, before, "{spoiled}");
            assert_eq!(s.leader().velocity, DVec2::ZERO, "{spoiled}");
            assert_eq!(s.faults(), faults + k as u64 + 1, "{spoiled}");
        }
        // A bad position alone (the velocity's update stays finite: the push
        // is clamped) is a fault too.
        s.state.leader.position.x = f64::NAN;
        let ctx = StepContext {
            params: &s.params,
            arena: &s.arena,
            runtime: s.runtime,
        };
        stages::drive_leader(&ctx, &mut s.state);
        assert_eq!(s.faults(), faults + 3);
        assert_eq!(s.leader().velocity, DVec2::ZERO);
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

#[cfg(test)]
mod limit_tests {
    use super::*;
    use crate::base::limits::MAX_ROBOTS;

    fn crowd(n: usize) -> World {
        let side = 600;
        let robots = crate::world::fixtures::lattice(n, side, 0.4, DVec2::new(0.2, 0.2));
        World {
            grid: ObstacleGrid::new(2400, 2400, 0.1),
            leader: DVec2::splat(120.0),
            robots,
        }
    }

    /// `n` robots 0.4 m apart in rows of 1 500 over a 600 m square: room
    /// for the robot limit.
    fn wide_crowd(n: usize) -> World {
        let robots = crate::world::fixtures::lattice(n, 1500, 0.4, DVec2::new(0.2, 0.2));
        World {
            grid: ObstacleGrid::new(2400, 2400, 0.25),
            leader: DVec2::splat(300.0),
            robots,
        }
    }

    /// A swarm that gathers after the start: 400 robots 0.8 m apart pulled
    /// to a leader at their centre, each cell of the neighbour grid filling.
    fn gathering() -> Simulation {
        let mut c = Config::default();
        c.potential.leader = crate::base::config::LinkParams {
            xi: 20.0,
            d0: 0.2,
            d1: 40.0,
        };
        c.potential.vehicle = crate::base::config::LinkParams {
            xi: 0.01,
            d0: 0.3,
            d1: 1.5,
        };
        let robots: Vec<DVec2> = (0..400)
            .map(|k: i32| DVec2::new(f64::from(k % 20) * 0.8 + 2.4, f64::from(k / 20) * 0.8 + 2.4))
            .collect();
        let world = crate::world::fixtures::open(200, 200, DVec2::new(10.0, 10.0), &robots);
        Simulation::new(&c, world).expect("a gathering swarm")
    }

    /// The pairs a step examines are counted before it from the points its
    /// pass will sort, so the count is the pass's own; a step that would
    /// examine more than the bound is not taken, the run says why, every
    /// later step is refused too, and a change of parameters lifts it.
    #[test]
    fn a_swarm_that_gathers_past_the_pair_bound_stops_and_says_so() {
        let mut free = gathering();
        free.step();
        let start = free.pairs_in_reach().expect("the neighbour grid");
        assert_eq!(
            start,
            free.scratch().lanes.cells.pairs_visited(),
            "the pass's count"
        );
        let mut gathered = start;
        let mut steps = 1;
        while gathered <= 3 * start {
            free.step();
            steps += 1;
            gathered = free.pairs_in_reach().expect("the neighbour grid");
            assert_eq!(gathered, free.scratch().lanes.cells.pairs_visited());
            assert!(
                steps < 5_000,
                "the swarm gathers: {gathered} pairs of {start}"
            );
        }
        assert_eq!(free.halted(), None, "no bound below the core's own");
        let mut bounded = gathering();
        bounded.set_pair_limit(3 * start);
        bounded.run(steps + 100);
        let Some(Halt::Limit(e)) = bounded.halted() else {
            panic!("stopped at the bound: {:?}", bounded.halted());
        };
        assert_eq!(e.limit, crate::base::limits::Limit::PairsPerStep);
        assert!(e.value > 3 * start, "{e}");
        let at = bounded.step_count();
        assert!(at > 0 && at < steps, "stopped at step {at} of {steps}");
        let held = bounded.body_position(1);
        bounded.run(10);
        assert_eq!(bounded.step_count(), at, "later steps refused too");
        assert_eq!(bounded.body_position(1), held);
        // The step before the halt was exactly the free run's.
        let mut same = gathering();
        same.run(at);
        assert_eq!(same.body_position(1), held);
        // A shorter range d1 means fewer pairs in reach: the run goes on.
        let mut c = bounded.config().clone();
        c.potential.vehicle.d1 = 0.6;
        assert_eq!(bounded.reconfigure(&c), Ok(()));
        assert_eq!(bounded.halted(), None);
        bounded.run(10);
        assert_eq!((bounded.step_count(), bounded.halted()), (at + 10, None));
        bounded.set_pair_limit(u64::MAX);
        assert_eq!(
            bounded.pair_limit,
            crate::base::limits::MAX_PAIRS_PER_STEP,
            "never above the core's"
        );
    }

    /// The robot bound, just inside and just outside, with the count in the error.
    /// From [`stages::PARALLEL_MIN_ROBOTS`] robots a threaded build may split
    /// the sensor pass; without threads (or with them switched off) the
    /// serial pass still reads every robot's rays: the robots by a wall feel
    /// it, with the bits a lone robot there reads.
    #[test]
    fn a_swarm_past_the_parallel_threshold_reads_its_sensors_serially() {
        let mut c = Config::default();
        for link in [&mut c.potential.leader, &mut c.potential.vehicle] {
            (link.d0, link.d1) = (0.5, 1.0);
        }
        let n = stages::PARALLEL_MIN_ROBOTS;
        // 64 columns of robots, 0.5 m apart; a wall 0.5 m past the last one.
        let robots: Vec<DVec2> = (0..n)
            .map(|k| {
                #[expect(clippy::cast_precision_loss, reason = "test lattice")]
                DVec2::new((k % 64) as f64 * 0.5 + 1.0, (k / 64) as f64 * 0.5 + 1.0)
            })
            .collect();
        let wall = |world: &mut World| {
            for row in 0..200 {
                world.grid.set(335, row, true);
            }
        };
        let mut world = crate::world::fixtures::open(400, 200, DVec2::new(2.0, 18.0), &robots);
        wall(&mut world);
        let swarm = Simulation::new(&c, world).expect("valid");
        let mut lone =
            crate::world::fixtures::open(400, 200, DVec2::new(2.0, 18.0), &robots[63..64]);
        wall(&mut lone);
        let lone = Simulation::new(&c, lone).expect("valid");
        let by_wall = swarm.robot(63).repulsion;
        assert!(by_wall.x < 0.0, "the wall pushes back: {by_wall}");
        assert_eq!(by_wall, lone.robot(0).repulsion);
        // Asked for threads or not, large or small, the pass reads afresh.
        for (mut sim, i) in [(swarm, 63), (lone, 0)] {
            for parallel in [true, false] {
                sim.set_parallel(parallel);
                (sim.scratch.readout.rep_x[i], sim.scratch.readout.rep_y[i]) = (0.0, 0.0);
                let ctx = StepContext {
                    params: &sim.params,
                    arena: &sim.arena,
                    runtime: sim.runtime,
                };
                stages::sense(&ctx, &sim.state, &mut sim.scratch);
                assert_eq!(sim.robot(i).repulsion, by_wall, "parallel {parallel}");
            }
        }
    }

    #[test]
    fn worlds_up_to_the_robot_limit_build_and_one_more_is_refused() {
        let mut c = Config::default();
        c.obstacles.sensor_angles_deg.clear();
        // A short range: the grid finds neighbours (all to all would be
        // refused by the pair bound, tested below).
        for link in [&mut c.potential.leader, &mut c.potential.vehicle] {
            (link.d0, link.d1) = (0.5, 1.0);
        }
        // Lean: two million robots with every term kept would be most of
        // a gigabyte in a unit test.
        let lean = Runtime {
            account: Account::Lean,
            ..Runtime::default()
        };
        let at_limit =
            Simulation::with_runtime(&c, wide_crowd(MAX_ROBOTS), lean).expect("at the limit");
        assert_eq!(at_limit.robot_count(), MAX_ROBOTS);
        drop(at_limit);
        let over = Simulation::with_runtime(&c, wide_crowd(MAX_ROBOTS + 1), lean).map(|_| ());
        assert_eq!(
            over,
            Err(BuildError::Limit(crate::base::limits::Exceeded {
                limit: crate::base::limits::Limit::Robots,
                value: MAX_ROBOTS as u64 + 1,
            }))
        );
        let message = over
            .err()
            .map(|e| alloc::format!("{e}"))
            .unwrap_or_default();
        assert!(
            message.contains("2000001") && message.contains("2000000"),
            "{message}"
        );
    }

    /// All to all, the bound is N(N−1)/2 pairs: 44 721 robots make
    /// 999 961 560 pairs and build; 44 722 make 1 000 006 281 and are refused,
    /// with the count; a short range d1 makes the same crowd buildable.
    #[test]
    fn robot_pairs_in_reach_are_bounded_just_inside_and_outside() {
        let mut c = Config::default();
        c.obstacles.sensor_angles_deg.clear();
        for link in [&mut c.potential.leader, &mut c.potential.vehicle] {
            link.d1 = 5000.0;
        }
        const { assert!(44_721 * 44_720 / 2 <= crate::base::limits::MAX_PAIRS_PER_STEP) };
        assert!(Simulation::new(&c, crowd(44_721)).is_ok());
        let over = Simulation::new(&c, crowd(44_722)).map(|_| ());
        assert_eq!(
            over,
            Err(BuildError::Limit(crate::base::limits::Exceeded {
                limit: crate::base::limits::Limit::PairsPerStep,
                value: 44_722 * 44_721 / 2,
            }))
        );
        for link in [&mut c.potential.leader, &mut c.potential.vehicle] {
            (link.d0, link.d1) = (0.5, 1.0);
        }
        assert!(Simulation::new(&c, crowd(44_722)).is_ok());
    }
}

#[cfg(test)]
mod energy_tests {
    use super::*;

    /// Three robots, each linked to the leader and to each other: the energy
    /// is ½ m |q̇|² per robot, plus the leader link's V per robot, plus the
    /// pair link's V once per pair — each term at its own distance.
    #[test]
    fn energy_is_kinetic_plus_each_link_once() {
        let mut c = Config::default();
        // Not 1: ½ m and ½ / m must differ.
        c.robot.mass = 2.0;
        let robots = [
            DVec2::new(7.0, 10.0),
            DVec2::new(10.0, 14.0),
            DVec2::new(13.0, 6.0),
        ];
        let world = crate::world::fixtures::open(200, 200, DVec2::new(10.0, 10.0), &robots);
        let mut sim = Simulation::new(&c, world).expect("valid");
        let t = sim.topology().clone();
        assert_eq!(t.target, [LEADER; 3], "the test's premise");
        let leader_link = t.potential(crate::model::formation::LinkClass::VehicleLeader);
        let pair_link = t.potential(crate::model::formation::LinkClass::VehicleVehicle);
        assert_eq!(
            t.leader_class,
            [crate::model::formation::LinkClass::VehicleLeader; 3]
        );
        let v = [(1.0, 2.0), (0.0, -3.0), (0.5, 0.0)];
        for (i, &(vx, vy)) in v.iter().enumerate() {
            (sim.scratch.readout.qvx[i], sim.scratch.readout.qvy[i]) = (vx, vy);
        }
        let m = c.robot.mass;
        let kinetic = 0.5 * m * (5.0 + 9.0 + 0.25);
        // Distances to the leader 3, 4 and 5; between robots 5, √52 and √73.
        let links = leader_link.energy(3.0) + leader_link.energy(4.0) + leader_link.energy(5.0);
        let pairs =
            pair_link.energy(5.0) + pair_link.energy(52f64.sqrt()) + pair_link.energy(73f64.sqrt());
        let e = sim.energy_parts();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
        assert!(
            close(e.kinetic, kinetic),
            "kinetic {} against {kinetic}",
            e.kinetic
        );
        assert!(
            close(e.potential, links + pairs),
            "potential {} against {}",
            e.potential,
            links + pairs
        );
        assert!(close(sim.energy(), kinetic + links + pairs));
        // Every term counts: none is zero here.
        for term in [
            links,
            pairs,
            leader_link.energy(3.0),
            pair_link.energy(73f64.sqrt()),
        ] {
            assert!(term.abs() > 1e-3, "a term of the test is zero: {term}");
        }
        // A robot on the leader's link is pulled to the leader itself.
        assert_eq!(sim.attraction_point(1), DVec2::new(10.0, 10.0));
    }

    /// Beyond [`crate::world::cells::ALL_PAIRS_UP_TO`] robots the pair energy comes
    /// from the cell list; it must be the all-pairs sum, with and without the
    /// bump (where every pair beyond d1 adds a constant).
    #[test]
    fn cell_list_energy_is_the_all_pairs_energy() {
        for bump in [None, Some(0.5)] {
            // 400 robots: several cells a side, and quick unoptimised (mutation runs).
            let (world, _) = crate::world::swarm::world(400, false, 2);
            let mut c = crate::world::swarm::config(4.0, false);
            c.potential.bump_a_fraction = bump;
            let sim = Simulation::new(&c, world).expect("valid");
            let t = sim.topology();
            let s = sim.scratch();
            let mut pairs = 0.0;
            for i in 0..sim.robot_count() {
                for j in i + 1..sim.robot_count() {
                    let class = t.pair(i, j).expect("one pair set");
                    let d = (DVec2::new(s.readout.qx[i], s.readout.qy[i])
                        - DVec2::new(s.readout.qx[j], s.readout.qy[j]))
                    .length();
                    pairs += t.potential(class).energy(d);
                }
            }
            let by_cells = sim.pair_energy_by_cells();
            assert!(
                (by_cells - pairs).abs() < 1e-9 * pairs.abs().max(1.0),
                "bump {bump:?}: cells {by_cells}, all pairs {pairs}"
            );
            assert!(pairs.abs() > 1.0, "the test has pair energy: {pairs}");
        }
    }

    /// Issue 20: the readout's pair energy works out the bump's quadrature
    /// only for the pairs inside the bump (a < q < d1), plus once per link
    /// class for the constant beyond d1 — not for every candidate pair of
    /// the cell list past a, most of which lie beyond d1 (the Swarm preset's
    /// readout took 523 ms in the browser against a 28 ms step so). Counted,
    /// not timed.
    #[test]
    fn the_cell_list_energy_integrates_only_the_pairs_inside_the_bump() {
        let (world, _) = crate::world::swarm::world(600, false, 2);
        let mut c = crate::world::swarm::config(4.0, false);
        c.potential.bump_a_fraction = Some(0.5);
        let sim = Simulation::new(&c, world).expect("valid");
        let (t, s) = (sim.topology(), sim.scratch());
        let mut inside = 0;
        for i in 0..sim.robot_count() {
            for j in i + 1..sim.robot_count() {
                let p = t.potential(t.pair(i, j).expect("one pair set"));
                let d = (DVec2::new(s.readout.qx[i], s.readout.qy[i])
                    - DVec2::new(s.readout.qx[j], s.readout.qy[j]))
                .length();
                inside += u64::from(p.bump_a.is_some_and(|a| d > a && d < p.d1));
            }
        }
        assert!(inside > 100, "the test has pairs in the bump: {inside}");
        let before = crate::model::potential::QUADRATURES.with(core::cell::Cell::get);
        let _ = sim.pair_energy_by_cells();
        let worked = crate::model::potential::QUADRATURES.with(core::cell::Cell::get) - before;
        assert!(
            worked <= inside + 4,
            "{worked} quadratures for {inside} pairs inside the bump"
        );
    }
}
