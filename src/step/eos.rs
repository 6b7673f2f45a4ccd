//! The equation-of-state pass: pressure and sound speed of every slot from its density
//! and specific energy, $P = (\gamma - 1)\rho u$, $c = \sqrt{\gamma P/\rho}$
//! ([`crate::gas::IdealGas`]), with the state checks of
//! [`stability::check_state_of`] in the same pass; with neighbour smoothing, each chunk's
//! densities are summed first, in the same pass.

use super::stability::{self, InstabilityReason};
use crate::gas::IdealGas;
use crate::lanes::{Real, Wide, LANES};
use crate::sph::hydro;
use crate::sph::kernel::Kernel;

/// Pressure and sound speed of slot `i` from its $\rho$ and $u$, written to `pressure`
/// and `sound_speed`, and the slot's state checks ([`stability::check_state_of`]): the
/// slot and the reason when it fails.
#[allow(clippy::too_many_arguments)]
#[inline]
fn equation_of_state_of_slot(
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
fn equation_of_state_of_chunk<W: Wide>(
    gas: IdealGas,
    i0: usize,
    state: (&[f64], &[f64], &[f64], &[f64]),
    pressure: &mut [f64],
    sound_speed: &mut [f64],
) -> Option<(usize, InstabilityReason)> {
    if pressure.len() == LANES
        && W::all(equation_of_state_at::<W>(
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
        let bad = equation_of_state_of_slot(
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

/// Pressure and sound speed of the slots `first .. first + pressure.len()` (`first` a
/// multiple of [`LANES`]) from their densities `density` and the specific energies and
/// velocities of every slot (`u`, `v`), into `pressure` and `sound_speed`, with the checks
/// of [`stability::check_state_of`]: the range's first failing slot, if any.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn equation_of_state_of<W: Wide>(
    gas: IdealGas,
    first: usize,
    (x, v, u): (&[f64], &[f64], &[f64]),
    density: &[f64],
    pressure: &mut [f64],
    sound_speed: &mut [f64],
) -> Option<(usize, InstabilityReason)> {
    for (chunk, (pressure, c)) in pressure
        .chunks_mut(LANES)
        .zip(sound_speed.chunks_mut(LANES))
        .enumerate()
    {
        let (i0, at) = (first + chunk * LANES, chunk * LANES);
        let state = (&x[i0..], &v[i0..], &density[at..], &u[i0..]);
        if let Some((l, reason)) = equation_of_state_of_chunk::<W>(gas, 0, state, pressure, c) {
            return Some((i0 + l, reason));
        }
    }
    None
}

/// Density by summation ([`hydro::densities_within`]) of the slots `first .. first +
/// density.len()` (`first` a multiple of [`LANES`]), chunk by chunk as far as each
/// chunk's widest support (`before` and `after`, the range's support counts), each
/// chunk's densities followed at once by their pressures, sound speeds and checks
/// ([`equation_of_state_of`]): the range's first failing slot, if any.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn density_and_equation_of_state_of<W: Wide, K: Kernel>(
    kernel: &K,
    gas: IdealGas,
    length: f64,
    first: usize,
    (x, v, m, u): (&[f64], &[f64], &[f64], &[f64]),
    (smoothing_length, before, after): (&[f64], &[u32], &[u32]),
    [density, pressure, sound_speed]: [&mut [f64]; 3],
) -> Option<(usize, InstabilityReason)> {
    for (chunk, ((rho, pressure), c)) in density
        .chunks_mut(LANES)
        .zip(pressure.chunks_mut(LANES))
        .zip(sound_speed.chunks_mut(LANES))
        .enumerate()
    {
        let (i0, at) = (first + chunk * LANES, chunk * LANES);
        let own = at..at + rho.len();
        let sides = (
            hydro::widest(&before[own.clone()]),
            hydro::widest(&after[own.clone()]),
        );
        let h = &smoothing_length[own];
        hydro::densities_within::<W, K>(kernel, x, m, h, length, i0, sides, rho);
        let state = (&x[i0..], &v[i0..], &rho[..], &u[i0..]);
        if let Some((l, reason)) = equation_of_state_of_chunk::<W>(gas, 0, state, pressure, c) {
            return Some((i0 + l, reason));
        }
    }
    None
}
