//! A uniform grid of square cells over a set of points, rebuilt from scratch
//! by a counting sort (count per cell, prefix sums, scatter): O(N) time and
//! memory, no allocation once sized. Points of one cell are contiguous in
//! [`CellList::order`], so a cell's points are one span of a sorted array.
//! The pair kernel's neighbour search and the harness' pairwise metrics both
//! use it.

use alloc::vec::Vec;

use crate::base::blocks::{fold_blocks, for_blocks};

/// Points sorted by cell.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellList {
    cell: f32,
    min: [f32; 2],
    cols: usize,
    rows: usize,
    /// Per cell: first position in `order`; one more entry closes the last cell.
    start: Vec<u32>,
    /// Sorted position → point index.
    order: Vec<u32>,
    /// Sorted position → its cell.
    sorted_cell: Vec<u32>,
    /// Point index → its cell while sorting, then its sorted position.
    rank: Vec<u32>,
    /// Per cell: the next free position while scattering (scratch of the sort).
    next: Vec<u32>,
}

/// A coordinate as the grid sorts it: a value that is not finite at 0.
fn finite(v: f32) -> f32 {
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

/// The cell of (`x`, `y`) in the grid (minimum corner, cell side, columns, rows).
#[expect(
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss,
    reason = "non-negative, clamped to the grid"
)]
fn cell_at((min, cell, cols, rows): ([f32; 2], f32, usize, usize), x: f32, y: f32) -> usize {
    let col = (((x - min[0]) / cell) as usize).min(cols - 1);
    let row = (((y - min[1]) / cell) as usize).min(rows - 1);
    row * cols + col
}

/// The forward half of a cell's neighbourhood: with the cell itself, every
/// pair of neighbouring cells is visited exactly once.
const FORWARD: [(isize, isize); 4] = [(1, -1), (1, 0), (1, 1), (0, 1)];

impl CellList {
    /// Sorts the points (`x[i]`, `y[i]`) into cells of at least `cell` metres.
    /// The cell grows when the points spread so far that there would be more
    /// than four cells per point, so memory stays O(N) whatever the spread.
    ///
    /// # Panics
    /// When `x` and `y` differ in length or hold more than `u32::MAX` points.
    pub fn rebuild(&mut self, x: &[f32], y: &[f32], cell: f32) {
        self.rebuild_on(x, y, cell, false);
    }

