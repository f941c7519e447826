//! The general Bloch engine: a periodic cell of several blocks, faces anywhere, own joints
//! (DERIVATION.md §8), solved numerically for every model.
//!
//! Stages, one file each:
//! - [`cell`]: the numeric model ([`Cell`], [`CellBlock`], [`CellContact`]) and its checks;
//! - [`compiled`]: the straight-line code `packing!` emits for a cell ([`CellCode`]);
//! - [`bloch`]: per-contact stiffness, the Bloch matrix H(ξ) of each model, ∂H/∂ξ, and the
//!   graded mass-normalised form A = Wᴴ H W that keeps small ξ free of cancellation;
//! - [`hermitian`]: a dynamic-size complex Jacobi eigen-solver with relative accuracy;
//! - `plate`: the flexural branch of a wall open in z under ISC, its bending column
//!   condensed so that ω² ∝ ξ⁴ keeps full relative accuracy at small ξ;
//! - [`solve`]: [`BondDispersion`]: branches, shares, labels, group velocities, sweeps;
//! - [`long_wave`]: acoustic tensor, long-wave velocities, optical frequencies, pair tensors.
//!
//! # Accuracy at small ξ
//! H(0) is O(k) while the acoustic ω² are O(ξ²). The phases are split as φ = 1 + ψ with ψ
//! evaluated without cancellation (ISC: ψ = 2i sin(y/2) e^{iy/2}; order N: the Taylor sum by
//! recurrence), and H is taken to the basis W = [T, Q] (T the rigid translation of every block,
//! Q an M-orthonormal complement) where H(0)'s T rows are exactly zero and the T–T block is
//! assembled per contact as −2 Re ψ K. The resulting graded Hermitian matrix (T rows O(ξ))
//! goes to a Jacobi solver that keeps every eigenvalue to high relative accuracy: a one-block
//! cell reproduces [`crate::Dispersion`] to ≤ 1e-10 relative at ξa = 1e-8 (tests).
//!
//! For one block, [`Cell::from_discrete`] gives the cell of a [`crate::Discrete`], and every
//! result equals the one-block engine's.

pub mod bloch;
pub mod cell;
pub mod compiled;
pub mod hermitian;
pub mod long_wave;
mod plate;
pub mod solve;

#[cfg(test)]
mod tests;

pub use bloch::{Bloch, BlochPhase, ContactStiffness, Graded};
pub use cell::{Cell, CellBlock, CellContact};
pub use compiled::CellCode;
pub use hermitian::{HermitianEigen, hermitian_eigen};
pub use long_wave::{
    PairTensor, acoustic_tensor, long_waves, optical_frequencies, pair_tensors, rho_eff,
    rotation_frequency, spin_frequency,
};
pub use solve::{BondBranch, BondDispersion, BondPoint, BranchSpeeds};

use crate::characteristic::Model;
use crate::eigen::EigenError;

/// Why a cell cannot be solved.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BondError {
    /// A cell without blocks.
    #[error("the cell has no blocks")]
    NoBlocks,
    /// A cell volume that is not positive and finite.
    #[error("the cell volume must be positive and finite, got {0} m³")]
    Volume(f64),
    /// The wrong number of lattice vectors.
    #[error("the cell has {got} lattice vectors; 2 in 2D, 2 or 3 in 3D")]
    Lattice {
        /// The number given.
        got: usize,
    },
    /// A number of the cell that is NaN or infinite.
    #[error("{0} has a NaN or infinite value")]
    NotFinite(String),
    /// A block mass that is not positive and finite.
    #[error("block `{block}` must have a positive finite mass, got {value} kg")]
    Mass {
        /// The block.
        block: String,
        /// The mass given.
        value: f64,
    },
    /// A kept moment of inertia that is not positive.
    #[error(
        "block `{block}` must have a positive moment of inertia about axis {axis}, got {value} kg·m²"
    )]
    Inertia {
        /// The block.
        block: String,
        /// 0, 1, 2 for x, y, z.
        axis: usize,
        /// The value given.
        value: f64,
    },
    /// A contact naming a block the cell does not have.
    #[error("contact `{contact}` names block {index}, but the cell has {blocks} blocks")]
    BlockIndex {
        /// The contact.
        contact: String,
        /// The index given.
        index: usize,
        /// The number of blocks.
        blocks: usize,
    },
    /// A contact of a block with itself in the same cell.
    #[error("contact `{0}` joins a block to itself at zero offset")]
    SelfContact(String),
    /// A wave number or direction that is not finite.
    #[error("wave number and direction must be finite, got ξ = {xi}, θ = {theta}")]
    NotFiniteWave {
        /// ξ, rad/m.
        xi: f64,
        /// θ, rad.
        theta: f64,
    },
    /// The model's matrix overflows (a high Taylor order far beyond the zone).
    #[error("the Bloch matrix of {model} is not finite at |ξ| = {xi} rad/m")]
    Overflow {
        /// The model.
        model: Model,
        /// |ξ|, rad/m.
        xi: f64,
    },
    /// The eigen-solver failed.
    #[error("eigen-solver: {0}")]
    Eigen(#[from] EigenError),
    /// H(0) is singular beyond the rigid translations: the cell is a mechanism.
    #[error("the cell is a mechanism: H(0) restricted to the internal DOFs is singular")]
    Mechanism,
}
