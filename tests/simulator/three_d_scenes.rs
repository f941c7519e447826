//! 3D scenes end to end: the dispatch on the packing's dimension, the energy balance of a run
//! with sources (modified energy = work of the sources; T + U constant after them), the
//! decoupling of in-plane and out-of-plane motion from a source on each DOF, and a multi-leaf
//! wall on a fixed back face.

use continuumnize::packings;
use continuumnize::rbsm::check::{self, AnyPlan};
use continuumnize::rbsm::three::check::Plan3;
use continuumnize::rbsm::three::run::{RunResult3, run};
use std::path::Path;

fn plan3(text: &str) -> Plan3 {
    match check::from_str_any(
        text,
        Path::new("t.toml"),
        &packings::resolve_for_scene,
        None,
    ) {
        Ok(AnyPlan::Three(p)) => *p,
        Ok(AnyPlan::Two(_)) => panic!("a 3D packing ran the 2D check"),
        Err(e) => panic!("{e}"),
    }
}

fn scene(packing: &str, component: &str, extra_domain: &str, extra: &str) -> String {
    scene_dt(packing, component, 3.0e-6, 2.0e4, extra_domain, extra)
}

fn scene_dt(
    packing: &str,
    component: &str,
    dt: f64,
    omega: f64,
    extra_domain: &str,
    extra: &str,
) -> String {
    format!(
        r#"
[packing]
name = "{packing}"
[domain]
width = 1.5
height = 1.0
{extra_domain}
{extra}
[time]
duration = 1.2e-3
dt = {dt}
[[source]]
at = [0.75, 0.5]
component = "{component}"
amplitude = 1e-3
omega = {omega}
[output]
energy_every = 5
[[output.probe]]
name = "p"
at = [0.9, 0.6]
"#
    )
}

fn go(text: &str) -> (Plan3, RunResult3) {
    let plan = plan3(text);
    let r = run(&plan, 0.0, &mut ()).unwrap();
    (plan, r)
}

#[test]
fn a_2d_scene_still_runs_the_2d_simulator() {
    let text = scene("running-bond", "u1", "", "");
    let p = check::from_str_any(
        &text,
        Path::new("t.toml"),
        &packings::resolve_for_scene,
        None,
    );
    assert!(matches!(p, Ok(AnyPlan::Two(_))));
}

/// The 2D energy test's scenes (tests/simulator/energy.rs) on the single leaf: a free wall of
/// 6 m × 4 m (3 m × 2 m for the rotations) with the paper's pulse at its centre, run for twice
/// the pulse.
fn energy_scene(component: &str, amplitude: f64, omega: f64, dt: f64) -> String {
    let duration = 2.0 * 4.0 * std::f64::consts::PI / omega;
    let (w, h) = if component.starts_with("theta") {
        (3.0, 2.0)
    } else {
        (6.0, 4.0)
    };
    format!(
        r#"
[packing]
name = "running-bond-wall"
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
"#,
        cx = 0.5 * w,
        cy = 0.5 * h
    )
}

#[test]
fn the_work_of_the_sources_is_the_modified_energy_and_t_plus_u_is_kept_after_them() {
    // T + U fluctuates by O((ωΔt)²) around the modified energy: within 1e-5 for the paper's
    // translational input at its Δt = 1 µs, as in 2D; the rotational inputs put their energy
    // near the optical cut-offs and need a smaller step for it (θ3: 0.1 µs as in 2D; θ1, θ2,
    // whose rocking cut-offs through the 40 mm thickness are higher: 0.05 µs).
    for (comp, a, w, dt) in [
        ("u1", 0.002, 1.57e4, 1e-6),
        ("u2", 0.002, 1.57e4, 1e-6),
        ("u3", 0.002, 1.57e4, 1e-6),
        ("theta1", 0.035, 2.11e5, 5e-8),
        ("theta2", 0.035, 2.11e5, 5e-8),
        ("theta3", 0.035, 2.11e5, 1e-7),
    ] {
        let (plan, r) = go(&energy_scene(comp, a, w, dt));
        let scale = r.energy.iter().map(|e| e.total.abs()).fold(0.0, f64::max);
        assert!(scale > 0.0, "{comp}: the source did work");
        let worst = r.energy.iter().fold(0.0f64, |m, e| {
            m.max((e.modified_total - e.work).abs() / scale)
        });
        assert!(worst <= 1e-12, "{comp}: |Ẽ − W| = {worst:e} of {scale:e}");
        let end = r.summary.sources_end + plan.dt;
        let after: Vec<f64> = r
            .energy
            .iter()
            .filter(|e| e.t >= end)
            .map(|e| e.total)
            .collect();
        let spread = (after.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - after.iter().copied().fold(f64::INFINITY, f64::min))
            / after[0];
        eprintln!(
            "{comp}: |Ẽ − W|/E = {worst:.2e}, spread of T + U after the sources {spread:.2e}"
        );
        assert!(spread <= 1e-5, "{comp}: T + U varies by {spread:e}");
        assert!(r.summary.modified_energy_drift.abs() <= 1e-12);
    }
}

#[test]
fn in_plane_and_out_of_plane_motions_decouple_for_a_source_on_any_dof() {
    for comp in ["u1", "u2", "theta3", "u3", "theta1", "theta2"] {
        let (_, r) = go(&scene("running-bond-wall", comp, "", ""));
        let u = &r.final_u;
        let in_plane = matches!(comp, "u1" | "u2" | "theta3");
        let (moving, still) = if in_plane {
            ([0, 1, 5], [2, 3, 4])
        } else {
            ([2, 3, 4], [0, 1, 5])
        };
        for c in still {
            assert!(u.c[c].iter().all(|&v| v == 0.0), "{comp}: DOF {c} moved");
        }
        for c in moving {
            assert!(
                u.c[c].iter().any(|&v| v != 0.0),
                "{comp}: DOF {c} did not move"
            );
        }
        let probe = &r.probes[0];
        assert_eq!(
            probe.t.len(),
            plan3(&scene("running-bond-wall", comp, "", "")).steps + 1
        );
    }
}

