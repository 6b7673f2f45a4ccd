//! Density by summation, $\rho_i = \sum_j m_j W(|x_{ij}|, h_i)$, self included (module
//! docs of [`crate::sph::hydro`]).

use rayon::prelude::*;

use crate::lanes::{lane, F64x8, Real, LANES};
use crate::sph::kernel::{Kernel, SUPPORT};
use crate::sph::neighbors::{chunk_start, ring_slot, separation, unwrapped_run_end, SupportCounts};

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

/// Densities of the slots `first .. first + density.len()` (at most [`LANES`]) from the
/// steps `-behind ..= ahead` around each, where `behind` and `ahead` bound their
/// supports (the most slots at $r < 2h$ on either side, from the neighbour finder's
/// support counts, [`SupportCounts::widest`]). The slots go side by side, one per lane:
/// step $s$ loads the eight slots $s$ after `first ..`, contiguous in memory, so a chunk
/// needs no walk, no test of where a support ends and no sum across lanes. Each slot
/// adds $m_j W(r_{ij}, h_i)$ over its steps in order, from $-$`behind` (slots outside
/// its support add exact zeros, so the result does not depend on which chunk it is in
/// or on the chunk's bounds); where the steps run off either end of the slot array, or
/// for a partial chunk, the same sums slot by slot. Slots must be in cyclic position
/// order and every support shorter than half the domain.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn densities_within<K: Kernel>(
    kernel: &K,
    position: &[f64],
    mass: &[f64],
    smoothing_length: &[f64],
    length: f64,
    first: usize,
    (behind, ahead): (usize, usize),
    density: &mut [f64],
) {
    let n = position.len();
    let len = density.len();
    let contiguous = len == LANES && first >= behind && first + LANES + ahead <= n;
    if contiguous {
        let (lo, hi) = (first - behind, first + LANES - 1 + ahead);
        // No drop in position between the first and last slot loaded: plain differences
        // (unwrapped_run_end's argument, for the whole window).
        let widest = smoothing_length[first..first + LANES]
            .iter()
            .copied()
            .fold(0.0, f64::max);
        let chunk = Chunk {
            kernel,
            position,
            mass,
            smoothing_length,
            length,
            first,
            starts: (lo, first + ahead),
        };
        if position[lo] < position[hi] && SUPPORT * widest < 0.5 * length {
            chunk.sums::<false>(density);
        } else {
            chunk.sums::<true>(density);
        }
        return;
    }
    for (l, rho) in density.iter_mut().enumerate() {
        let i = first + l;
        let (x, h) = (position[i], smoothing_length[i]);
        let inverse_h = 1.0 / h;
        let within = (x, SUPPORT * h, inverse_h);
        let term = |j| within_term::<f64, K, true>(kernel, position, mass, length, within, j);
        let mut sum = 0.0;
        for s in (1..=behind).rev() {
            sum += term(ring_slot(n, i, s, false));
        }
        for s in 0..=ahead {
            sum += term(ring_slot(n, i, s, true));
        }
        *rho = sum * inverse_h;
    }
}

/// A whole chunk of [`densities_within`], whose steps load the slots `starts.0 ..=
/// starts.1 + LANES - 1`, in the array.
struct Chunk<'a, K> {
    kernel: &'a K,
    position: &'a [f64],
    mass: &'a [f64],
    smoothing_length: &'a [f64],
    length: f64,
    first: usize,
    starts: (usize, usize),
}

impl<K: Kernel> Chunk<'_, K> {
    /// The chunk's densities into `density`; plain differences without `WRAP`.
    #[inline(always)]
    fn sums<const WRAP: bool>(&self, density: &mut [f64]) {
        let (position, mass) = (self.position, self.mass);
        let h = F64x8::load_from(self.smoothing_length, self.first);
        let inverse_h = F64x8::splat(1.0) / h;
        let (x, reach) = (
            F64x8::load_from(position, self.first),
            F64x8::splat(SUPPORT) * h,
        );
        let within = (x, reach, inverse_h);
        let mut sum = F64x8::splat(0.0);
        for start in self.starts.0..=self.starts.1 {
            sum = sum
                + within_term::<F64x8, K, WRAP>(
                    self.kernel,
                    position,
                    mass,
                    self.length,
                    within,
                    start,
                );
        }
        (sum * inverse_h).store_to(density, 0);
    }
}

/// $m_j W(r_{ij}, h_i)$ of slot `j` (or of the eight slots from `j` on, lane by lane)
/// if it lies inside the support of the slot at $x_i$, with reach $2h_i$ and $1/h_i$
/// (`(x, reach, inverse_h)`, one slot's or eight slots'), else zero.
#[inline(always)]
fn within_term<R: Real, K: Kernel, const WRAP: bool>(
    kernel: &K,
    position: &[f64],
    mass: &[f64],
    length: f64,
    (x, reach, inverse_h): (R, R, R),
    j: usize,
) -> R {
    let dx = separation::<R, WRAP>(x, R::load_from(position, j), length);
    let r = dx.abs();
    let term = R::load_from(mass, j) * kernel.w(r * inverse_h);
    R::select(r.lt(reach), term, R::splat(0.0))
}

/// [`densities_within`] of every slot, in parallel by chunks of [`LANES`], each chunk
/// looking as far as its widest support ([`SupportCounts::widest`]).
pub fn density_within_into<K: Kernel>(
    kernel: &K,
    position: &[f64],
    mass: &[f64],
    smoothing_length: &[f64],
    length: f64,
    counts: &SupportCounts,
    density: &mut [f64],
) {
    density
        .par_chunks_mut(LANES)
        .enumerate()
        .with_min_len(crate::PAR_MIN_LEN / LANES)
        .for_each(|(chunk, rho)| {
            let first = chunk * LANES;
            let sides = counts.widest(first, rho.len());
            densities_within(
                kernel,
                position,
                mass,
                smoothing_length,
                length,
                first,
                sides,
                rho,
            );
        });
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
