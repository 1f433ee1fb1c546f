//! A recorded session: the simulation plus the world it started from and every
//! input since — drives, parameter changes, painted obstacles — so the run can
//! be shared as a link and replayed bit for bit, in the browser or natively.

use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;
use glam::DVec2;

use crate::base::config::{Config, ConfigError};
use crate::base::error::BuildError;
use crate::base::hash::Fnv1a64;
use crate::base::lang::{Explain, Lang};
use crate::base::limits::{Exceeded, Limit};
use crate::exchange::share::{Event, Shared};
use crate::exchange::snapshot::Snapshot;
use crate::step::sim::Simulation;
use crate::step::state::Misfit;
use crate::world::bitmap::{ClassMap, PixelClass, WorldError};

/// Why a session cannot start, take an input or replay one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SessionError {
    /// A parameter out of its domain.
    Config(ConfigError),
    /// The painted world is not one (no leader, a robot in a wall, …).
    World(WorldError),
    /// Parameters and world do not fit together (a hierarchy group no robot is painted in, …).
    Build(BuildError),
    /// A value over one of [`crate::base::limits`]' bounds.
    Limit(Exceeded),
    /// A brush at a point or of a radius that is not a finite number.
    NonFiniteBrush,
    /// An edit that removes the leader.
    RemovesLeader,
    /// An input scheduled for a step the run has passed, or before an
    /// input already scheduled ([`Session::schedule`]).
    Late {
        /// The step it was stamped with.
        step: u64,
        /// The earliest step it could have had.
        earliest: u64,
    },
    /// A snapshot that does not fit the world and parameters it came with.
    Snapshot(crate::step::state::Misfit),
    /// A recorded input that cannot be replayed.
    Replay {
        /// Its place in the recording (0-based).
        event: usize,
        /// The step it is stamped with.
        step: u64,
        /// Why.
        reason: ReplayError,
    },
}

/// Why a recorded input cannot be replayed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ReplayError {
    /// Its parameters are out of their domain.
    Config(ConfigError),
    /// It changes `key`, which decides what the bitmap means: the page
    /// restarts the run for such a change and never records it.
    ShapesWorld {
        /// The parameter changed.
        key: &'static str,
    },
    /// Its parameters do not fit the world.
    Build(BuildError),
    /// It is stamped before the step the recording's snapshot starts at.
    BeforeSnapshot {
        /// The snapshot's step.
        start: u64,
    },
}

impl core::fmt::Display for ReplayError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.explain(Lang::En))
    }
}

impl Explain for ReplayError {
    fn explain(&self, lang: Lang) -> String {
        match (self, lang) {
            (Self::Config(e), _) => e.explain(lang),
            (Self::Build(e), _) => e.explain(lang),
            (Self::ShapesWorld { key }, Lang::En) => {
                format!("it changes `{key}`, which only a restart can change")
            }
            (Self::ShapesWorld { key }, Lang::Pt) => {
                format!("muda `{key}`, que só um recomeço pode mudar")
            }
            (Self::BeforeSnapshot { start }, Lang::En) => {
                format!("it comes before step {start}, where the recording starts")
            }
            (Self::BeforeSnapshot { start }, Lang::Pt) => {
                format!("vem antes do passo {start}, onde a gravação começa")
            }
        }
    }
}

impl core::fmt::Display for SessionError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.explain(Lang::En))
    }
}

impl Explain for SessionError {
    fn explain(&self, lang: Lang) -> String {
        match self {
            Self::Config(e) => e.explain(lang),
            Self::World(e) => e.explain(lang),
            Self::Build(e) => e.explain(lang),
            Self::Limit(e) => e.explain(lang),
            Self::Snapshot(e) => e.explain(lang),
            Self::NonFiniteBrush => lang
                .pick(
                    "a brush needs a finite point and radius",
                    "um pincel precisa de um ponto e de um raio finitos",
                )
                .into(),
            Self::RemovesLeader => lang
                .pick(
                    "the world needs its leader: move it with the leader tool instead of removing it",
                    "o mundo precisa do seu líder: mova-o com a ferramenta do líder em vez de o apagar",
                )
                .into(),
            Self::Late { step, earliest } => match lang {
                Lang::En => format!(
                    "an input for step {step} comes too late: the earliest it can apply is step {earliest}"
                ),
                Lang::Pt => format!(
                    "uma ação para o passo {step} chega tarde demais: o mais cedo que pode aplicar-se é o passo {earliest}"
                ),
            },
            Self::Replay {
                event,
                step,
                reason,
            } => match lang {
                Lang::En => format!(
                    "recorded input {event} (before step {step}) cannot be replayed: {}",
                    reason.explain(lang)
                ),
                Lang::Pt => format!(
                    "a ação gravada {event} (antes do passo {step}) não pode ser reproduzida: {}",
                    reason.explain(lang)
                ),
            },
        }
    }
}

impl core::error::Error for ReplayError {}
impl core::error::Error for SessionError {}

impl From<BuildError> for SessionError {
    fn from(e: BuildError) -> Self {
        match e {
            BuildError::Config(c) => Self::Config(c),
            BuildError::Limit(l) => Self::Limit(l),
            e @ BuildError::Formation(_) => Self::Build(e),
        }
    }
}

/// What a brush paints, in [`Session::paint_at`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Brush {
    /// Obstacle pixels (a live input of the running world).
    Obstacle,
    /// Free pixels (a live input).
    Erase,
    /// Moves the leader (restarts the run).
    Leader,
    /// Places a holonomic robot (restarts the run).
    Robot,
    /// Places a differential-drive robot (restarts the run).
    Differential,
    /// Removes the robots under the brush (restarts the run).
    Remove,
}

/// The simulation and its recording.
#[derive(Clone, Debug)]
pub struct Session {
    start_config: Config,
    start_map: ClassMap,
    /// The run the recording starts from, when it starts past step 0 (a
    /// link of version 5): a rewind goes back to it, not to step 0.
    start_resume: Option<alloc::boxed::Box<Snapshot>>,
    config: Config,
    map: ClassMap,
    sim: Simulation,
    recorded: Vec<(u64, Event)>,
    pending: Vec<(u64, Event)>,
    next_pending: usize,
    hash: Fnv1a64,
    /// The step a replayed recording ends at (0: no recording to replay).
    replay_end: u64,
    /// Counts the paints that changed the world (see [`Session::world_revision`]).
    world_revision: u64,
    /// Counts every change but a step (see [`Session::edits`]); carried
    /// across a restart and a rewind.
    edits: u64,
}

/// Whether `e` drives the leader (a velocity command or a return to its route).
/// A velocity component as inputs record it: rounded to 1/128 m/s, as
/// `f32` — a drag repeats one command for many frames, so recordings stay
/// short, and every replay applies the same bits.
#[must_use]
#[expect(
    clippy::cast_possible_truncation,
    reason = "a velocity, far within f32"
)]
pub fn quantised(x: f64) -> f32 {
    (crate::base::math::floor(x * 128.0 + 0.5) / 128.0) as f32
}

fn is_drive(e: &Event) -> bool {
    matches!(e, Event::Drive { .. } | Event::Route)
}

fn build(config: &Config, map: &ClassMap) -> Result<Simulation, SessionError> {
    config.validate().map_err(SessionError::Config)?;
    let world = map
        .world(
            config.meters_per_pixel,
            config.robot.kind,
            config.robot.radius,
        )
        .map_err(SessionError::World)?;
    Ok(Simulation::new(config, world)?)
}

/// The first parameter of `b` that changes what the bitmap means relative to
/// `a` (the scale, the robots' kind and radius, the hierarchy's groups).
#[must_use]
pub fn world_shaping_change(a: &Config, b: &Config) -> Option<&'static str> {
    if a.meters_per_pixel != b.meters_per_pixel {
        Some("meters_per_pixel")
    } else if a.robot.kind != b.robot.kind {
        Some("robot.kind")
    } else if a.robot.radius != b.robot.radius {
        Some("robot.radius")
    } else if a.hierarchy.as_ref().map(|h| &h.groups) != b.hierarchy.as_ref().map(|h| &h.groups) {
        Some("hierarchy.groups")
    } else {
        None
    }
}

