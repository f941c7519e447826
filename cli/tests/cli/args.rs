//! Command-line arguments: negative values, the formats each subcommand offers, and output
//! paths checked before anything is computed.

use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_continuumnize"))
        .args(args)
        .output()
        .unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Exit status 2, stderr says `says`, nothing on stdout, and no Rust `Debug` text.
fn refused(args: &[&str], says: &str) {
    let o = run(args);
    let err = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(
        err.contains(says),
        "{args:?}: stderr lacks `{says}`:\n{err}"
    );
    assert!(o.stdout.is_empty(), "{args:?}: printed before refusing");
    for debug in ["Os {", "Error(", "kind:", "Some(", "[1.0"] {
        assert!(!err.contains(debug), "{args:?}: Debug text in\n{err}");
    }
}

#[test]
fn negative_values_are_values() {
    let o = run(&["velocities", "--theta", "-90"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("θ = -90°"));
    let o = run(&["dispersion", "--xia", "-1:1:3"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("isc,0,-33.333333333333336,-1,"));
    let o = run(&["dispersion", "--theta", "-45,45", "--xi", "-2,2"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    refused(
        &["tensors", "--k", "-1"],
        "--k: must be a positive number, got -1",
    );
    refused(
        &["tensors", "--rho", "-1e3"],
        "--rho: must be a positive number, got -1000",
    );
}

#[test]
fn only_working_formats_are_offered() {
    refused(
        &["tensors", "--format", "csv"],
        "[possible values: text, json]",
    );
    refused(
        &["velocities", "--format", "csv"],
        "[possible values: text, json]",
    );
    refused(
        &["dispersion", "--xi", "1", "--format", "text"],
        "[possible values: csv, json]",
    );
    let help = text(&run(&["tensors", "--help"]).stdout);
    assert!(help.contains("text") && !help.contains("csv"), "{help}");
    let help = text(&run(&["dispersion", "--help"]).stdout);
    assert!(!help.contains("- text"), "{help}");
    for (cmd, fmt) in [("tensors", "json"), ("velocities", "json")] {
        let o = run(&[cmd, "--format", fmt]);
        assert!(o.status.success(), "{cmd}");
    }
}

#[test]
fn output_paths_are_checked_before_computing() {
    let dir = tempfile::TempDir::new().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let under_file = file.join("f.png");
    let under_file = under_file.to_str().unwrap();
    refused(
        &["dispersion", "--xi", "1", "--plot", "f.jpg"],
        "cannot plot to f.jpg: unsupported file extension (use .png or .svg)",
    );
    refused(
        &["dispersion", "--xi", "1", "--polar", "f"],
        "unsupported file extension",
    );
    refused(
        &["dispersion", "--xi", "1", "--plot", under_file],
        &format!(
            "cannot write {under_file}: {} is not a directory",
            file.display()
        ),
    );
    refused(
        &["report", "--out", file.to_str().unwrap()],
        "exists and is not a directory",
    );
    // A good path still works, and missing directories are created.
    let png = dir.path().join("new/sub/f.svg");
    let o = run(&["dispersion", "--xi", "1", "--plot", png.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(png.is_file());
    // Nothing was left behind by the checks.
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(left.len(), 2, "{left:?}");
}

#[test]
fn out_of_range_values_name_the_value_and_the_range() {
    refused(
        &["tensors", "--param", "a1=1e308"],
        "parameter `a1` = 1e308 m is out of range: a length must be 0 or between 1e-6 m and 1e3 m",
    );
    refused(
        &["tensors", "--param", "a1=1e-300"],
        "`a1` = 1e-300 m is out of range",
    );
    refused(
        &["tensors", "--rho", "1e-308"],
        "--rho: 1e-308 kg/m³ is out of range (must lie between 1e-3 and 1e5 kg/m³)",
    );
    refused(
        &["dispersion", "--xia", "1e308"],
        "--xia: ξa = 1e308, out of range: |ξa| must be at most 1000",
    );
    // ω² would underflow (ω printed as 0, no group velocity), and the several-block solvers did
    // not converge below ξa ≈ 1e-90: refused, 0 accepted.
    refused(
        &["dispersion", "--xia", "0,1e-200"],
        "--xia: ξa = 1e-200, out of range: |ξa| must be at most 1000 (the Brillouin zone ends near ξa = π), and 0 or at least 1e-50",
    );
    let flemish = |xia: &str| {
        run(&[
            "dispersion",
            "--packing",
            "flemish-bond",
            "--theta",
            "30",
            "--xia",
            xia,
        ])
    };
    let o = flemish("1e-100");
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("--xia: ξa = 1e-100, out of range"));
    let o = flemish("1e-50");
    assert!(o.status.success(), "{}", text(&o.stderr));
    refused(
        &["dispersion", "--xi", "1e-200"],
        "--xi: ξ = 1e-200 rad/m gives ξa = 2.9999999999999997e-202 (a = a1 = 0.03 m), out of range",
    );
    refused(
        &["dispersion", "--xi", "1e308"],
        "--xi: ξ = 1e308 rad/m gives ξa = 3e306 (a = a1 = 0.03 m), out of range",
    );
    refused(
        &["dispersion", "--xi", "1", "--theta", "1e308"],
        "1e308° is out of range: give a direction between -360° and 360°",
    );
    // A packing whose expression has no value at its parameters says so.
    let dir = tempfile::TempDir::new().unwrap();
    let file = dir.path().join("neg.toml");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../packings/toml/running-bond.toml"
    ))
    .unwrap()
    .replacen("r = [\"a1\", \"0\"]", "r = [\"sqrt(-a1)\", \"0\"]", 1);
    std::fs::write(&file, text).unwrap();
    refused(
        &["tensors", "--packing", file.to_str().unwrap()],
        "r evaluates to NaN at these parameter values (a1 = 0.03, a2 = 0.015, b = 0.02): a square root of a negative number",
    );
}

#[test]
fn a_list_that_names_an_item_twice_is_refused() {
    // Every row was computed and written twice; order:2 is soc.
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/rotation-small.toml");
    let d = |flag: &'static str, list: &'static str| vec!["dispersion", "--xia", "1", flag, list];
    for (args, says) in [
        (d("--model", "isc,isc"), "--model: `isc` is given twice"),
        (d("--model", "soc,order:2"), "--model: `soc` is given twice"),
        (d("--theta", "30,0,30"), "--theta: `30` is given twice"),
        (
            vec!["velocities", "--theta", "0,90,0"],
            "--theta: `0` is given twice",
        ),
        (
            vec!["cost", "--theta", "45,45"],
            "--theta: `45` is given twice",
        ),
        (
            vec!["fft", scene, "--models", "isc,oc,isc"],
            "--models: `isc` is given twice",
        ),
        (
            vec!["fft", scene, "--strips", "horizontal,horizontal"],
            "--strips: `horizontal` is given twice",
        ),
    ] {
        refused(&args, says);
    }
}

#[test]
fn a_parameter_given_twice_is_refused() {
    // The last one silently won before.
    refused(
        &[
            "tensors",
            "--param",
            "a1=0.06",
            "--param",
            "a2=0.03",
            "--param",
            "a1 = 0.07",
        ],
        "--param a1 = 0.07: `a1` is given twice (first as 0.06)",
    );
}

#[test]
fn fft_options_are_refused_once_by_their_flag_before_a_scene_runs() {
    let dir = tempfile::TempDir::new().unwrap();
    let out = dir.path().join("out");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/rotation-small.toml");
    for (flag, value, says) in [
        (
            "--xia-max",
            "-1",
            "--xia-max: must be a positive number at most 1000, got -1",
        ),
        (
            "--xia-max",
            "1e300",
            "--xia-max: must be a positive number at most 1000, got 1e300",
        ),
        (
            "--floor-median",
            "-1",
            "--floor-median: must be ≥ 0, got -1",
        ),
        ("--tolerance", "0", "--tolerance: must be positive, got 0"),
    ] {
        let args = ["fft", scene, "--out", out.to_str().unwrap(), flag, value];
        refused(&args, says);
        // One line (the scene has two strips, each analysis checked the options).
        assert_eq!(
            text(&run(&args).stderr).lines().count(),
            1,
            "{flag} {value}"
        );
    }
    assert!(
        !out.exists(),
        "the scene ran before the options were checked"
    );
}

#[test]
fn a_scene_file_that_cannot_be_read_or_parsed_says_so_plainly() {
    let dir = tempfile::TempDir::new().unwrap();
    let missing = dir.path().join("missing.toml");
    let m = missing.to_str().unwrap();
    refused(
        &["simulate", m, "--quiet"],
        &format!("error: {m}: cannot read: "),
    );
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "title = \"x\"\nwidth = \n").unwrap();
    let b = bad.to_str().unwrap();
    refused(
        &["simulate", b, "--quiet"],
        &format!("error: {b}: line 2, column 9: not valid TOML: "),
    );
}

#[test]
fn scene_amplitude_and_zeta_out_of_range_are_named() {
    let dir = tempfile::TempDir::new().unwrap();
    let scene = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenes/horizontal-small.toml"
    ))
    .unwrap();
    let file = dir.path().join("amp.toml");
    std::fs::write(
        &file,
        scene.replace("amplitude = 0.002", "amplitude = 1e300"),
    )
    .unwrap();
    let out = dir.path().join("out");
    let (f, o) = (file.to_str().unwrap(), out.to_str().unwrap());
    refused(
        &["simulate", f, "--out", o, "--quiet"],
        "`source[0].amplitude`: 1e300 is out of range: at most 1 m (or rad) in magnitude",
    );
    let file = dir.path().join("ok.toml");
    std::fs::write(&file, &scene).unwrap();
    refused(
        &[
            "simulate",
            file.to_str().unwrap(),
            "--out",
            o,
            "--quiet",
            "--zeta",
            "1e308",
        ],
        "`--zeta`: damping ratio ζ = 1e308 is out of range: at most 10",
    );
    refused(
        &[
            "simulate",
            file.to_str().unwrap(),
            "--out",
            o,
            "--quiet",
            "--zeta",
            "-1",
        ],
        "damping ratio must be a number ≥ 0, got -1",
    );
    assert!(!out.exists());
}

#[test]
fn csv_numbers_use_an_exponent_when_very_small_or_large() {
    let o = run(&["dispersion", "--xi", "1e-20"]);
    assert!(o.status.success());
    let csv = text(&o.stdout);
    assert!(
        csv.contains("isc,0,1e-20,3e-22,0,s,2.92156196943973e-34,"),
        "{csv}"
    );
    assert!(!csv.contains("0.0000000"), "{csv}");
}
