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
