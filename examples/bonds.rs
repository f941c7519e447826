//! Draws the ISC dispersion of every built-in bond with several blocks per cell (or polygonal
//! blocks, or joints of their own stiffness) into `docs/figures/bonds/<name>.png` (a 3D cell,
//! with more bands: `<name>-0.png` and `<name>-90.png`): the rays θ = 0° and 90°, each from ξ = 0 to the edge of the Brillouin zone along it (found from the
//! reciprocal lattice), and prints the long-wave velocities and the optical frequencies at
//! ξ = 0. Run from the repository root:
//!
//! ```sh
//! cargo run --release --example bonds
//! ```

use continuumnize::bond::{self, BondDispersion, Cell};
use continuumnize::nalgebra::{Matrix2, Vector2, Vector3};
use continuumnize::packings::builtin_any;
use continuumnize::report::figures::{self, DispersionRay};
use continuumnize::report::plot;
use continuumnize::{AnyPacking, Direction, Material, Model, Point};
use std::path::Path;

/// The bonds drawn.
const BONDS: [&str; 7] = [
    "running-bond-weak-head",
    "flemish-bond",
    "english-bond",
    "basket-weave",
    "hexagonal",
    "herringbone",
    "flemish-wall",
];

/// The wave number, rad/m, at which the ray e leaves the first Brillouin zone of a 2D lattice:
/// the nearest Bragg plane, min over reciprocal vectors G with G·e > 0 of |G|²/(2 G·e).
fn zone_edge(lattice: &[Vector3<f64>], e: Vector3<f64>) -> f64 {
    let a = Matrix2::new(lattice[0].x, lattice[1].x, lattice[0].y, lattice[1].y);
    let b = a
        .try_inverse()
        .expect("the lattice is not degenerate")
        .transpose()
        * std::f64::consts::TAU;
    let e = Vector2::new(e.x, e.y);
    let mut best = f64::INFINITY;
    for m in -4i32..=4 {
        for n in -4i32..=4 {
            let g = b.column(0) * m as f64 + b.column(1) * n as f64;
            let ge = g.dot(&e);
            if ge > 1e-9 * g.norm() {
                best = best.min(g.norm_squared() / (2.0 * ge));
            }
        }
    }
    best
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = root.join("docs/figures/bonds");
    std::fs::create_dir_all(&out).expect("docs/figures/bonds can be created");
    let m = Material::PAPER;
    for name in BONDS {
        let packing = builtin_any(name).expect("a built-in bond");
        let params = packing.default_params();
        let cell: Cell = match &packing {
            AnyPacking::Block(p) => {
                let d = p
                    .checked_discrete(&params, &m)
                    .expect("the defaults are valid");
                Cell::from_discrete(&d)
            }
            AnyPacking::Cell(c) => c.cell(&params, &m).expect("the defaults are valid"),
        };
        let solver = BondDispersion::new(cell.clone()).expect("a valid cell");
        let length_name = if params.get("a1").is_some() {
            "a1"
        } else {
            params.names()[0].as_str()
        };
        let length = params.get(length_name).expect("declared");
        let mut swept: Vec<(f64, Vec<Point>)> = Vec::new();
        for theta in [0.0, 90.0] {
            let dir = Direction::degrees(theta);
            let edge = zone_edge(&cell.lattice, dir.unit());
            let xis: Vec<f64> = (0..=200).map(|i| edge * i as f64 / 200.0).collect();
            let points = solver.sweep(Model::Isc, dir, &xis).expect("ISC solves");
            swept.push((theta, points.iter().map(|p| p.to_point()).collect()));
            println!(
                "{name}: θ = {theta}°: zone edge ξ{length_name} = {:.4}",
                edge * length
            );
        }
        let rays: Vec<DispersionRay<'_>> = swept
            .iter()
            .map(|(theta, points)| DispersionRay {
                model: Model::Isc,
                theta_deg: *theta,
                length_name,
                length,
                points,
            })
            .collect();
        let title = |rays: &str| {
            format!(
                "ISC dispersion of {name} ({} block{} per cell{rays}), to the zone edge",
                cell.blocks.len(),
                if cell.blocks.len() == 1 { "" } else { "s" }
            )
        };
        // Up to 12 bands share one figure for both rays; more (a 3D cell) get a figure per ray.
        let mut paths = Vec::new();
        if solver.bloch().masses.len() <= 12 {
            let path = out.join(format!("{name}.png"));
            plot::line_plot(&path, &figures::dispersion_plot(&rays, &title(""))).expect("drawn");
            paths.push(path);
        } else {
            for ray in &rays {
                let t = ray.theta_deg;
                let path = out.join(format!("{name}-{t}.png"));
                let one = std::slice::from_ref(ray);
                plot::line_plot(
                    &path,
                    &figures::dispersion_plot(one, &title(&format!(", θ = {t}°"))),
                )
                .expect("drawn");
                paths.push(path);
            }
        }
        for theta in [0.0, 90.0] {
            let waves = bond::long_waves(&cell, Direction::degrees(theta)).expect("long waves");
            let v: Vec<String> = waves
                .iter()
                .map(|w| format!("c_{} = {:.2} m/s", w.label, w.velocity))
                .collect();
            println!("{name}: θ = {theta}°: {}", v.join(", "));
        }
        let optical = bond::optical_frequencies(&cell).expect("optical");
        let rot: Vec<String> = optical
            .iter()
            .map(|(w, l)| format!("{l} {w:.4e}"))
            .collect();
        println!("{name}: optical ω(ξ = 0), rad/s: {}", rot.join(", "));
        for path in &paths {
            println!("wrote {}", path.display());
        }
    }
}
