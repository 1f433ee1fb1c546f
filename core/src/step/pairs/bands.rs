//! The neighbour grid's pass in bands of cell rows that run at once, with
//! the bits of the pass on one thread (the proof is in ARCHITECTURE.md,
//! "The parallel step").
//!
//! A row of the pass adds forces to robots of its own cell row and the rows
//! just above and below it, and the serial pass makes every robot's sum in
//! one fixed order: by writer, in sorted order. A band of at least two cell
//! rows `a..b` runs its rows in that order too. The robots of rows `a + 1 ..
//! b − 1` hear only from the band's own rows, so the band adds their forces
//! in place, in its own buffer. The robots of the two rows at each edge
//! between bands hear from both bands: there the band logs what it would
//! add, and once every band is done each edge replays the lower band's log,
//! then the upper band's — the serial order again, and so the serial bits.

use alloc::vec::Vec;
use core::ops::Range;

use super::kernel::{add_span, Chunks, Sink};
use super::lanes::Lanes;
use super::LANES;
use crate::world::cells::CellList;

/// One step of a band's forces on a robot by an edge, kept for later.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Op {
    /// Adds to the forces of sorted robots `at..at + LANES`.
    Add {
        at: usize,
        x: [f32; LANES],
        y: [f32; LANES],
    },
    /// Takes row `i`'s own sum off its force.
    End { i: usize, x: f32, y: f32 },
}

impl Default for Op {
    fn default() -> Self {
        Self::End {
            i: 0,
            x: 0.0,
            y: 0.0,
        }
    }
}

/// A band's log by one edge, sized before its rows run (every chunk that
/// will be logged counted from the cells), so the kernel's loop writes it
/// with no call to grow it: the loop keeps its lanes in registers.
#[derive(Clone, Debug, Default, PartialEq)]
struct Log {
    ops: Vec<Op>,
    len: usize,
}

impl Log {
    /// Room for exactly `ops` operations, none written.
    fn size(&mut self, ops: usize) {
        self.ops.clear();
        self.ops.resize(ops, Op::default());
        self.len = 0;
    }

    #[inline(always)]
    fn push(&mut self, op: Op) {
        self.ops[self.len] = op;
        self.len += 1;
    }

    /// The operations written, in order.
    fn ops(&self) -> &[Op] {
        &self.ops[..self.len]
    }
}

/// Where a band sends a span's forces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Route {
    /// Robots the band alone reaches: added in place.
    Own,
    /// Robots by the band's lower edge: logged.
    Top,
    /// Robots by the band's upper edge: logged.
    Bottom,
}

/// A band of cell rows, as sorted positions: the rows it runs, the robots
/// whose forces it alone makes, the robots by its two edges, and its logs.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Band {
    rows: Range<usize>,
    own: Range<usize>,
    top: Range<usize>,
    bottom: Range<usize>,
    /// The rows whose spans may reach an edge's robots: the first two and
    /// the last two cell rows (by an edge), as one or two runs.
    edge_rows: [Range<usize>; 2],
    fx: Vec<f32>,
    fy: Vec<f32>,
    top_log: Log,
    bottom_log: Log,
}

/// A band's outputs, borrowed while its rows run.
pub(crate) struct BandSink<'a> {
    own: usize,
    top: Range<usize>,
    bottom: Range<usize>,
    fx: &'a mut [f32],
    fy: &'a mut [f32],
    top_log: &'a mut Log,
    bottom_log: &'a mut Log,
}

