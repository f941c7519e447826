//! Dispersion of either kind of packing behind one type: one block per cell (the one-block
//! engine, [`Dispersion`]) or a cell of several blocks (the general Bloch engine,
//! [`BondDispersion`], every band of the cell). Both give the same [`Point`]s; the analysis of
//! strips and the command line use it.

use crate::bond::{BondDispersion, BondError};
use crate::characteristic::Model;
use crate::direction::Direction;
use crate::dispersion::{Dispersion, DispersionError, Point};
use crate::packing::Discrete;
use nalgebra::Vector3;

/// Why a model's dispersion cannot be computed.
#[derive(Debug, thiserror::Error)]
pub enum AnyDispersionError {
    /// The one-block engine.
    #[error(transparent)]
    Dispersion(#[from] DispersionError),
    /// The several-block engine.
    #[error(transparent)]
    Bond(#[from] BondError),
}

/// One block of the lattice: its name, mass (kg) and principal moments of inertia (kg·m²).
#[derive(Clone, Debug, PartialEq)]
pub struct BlockMass {
    /// The block's name (`block` for a one-block packing).
    pub name: String,
    /// Mass, kg.
    pub mass: f64,
    /// Moments of inertia about x, y, z, kg·m².
    pub inertia: [f64; 3],
}

/// A dispersion solver for either kind of packing.
pub enum AnyDispersion<'a> {
    /// One block per cell.
    Block(Dispersion<'a>),
    /// Several blocks per cell: every band.
    Cell(Box<BondDispersion>),
}

impl AnyDispersion<'_> {
    /// ω² of every branch (band) at ξ (rad/m) along `direction`, ascending.
    pub fn omega2(
        &self,
        model: Model,
        direction: Direction,
        xi: f64,
    ) -> Result<Vec<f64>, AnyDispersionError> {
        Ok(match self {
            AnyDispersion::Block(d) => d.omega2(model, direction, xi)?,
            AnyDispersion::Cell(b) => b.omega2(model, direction, xi)?,
        })
    }

    /// Every branch at ξ (rad/m) along `direction`.
    pub fn solve(
        &self,
        model: Model,
        direction: Direction,
        xi: f64,
    ) -> Result<Point, AnyDispersionError> {
        Ok(match self {
            AnyDispersion::Block(d) => d.solve(model, direction, xi)?,
            AnyDispersion::Cell(b) => b.solve(model, direction, xi)?.to_point(),
        })
    }

    /// Tracked branches along a ray over `xis` (rad/m).
    pub fn sweep(
        &self,
        model: Model,
        direction: Direction,
        xis: &[f64],
    ) -> Result<Vec<Point>, AnyDispersionError> {
        Ok(match self {
            AnyDispersion::Block(d) => d.sweep(model, direction, xis)?,
            AnyDispersion::Cell(b) => b
                .sweep(model, direction, xis)?
                .iter()
                .map(|p| p.to_point())
                .collect(),
        })
    }

    /// The one-block model, if this is one.
    pub fn discrete(&self) -> Option<&Discrete> {
        match self {
            AnyDispersion::Block(d) => Some(d.discrete()),
            AnyDispersion::Cell(_) => None,
        }
    }

    /// Whether the lattice has several blocks per cell.
    pub fn is_cell(&self) -> bool {
        matches!(self, AnyDispersion::Cell(_))
    }

    /// Centroid-to-centroid vector of every contact, m (one block: 2r).
    pub fn steps(&self) -> Vec<Vector3<f64>> {
        match self {
            AnyDispersion::Block(d) => d.discrete().contacts.iter().map(|c| c.r * 2.0).collect(),
            AnyDispersion::Cell(b) => b.cell().contacts.iter().map(|c| c.d).collect(),
        }
    }

    /// The blocks of the cell (one for a one-block packing).
    pub fn blocks(&self) -> Vec<BlockMass> {
        match self {
            AnyDispersion::Block(d) => {
                let d = d.discrete();
                vec![BlockMass {
                    name: "block".into(),
                    mass: d.mass,
                    inertia: [d.inertia.x, d.inertia.y, d.inertia.z],
                }]
            }
            AnyDispersion::Cell(b) => b
                .cell()
                .blocks
                .iter()
                .map(|k| BlockMass {
                    name: k.name.clone(),
                    mass: k.mass,
                    inertia: [k.inertia.x, k.inertia.y, k.inertia.z],
                })
                .collect(),
        }
    }
}