impl Session {
    /// A session of `map` under `config`, at step 0 with nothing recorded.
    ///
    /// # Errors
    /// Invalid parameters or a world that is not one (no leader, …).
    pub fn new(config: Config, map: ClassMap) -> Result<Self, SessionError> {
        let sim = build(&config, &map)?;
        Ok(Self {
            start_config: config.clone(),
            start_map: map.clone(),
            start_resume: None,
            config,
            map,
            sim,
            recorded: Vec::new(),
            pending: Vec::new(),
            next_pending: 0,
            hash: Fnv1a64::new(),
            replay_end: 0,
            world_revision: 0,
            edits: 0,
        })
    }

    /// A session from a share link's contents, ready to replay its inputs.
    ///
    /// Every recorded input is checked here, before the first step, so a
    /// replay that starts is a replay that runs to its end.
    ///
    /// # Errors
    /// A world or parameters that do not build, more steps or inputs than the
    /// limits allow, or a recorded parameter change that is invalid or would
    /// change what the bitmap means.
    pub fn from_shared(shared: Shared) -> Result<Self, SessionError> {
        Limit::Steps
            .check(shared.steps)
            .map_err(SessionError::Limit)?;
        Limit::Events
            .check_count(shared.events.len())
            .map_err(SessionError::Limit)?;
        let mut s = Self::resumed(shared.config, shared.map, shared.resume)?;
        let start = s.sim.step_count();
        if start > shared.steps {
            return Err(SessionError::Snapshot(Misfit::PastEnd));
        }
        if let Some((event, (step, _))) = shared
            .events
            .iter()
            .enumerate()
            .find(|(_, (step, _))| *step < start)
        {
            return Err(SessionError::Replay {
                event,
                step: *step,
                reason: ReplayError::BeforeSnapshot { start },
            });
        }
        let mut config = &s.config;
        for (event, (step, e)) in shared.events.iter().enumerate() {
            let Event::Config(c) = e else { continue };
            let reason = if let Err(e) = c.validate() {
                Some(ReplayError::Config(e))
            } else {
                world_shaping_change(config, c).map(|key| ReplayError::ShapesWorld { key })
            };
            if let Some(reason) = reason {
                return Err(SessionError::Replay {
                    event,
                    step: *step,
                    reason,
                });
            }
            config = c;
        }
        s.pending = shared.events;
        s.replay_end = shared.steps;
        // What the link painted before its first step is its world at step 0.
        s.apply_due()?;
        Ok(s)
    }

    /// A session of `map` under `config` with nothing recorded, at step 0
    /// or, given a snapshot of a run of them, at the snapshot's step with
    /// its trajectory digest.
    fn resumed(
        config: Config,
        map: ClassMap,
        resume: Option<alloc::boxed::Box<Snapshot>>,
    ) -> Result<Self, SessionError> {
        let mut s = Self::new(config, map)?;
        if let Some(snapshot) = resume {
            s.sim
                .resume(snapshot.state.clone())
                .map_err(SessionError::Snapshot)?;
            s.hash = Fnv1a64::resumed(snapshot.digest);
            s.start_resume = Some(snapshot);
        }
        Ok(s)
    }

    /// The session now as share-link contents that start here: the world
    /// and parameters in force, a snapshot of the run at this step, and
    /// only the inputs still to come. Opened, it goes on exactly as this
    /// session does, without replaying the past (a class's late joiner).
    #[must_use]
    pub fn snapshot(&self) -> Shared {
        Shared {
            config: self.config.clone(),
            map: self.map.clone(),
            resume: Some(alloc::boxed::Box::new(Snapshot {
                state: self.sim.state().clone(),
                digest: self.hash.finish(),
            })),
            steps: self.end_step(),
            events: self.pending[self.next_pending..].to_vec(),
        }
    }

    /// The simulation.
    #[must_use]
    pub fn sim(&self) -> &Simulation {
        &self.sim
    }

    /// Lets the steps use every thread of the rayon pool they run in
    /// ([`Simulation::set_parallel`]): the same bits either way, so the
    /// recording and its hash do not change.
    pub fn set_parallel(&mut self, parallel: bool) {
        self.sim.set_parallel(parallel);
    }

    /// The parameters in force.
    #[must_use]
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The world as painted now.
    #[must_use]
    pub fn map(&self) -> &ClassMap {
        &self.map
    }

    /// The current world as canonical RGBA (group colours included).
    #[must_use]
    pub fn map_rgba(&self) -> Vec<u8> {
        self.map.to_rgba(&self.config.group_colours())
    }

    /// FNV-1a 64 over every position at every step so far.
    #[must_use]
    pub fn hash(&self) -> u64 {
        self.hash.finish()
    }

    /// The world hash: FNV-1a 64 of the world as painted now
    /// ([`ClassMap::world_hash`]). A replay that lost or added a stroke has
    /// another one, whatever its trajectory hash says.
    #[must_use]
    pub fn world_hash(&self) -> u64 {
        self.map.world_hash()
    }

    /// A number that changes whenever a paint changes the world of this
    /// session (live or replayed), so a host knows when to redraw it. A
    /// restart, a rewind or a start over begins a new session, and the
    /// count with it.
    #[must_use]
    pub fn world_revision(&self) -> u64 {
        self.world_revision
    }

    /// Whether recorded inputs remain to be replayed.
    #[must_use]
    pub fn replaying(&self) -> bool {
        self.next_pending < self.pending.len()
    }

    /// Whether a recorded drive (a velocity command or a return to the
    /// route) remains to be replayed: while it does, the replay drives the
    /// leader, and a user's drive takes it over ([`Session::take_over`]).
    #[must_use]
    pub fn replaying_drive(&self) -> bool {
        self.pending[self.next_pending..]
            .iter()
            .any(|(_, e)| is_drive(e))
    }

    /// The step a link of the session now would end at: the step the run
    /// is at, or that of the last input still to be replayed if later.
    #[must_use]
    pub fn end_step(&self) -> u64 {
        let last = |events: &[(u64, Event)]| events.last().map_or(0, |e| e.0);
        self.sim
            .step_count()
            .max(last(&self.recorded))
            .max(last(&self.pending[self.next_pending..]))
    }

    /// The step the recording being replayed ends at, while the run has not
    /// reached it (`None` without a recording, after the end, or once taken over).
    #[must_use]
    pub fn replay_end(&self) -> Option<u64> {
        (self.replay_end > self.sim.step_count()).then_some(self.replay_end)
    }

    /// Steps of the recording that is being replayed (0 when none).
    #[must_use]
    pub fn replay_len(&self) -> usize {
        self.pending.len()
    }

    /// Applies one input. Only a parameter change can fail (and then
    /// nothing changes); drives and paint always apply.
    fn apply(&mut self, event: &Event) -> Result<(), BuildError> {
        if let Event::Config(c) = event {
            self.sim.reconfigure(c)?;
            self.config = (**c).clone();
        } else {
            self.apply_input(event);
        }
        Ok(())
    }

    /// Applies a drive or a paint (a parameter change is left to [`Self::apply`]).
    fn apply_input(&mut self, event: &Event) {
        match event {
            Event::Drive { vx, vy } => {
                self.sim
                    .set_leader_velocity(DVec2::new(f64::from(*vx), f64::from(*vy)));
            }
            Event::Config(_) => {}
            Event::Paint {
                col,
                row,
                radius,
                class,
            } => {
                // Paint events carry obstacle or free space only; any other code
                // (a hand-made link) paints free space, so map and grid agree.
                let obstacle = *class == PixelClass::Obstacle.code();
                let class = if obstacle {
                    PixelClass::Obstacle
                } else {
                    PixelClass::Free
                };
                let changed = self.map.paint_disc(
                    f64::from(*col),
                    f64::from(*row),
                    f64::from(*radius),
                    class,
                );
                if !changed.is_empty() {
                    self.world_revision += 1;
                }
                for (c, r) in changed {
                    self.sim.paint(c, r, obstacle);
                }
            }
            Event::Route => self.sim.resume_route(),
            Event::Steer { robot, vx, vy } => {
                let v = DVec2::new(f64::from(*vx), f64::from(*vy));
                self.sim.steer(*robot as usize, Some(v));
            }
            Event::Release { robot } => self.sim.steer(*robot as usize, None),
        }
    }

