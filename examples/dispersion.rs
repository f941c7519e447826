//! Dispersion from Rust: the paper's running bond at 0° (ξa1 from 0 to 1.5), every branch of
//! ISC (the exact lattice) against SOC, OC and order 8, printed as a small table of ω and the
//! relative difference from ISC.
//!
//! `cargo run --release --example dispersion [-- THETA_DEG]` (default 0).

use continuumnize::packings::RunningBond;
use continuumnize::{Direction, Dispersion, Material, Model, Packing};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let theta_deg: f64 = match std::env::args().nth(1) {
        Some(t) => t.parse()?,
        None => 0.0,
    };
    let direction = Direction::degrees(theta_deg);
    let params = RunningBond.default_params();
    let a1 = params.get("a1").expect("the running bond has a1");
    let solver = Dispersion::new(&RunningBond, &params, &Material::PAPER)?;

    // ξa1 = 0.25, 0.5, …, 1.5 (tracking needs a fine path, so sweep finely and print a few).
    let xias: Vec<f64> = (1..=60).map(|i| 0.025 * i as f64).collect();
    let xis: Vec<f64> = xias.iter().map(|x| x / a1).collect();
    let models = [Model::SOC, Model::Oc, Model::order(8)?];
    let isc = solver.sweep(Model::Isc, direction, &xis)?;
    let others = models
        .iter()
        .map(|&m| solver.sweep(m, direction, &xis))
        .collect::<Result<Vec<_>, _>>()?;

    println!(
        "running bond, θ = {direction}: ω (rad/s) of ISC and the relative difference of each model"
    );
    print!("{:>6} {:>6} {:>12}", "ξa1", "branch", "ISC");
    for m in &models {
        print!(" {:>10}", m.to_string());
    }
    println!();
    for (i, p) in isc.iter().enumerate() {
        if (i + 1) % 10 != 0 {
            continue;
        }
        for b in &p.branches {
            let w = b.omega().unwrap_or(f64::NAN);
            print!("{:>6.2} {:>6} {:>12.5e}", xias[i], b.label.name(), w);
            for sweep in &others {
                // The same tracked branch index in the model's sweep.
                let mb = sweep[i].branches.iter().find(|x| x.index == b.index);
                match mb.and_then(|x| x.omega()) {
                    Some(wm) => print!(" {:>+10.2e}", (wm - w) / w),
                    None => print!(" {:>10}", "unstable"),
                }
            }
            println!();
        }
    }
    Ok(())
}
