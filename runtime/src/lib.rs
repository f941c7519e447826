//! The continuum core: numeric packings, continuum tensors, characteristic matrices and their
//! Hermitian solve, dispersion, long-wave velocities and labels. No files, no figures.

pub mod any_dispersion;
pub mod bond;
pub mod cell_packing;
pub mod characteristic;
pub mod closed_forms;
pub mod cubic_eigen;
pub mod direction;
pub mod discrete;
pub mod dispersion;
pub mod eigen;
pub mod label;
pub mod lanes;
pub mod message;
pub mod packing;
pub mod packing_file;
pub mod plate;
pub mod tensors;
pub mod toml_schema;
pub mod validity;
pub mod velocities;

pub use cell_packing::{AnyPacking, CellPacking};
pub use characteristic::{Assembly, EvenOrder, Model, ModelError, Specialised};
pub use continuumnize_spec as spec;
pub use cubic_eigen::EigenPath;
pub use direction::Direction;
pub use dispersion::{
    AssemblyPath, Branch, Dispersion, DispersionError, EigenSolver, Point, Status,
};
pub use label::Label;
pub use nalgebra;
pub use packing::{
    ContactBlocks, Dim, Discrete, Interpreted, Material, Packing, PackingError, Params, dof_map,
};
pub use tensors::{Tensor, TensorValue, Tensors};
