//! The RBSM simulator in three dimensions, for one-block 3D packings (`running-bond-wall`,
//! `multi-leaf-wall`) and 3D cells of several blocks (`flemish-wall`, one leaf thick; a cell
//! with a third lattice vector (0, 0, h), in `domain.leaves` layers through the thickness): six
//! DOFs per block (u1, u2, u3, θ1, θ2, θ3) from the same contact energy as in 2D (DERIVATION.md
//! §1–3), over a wall of width × height in its plane and one or more leaves through its
//! thickness, with a face-by-face boundary. A scene is dispatched here once, by the dimension of
//! its packing; the 2D modules are untouched and a 2D scene pays nothing.
//!
//! One module per job, mirroring the 2D simulator:
//!
//! - [`law`]: the 6 × 6 directed-contact law from `ContactBlocks` (K, K̂, K̄, K̿) and its
//!   derivation;
//! - [`lever`]: the lever-arm law of a cell's contact (K, K̿, lever arms a, b) and its
//!   derivation;
//! - [`split`]: the same law with the in-plane/out-of-plane couplings dropped where they are
//!   exact zeros (every contact of a single leaf), the form the kernel runs;
//! - [`fields`]: six-DOF fields as a structure of arrays;
//! - [`lattice`]: the wall's blocks (each leaf laid out as the 2D lattice of its in-plane
//!   contacts), kinds, rows, segments and faces;
//! - [`cell_lattice`]: the same for a cell of several blocks (each leaf the 2D lattice of the
//!   cell's projection on the wall plane, leaves joined by the contacts at a third lattice
//!   offset);
//! - [`kernel`]: the tiled, parallel, flush-to-zero leapfrog step;
//! - [`integrator`]: sources on any DOF and the energy and momentum record;
//! - [`active`]: the active region (the 2D one of the leaf's plane, for every leaf);
//! - [`limits`]: the stability limit from ISC over the 3D Brillouin zone;
//! - [`modal`]: the lowest mode of a wall with a fixed face and its modal damping (the ζ
//!   sweep's prediction);
//! - [`reference`](mod@reference): the CSR assembly of the contact Hessians and the dense stiffness;
//! - [`check`]: a scene on a 3D packing checked into a [`check::Plan3`] (every problem at
//!   once, with its field), reached from [`crate::check::load_any`];
//! - [`strips`]: strips of the front leaf with all six DOFs, in the shared strip format;
//! - [`run`]: the time loop, probes, energy rows and summary of a 3D run, in memory (the
//!   report crate writes the files).
//!
//! A cell whose third lattice vector also shifts it in the wall plane runs as its supercell of
//! k layers with a straight third vector ([`cell_lattice::straight_through`]); a cell with two
//! lattice vectors, or none of its contacts across the third, is one leaf with open faces
//! z = ±t/2.

pub mod active;
pub mod cell_lattice;
pub mod check;
pub mod fields;
pub mod fronts;
pub mod integrator;
pub mod kernel;
pub mod lattice;
pub mod law;
pub mod lever;
pub mod limits;
pub mod modal;
pub mod reference;
pub mod run;
pub mod split;
pub mod static_solve;
pub mod strips;

pub use fields::Dofs6;
pub use integrator::{EnergyRow3, Simulation3};
pub use lattice::{Boundary3, Extent3, Face, Lattice3};
pub use limits::Limits3;
