//! The viscosity scales of the force loop: the factor multiplying $\Pi_{ij}$ of a pair
//! ([`super::Viscosity::pi`]) and the velocity difference it is evaluated on, chosen at
//! compile time so that each has its own loop: [`ConstantViscosity`] (a compile-time
//! 1), [`SwitchedViscosity`] ($\bar\alpha_{ij}/\alpha_{\max}$ of the per-particle
//! $\alpha_i$ of a switch, [`crate::sph::dissipation`]), and the reconstructed velocities
//! of [`crate::sph::dissipation::Reconstructed`].

use crate::lanes::{Real, SlotIndex};

/// The viscosity coefficient of a pair, relative to the constant one: how the force loop
/// sees the switch. The constant case is a separate type, so its loop multiplies by a
/// compile-time 1.
pub trait PairViscosityScale: Copy + Send + Sync {
    /// The factor multiplying $\Pi_{ij}$ for slots `i` and `j`.
    /// Generic over [`Real`]: for eight lanes, slots `j .. j + 8` (and `i` one slot or,
    /// as [`crate::lanes::Lanes`], eight).
    fn scale<R: Real, I: SlotIndex>(&self, i: I, j: usize) -> R;

    /// The velocity difference $\Pi_{ij}$ is evaluated on: $v_{ij}$ itself, or the
    /// reconstructed $\tilde v_{ij}$ of [`crate::sph::dissipation::Reconstructed`].
    #[inline(always)]
    fn viscous_velocity_difference<R: Real, I: SlotIndex>(
        &self,
        _i: I,
        _j: usize,
        vij: R,
        _pair: &PairGeometry<R>,
    ) -> R {
        vij
    }
}

/// What the reconstruction needs of a pair besides its slots: $x_{ij}$, $r_{ij}$, $h_i$
/// and $h_j$ (one pair, or eight lane by lane).
#[derive(Clone, Copy, Debug)]
pub struct PairGeometry<R> {
    /// $x_{ij} = x_i - x_j$, periodic.
    pub dx: R,
    /// $r_{ij} = |x_{ij}|$.
    pub r: R,
    /// $h_i$.
    pub h_i: R,
    /// $h_j$.
    pub h_j: R,
}

/// Constant $\alpha$, $\beta$: the factor is 1.
#[derive(Clone, Copy, Debug, Default)]
pub struct ConstantViscosity;

impl PairViscosityScale for ConstantViscosity {
    #[inline(always)]
    fn scale<R: Real, I: SlotIndex>(&self, _i: I, _j: usize) -> R {
        R::splat(1.0)
    }
}

/// Per-particle $\alpha_i$ of the switch: the factor is $\bar\alpha_{ij}/\alpha_{\max}$.
#[derive(Clone, Copy, Debug)]
pub struct SwitchedViscosity<'a> {
    /// $\alpha_i$ of every slot.
    pub alpha: &'a [f64],
    /// $1 / (2\alpha_{\max})$.
    pub half_inverse_alpha_max: f64,
}

impl PairViscosityScale for SwitchedViscosity<'_> {
    #[inline(always)]
    fn scale<R: Real, I: SlotIndex>(&self, i: I, j: usize) -> R {
        (i.value_in::<R>(self.alpha) + R::load_from(self.alpha, j))
            * R::splat(self.half_inverse_alpha_max)
    }
}
