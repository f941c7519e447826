//! A bond of your own: a "soldier course" of bricks standing on end (the long side vertical),
//! each course offset by half a brick, declared with `packing!` — checked at compile time —
//! and its long-wave velocities and spin frequency computed from it.
//!
//! `cargo run --release --example own_bond`

use continuumnize::velocities::{long_waves, spin_frequency};
use continuumnize::{Direction, Material, Packing};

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

fn main() -> Result<(), Box<dyn std::error::Error>> {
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
