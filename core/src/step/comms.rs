//! The communication model: who hears whom each step. A robot hears a
//! neighbour within the radio's range (and within the reach of whoever
//! listens: the controller, the safety filter), unless the message is lost —
//! independently, or in Gilbert–Elliott bursts — and hears it `latency`
//! steps after it was sent. Every draw is keyed by the seed, the step and
//! the two robots, so the lists are the same on every machine and in every
//! order of work, and take nothing from the random forces' stream.

use alloc::vec::Vec;
use glam::DVec2;

use crate::base::config::RobotKind;
use crate::base::controls::CommsConfig;
use crate::base::limits::{Exceeded, Limit};
use crate::base::rng::keyed_f64;
use crate::model::control::Heard;
use crate::world::cells::CellList;

/// Every robot's control point and velocity at one step.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct Frame {
    q: Vec<DVec2>,
    v: Vec<DVec2>,
}

/// What the model keeps from step to step: the frames latency needs and the
/// links in their losing state.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Comms {
    /// The last `latency` frames, as a ring whose oldest is at `oldest`.
    frames: Vec<Frame>,
    oldest: usize,
    /// Per receiver (CSR over `bad_start`), the senders whose link is in
    /// its losing state, ascending.
    bad: Vec<u32>,
    bad_start: Vec<u32>,
}

/// Who each robot heard this step, as compressed rows: robot i's neighbours
/// are `heard[start[i]..start[i + 1]]`, ascending by index.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Hearing {
    /// Every row, one after another.
    pub heard: Vec<Heard>,
    /// Row starts, one more than robots.
    pub start: Vec<u32>,
    /// This step's frame, as the readout has it (scratch).
    now: Frame,
    /// The candidate pairs of the last pass (scratch).
    pairs: Vec<(u32, u32)>,
    /// The cell list over the sent positions (scratch).
    cells: CellList,
    xs: Vec<f32>,
    ys: Vec<f32>,
}

impl Hearing {
    /// Robot `i`'s row (empty past the robots or before the first pass).
    #[must_use]
    pub fn of(&self, i: usize) -> &[Heard] {
        match (self.start.get(i), self.start.get(i + 1)) {
            (Some(&a), Some(&b)) => &self.heard[a as usize..b as usize],
            _ => &[],
        }
    }

    /// Forgets every row (nobody listens).
    pub fn clear(&mut self) {
        self.heard.clear();
        self.start.clear();
    }
}

/// The inputs of one pass that are not the model's own state.
pub struct Listen<'a> {
    /// The model's keys.
    pub config: &'a CommsConfig,
    /// The scenario's seed, for the loss draws.
    pub seed: u64,
    /// The step being taken.
    pub step: u64,
    /// How far away a neighbour matters to whoever listens (metres; may be infinite).
    pub reach: f64,
    /// Per robot, neighbours it listens for wherever they are (a fixed graph), ascending.
    pub graph: &'a dyn Fn(usize) -> &'a [usize],
    /// Every robot's kind, for the radius about its control point.
    pub kinds: &'a [RobotKind],
    /// Body radius R and holonomic-point offset L.
    pub radius: f64,
    /// The holonomic-point offset L of a differential robot.
    pub hp_l: f64,
}

impl Comms {
    /// The model at the start: `latency` frames of the robots as they
    /// stand, at rest (what is heard before the first message arrives is
    /// where they began), no link losing.
    #[must_use]
    pub fn new(latency: u32, q: &[DVec2]) -> Self {
        let frame = Frame {
            q: q.to_vec(),
            v: alloc::vec![DVec2::ZERO; q.len()],
        };
        Self {
            frames: alloc::vec![frame; latency as usize],
            oldest: 0,
            bad: Vec::new(),
            bad_start: alloc::vec![0; q.len() + 1],
        }
    }

    /// Whether this memory, read from a snapshot, is one `fresh` (built for
    /// the same robots and latency) could have become: a frame per step of
    /// latency with a point per robot, the ring's head inside it, and the
    /// losing links as rows per robot of senders that exist.
    #[must_use]
    pub fn fits(&self, fresh: &Self) -> bool {
        let n = fresh.robots();
        let rows_ok = self.bad_start.len() == n + 1
            && self.bad_start.first() == Some(&0)
            && self.bad_start.windows(2).all(|w| w[0] <= w[1])
            && self
                .bad_start
                .last()
                .is_some_and(|&e| e as usize == self.bad.len());
        self.frames.len() == fresh.frames.len()
            && self.frames.iter().all(|f| f.q.len() == n && f.v.len() == n)
            && (self.oldest < self.frames.len() || (self.frames.is_empty() && self.oldest == 0))
            && rows_ok
            && self.bad.iter().all(|&j| (j as usize) < n)
    }

