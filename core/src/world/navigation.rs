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

use alloc::vec::Vec;
use glam::DVec2;

use crate::base::math;
use crate::world::buckets::BucketQueue;
use crate::world::inflate::InflatedGrid;

/// A wavefront in progress.
#[derive(Clone, Debug)]
struct Wave {
    source: DVec2,
    dist: Vec<f64>,
    /// (distance bits, cell), in buckets of distance one cell wide.
    heap: BucketQueue,
    /// Cells it settled so far.
    settled: u64,
}

impl PartialEq for Wave {
    fn eq(&self, other: &Self) -> bool {
        // The same pushes and pops leave the same buckets.
        self.source == other.source
            && self.settled == other.settled
            && self.dist == other.dist
            && self.heap == other.heap
    }
}

/// The geodesic field and its wavefront. In a snapshot a field or a
/// wavefront computed on the grid as it is now is written as what makes it
/// again — its source, and how many cells a wavefront settled — since a
/// field is megabytes on a large world; one the world changed under is
/// written whole ([`Navigator::rebuild`] makes the rest again).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(into = "Saved", from = "Saved")]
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
    /// The field was computed whole on the grid as it is now.
    current: bool,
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

/// The eight moves: the four sides first (the order [`Navigator::advance`] reads them in).
pub(crate) const NEIGHBOURS: [(isize, isize); 8] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

/// A [`Navigator`] as a snapshot holds it: a field or wavefront the grid
/// makes again is left out (empty).
#[derive(serde::Serialize, serde::Deserialize)]
struct Saved {
    cols: u32,
    rows: u32,
    mpp: f64,
    source: DVec2,
    /// Empty when `current`.
    dist: Vec<f64>,
    wave: Option<SavedWave>,
    stale: bool,
    current: bool,
    budget: usize,
    replan_m: f64,
    settled: u64,
}

/// A wavefront as a snapshot holds it: cells and heap empty unless the
/// world changed under it.
#[derive(serde::Serialize, serde::Deserialize)]
struct SavedWave {
    source: DVec2,
    settled: u64,
    dist: Vec<f64>,
    heap: Vec<(u64, u32)>,
}

impl From<Navigator> for Saved {
    fn from(n: Navigator) -> Self {
        let stale = n.stale;
        Self {
            cols: n.cols,
            rows: n.rows,
            mpp: n.mpp,
            source: n.source,
            dist: if n.current { Vec::new() } else { n.dist },
            wave: n.wave.map(|w| {
                let whole = stale;
                SavedWave {
                    source: w.source,
                    settled: w.settled,
                    dist: if whole { w.dist } else { Vec::new() },
                    heap: if whole {
                        w.heap.entries().collect()
                    } else {
                        Vec::new()
                    },
                }
            }),
            stale,
            current: n.current,
            budget: n.budget,
            replan_m: n.replan_m,
            settled: n.settled,
        }
    }
}

