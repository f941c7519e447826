//! The RBSM (rigid-body-spring) simulator: the blocks of any declared 2D packing (one block per
//! cell, or several, cuboids or polygons) over a rectangular wall — and, in [`three`], of a 3D
//! packing with six DOFs per block — the contact springs from the
//! same stiffness blocks K, K̂, K̄, K̿ (several blocks: K, K̿ and the lever arms) as the
//! dispersion engines, and velocity Verlet driven by TOML scenes. It writes no files and draws
//! nothing: what happens in a run is told to observers.
//!
//! Stages, one module each:
//!
//! 1. [`scene`] parses a scene (serde, unknown fields denied; `continuumnize_runtime::toml_schema` reads the field names
//!    from the serde types so every unknown field is reported at once);
//! 2. [`check`] checks every value (every problem collected, each naming its field), then
//!    builds the model — [`packing`], [`lattice`] and [`limits`] (stability limit and fastest group
//!    velocity from ISC) — and places sources, loads and outputs on blocks, into a [`Plan`];
//! 3. [`run`] dispatches once on the scene's [`effects`] to a run loop compiled for exactly
//!    that set, which drives the [`integrator`] (prescribed [`source`]s, energy bookkeeping) and
//!    its [`kernel`] (forces from [`stiffness`], fused with the Verlet update, rayon over rows),
//!    after a [`static_solve`] when a load is released at t = 0;
//! 4. at its output steps the loop tells an [`observe::Observer`] what happens: the start, the
//!    [`probes`]' samples, the [`strips`]' samples (in the shared strip format), energy rows,
//!    snapshots due, the [`fronts`] measured at them, progress, and the [`summary`] at the end.
//!    [`collect::Collector`] keeps it all in memory ([`run_plan`] returns it as a
//!    [`RunResult`]); the recorders that write files and figures, and the ζ sweep, are in
//!    `continuumnize-report`. [`modal`] predicts the damping of the lowest mode.
//!
//! [`three`] is the six-DOF simulator of one-block 3D packings (walls with leaves through their
//! thickness), with its own fields, contact law, lattice, kernel and references; scenes reach
//! it through [`check::load_any`], which looks at the packing's dimension once, so a 2D scene
//! runs exactly the 2D code.
//!
//! [`reference`](mod@reference) holds the obviously-correct versions the fast code is tested against: a CSR
//! sparse stiffness assembled from the contact Hessians, a CSR step, and the dense stiffness of
//! a periodic lattice.

pub mod active;
pub mod build;
pub mod check;
pub mod collect;
pub mod conjugate_gradient;
pub mod effects;
pub mod error;
pub mod estimate;
pub mod fields;
pub mod fronts;
pub mod integrator;
pub mod kernel;
pub mod lattice;
pub mod limits;
pub mod modal;
pub mod observe;
pub mod packing;
pub mod place;
pub mod probes;
pub mod reference;
pub mod run;
pub mod scene;
pub mod source;
pub mod static_solve;
pub mod stiffness;
pub mod strips;
pub mod subnormal;
pub mod summary;
pub mod three;
pub mod zone;

pub use check::{Plan, Resolver};
pub use collect::{Collector, RunResult};
pub use error::{LatticeError, Problem, RunError, SceneError};
pub use fields::Dofs;
pub use integrator::{EnergyRow, Simulation};
pub use lattice::{Boundary, Edge, EdgeKind, Extent, Lattice};
pub use limits::Limits;
pub use observe::{Observer, ObserverError};
pub use packing::ScenePacking;
pub use run::{RunOptions, run_observed, run_plan};
pub use summary::Summary;
