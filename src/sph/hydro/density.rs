//! Density by summation, $\rho_i = \sum_j m_j W(|x_{ij}|, h_i)$, self included (module
//! docs of [`crate::sph::hydro`]).

use rayon::prelude::*;

use crate::sph::kernel::{Kernel, SUPPORT};
use crate::sph::lanes::{lane, F64x8, Real, LANES};
use crate::sph::neighbors::{chunk_start, ring_slot, separation, unwrapped_run_end};

/// How many slots out the density walks look for a plain run when the positions drop
/// ahead of the slot ([`unwrapped_run_end`]): past the end of any support of up to 256
/// neighbours (a support of $k$ neighbours spans fewer than $k$ slots a side). Longer
/// walks take the periodic wrap past that, with the same results.
const PLAIN_STEPS: usize = 256;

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
    let h = smoothing_length[i];
    let inverse_h = 1.0 / h;
    let reach = SUPPORT * h;
    let x = position[i];
    let own = Own {
        x,
        reach,
        inverse_h,
    };
    // Sums of m_j w(q_ij), one per lane (as in the force loop; the slot-by-slot
    // terms go to lane 0 of `low`), then added up in a fixed order: the two vectors
    // lane by lane, then their lanes as a tree (F64x8::sum_tree); rho_i is the total
    // over h_i. Forward, a 16-slot chunk's nearer half is its low one; backward, its
    // high one.
    let mut low = F64x8::splat(0.0).map_first(|_| mass[i] * kernel.w(0.0));
    let mut high = F64x8::splat(0.0);
    let side = Side {
        kernel,
        position,
        mass,
        length,
        own: &own,
        i,
    };
    side.walk::<true>(&mut low, &mut high);
    side.walk::<false>(&mut high, &mut low);
    (low + high).sum_tree() * inverse_h
}

/// What one side's walk of [`density_of`] reads.
struct Side<'a, K> {
    kernel: &'a K,
    position: &'a [f64],
    mass: &'a [f64],
    length: f64,
    own: &'a Own,
    i: usize,
}

impl<K: Kernel> Side<'_, K> {
    /// Adds the terms of the slots on one side of slot `i`, out from it until the first
    /// slot at $r \ge 2h$ (at most $n - 1$ steps): a 16-slot chunk's nearer half to
    /// `near`, its farther half to `far`, and the slot-by-slot terms (where a chunk's
    /// slots are not contiguous) to lane 0 of the low half's sum (`near` forward, `far`
    /// backward). The nearer half goes first: when its farthest slot is out of reach,
    /// the farther half adds only zeros and is skipped.
    #[inline(always)]
    fn walk<const FORWARD: bool>(&self, near: &mut F64x8, far: &mut F64x8) {
        let (n, i) = (self.position.len(), self.i);
        let plain_end = unwrapped_run_end(
            self.position,
            i,
            FORWARD,
            PLAIN_STEPS,
            self.own.reach,
            self.length,
        );
        // The chunks inside the plain run, then the rest with the periodic wrap.
        let mut s = 1;
        if self.chunks::<FORWARD, false>(&mut s, near, far, plain_end) {
            return;
        }
        let end = if FORWARD { n - 1 } else { 0 };
        if self.chunks::<FORWARD, true>(&mut s, near, far, end) {
            return;
        }
        let outward = if FORWARD { -1.0 } else { 1.0 };
        while s < n {
            let j = ring_slot(n, i, s, FORWARD);
            let (term, within) = term::<f64, K, true>(
                self.kernel,
                self.position,
                self.mass,
                self.length,
                self.own,
                j,
                outward,
            );
            if !within {
                break;
            }
            let low = if FORWARD { &mut *near } else { &mut *far };
            *low = low.map_first(|sum| sum + term);
            s += 1;
        }
    }

    /// The walk's contiguous 16-slot chunks from step `*s` on, as long as they lie within
    /// slot `end` (forward: up to it; backward: down to it); true when the walk ended
    /// there, with `*s` the next step otherwise (the first one past the chunks).
    #[inline(always)]
    fn chunks<const FORWARD: bool, const WRAP: bool>(
        &self,
        s: &mut usize,
        near: &mut F64x8,
        far: &mut F64x8,
        end: usize,
    ) -> bool {
        let (n, i) = (self.position.len(), self.i);
        let outward = if FORWARD { -1.0 } else { 1.0 };
        let (near_offset, far_offset) = if FORWARD { (0, LANES) } else { (LANES, 0) };
        let farthest_lane = if FORWARD { LANES - 1 } else { 0 };
        let terms = |start: usize| {
            term::<F64x8, K, WRAP>(
                self.kernel,
                self.position,
                self.mass,
                self.length,
                self.own,
                start,
                outward,
            )
        };
        while *s < n {
            let Some(start) = chunk_start::<DENSITY_LANES>(n, i, *s, FORWARD, n - 1) else {
                return false;
            };
            let inside = if FORWARD {
                start + DENSITY_LANES - 1 <= end
            } else {
                start >= end
            };
            if !inside {
                return false;
            }
            let (near_terms, near_within) = terms(start + near_offset);
            *near = *near + near_terms;
            if !lane(near_within, farthest_lane) {
                return true;
            }
            let (far_terms, far_within) = terms(start + far_offset);
            *far = *far + far_terms;
            if !lane(far_within, farthest_lane) {
                return true;
            }
            *s += DENSITY_LANES;
        }
        true
    }
}

/// The slot whose density is being summed: its position, reach $2h_i$ and $1/h_i$.
struct Own {
    x: f64,
    reach: f64,
    inverse_h: f64,
}

/// $m_j w(q_{ij})$ of slot `j` (or of the eight slots from `j` on, lane by lane) if it
/// lies `outward` ($-1$ forward, $+1$ backward) within the reach of `own`, else zero,
/// and whether it does; without `WRAP`, for slots inside the plain run of
/// [`unwrapped_run_end`].
#[inline(always)]
fn term<R: Real, K: Kernel, const WRAP: bool>(
    kernel: &K,
    position: &[f64],
    mass: &[f64],
    length: f64,
    own: &Own,
    j: usize,
    outward: f64,
) -> (R, R::Mask) {
    let dx = separation::<R, WRAP>(R::splat(own.x), R::load_from(position, j), length);
    let out = R::splat(outward) * dx;
    let within = out.ge(R::splat(0.0)) & out.lt(R::splat(own.reach));
    let term = R::load_from(mass, j) * kernel.w(dx.abs() * R::splat(own.inverse_h));
    (R::select(within, term, R::splat(0.0)), within)
}
