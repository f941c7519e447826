//! The RBSM simulator, as one test binary: lattice and forces against independent assemblies,
//! the active region, energy and momentum, fronts, robustness of the scene parser, and
//! flush-to-zero.

mod active;
mod cells;
mod energy;
mod fronts;
mod lattice;
mod robustness;
mod static_solve;
mod subnormal;
mod three_d;
mod three_d_cells;
mod three_d_layers;
mod three_d_scenes;
