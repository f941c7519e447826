//! The lattice a strip was recorded on, as the analysis sees it: one block per cell (the
//! one-block engine, [`Dispersion`]) or a cell of several blocks (the general Bloch engine,
//! [`BondDispersion`], every band of the cell). Both give the same [`Point`]s.

use continuumnize_runtime::bond::{BondDispersion, BondError};
use continuumnize_runtime::characteristic::Model;
use continuumnize_runtime::dispersion::{Dispersion, DispersionError, Point};
use continuumnize_runtime::nalgebra::Vector3;
use continuumnize_runtime::packing::{Discrete, Packing};
use continuumnize_runtime::{CellPacking, Direction};

/// The packing a strip names, resolved by the caller.
#[derive(Clone, Copy)]
pub enum StripPacking<'a> {
    /// One block per cell.
    Block(&'a dyn Packing),
    /// Several blocks per cell.
    Cell(&'a CellPacking),
}

/// Why a model's dispersion cannot be computed.
#[derive(Debug, thiserror::Error)]
pub enum SolverError {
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
pub enum Solver<'a> {
    /// One block per cell.
    Block(Dispersion<'a>),
    /// Several blocks per cell: every band.
    Cell(Box<BondDispersion>),
}

impl Solver<'_> {
    /// ω² of every branch (band) at ξ (rad/m) along `direction`, ascending.
    pub fn omega2(
        &self,
        model: Model,
        direction: Direction,
        xi: f64,
    ) -> Result<Vec<f64>, SolverError> {
        Ok(match self {
            Solver::Block(d) => d.omega2(model, direction, xi)?,
            Solver::Cell(b) => b.omega2(model, direction, xi)?,
        })
    }

    /// Every branch at ξ (rad/m) along `direction`.
    pub fn solve(&self, model: Model, direction: Direction, xi: f64) -> Result<Point, SolverError> {
        Ok(match self {
            Solver::Block(d) => d.solve(model, direction, xi)?,
            Solver::Cell(b) => b.solve(model, direction, xi)?.to_point(),
        })
    }

    /// Tracked branches along a ray over `xis` (rad/m).
    pub fn sweep(
        &self,
        model: Model,
        direction: Direction,
        xis: &[f64],
    ) -> Result<Vec<Point>, SolverError> {
        Ok(match self {
            Solver::Block(d) => d.sweep(model, direction, xis)?,
            Solver::Cell(b) => b
                .sweep(model, direction, xis)?
                .iter()
                .map(|p| p.to_point())
                .collect(),
        })
    }

    /// The one-block model, if this is one.
    pub fn discrete(&self) -> Option<&Discrete> {
        match self {
            Solver::Block(d) => Some(d.discrete()),
            Solver::Cell(_) => None,
        }
    }

    /// Whether the lattice has several blocks per cell.
    pub fn is_cell(&self) -> bool {
        matches!(self, Solver::Cell(_))
    }

    /// Centroid-to-centroid vector of every contact, m (one block: 2r).
    pub fn steps(&self) -> Vec<Vector3<f64>> {
        match self {
            Solver::Block(d) => d.discrete().contacts.iter().map(|c| c.r * 2.0).collect(),
            Solver::Cell(b) => b.cell().contacts.iter().map(|c| c.d).collect(),
        }
    }

    /// The blocks of the cell (one for a one-block packing).
    pub fn blocks(&self) -> Vec<BlockMass> {
        match self {
            Solver::Block(d) => {
                let d = d.discrete();
                vec![BlockMass {
                    name: "block".into(),
                    mass: d.mass,
                    inertia: [d.inertia.x, d.inertia.y, d.inertia.z],
                }]
            }
            Solver::Cell(b) => b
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
