//! [`F64x8`] as two AVX2 registers, lanes 0-3 and 4-7, and [`Mask8`] as two registers
//! of all-ones or all-zeros lanes, as AVX2's comparisons give them.

use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitAndAssign, BitOr, Div, Mul, Neg, Not, Sub};

use super::{Real, LANES};

/// Evaluates AVX2 intrinsics.
// SAFETY: the values of this module's types exist only inside code that
// `LaneForm::run` runs for `LaneForm::Avx2`, which it does only after finding
// AVX2 on the processor, so every instruction the intrinsics emit exists on the
// machine that runs them, and they read and write registers only.
macro_rules! simd {
    ($e:expr) => {
        unsafe { $e }
    };
}

/// Eight `f64` in two 256-bit registers: lanes 0-3, then 4-7.
#[derive(Clone, Copy, Debug)]
pub struct F64x8(__m256d, __m256d);

/// Which lanes a comparison holds in: each lane all ones (holds) or all zeros.
#[derive(Clone, Copy, Debug)]
pub struct Mask8(__m256d, __m256d);

/// `f` on both halves.
#[inline(always)]
fn halves(a: F64x8, f: impl Fn(__m256d) -> __m256d) -> F64x8 {
    F64x8(f(a.0), f(a.1))
}

/// `f` on both pairs of halves.
#[inline(always)]
fn pairs(a: F64x8, b: F64x8, f: impl Fn(__m256d, __m256d) -> __m256d) -> F64x8 {
    F64x8(f(a.0, b.0), f(a.1, b.1))
}

/// A comparison of both pairs of halves.
#[inline(always)]
fn compare(a: F64x8, b: F64x8, f: impl Fn(__m256d, __m256d) -> __m256d) -> Mask8 {
    Mask8(f(a.0, b.0), f(a.1, b.1))
}

/// The sign bit of every lane.
#[inline(always)]
fn sign_bits() -> __m256d {
    simd!(_mm256_set1_pd(-0.0))
}

impl BitAnd for Mask8 {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, other: Self) -> Self {
        Mask8(
            simd!(_mm256_and_pd(self.0, other.0)),
            simd!(_mm256_and_pd(self.1, other.1)),
        )
    }
}

impl BitAndAssign for Mask8 {
    #[inline(always)]
    fn bitand_assign(&mut self, other: Self) {
        *self = *self & other;
    }
}

impl BitOr for Mask8 {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, other: Self) -> Self {
        Mask8(
            simd!(_mm256_or_pd(self.0, other.0)),
            simd!(_mm256_or_pd(self.1, other.1)),
        )
    }
}

impl Not for Mask8 {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        let ones = simd!(_mm256_castsi256_pd(_mm256_set1_epi64x(-1)));
        Mask8(
            simd!(_mm256_xor_pd(self.0, ones)),
            simd!(_mm256_xor_pd(self.1, ones)),
        )
    }
}

impl F64x8 {
    /// The eight numbers of `values`.
    #[inline(always)]
    pub fn load(values: &[f64; LANES]) -> Self {
        // SAFETY: `values` is eight readable f64, four from its start and four from its
        // fifth; the loads need no alignment.
        unsafe {
            F64x8(
                _mm256_loadu_pd(values.as_ptr()),
                _mm256_loadu_pd(values.as_ptr().add(4)),
            )
        }
    }

    /// Writes the eight lanes to `out`.
    #[inline(always)]
    pub fn store(self, out: &mut [f64; LANES]) {
        // SAFETY: `out` is eight writable f64, four from its start and four from its
        // fifth; the stores need no alignment.
        unsafe {
            _mm256_storeu_pd(out.as_mut_ptr(), self.0);
            _mm256_storeu_pd(out.as_mut_ptr().add(4), self.1);
        }
    }

    /// The lanes with the first one replaced by `f` of it.
    #[inline(always)]
    pub fn map_first(self, f: impl FnOnce(f64) -> f64) -> Self {
        let first = f(simd!(_mm256_cvtsd_f64(self.0)));
        F64x8(
            simd!(_mm256_blend_pd::<1>(self.0, _mm256_set1_pd(first))),
            self.1,
        )
    }

    /// The sum of the lanes as a tree, in a fixed order:
    /// $((l_0 + l_4) + (l_2 + l_6)) + ((l_1 + l_5) + (l_3 + l_7))$.
    #[inline(always)]
    pub fn sum_tree(self) -> f64 {
        let fours = simd!(_mm256_add_pd(self.0, self.1));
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
        pairs(self, other, |a, b| simd!(_mm256_add_pd(a, b)))
    }
}

