//! The x86-64 backends of the pair kernel: SSE2 (part of every x86-64 CPU)
//! as two vectors of four, and AVX as one vector of eight, chosen at run time.
#![expect(
    unsafe_code,
    reason = "core::arch intrinsics: unaligned loads and stores within checked slices, and AVX only after run-time detection"
)]
#![expect(
    clippy::inline_always,
    reason = "lane operations must inline into the function compiled with the lanes' target feature, or each would be a call through a frame without it"
)]

use core::arch::x86_64::{
    __m128, __m256, _mm256_add_ps, _mm256_and_ps, _mm256_blendv_ps, _mm256_cmp_ps, _mm256_div_ps,
    _mm256_loadu_ps, _mm256_mul_ps, _mm256_or_ps, _mm256_set1_ps, _mm256_sqrt_ps, _mm256_storeu_ps,
    _mm256_sub_ps, _mm_add_ps, _mm_and_ps, _mm_andnot_ps, _mm_cmpeq_ps, _mm_cmple_ps, _mm_cmplt_ps,
    _mm_div_ps, _mm_loadu_ps, _mm_mul_ps, _mm_or_ps, _mm_set1_ps, _mm_sqrt_ps, _mm_storeu_ps,
    _mm_sub_ps, _CMP_EQ_OQ, _CMP_LE_OQ, _CMP_LT_OQ,
};

use core::ops::Range;

use super::kernel::{self, Partners, Sink};
use super::lanes::Lanes;
use super::{PairInput, PairParams};

/// Two SSE2 vectors: lanes 0–3 and 4–7.
#[derive(Clone, Copy)]
pub(crate) struct Sse2x2(__m128, __m128);

/// SSE2 is part of x86-64, so its token is free to make.
#[derive(Clone, Copy)]
pub(crate) struct Sse2Token;

macro_rules! sse2 {
    ($f:ident, $a:expr, $b:expr) => {
        // SAFETY: SSE2 is part of every x86-64 CPU.
        unsafe { Sse2x2($f($a.0, $b.0), $f($a.1, $b.1)) }
    };
}

impl Lanes for Sse2x2 {
    type Token = Sse2Token;
    #[inline(always)]
    fn splat(_: Sse2Token, v: f32) -> Self {
        // SAFETY: SSE2 is part of every x86-64 CPU.
        unsafe { Self(_mm_set1_ps(v), _mm_set1_ps(v)) }
    }
    #[inline(always)]
    fn load(_: Sse2Token, s: &[f32], at: usize) -> Self {
        let s = &s[at..at + 8];
        // SAFETY: `s` holds eight f32; loadu has no alignment requirement.
        unsafe { Self(_mm_loadu_ps(s.as_ptr()), _mm_loadu_ps(s.as_ptr().add(4))) }
    }
    #[inline(always)]
    fn store(self, s: &mut [f32], at: usize) {
        let s = &mut s[at..at + 8];
        // SAFETY: `s` holds eight f32; storeu has no alignment requirement.
        unsafe {
            _mm_storeu_ps(s.as_mut_ptr(), self.0);
            _mm_storeu_ps(s.as_mut_ptr().add(4), self.1);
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
        sse2!(_mm_add_ps, self, o)
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        sse2!(_mm_sub_ps, self, o)
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        sse2!(_mm_mul_ps, self, o)
    }
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        sse2!(_mm_div_ps, self, o)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: SSE2 is part of every x86-64 CPU.
        unsafe { Self(_mm_sqrt_ps(self.0), _mm_sqrt_ps(self.1)) }
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self {
        sse2!(_mm_cmplt_ps, self, o)
    }
    #[inline(always)]
    fn le(self, o: Self) -> Self {
        sse2!(_mm_cmple_ps, self, o)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> Self {
        sse2!(_mm_cmpeq_ps, self, o)
    }
    #[inline(always)]
    fn and(self, o: Self) -> Self {
        sse2!(_mm_and_ps, self, o)
    }
    #[inline(always)]
    fn or(self, o: Self) -> Self {
        sse2!(_mm_or_ps, self, o)
    }
    #[inline(always)]
    fn select(self, a: Self, b: Self) -> Self {
        // SAFETY: SSE2 is part of every x86-64 CPU.
        let pick = |m, a, b| unsafe { _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b)) };
        Self(pick(self.0, a.0, b.0), pick(self.1, a.1, b.1))
    }
}