    /// [`Self::rebuild`], with the bounds and each point's cell found on
    /// every core of rayon's pool when `parallel` (the `parallel` feature):
    /// the same grid either way.
    ///
    /// # Panics
    /// As [`Self::rebuild`].
    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        clippy::cast_precision_loss,
        reason = "cell indices are bounded by the cell count, itself O(N)"
    )]
    pub fn rebuild_on(&mut self, x: &[f32], y: &[f32], cell: f32, parallel: bool) {
        assert_eq!(x.len(), y.len(), "one y per x");
        let n = x.len();
        assert!(u32::try_from(n).is_ok(), "at most u32::MAX points");
        let bounds = |_, (x, y): (&[f32], &[f32])| {
            let (mut lo, mut hi) = ([f32::MAX; 2], [f32::MIN; 2]);
            for i in 0..x.len() {
                let p = [finite(x[i]), finite(y[i])];
                for a in 0..2 {
                    lo[a] = if p[a] < lo[a] { p[a] } else { lo[a] };
                    hi[a] = if p[a] > hi[a] { p[a] } else { hi[a] };
                }
            }
            (lo, hi)
        };
        // Minima and maxima of finite values, by the loop's own comparisons:
        // the same in any order.
        let least = |a: f32, b: f32| if b < a { b } else { a };
        let most = |a: f32, b: f32| if b > a { b } else { a };
        let (mut lo, mut hi) = fold_blocks(parallel, (x, y), bounds, |a, b| {
            (
                [least(a.0[0], b.0[0]), least(a.0[1], b.0[1])],
                [most(a.1[0], b.1[0]), most(a.1[1], b.1[1])],
            )
        });
        if n == 0 {
            (lo, hi) = ([0.0; 2], [0.0; 2]);
        }
        let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
        let budget = (4 * n + 64) as f32;
        let spread = crate::base::math::sqrtf(w * h / budget);
        let cell = if cell.is_finite() && cell > 0.0 {
            cell
        } else {
            1.0
        };
        let cell = if spread > cell { spread } else { cell };
        // Also bound each side alone (points on a line).
        let cell = cell.max(w / budget).max(h / budget);
        self.cell = cell;
        self.min = lo;
        self.cols = (w / cell) as usize + 1;
        self.rows = (h / cell) as usize + 1;
        let cells = self.cols * self.rows;
        self.start.clear();
        self.start.resize(cells + 1, 0);
        self.rank.clear();
        self.rank.resize(n, 0);
        let grid = (self.min, self.cell, self.cols, self.rows);
        for_blocks(parallel, &mut self.rank[..], |first, rank| {
            for (k, r) in rank.iter_mut().enumerate() {
                let i = first + k;
                *r = cell_at(grid, finite(x[i]), finite(y[i])) as u32;
            }
            0
        });
        for &c in &self.rank {
            self.start[c as usize + 1] += 1;
        }
        for c in 0..cells {
            self.start[c + 1] += self.start[c];
        }
        self.order.clear();
        self.order.resize(n, 0);
        self.sorted_cell.clear();
        self.sorted_cell.resize(n, 0);
        // Scatter in point order, so each cell keeps its points in index order.
        self.next.clear();
        self.next.extend_from_slice(&self.start[..cells]);
        for i in 0..n {
            let c = self.rank[i] as usize;
            let at = self.next[c] as usize;
            self.order[at] = i as u32;
            self.sorted_cell[at] = c as u32;
            self.rank[i] = at as u32;
            self.next[c] += 1;
        }
    }

    /// Rows of cells in the grid.
    #[must_use]
    pub fn cell_rows(&self) -> usize {
        self.rows
    }

    /// The first sorted position of cell row `r`: cells are sorted row by
    /// row, so row `r`'s points are `row_start(r)..row_start(r + 1)`; past
    /// the last row, the point count.
    #[must_use]
    pub fn row_start(&self, r: usize) -> usize {
        match self.start.len() {
            0 => 0,
            len => self.start[r.saturating_mul(self.cols).min(len - 1)] as usize,
        }
    }

    /// The cell side in use, metres (at least the one asked for).
    #[must_use]
    pub fn cell_size(&self) -> f32 {
        self.cell
    }

    /// Sorted position → point index.
    #[must_use]
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Point index → sorted position: the inverse of [`Self::order`].
    #[must_use]
    pub fn rank(&self) -> &[u32] {
        &self.rank
    }

    /// Points sorted.
    #[must_use]
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// Whether no point was sorted.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// The spans of sorted positions that may pair with the point at sorted
    /// position `s` and come after it in the visit order: the rest of its own
    /// cell, then the four forward neighbour cells. Writes them to `out` and
    /// returns how many there are.
    #[expect(
        clippy::cast_possible_wrap,
        clippy::cast_sign_loss,
        reason = "cell coordinates are far below isize::MAX"
    )]
    #[inline]
    pub fn forward_spans(&self, s: usize, out: &mut [(usize, usize); 5]) -> usize {
        let c = self.sorted_cell[s] as usize;
        out[0] = (s + 1, self.start[c + 1] as usize);
        let mut count = 1;
        let (col, row) = ((c % self.cols) as isize, (c / self.cols) as isize);
        for (dc, dr) in FORWARD {
            let (nc, nr) = (col + dc, row + dr);
            if nc < 0 || nr < 0 || nc >= self.cols as isize || nr >= self.rows as isize {
                continue;
            }
            let k = nr as usize * self.cols + nc as usize;
            let (from, to) = (self.start[k] as usize, self.start[k + 1] as usize);
            if from < to {
                out[count] = (from, to);
                count += 1;
            }
        }
        count
    }

    /// How many pairs a pass over [`Self::forward_spans`] visits: each
    /// cell's pairs among its own points and with its four forward
    /// neighbours. O(cells), with no point touched.
    #[must_use]
    pub fn pairs_visited(&self) -> u64 {
        self.pairs_visited_on(false)
    }

    /// [`Self::pairs_visited`], counted on every core of rayon's pool when
    /// `parallel` (the `parallel` feature).
    #[must_use]
    pub fn pairs_visited_on(&self, parallel: bool) -> u64 {
        let cells = self.cols * self.rows;
        let counts = self.start.get(..cells).unwrap_or_default();
        for_blocks(parallel, counts, |first, block| {
            let count = |c: usize| u64::from(self.start[c + 1] - self.start[c]);
            let mut pairs = 0u64;
            for c in first..first + block.len() {
                let k = count(c);
                if k == 0 {
                    continue;
                }
                pairs = pairs.saturating_add(k * (k - 1) / 2);
                let (col, row) = (c % self.cols, c / self.cols);
                for (dc, dr) in FORWARD {
                    let (Some(nc), Some(nr)) =
                        (col.checked_add_signed(dc), row.checked_add_signed(dr))
                    else {
                        continue;
                    };
                    if nc < self.cols && nr < self.rows {
                        pairs = pairs.saturating_add(k * count(nr * self.cols + nc));
                    }
                }
            }
            pairs
        })
    }

    /// Calls `pair(i, j)` once for every pair of points (by point index) in
    /// the same or neighbouring cells: every pair closer than the cell size, and some farther.
    pub fn for_each_candidate_pair(&self, pair: &mut dyn FnMut(usize, usize)) {
        let mut spans = [(0, 0); 5];
        for s in 0..self.order.len() {
            let i = self.order[s] as usize;
            let count = self.forward_spans(s, &mut spans);
            for &(from, to) in &spans[..count] {
                for &j in &self.order[from..to] {
                    pair(i, j as usize);
                }
            }
        }
    }
}

