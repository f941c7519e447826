//! The continuumnize runtime: numeric packings, continuum tensors, characteristic matrices and
//! their Hermitian solve, long-wave velocities, the RBSM simulator, and reports.

pub mod eigen;
pub mod output;
pub mod plot;
