//! Studies over several simulator runs, with their tables and figures.

pub mod zeta_sweep;
