//! Eight `f32` lanes, the unit of work of the pair kernel, and the portable
//! backend that runs them as plain scalars.
//!
//! Every backend computes lane `k` with the same IEEE operations in the same
//! order — add, sub, mul, correctly rounded div and sqrt, ordered compares,
//! bitwise select; no FMA, no approximate reciprocal — so one scenario gives
//! the same bits whether eight lanes are one AVX vector, two SSE2 or wasm
//! SIMD128 vectors, or eight scalars.
#![expect(
    clippy::inline_always,
    reason = "lane operations must inline into the function compiled with the lanes' target feature, or each would be a call through a frame without it"
)]

/// Eight `f32` lanes and their masks (a mask is a lane value with all bits set or clear).
pub(crate) trait Lanes: Copy {
    /// Proof that the instructions of this backend may run.
    type Token: Copy;
    /// Every lane `v`.
    fn splat(t: Self::Token, v: f32) -> Self;
    /// `s[at..at + 8]`.
    fn load(t: Self::Token, s: &[f32], at: usize) -> Self;
    /// Writes the lanes to `s[at..at + 8]`.
    fn store(self, s: &mut [f32], at: usize);
    /// The lanes as an array, lane 0 first.
    fn to_array(self) -> [f32; 8];
    /// Lane-wise `self + o`.
    fn add(self, o: Self) -> Self;
    /// Lane-wise `self − o`.
    fn sub(self, o: Self) -> Self;
    /// Lane-wise `self × o`.
    fn mul(self, o: Self) -> Self;
    /// Lane-wise `self / o`, correctly rounded.
    fn div(self, o: Self) -> Self;
    /// Lane-wise square root, correctly rounded.
    fn sqrt(self) -> Self;
    /// Mask of `self < o` (false for NaN).
    fn lt(self, o: Self) -> Self;
    /// Mask of `self ≤ o` (false for NaN).
    fn le(self, o: Self) -> Self;
    /// Mask of `self == o` (false for NaN).
    fn eq(self, o: Self) -> Self;
    /// Bitwise and of two masks.
    fn and(self, o: Self) -> Self;
    /// Bitwise or of two masks.
    fn or(self, o: Self) -> Self;
    /// Per lane: `a` where this mask is set, else `b`.
    fn select(self, a: Self, b: Self) -> Self;
}

/// The portable backend: eight scalars, for targets without a vector path.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Scalar8([f32; 8]);

const ALL: u32 = u32::MAX;

fn mask(b: bool) -> f32 {
    f32::from_bits(if b { ALL } else { 0 })
}

impl Scalar8 {
    #[inline(always)]
    fn map2(self, o: Self, f: impl Fn(f32, f32) -> f32) -> Self {
        let mut out = [0.0; 8];
        for (k, v) in out.iter_mut().enumerate() {
            *v = f(self.0[k], o.0[k]);
        }
        Self(out)
    }
}

impl Lanes for Scalar8 {
    type Token = ();
    #[inline(always)]
    fn splat((): (), v: f32) -> Self {
        Self([v; 8])
    }
    #[inline(always)]
    fn load((): (), s: &[f32], at: usize) -> Self {
        let mut out = [0.0; 8];
        out.copy_from_slice(&s[at..at + 8]);
        Self(out)
    }
    #[inline(always)]
    fn store(self, s: &mut [f32], at: usize) {
        s[at..at + 8].copy_from_slice(&self.0);
    }
    #[inline(always)]
    fn to_array(self) -> [f32; 8] {
        self.0
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        self.map2(o, |a, b| a + b)
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        self.map2(o, |a, b| a - b)
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        self.map2(o, |a, b| a * b)
    }
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        self.map2(o, |a, b| a / b)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map2(self, |a, _| crate::base::math::sqrtf(a))
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self {
        self.map2(o, |a, b| mask(a < b))
    }
    #[inline(always)]
    fn le(self, o: Self) -> Self {
        self.map2(o, |a, b| mask(a <= b))
    }
    #[inline(always)]
    fn eq(self, o: Self) -> Self {
        self.map2(o, |a, b| mask(a == b))
    }
    #[inline(always)]
    fn and(self, o: Self) -> Self {
        self.map2(o, |a, b| f32::from_bits(a.to_bits() & b.to_bits()))
    }
    #[inline(always)]
    fn or(self, o: Self) -> Self {
        self.map2(o, |a, b| f32::from_bits(a.to_bits() | b.to_bits()))
    }
    #[inline(always)]
    fn select(self, a: Self, b: Self) -> Self {
        let mut out = [0.0; 8];
        for (k, v) in out.iter_mut().enumerate() {
            let m = self.0[k].to_bits();
            *v = f32::from_bits((a.0[k].to_bits() & m) | (b.0[k].to_bits() & !m));
        }
        Self(out)
    }
}
