//! Navigation functions (the thesis' appendix A and eq. 6.1), built the
//! practical way: a geodesic distance field to the leader over the obstacle
//! grid inflated by the robot radius, computed by a wavefront (Dijkstra on
//! the 8-connected grid, no corner cutting). Its only minimum is the leader's
//! cell, so a robot descending it cannot be trapped. The field follows the
//! leader in bounded time slices: when the leader has moved `replan_m` from
//! the field's source, a new wavefront starts and runs `budget` cells a step,
//! while the robots still descend the last complete field; the distance a
//! robot reports is its distance to that source plus the source's straight
//! distance to the leader.

use alloc::collections::BinaryHeap;
use alloc::vec::Vec;
use core::cmp::Reverse;
use glam::DVec2;

use crate::inflate::InflatedGrid;
use crate::math;

/// A wavefront in progress.
#[derive(Clone, Debug)]
struct Wave {
    source: DVec2,
    dist: Vec<f64>,
    /// (distance bits, cell): positive `f64`s order as their bits do.
    heap: BinaryHeap<Reverse<(u64, u32)>>,
}

impl PartialEq for Wave {
    fn eq(&self, other: &Self) -> bool {
        // The same pushes and pops leave the same heap layout.
        self.source == other.source
            && self.dist == other.dist
            && self.heap.as_slice() == other.heap.as_slice()
    }
}

/// The geodesic field and its wavefront.
#[derive(Clone, Debug, PartialEq)]
pub struct Navigator {
    cols: u32,
    rows: u32,
    mpp: f64,
    /// Metres from each cell's centre to the source along free cells (∞ where unreachable).
    dist: Vec<f64>,
    source: DVec2,
    wave: Option<Wave>,
    /// The world changed since the field's wavefront began.
    stale: bool,
    /// Cells settled per step by a running wavefront.
    pub budget: usize,
    /// How far the leader moves before a new wavefront starts, metres.
    pub replan_m: f64,
    /// Cells settled over the run (for the benchmark).
    pub settled: u64,
}

/// The pull of the field on a robot: how far the leader is along free space,
/// and which way to go.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pull {
    /// Geodesic distance to the leader, metres.
    pub distance: f64,
    /// Unit direction of steepest descent (towards the leader).
    pub towards: DVec2,
}

const NEIGHBOURS: [(i32, i32); 8] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

impl Navigator {
    /// A complete field to `leader` over `free`.
    #[must_use]
    pub fn new(free: &InflatedGrid, leader: DVec2, budget: usize, replan_m: f64) -> Self {
        let g = &free.grid;
        let n = g.width() as usize * g.height() as usize;
        let mut nav = Self {
            cols: g.width(),
            rows: g.height(),
            mpp: g.meters_per_pixel(),
            dist: alloc::vec![f64::INFINITY; n],
            source: leader,
            wave: None,
            stale: false,
            budget,
            replan_m,
            settled: 0,
        };
        nav.start(free, leader);
        nav.advance(free, usize::MAX);
        nav
    }

    /// The leader the current field leads to.
    #[must_use]
    pub fn source(&self) -> DVec2 {
        self.source
    }

    /// Whether a wavefront is running.
    #[must_use]
    pub fn computing(&self) -> bool {
        self.wave.is_some()
    }

    /// The obstacles changed: the next step starts a new wavefront.
    pub fn world_changed(&mut self) {
        self.stale = true;
    }