#[test]
fn a_multi_leaf_wall_on_a_fixed_back_face_keeps_its_energy_balance() {
    let text = scene(
        "multi-leaf-wall",
        "u3",
        "leaves = 3",
        "[boundary]\nback = \"fixed\"\nbottom = \"fixed\"",
    );
    let (plan, r) = go(&text);
    assert_eq!(plan.lattice.leaves, 3);
    assert_eq!(plan.lattice.len(), 3 * plan.lattice.per_leaf());
    // The source and probe are on the front leaf.
    let front_z = plan.lattice.z[plan.sources[0].blocks[0]];
    assert!(front_z > 0.0 && (r.probes[0].at[2] - front_z).abs() < 1e-15);
    let scale = r.energy.iter().map(|e| e.total.abs()).fold(0.0, f64::max);
    let worst = r.energy.iter().fold(0.0f64, |m, e| {
        m.max((e.modified_total - e.work).abs() / scale)
    });
    assert!(worst <= 1e-12, "|Ẽ − W| = {worst:e}");
    // The back leaf moves too (through the collar joints), but less than the front.
    let n = plan.lattice.per_leaf();
    let amp = |leaf: usize| {
        r.final_u.c[2][leaf * n..(leaf + 1) * n]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()))
    };
    assert!(amp(0) > 0.0 && amp(0) < amp(2), "{} {}", amp(0), amp(2));
}

/// Rotational dampers on the three axes (C̄_ii = 2ζ J_ii ω_i): the energy balance
/// Ẽ + dissipated − work closes to round-off at every row, for a translational and for a
/// prescribed (damped) rotational source, and the dampers take energy out.
#[test]
fn dampers_on_every_rotation_close_the_energy_balance() {
    for comp in ["u3", "theta1", "theta3"] {
        let text = scene_dt(
            "multi-leaf-wall",
            comp,
            1e-6,
            2.0e4,
            "leaves = 2",
            "[boundary]\nbottom = \"fixed\"\n[damping]\nzeta = [0.0, 0.2]",
        );
        let plan = plan3(&text);
        assert!(plan.damped && plan.zetas == [0.0, 0.2]);
        let free = run(&plan, 0.0, &mut ()).unwrap();
        let damped = run(&plan, 0.2, &mut ()).unwrap();
        let scale = damped
            .energy
            .iter()
            .map(|e| e.work.abs())
            .fold(0.0, f64::max);
        let worst = damped.energy.iter().fold(0.0f64, |m, e| {
            m.max((e.modified_total + e.dissipated - e.work).abs() / scale)
        });
        eprintln!("{comp}: |Ẽ + D − W|/W = {worst:.2e}");
        assert!(worst <= 1e-12, "{comp}: energy balance off by {worst:e}");
        let (d, f) = (damped.energy.last().unwrap(), free.energy.last().unwrap());
        assert!(
            d.dissipated > 0.0 && d.total < f.total,
            "{comp}: the dampers take energy out"
        );
        assert!(f.dissipated == 0.0);
        assert_eq!(
            damped.summary.damping_coefficients,
            std::array::from_fn(|i| 2.0 * 0.2 * plan.lattice.inertia[i] * plan.omega_rotation[i])
        );
    }
}

/// The optical cut-off of θ3 on the single leaf is Eq. 8's spin frequency of the 2D running
/// bond with the same bricks, and Σ K̄ is diagonal (the cut-offs are the ξ = 0 rotation branches).
#[test]
fn the_rotation_cut_offs_are_the_optical_branches_at_zero_wave_number() {
    use continuumnize::packings::{RunningBond, RunningBondWall};
    use continuumnize::rbsm::three::limits::{all_omega2, rotation_cutoffs};
    use continuumnize::{Dispersion, Material, Packing};
    let p3 = RunningBondWall;
    let d3 = p3.discrete(&p3.default_params(), &Material::PAPER);
    let w = rotation_cutoffs(&d3);
    let d2 = RunningBond.discrete(&RunningBond.default_params(), &Material::PAPER);
    let spin = continuumnize::velocities::spin_frequency(&d2);
    assert!((w[2] - spin).abs() <= 1e-12 * spin, "{} vs {spin}", w[2]);
    for pk in [&p3 as &dyn Packing, &continuumnize::packings::MultiLeafWall] {
        let d = pk.discrete(&pk.default_params(), &Material::PAPER);
        let disp = Dispersion::new(pk, &pk.default_params(), &Material::PAPER).unwrap();
        let mut isc: Vec<f64> = all_omega2(&disp, Default::default()).unwrap().to_vec();
        isc.sort_by(f64::total_cmp);
        let mut cut: Vec<f64> = rotation_cutoffs(&d).iter().map(|w| w * w).collect();
        cut.sort_by(f64::total_cmp);
        for (a, b) in isc[3..].iter().zip(&cut) {
            assert!((a - b).abs() <= 1e-12 * b, "{a} vs {b}");
        }
    }
}

