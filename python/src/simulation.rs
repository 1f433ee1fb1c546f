//! `formica.Simulation`: one run, stepped from Python — its bodies as numpy
//! arrays, its force terms, its metrics as `formica run --json` has them,
//! its parameters by dotted key, the leader driven and the world painted as
//! on the page, and the run as a share link. A run with nothing done to it
//! between steps is the run `formica run` makes, bit for bit.

use std::path::PathBuf;

use formica_core::body::Body;
use formica_core::limits::Limit;
use formica_core::metrics::MetricsRecorder;
use formica_core::session::{world_shaping_change, Brush, Session};
use formica_core::share;
use formica_core::sim::Simulation as CoreSimulation;
use formica_core::state::Halt;
use formica_core::DVec2;
use formica_headless::runner::Trajectory;
use numpy::{PyArray1, PyArray2, PyArray3, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyString};

use crate::arrays;
use crate::errors;
use crate::load::{self, Start, TextKind};
use crate::settings;

/// Steps taken with the GIL released before Python's signals are looked
/// at again: a long `step(n)` stops on Ctrl-C within a fraction of a second.
const STEPS_PER_CHECK: u64 = 256;

/// A Formica run, stepped from Python.
///
/// ``Simulation(scenario, *, base=None, record=True, **sets)``
///
/// ``scenario`` is a path to a ``.toml`` scenario or a ``.png``/``.bmp``
/// world (``str`` or ``os.PathLike``), scenario TOML text (its ``world``
/// read from ``base``, by default the working directory), a bitmap's
/// bytes, a ``uint8`` array of pixels (height × width × 3 or 4) in the
/// bitmap convention (black obstacles, red leader, green robots), or a
/// share link of the page (the whole URL, or what follows ``#s=``). A
/// string is a link when it holds ``#s=``, TOML when it holds a line break
/// or ``=``, and a path otherwise; ``Simulation.from_toml`` and
/// ``Simulation.from_link`` say which outright.
///
/// ``sets`` are scenario keys, dotted as in ``formica run --set``:
/// ``Simulation(path, **{"potential.leader.xi": 2.5})``, or with double
/// underscores for dots, ``potential__leader__xi=2.5``. ``record`` keeps
/// every step's positions for ``trajectory`` and ``image()`` (24 bytes
/// per body per step).
///
/// Units: metres, seconds, newtons, radians; y points up. Body 0 of every
/// array is the leader, as in ``formica run --csv``.
#[pyclass(module = "formica", name = "Simulation")]
pub struct Simulation {
    session: Session,
    recorder: MetricsRecorder,
    trajectory: Option<Trajectory>,
    record: bool,
    /// Where the run started, for a setting that rebuilds the world; `None`
    /// for a link, whose world is its own.
    start: Option<Start>,
}

/// How a step stopped short.
enum Stop {
    /// The session refused a replayed input.
    Session(formica_core::session::SessionError),
    /// The run halted: a bound, or the law.
    Halt(Halt),
}

impl Simulation {
    fn with_session(session: Session, record: bool, start: Option<Start>) -> Self {
        let recorder = MetricsRecorder::new(session.sim());
        let mut sim = Self {
            session,
            recorder,
            trajectory: None,
            record,
            start,
        };
        sim.restart_records();
        sim
    }

    /// The recorder and the trajectory begin again, at the run's step now
    /// (a restarted run is at step 0).
    fn restart_records(&mut self) {
        let sim = self.session.sim();
        self.recorder = MetricsRecorder::new(sim);
        self.trajectory = self.record.then(|| {
            let mut t = Trajectory {
                bodies: sim.robot_count() + 1,
                frames: Vec::new(),
            };
            t.record(sim);
            t
        });
    }

