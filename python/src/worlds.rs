//! `formica._formica.Worlds`: B copies of one scenario stepped together on
//! every core (rayon, the GIL released), the engine under `formica.env`.
//! In the followers' mode every robot is an agent whose action is its
//! control force (the core's `external` law); in the leader's mode one
//! agent drives the leader and the followers keep the scenario's law.
//! Observations and rewards are computed here, so a batch of worlds costs
//! one call from Python per step.

use formica_core::bitmap::World;
use formica_core::config::Config;
use formica_core::controls::ControllerKind;
use formica_core::sim::Simulation as CoreSimulation;
use formica_core::DVec2;
use numpy::{PyArray1, PyArray2, PyArray3, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

use crate::arrays;
use crate::errors;
use crate::settings;
use crate::simulation::start_of;

/// A ray reading this near (metres from the body's edge) counts as touching.
const TOUCH_M: f64 = 0.01;

/// The most pixels a batch holds over its worlds: each world keeps its own
/// grid (a byte a pixel at least), so 2³⁰ is a gigabyte of grids.
const MAX_BATCH_PIXELS: u64 = 1 << 30;

/// The most worlds of `pixels` pixels and `robots` robots a batch may hold:
/// the pixels above, and the core's robot bound over all its worlds.
fn most_worlds(pixels: u64, robots: usize) -> u64 {
    let by_pixels = MAX_BATCH_PIXELS / pixels.max(1);
    let by_robots = (formica_core::limits::MAX_ROBOTS / robots.max(1)) as u64;
    by_pixels.min(by_robots)
}

/// Who the agents are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    /// Every follower, by its force.
    Followers,
    /// The leader, by its velocity.
    Leader,
}

/// What a reward adds up, each term's weight.
#[derive(Clone, Copy, Debug)]
struct Weights {
    /// Per metre of mean deviation from d0 to the neighbours.
    formation: f64,
    /// Per contact with a robot or an obstacle.
    collision: f64,
    /// Per metre closer to the target.
    progress: f64,
}

/// A count as a float, for shares and means.
#[expect(
    clippy::cast_precision_loss,
    reason = "robot counts stay far below 2^52"
)]
fn real(n: usize) -> f64 {
    n as f64
}

/// One world's episode.
#[derive(Clone)]
struct Episode {
    sim: CoreSimulation,
    /// Environment steps taken.
    steps: u64,
    /// Each follower's distance to its target after the last step (the
    /// leader's mode: the formation's centroid's, alone).
    distance: Vec<f64>,
    /// Each follower's neighbours within radio range now, nearest first.
    near: Vec<Vec<(f64, usize)>>,
}

/// One environment step's account of one world.
struct Outcome {
    rewards: Vec<f64>,
    terminated: bool,
    truncated: bool,
}

/// B worlds of one scenario, stepped together.
#[pyclass(module = "formica", name = "Worlds")]
pub struct Worlds {
    config: Config,
    world: World,
    episodes: Vec<Episode>,
    mode: Mode,
    /// Core steps per environment step.
    substeps: u32,
    /// Neighbour slots of a follower's observation.
    neighbours: usize,
    /// Environment steps before an episode is truncated.
    max_steps: u64,
    weights: Weights,
    /// How far away a neighbour is heard, metres.
    reach: f64,
}

fn weight(
    py: Python<'_>,
    weights: Option<&Bound<'_, PyDict>>,
    name: &str,
    default: f64,
) -> PyResult<f64> {
    let Some(w) = weights else {
        return Ok(default);
    };
    match w.get_item(name)? {
        Some(v) => {
            let x: f64 = v.extract()?;
            if x.is_finite() {
                Ok(x)
            } else {
                Err(errors::setting_text(
                    py,
                    &format!("reward_weights[{name:?}]"),
                    "must be finite",
                ))
            }
        }
        None => Ok(default),
    }
}

impl Worlds {
    fn rays(&self) -> usize {
        self.episodes
            .first()
            .map_or(0, |e| e.sim.params().robot_ring.bearings.len())
    }

    fn robots(&self) -> usize {
        self.world.robots.len()
    }

