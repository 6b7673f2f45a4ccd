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

use rayon::prelude::*;

use super::support::SupportCounts;
use crate::lanes::{LaneForm, Lanewise, Wide};

/// Slots per task of the whole-array methods of [`NeighborFinder`]: each task finds its
/// first slot's window from scratch and slides it along the rest.
pub const FINDER_RUN: usize = 1024;

/// Finds the $k$ nearest neighbours and the smoothing lengths.
///
/// Positions must be in cyclic position order by `(position, id)` (the integrator keeps
/// them so with [`grid::CellGrid::position_order`]); the reference finder does not rely on it.
/// A finder finds the slots of a range ([`NeighborFinder::smoothing_lengths_of`]), so
/// that each thread of a partitioned step finds its own; the whole-array methods run it
/// on ranges in parallel, with the lanes of [`LaneForm::chosen`]. The results of a slot
/// do not depend on the range it is found in, nor on the lanes.
///
/// [`grid::CellGrid::position_order`]: super::grid::CellGrid::position_order
pub trait NeighborFinder: Sync {
    /// Writes $h_i$ of the slots `first .. first + smoothing_length.len()` and, with
    /// `counts`, their support counts $(b_i, a_i)$ ([`SupportCounts`], whose result a
    /// finder may find another way); returns the largest of those $h_i$ (0 for no slot; a
    /// NaN $h_i$ is passed over, as [`f64::max`] does).
    #[allow(clippy::too_many_arguments)]
    fn smoothing_lengths_of<W: Wide>(
        &self,
        position: &[f64],
        id: &[u32],
        length: f64,
        k: usize,
        first: usize,
        smoothing_length: &mut [f64],
        counts: Option<(&mut [u32], &mut [u32])>,
    ) -> f64;

    /// Writes $h_i$ for every particle and returns the largest, found in the same pass
    /// (0 for no particles; a NaN $h_i$ is passed over, as [`f64::max`] does).
    fn smoothing_lengths_into(
        &self,
        position: &[f64],
        id: &[u32],
        length: f64,
        k: usize,
        smoothing_length: &mut [f64],
    ) -> f64 {
        smoothing_length
            .par_chunks_mut(FINDER_RUN)
            .enumerate()
            .map(|(run, h)| {
                let first = run * FINDER_RUN;
                let work = Finding {
                    finder: self,
                    columns: (position, id),
                    length,
                    k,
                    first,
                    smoothing_length: h,
                    counts: None,
                };
                LaneForm::chosen().run(work)
            })
            .reduce(|| 0.0, f64::max)
    }

    /// [`NeighborFinder::smoothing_lengths_into`], and the support counts of those
    /// $h_i$ into `counts` ([`SupportCounts::count_into`], whose result a finder may
    /// find another way). Slots must be in cyclic position order.
    fn smoothing_lengths_and_counts_into(
        &self,
        position: &[f64],
        id: &[u32],
        length: f64,
        k: usize,
        smoothing_length: &mut [f64],
        counts: &mut SupportCounts,
    ) -> f64 {
        counts.resize(position.len());
        smoothing_length
            .par_chunks_mut(FINDER_RUN)
            .zip(counts.before.par_chunks_mut(FINDER_RUN))
            .zip(counts.after.par_chunks_mut(FINDER_RUN))
            .enumerate()
            .map(|(run, ((h, before), after))| {
                let first = run * FINDER_RUN;
                let work = Finding {
                    finder: self,
                    columns: (position, id),
                    length,
                    k,
                    first,
                    smoothing_length: h,
                    counts: Some((before, after)),
                };
                LaneForm::chosen().run(work)
            })
            .reduce(|| 0.0, f64::max)
    }

    /// Writes the neighbour lists, each nearest first.
    fn neighbor_lists_into(
        &self,
        position: &[f64],
        id: &[u32],
        length: f64,
        k: usize,
        list: &mut NeighborList,
    );
}

/// [`NeighborFinder::smoothing_lengths_of`] on the lanes it is run with.
struct Finding<'a, F: ?Sized> {
    finder: &'a F,
    columns: (&'a [f64], &'a [u32]),
    length: f64,
    k: usize,
    first: usize,
    smoothing_length: &'a mut [f64],
    counts: Option<(&'a mut [u32], &'a mut [u32])>,
}

impl<F: NeighborFinder + ?Sized> Lanewise for Finding<'_, F> {
    type Output = f64;
    #[inline(always)]
    fn run<W: Wide>(self) -> f64 {
        let (position, id) = self.columns;
        let (length, k, first) = (self.length, self.k, self.first);
        self.finder.smoothing_lengths_of::<W>(
            position,
            id,
            length,
            k,
            first,
            self.smoothing_length,
            self.counts,
        )
    }
}