impl Sub for F64x8 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        pairs(self, other, |a, b| simd!(_mm256_sub_pd(a, b)))
    }
}

impl Mul for F64x8 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, other: Self) -> Self {
        pairs(self, other, |a, b| simd!(_mm256_mul_pd(a, b)))
    }
}

impl Div for F64x8 {
    type Output = Self;
    #[inline(always)]
    fn div(self, other: Self) -> Self {
        pairs(self, other, |a, b| simd!(_mm256_div_pd(a, b)))
    }
}

impl Neg for F64x8 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        halves(self, |a| simd!(_mm256_xor_pd(a, sign_bits())))
    }
}

impl Real for F64x8 {
    type Mask = Mask8;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        let x = simd!(_mm256_set1_pd(x));
        F64x8(x, x)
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
        halves(self, |a| simd!(_mm256_sqrt_pd(a)))
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        // vmaxpd(a, b) gives b when either is NaN: with the operands swapped it gives
        // self, which is then replaced where self itself is NaN.
        pairs(self, other, |a, b| {
            let m = simd!(_mm256_max_pd(b, a));
            let a_nan = simd!(_mm256_cmp_pd::<_CMP_UNORD_Q>(a, a));
            simd!(_mm256_blendv_pd(m, b, a_nan))
        })
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        pairs(self, other, |a, b| {
            let m = simd!(_mm256_min_pd(b, a));
            let a_nan = simd!(_mm256_cmp_pd::<_CMP_UNORD_Q>(a, a));
            simd!(_mm256_blendv_pd(m, b, a_nan))
        })
    }
    #[inline(always)]
    fn positive_part(self) -> Self {
        // maxpd(a, b) is `if a > b { a } else { b }`, lane by lane.
        halves(self, |a| simd!(_mm256_max_pd(_mm256_setzero_pd(), a)))
    }
    #[inline(always)]
    fn larger(self, other: Self) -> Self {
        pairs(self, other, |a, b| simd!(_mm256_max_pd(a, b)))
    }
    #[inline(always)]
    fn smaller(self, other: Self) -> Self {
        // minpd(a, b) is `if a < b { a } else { b }`, lane by lane.
        pairs(self, other, |a, b| simd!(_mm256_min_pd(a, b)))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        halves(self, |a| simd!(_mm256_andnot_pd(sign_bits(), a)))
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        pairs(self, sign, |a, s| {
            let magnitude = simd!(_mm256_andnot_pd(sign_bits(), a));
            simd!(_mm256_or_pd(magnitude, _mm256_and_pd(sign_bits(), s)))
        })
    }
    #[inline(always)]
    fn lt(self, other: Self) -> Mask8 {
        compare(self, other, |a, b| simd!(_mm256_cmp_pd::<_CMP_LT_OQ>(a, b)))
    }
    #[inline(always)]
    fn ge(self, other: Self) -> Mask8 {
        compare(self, other, |a, b| simd!(_mm256_cmp_pd::<_CMP_GE_OQ>(a, b)))
    }
    #[inline(always)]
    fn gt(self, other: Self) -> Mask8 {
        compare(self, other, |a, b| simd!(_mm256_cmp_pd::<_CMP_GT_OQ>(a, b)))
    }
    #[inline(always)]
    fn ne(self, other: Self) -> Mask8 {
        // Unordered or unequal, as `!=` on f64.
        compare(self, other, |a, b| {
            simd!(_mm256_cmp_pd::<_CMP_NEQ_UQ>(a, b))
        })
    }
    #[inline(always)]
    fn select(mask: Mask8, yes: Self, no: Self) -> Self {
        F64x8(
            simd!(_mm256_blendv_pd(no.0, yes.0, mask.0)),
            simd!(_mm256_blendv_pd(no.1, yes.1, mask.1)),
        )
    }
    #[inline(always)]
    fn all(mask: Mask8) -> bool {
        bits(mask) == u8::MAX
    }
    #[inline(always)]
    fn none(mask: Mask8) -> bool {
        // Whether no sign bit is set in either half.
        simd!(_mm256_testz_pd(mask.0, mask.0) & _mm256_testz_pd(mask.1, mask.1)) == 1
    }
}

/// Whether lane `l` of `mask` holds.
#[inline(always)]
pub fn lane(mask: Mask8, l: usize) -> bool {
    bits(mask) & (1 << l) != 0
}

/// The lanes `mask` holds in as bits, lane `l` at bit `l`.
#[inline(always)]
pub fn bits(mask: Mask8) -> u8 {
    let low = simd!(_mm256_movemask_pd(mask.0));
    let high = simd!(_mm256_movemask_pd(mask.1));
    (low | high << 4) as u8
}