    /// Applies and records an input.
    fn record(&mut self, event: Event) -> Result<(), BuildError> {
        self.apply(&event)?;
        self.recorded.push((self.sim.step_count(), event));
        self.edits += 1;
        Ok(())
    }

    /// Applies and records a drive or a paint, which cannot fail.
    fn record_input(&mut self, event: Event) {
        self.apply_input(&event);
        self.recorded.push((self.sim.step_count(), event));
        self.edits += 1;
    }

    /// Drives the leader with a velocity command (m/s), rounded to 1/128 m/s
    /// and recorded as `f32`: a drag then repeats the same command for many
    /// frames, so links stay short, and the replayed value is the same bits.
    pub fn drive(&mut self, v: DVec2) {
        let (vx, vy) = (quantised(v.x), quantised(v.y));
        if !(vx.is_finite() && vy.is_finite()) {
            return;
        }
        // The same command as the last one changes nothing, unless the leader
        // went back to its route since.
        let same = matches!(self.recorded.iter().rev().find(|(_, e)| is_drive(e)), Some((_, Event::Drive { vx: a, vy: b })) if *a == vx && *b == vy);
        if !same {
            self.record_input(Event::Drive { vx, vy });
        }
    }

    /// Has a person steer follower `robot` (0-based) at velocity `v` (m/s),
    /// rounded and recorded as [`Session::drive`] records the leader's.
    pub fn steer(&mut self, robot: u32, v: DVec2) {
        let (vx, vy) = (quantised(v.x), quantised(v.y));
        if !(vx.is_finite() && vy.is_finite()) {
            return;
        }
        let last = self.recorded.iter().rev().find_map(|(_, e)| match e {
            Event::Steer { robot: r, vx, vy } if *r == robot => Some(Some((*vx, *vy))),
            Event::Release { robot: r } if *r == robot => Some(None),
            _ => None,
        });
        if last != Some(Some((vx, vy))) {
            self.record_input(Event::Steer { robot, vx, vy });
        }
    }

    /// Hands follower `robot` back to its control law, and records that.
    pub fn release(&mut self, robot: u32) {
        self.record_input(Event::Release { robot });
    }

    /// Schedules `event` to apply before step `step` is taken (when the run
    /// reaches step `step`): how a lockstep client applies the inputs a class
    /// server ordered and stamped. A parameter change is checked now, as a
    /// link's are when it is opened.
    ///
    /// # Errors
    /// [`SessionError::Late`] for a step the run has passed or one before an
    /// input already scheduled; the parameter change's own error; nothing
    /// is scheduled then.
    pub fn schedule(&mut self, step: u64, event: Event) -> Result<(), SessionError> {
        let earliest = self
            .sim
            .step_count()
            .max(self.pending.last().map_or(0, |(at, _)| *at));
        if step < earliest {
            return Err(SessionError::Late { step, earliest });
        }
        Limit::Events
            .check_count(self.recorded.len() + self.pending.len() + 1)
            .map_err(SessionError::Limit)?;
        if let Event::Config(c) = &event {
            c.validate().map_err(SessionError::Config)?;
            let config = self
                .pending
                .iter()
                .rev()
                .find_map(|(_, e)| match e {
                    Event::Config(c) => Some(&**c),
                    _ => None,
                })
                .unwrap_or(&self.config);
            if let Some(key) = world_shaping_change(config, c) {
                return Err(SessionError::Replay {
                    event: self.pending.len(),
                    step,
                    reason: ReplayError::ShapesWorld { key },
                });
            }
        }
        self.pending.push((step, event));
        self.edits += 1;
        Ok(())
    }

    /// Sends the leader back to its scripted route (`[leader] path`), to the
    /// waypoint it was heading for when a drive took it off, and records
    /// that. Without a route it holds still, as a route-less leader does.
    pub fn resume_route(&mut self) {
        self.record_input(Event::Route);
    }

    /// Whether the leader has a scripted route (`[leader] path`) to follow.
    #[must_use]
    pub fn has_route(&self) -> bool {
        !self.config.leader.path.is_empty()
    }

    /// Whether the leader follows its route now (not a drive, not holding).
    #[must_use]
    pub fn on_route(&self) -> bool {
        matches!(
            self.sim.leader().drive,
            crate::model::leader::Drive::Path { .. }
        )
    }

    /// Applies new parameters now and records them. Parameters that decide
    /// what the bitmap means (scale, robot kind and radius, hierarchy groups)
    /// restart the run from the world as painted now, since the bodies change.
    ///
    /// # Errors
    /// Invalid parameters, or a world they do not fit; nothing changes then.
    pub fn set_config(&mut self, config: Config) -> Result<(), SessionError> {
        config.validate().map_err(SessionError::Config)?;
        if world_shaping_change(&self.config, &config).is_some() {
            let map = self.map.clone();
            return self.restart(config, map);
        }
        Ok(self.record(Event::Config(alloc::boxed::Box::new(config)))?)
    }

    /// Gives the robots the host's forces for the steps to come (the
    /// external law, [`Simulation::set_forces`]). Not recorded: a run
    /// under that law has no link that replays it.
    pub fn set_forces(&mut self, forces: impl IntoIterator<Item = DVec2>) {
        self.sim.set_forces(forces);
        self.edits += 1;
    }