impl Sink for BandSink<'_> {
    #[inline(always)]
    fn span<L: Lanes, C: Chunks<L>>(
        &mut self,
        t: L::Token,
        from: usize,
        to: usize,
        chunks: &mut C,
    ) {
        let log = match route(&self.top, &self.bottom, from) {
            Route::Own => {
                // A span of own robots ends by the own robots' end: its last
                // chunk reaches at most LANES − 1 into the buffer's padding.
                add_span(t, (self.fx, self.fy), self.own, from, to, chunks);
                return;
            }
            Route::Top => &mut *self.top_log,
            Route::Bottom => &mut *self.bottom_log,
        };
        let mut at = from;
        while at < to {
            let (fx, fy) = chunks.next(at);
            log.push(Op::Add {
                at,
                x: fx.to_array(),
                y: fy.to_array(),
            });
            at += 8;
        }
    }

    #[inline(always)]
    fn end_row(&mut self, i: usize, x: f32, y: f32) {
        match route(&self.top, &self.bottom, i) {
            Route::Own => {
                self.fx[i - self.own] -= x;
                self.fy[i - self.own] -= y;
            }
            Route::Top => self.top_log.push(Op::End { i, x, y }),
            Route::Bottom => self.bottom_log.push(Op::End { i, x, y }),
        }
    }
}

/// Where the span starting at sorted position `first` goes from a band
/// whose edges hold the robots `top` and `bottom`.
#[inline(always)]
fn route(top: &Range<usize>, bottom: &Range<usize>, first: usize) -> Route {
    if top.contains(&first) {
        Route::Top
    } else if bottom.contains(&first) {
        Route::Bottom
    } else {
        Route::Own
    }
}

impl Band {
    /// Sizes the logs for the operations the band's rows will log: each
    /// span's chunks (eight partners at a time) and each row's own sum,
    /// by the route the kernel will give them.
    fn size_logs(&mut self, cells: &CellList) {
        let (mut top, mut bottom) = (0, 0);
        let mut spans = [(0, 0); 5];
        let mut count = |route: Route, ops: usize| match route {
            Route::Own => {}
            Route::Top => top += ops,
            Route::Bottom => bottom += ops,
        };
        for i in self.edge_rows.clone().into_iter().flatten() {
            let made = cells.forward_spans(i, &mut spans);
            for &(from, to) in &spans[..made] {
                count(
                    route(&self.top, &self.bottom, from),
                    (to - from).div_ceil(LANES),
                );
            }
            count(route(&self.top, &self.bottom, i), 1);
        }
        self.top_log.size(top);
        self.bottom_log.size(bottom);
    }

    /// The band's outputs, to run its rows into.
    fn sink(&mut self) -> BandSink<'_> {
        BandSink {
            own: self.own.start,
            top: self.top.clone(),
            bottom: self.bottom.clone(),
            fx: &mut self.fx,
            fy: &mut self.fy,
            top_log: &mut self.top_log,
            bottom_log: &mut self.bottom_log,
        }
    }
}

/// The bands of one pass and the sums by their edges, kept between steps
/// so a step allocates nothing once sized.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bands {
    bands: Vec<Band>,
    /// Per edge between bands `k` and `k + 1`: the forces of its robots.
    edges: Vec<(Vec<f32>, Vec<f32>)>,
}

/// Below this many cell rows a pass stays whole: four rows make two bands.
pub const MIN_ROWS: usize = 4;

impl Bands {
    /// Splits the rows of `cells` into at most `wanted` bands of at least two
    /// cell rows each and about as many robots each.
    fn plan(&mut self, cells: &CellList, wanted: usize) {
        let rows = cells.cell_rows();
        let n = cells.len();
        let mut cuts = Vec::with_capacity(wanted.min(rows) + 1);
        cuts.push(0);
        if wanted >= 2 && rows >= MIN_ROWS {
            let mut first = 0;
            for row in 2..=rows - 2 {
                let made = cuts.len();
                if made >= wanted {
                    break;
                }
                // The robots before the made-th cut, were the bands even.
                let goal = n / wanted * made + n % wanted * made / wanted;
                if row - first >= 2 && cells.row_start(row) >= goal {
                    cuts.push(row);
                    first = row;
                }
            }
        }
        cuts.push(rows);
        let at = |r: usize| cells.row_start(r);
        let count = cuts.len() - 1;
        self.bands.resize_with(count, Band::default);
        for (k, band) in self.bands.iter_mut().enumerate() {
            let (a, b) = (cuts[k], cuts[k + 1]);
            band.rows = at(a)..at(b);
            band.top = if k == 0 { 0..0 } else { at(a - 1)..at(a + 1) };
            band.bottom = if k + 1 == count {
                n..n
            } else {
                at(b - 1)..at(b + 1)
            };
            band.own = band.top.end..band.bottom.start;
            // Rows a and a + 1 reach the lower edge's robots (rows a − 1 and
            // a), rows b − 2 and b − 1 the upper edge's (b − 1 and b).
            let first = if k == 0 {
                at(a)..at(a)
            } else {
                at(a)..at(a + 2)
            };
            let last = if k + 1 == count {
                at(b)..at(b)
            } else {
                at(b - 2)..at(b)
            };
            band.edge_rows = if first.end >= last.start {
                [first.start.min(last.start)..first.end.max(last.end), 0..0]
            } else {
                [first, last]
            };
        }
        self.edges.resize_with(count - 1, Default::default);
    }

