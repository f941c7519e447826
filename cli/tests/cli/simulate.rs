//! `continuumnize simulate`: bad scenes exit with status 2 naming the field, before anything is
//! written; a good scene writes summary.json, energy.csv and the probes, nothing half-written.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A fresh directory, removed when the guard drops.
fn temp_dir(tag: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("continuumnize-rbsm-cli-{tag}-"))
        .tempdir()
        .unwrap()
}

const GOOD: &str = r#"
[packing]
name = "running-bond"
[domain]
width = 2.0
height = 1.5
[time]
duration = 0.2e-3
dt = 1.0e-6
[[source]]
at = [1.0, 0.75]
component = "u2"
amplitude = 0.002
omega = 6.0e4
[output]
energy_every = 10
[[output.probe]]
name = "A"
at = [1.0, 1.0]
[[output.strip]]
name = "h"
direction = "horizontal"
every = 4
"#;

/// Runs `simulate` on `scene` (written to a file) and returns (status, stderr, out dir, and the
/// directory's guard).
fn simulate(
    tag: &str,
    scene: &str,
    extra: &[&str],
) -> (Option<i32>, String, PathBuf, tempfile::TempDir) {
    let guard = temp_dir(tag);
    let dir = guard.path();
    let file = dir.join("scene.toml");
    std::fs::write(&file, scene).unwrap();
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_continuumnize"))
        .arg("simulate")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .args(extra)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        out,
        guard,
    )
}

fn empty_or_missing(d: &Path) -> bool {
    !d.exists() || std::fs::read_dir(d).unwrap().next().is_none()
}

fn bad(tag: &str, scene: &str, extra: &[&str], fields: &[&str]) {
    let (code, err, out, _dir) = simulate(tag, scene, extra);
    assert_eq!(code, Some(2), "{tag}: exit status; stderr:\n{err}");
    for f in fields {
        assert!(err.contains(f), "{tag}: stderr does not name `{f}`:\n{err}");
    }
    assert!(
        empty_or_missing(&out),
        "{tag}: something was written to {}",
        out.display()
    );
}

#[test]
fn every_unknown_field_is_named() {
    let scene = GOOD
        .replace("height = 1.5", "height = 1.5\nfrobnicate = 1")
        .replace("dt = 1.0e-6", "dt = 1.0e-6\ndtt = 2");
    bad(
        "unknown",
        &scene,
        &[],
        &["domain.frobnicate", "time.dtt", "unknown field"],
    );
    let scene = GOOD.replace("every = 4", "every = 4\ncolour = \"red\"");
    bad("unknown-strip", &scene, &[], &["output.strip[0].colour"]);
}

#[test]
fn a_missing_or_unknown_packing_is_named() {
    let scene = GOOD.replace("[packing]\nname = \"running-bond\"\n", "");
    bad("missing-packing", &scene, &[], &["packing"]);
    // (Several-block packings such as `herringbone` are simulated: see `flemish_small_runs`.)
    let scene = GOOD.replace("running-bond", "no-such-bond");
    bad(
        "unknown-packing",
        &scene,
        &[],
        &["packing.name", "no-such-bond"],
    );
}

#[test]
fn a_time_step_above_the_stability_limit_is_refused_with_both_numbers() {
    let scene = GOOD.replace("dt = 1.0e-6", "dt = 1.0e-5");
    let (code, err, out, _dir) = simulate("dt", &scene, &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("time.dt") && err.contains("0.00001 s") && err.contains("stability limit"),
        "{err}"
    );
    // The limit 2/ω_max of the paper's bricks is about 6.7 µs.
    assert!(err.contains("e-6 s"), "{err}");
    assert!(empty_or_missing(&out));
}

#[test]
fn negative_damping_is_refused() {
    let scene = format!("{GOOD}\n[damping]\nzeta = -0.1\n");
    bad("zeta", &scene, &[], &["damping.zeta", "-0.1"]);
    bad("zeta-flag", GOOD, &["--zeta", "0.05,-1"], &["--zeta"]);
}

