//! The reference sort finder, as in the original C code.
//!
//! For each particle $i$: compute the periodic distance $d_{ij}$ to every other particle,
//! sort the $N - 1$ pairs $(d_{ij}, \mathrm{id}_j)$, keep the first $k$, and set
//! $h_i = d_{i,(k)}/2$. $O(N^2 \log N)$ per call, no assumption on the particle order.
//! Deliberately simple: it is the reference the grid finder is tested against.

use rayon::prelude::*;

use super::list::{NeighborFinder, NeighborList};
use super::ring::periodic_distance;
use super::support::SupportCounts;
use crate::lanes::Wide;

/// The reference finder: all distances, sorted.
#[derive(Clone, Copy, Debug, Default)]
pub struct SortFinder;

/// The `k` nearest of slot `i`, as `(distance, id, slot)`, nearest first, in `candidates`.
fn k_nearest_reference(
    position: &[f64],
    id: &[u32],
    length: f64,
    k: usize,
    i: usize,
    candidates: &mut Vec<(f64, u32, u32)>,
) {
    candidates.clear();
    candidates.extend((0..position.len()).filter(|&j| j != i).map(|j| {
        (
            periodic_distance(position[i], position[j], length),
            id[j],
            j as u32,
        )
    }));
    candidates.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    candidates.truncate(k);
}

impl NeighborFinder for SortFinder {
    /// Each slot's $k$ nearest by sorting all its distances, and its support counts by
    /// walking out from it ([`SupportCounts::count_of`]). The candidates' buffer is
    /// allocated once per call.
    #[inline(always)]
    fn smoothing_lengths_of<W: Wide>(
        &self,
        position: &[f64],
        id: &[u32],
        length: f64,
        k: usize,
        first: usize,
        smoothing_length: &mut [f64],
        counts: Option<(&mut [u32], &mut [u32])>,
    ) -> f64 {
        let mut candidates = Vec::with_capacity(position.len());
        let mut largest = 0.0;
        for (s, h) in smoothing_length.iter_mut().enumerate() {
            k_nearest_reference(position, id, length, k, first + s, &mut candidates);
            *h = 0.5 * candidates.last().map_or(0.0, |c| c.0);
            largest = f64::max(largest, *h);
        }
        if let Some((before, after)) = counts {
            SupportCounts::count_of(position, length, first, smoothing_length, before, after);
        }
        largest
    }

    fn neighbor_lists_into(
        &self,
        position: &[f64],
        id: &[u32],
        length: f64,
        k: usize,
        list: &mut NeighborList,
    ) {
        let n = position.len();
        let k = k.min(n.saturating_sub(1));
        list.offsets.clear();
        list.offsets.extend((0..=n).map(|i| i * k));
        list.indices.resize(n * k, 0);
        list.indices
            .par_chunks_mut(k.max(1))
            .enumerate()
            .for_each_init(Vec::new, |candidates, (i, out)| {
                k_nearest_reference(position, id, length, k, i, candidates);
                for (o, c) in out.iter_mut().zip(candidates.iter()) {
                    *o = c.2;
                }
            });
    }
}
