//! Flush-to-zero in the kernel changes the simulation only below the normal range: a vertical
//! pulse whose precursor runs through the subnormal numbers (up to 12 800 of them at once),
//! stepped with and without flushing, agrees at every step to 1e-300 absolute in every
//! displacement, and to 1e-300 ω_max in every velocity.

use continuumnize::packings;
use continuumnize::rbsm::active::ActiveRegion;
use continuumnize::rbsm::effects::Fx;
use continuumnize::rbsm::kernel::StepCoef;
use continuumnize::rbsm::{Dofs, Plan, Simulation, check};
use std::path::Path;

/// The paper's vertical input on a 12 m × 10 m wall, 400 steps of 1 µs (the precursor is
/// subnormal from 0.12 ms to 0.33 ms).
fn plan() -> Plan {
    let text = r#"
[packing]
name = "running-bond"
[domain]
width = 12.0
height = 10.0
[time]
duration = 4.0e-4
dt = 1.0e-6
active_region = false
[[source]]
at = [6.0, 5.0]
component = "u2"
amplitude = 0.002
omega = 1.57e4
"#;
    check::from_str(
        text,
        Path::new("subnormal.toml"),
        &packings::resolve_for_scene,
        None,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

fn simulation(plan: &Plan, flush: bool) -> Simulation<'_> {
    let lat = &plan.lattice;
    let mut coef = StepCoef::new(lat, plan.dt, 0.0);
    coef.flush_subnormals = flush;
    Simulation::new(
        lat,
        coef,
        Dofs::zeros(lat.len()),
        None,
        plan.sources.clone(),
        ActiveRegion::full(lat),
    )
}

fn fields(d: &Dofs) -> [&[f64]; 3] {
    [&d.u1, &d.u2, &d.th]
}

#[test]
fn flushing_changes_no_value_by_more_than_1e_300() {
    type Sources = Fx<false, false, true, false, false>;
    let plan = plan();
    let mut ieee = simulation(&plan, false);
    let mut flushed = simulation(&plan, true);
    let mut most_subnormal = 0_usize;
    // Largest differences of u1, u2, θ3, then of their velocities.
    let mut per = [0.0_f64; 6];
    for _ in 0..plan.steps {
        ieee.advance::<Sources, false>();
        flushed.advance::<Sources, false>();
        ieee.finish_step::<Sources>();
        flushed.finish_step::<Sources>();
        let mut subnormal = 0;
        for (k, (a, b)) in fields(ieee.u())
            .into_iter()
            .zip(fields(flushed.u()))
            .chain(fields(&ieee.v).into_iter().zip(fields(&flushed.v)))
            .enumerate()
        {
            for (x, y) in a.iter().zip(b) {
                per[k] = per[k].max((x - y).abs());
                subnormal += usize::from(x.is_subnormal());
            }
        }
        most_subnormal = most_subnormal.max(subnormal);
    }
    // Without subnormals in the IEEE run the comparison would prove nothing.
    assert!(
        most_subnormal > 100,
        "the IEEE run should pass through subnormals (most at one step: {most_subnormal})"
    );
    // Displacements (m, rad) by 1e-300 at most; velocities (m/s, rad/s) by 1e-300 in units of
    // the fastest frequency, since a flushed 1e-308 displacement becomes a velocity of about ω·u.
    let omega_max = plan.limits.omega_max;
    let [u1, u2, th, v1, v2, w] = per;
    eprintln!(
        "largest differences: u1 {u1:e} m, u2 {u2:e} m, θ3 {th:e} rad, v1 {v1:e} m/s, \
         v2 {v2:e} m/s, ω3 {w:e} rad/s (ω_max = {omega_max:e} rad/s)"
    );
    assert!(
        u1.max(u2).max(th) <= 1e-300,
        "displacements differ by more than 1e-300"
    );
    assert!(
        v1.max(v2).max(w) <= 1e-300 * omega_max,
        "velocities differ by more than 1e-300 ω_max"
    );
    // The flushed run never holds a subnormal written by the kernel.
    let left = fields(flushed.u())
        .into_iter()
        .flatten()
        .filter(|x| x.is_subnormal())
        .count();
    if continuumnize::rbsm::subnormal::FlushToZero::SUPPORTED {
        assert_eq!(left, 0, "subnormal displacements left after flushing");
    }
}
