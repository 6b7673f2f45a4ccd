//! The viscosity switches' step as a run takes it: $\alpha_i$ from the sums of the
//! velocity gradient that the force loop adds pair by pair (each pair evaluated once,
//! its terms to both particles: [`crate::sph::hydro::GradientSums`]),
//! $$G_i = \sum_j m_j v_{ij}\,\partial_r W(r_{ij}, h_i)\,\frac{x_{ij}}{r_{ij}}, \qquad
//! D_i = \sum_j m_j\,\partial_r W(r_{ij}, h_i)\,r_{ij},$$
//! so that $(\nabla\cdot v)_i = -G_i/\rho_i$ (Morris & Monaghan) and
//! $(\partial_x v)_i = G_i/D_i$ (Cullen & Dehnen). Cullen & Dehnen's rate also needs
//! $(\partial_x a)_i = A_i/D_i$ of the accelerations of the same force pass,
//! $$A_i = \sum_j m_j a_{ij}\,\partial_r W(r_{ij}, h_i)\,\frac{x_{ij}}{r_{ij}},$$
//! which one more gather over each particle's own support adds
//! ([`acceleration_gradient_sums_of`]): eight slots side by side, as the density.
//! The update rules are those of [`super::ViscositySwitch::evolve_into`] (module docs
//! of [`super`]), which computes the same gradients with a walk of its own per particle:
//! the two agree to round-off (the sums are added in another order, and
//! $x_{ij}/r_{ij}$ is the sign of $x_{ij}$ here).

use super::{SwitchRule, ViscositySwitch};
use crate::lanes::{Wide, LANES};
use crate::sph::kernel::{Kernel, SUPPORT};
use crate::sph::neighbors::{ring_slot, separation};

/// What the switch's step reads of the slots it advances (one entry per slot of the
/// range each): the force loop's sums, and the state of the force pass just done.
#[derive(Clone, Copy, Debug)]
pub struct SwitchSums<'a> {
    /// $G_i$.
    pub gradient: &'a [f64],
    /// $D_i$ (Cullen & Dehnen only).
    pub gradient_norm: &'a [f64],
    /// $A_i$ (Cullen & Dehnen only, [`acceleration_gradient_sums_of`]).
    pub acceleration_gradient: &'a [f64],
    /// $\rho_i$.
    pub density: &'a [f64],
    /// $c_i$.
    pub sound_speed: &'a [f64],
    /// $h_i$.
    pub smoothing_length: &'a [f64],
    /// The force loop's signal velocities.
    pub signal_velocity: &'a [f64],
}

impl ViscositySwitch {
    /// Advances the $\alpha_i$ of a range of slots by `dt` from their sums `sums`.
    #[inline(always)]
    pub fn advance_from_sums(&self, sums: &SwitchSums, dt: f64, alpha: &mut [f64]) {
        let decay = self.decay;
        for (s, a) in alpha.iter_mut().enumerate() {
            let h = sums.smoothing_length[s];
            let inverse_tau = decay * sums.sound_speed[s] / h;
            match self.rule {
                SwitchRule::MorrisMonaghan => {
                    let divergence = -sums.gradient[s] / sums.density[s];
                    *a = self.morris_monaghan_step(*a, dt, divergence, inverse_tau);
                }
                SwitchRule::CullenDehnen => {
                    let norm = sums.gradient_norm[s];
                    // D_i < 0 unless no neighbour lies inside the support.
                    let (velocity_gradient, acceleration_gradient) = if norm < 0.0 {
                        (
                            sums.gradient[s] / norm,
                            sums.acceleration_gradient[s] / norm,
                        )
                    } else {
                        (0.0, 0.0)
                    };
                    let rate = acceleration_gradient - velocity_gradient * velocity_gradient;
                    let signal = sums.signal_velocity[s];
                    *a = self.cullen_dehnen_step(*a, dt, (rate, signal, h), inverse_tau);
                }
            }
        }
    }
}

