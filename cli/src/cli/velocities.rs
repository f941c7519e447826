//! `continuumnize velocities`: long-wave p and s velocities with mode shapes, and the spin
//! frequency.

use super::common::{self, Format, InputError, PackingArgs, Resolved};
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
        let mode: Vec<String> = w.mode.iter().map(|v| format!("{v:.12}")).collect();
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
    w.label == continuumnize::Label::F && w.velocity.abs() <= 1e-9 * fastest
}

/// DOF names of the mode vector.
pub fn mode_names(r: &Resolved) -> Vec<&'static str> {
    match r.packing.description().dim {
        continuumnize::Dim::Two => vec!["u1", "u2", "θ3/(iξ)"],
        continuumnize::Dim::Three => vec!["u1", "u2", "u3", "θ1/(iξ)", "θ2/(iξ)", "θ3/(iξ)"],
    }
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<(), InputError> {
    let thetas = args.theta.clone();
    let r = args.packing.resolve()?;
    let (spin, spins, dirs) = compute(&r, &thetas)?;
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
            let names = mode_names(&r);
            for d in &dirs {
                print!("{}", text(d, &names));
            }
        }
    }
    Ok(())
}
