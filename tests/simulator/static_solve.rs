//! The static solve of slender cantilevers, in 2D (a tall shear wall pushed along its top) and
//! in 3D (a wall pushed out of its plane): conditioned so badly that ‖F − K u‖ cannot be
//! computed to 1e-12 ‖F‖ in floating point. They used to fail the run; now CG restarts from the
//! true residual until it reaches the floor, the backward error meets the tolerance, and the
//! state is the dense Cholesky solve of the lattice stiffness to within κ ε.

use continuumnize::nalgebra::{DMatrix, DVector};
use continuumnize::packings;
use continuumnize::rbsm::check::{self, AnyPlan};
use continuumnize::rbsm::run::{RunOptions, STATIC_TOLERANCE, run_plan};
use continuumnize::rbsm::static_solve::StaticSolution;
use continuumnize::rbsm::three::run::run;
use std::path::Path;

fn cantilever(packing: &str, width: f64, height: f64, load: &str, mode: &str) -> String {
    format!(
        r#"
[packing]
name = "{packing}"
[domain]
width = {width}
height = {height}
[boundary]
bottom = "fixed"
[time]
duration = 4.0e-6
dt = 4.0e-6
[[load]]
edge = "top"
force = {load}
mode = "{mode}"
"#
    )
}

fn any_plan(text: &str) -> AnyPlan {
    check::from_str_any(
        text,
        Path::new("t.toml"),
        &packings::resolve_for_scene,
        None,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// The dense solve of K u = F, by Cholesky (K is positive definite on a fixed base).
fn dense_solve(k: DMatrix<f64>, f: Vec<f64>) -> DVector<f64> {
    k.cholesky()
        .expect("a fixed base makes K positive definite")
        .solve(&DVector::from_vec(f))
}

/// max |u − u_dense| / max |u_dense|.
fn forward_error(u: &[f64], dense: &DVector<f64>) -> f64 {
    let scale = dense.amax();
    u.iter()
        .zip(dense.iter())
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale
}

fn assert_at_the_floor(st: &StaticSolution, what: &str) {
    eprintln!(
        "{what}: {} CG iterations, relative residual {:.2e}, backward error {:.2e}",
        st.iterations, st.relative_residual, st.backward_error
    );
    assert!(st.converged(STATIC_TOLERANCE));
    // Not met as a relative residual: this is the case the backward error is for.
    assert!(st.relative_residual > 10.0 * STATIC_TOLERANCE, "{st:?}");
    assert!(st.backward_error <= 2.0 * f64::EPSILON, "{st:?}");
}

#[test]
fn a_slender_2d_shear_wall_solves_its_static_state_to_the_floor() {
    let AnyPlan::Two(plan) = any_plan(&cantilever(
        "running-bond",
        0.3,
        3.0,
        "[1000.0, 0.0]",
        "released",
    )) else {
        panic!("a 2D packing ran the 3D check")
    };
    let opts = RunOptions {
        keep_final_state: true,
        ..RunOptions::default()
    };
    let r = run_plan(&plan, opts).unwrap_or_else(|e| panic!("{e}"));
    assert_at_the_floor(r.summary.static_solve.as_ref().unwrap(), "2D");
    let n = plan.lattice.len();
    let mut f = vec![0.0; 3 * n];
    for l in &plan.loads {
        for &b in &l.blocks {
            f[3 * b] += l.per_block[0];
            f[3 * b + 1] += l.per_block[1];
        }
    }
    let k = continuumnize::rbsm::reference::dense_stiffness(&plan.lattice);
    let dense = dense_solve(k, f);
    let u = r.initial_u.unwrap().interleaved();
    let err = forward_error(&u, &dense);
    eprintln!("2D: {n} blocks, u against the dense solve {err:.2e}");
    assert!(err <= 1e-9, "{err:e}");
}

#[test]
fn a_wall_pushed_out_of_its_plane_solves_its_static_state_to_the_floor() {
    let AnyPlan::Three(plan) = any_plan(&cantilever(
        "running-bond-wall",
        0.48,
        0.9,
        "[0.0, 0.0, 100.0]",
        "held",
    )) else {
        panic!("a 3D packing ran the 2D check")
    };
    // Held from its static state: one step later the wall is still in it.
    let r = run(&plan, 0.0, &mut ()).unwrap_or_else(|e| panic!("{e}"));
    assert_at_the_floor(r.summary.static_solve.as_ref().unwrap(), "3D");
    let n = plan.lattice.len();
    let mut f = vec![0.0; 6 * n];
    for l in &plan.loads {
        for (k, &b) in l.blocks.iter().enumerate() {
            for (c, v) in l.on(k).into_iter().enumerate() {
                f[6 * b + c] += v;
            }
        }
    }
    let k = continuumnize::rbsm::three::reference::dense_stiffness(&plan.lattice);
    let dense = dense_solve(k, f);
    let err = forward_error(&r.final_u.interleaved(), &dense);
    eprintln!("3D: {n} blocks, u against the dense solve {err:.2e}");
    assert!(err <= 1e-9, "{err:e}");
}

#[test]
fn a_load_or_body_force_beyond_1e100_is_refused_at_its_field() {
    // A load of 1e300 N overflowed |F|² and ran CG on NaN for up to a minute before failing
    // with no field named.
    let cases = [
        ("running-bond", "[1e300, 0.0]", "", "load[0].force"),
        (
            "running-bond-wall",
            "[0.0, 0.0, -1e101]",
            "",
            "load[0].force",
        ),
        (
            "running-bond-wall",
            "[0.0, 0.0, 1.0]",
            "[body]\nacceleration = [0.0, -1e300, 0.0]\n",
            "body.acceleration",
        ),
    ];
    for (packing, load, extra, field) in cases {
        let text = cantilever(packing, 0.48, 0.9, load, "released") + extra;
        let e = match check::from_str_any(
            &text,
            Path::new("t.toml"),
            &packings::resolve_for_scene,
            None,
        ) {
            Ok(_) => panic!("accepted:\n{text}"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(field) && e.contains("at most 1e100"), "{e}");
    }
}