    /// The bands planned, for tests.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.bands.len()
    }
}

/// Runs the grid pass over the robots sorted by `cells` in up to `wanted`
/// bands (on every core of rayon's pool when `parallel` and the `parallel`
/// feature is on) and writes every force to `out`; `run` runs a band's rows
/// on the chosen backend.
pub(crate) fn pass<R>(
    work: &mut Bands,
    cells: &CellList,
    wanted: usize,
    parallel: bool,
    out: (&mut [f32], &mut [f32]),
    run: &R,
) where
    R: Fn(Range<usize>, &mut BandSink<'_>) + Sync,
{
    work.plan(cells, wanted);
    let phase_one = |band: &mut Band| {
        for v in [&mut band.fx, &mut band.fy] {
            v.clear();
            v.resize(band.own.len() + LANES, 0.0);
        }
        band.size_logs(cells);
        let rows = band.rows.clone();
        run(rows, &mut band.sink());
    };
    let phase_two = |k: usize, edge: &mut (Vec<f32>, Vec<f32>), bands: &[Band]| {
        let (lower, upper) = (&bands[k], &bands[k + 1]);
        let region = lower.bottom.clone();
        for v in [&mut edge.0, &mut edge.1] {
            v.clear();
            v.resize(region.len(), 0.0);
        }
        replay(lower.bottom_log.ops(), &region, edge);
        replay(upper.top_log.ops(), &region, edge);
    };
    let Bands { bands, edges } = work;
    #[cfg(feature = "parallel")]
    if parallel {
        use rayon::prelude::*;
        bands.par_iter_mut().for_each(phase_one);
        let bands = &*bands;
        edges
            .par_iter_mut()
            .enumerate()
            .for_each(|(k, edge)| phase_two(k, edge, bands));
    }
    if !(parallel && cfg!(feature = "parallel")) {
        bands.iter_mut().for_each(phase_one);
        for (k, edge) in edges.iter_mut().enumerate() {
            phase_two(k, edge, bands);
        }
    }
    let (fx, fy) = out;
    for (k, band) in bands.iter().enumerate() {
        let own = band.own.clone();
        fx[own.clone()].copy_from_slice(&band.fx[..own.len()]);
        fy[own.clone()].copy_from_slice(&band.fy[..own.len()]);
        if let Some(edge) = edges.get(k) {
            fx[band.bottom.clone()].copy_from_slice(&edge.0);
            fy[band.bottom.clone()].copy_from_slice(&edge.1);
        }
    }
}

/// Applies a band's log to the forces of the robots of `region`. A lane
/// outside the region is one the chunk did not reach (+0, its span ends
/// before it), so leaving it out changes no bit: a sum that starts at +0 is
/// never −0, and adding +0 to it is exact.
fn replay(log: &[Op], region: &Range<usize>, edge: &mut (Vec<f32>, Vec<f32>)) {
    for op in log {
        match *op {
            Op::Add { at, x, y } => {
                for l in 0..LANES {
                    if region.contains(&(at + l)) {
                        edge.0[at + l - region.start] += x[l];
                        edge.1[at + l - region.start] += y[l];
                    }
                }
            }
            Op::End { i, x, y } => {
                edge.0[i - region.start] -= x;
                edge.1[i - region.start] -= y;
            }
        }
    }
}
