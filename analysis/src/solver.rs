//! The lattice a strip was recorded on, as the analysis sees it: the packing its header names,
//! of either kind; solved by [`AnyDispersion`].

use continuumnize_runtime::CellPacking;
pub use continuumnize_runtime::any_dispersion::{AnyDispersion, AnyDispersionError, BlockMass};
use continuumnize_runtime::packing::Packing;

/// The packing a strip names, resolved by the caller.
#[derive(Clone, Copy)]
pub enum StripPacking<'a> {
    /// One block per cell.
    Block(&'a dyn Packing),
    /// Several blocks per cell.
    Cell(&'a CellPacking),
}
