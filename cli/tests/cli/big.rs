//! Big scenes: the cost is estimated and printed before anything is allocated, a scene that
//! will not fit in memory is refused at once naming the sizes, and progress is reported on
//! stderr also without a terminal.

use std::process::Command;
use std::time::Instant;

fn scene(width: f64, height: f64, duration: f64) -> String {
    format!(
        r#"
[packing]
name = "running-bond"
[domain]
width = {width}
height = {height}
[time]
duration = {duration}
dt = 1.0e-6
[[source]]
at = [{x}, {y}]
component = "u1"
amplitude = 0.002
omega = 1.57e4
"#,
        x = width / 2.0,
        y = height / 2.0
    )
}

fn simulate(text: &str, quiet: bool) -> (Option<i32>, String, f64, tempfile::TempDir) {
    let dir = tempfile::TempDir::new().unwrap();
    let file = dir.path().join("scene.toml");
    std::fs::write(&file, text).unwrap();
    let start = Instant::now();
    let mut c = Command::new(env!("CARGO_BIN_EXE_continuumnize"));
    c.arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(dir.path().join("out"));
    if quiet {
        c.arg("--quiet");
    }
    let o = c.output().unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        start.elapsed().as_secs_f64(),
        dir,
    )
}

#[test]
fn a_scene_too_big_for_memory_is_refused_at_once() {
    // 3 km × 3 km of 0.12 m × 0.06 m blocks: about 5e9 blocks, hundreds of GB.
    let (code, err, secs, dir) = simulate(&scene(3000.0, 3000.0, 1e-3), true);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("`domain`: 3000 m × 3000 m holds about 5.000e9 blocks"),
        "{err}"
    );
    assert!(
        err.contains("which need about") && err.contains("is available"),
        "{err}"
    );
    assert!(err.contains(" GB") || err.contains(" TB"), "{err}");
    assert!(secs < 10.0, "took {secs} s");
    assert!(!dir.path().join("out").exists());
}

#[test]
fn the_estimate_and_progress_are_printed_without_a_terminal() {
    let (code, err, _, _dir) = simulate(&scene(4.0, 3.0, 2e-3), false);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("estimate: ") && err.contains(" blocks, about "),
        "{err}"
    );
    assert!(err.contains("block-steps/s"), "{err}");
    assert!(err.contains("step ") && err.contains(" left"), "{err}");
}

#[test]
fn a_3d_run_prints_its_time_estimate_and_progress_too() {
    // It printed its memory only, and no progress without a terminal.
    let text = scene(1.5, 1.0, 2e-3)
        .replace("running-bond", "running-bond-wall")
        .replace("\"u1\"", "\"u3\"")
        .replace("dt = 1.0e-6", "dt = 4.0e-6");
    let (code, err, _, _dir) = simulate(&text, false);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("(1 leaf, 6 DOFs each), about ")
            && err.contains(" per run (at an assumed 1e7 block-steps/s)"),
        "{err}"
    );
    assert!(
        err.contains("step 64/500 (13 %)") && err.contains(" left"),
        "{err}"
    );
}
