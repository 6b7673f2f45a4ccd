//! Numbers the pair loops compute with: one `f64`, or a [`Wide`] number, eight of them
//! side by side, one per slot of a chunk. Each pair formula (kernel, viscosity, pressure terms)
//! is written once, generic over [`Real`], and the loops evaluate it on single slots and
//! on chunks of eight alike.
//!
//! Every operation of a [`Wide`] number is the IEEE operation of `f64` lane by lane,
//! with the same results bit for bit: $a + b$, $a - b$, $a b$, $a / b$ rounded once, `max`
//! and `min` with the semantics of [`f64::max`] and [`f64::min`] (a NaN operand yields the
//! other; for $\pm 0$, which `f64::max` leaves unspecified, the lowering LLVM uses on
//! x86 is copied, so the pair loops keep signed zeros out of the sign of any result),
//! `copysign` and `abs` on the sign bit. Which of them a slot goes through, and which
//! form of [`Wide`] a run uses, therefore does not change a result.
//!
//! One binary holds three forms ([`LaneForm`]) and picks one at run time from the
//! processor's features ([`LaneForm::chosen`]): one AVX-512 register, which LLVM's own
//! vectoriser does not use on Intel processors (it prefers 256-bit vectors there); two
//! AVX2 registers, with the masks kept in registers (the array form's masks are arrays
//! of `bool`, which LLVM packs and unpacks around every select); or an array that LLVM
//! vectorises as the build's baseline allows. The loops are generic over [`Wide`] and
//! `#[inline(always)]` down to the lanes' intrinsics; [`LaneForm::run`] runs them inside a
//! function compiled with the form's instructions (`#[target_feature]`), so that each
//! loop is compiled once per form, and none needs the build to target the processor.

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

/// The slots `i .. i + 8`, one per lane of a [`Wide`] number (a slot in the scalar case).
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

/// Lanes of a [`Wide`] number.
pub const LANES: usize = 8;

/// Eight numbers side by side, one per slot of a chunk: a [`Real`] with the operations
/// the loops need of a whole chunk. Each [`LaneForm`] is one type of it; the loops are
/// generic over it and [`LaneForm::run`] runs them with the form chosen at run time.
pub trait Wide: Real + Send + Sync {
    /// The eight numbers of `values`.
    fn load(values: &[f64; LANES]) -> Self;
    /// Writes the eight lanes to `out`.
    fn store(self, out: &mut [f64; LANES]);
    /// The lanes with the first one replaced by `f` of it.
    fn map_first(self, f: impl FnOnce(f64) -> f64) -> Self;
    /// The sum of the lanes as a tree, in a fixed order:
    /// $((l_0 + l_4) + (l_2 + l_6)) + ((l_1 + l_5) + (l_3 + l_7))$.
    fn sum_tree(self) -> f64;
    /// Whether `mask` holds in lane `l`.
    fn lane(mask: Self::Mask, l: usize) -> bool;
    /// The lanes where `mask` holds, lane `l` as bit `l`.
    fn bits(mask: Self::Mask) -> u8;
}

/// Implements [`Wide`] for a form's `F64x8` by its inherent methods and its module's
/// `lane` and `bits`.
macro_rules! wide_by_inherent_methods {
    ($form:ident) => {
        impl $crate::lanes::Wide for $form::F64x8 {
            #[inline(always)]
            fn load(values: &[f64; LANES]) -> Self {
                $form::F64x8::load(values)
            }
            #[inline(always)]
            fn store(self, out: &mut [f64; LANES]) {
                $form::F64x8::store(self, out)
            }
            #[inline(always)]
            fn map_first(self, f: impl FnOnce(f64) -> f64) -> Self {
                $form::F64x8::map_first(self, f)
            }
            #[inline(always)]
            fn sum_tree(self) -> f64 {
                $form::F64x8::sum_tree(self)
            }
            #[inline(always)]
            fn lane(mask: Self::Mask, l: usize) -> bool {
                $form::lane(mask, l)
            }
            #[inline(always)]
            fn bits(mask: Self::Mask) -> u8 {
                $form::bits(mask)
            }
        }
    };
}

/// [`Wide`] as an array of eight `f64`, lane by lane: every processor has it, and LLVM
/// vectorises it as wide as the build's baseline allows.
pub mod portable;
wide_by_inherent_methods!(portable);

/// [`Wide`] as two AVX2 registers. Its values exist only inside code that
/// [`LaneForm::run`] runs for [`LaneForm::Avx2`], on a processor that has AVX2.
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx2;
#[cfg(target_arch = "x86_64")]
wide_by_inherent_methods!(avx2);

/// [`Wide`] as one AVX-512 register. Its values exist only inside code that
/// [`LaneForm::run`] runs for [`LaneForm::Avx512`], on a processor that has AVX-512F.
#[cfg(target_arch = "x86_64")]
pub(crate) mod avx512;
#[cfg(target_arch = "x86_64")]
wide_by_inherent_methods!(avx512);

/// The forms of [`Wide`] one binary holds, of which one is chosen at run time: the
/// widest the processor has ([`LaneForm::best`]), unless the environment variable
/// `SPH1D_LANES` names another ([`LaneForm::from_environment`]). Every form gives the same
/// results bit for bit (each operation is the IEEE operation of `f64`, lane by lane).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LaneForm {
    /// One 512-bit register (x86-64 with AVX-512F).
    Avx512,
    /// Two 256-bit registers (x86-64 with AVX2).
    Avx2,
    /// An array of eight `f64` (any processor).
    Portable,
}

/// The environment variable that forces a lane form (`avx512`, `avx2` or `portable`).
pub const LANES_VARIABLE: &str = "SPH1D_LANES";

