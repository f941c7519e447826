//! `continuumnize velocities`: long-wave p and s velocities with mode shapes, and the spin
//! frequency.

use super::common::{self, CellResolved, Format, InputError, PackingArgs, Resolved, Target};
use continuumnize::bond;
use continuumnize::velocities::{Wave, long_waves, spin_frequencies, spin_frequency};

/// Options of `velocities`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub packing: PackingArgs,
    /// Directions of propagation, degrees from x (comma-separated).
    #[arg(long, default_value = "0,90", value_delimiter = ',', value_parser = common::degrees,
          allow_hyphen_values = true)]
    pub theta: Vec<f64>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// The long-wave branches in one direction.
#[derive(serde::Serialize)]
pub struct Direction {
    /// θ, degrees.
    pub theta_deg: f64,
    /// The branches, slowest first.
    pub waves: Vec<Wave>,
}

/// Long-wave properties of a resolved packing in the given directions.
pub fn compute(
    r: &Resolved,
    thetas: &[f64],
) -> Result<(f64, Vec<f64>, Vec<Direction>), InputError> {
    let d = r.packing.discrete(&r.params, &r.material);
    let mut out = Vec::new();
    for &t in thetas {
        let waves = long_waves(&d, continuumnize::Direction::degrees(t))
            .map_err(|e| InputError::one(e.to_string()))?;
        out.push(Direction {
            theta_deg: t,
            waves,
        });
    }
    Ok((spin_frequency(&d), spin_frequencies(&d), out))
}

/// Text form of one direction.
pub fn text(dir: &Direction, dofs: &[&str]) -> String {
    let mut s = format!("θ = {}°\n", dir.theta_deg);
    let fastest = dir.waves.iter().map(|w| w.velocity).fold(0.0, f64::max);
    for w in &dir.waves {
        // Below the printed digits a component is a rounded zero: print it without its sign.
        let mode: Vec<String> = w
            .mode
            .iter()
            .map(|v| if v.abs() < 5e-13 { 0.0 } else { *v })
            .map(|v| format!("{v:.12}"))
            .collect();
        if flexural_without_speed(w, fastest) {
            s += &format!(
                "  {}: no long-wave speed: the flexural wave is dispersive (ω ∝ ξ², so ω/ξ → 0)   mode {{{}}} = {{{}}}\n",
                w.label,
                dofs.join(", "),
                mode.join(", ")
            );
            continue;
        }
        s += &format!(
            "  {}: {:>14.8} m/s   mode {{{}}} = {{{}}}\n",
            w.label,
            w.velocity,
            dofs.join(", "),
            mode.join(", ")
        );
    }
    s
}

/// Whether `w` is an out-of-plane (f) wave whose long-wave speed vanishes: the bending wave of
/// a single leaf, ω ∝ ξ² (its JSON `velocity` is that 0).
pub fn flexural_without_speed(w: &Wave, fastest: f64) -> bool {
    // The condensed acoustic tensor holds the flexural c² = 0 only to its rounding, ε‖Γ‖, so
    // c comes out as large as √ε·c_max ≈ 1e-8·c_max (a cell of several blocks); a real long-wave
    // speed is many orders above that.
    w.label == continuumnize::Label::F && w.velocity.abs() <= 1e-6 * fastest
}

/// DOF names of the mode vector.
pub fn mode_names(r: &Resolved) -> Vec<String> {
    match r.packing.description().dim {
        continuumnize::Dim::Two => ["u1", "u2", "θ3/(iξ)"].map(String::from).to_vec(),
        continuumnize::Dim::Three => ["u1", "u2", "u3", "θ1/(iξ)", "θ2/(iξ)", "θ3/(iξ)"]
            .map(String::from)
            .to_vec(),
    }
}

