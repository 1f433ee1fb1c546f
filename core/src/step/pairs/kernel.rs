//! The all-pairs force kernel, generic over the lane backend: each unordered
//! pair is evaluated once, eight at a time, with no branch per pair.
//!
//! Row `i` takes its partners `j` — every `j > i` for the all-pairs pass, the
//! later robots of its own and four neighbouring cells for the neighbour grid
//! — eight at a time, in spans. Per lane it computes the
//! distance, the force magnitude over the distance f(q)/q of the potential
//! shape, the bump, the cutoff at d1, whether the two robots are in the same
//! pair set, and whether each end drops the link for lack of clearance — all
//! as masks. The force on `i` goes to eight partial sums (lane `k` takes the
//! k-th of every eight partners of a span), the force on `j` is added to
//! `j`'s slot at once.
//! Both orders are fixed by the indices alone, so the sums have the same bits
//! on every backend and every lane width. Where the forces go is the
//! [`Sink`]'s business: straight into the output arrays for a whole pass, or
//! a band's own buffer and logs when bands of rows run at once (`bands`).
#![expect(
    clippy::inline_always,
    reason = "lane operations must inline into the function compiled with the lanes' target feature, or each would be a call through a frame without it"
)]

use super::lanes::Lanes;
use super::{PairInput, PairOutput, PairParams, RowParams, Shape};

use crate::model::potential::SIN_TAYLOR;

/// f(q)/q for one potential shape, from q and 1/q.
pub(crate) trait ShapeFn {
    fn force_over_q<L: Lanes>(q: L, inv_q: L, c: &RowConsts<L>) -> L;
}

/// V_I1: f = ξ (q − d0).
pub(crate) struct Spring;
/// V_I2: f = ξ sign(q − d0).
pub(crate) struct Constant;
/// V_I3: f = ξ (q² − d0³/q).
pub(crate) struct Log;

impl ShapeFn for Spring {
    #[inline(always)]
    fn force_over_q<L: Lanes>(q: L, inv_q: L, c: &RowConsts<L>) -> L {
        c.xi.mul(q.sub(c.d0)).mul(inv_q)
    }
}

impl ShapeFn for Constant {
    #[inline(always)]
    fn force_over_q<L: Lanes>(q: L, inv_q: L, c: &RowConsts<L>) -> L {
        let signed = c.d0.lt(q).select(c.xi, q.lt(c.d0).select(c.neg_xi, c.zero));
        signed.mul(inv_q)
    }
}

impl ShapeFn for Log {
    #[inline(always)]
    fn force_over_q<L: Lanes>(q: L, inv_q: L, c: &RowConsts<L>) -> L {
        c.xi.mul(q.sub(c.d03.mul(inv_q.mul(inv_q))))
    }
}

/// A row's parameters, splatted.
pub(crate) struct RowConsts<L> {
    xi: L,
    neg_xi: L,
    d0: L,
    d03: L,
    d1: L,
    bump_a: L,
    bump_b: L,
    inv_ba: L,
    xi_max: L,
    zero: L,
    one: L,
    half: L,
    pi: L,
    sin: [L; 6],
}

impl<L: Lanes> RowConsts<L> {
    #[inline(always)]
    fn new(t: L::Token, p: &RowParams, xi_max: f32) -> Self {
        let s = |v: f32| L::splat(t, v);
        #[expect(
            clippy::cast_possible_truncation,
            reason = "the polynomial is evaluated in f32 lanes"
        )]
        let sin = SIN_TAYLOR.map(|c| s(c as f32));
        Self {
            xi: s(p.xi),
            neg_xi: s(-p.xi),
            d0: s(p.d0),
            d03: s(p.d0 * p.d0 * p.d0),
            d1: s(p.d1),
            bump_a: s(p.bump_a),
            bump_b: s(p.d1),
            inv_ba: s(p.inv_bump_width),
            xi_max: s(xi_max),
            zero: s(0.0),
            one: s(1.0),
            half: s(0.5),
            pi: s(core::f32::consts::PI),
            sin,
        }
    }

    /// β on lanes: ½ + ½ sin(π(t − ½)), t = (b − q)/(b − a) clamped to [0, 1];
    /// exactly 1 up to a (beyond b the cutoff mask removes the pair anyway).
    #[inline(always)]
    fn bump(&self, q: L) -> L {
        let t = self.bump_b.sub(q).mul(self.inv_ba);
        let t = t.lt(self.zero).select(self.zero, t);
        let t = self.one.lt(t).select(self.one, t);
        let s = self.pi.mul(t.sub(self.half));
        let s2 = s.mul(s);
        let p = self.sin;
        let acc = p[5]
            .mul(s2)
            .add(p[4])
            .mul(s2)
            .add(p[3])
            .mul(s2)
            .add(p[2])
            .mul(s2)
            .add(p[1])
            .mul(s2)
            .add(p[0]);
        let beta = self.half.add(self.half.mul(acc.mul(s)));
        q.le(self.bump_a).select(self.one, beta)
    }
}

