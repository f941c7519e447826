//! The lowest mode of a lattice with a fixed edge, and its first-order modal damping by the
//! spin dampers: a prediction of the ζ sweep's damping ratio independent of any run.

use crate::check::Plan;
use crate::fields::Dofs;
use crate::lattice::Extent;

/// The fundamental mode of the undamped lattice and its first-order damping by the spin dampers.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Mode {
    /// ω₁, rad/s.
    pub omega: f64,
    /// f₁ = ω₁/2π, Hz.
    pub frequency_hz: f64,
    /// Rotational share of the modal mass: Σ I φθ² / φᵀMφ.
    pub rotational_fraction: f64,
    /// ζ₁/ζ = φᵀC̄φ / (2ω₁ φᵀMφ ζ) = (ω_spin/ω₁) · rotational_fraction.
    pub damping_per_zeta: f64,
    /// Inverse iterations done.
    pub iterations: usize,
}

/// Lattices above this many blocks get no modal prediction (it costs a few static solves).
pub const MODE_MAX_BLOCKS: usize = 20_000;

/// The lowest mode K φ = ω₁² M φ by inverse iteration (a static solve per iteration, from the
/// shape u1 = y), for a lattice with a fixed edge (else K is singular) of at most
/// [`MODE_MAX_BLOCKS`] blocks (else `None`). Its modal
/// damping ratio under C̄ = 2ζ I ω_spin on every θ3 is, to first order in ζ (the classical
/// modal-damping approximation, good while ζ₁ ≪ 1 and the modes stay apart),
/// ζ₁ = φᵀC̄φ / (2ω₁ φᵀMφ) = ζ (ω_spin/ω₁) Σ I φθ² / φᵀMφ.
pub fn fundamental_mode(plan: &Plan) -> Option<Mode> {
    let lat = &plan.lattice;
    match lat.extent {
        Extent::Rect { boundary, .. } if boundary.any_fixed() => {}
        _ => return None,
    }
    let n = lat.len();
    if n > MODE_MAX_BLOCKS {
        return None;
    }
    let masses = lat.dof_masses();
    let (m, inertia) = (|k: usize| masses[3 * k], |k: usize| masses[3 * k + 2]);
    let mdot = |a: &Dofs, b: &Dofs| -> f64 {
        (0..n)
            .map(|k| {
                m(k) * (a.u1[k] * b.u1[k] + a.u2[k] * b.u2[k]) + inertia(k) * a.th[k] * b.th[k]
            })
            .sum()
    };
    let mut u = Dofs::zeros(n);
    u.u1.clone_from(&lat.y);
    let mut omega2 = f64::NAN;
    let mut iterations = 0;
    for it in 1..=200 {
        iterations = it;
        let f = Dofs {
            u1: u.u1.iter().enumerate().map(|(k, v)| m(k) * v).collect(),
            u2: u.u2.iter().enumerate().map(|(k, v)| m(k) * v).collect(),
            th: u
                .th
                .iter()
                .enumerate()
                .map(|(k, v)| inertia(k) * v)
                .collect(),
        };
        let w = crate::static_solve::solve(lat, &f, 1e-13, 200 * n + 1000).u;
        // Rayleigh quotient: wᵀK w / wᵀM w = wᵀM u / wᵀM w.
        let (wmu, wmw) = (mdot(&w, &u), mdot(&w, &w));
        let next = wmu / wmw;
        let scale = wmw.sqrt();
        if !(next.is_finite() && scale > 0.0) {
            return None;
        }
        u = Dofs {
            u1: w.u1.iter().map(|v| v / scale).collect(),
            u2: w.u2.iter().map(|v| v / scale).collect(),
            th: w.th.iter().map(|v| v / scale).collect(),
        };
        let done = (next - omega2).abs() <= 1e-13 * next;
        omega2 = next;
        if done {
            break;
        }
    }
    let omega = omega2.sqrt();
    let rot: f64 =
        u.th.iter()
            .enumerate()
            .map(|(k, t)| inertia(k) * t * t)
            .sum::<f64>()
            / mdot(&u, &u);
    Some(Mode {
        omega,
        frequency_hz: omega / (2.0 * std::f64::consts::PI),
        rotational_fraction: rot,
        damping_per_zeta: plan.omega_spin / omega * rot,
        iterations,
    })
}
