//! The all-pairs force kernel, generic over the lane backend: each unordered
//! pair is evaluated once, eight at a time, with no branch per pair.
//!
//! Row `i` takes the robots `j > i` eight at a time. Per lane it computes the
//! distance, the force magnitude over the distance f(q)/q of the potential
//! shape, the bump, the cutoff at d1, whether the two robots are in the same
//! pair set, and whether each end drops the link for lack of clearance — all
//! as masks. The force on `i` goes to eight partial sums (lane `k` takes
//! `j = i + 1 + 8c + k`), the force on `j` is added to `j`'s slot at once.
//! Both orders are fixed by the indices alone, so the sums have the same bits
//! on every backend and every lane width.

use super::lanes::Lanes;
use super::{PairInput, PairOutput, PairParams, RowParams, Shape};
use crate::potential::SIN_TAYLOR;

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
        let mut acc = self.sin[5];
        for c in self.sin[..5].iter().rev() {
            acc = acc.mul(s2).add(*c);
        }
        let beta = self.half.add(self.half.mul(acc.mul(s)));
        q.le(self.bump_a).select(self.one, beta)
    }
}

/// Below this squared distance two robots are treated as [`super::MIN_DISTANCE`]
/// apart along +x from the higher index to the lower: a fixed, deterministic choice.
#[expect(clippy::cast_possible_truncation, reason = "the kernel works in f32")]
const MIN_DISTANCE: f32 = crate::potential::MIN_DISTANCE as f32;

/// Adds every pair's force to `out`, on the backend `L`.
#[inline(always)]
pub(crate) fn accumulate<L: Lanes>(
    t: L::Token,
    input: &PairInput<'_>,
    params: &PairParams,
    out: &mut PairOutput<'_>,
) {
    match (params.shape, params.bump) {
        (Shape::Spring, false) => rows::<L, Spring, false>(t, input, params, out),
        (Shape::Spring, true) => rows::<L, Spring, true>(t, input, params, out),
        (Shape::Constant, false) => rows::<L, Constant, false>(t, input, params, out),
        (Shape::Constant, true) => rows::<L, Constant, true>(t, input, params, out),
        (Shape::Log, false) => rows::<L, Log, false>(t, input, params, out),
        (Shape::Log, true) => rows::<L, Log, true>(t, input, params, out),
    }
}

#[inline(always)]
fn rows<L: Lanes, S: ShapeFn, const BUMP: bool>(
    t: L::Token,
    input: &PairInput<'_>,
    params: &PairParams,
    out: &mut PairOutput<'_>,
) {
    let n = input.len;
    let row_consts = params
        .rows
        .map(|p| RowConsts::<L>::new(t, &p, params.xi_max));
    let min_d = L::splat(t, MIN_DISTANCE);
    let min_d2 = L::splat(t, MIN_DISTANCE * MIN_DISTANCE);
    let zero = L::splat(t, 0.0);
    let true_mask = zero.eq(zero);
    for i in 0..n {
        let c = &row_consts[usize::from(input.set[i] == super::LEADERS_SET_LANE)];
        let (xi, yi) = (L::splat(t, input.x[i]), L::splat(t, input.y[i]));
        let set_i = L::splat(t, input.set[i]);
        let (rxi, ryi) = (L::splat(t, input.rx[i]), L::splat(t, input.ry[i]));
        // A robot that does not judge its links keeps all of them.
        let judges_i = if input.judges[i] != 0.0 {
            zero
        } else {
            true_mask
        };
        let mut acc_x = zero;
        let mut acc_y = zero;
        let mut at = i + 1;
        while at < n {
            let dx = xi.sub(L::load(t, input.x, at));
            let dy = yi.sub(L::load(t, input.y, at));
            let r2 = dx.mul(dx).add(dy.mul(dy));
            let tiny = r2.lt(min_d2);
            let dx = tiny.select(min_d, dx);
            let dy = tiny.select(zero, dy);
            let r2 = tiny.select(min_d2, r2);
            let q = r2.sqrt();
            let inv_q = c.one.div(q);
            let mut fq = S::force_over_q(q, inv_q, c);
            if BUMP {
                fq = fq.mul(c.bump(q));
            }
            let linked = L::load(t, input.set, at).eq(set_i).and(q.le(c.d1));
            // Clearance (eq. 3.5) from each end towards the other: i looks along
            // −d, j along +d; ξ_max·q on the right avoids a division.
            let xq = c.xi_max.mul(q);
            let i_dot = zero.sub(rxi.mul(dx).add(ryi.mul(dy)));
            let i_keeps = judges_i.or(xq.lt(i_dot)).or(tiny);
            let (rxj, ryj) = (L::load(t, input.rx, at), L::load(t, input.ry, at));
            let j_dot = rxj.mul(dx).add(ryj.mul(dy));
            let j_ignores = L::load(t, input.judges, at).eq(zero);
            let j_keeps = j_ignores.or(xq.lt(j_dot)).or(tiny);
            let fx = fq.mul(dx);
            let fy = fq.mul(dy);
            let on_i = linked.and(i_keeps);
            acc_x = acc_x.add(on_i.select(fx, zero));
            acc_y = acc_y.add(on_i.select(fy, zero));
            let on_j = linked.and(j_keeps);
            L::load(t, out.fx, at)
                .add(on_j.select(fx, zero))
                .store(out.fx, at);
            L::load(t, out.fy, at)
                .add(on_j.select(fy, zero))
                .store(out.fy, at);
            at += 8;
        }
        // Force on i is −f q̂: subtract the row's sum, reduced in a fixed tree.
        out.fx[i] -= reduce(acc_x.to_array());
        out.fy[i] -= reduce(acc_y.to_array());
    }
}

/// The fixed reduction of eight partial sums: halves, then quarters, then the pair.
#[inline(always)]
fn reduce(a: [f32; 8]) -> f32 {
    let h = [a[0] + a[4], a[1] + a[5], a[2] + a[6], a[3] + a[7]];
    let q = [h[0] + h[2], h[1] + h[3]];
    q[0] + q[1]
}