/// Below this squared distance two robots are treated as [`super::MIN_DISTANCE`]
/// apart along +x from the higher index to the lower: a fixed, deterministic choice.
#[expect(clippy::cast_possible_truncation, reason = "the kernel works in f32")]
const MIN_DISTANCE: f32 = crate::model::potential::MIN_DISTANCE as f32;

/// Which spans of partners each row takes.
pub(crate) trait Partners {
    /// Writes the runs `from..to` of partners `j` of row `i` to `out`, in
    /// visit order, and returns how many there are.
    fn spans(&self, i: usize, n: usize, out: &mut [(usize, usize); 5]) -> usize;
}

/// Every robot after `i`: the all-pairs pass.
pub(crate) struct AllAfter;

impl Partners for AllAfter {
    #[inline(always)]
    fn spans(&self, i: usize, n: usize, out: &mut [(usize, usize); 5]) -> usize {
        out[0] = (i + 1, n);
        1
    }
}

/// Where a pass's forces go, in the order the pass makes them: each
/// span's chunks of forces on eight partners, and each row's own sum once
/// its partners are done.
pub(crate) trait Sink {
    /// Runs `chunks.next(at)` for `at` = `from`, `from + 8`, … below `to`
    /// and adds the forces it returns to partners `at..at + 8`. The sink
    /// runs the loop, so where a span's forces go is settled once, outside it.
    fn span<L: Lanes, C: Chunks<L>>(&mut self, t: L::Token, from: usize, to: usize, chunks: &mut C);
    /// Takes row `i`'s own sum off its force (the force on `i` is −f q̂).
    fn end_row(&mut self, i: usize, sx: f32, sy: f32);
}

/// A span's chunks, one after another. A trait with an always-inlined
/// method rather than a closure: a closure is a function of its own,
/// compiled without the lanes' target feature.
pub(crate) trait Chunks<L: Lanes> {
    /// The forces on partners `at..at + 8`, the row's sums taking theirs.
    fn next(&mut self, at: usize) -> (L, L);
}

/// Runs the chunks of the span `from..to` and adds their forces in place to
/// `out`, whose entry 0 is partner `first`.
#[inline(always)]
pub(crate) fn add_span<L: Lanes, C: Chunks<L>>(
    t: L::Token,
    (fx_out, fy_out): (&mut [f32], &mut [f32]),
    first: usize,
    from: usize,
    to: usize,
    chunks: &mut C,
) {
    let mut at = from;
    while at < to {
        let (fx, fy) = chunks.next(at);
        let k = at - first;
        L::load(t, fx_out, k).add(fx).store(fx_out, k);
        L::load(t, fy_out, k).add(fy).store(fy_out, k);
        at += 8;
    }
}

/// The whole pass's output: every force added in place.
impl Sink for PairOutput<'_> {
    #[inline(always)]
    fn span<L: Lanes, C: Chunks<L>>(
        &mut self,
        t: L::Token,
        from: usize,
        to: usize,
        chunks: &mut C,
    ) {
        add_span(t, (self.fx, self.fy), 0, from, to, chunks);
    }
    #[inline(always)]
    fn end_row(&mut self, i: usize, sx: f32, sy: f32) {
        self.fx[i] -= sx;
        self.fy[i] -= sy;
    }
}

