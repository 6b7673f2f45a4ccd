//! What the force loop evaluates for a pair $(i, j)$: the per-slot factors it reads
//! instead of recomputing them per pair, and the pair's symmetric factors with slot
//! $i$'s side of its terms (equations in [`crate::sph::hydro`]).
//!
//! The pair interacts when $0 < r_{ij} < 2\max(h_i, h_j)$. Its factors are the kernel
//! derivatives $\partial_r W(r_{ij}, h_i)$ and $\partial_r W(r_{ij}, h_j)$, the direction
//! $x_{ij}/r_{ij} = \mathrm{sign}(x_{ij})$, $v_{ij}$ and $\Pi_{ij}$ (on $v_{ij}$ or on the
//! velocity difference the viscosity scale gives, [`PairViscosityScale`]); slot $i$'s
//! side is $(m_j F_{ij}, m_j H_{ij} v_{ij})$ of the pressure form ([`PairPressure::pair`])
//! and the signal velocity $c_i + c_j - 3\min(0, v_{ij} x_{ij}/r_{ij})$. Every factor is
//! symmetric in $(i, j)$ or changes sign with it exactly, so slot $j$'s side, from the
//! same factors with the roles swapped, is what a loop over the pair from $j$ would find.

use rayon::prelude::*;

use super::pressure::PairPressure;
use super::views::{ForceInput, Viscosity};
use super::viscosity::{PairGeometry, PairViscosityScale};
use crate::lanes::{Real, SlotIndex};
use crate::scheme::ConductivitySignal;
use crate::sph::kernel::{Kernel, SUPPORT};
use crate::sph::neighbors::SupportCounts;

/// Scratch of the force loop, owned by the caller and reused every step: the
/// per-particle factors each pair would otherwise recompute ($P_j/\rho_j^2$, or its grad-h
/// form, and $1/h_j$), and how far ahead of slot $i$ a pair can still interact (its
/// forward extent), for [`super::forces_into`]. A partitioned step keeps these columns
/// itself and fills them range by range ([`pressure_terms_of`],
/// [`SupportCounts::forward_extents_of`]).
#[derive(Clone, Debug, Default)]
pub struct ForceWorkspace {
    pressure_term: Vec<f64>,
    inverse_smoothing_length: Vec<f64>,
    forward_extent: Vec<u32>,
}

/// The per-slot factors the force loop reads, one entry per slot.
#[derive(Clone, Copy, Debug)]
pub struct ForceFactors<'a> {
    /// $P_i/\rho_i^2$, or its grad-h form ([`PairPressure::pressure_term`]).
    pub pressure_term: &'a [f64],
    /// $1/h_i$.
    pub inverse_smoothing_length: &'a [f64],
    /// How many slots ahead each slot's last possible partner lies, from the support
    /// counts ([`SupportCounts::forward_extents_of`]).
    pub forward_extent: &'a [u32],
}

impl ForceFactors<'_> {
    /// How many slots ahead slot `i`'s last possible partner lies.
    #[inline(always)]
    pub(super) fn forward_extent(&self, i: usize) -> usize {
        self.forward_extent[i] as usize
    }
}

/// Slots per block of the forward extents: each block looks `side` slots past its end,
/// so longer blocks cost less per slot (at k = 8, blocks of 4 slots made the extents 7 %
/// of a step).
pub const EXTENT_BLOCK: usize = 256;

/// The slots per block of [`SupportCounts::forward_extents_of`] for `n` slots looking
/// `side` ahead: [`EXTENT_BLOCK`] where the ring is long enough, half the widest support
/// otherwise (a block and the slots it looks past must fit in the ring).
pub fn extent_block(n: usize, side: usize) -> usize {
    if EXTENT_BLOCK + side < n {
        EXTENT_BLOCK
    } else {
        (side / 2).max(1)
    }
}

/// The pressure terms ([`PairPressure::pressure_term`]) and $1/h$ of the slots `first ..
/// first + pressure_term.len()`, from their pressures, densities and smoothing lengths
/// (`pressure`, `density` and `smoothing_length` of those slots).
#[inline(always)]
pub fn pressure_terms_of<G: PairPressure>(
    form: &G,
    first: usize,
    (pressure, density, smoothing_length): (&[f64], &[f64], &[f64]),
    pressure_term: &mut [f64],
    inverse_smoothing_length: &mut [f64],
) {
    for (s, (pt, ih)) in pressure_term
        .iter_mut()
        .zip(inverse_smoothing_length.iter_mut())
        .enumerate()
    {
        *pt = form.pressure_term(first + s, pressure[s], density[s]);
        *ih = 1.0 / smoothing_length[s];
    }
}

