//! The stone-wall damping study (paper section 4) on the small wall `scenes/stone-wall-small.toml`
//! (42 blocks, 1 s, Δt = 1e-5 s, ζ = 0, 0.01, 0.05, 0.1; about a second in all):
//!
//! - ζ = 0 conserves energy: T + U to 1e-5 relative over the run (at this Δt it stays within
//!   ~2e-6: velocity Verlet's T + U fluctuates by O((ωΔt)²) about the modified energy), and the
//!   modified energy, which Verlet conserves exactly, to 1e-12;
//! - with ζ > 0, T + U decreases monotonically (no rise between any two energy samples) and is
//!   lower for larger ζ at every quarter of the run;
//! - the damping ratio of the fundamental translational mode estimated from u1 at A increases
//!   with ζ, is ~0 at ζ = 0, and matches the lattice's first-order modal damping
//!   ζ₁ = φᵀC̄φ / (2ω₁ φᵀMφ) (10 % + 1e-4);
//! - the static solve reaches a relative residual ≤ 1e-10, and the static deflection of the top
//!   matches a shear + bending cantilever estimate with the equivalent continuum's moduli (20 %);
//! - the CLI writes the sweep's files.

use continuumnize::packings;
use continuumnize::rbsm::run::{RunOptions, RunResult, run_plan};
use continuumnize::rbsm::{Plan, check};
use continuumnize::report::studies::zeta_sweep::{self as sweep, Mode, ZetaRow};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/stone-wall-small.toml")
}

struct Sweep {
    plan: Plan,
    results: Vec<RunResult>,
    mode: Option<Mode>,
    rows: Vec<ZetaRow>,
}

/// The small wall run once for every ζ of the scene, through the library.
fn sweep() -> &'static Sweep {
    static S: OnceLock<Sweep> = OnceLock::new();
    S.get_or_init(|| {
        let plan = check::load(&scene(), &packings::resolve_for_scene, None)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(plan.zetas, [0.0, 0.01, 0.05, 0.1]);
        let results: Vec<RunResult> = plan
            .zetas
            .iter()
            .map(|&zeta| {
                run_plan(
                    &plan,
                    RunOptions {
                        zeta,
                        ..RunOptions::default()
                    },
                )
                .unwrap()
            })
            .collect();
        let mode = sweep::fundamental_mode(&plan);
        let skip = sweep::SKIP_FRACTION * plan.steps as f64 * plan.dt;
        let rows = plan
            .zetas
            .iter()
            .zip(&results)
            .map(|(&z, r)| sweep::analyse(z, &sweep::SweepRun::from(r), skip, mode.as_ref()))
            .collect();
        Sweep {
            plan,
            results,
            mode,
            rows,
        }
    })
}

#[test]
fn undamped_wall_conserves_energy() {
    let s = sweep();
    let r = &s.rows[0];
    assert_eq!(r.zeta, 0.0);
    println!(
        "ζ = 0: T + U change {:.2e}, spread {:.2e}; modified change {:.2e}, spread {:.2e}",
        r.total_change,
        r.total_spread.unwrap(),
        r.modified_change.unwrap(),
        r.modified_spread.unwrap()
    );
    assert!(r.samples > 1000);
    assert!(r.total_change.abs() <= 1e-5, "{r:?}");
    assert!(r.total_spread.unwrap() <= 1e-5, "{r:?}");
    assert!(r.modified_spread.unwrap() <= 1e-12, "{r:?}");
    assert!(
        s.results[0]
            .energy
            .iter()
            .all(|e| e.dissipated == 0.0 && e.work == 0.0)
    );
}

