//! Density by summation, $\rho_i = \sum_j m_j W(|x_{ij}|, h_i)$, self included (module
//! docs of [`crate::sph::hydro`]), over the $b_i$ slots before slot $i$ and the $a_i$
//! after it that its support holds ([`SupportCounts`]).

use rayon::prelude::*;

use crate::lanes::{LaneForm, Lanewise, Real, Wide, LANES};
use crate::sph::kernel::{Kernel, SUPPORT};
use crate::sph::neighbors::{ring_slot, separation, SupportCounts};

/// Densities of the slots `first .. first + density.len()` (at most [`LANES`]), whose
/// smoothing lengths are `smoothing_length` (theirs only: one per slot of `density`), from the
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
#[inline(always)]
pub fn densities_within<W: Wide, K: Kernel>(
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
        // No drop in position between the first and last slot loaded (in cyclic order
        // the positions ascend but for one drop from near L to near 0): plain
        // differences ([`separation`]).
        let widest = smoothing_length.iter().copied().fold(0.0, f64::max);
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
            chunk.sums::<W, false>(density);
        } else {
            chunk.sums::<W, true>(density);
        }
        return;
    }
    for (l, rho) in density.iter_mut().enumerate() {
        let i = first + l;
        let (x, h) = (position[i], smoothing_length[l]);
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
    fn sums<W: Wide, const WRAP: bool>(&self, density: &mut [f64]) {
        let (position, mass) = (self.position, self.mass);
        let h = W::load_from(self.smoothing_length, 0);
        let inverse_h = W::splat(1.0) / h;
        let (x, reach) = (W::load_from(position, self.first), W::splat(SUPPORT) * h);
        let within = (x, reach, inverse_h);
        let mut sum = W::splat(0.0);
        for start in self.starts.0..=self.starts.1 {
            sum = sum
                + within_term::<W, K, WRAP>(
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

/// [`densities_within`] of every slot, in parallel by blocks of slots, each chunk of
/// [`LANES`] looking as far as its widest support ([`SupportCounts::widest`]), with the
/// lanes of [`LaneForm::chosen`].
pub fn density_within_into<K: Kernel>(
    kernel: &K,
    position: &[f64],
    mass: &[f64],
    smoothing_length: &[f64],
    length: f64,
    counts: &SupportCounts,
    density: &mut [f64],
) {
    let block = crate::PAR_MIN_LEN;
    density
        .par_chunks_mut(block)
        .enumerate()
        .for_each(|(b, rho)| {
            let first = b * block;
            let own = first..first + rho.len();
            let slots = (
                &smoothing_length[own.clone()],
                &counts.before[own.clone()],
                &counts.after[own],
            );
            LaneForm::chosen().run(Densities {
                kernel,
                columns: (position, mass),
                length,
                first,
                slots,
                density: rho,
            });
        });
}

/// [`densities_of`] on the lanes it is run with.
struct Densities<'a, K> {
    kernel: &'a K,
    columns: (&'a [f64], &'a [f64]),
    length: f64,
    first: usize,
    slots: (&'a [f64], &'a [u32], &'a [u32]),
    density: &'a mut [f64],
}

impl<K: Kernel> Lanewise for Densities<'_, K> {
    type Output = ();
    #[inline(always)]
    fn run<W: Wide>(self) {
        let (position, mass) = self.columns;
        let (length, first) = (self.length, self.first);
        densities_of::<W, K>(
            self.kernel,
            position,
            mass,
            length,
            first,
            self.slots,
            self.density,
        )
    }
}

/// [`densities_within`] of the slots `first .. first + density.len()` (`first` a
/// multiple of [`LANES`]), chunk by chunk, from their smoothing lengths and support
/// counts `(smoothing_length, before, after)` (one entry per slot of the range each).
#[inline(always)]
pub fn densities_of<W: Wide, K: Kernel>(
    kernel: &K,
    position: &[f64],
    mass: &[f64],
    length: f64,
    first: usize,
    (smoothing_length, before, after): (&[f64], &[u32], &[u32]),
    density: &mut [f64],
) {
    for (chunk, rho) in density.chunks_mut(LANES).enumerate() {
        let (at, i0) = (chunk * LANES, first + chunk * LANES);
        let own = at..at + rho.len();
        let h = &smoothing_length[own.clone()];
        let sides = (widest(&before[own.clone()]), widest(&after[own]));
        densities_within::<W, K>(kernel, position, mass, h, length, i0, sides, rho);
    }
}

/// The largest of a chunk's support counts on one side.
#[inline(always)]
pub fn widest(counts: &[u32]) -> usize {
    counts.iter().copied().max().unwrap_or(0) as usize
}