/// Runs rows `rows` of the pass on the backend `L`, for the partners `P`
/// gives, with their forces going to `sink`.
#[inline(always)]
pub(crate) fn accumulate<L: Lanes, P: Partners, K: Sink>(
    t: L::Token,
    partners: &P,
    input: &PairInput<'_>,
    params: &PairParams,
    rows: core::ops::Range<usize>,
    sink: &mut K,
) {
    let job = Job {
        partners,
        input,
        params,
        rows,
    };
    match (params.shape, params.bump) {
        (Shape::Spring, false) => by_breaking::<L, P, K, Spring, false>(t, &job, sink),
        (Shape::Spring, true) => by_breaking::<L, P, K, Spring, true>(t, &job, sink),
        (Shape::Constant, false) => by_breaking::<L, P, K, Constant, false>(t, &job, sink),
        (Shape::Constant, true) => by_breaking::<L, P, K, Constant, true>(t, &job, sink),
        (Shape::Log, false) => by_breaking::<L, P, K, Log, false>(t, &job, sink),
        (Shape::Log, true) => by_breaking::<L, P, K, Log, true>(t, &job, sink),
    }
}

/// What a run of rows reads.
struct Job<'a, 'b, P> {
    partners: &'a P,
    input: &'a PairInput<'b>,
    params: &'a PairParams,
    rows: core::ops::Range<usize>,
}

/// Link breaking is a compile-time switch: without it the clearance lanes are never read.
#[inline(always)]
fn by_breaking<L: Lanes, P: Partners, K: Sink, S: ShapeFn, const BUMP: bool>(
    t: L::Token,
    job: &Job<'_, '_, P>,
    sink: &mut K,
) {
    if job.params.breaking {
        rows::<L, P, K, S, BUMP, true>(t, job, sink);
    } else {
        rows::<L, P, K, S, BUMP, false>(t, job, sink);
    }
}

/// One row's robot, splatted, and its eight partial sums.
struct Row<L> {
    x: L,
    y: L,
    set: L,
    rx: L,
    ry: L,
    /// All-true where the row's robot keeps every link (it does not judge them).
    keeps_all: L,
    acc_x: L,
    acc_y: L,
}

/// Lane constants of the pass.
struct PassConsts<L> {
    min_d: L,
    min_d2: L,
    zero: L,
    true_mask: L,
    iota: L,
    eight: L,
}

#[inline(always)]
#[expect(
    clippy::cast_precision_loss,
    reason = "indices stay below 2^24 (MAX_ROBOTS)"
)]
fn rows<L: Lanes, P: Partners, K: Sink, S: ShapeFn, const BUMP: bool, const BREAKING: bool>(
    t: L::Token,
    job: &Job<'_, '_, P>,
    sink: &mut K,
) {
    let Job {
        partners,
        input,
        params,
        ..
    } = *job;
    let n = input.len;
    // Every array holds the padding the last chunk of a span reads.
    let padded = n + super::LANES;
    assert!(
        [
            input.x,
            input.y,
            input.set,
            input.rx,
            input.ry,
            input.judges,
        ]
        .iter()
        .all(|a| a.len() >= padded),
        "lanes padded"
    );
    let row_consts = params
        .rows
        .map(|p| RowConsts::<L>::new(t, &p, params.xi_max));
    let zero = L::splat(t, 0.0);
    let k = PassConsts {
        min_d: L::splat(t, MIN_DISTANCE),
        min_d2: L::splat(t, MIN_DISTANCE * MIN_DISTANCE),
        zero,
        true_mask: zero.eq(zero),
        iota: L::load(t, &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0], 0),
        eight: L::splat(t, 8.0),
    };
    let mut spans = [(0, 0); 5];
    for i in job.rows.clone() {
        let c = &row_consts[usize::from(input.set[i] == super::LEADERS_SET_LANE)];
        let mut row = Row {
            x: L::splat(t, input.x[i]),
            y: L::splat(t, input.y[i]),
            set: L::splat(t, input.set[i]),
            rx: L::splat(t, input.rx[i]),
            ry: L::splat(t, input.ry[i]),
            keeps_all: if input.judges[i] == 0.0 {
                k.true_mask
            } else {
                zero
            },
            acc_x: zero,
            acc_y: zero,
        };
        let count = partners.spans(i, n, &mut spans);
        for &(from, to) in &spans[..count] {
            assert!(to <= n, "spans stay inside the robots");
            let mut chunks = SpanChunks::<L, S, BUMP, BREAKING> {
                t,
                c,
                k: &k,
                row: &mut row,
                input,
                end: L::splat(t, to as f32),
                // Lane indices as f32 (exact below 2^24), stepped by eight.
                index: L::splat(t, from as f32).add(k.iota),
                shape: core::marker::PhantomData,
            };
            sink.span(t, from, to, &mut chunks);
        }
        // Force on i is −f q̂: subtract the row's sum, reduced in a fixed tree.
        let (sx, sy) = (reduce(row.acc_x.to_array()), reduce(row.acc_y.to_array()));
        sink.end_row(i, sx, sy);
    }
}