#[test]
fn damped_energy_decreases_monotonically_and_faster_for_larger_zeta() {
    let s = sweep();
    for r in &s.rows[1..] {
        println!(
            "ζ = {}: E(end)/E(0) = {:.4}, rises {:?}, largest rise {:.2e} E0, balance {:.2e}",
            r.zeta,
            r.e_end / r.e0,
            r.total_rises,
            r.largest_total_rise.unwrap(),
            r.balance_spread.unwrap()
        );
        assert_eq!(r.total_rises, Some(0), "T + U rose at ζ = {}", r.zeta);
        assert_eq!(
            r.modified_rises,
            Some(0),
            "modified energy rose at ζ = {}",
            r.zeta
        );
        assert!(r.balance_spread.unwrap() <= 1e-12, "{r:?}");
    }
    // Lower for larger ζ at a quarter, half, three quarters and the end of the run.
    let n = s.results[0].energy.len();
    for k in [n / 4, n / 2, 3 * n / 4, n - 1] {
        let e: Vec<f64> = s.results.iter().map(|r| r.energy[k].total).collect();
        assert!(
            e.windows(2).all(|w| w[1] < w[0]),
            "t = {}: {e:?}",
            s.results[0].energy[k].t
        );
    }
    // And clearly so: at least 10 % lost at ζ = 0.01 and half at ζ = 0.1 within 1 s.
    assert!(s.rows[1].e_end < 0.9 * s.rows[1].e0);
    assert!(s.rows[3].e_end < 0.5 * s.rows[3].e0);
}

#[test]
fn translational_damping_ratio_increases_with_zeta_and_matches_the_modal_prediction() {
    let s = sweep();
    let mode = s.mode.expect("a fixed base: the lowest mode exists");
    println!(
        "lowest mode: f₁ = {:.4} Hz, ζ₁ = {:.5} ζ ({} inverse iterations)",
        mode.frequency_hz, mode.damping_per_zeta, mode.iterations
    );
    let est: Vec<_> = s
        .rows
        .iter()
        .map(|r| {
            r.estimate
                .unwrap_or_else(|| panic!("ζ = {}: {:?}", r.zeta, r.estimate_error))
        })
        .collect();
    for (r, e) in s.rows.iter().zip(&est) {
        println!(
            "ζ = {}: f₁ = {:.4} Hz, ζ_eq = {:.6} ({} peaks), modal {:.6}, raw {:.6}, energy {:.6}",
            r.zeta,
            e.frequency_hz,
            e.damping_ratio,
            e.peaks,
            r.modal_damping_ratio.unwrap(),
            r.raw_estimate.unwrap().damping_ratio,
            r.energy_damping_ratio.unwrap()
        );
        assert!(e.peaks >= 10, "{e:?}");
        assert!(
            (e.frequency_hz - mode.frequency_hz).abs() <= 1e-3 * mode.frequency_hz,
            "{e:?} vs {mode:?}"
        );
        let modal = r.modal_damping_ratio.unwrap();
        assert!(
            (e.damping_ratio - modal).abs() <= 0.1 * modal + 1e-4,
            "ζ = {}: estimated {} vs modal {modal}",
            r.zeta,
            e.damping_ratio
        );
    }
    assert!(est[0].damping_ratio.abs() < 1e-4, "{:?}", est[0]);
    assert!(
        est.windows(2)
            .all(|w| w[1].damping_ratio > w[0].damping_ratio),
        "{est:?}"
    );
}

