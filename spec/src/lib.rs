//! The packing model shared by `packing!` (compile time) and the TOML loader (run time):
//! parse → validate → expand exactly. One source of truth for what a valid packing is.

pub mod algebra;
pub mod expand;
pub mod expr;
pub mod model;
pub mod validate;

pub use algebra::{Atom, Poly};
pub use expand::{Component, ContactBlocks, Tensor};
pub use expr::{Expr, ExprError};
pub use model::{
    Contact, Dim, Field, Packing, Param, Place, Problem, Problems, RawContact, RawPacking,
};
pub use validate::{check_geometry, validate};