    /// The leader's top speed: its route's, or a robot's v_max for a
    /// leader with no route speed.
    fn top_speed(&self) -> f64 {
        let s = self.config.leader.speed;
        if s > 0.0 {
            s
        } else {
            self.config.robot.v_max
        }
    }

    fn leader_rays(&self) -> usize {
        self.episodes
            .first()
            .map_or(0, |e| e.sim.leader_readings().len())
    }

    /// Values per agent's observation.
    fn obs_dim(&self) -> usize {
        match self.mode {
            Mode::Followers => 9 + self.rays() + 5 * self.neighbours,
            Mode::Leader => 12 + self.leader_rays(),
        }
    }

    fn fresh(&self, seed: u64) -> Result<Episode, String> {
        let mut config = self.config.clone();
        config.seed = seed;
        let mut sim =
            CoreSimulation::new(&config, self.world.clone()).map_err(|e| e.to_string())?;
        // The batch is spread over the cores; each world runs on one.
        sim.set_parallel(false);
        let distance = distances(&sim, self.mode);
        let near = heard(&sim, self.reach);
        Ok(Episode {
            sim,
            steps: 0,
            distance,
            near,
        })
    }

    fn episode(&self, i: usize) -> PyResult<&Episode> {
        self.episodes.get(i).ok_or_else(|| {
            PyValueError::new_err(format!("world {i}: there are {}", self.episodes.len()))
        })
    }

    fn observe_into(&self, e: &Episode, out: &mut Vec<f64>) {
        match self.mode {
            Mode::Followers => follower_obs(&e.sim, self.neighbours, &e.near, out),
            Mode::Leader => leader_obs(&e.sim, out),
        }
    }

    fn observations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let dim = self.obs_dim();
        let per: Vec<Vec<f64>> = py.detach(|| {
            self.episodes
                .par_iter()
                .map(|e| {
                    let mut v = Vec::new();
                    self.observe_into(e, &mut v);
                    v
                })
                .collect()
        });
        let b = self.episodes.len();
        let flat: Vec<f64> = per.into_iter().flatten().collect();
        Ok(match self.mode {
            Mode::Followers => arrays::cube(py, (b, self.robots(), dim), flat)?.into_any(),
            Mode::Leader => arrays::matrix(py, b, dim, flat)?.into_any(),
        })
    }
}

/// Each follower's distance from its control point to its target (the
/// goal's centre, else its attraction point); in the leader's mode, the
/// followers' centroid's distance to the goal (0 without one).
fn distances(sim: &CoreSimulation, mode: Mode) -> Vec<f64> {
    let goal = sim.config().goal.as_ref().map(|g| DVec2::from(g.center));
    match mode {
        Mode::Followers => (0..sim.robot_count())
            .map(|i| {
                let q = sim.robot(i).body.control_point();
                let target = goal.unwrap_or_else(|| sim.attraction_point(i));
                (target - q).length()
            })
            .collect(),
        Mode::Leader => vec![goal.map_or(0.0, |g| (g - centroid(sim)).length())],
    }
}

fn centroid(sim: &CoreSimulation) -> DVec2 {
    let n = real(sim.robot_count().max(1));
    sim.robots().map(|r| r.body.center()).sum::<DVec2>() / n
}

/// For each point, the others within `reach` as (distance, index), nearest
/// first (ties by index): the core's cell list finds the candidates, so a
/// short reach costs O(N).
fn neighbours(points: &[DVec2], reach: f64) -> Vec<Vec<(f64, usize)>> {
    let mut near = vec![Vec::new(); points.len()];
    if !(reach > 0.0 && reach.is_finite()) {
        return near;
    }
    #[expect(
        clippy::cast_possible_truncation,
        reason = "the cell list works in f32, as the pair kernel does"
    )]
    let (x, y): (Vec<f32>, Vec<f32>) = points.iter().map(|p| (p.x as f32, p.y as f32)).unzip();
    let mut cells = formica_core::cells::CellList::default();
    #[expect(
        clippy::cast_possible_truncation,
        reason = "a cell a little larger than the reach, in f32"
    )]
    cells.rebuild(&x, &y, (reach * (1.0 + 1e-6)) as f32);
    cells.for_each_candidate_pair(&mut |i, j| {
        let d = (points[i] - points[j]).length();
        if d <= reach {
            near[i].push((d, j));
            near[j].push((d, i));
        }
    });
    for list in &mut near {
        list.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    }
    near
}