impl ForceWorkspace {
    /// Fills the factors of every slot of `input` and the forward extents of its support
    /// counts `counts`, over blocks of [`extent_block`] slots.
    pub(super) fn prepare<G: PairPressure>(
        &mut self,
        pressure: &G,
        input: &ForceInput,
        counts: &SupportCounts,
    ) {
        let n = input.position.len();
        let side = input.slots_per_side.min(n.saturating_sub(1) / 2);
        let block = extent_block(n, side);
        self.pressure_term.resize(n, 0.0);
        self.inverse_smoothing_length.resize(n, 0.0);
        self.forward_extent.resize(n, 0);
        self.pressure_term
            .par_chunks_mut(block)
            .zip(self.inverse_smoothing_length.par_chunks_mut(block))
            .zip(self.forward_extent.par_chunks_mut(block))
            .enumerate()
            .with_min_len((crate::PAR_MIN_LEN / block).max(1))
            .for_each(|(b, ((pressure_term, inverse_h), extent))| {
                let first = b * block;
                let slots = first..first + extent.len();
                let state = (
                    &input.pressure[slots.clone()],
                    &input.density[slots.clone()],
                    &input.smoothing_length[slots],
                );
                pressure_terms_of(pressure, first, state, pressure_term, inverse_h);
                counts.forward_extents_into(first, side, extent);
            });
    }

    /// The factors [`ForceWorkspace::prepare`] filled.
    pub(super) fn factors(&self) -> ForceFactors<'_> {
        ForceFactors {
            pressure_term: &self.pressure_term,
            inverse_smoothing_length: &self.inverse_smoothing_length,
            forward_extent: &self.forward_extent,
        }
    }
}

/// Whether a pair at distance `r` with smoothing lengths `h_i`, `h_j` interacts,
/// $0 < r < 2\max(h_i, h_j)$ (lane by lane): coincident particles do not.
#[inline(always)]
pub(super) fn interacts<R: Real>(r: R, h_i: R, h_j: R) -> R::Mask {
    r.lt(R::splat(SUPPORT) * h_i.larger(h_j)) & r.ne(R::splat(0.0))
}

/// A pair's factors (or eight pairs', lane by lane) and slot $i$'s side of its terms,
/// not yet masked by `interacts`.
pub(super) struct Pair<R: Real> {
    /// $x_{ij}$.
    pub dx: R,
    /// $0 < r_{ij} < 2\max(h_i, h_j)$.
    pub interacts: R::Mask,
    pub dw_i: R,
    pub dw_j: R,
    pub direction: R,
    pub vij: R,
    pub pi: R,
    pub pressure_term_j: R,
    /// $m_j F_{ij}$, $m_j H_{ij} v_{ij}$ and the signal velocity.
    pub force: R,
    pub heating: R,
    pub signal: R,
    /// With conductivity, the pair's conduction to particle $i$ and to particle $j$,
    /// $m_j X_{ij}$ and $-m_i X_{ij}$ (zero without).
    pub conduction: (R, R),
}

/// What the force loop adds to the pressure forces and viscosity, when a scene asks for
/// it: the artificial conductivity, folded into $du/dt$, and the sums of the
/// linear-exact velocity gradient that the viscosity switches need
/// ([`crate::sph::dissipation`]), each pair's terms to both of its particles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Extras {
    /// $\tfrac12\alpha_u$ and the signal velocity of the conductivity.
    pub conductivity: Option<(f64, ConductivitySignal)>,
    /// Which sums of the velocity gradient to add.
    pub gradient: GradientSums,
}

/// Which sums of the linear-exact velocity gradient
/// $(\partial_x v)_i = G_i / D_i$ the force loop adds, over each particle's own
/// support: $G_i = \sum_j m_j v_{ij}\,\partial_r W(r_{ij}, h_i)\,x_{ij}/r_{ij}$ (also
/// $-\rho_i(\nabla\cdot v)_i$) and $D_i = \sum_j m_j\,\partial_r W(r_{ij}, h_i)\,r_{ij}$.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GradientSums {
    /// None.
    #[default]
    None,
    /// $G_i$ (the Morris & Monaghan switch).
    Numerator,
    /// $G_i$ and $D_i$ (the Cullen & Dehnen switch).
    WithNorm,
}

