//! The continuum subcommands on packings with several blocks per cell (or polygons), end to
//! end: what `velocities`, `tensors`, `dispersion`, `report` and `cost` print and write, against
//! the library's own numbers, and the errors of bad input.

use continuumnize::bond;
use continuumnize::packings::builtin_any;
use continuumnize::{AnyPacking, CellPacking, Direction, Material};
use std::process::{Command, Output};

/// `cost` with `args`, one timing round, into `out`: its cost.csv.
fn cost_csv(out: &std::path::Path, args: &[&str]) -> String {
    let mut all = vec!["cost"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--rounds", "1", "--out", out.to_str().unwrap()]);
    let o = run(&all);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(out.join("cost.csv")).unwrap()
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_continuumnize"))
        .args(args)
        .output()
        .unwrap()
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = run(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn cell_packing(name: &str) -> CellPacking {
    match builtin_any(name) {
        Some(AnyPacking::Cell(c)) => c,
        _ => panic!("{name} is not a several-block built-in"),
    }
}

#[test]
fn velocities_are_the_cells_long_waves_and_optical_frequencies() {
    let p = cell_packing("flemish-bond");
    let cell = p.cell(&p.default_params(), &Material::PAPER).unwrap();
    let v = json(&[
        "velocities",
        "--packing",
        "flemish-bond",
        "--theta",
        "0,30",
        "--format",
        "json",
    ]);
    assert_eq!(v["blocks"], serde_json::json!(["stretcher", "header"]));
    let optical = bond::optical_frequencies(&cell).unwrap();
    let printed = v["optical_frequencies"].as_array().unwrap();
    assert_eq!(printed.len(), optical.len());
    for (p, (w, l)) in printed.iter().zip(&optical) {
        // serde_json parses decimals to within an ulp (no float_roundtrip feature).
        assert!(
            (p["omega"].as_f64().unwrap() - w).abs() <= 1e-15 * w,
            "{p} vs {w}"
        );
        assert_eq!(p["label"].as_str().unwrap(), l.name());
    }
    for (k, theta) in [0.0, 30.0].into_iter().enumerate() {
        let waves = bond::long_waves(&cell, Direction::degrees(theta)).unwrap();
        let got = v["directions"][k]["waves"].as_array().unwrap();
        for (g, w) in got.iter().zip(&waves) {
            let c = g["velocity"].as_f64().unwrap();
            assert!(
                (c - w.velocity).abs() <= 1e-15 * w.velocity,
                "{c} vs {}",
                w.velocity
            );
        }
    }
}

#[test]
fn tensors_print_formulas_for_cuboids_and_numbers_for_polygons() {
    let v = json(&["tensors", "--packing", "english-bond", "--format", "json"]);
    let rows = v["pair_tensors"].as_array().unwrap();
    assert!(!rows.is_empty());
    assert!(rows.iter().all(|r| r["formula"].is_string()), "{rows:?}");
    assert!(v["effective"]["rho_eff"].as_f64().unwrap() > 0.0);
    let v = json(&["tensors", "--packing", "hexagonal", "--format", "json"]);
    let rows = v["pair_tensors"].as_array().unwrap();
    assert!(!rows.is_empty() && rows.iter().all(|r| r.get("formula").is_none()));
}

#[test]
fn dispersion_lists_every_branch_of_the_cell() {
    let o = run(&[
        "dispersion",
        "--packing",
        "basket-weave",
        "--theta",
        "0,45",
        "--xia",
        "0:1:5",
        "--model",
        "isc,soc",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    // 4 blocks × 3 DOFs = 12 branches, 5 wave numbers, 2 directions, 2 models.
    assert_eq!(text.lines().count(), 1 + 12 * 5 * 2 * 2);
    assert!(
        text.lines().any(|l| l.contains(",o,")),
        "the o label appears"
    );
    let v = json(&[
        "dispersion",
        "--packing",
        "herringbone",
        "--xi",
        "3",
        "--format",
        "json",
    ]);
    let b = &v[0]["points"][0]["branches"];
    assert_eq!(b.as_array().unwrap().len(), 6);
    // A cell's JSON keeps every block's DOFs and the o share.
    assert_eq!(b[0]["mode"].as_array().unwrap().len(), 6);
    assert_eq!(b[0]["shares"].as_array().unwrap().len(), 6);
}

#[test]
fn report_and_cost_write_their_files_for_a_cell() {
    let dir = tempfile::TempDir::new().unwrap();
    let out = dir.path().join("report");
    let o = run(&[
        "report",
        "--packing",
        "hexagonal",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "report.md",
        "report.json",
        "dispersion-0.csv",
        "dispersion-isc-90.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("No closed forms are known"), "{md}");
    let out = dir.path().join("cost");
    let csv = cost_csv(&out, &["--packing", "flemish-bond"]);
    assert!(csv.lines().any(|l| l.starts_with("isc,compiled,")), "{csv}");
    assert!(
        csv.lines().any(|l| l.starts_with("isc,interpreted,")),
        "{csv}"
    );
    assert!(
        csv.lines().any(|l| l.starts_with("long-wave,condensed,")),
        "{csv}"
    );
    assert!(out.join("cost-pareto.png").is_file());
}

#[test]
fn a_walls_long_wave_row_leaves_out_the_flexural_wave_it_cannot_predict() {
    // The wall's flexural wave has no long-wave speed (ω ∝ ξ²); the cell's condensation gives
    // it c ≈ √ε·c_max, whose ω = c ξ against ISC's flexural ω was an error of 1.00 in the row.
    // Its in-plane waves are the Flemish bond's: the same error at ξa ≤ 0.5 (3.24e-2).
    let dir = tempfile::TempDir::new().unwrap();
    let row = |packing: &str| -> Vec<f64> {
        let csv = cost_csv(
            &dir.path().join(packing),
            &["--packing", packing, "--theta", "0"],
        );
        let line = csv
            .lines()
            .find(|l| l.starts_with("long-wave,condensed,"))
            .unwrap_or_else(|| panic!("{csv}"))
            .to_string();
        line.split(',')
            .skip(5)
            .map(|v| v.parse().unwrap())
            .collect()
    };
    let (wall, bond) = (row("flemish-wall"), row("flemish-bond"));
    assert!(
        (wall[0] - bond[0]).abs() <= 1e-9 * bond[0],
        "ξa ≤ 0.5: {} against {}",
        wall[0],
        bond[0]
    );
    assert!(wall[1] < 1.0, "ξa ≤ 1.5: {}", wall[1]);
}

#[test]
fn a_parameter_that_breaks_the_bond_is_named_and_nothing_is_written() {
    let dir = tempfile::TempDir::new().unwrap();
    let out = dir.path().join("report");
    let o = run(&[
        "report",
        "--packing",
        "flemish-bond",
        "--param",
        "a1=0.05",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("flemish-bond: contact `bed_ss_right`, field `half`: contact half-size b_t must be positive"),
        "{err}"
    );
    assert!(!out.join("report.md").exists());
}
