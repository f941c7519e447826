//! The `continuumnize` command line.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let parsed = cli::Cli::parse();
    match cli::run(parsed) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            for line in &e.0 {
                eprintln!("error: {line}");
            }
            ExitCode::from(2)
        }
    }
}
