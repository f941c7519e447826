//! The lowest mode of a 3D wall with a fixed face, and its first-order modal damping by the
//! rotational dampers of every axis: the 3D ζ sweep's prediction independent of any run (the
//! 2D one is [`crate::modal`]).

use super::check::Plan3;
use super::fields::Dofs6;
use super::lattice::Extent3;
use super::static_solve;
use crate::modal::{MODE_MAX_BLOCKS, Mode};

/// The lowest mode K φ = ω₁² M φ of the six-DOF wall by inverse iteration (a static solve per
/// iteration, from the sway u1 = u3 = y), for a wall with a fixed face (else K is singular) of
/// at most [`MODE_MAX_BLOCKS`] blocks (else `None`). Under C̄_ii = 2ζ J_ii ω_i on every rotation
/// axis i, its damping ratio is, to first order in ζ (the classical modal-damping
/// approximation), ζ₁ = φᵀC̄φ / (2ω₁ φᵀMφ) = ζ Σ_blocks Σ_i ω_i J_ii φ_θi² / (ω₁ φᵀMφ).
pub fn fundamental_mode(plan: &Plan3) -> Option<Mode> {
    let lat = &plan.lattice;
    match lat.extent {
        Extent3::Rect { boundary, .. } if boundary.any_fixed() => {}
        _ => return None,
    }
    let n = lat.len();
    if n > MODE_MAX_BLOCKS {
        return None;
    }
    let masses = lat.dof_masses();
    let mass = |k: usize, c: usize| masses[6 * k + c];
    let mdot = |a: &Dofs6, b: &Dofs6| -> f64 {
        (0..n)
            .map(|k| {
                (0..6)
                    .map(|c| mass(k, c) * a.c[c][k] * b.c[c][k])
                    .sum::<f64>()
            })
            .sum()
    };
    let mut u = Dofs6::zeros(n);
    u.c[0].clone_from(&lat.y);
    u.c[2].clone_from(&lat.y);
    let mut omega2 = f64::NAN;
    let mut iterations = 0;
    for it in 1..=200 {
        iterations = it;
        let mut f = Dofs6::zeros(n);
        for c in 0..6 {
            for k in 0..n {
                f.c[c][k] = mass(k, c) * u.c[c][k];
            }
        }
        let (_, w) = static_solve::solve(lat, &f, 1e-13, 200 * n + 1000);
        // Rayleigh quotient: wᵀK w / wᵀM w = wᵀM u / wᵀM w.
        let (wmu, wmw) = (mdot(&w, &u), mdot(&w, &w));
        let next = wmu / wmw;
        let scale = wmw.sqrt();
        if !(next.is_finite() && scale > 0.0) {
            return None;
        }
        u = w;
        for c in u.c.iter_mut() {
            c.iter_mut().for_each(|v| *v /= scale);
        }
        let done = (next - omega2).abs() <= 1e-13 * next;
        omega2 = next;
        if done {
            break;
        }
    }
    let omega = omega2.sqrt();
    let total = mdot(&u, &u);
    let (mut rot, mut damped) = (0.0, 0.0);
    for k in 0..n {
        for i in 0..3 {
            let e = mass(k, 3 + i) * u.c[3 + i][k] * u.c[3 + i][k];
            rot += e;
            damped += plan.omega_rotation[i] * e;
        }
    }
    Some(Mode {
        omega,
        frequency_hz: omega / (2.0 * std::f64::consts::PI),
        rotational_fraction: rot / total,
        damping_per_zeta: damped / (omega * total),
        iterations,
    })
}