#[test]
fn a_source_outside_the_domain_is_named() {
    let scene = GOOD.replace("at = [1.0, 0.75]", "at = [3.0, 0.75]");
    bad(
        "source",
        &scene,
        &[],
        &["source[0].at", "outside the domain"],
    );
}

#[test]
fn several_bad_values_are_all_reported() {
    let scene = GOOD
        .replace("width = 2.0", "width = -2.0")
        .replace("omega = 6.0e4", "omega = 0.0")
        .replace("name = \"A\"", "name = \"a b\"");
    bad(
        "values",
        &scene,
        &[],
        &["domain.width", "source[0].omega", "output.probe[0].name"],
    );
    let scene = GOOD.replace("height = 1.5", "height = \"tall\"");
    bad("type", &scene, &[], &["domain.height"]);
}

#[test]
fn a_good_scene_writes_its_outputs_atomically() {
    let (code, err, out, _dir) = simulate("good", GOOD, &[]);
    assert_eq!(code, Some(0), "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "blocks",
        "steps",
        "dt",
        "wall_seconds",
        "block_steps_per_second",
        "energy_drift",
    ] {
        assert!(
            summary.get(key).is_some_and(|v| v.is_number()),
            "summary.json lacks {key}: {summary}"
        );
    }
    assert_eq!(summary["steps"], 200);
    let energy = std::fs::read_to_string(out.join("energy.csv")).unwrap();
    assert!(
        energy.starts_with("t,kinetic,potential,total,work,"),
        "{energy}"
    );
    assert_eq!(energy.lines().count(), 1 + 21);
    assert!(!energy.contains("NaN") && !energy.contains("inf"));
    let probe = std::fs::read_to_string(out.join("probe-A.csv")).unwrap();
    assert!(probe.starts_with("t,x,y,u1,u2,theta3,v1,v2,omega3,a1,a2,alpha3"));
    assert_eq!(probe.lines().count(), 1 + 201);
    // The strip reads back.
    let strip = continuumnize::formats::strips::read(&out.join("strip-h.json")).unwrap();
    assert_eq!(strip.header.n_times, 51);
    assert_eq!(strip.data.len(), 51 * strip.header.n_blocks * 3);
    // No temporary files are left.
    for e in std::fs::read_dir(&out).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.starts_with('.'), "left behind: {name}");
    }
    // Several ζ: one subfolder each.
    let (code, err, out, _dir) = simulate("sweep", GOOD, &["--zeta", "0,0.1"]);
    assert_eq!(code, Some(0), "{err}");
    for z in ["zeta-0", "zeta-0.1"] {
        assert!(out.join(z).join("summary.json").exists(), "{z}");
    }
}

#[test]
fn the_schema_is_read_from_the_serde_types() {
    use continuumnize::rbsm::scene::SceneFile;
    use continuumnize::toml_schema::fields_of;
    let schema = fields_of::<SceneFile>();
    for (path, field) in [
        ("", "packing"),
        ("time", "dt"),
        ("source[]", "component"),
        ("source[].region", "x"),
        ("load[]", "static"),
        ("damping", "zeta"),
        ("output.snapshot[]", "cells"),
        ("output.strip[]", "through"),
        ("domain", "leaves"),
        ("boundary", "front"),
        ("body", "acceleration"),
    ] {
        assert!(
            schema.get(path).is_some_and(|f| f.contains(&field)),
            "{path}.{field} missing from {schema:?}"
        );
    }
    let text = GOOD
        .replace("omega = 6.0e4", "omega = 6.0e4\nfrequency = 1")
        .replace("[output]", "[output]\nformat = 2");
    let err = continuumnize::rbsm::scene::parse(&text, Path::new("s.toml")).unwrap_err();
    let fields: Vec<&str> = err.problems.iter().map(|p| p.field.as_str()).collect();
    assert_eq!(
        fields,
        ["source[0].frequency", "output.format"],
        "in the order of the file"
    );
}

