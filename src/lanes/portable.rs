//! [`crate::lanes::Wide`] as an array, lane by lane.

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