/// What evaluating a pair reads: the kernel, the viscosity and its scale, the state and
/// the per-slot factors.
pub(super) struct Pairs<'a, K, S, G> {
    pub kernel: &'a K,
    pub viscosity: Viscosity,
    pub scale: &'a S,
    pub input: &'a ForceInput<'a>,
    pub factors: &'a ForceFactors<'a>,
    pub extras: Extras,
    pub pressure: std::marker::PhantomData<G>,
}

impl<K: Kernel, S: PairViscosityScale, G: PairPressure> Pairs<'_, K, S, G> {
    /// The pair of slot `i` with slot `j` (or with the eight slots from `j` on; `i` one
    /// slot, or eight with [`crate::lanes::Lanes`]), for slots `j` ahead of slot `i`
    /// (`x_ij < 0` wherever the pair interacts: the force loop walks forward), so that
    /// the direction is $-1$ without looking.
    #[inline(always)]
    pub fn pair<R: Real, I: SlotIndex>(&self, i: I, j: usize) -> Pair<R> {
        let (kernel, viscosity, scale) = (self.kernel, &self.viscosity, self.scale);
        let (input, factors) = (self.input, self.factors);
        let xj = R::load_from(input.position, j);
        let hj = R::load_from(input.smoothing_length, j);
        let cj = R::load_from(input.sound_speed, j);
        let rhoj = R::load_from(input.density, j);
        let pressure_term_j = R::load_from(factors.pressure_term, j);
        let inverse_hj = R::load_from(factors.inverse_smoothing_length, j);
        let own_h = i.value_in::<R>(input.smoothing_length);
        let own_inverse_h = i.value_in::<R>(factors.inverse_smoothing_length);
        let (own_c, own_rho) = (
            i.value_in::<R>(input.sound_speed),
            i.value_in::<R>(input.density),
        );
        let zero = R::splat(0.0);
        let dx = crate::sph::neighbors::periodic_separation(
            i.value_in(input.position),
            xj,
            input.length,
        );
        let r = dx.abs();
        // w' vanishes beyond both supports on its own (up to rounding of q at the edge),
        // so the kernel needs no support test.
        let interacts = interacts(r, own_h, hj);
        let dw_i = kernel.dw(r * own_inverse_h) * (own_inverse_h * own_inverse_h);
        let dw_j = kernel.dw(r * inverse_hj) * (inverse_hj * inverse_hj);
        let direction = R::splat(-1.0);
        let vij = i.value_in::<R>(input.velocity) - R::load_from(input.velocity, j);
        // v_ij, or the reconstructed one (dissipation.rs); the heating keeps v_ij.
        let geometry = PairGeometry {
            dx,
            r,
            h_i: own_h,
            h_j: hj,
        };
        let approach = scale.viscous_velocity_difference(i, j, vij, &geometry) * dx;
        let half = R::splat(0.5);
        let rho_mean = half * (own_rho + rhoj);
        let pi = scale.scale::<R, I>(i, j)
            * viscosity.pi(
                approach,
                r,
                half * (own_h + hj),
                half * (own_c + cj),
                rho_mean,
            );
        let mass_j = R::load_from(input.mass, j);
        let (force, heating) = G::pair(
            mass_j,
            i.value_in(factors.pressure_term),
            pressure_term_j,
            pi,
            dw_i,
            dw_j,
            direction,
            vij,
        );
        let signal = own_c + cj - R::splat(3.0) * (vij * direction).smaller(zero);
        let conduction = match self.extras.conductivity {
            None => (zero, zero),
            Some((half_alpha_u, kind)) => {
                // X_ij = alpha_u/2 v^u_ij (u_i - u_j) dW/dr averaged / rho_ij.
                let signal = match kind {
                    ConductivitySignal::Pressure => {
                        let pj = R::load_from(input.pressure, j);
                        ((i.value_in::<R>(input.pressure) - pj).abs() / rho_mean).sqrt()
                    }
                    ConductivitySignal::Velocity => (-(vij * direction)).max(zero),
                };
                let du =
                    i.value_in::<R>(input.specific_energy) - R::load_from(input.specific_energy, j);
                let x = R::splat(half_alpha_u) * signal * du * (half * (dw_i + dw_j)) / rho_mean;
                (mass_j * x, -(i.value_in::<R>(input.mass) * x))
            }
        };
        Pair {
            dx,
            interacts,
            dw_i,
            dw_j,
            direction,
            vij,
            pi,
            pressure_term_j,
            force,
            heating,
            signal,
            conduction,
        }
    }
}
