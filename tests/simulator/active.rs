//! The active region (only blocks the fastest wave can have reached are updated) gives the same
//! result as updating the whole domain, to 1e-12.

use continuumnize::packings;
use continuumnize::rbsm::Dofs;
use continuumnize::rbsm::check;
use continuumnize::rbsm::run::{RunOptions, RunResult, run_plan};
use std::path::Path;

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

fn compare(text: &str, zeta: f64) -> (RunResult, RunResult) {
    let plan = check::from_str(
        text,
        Path::new("active.toml"),
        &packings::resolve_for_scene,
        None,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let run = |active| {
        run_plan(
            &plan,
            RunOptions {
                zeta,
                active_region: Some(active),
                keep_final_state: true,
                ..RunOptions::default()
            },
        )
        .unwrap()
    };
    let (full, act) = (run(false), run(true));
    let (a, b): (&Dofs, &Dofs) = (
        full.final_u.as_ref().unwrap(),
        act.final_u.as_ref().unwrap(),
    );
    for (name, x, y) in [
        ("u1", &a.u1, &b.u1),
        ("u2", &a.u2, &b.u2),
        ("θ3", &a.th, &b.th),
    ] {
        let (m, d) = (max_abs(x), max_diff(x, y));
        println!("{name}: max |u| = {m:.3e}, max |full − active| = {d:.3e}");
        assert!(m > 0.0 && d <= 1e-12 * m, "{name}: {d:e} of {m:e}");
    }
    for (e, f) in full.energy.iter().zip(&act.energy) {
        assert!(
            (e.modified_total - f.modified_total).abs()
                <= 1e-12 * e.modified_total.abs().max(1e-300)
        );
    }
    let nominal = (full.summary.blocks * full.summary.steps) as f64;
    println!(
        "updated {} of {} block-steps",
        act.summary.updated_block_steps, nominal
    );
    assert!(
        (act.summary.updated_block_steps as f64) < 0.8 * nominal,
        "the active region skipped little"
    );
    assert!(full.summary.updated_block_steps as f64 >= nominal);
    (full, act)
}

fn scene(
    component: &str,
    amplitude: f64,
    omega: f64,
    w: f64,
    h: f64,
    duration: f64,
    extra: &str,
) -> String {
    format!(
        r#"
[packing]
name = "running-bond"
[domain]
width = {w}
height = {h}
[time]
duration = {duration}
dt = 1.0e-6
[[source]]
at = [{cx}, {cy}]
component = "{component}"
amplitude = {amplitude}
omega = {omega}
[output]
energy_every = 20
{extra}
"#,
        cx = 0.4 * w,
        cy = 0.55 * h
    )
}

#[test]
fn translational_input_matches_the_full_domain() {
    compare(&scene("u2", 0.002, 1.57e4, 10.0, 8.0, 1.0e-3, ""), 0.0);
}

#[test]
fn rotational_input_with_dampers_matches_the_full_domain() {
    compare(&scene("theta3", 0.035, 2.11e5, 4.0, 3.0, 0.3e-3, ""), 0.05);
}

#[test]
fn a_held_load_from_rest_grows_the_region_from_the_loaded_edge() {
    let extra =
        "[[load]]\nedge = \"left\"\nforce = [0.0, 500.0]\nmode = \"held\"\nstatic = false\n";
    compare(&scene("u1", 0.001, 2.0e4, 10.0, 4.0, 0.8e-3, extra), 0.0);
}