impl From<Saved> for Navigator {
    fn from(s: Saved) -> Self {
        Self {
            cols: s.cols,
            rows: s.rows,
            mpp: s.mpp,
            dist: s.dist,
            source: s.source,
            wave: s.wave.map(|w| Wave {
                source: w.source,
                dist: w.dist,
                // The buckets as they were, each in the order it was filled.
                heap: BucketQueue::from_entries(BucketQueue::for_step(s.mpp).width(), w.heap),
                settled: w.settled,
            }),
            stale: s.stale,
            current: s.current,
            budget: s.budget,
            replan_m: s.replan_m,
            settled: s.settled,
        }
    }
}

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
            current: false,
            budget,
            replan_m,
            settled: 0,
        };
        nav.start(free, leader);
        nav.advance(free, usize::MAX);
        nav
    }

    /// Whether this field, read from a snapshot, is one `fresh` (built for
    /// the same world and parameters) could have become: the same grid and
    /// tuning, a distance per cell, and a wavefront whose cells are the grid's.
    #[must_use]
    pub fn fits(&self, fresh: &Self) -> bool {
        let cells = fresh.dist.len();
        self.sources_placed()
            && (self.cols, self.rows, self.mpp.to_bits())
                == (fresh.cols, fresh.rows, fresh.mpp.to_bits())
            && (self.budget, self.replan_m.to_bits()) == (fresh.budget, fresh.replan_m.to_bits())
            && self.dist.len() == cells
            && self.wave.as_ref().is_none_or(|w| {
                w.dist.len() == cells && w.heap.entries().all(|(_, i)| (i as usize) < cells)
            })
    }

    /// Makes again what a snapshot left out (see [`Navigator`]): the
    /// field, and the wavefront up to the cells it had settled, by the same
    /// pops and pushes on `free` — the grid they were computed on, so the
    /// same bits. What was written whole stays as read, and so does the
    /// run's count of settled cells (the siblings keep their own).
    pub fn rebuild(&mut self, free: &InflatedGrid) {
        let cells = self.cols as usize * self.rows as usize;
        if cells != free.grid.width() as usize * free.grid.height() as usize {
            return;
        }
        if !self.sources_placed() {
            // Left as read, for `fits` to refuse.
            return;
        }
        if self.dist.is_empty() && self.current {
            let mut whole = self.sibling(cells);
            whole.start(free, self.source);
            whole.advance(free, usize::MAX);
            self.dist = whole.dist;
        }
        if let Some(w) = &self.wave {
            if w.dist.is_empty() && !self.stale {
                let mut part = self.sibling(cells);
                part.start(free, w.source);
                let done = usize::try_from(w.settled).unwrap_or(usize::MAX);
                part.advance(free, done);
                // A wavefront settles each cell at most once: one that
                // claims more is not of this grid and is dropped, so the
                // run goes on toward the field it has.
                self.wave = part.wave.filter(|p| p.settled == w.settled);
            }
        }
    }

    /// Whether the field's and the wavefront's sources stand where a leader
    /// can: in the world, give or take its width.
    fn sources_placed(&self) -> bool {
        let (w, h) = (
            f64::from(self.cols) * self.mpp,
            f64::from(self.rows) * self.mpp,
        );
        let placed = |p: DVec2| (-w..=2.0 * w).contains(&p.x) && (-h..=2.0 * h).contains(&p.y);
        placed(self.source) && self.wave.as_ref().is_none_or(|v| placed(v.source))
    }

    /// A navigator of this one's grid with an empty field, to compute in.
    fn sibling(&self, cells: usize) -> Self {
        Self {
            dist: alloc::vec![f64::INFINITY; cells],
            wave: None,
            ..self.clone_shape()
        }
    }

    /// This navigator's grid and tuning, without its field or wavefront.
    fn clone_shape(&self) -> Self {
        Self {
            cols: self.cols,
            rows: self.rows,
            mpp: self.mpp,
            dist: Vec::new(),
            source: self.source,
            wave: None,
            stale: false,
            current: false,
            budget: self.budget,
            replan_m: self.replan_m,
            settled: 0,
        }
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
        self.current = false;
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
            heap: BucketQueue::for_step(self.mpp),
            settled: 0,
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
                        wave.heap.push(d, i as u32);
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
        let cells = free.grid.cells();
        let (cols, rows) = (self.cols as usize, self.rows as usize);
        let diagonal = self.mpp * core::f64::consts::SQRT_2;
        let mut done = 0;
        while done < budget {
            let Some((bits, i)) = wave.heap.pop() else {
                self.dist = core::mem::take(&mut wave.dist);
                self.source = wave.source;
                self.wave = None;
                // A wavefront the world did not change under is the field
                // of the grid as it is.
                self.current = !self.stale;
                return;
            };
            let d = f64::from_bits(bits);
            let i = i as usize;
            if d > wave.dist[i] {
                continue;
            }
            done += 1;
            self.settled = self.settled.saturating_add(1);
            wave.settled = wave.settled.saturating_add(1);
            let (c, r) = (i % cols, i / cols);
            // Each neighbour's cell when it is inside the grid and free: the
            // four sides once, for their own moves and the diagonals' corners.
            let open = |dc: isize, dr: isize| -> Option<usize> {
                let (nc, nr) = (c.checked_add_signed(dc)?, r.checked_add_signed(dr)?);
                let j = nr * cols + nc;
                (nc < cols && nr < rows && !cells[j]).then_some(j)
            };
            let sides = [open(1, 0), open(-1, 0), open(0, 1), open(0, -1)];
            for (k, (dc, dr)) in NEIGHBOURS.into_iter().enumerate() {
                let (j, step) = if k < 4 {
                    (sides[k], self.mpp)
                } else {
                    // No corner cutting: a diagonal move needs both sides free.
                    // sides: +c, −c, +r, −r.
                    let side_c = sides[usize::from(dc < 0)];
                    let side_r = sides[2 + usize::from(dr < 0)];
                    let j = side_c.and(side_r).and_then(|_| open(dc, dr));
                    (j, diagonal)
                };
                let Some(j) = j else { continue };
                let nd = d + step;
                if nd < wave.dist[j] {
                    wave.dist[j] = nd;
                    #[expect(clippy::cast_possible_truncation, reason = "cell indices fit u32")]
                    wave.heap.push(nd, j as u32);
                }
            }
        }
    }

    /// One step's planning: a new wavefront when none runs and the world
    /// changed, or the leader has moved far enough from the field's source
    /// while the field is `needed` (some robot does not see the leader, so
    /// the field is read: asked only when the answer decides, since it
    /// casts a line per robot); then `budget` cells of it. While every
    /// robot sees the leader no robot reads the field, and it is not replanned.
    pub fn plan(&mut self, free: &InflatedGrid, leader: DVec2, needed: impl FnOnce() -> bool) {
        let moved = math::length(leader - self.source) >= self.replan_m;
        if self.wave.is_none() && (self.stale || (moved && needed())) {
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
        // Saturating: a body far off the grid reads ∞ there, not an overflow.
        let row_of = |y: i64| (i64::from(self.rows) - 1).saturating_sub(y);
        let v = |dc: i64, dy: i64| self.at(c0.saturating_add(dc), row_of(y0.saturating_add(dy)));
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
                if let Some(i) = self.index(col.saturating_add(dc), row.saturating_add(dr)) {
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
    use crate::world::grid::ObstacleGrid;

    /// A 20 × 10 m room with a wall at x = 10 m from the floor up to 8 m.
    fn room() -> InflatedGrid {
        let mut g = ObstacleGrid::new(200, 100, 0.1);
        for row in 20..100 {
            g.set(100, row, true);
        }
        InflatedGrid::new(&g, 0.25).expect("a small radius")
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
        let free = InflatedGrid::new(&g, 0.25).expect("a small radius");
        let leader = DVec2::new(10.4, 2.0);
        assert!(
            free.grid.is_obstacle_at(leader),
            "the premise: the leader's cell is blocked"
        );
        let nav = Navigator::new(&free, leader, usize::MAX, 0.5);
        // Every free cell within two radii (five cells) is a seed at its straight distance.
        let (col, row) = free.grid.pixel_at(leader);
        let mut seeds = 0;
        for r in row - 5..=row + 5 {
            for c in col - 5..=col + 5 {
                if !free.grid.is_obstacle(c, r) {
                    let centre = free.grid.pixel_center(
                        u32::try_from(c).expect("inside"),
                        u32::try_from(r).expect("inside"),
                    );
                    let (got, want) = (nav.at(c, r), (centre - leader).length());
                    assert!(
                        (got - want).abs() < 1e-12,
                        "cell ({c}, {r}): {got} vs {want}"
                    );
                    seeds += 1;
                }
            }
        }
        assert_eq!(seeds, 4 * 11, "the free columns right of the margin");
        // And nothing else is seeded: a new wavefront's heap holds exactly those.
        let mut fresh = nav.clone();
        fresh.start(&free, leader);
        let heap = fresh.wave.as_ref().map(|w| w.heap.len());
        assert_eq!(heap, Some(4 * 11));
        // Two radii of 0.12 m round up to three cells: the wall grown by
        // 0.12 m blocks columns 99…103, so from a leader in column 103 three
        // free columns of seven rows.
        let thin = InflatedGrid::new(&g, 0.12).expect("a small radius");
        let by_thin = DVec2::new(10.35, 2.0);
        assert!(thin.grid.is_obstacle_at(by_thin) && !thin.grid.is_obstacle(104, 79));
        fresh.start(&thin, by_thin);
        let heap = fresh.wave.as_ref().map(|w| w.heap.len());
        assert_eq!(heap, Some(3 * 7));
        // Across the wall, 0.6 m from the leader, the field goes round the end.
        let (c, r) = free.grid.pixel_at(DVec2::new(9.8, 2.0));
        assert!(nav.at(c, r) > 12.0, "{} across the wall", nav.at(c, r));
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

    /// In the outer half of the grid's last column and row the four cell
    /// centres around a point are not all inside: the pull falls back to the
    /// lowest cell around, never to a cell of another row.
    #[test]
    fn at_the_grid_edge_the_pull_uses_only_cells_inside() {
        let free = room();
        let leader = DVec2::new(15.0, 2.0);
        let nav = Navigator::new(&free, leader, usize::MAX, 0.5);
        assert!(nav.index(200, 0).is_none() && nav.index(0, 100).is_none());
        assert!(nav.index(-1, 5).is_none() && nav.index(5, -1).is_none());
        assert_eq!(nav.index(199, 99), Some(199 + 99 * 200));
        // Behind the wall from the leader, at the left edge and at the corners.
        for q in [
            DVec2::new(0.03, 5.0),
            DVec2::new(0.03, 0.03),
            DVec2::new(0.03, 9.97),
        ] {
            assert!(!free.sees(q, leader));
            let p = nav.pull(&free, q, leader).expect("reachable");
            assert!(p.towards.x >= 0.0 && p.distance.is_finite(), "{q}: {p:?}");
        }
        // And beyond the wall at the right edge, where the leader is in sight
        // only round the wall's end.
        let low = Navigator::new(&free, DVec2::new(5.0, 1.0), usize::MAX, 0.5);
        for q in [
            DVec2::new(19.97, 0.03),
            DVec2::new(19.97, 5.0),
            DVec2::new(19.97, 9.97),
        ] {
            assert!(!free.sees(q, DVec2::new(5.0, 1.0)));
            let p = low.pull(&free, q, DVec2::new(5.0, 1.0)).expect("reachable");
            assert!(p.towards.x <= 0.0 && p.distance > 10.0, "{q}: {p:?}");
        }
    }

    /// On a grid of quarter metres (every coordinate below exact): a leader
    /// inside a wall's margin, and a body at the very centre of the seed
    /// cell nearest it, its neighbour towards the wall blocked. The lowest
    /// cell around is its own, no way to go along the field: it heads
    /// straight for the leader.
    #[test]
    fn at_the_centre_of_the_lowest_cell_the_pull_heads_straight_for_the_leader() {
        let mut g = ObstacleGrid::new(80, 40, 0.25);
        for row in 4..40 {
            g.set(40, row, true); // x = 10…10.5 m, up to 9 m
            g.set(41, row, true);
        }
        let free = InflatedGrid::new(&g, 0.25).expect("a small radius");
        assert!(free.grid.is_obstacle(39, 19) && !free.grid.is_obstacle(38, 19));
        let leader = DVec2::new(9.8, 5.1);
        assert!(free.grid.is_obstacle_at(leader), "inside the margin");
        let nav = Navigator::new(&free, leader, usize::MAX, 0.5);
        let q = free.grid.pixel_center(38, 19);
        assert_eq!(q, DVec2::new(9.625, 5.125));
        assert!(!free.sees(q, leader));
        let p = nav.pull(&free, q, leader).expect("the seed's own cell");
        let to = leader - q;
        assert!((p.towards - to / to.length()).length() < 1e-12, "{p:?}");
        assert!((p.distance - to.length()).abs() < 1e-12, "{p:?}");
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
        nav.plan(&free, DVec2::new(15.2, 2.0), || true);
        assert!(!nav.computing(), "0.2 m is below the replanning distance");
        let moved = DVec2::new(16.0, 5.0);
        nav.plan(&free, moved, || true);
        assert!(nav.computing());
        let mut steps = 1u64;
        while nav.computing() {
            nav.plan(&free, moved, || true);
            steps += 1;
        }
        assert_eq!(nav.source(), moved);
        // About the free cells over the budget, one slice per step.
        assert!(
            steps >= full / 5000 && steps <= full / 5000 + 2,
            "{steps} steps for {full} cells"
        );
    }

    /// A leader that moves while no robot needs the field gets no new one;
    /// once one does, a wavefront starts at once. A changed world starts
    /// one either way.
    #[test]
    fn a_field_nobody_reads_is_not_replanned() {
        let free = room();
        let mut nav = Navigator::new(&free, DVec2::new(15.0, 2.0), 5000, 0.5);
        let moved = DVec2::new(16.0, 5.0);
        nav.plan(&free, moved, || false);
        assert!(!nav.computing(), "every robot sees the leader");
        assert_eq!(nav.source(), DVec2::new(15.0, 2.0));
        nav.plan(&free, moved, || true);
        assert!(nav.computing(), "a robot reads the field");
        while nav.computing() {
            nav.plan(&free, moved, || false);
        }
        assert_eq!(
            nav.source(),
            moved,
            "a wavefront once begun runs to its end"
        );
        nav.world_changed();
        nav.plan(&free, moved, || false);
        assert!(nav.computing(), "the world changed under the field");
    }

    /// The shortest 8-connected path lengths from `seed` (its own value
    /// given), found the slow way — relaxing every cell until nothing
    /// changes — with the field's rules: orthogonal steps of one cell,
    /// diagonal steps of √2 cells, and no diagonal past a blocked side.
    fn relaxed(g: &ObstacleGrid, seed: (i64, i64), seed_value: f64) -> Vec<f64> {
        let (w, h) = (i64::from(g.width()), i64::from(g.height()));
        let s = g.meters_per_pixel();
        let at = |c: i64, r: i64| usize::try_from(r * w + c).expect("inside");
        let mut d = alloc::vec![f64::INFINITY; at(w - 1, h - 1) + 1];
        d[at(seed.0, seed.1)] = seed_value;
        loop {
            let mut changed = false;
            for r in 0..h {
                for c in 0..w {
                    if g.is_obstacle(c, r) {
                        continue;
                    }
                    for (dc, dr) in NEIGHBOURS {
                        let (dc, dr) = (dc as i64, dr as i64);
                        let (pc, pr) = (c + dc, r + dr);
                        let blocked_side =
                            dc != 0 && dr != 0 && (g.is_obstacle(pc, r) || g.is_obstacle(c, pr));
                        if g.is_obstacle(pc, pr) || blocked_side {
                            continue;
                        }
                        let step = if dc != 0 && dr != 0 {
                            s * core::f64::consts::SQRT_2
                        } else {
                            s
                        };
                        let via = d[at(pc, pr)] + step;
                        if via < d[at(c, r)] - 1e-12 {
                            d[at(c, r)] = via;
                            changed = true;
                        }
                    }
                }
            }
            if !changed {
                return d;
            }
        }
    }

    /// A 24 × 18 grid of half-metre cells, a quarter of them blocked by a
    /// fixed pseudo-random pattern, with a closed pocket of diagonal walls
    /// (reachable only by cutting corners) and free cells on every edge.
    fn scattered() -> ObstacleGrid {
        let mut g = ObstacleGrid::new(24, 18, 0.5);
        let mut x = 12_345_u32;
        for row in 1..17 {
            for col in 1..23 {
                x = x.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                if (x >> 16) % 4 == 0 {
                    g.set(col, row, true);
                }
            }
        }
        // The pocket: cells (19, 3) and (20, 4)'s surroundings, closed by
        // cells that touch one another only at corners.
        for (col, row) in [(19, 2), (20, 3), (21, 4), (20, 5), (19, 4), (18, 3)] {
            g.set(col, row, true);
        }
        g.set(19, 3, false);
        g.set(20, 4, false);
        g
    }

    #[test]
    fn the_field_is_the_shortest_path_without_cutting_corners() {
        let mut g = scattered();
        let (col, row) = (3_u32, 14_u32);
        g.set(col, row, false);
        let free = InflatedGrid::new(&g, 0.0).expect("a small radius");
        assert_eq!(free.grid, g, "the premise: a zero radius grows nothing");
        let leader = g.pixel_center(col, row) + DVec2::new(0.07, -0.11);
        let nav = Navigator::new(&free, leader, usize::MAX, 0.5);
        let want = relaxed(
            &g,
            (col.into(), row.into()),
            DVec2::new(0.07, -0.11).length(),
        );
        let mut reachable = 0;
        for (i, (&got, &want)) in nav.dist.iter().zip(&want).enumerate() {
            if want.is_finite() {
                reachable += 1;
                assert!((got - want).abs() < 1e-9, "cell {i}: {got} vs {want}");
            } else {
                assert!(got.is_infinite(), "cell {i} is unreachable, not {got}");
            }
        }
        // The premises: the pocket is closed to all but corner cutting, the
        // edges are reached, and every reachable cell is settled once.
        assert!(nav.dist[3 * 24 + 19].is_infinite() && nav.dist[4 * 24 + 20].is_infinite());
        assert!(nav.dist[0].is_finite() && nav.dist[17 * 24 + 23].is_finite());
        assert_eq!(nav.settled, reachable);
        assert!(reachable > 200, "{reachable}");
    }

    #[test]
    fn a_wavefront_settles_exactly_its_budget_each_step_and_starts_when_the_world_changes() {
        let free = room();
        let leader = DVec2::new(15.0, 2.0);
        let mut nav = Navigator::new(&free, leader, 700, 0.5);
        let full = nav.settled;
        nav.plan(&free, leader, || true);
        assert!(!nav.computing(), "nothing moved, nothing changed");
        nav.world_changed();
        nav.plan(&free, leader, || true);
        assert!(nav.computing(), "a changed world starts a wavefront");
        assert_eq!(nav.settled, full + 700);
        let same = nav.clone();
        assert_eq!(nav, same);
        nav.plan(&free, leader, || true);
        assert_eq!(nav.settled, full + 1400);
        assert_ne!(nav, same, "a wavefront that went on is another state");
        while nav.computing() {
            nav.plan(&free, leader, || true);
        }
        assert_eq!(
            nav.settled,
            2 * full,
            "the same field again, each cell once"
        );
    }

    #[test]
    fn wavefronts_are_equal_only_when_their_source_field_and_heap_are() {
        let free = room();
        let mut a = Navigator::new(&free, DVec2::new(15.0, 2.0), 50, 0.5);
        a.plan(&free, DVec2::new(16.0, 2.0), || true);
        let b = a.clone();
        assert_eq!(a.wave, b.wave);
        let mut other_source = b.clone();
        other_source.wave.as_mut().expect("running").source.x += 1.0;
        assert_ne!(a.wave, other_source.wave);
        let mut other_dist = b.clone();
        other_dist.wave.as_mut().expect("running").dist[0] = 1.0;
        assert_ne!(a.wave, other_dist.wave);
        let mut other_heap = b.clone();
        other_heap.wave.as_mut().expect("running").heap.push(0.0, 0);
        assert_ne!(a.wave, other_heap.wave);
    }

    #[test]
    fn behind_a_wall_the_pull_interpolates_the_field_between_cell_centres() {
        let free = room();
        let leader = DVec2::new(15.0, 2.0);
        let nav = Navigator::new(&free, leader, usize::MAX, 0.5);
        // A leader 0.3 m on from the field's source: the same field, plus 0.3 m.
        let moved = leader + DVec2::new(0.0, 0.3);
        let distance = |q: DVec2| nav.pull(&free, q, moved).expect("reachable").distance;
        for (col, row) in [(40_u32, 70_u32), (41, 70), (40, 71), (55, 60), (90, 30)] {
            let q = free.grid.pixel_center(col, row);
            assert!(!free.sees(q, moved), "the premise: {q} is behind the wall");
            let want = nav.at(col.into(), row.into()) + 0.3;
            assert!(
                (distance(q) - want).abs() < 1e-9,
                "{q}: {} vs {want}",
                distance(q)
            );
        }
        let s = free.grid.meters_per_pixel();
        let h = 1e-6;
        for k in 0..400_u32 {
            let q = DVec2::new(4.0, 3.0) + f64::from(k) * DVec2::new(0.0051, 0.0037);
            let p = nav.pull(&free, q, moved).expect("reachable");
            // Continuous across cell boundaries (a distance barely steeper than 1).
            let on = q + DVec2::new(0.0051, 0.0037);
            assert!(
                (distance(on) - p.distance).abs() <= 1.5 * DVec2::new(0.0051, 0.0037).length(),
                "a jump between {q} and {on}"
            );
            // Within a cell, `towards` is the steepest descent of `distance`.
            let frac = |v: f64| v / s - 0.5 - (v / s - 0.5).floor();
            if [frac(q.x), frac(q.y)]
                .iter()
                .any(|&f| !(1e-3..=1.0 - 1e-3).contains(&f))
            {
                continue;
            }
            let grad = DVec2::new(
                distance(q + DVec2::X * h) - distance(q - DVec2::X * h),
                distance(q + DVec2::Y * h) - distance(q - DVec2::Y * h),
            ) / (2.0 * h);
            let descent = -grad / grad.length();
            assert!(
                p.towards.dot(descent) > 0.9999,
                "{q}: {} vs {descent}",
                p.towards
            );
            assert!((p.towards.length() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn beside_a_blocked_cell_the_pull_heads_for_the_lowest_cell_around() {
        let free = room();
        let leader = DVec2::new(15.0, 2.0);
        let nav = Navigator::new(&free, leader, usize::MAX, 0.5);
        let moved = leader + DVec2::new(0.0, 0.3);
        let g = &free.grid;
        // The first free column left of the wall's margin, 3 m up.
        let first_free = (0..100)
            .rev()
            .find(|&c| !g.is_obstacle(c, 70))
            .expect("free");
        let col = u32::try_from(first_free).expect("a column");
        for dx in [0.0, 0.02, 0.04] {
            let q = g.pixel_center(col, 70) + DVec2::new(dx, 0.01);
            assert!(!free.sees(q, moved));
            let p = nav.pull(&free, q, moved).expect("reachable");
            let (qc, qr) = g.pixel_at(q);
            let (value, best) = (-1..=1)
                .flat_map(|dr| (-1..=1).map(move |dc| (qc + dc, qr + dr)))
                .filter(|&(c, r)| !g.is_obstacle(c, r))
                .map(|(c, r)| {
                    let centre = g.pixel_center(
                        u32::try_from(c).expect("inside"),
                        u32::try_from(r).expect("inside"),
                    );
                    (nav.at(c, r), centre)
                })
                .fold(
                    (f64::INFINITY, DVec2::ZERO),
                    |a, b| if b.0 < a.0 { b } else { a },
                );
            assert!(value.is_finite());
            let want = value + (best - q).length() + 0.3;
            assert!(
                (p.distance - want).abs() < 1e-9,
                "{q}: {} vs {want}",
                p.distance
            );
            let dir = (best - q) / (best - q).length();
            assert!(
                (p.towards - dir).length() < 1e-12,
                "{q}: {} vs {dir}",
                p.towards
            );
            assert!(
                p.towards.y > 0.0,
                "up, towards the wall's end: {}",
                p.towards
            );
        }
    }

    #[test]
    fn in_sight_the_pull_is_straight_and_at_the_leader_there_is_none() {
        let free = room();
        let leader = DVec2::new(15.0, 2.0);
        let nav = Navigator::new(&free, leader, usize::MAX, 0.5);
        let q = DVec2::new(12.0, 6.0);
        let p = nav.pull(&free, q, leader).expect("in sight");
        assert_eq!(p.distance, 5.0);
        assert!(
            (p.towards - DVec2::new(0.6, -0.8)).length() < 1e-15,
            "{}",
            p.towards
        );
        assert_eq!(
            nav.pull(&free, leader, leader),
            None,
            "no way to go from the leader itself"
        );
    }

    /// A grid of `cols` × `rows` cells of `mpp` metres with column `wall`
    /// blocked top to bottom, and the field of a leader at `leader`, right of
    /// the wall: every cell left of it is unreachable (∞), for a test to fill
    /// by hand, and no point there sees the leader.
    fn walled(
        cols: u32,
        rows: u32,
        mpp: f64,
        wall: u32,
        leader: DVec2,
    ) -> (InflatedGrid, Navigator) {
        let mut g = ObstacleGrid::new(cols, rows, mpp);
        for row in 0..rows {
            g.set(wall, row, true);
        }
        let free = InflatedGrid::new(&g, 0.0).expect("a zero radius");
        let nav = Navigator::new(&free, leader, usize::MAX, 0.5);
        for row in 0..rows {
            for col in 0..wall {
                assert!(
                    nav.at(col.into(), row.into()).is_infinite(),
                    "the premise: ({col}, {row}) is cut off"
                );
            }
        }
        (free, nav)
    }

    /// The 6 × 3 grid of metre cells below, the wall in column 3 and the
    /// leader at (5, 1.5) m, with the body at the centre (1.5, 1.5) m of cell
    /// (1, 1), so that the bilinear patch is exactly its own cell (v00), the
    /// one right (v10), the one above (v01, row 0) and the one above right
    /// (v11), each weighted 1 or 0. `values` sets cells (col, row) by hand.
    fn by_hand(values: &[((i64, i64), f64)]) -> (InflatedGrid, Navigator, DVec2, DVec2) {
        let leader = DVec2::new(5.0, 1.5);
        let (free, mut nav) = walled(6, 3, 1.0, 3, leader);
        for &((col, row), v) in values {
            let i = nav.index(col, row).expect("inside");
            nav.dist[i] = v;
        }
        let q = DVec2::new(1.5, 1.5);
        assert!(
            !free.sees(q, leader),
            "the premise: the wall hides the leader"
        );
        (free, nav, q, leader)
    }

    /// A gradient exactly 1e-9 long is too flat to follow: the pull falls
    /// back to the lowest cell around (below, at 0) rather than going the
    /// gradient's way (−x) at the patch's own value.
    #[test]
    fn a_gradient_of_exactly_the_threshold_falls_back_to_the_lowest_cell() {
        // Columns 1 and 2 differ by exactly 1e-9 (doubling and the
        // difference are exact), rows 0 and 1 not at all: the gradient is
        // (1e-9, 0) per metre, its length sqrt((1e-9)²) = 1e-9 exactly.
        let eps = 1e-9;
        let (free, nav, q, leader) = by_hand(&[
            ((1, 1), eps),
            ((2, 1), 2.0 * eps),
            ((1, 0), eps),
            ((2, 0), 2.0 * eps),
            ((1, 2), 0.0),
        ]);
        assert_eq!(math::length(DVec2::new(2.0 * eps - eps, 0.0)), 1e-9);
        let p = nav.pull(&free, q, leader).expect("reachable");
        // To the centre (1.5, 0.5) of the cell below: 1 m straight down.
        assert_eq!(p.towards, DVec2::new(0.0, -1.0), "{p:?}");
        assert_eq!(p.distance, 1.0, "{p:?}");
    }

    /// A patch whose four values are equal has a zero gradient, no direction
    /// at all: the pull falls back to the lowest cell around (below, at 0.5)
    /// and never divides by the zero length (a NaN direction).
    #[test]
    fn a_flat_patch_falls_back_to_the_lowest_cell_not_a_nan_direction() {
        let (free, nav, q, leader) = by_hand(&[
            ((1, 1), 1.0),
            ((2, 1), 1.0),
            ((1, 0), 1.0),
            ((2, 0), 1.0),
            ((1, 2), 0.5),
        ]);
        let p = nav.pull(&free, q, leader).expect("reachable");
        // 0.5 at the cell below plus the metre to its centre.
        assert_eq!(p.towards, DVec2::new(0.0, -1.0), "{p:?}");
        assert_eq!(p.distance, 1.5, "{p:?}");
    }

    /// Of two equally low cells around, the fallback takes the first in its
    /// scan (rows top to bottom, each left to right): of left and right the
    /// left one. The cell above right is unreachable, so the patch is not
    /// whole and the fallback decides.
    #[test]
    fn of_two_equally_low_cells_in_a_row_the_fallback_takes_the_left_one() {
        let (free, nav, q, leader) = by_hand(&[((1, 1), 2.0), ((0, 1), 1.0), ((2, 1), 1.0)]);
        let p = nav.pull(&free, q, leader).expect("reachable");
        // To the centre (0.5, 1.5) of the left cell: 1 m, plus its value 1.
        assert_eq!(p.towards, DVec2::new(-1.0, 0.0), "{p:?}");
        assert_eq!(p.distance, 2.0, "{p:?}");
    }

    /// As above across rows: of the cells above and below, equally low, the
    /// one above (the scan's first row). The cell right is unreachable, so
    /// the patch is not whole.
    #[test]
    fn of_two_equally_low_cells_in_a_column_the_fallback_takes_the_upper_one() {
        let (free, nav, q, leader) = by_hand(&[((1, 1), 2.0), ((1, 0), 1.0), ((1, 2), 1.0)]);
        let p = nav.pull(&free, q, leader).expect("reachable");
        // To the centre (1.5, 2.5) of the cell above: 1 m, plus its value 1.
        assert_eq!(p.towards, DVec2::new(0.0, 1.0), "{p:?}");
        assert_eq!(p.distance, 2.0, "{p:?}");
    }

    /// A body exactly 1e-9 m from the centre of the lowest cell is "at" it:
    /// it heads straight for the leader, not along its 1e-9 m offset. On a
    /// grid of 2 nm cells the offset is exact: the bottom-left cell's
    /// centre is (1e-9, 1e-9) m (halving is exact) and the body sits at
    /// (0, 1e-9) m, on that cell's left edge.
    #[test]
    fn exactly_the_threshold_from_the_lowest_cell_the_pull_heads_for_the_leader() {
        let s = 2e-9;
        // The centre of cell (6, 1) of eight rows: (6.5 s, 6.5 s) = (13, 13) nm.
        let leader = DVec2::new(13e-9, 13e-9);
        let (free, mut nav) = walled(8, 8, s, 2, leader);
        let own = nav.index(0, 7).expect("inside");
        nav.dist[own] = 5e-8;
        assert_eq!(nav.centre(own), DVec2::new(1e-9, 1e-9));
        let q = DVec2::new(0.0, 1e-9);
        assert!(
            !free.sees(q, leader),
            "the premise: the wall hides the leader"
        );
        assert_eq!(math::length(nav.centre(own) - q), 1e-9);
        let p = nav.pull(&free, q, leader).expect("its own cell");
        // The leader is (13, 12) nm away: along (13, 12) / √313, not +x.
        let want = DVec2::new(13.0, 12.0) / 313.0_f64.sqrt();
        assert!((p.towards - want).length() < 1e-9, "{p:?}");
        assert!((p.distance - (5e-8 + 1e-9)).abs() < 1e-20, "{p:?}");
    }
}
