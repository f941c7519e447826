//! Errors of the simulator: a scene that cannot run (every problem, each naming its field), a
//! lattice that cannot be built, and a run that fails (a static solve that does not converge, a
//! field that blows up, or an observer that stops it).

use continuumnize_formats::output::number;
use continuumnize_runtime::message::one_line;
use std::path::PathBuf;

/// One problem of a scene, naming the field it is about (`time.dt`, `source[0].at`, ...).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Problem {
    /// The field's path in the scene, as written in TOML; empty for a problem of the whole file.
    pub field: String,
    /// What is wrong with it.
    pub message: String,
}

impl Problem {
    /// A problem with a field, on one line (the control characters of quoted user text
    /// escaped: [`one_line`]).
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Problem {
            field: one_line(field),
            message: one_line(message),
        }
    }
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.field.is_empty() {
            // A problem of the whole file (unreadable, not TOML): no field to name.
            write!(f, "{}", self.message)
        } else {
            write!(f, "`{}`: {}", self.field, self.message)
        }
    }
}

/// A scene that cannot run: every problem found, in the order of the file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", .problems.iter().map(|p| format!("{}: {p}", .file.display())).collect::<Vec<_>>().join("\n"))]
pub struct SceneError {
    /// The scene file (or `<string>`).
    pub file: PathBuf,
    /// One entry per problem.
    pub problems: Vec<Problem>,
}

/// Why a lattice cannot be built from a packing.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LatticeError {
    /// The 2D lattice takes 2D packings.
    #[error("the 2D lattice needs a 2D in-plane packing (this packing is 3D)")]
    NotTwoD,
    /// A 3D cell given to the 2D lattice (the 3D simulator lays it out: `Lattice3::from_cell`).
    #[error(
        "the 2D lattice takes 2D cells; this 3D cell ({blocks} blocks per cell) is laid out by the 3D simulator (`three::Lattice3::from_cell`)"
    )]
    SeveralBlocks3D {
        /// Blocks per cell.
        blocks: usize,
    },
    /// A cell's first or second lattice vector out of the wall plane.
    #[error(
        "lattice vector {index} of the 3D cell, ({}, {}, {}) m, leaves the wall plane: the first two vectors must lie in it (z = 0) and only a third may go through the thickness, straight (0, 0, h)",
        vector[0], vector[1], vector[2]
    )]
    CellPlane {
        /// Which vector, 1 or 2.
        index: usize,
        /// The vector, m.
        vector: [f64; 3],
    },
    /// A cell's third lattice vector with an in-plane component.
    #[error(
        "the third lattice vector of the 3D cell, ({}, {}, {}) m, shifts the cell in the wall plane as it goes through the thickness, and no multiple of it up to 8 layers comes back onto the plane lattice: a cell is laid out over layers whose third vector goes straight through the thickness (a3 = (0, 0, h)), re-declared over k ≤ 8 layers when k·a3 is a plane lattice vector plus (0, 0, k h)",
        vector[0], vector[1], vector[2]
    )]
    CellOblique {
        /// The vector, m.
        vector: [f64; 3],
    },
    /// Several leaves of a cell one leaf thick (nothing joins its leaves).
    #[error(
        "{leaves} leaves asked: no contact of this 3D cell joins it to another layer of cells (it has two lattice vectors in the wall plane, or no contact at an offset along a third), so it is one leaf (its own thickness) thick; a cell with a third vector (0, 0, h) and contacts across it repeats through the thickness"
    )]
    CellLeaves {
        /// Leaves asked.
        leaves: usize,
    },
    /// A fixed face z = ±t/2 of a cell one leaf thick.
    #[error(
        "the faces z = ±t/2 of a 3D cell one leaf thick are open: no contact reaches them, so there is nothing to fix"
    )]
    CellFaces,
    /// The 3D simulator takes 3D packings.
    #[error("the 3D lattice needs a 3D packing (this packing is 2D in-plane)")]
    NotThreeD,
    /// Several leaves of a packing with no contact through the thickness.
    #[error(
        "{leaves} leaves asked, but the packing has no contact along z (through the thickness): it is one leaf"
    )]
    Leaves {
        /// Leaves asked.
        leaves: usize,
    },
    /// A contact through the thickness the 3D lattice cannot lay out.
    #[error("contact `{name}`: {why}")]
    ThroughThickness {
        /// The contact.
        name: String,
        /// Why.
        why: String,
    },
    /// The 2r vectors do not span a 2D lattice with an integer basis.
    #[error(
        "the neighbour vectors 2r of the packing do not generate a 2D lattice (no integer basis found)"
    )]
    NoBasis,
    /// The cell of a several-block packing cannot be laid out.
    #[error("the packing's cell cannot be laid out: {0}")]
    Cell(String),
    /// No block fits in the domain.
    #[error(
        "no block of {} m × {} m fits in the domain {} m × {} m",
        number(*.hx2),
        number(*.hy2),
        number(*.width),
        number(*.height)
    )]
    Empty {
        /// Block width, m.
        hx2: f64,
        /// Block height, m.
        hy2: f64,
        /// Domain width, m.
        width: f64,
        /// Domain height, m.
        height: f64,
    },
    /// A periodic lattice needs at least one cell each way.
    #[error("a periodic lattice needs n1, n2 ≥ 1, got {n1} × {n2}")]
    BadPeriod {
        /// Cells along b1.
        n1: usize,
        /// Cells along b2.
        n2: usize,
    },
    /// The lattice has more blocks than the index type allows.
    #[error("the lattice would have {0} blocks (more than 2^31)")]
    TooLarge(u64),
}

/// Why a run failed after its scene was accepted.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// An observer stopped the run (e.g. a recorder could not write its file).
    #[error("{0}")]
    Observer(crate::observe::ObserverError),
    /// The static solve did not converge.
    #[error(
        "static solve: conjugate gradient stopped after {iterations} iterations at relative residual {residual:e}, backward error {backward_error:e} (asked {tolerance:e} of either)"
    )]
    StaticSolve {
        /// Iterations run.
        iterations: usize,
        /// ‖F − K u‖ / ‖F‖ reached.
        residual: f64,
        /// ‖F − K u‖ / (‖K‖ ‖u‖ + ‖F‖) reached.
        backward_error: f64,
        /// The tolerance asked.
        tolerance: f64,
    },
    /// The field blew up (should not happen below the stability limit).
    #[error(
        "the solution is no longer finite at t = {t} s (step {step}); the time step may be too close to the stability limit"
    )]
    NotFinite {
        /// Time, s.
        t: f64,
        /// Step index.
        step: usize,
    },
}
