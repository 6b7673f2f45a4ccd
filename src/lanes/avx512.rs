//! [`F64x8`] as one AVX-512 register.

use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

use super::{Real, LANES};

/// Evaluates AVX-512 intrinsics.
// SAFETY: the values of this module's types exist only inside code that
// `LaneForm::run` runs for `LaneForm::Avx512`, which it does only after finding
// AVX-512F on the processor, so every instruction the intrinsics emit exists on the
// machine that runs them, and they read and write registers only.
macro_rules! simd {
    ($e:expr) => {
        unsafe { $e }
    };
}

/// Eight `f64`, one 512-bit register.
#[derive(Clone, Copy, Debug)]
pub struct F64x8(__m512d);

/// Which lanes a comparison holds in, one bit each.
pub type Mask8 = __mmask8;

impl F64x8 {
    /// The eight numbers of `values`.
    #[inline(always)]
    pub fn load(values: &[f64; LANES]) -> Self {
        // SAFETY: `values` is eight readable f64; the load needs no alignment.
        F64x8(unsafe { _mm512_loadu_pd(values.as_ptr()) })
    }

    /// Writes the eight lanes to `out`.
    #[inline(always)]
    pub fn store(self, out: &mut [f64; LANES]) {
        // SAFETY: `out` is eight writable f64; the store needs no alignment.
        unsafe { _mm512_storeu_pd(out.as_mut_ptr(), self.0) }
    }

    /// The lanes with the first one replaced by `f` of it.
    #[inline(always)]
    pub fn map_first(self, f: impl FnOnce(f64) -> f64) -> Self {
        let first = f(simd!(_mm512_cvtsd_f64(self.0)));
        F64x8(simd!(_mm512_mask_mov_pd(self.0, 1, _mm512_set1_pd(first))))
    }

    /// The sum of the lanes as a tree, in a fixed order:
    /// $((l_0 + l_4) + (l_2 + l_6)) + ((l_1 + l_5) + (l_3 + l_7))$.
    #[inline(always)]
    pub fn sum_tree(self) -> f64 {
        let low = simd!(_mm512_castpd512_pd256(self.0));
        let high = simd!(_mm512_extractf64x4_pd::<1>(self.0));
        let fours = simd!(_mm256_add_pd(low, high));
        let low = simd!(_mm256_castpd256_pd128(fours));
        let high = simd!(_mm256_extractf128_pd::<1>(fours));
        let twos = simd!(_mm_add_pd(low, high));
        simd!(_mm_cvtsd_f64(_mm_add_sd(twos, _mm_unpackhi_pd(twos, twos))))
    }
}

impl Add for F64x8 {
    type Output = Self;
    #[inline(always)]
    fn add(self, other: Self) -> Self {
        F64x8(simd!(_mm512_add_pd(self.0, other.0)))
    }
}

impl Sub for F64x8 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        F64x8(simd!(_mm512_sub_pd(self.0, other.0)))
    }
}

impl Mul for F64x8 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, other: Self) -> Self {
        F64x8(simd!(_mm512_mul_pd(self.0, other.0)))
    }
}

impl Div for F64x8 {
    type Output = Self;
    #[inline(always)]
    fn div(self, other: Self) -> Self {
        F64x8(simd!(_mm512_div_pd(self.0, other.0)))
    }
}

impl Neg for F64x8 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        let mask = simd!(_mm512_set1_epi64(i64::MIN));
        let bits = simd!(_mm512_castpd_si512(self.0));
        F64x8(simd!(_mm512_castsi512_pd(_mm512_xor_si512(bits, mask))))
    }
}

impl Real for F64x8 {
    type Mask = Mask8;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        F64x8(simd!(_mm512_set1_pd(x)))
    }
    #[inline(always)]
    fn load_from(values: &[f64], start: usize) -> Self {
        F64x8::load(values[start..][..LANES].try_into().unwrap())
    }
    #[inline(always)]
    fn store_to(self, values: &mut [f64], start: usize) {
        self.store((&mut values[start..][..LANES]).try_into().unwrap());
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F64x8(simd!(_mm512_sqrt_pd(self.0)))
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        // vmaxpd(a, b) gives b when either is NaN: with the operands swapped it
        // gives self, which is then replaced where self itself is NaN.
        let m = simd!(_mm512_max_pd(other.0, self.0));
        let self_nan = simd!(_mm512_cmp_pd_mask::<_CMP_UNORD_Q>(self.0, self.0));
        F64x8(simd!(_mm512_mask_blend_pd(self_nan, m, other.0)))
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        let m = simd!(_mm512_min_pd(other.0, self.0));
        let self_nan = simd!(_mm512_cmp_pd_mask::<_CMP_UNORD_Q>(self.0, self.0));
        F64x8(simd!(_mm512_mask_blend_pd(self_nan, m, other.0)))
    }
    #[inline(always)]
    fn positive_part(self) -> Self {
        // maxpd(a, b) is `if a > b { a } else { b }`, lane by lane.
        F64x8(simd!(_mm512_max_pd(_mm512_setzero_pd(), self.0)))
    }
    #[inline(always)]
    fn larger(self, other: Self) -> Self {
        F64x8(simd!(_mm512_max_pd(self.0, other.0)))
    }
    #[inline(always)]
    fn smaller(self, other: Self) -> Self {
        // minpd(a, b) is `if a < b { a } else { b }`, lane by lane.
        F64x8(simd!(_mm512_min_pd(self.0, other.0)))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        let mask = simd!(_mm512_set1_epi64(i64::MAX));
        let bits = simd!(_mm512_castpd_si512(self.0));
        F64x8(simd!(_mm512_castsi512_pd(_mm512_and_si512(bits, mask))))
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        let magnitude = simd!(_mm512_and_si512(
            _mm512_castpd_si512(self.0),
            _mm512_set1_epi64(i64::MAX)
        ));
        let sign = simd!(_mm512_and_si512(
            _mm512_castpd_si512(sign.0),
            _mm512_set1_epi64(i64::MIN)
        ));
        F64x8(simd!(_mm512_castsi512_pd(_mm512_or_si512(magnitude, sign))))
    }
    #[inline(always)]
    fn lt(self, other: Self) -> Mask8 {
        simd!(_mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, other.0))
    }
    #[inline(always)]
    fn ge(self, other: Self) -> Mask8 {
        simd!(_mm512_cmp_pd_mask::<_CMP_GE_OQ>(self.0, other.0))
    }
    #[inline(always)]
    fn gt(self, other: Self) -> Mask8 {
        simd!(_mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, other.0))
    }
    #[inline(always)]
    fn ne(self, other: Self) -> Mask8 {
        // Unordered or unequal, as `!=` on f64.
        simd!(_mm512_cmp_pd_mask::<_CMP_NEQ_UQ>(self.0, other.0))
    }
    #[inline(always)]
    fn select(mask: Mask8, yes: Self, no: Self) -> Self {
        F64x8(simd!(_mm512_mask_blend_pd(mask, no.0, yes.0)))
    }
    #[inline(always)]
    fn all(mask: Mask8) -> bool {
        mask == Mask8::MAX
    }
    #[inline(always)]
    fn none(mask: Mask8) -> bool {
        mask == 0
    }
}

/// Whether lane `l` of `mask` holds.
#[inline(always)]
pub fn lane(mask: Mask8, l: usize) -> bool {
    mask & (1 << l) != 0
}

/// The lanes `mask` holds in as bits, lane `l` at bit `l`.
#[inline(always)]
pub fn bits(mask: Mask8) -> u8 {
    mask
}
