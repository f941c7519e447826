//! Long-wave velocities, mode shapes and the spin frequency against the paper's Tables 1–2 and
//! Eq. 8 (with DERIVATION.md's corrections), for the paper's case and for random packings.

use continuumnize::packings::{RunningBond, StackBond};
use continuumnize::velocities::{long_waves, spin_frequency};
use continuumnize::{Direction, Label, Material, Packing, Params};
use proptest::prelude::*;

/// Closed forms of DERIVATION.md §6 for the running bond: (c_p 0°, c_p 90°, c_s, ω_spin, α).
fn running_closed(a1: f64, a2: f64, m: &Material) -> (f64, f64, f64, f64, f64) {
    let (k, h, rho) = (m.k, m.h, m.rho);
    let (eta, gamma) = (h / k, a2 / a1);
    let cp0 = (k * a2 * (eta + 4.0 * gamma) / (2.0 * rho * gamma * gamma)).sqrt();
    let cp90 = (2.0 * k * a2 / rho).sqrt();
    let alpha = (1.0 + 4.0 * eta * gamma) / (1.0 + 4.0 * eta * gamma + 4.0 * eta * gamma * gamma);
    let cs = (2.0 * k * a2 * eta * alpha / rho).sqrt();
    let spin = ((3.0 * k * a1 * a1 + 12.0 * h * a1 * a2 + 12.0 * h * a2 * a2)
        / (2.0 * rho * a1 * a1 * a2 + 2.0 * rho * a2.powi(3)))
    .sqrt();
    (cp0, cp90, cs, spin, alpha)
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

fn params(p: &dyn Packing, a1: f64, a2: f64, b: f64) -> Params {
    let mut q = p.default_params();
    q.set("a1", a1).unwrap();
    q.set("a2", a2).unwrap();
    q.set("b", b).unwrap();
    q
}

/// Checks every Table 1–2 entry and Eq. 8 for one case; returns the largest relative error.
fn check_running(packing: &dyn Packing, a1: f64, a2: f64, b: f64, m: &Material) -> f64 {
    let d = packing
        .checked_discrete(&params(packing, a1, a2, b), m)
        .unwrap();
    let (cp0, cp90, cs, spin, alpha) = running_closed(a1, a2, m);
    let mut worst: f64 = rel(spin_frequency(&d), spin);
    for (theta, cp) in [(0.0, cp0), (std::f64::consts::FRAC_PI_2, cp90)] {
        let waves = long_waves(&d, Direction::radians(theta)).unwrap();
        let p = waves.iter().find(|w| w.label == Label::P).unwrap();
        let s = waves.iter().find(|w| w.label == Label::S).unwrap();
        worst = worst.max(rel(p.velocity, cp)).max(rel(s.velocity, cs));
        // Table 2 (0°): p = {1, 0, 0}, s = {0, 1, α iξ}; Table 1 (90°): p = {0, 1, 0},
        // s = {1, 0, −(1 − α) iξ}; mode = [u1, u2, β] with θ3 = iξ β.
        let (p_mode, s_mode) = if theta == 0.0 {
            ([1.0, 0.0, 0.0], [0.0, 1.0, alpha])
        } else {
            ([0.0, 1.0, 0.0], [1.0, 0.0, -(1.0 - alpha)])
        };
        for (got, want) in [(&p.mode, p_mode), (&s.mode, s_mode)] {
            for k in 0..3 {
                let err = (got[k] - want[k]).abs() / want[k].abs().max(1.0);
                worst = worst.max(err);
            }
        }
    }
    worst
}

#[test]
fn tables_1_2_and_eq_8_for_the_paper_case() {
    let err = check_running(&RunningBond, 0.03, 0.015, 0.02, &Material::PAPER);
    assert!(err <= 1e-12, "max relative error {err:e}");
    // The paper's numbers, for the record: ω_spin ≈ 2.26e5 rad/s for this case.
    let d = RunningBond
        .checked_discrete(&RunningBond.default_params(), &Material::PAPER)
        .unwrap();
    assert!((spin_frequency(&d) - 2.257e5).abs() < 1e2);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn tables_1_2_and_eq_8_for_random_running_bonds(
        a1 in 0.005f64..0.5,
        log_gamma in (0.05f64).ln()..(20.0f64).ln(),
        b in 0.005f64..0.5,
        log_k in 8.0f64..13.0,
        log_eta in -4.0f64..1.0,
        rho in 100.0f64..10000.0,
    ) {
        let a2 = a1 * log_gamma.exp();
        let k = 10f64.powf(log_k);
        let m = Material { rho, k, h: k * 10f64.powf(log_eta) };
        let err = check_running(&RunningBond, a1, a2, b, &m);
        prop_assert!(err <= 1e-12, "max relative error {err:e}");
    }

    #[test]
    fn stack_bond_closed_forms(
        a1 in 0.005f64..0.5,
        log_gamma in (0.05f64).ln()..(20.0f64).ln(),
        log_eta in -4.0f64..1.0,
    ) {
        let a2 = a1 * log_gamma.exp();
        let m = Material { rho: 1850.0, k: 5e11, h: 5e11 * 10f64.powf(log_eta) };
        let d = StackBond.checked_discrete(&params(&StackBond, a1, a2, 0.02), &m).unwrap();
        let (k, h, rho) = (m.k, m.h, m.rho);
        let cs = (2.0 * h * a1 * a2 / (rho * (a1 + a2))).sqrt();
        let spin = (6.0 * h * (a1 + a2) / (rho * (a1 * a1 + a2 * a2))).sqrt();
        prop_assert!(rel(spin_frequency(&d), spin) <= 1e-12);
        for (theta, cp) in [(0.0, (2.0 * k * a1 / rho).sqrt()), (std::f64::consts::FRAC_PI_2, (2.0 * k * a2 / rho).sqrt())] {
            let w = long_waves(&d, Direction::radians(theta)).unwrap();
            let p = w.iter().find(|w| w.label == Label::P).unwrap();
            let s = w.iter().find(|w| w.label == Label::S).unwrap();
            prop_assert!(rel(p.velocity, cp) <= 1e-12, "p {} vs {cp}", p.velocity);
            prop_assert!(rel(s.velocity, cs) <= 1e-12, "s {} vs {cs}", s.velocity);
        }
    }
}