#[test]
fn static_state_residual_and_deflection_against_a_cantilever_estimate() {
    let s = sweep();
    let p = &s.plan;
    let st = s.results[0].summary.static_solve.as_ref().unwrap();
    println!(
        "static solve: {} iterations, residual {:e}",
        st.iterations, st.relative_residual
    );
    assert!(st.relative_residual <= 1e-10);
    // Hand estimate: the wall as a cantilever with shear and bending flexibility,
    //   δ = F H / (κ G A) + F H³ / (3 E I),  A = 2b W, I = 2b W³ / 12, κ = 5/6,
    // with the equivalent continuum's moduli (`continuumnize tensors`): bending from
    // E = c_2222 = 2 a2 k (vertical normal stiffness; no c_1122 coupling in the running bond),
    // shear from c_2121 = 2 a2 h (horizontal displacement varying with height) with the block
    // rotation condensed out, G = c_2121 − q_123² / d_33 (q_123 = −2 a2 h,
    // d_33 = 2 a2 h + a1² k / (2 a2) + 2 a1 h) = ρ c_s(90°)²; H the height of the loaded top
    // course's centroid, W the mean course width (courses are alternately a half block short).
    let par = |n: &str| p.params.get(n).unwrap();
    let (a1, a2, b) = (par("a1"), par("a2"), par("b"));
    let (k, h, rho) = (p.material.k, p.material.h, p.material.rho);
    let c2121 = 2.0 * a2 * h;
    let q123 = -2.0 * a2 * h;
    let d33 = 2.0 * a2 * h + a1 * a1 * k / (2.0 * a2) + 2.0 * a1 * h;
    let g = c2121 - q123 * q123 / d33;
    let e = 2.0 * a2 * k;
    let s90 = p.long_wave(0.5 * std::f64::consts::PI).1;
    assert!(
        (g - rho * s90 * s90).abs() <= 1e-9 * g,
        "G {g} vs ρ c_s² {}",
        rho * s90 * s90
    );
    let lat = &p.lattice;
    let load = &p.loads[0];
    let f: f64 = load.per_block[0] * load.blocks.len() as f64;
    let top_y = lat.y[load.blocks[0]];
    let w = lat
        .rows
        .iter()
        .map(|r| r.len as f64 * 2.0 * a1)
        .sum::<f64>()
        / lat.rows.len() as f64;
    let (area, inertia) = (2.0 * b * w, 2.0 * b * w.powi(3) / 12.0);
    let shear = f * top_y / (5.0 / 6.0 * g * area);
    let bending = f * top_y.powi(3) / (3.0 * e * inertia);
    let estimate = shear + bending;
    let a = sweep::point_a(&s.results[0]).unwrap();
    assert_eq!(a.name, "A");
    assert!((a.at[1] - top_y).abs() < 1e-9, "A is on the top course");
    let measured = a.u[0][0];
    let err = (measured - estimate) / estimate;
    println!(
        "top deflection: simulated {measured:.4e} m, estimate {estimate:.4e} m (shear {shear:.3e}, bending {bending:.3e}; F = {f} N, H = {top_y:.4} m, W = {w:.4} m, G = {g:.4e} Pa, E = {e:.4e} Pa): {:+.1} %",
        100.0 * err
    );
    assert!((f - 9000.0).abs() < 1e-9);
    assert!(err.abs() <= 0.2, "{measured} vs {estimate}");
    // The static state is the wall leaning with its load: the top moves most.
    assert!(measured > 0.0);
}

#[test]
fn cli_writes_the_sweep_files() {
    let dir = std::env::temp_dir().join(format!("continuumnize-stone-wall-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = Command::new(env!("CARGO_BIN_EXE_continuumnize"))
        .arg("simulate")
        .arg(scene())
        .arg("--out")
        .arg(&dir)
        .arg("--quiet")
        .args(["--zeta", "0,0.05"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for f in [
        "energy-vs-zeta.png",
        "energy-vs-zeta.csv",
        "acceleration-A.png",
        "acceleration-A-zeta-0.png",
        "acceleration-A-zeta-0.05.png",
        "acceleration-A.csv",
        "damping.csv",
        "damping.md",
        "zeta-0/energy.csv",
        "zeta-0/probe-A.csv",
        "zeta-0.05/summary.json",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing; stdout:\n{stdout}");
    }
    let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
    let energy = read("energy-vs-zeta.csv");
    assert!(
        energy.starts_with("t,total_zeta-0,total_zeta-0.05\n"),
        "{energy:.200}"
    );
    assert_eq!(energy.lines().count(), 1 + sweep().results[0].energy.len());
    assert!(read("acceleration-A.csv").starts_with("t,a1_zeta-0,a1_zeta-0.05\n"));
    let damping = read("damping.csv");
    assert_eq!(damping.lines().count(), 3, "{damping}");
    assert!(
        damping
            .lines()
            .next()
            .unwrap()
            .starts_with("zeta,frequency_hz,")
    );
    let md = read("damping.md");
    assert!(
        md.contains("| 0.05 |") && md.contains("Energy conservation at ζ = 0"),
        "{md}"
    );
    // The same numbers as the library run.
    let cell = |line: usize, col: &str| -> f64 {
        let header: Vec<&str> = damping.lines().next().unwrap().split(',').collect();
        let i = header.iter().position(|h| *h == col).unwrap();
        damping
            .lines()
            .nth(line)
            .unwrap()
            .split(',')
            .nth(i)
            .unwrap()
            .parse()
            .unwrap()
    };
    let lib = sweep().rows[2].estimate.unwrap().damping_ratio;
    assert!((cell(2, "damping_ratio") - lib).abs() <= 1e-12, "{damping}");
    let _ = std::fs::remove_dir_all(&dir);
}
