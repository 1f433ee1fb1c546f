//! A run's history for live plots and their CSV: every few steps, the total
//! energy (the Lyapunov function of sec. 2.3) split into kinetic and
//! potential parts, the minimum separation, how many robots track the log,
//! and each robot's distance to the leader — one column per robot up to
//! [`PER_ROBOT_UP_TO`] robots, the smallest, mean and largest beyond.

use alloc::string::String;
use alloc::vec::Vec;
use core::fmt::Write;

use crate::observe::measure;
use crate::step::sim::Simulation;
use crate::world::cells::CellList;

/// Up to this many robots each gets its own distance series.
pub const PER_ROBOT_UP_TO: usize = 64;
/// Samples kept; beyond, every other sample is dropped and the interval doubles,
/// so a long run keeps its whole span at a coarser grain.
pub const CAPACITY: usize = 2048;

/// One sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Simulated seconds.
    pub time: f64,
    /// Kinetic energy.
    pub kinetic: f64,
    /// Potential energy.
    pub potential: f64,
    /// Minimum separation, metres (NaN with fewer than two bodies).
    pub min_separation: f64,
    /// Robots following the track log.
    pub tracking: u32,
    /// Distance to the leader: smallest, mean, largest over the robots.
    pub leader_distance: [f64; 3],
}

impl Sample {
    /// Total energy.
    #[must_use]
    pub fn energy(&self) -> f64 {
        self.kinetic + self.potential
    }
}

/// Samples of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct History {
    /// Steps between samples.
    every: u64,
    /// The samples, oldest first.
    samples: Vec<Sample>,
    /// Per sample, each robot's distance to the leader (empty beyond [`PER_ROBOT_UP_TO`]).
    distances: Vec<f32>,
    /// Robots of the run.
    robots: usize,
    cells: CellList,
}

impl Default for History {
    fn default() -> Self {
        Self::new(10)
    }
}

impl History {
    /// An empty history sampling every `every` steps (at least 1).
    #[must_use]
    pub fn new(every: u64) -> Self {
        Self {
            every: every.max(1),
            samples: Vec::new(),
            distances: Vec::new(),
            robots: 0,
            cells: CellList::default(),
        }
    }

    /// Forgets every sample (a new run).
    pub fn clear(&mut self) {
        self.samples.clear();
        self.distances.clear();
    }

    /// Steps between samples now.
    #[must_use]
    pub fn interval(&self) -> u64 {
        self.every
    }

    /// The samples, oldest first.
    #[must_use]
    pub fn samples(&self) -> &[Sample] {
        &self.samples
    }

