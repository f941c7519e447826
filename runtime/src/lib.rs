//! The continuumnize runtime: numeric packings, continuum tensors, characteristic matrices and
//! their Hermitian solve, long-wave velocities, the RBSM simulator, and reports.

pub mod analysis;
pub mod characteristic;
pub mod closed_forms;
pub mod damping;
pub mod dispersion;
pub mod eigen;
pub mod label;
pub mod output;
pub mod packing;
pub mod packing_file;
pub mod plot;
pub mod rbsm;
pub mod strips;
pub mod tensors;
pub mod velocities;

pub use characteristic::{Assembly, Model, Specialised};
pub use continuumnize_spec as spec;
pub use dispersion::{AssemblyPath, Branch, Dispersion, DispersionError, Point, Status};
pub use label::Label;
pub use nalgebra;
pub use packing::{
    ContactBlocks, Dim, Discrete, Interpreted, Material, Packing, PackingError, Params, dof_map,
};
pub use tensors::{Tensor, TensorValue, Tensors};
