//! Density by summation, $\rho_i = \sum_j m_j W(|x_{ij}|, h_i)$, self included (module
//! docs of [`crate::sph::hydro`]).

use rayon::prelude::*;

use crate::sph::kernel::{Kernel, SUPPORT};
use crate::sph::neighbors::{chunk_start, periodic_separation, ring_slot};

/// Slots evaluated together in the density loop, whose terms are cheaper.
const DENSITY_LANES: usize = 16;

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
    let n = position.len();
    density
        .par_iter_mut()
        .enumerate()
        .with_min_len(crate::PAR_MIN_LEN)
        .for_each(|(i, rho)| {
            let h = smoothing_length[i];
            let inverse_h = 1.0 / h;
            let reach = SUPPORT * h;
            let x = position[i];
            // Sums of m_j w(q_ij), one per lane (as in the force loop), then added up in
            // lane order; rho_i is their total over h_i.
            let mut sums = [0.0; DENSITY_LANES];
            sums[0] = mass[i] * kernel.w(0.0);
            for forward in [true, false] {
                let outward = if forward { -1.0 } else { 1.0 };
                let farthest = if forward { DENSITY_LANES - 1 } else { 0 };
                // Out from slot i until the first slot at r >= 2h (at most n - 1 steps).
                let mut s = 1;
                while s < n {
                    if let Some(start) = chunk_start::<DENSITY_LANES>(n, i, s, forward, n - 1) {
                        let xs = &position[start..][..DENSITY_LANES];
                        let ms = &mass[start..][..DENSITY_LANES];
                        let mut within = [false; DENSITY_LANES];
                        for l in 0..DENSITY_LANES {
                            let dx = periodic_separation(x, xs[l], length);
                            let out = outward * dx;
                            within[l] = out >= 0.0 && out < reach;
                            let term = ms[l] * kernel.w(dx.abs() * inverse_h);
                            sums[l] += if within[l] { term } else { 0.0 };
                        }
                        if !within[farthest] {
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
                        sums[0] += mass[j] * kernel.w(dx.abs() * inverse_h);
                        s += 1;
                    }
                }
            }
            let sum: f64 = sums.iter().sum();
            *rho = sum * inverse_h;
        });
}