/// The active region (grown from the sources at the largest in-plane ISC group velocity, with
/// the margin and pad of 2D) changes nothing but the work: the run matches the whole-wall run
/// to round-off, for an in-plane and an out-of-plane source, on one leaf and on three.
#[test]
fn the_active_region_matches_the_whole_wall_run() {
    // The flemish-wall's pad (16 of its longest centroid step, 0.34 m) needs a larger wall
    // for the region to stay under half of it.
    for (packing, leaves, comp, [w, h]) in [
        ("running-bond-wall", "", "u3", [8.0, 6.0]),
        ("running-bond-wall", "", "u1", [8.0, 6.0]),
        ("multi-leaf-wall", "leaves = 3", "theta2", [8.0, 6.0]),
        ("flemish-wall", "", "u3", [20.0, 14.0]),
    ] {
        let text = |active: bool| {
            scene_dt(packing, comp, 1e-6, 2.0e4, leaves, "")
                .replace("[time]\n", &format!("[time]\nactive_region = {active}\n"))
                .replace("width = 1.5", &format!("width = {w}"))
                .replace("height = 1.0", &format!("height = {h}"))
                .replace("duration = 1.2e-3", "duration = 0.3e-3")
                .replace(
                    "at = [0.75, 0.5]",
                    &format!("at = [{}, {}]", w / 2.0, h / 2.0),
                )
        };
        let (pa, a) = go(&text(true));
        let (_, f) = go(&text(false));
        assert!(pa.active_region && !f.summary.active_region);
        let total = (a.summary.blocks * a.summary.steps) as u64;
        assert!(
            a.summary.updated_block_steps < total / 2,
            "{packing} {comp}: {} of {total} updated",
            a.summary.updated_block_steps
        );
        let scale = f
            .final_u
            .c
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let diff = (0..6)
            .flat_map(|c| (0..f.final_u.len()).map(move |k| (c, k)))
            .fold(0.0f64, |m, (c, k)| {
                m.max((a.final_u.c[c][k] - f.final_u.c[c][k]).abs())
            });
        eprintln!(
            "{packing} {comp}: {:.0} % of the block-steps, max |Δu| = {diff:.2e} of {scale:.2e}, v_g,max = {:.0} m/s",
            100.0 * a.summary.updated_block_steps as f64 / total as f64,
            pa.limits.max_group_velocity
        );
        assert!(
            scale > 0.0 && diff <= 1e-12 * scale,
            "{packing} {comp}: {diff:e}"
        );
        // The fastest wave is at least the in-plane long-wave p velocity along x (4.49 km/s).
        assert!(pa.limits.max_group_velocity >= 4494.0);
    }
}

/// A stone-like wall on a fixed base (the 2D stone wall's blocks and material, as a single
/// leaf), for the load tests.
fn stone(extra: &str, duration: f64) -> String {
    format!(
        r#"
[packing]
name = "running-bond-wall"
params = {{ a1 = 0.1238, a2 = 0.0619, b = 0.27 }}
[material]
rho = 2650.0
k = 2.03e10
h = 4.69e8
[domain]
width = 1.0
height = 1.5
anchor = [0.1238, 0.0619]
[boundary]
bottom = "fixed"
[time]
duration = {duration}
dt = 1.0e-5
[output]
energy_every = 10
[[output.probe]]
name = "A"
at = [0.5, 1.45]
{extra}
"#
    )
}

/// Gravity held on a wall started from its static state under gravity: the static solve meets
/// K u = F (checked against the CSR assembly of the contact Hessians) and the wall stays at
/// rest; the static state is an equilibrium of the dynamics.
#[test]
fn a_wall_under_gravity_from_its_static_state_stays_at_rest() {
    use continuumnize::rbsm::three::reference::stiffness_csr;
    let plan = plan3(&stone("[body]\nacceleration = [0, -9.81, 0]", 0.05));
    let r = run(&plan, 0.0, &mut ()).unwrap();
    let st = r.summary.static_solve.as_ref().expect("a static solve");
    assert!(st.relative_residual <= 1e-11, "{}", st.relative_residual);
    // u0 from the probe's first sample (t = 0) and the final state: no motion.
    let p = &r.probes[0];
    let (first, last) = (p.u[0], *p.u.last().unwrap());
    let scale = first.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 1e-9, "gravity deforms the wall: {scale:e}");
    let moved = (0..6).fold(0.0f64, |m, c| m.max((first[c] - last[c]).abs()));
    let vmax = p.v.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    eprintln!(
        "gravity: {} CG iterations, residual {:.2e}, |Δu| = {moved:.2e} of {scale:.2e}, max |v| = {vmax:.2e}",
        st.iterations, st.relative_residual
    );
    assert!(moved <= 1e-9 * scale, "the static state moves by {moved:e}");
    // K u = m g on every block, by the independent CSR stiffness (the final state is u0 to
    // round-off).
    let k = stiffness_csr(&plan.lattice);
    let x = r.final_u.interleaved();
    let mut ku = vec![0.0; x.len()];
    k.mul(&x, &mut ku);
    let mg = plan.lattice.mass * 9.81;
    let worst = ku.iter().enumerate().fold(0.0f64, |m, (i, v)| {
        let want = if i % 6 == 1 { -mg } else { 0.0 };
        m.max((v - want).abs())
    });
    assert!(worst <= 1e-8 * mg, "K u − m g = {worst:e} N of {mg:e}");
}