/// Rows `rows` of the pass on SSE2.
pub(crate) fn accumulate_sse2<P: Partners, K: Sink>(
    partners: &P,
    input: &PairInput<'_>,
    params: &PairParams,
    rows: Range<usize>,
    sink: &mut K,
) {
    kernel::accumulate::<Sse2x2, _, _>(Sse2Token, partners, input, params, rows, sink);
}

/// One AVX vector of eight.
#[derive(Clone, Copy)]
pub(crate) struct Avx(__m256);

/// Made only by [`accumulate_avx`] after checking the CPU has AVX: holding
/// one is the proof every method of [`Avx`] relies on.
#[derive(Clone, Copy)]
pub(crate) struct AvxToken(());

macro_rules! avx {
    ($e:expr) => {
        // SAFETY: an `Avx` value exists only inside `avx_pass`, which runs
        // only after `accumulate_avx` detected AVX (see `AvxToken`).
        Avx(unsafe { $e })
    };
}

impl Lanes for Avx {
    type Token = AvxToken;
    #[inline(always)]
    fn splat(_: AvxToken, v: f32) -> Self {
        avx!(_mm256_set1_ps(v))
    }
    #[inline(always)]
    fn load(_: AvxToken, s: &[f32], at: usize) -> Self {
        let s = &s[at..at + 8];
        // SAFETY: `s` holds eight f32, loadu has no alignment requirement, and AVX is present.
        avx!(_mm256_loadu_ps(s.as_ptr()))
    }
    #[inline(always)]
    fn store(self, s: &mut [f32], at: usize) {
        let s = &mut s[at..at + 8];
        // SAFETY: `s` holds eight f32, storeu has no alignment requirement, and AVX is present.
        unsafe { _mm256_storeu_ps(s.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    fn to_array(self) -> [f32; 8] {
        let mut out = [0.0; 8];
        self.store(&mut out, 0);
        out
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        avx!(_mm256_add_ps(self.0, o.0))
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        avx!(_mm256_sub_ps(self.0, o.0))
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        avx!(_mm256_mul_ps(self.0, o.0))
    }
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        avx!(_mm256_div_ps(self.0, o.0))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        avx!(_mm256_sqrt_ps(self.0))
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self {
        avx!(_mm256_cmp_ps::<_CMP_LT_OQ>(self.0, o.0))
    }
    #[inline(always)]
    fn le(self, o: Self) -> Self {
        avx!(_mm256_cmp_ps::<_CMP_LE_OQ>(self.0, o.0))
    }
    #[inline(always)]
    fn eq(self, o: Self) -> Self {
        avx!(_mm256_cmp_ps::<_CMP_EQ_OQ>(self.0, o.0))
    }
    #[inline(always)]
    fn and(self, o: Self) -> Self {
        avx!(_mm256_and_ps(self.0, o.0))
    }
    #[inline(always)]
    fn or(self, o: Self) -> Self {
        avx!(_mm256_or_ps(self.0, o.0))
    }
    #[inline(always)]
    fn select(self, a: Self, b: Self) -> Self {
        // blendv takes b where the mask's sign bit is clear, a where it is set.
        avx!(_mm256_blendv_ps(b.0, a.0, self.0))
    }
}

#[target_feature(enable = "avx")]
fn avx_pass<P: Partners, K: Sink>(
    partners: &P,
    input: &PairInput<'_>,
    params: &PairParams,
    rows: Range<usize>,
    sink: &mut K,
) {
    kernel::accumulate::<Avx, _, _>(AvxToken(()), partners, input, params, rows, sink);
}

/// Rows `rows` of the pass on AVX; falls back to SSE2 on a CPU without it.
pub(crate) fn accumulate_avx<P: Partners, K: Sink>(
    partners: &P,
    input: &PairInput<'_>,
    params: &PairParams,
    rows: Range<usize>,
    sink: &mut K,
) {
    if super::avx_available() {
        // SAFETY: the CPU has AVX, checked just above.
        unsafe { avx_pass(partners, input, params, rows, sink) }
    } else {
        accumulate_sse2(partners, input, params, rows, sink);
    }
}
