//! Figs. 4–6 of the paper: the full 20.3 m × 13.0 m wall with the vertical and the horizontal
//! input, run to 2 ms; writes under `out/wave_fronts/<scene>/` the colour maps of |u| with the
//! predicted p and s fronts (Fig. 4), the P–P and S–S profiles near the fronts with the
//! predicted positions (Figs. 5–6), and prints the measured against the predicted fronts.
//!
//! `cargo run --release --example wave_fronts [-- SCENE.toml ...]` (default: scenes/vertical.toml
//! and scenes/horizontal.toml).

use continuumnize::packings;
use continuumnize::rbsm::Collector;
use continuumnize::rbsm::check;
use continuumnize::rbsm::run::{RunOptions, run_observed};
use continuumnize::report::plot::{LinePlot, LineStyle, P_COLOR, Series, line_plot};
use continuumnize::report::recorders::RunFiles;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut scenes: Vec<PathBuf> = std::env::args().skip(1).map(PathBuf::from).collect();
    if scenes.is_empty() {
        scenes = vec![
            root.join("scenes/vertical.toml"),
            root.join("scenes/horizontal.toml"),
        ];
    }
    for scene in &scenes {
        let plan = check::load(scene, &packings::resolve_for_scene, None)?;
        let stem = scene
            .file_stem()
            .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
        let out = PathBuf::from("out/wave_fronts").join(&stem);
        println!(
            "{}: {} blocks, {} steps …",
            scene.display(),
            plan.lattice.len(),
            plan.steps
        );
        // The run's files (snapshots, profiles, summary, ...) and the profiles in memory.
        let mut collector = Collector::new();
        let summary = run_observed(
            &plan,
            RunOptions::default(),
            &mut (RunFiles::new(&plan, &out), &mut collector),
        )?;
        let r = collector.into_result(summary);
        print!("{}", r.summary.text());
        // Figs. 5–6: each section near its front, both sides, with the predicted positions.
        let fronts = r.summary.fronts.clone().unwrap_or_default();
        for sp in &r.profiles {
            let name = sp.spec.name;
            let comp = if sp.spec.component == 0 { "u1" } else { "u2" };
            for side in [1.0, -1.0] {
                let Some(f) = fronts.iter().find(|f| {
                    f.section == name
                        && (f.time - sp.time).abs() < 1e-12
                        && ((f.angle_deg < 135.0) == (side > 0.0))
                }) else {
                    continue;
                };
                let pts: Vec<(f64, f64)> = sp
                    .profile
                    .s
                    .iter()
                    .zip(&sp.profile.value)
                    .filter(|(s, _)| side * **s > 0.0)
                    .map(|(s, v)| (side * s, *v))
                    .collect();
                let amax = pts.iter().fold(0.0f64, |m, p| m.max(p.1.abs()));
                let x0 = (f.predicted - 2.5).max(0.0);
                let mut series = vec![Series::new(
                    format!("{comp} (simulated)"),
                    continuumnize::report::plot::BLUE,
                    LineStyle::Solid,
                    pts,
                )];
                series.push(Series::new(
                    "predicted front",
                    P_COLOR,
                    LineStyle::Dashed,
                    vec![(f.predicted, -amax), (f.predicted, amax)],
                ));
                if let Some(m) = f.measured {
                    series.push(Series::new(
                        "measured front",
                        continuumnize::report::plot::BLACK_COLOR,
                        LineStyle::Dotted,
                        vec![(m, -amax), (m, amax)],
                    ));
                }
                let file = out.join(format!(
                    "fig-{}-{}deg.png",
                    if name == "P-P" { 5 } else { 6 },
                    f.angle_deg
                ));
                line_plot(
                    &file,
                    &LinePlot {
                        title: format!(
                            "{stem}: {name} at {:.1} ms, {}-wave front ({:.0}°)",
                            sp.time * 1e3,
                            f.wave,
                            f.angle_deg
                        ),
                        x_label: "distance from the source (m)".into(),
                        y_label: format!("{comp} (m)"),
                        series,
                        x_range: Some((x0, f.predicted + 0.8)),
                        ..LinePlot::default()
                    },
                )?;
            }
        }
        println!("wrote {}", out.display());
    }
    Ok(())
}