/// Up to this many points the pair helpers below visit every pair.
pub const ALL_PAIRS_UP_TO: usize = 512;

/// The smallest distance between two of `points` (exact, in `f64`), calling
/// `close(i, j, d)` once for every pair closer than `within` — when `within`
/// is finite and positive; otherwise no pair is close (an infinite `within`
/// would ask for all N² pairs). Uses `list` beyond [`ALL_PAIRS_UP_TO`]
/// points: every pair closer than the cell is visited, and the cell grows
/// fourfold a pass until the closest pair is among them — one pass when it
/// is closer than the first cell. `Infinity` for fewer than two points, or when no two are
/// a finite distance apart.
pub fn closest_pairs(
    list: &mut CellList,
    points: &[glam::DVec2],
    within: f64,
    close: &mut dyn FnMut(usize, usize, f64),
) -> f64 {
    let reports = within.is_finite() && within > 0.0;
    let mut min = f64::INFINITY;
    if points.len() <= ALL_PAIRS_UP_TO {
        for a in 0..points.len() {
            for b in a + 1..points.len() {
                let d = crate::base::math::length(points[a] - points[b]);
                min = min.min(d);
                if reports && d < within {
                    close(a, b, d);
                }
            }
        }
        return min;
    }
    #[expect(
        clippy::cast_possible_truncation,
        reason = "cells sort in f32; distances are f64"
    )]
    let (xs, ys): (Vec<f32>, Vec<f32>) = points.iter().map(|p| (p.x as f32, p.y as f32)).unzip();
    let (lo, hi) = points.iter().fold(
        (glam::DVec2::INFINITY, glam::DVec2::NEG_INFINITY),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let diagonal = crate::base::math::length(hi - lo);
    let mut cell = if reports { within } else { 1.0 };
    // Close pairs are reported on the first pass only (its cell is at least `within`).
    let mut first = reports;
    loop {
        #[expect(clippy::cast_possible_truncation, reason = "cells sort in f32")]
        list.rebuild(&xs, &ys, cell as f32);
        let size = f64::from(list.cell_size());
        let mut found = f64::INFINITY;
        list.for_each_candidate_pair(&mut |a, b| {
            let d = crate::base::math::length(points[a] - points[b]);
            found = found.min(d);
            if first && d < within {
                close(a.min(b), a.max(b), d);
            }
        });
        // Allow for the f32 rounding of positions at cell borders. The other
        // two ends only guard termination: a cell as wide as the points'
        // spread has visited every pair, and points no two of which are a
        // finite distance apart never find one.
        if found < size * (1.0 - 1e-4) || size >= diagonal || !diagonal.is_finite() {
            return found;
        }
        first = false;
        cell = size * 4.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::rng::Rng;

    #[expect(clippy::cast_possible_truncation, reason = "test points in f32")]
    fn points(n: usize, seed: u64, spread: f64) -> (Vec<f32>, Vec<f32>) {
        let mut rng = Rng::new(seed);
        (0..n)
            .map(|_| {
                (
                    rng.uniform(0.0, spread) as f32,
                    rng.uniform(0.0, spread) as f32,
                )
            })
            .unzip()
    }

    /// Every pair closer than the cell is visited exactly once, whatever the spread.
    #[test]
    fn candidate_pairs_hold_every_close_pair_once() {
        for (n, spread, cell) in [
            (300, 20.0, 1.5),
            (500, 1000.0, 0.5),
            (50, 3.0, 10.0),
            (1, 1.0, 1.0),
        ] {
            let (x, y) = points(n, 7, spread);
            let mut list = CellList::default();
            list.rebuild(&x, &y, cell);
            let mut seen = alloc::collections::BTreeMap::new();
            list.for_each_candidate_pair(&mut |i, j| {
                *seen.entry((i.min(j), i.max(j))).or_insert(0) += 1;
            });
            assert!(seen.values().all(|&c| c == 1), "a pair visited twice");
            for i in 0..n {
                for j in i + 1..n {
                    let (dx, dy) = (x[i] - x[j], y[i] - y[j]);
                    let d = crate::base::math::sqrtf(dx * dx + dy * dy);
                    if d < list.cell_size() {
                        assert!(
                            seen.contains_key(&(i, j)),
                            "pair {i},{j} at {d} missed (cell {})",
                            list.cell_size()
                        );
                    }
                }
            }
        }
    }

    /// The count a pass will visit, read off the cells alone, is the number of
    /// candidate pairs it then visits — for spreads from one crowded cell to
    /// points far apart.
    /// A point's forward spans are the rest of its own cell, then the
    /// forward neighbours that hold a point, in the order right-below,
    /// right, right-above, above. Three points at (0, 0), (1.5, 0) and
    /// (2.5, 2.5) with 1 m cells make a 3 × 3 grid with points in cells 0,
    /// 1 and 8 (sorted in that order): the first point's own cell has
    /// nothing after it, (1, 1); of its forward neighbours only cell 1
    /// holds a point, (1, 2). The last point's forward cells lie off the
    /// grid. On a full 3 × 3 lattice (point i in cell i) the centre, 4,
    /// pairs with cells 2, 5, 8 and 7.
    #[test]
    fn forward_spans_are_the_forward_neighbour_cells_that_hold_points() {
        let mut list = CellList::default();
        list.rebuild(&[0.0, 1.5, 2.5], &[0.0, 0.0, 2.5], 1.0);
        assert_eq!((list.cols, list.rows, list.cell), (3, 3, 1.0));
        let mut out = [(0, 0); 5];
        assert_eq!(list.forward_spans(0, &mut out), 2);
        assert_eq!(out[..2], [(1, 1), (1, 2)]);
        assert_eq!(list.forward_spans(2, &mut out), 1);
        assert_eq!(out[0], (3, 3));
        let x = [0.0, 1.0, 2.0, 0.0, 1.0, 2.0, 0.0, 1.0, 2.0];
        let y = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0];
        list.rebuild(&x, &y, 1.0);
        assert_eq!((list.cols, list.rows), (3, 3));
        assert_eq!(list.forward_spans(4, &mut out), 5);
        assert_eq!(out, [(5, 5), (2, 3), (5, 6), (8, 9), (7, 8)]);
    }

    #[test]
    fn pairs_visited_counts_the_candidate_pairs_without_visiting_them() {
        for (n, spread, cell) in [
            (300, 20.0, 1.5),
            (500, 1000.0, 0.5),
            (200, 1.0, 10.0),
            (1, 1.0, 1.0),
            (0, 1.0, 1.0),
        ] {
            let (x, y) = points(n, 11, spread);
            let mut list = CellList::default();
            list.rebuild(&x, &y, cell);
            let mut visited = 0u64;
            list.for_each_candidate_pair(&mut |_, _| visited += 1);
            assert_eq!(list.pairs_visited(), visited, "{n} points over {spread} m");
        }
        // One crowded cell: every pair.
        let (x, y) = points(200, 3, 1.0);
        let mut list = CellList::default();
        list.rebuild(&x, &y, 10.0);
        assert_eq!(list.pairs_visited(), 200 * 199 / 2);
    }

    #[test]
    fn cells_stay_o_of_n_for_points_far_apart() {
        let (x, y) = (
            alloc::vec![0.0, 1.0e7, -1.0e7],
            alloc::vec![0.0, 1.0e7, 5.0],
        );
        let mut list = CellList::default();
        list.rebuild(&x, &y, 0.001);
        // At most (w/c + 1)(h/c + 1) ≤ 3·budget + 1 cells, the budget being 4N + 64.
        assert!(
            list.start.len() <= 3 * (4 * 3 + 64) + 2,
            "{} cells",
            list.start.len()
        );
        assert_eq!(list.len(), 3);
    }

    /// Brute force: the smallest distance and every pair closer than `within`.
    fn by_every_pair(
        pts: &[glam::DVec2],
        within: f64,
    ) -> (f64, alloc::collections::BTreeMap<(usize, usize), f64>) {
        let mut min = f64::INFINITY;
        let mut close = alloc::collections::BTreeMap::new();
        for a in 0..pts.len() {
            for b in a + 1..pts.len() {
                let d = (pts[a] - pts[b]).length();
                min = min.min(d);
                if within.is_finite() && d < within {
                    close.insert((a, b), d);
                }
            }
        }
        (min, close)
    }

    #[test]
    fn closest_pairs_agree_with_every_pair_below_and_above_the_all_pairs_size() {
        let mut rng = Rng::new(11);
        let mut scatter = |n: usize, spread: f64, flat: bool| -> Vec<glam::DVec2> {
            (0..n)
                .map(|_| {
                    let x = rng.uniform(-spread, spread);
                    let y = if flat { 2.0 } else { rng.uniform(0.0, spread) };
                    glam::DVec2::new(x, y)
                })
                .collect()
        };
        let cases = [
            (scatter(40, 10.0, false), 1.0),
            (scatter(ALL_PAIRS_UP_TO, 10.0, false), 1.0),
            (scatter(700, 30.0, false), 0.8),
            (scatter(700, 3000.0, false), 0.5), // the closest pair far beyond `within`
            (scatter(600, 50.0, false), f64::NAN),
            (scatter(600, 50.0, false), f64::INFINITY), // no pair is reported
            (scatter(100, 50.0, false), f64::INFINITY),
            (scatter(600, 40.0, true), 0.3), // on a line
            (scatter(1, 1.0, false), 1.0),
            (Vec::new(), 1.0),
        ];
        let mut list = CellList::default();
        for (pts, within) in cases {
            let (want_min, want_close) = by_every_pair(&pts, within);
            let mut got = alloc::collections::BTreeMap::new();
            let min = closest_pairs(&mut list, &pts, within, &mut |a, b, d| {
                assert!(a < b, "pairs come as (smaller, larger)");
                assert!(got.insert((a, b), d).is_none(), "({a}, {b}) twice");
            });
            assert_eq!(min, want_min, "{} points, within {within}", pts.len());
            assert_eq!(got, want_close, "{} points, within {within}", pts.len());
        }
    }

    #[test]
    fn the_sort_keeps_each_cell_together_in_point_order() {
        let (mut x, mut y) = points(400, 5, 12.0);
        x[17] = f32::NAN; // unplaceable points go to the origin's cell
        y[30] = f32::INFINITY;
        let mut list = CellList::default();
        list.rebuild(&x, &y, 1.25);
        assert_eq!(
            list.cell_size(),
            1.25,
            "the cell asked for, the points being dense"
        );
        // The grid spans the points' bounding box (unplaceable points at the origin).
        let placed = |v: &[f32]| {
            v.iter()
                .map(|&v| if v.is_finite() { v } else { 0.0 })
                .collect::<Vec<_>>()
        };
        let (px, py) = (placed(&x), placed(&y));
        let bounds = |v: &[f32]| {
            v.iter()
                .fold((f32::MAX, f32::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)))
        };
        let ((x0, x1), (y0, y1)) = (bounds(&px), bounds(&py));
        assert_eq!(list.min, [x0, y0]);
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "a few cells"
        )]
        let (cols, rows) = (
            ((x1 - x0) / 1.25) as usize + 1,
            ((y1 - y0) / 1.25) as usize + 1,
        );
        assert_eq!((list.cols, list.rows), (cols, rows));
        // A grid, not one cell: far fewer candidate pairs than all of them.
        let mut candidates = 0;
        list.for_each_candidate_pair(&mut |_, _| candidates += 1);
        assert!(
            candidates < 400 * 399 / 2 / 4,
            "{candidates} candidate pairs"
        );
        assert_eq!((list.len(), list.is_empty()), (400, false));
        let mut seen = alloc::vec![false; 400];
        let order = list.order();
        for s in 0..order.len() {
            let i = order[s] as usize;
            assert!(
                !core::mem::replace(&mut seen[i], true),
                "point {i} sorted twice"
            );
            let cell = list.sorted_cell[s] as usize;
            let fx = if x[i].is_finite() { x[i] } else { 0.0 };
            let fy = if y[i].is_finite() { y[i] } else { 0.0 };
            assert_eq!(
                cell,
                super::cell_at((list.min, list.cell, list.cols, list.rows), fx, fy),
                "point {i} in its own cell"
            );
            assert!(
                list.start[cell] as usize <= s && s < list.start[cell + 1] as usize,
                "point {i} inside its cell's span"
            );
            if s > 0 && list.sorted_cell[s - 1] as usize == cell {
                assert!(order[s - 1] < order[s], "a cell's points in index order");
            }
        }
        let mut empty = CellList::default();
        empty.rebuild(&[], &[], f32::NAN);
        assert!(empty.is_empty());
        assert_eq!(
            empty.cell_size(),
            1.0,
            "an unusable cell size falls back to 1 m"
        );
    }

    /// The cell side: the one asked for, or 1 m for an unusable one, grown
    /// to √(w h / (4 N + 64)) when the points spread so far that the grid
    /// would outgrow them; the grid spans their bounding box wherever it lies.
    #[test]
    fn the_cell_grows_with_the_spread_and_the_grid_follows_the_points() {
        let (x, y) = points(50, 9, 1000.0);
        let (x, y): (Vec<f32>, Vec<f32>) = (
            x.iter().map(|v| v + 5000.0).collect(),
            y.iter().map(|v| v - 3000.0).collect(),
        );
        let bounds = |v: &[f32]| {
            v.iter()
                .fold((f32::MAX, f32::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)))
        };
        let ((x0, x1), (y0, y1)) = (bounds(&x), bounds(&y));
        let mut list = CellList::default();
        list.rebuild(&x, &y, 1.0);
        let spread = crate::base::math::sqrtf((x1 - x0) * (y1 - y0) / (4.0 * 50.0 + 64.0));
        assert_eq!(list.cell_size(), spread);
        assert_eq!(list.min, [x0, y0]);
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "a few cells"
        )]
        let cols = ((x1 - x0) / spread) as usize + 1;
        assert_eq!(list.cols, cols);
        #[expect(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "a few cells"
        )]
        for (s, &i) in list.order().iter().enumerate() {
            let i = i as usize;
            let (c, r) = (
                ((x[i] - x0) / spread) as usize,
                ((y[i] - y0) / spread) as usize,
            );
            assert_eq!(list.sorted_cell[s] as usize, r * cols + c, "point {i}");
        }
        // Dense points keep the cell asked for; an unusable one is 1 m.
        let (x, y) = points(400, 3, 10.0);
        for (asked, used) in [(0.5, 0.5), (0.0, 1.0), (-2.0, 1.0), (f32::INFINITY, 1.0)] {
            list.rebuild(&x, &y, asked);
            assert_eq!(list.cell_size(), used, "asked {asked}");
        }
    }

    /// Points in f32 coordinates, as the cell list sorts them.
    #[expect(clippy::cast_possible_truncation, reason = "cells sort in f32")]
    fn to_f32(pts: &[glam::DVec2]) -> (Vec<f32>, Vec<f32>) {
        pts.iter().map(|p| (p.x as f32, p.y as f32)).unzip()
    }

    /// Points on a lattice of `spacing` from `origin`, `cols` to a row.
    fn lattice(n: usize, cols: usize, spacing: f64, origin: glam::DVec2) -> Vec<glam::DVec2> {
        #[expect(clippy::cast_precision_loss, reason = "small indices")]
        (0..n)
            .map(|k| origin + spacing * glam::DVec2::new((k % cols) as f64, (k / cols) as f64))
            .collect()
    }

    #[test]
    #[expect(clippy::cast_possible_truncation, reason = "cells sort in f32")]
    fn closest_pairs_on_lattices_exact_ties_and_sparse_points() {
        let mut list = CellList::default();
        // Exactly `within` apart is not closer (0.5 m steps are exact in f64),
        // on both paths.
        for (n, rows) in [(600, 24), (100, 4)] {
            let tied = lattice(n, 25, 0.5, glam::DVec2::new(3.0, 1.0));
            let mut close = 0;
            let min = closest_pairs(&mut list, &tied, 0.5, &mut |_, _, _| close += 1);
            assert_eq!((min, close), (0.5, 0), "{n} points");
            let mut close = 0;
            let min = closest_pairs(&mut list, &tied, 0.5 + 1e-9, &mut |_, _, _| close += 1);
            assert_eq!(min, 0.5);
            assert_eq!(
                close,
                24 * rows + 25 * (rows - 1),
                "every lattice neighbour"
            );
        }
        // 10 m apart from the origin: the first cells (about 4.7 m) hold no
        // pair, and the cell grows until it finds one.
        let sparse = lattice(600, 25, 10.0, glam::DVec2::ZERO);
        let (want, _) = by_every_pair(&sparse, 1.0);
        let min = closest_pairs(&mut list, &sparse, 1.0, &mut |a, b, d| {
            panic!("({a}, {b}) at {d} is not within 1 m");
        });
        assert_eq!((min, want), (10.0, 10.0));
        // It took one more pass, on a cell four times the first.
        let first = {
            let (xs, ys) = to_f32(&sparse);
            let mut probe = CellList::default();
            probe.rebuild(&xs, &ys, 1.0);
            f64::from(probe.cell_size())
        };
        assert!(first < 5.0, "the first cell holds no pair: {first}");
        assert_eq!(list.cell_size(), (4.0 * first) as f32);
        // The same lattice centred on the origin, where the corners' sum is
        // zero and only their difference is the spread to grow up to.
        let centred = lattice(600, 25, 10.0, glam::DVec2::new(-120.0, -115.0));
        assert_eq!(
            closest_pairs(&mut list, &centred, 1.0, &mut |_, _, _| {}),
            10.0
        );
    }

    /// A pair in neighbouring cells, and a closer one two cells apart that
    /// only the grown cell visits: the closer is the answer.
    #[test]
    fn closest_pairs_finds_a_closer_pair_the_first_cell_could_not_see() {
        // A 30 × 20 lattice of 10 m with a void over x ∈ [100, 200], y ∈ [60, 130].
        let mut pts: Vec<glam::DVec2> = lattice(600, 30, 10.0, glam::DVec2::ZERO)
            .into_iter()
            .filter(|p| !(100.0..=200.0).contains(&p.x) || !(60.0..=130.0).contains(&p.y))
            .collect();
        let n = pts.len();
        // The first cell depends on the box and the count only: four
        // placeholders in the void, moved within it below.
        pts.extend([glam::DVec2::new(150.0, 95.0); 4]);
        let mut list = CellList::default();
        let (xs, ys) = to_f32(&pts);
        list.rebuild(&xs, &ys, 1.0);
        let (c, x0) = (f64::from(list.cell_size()), f64::from(list.min[0]));
        let at = |col: f64, y: f64| glam::DVec2::new(x0 + col * c, y);
        // Pair A, c + 0.5 m apart in neighbouring columns 24 and 25; pair B,
        // 1.04 c apart in columns 32 and 34: closer, not neighbours. Then the
        // same within the end test's allowance of 10⁻⁴ c: A (1 + 8·10⁻⁵) c
        // apart, B (1 + 5·10⁻⁵) c, each end of B 2.5·10⁻⁵ c (some 8 f32
        // steps) past a column's border.
        for (a_past, b_from, b_to) in [
            (0.5 / c, 32.98, 34.02),
            (8e-5, 33.0 - 2.5e-5, 34.0 + 2.5e-5),
        ] {
            pts[n] = at(24.5, 80.0);
            pts[n + 1] = at(25.5 + a_past, 80.0);
            pts[n + 2] = at(b_from, 110.0);
            pts[n + 3] = at(b_to, 110.0);
            for p in &pts[n..] {
                assert!(p.x > 110.0 && p.x < 190.0, "{p} in the void (cell {c})");
            }
            let (want, _) = by_every_pair(&pts, 1.0);
            assert!(
                (want - (b_to - b_from) * c).abs() < 1e-9,
                "pair B is the closest: {want}"
            );
            let min = closest_pairs(&mut list, &pts, 1.0, &mut |_, _, _| {});
            assert_eq!(min, want);
        }
    }

    #[test]
    fn closest_pairs_takes_one_pass_when_the_closest_pair_is_within_the_first_cell() {
        let mut rng = Rng::new(4);
        let pts: Vec<glam::DVec2> = (0..800)
            .map(|_| glam::DVec2::new(rng.uniform(0.0, 40.0), rng.uniform(0.0, 40.0)))
            .collect();
        let mut list = CellList::default();
        let min = closest_pairs(&mut list, &pts, 1.0, &mut |_, _, _| {});
        assert!(min < 0.5, "the test needs a close pair: {min}");
        assert_eq!(
            list.cell_size(),
            1.0,
            "the list is left at the first cell: no second pass"
        );
    }

    #[test]
    fn closest_pairs_of_points_never_a_finite_distance_apart_is_infinite() {
        let mut list = CellList::default();
        for v in [f64::INFINITY, f64::NAN] {
            let pts = alloc::vec![glam::DVec2::splat(v); ALL_PAIRS_UP_TO + 1];
            let min = closest_pairs(&mut list, &pts, 1.0, &mut |a, b, d| {
                panic!("({a}, {b}) at {d}");
            });
            assert_eq!(min, f64::INFINITY, "points at {v}");
        }
    }
}