    fn index(&self, col: i64, row: i64) -> Option<usize> {
        (col >= 0 && row >= 0 && col < i64::from(self.cols) && row < i64::from(self.rows)).then(
            || {
                #[expect(
                    clippy::cast_sign_loss,
                    clippy::cast_possible_truncation,
                    reason = "checked to lie inside the grid"
                )]
                let i = row as usize * self.cols as usize + col as usize;
                i
            },
        )
    }

    fn centre(&self, i: usize) -> DVec2 {
        let (c, r) = (i % self.cols as usize, i / self.cols as usize);
        #[expect(clippy::cast_precision_loss, reason = "cell indices are small")]
        let (c, r) = (c as f64, r as f64);
        DVec2::new(
            (c + 0.5) * self.mpp,
            (f64::from(self.rows) - r - 0.5) * self.mpp,
        )
    }

    /// Starts a wavefront from `leader`: its cell, or when that is blocked
    /// (the leader against a wall) the free cells within two radii, each at
    /// its straight distance.
    fn start(&mut self, free: &InflatedGrid, leader: DVec2) {
        let g = &free.grid;
        let mut wave = Wave {
            source: leader,
            dist: alloc::vec![f64::INFINITY; self.dist.len()],
            heap: BinaryHeap::new(),
        };
        let (col, row) = g.pixel_at(leader);
        #[expect(clippy::cast_possible_truncation, reason = "a search of a few cells")]
        let reach = (math::ceil(2.0 * free.radius() / self.mpp) as i64).max(1);
        let seed = |c: i64, r: i64, wave: &mut Wave| {
            if let Some(i) = self.index(c, r) {
                if !g.is_obstacle(c, r) {
                    let d = math::length(self.centre(i) - leader);
                    if d < wave.dist[i] {
                        wave.dist[i] = d;
                        #[expect(
                            clippy::cast_possible_truncation,
                            reason = "cell indices fit u32"
                        )]
                        wave.heap.push(Reverse((d.to_bits(), i as u32)));
                    }
                }
            }
        };
        seed(col, row, &mut wave);
        if wave.heap.is_empty() {
            for r in row - reach..=row + reach {
                for c in col - reach..=col + reach {
                    seed(c, r, &mut wave);
                }
            }
        }
        self.wave = Some(wave);
        self.stale = false;
    }

    /// Settles up to `budget` cells of the running wavefront; when it is
    /// done, its field replaces the current one.
    fn advance(&mut self, free: &InflatedGrid, budget: usize) {
        let Some(wave) = &mut self.wave else { return };
        let g = &free.grid;
        let (cols, rows) = (i64::from(self.cols), i64::from(self.rows));
        let diagonal = self.mpp * core::f64::consts::SQRT_2;
        let mut done = 0;
        while done < budget {
            let Some(Reverse((bits, i))) = wave.heap.pop() else {
                self.dist = core::mem::take(&mut wave.dist);
                self.source = wave.source;
                self.wave = None;
                return;
            };
            let d = f64::from_bits(bits);
            let i = i as usize;
            if d > wave.dist[i] {
                continue;
            }
            done += 1;
            self.settled += 1;
            #[expect(clippy::cast_possible_wrap, reason = "cell indices are small")]
            let (c, r) = (
                (i % self.cols as usize) as i64,
                (i / self.cols as usize) as i64,
            );
            for (dc, dr) in NEIGHBOURS {
                let (nc, nr) = (c + i64::from(dc), r + i64::from(dr));
                if nc < 0 || nr < 0 || nc >= cols || nr >= rows || g.is_obstacle(nc, nr) {
                    continue;
                }
                let diag = dc != 0 && dr != 0;
                // No corner cutting: a diagonal move needs both sides free.
                if diag
                    && (g.is_obstacle(c + i64::from(dc), r) || g.is_obstacle(c, r + i64::from(dr)))
                {
                    continue;
                }
                #[expect(
                    clippy::cast_sign_loss,
                    clippy::cast_possible_truncation,
                    reason = "checked to lie inside the grid"
                )]
                let j = nr as usize * self.cols as usize + nc as usize;
                let nd = d + if diag { diagonal } else { self.mpp };
                if nd < wave.dist[j] {
                    wave.dist[j] = nd;
                    #[expect(clippy::cast_possible_truncation, reason = "cell indices fit u32")]
                    wave.heap.push(Reverse((nd.to_bits(), j as u32)));
                }
            }
        }
    }

    /// One step's planning: a new wavefront when the leader has moved far
    /// enough from the field's source (or the world changed) and none runs,
    /// then `budget` cells of it.
    pub fn plan(&mut self, free: &InflatedGrid, leader: DVec2) {
        let moved = math::length(leader - self.source) >= self.replan_m;
        if self.wave.is_none() && (self.stale || moved) {
            self.start(free, leader);
        }
        self.advance(free, self.budget);
    }

    /// The field value at cell (col, row), or ∞.
    fn at(&self, col: i64, row: i64) -> f64 {
        self.index(col, row).map_or(f64::INFINITY, |i| self.dist[i])
    }

    /// The pull on a body at `q` towards `leader`: straight when the line to
    /// the leader is free (of the inflated grid), else down the field. `None`
    /// where the field cannot tell (no reachable cell around `q`).
    #[must_use]
    pub fn pull(&self, free: &InflatedGrid, q: DVec2, leader: DVec2) -> Option<Pull> {
        let to_leader = leader - q;
        let straight = math::length(to_leader);
        if free.sees(q, leader) {
            return (straight > 0.0 && straight.is_finite()).then(|| Pull {
                distance: straight,
                towards: to_leader / straight,
            });
        }
        let extra = math::length(leader - self.source);
        // The four cell centres around q: bilinear value and gradient when all are reachable.
        let s = self.mpp;
        let gx = q.x / s - 0.5;
        let gy = q.y / s - 0.5;
        let (fx, fy) = (math::floor(gx), math::floor(gy));
        #[expect(clippy::cast_possible_truncation, reason = "grid coordinates")]
        let (c0, y0) = (fx as i64, fy as i64);
        let row_of = |y: i64| i64::from(self.rows) - 1 - y;
        let v = |dc: i64, dy: i64| self.at(c0 + dc, row_of(y0 + dy));
        let (v00, v10, v01, v11) = (v(0, 0), v(1, 0), v(0, 1), v(1, 1));
        let (tx, ty) = (gx - fx, gy - fy);
        if [v00, v10, v01, v11].iter().all(|x| x.is_finite()) {
            let value =
                (v00 * (1.0 - tx) + v10 * tx) * (1.0 - ty) + (v01 * (1.0 - tx) + v11 * tx) * ty;
            let grad = DVec2::new(
                ((v10 - v00) * (1.0 - ty) + (v11 - v01) * ty) / s,
                ((v01 - v00) * (1.0 - tx) + (v11 - v10) * tx) / s,
            );
            let len = math::length(grad);
            if len > 1e-9 && len.is_finite() {
                return Some(Pull {
                    distance: value + extra,
                    towards: -grad / len,
                });
            }
        }
        // By a wall: head for the lowest reachable cell around q's own.
        let (col, row) = free.grid.pixel_at(q);
        let mut best: Option<(f64, usize)> = None;
        for dr in -1..=1 {
            for dc in -1..=1 {
                if let Some(i) = self.index(col + dc, row + dr) {
                    if self.dist[i].is_finite() && best.is_none_or(|(b, _)| self.dist[i] < b) {
                        best = Some((self.dist[i], i));
                    }
                }
            }
        }
        let (value, i) = best?;
        let d = self.centre(i) - q;
        let len = math::length(d);
        let towards = if len > 1e-9 {
            d / len
        } else {
            to_leader / straight.max(1e-9)
        };
        Some(Pull {
            distance: value + len + extra,
            towards,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::ObstacleGrid;

    /// A 20 × 10 m room with a wall at x = 10 m from the floor up to 8 m.
    fn room() -> InflatedGrid {
        let mut g = ObstacleGrid::new(200, 100, 0.1);
        for row in 20..100 {
            g.set(100, row, true);
        }
        InflatedGrid::new(&g, 0.25)
    }

    #[test]
    fn the_field_leads_around_the_wall() {
        let free = room();
        let leader = DVec2::new(15.0, 2.0);
        let nav = Navigator::new(&free, leader, usize::MAX, 0.5);
        let q = DVec2::new(5.0, 2.0);
        let p = nav.pull(&free, q, leader).expect("reachable");
        // Around the top of the wall (8 m): up first, and much longer than straight.
        assert!(p.towards.y > 0.5, "{}", p.towards);
        assert!(p.distance > 1.2 * 10.0, "{}", p.distance);
        // The geodesic is at least the path over the wall's end: (5,2)→(10,8.25)→(15,2).
        let over = 2.0 * DVec2::new(5.0, 6.25).length();
        assert!(
            p.distance >= over * 0.98 && p.distance <= over * 1.1,
            "{} vs {over}",
            p.distance
        );
        // In sight of the leader, straight.
        let near = nav
            .pull(&free, DVec2::new(14.0, 3.0), leader)
            .expect("seen");
        assert!((near.distance - DVec2::new(1.0, -1.0).length()).abs() < 1e-12);
    }

    /// A leader inside a wall's margin (its own cell blocked) starts the
    /// field from the free cells within two radii, at their straight
    /// distances — on its own side of the wall only, so the field still
    /// leads round the wall's end from the other side.
    #[test]
    fn a_leader_against_a_wall_starts_the_field_from_the_cells_beside_it() {
        let mut g = ObstacleGrid::new(200, 100, 0.1);
        for row in 20..100 {
            for col in 100..103 {
                g.set(col, row, true); // 0.3 m thick, x = 10…10.3 m, up to 8 m
            }
        }
        let free = InflatedGrid::new(&g, 0.25);
        let leader = DVec2::new(10.4, 2.0);
        assert!(
            free.grid.is_obstacle_at(leader),
            "the premise: the leader's cell is blocked"
        );
        let nav = Navigator::new(&free, leader, usize::MAX, 0.5);
        let q = DVec2::new(15.0, 2.0);
        let p = nav
            .pull(&free, q, leader)
            .expect("the field starts beside the leader");
        let straight = (q - leader).length();
        assert!(
            (p.distance - straight).abs() < 0.15,
            "{} vs {straight}",
            p.distance
        );
        // From the far side: round the wall's end (10.15, 8.25), not through it.
        let far = DVec2::new(5.0, 2.0);
        let around =
            (DVec2::new(10.15, 8.25) - far).length() + (DVec2::new(10.15, 8.25) - leader).length();
        let p = nav
            .pull(&free, far, leader)
            .expect("reachable round the end");
        assert!(p.distance > 0.95 * around, "{} vs {around}", p.distance);
    }

    #[test]
    fn descending_the_field_reaches_the_leader_from_anywhere() {
        let free = room();
        let leader = DVec2::new(15.0, 2.0);
        let nav = Navigator::new(&free, leader, usize::MAX, 0.5);
        for start in [
            DVec2::new(2.0, 1.0),
            DVec2::new(9.0, 7.0),
            DVec2::new(2.0, 9.5),
        ] {
            let mut q = start;
            for _ in 0..2000 {
                let Some(p) = nav.pull(&free, q, leader) else {
                    break;
                };
                if p.distance < 0.1 {
                    break;
                }
                q += p.towards * 0.05;
                assert!(!free.grid.is_obstacle_at(q), "walked into the wall at {q}");
            }
            assert!((q - leader).length() < 0.2, "from {start} stuck at {q}");
        }
    }

    #[test]
    fn a_moved_leader_gets_a_new_field_in_bounded_slices() {
        let free = room();
        let mut nav = Navigator::new(&free, DVec2::new(15.0, 2.0), 5000, 0.5);
        let full = nav.settled;
        nav.plan(&free, DVec2::new(15.2, 2.0));
        assert!(!nav.computing(), "0.2 m is below the replanning distance");
        let moved = DVec2::new(16.0, 5.0);
        nav.plan(&free, moved);
        assert!(nav.computing());
        let mut steps = 1u64;
        while nav.computing() {
            nav.plan(&free, moved);
            steps += 1;
        }
        assert_eq!(nav.source(), moved);
        // About the free cells over the budget, one slice per step.
        assert!(
            steps >= full / 5000 && steps <= full / 5000 + 2,
            "{steps} steps for {full} cells"
        );
    }
}