    /// Robot `i`'s distance series (empty beyond [`PER_ROBOT_UP_TO`] robots).
    pub fn robot_distances(&self, i: usize) -> impl Iterator<Item = f32> + '_ {
        let n = if self.robots <= PER_ROBOT_UP_TO {
            self.robots
        } else {
            0
        };
        let series = if i < n { self.samples.len() } else { 0 };
        (0..series).map_while(move |k| self.distances.get(k * n + i).copied())
    }

    /// Robots of the run (for [`Self::robot_distances`]).
    #[must_use]
    pub fn robots(&self) -> usize {
        self.robots
    }

    /// Takes a sample when the step count is a multiple of the interval (and
    /// always the first): call it after every step.
    pub fn observe(&mut self, sim: &Simulation) {
        let step = sim.step_count();
        if let Some(last) = self.samples.last() {
            if last.time > sim.time() || sim.robot_count() != self.robots {
                // A rewound or restarted run starts a new history — and so
                // does a world edited at the same moment (a robot placed at
                // step 0): the per-robot series are one column per robot.
                self.clear();
            } else if last.time == sim.time() || step % self.every != 0 {
                return;
            }
        }
        if self.samples.len() >= CAPACITY {
            self.thin();
        }
        let n = sim.robot_count();
        if self.samples.is_empty() {
            self.robots = n;
        }
        let energy = sim.energy_parts();
        let sep = measure::min_separation(sim, &mut self.cells, &mut |_, _| {});
        let leader = sim.leader().position;
        let (mut lo, mut sum, mut hi) = (f64::INFINITY, 0.0, 0.0f64);
        let mut tracking = 0u32;
        let per_robot = n <= PER_ROBOT_UP_TO;
        for i in 0..n {
            let r = sim.robot(i);
            let d = crate::base::math::length(r.body.control_point() - leader);
            lo = lo.min(d);
            hi = hi.max(d);
            sum += d;
            tracking += u32::from(r.is_tracking());
            if per_robot {
                #[expect(clippy::cast_possible_truncation, reason = "plotted in f32")]
                self.distances.push(d as f32);
            }
        }
        #[expect(clippy::cast_precision_loss, reason = "robot counts far below 2^52")]
        let mean = if n > 0 { sum / n as f64 } else { f64::NAN };
        self.samples.push(Sample {
            time: sim.time(),
            kinetic: energy.kinetic,
            potential: energy.potential,
            min_separation: if sep.is_finite() { sep } else { f64::NAN },
            tracking,
            leader_distance: if n > 0 { [lo, mean, hi] } else { [f64::NAN; 3] },
        });
    }

    /// Drops every other sample and doubles the interval.
    fn thin(&mut self) {
        let n = if self.robots <= PER_ROBOT_UP_TO {
            self.robots
        } else {
            0
        };
        let mut keep = 0;
        for k in (0..self.samples.len()).step_by(2) {
            self.samples[keep] = self.samples[k];
            if n > 0 {
                self.distances.copy_within(k * n..(k + 1) * n, keep * n);
            }
            keep += 1;
        }
        self.samples.truncate(keep);
        self.distances.truncate(keep * n);
        self.every *= 2;
    }

    /// The history as CSV: a header, then one row per sample. Columns:
    /// `time_s, kinetic, potential, energy, min_separation_m, tracking,
    /// leader_distance_min_m, leader_distance_mean_m, leader_distance_max_m`,
    /// then `d_1 … d_N` per robot when there are at most [`PER_ROBOT_UP_TO`].
    #[must_use]
    pub fn csv(&self) -> String {
        let mut out = String::from(
            "time_s,kinetic,potential,energy,min_separation_m,tracking,leader_distance_min_m,leader_distance_mean_m,leader_distance_max_m",
        );
        let n = if self.robots <= PER_ROBOT_UP_TO {
            self.robots
        } else {
            0
        };
        for i in 0..n {
            let _ = write!(out, ",d_{}", i + 1);
        }
        out.push('\n');
        let num = |out: &mut String, v: f64| {
            if v.is_finite() {
                let _ = write!(out, ",{v}");
            } else {
                out.push(',');
            }
        };
        for (k, s) in self.samples.iter().enumerate() {
            let _ = write!(out, "{}", s.time);
            for v in [s.kinetic, s.potential, s.energy(), s.min_separation] {
                num(&mut out, v);
            }
            let _ = write!(out, ",{}", s.tracking);
            for v in s.leader_distance {
                num(&mut out, v);
            }
            for i in 0..n {
                num(&mut out, f64::from(self.distances[k * n + i]));
            }
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::config::Config;
    use crate::world::bitmap::World;
    use crate::world::grid::ObstacleGrid;
    use glam::DVec2;

    fn sim() -> Simulation {
        let robots = [
            DVec2::new(6.0, 10.0),
            DVec2::new(14.0, 10.0),
            DVec2::new(10.0, 5.0),
        ];
        let world = crate::world::fixtures::open(200, 200, DVec2::new(10.0, 10.0), &robots);
        Simulation::new(&Config::default(), world).expect("valid")
    }

    #[test]
    fn a_robot_added_at_the_same_moment_starts_a_new_history() {
        let mut h = History::new(1);
        h.observe(&sim());
        // The same moment (step 0), one robot more: a world edited before Play.
        let robots = [
            DVec2::new(6.0, 10.0),
            DVec2::new(14.0, 10.0),
            DVec2::new(10.0, 5.0),
            DVec2::new(10.0, 15.0),
        ];
        let world = crate::world::fixtures::open(200, 200, DVec2::new(10.0, 10.0), &robots);
        let mut s = Simulation::new(&Config::default(), world).expect("valid");
        h.observe(&s);
        for _ in 0..3 {
            s.step();
            h.observe(&s);
        }
        assert_eq!(h.robots(), 4);
        assert_eq!(h.samples().len(), 4, "steps 0 to 3 of the edited world");
        for i in 0..4 {
            assert_eq!(h.robot_distances(i).count(), 4, "robot {i}");
        }
        assert!((h.robot_distances(3).next().unwrap_or(0.0) - 5.0).abs() < 1e-6);
    }

    #[test]
    fn samples_every_interval_and_writes_one_csv_row_each() {
        let mut s = sim();
        let mut h = History::new(5);
        h.observe(&s);
        for _ in 0..20 {
            s.step();
            h.observe(&s);
        }
        // Steps 0, 5, 10, 15, 20.
        assert_eq!(h.samples().len(), 5);
        let first = h.samples()[0];
        assert!((first.leader_distance[0] - 4.0).abs() < 1e-9);
        assert!((first.leader_distance[2] - 5.0).abs() < 1e-9);
        assert_eq!(first.kinetic, 0.0, "at rest at the start");
        let last = h.samples()[4];
        assert!((last.energy() - s.energy()).abs() < 1e-9);
        assert!(last.kinetic > 0.0, "the robots move towards d0");
        let csv = h.csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 6);
        assert!(lines[0].ends_with(",d_1,d_2,d_3"));
        let cols = lines[0].split(',').count();
        assert!(lines[1..].iter().all(|l| l.split(',').count() == cols));
        assert_eq!(h.robot_distances(2).count(), 5);
    }

    #[test]
    fn a_long_run_thins_its_samples_and_a_rewind_starts_afresh() {
        let mut s = sim();
        let mut h = History::new(1);
        for _ in 0..CAPACITY + 10 {
            s.step();
            h.observe(&s);
        }
        assert!(h.samples().len() <= CAPACITY);
        assert_eq!(h.interval(), 2);
        assert!(h.samples().windows(2).all(|w| w[1].time > w[0].time));
        assert_eq!(h.robot_distances(0).count(), h.samples().len());
        let mut fresh = sim();
        fresh.step();
        h.observe(&fresh);
        assert_eq!(h.samples().len(), 1);
    }

    fn with_robots(n: usize) -> Simulation {
        let robots = crate::world::fixtures::lattice(n, 30, 0.5, DVec2::new(1.0, 1.0));
        let world = World {
            grid: ObstacleGrid::new(200, 200, 0.1),
            leader: DVec2::new(18.0, 18.0),
            robots,
        };
        Simulation::new(&Config::default(), world).expect("valid")
    }

    #[test]
    fn a_sample_holds_each_robots_distance_and_the_csv_writes_its_values() {
        let s = sim();
        let mut h = History::new(5);
        h.observe(&s);
        h.observe(&s);
        assert_eq!(h.samples().len(), 1, "one sample per moment");
        assert_eq!(h.robots(), 3);
        let d: Vec<f32> = (0..3).filter_map(|i| h.robot_distances(i).next()).collect();
        assert_eq!(d, [4.0, 4.0, 5.0]);
        assert_eq!(h.robot_distances(3).count(), 0, "no fourth robot");
        let first = h.samples()[0];
        assert_eq!(first.leader_distance, [4.0, 13.0 / 3.0, 5.0]);
        assert_eq!((first.tracking, first.min_separation), (0, 4.0));
        assert_eq!(first.energy(), first.kinetic + first.potential);
        let row = h.csv().lines().nth(1).map(String::from);
        let want = alloc::format!(
            "0,0,{},{},4,0,4,{},5,4,4,5",
            first.potential,
            first.energy(),
            13.0 / 3.0
        );
        assert_eq!(row, Some(want));
        h.clear();
        assert!(h.samples().is_empty() && h.csv().lines().count() == 1);
    }

    #[test]
    fn a_leader_alone_leaves_the_undefined_cells_empty() {
        let mut h = History::default();
        assert_eq!(h.interval(), 10);
        h.observe(&with_robots(0));
        let s = h.samples()[0];
        assert!(s.min_separation.is_nan() && s.leader_distance.iter().all(|d| d.is_nan()));
        assert_eq!(h.csv().lines().nth(1), Some("0,0,0,0,,0,,,"));
    }

    #[test]
    fn beyond_sixty_four_robots_only_the_summary_is_kept() {
        let mut h = History::new(1);
        h.observe(&with_robots(PER_ROBOT_UP_TO));
        assert_eq!(h.robot_distances(PER_ROBOT_UP_TO - 1).count(), 1);
        assert!(h.csv().lines().next().is_some_and(|l| l.ends_with(",d_64")));
        let mut many = History::new(1);
        many.observe(&with_robots(PER_ROBOT_UP_TO + 1));
        assert_eq!(many.robots(), PER_ROBOT_UP_TO + 1);
        assert_eq!(many.robot_distances(0).count(), 0);
        // Not even stored: 2 048 samples of a 10 000-robot swarm would be 80 MB.
        assert!(many.distances.is_empty());
        let header = many.csv();
        assert!(header
            .lines()
            .next()
            .is_some_and(|l| l.ends_with("leader_distance_max_m")));
    }

    #[test]
    fn every_csv_row_carries_that_samples_distance_of_each_robot() {
        let mut s = sim();
        let mut h = History::new(1);
        h.observe(&s);
        for _ in 0..3 {
            s.step();
            h.observe(&s);
        }
        let csv = h.csv();
        for (k, row) in csv.lines().skip(1).enumerate() {
            let cells: Vec<&str> = row.split(',').collect();
            let tail = &cells[cells.len() - 3..];
            for (i, cell) in tail.iter().enumerate() {
                let want = h.robot_distances(i).nth(k).map(f64::from);
                assert_eq!(cell.parse::<f64>().ok(), want, "row {k}, robot {i}");
            }
        }
        assert_eq!(csv.lines().count(), 5);
    }

    #[test]
    fn the_tracking_count_is_the_robots_following_the_log() {
        // Two robots under a wall across the world at y = 7 m, the leader
        // above it driving along: no logged point is clear of the wall's
        // push, so Version I keeps them on the oldest one.
        let mut config = Config::default();
        config.tracking.mode = crate::base::config::TrackingMode::V1;
        config.leader.speed = 2.0;
        let mut grid = ObstacleGrid::new(200, 200, 0.1);
        for col in 0..200 {
            grid.set(col, 199 - 70, true);
        }
        let at = |x: f64| crate::world::fixtures::holonomic(DVec2::new(x, 6.2));
        let world = World {
            grid,
            leader: DVec2::new(10.0, 10.0),
            robots: alloc::vec![at(8.0), at(12.0), at(10.0)],
        };
        let mut s = Simulation::new(&config, world).expect("valid");
        s.set_leader_velocity(DVec2::new(2.0, 0.0));
        let mut h = History::new(1);
        let mut most = 0;
        for _ in 0..400 {
            s.step();
            h.observe(&s);
            let now = (0..3).filter(|&i| s.robot(i).is_tracking()).count();
            let last = h.samples().last().map(|x| x.tracking);
            assert_eq!(last, u32::try_from(now).ok(), "at {} s", s.time());
            most = most.max(now);
        }
        assert!(most >= 2, "at most {most} robots tracked");
    }

    #[test]
    fn thinning_keeps_every_other_sample_with_its_distances() {
        let mut s = sim();
        let mut h = History::new(1);
        h.observe(&s);
        let mut times = alloc::vec![s.time()];
        let mut firsts = alloc::vec![h.robot_distances(0).last()];
        while h.samples().len() < CAPACITY {
            s.step();
            h.observe(&s);
            times.push(s.time());
            firsts.push(h.robot_distances(0).last());
        }
        s.step();
        h.observe(&s); // the first sample past capacity thins the rest, then is kept
        let kept: Vec<f64> = h.samples().iter().map(|x| x.time).collect();
        let mut want: Vec<f64> = times.iter().copied().step_by(2).collect();
        want.push(s.time());
        assert_eq!(kept, want);
        let distances: Vec<Option<f32>> = h.robot_distances(0).map(Some).collect();
        let mut want_d: Vec<Option<f32>> = firsts.iter().copied().step_by(2).collect();
        want_d.push(distances.last().copied().flatten());
        assert_eq!(distances, want_d);
        assert_eq!(h.interval(), 2);
    }

    #[test]
    fn the_mean_leader_distance_is_the_average_and_a_second_look_at_the_same_time_keeps_the_history(
    ) {
        let mut s = sim();
        let mut h = History::new(5);
        h.observe(&s);
        // The robots start 4, 4 and 5 m from the leader.
        let [lo, mean, hi] = h.samples()[0].leader_distance;
        assert!((lo - 4.0).abs() < 1e-9 && (hi - 5.0).abs() < 1e-9);
        assert!((mean - 13.0 / 3.0).abs() < 1e-9, "mean {mean}");
        for _ in 0..5 {
            s.step();
            h.observe(&s);
        }
        assert_eq!(h.samples().len(), 2);
        // Observed again at the same time (a redraw while paused): no new
        // sample, and not a rewind either.
        h.observe(&s);
        assert_eq!(h.samples().len(), 2);
    }
}
