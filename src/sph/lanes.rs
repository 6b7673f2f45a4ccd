//! Numbers the pair loops compute with: one `f64`, or [`F64x8`], eight of them side by
//! side, one per slot of a chunk. Each pair formula (kernel, viscosity, pressure terms)
//! is written once, generic over [`Real`], and the loops evaluate it on single slots and
//! on chunks of eight alike.
//!
//! Every operation of [`F64x8`] is the IEEE operation of `f64` lane by lane, with the
//! same results bit for bit: $a + b$, $a - b$, $a b$, $a / b$ rounded once, `max` and
//! `min` with the semantics of [`f64::max`] and [`f64::min`] (a NaN operand yields the
//! other; for $\pm 0$, which `f64::max` leaves unspecified, the lowering LLVM uses on
//! x86 is copied, so the pair loops keep signed zeros out of the sign of any result),
//! `copysign` and `abs` on the sign bit. Which of the two a slot goes through
//! therefore does not change a result. Built for a processor with AVX-512 (the native
//! build of `.cargo/config.toml` on such a machine), [`F64x8`] is one 512-bit register,
//! which LLVM's own vectoriser does not use on Intel processors (it prefers 256-bit
//! vectors there); otherwise it is an array that LLVM vectorises as wide as the
//! processor allows.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// A number, or a vector of numbers, the pair formulas are evaluated on.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The outcome of a comparison, lane by lane.
    type Mask: Copy
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + Not<Output = Self::Mask>;

    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// `values[start]`, and for eight lanes the seven after it.
    fn load_from(values: &[f64], start: usize) -> Self;
    /// Writes `values[start]`, and for eight lanes the seven after it.
    fn store_to(self, values: &mut [f64], start: usize);
    /// [`f64::sqrt`], correctly rounded.
    fn sqrt(self) -> Self;
    /// [`f64::max`], lane by lane.
    fn max(self, other: Self) -> Self;
    /// [`f64::min`], lane by lane.
    fn min(self, other: Self) -> Self;
    /// $\max(x, 0)$ as x86's `maxpd` with 0 first has it, `if 0 > x { 0 } else { x }`:
    /// one instruction, and a NaN stays NaN (where [`Real::max`] would give 0).
    fn positive_part(self) -> Self;
    /// `if self > other { self } else { other }`, x86's `maxpd`: one instruction. The
    /// same as [`Real::max`] for numbers; a NaN `other` stays NaN (a NaN `self` gives
    /// `other`).
    fn larger(self, other: Self) -> Self;
    /// `if self < other { self } else { other }`, x86's `minpd`: [`Real::min`] for
    /// numbers, in one instruction.
    fn smaller(self, other: Self) -> Self;
    /// $|x|$.
    fn abs(self) -> Self;
    /// [`f64::copysign`]: the magnitude of `self` with the sign of `sign`.
    fn copysign(self, sign: Self) -> Self;
    /// `self < other`.
    fn lt(self, other: Self) -> Self::Mask;
    /// `self >= other`.
    fn ge(self, other: Self) -> Self::Mask;
    /// `self > other`.
    fn gt(self, other: Self) -> Self::Mask;
    /// `self != other`.
    fn ne(self, other: Self) -> Self::Mask;
    /// `yes` where `mask` holds, `no` elsewhere.
    fn select(mask: Self::Mask, yes: Self, no: Self) -> Self;
    /// Whether `mask` holds in every lane.
    fn all(mask: Self::Mask) -> bool;
    /// Whether `mask` holds in no lane.
    fn none(mask: Self::Mask) -> bool;
}

/// Which slot a pair formula's own particle is, for the per-slot numbers it reads: one
/// slot (`usize`), the same for every lane, or [`Lanes`], one slot per lane.
pub trait SlotIndex: Copy {
    /// The own slot's entry of `values`: `values[i]` in every lane, or `values[i + l]` in
    /// lane `l`.
    fn value_in<R: Real>(self, values: &[f64]) -> R;
}

impl SlotIndex for usize {
    #[inline(always)]
    fn value_in<R: Real>(self, values: &[f64]) -> R {
        R::splat(values[self])
    }
}

/// The slots `i .. i + 8`, one per lane of an [`F64x8`] (a slot in the scalar case).
#[derive(Clone, Copy, Debug)]
pub struct Lanes(pub usize);

impl SlotIndex for Lanes {
    #[inline(always)]
    fn value_in<R: Real>(self, values: &[f64]) -> R {
        R::load_from(values, self.0)
    }
}