    fn from_start(
        py: Python<'_>,
        mut start: Start,
        sets: &[(String, Bound<'_, PyAny>)],
        record: bool,
    ) -> PyResult<Self> {
        if !sets.is_empty() {
            start.config = settings::apply(py, &start.config, sets)?;
            start
                .reread_script()
                .map_err(|e| errors::scenario(py, &e))?;
        }
        let session = start.session().map_err(|e| errors::scenario(py, &e))?;
        Ok(Self::with_session(session, record, Some(start)))
    }

    fn from_link_text(
        py: Python<'_>,
        text: &str,
        sets: &[(String, Bound<'_, PyAny>)],
        record: bool,
    ) -> PyResult<Self> {
        if let Some((key, _)) = sets.first() {
            return Err(errors::setting_text(
                py,
                key,
                "a share link replays its own parameters: change them after \
                 it loads, with .set()",
            ));
        }
        let shared = share::decode(text).map_err(|e| errors::link(&e))?;
        let session = Session::from_shared(shared).map_err(|e| errors::session(&e))?;
        Ok(Self::with_session(session, record, None))
    }

    /// `n` steps, observing each as `formica run` does; stops at a halt.
    fn advance(&mut self, n: u64) -> Result<(), Stop> {
        for _ in 0..n {
            let before = self.session.sim().step_count();
            self.session.step().map_err(Stop::Session)?;
            let sim = self.session.sim();
            if sim.step_count() > before {
                self.recorder.observe(sim);
                if let Some(t) = &mut self.trajectory {
                    t.record(sim);
                }
            }
            if let Some(halt) = sim.halted() {
                return Err(Stop::Halt(halt.clone()));
            }
        }
        Ok(())
    }

    fn stop_error(&self, py: Python<'_>, stop: Stop) -> PyErr {
        match stop {
            Stop::Session(e) => errors::session(&e),
            Stop::Halt(Halt::Limit(e)) => errors::LimitError::new_err(format!(
                "step {}: {e}",
                self.session.sim().step_count() + 1
            )),
            Stop::Halt(h @ Halt::Law { robot, .. }) => {
                errors::law(py, self.session.sim().step_count(), robot, &h.to_string())
            }
        }
    }

    /// Steps `n` with the GIL released, looking at Python's signals between
    /// chunks; a halt is an error.
    fn run_steps(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        let total = self.session.sim().step_count().saturating_add(n);
        Limit::Steps
            .check(total)
            .map_err(|e| errors::LimitError::new_err(e.to_string()))?;
        let mut left = n;
        while left > 0 {
            let chunk = left.min(STEPS_PER_CHECK);
            py.detach(|| self.advance(chunk))
                .map_err(|stop| self.stop_error(py, stop))?;
            py.check_signals()?;
            left -= chunk;
        }
        Ok(())
    }

    /// The core's simulation.
    pub fn sim(&self) -> &CoreSimulation {
        self.session.sim()
    }

    /// Runs to step `steps` as `formica run` does: a bound's halt ends the
    /// run early and is said in the metrics, not raised.
    pub fn run_to(&mut self, py: Python<'_>, steps: u64) -> PyResult<()> {
        let now = self.session.sim().step_count();
        match self.run_steps(py, steps.saturating_sub(now)) {
            Err(e)
                if e.is_instance_of::<errors::LimitError>(py) && self.sim().halted().is_some() =>
            {
                Ok(())
            }
            other => other,
        }
    }

    /// The run's own length: its scenario's `steps`, or the steps a link
    /// recorded (as `formica run` takes them).
    pub fn run_length(&self) -> u64 {
        match self.start {
            Some(_) => u64::from(self.session.config().steps),
            None => self.session.end_step(),
        }
    }

    /// The metrics of the run so far.
    pub fn metrics_now(&self) -> formica_core::metrics::Metrics {
        self.recorder
            .finish(self.session.sim(), self.session.hash())
    }
}

impl Simulation {
    /// `Ok` when the run can be a link: not when its forces came from Python.
    fn linkable(&self) -> PyResult<()> {
        if self.session.config().controller.kind == formica_core::controls::ControllerKind::External
        {
            return Err(errors::LinkError::new_err(
                "a run under the external law has no link: its forces came from Python, \
                 and no link holds them",
            ));
        }
        Ok(())
    }
}

/// Pixels as (width, height, RGBA8) from a height × width × 3|4 array.
fn pixels(array: &PyReadonlyArray3<'_, u8>) -> PyResult<(u32, u32, Vec<u8>)> {
    let shape = array.shape();
    let (h, w, c) = (shape[0], shape[1], shape[2]);
    let bad = || {
        errors::ScenarioError::new_err(format!(
            "{}: pixels must be an array of height × width × 3 (RGB) or 4 (RGBA) \
             uint8 values, not {h} × {w} × {c}",
            load::PIXELS
        ))
    };
    if !(c == 3 || c == 4) {
        return Err(bad());
    }
    let (Ok(w32), Ok(h32)) = (u32::try_from(w), u32::try_from(h)) else {
        return Err(bad());
    };
    let view = array.as_array();
    let mut rgba = Vec::with_capacity(w * h * 4);
    for row in view.outer_iter() {
        for px in row.outer_iter() {
            let alpha = if c == 4 { px[3] } else { 255 };
            rgba.extend_from_slice(&[px[0], px[1], px[2], alpha]);
        }
    }
    Ok((w32, h32, rgba))
}

fn brush_of(name: &str) -> PyResult<Brush> {
    Ok(match name {
        "obstacle" => Brush::Obstacle,
        "erase" => Brush::Erase,
        "leader" => Brush::Leader,
        "robot" => Brush::Robot,
        "differential" => Brush::Differential,
        "remove" => Brush::Remove,
        other => {
            return Err(errors::EditError::new_err(format!(
                "brush `{other}`: expected obstacle, erase, leader, robot, differential or remove"
            )));
        }
    })
}

/// The velocity of a body's centre.
fn centre_velocity(body: &Body) -> DVec2 {
    match body {
        Body::Holonomic { velocity, .. } => *velocity,
        Body::Differential { state, .. } => {
            state.v
                * DVec2::new(
                    formica_core::math::cos(state.theta),
                    formica_core::math::sin(state.theta),
                )
        }
    }
}

fn link_with(url: Option<&str>, text: String) -> String {
    match url {
        Some(u) => format!("{}#s={text}", u.split('#').next().unwrap_or(u)),
        None => text,
    }
}

/// What a scenario argument names, for a run that starts from a scenario
/// rather than a link (an environment's): as `Simulation` reads it.
///
/// # Errors
/// A link, or whatever does not load.
pub fn start_of(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    base: Option<PathBuf>,
) -> PyResult<Start> {
    let loaded = |r: Result<Start, formica_core::scenario::ScenarioError>| {
        r.map_err(|e| errors::scenario(py, &e))
    };
    if let Ok(bytes) = scenario.cast::<PyBytes>() {
        return loaded(Start::from_bitmap_bytes(bytes.as_bytes()));
    }
    if let Ok(array) = scenario.extract::<PyReadonlyArray3<'_, u8>>() {
        return Ok(Start::from_rgba(pixels(&array)?));
    }
    if scenario.hasattr("__array_interface__")? {
        return Err(errors::ScenarioError::new_err(format!(
            "{}: pixels must be a uint8 array of height × width × 3 or 4",
            load::PIXELS
        )));
    }
    if let Ok(text) = scenario.cast::<PyString>() {
        let text = text.to_cow()?;
        match load::kind_of(&text) {
            TextKind::Link => {
                return Err(errors::LinkError::new_err(
                    "this starts from a scenario, not a share link: load the link \
                     with Simulation.from_link",
                ))
            }
            TextKind::Toml => {
                let base = base.unwrap_or_else(|| PathBuf::from("."));
                return loaded(Start::from_toml(&text, &base));
            }
            TextKind::Path => {}
        }
    }
    let path: PathBuf = scenario.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "scenario: expected a path, TOML text, a share link, a bitmap's bytes \
             or an array of pixels, not {}",
            scenario
                .get_type()
                .name()
                .map_or_else(|_| "this".into(), |n| n.to_string())
        ))
    })?;
    loaded(Start::from_path(&path))
}

