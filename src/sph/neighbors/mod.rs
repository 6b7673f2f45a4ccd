//! Neighbour finding and smoothing lengths.
//!
//! The neighbours of particle $i$ are the $k$ other particles nearest to it under the
//! periodic distance
//! $$d_{ij} = \bigl|\,x_i - x_j - L\,\mathrm{round}((x_i - x_j)/L)\,\bigr|,$$
//! ties broken by the smaller particle id, and the smoothing length is half the distance
//! to the farthest of them, $2h_i = \max_{j \in N_k(i)} d_{ij}$, so that the kernel
//! support $[x_i - 2h_i, x_i + 2h_i]$ holds exactly those $k$ neighbours (the farthest
//! sits on its edge, where $W = 0$).
//!
//! Two finders implement [`NeighborFinder`] and give identical lists and $h$:
//! - [`sort::SortFinder`], the reference: every distance from $i$, sorted, $k$ kept,
//!   $O(N^2 \log N)$.
//! - [`grid::GridFinder`], the default: a counting sort into cells keeps particles in
//!   position order, and in 1D the $k$ nearest of a particle are then a contiguous run of
//!   slots around it, merged from both sides in $O(k)$.
//!
//! Both use [`periodic_separation`], the one place the periodic distance is computed.

pub mod grid;
pub mod sort;

pub use grid::GridFinder;
pub use sort::SortFinder;

use crate::scene::FinderKind;

/// Signed periodic separation $x_i - x_j$ wrapped into $[-L/2, L/2]$, for positions in $[0, L)$.
#[inline]
pub fn periodic_separation(xi: f64, xj: f64, length: f64) -> f64 {
    let dx = xi - xj;
    if dx > 0.5 * length {
        dx - length
    } else if dx < -0.5 * length {
        dx + length
    } else {
        dx
    }
}

/// The slot `s` steps from `i`, forward or backward, on a ring of `n` slots (`s < n`).
#[inline]
pub fn ring_slot(n: usize, i: usize, s: usize, forward: bool) -> usize {
    if forward {
        if i + s >= n {
            i + s - n
        } else {
            i + s
        }
    } else if i >= s {
        i - s
    } else {
        i + n - s
    }
}

/// First slot of the chunk of `LANES` slots at steps `s .. s + LANES` from `i` on one
/// side, when those slots are contiguous in memory and at most `limit` steps away.
/// Forward, the chunk's slots ascend with the step; backward, they descend.
#[inline]
pub fn chunk_start<const LANES: usize>(
    n: usize,
    i: usize,
    s: usize,
    forward: bool,
    limit: usize,
) -> Option<usize> {
    let last = s + LANES - 1;
    if last > limit {
        None
    } else if forward {
        (i + last < n).then_some(i + s)
    } else {
        (i >= last).then(|| i - last)
    }
}

/// Periodic distance $|x_i - x_j|$ on the ring of length $L$.
#[inline]
pub fn periodic_distance(xi: f64, xj: f64, length: f64) -> f64 {
    periodic_separation(xi, xj, length).abs()
}

/// The ordering of candidates: nearer first, then smaller id.
#[inline]
pub fn nearer(distance_a: f64, id_a: u32, distance_b: f64, id_b: u32) -> bool {
    distance_a < distance_b || (distance_a == distance_b && id_a < id_b)
}

/// Neighbour lists in compressed sparse row form: the neighbours of particle (slot) `i`
/// are `indices[offsets[i]..offsets[i + 1]]`, nearest first.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct NeighborList {
    /// Start of each particle's run in `indices`; length $N + 1$.
    pub offsets: Vec<usize>,
    /// Slot indices of the neighbours.
    pub indices: Vec<u32>,
}

impl NeighborList {
    /// The neighbours of slot `i`.
    pub fn of(&self, i: usize) -> &[u32] {
        &self.indices[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Number of particles the list covers.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// True when the list covers no particle.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Finds the $k$ nearest neighbours and the smoothing lengths.
///
/// Positions must be in cyclic position order by `(position, id)` (the integrator keeps
/// them so with [`grid::CellGrid::position_order`]); the reference finder does not rely on it.
pub trait NeighborFinder: Send {
    /// Writes $h_i$ for every particle.
    fn smoothing_lengths_into(
        &mut self,
        position: &[f64],
        id: &[u32],
        length: f64,
        k: usize,
        smoothing_length: &mut [f64],
    );

    /// Writes the neighbour lists, each nearest first.
    fn neighbor_lists_into(
        &mut self,
        position: &[f64],
        id: &[u32],
        length: f64,
        k: usize,
        list: &mut NeighborList,
    );
}

/// The finder a scene asks for.
pub fn finder(kind: FinderKind) -> Box<dyn NeighborFinder> {
    match kind {
        FinderKind::Grid => Box::new(GridFinder),
        FinderKind::Sort => Box::new(SortFinder),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn periodic_separation_wraps() {
        assert_eq!(periodic_separation(0.1, 0.9, 1.0), 0.1 - 0.9 + 1.0);
        assert_eq!(periodic_separation(0.9, 0.1, 1.0), 0.9 - 0.1 - 1.0);
        assert_eq!(periodic_separation(0.6, 0.4, 1.0), 0.6 - 0.4);
        assert_eq!(periodic_distance(0.0, 0.5, 1.0), 0.5);
    }
}
