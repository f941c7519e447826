//! continuumnize: from a declared packing of rigid blocks (brick bonds, block walls, granule
//! networks) to its equivalent continuum, its wave properties at any accuracy, and an RBSM
//! simulator that verifies them.
//!
//! Declare a packing with [`packing!`] (validated and expanded at compile time) or load one from
//! TOML with [`packing_file::load`]; both implement [`Packing`]. This facade re-exports the
//! workspace's crates, one per stage of the data flow.
//!
//! # Declaring a packing and its long-wave velocities
//!
//! [`packing!`] checks the declaration at compile time (unit vectors, orthogonality, contact
//! faces that tessellate the block, …) and expands into a unit type implementing [`Packing`]:
//!
//! ```
//! use continuumnize::velocities::{long_waves, spin_frequency};
//! use continuumnize::{Direction, Material, Packing};
//!
//! continuumnize::packing! {
//!     /// Stack bond: aligned columns of bricks.
//!     pub Stack {
//!         dim: 2,
//!         params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
//!         block: cuboid(a1, a2, b),
//!         contacts: {
//!             head: { r: [a1, 0], n: [1, 0], t: [0, 1], half: [a2, b] },
//!             bed:  { r: [0, a2], n: [0, 1], t: [-1, 0], half: [a1, b] },
//!         },
//!     }
//! }
//!
//! let params = Stack.default_params();
//! // `checked_discrete` refuses bad parameters and materials (`discrete` does not check).
//! let d = Stack.checked_discrete(&params, &Material::PAPER)?;
//! let waves = long_waves(&d, Direction::degrees(0.0))?;
//! for w in &waves {
//!     println!("{}: {:.1} m/s", w.label, w.velocity);
//! }
//! assert_eq!(waves.len(), 2); // p and s
//! assert!(waves.iter().all(|w| w.velocity > 1000.0));
//! assert!(spin_frequency(&d) > 1e5); // rad/s
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # A dispersion sweep
//!
//! [`Dispersion`] solves every branch at a wave number ξ (rad/m) in a [`Direction`] (built
//! with its unit, so it cannot be swapped with ξ), for any [`Model`]; [`Dispersion::sweep`]
//! tracks the branches along a ray.
//!
//! ```
//! use continuumnize::packings::RunningBond;
//! use continuumnize::{Direction, Dispersion, Material, Model, Packing, Status};
//!
//! let params = RunningBond.default_params();
//! let solver = Dispersion::new(&RunningBond, &params, &Material::PAPER)?;
//! let a1 = params.get("a1").unwrap();
//! let xis: Vec<f64> = (0..=10).map(|i| 0.1 * i as f64 / a1).collect(); // ξa1 = 0 … 1
//! let order8 = Model::order(8)?; // an error unless even and ≤ 400
//! for model in [Model::Isc, Model::SOC, order8] {
//!     let points = solver.sweep(model, Direction::degrees(0.0), &xis)?;
//!     let last = points.last().unwrap();
//!     for b in &last.branches {
//!         match b.omega() {
//!             Some(w) => println!("{model} ξa1 = 1: {} branch ω = {w:.4e} rad/s", b.label),
//!             // SOC's shear branch loses positive definiteness at ξa1 ≈ 0.667 (ω² < 0).
//!             None => println!("{model} ξa1 = 1: {} branch unstable, ω² = {:.3e}", b.label, b.omega2),
//!         }
//!     }
//!     if model == Model::Isc {
//!         // ISC is the lattice itself: always stable.
//!         assert!(last.branches.iter().all(|b| b.status == Status::Stable));
//!     }
//! }
//! // One point, in a direction given in radians:
//! let p = solver.solve(Model::Isc, Direction::radians(0.5), 20.0)?;
//! assert_eq!(p.branches.len(), 3); // u1, u2, θ3
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # A TOML packing from a string
//!
//! [`packing_file::from_str`] (and [`packing_file::load`] for a file) applies the same rules
//! as the macro and names the source in its messages:
//!
//! ```
//! use continuumnize::{Direction, Dispersion, Material, Model, Packing, packing_file};
//! use std::path::Path;
//!
//! let text = r#"
//! name = "stack-bond"
//! dim = 2
//! [params]
//! a1 = 0.03
//! a2 = 0.015
//! b = 0.02
//! [block]
//! cuboid = ["a1", "a2", "b"]
//! [[contact]]
//! name = "head"
//! r = ["a1", "0"]
//! n = ["1", "0"]
//! t = ["0", "1"]
//! half = ["a2", "b"]
//! [[contact]]
//! name = "bed"
//! r = ["0", "a2"]
//! n = ["0", "1"]
//! t = ["-1", "0"]
//! half = ["a1", "b"]
//! "#;
//! let packing = packing_file::from_str(text, Path::new("stack.toml"))?;
//! assert_eq!(packing.description().name, "stack-bond");
//! let solver = Dispersion::new(&packing, &packing.default_params(), &Material::PAPER)?;
//! let p = solver.solve(Model::Oc, Direction::degrees(90.0), 10.0)?;
//! assert!(p.branches.iter().all(|b| b.omega2 >= 0.0));
//!
//! // A bad file is refused with the file, the contact and the field:
//! let bad = text.replacen(r#"n = ["1", "0"]"#, r#"n = ["2", "0"]"#, 1);
//! let e = packing_file::from_str(&bad, Path::new("stack.toml")).unwrap_err();
//! assert!(e.to_string().contains("stack.toml"), "{e}");
//! assert!(e.to_string().contains("unit"), "{e}");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! More: `examples/dispersion.rs` (a dispersion table from Rust) and `examples/own_bond.rs` (a
//! bond of your own), run with `cargo run --release --example NAME`.

pub use continuumnize_macros::packing;
pub use continuumnize_runtime::*;

/// The double-FFT analysis of recorded strips and damping estimates.
pub use continuumnize_analysis as analysis;
/// File formats shared by every stage: atomic writes, CSV, the strip format.
pub use continuumnize_formats as formats;
/// The built-in packings (running bond, stack bond, 3D walls).
pub use continuumnize_packings as packings;
/// The RBSM simulator.
pub use continuumnize_rbsm as rbsm;
/// Figures, output files, recorders and studies.
pub use continuumnize_report as report;