    /// Paints obstacle or free space (a disc, in pixels) into the running world.
    pub fn paint(&mut self, col: f64, row: f64, radius: f64, obstacle: bool) {
        #[expect(
            clippy::cast_possible_truncation,
            reason = "the value fits the narrower type here"
        )]
        let event = Event::Paint {
            col: col as f32,
            row: row as f32,
            radius: radius as f32,
            class: u8::from(obstacle),
        };
        self.record_input(event);
    }

    /// Places or removes bodies (leader, robots): the world changes, so the run
    /// restarts from the edited world, keeping the parameters in force.
    ///
    /// # Errors
    /// A world that is not one (two leaders, a robot in a wall); nothing changes then.
    pub fn edit_bodies(
        &mut self,
        col: f64,
        row: f64,
        radius: f64,
        class: PixelClass,
    ) -> Result<(), SessionError> {
        let mut map = self.map.clone();
        if class == PixelClass::Leader {
            // There is one leader: placing it moves it.
            for r in 0..map.height() {
                for c in 0..map.width() {
                    if map.get(c, r) == PixelClass::Leader {
                        map.set(c, r, PixelClass::Free);
                    }
                }
            }
        }
        map.paint_disc(col, row, radius, class);
        self.restart(self.config.clone(), map)
    }

    /// Paints with `brush` a disc of `radius` metres at world point `at`
    /// (metres, y up): obstacles change the running world and are recorded;
    /// bodies restart the run from the edited world. A body brush places one
    /// body (a one-pixel blob) whatever the radius; removing takes at least
    /// one pixel.
    ///
    /// # Errors
    /// An edit that leaves no valid world — removing the leader, two bodies
    /// in one blob, a robot in a wall — in words; nothing changes then.
    pub fn paint_at(&mut self, brush: Brush, at: DVec2, radius: f64) -> Result<(), SessionError> {
        let s = self.config.meters_per_pixel;
        let (col, row) = (at.x / s, f64::from(self.map.height()) - at.y / s);
        let r = radius / s;
        if !(col.is_finite() && row.is_finite() && r.is_finite()) {
            return Err(SessionError::NonFiniteBrush);
        }
        let class = match brush {
            Brush::Obstacle | Brush::Erase => {
                self.paint(col, row, r, brush == Brush::Obstacle);
                return Ok(());
            }
            Brush::Leader => PixelClass::Leader,
            Brush::Robot => PixelClass::Robot,
            Brush::Differential => PixelClass::Differential,
            Brush::Remove => PixelClass::Free,
        };
        let r = if class == PixelClass::Free {
            r.max(1.0)
        } else {
            0.5
        };
        self.edit_bodies(col, row, r, class).map_err(|e| {
            // The bitmap's own words ("paint one red pixel") are for files;
            // here the leader is moved, never removed.
            if e == SessionError::World(WorldError::NoLeader) {
                SessionError::RemovesLeader
            } else {
                e
            }
        })
    }

    /// Starts over from `map` and `config`, with an empty recording.
    ///
    /// # Errors
    /// When they do not build; nothing changes then.
    pub fn restart(&mut self, config: Config, map: ClassMap) -> Result<(), SessionError> {
        let edits = self.edits + 1;
        *self = Self::new(config, map)?;
        self.edits = edits;
        Ok(())
    }

    /// Back to the start of the recording: same world and parameters, and the
    /// recorded inputs armed for replay.
    ///
    /// # Errors
    /// Never in practice: the start built once. Should it not build again,
    /// the session is left as it was.
    pub fn rewind(&mut self) -> Result<(), SessionError> {
        let end = self.end_step();
        let mut fresh = Self::resumed(
            self.start_config.clone(),
            self.start_map.clone(),
            self.start_resume.clone(),
        )?;
        let mut events = self.recorded.clone();
        events.extend(self.pending[self.next_pending..].iter().cloned());
        fresh.pending = events;
        fresh.replay_end = end;
        // Inputs of step 0 (a stroke painted before the first step) are the
        // world at step 0: applied now, not at the first step.
        fresh.apply_due()?;
        fresh.edits = self.edits + 1;
        *self = fresh;
        Ok(())
    }

    /// Starts over from the world as it is now — every stroke painted so far
    /// in it — under the parameters in force, at step 0 with nothing
    /// recorded (the bodies back where the world places them).
    ///
    /// # Errors
    /// Never in practice: the world and parameters are the running ones.
    /// Should they not build, the session is left as it was.
    pub fn start_over(&mut self) -> Result<(), SessionError> {
        let (config, map) = (self.config.clone(), self.map.clone());
        self.restart(config, map)
    }

    /// The user takes over the drive of a replay: the recorded drives not
    /// yet applied (velocity commands, returns to the route) are dropped,
    /// and the rest of the recording — strokes and parameter changes, the
    /// user's world — still applies at its steps.
    pub fn take_over(&mut self) {
        let later = self.pending.split_off(self.next_pending);
        self.pending
            .extend(later.into_iter().filter(|(_, e)| !is_drive(e)));
        self.replay_end = 0;
        self.edits += 1;
    }

    /// Applies every replayed input due by now (stamped with the step the
    /// run is at, or earlier).
    fn apply_due(&mut self) -> Result<(), SessionError> {
        self.apply_due_by(self.sim.step_count())
    }

    /// Applies every replayed input stamped with step `by` or earlier, each
    /// recorded at its own step or the run's, whichever is later — the step
    /// a run that took each step itself applies it at. A replayed input is
    /// part of the run's steps, not an edit ([`Self::edits`]).
    fn apply_due_by(&mut self, by: u64) -> Result<(), SessionError> {
        while let Some((at, _)) = self.pending.get(self.next_pending) {
            if *at > by {
                break;
            }
            let (step, event) = self.pending[self.next_pending].clone();
            let index = self.next_pending;
            self.next_pending += 1;
            self.apply(&event).map_err(|e| SessionError::Replay {
                event: index,
                step,
                reason: ReplayError::Build(e),
            })?;
            self.recorded.push((step.max(self.sim.step_count()), event));
        }
        Ok(())
    }

    /// Advances one step, then applies the replayed inputs due at the step
    /// reached — so the world a host shows between steps already holds them
    /// (none moves a body, so the trajectory is the same as applying them
    /// just before the next step).
    ///
    /// # Errors
    /// A replayed parameter change that does not apply (checked when the
    /// session was made from a link, so not met in practice); the input is
    /// dropped.
    pub fn step(&mut self) -> Result<(), SessionError> {
        // Due inputs are applied as soon as their step is reached, so none
        // waits here in practice; this keeps a step from ever passing one.
        self.apply_due()?;
        let before = self.sim.step_count();
        self.sim.step();
        // A refused step (`Simulation::halted`) moved nothing: nothing to hash.
        if self.sim.step_count() > before {
            self.sim.hash_positions(&mut self.hash);
        }
        self.apply_due()
    }

    /// Advances `n` steps.
    ///
    /// # Errors
    /// The first error of [`Session::step`].
    pub fn run_steps(&mut self, n: u64) -> Result<(), SessionError> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// The run at its step — its state and trajectory digest — as
    /// [`Self::adopt`] takes it: what a worker that steps a copy of this
    /// session hands back.
    #[must_use]
    pub fn progress(&self) -> Snapshot {
        Snapshot {
            state: self.sim.state().clone(),
            digest: self.hash.finish(),
        }
    }

    /// Counts every change of this session but a step: each input the host
    /// gives (applied and recorded, or scheduled), a take-over, a restart, a
    /// rewind. A replayed input is part of the steps and is not counted. It never
    /// goes back, so a host that handed the run to another thread to step
    /// knows whether what comes back is still this run's ([`Self::adopt`]).
    #[must_use]
    pub fn edits(&self) -> u64 {
        self.edits
    }

    /// Takes on the run at a later step: `snapshot` is this session stepped
    /// on elsewhere — a copy made from [`Self::snapshot`] and given the same
    /// inputs at the same steps since (a page's worker). The replayed inputs
    /// due by the snapshot's step apply here as they did there, stamped with
    /// their own steps; then the bodies, the digest and the step count are
    /// the snapshot's. The last step's account (forces, who heard whom) is
    /// not carried: the readout holds the control points and readings of
    /// the state taken on, as after a resume.
    ///
    /// # Errors
    /// A snapshot at an earlier step than this session's, or one that does
    /// not fit its world ([`Misfit`]); a replayed parameter change that does
    /// not apply (checked when the session was made from a link, so not met
    /// in practice). Inputs due are applied before the state is checked, so
    /// after an error the session is the caller's to drop or restart.
    pub fn adopt(&mut self, snapshot: Snapshot) -> Result<(), SessionError> {
        // Everything a step changes is in the state (the parameters and the
        // world change only by inputs, applied here too): taking the state
        // on takes the steps on.
        let at = snapshot.state.step;
        if at < self.sim.step_count() {
            return Err(SessionError::Snapshot(Misfit::Earlier));
        }
        self.apply_due_by(at)?;
        self.sim
            .resume(snapshot.state)
            .map_err(SessionError::Snapshot)?;
        self.hash = Fnv1a64::resumed(snapshot.digest);
        Ok(())
    }

    /// The whole session as share-link contents: start world, start parameters,
    /// every input and the steps taken.
    #[must_use]
    pub fn shared(&self) -> Shared {
        let mut events = self.recorded.clone();
        events.extend(self.pending[self.next_pending..].iter().cloned());
        Shared {
            config: self.start_config.clone(),
            map: self.start_map.clone(),
            resume: self.start_resume.clone(),
            steps: self.end_step(),
            events,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> ClassMap {
        let mut m = ClassMap::new(200, 120).expect("size");
        m.set(50, 60, PixelClass::Leader);
        for (c, r) in [(20, 40), (30, 80), (25, 60)] {
            m.set(c, r, PixelClass::Robot);
        }
        m.paint_disc(120.0, 60.0, 8.0, PixelClass::Obstacle);
        m
    }

    fn drive_around(s: &mut Session) {
        for step in 0..600u32 {
            if step % 50 == 0 {
                let a = f64::from(step) / 100.0;
                s.drive(DVec2::new(a.cos(), a.sin()));
            }
            if step == 200 {
                let mut c = s.config().clone();
                c.potential.vehicle.xi *= 2.0;
                s.set_config(c).expect("valid");
            }
            if step == 300 {
                s.paint(80.0, 40.0, 3.0, true);
            }
            s.step().expect("steps");
        }
    }

    /// Taking over a replay keeps what was replayed, records the new drive
    /// and drops the recorded drive after it — but the recorded stroke and
    /// parameter change, the user's world, still come at their steps.
    #[test]
    fn taking_over_cuts_the_recorded_drive_and_keeps_the_world() {
        let mut live = Session::new(Config::default(), map()).expect("valid");
        drive_around(&mut live);
        let xi = live.config().potential.vehicle.xi;
        live.rewind().expect("steps");
        assert_eq!(
            live.replay_end(),
            Some(600),
            "the replay knows where the recording ends"
        );
        live.run_steps(100).expect("steps");
        assert!(live.replaying() && live.replaying_drive());
        live.take_over();
        assert!(!live.replaying_drive(), "the rest of the drive is dropped");
        assert!(live.replaying(), "the stroke and the change are not");
        assert_eq!(live.replay_end(), None, "no end to stop at any more");
        live.drive(DVec2::new(0.0, -2.0));
        assert_eq!(live.end_step(), 300, "a link now would run to the stroke");
        live.run_steps(250).expect("steps");
        assert!(!live.replaying());
        assert_eq!(
            live.config().potential.vehicle.xi,
            xi,
            "the change of step 200"
        );
        assert_eq!(
            live.map().get(80, 40),
            PixelClass::Obstacle,
            "the stroke of step 300"
        );
        let shared = live.shared();
        assert_eq!(shared.steps, 350, "the link ends where the run is");
        let drives: Vec<u64> = shared
            .events
            .iter()
            .filter(|(_, e)| is_drive(e))
            .map(|(at, _)| *at)
            .collect();
        // The recorded drive up to the take-over — its command of step 100
        // applied as step 100 was reached — then the new one.
        assert_eq!(drives, [0, 50, 100, 100]);
        assert!(
            matches!(shared.events[3], (100, Event::Drive { vx, vy }) if vx == 0.0 && vy == -2.0),
            "{:?}",
            shared.events
        );
        // The cut recording replays to the same run and the same world.
        let mut again = Session::from_shared(shared).expect("builds");
        again.run_steps(350).expect("steps");
        assert_eq!(again.hash(), live.hash());
        assert_eq!(again.world_hash(), live.world_hash());
    }

    /// Issue 20: a stroke painted before the first step is the world at
    /// step 0 after a rewind; one painted while running comes back at its
    /// step; a start over keeps both in its start world, with the
    /// parameters in force and nothing to replay.
    #[test]
    fn paints_survive_a_rewind_and_a_start_over() {
        let mut live = Session::new(Config::default(), map()).expect("valid");
        let bare = live.world_hash();
        live.paint(150.0, 20.0, 4.0, true);
        let first = live.world_hash();
        assert_ne!(first, bare, "a stroke changes the world hash");
        live.rewind().expect("rewinds");
        assert_eq!(live.map().get(150, 20), PixelClass::Obstacle);
        assert!(
            live.sim().grid().is_obstacle(150, 20),
            "the running world too"
        );
        assert_eq!(live.world_hash(), first, "at step 0, before any step");
        live.drive(DVec2::new(0.5, 0.0));
        live.run_steps(50).expect("steps");
        live.paint(150.0, 100.0, 4.0, true);
        let mut c = live.config().clone();
        c.potential.vehicle.d0 = 4.0;
        live.set_config(c).expect("valid");
        live.run_steps(50).expect("steps");
        let (both, hash) = (live.world_hash(), live.hash());

        live.rewind().expect("rewinds");
        assert_eq!(live.world_hash(), first, "step 0: the first stroke only");
        let revision = live.world_revision();
        live.run_steps(49).expect("steps");
        assert_eq!(live.world_revision(), revision, "nothing painted yet");
        live.step().expect("steps");
        assert!(
            live.world_revision() > revision,
            "the replayed stroke is a change a host sees"
        );
        assert_eq!(
            live.world_hash(),
            both,
            "the second stroke is back at step 50"
        );
        assert!(live.sim().grid().is_obstacle(150, 100));
        live.run_steps(50).expect("steps");
        assert_eq!(live.hash(), hash, "the replay is the run");

        live.start_over().expect("starts over");
        assert_eq!(live.sim().step_count(), 0);
        assert!(!live.replaying());
        assert_eq!(
            live.world_hash(),
            both,
            "the world as it was, both strokes in it"
        );
        assert_eq!(
            live.config().potential.vehicle.d0,
            4.0,
            "the parameters in force"
        );
        assert_eq!(
            live.sim().leader().position,
            Session::new(Config::default(), map())
                .expect("valid")
                .sim()
                .leader()
                .position,
            "the bodies where the world places them"
        );
        let shared = live.shared();
        assert!(shared.events.is_empty(), "nothing recorded");
        assert_eq!(shared.config.potential.vehicle.d0, 4.0);
        assert_eq!(shared.map.world_hash(), both);
        live.rewind().expect("rewinds");
        assert_eq!(live.world_hash(), both, "and a rewind keeps them");
    }

    /// Issue 20: a link opens with the strokes of its step 0 in its world,
    /// replays the later ones at their steps, and ends at the live run's
    /// world hash as well as its trajectory hash.
    #[test]
    fn a_link_with_strokes_opens_with_them_and_replays_to_the_same_world_hash() {
        let mut live = Session::new(Config::default(), map()).expect("valid");
        live.paint(150.0, 20.0, 4.0, true);
        let first = live.world_hash();
        live.paint(120.0, 60.0, 3.0, false); // an erased bite of the obstacle
        let opened = live.world_hash();
        drive_around(&mut live);
        let text = crate::exchange::share::encode(&live.shared());
        let mut replay =
            Session::from_shared(crate::exchange::share::decode(&text).expect("decodes"))
                .expect("builds");
        assert_ne!(first, opened);
        assert_eq!(
            replay.world_hash(),
            opened,
            "step 0's strokes, before any step"
        );
        assert_eq!(replay.map().get(150, 20), PixelClass::Obstacle);
        assert_eq!(replay.map().get(120, 60), PixelClass::Free);
        replay.run_steps(600).expect("steps");
        assert_eq!(replay.world_hash(), live.world_hash());
        assert_eq!(replay.hash(), live.hash());
    }

    /// A drive takes the leader off its route and remembers where;
    /// resuming heads for that waypoint again, is recorded (a version-2
    /// link) and replays, and a drive after it is recorded even when it is
    /// the command given before.
    #[test]
    fn the_leader_resumes_its_route_where_it_left_it() {
        let mut c = Config::default();
        c.leader.path = alloc::vec![[7.0, 7.0], [16.0, 9.0], [16.0, 11.0]];
        let mut live = Session::new(c, map()).expect("valid");
        assert!(live.has_route() && live.on_route());
        live.run_steps(500).expect("steps");
        let heading = match &live.sim().leader().drive {
            crate::model::leader::Drive::Path { next, .. } => *next,
            d => panic!("on the route: {d:?}"),
        };
        assert!(heading >= 1, "past the first waypoint");
        live.drive(DVec2::new(0.0, 1.0));
        assert!(!live.on_route());
        live.run_steps(100).expect("steps");
        live.resume_route();
        assert!(live.on_route());
        assert!(
            matches!(live.sim().leader().drive, crate::model::leader::Drive::Path { next, .. } if next == heading),
            "{:?}",
            live.sim().leader().drive
        );
        live.run_steps(100).expect("steps");
        live.drive(DVec2::new(0.0, 1.0));
        assert!(
            !live.on_route(),
            "the same command as before still takes it off"
        );
        live.run_steps(20).expect("steps");
        let shared = live.shared();
        assert!(shared
            .events
            .iter()
            .any(|(at, e)| *at == 600 && *e == Event::Route));
        let text = crate::exchange::share::encode(&shared);
        let mut replay =
            Session::from_shared(crate::exchange::share::decode(&text).expect("decodes"))
                .expect("builds");
        replay.run_steps(720).expect("steps");
        assert_eq!(replay.hash(), live.hash());
        let mut none = Session::new(Config::default(), map()).expect("valid");
        assert!(!none.has_route());
        none.resume_route();
        assert_eq!(
            none.sim().leader().drive,
            crate::model::leader::Drive::Hold,
            "no route: it holds"
        );
    }

    #[test]
    fn a_shared_session_replays_to_the_same_hash() {
        let mut live = Session::new(Config::default(), map()).expect("valid");
        drive_around(&mut live);
        let text = crate::exchange::share::encode(&live.shared());
        let shared = crate::exchange::share::decode(&text).expect("decodes");
        assert_eq!(shared.steps, 600);
        let mut replay = Session::from_shared(shared).expect("builds");
        for _ in 0..600 {
            replay.step().expect("steps");
        }
        assert!(!replay.replaying());
        assert_eq!(replay.hash(), live.hash());
        assert_eq!(
            replay.map(),
            live.map(),
            "the painted obstacle is replayed too"
        );
        // Rewinding the live session replays it once more, identically.
        live.rewind().expect("steps");
        for _ in 0..600 {
            live.step().expect("steps");
        }
        assert_eq!(live.hash(), replay.hash());
    }

    #[test]
    fn a_replayed_paint_never_adds_bodies() {
        let mut live = Session::new(Config::default(), map()).expect("valid");
        live.step().expect("steps");
        let mut shared = live.shared();
        // A hand-made link that "paints" a robot (code 3) paints free space.
        shared.events.push((
            0,
            Event::Paint {
                col: 150.0,
                row: 20.0,
                radius: 2.0,
                class: 3,
            },
        ));
        let mut replay = Session::from_shared(shared).expect("builds");
        replay.step().expect("steps");
        assert_eq!(replay.map().get(150, 20), PixelClass::Free);
        assert_eq!(replay.sim().robots().len(), 3);
    }

    #[test]
    fn world_shaping_parameters_restart_with_the_new_bodies() {
        let mut s = Session::new(Config::default(), map()).expect("valid");
        s.run_steps(50).expect("steps");
        let mut c = s.config().clone();
        c.robot.kind = crate::base::config::RobotKind::Differential;
        s.set_config(c).expect("valid");
        assert_eq!(s.sim().step_count(), 0, "restarted");
        assert!(s
            .sim()
            .robots()
            .all(|r| r.kind() == crate::base::config::RobotKind::Differential));
        let mut c = s.config().clone();
        c.robot.radius = 5.0; // robots would overlap the obstacle... and each other
        c.potential.leader.xi = 0.2;
        let before = s.config().clone();
        if s.set_config(c).is_err() {
            assert_eq!(s.config(), &before, "a refused change changes nothing");
        }
        let mut c = s.config().clone();
        c.robot.kappa = 3.0;
        s.run_steps(10).expect("steps");
        s.set_config(c).expect("valid");
        assert_eq!(s.sim().step_count(), 10, "other parameters apply live");
    }

    #[test]
    fn inputs_change_the_hash_and_bad_edits_change_nothing() {
        let mut a = Session::new(Config::default(), map()).expect("valid");
        let mut b = a.clone();
        a.drive(DVec2::new(1.0, 0.0));
        for _ in 0..100 {
            a.step().expect("steps");
            b.step().expect("steps");
        }
        assert_ne!(a.hash(), b.hash());
        let before = b.map().clone();
        // A robot painted into the obstacle is refused.
        assert!(b.edit_bodies(120.0, 60.0, 1.0, PixelClass::Robot).is_err());
        assert_eq!(b.map(), &before);
        // Moving the leader restarts the run at step 0.
        b.edit_bodies(10.0, 10.0, 1.0, PixelClass::Leader)
            .expect("valid");
        assert_eq!(b.sim().step_count(), 0);
        assert!(b.sim().leader().position.x < 2.0);
    }

    /// Every way a session refuses an input, as the error and in words.
    #[test]
    fn every_refusal_says_what_is_wrong() {
        use alloc::string::ToString;
        let live = Session::new(Config::default(), map()).expect("valid");
        let with_event = |event: Event| {
            let mut shared = live.shared();
            shared.events = alloc::vec![(0, Event::Drive { vx: 1.0, vy: 0.0 }), (5, event)];
            shared.steps = 10;
            Session::from_shared(shared)
                .map(|_| ())
                .map_err(|e| (e.to_string(), e))
        };
        let mut wider = Config::default();
        wider.robot.radius += 0.1;
        let (words, e) =
            with_event(Event::Config(alloc::boxed::Box::new(wider))).expect_err("refused");
        assert_eq!(
            e,
            SessionError::Replay {
                event: 1,
                step: 5,
                reason: ReplayError::ShapesWorld {
                    key: "robot.radius"
                }
            }
        );
        assert_eq!(
            words,
            "recorded input 1 (before step 5) cannot be replayed: \
             it changes `robot.radius`, which only a restart can change"
        );
        let mut bad = Config::default();
        bad.dt = 0.0;
        let (words, e) =
            with_event(Event::Config(alloc::boxed::Box::new(bad))).expect_err("refused");
        assert!(
            matches!(e, SessionError::Replay { reason: ReplayError::Config(ref c), .. } if c.key == "dt"),
            "{e:?}"
        );
        assert!(
            words.starts_with("recorded input 1 (before step 5) cannot be replayed: ")
                && words.contains("dt"),
            "{words}"
        );
        let mut long = live.shared();
        long.steps = crate::base::limits::MAX_STEPS + 1;
        let e = Session::from_shared(long)
            .map(|_| ())
            .expect_err("too long");
        assert!(matches!(e, SessionError::Limit(_)), "{e:?}");
        assert!(e.to_string().contains("1000001"), "{e}");
        let mut s = live.clone();
        let e = s
            .paint_at(Brush::Obstacle, DVec2::new(f64::NAN, 1.0), 1.0)
            .expect_err("NaN");
        assert_eq!(e, SessionError::NonFiniteBrush);
        assert_eq!(e.to_string(), "a brush needs a finite point and radius");
        // The leader's pixel (50, 60) of 120 rows at 0.1 m: (5.05, 5.95) m.
        let e = s
            .paint_at(Brush::Remove, DVec2::new(5.05, 5.95), 0.3)
            .expect_err("the leader");
        assert_eq!(e, SessionError::RemovesLeader);
        assert!(
            e.to_string().starts_with("the world needs its leader"),
            "{e}"
        );
        let e = s
            .paint_at(Brush::Robot, DVec2::new(12.05, 5.95), 0.1)
            .expect_err("in the wall");
        assert!(matches!(e, SessionError::World(_)), "{e:?}");
        assert!(!e.to_string().is_empty());
        let mut grouped = Config::default();
        grouped.hierarchy = Some(crate::base::config::HierarchyConfig {
            groups: alloc::vec!["#ff8000".into()],
            ..crate::base::config::HierarchyConfig::default()
        });
        let e = Session::new(grouped, map())
            .map(|_| ())
            .expect_err("no robot of the group");
        assert!(matches!(e, SessionError::Build(_)), "{e:?}");
        assert!(e.to_string().contains("ff8000"), "{e}");
        assert_eq!(s.map(), live.map(), "nothing refused changed the world");
    }

    /// Each brush works at the world point it is given (metres, y up, on
    /// pixels of 0.1 m in a map 120 pixels high): obstacles and erasing
    /// paint the running world and are recorded; bodies restart the run.
    #[test]
    fn brushes_paint_at_the_world_point_they_are_given() {
        let mut s = Session::new(Config::default(), map()).expect("valid");
        s.run_steps(5).expect("steps");
        // (3.05, 2.05) m is pixel (30, 99): row 120 − 20.5.
        let at = DVec2::new(3.05, 2.05);
        s.paint_at(Brush::Obstacle, at, 0.3).expect("paints");
        assert_eq!(s.map().get(30, 99), PixelClass::Obstacle);
        assert_eq!(
            s.map().get(33, 99),
            PixelClass::Obstacle,
            "0.3 m: three pixels"
        );
        assert_eq!(s.map().get(35, 99), PixelClass::Free);
        assert!(s.sim().grid().is_obstacle(30, 99), "the running world too");
        assert_eq!(s.sim().step_count(), 5, "obstacles do not restart");
        assert!(matches!(
            s.shared().events.last(),
            Some((5, Event::Paint { class: 1, .. }))
        ));
        s.paint_at(Brush::Erase, at, 0.3).expect("erases");
        assert_eq!(s.map().get(30, 99), PixelClass::Free);
        assert!(!s.sim().grid().is_obstacle(30, 99));
        // A robot, a differential one, the leader, and a removal: restarts.
        s.paint_at(Brush::Robot, DVec2::new(15.05, 10.05), 0.3)
            .expect("a robot");
        assert_eq!((s.sim().step_count(), s.sim().robot_count()), (0, 4));
        assert_eq!(
            s.map().get(150, 19),
            PixelClass::Robot,
            "one pixel whatever the radius"
        );
        assert_eq!(s.map().get(151, 19), PixelClass::Free);
        s.paint_at(Brush::Differential, DVec2::new(16.05, 10.05), 0.3)
            .expect("a robot");
        assert_eq!(s.map().get(160, 19), PixelClass::Differential);
        s.paint_at(Brush::Leader, DVec2::new(2.05, 10.05), 0.3)
            .expect("moved");
        assert_eq!(
            (s.map().get(20, 19), s.map().get(50, 60)),
            (PixelClass::Leader, PixelClass::Free)
        );
        s.paint_at(Brush::Remove, DVec2::new(15.05, 10.05), 0.05)
            .expect("removed");
        assert_eq!(s.map().get(150, 19), PixelClass::Free, "at least one pixel");
        assert_eq!(s.sim().robot_count(), 4);
        // Not a number anywhere is refused.
        for (p, r) in [
            (DVec2::new(1.0, f64::NAN), 1.0),
            (DVec2::new(1.0, 1.0), f64::NAN),
        ] {
            assert_eq!(
                s.paint_at(Brush::Obstacle, p, r),
                Err(SessionError::NonFiniteBrush)
            );
        }
    }

    /// A drive that is not a number is not recorded; a replay knows its
    /// length and where it ends, until the run gets there.
    #[test]
    fn a_replay_knows_its_length_and_end() {
        let mut live = Session::new(Config::default(), map()).expect("valid");
        live.drive(DVec2::new(1.0, 0.0));
        live.drive(DVec2::new(f64::NAN, 1.0));
        live.drive(DVec2::new(1.0, f64::INFINITY));
        live.run_steps(4).expect("steps");
        live.drive(DVec2::new(0.0, 1.0));
        live.run_steps(6).expect("steps");
        let shared = live.shared();
        assert_eq!(shared.events.len(), 2, "{:?}", shared.events);
        let mut replay = Session::from_shared(shared).expect("builds");
        assert_eq!(replay.replay_len(), 2);
        replay.run_steps(9).expect("steps");
        assert_eq!(replay.replay_end(), Some(10));
        replay.step().expect("steps");
        assert_eq!(replay.replay_end(), None, "at its end");
        assert_eq!(replay.hash(), live.hash());
    }

    #[test]
    fn what_changes_the_meaning_of_the_bitmap_is_named() {
        let a = Config::default();
        let changed = |edit: fn(&mut Config)| {
            let mut b = a.clone();
            edit(&mut b);
            world_shaping_change(&a, &b)
        };
        assert_eq!(world_shaping_change(&a, &a), None);
        assert_eq!(
            changed(|c| c.potential.leader.xi = 9.0),
            None,
            "a force, not the world"
        );
        assert_eq!(
            changed(|c| c.meters_per_pixel *= 2.0),
            Some("meters_per_pixel")
        );
        assert_eq!(
            changed(|c| c.robot.kind = crate::base::config::RobotKind::Differential),
            Some("robot.kind")
        );
        assert_eq!(changed(|c| c.robot.radius += 0.1), Some("robot.radius"));
        assert_eq!(
            changed(|c| c.hierarchy = Some(crate::base::config::HierarchyConfig::default())),
            Some("hierarchy.groups")
        );
        assert_eq!(
            changed(|c| {
                c.robot.radius += 0.1;
                c.meters_per_pixel *= 2.0;
            }),
            Some("meters_per_pixel"),
            "the first in the documented order"
        );
    }

    /// The class's lockstep in one test: inputs recorded live by one
    /// session and the same inputs scheduled ahead on another (as a client
    /// gets them from the server) give the same trajectory, bit for bit, at
    /// every step — steering included.
    #[test]
    fn inputs_scheduled_ahead_replay_what_was_recorded_live() {
        let mut live = Session::new(Config::default(), map()).expect("valid");
        for step in 0..400u32 {
            match step {
                20 => live.drive(DVec2::new(1.0, 0.5)),
                50 => live.steer(1, DVec2::new(0.0, 1.5)),
                120 => live.steer(1, DVec2::new(-1.0, 0.0)),
                200 => live.release(1),
                250 => {
                    let mut c = live.config().clone();
                    c.potential.vehicle.xi *= 2.0;
                    live.set_config(c).expect("valid");
                }
                _ => {}
            }
            live.step().expect("steps");
        }
        let recorded = live.shared().events;
        assert_eq!(recorded.len(), 5);
        let mut client = Session::new(Config::default(), map()).expect("valid");
        let mut hashes = (Vec::new(), Vec::new());
        // The client learns each input only a little before its step.
        let mut next = 0;
        for step in 0..400u64 {
            while next < recorded.len() && recorded[next].0 <= step + 3 {
                client
                    .schedule(recorded[next].0, recorded[next].1.clone())
                    .expect("in time");
                next += 1;
            }
            client.step().expect("steps");
            hashes.0.push(client.hash());
        }
        let mut fresh = Session::from_shared(Shared {
            config: Config::default(),
            map: map(),
            resume: None,
            steps: 400,
            events: recorded.clone(),
        })
        .expect("valid");
        for _ in 0..400 {
            fresh.step().expect("steps");
            hashes.1.push(fresh.hash());
        }
        assert_eq!(hashes.0, hashes.1);
        assert_eq!(client.shared().events, recorded);
    }

    #[test]
    fn an_input_for_a_step_passed_is_refused_and_nothing_is_scheduled() {
        let mut s = Session::new(Config::default(), map()).expect("valid");
        s.run_steps(10).expect("steps");
        let late = s.schedule(9, Event::Route).expect_err("late");
        assert_eq!(
            late,
            SessionError::Late {
                step: 9,
                earliest: 10
            }
        );
        assert!(late.explain(Lang::Pt).contains("tarde demais"));
        s.schedule(15, Event::Route).expect("ahead");
        assert_eq!(
            s.schedule(12, Event::Route),
            Err(SessionError::Late {
                step: 12,
                earliest: 15
            }),
            "before an input already scheduled"
        );
        let mut bad = s.config().clone();
        bad.dt = -1.0;
        assert!(matches!(
            s.schedule(20, Event::Config(alloc::boxed::Box::new(bad))),
            Err(SessionError::Config(_))
        ));
        assert_eq!(s.replay_len(), 1);
    }

    /// A steered robot goes where it is sent, not where its link pulls it,
    /// and its link takes it back once it is released.
    #[test]
    fn a_steered_robot_follows_its_command_and_its_law_once_released() {
        let mut s = Session::new(Config::default(), map()).expect("valid");
        s.run_steps(600).expect("settles");
        let at = |s: &Session| s.sim().robot(0).body.control_point();
        let leader = s.sim().leader().position;
        let start = at(&s);
        s.steer(0, DVec2::new(0.0, -1.0));
        s.run_steps(300).expect("steps");
        let sent = at(&s);
        assert!(
            sent.y < start.y - 2.0,
            "steered down 3 s at 1 m/s: {start} → {sent}"
        );
        assert!(s.sim().robot(0).body.control_velocity().y < -0.8);
        assert_eq!(s.sim().steered(), &[(0, DVec2::new(0.0, -1.0))]);
        s.release(0);
        s.run_steps(1500).expect("steps");
        assert!(s.sim().steered().is_empty());
        let back = at(&s);
        assert!(
            (back - start).length() < (sent - start).length() - 1.0,
            "its links pull it back to its place in the formation: {start} → {sent} → {back}"
        );
        assert_eq!(s.sim().leader().position, leader, "the leader held still");
        // A command that is not finite steers nothing; a robot that does
        // not exist is left alone.
        s.steer(0, DVec2::new(f64::NAN, 0.0));
        s.steer(99, DVec2::ONE);
        s.run_steps(1).expect("steps");
        assert!(s.sim().steered().is_empty());
    }

    #[test]
    fn a_link_carries_steering_and_is_version_4_only_then() {
        let mut s = Session::new(Config::default(), map()).expect("valid");
        s.run_steps(5).expect("steps");
        let plain = crate::exchange::share::encode(&s.shared());
        s.steer(2, DVec2::new(0.25, -0.5));
        s.run_steps(5).expect("steps");
        s.release(2);
        s.run_steps(5).expect("steps");
        let steered = crate::exchange::share::encode(&s.shared());
        let version = |link: &str| {
            use base64::Engine as _;
            base64::engine::general_purpose::URL_SAFE_NO_PAD
                .decode(link)
                .expect("base64url")[0]
        };
        assert_eq!(version(&plain), 1);
        assert_eq!(version(&steered), 4);
        let back = crate::exchange::share::decode(&steered).expect("reads");
        // The quick encoding is another deflate stream of the same link.
        let quick = crate::exchange::share::encode_quick(&s.shared());
        assert_eq!(crate::exchange::share::decode(&quick), Ok(back.clone()));
        assert_eq!(
            back.events,
            alloc::vec![
                (
                    5,
                    Event::Steer {
                        robot: 2,
                        vx: 0.25,
                        vy: -0.5
                    }
                ),
                (10, Event::Release { robot: 2 }),
            ]
        );
    }

    /// A session kept in lockstep with a copy that does its steps — the
    /// same inputs at the same steps, the copy's progress taken on after
    /// each batch — has the bits, the recording and the world of one that
    /// stepped itself, even when a replayed parameter change and stroke
    /// fall inside a batch.
    #[test]
    fn a_session_that_adopts_its_copys_steps_is_the_one_that_took_them() {
        let mut recorded = Session::new(Config::default(), map()).expect("valid");
        drive_around(&mut recorded);
        let mut own = recorded.clone();
        own.rewind().expect("rewinds");
        own.run_steps(100).expect("steps");
        let mut page = own.clone();
        let mut worker = Session::from_shared(page.snapshot()).expect("opens");
        let mut step = 100;
        while step < 700 {
            // Batches of 7 steps: the change of step 200 and the stroke of
            // step 300 land inside one.
            if step == 401 {
                for s in [&mut own, &mut page, &mut worker] {
                    s.take_over();
                    s.drive(DVec2::new(-0.75, 0.5));
                }
            }
            own.run_steps(7).expect("steps");
            worker.run_steps(7).expect("steps");
            let edits = page.edits();
            page.adopt(worker.progress()).expect("adopts");
            assert_eq!(page.edits(), edits, "taking steps on is no edit");
            step += 7;
            assert_eq!(page.sim().step_count(), step);
            assert_eq!(page.hash(), own.hash(), "step {step}");
        }
        assert_eq!(page.sim().state(), own.sim().state());
        assert_eq!(page.config(), own.config(), "the change of step 200");
        assert_eq!(page.map(), own.map(), "the stroke of step 300");
        assert_eq!(page.world_revision(), own.world_revision());
        assert_eq!(page.shared(), own.shared(), "the same link");
        // And it steps on by itself from there, as the other does.
        page.run_steps(20).expect("steps");
        own.run_steps(20).expect("steps");
        assert_eq!(page.hash(), own.hash());
    }

    /// A run that comes back at an earlier step, or from another world, is
    /// refused by name and the session keeps its own.
    #[test]
    fn adopting_an_earlier_or_foreign_run_is_refused() {
        let mut s = Session::new(Config::default(), map()).expect("valid");
        s.run_steps(10).expect("steps");
        let mut earlier = s.clone();
        earlier.rewind().expect("rewinds");
        earlier.run_steps(4).expect("steps");
        let (state, hash) = (s.sim().state().clone(), s.hash());
        assert_eq!(
            s.adopt(earlier.progress()),
            Err(SessionError::Snapshot(Misfit::Earlier))
        );
        let mut other = map();
        other.set(100, 100, PixelClass::Robot);
        let mut foreign = Session::new(Config::default(), other).expect("valid");
        foreign.run_steps(12).expect("steps");
        assert_eq!(
            s.adopt(foreign.progress()),
            Err(SessionError::Snapshot(Misfit::Robots))
        );
        assert_eq!((s.sim().state(), s.hash()), (&state, hash));
    }

    /// Every change but a step counts, and a restart or a rewind does not
    /// put the count back.
    #[test]
    fn edits_count_every_change_and_never_go_back() {
        let mut s = Session::new(Config::default(), map()).expect("valid");
        let mut last = s.edits();
        let mut changed = |s: &Session, what: &str| {
            assert!(s.edits() > last, "{what} counts");
            last = s.edits();
        };
        s.drive(DVec2::new(1.0, 0.0));
        changed(&s, "a drive");
        let before = s.edits();
        s.run_steps(3).expect("steps");
        assert_eq!(s.edits(), before, "a step is not an edit");
        s.paint(80.0, 40.0, 2.0, true);
        changed(&s, "a stroke");
        let mut c = s.config().clone();
        c.potential.vehicle.xi *= 2.0;
        s.set_config(c).expect("valid");
        changed(&s, "a parameter change");
        s.steer(1, DVec2::new(0.5, 0.0));
        changed(&s, "a steer");
        s.release(1);
        changed(&s, "a release");
        s.resume_route();
        changed(&s, "a return to the route");
        s.schedule(9, Event::Drive { vx: 0.0, vy: 1.0 })
            .expect("in time");
        changed(&s, "a scheduled input");
        s.take_over();
        changed(&s, "a take-over");
        s.rewind().expect("rewinds");
        changed(&s, "a rewind");
        s.start_over().expect("starts over");
        changed(&s, "a start over");
        s.paint_at(Brush::Robot, DVec2::new(5.0, 5.0), 0.2)
            .expect("places");
        changed(&s, "a placed robot");
    }

    /// A snapshot taken between steps, after a stroke by the leader or a
    /// change of its sensors, goes on with the bits of the run it was taken
    /// from: the leader is pushed by the world and parameters in force,
    /// never by readings the snapshot does not hold.
    #[test]
    fn a_snapshot_after_a_stroke_or_a_change_goes_on_as_the_run() {
        let mut m = ClassMap::new(200, 120).expect("size");
        m.set(50, 60, PixelClass::Leader);
        for (c, r) in [(20, 40), (30, 80), (25, 60), (45, 62)] {
            m.set(c, r, PixelClass::Robot);
        }
        m.paint_disc(50.0, 70.0, 3.0, PixelClass::Obstacle);
        for edit in 0..2 {
            let mut run = Session::new(Config::default(), m.clone()).expect("valid");
            run.run_steps(10).expect("steps");
            if edit == 0 {
                // Half a metre ahead of the resting leader.
                run.paint(56.0, 60.0, 2.0, true);
            } else {
                let mut c = run.config().clone();
                c.leader.eta *= 4.0;
                run.set_config(c).expect("valid");
            }
            let mut resumed = Session::from_shared(run.snapshot()).expect("opens");
            for step in 0..40 {
                run.step().expect("steps");
                resumed.step().expect("steps");
                assert_eq!(
                    resumed.sim().state(),
                    run.sim().state(),
                    "edit {edit}, step {step}"
                );
            }
        }
    }
}
