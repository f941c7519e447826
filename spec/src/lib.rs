//! The packing model shared by `packing!` (compile time) and the TOML loader (run time):
//! parse → validate → expand exactly → lower to the IR ([`ir`]). One source of truth for what
//! a valid packing is and for every formula of its physics.

pub mod algebra;
pub mod cell;
pub mod cell_ir;
pub mod cell_tensors;
pub mod expand;
pub mod expr;
#[cfg(test)]
mod fixtures;
pub mod ir;
pub mod model;
pub mod pair_blocks;
pub mod validate;

pub use algebra::{Atom, Poly, Scalar};
pub use cell::CellDescription;
pub use expand::{SymbolicBlocks, Tensor, TensorFormula};
pub use expr::{Expr, ExprError};
pub use ir::{EvenOrder, Ir, Model, ModelError, dof_map};
pub use model::{
    Contact, Description, Dim, FieldName, Param, Place, RawBlock, RawContact, RawDescription,
    RawShape, Violation, Violations,
};
pub use validate::{
    STIFFNESS_RANGE, Validated, check_cell, check_geometry, validate, validate_any,
};
