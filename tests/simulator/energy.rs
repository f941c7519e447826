//! Energy, work and momentum of the simulator: with ζ = 0 the energy is constant once the source
//! has stopped and equals the work the source did; with dampers the energy balance closes with
//! the dissipated energy; the static state under a load is an equilibrium.

use continuumnize::packings;
use continuumnize::rbsm::run::{RunOptions, run_plan};
use continuumnize::rbsm::{EnergyRow, Plan, check};
use std::path::Path;

fn plan(text: &str) -> Plan {
    check::from_str(
        text,
        Path::new("test.toml"),
        &packings::resolve_for_scene,
        None,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

fn scene(component: &str, amplitude: f64, omega: f64, extra: &str) -> String {
    scene_dt(component, amplitude, omega, 1.0e-6, extra)
}

/// A free wall of 3 m × 2 m (6 m × 4 m for the longer translational pulses) with a pulse at its
/// centre, run for twice the pulse duration.
fn scene_dt(component: &str, amplitude: f64, omega: f64, dt: f64, extra: &str) -> String {
    let duration = 2.0 * 4.0 * std::f64::consts::PI / omega;
    let (w, h) = if component == "theta3" {
        (3.0, 2.0)
    } else {
        (6.0, 4.0)
    };
    format!(
        r#"
[packing]
name = "running-bond"
[domain]
width = {w}
height = {h}
[time]
duration = {duration}
dt = {dt}
[[source]]
at = [{cx}, {cy}]
component = "{component}"
amplitude = {amplitude}
omega = {omega}
[output]
energy_every = 5
{extra}
"#,
        cx = 0.5 * w,
        cy = 0.5 * h
    )
}

fn after(rows: &[EnergyRow], t: f64) -> Vec<EnergyRow> {
    rows.iter().copied().filter(|r| r.t >= t).collect()
}

fn spread(rows: &[EnergyRow], f: impl Fn(&EnergyRow) -> f64) -> f64 {
    let v: Vec<f64> = rows.iter().map(&f).collect();
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - v.iter().copied().fold(f64::INFINITY, f64::min)
}

#[test]
fn without_dampers_energy_is_conserved_after_the_source_and_equals_its_work() {
    // The paper's inputs at its Δt = 1 µs; T + U of the rotational input (energy at the spin
    // frequency, (ω_spin Δt)²/8 ≈ 6e-3) needs Δt = 0.1 µs for 1e-5 (it scales as Δt²).
    for (comp, a, w, dt) in [
        ("u2", 0.002, 1.57e4, 1e-6),
        ("u1", 0.002, 1.57e4, 1e-6),
        ("theta3", 0.035, 2.11e5, 1e-6),
        ("theta3", 0.035, 2.11e5, 0.1e-6),
    ] {
        let p = plan(&scene_dt(comp, a, w, dt, ""));
        let r = run_plan(&p, RunOptions::default()).unwrap();
        let t_end = 4.0 * std::f64::consts::PI / w;
        let rows = after(&r.energy, t_end + p.dt);
        let e0 = rows[0];
        let e = e0.total;
        // T + U: constant to 1e-5 (it fluctuates by O((ωΔt)²) around the modified energy).
        let drift = spread(&rows, |r| r.total) / e;
        let drift_mod = spread(&rows, |r| r.modified_total) / e;
        println!(
            "{comp}, Δt = {dt:e} s: E = {e:.6e} J, spread of T + U {drift:.2e}, of the modified energy {drift_mod:.2e}"
        );
        assert!(
            drift < 1e-5 || (comp == "theta3" && dt == 1e-6),
            "{comp}: T + U varies by {drift:e}"
        );
        assert!(
            drift_mod < 1e-12,
            "{comp}: modified energy varies by {drift_mod:e}"
        );
        // The work of the source is the energy when it ends.
        let w_err = (e0.work - e).abs() / e;
        let w_err_mod = (e0.work - e0.modified_total).abs() / e;
        println!(
            "{comp}, Δt = {dt:e} s: work {:.6e} J, |W − E|/E = {w_err:.2e} (T + U), {w_err_mod:.2e} (modified)",
            e0.work
        );
        assert!(
            w_err < 1e-4 || (comp == "theta3" && dt == 1e-6),
            "{comp}: work {} vs energy {e}",
            e0.work
        );
        assert!(w_err_mod < 1e-10);
        // The work is complete: it does not change once the source has stopped.
        assert!(spread(&rows, |r| r.work) <= 1e-14 * e);
        // Free edges: momentum is conserved once the source has stopped.
        let m_total = p.lattice.kinds[0].mass * p.lattice.len() as f64;
        let scale = (2.0 * m_total * e).sqrt();
        let size = p.lattice.size()[0];
        for (name, f) in [
            ("px", (|r: &EnergyRow| r.px) as fn(&EnergyRow) -> f64),
            ("py", |r| r.py),
        ] {
            let s = spread(&rows, f) / scale;
            assert!(s < 1e-12, "{comp}: {name} varies by {s:e} of √(2ME)");
        }
        {
            let s = spread(&rows, |r| r.lz) / (scale * size);
            assert!(s < 1e-12, "{comp}: lz varies by {s:e} of √(2ME)·W");
        }
        for (name, f) in [] as [(&str, fn(&EnergyRow) -> f64); 0] {
            let s = spread(&rows, f) / scale;
            assert!(s < 1e-12, "{comp}: {name} varies by {s:e} of √(2ME)");
        }
        assert!(r.summary.modified_energy_drift.abs() < 1e-12);
    }
}

#[test]
fn with_dampers_the_energy_balance_closes_and_energy_decays() {
    let p = plan(&scene(
        "theta3",
        0.035,
        2.11e5,
        "[damping]\nzeta = [0.0, 0.05, 0.2]",
    ));
    assert_eq!(p.zetas, vec![0.0, 0.05, 0.2]);
    let mut finals = Vec::new();
    for &z in &p.zetas {
        let r = run_plan(
            &p,
            RunOptions {
                zeta: z,
                ..RunOptions::default()
            },
        )
        .unwrap();
        let e_max = r
            .energy
            .iter()
            .map(|r| r.modified_total)
            .fold(0.0, f64::max);
        // Ẽ + dissipated − work is constant (zero) to round-off at every row.
        for row in &r.energy {
            let bal = row.modified_total + row.dissipated - row.work;
            assert!(
                bal.abs() <= 1e-11 * e_max,
                "ζ = {z}: balance {bal:e} at t = {}",
                row.t
            );
        }
        // After the source: the dissipated energy grows and the energy falls, monotonically.
        let rows = after(&r.energy, 4.0 * std::f64::consts::PI / 2.11e5 + p.dt);
        for w in rows.windows(2) {
            assert!(w[1].dissipated >= w[0].dissipated - 1e-15 * e_max);
            assert!(
                w[1].modified_total <= w[0].modified_total + 1e-13 * e_max,
                "ζ = {z}: energy rises at t = {}",
                w[1].t
            );
        }
        let last = rows.last().unwrap();
        finals.push(last.modified_total / rows[0].modified_total);
        println!(
            "ζ = {z}: Ẽ_end / Ẽ_source-end = {:.6}, dissipated {:.4e} J",
            last.modified_total / rows[0].modified_total,
            last.dissipated
        );
    }
    assert!(
        (finals[0] - 1.0).abs() < 1e-12 && finals[1] < 0.9 && finals[2] < finals[1],
        "{finals:?}"
    );
}

fn wall(load_mode: &str, extra: &str) -> String {
    format!(
        r#"
[packing]
name = "running-bond"
[domain]
width = 0.9
height = 1.2
anchor = [0.03, 0.015]
[boundary]
bottom = "fixed"
[time]
duration = 0.3e-3
dt = 1.0e-6
[[load]]
edge = "top"
force = [9000.0, 0.0]
mode = "{load_mode}"
[output]
energy_every = 5
{extra}
"#
    )
}

#[test]
fn the_static_state_is_an_equilibrium() {
    // Held from its static state, the wall stays at rest.
    let p = plan(&wall("held", ""));
    let r = run_plan(
        &p,
        RunOptions {
            keep_final_state: true,
            ..RunOptions::default()
        },
    )
    .unwrap();
    let st = r.summary.static_solve.as_ref().unwrap();
    println!(
        "static solve: {} iterations, residual {:e}",
        st.iterations, st.relative_residual
    );
    assert!(st.relative_residual <= 1e-10);
    let (u0, u1) = (r.initial_u.unwrap(), r.final_u.unwrap());
    let top = u0.u1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let moved = u0
        .u1
        .iter()
        .zip(&u1.u1)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        top > 1e-6 && moved <= 1e-8 * top,
        "moved {moved:e} of {top:e}"
    );
    // The static energy is half the load's work: U = ½ F·u.
    let e0 = r.energy[0];
    let fu: f64 = p.loads[0]
        .blocks
        .iter()
        .map(|&b| p.loads[0].per_block[0] * u0.u1[b])
        .sum();
    assert!(
        (e0.potential - 0.5 * fu).abs() <= 1e-9 * e0.potential,
        "{} vs {}",
        e0.potential,
        0.5 * fu
    );
}

#[test]
fn a_released_load_conserves_energy() {
    let p = plan(&wall("released", ""));
    let r = run_plan(&p, RunOptions::default()).unwrap();
    let e0 = r.energy[0].total;
    let spread_t = spread(&r.energy, |r| r.total) / e0;
    let spread_m = spread(&r.energy, |r| r.modified_total) / e0;
    println!("released load: T + U spread {spread_t:.2e}, modified {spread_m:.2e}");
    assert!(spread_m < 1e-12);
    assert!(spread_t < 1e-5, "{spread_t:e}");
    assert!(r.energy.iter().all(|r| r.work == 0.0));
}

#[test]
fn a_held_load_from_rest_reports_its_drift_net_of_its_work() {
    // From rest E_s = 0 (Ẽ_s is −(Δt²/8) a·M a, a rounding-size number): the drift used to be
    // 0 for T + U and 1e5 for Ẽ. Net of the load's work, on the scale of that work, it is the
    // integrator's: rounding for Ẽ, O((ω Δt)²) for T + U.
    let p = plan(&wall("held", "").replace("mode = \"held\"", "mode = \"held\"\nstatic = false"));
    let r = run_plan(&p, RunOptions::default()).unwrap();
    let s = &r.summary;
    let w = s.held_load_work.expect("a held load reports its work");
    let last = r.energy.last().unwrap();
    assert_eq!(last.t, s.duration);
    assert_eq!(w, last.work - r.energy[0].work);
    println!(
        "held from rest: W = {w:.3e} J, drift {:.2e} (T + U), {:.2e} (modified)",
        s.energy_drift, s.modified_energy_drift
    );
    assert!(w > 0.0);
    assert!(s.modified_energy_drift.abs() <= 1e-12, "{s:?}");
    assert!(
        s.energy_drift.abs() <= 1e-3 && s.energy_drift != 0.0,
        "{}",
        s.energy_drift
    );
    assert!(
        s.energy_line().contains("net of the"),
        "{}",
        s.energy_line()
    );
    // Without a held load, nothing is netted.
    let released = run_plan(&plan(&wall("released", "")), RunOptions::default()).unwrap();
    assert_eq!(released.summary.held_load_work, None);
}