/// Runs `simulate` on the scene at `file` into `out` and returns its stdout (it must succeed).
fn simulate_ok(file: &Path, out: &Path, extra: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_continuumnize"))
        .arg("simulate")
        .arg(file)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .args(extra)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{extra:?}: {stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    stdout
}

#[test]
fn damping_output_only_for_dampers_and_a_rerun_replaces_the_previous_run() {
    let guard = temp_dir("rerun");
    let file = guard.path().join("scene.toml");
    std::fs::write(&file, GOOD).unwrap();
    let out = guard.path().join("out");
    let manifest = out.join("written-files.txt");

    // A sweep of two ζ: one folder each, the sweep's files beside them, all listed.
    let first = simulate_ok(&file, &out, &["--zeta", "0,0.1"]);
    assert!(!first.contains("replacing"), "{first}");
    for f in [
        "zeta-0/summary.json",
        "zeta-0.1/energy.csv",
        "damping.md",
        "energy-vs-zeta.csv",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let listed = std::fs::read_to_string(&manifest).unwrap();
    assert!(
        listed.contains("zeta-0.1/energy.csv\n") && listed.contains("damping.md\n"),
        "{listed}"
    );
    // The damped run names its energy loss for what it is.
    assert!(
        first.contains("energy change after the sources") && first.contains("dissipated"),
        "{first}"
    );
    // A file of the user's own is never touched.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();

    // The wave scene without dampers: no damping study, and nothing left of the sweep.
    let second = simulate_ok(&file, &out, &[]);
    assert!(second.contains("replacing the previous run"), "{second}");
    assert!(
        !second.contains("damping") && !second.contains("ζ ="),
        "{second}"
    );
    assert!(
        second.contains("energy drift after the sources"),
        "{second}"
    );
    for f in [
        "zeta-0",
        "zeta-0.1",
        "damping.md",
        "damping.csv",
        "energy-vs-zeta.csv",
        "acceleration-A.csv",
    ] {
        assert!(!out.join(f).exists(), "{f} left from the previous run");
    }
    assert!(out.join("summary.json").is_file() && out.join("probe-A.csv").is_file());
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );

    // A single --zeta is a sweep of one, as the README says.
    let third = simulate_ok(&file, &out, &["--zeta", "0.05"]);
    assert!(third.contains("replacing the previous run"), "{third}");
    for f in [
        "zeta-0.05/summary.json",
        "damping.md",
        "damping.csv",
        "energy-vs-zeta.csv",
        "energy-vs-zeta.png",
        "acceleration-A-zeta-0.05.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    assert!(
        !out.join("summary.json").exists(),
        "the unsampled run's summary is stale"
    );
    assert!(out.join("notes.txt").is_file());
}

#[test]
fn flemish_small_runs() {
    // A several-block packing: the shipped Flemish-bond scene writes the usual outputs, with
    // the predicted fronts from the cell's long-wave velocities.
    let guard = temp_dir("flemish");
    let out = guard.path().join("out");
    let scene = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/flemish-small.toml");
    let stdout = simulate_ok(&scene, &out, &[]);
    for f in [
        "summary.json",
        "energy.csv",
        "probe-above.csv",
        "snapshot-3.0000ms-translation.png",
        "snapshot-3.0000ms-translation.vti",
        "profile-P-P-3.0000ms.csv",
        "profile-S-S-3.0000ms.csv",
    ] {
        assert!(out.join(f).is_file(), "{f} missing; stdout:\n{stdout}");
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["packing"], "flemish-bond");
    let fronts = s["fronts"].as_array().expect("fronts measured");
    assert_eq!(fronts.len(), 4);
    for f in fronts {
        let e = f["relative_error"].as_f64().expect("a front found");
        assert!(e.abs() < 0.02, "{f}");
    }
    // A few seconds: the long-wave p velocity along y of the Flemish cell is 4556 m/s.
    let p90 = s["long_wave"]["p_90"].as_f64().unwrap();
    assert!((p90 - 4556.0).abs() < 1.0, "{p90}");
}

const GOOD_3D: &str = r#"
[packing]
name = "running-bond-wall"
[domain]
width = 2.0
height = 1.5
[time]
duration = 0.4e-3
dt = 4.0e-6
[[source]]
at = [1.0, 0.75]
component = "u3"
amplitude = 0.002
omega = 2.0e4
[output]
energy_every = 10
[[output.probe]]
name = "A"
at = [1.2, 0.75]
[[output.snapshot]]
time = 0.4e-3
field = "u3"
"#;

#[test]
fn a_bad_3d_scene_names_every_problem_and_writes_nothing() {
    // On the single leaf: a second leaf, a front face to fix (it would hold the load and the
    // body force) and a step above the 3D limit (8.86e-6 s), all at once.
    let scene = GOOD_3D
        .replace("height = 1.5", "height = 1.5\nleaves = 2")
        .replace("dt = 4.0e-6", "dt = 9.0e-6")
        .replace("[time]", "[boundary]\nfront = \"fixed\"\n[time]")
        .replace(
            "[output]",
            "[[load]]\nedge = \"top\"\nforce = [0, 1]\n[output]",
        )
        + "[body]\nacceleration = [0, -9.81, 0]\n";
    bad(
        "3d-many",
        &scene,
        &[],
        &["domain.leaves", "boundary.front", "time.dt"],
    );
    // A released load and a body force from its static state on a free wall.
    bad(
        "3d-static",
        &(GOOD_3D.replace(
            "[output]",
            "[[load]]\nedge = \"top\"\nforce = [0, 0, 1]\n[output]",
        ) + "[body]\nacceleration = [0, -9.81, 0]\n"),
        &[],
        &["load[0].mode", "body.static", "at least one fixed face"],
    );
    // The time step alone: the 3D limit is checked once the lattice is built.
    bad(
        "3d-dt",
        &GOOD_3D.replace("dt = 4.0e-6", "dt = 9.0e-6"),
        &[],
        &["time.dt", "3D stability limit", "8.861"],
    );
    // A face that does not exist.
    bad(
        "3d-face",
        &GOOD_3D.replace("[time]", "[boundary]\nside = \"fixed\"\n[time]"),
        &[],
        &["boundary.side", "back", "front"],
    );
    // A wall that cannot fit in memory says how much it needs.
    bad(
        "3d-memory",
        &GOOD_3D
            .replace("width = 2.0", "width = 2.0e4")
            .replace("height = 1.5", "height = 1.5e4"),
        &[],
        &["domain", "TB of memory", "200 B per block"],
    );
    // Out-of-plane sources, leaves and faces on a 2D packing.
    let scene = GOOD
        .replace("component = \"u2\"", "component = \"theta1\"")
        .replace("height = 1.5", "height = 1.5\nleaves = 3")
        .replace("[time]", "[boundary]\nback = \"fixed\"\n[time]")
        .replace(
            "[output]",
            "[body]\nacceleration = [0, -9.81, 0]\n[[load]]\nedge = \"top\"\nforce = [0, 0, 1]\nmode = \"held\"\nstatic = false\n[output]",
        )
        + "[[output.snapshot]]\ntime = 1e-4\nfield = \"u3\"\n";
    bad(
        "2d-3d-fields",
        &scene,
        &[],
        &[
            "source[0].component",
            "domain.leaves",
            "boundary.back",
            "output.snapshot[0].field",
            "load[0].force",
            "`body`",
        ],
    );
}

#[test]
fn a_3d_scene_writes_its_summary_energy_and_six_dof_probes() {
    let guard = temp_dir("3d-good");
    let file = guard.path().join("scene.toml");
    std::fs::write(&file, GOOD_3D).unwrap();
    let out = guard.path().join("out");
    let stdout = simulate_ok(&file, &out, &[]);
    assert!(stdout.contains("6 DOFs each"), "{stdout}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["dofs_per_block"], 6);
    assert_eq!(summary["steps"], 100);
    assert!(summary["modified_energy_drift"].as_f64().unwrap().abs() < 1e-12);
    let energy = std::fs::read_to_string(out.join("energy.csv")).unwrap();
    assert_eq!(
        energy.lines().next().unwrap(),
        "t,kinetic,potential,total,work,modified_total,dissipated,px,py,pz,lx,ly,lz"
    );
    let probe = std::fs::read_to_string(out.join("probe-A.csv")).unwrap();
    let header: Vec<&str> = probe.lines().next().unwrap().split(',').collect();
    assert_eq!(header.len(), 22);
    assert_eq!(
        &header[4..10],
        ["u1", "u2", "u3", "theta1", "theta2", "theta3"]
    );
    // The out-of-plane pulse reaches the probe; the in-plane DOFs never move.
    let rows: Vec<Vec<f64>> = probe
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 101);
    assert!(rows.iter().any(|r| r[6].abs() > 1e-6), "u3 at the probe");
    assert!(
        rows.iter()
            .all(|r| r[4] == 0.0 && r[5] == 0.0 && r[9] == 0.0)
    );
    // The snapshot of the front face: a PNG and a .vti with every DOF.
    assert!(out.join("snapshot-0.4000ms-u3.png").exists());
    let vti = std::fs::read(out.join("snapshot-0.4000ms-u3.vti")).unwrap();
    let head = String::from_utf8_lossy(&vti[..2000.min(vti.len())]).into_owned();
    for name in [
        "u1",
        "u2",
        "u3",
        "theta1",
        "theta2",
        "theta3",
        "translation",
        "inside",
    ] {
        assert!(
            head.contains(&format!("Name=\"{name}\"")),
            "{name} in the .vti"
        );
    }
}

/// A ζ sweep on a 3D wall writes the sweep's files beside its `zeta-<ζ>/` runs, following the
/// out-of-plane u3 of point A (the wall moves out of its plane there), as the 2D sweep follows
/// u1.
#[test]
fn a_3d_zeta_sweep_writes_its_files_following_u3() {
    let guard = temp_dir("3d-sweep");
    let file = guard.path().join("scene.toml");
    std::fs::write(&file, GOOD_3D).unwrap();
    let out = guard.path().join("out");
    let stdout = simulate_ok(&file, &out, &["--zeta", "0,0.1"]);
    assert!(stdout.contains("wrote"), "{stdout}");
    for z in ["0", "0.1"] {
        assert!(out.join(format!("zeta-{z}/summary.json")).exists(), "{z}");
        assert!(
            out.join(format!("acceleration-A-zeta-{z}.png")).exists(),
            "{z}"
        );
    }
    for f in [
        "energy-vs-zeta.csv",
        "energy-vs-zeta.png",
        "acceleration-A.png",
        "damping.md",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let acc = std::fs::read_to_string(out.join("acceleration-A.csv")).unwrap();
    assert_eq!(acc.lines().next().unwrap(), "t,a3_zeta-0,a3_zeta-0.1");
    let table = std::fs::read_to_string(out.join("damping.csv")).unwrap();
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let signal = header.iter().position(|h| *h == "signal").unwrap();
    let row: Vec<&str> = table.lines().nth(1).unwrap().split(',').collect();
    assert!(row[signal].starts_with("u3 at probe A"), "{row:?}");
    assert!(header.contains(&"static_A_m"));
    let md = std::fs::read_to_string(out.join("damping.md")).unwrap();
    assert!(
        md.contains("the out-of-plane displacement u3 of point A"),
        "{md}"
    );
}