/// An out-of-plane load at the top released at t = 0 (the 3D stone wall's input): the run starts
/// from the static state, nothing does work afterwards, the modified energy is constant and
/// equals the strain energy of the static state; the top swings out of plane only.
#[test]
fn a_released_out_of_plane_load_keeps_the_static_energy() {
    let plan = plan3(&stone(
        "[[load]]\nedge = \"top\"\nforce = [0, 0, 900]\nmode = \"released\"",
        0.05,
    ));
    let on = plan.loads[0].on(0);
    let want = 900.0 / plan.loads[0].blocks.len() as f64;
    assert!(on[0] == 0.0 && on[1] == 0.0 && (on[2] - want).abs() <= 1e-15 * want);
    let r = run(&plan, 0.0, &mut ()).unwrap();
    assert!(!r.summary.active_region);
    let e0 = r.energy[0];
    assert!(e0.potential > 0.0 && e0.kinetic.abs() <= 1e-12 * e0.potential);
    let spread = r.energy.iter().fold(0.0f64, |m, e| {
        m.max((e.modified_total - e0.modified_total).abs())
    }) / e0.potential;
    assert!(r.energy.iter().all(|e| e.work == 0.0));
    eprintln!(
        "released load: U0 = {:.4e} J, modified energy within {spread:.2e}",
        e0.potential
    );
    assert!(spread <= 1e-12, "{spread:e}");
    // The top of the wall swings out of its plane and back; u1, u2, θ3 stay zero.
    let p = &r.probes[0];
    assert!(
        p.u.iter()
            .all(|u| u[0] == 0.0 && u[1] == 0.0 && u[5] == 0.0)
    );
    let u3: Vec<f64> = p.u.iter().map(|u| u[2]).collect();
    assert!(
        u3[0] > 0.0 && u3.iter().any(|&v| v < 0.0),
        "the top swings back"
    );
}

/// A load held from rest does work W = F·(u − u0): Ẽ − W is constant.
#[test]
fn a_held_load_from_rest_does_the_work_of_its_displacement() {
    let plan = plan3(&stone(
        "[[load]]\nedge = \"top\"\nforce = [300, 0, 600]\nmode = \"held\"\nstatic = false",
        0.02,
    ));
    let r = run(&plan, 0.0, &mut ()).unwrap();
    assert!(r.summary.static_solve.is_none());
    let scale = r.energy.iter().map(|e| e.work.abs()).fold(0.0, f64::max);
    assert!(scale > 0.0);
    // Ẽ_0 = −(Δt²/8) a·M a is not zero when the load acts from rest: Ẽ − W keeps that value.
    let d0 = r.energy[0].modified_total - r.energy[0].work;
    let worst = r
        .energy
        .iter()
        .fold(0.0f64, |m, e| m.max((e.modified_total - e.work - d0).abs()))
        / scale;
    eprintln!("held load: Ẽ − W constant to {worst:.2e} of W");
    assert!(worst <= 1e-12, "Ẽ − W off by {worst:e}");
    // The summary's drift is that balance, not (Ẽ_end − Ẽ_0) / |Ẽ_0| (1e5 from rest).
    let s = &r.summary;
    assert!(s.held_load_work.is_some_and(|w| w > 0.0), "{s:?}");
    assert!(s.modified_energy_drift.abs() <= 1e-12, "{s:?}");
    assert!(s.text().contains("net of the"), "{}", s.text());
}

