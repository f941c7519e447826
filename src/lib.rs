//! continuumnize: from a declared packing of rigid blocks (brick bonds, block walls, granule
//! networks) to its equivalent continuum, its wave properties at any accuracy, and an RBSM
//! simulator that verifies them.
//!
//! Declare a packing with [`packing!`] (validated and expanded at compile time) or load one from
//! TOML with [`packing_file::load`]; both implement [`Packing`].

pub use continuumnize_macros::packing;
pub use continuumnize_runtime::*;

/// The built-in packings (running bond, stack bond, 3D walls).
pub use continuumnize_packings as packings;