    /// The robots this model was built for.
    #[must_use]
    pub fn robots(&self) -> usize {
        self.bad_start.len().saturating_sub(1)
    }

    /// The steps of latency this model was built for.
    #[must_use]
    pub fn latency(&self) -> usize {
        self.frames.len()
    }

    /// Whether the link into `i` from `j` was losing last step.
    fn was_bad(&self, i: usize, j: u32) -> bool {
        match (self.bad_start.get(i), self.bad_start.get(i + 1)) {
            (Some(&a), Some(&b)) => self.bad[a as usize..b as usize].binary_search(&j).is_ok(),
            _ => false,
        }
    }

    /// Fills `out` with who hears whom this step, from the frame sent
    /// `latency` steps ago (`now`, this step's control points and
    /// velocities, when there is no latency): the radio's range is judged
    /// where both robots were when the message left. Then keeps `now` for
    /// the steps to come. On an error nothing changes.
    ///
    /// # Errors
    /// When more neighbours would be heard than [`crate::base::limits::MAX_HEARD_PER_STEP`].
    pub fn listen(
        &mut self,
        l: &Listen,
        now: impl Iterator<Item = (DVec2, DVec2)>,
        out: &mut Hearing,
    ) -> Result<(), Exceeded> {
        let mut current = core::mem::take(&mut out.now);
        current.q.clear();
        current.v.clear();
        for (q, v) in now {
            current.q.push(q);
            current.v.push(v);
        }
        let heard = self.hear(l, &current, out);
        if heard.is_ok() {
            if let Some(slot) = self.frames.get_mut(self.oldest) {
                core::mem::swap(slot, &mut current);
                self.oldest = (self.oldest + 1) % self.frames.len();
            }
        }
        out.now = current;
        heard
    }

    /// [`Self::listen`]'s rows, from the sent frame (`now` without latency).
    fn hear(&mut self, l: &Listen, now: &Frame, out: &mut Hearing) -> Result<(), Exceeded> {
        let c = l.config;
        let sent = self.frames.get(self.oldest).unwrap_or(now);
        let n = sent.q.len();
        let range = c.range_m.unwrap_or(f64::INFINITY).min(l.reach);
        candidates(sent, range, l.graph, c.range_m, out)?;
        // The loss draws and the chains' next states, row by row.
        let (mut bad, mut bad_start) = (Vec::new(), Vec::with_capacity(n + 1));
        out.heard.clear();
        out.start.clear();
        let mut k = 0;
        for i in 0..n {
            out.start
                .push(u32::try_from(out.heard.len()).unwrap_or(u32::MAX));
            bad_start.push(u32::try_from(bad.len()).unwrap_or(u32::MAX));
            while k < out.pairs.len() && out.pairs[k].0 as usize == i {
                let j = out.pairs[k].1;
                k += 1;
                // A model that loses nothing draws nothing.
                let lossy = c.loss > 0.0;
                if lossy
                    && lost(
                        c,
                        self.was_bad(i, j),
                        keyed_f64(&[l.seed, l.step, i as u64, u64::from(j)]),
                    )
                {
                    if c.burst.is_some() {
                        bad.push(j);
                    }
                    continue;
                }
                let ju = j as usize;
                let radius = match l.kinds.get(ju) {
                    Some(RobotKind::Differential) => l.radius + l.hp_l,
                    _ => l.radius,
                };
                out.heard.push(Heard {
                    index: ju,
                    position: sent.q[ju],
                    velocity: sent.v[ju],
                    radius,
                    age: c.latency_steps,
                });
            }
        }
        out.start
            .push(u32::try_from(out.heard.len()).unwrap_or(u32::MAX));
        bad_start.push(u32::try_from(bad.len()).unwrap_or(u32::MAX));
        (self.bad, self.bad_start) = (bad, bad_start);
        Ok(())
    }
}

/// Whether a message is lost, given whether its link was losing last step
/// and a uniform draw `u`. Without bursts each message is lost with
/// probability `loss`; with a mean burst of b steps the link is a two-state
/// chain that stays losing with probability 1 − 1/b and starts losing with
/// probability p / (b (1 − p)), so it loses a fraction p in the long run.
fn lost(c: &CommsConfig, was_bad: bool, u: f64) -> bool {
    let p = c.loss;
    if p >= 1.0 {
        return true;
    }
    match c.burst {
        None => u < p,
        Some(b) => {
            let leave = 1.0 / b;
            if was_bad {
                u >= leave
            } else {
                u < p / (b * (1.0 - p))
            }
        }
    }
}