#[pymethods]
impl Simulation {
    #[new]
    #[pyo3(signature = (scenario, *, base = None, record = true, **sets))]
    pub fn new(
        py: Python<'_>,
        scenario: &Bound<'_, PyAny>,
        base: Option<PathBuf>,
        record: bool,
        sets: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let sets = settings::from_kwargs(sets)?;
        if let Ok(text) = scenario.cast::<PyString>() {
            let text = text.to_cow()?;
            if load::kind_of(&text) == TextKind::Link {
                return Self::from_link_text(py, &text, &sets, record);
            }
        }
        let start = start_of(py, scenario, base)?;
        Self::from_start(py, start, &sets, record)
    }

    /// A run from scenario TOML text, its ``world`` read from ``base``.
    #[staticmethod]
    #[pyo3(signature = (text, *, base = None, record = true, **sets))]
    fn from_toml(
        py: Python<'_>,
        text: &str,
        base: Option<PathBuf>,
        record: bool,
        sets: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let sets = settings::from_kwargs(sets)?;
        let base = base.unwrap_or_else(|| PathBuf::from("."));
        let start = Start::from_toml(text, &base).map_err(|e| errors::scenario(py, &e))?;
        Self::from_start(py, start, &sets, record)
    }

    /// A run from a share link (the whole URL, or what follows ``#s=``):
    /// its world, its parameters, and its recorded inputs replayed as it steps.
    #[staticmethod]
    #[pyo3(signature = (text, *, record = true))]
    fn from_link(py: Python<'_>, text: &str, record: bool) -> PyResult<Self> {
        Self::from_link_text(py, text, &[], record)
    }

