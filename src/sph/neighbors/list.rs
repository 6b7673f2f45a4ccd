//! What the finders produce and the interface they share: [`NeighborList`], the
//! neighbour lists in compressed sparse row form, and the [`NeighborFinder`] trait.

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

use super::support::SupportCounts;

/// Finds the $k$ nearest neighbours and the smoothing lengths.
///
/// Positions must be in cyclic position order by `(position, id)` (the integrator keeps
/// them so with [`grid::CellGrid::position_order`]); the reference finder does not rely on it.
///
/// [`grid::CellGrid::position_order`]: super::grid::CellGrid::position_order
pub trait NeighborFinder: Send {
    /// Writes $h_i$ for every particle and returns the largest, found in the same pass
    /// (0 for no particles; a NaN $h_i$ is passed over, as [`f64::max`] does).
    fn smoothing_lengths_into(
        &mut self,
        position: &[f64],
        id: &[u32],
        length: f64,
        k: usize,
        smoothing_length: &mut [f64],
    ) -> f64;

    /// [`NeighborFinder::smoothing_lengths_into`], and the support counts of those
    /// $h_i$ into `counts` ([`SupportCounts::count_into`], whose result a finder may
    /// find another way). Slots must be in cyclic position order.
    fn smoothing_lengths_and_counts_into(
        &mut self,
        position: &[f64],
        id: &[u32],
        length: f64,
        k: usize,
        smoothing_length: &mut [f64],
        counts: &mut SupportCounts,
    ) -> f64 {
        let largest = self.smoothing_lengths_into(position, id, length, k, smoothing_length);
        counts.count_into(position, smoothing_length, length);
        largest
    }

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
