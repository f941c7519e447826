//! A user observer: runs `scenes/vertical-small.toml` in-process (nothing is written), keeps one
//! probe's displacement in memory as the run goes, and prints its peak.
//!
//! `cargo run --release --example probe_peak [-- SCENE.toml [PROBE]]` (default: the small
//! vertical-input wall and its probe `above`, 2 m above the source).

use continuumnize::packings;
use continuumnize::rbsm::observe::{Observer, ObserverError, ProbeSample, RunStart};
use continuumnize::rbsm::{RunOptions, check, run_observed};
use std::path::PathBuf;

/// The displacement (u1, u2, θ3) of one probe against time, kept in memory.
struct ProbeTrace {
    /// The probe's name in the scene.
    name: String,
    /// Its index in the plan, found when the run starts.
    index: Option<usize>,
    /// (t, u) per sample, s and m (rad for θ3).
    samples: Vec<(f64, [f64; 3])>,
}

impl Observer for ProbeTrace {
    fn start(&mut self, run: &RunStart<'_>) -> Result<(), ObserverError> {
        let index = run.plan.probes.iter().position(|p| p.name == self.name);
        // An error from an observer stops the run, and the run returns it.
        self.index = Some(index.ok_or(format!("the scene has no probe `{}`", self.name))?);
        Ok(())
    }

    fn probe(&mut self, s: &ProbeSample<'_>) -> Result<(), ObserverError> {
        if Some(s.index) == self.index {
            self.samples.push((s.t, s.u));
        }
        Ok(())
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let scene = args.next().map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/vertical-small.toml"),
        PathBuf::from,
    );
    let name = args.next().unwrap_or_else(|| "above".to_string());
    let plan = check::load(&scene, &packings::resolve_for_scene, None)?;
    let mut trace = ProbeTrace {
        name,
        index: None,
        samples: Vec::new(),
    };
    let summary = run_observed(&plan, RunOptions::default(), &mut trace)?;
    println!(
        "{}: {} blocks, {} steps in {:.2} s",
        scene.display(),
        summary.blocks,
        summary.steps,
        summary.wall_seconds
    );
    // The peak of the translation |u| = √(u1² + u2²) at the probe.
    let peak = trace
        .samples
        .iter()
        .map(|(t, u)| (*t, u[0].hypot(u[1]), *u))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or("the probe recorded nothing")?;
    let (t, mag, u) = peak;
    println!(
        "probe `{}`: {} samples; peak |u| = {mag:.6e} m at t = {:.6} ms (u1 = {:.6e} m, u2 = {:.6e} m)",
        trace.name,
        trace.samples.len(),
        t * 1e3,
        u[0],
        u[1]
    );
    Ok(())
}
