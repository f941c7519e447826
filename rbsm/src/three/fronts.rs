//! The predicted out-of-plane front of a single-leaf (or any 3D) wall: the flexural branch is
//! dispersive (ω grows like ξ² at long waves), so a pulse has no single front speed; its energy
//! at frequency ω travels at the group velocity ∇_ξ ω on the iso-frequency contour
//! ω_f(ξ) = ω. The wave surface at time t is { x₀ + t ∇_ξ ω_f(ξ) : ω_f(ξ) = ω }, from 3D ISC.
//!
//! # Method
//! The flexural branch at ξ is the eigenvector of the mass-weighted 6 × 6 ISC matrix with the
//! largest u3 weight. Along each of `n` directions of ξ, ξ with ω_f = ω is bracketed by
//! doubling from a tiny ξ and found by bisection (to 1e-12 relative); ∇ω_f is the central
//! difference at ±1e-5 ξ in both in-plane axes. Directions in which the band ends below ω
//! (ω above the flexural branch's maximum) are left out.

use continuumnize_runtime::characteristic::Model;
use continuumnize_runtime::dispersion::{Dispersion, DispersionError};
use continuumnize_runtime::nalgebra::{Matrix6, SymmetricEigen, Vector3};

/// ω (rad/s) of the flexural branch at ξ (rad/m): the mode with the largest u3 weight.
pub fn flexural_omega(disp: &Dispersion<'_>, xi: Vector3<f64>) -> Result<f64, DispersionError> {
    let a = disp.assemble3(Model::Isc, &xi, false)?;
    let m = disp.discrete().dof_masses();
    let s: Vec<f64> = m.iter().map(|v| 1.0 / v.sqrt()).collect();
    let scaled = Matrix6::from_fn(|i, j| a.r[(i, j)] * s[i] * s[j]);
    let e = SymmetricEigen::new(scaled);
    let best = (0..6)
        .max_by(|&i, &j| {
            e.eigenvectors[(2, i)]
                .abs()
                .total_cmp(&e.eigenvectors[(2, j)].abs())
        })
        .expect("six modes");
    Ok(e.eigenvalues[best].max(0.0).sqrt())
}

/// The group velocities (m/s, in the wall plane) of the flexural branch at frequency `omega`
/// (rad/s), one per direction of ξ (θ = 2πk/n): the wave surface at t is x₀ + t·v.
pub fn flexural_velocities(
    disp: &Dispersion<'_>,
    omega: f64,
    n: usize,
) -> Result<Vec<[f64; 2]>, DispersionError> {
    let reach = disp.discrete().max_r();
    // The zone ends near ξ = π/(2|r|) along a contact; beyond, the branch folds back.
    let xi_end = std::f64::consts::PI / (2.0 * reach);
    let w = |xi: f64, e: [f64; 2]| flexural_omega(disp, Vector3::new(xi * e[0], xi * e[1], 0.0));
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let theta = std::f64::consts::TAU * k as f64 / n as f64;
        let e = [theta.cos(), theta.sin()];
        let (mut lo, mut hi) = (0.0, 1e-6 * xi_end);
        while hi < xi_end && w(hi, e)? < omega {
            (lo, hi) = (hi, 2.0 * hi);
        }
        let hi_cap = hi.min(xi_end);
        if w(hi_cap, e)? < omega {
            continue;
        }
        hi = hi_cap;
        while hi - lo > 1e-12 * hi {
            let mid = 0.5 * (lo + hi);
            if w(mid, e)? < omega {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let xi = [0.5 * (lo + hi) * e[0], 0.5 * (lo + hi) * e[1]];
        let h = 1e-5 * (lo + hi) * 0.5;
        let at = |dx: f64, dy: f64| flexural_omega(disp, Vector3::new(xi[0] + dx, xi[1] + dy, 0.0));
        let g = [
            (at(h, 0.0)? - at(-h, 0.0)?) / (2.0 * h),
            (at(0.0, h)? - at(0.0, -h)?) / (2.0 * h),
        ];
        out.push(g);
    }
    Ok(out)
}

/// A closed curve in the wall plane, points (x, y) in m.
pub type Curve = Vec<(f64, f64)>;

/// The predicted flexural fronts of one out-of-plane source: the wave surfaces per unit time at
/// the pulse's two frequencies (Eq. 10 is sin(ωt/2) − ½ sin ωt: ω/2 and ω), between which its
/// energy spreads.
#[derive(Clone, Debug, PartialEq)]
pub struct FlexuralFront {
    /// The source's centre in the wall plane, m.
    pub centre: [f64; 2],
    /// The pulse's ω, rad/s.
    pub omega: f64,
    /// Group velocities at ω, m/s (the faster front).
    pub at_omega: Vec<[f64; 2]>,
    /// Group velocities at ω/2, m/s.
    pub at_half: Vec<[f64; 2]>,
}

impl FlexuralFront {
    /// The two wave surfaces at time `t` (s), m: (at ω, at ω/2), closed curves.
    pub fn at(&self, t: f64) -> (Curve, Curve) {
        let curve = |v: &[[f64; 2]]| -> Curve {
            v.iter()
                .chain(v.first())
                .map(|g| (self.centre[0] + t * g[0], self.centre[1] + t * g[1]))
                .collect()
        };
        (curve(&self.at_omega), curve(&self.at_half))
    }
}
