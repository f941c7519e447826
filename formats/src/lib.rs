//! The file formats every stage shares: files that are never half-written, CSV, and the strip
//! format through which the simulator (or any other RBSM code) hands recordings to the double
//! FFT.

pub mod output;
pub mod strips;