/// Each follower's neighbours within `reach` of its control point.
fn heard(sim: &CoreSimulation, reach: f64) -> Vec<Vec<(f64, usize)>> {
    let q: Vec<DVec2> = sim.robots().map(|r| r.body.control_point()).collect();
    neighbours(&q, reach)
}

/// Follower observations, `9 + rays + 5 × slots` each: control point (2),
/// its velocity (2), heading, attraction point less control point (2), the
/// leader's velocity (2), each ray's reading, then the `slots` nearest
/// followers within `reach` — offset (2), relative velocity (2), 1 — nearest
/// first, zeros where there are fewer.
fn follower_obs(
    sim: &CoreSimulation,
    slots: usize,
    near: &[Vec<(f64, usize)>],
    out: &mut Vec<f64>,
) {
    let r = sim.readout();
    let rays = sim.params().robot_ring.bearings.len();
    let range = sim.params().robot_ring.range;
    let lv = sim.leader().velocity;
    let bodies: Vec<(DVec2, DVec2, f64)> = sim
        .robots()
        .map(|rb| {
            (
                rb.body.control_point(),
                rb.body.control_velocity(),
                rb.body.heading(),
            )
        })
        .collect();
    for (i, &(q, v, heading)) in bodies.iter().enumerate() {
        let a = sim.attraction_point(i) - q;
        out.extend_from_slice(&[q.x, q.y, v.x, v.y, heading, a.x, a.y, lv.x, lv.y]);
        match r.ray_distance.get(i * rays..(i + 1) * rays) {
            Some(d) => out.extend_from_slice(d),
            None => out.extend(std::iter::repeat_n(range, rays)),
        }
        let mine = near.get(i).map_or(&[][..], Vec::as_slice);
        for k in 0..slots {
            match mine.get(k) {
                Some(&(_, j)) => {
                    let (p, w, _) = bodies[j];
                    out.extend_from_slice(&[p.x - q.x, p.y - q.y, w.x - v.x, w.y - v.y, 1.0]);
                }
                None => out.extend_from_slice(&[0.0; 5]),
            }
        }
    }
}

/// The leader's observation, `12 + rays`: position (2), velocity (2), the
/// followers' centroid less the leader (2), their spread (RMS distance to
/// the centroid), the goal less the leader (2; zeros without a goal), the
/// share of followers on the track log, the share in the goal, the share
/// touching something, then the leader's ray readings.
fn leader_obs(sim: &CoreSimulation, out: &mut Vec<f64>) {
    let l = sim.leader();
    let c = centroid(sim);
    let n = real(sim.robot_count().max(1));
    let spread = (sim
        .robots()
        .map(|r| (r.body.center() - c).length_squared())
        .sum::<f64>()
        / n)
        .sqrt();
    let goal = sim.config().goal.as_ref();
    let to_goal = goal.map_or(DVec2::ZERO, |g| DVec2::from(g.center) - l.position);
    let tracking = real(
        sim.robots()
            .filter(formica_core::sim::Robot::is_tracking)
            .count(),
    ) / n;
    let in_goal = goal.map_or(0.0, |g| {
        real(
            sim.robots()
                .filter(|r| (r.body.center() - DVec2::from(g.center)).length() <= g.radius)
                .count(),
        ) / n
    });
    let touching = real(contacts(sim).iter().filter(|&&t| t).count()) / n;
    out.extend_from_slice(&[
        l.position.x,
        l.position.y,
        l.velocity.x,
        l.velocity.y,
        c.x - l.position.x,
        c.y - l.position.y,
        spread,
        to_goal.x,
        to_goal.y,
        tracking,
        in_goal,
        touching,
    ]);
    out.extend(sim.leader_readings().iter().map(|reading| reading.distance));
}

