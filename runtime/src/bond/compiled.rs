//! The straight-line code `packing!` emits for a several-block packing, as the engine sees it:
//! the cell at parameter values, the contacts' stiffness blocks and the per-ξ accumulation of
//! the Bloch matrix, each written out from the IR (`continuumnize_spec::cell_ir`) with its
//! structural zeros dropped. A TOML packing has none and is interpreted; both give the same
//! numbers to rounding (tests: 1e-12).

use super::bloch::ContactStiffness;
use super::cell::Cell;
use super::hermitian::C64;
use crate::discrete::{Material, Params};
use nalgebra::DMatrix;

/// Adds, for every contact c, k^{ij}_rest z_c + k^{ij}_lever zl_c at block (i, j) and the
/// transposes times z̄_c, z̄l_c at (j, i), into (re, im) of the full Bloch matrix.
pub type AddPhased = fn(&[ContactStiffness], &[C64], &[C64], &mut DMatrix<f64>, &mut DMatrix<f64>);

/// The compiled code of one several-block packing.
#[derive(Clone, Copy)]
pub struct CellCode {
    /// The packing's name.
    pub name: &'static str,
    /// The numeric cell at these parameters and material (checked before).
    pub cell: fn(&Params, &Material) -> Cell,
    /// Whether the code applies to a cell: the same blocks and contacts, and every number the
    /// code takes as structurally zero exactly zero.
    pub applies: fn(&Cell) -> bool,
    /// Every contact's stiffness blocks.
    pub stiffness: fn(&Cell) -> Vec<ContactStiffness>,
    /// The per-ξ accumulation.
    pub add_phased: AddPhased,
}

impl std::fmt::Debug for CellCode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CellCode({})", self.name)
    }
}

impl PartialEq for CellCode {
    /// The same packing's code (function addresses are not comparable reliably).
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}
