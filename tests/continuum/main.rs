//! The continuum side, as one test binary: closed forms (Tables 1–2, Eq. 8), the twins
//! (`packing!` code vs the interpreter vs TOML), ISC against the periodic lattice's Bloch
//! spectrum, the hard cases of the dispersion engine, the TOML packing rules and the
//! compile-time diagnostics of `packing!` (trybuild).

mod bloch;
mod bond_lattice;
mod compile_fail;
mod compiled_cells;
mod fast_eigen;
mod flemish_wall;
mod joints;
mod pair_tensors;
mod paper_closed_forms;
mod stability;
mod supercells;
mod toml_rules;
mod twins;