/// Why `SPH1D_LANES` cannot be used.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LaneFormError {
    /// It names no form.
    #[error("{LANES_VARIABLE}={0:?} names no lane form: use avx512, avx2 or portable")]
    Unknown(String),
    /// It names a form this processor lacks.
    #[error(
        "{LANES_VARIABLE}={} needs a processor with {}, which this one is not; its forms are {}",
        .0.name(), .0.needs(), LaneForm::supported_names()
    )]
    Unsupported(LaneForm),
}

impl LaneForm {
    /// Every form, widest first.
    pub const ALL: [LaneForm; 3] = [LaneForm::Avx512, LaneForm::Avx2, LaneForm::Portable];

    /// The form's name: `avx512`, `avx2` or `portable` (the values of `SPH1D_LANES`).
    pub fn name(self) -> &'static str {
        match self {
            LaneForm::Avx512 => "avx512",
            LaneForm::Avx2 => "avx2",
            LaneForm::Portable => "portable",
        }
    }

    /// What the processor needs for the form.
    fn needs(self) -> &'static str {
        match self {
            LaneForm::Avx512 => "x86-64 AVX-512F",
            LaneForm::Avx2 => "x86-64 AVX2",
            LaneForm::Portable => "nothing",
        }
    }

    /// The form named `name` ([`LaneForm::name`]).
    pub fn parse(name: &str) -> Option<LaneForm> {
        LaneForm::ALL.into_iter().find(|form| form.name() == name)
    }

    /// Whether this processor can run the form.
    #[inline]
    pub fn is_supported(self) -> bool {
        match self {
            #[cfg(target_arch = "x86_64")]
            LaneForm::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(target_arch = "x86_64")]
            LaneForm::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            LaneForm::Portable => true,
            #[allow(unreachable_patterns)]
            _ => false,
        }
    }

    /// The forms this processor can run, widest first.
    pub fn supported() -> impl Iterator<Item = LaneForm> {
        LaneForm::ALL.into_iter().filter(|form| form.is_supported())
    }

    /// "avx512, avx2, portable": the supported forms' names.
    fn supported_names() -> String {
        LaneForm::supported()
            .map(LaneForm::name)
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The widest form this processor can run.
    pub fn best() -> LaneForm {
        LaneForm::supported().next().unwrap_or(LaneForm::Portable)
    }

    /// The form `SPH1D_LANES` asks for (unset or empty: `None`), checked against the
    /// processor.
    pub fn from_environment() -> Result<Option<LaneForm>, LaneFormError> {
        let Some(value) = std::env::var_os(LANES_VARIABLE) else {
            return Ok(None);
        };
        let value = value.to_string_lossy();
        if value.is_empty() {
            return Ok(None);
        }
        let form = LaneForm::parse(&value).ok_or_else(|| LaneFormError::Unknown(value.into()))?;
        if !form.is_supported() {
            return Err(LaneFormError::Unsupported(form));
        }
        Ok(Some(form))
    }

    /// The form a run takes: `SPH1D_LANES`'s if it names one this processor has (the
    /// command line refuses any other, [`LaneForm::from_environment`]), else the best.
    /// Read once per process.
    pub fn chosen() -> LaneForm {
        static CHOSEN: std::sync::OnceLock<LaneForm> = std::sync::OnceLock::new();
        *CHOSEN.get_or_init(|| {
            LaneForm::from_environment()
                .ok()
                .flatten()
                .unwrap_or_else(LaneForm::best)
        })
    }

    /// `self`, after checking that the processor has it: a form it lacks would run
    /// instructions it does not have.
    #[inline]
    pub fn checked(self) -> LaneForm {
        assert!(
            self.is_supported(),
            "lane form {} is not supported here",
            self.name()
        );
        self
    }
}

/// A computation over lanes of any form: [`LaneForm::run`] runs it with the chosen one.
/// Its [`Lanewise::run`] must be `#[inline(always)]`, as must everything it calls that
/// computes on lanes, so that all of it is compiled into the function that enables the
/// form's instructions.
pub trait Lanewise {
    /// What the computation gives.
    type Output;
    /// The computation on the lanes of `W`.
    fn run<W: Wide>(self) -> Self::Output;
}

impl LaneForm {
    /// Runs `work` on the lanes of this form (checked against the processor), compiled
    /// with the form's instructions: the one dispatch from the form chosen at run time to
    /// the loops, which are generic over [`Wide`] and `#[inline(always)]` all the way down,
    /// so that each is compiled once per form.
    #[inline]
    pub fn run<T: Lanewise>(self, work: T) -> T::Output {
        match self.checked() {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `checked` found AVX-512F on this processor.
            LaneForm::Avx512 => unsafe { with_avx512(work) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `checked` found AVX2 on this processor.
            LaneForm::Avx2 => unsafe { with_avx2(work) },
            _ => work.run::<portable::F64x8>(),
        }
    }
}

/// `work` on [`avx512::F64x8`], compiled with the AVX-512 instructions enabled (the
/// `#[inline(always)]` code it calls with them).
///
/// # Safety
/// The processor must have AVX-512F ([`LaneForm::is_supported`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn with_avx512<T: Lanewise>(work: T) -> T::Output {
    work.run::<avx512::F64x8>()
}

/// `work` on [`avx2::F64x8`], compiled with the AVX2 instructions enabled.
///
/// # Safety
/// The processor must have AVX2 ([`LaneForm::is_supported`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn with_avx2<T: Lanewise>(work: T) -> T::Output {
    work.run::<avx2::F64x8>()
}

#[cfg(test)]
mod tests;
