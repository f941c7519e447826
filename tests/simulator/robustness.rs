//! The simulator near its stability limit, and the scene parser under arbitrary input: it
//! refuses a time step above 2/ω_max, stays bounded just below it, and never panics on a
//! mutated or random scene file — every rejection says why.

use continuumnize::packings;
use continuumnize::rbsm::check;
use continuumnize::rbsm::run::{RunOptions, run_plan};
use proptest::prelude::*;
use std::path::Path;

fn scene(dt: f64, steps: usize) -> String {
    format!(
        r#"
[packing]
name = "running-bond"
[domain]
width = 1.5
height = 1.0
[time]
duration = {duration}
dt = {dt}
active_region = false
[[source]]
at = [0.75, 0.5]
component = "theta3"
amplitude = 0.035
omega = 2.11e5
[output]
energy_every = 10
"#,
        duration = dt * steps as f64
    )
}

/// The stability limit of the default bricks, s.
fn limit() -> f64 {
    // Probe with a safe step, then read the limit the plan computed.
    let plan = check::from_str(
        &scene(1e-7, 10),
        Path::new("s.toml"),
        &packings::resolve_for_scene,
        None,
    )
    .unwrap();
    2.0 / plan.limits.omega_max
}

#[test]
fn refuses_a_step_above_the_limit_and_stays_bounded_just_below() {
    let lim = limit();
    // Above: refused, naming the field and both numbers.
    let err = match check::from_str(
        &scene(1.01 * lim, 100),
        Path::new("s.toml"),
        &packings::resolve_for_scene,
        None,
    ) {
        Ok(_) => panic!("a step above 2/ω_max must be refused"),
        Err(e) => e.to_string(),
    };
    assert!(err.contains("time.dt"), "{err}");
    // Just below (0.98 of the limit), 3000 steps: the energy Verlet conserves stays put and
    // T + U stays bounded (it oscillates by O((ω_max Δt)²) but must not grow).
    let plan = check::from_str(
        &scene(0.98 * lim, 3000),
        Path::new("s.toml"),
        &packings::resolve_for_scene,
        None,
    )
    .unwrap();
    let r = run_plan(&plan, RunOptions::default()).unwrap();
    let after: Vec<_> = r.energy.iter().filter(|e| e.t > 6.0e-5).collect();
    let (first, last) = (after.first().unwrap(), after.last().unwrap());
    assert!(
        ((last.modified_total - first.modified_total) / first.modified_total).abs() < 1e-9,
        "modified energy {} → {}",
        first.modified_total,
        last.modified_total
    );
    let max_total = after.iter().map(|e| e.total).fold(0.0, f64::max);
    assert!(
        max_total.is_finite() && max_total < 10.0 * first.modified_total,
        "T + U grew to {max_total}"
    );
}

const VALID: &str = r#"
title = "fuzz"
[packing]
name = "running-bond"
params = { a1 = 0.03 }
[domain]
width = 1.0
height = 0.6
[boundary]
bottom = "fixed"
[time]
duration = 2.0e-5
dt = 1.0e-6
[[source]]
at = [0.5, 0.3]
component = "u2"
amplitude = 0.002
omega = 1.57e4
[damping]
zeta = 0.05
[output]
energy_every = 5
[[output.probe]]
name = "A"
at = [0.5, 0.55]
every = 2
[[output.strip]]
name = "h"
direction = "horizontal"
every = 2
"#;

#[test]
fn the_valid_scene_is_accepted() {
    check::from_str(
        VALID,
        Path::new("fuzz.toml"),
        &packings::resolve_for_scene,
        None,
    )
    .unwrap();
}