/// Every ordered pair (receiver, sender) in range, or in the receiver's
/// graph and within the radio's own range, sorted and without repeats, into
/// `out.pairs`.
fn candidates<'g>(
    sent: &Frame,
    range: f64,
    graph: &'g dyn Fn(usize) -> &'g [usize],
    radio: Option<f64>,
    out: &mut Hearing,
) -> Result<(), Exceeded> {
    let n = sent.q.len();
    out.pairs.clear();
    let push = |pairs: &mut Vec<(u32, u32)>, a: usize, b: usize| {
        #[expect(clippy::cast_possible_truncation, reason = "at most MAX_ROBOTS robots")]
        pairs.push((a as u32, b as u32));
    };
    let bound = Limit::HeardPerStep.max();
    if range > 0.0 {
        if range.is_finite() {
            out.xs.clear();
            out.ys.clear();
            #[expect(
                clippy::cast_possible_truncation,
                reason = "the cell list works in f32"
            )]
            for q in &sent.q {
                out.xs.push(q.x as f32);
                out.ys.push(q.y as f32);
            }
            #[expect(
                clippy::cast_possible_truncation,
                reason = "the cell list works in f32"
            )]
            out.cells.rebuild(&out.xs, &out.ys, range as f32);
            let (cells, pairs) = (&out.cells, &mut out.pairs);
            let mut over = false;
            cells.for_each_candidate_pair(&mut |a, b| {
                if over || crate::base::math::length(sent.q[a] - sent.q[b]) > range {
                    return;
                }
                push(pairs, a, b);
                push(pairs, b, a);
                over = pairs.len() as u64 > bound;
            });
            if over {
                return Err(Exceeded {
                    limit: Limit::HeardPerStep,
                    value: out.pairs.len() as u64,
                });
            }
        } else {
            let all = (n as u64).saturating_mul(n.saturating_sub(1) as u64);
            Limit::HeardPerStep.check(all)?;
            for a in 0..n {
                for b in 0..n {
                    if a != b {
                        push(&mut out.pairs, a, b);
                    }
                }
            }
        }
    }
    for a in 0..n {
        for &b in graph(a) {
            let near = radio.is_none_or(|r| crate::base::math::length(sent.q[a] - sent.q[b]) <= r);
            if b != a && b < n && near {
                push(&mut out.pairs, a, b);
            }
        }
    }
    Limit::HeardPerStep.check(out.pairs.len() as u64)?;
    out.pairs.sort_unstable();
    out.pairs.dedup();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::config::Config;
    use crate::step::sim::Simulation;

    /// Five robots in a row a metre apart, the leader off to the side.
    fn row(c: &Config) -> Simulation {
        let robots: Vec<DVec2> = (0..5)
            .map(|k| DVec2::new(4.0 + f64::from(k), 5.0))
            .collect();
        let world = crate::world::fixtures::open(200, 100, DVec2::new(15.0, 5.0), &robots);
        Simulation::new(c, world).expect("valid")
    }

    fn through_the_seam() -> Config {
        let mut c = Config::default();
        c.potential.vehicle.d0 = 1.5;
        c.potential.vehicle.d1 = 4.0;
        c.comms.range_m = Some(1e6);
        c
    }

    fn heard(sim: &Simulation, i: usize) -> Vec<usize> {
        sim.readout()
            .hearing
            .of(i)
            .iter()
            .map(|h| h.index)
            .collect()
    }

    /// Every robot within range is heard, in ascending order, and none beyond it.
    #[test]
    fn a_robot_hears_exactly_those_within_range() {
        let mut c = through_the_seam();
        c.comms.range_m = Some(2.0);
        let mut sim = row(&c);
        sim.step();
        assert_eq!(heard(&sim, 0), [1, 2]);
        assert_eq!(heard(&sim, 2), [0, 1, 3, 4]);
        assert_eq!(heard(&sim, 4), [2, 3]);
        c.comms.range_m = Some(1.999);
        let mut sim = row(&c);
        sim.step();
        assert_eq!(heard(&sim, 2), [1, 3], "2 m is out of a 1.999 m range");
    }

    /// With every message lost no robot hears another, and each moves as
    /// it would alone in the world: no pair link pulls it.
    #[test]
    fn losing_every_message_isolates_the_robots() {
        let mut c = through_the_seam();
        c.comms.loss = 1.0;
        let mut sim = row(&c);
        sim.run(150);
        for i in 0..5 {
            assert!(heard(&sim, i).is_empty(), "robot {i} heard someone");
            let alone = crate::world::fixtures::open(
                200,
                100,
                DVec2::new(15.0, 5.0),
                &[DVec2::new(
                    4.0 + f64::from(u8::try_from(i).unwrap_or(0)),
                    5.0,
                )],
            );
            let mut lone = Simulation::new(&c, alone).expect("valid");
            lone.run(150);
            assert_eq!(
                sim.robot(i).body.center(),
                lone.robot(0).body.center(),
                "robot {i}"
            );
        }
        c.comms.loss = 0.0;
        let mut linked = row(&c);
        linked.run(150);
        assert_ne!(
            linked.robot(0).body.center(),
            sim.robot(0).body.center(),
            "the test's premise: the links do pull"
        );
    }

    /// What robot i hears of j at step t is where j was at step t − k:
    /// before k steps have passed, where it began.
    #[test]
    fn a_latency_of_k_steps_delays_exactly_k() {
        let k = 7;
        let mut c = through_the_seam();
        c.comms.latency_steps = k;
        let mut sim = row(&c);
        sim.set_leader_velocity(DVec2::new(-1.0, 0.5));
        let mut sent: Vec<Vec<DVec2>> = Vec::new();
        for t in 0..40usize {
            let r = sim.readout();
            sent.push((0..5).map(|j| DVec2::new(r.qx[j], r.qy[j])).collect());
            sim.step();
            let from = t.saturating_sub(k as usize);
            for i in 0..5 {
                for h in sim.readout().hearing.of(i) {
                    assert_eq!(h.age, k);
                    assert_eq!(
                        h.position, sent[from][h.index],
                        "step {t}, {i} hears {}",
                        h.index
                    );
                }
            }
        }
        assert_ne!(sent[0][0], sent[39][0], "the test's premise: robots move");
    }

    /// Through the seam with every neighbour heard, the potential law gives
    /// the kernel's trajectory up to the kernel's f32 rounding.
    #[test]
    fn the_potential_law_heard_by_all_follows_the_kernel() {
        let seam = through_the_seam();
        let mut kernel = seam.clone();
        kernel.comms.range_m = None;
        let (mut a, mut b) = (row(&seam), row(&kernel));
        assert!(b.params().controller.is_kernel() && !a.params().controller.is_kernel());
        a.run(300);
        b.run(300);
        for i in 0..5 {
            let d = a.robot(i).body.center() - b.robot(i).body.center();
            assert!(d.length() < 1e-3, "robot {i}: {d}");
        }
        let moved = a.robot(0).body.center() - DVec2::new(4.0, 5.0);
        assert!(moved.length() > 0.5, "the test's premise: {moved}");
    }

    /// Independent losses take `loss` of the messages; bursts take the same
    /// share in runs of the mean burst length; every draw is the seed's.
    #[test]
    fn losses_match_their_rate_and_burst_length() {
        let c = CommsConfig {
            loss: 0.3,
            burst: Some(4.0),
            ..CommsConfig::default()
        };
        for burst in [None, Some(4.0)] {
            let c = CommsConfig { burst, ..c.clone() };
            let (mut lost_count, mut runs, mut was) = (0u32, 0u32, false);
            let steps = 200_000u64;
            for step in 0..steps {
                let bad = lost(&c, was, keyed_f64(&[9, step, 1, 2]));
                if bad {
                    lost_count += 1;
                    if !was {
                        runs += 1;
                    }
                }
                was = bad;
            }
            let share = f64::from(lost_count) / 200_000.0;
            let mean_run = f64::from(lost_count) / f64::from(runs);
            let want_run = burst.unwrap_or(1.0 / (1.0 - 0.3));
            assert!((share - 0.3).abs() < 0.01, "{burst:?}: lost {share}");
            assert!(
                (mean_run / want_run - 1.0).abs() < 0.05,
                "{burst:?}: runs of {mean_run}"
            );
        }
        assert!(lost(
            &CommsConfig {
                loss: 1.0,
                ..c.clone()
            },
            false,
            0.999_999
        ));
        assert!(!lost(
            &CommsConfig {
                loss: 0.0,
                burst: None,
                ..c
            },
            true,
            0.0
        ));
    }

    /// The same seed hears the same; another seed loses other messages.
    #[test]
    fn the_losses_are_the_seeds() {
        let mut c = through_the_seam();
        c.comms.loss = 0.5;
        let run = |seed: u64| {
            let mut c = c.clone();
            c.seed = seed;
            let mut sim = row(&c);
            sim.run(20);
            (0..5).map(|i| heard(&sim, i)).collect::<Vec<_>>()
        };
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }
}
