//! continuumnize: from a declared packing of rigid blocks (brick bonds, block walls, granule
//! networks) to its equivalent continuum, its wave properties at any accuracy, and an RBSM
//! simulator that verifies them.
//!
//! Declare a packing with [`packing!`] (validated and expanded at compile time) or load one from
//! TOML with [`packing_file::load`]; both implement [`Packing`]. This facade re-exports the
//! workspace's crates, one per stage of the data flow.

pub use continuumnize_macros::packing;
pub use continuumnize_runtime::*;

/// The double-FFT analysis of recorded strips and damping estimates.
pub use continuumnize_analysis as analysis;
/// File formats shared by every stage: atomic writes, CSV, the strip format.
pub use continuumnize_formats as formats;
/// The built-in packings (running bond, stack bond, 3D walls).
pub use continuumnize_packings as packings;
/// The RBSM simulator.
pub use continuumnize_rbsm as rbsm;
/// Figures, output files, recorders and studies.
pub use continuumnize_report as report;