/// $A_i$ of the slots `first .. first + out.len()` (`first` a multiple of [`LANES`])
/// for the field `field` (the accelerations), over each one's own support: the slots
/// `-behind ..= ahead` steps around it, the chunk's widest support counts
/// (`before`, `after`: the range's own). Eight slots side by side where the steps stay
/// inside the slot array, slot by slot elsewhere; slots outside a support, and a slot's
/// own step, add exact zeros. `smoothing_length` holds the range's own $h_i$.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn acceleration_gradient_sums_of<W: Wide, K: Kernel>(
    kernel: &K,
    (position, mass, field): (&[f64], &[f64], &[f64]),
    length: f64,
    first: usize,
    (smoothing_length, before, after): (&[f64], &[u32], &[u32]),
    out: &mut [f64],
) {
    let n = position.len();
    let widest = |counts: &[u32]| counts.iter().copied().max().unwrap_or(0) as usize;
    for (chunk, sums) in out.chunks_mut(LANES).enumerate() {
        let (at, i0) = (chunk * LANES, first + chunk * LANES);
        let own = at..at + sums.len();
        let (behind, ahead) = (widest(&before[own.clone()]), widest(&after[own.clone()]));
        let h = &smoothing_length[own];
        if sums.len() == LANES && i0 >= behind && i0 + LANES + ahead <= n {
            let (lo, hi) = (i0 - behind, i0 + LANES - 1 + ahead);
            let widest_h = h.iter().copied().fold(0.0, f64::max);
            let chunk = Chunk {
                kernel,
                columns: (position, mass, field),
                length,
                i0,
                h,
                starts: (lo, i0 + ahead),
            };
            // No drop of the cyclic order between the first and last slot loaded, and
            // supports shorter than half the ring: plain differences.
            if position[lo] < position[hi] && SUPPORT * widest_h < 0.5 * length {
                chunk.sums::<W, false>(sums);
            } else {
                chunk.sums::<W, true>(sums);
            }
            continue;
        }
        for (l, sum) in sums.iter_mut().enumerate() {
            let i = i0 + l;
            let mut total = 0.0;
            for s in (1..=behind).rev() {
                let j = ring_slot(n, i, s, false);
                total += term::<K, true>(kernel, (position, mass, field), length, i, h[l], j);
            }
            for s in 1..=ahead {
                let j = ring_slot(n, i, s, true);
                total += term::<K, true>(kernel, (position, mass, field), length, i, h[l], j);
            }
            *sum = total;
        }
    }
}

/// A whole chunk of [`acceleration_gradient_sums_of`], loading the slots `starts.0 ..=
/// starts.1 + LANES - 1`.
struct Chunk<'a, K> {
    kernel: &'a K,
    columns: (&'a [f64], &'a [f64], &'a [f64]),
    length: f64,
    i0: usize,
    h: &'a [f64],
    starts: (usize, usize),
}

impl<K: Kernel> Chunk<'_, K> {
    /// The chunk's sums into `out`; plain differences without `WRAP`.
    #[inline(always)]
    fn sums<W: Wide, const WRAP: bool>(&self, out: &mut [f64]) {
        let (position, mass, field) = self.columns;
        let h = W::load_from(self.h, 0);
        let inverse_h = W::splat(1.0) / h;
        let reach = W::splat(SUPPORT) * h;
        let (x, f) = (
            W::load_from(position, self.i0),
            W::load_from(field, self.i0),
        );
        let (zero, one) = (W::splat(0.0), W::splat(1.0));
        let mut sum = zero;
        for start in self.starts.0..=self.starts.1 {
            let dx = separation::<W, WRAP>(x, W::load_from(position, start), self.length);
            let r = dx.abs();
            let weight =
                W::load_from(mass, start) * self.kernel.dw(r * inverse_h) * (inverse_h * inverse_h);
            let value = (f - W::load_from(field, start)) * weight * one.copysign(dx);
            sum = sum + W::select(r.lt(reach) & r.ne(zero), value, zero);
        }
        sum.store_to(out, 0);
    }
}

/// Slot `j`'s term of $A_i$ for slot `i` with smoothing length `h` (zero outside its
/// support or coincident).
#[inline(always)]
fn term<K: Kernel, const WRAP: bool>(
    kernel: &K,
    (position, mass, field): (&[f64], &[f64], &[f64]),
    length: f64,
    i: usize,
    h: f64,
    j: usize,
) -> f64 {
    let dx = separation::<f64, WRAP>(position[i], position[j], length);
    let r = dx.abs();
    if !(r < SUPPORT * h && r > 0.0) {
        return 0.0;
    }
    let inverse_h = 1.0 / h;
    let weight = mass[j] * kernel.dw(r * inverse_h) * (inverse_h * inverse_h);
    (field[i] - field[j]) * weight * 1.0f64.copysign(dx)
}

#[cfg(test)]
mod tests;
