//! The choice of finder: [`finder`] builds the [`NeighborFinder`] a scene's
//! [`FinderKind`] names.

use super::grid::GridFinder;
use super::list::NeighborFinder;
use super::sort::SortFinder;
use crate::scene::FinderKind;

/// The finder a scene asks for.
pub fn finder(kind: FinderKind) -> Box<dyn NeighborFinder> {
    match kind {
        FinderKind::Grid => Box::new(GridFinder),
        FinderKind::Sort => Box::new(SortFinder),
    }
}
