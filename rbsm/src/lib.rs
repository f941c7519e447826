//! The RBSM (rigid-body-spring) simulator: the blocks of any declared 2D packing over a
//! rectangular wall, the contact springs from the same stiffness blocks K, K̂, K̄, K̿ as the
//! dispersion engine, and velocity Verlet driven by TOML scenes.
//!
//! Stages, one module each:
//!
//! 1. [`scene`] parses a scene (serde, unknown fields denied; [`schema`] reads the field names
//!    from the serde types so every unknown field is reported at once);
//! 2. [`check`] checks every value, builds the [`lattice`] and the [`limits`] (stability limit
//!    and fastest group velocity from ISC), and places sources, loads and outputs on blocks;
//! 3. [`run`] dispatches once on the scene's [`effects`] to a run loop compiled for exactly
//!    that set, which drives the [`integrator`] (prescribed [`source`]s, energy bookkeeping) and
//!    its [`kernel`] (forces from [`stiffness`], fused with the Verlet update, rayon over rows),
//!    after a [`static_solve`] when a load is released at t = 0;
//! 4. [`outputs`] write snapshots (PNG + VTK .vti), probes, energy, strips and the fronts, and
//!    [`summary`] the run's `summary.json`; [`sweep`] the figures and damping table of a run
//!    over several ζ (section 4).
//!
//! [`reference`](mod@reference) holds the obviously-correct versions the fast code is tested against: a CSR
//! sparse stiffness assembled from the contact Hessians, a CSR step, and the dense stiffness of
//! a periodic lattice.

pub mod active;
pub mod check;
pub mod effects;
pub mod error;
pub mod fields;
pub mod integrator;
pub mod kernel;
pub mod lattice;
pub mod limits;
pub mod outputs;
pub mod reference;
pub mod run;
pub mod scene;
pub mod schema;
pub mod source;
pub mod static_solve;
pub mod stiffness;
pub mod subnormal;
pub mod summary;
pub mod sweep;

pub use check::{Plan, Resolver};
pub use error::{LatticeError, Problem, RunError, SceneError};
pub use fields::Dofs;
pub use integrator::{EnergyRow, Simulation};
pub use lattice::{Boundary, Edge, EdgeKind, Extent, Lattice};
pub use limits::Limits;
pub use run::{RunOptions, RunResult, run_plan};
pub use summary::Summary;
