//! The packing a scene runs on, of either kind, evaluated at the scene's parameters and
//! material: a one-block packing with its [`Discrete`] model (the one-block engines: lattice
//! law [`crate::stiffness::Coeffs2`], dispersion, long waves, spin frequency), or a
//! several-block packing with its numeric [`Cell`] and block outlines (the lever-arm law, the
//! general Bloch engine [`continuumnize_runtime::bond`]).

use super::error::LatticeError;
use super::lattice::{Extent, Lattice};
use continuumnize_runtime::bond::{self, Cell};
use continuumnize_runtime::packing::{Discrete, Material, Packing, Params};
use continuumnize_runtime::velocities::spin_frequency;
use continuumnize_runtime::{CellPacking, Direction};

/// A scene's packing with its evaluated model.
pub enum ScenePacking {
    /// One block per cell.
    One {
        /// The packing.
        packing: Box<dyn Packing>,
        /// Its discrete model at the scene's parameters and material.
        discrete: Discrete,
    },
    /// Several blocks per cell (or faces away from the midpoint, or polygons).
    Cell {
        /// The packing.
        packing: CellPacking,
        /// Its numeric cell at the scene's parameters and material.
        cell: Cell,
        /// Every block's outline relative to its centroid, counter-clockwise, m.
        outlines: Vec<Vec<[f64; 2]>>,
    },
}

/// Every block's outline relative to its centroid (m) at these parameters and material.
pub fn outlines(packing: &CellPacking, params: &Params, material: &Material) -> Vec<Vec<[f64; 2]>> {
    let g = packing.geometry(params, material);
    g.blocks
        .iter()
        .map(|b| {
            b.outline
                .iter()
                .map(|v| [v[0] - b.centroid[0], v[1] - b.centroid[1]])
                .collect()
        })
        .collect()
}

/// Every block's half thickness along z (m) at these parameters and material (a 3D cell's
/// blocks: the wall's faces are at the extremes of z_b ± this).
pub fn half_thicknesses(packing: &CellPacking, params: &Params, material: &Material) -> Vec<f64> {
    let g = packing.geometry(params, material);
    g.blocks.iter().map(|b| b.half_z).collect()
}

impl ScenePacking {
    /// The names of the cell's blocks, by kind (empty for one block per cell).
    pub fn kind_names(&self) -> Vec<String> {
        match self {
            ScenePacking::One { .. } => Vec::new(),
            ScenePacking::Cell { cell, .. } => cell.blocks.iter().map(|b| b.name.clone()).collect(),
        }
    }

    /// The packing's name.
    pub fn name(&self) -> &str {
        match self {
            ScenePacking::One { packing, .. } => &packing.description().name,
            ScenePacking::Cell { packing, .. } => &packing.description().name,
        }
    }

    /// Whether the packing has one block per cell (the one-block engines).
    pub fn is_one_block(&self) -> bool {
        matches!(self, ScenePacking::One { .. })
    }

    /// The lattice over `extent`.
    pub fn lattice(&self, params: &Params, extent: Extent) -> Result<Lattice, LatticeError> {
        match self {
            ScenePacking::One { packing, discrete } => {
                Lattice::new(packing.as_ref(), params, discrete, extent)
            }
            ScenePacking::Cell { cell, outlines, .. } => Lattice::from_cell(cell, outlines, extent),
        }
    }

    /// The long-wave p and s velocities in direction θ (radians), m/s: the faster and the
    /// slower of the two in-plane long waves (0 if they cannot be computed).
    pub fn long_wave(&self, theta: f64) -> (f64, f64) {
        let dir = Direction::radians(theta);
        let v: Vec<f64> = match self {
            ScenePacking::One { discrete, .. } => {
                continuumnize_runtime::velocities::long_waves(discrete, dir)
                    .unwrap_or_default()
                    .iter()
                    .map(|x| x.velocity)
                    .collect()
            }
            ScenePacking::Cell { cell, .. } => bond::long_waves(cell, dir)
                .unwrap_or_default()
                .iter()
                .map(|x| x.velocity)
                .collect(),
        };
        (
            v.last().copied().unwrap_or(0.0),
            v.first().copied().unwrap_or(0.0),
        )
    }

    /// The spin frequency (Eq. 8), rad/s; for several blocks the in-phase rotation of the cell
    /// at ξ = 0 (`bond::spin_frequency`; 0 if it cannot be computed).
    pub fn omega_spin(&self) -> f64 {
        match self {
            ScenePacking::One { discrete, .. } => spin_frequency(discrete),
            ScenePacking::Cell { cell, .. } => bond::spin_frequency(cell).unwrap_or(0.0),
        }
    }

    /// The mean area per block in the plane, m² (for estimates before the lattice exists).
    pub fn block_area(&self, params: &Params) -> f64 {
        match self {
            ScenePacking::One { packing, .. } => {
                let desc = packing.description();
                let value = |n: &str| params.get(n).unwrap_or(f64::NAN);
                4.0 * desc.block[0].eval(&value) * desc.block[1].eval(&value)
            }
            ScenePacking::Cell { cell, .. } => match cell.lattice.as_slice() {
                [a, b] => (a.x * b.y - a.y * b.x).abs() / cell.blocks.len().max(1) as f64,
                _ => 0.0,
            },
        }
    }
}