/// The chunks of one span of a row's partners.
struct SpanChunks<'a, 'b, L: Lanes, S, const BUMP: bool, const BREAKING: bool> {
    t: L::Token,
    c: &'a RowConsts<L>,
    k: &'a PassConsts<L>,
    row: &'a mut Row<L>,
    input: &'a PairInput<'b>,
    /// The span's end, on every lane.
    end: L,
    /// The partner index of each lane of the next chunk.
    index: L,
    shape: core::marker::PhantomData<S>,
}

impl<L: Lanes, S: ShapeFn, const BUMP: bool, const BREAKING: bool> Chunks<L>
    for SpanChunks<'_, '_, L, S, BUMP, BREAKING>
{
    #[inline(always)]
    fn next(&mut self, at: usize) -> (L, L) {
        let inside = self.index.lt(self.end);
        self.index = self.index.add(self.k.eight);
        chunk::<L, S, BUMP, BREAKING>(self.t, self.c, self.k, self.row, self.input, at, inside)
    }
}

/// Eight partners `at..at + 8` of one row, added to the row's sums; returns
/// the forces on the partners (+0 in lanes outside `inside`, which take no part).
#[inline(always)]
fn chunk<L: Lanes, S: ShapeFn, const BUMP: bool, const BREAKING: bool>(
    t: L::Token,
    c: &RowConsts<L>,
    k: &PassConsts<L>,
    row: &mut Row<L>,
    input: &PairInput<'_>,
    at: usize,
    inside: L,
) -> (L, L) {
    let dx = row.x.sub(L::load(t, input.x, at));
    let dy = row.y.sub(L::load(t, input.y, at));
    let r2 = dx.mul(dx).add(dy.mul(dy));
    let tiny = r2.lt(k.min_d2);
    let dx = tiny.select(k.min_d, dx);
    let dy = tiny.select(k.zero, dy);
    let r2 = tiny.select(k.min_d2, r2);
    let q = r2.sqrt();
    let inv_q = c.one.div(q);
    let mut fq = S::force_over_q(q, inv_q, c);
    if BUMP {
        fq = fq.mul(c.bump(q));
    }
    let linked = L::load(t, input.set, at)
        .eq(row.set)
        .and(q.le(c.d1))
        .and(inside);
    let fx = fq.mul(dx);
    let fy = fq.mul(dy);
    let (on_i, on_j) = if BREAKING {
        // Clearance (eq. 3.5) from each end towards the other: i looks along
        // −d, j along +d; ξ_max·q on the right avoids a division.
        let xq = c.xi_max.mul(q);
        let i_dot = k.zero.sub(row.rx.mul(dx).add(row.ry.mul(dy)));
        let i_keeps = row.keeps_all.or(xq.lt(i_dot)).or(tiny);
        let (rxj, ryj) = (L::load(t, input.rx, at), L::load(t, input.ry, at));
        let j_dot = rxj.mul(dx).add(ryj.mul(dy));
        let j_ignores = L::load(t, input.judges, at).eq(k.zero);
        let j_keeps = j_ignores.or(xq.lt(j_dot)).or(tiny);
        (linked.and(i_keeps), linked.and(j_keeps))
    } else {
        (linked, linked)
    };
    // A mask and a value: the value where set, +0 elsewhere.
    row.acc_x = row.acc_x.add(on_i.and(fx));
    row.acc_y = row.acc_y.add(on_i.and(fy));
    (on_j.and(fx), on_j.and(fy))
}

/// The fixed reduction of eight partial sums: halves, then quarters, then the pair.
#[inline(always)]
fn reduce(a: [f32; 8]) -> f32 {
    let h = [a[0] + a[4], a[1] + a[5], a[2] + a[6], a[3] + a[7]];
    let q = [h[0] + h[2], h[1] + h[3]];
    q[0] + q[1]
}
