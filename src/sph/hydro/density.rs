//! Density by summation, $\rho_i = \sum_j m_j W(|x_{ij}|, h_i)$, self included (module
//! docs of [`crate::sph::hydro`]).

use rayon::prelude::*;

use crate::sph::kernel::{Kernel, SUPPORT};
use crate::sph::lanes::{lane, F64x8, Real, LANES};
use crate::sph::neighbors::{chunk_start, periodic_separation, ring_slot};

/// Slots evaluated together in the density loop, whose terms are cheaper: two
/// [`F64x8`].
const DENSITY_LANES: usize = 2 * LANES;

/// Summed density of every slot. Slots must be in cyclic position order and every
/// support shorter than half the domain.
pub fn density_into<K: Kernel>(
    kernel: &K,
    position: &[f64],
    mass: &[f64],
    smoothing_length: &[f64],
    length: f64,
    density: &mut [f64],
) {
    density
        .par_iter_mut()
        .enumerate()
        .with_min_len(crate::PAR_MIN_LEN)
        .for_each(|(i, rho)| {
            *rho = density_of(kernel, position, mass, smoothing_length, length, i)
        });
}

/// The summed density of slot `i` alone, as [`density_into`] has it, for passes that
/// use it at once (the integrator's density, EOS and check in one pass).
#[inline]
pub fn density_of<K: Kernel>(
    kernel: &K,
    position: &[f64],
    mass: &[f64],
    smoothing_length: &[f64],
    length: f64,
    i: usize,
) -> f64 {
    let n = position.len();
    let h = smoothing_length[i];
    let inverse_h = 1.0 / h;
    let reach = SUPPORT * h;
    let x = position[i];
    // $m_j w(q_{ij})$ of the slots from `start` on that lie `outward` within the
    // reach, zero for the others, and which of them lie within.
    let terms = |start: usize, outward: f64| {
        let dx = periodic_separation(F64x8::splat(x), F64x8::load_from(position, start), length);
        let out = F64x8::splat(outward) * dx;
        let within = out.ge(F64x8::splat(0.0)) & out.lt(F64x8::splat(reach));
        let term = F64x8::load_from(mass, start) * kernel.w(dx.abs() * F64x8::splat(inverse_h));
        (F64x8::select(within, term, F64x8::splat(0.0)), within)
    };
    // Sums of m_j w(q_ij), one per lane (as in the force loop; the slot-by-slot
    // terms go to lane 0), then added up in lane order; rho_i is their total
    // over h_i.
    let mut sums = [F64x8::splat(0.0); 2];
    sums[0] = sums[0].map_first(|_| mass[i] * kernel.w(0.0));
    for forward in [true, false] {
        let outward = if forward { -1.0 } else { 1.0 };
        // Out from slot i until the first slot at r >= 2h (at most n - 1 steps).
        let mut s = 1;
        while s < n {
            if let Some(start) = chunk_start::<DENSITY_LANES>(n, i, s, forward, n - 1) {
                let (low, low_within) = terms(start, outward);
                let (high, high_within) = terms(start + LANES, outward);
                sums[0] = sums[0] + low;
                sums[1] = sums[1] + high;
                let farthest_within = if forward {
                    lane(high_within, LANES - 1)
                } else {
                    lane(low_within, 0)
                };
                if !farthest_within {
                    break;
                }
                s += DENSITY_LANES;
            } else {
                let j = ring_slot(n, i, s, forward);
                let dx = periodic_separation(x, position[j], length);
                let out = outward * dx;
                if !(out >= 0.0 && out < reach) {
                    break;
                }
                let term = mass[j] * kernel.w(dx.abs() * inverse_h);
                sums[0] = sums[0].map_first(|sum| sum + term);
                s += 1;
            }
        }
    }
    let mut lanes = [0.0; DENSITY_LANES];
    for (half, sum) in lanes.chunks_exact_mut(LANES).zip(sums) {
        sum.store(half.try_into().unwrap());
    }
    let sum: f64 = lanes.iter().sum();
    sum * inverse_h
}
