//! A bond of your own: a "soldier course" of bricks standing on end (the long side vertical),
//! each course offset by half a brick, declared with `packing!` — checked at compile time —
//! and its long-wave velocities and spin frequency computed from it; then a running bond of
//! alternating clay and concrete courses with mortar-weakened bed joints, in the several-block
//! form (two blocks per cell, a density and a joint stiffness of their own), and its long
//! waves, optical frequencies and a dispersion point.
//!
//! `cargo run --release --example own_bond`

use continuumnize::bond::{self, BondDispersion};
use continuumnize::velocities::{long_waves, spin_frequency};
use continuumnize::{Direction, Material, Model, Packing};

continuumnize::packing! {
    /// Bricks on end (half-sizes: 15 mm wide, 30 mm tall, 20 mm deep), courses offset by half
    /// a brick: the running bond turned through 90°.
    pub Soldier {
        name: "soldier-bond",
        dim: 2,
        params: { w = 0.015, hh = 0.03, b = 0.02 },
        block: cuboid(w, hh, b),
        orders: [2, 4, 8],
        contacts: {
            // Side joints between neighbours in a course, and bed joints to the two bricks
            // of the course above, each over half the brick's width.
            side:       { r: [w, 0],      n: [1, 0], t: [0, 1],  half: [hh, b] },
            bed_right:  { r: [w/2, hh],   n: [0, 1], t: [-1, 0], half: [w/2, b] },
            bed_left:   { r: [-w/2, hh],  n: [0, 1], t: [-1, 0], half: [w/2, b] },
        },
    }
}

continuumnize::packing! {
    /// The running bond with every other course of concrete (30 % denser than the clay) and bed
    /// joints at half the material's stiffness: two blocks per cell.
    pub ClayConcrete {
        name: "clay-concrete",
        dim: 2,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        blocks: {
            clay:     { shape: cuboid(a1, a2, b), at: [0, 0] },
            concrete: { shape: cuboid(a1, a2, b), at: [a1, 2*a2], rho: 1.3*rho },
        },
        lattice: [[2*a1, 0], [0, 4*a2]],
        contacts: {
            head_clay:     { from: clay, to: clay, cell: [1, 0], n: [1, 0], t: [0, 1], half: [a2, b] },
            head_concrete: { from: concrete, to: concrete, cell: [1, 0], n: [1, 0], t: [0, 1], half: [a2, b] },
            bed_up_right:  { from: clay, to: concrete, n: [0, 1], t: [-1, 0], half: [a1/2, b], stiffness: [k/2, h/2] },
            bed_up_left:   { from: clay, to: concrete, cell: [-1, 0], n: [0, 1], t: [-1, 0], half: [a1/2, b], stiffness: [k/2, h/2] },
            bed_on_right:  { from: concrete, to: clay, cell: [1, 1], n: [0, 1], t: [-1, 0], half: [a1/2, b], stiffness: [k/2, h/2] },
            bed_on_left:   { from: concrete, to: clay, cell: [0, 1], n: [0, 1], t: [-1, 0], half: [a1/2, b], stiffness: [k/2, h/2] },
        },
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    soldier()?;
    clay_concrete()
}

fn clay_concrete() -> Result<(), Box<dyn std::error::Error>> {
    let packing = ClayConcrete::packing();
    let params = packing.default_params();
    // The geometry rules of the several-block form are checked again at these values.
    let cell = packing.cell(&params, &Material::PAPER)?;
    println!(
        "\n{} ({} blocks per cell):",
        packing.description().name,
        cell.blocks.len()
    );
    for (w, label) in bond::optical_frequencies(&cell)? {
        println!("optical ({label}) ω(ξ = 0) = {w:.6e} rad/s");
    }
    for theta in [0.0, 45.0, 90.0] {
        let waves = bond::long_waves(&cell, Direction::degrees(theta))?;
        let list: Vec<String> = waves
            .iter()
            .map(|w| format!("{} {:.2} m/s", w.label, w.velocity))
            .collect();
        println!("θ = {theta:>4}°: {}", list.join(", "));
    }
    let solver = BondDispersion::new(cell)?;
    let point = solver.solve(Model::Isc, Direction::degrees(30.0), 25.0)?;
    let omegas: Vec<String> = point
        .branches
        .iter()
        .map(|b| format!("{} {:.1}", b.label, b.omega().unwrap_or(f64::NAN)))
        .collect();
    println!(
        "ISC at ξ = 25 rad/m, θ = 30°: ω = {} rad/s",
        omegas.join(", ")
    );
    Ok(())
}

fn soldier() -> Result<(), Box<dyn std::error::Error>> {
    let mut params = Soldier.default_params();
    // Parameters are checked again at run time (`checked_discrete`): try w = -0.01.
    params.set("w", 0.0125)?;
    let d = Soldier.checked_discrete(&params, &Material::PAPER)?;
    println!("{} with w = 0.0125 m:", Soldier.description().name);
    println!("spin frequency ω_spin = {:.6e} rad/s", spin_frequency(&d));
    for theta in [0.0, 45.0, 90.0] {
        let waves = long_waves(&d, Direction::degrees(theta))?;
        let list: Vec<String> = waves
            .iter()
            .map(|w| format!("{} {:.2} m/s", w.label, w.velocity))
            .collect();
        println!("θ = {theta:>4}°: {}", list.join(", "));
    }
    Ok(())
}
