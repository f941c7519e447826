//! A fixed workload of the dispersion engine's hot path, for an instruction profiler: the
//! running bond's ISC point of `benches/dispersion.rs` (θ = 0.6 rad, ξ = 25 rad/m, labels and
//! group velocities), the long-wave point ξ = 0, its 301-point tracked sweep, the multi-leaf
//! wall's 3D point at the same ξ (`point3d`) or the single leaf's, whose flexural block is
//! condensed (`leaf3d`), or the Flemish wall's point of the bench `cell_point_wall` (ξ = 15
//! rad/m, its flexural column condensed) under ISC (`wall`) or order 8 (`wall8`), or the
//! Flemish bond's of the bench `cell_point` (2D, 6 × 6, ξ = 15 rad/m: `bond`), repeated.
//!
//! `cargo build --release --example point_profile`, then
//! `valgrind --tool=callgrind target/release/examples/point_profile [point|zero|sweep|sweep_into|point3d|leaf3d|wall|wall8|bond]`
//! (instruction counts repeat exactly, whatever else the machine does; divide by the calls
//! printed). Times come from `cargo bench --bench dispersion`, not from here.

use continuumnize::bond::BondDispersion;
use continuumnize::packings::{
    FlemishBond, FlemishWall, MultiLeafWall, RunningBond, RunningBondWall,
};
use continuumnize::{Direction, Dispersion, Material, Model, Packing};
use std::hint::black_box;

fn main() {
    let p = &RunningBond;
    let s = Dispersion::new(p, &p.default_params(), &Material::PAPER).expect("the defaults");
    let what = std::env::args().nth(1).unwrap_or_else(|| "point".into());
    let dir = Direction::radians(0.6);
    let calls = match what.as_str() {
        "point" => {
            for _ in 0..100_000 {
                black_box(s.solve(Model::Isc, dir, black_box(25.0)).expect("solved"));
            }
            100_000
        }
        "zero" => {
            for _ in 0..2_000 {
                black_box(s.solve(Model::Isc, dir, black_box(0.0)).expect("solved"));
            }
            2_000
        }
        "sweep" => {
            let xis: Vec<f64> = (0..=300).map(|i| i as f64 * 1.5 / 300.0 / 0.03).collect();
            for _ in 0..300 {
                black_box(s.sweep(Model::Isc, dir, black_box(&xis)).expect("swept"));
            }
            300
        }
        "sweep_into" => {
            let xis: Vec<f64> = (0..=300).map(|i| i as f64 * 1.5 / 300.0 / 0.03).collect();
            let mut out = Vec::new();
            for _ in 0..3_000 {
                s.sweep_into(Model::Isc, dir, black_box(&xis), &mut out)
                    .expect("swept");
                black_box(&out);
            }
            3_000
        }
        "point3d" | "leaf3d" => {
            let p: &dyn Packing = if what == "point3d" {
                &MultiLeafWall
            } else {
                &RunningBondWall
            };
            let s =
                Dispersion::new(p, &p.default_params(), &Material::PAPER).expect("the defaults");
            for _ in 0..20_000 {
                black_box(s.solve(Model::Isc, dir, black_box(25.0)).expect("solved"));
            }
            20_000
        }
        "wall" | "wall8" => {
            let p = FlemishWall::packing();
            let cell = p
                .cell(&p.default_params(), &Material::PAPER)
                .expect("the defaults");
            let d = BondDispersion::new(cell).expect("the defaults");
            let model = if what == "wall" {
                Model::Isc
            } else {
                Model::order_const(8)
            };
            for _ in 0..200 {
                black_box(d.solve(model, dir, black_box(15.0)).expect("solved"));
            }
            200
        }
        "bond" => {
            let p = FlemishBond::packing();
            let cell = p
                .cell(&p.default_params(), &Material::PAPER)
                .expect("the defaults");
            let d = BondDispersion::new(cell).expect("the defaults");
            for _ in 0..2_000 {
                black_box(d.solve(Model::Isc, dir, black_box(15.0)).expect("solved"));
            }
            2_000
        }
        other => {
            eprintln!(
                "point_profile: unknown workload `{other}` (point, zero, sweep, sweep_into, point3d, leaf3d, wall, wall8 or bond)"
            );
            std::process::exit(2);
        }
    };
    println!("{what}: {calls} calls");
}