/// Whether each follower touches another robot or an obstacle now.
fn contacts(sim: &CoreSimulation) -> Vec<bool> {
    let two_r = 2.0 * sim.config().robot.radius;
    let r = sim.readout();
    let rays = sim.params().robot_ring.bearings.len();
    let centres: Vec<DVec2> = sim.robots().map(|rb| rb.body.center()).collect();
    let close = neighbours(&centres, two_r);
    close
        .iter()
        .enumerate()
        .map(|(i, others)| {
            let wall = r
                .ray_distance
                .get(i * rays..(i + 1) * rays)
                .is_some_and(|d| d.iter().any(|&x| x <= TOUCH_M));
            wall || others.iter().any(|&(d, _)| d < two_r)
        })
        .collect()
}

/// Each follower's mean |distance − d0| to the neighbours it hears.
fn formation_errors(sim: &CoreSimulation, near: &[Vec<(f64, usize)>]) -> Vec<f64> {
    let d0 = sim.config().potential.vehicle.d0;
    near.iter()
        .map(|others| {
            if others.is_empty() {
                0.0
            } else {
                others.iter().map(|&(d, _)| (d - d0).abs()).sum::<f64>() / real(others.len())
            }
        })
        .collect()
}

impl Episode {
    /// Applies one world's actions, takes the substeps, and scores them.
    fn advance(&mut self, actions: &[f64], w: &Worlds) -> Outcome {
        match w.mode {
            Mode::Followers => self
                .sim
                .set_forces(actions.chunks_exact(2).map(|a| DVec2::new(a[0], a[1]))),
            Mode::Leader => {
                let v = DVec2::new(actions[0], actions[1]);
                let top = w.top_speed();
                let v = if v.is_finite() && v.length() > top {
                    v * (top / v.length())
                } else {
                    v
                };
                self.sim.set_leader_velocity(v);
            }
        }
        for _ in 0..w.substeps {
            self.sim.step();
            if self.sim.halted().is_some() {
                break;
            }
        }
        self.steps += 1;
        let now = distances(&self.sim, w.mode);
        let touching = contacts(&self.sim);
        self.near = heard(&self.sim, w.reach);
        let errors = formation_errors(&self.sim, &self.near);
        let wt = w.weights;
        let rewards = match w.mode {
            Mode::Followers => (0..self.sim.robot_count())
                .map(|i| {
                    let progress = self.distance.get(i).map_or(0.0, |d| d - now[i]);
                    wt.progress * progress
                        - wt.formation * errors[i]
                        - wt.collision * f64::from(u8::from(touching[i]))
                })
                .collect(),
            Mode::Leader => {
                let n = real(self.sim.robot_count().max(1));
                let progress = self.distance.first().map_or(0.0, |d| d - now[0]);
                let touches = real(touching.iter().filter(|&&t| t).count());
                vec![
                    wt.progress * progress
                        - wt.formation * errors.iter().sum::<f64>() / n
                        - wt.collision * touches,
                ]
            }
        };
        self.distance = now;
        let in_goal = self.sim.config().goal.as_ref().is_some_and(|g| {
            self.sim.robot_count() > 0
                && self
                    .sim
                    .robots()
                    .all(|r| (r.body.center() - DVec2::from(g.center)).length() <= g.radius)
        });
        Outcome {
            rewards,
            terminated: in_goal || self.sim.halted().is_some(),
            truncated: self.steps >= w.max_steps,
        }
    }
}

