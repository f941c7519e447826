//! Wave fronts (Figs. 4–6): for vertical and horizontal inputs the p front along P–P and the s
//! front along S–S, measured from the simulated field, agree with the long-wave velocities
//! (Tables 1–2: c_p(90°) = 2881 m/s, c_p(0°) = 4495 m/s, c_s = 1709 m/s) within 2 %.
//! The scenes are the shipped `scenes/*-small.toml`; `flemish-small.toml` is a several-block
//! packing, its velocities from the general Bloch engine's long waves.

use continuumnize::packings;
use continuumnize::rbsm::check;
use continuumnize::rbsm::run::{RunOptions, run_plan};
use std::path::PathBuf;

fn fronts_of(scene: &str, expect: &[(&str, f64, f64)]) {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(scene);
    let plan =
        check::load(&file, &packings::resolve_for_scene, None).unwrap_or_else(|e| panic!("{e}"));
    let r = run_plan(
        &plan,
        RunOptions {
            energy_every: Some(0),
            ..RunOptions::default()
        },
    )
    .unwrap();
    let fronts = r.summary.fronts.expect("fronts are measured for snapshots");
    assert_eq!(fronts.len(), 4, "two sections, two sides each");
    for f in &fronts {
        let err = f
            .relative_error
            .unwrap_or_else(|| panic!("no front found on {} at {}°", f.section, f.angle_deg));
        println!(
            "{scene}: {} {:>5}° {}-wave: predicted {:.4} m ({:.1} m/s), measured {:.4} m ({:.1} m/s), {:+.2} %",
            f.section,
            f.angle_deg,
            f.wave,
            f.predicted,
            f.velocity_predicted,
            f.measured.unwrap(),
            f.velocity_measured.unwrap(),
            100.0 * err
        );
        assert!(
            err.abs() < 0.02,
            "{} {}°: {:+.2} %",
            f.section,
            f.angle_deg,
            100.0 * err
        );
        let &(_, _, c) = expect
            .iter()
            .find(|e| e.0 == f.section && (e.1 - f.angle_deg % 180.0).abs() < 1e-9)
            .expect("an expected section");
        assert!(
            (f.velocity_predicted - c).abs() < 1.0,
            "predicted {} vs Tables 1–2 {c}",
            f.velocity_predicted
        );
    }
}

#[test]
fn vertical_input_fronts_agree_with_the_long_wave_velocities() {
    fronts_of(
        "vertical-small.toml",
        &[("P-P", 90.0, 2881.4), ("S-S", 0.0, 1709.3)],
    );
}

#[test]
fn horizontal_input_fronts_agree_with_the_long_wave_velocities() {
    fronts_of(
        "horizontal-small.toml",
        &[("P-P", 0.0, 4495.0), ("S-S", 90.0, 1709.3)],
    );
}

#[test]
fn flemish_bond_fronts_agree_with_the_cell_long_wave_velocities() {
    // c_p(90°) and c_s(0°) of the Flemish cell from `bond::long_waves` (paper material).
    fronts_of(
        "flemish-small.toml",
        &[("P-P", 90.0, 4555.96), ("S-S", 0.0, 2695.46)],
    );
}