/// [`Real::positive_part`] of one number.
#[inline(always)]
fn positive_part(x: f64) -> f64 {
    if 0.0 > x {
        0.0
    } else {
        x
    }
}

/// [`Real::larger`] of two numbers.
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// [`Real::smaller`] of two numbers.
#[inline(always)]
fn smaller(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

impl Real for f64 {
    type Mask = bool;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn load_from(values: &[f64], start: usize) -> Self {
        values[start]
    }
    #[inline(always)]
    fn store_to(self, values: &mut [f64], start: usize) {
        values[start] = self;
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
    #[inline(always)]
    fn positive_part(self) -> Self {
        positive_part(self)
    }
    #[inline(always)]
    fn larger(self, other: Self) -> Self {
        larger(self, other)
    }
    #[inline(always)]
    fn smaller(self, other: Self) -> Self {
        smaller(self, other)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    fn ge(self, other: Self) -> bool {
        self >= other
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn ne(self, other: Self) -> bool {
        self != other
    }
    #[inline(always)]
    fn select(mask: bool, yes: Self, no: Self) -> Self {
        if mask {
            yes
        } else {
            no
        }
    }
    #[inline(always)]
    fn all(mask: bool) -> bool {
        mask
    }
    #[inline(always)]
    fn none(mask: bool) -> bool {
        !mask
    }
}

/// Lanes of an [`F64x8`].
pub const LANES: usize = 8;

#[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
mod wide {
    //! [`F64x8`] as one AVX-512 register.

    use std::arch::x86_64::*;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    use super::{Real, LANES};

    /// Evaluates AVX-512 intrinsics.
    // SAFETY: this module is compiled only where the whole crate is built with AVX-512F
    // (the `cfg` above), so every instruction the intrinsics emit exists on the machine
    // the crate runs on, and they read and write registers only.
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
}

#[cfg(not(all(target_arch = "x86_64", target_feature = "avx512f")))]
mod wide {
    //! [`F64x8`] as an array, lane by lane.

    use std::ops::{Add, BitAnd, BitAndAssign, BitOr, Div, Mul, Neg, Not, Sub};

    use super::{Real, LANES};

    /// Eight `f64`.
    #[derive(Clone, Copy, Debug)]
    pub struct F64x8([f64; LANES]);

    /// Which lanes a comparison holds in.
    #[derive(Clone, Copy, Debug)]
    pub struct Mask8([bool; LANES]);

    impl BitAnd for Mask8 {
        type Output = Self;
        #[inline(always)]
        fn bitand(self, other: Self) -> Self {
            Mask8(std::array::from_fn(|l| self.0[l] & other.0[l]))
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
            Mask8(std::array::from_fn(|l| self.0[l] | other.0[l]))
        }
    }

    impl Not for Mask8 {
        type Output = Self;
        #[inline(always)]
        fn not(self) -> Self {
            Mask8(self.0.map(|m| !m))
        }
    }

    #[inline(always)]
    fn map(a: F64x8, f: impl Fn(f64) -> f64) -> F64x8 {
        F64x8(std::array::from_fn(|l| f(a.0[l])))
    }

    #[inline(always)]
    fn zip(a: F64x8, b: F64x8, f: impl Fn(f64, f64) -> f64) -> F64x8 {
        F64x8(std::array::from_fn(|l| f(a.0[l], b.0[l])))
    }

    #[inline(always)]
    fn compare(a: F64x8, b: F64x8, f: impl Fn(f64, f64) -> bool) -> Mask8 {
        Mask8(std::array::from_fn(|l| f(a.0[l], b.0[l])))
    }

    impl F64x8 {
        /// The eight numbers of `values`.
        #[inline(always)]
        pub fn load(values: &[f64; LANES]) -> Self {
            F64x8(*values)
        }

        /// Writes the eight lanes to `out`.
        #[inline(always)]
        pub fn store(self, out: &mut [f64; LANES]) {
            *out = self.0;
        }

        /// The lanes with the first one replaced by `f` of it.
        #[inline(always)]
        pub fn map_first(mut self, f: impl FnOnce(f64) -> f64) -> Self {
            self.0[0] = f(self.0[0]);
            self
        }

        /// The sum of the lanes as a tree, in a fixed order:
        /// $((l_0 + l_4) + (l_2 + l_6)) + ((l_1 + l_5) + (l_3 + l_7))$.
        #[inline(always)]
        pub fn sum_tree(self) -> f64 {
            let l = self.0;
            ((l[0] + l[4]) + (l[2] + l[6])) + ((l[1] + l[5]) + (l[3] + l[7]))
        }
    }

    impl Add for F64x8 {
        type Output = Self;
        #[inline(always)]
        fn add(self, other: Self) -> Self {
            zip(self, other, |a, b| a + b)
        }
    }

    impl Sub for F64x8 {
        type Output = Self;
        #[inline(always)]
        fn sub(self, other: Self) -> Self {
            zip(self, other, |a, b| a - b)
        }
    }

    impl Mul for F64x8 {
        type Output = Self;
        #[inline(always)]
        fn mul(self, other: Self) -> Self {
            zip(self, other, |a, b| a * b)
        }
    }

    impl Div for F64x8 {
        type Output = Self;
        #[inline(always)]
        fn div(self, other: Self) -> Self {
            zip(self, other, |a, b| a / b)
        }
    }

    impl Neg for F64x8 {
        type Output = Self;
        #[inline(always)]
        fn neg(self) -> Self {
            map(self, |a| -a)
        }
    }

    impl Real for F64x8 {
        type Mask = Mask8;

        #[inline(always)]
        fn splat(x: f64) -> Self {
            F64x8([x; LANES])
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
            map(self, f64::sqrt)
        }
        #[inline(always)]
        fn max(self, other: Self) -> Self {
            zip(self, other, f64::max)
        }
        #[inline(always)]
        fn min(self, other: Self) -> Self {
            zip(self, other, f64::min)
        }
        #[inline(always)]
        fn positive_part(self) -> Self {
            map(self, super::positive_part)
        }
        #[inline(always)]
        fn larger(self, other: Self) -> Self {
            zip(self, other, super::larger)
        }
        #[inline(always)]
        fn smaller(self, other: Self) -> Self {
            zip(self, other, super::smaller)
        }
        #[inline(always)]
        fn abs(self) -> Self {
            map(self, f64::abs)
        }
        #[inline(always)]
        fn copysign(self, sign: Self) -> Self {
            zip(self, sign, f64::copysign)
        }
        #[inline(always)]
        fn lt(self, other: Self) -> Mask8 {
            compare(self, other, |a, b| a < b)
        }
        #[inline(always)]
        fn ge(self, other: Self) -> Mask8 {
            compare(self, other, |a, b| a >= b)
        }
        #[inline(always)]
        fn gt(self, other: Self) -> Mask8 {
            compare(self, other, |a, b| a > b)
        }
        #[inline(always)]
        fn ne(self, other: Self) -> Mask8 {
            compare(self, other, |a, b| a != b)
        }
        #[inline(always)]
        fn select(mask: Mask8, yes: Self, no: Self) -> Self {
            F64x8(std::array::from_fn(|l| {
                if mask.0[l] {
                    yes.0[l]
                } else {
                    no.0[l]
                }
            }))
        }
        #[inline(always)]
        fn all(mask: Mask8) -> bool {
            mask.0.iter().all(|&m| m)
        }
        #[inline(always)]
        fn none(mask: Mask8) -> bool {
            !mask.0.iter().any(|&m| m)
        }
    }

    /// Whether lane `l` of `mask` holds.
    #[inline(always)]
    pub fn lane(mask: Mask8, l: usize) -> bool {
        mask.0[l]
    }

    /// The lanes `mask` holds in as bits, lane `l` at bit `l`.
    #[inline(always)]
    pub fn bits(mask: Mask8) -> u8 {
        mask.0
            .iter()
            .enumerate()
            .fold(0, |bits, (l, &m)| bits | (u8::from(m) << l))
    }
}

pub use wide::{bits, lane, F64x8, Mask8};

#[cfg(test)]
mod tests {
    use super::*;

    fn lanes(v: F64x8) -> [f64; LANES] {
        let mut out = [0.0; LANES];
        v.store(&mut out);
        out
    }

    /// Every operation of the eight lanes gives the bits of the `f64` one, including
    /// NaN, signed zeros and infinities.
    #[test]
    fn every_lane_operation_matches_f64_bit_for_bit() {
        let specials = [
            0.0,
            -0.0,
            1.5,
            -2.25,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1e-310,
            -3.0e300,
            7.0,
        ];
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        for (s, &b) in specials.iter().enumerate() {
            let a: [f64; LANES] = std::array::from_fn(|l| specials[(l + s) % specials.len()]);
            let (va, vb) = (F64x8::load(&a), F64x8::splat(b));
            type Binary = fn(f64, f64) -> f64;
            let checks: [(&str, F64x8, Binary); 7] = [
                ("add", va + vb, |x, y| x + y),
                ("sub", va - vb, |x, y| x - y),
                ("mul", va * vb, |x, y| x * y),
                ("div", va / vb, |x, y| x / y),
                ("max", va.max(vb), f64::max),
                ("min", va.min(vb), f64::min),
                ("copysign", va.copysign(vb), f64::copysign),
            ];
            for (name, got, op) in checks {
                for (l, g) in lanes(got).into_iter().enumerate() {
                    assert!(same(g, op(a[l], b)), "{name}({}, {b}) gave {g}", a[l]);
                }
            }
            let (neg, abs, sqrt) = (lanes(-va), lanes(va.abs()), lanes(va.sqrt()));
            let (larger, smaller) = (lanes(va.larger(vb)), lanes(va.smaller(vb)));
            for (l, &x) in a.iter().enumerate() {
                assert!(
                    same(larger[l], if x > b { x } else { b }),
                    "larger({x}, {b})"
                );
                assert!(
                    same(smaller[l], if x < b { x } else { b }),
                    "smaller({x}, {b})"
                );
                assert!(
                    same(larger[l], Real::larger(x, b)) && same(smaller[l], Real::smaller(x, b))
                );
            }
            let positive = lanes(va.positive_part());
            for (l, &x) in a.iter().enumerate() {
                assert!(
                    same(positive[l], Real::positive_part(x)),
                    "positive_part({x})"
                );
            }
            // Bit for bit `if 0 > x { 0 } else { x }`: NaN and -0 pass through.
            assert!(Real::positive_part(f64::NAN).is_nan());
            assert_eq!(Real::positive_part(-0.0f64).to_bits(), (-0.0f64).to_bits());
            assert_eq!(Real::positive_part(-2.0f64).to_bits(), 0.0f64.to_bits());
            let mut stored = [0.5; LANES + 2];
            va.store_to(&mut stored, 1);
            assert!((0..LANES).all(|l| same(stored[l + 1], a[l])));
            assert_eq!((stored[0], stored[LANES + 1]), (0.5, 0.5));
            let tree = ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]));
            assert!(same(va.sum_tree(), tree), "sum_tree of {a:?}");
            let first = lanes(va.map_first(|x| x * b));
            assert!(same(first[0], a[0] * b));
            assert!((1..LANES).all(|l| same(first[l], a[l])));
            assert!((0..LANES).all(|l| same(lanes(F64x8::load_from(&a, 0))[l], a[l])));
            let chosen = lanes(F64x8::select(va.lt(vb), va, vb));
            let masks = [va.lt(vb), va.ge(vb), va.gt(vb), va.ne(vb)];
            for l in 0..LANES {
                assert_eq!((-a[l]).to_bits(), neg[l].to_bits());
                assert_eq!(a[l].abs().to_bits(), abs[l].to_bits());
                assert!(same(a[l].sqrt(), sqrt[l]), "sqrt({})", a[l]);
                let expected = if a[l] < b { a[l] } else { b };
                assert!(same(chosen[l], expected));
            }
            let expected = [
                a.map(|x| x < b),
                a.map(|x| x >= b),
                a.map(|x| x > b),
                a.map(|x| x != b),
            ];
            let (lt, ge) = (va.lt(vb), va.ge(vb));
            for (l, &x) in a.iter().enumerate() {
                assert_eq!(lane(lt | ge, l), x < b || x >= b);
                assert_eq!(
                    lane(!lt, l),
                    x.partial_cmp(&b) != Some(std::cmp::Ordering::Less)
                );
                assert_eq!(lane(!lt & ge, l), x >= b);
            }
            for (mask, expected) in masks.into_iter().zip(expected) {
                let got = lanes(F64x8::select(mask, F64x8::splat(1.0), F64x8::splat(0.0)));
                assert_eq!(got, expected.map(|e| if e { 1.0 } else { 0.0 }));
                assert!((0..LANES).all(|l| lane(mask, l) == expected[l]));
                let expected_bits = (0..LANES).fold(0u8, |b, l| b | (u8::from(expected[l]) << l));
                assert_eq!(bits(mask), expected_bits);
                assert_eq!(F64x8::all(mask), expected.iter().all(|&e| e));
                assert_eq!(F64x8::none(mask), !expected.iter().any(|&e| e));
            }
        }
    }
}
