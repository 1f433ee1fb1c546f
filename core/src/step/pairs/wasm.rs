//! The wasm SIMD128 backend of the pair kernel: two vectors of four, present
//! when the module is built with `-C target-feature=+simd128`.
#![cfg(target_feature = "simd128")]
#![expect(unsafe_code, reason = "v128 loads and stores within checked slices")]
#![expect(
    clippy::cast_ptr_alignment,
    reason = "wasm's v128.load and v128.store take any alignment"
)]
#![expect(
    clippy::inline_always,
    reason = "lane operations must inline into the function compiled with the lanes' target feature, or each would be a call through a frame without it"
)]

use core::arch::wasm32::{
    f32x4_add, f32x4_div, f32x4_eq, f32x4_le, f32x4_lt, f32x4_mul, f32x4_splat, f32x4_sqrt,
    f32x4_sub, v128, v128_and, v128_bitselect, v128_load, v128_or, v128_store,
};

use super::kernel::{self, Partners, Sink};
use super::lanes::Lanes;
use super::{PairInput, PairParams};

/// Two SIMD128 vectors: lanes 0–3 and 4–7.
#[derive(Clone, Copy)]
pub(crate) struct Simd128x2(v128, v128);

macro_rules! both {
    ($f:ident, $a:expr, $b:expr) => {
        Simd128x2($f($a.0, $b.0), $f($a.1, $b.1))
    };
}

impl Lanes for Simd128x2 {
    type Token = ();
    #[inline(always)]
    fn splat((): (), v: f32) -> Self {
        Self(f32x4_splat(v), f32x4_splat(v))
    }
    #[inline(always)]
    fn load((): (), s: &[f32], at: usize) -> Self {
        let s = &s[at..at + 8];
        // SAFETY: `s` holds eight f32; wasm loads have no alignment requirement.
        unsafe {
            Self(
                v128_load(s.as_ptr().cast::<v128>()),
                v128_load(s.as_ptr().add(4).cast::<v128>()),
            )
        }
    }
    #[inline(always)]
    fn store(self, s: &mut [f32], at: usize) {
        let s = &mut s[at..at + 8];
        // SAFETY: `s` holds eight f32; wasm stores have no alignment requirement.
        unsafe {
            v128_store(s.as_mut_ptr().cast::<v128>(), self.0);
            v128_store(s.as_mut_ptr().add(4).cast::<v128>(), self.1);
        }
    }
    #[inline(always)]
    fn to_array(self) -> [f32; 8] {
        let mut out = [0.0; 8];
        self.store(&mut out, 0);
        out
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        both!(f32x4_add, self, o)
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        both!(f32x4_sub, self, o)
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        both!(f32x4_mul, self, o)
    }
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        both!(f32x4_div, self, o)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Self(f32x4_sqrt(self.0), f32x4_sqrt(self.1))
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self {
        both!(f32x4_lt, self, o)
    }
    #[inline(always)]
    fn le(self, o: Self) -> Self {
        both!(f32x4_le, self, o)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> Self {
        both!(f32x4_eq, self, o)
    }
    #[inline(always)]
    fn and(self, o: Self) -> Self {
        both!(v128_and, self, o)
    }
    #[inline(always)]
    fn or(self, o: Self) -> Self {
        both!(v128_or, self, o)
    }
    #[inline(always)]
    fn select(self, a: Self, b: Self) -> Self {
        Self(
            v128_bitselect(a.0, b.0, self.0),
            v128_bitselect(a.1, b.1, self.1),
        )
    }
}

/// Rows `rows` of the pass on SIMD128.
pub(crate) fn accumulate_simd128<P: Partners, K: Sink>(
    partners: &P,
    input: &PairInput<'_>,
    params: &PairParams,
    rows: core::ops::Range<usize>,
    sink: &mut K,
) {
    kernel::accumulate::<Simd128x2, _, _>((), partners, input, params, rows, sink);
}
