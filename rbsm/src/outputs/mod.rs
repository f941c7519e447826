//! What a run writes: every file atomically (temporary file, fsync, rename), nothing before the
//! scene is checked, no NaN in any numeric file.

pub mod energy;
pub mod fronts;
pub mod probes;
pub mod snapshot;
pub mod strips;
pub mod vti;