/// The 3D stone wall (scenes/stone-wall-3d.toml, 165 blocks on a fixed base) released from an
/// out-of-plane top load rocks in its fundamental bending mode: the period measured at point A
/// is the lattice's lowest out-of-plane eigenfrequency (dense stiffness from the force code);
/// against the beam estimates of the effective continuum for a cantilever of height L and
/// thickness t = 2b — Euler–Bernoulli with E = 2 a2 k, and Dunkerley's combination of it with
/// the shear beam of G = 2 a2 h (1/ω² = 1/ω_b² + 1/ω_s²).
#[test]
fn the_stone_wall_rocks_out_of_plane_at_its_lowest_eigenfrequency() {
    use continuumnize::nalgebra::{DMatrix, SymmetricEigen};
    use continuumnize::rbsm::three::reference::dense_stiffness;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("scenes/stone-wall-3d.toml"))
        .unwrap()
        .replace("duration = 3.0", "duration = 0.6")
        .replace("zeta = [0.0, 0.01, 0.05, 0.1]", "zeta = 0.0");
    let plan = plan3(&text);
    let lat = &plan.lattice;
    assert_eq!(lat.len(), 165);
    // The lattice's modes: out-of-plane ones have their energy in u3, θ1, θ2.
    let k = dense_stiffness(lat);
    let m = lat.dof_masses();
    let n = m.len();
    let a = DMatrix::from_fn(n, n, |i, j| k[(i, j)] / (m[i] * m[j]).sqrt());
    let eig = SymmetricEigen::new(a);
    let mut out_of_plane: Vec<f64> = (0..n)
        .filter(|&c| {
            let v = eig.eigenvectors.column(c);
            let oop: f64 = (0..n)
                .filter(|i| (2..5).contains(&(i % 6)))
                .map(|i| v[i] * v[i])
                .sum();
            oop > 0.5
        })
        .map(|c| eig.eigenvalues[c].max(0.0).sqrt())
        .collect();
    out_of_plane.sort_by(f64::total_cmp);
    let w1 = out_of_plane[0];
    // The ζ sweep's modal prediction (inverse iteration on the static solver) is that mode, and
    // its modal damping is Σ ω_i J_ii φ_θi² / (ω₁ φᵀMφ) of the dense eigenvector.
    let mode = continuumnize::rbsm::three::modal::fundamental_mode(&plan).expect("a fixed base");
    assert!(
        (mode.omega / w1 - 1.0).abs() < 1e-9,
        "{} vs {w1}",
        mode.omega
    );
    let lowest = (0..n)
        .min_by(|&x, &y| eig.eigenvalues[x].total_cmp(&eig.eigenvalues[y]))
        .unwrap();
    let v = eig.eigenvectors.column(lowest);
    // φ = M^{-1/2} v, so J φ_θ² = v_θ² and φᵀMφ = |v|² = 1.
    let damped: f64 = (0..n)
        .filter(|i| i % 6 >= 3)
        .map(|i| plan.omega_rotation[i % 6 - 3] * v[i] * v[i])
        .sum();
    let want = damped / w1;
    assert!(
        (mode.damping_per_zeta / want - 1.0).abs() < 1e-6,
        "{} vs {want}",
        mode.damping_per_zeta
    );
    // Measured: the mean period between the first and the last upward zero crossing of u3 at A.
    let r = run(&plan, 0.0, &mut ()).unwrap();
    let p = &r.probes[0];
    let up: Vec<f64> = (1..p.t.len())
        .filter(|&i| p.u[i - 1][2] < 0.0 && p.u[i][2] >= 0.0)
        .map(|i| {
            let (a, b) = (p.u[i - 1][2], p.u[i][2]);
            p.t[i - 1] + (p.t[i] - p.t[i - 1]) * (-a / (b - a))
        })
        .collect();
    assert!(up.len() >= 3, "{} crossings", up.len());
    let period = (up[up.len() - 1] - up[0]) / (up.len() - 1) as f64;
    let w_measured = std::f64::consts::TAU / period;
    // The beam estimates.
    let (a2, k, h, rho): (f64, f64, f64, f64) = (0.0619, 2.03e10, 4.69e8, 2650.0);
    let (t, l) = (2.0 * 0.27, 22.0 * 2.0 * a2);
    let (e, g) = (2.0 * a2 * k, 2.0 * a2 * h);
    let w_eb = 1.875_104_f64.powi(2) * (e * t * t / (12.0 * rho * l.powi(4))).sqrt();
    let w_shear = std::f64::consts::FRAC_PI_2 * (g / rho).sqrt() / l;
    let w_dunkerley = 1.0 / (1.0 / (w_eb * w_eb) + 1.0 / (w_shear * w_shear)).sqrt();
    let hz = |w: f64| w / std::f64::consts::TAU;
    eprintln!(
        "stone wall 3D: lattice f1 = {:.3} Hz, measured at A {:.3} Hz ({:+.2} %), Euler–Bernoulli {:.3} Hz ({:+.1} %), shear beam {:.3} Hz, Dunkerley {:.3} Hz ({:+.1} %)",
        hz(w1),
        hz(w_measured),
        100.0 * (w_measured / w1 - 1.0),
        hz(w_eb),
        100.0 * (w_eb / w1 - 1.0),
        hz(w_shear),
        hz(w_dunkerley),
        100.0 * (w_dunkerley / w1 - 1.0)
    );
    assert!(
        (w_measured / w1 - 1.0).abs() < 0.01,
        "measured {w_measured} vs {w1}"
    );
    // Shear across the bed joints (G/E = h/k = 0.023) dominates: the beam with shear is within
    // 10 % of the lattice, the Euler–Bernoulli beam far above it.
    assert!(
        (w_dunkerley / w1 - 1.0).abs() < 0.1,
        "{w_dunkerley} vs {w1}"
    );
    assert!(w_eb > 1.2 * w1, "{w_eb} vs {w1}");
}

/// A 3D packing with several blocks per cell (`flemish-wall`) is planned and run by the 3D
/// simulator: the source on the face block, the modified energy the sources' work.
#[test]
fn a_3d_cell_runs_in_the_six_dof_simulator() {
    // The flemish-wall, hit out of its plane on the face brick nearest the centre.
    let (plan, r) = go(&scene(
        "flemish-wall",
        "u3",
        "",
        "[boundary]\nbottom = \"fixed\"",
    ));
    let lat = &plan.lattice;
    assert_eq!((lat.kinds.len(), lat.leaves), (3, 1));
    assert!(plan.dt < plan.limits.dt_limit);
    // The source is the face block: the largest z at its position in the wall plane.
    let src = plan.sources[0].blocks[0];
    let z_max = lat.z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(lat.z[src], z_max);
    let s = &r.summary;
    eprintln!(
        "flemish-wall: {} blocks, modified energy drift {:.1e}, work {:.4e} J, ω_max {:.4e} rad/s",
        s.blocks, s.modified_energy_drift, s.work, s.omega_max
    );
    assert!(
        s.modified_energy_drift.abs() <= 1e-12,
        "{}",
        s.modified_energy_drift
    );
    // Ẽ_n − Ẽ_0 is the sources' work at every recorded step.
    let scale = r.energy.iter().map(|e| e.work.abs()).fold(0.0, f64::max);
    assert!(scale > 0.0);
    let worst = r.energy.iter().fold(0.0f64, |m, e| {
        m.max((e.modified_total - e.work).abs() / scale)
    });
    eprintln!("Ẽ − W: {worst:.1e} of the work");
    assert!(worst <= 1e-10, "Ẽ − W = {worst:e} of the work");
    let p = &r.probes[0];
    assert!(
        p.u.iter().any(|u| u[2].abs() > 1e-9),
        "the wave reached the probe"
    );
}

/// What a 3D cell does not run yet comes out all at once, each problem at its field.
#[test]
fn a_3d_cell_refuses_what_it_does_not_run_yet_with_its_field() {
    let text = scene(
        "flemish-wall",
        "u3",
        "leaves = 2",
        "[boundary]\nfront = \"fixed\"",
    );
    let e = match check::from_str_any(
        &text,
        Path::new("t.toml"),
        &packings::resolve_for_scene,
        None,
    ) {
        Ok(_) => panic!("planned"),
        Err(e) => e,
    };
    let fields: Vec<&str> = e.problems.iter().map(|p| p.field.as_str()).collect();
    for f in ["domain.leaves", "boundary.front"] {
        assert!(fields.contains(&f), "{f} missing: {e}");
    }
    assert!(e.to_string().contains("one leaf"), "{e}");
}