/// A TOML escape that puts a line break or a tab into a quoted name: every problem still one
/// line, naming the file, the break shown as `\n`.
#[test]
fn a_quoted_line_break_stays_on_one_line() {
    for (from, to) in [
        (r#"name = "running-bond""#, r#"name = "running-\nbond""#),
        (r#"component = "u2""#, r#"component = "u\t2""#),
    ] {
        let text = VALID.replace(from, to);
        let parsed = check::from_str(
            &text,
            Path::new("fuzz.toml"),
            &packings::resolve_for_scene,
            None,
        );
        let Err(e) = parsed else {
            panic!("accepted: {text}");
        };
        let e = e.to_string();
        assert!(
            !e.is_empty() && e.lines().all(|l| l.starts_with("fuzz.toml: ")),
            "{e}"
        );
        assert!(e.contains(r"\n") || e.contains(r"\t"), "{e}");
    }
}

/// An example scene's text (`scenes/NAME`).
fn example(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(name),
    )
    .unwrap()
}

/// The problems of scene `text` (named `file`), which must be refused.
fn refusal(text: &str, file: &str) -> String {
    match check::from_str_any(text, Path::new(file), &packings::resolve_for_scene, None) {
        Ok(_) => panic!("{file} accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_zero_cadence_is_refused_not_divided_by() {
    // `every = 0` on a strip divided by zero while the plan estimated the strip's size (the
    // check had already noted the problem); 2D and 3D, strips, probes and the energy log.
    let cases = [
        (
            "rotation-small.toml",
            "every = 2",
            "every = 0",
            "output.strip[0].every",
        ),
        (
            "rotation-small.toml",
            "energy_every = 10",
            "energy_every = 0",
            "output.energy_every",
        ),
        (
            "out-of-plane-fft.toml",
            "every = 4",
            "every = 0",
            "output.strip[0].every",
        ),
        (
            "out-of-plane-small.toml",
            "name = \"right\"",
            "name = \"right\"\nevery = 0",
            "output.probe[1].every",
        ),
    ];
    for (file, from, to, field) in cases {
        let text = example(file);
        assert!(text.contains(from), "{file}: {from}");
        let e = refusal(&text.replacen(from, to, 1), file);
        assert!(e.contains(&format!("{file}: `{field}`")), "{file}: {e}");
    }
}

#[test]
fn far_out_values_are_quoted_as_numbers_not_hundreds_of_digits() {
    // Rust's `{}` writes 1e300 as 301 digits and 1e-300 as 302 characters.
    for (from, to, says) in [
        (
            "dt = 1.0e-6",
            "dt = 1e-300",
            "`time.dt`: 1e297 steps is more than",
        ),
        (
            "width = 4.0",
            "width = 1e-300",
            "fits in the domain 1e-300 m × 3 m",
        ),
        ("every = 2", "every = 2\nstart = 1e300", "got 1e300"),
        (
            "at = [2.0, 1.5]",
            "at = [2e300, 1.5]",
            "point (2e300, 1.5) m is outside the domain 4 m × 3 m",
        ),
    ] {
        let text = example("rotation-small.toml");
        assert!(text.contains(from), "{from}");
        let e = refusal(&text.replacen(from, to, 1), "s.toml");
        assert!(e.contains(says), "{to}: {e}");
        assert!(e.lines().all(|l| l.len() < 400), "{to}: {e}");
    }
}

#[test]
fn a_damping_ratio_given_twice_is_refused_and_each_names_its_folder_compactly() {
    // Twice the same ζ ran twice into one folder (duplicate rows and columns); 0 and −0 made
    // `zeta-0/` and `zeta--0/`; ζ = 1e-300 made a folder name of 300 zeros, too long to write.
    let text = example("rotation-small.toml");
    let text = format!("{text}\n[damping]\nzeta = [0.1, 0.10000000000000001, 0.0, -0.0, 1e-300]\n");
    let e = refusal(&text, "z.toml");
    assert_eq!(
        e,
        "z.toml: `damping.zeta`: ζ = 0.1 is given twice (each ζ is one run, into zeta-0.1/)\n\
         z.toml: `damping.zeta`: ζ = 0 is given twice (each ζ is one run, into zeta-0/)"
    );
    assert_eq!(check::zeta_label(1e-300), "1e-300");
    assert_eq!(check::zeta_label(-0.0), "0");
    assert_eq!(check::zeta_label(0.05), "0.05");
}

#[test]
fn a_packing_that_fails_at_the_scene_values_names_each_problem_on_its_line() {
    // The packing's several problems were one line joined by `\n` (escaped), and a material
    // constant was blamed on `packing.params`.
    let base = example("rotation-small.toml");
    let text = base.replacen(
        "name = \"running-bond\"",
        "name = \"running-bond\"\nparams = { a1 = 0.0 }",
        1,
    );
    let e = refusal(&text, "p.toml");
    assert!(e.lines().count() >= 4, "{e}");
    assert!(
        e.lines()
            .all(|l| l.starts_with("p.toml: `packing.params`: ")),
        "{e}"
    );
    assert!(!e.contains("\\n"), "{e}");
    let text = format!("{base}\n[material]\nrho = 1e-300\nk = 5e11\nh = 2e11\n");
    let e = refusal(&text, "p.toml");
    assert!(
        e.starts_with("p.toml: `material.rho`: material constant `rho` = 1e-300"),
        "{e}"
    );
}

#[test]
fn outputs_too_big_or_names_too_long_are_refused_before_the_run() {
    // A 260-character probe name failed only when its file was written, after the run; a
    // raster of 8192 × 8192 ran a minute and wrote 2.7 GB; [2, 10000] passed the 8192 limit.
    let base = example("rotation-small.toml");
    let long = "a".repeat(65);
    for (from, to, says) in [
        (
            "name = \"vertical\"",
            format!("name = \"{long}\""),
            "`output.strip[1].name`: a name of 65 characters is too long (at most 64)".to_string(),
        ),
        (
            "field = \"rotation\"",
            "field = \"rotation\"\ncells = [8192, 8192]".to_string(),
            "`output.snapshot[0].cells`: [8192, 8192] is 67108864 cells; a snapshot holds at most 4194304 (2048 × 2048)".to_string(),
        ),
        (
            "field = \"rotation\"",
            "field = \"rotation\"\ncells = [2, 10000]".to_string(),
            "`output.snapshot[0].cells`: must be between 2 and 8192 each way, got [2, 10000]".to_string(),
        ),
    ] {
        assert!(base.contains(from), "{from}");
        let e = refusal(&base.replacen(from, &to, 1), "o.toml");
        assert!(e.contains(&says), "{e}");
    }
}

#[test]
fn a_source_above_the_nyquist_frequency_is_refused() {
    // ω = 1e300 rad/s ran, sampled as some other frequency every Δt. The limits quoted to
    // 15 digits of π/Δt (10⁶ π and π/4·10⁶), whatever the last bit of the division.
    for (file, from, to, says) in [
        (
            "rotation-small.toml",
            "omega = 2.11e5",
            "omega = 1e300",
            "1e300 rad/s is above the Nyquist frequency π/Δt = 3141592.65358979",
        ),
        (
            "out-of-plane-small.toml",
            "omega = 8.0e3",
            "omega = 8.0e5",
            "800000 rad/s is above the Nyquist frequency π/Δt = 785398.163397448",
        ),
    ] {
        let text = example(file);
        assert!(text.contains(from), "{file}: {from}");
        let e = refusal(&text.replacen(from, to, 1), file);
        assert!(
            e.contains(&format!("{file}: `source[0].omega`: {says}")),
            "{e}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1500, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn the_scene_parser_never_panics_and_always_says_why(
        edits in proptest::collection::vec((0usize..4, 0usize..2000, 0u8..128), 1..6),
    ) {
        let mut lines: Vec<String> = VALID.lines().map(String::from).collect();
        for (kind, at, byte) in edits {
            let n = lines.len().max(1);
            match kind {
                0 => { lines.remove(at % n); }
                1 => { let l = lines[at % n].clone(); lines.insert(at % n, l); }
                2 => {
                    let l = &mut lines[at % n];
                    if !l.is_empty() {
                        let i = at % l.len();
                        if l.is_char_boundary(i) && l.is_char_boundary(i + 1) {
                            l.replace_range(i..i + 1, &char::from(byte.max(32)).to_string());
                        }
                    }
                }
                _ => lines.insert(at % n, format!("x{byte} = {byte}")),
            }
            if lines.is_empty() { break; }
        }
        let text = lines.join("\n");
        if let Err(e) = check::from_str(&text, Path::new("fuzz.toml"), &packings::resolve_for_scene, None) {
            let msg = e.to_string();
            prop_assert!(!msg.trim().is_empty());
            prop_assert!(msg.lines().all(|l| !l.trim().is_empty()), "{msg}");
        }
    }

    #[test]
    fn random_text_is_rejected_with_a_message(text in "\\PC{0,300}") {
        match check::from_str(&text, Path::new("fuzz.toml"), &packings::resolve_for_scene, None) {
            Ok(_) => {}
            Err(e) => prop_assert!(!e.to_string().trim().is_empty()),
        }
    }
}

#[test]
fn a_missing_field_is_named_in_its_own_table() {
    // serde's span for a missing field is its table's header; it used to be read as the end
    // of the table before (`domain.dt`).
    for (line, field) in [
        ("dt = ", "`time.dt`"),
        ("height = ", "`domain.height`"),
        ("omega = ", "`source[0].omega`"),
    ] {
        let text: String = scene(1e-7, 10)
            .lines()
            .filter(|l| !l.starts_with(line))
            .map(|l| format!("{l}\n"))
            .collect();
        let err = match check::from_str(
            &text,
            Path::new("s.toml"),
            &packings::resolve_for_scene,
            None,
        ) {
            Ok(_) => panic!("accepted without `{line}`"),
            Err(e) => e.to_string(),
        };
        assert!(err.contains(&format!("{field}: missing field")), "{err}");
    }
}

#[test]
fn a_point_with_too_many_coordinates_is_refused_at_its_field() {
    // The TOML reader fills `at: [f64; 2]` from the first two elements and drops the rest: a 3D
    // position in a 2D scene ran at the wrong place without a word.
    let text = scene(1e-7, 10).replace("at = [0.75, 0.5]", "at = [0.75, 0.5, 0.1]")
        + "[[output.probe]]\nname = \"p\"\nat = [0.2]\n";
    let err = match check::from_str(
        &text,
        Path::new("s.toml"),
        &packings::resolve_for_scene,
        None,
    ) {
        Ok(_) => panic!("accepted `at = [0.75, 0.5, 0.1]`"),
        Err(e) => e.to_string(),
    };
    assert!(
        err.contains("`source[0].at`: must have 2 elements, has 3"),
        "{err}"
    );
    assert!(
        err.contains("`output.probe[0].at`: must have 2 elements, has 1"),
        "{err}"
    );
}

#[test]
fn a_joint_out_of_range_is_blamed_on_the_material_or_the_packing_that_makes_it() {
    // Both were reported under `packing.params`, which neither scene sets.
    let base = example("weak-head-small.toml");
    let soft = base.replacen(
        "[domain]",
        "[material]\nrho = 1850.0\nk = 2e-3\nh = 2.22e11\n\n[domain]",
        1,
    );
    let e = refusal(&soft, "soft.toml");
    assert!(
        e.starts_with("soft.toml: `material`: contact `head`, field `stiffness`: the joint stiffness [k_n, k_t] = [4e-4, 4.44e10]"),
        "{e}"
    );
    // The packing's own joint out of range at the default material: the packing is named.
    let dir = tempfile::TempDir::new().unwrap();
    let packing = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("packings/toml/running-bond-weak-head.toml"),
    )
    .unwrap();
    assert!(packing.contains("\"0.2*k\""));
    std::fs::write(
        dir.path().join("stiff.toml"),
        packing.replacen("\"0.2*k\"", "\"1e10*k\"", 1),
    )
    .unwrap();
    let scene = base.replacen(
        "name = \"running-bond-weak-head\"",
        "name = \"stiff.toml\"",
        1,
    );
    let path = dir.path().join("scene.toml");
    let e = match check::from_str_any(&scene, &path, &packings::resolve_for_scene, None) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    };
    assert!(
        e.contains("`packing.name`: contact `head`, field `stiffness`: the joint stiffness [k_n, k_t] = [5.12e21,"),
        "{e}"
    );
}