#[pymethods]
impl Worlds {
    /// ``Worlds(scenario, count, *, mode="followers", substeps=10,
    /// neighbours=6, max_steps=None, reward_weights=None, base=None, **sets)``
    #[new]
    #[pyo3(signature = (scenario, count = 1, *, mode = "followers", substeps = 10, neighbours = 6, max_steps = None, reward_weights = None, base = None, **sets))]
    #[expect(
        clippy::too_many_arguments,
        reason = "the keyword arguments of a Python constructor"
    )]
    fn new(
        py: Python<'_>,
        scenario: &Bound<'_, PyAny>,
        count: usize,
        mode: &str,
        substeps: u32,
        neighbours: usize,
        max_steps: Option<u64>,
        reward_weights: Option<&Bound<'_, PyDict>>,
        base: Option<std::path::PathBuf>,
        sets: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mode = match mode {
            "followers" => Mode::Followers,
            "leader" => Mode::Leader,
            other => {
                return Err(PyValueError::new_err(format!(
                    "mode `{other}`: expected followers or leader"
                )))
            }
        };
        if count == 0 || count > 65_536 {
            return Err(PyValueError::new_err(format!(
                "count {count}: from 1 to 65536 worlds"
            )));
        }
        if substeps == 0 {
            return Err(PyValueError::new_err("substeps: at least 1"));
        }
        let mut start = start_of(py, scenario, base)?;
        let sets = settings::from_kwargs(sets)?;
        if !sets.is_empty() {
            start.config = settings::apply(py, &start.config, &sets)?;
            start
                .reread_script()
                .map_err(|e| errors::scenario(py, &e))?;
        }
        if mode == Mode::Followers {
            start.config.controller.kind = ControllerKind::External;
        }
        let config = start.config.clone();
        let map = start.class_map().map_err(|e| errors::scenario(py, &e))?;
        let world = map
            .world(
                config.meters_per_pixel,
                config.robot.kind,
                config.robot.radius,
            )
            .map_err(|e| {
                errors::ScenarioError::new_err(format!("{}: {e}", start.bitmap_file.display()))
            })?;
        let (w, h) = (map.width(), map.height());
        let robots = world.robots.len();
        let most = most_worlds(u64::from(w) * u64::from(h), robots);
        if count as u64 > most {
            return Err(errors::LimitError::new_err(format!(
                "{count} worlds of {w} × {h} pixels and {robots} robots: a batch holds at most \
                 {MAX_BATCH_PIXELS} pixels and {} robots over its worlds, so {most} of these",
                formica_core::limits::MAX_ROBOTS,
            )));
        }
        let steps = max_steps
            .unwrap_or_else(|| u64::from(config.steps) / u64::from(substeps))
            .max(1);
        let reach = config.comms.range_m.unwrap_or(config.potential.vehicle.d1);
        let weights = Weights {
            formation: weight(py, reward_weights, "formation", 1.0)?,
            collision: weight(py, reward_weights, "collision", 10.0)?,
            progress: weight(py, reward_weights, "progress", 1.0)?,
        };
        let mut worlds = Self {
            config,
            world,
            episodes: Vec::new(),
            mode,
            substeps,
            neighbours,
            max_steps: steps,
            weights,
            reach,
        };
        let first = worlds
            .fresh(worlds.config.seed)
            .map_err(|e| errors::scenario_text(py, &e))?;
        worlds.episodes = vec![first; count];
        Ok(worlds)
    }

    /// Starts world ``i``'s episode again, its random forces from ``seed``
    /// (every world when ``i`` is None, world k from ``seed + k``); returns
    /// the observations of every world.
    #[pyo3(signature = (seed, i = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: u64,
        i: Option<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if let Some(i) = i {
            let e = self
                .fresh(seed)
                .map_err(|e| errors::scenario_text(py, &e))?;
            let slot = self
                .episodes
                .get_mut(i)
                .ok_or_else(|| PyValueError::new_err(format!("world {i}: there are fewer")))?;
            *slot = e;
        } else {
            let fresh: Result<Vec<Episode>, String> = (0..self.episodes.len() as u64)
                .map(|k| self.fresh(seed.wrapping_add(k)))
                .collect();
            self.episodes = fresh.map_err(|e| errors::scenario_text(py, &e))?;
        }
        self.observations(py)
    }

    /// Every world's observations now: worlds × robots × values in the
    /// followers' mode, worlds × values in the leader's.
    fn observe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.observations(py)
    }

    /// One environment step of every world: ``actions`` of worlds × robots ×
    /// 2 forces in N (followers' mode) or worlds × 2 velocities in m/s (the
    /// leader's). Returns (observations, rewards, terminated, truncated):
    /// rewards worlds × robots (or worlds × 1), the flags one per world.
    #[expect(
        clippy::type_complexity,
        reason = "the four arrays of a step, as Python unpacks them"
    )]
    #[expect(
        clippy::needless_pass_by_value,
        reason = "PyO3 hands arguments over by value"
    )]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let b = self.episodes.len();
        let per = match self.mode {
            Mode::Followers => 2 * self.robots(),
            Mode::Leader => 2,
        };
        let want: Vec<usize> = match self.mode {
            Mode::Followers => vec![b, self.robots(), 2],
            Mode::Leader => vec![b, 2],
        };
        if actions.shape() != want.as_slice() {
            return Err(PyValueError::new_err(format!(
                "actions: expected an array of shape {want:?}, not {:?}",
                actions.shape()
            )));
        }
        let flat: Vec<f64> = actions.as_array().iter().copied().collect();
        let mut episodes = std::mem::take(&mut self.episodes);
        let this = &*self;
        let outcomes: Vec<Outcome> = py.detach(|| {
            episodes
                .par_iter_mut()
                .zip(flat.par_chunks(per))
                .map(|(e, a)| e.advance(a, this))
                .collect()
        });
        self.episodes = episodes;
        let agents = match self.mode {
            Mode::Followers => self.robots(),
            Mode::Leader => 1,
        };
        let rewards: Vec<f64> = outcomes
            .iter()
            .flat_map(|o| o.rewards.iter().copied())
            .collect();
        let terminated: Vec<bool> = outcomes.iter().map(|o| o.terminated).collect();
        let truncated: Vec<bool> = outcomes.iter().map(|o| o.truncated).collect();
        Ok((
            self.observations(py)?,
            arrays::matrix(py, b, agents, rewards)?,
            PyArray1::from_vec(py, terminated),
            PyArray1::from_vec(py, truncated),
        ))
    }

    /// Worlds in the batch.
    #[getter]
    fn count(&self) -> usize {
        self.episodes.len()
    }

    /// Followers per world.
    #[getter]
    fn robots_per_world(&self) -> usize {
        self.robots()
    }

    /// Values in one agent's observation.
    #[getter]
    fn observation_size(&self) -> usize {
        self.obs_dim()
    }

    /// Rays per follower.
    #[getter]
    fn ray_count(&self) -> usize {
        self.rays()
    }

    /// The sensors' range, metres.
    #[getter]
    fn sensor_range(&self) -> f64 {
        self.episodes
            .first()
            .map_or(0.0, |e| e.sim.params().robot_ring.range)
    }

    /// The largest control force, N (a follower's action bound).
    #[getter]
    fn f_max(&self) -> f64 {
        self.config.robot.f_max
    }

    /// The leader's top speed, m/s (the leader's action bound).
    #[getter]
    fn leader_speed(&self) -> f64 {
        self.top_speed()
    }

    /// Environment steps before an episode is truncated.
    #[getter]
    fn max_steps(&self) -> u64 {
        self.max_steps
    }

    /// Core steps per environment step.
    #[getter]
    fn substeps(&self) -> u32 {
        self.substeps
    }

    /// Environment steps each world has taken in its episode.
    #[getter]
    fn episode_steps<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        PyArray1::from_vec(py, self.episodes.iter().map(|e| e.steps).collect())
    }

    /// World ``i``'s bodies' centres now, (robots + 1) × 2 with the leader first.
    fn positions<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let e = self.episode(i)?;
        let l = e.sim.leader().position;
        let mut v = vec![l.x, l.y];
        for r in e.sim.robots() {
            let c = r.body.center();
            v.extend_from_slice(&[c.x, c.y]);
        }
        arrays::matrix(py, e.sim.robot_count() + 1, 2, v)
    }

    /// World ``i``'s trajectory hash so far (FNV-1a 64 of its positions at
    /// every core step), for checking that an episode repeats.
    fn state_hash(&self, i: usize) -> PyResult<String> {
        let e = self.episode(i)?;
        let mut h = formica_core::hash::Fnv1a64::new();
        e.sim.hash_positions(&mut h);
        Ok(format!("{:016x}", h.finish()))
    }

    /// World ``i``'s figure now, as ``Simulation.image()`` draws it (no paths).
    fn image<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let e = self.episode(i)?;
        arrays::figure(
            py,
            &e.sim,
            &formica_headless::runner::Trajectory::default(),
            false,
        )
    }
}
