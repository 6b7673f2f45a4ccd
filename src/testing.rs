//! What only the tests, benches and examples use: not part of the API a user of the
//! library is offered, and free to change with the engine.
//!
//! - [`NeighborList`]: the neighbour lists themselves, in CSR form, that
//!   [`crate::sph::neighbors::NeighborFinder::neighbor_lists_into`] fills so that the
//!   reference sort finder and the grid finder can be compared list for list (a run
//!   needs only the smoothing lengths and support counts).

pub use crate::sph::neighbors::list::NeighborList;
