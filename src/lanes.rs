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
//! vectors there); built for one with AVX2, two 256-bit registers, with the masks kept
//! in registers (the array form's masks are arrays of `bool`, which LLVM packs and
//! unpacks around every select); otherwise it is an array that LLVM vectorises as wide
//! as the processor allows.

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

/// Whether [`F64x8`] is one AVX-512 register: where the crate is built with AVX-512F,
/// unless `--cfg sph1d_portable_lanes` asks for the array form (which CI also tests on
/// such machines; the results are the same bit for bit).
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx512f",
    not(sph1d_portable_lanes)
))]
mod avx512;
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx512f",
    not(sph1d_portable_lanes)
))]
use avx512 as wide;

/// [`F64x8`] as two AVX2 registers: where the crate is built with AVX2 but not
/// AVX-512F, unless `--cfg sph1d_portable_lanes` asks for the array form.
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    not(target_feature = "avx512f"),
    not(sph1d_portable_lanes)
))]
mod avx2;
#[cfg(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    not(target_feature = "avx512f"),
    not(sph1d_portable_lanes)
))]
use avx2 as wide;

/// [`F64x8`] as an array of eight `f64`, lane by lane: everywhere else. Built for the
/// tests everywhere, which compare the other forms with it.
#[cfg(any(
    test,
    not(all(
        target_arch = "x86_64",
        any(target_feature = "avx512f", target_feature = "avx2"),
        not(sph1d_portable_lanes)
    ))
))]
mod portable;
#[cfg(not(all(
    target_arch = "x86_64",
    any(target_feature = "avx512f", target_feature = "avx2"),
    not(sph1d_portable_lanes)
)))]
use portable as wide;

/// Which form [`F64x8`] takes in this build: `"AVX-512"`, `"AVX2"` or `"portable"`.
pub const FORM: &str = if cfg!(all(
    target_arch = "x86_64",
    target_feature = "avx512f",
    not(sph1d_portable_lanes)
)) {
    "AVX-512"
} else if cfg!(all(
    target_arch = "x86_64",
    target_feature = "avx2",
    not(sph1d_portable_lanes)
)) {
    "AVX2"
} else {
    "portable"
};

pub use wide::{bits, lane, F64x8, Mask8};

#[cfg(test)]
mod tests;