/// Gravity on a flemish-wall with a fixed base, from its static state: each block carries its
/// own kind's weight, K u = m_b g by the independent CSR stiffness, and the wall stays at rest.
#[test]
fn a_3d_cell_under_gravity_from_its_static_state_stays_at_rest() {
    use continuumnize::rbsm::three::reference::stiffness_csr;
    let text = r#"
[packing]
name = "flemish-wall"
[domain]
width = 1.35
height = 0.9
[boundary]
bottom = "fixed"
[body]
acceleration = [0, -9.81, 0]
[time]
duration = 5e-3
dt = 1.0e-5
[output]
energy_every = 10
[[output.probe]]
name = "top"
at = [0.675, 0.85]
"#;
    let plan = plan3(text);
    let r = run(&plan, 0.0, &mut ()).unwrap();
    let st = r.summary.static_solve.as_ref().expect("a static solve");
    assert!(st.relative_residual <= 1e-11, "{}", st.relative_residual);
    let p = &r.probes[0];
    let (first, last) = (p.u[0], *p.u.last().unwrap());
    let scale = first.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 1e-12, "gravity deforms the wall: {scale:e}");
    let moved = (0..6).fold(0.0f64, |m, c| m.max((first[c] - last[c]).abs()));
    eprintln!(
        "flemish-wall under gravity: {} CG iterations, residual {:.2e}, |Δu| = {moved:.2e} of {scale:.2e}",
        st.iterations, st.relative_residual
    );
    assert!(moved <= 1e-9 * scale, "the static state moves by {moved:e}");
    let lat = &plan.lattice;
    let k = stiffness_csr(lat);
    let x = r.final_u.interleaved();
    let mut ku = vec![0.0; x.len()];
    k.mul(&x, &mut ku);
    let m = lat.dof_masses();
    let top = m.iter().fold(0.0f64, |a, v| a.max(*v)) * 9.81;
    let worst = ku.iter().enumerate().fold(0.0f64, |w, (i, v)| {
        let want = if i % 6 == 1 { -m[i] * 9.81 } else { 0.0 };
        w.max((v - want).abs())
    });
    eprintln!(
        "K u − m g: {:.1e} of the heaviest block's weight",
        worst / top
    );
    assert!(worst <= 1e-8 * top, "K u − m g = {worst:e} N of {top:e}");
}

/// The rotation cut-offs of a one-block packing from the cell's optical modes at ξ = 0 are the
/// one-block formula ω_i² = 4 Σ K̄_ii / J_ii (both walls have Σ K̄ diagonal).
#[test]
fn the_cell_rotation_cut_offs_of_one_block_are_the_one_block_ones() {
    use continuumnize::bond::Cell;
    use continuumnize::packings::{MultiLeafWall, RunningBondWall};
    use continuumnize::rbsm::three::limits::{rotation_cutoffs, rotation_cutoffs_cell};
    use continuumnize::{Material, Packing};
    for p in [&RunningBondWall as &dyn Packing, &MultiLeafWall] {
        let d = p.discrete(&p.default_params(), &Material::PAPER);
        let (one, cell) = (
            rotation_cutoffs(&d),
            rotation_cutoffs_cell(&Cell::from_discrete(&d)).unwrap(),
        );
        for i in 0..3 {
            assert!(
                (one[i] - cell[i]).abs() <= 1e-10 * one[i],
                "{i}: {one:?} vs {cell:?}"
            );
        }
    }
}

/// Rotational dampers on a flemish-wall (each kind with C̄_ii = 2ζ J_ii ω_i): the energy
/// balance Ẽ + dissipated − work stays constant and the dampers take energy out.
#[test]
fn dampers_on_a_3d_cell_close_the_energy_balance() {
    let text = scene_dt(
        "flemish-wall",
        "u3",
        1e-6,
        2.0e4,
        "",
        "[boundary]\nbottom = \"fixed\"\n[damping]\nzeta = [0.0, 0.2]",
    );
    let plan = plan3(&text);
    assert!(plan.damped && plan.zetas == [0.0, 0.2]);
    let lat = &plan.lattice;
    // ω_i of the cell, and the dampers in proportion to each kind's J_ii.
    assert!(
        plan.omega_rotation
            .iter()
            .all(|w| *w > 0.0 && *w <= plan.limits.omega_max)
    );
    let c = plan.dampers(0.2);
    let coef = continuumnize::rbsm::three::kernel::StepCoef3::damped(lat, plan.dt, c);
    for (k, kc) in lat.kinds.iter().zip(&coef.kinds) {
        for i in 0..3 {
            let want = 2.0 * 0.2 * k.inertia[i] * plan.omega_rotation[i];
            assert!((kc.damping[i] - want).abs() <= 1e-12 * want);
        }
    }
    let free = run(&plan, 0.0, &mut ()).unwrap();
    let damped = run(&plan, 0.2, &mut ()).unwrap();
    let scale = damped
        .energy
        .iter()
        .map(|e| e.work.abs())
        .fold(0.0, f64::max);
    let worst = damped.energy.iter().fold(0.0f64, |m, e| {
        m.max((e.modified_total + e.dissipated - e.work).abs() / scale)
    });
    let (ef, ed) = (free.energy.last().unwrap(), damped.energy.last().unwrap());
    eprintln!(
        "flemish-wall ζ = 0.2: ω_i = {:?} rad/s, |Ẽ + D − W| = {worst:.1e} of W, dissipated {:.3e} J, T + U {:.4e} J (ζ = 0: {:.4e} J)",
        plan.omega_rotation, ed.dissipated, ed.total, ef.total
    );
    assert!(worst <= 1e-12, "{worst:e}");
    assert!(ed.dissipated > 0.0 && ed.total < ef.total);
}

