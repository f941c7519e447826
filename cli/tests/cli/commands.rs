//! The continuum subcommands end to end: what `velocities`, `report` and `dispersion` say
//! where there is nothing to compute (no long-wave speed, no closed forms, no wave numbers).

use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_continuumnize"))
        .args(args)
        .output()
        .unwrap()
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn the_single_leafs_flexural_wave_has_no_long_wave_speed() {
    let o = run(&["velocities", "--packing", "running-bond-wall"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(
        out.contains("f: no long-wave speed") && out.contains("ω ∝ ξ²"),
        "{out}"
    );
    assert!(!out.contains("f:     0.00000000 m/s"), "{out}");
    // The JSON keeps its number.
    let o = run(&[
        "velocities",
        "--packing",
        "running-bond-wall",
        "--format",
        "json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let waves = v["directions"][0]["waves"].as_array().unwrap();
    assert!(
        waves
            .iter()
            .any(|w| w["label"] == "f" && w["velocity"] == 0.0)
    );
    // The running bond's waves all have a speed.
    let (out, _) = text(&run(&["velocities"]));
    assert!(!out.contains("no long-wave speed"), "{out}");
}

#[test]
fn report_on_a_packing_without_closed_forms_says_none_were_compared() {
    let dir = tempfile::TempDir::new().unwrap();
    let o = run(&[
        "report",
        "--packing",
        "running-bond-wall",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    let (_, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("no closed forms exist"), "{err}");
    assert!(!err.contains("max relative difference"), "{err}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("report.json")).unwrap())
            .unwrap();
    assert_eq!(json["closed_forms_checked"], 0);
    assert_eq!(json["max_relative_difference"], 0.0);
}

#[test]
fn polar_alone_needs_no_wave_numbers() {
    let dir = tempfile::TempDir::new().unwrap();
    let png = dir.path().join("polar.png");
    let o = run(&["dispersion", "--polar", png.to_str().unwrap()]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.is_empty(), "{out}");
    assert!(png.is_file());
    // A dispersion table still needs them, and says --polar alone does not.
    let o = run(&["dispersion"]);
    let (_, err) = text(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--polar alone"), "{err}");
    // order:2 is SOC, printed as soc.
    let o = run(&["dispersion", "--model", "order:2", "--xia", "0.5"]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.lines().nth(1).unwrap().starts_with("soc,"), "{out}");
}

#[test]
fn cost_splits_isc_points_by_eigen_path_and_counts_the_fallback() {
    let dir = tempfile::TempDir::new().unwrap();
    let out = dir.path().join("cost");
    let o = run(&[
        "cost",
        "--packing",
        "running-bond",
        "--rounds",
        "1",
        "--no-simulator",
        "--out",
        out.to_str().unwrap(),
    ]);
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stderr}");
    let csv = std::fs::read_to_string(out.join("cost.csv")).unwrap();
    for row in [
        "isc,certified fast path,",
        "isc,Jacobi only (fast-path points),",
        "isc,decoupled: Jacobi,",
    ] {
        assert!(csv.lines().any(|l| l.starts_with(row)), "{row}\n{csv}");
    }
    assert!(stdout.contains("fallback 0 (0.0 %)"), "{stdout}");
}
