//! The command-line interface: one file per subcommand.

pub mod common;
pub mod cost;
pub mod dispersion;
pub mod fft;
pub mod report;
pub mod simulate;
pub mod tensors;
pub mod velocities;

use clap::{Parser, Subcommand};

/// continuumnize: equivalent continua and wave properties of block packings, and an RBSM
/// simulator to verify them. With no subcommand, runs `report` on the paper's default case.
#[derive(Parser, Debug)]
#[command(name = "continuumnize", version, about)]
pub struct Cli {
    /// What to do (default: report).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// The main job: tensors, velocities against closed forms, dispersion; written under out/.
    Report(report::Args),
    /// Non-zero components of the continuum tensors c, q, d, v as formulas and values.
    Tensors(tensors::Args),
    /// Long-wave p and s velocities, mode shapes and the spin frequency.
    Velocities(velocities::Args),
    /// Dispersion ω(ξ) of one or more models along rays.
    Dispersion(dispersion::Args),
    /// What accuracy costs in time: every model's time per point and error against ISC.
    Cost(cost::Args),
    /// Run an RBSM scene (TOML): waves, energy, probes, strips, snapshots with fronts.
    Simulate(simulate::Args),
    /// Double FFT of recorded strips (or of a scene's, running it first) against OC, SOC, ISC.
    Fft(fft::Args),
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> Result<(), common::InputError> {
    match cli.command {
        None => {
            let args = <report::Args as clap::FromArgMatches>::from_arg_matches(
                &<report::Args as clap::Args>::augment_args(clap::Command::new("report"))
                    .get_matches_from(["report"]),
            )
            .expect("defaults parse");
            report::run(&args)
        }
        Some(Command::Report(a)) => report::run(&a),
        Some(Command::Tensors(a)) => tensors::run(&a),
        Some(Command::Velocities(a)) => velocities::run(&a),
        Some(Command::Dispersion(a)) => dispersion::run(&a),
        Some(Command::Simulate(a)) => simulate::run(&a),
        Some(Command::Cost(a)) => cost::run(&a),
        Some(Command::Fft(a)) => fft::run(&a),
    }
}
