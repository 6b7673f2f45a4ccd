//! The pair counts that snapshots show in their `neighbors` column: how many particles
//! each one interacts with,
//! $$n_i = \bigl|\{j : 0 < r_{ij} < 2\max(h_i, h_j)\}\bigr|,$$
//! the pairs whose terms the force loops add. Only output needs them, so the force loops
//! do not count them every step: [`interacting_pairs_into`] counts them when a snapshot
//! is written, with the same pair test ([`super::pair::interacts`]).
//!
//! A pair that interacts lies at most $k$ slots apart (module docs of
//! [`crate::sph::hydro`]): slot $i$ looks `slots_per_side` slots out on each side, in
//! chunks of eight where the slots are contiguous in memory, one by one elsewhere.

use rayon::prelude::*;

use super::pair::interacts;
use crate::lanes::{LaneForm, Lanewise, Wide, LANES};
use crate::sph::neighbors::{chunk_start, periodic_separation, ring_slot};

/// $n_i$ of every slot into `pairs`, looking `slots_per_side` slots out each way (the
/// force pass's $k$), with the lanes of [`LaneForm::chosen`]. Slots must be in cyclic
/// position order.
pub fn interacting_pairs_into(
    position: &[f64],
    smoothing_length: &[f64],
    slots_per_side: usize,
    length: f64,
    pairs: &mut [u32],
) {
    let block = crate::PAR_MIN_LEN;
    pairs
        .par_chunks_mut(block)
        .enumerate()
        .for_each(|(b, counts)| {
            let columns = (position, smoothing_length);
            let first = b * block;
            LaneForm::chosen().run(Counts {
                columns,
                slots_per_side,
                length,
                first,
                pairs: counts,
            });
        });
}

/// [`interacting_pairs_of`] on the lanes it is run with.
struct Counts<'a> {
    columns: (&'a [f64], &'a [f64]),
    slots_per_side: usize,
    length: f64,
    first: usize,
    pairs: &'a mut [u32],
}

impl Lanewise for Counts<'_> {
    type Output = ();
    #[inline(always)]
    fn run<W: Wide>(self) {
        let (side, length, first) = (self.slots_per_side, self.length, self.first);
        interacting_pairs_of::<W>(self.columns, side, length, first, self.pairs)
    }
}

/// [`interacting_pairs_into`] of the slots `first .. first + pairs.len()`.
#[inline(always)]
fn interacting_pairs_of<W: Wide>(
    (position, smoothing_length): (&[f64], &[f64]),
    slots_per_side: usize,
    length: f64,
    first: usize,
    pairs: &mut [u32],
) {
    let n = position.len();
    let side = slots_per_side.min(n.saturating_sub(1) / 2);
    for (s, count) in pairs.iter_mut().enumerate() {
        let i = first + s;
        let (x, h) = (position[i], smoothing_length[i]);
        // 1 in each lane whose slot interacts with slot i, of the eight from `j` on.
        let hits = |j: usize| {
            let xj = W::load_from(position, j);
            let r = periodic_separation(W::splat(x), xj, length).abs();
            let hit = interacts(r, W::splat(h), W::load_from(smoothing_length, j));
            W::select(hit, W::splat(1.0), W::splat(0.0))
        };
        let mut chunks = W::splat(0.0);
        let mut single = 0;
        for forward in [true, false] {
            let mut s = 1;
            while s <= side {
                if let Some(start) = chunk_start::<LANES>(n, i, s, forward, side) {
                    chunks = chunks + hits(start);
                    s += LANES;
                } else {
                    let j = ring_slot(n, i, s, forward);
                    let r = periodic_separation(x, position[j], length).abs();
                    single += u32::from(interacts(r, h, smoothing_length[j]));
                    s += 1;
                }
            }
        }
        // Exact: at most 2 side ones per lane.
        *count = chunks.sum_tree() as u32 + single;
    }
}