/// A cell's snapshots get the predicted flexural fronts too (the lowest f band of the cell's
/// 3D ISC): one per out-of-plane source, a closed contour in every direction, symmetric under
/// ξ → −ξ (ω(ξ) = ω(−ξ), so v(θ + π) = −v(θ)), the front at ω/2 slower than the one at ω by
/// less than √2 (the group velocity grows like √ω for pure bending, more slowly once shear
/// shows, as it does in this thick wall at 2e4 rad/s).
#[test]
fn a_3d_cell_snapshot_draws_the_predicted_flexural_fronts() {
    let text = scene_dt(
        "flemish-wall",
        "u3",
        1.0e-5,
        2.0e4,
        "",
        "[[output.snapshot]]\ntime = 6.0e-4\nfield = \"u3\"",
    );
    let plan = plan3(&text);
    assert!(plan.snapshots.iter().all(|s| s.fronts));
    assert_eq!(plan.fronts.len(), 1);
    let f = &plan.fronts[0];
    for v in [&f.at_omega, &f.at_half] {
        assert_eq!(v.len(), 360, "every direction reaches ω");
        for k in 0..180 {
            let (a, b) = (v[k], v[k + 180]);
            let size = a[0].hypot(a[1]);
            assert!(size > 0.0);
            assert!(
                (a[0] + b[0]).abs() <= 1e-6 * size && (a[1] + b[1]).abs() <= 1e-6 * size,
                "v(θ + π) = −v(θ) at k = {k}: {a:?}, {b:?}"
            );
        }
    }
    let speed = |v: &[f64; 2]| v[0].hypot(v[1]);
    let ratio = speed(&f.at_omega[0]) / speed(&f.at_half[0]);
    assert!(
        ratio > 1.05 && ratio < std::f64::consts::SQRT_2,
        "front at ω over front at ω/2 along x: {ratio}"
    );
}

/// A flemish-wall cell on a fixed base, loaded on its top edge out of its plane.
fn cell_under_edge_load(load: &str, duration: f64) -> String {
    format!(
        r#"
[packing]
name = "flemish-wall"
[domain]
width = 1.35
height = 0.9
[boundary]
bottom = "fixed"
[time]
duration = {duration}
dt = 1.0e-5
[output]
energy_every = 10
[[output.probe]]
name = "top"
at = [0.675, 0.85]
[[load]]
edge = "top"
{load}
"#
    )
}

/// An edge load held on a 3D cell from its static state: the static solve meets K u = F (the
/// independent CSR assembly of the contact Hessians, F on every top-edge block) and the wall
/// stays at rest under it.
#[test]
fn a_3d_cell_held_under_an_edge_load_from_its_static_state_stays_at_rest() {
    use continuumnize::rbsm::three::reference::stiffness_csr;
    let plan = plan3(&cell_under_edge_load(
        "force = [200, -300, 900]\nmode = \"held\"",
        3e-3,
    ));
    let load = &plan.loads[0];
    let n = load.blocks.len() as f64;
    assert!(n >= 3.0, "the top edge holds {n} blocks");
    let want = [200.0 / n, -300.0 / n, 900.0 / n];
    assert!(
        (0..3).all(|c| (load.on(0)[c] - want[c]).abs() <= 1e-15 * want[c].abs()),
        "{:?}",
        load.on(0)
    );
    let r = run(&plan, 0.0, &mut ()).unwrap();
    let st = r.summary.static_solve.as_ref().expect("a static solve");
    assert!(st.relative_residual <= 1e-11, "{}", st.relative_residual);
    let p = &r.probes[0];
    let (first, last) = (p.u[0], *p.u.last().unwrap());
    let scale = first.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 1e-12, "the load deforms the wall: {scale:e}");
    let moved = (0..6).fold(0.0f64, |m, c| m.max((first[c] - last[c]).abs()));
    assert!(moved <= 1e-9 * scale, "the static state moves by {moved:e}");
    let k = stiffness_csr(&plan.lattice);
    let x = r.final_u.interleaved();
    let mut ku = vec![0.0; x.len()];
    k.mul(&x, &mut ku);
    let worst = load_residual(&ku, load);
    eprintln!(
        "held edge load on flemish-wall: {} CG iterations, K u − F = {:.1e} of {:.1e} N",
        st.iterations,
        worst,
        load.on(0)[2]
    );
    assert!(worst <= 1e-8 * load.on(0)[2], "K u − F = {worst:e} N");
}

/// The largest |K u − F| (N) over the DOFs, F the forces `load` puts on its blocks.
fn load_residual(ku: &[f64], load: &continuumnize::rbsm::three::check::PlannedLoad3) -> f64 {
    let mut want = vec![0.0; ku.len()];
    for (k, &b) in load.blocks.iter().enumerate() {
        for (c, f) in load.on(k).into_iter().enumerate() {
            want[6 * b + c] = f;
        }
    }
    ku.iter()
        .zip(&want)
        .fold(0.0f64, |w, (a, b)| w.max((a - b).abs()))
}

