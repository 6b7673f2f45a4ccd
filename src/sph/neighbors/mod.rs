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
//!
//! The ring arithmetic (distances, ordering, slot walks) is in `ring`, [`NeighborFinder`] (and the lists of
//! [`crate::testing::NeighborList`]) in `list`, and [`SupportCounts`] (how
//! many slots on each side lie inside a support, which end the density and force
//! loops' walks) in `support`; this module only
//! declares them and re-exports their items, so `sph1d::sph::neighbors::periodic_separation`
//! and the like keep their paths.

pub mod grid;
pub(crate) mod list;
mod ring;
pub mod sort;
mod support;

pub use grid::GridFinder;
pub use list::NeighborFinder;
pub use ring::{
    chunk_start, nearer, periodic_distance, periodic_separation, ring_slot, separation,
};
pub use sort::SortFinder;
pub use support::SupportCounts;
