//! The equation-of-state pass: pressure and sound speed of every slot from its density
//! and specific energy, $P = (\gamma - 1)\rho u$, $c = \sqrt{\gamma P/\rho}$
//! ([`crate::gas::IdealGas`]), with the state checks of
//! [`stability::check_state_of`] in the same pass; with neighbour smoothing, each chunk's
//! densities are summed first, in the same pass.

use rayon::prelude::*;

use super::stability::{self, Instability, InstabilityReason};
use super::Simulation;
use crate::gas::IdealGas;
use crate::lanes::{F64x8, Real, LANES};
use crate::sph::hydro;
use crate::sph::kernel::Kernel;

/// Pressure and sound speed of slot `i` from its $\rho$ and $u$, written to `pressure`
/// and `sound_speed`, and the slot's state checks ([`stability::check_state_of`]): the
/// slot and the reason when it fails.
#[allow(clippy::too_many_arguments)]
#[inline]
fn equation_of_state_of(
    gas: IdealGas,
    i: usize,
    x: f64,
    v: f64,
    rho: f64,
    u: f64,
    pressure: &mut f64,
    sound_speed: &mut f64,
) -> Option<(usize, InstabilityReason)> {
    *pressure = gas.pressure(rho, u);
    *sound_speed = gas.sound_speed(rho, *pressure);
    stability::check_state_of(x, v, rho, *pressure, u)
        .err()
        .map(|reason| (i, reason))
}

/// Pressure and sound speed of the slots from `i` on (one, or eight lane by lane) from
/// their $\rho$ and $u$, written at `at` in `pressure` and `sound_speed`, and whether
/// each passes [`stability::check_state_of`].
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn equation_of_state_at<R: Real>(
    gas: IdealGas,
    i: usize,
    (x, v, rho, u): (&[f64], &[f64], &[f64], &[f64]),
    pressure: &mut [f64],
    sound_speed: &mut [f64],
    at: usize,
) -> R::Mask {
    let (rho_i, u_i) = (R::load_from(rho, i), R::load_from(u, i));
    let p = gas.pressure(rho_i, u_i);
    gas.sound_speed(rho_i, p).store_to(sound_speed, at);
    p.store_to(pressure, at);
    stability::state_is_good(R::load_from(x, i), R::load_from(v, i), rho_i, p, u_i)
}

/// [`equation_of_state_at`] of a chunk of slots from `i0` (eight together when it holds
/// eight), and its first failing slot, if any, with the reason.
#[inline(always)]
fn equation_of_state_of_chunk(
    gas: IdealGas,
    i0: usize,
    state: (&[f64], &[f64], &[f64], &[f64]),
    pressure: &mut [f64],
    sound_speed: &mut [f64],
) -> Option<(usize, InstabilityReason)> {
    if pressure.len() == LANES
        && F64x8::all(equation_of_state_at::<F64x8>(
            gas,
            i0,
            state,
            pressure,
            sound_speed,
            0,
        ))
    {
        return None;
    }
    // Slot by slot, for the reason (every slot's P and c written, as in a good chunk).
    let (x, v, rho, u) = state;
    let mut first = None;
    for l in 0..pressure.len() {
        let i = i0 + l;
        let bad = equation_of_state_of(
            gas,
            i,
            x[i],
            v[i],
            rho[i],
            u[i],
            &mut pressure[l],
            &mut sound_speed[l],
        );
        first = first.or(bad);
    }
    first
}

impl Simulation {
    /// Pressure and sound speed of every slot from its density and energy, and the checks
    /// of [`stability::check_state_of`], in one pass; the first failing slot, if any.
    pub(super) fn equation_of_state_and_check(&mut self) -> Result<(), Instability> {
        let gas = self.gas;
        let p = &mut self.particles;
        let state = (
            &p.position[..],
            &p.velocity[..],
            &p.density[..],
            &p.specific_energy[..],
        );
        let bad = p
            .pressure
            .par_chunks_mut(LANES)
            .zip(p.sound_speed.par_chunks_mut(LANES))
            .enumerate()
            .with_min_len(crate::PAR_MIN_LEN / LANES)
            .filter_map(|(chunk, (pressure, c))| {
                equation_of_state_of_chunk(gas, chunk * LANES, state, pressure, c)
            })
            .min_by_key(|&(i, _)| i);
        self.first_failure(bad)
    }

    /// [`Simulation::density`] and [`Simulation::equation_of_state_and_check`] in one
    /// pass: each chunk's densities, then their pressures, sound speeds and checks.
    pub(super) fn density_equation_of_state_and_check<K: Kernel>(
        &mut self,
        kernel: &K,
    ) -> Result<(), Instability> {
        let (gas, length) = (self.gas, self.scene.length);
        // Each chunk's slots side by side, as far as its widest support
        // ([`hydro::densities_within`]).
        let counts = &self.workspace.counts;
        let p = &mut self.particles;
        let (x, v, m, h, u) = (
            &p.position,
            &p.velocity,
            &p.mass,
            &p.smoothing_length,
            &p.specific_energy,
        );
        let bad = p
            .density
            .par_chunks_mut(LANES)
            .zip(p.pressure.par_chunks_mut(LANES))
            .zip(p.sound_speed.par_chunks_mut(LANES))
            .enumerate()
            .with_min_len(crate::PAR_MIN_LEN / LANES)
            .filter_map(|(chunk, ((rho, pressure), c))| {
                let i0 = chunk * LANES;
                let sides = counts.widest(i0, rho.len());
                hydro::densities_within(kernel, x, m, h, length, i0, sides, rho);
                // The chunk's own densities, at offset 0.
                let state = (&x[i0..], &v[i0..], &rho[..], &u[i0..]);
                equation_of_state_of_chunk(gas, 0, state, pressure, c)
                    .map(|(l, reason)| (i0 + l, reason))
            })
            .min_by_key(|&(i, _)| i);
        self.first_failure(bad)
    }
}