    /// Takes ``n`` steps of ``dt`` each, with the GIL released. Raises
    /// ``LawError`` when the control law fails (the step is taken, the run
    /// stops) and ``LimitError`` when a step would pass a bound (it is not
    /// taken); Ctrl-C stops it between two steps.
    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        self.run_steps(py, n)
    }

    /// Simulated time, seconds.
    #[getter]
    fn time(&self) -> f64 {
        self.sim().time()
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> u64 {
        self.sim().step_count()
    }

    /// The step length, seconds.
    #[getter]
    fn dt(&self) -> f64 {
        self.session.config().dt
    }

    /// Followers (the leader not counted).
    #[getter]
    fn robots(&self) -> usize {
        self.sim().robot_count()
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.session.config().name.clone()
    }

    /// The world's width and height, metres.
    #[getter]
    fn world_size(&self) -> (f64, f64) {
        let s = self.sim().grid().size();
        (s.x, s.y)
    }

    /// Every body's centre, metres: a float64 array of (robots + 1) × 2,
    /// row 0 the leader.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let sim = self.sim();
        let l = sim.leader().position;
        let mut v = Vec::with_capacity(2 * (sim.robot_count() + 1));
        v.extend_from_slice(&[l.x, l.y]);
        for r in sim.robots() {
            let c = r.body.center();
            v.extend_from_slice(&[c.x, c.y]);
        }
        arrays::matrix(py, sim.robot_count() + 1, 2, v)
    }

    /// Every body centre's velocity, m/s: (robots + 1) × 2, row 0 the leader.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let sim = self.sim();
        let l = sim.leader().velocity;
        let mut v = Vec::with_capacity(2 * (sim.robot_count() + 1));
        v.extend_from_slice(&[l.x, l.y]);
        for r in sim.robots() {
            let c = centre_velocity(&r.body);
            v.extend_from_slice(&[c.x, c.y]);
        }
        arrays::matrix(py, sim.robot_count() + 1, 2, v)
    }

    /// Every body's heading, radians from the x axis: robots + 1 values,
    /// the leader's and a holonomic robot's 0 (as in ``formica run --csv``).
    #[getter]
    fn headings<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let sim = self.sim();
        let v: Vec<f64> = std::iter::once(0.0)
            .chain(sim.robots().map(|r| r.body.heading()))
            .collect();
        PyArray1::from_vec(py, v)
    }

    /// Every recorded step's (x, y, heading) of every body: a float64 array
    /// of (steps + 1) × (robots + 1) × 3, frame 0 the start; ``None`` when
    /// the run was made with ``record=False``.
    #[getter]
    fn trajectory<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray3<f64>>>> {
        let Some(t) = &self.trajectory else {
            return Ok(None);
        };
        let v: Vec<f64> = t.frames.iter().flatten().flatten().copied().collect();
        arrays::cube(py, (t.frames.len(), t.bodies, 3), v).map(Some)
    }

    /// Each follower's force terms of the last step, newtons: a dict of
    /// robots × 2 arrays. ``attraction`` (the one-way link), ``links`` (the
    /// vehicle links' sum, on the thesis' kernel path; zero when a law
    /// runs through the seam, its links inside ``law``), ``repulsion``
    /// (F_rep of the sensors, eq. 3.3), ``dissipation`` (−κ q̇), ``noise``,
    /// ``law`` (a seam law's force), ``safety`` (what a safety filter
    /// changed), ``total`` (before the clamp) and ``control`` (u, clamped
    /// to f_max). Before the first step every term is zero but the
    /// repulsion, which the sensors read at the start.
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let sim = self.sim();
        let r = sim.readout();
        let n = sim.robot_count();
        let out = PyDict::new(py);
        let term = |x: &[f64], y: &[f64]| -> Vec<f64> {
            if x.len() == n && y.len() == n {
                arrays::interleave(x, y)
            } else {
                vec![0.0; 2 * n]
            }
        };
        let attraction = term(&r.attr_x, &r.attr_y);
        let repulsion = term(&r.rep_x, &r.rep_y);
        let dissipation = term(&r.damp_x, &r.damp_y);
        let noise = term(&r.noise_x, &r.noise_y);
        let law = term(&r.law_x, &r.law_y);
        let safety = term(&r.safety_x, &r.safety_y);
        let total = term(&r.fx, &r.fy);
        let links: Vec<f64> = if sim.params().controller.is_kernel() && sim.step_count() > 0 {
            (0..2 * n)
                .map(|k| {
                    total[k] - safety[k] - attraction[k] - repulsion[k] - dissipation[k] - noise[k]
                })
                .collect()
        } else {
            vec![0.0; 2 * n]
        };
        for (name, v) in [
            ("attraction", attraction),
            ("links", links),
            ("repulsion", repulsion),
            ("dissipation", dissipation),
            ("noise", noise),
            ("law", law),
            ("safety", safety),
            ("total", total),
            ("control", term(&r.ux, &r.uy)),
        ] {
            out.set_item(name, arrays::matrix(py, n, 2, v)?)?;
        }
        Ok(out)
    }

    /// Each follower's range readings of the last step: (distances, hits),
    /// robots × rays arrays — metres from the body's edge (the range on a
    /// miss) and whether the ray saw an obstacle — with the rays' bearings
    /// (radians from the heading) third.
    #[expect(
        clippy::type_complexity,
        reason = "the three arrays, as Python unpacks them"
    )]
    fn sensors<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray2<bool>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let sim = self.sim();
        let n = sim.robot_count();
        let bearings = sim.params().robot_ring.bearings.clone();
        let rays = bearings.len();
        let r = sim.readout();
        let (d, h) = if r.ray_distance.len() == n * rays && r.ray_hit.len() == n * rays {
            (r.ray_distance.clone(), r.ray_hit.clone())
        } else {
            (
                vec![sim.params().robot_ring.range; n * rays],
                vec![false; n * rays],
            )
        };
        Ok((
            arrays::matrix(py, n, rays, d)?,
            arrays::matrix(py, n, rays, h)?,
            PyArray1::from_vec(py, bearings),
        ))
    }

    /// The metrics of the run so far: the dict ``formica run --json`` writes
    /// for the same steps.
    pub fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.metrics_now())
            .map_err(|e| errors::FormicaError::new_err(format!("the metrics: {e}")))
    }

    /// FNV-1a 64 over every position at every step so far, 16 hex digits:
    /// the ``trajectory_hash`` of the metrics, the page's and the CLI's.
    #[getter]
    fn trajectory_hash(&self) -> String {
        format!("{:016x}", self.session.hash())
    }

    /// FNV-1a 64 of the world as painted now, 16 hex digits.
    #[getter]
    fn world_hash(&self) -> String {
        format!("{:016x}", self.session.world_hash())
    }

    /// Why the run stopped, or ``None`` while it runs.
    #[getter]
    fn halted(&self) -> Option<String> {
        self.sim().halted().map(ToString::to_string)
    }

    /// The total energy of the formation now (kinetic and potential), J.
    fn energy(&self) -> f64 {
        self.sim().energy()
    }

    /// Sets a scenario key by its dotted name (as ``--set``), from this
    /// step on. A key that changes what the bitmap means (``meters_per_pixel``,
    /// ``robot.kind``, ``robot.radius``, ``hierarchy.groups``) restarts the
    /// run from the world as painted now, as the page does.
    fn set(&mut self, py: Python<'_>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let key = settings::dotted(key);
        let config = settings::apply(py, self.session.config(), &[(key, value.clone())])?;
        let mut config = config;
        if let Some(start) = &mut self.start {
            if config.controller.script != start.config.controller.script {
                let mut moved = start.clone();
                moved.config = config.clone();
                moved
                    .reread_script()
                    .map_err(|e| errors::scenario(py, &e))?;
                config = moved.config;
            }
        }
        let restarts = world_shaping_change(self.session.config(), &config).is_some();
        self.session
            .set_config(config)
            .map_err(|e| errors::session(&e))?;
        if restarts {
            self.restart_records();
        }
        Ok(())
    }

    /// The value of a scenario key by its dotted name.
    fn get<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        settings::get(py, self.session.config(), &settings::dotted(key))
    }

    /// Every parameter in force, as nested dicts (the scenario file's tables).
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        settings::all(py, self.session.config())
    }

    /// Drives the leader at (vx, vy) m/s from the next step on, as a drag on
    /// the page does (rounded to 1/128 m/s, recorded in the run's link);
    /// ``resume_route()`` gives it back to its scripted route.
    fn drive(&mut self, vx: f64, vy: f64) -> PyResult<()> {
        if !(vx.is_finite() && vy.is_finite()) {
            return Err(errors::EditError::new_err(format!(
                "drive: a velocity must be finite, not ({vx}, {vy})"
            )));
        }
        self.session.drive(DVec2::new(vx, vy));
        Ok(())
    }

    /// The leader goes back to its scripted route, if it has one.
    fn resume_route(&mut self) {
        self.session.resume_route();
    }

    /// Paints a disc of ``radius`` metres at world point (x, y) with
    /// ``brush``: ``"obstacle"`` or ``"erase"`` change the running world;
    /// ``"leader"`` (moves it), ``"robot"``, ``"differential"`` (each one
    /// body) and ``"remove"`` edit the bodies and restart the run.
    #[pyo3(signature = (x, y, radius = 0.5, brush = "obstacle"))]
    fn paint(&mut self, x: f64, y: f64, radius: f64, brush: &str) -> PyResult<()> {
        let b = brush_of(brush)?;
        self.session
            .paint_at(b, DVec2::new(x, y), radius)
            .map_err(|e| errors::session(&e))?;
        if !matches!(b, Brush::Obstacle | Brush::Erase) {
            self.restart_records();
            if let Some(start) = &mut self.start {
                // The edited world is the one a later rebuild starts from.
                start.bitmap = (
                    self.session.map().width(),
                    self.session.map().height(),
                    self.session.map_rgba(),
                );
            }
        }
        Ok(())
    }

    /// The figure of ``formica run --png``: the world, the bodies now and
    /// their recorded paths, as a height × width × 3 uint8 array.
    #[pyo3(signature = (rays = false))]
    fn image<'py>(&self, py: Python<'py>, rays: bool) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let empty = Trajectory::default();
        let t = self.trajectory.as_ref().unwrap_or(&empty);
        arrays::figure(py, self.sim(), t, rays)
    }

    /// The run as a share link: its start, every input (drives, paints,
    /// parameters) and its steps; the page, ``formica run --url`` and
    /// ``Simulation.from_link`` replay it bit for bit. With ``url`` (the
    /// page's address) the whole link, else the text after ``#s=``.
    #[pyo3(signature = (url = None))]
    fn save_link(&self, url: Option<&str>) -> PyResult<String> {
        self.linkable()?;
        Ok(link_with(url, share::encode(&self.session.shared())))
    }

    /// The run now as a link that starts at this step (a snapshot), without
    /// the steps before it: short however long the run.
    #[pyo3(signature = (url = None))]
    fn snapshot_link(&self, url: Option<&str>) -> PyResult<String> {
        self.linkable()?;
        Ok(link_with(url, share::encode(&self.session.snapshot())))
    }

    /// Gives every follower its force, newtons, for the steps to come
    /// (``controller.kind = "external"``): ``forces`` is robots × 2. Each
    /// gets the random force added, passes the safety filter and is
    /// clamped to f_max; under another law they wait unused.
    #[expect(
        clippy::needless_pass_by_value,
        reason = "PyO3 hands arguments over by value"
    )]
    fn set_forces(&mut self, forces: numpy::PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        let n = self.sim().robot_count();
        if forces.shape() != [n, 2] {
            return Err(errors::EditError::new_err(format!(
                "forces: expected an array of shape ({n}, 2), not {:?}",
                forces.shape()
            )));
        }
        let v = forces.as_array();
        let given: Vec<DVec2> = v
            .outer_iter()
            .map(|row| DVec2::new(row[0], row[1]))
            .collect();
        self.session.set_forces(given);
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!(
            "<formica.Simulation {:?}: {} robots, step {}, t = {:.2} s>",
            self.session.config().name,
            self.sim().robot_count(),
            self.sim().step_count(),
            self.sim().time()
        )
    }
}