/// The DOF names of a cell's long-wave mode: the common translation U, then every block's
/// internal amplitudes β (the cell's motion is T U + iξ β).
pub fn cell_mode_names(c: &CellResolved) -> Vec<String> {
    let (trans, dofs): (&[&str], &[&str]) = match c.cell.dim {
        continuumnize::Dim::Two => (&["u1", "u2"], &["u1", "u2", "θ3"]),
        continuumnize::Dim::Three => (&["u1", "u2", "u3"], &["u1", "u2", "u3", "θ1", "θ2", "θ3"]),
    };
    let mut out: Vec<String> = trans.iter().map(|s| s.to_string()).collect();
    for b in &c.cell.blocks {
        out.extend(dofs.iter().map(|d| format!("{d}[{}]/(iξ)", b.name)));
    }
    out
}

/// The optical frequencies at ξ = 0, rad/s, with their labels.
pub type Optical = Vec<(f64, continuumnize::Label)>;

/// Long-wave properties of a several-block packing: the optical frequencies at ξ = 0 (ω, rad/s,
/// with their labels) and the long-wave branches per direction.
pub fn compute_cell(
    c: &CellResolved,
    thetas: &[f64],
) -> Result<(Optical, Vec<Direction>), InputError> {
    let e = |e: bond::BondError| InputError::one(e.to_string());
    let mut out = Vec::new();
    for &t in thetas {
        let waves = bond::long_waves(&c.cell, continuumnize::Direction::degrees(t)).map_err(e)?;
        out.push(Direction {
            theta_deg: t,
            waves,
        });
    }
    Ok((bond::optical_frequencies(&c.cell).map_err(e)?, out))
}

/// Text lines of the optical frequencies.
pub fn optical_text(optical: &[(f64, continuumnize::Label)]) -> String {
    optical
        .iter()
        .map(|(w, l)| format!("optical ({l}) ω(ξ = 0) = {w:.8e} rad/s\n"))
        .collect()
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<(), InputError> {
    let thetas = args.theta.clone();
    super::common::each_once("--theta", &thetas)?;
    match args.packing.resolve_any()? {
        Target::One(r) => run_one(args, &r, &thetas),
        Target::Cell(c) => {
            let (optical, dirs) = compute_cell(&c, &thetas)?;
            let name = &c.packing.description().name;
            match args.format {
                Format::Json => println!(
                    "{}",
                    serde_json::to_string_pretty(&serde_json::json!({
                        "packing": name,
                        "blocks": c.cell.blocks.iter().map(|b| &b.name).collect::<Vec<_>>(),
                        "rho_eff": bond::rho_eff(&c.cell),
                        "optical_frequencies": optical
                            .iter()
                            .map(|(w, l)| serde_json::json!({"omega": w, "label": l}))
                            .collect::<Vec<_>>(),
                        "directions": dirs,
                    }))
                    .expect("serialisable")
                ),
                _ => {
                    println!(
                        "Long-wave properties of `{name}` ({} blocks per cell, ρ_eff = {:.6} kg/m³):",
                        c.cell.blocks.len(),
                        bond::rho_eff(&c.cell)
                    );
                    print!("{}", optical_text(&optical));
                    let names = cell_mode_names(&c);
                    let names: Vec<&str> = names.iter().map(String::as_str).collect();
                    for d in &dirs {
                        print!("{}", text(d, &names));
                    }
                }
            }
            Ok(())
        }
    }
}

fn run_one(args: &Args, r: &Resolved, thetas: &[f64]) -> Result<(), InputError> {
    let (spin, spins, dirs) = compute(r, thetas)?;
    match args.format {
        Format::Json => println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "packing": r.packing.description().name,
                "spin_frequency": spin,
                "spin_frequencies": spins,
                "directions": dirs,
            }))
            .expect("serialisable")
        ),
        _ => {
            println!(
                "Long-wave properties of `{}`:",
                r.packing.description().name
            );
            println!("spin frequency ω_spin = {spin:.8e} rad/s");
            let names = mode_names(r);
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            for d in &dirs {
                print!("{}", text(d, &names));
            }
        }
    }
    Ok(())
}