/// Released from an out-of-plane edge load, a 3D cell swings out of its plane and back with its
/// modified energy kept (no work after the release), and in-plane motion stays at rounding (the
/// wall is symmetric about its mid-plane).
#[test]
fn a_3d_cell_released_from_an_edge_load_keeps_the_static_energy() {
    let plan = plan3(&cell_under_edge_load(
        "force = [0, 0, 900]\nmode = \"released\"",
        0.02,
    ));
    let r = run(&plan, 0.0, &mut ()).unwrap();
    let e0 = r.energy[0];
    assert!(e0.potential > 0.0 && e0.kinetic.abs() <= 1e-12 * e0.potential);
    assert!(r.energy.iter().all(|e| e.work == 0.0));
    let spread = r.energy.iter().fold(0.0f64, |m, e| {
        m.max((e.modified_total - e0.modified_total).abs())
    }) / e0.potential;
    eprintln!(
        "released edge load on flemish-wall: U0 = {:.4e} J, modified energy within {spread:.2e}",
        e0.potential
    );
    assert!(spread <= 1e-12, "{spread:e}");
    let p = &r.probes[0];
    let u3: Vec<f64> = p.u.iter().map(|u| u[2]).collect();
    let top = u3.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(
        u3[0] > 0.0 && u3.iter().any(|&v| v < 0.0),
        "the top swings back"
    );
    let in_plane = p.u.iter().fold(0.0f64, |m, u| {
        m.max(u[0].abs()).max(u[1].abs()).max(u[5].abs())
    });
    assert!(
        in_plane <= 1e-9 * top,
        "in-plane motion {in_plane:e} of {top:e}"
    );
}

/// A uniform pressure on the wall's front face: the blocks showing on it (on the flemish-wall
/// the headers and front stretchers, not the back stretchers) each carry their share of the
/// face's area, summing to the total; held from the static state, K u = F by the CSR
/// stiffness and the wall stays at rest; the same pressure on the back face loads the back
/// stretchers instead of the front ones.
#[test]
fn a_pressure_on_the_front_face_loads_its_blocks_by_area() {
    use continuumnize::rbsm::three::reference::stiffness_csr;
    let plan = plan3(
        &cell_under_edge_load("force = [0, 0, -1200]\nmode = \"held\"", 2e-3)
            .replace("edge = \"top\"", "face = \"front\""),
    );
    let load = &plan.loads[0];
    let lat = &plan.lattice;
    let kind = |b: usize| usize::from(lat.row_of_block(b).kind);
    let total: f64 = (0..load.blocks.len()).map(|k| load.on(k)[2]).sum();
    assert!((total + 1200.0).abs() <= 1e-9 * 1200.0, "Σ F = {total}");
    // flemish-wall's kinds: front, back, header; a header face is half a stretcher's.
    assert!(
        load.blocks.iter().all(|&b| kind(b) != 1),
        "no back stretcher"
    );
    let share_of = |k: usize| {
        load.blocks
            .iter()
            .position(|&b| kind(b) == k)
            .map(|i| load.shares[i])
            .expect("the kind is on the face")
    };
    let ratio = share_of(2) / share_of(0);
    assert!(
        (ratio - 0.5).abs() < 1e-12,
        "header over stretcher share {ratio}"
    );
    let r = run(&plan, 0.0, &mut ()).unwrap();
    let st = r.summary.static_solve.as_ref().expect("a static solve");
    assert!(st.relative_residual <= 1e-11, "{}", st.relative_residual);
    let x = r.final_u.interleaved();
    let mut ku = vec![0.0; x.len()];
    stiffness_csr(lat).mul(&x, &mut ku);
    let worst = load_residual(&ku, load);
    let biggest = (0..load.blocks.len()).fold(0.0f64, |m, k| m.max(load.on(k)[2].abs()));
    eprintln!("front-face pressure: K u − F = {worst:.1e} of {biggest:.1e} N");
    assert!(worst <= 1e-8 * biggest, "K u − F = {worst:e} N");
    let p = &r.probes[0];
    let (first, last) = (p.u[0], *p.u.last().unwrap());
    let scale = first.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let moved = (0..6).fold(0.0f64, |m, c| m.max((first[c] - last[c]).abs()));
    assert!(
        scale > 0.0 && moved <= 1e-9 * scale,
        "moves by {moved:e} of {scale:e}"
    );
    let back = plan3(
        &cell_under_edge_load("force = [0, 0, 1200]\nmode = \"held\"", 2e-5)
            .replace("edge = \"top\"", "face = \"back\""),
    );
    assert!(
        back.loads[0].blocks.iter().all(|&b| kind(b) != 0),
        "no front stretcher"
    );
}

/// A load names one edge or one face: neither, both, an edge as a face, or a face on a 2D wall
/// is refused at its field, all at once.
#[test]
fn a_load_without_one_edge_or_face_is_refused_at_its_field() {
    let text = cell_under_edge_load("force = [0, 0, 10]\nface = \"front\"", 1e-4)
        + "[[load]]\nforce = [0, 0, 10]\n[[load]]\nface = \"left\"\nforce = [1, 0, 0]\n";
    let e = match check::from_str_any(
        &text,
        Path::new("t.toml"),
        &packings::resolve_for_scene,
        None,
    ) {
        Ok(_) => panic!("planned"),
        Err(e) => e,
    };
    let fields: Vec<&str> = e.problems.iter().map(|p| p.field.as_str()).collect();
    for f in ["load[0]", "load[1]", "load[2].face"] {
        assert!(fields.contains(&f), "{f} missing: {e}");
    }
    let two_d = r#"
[packing]
name = "running-bond"
[domain]
width = 1.0
height = 1.0
[boundary]
bottom = "fixed"
[time]
duration = 1e-4
dt = 1e-6
[[load]]
face = "front"
force = [0, 10]
"#;
    let e = match check::from_str_any(
        two_d,
        Path::new("t.toml"),
        &packings::resolve_for_scene,
        None,
    ) {
        Ok(_) => panic!("planned"),
        Err(e) => e,
    };
    assert!(
        e.problems
            .iter()
            .any(|p| p.field == "load[0].face" && p.message.contains("3D")),
        "{e}"
    );
}
