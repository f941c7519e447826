//! The predicted out-of-plane front of a 3D wall (one block per cell or a cell of several
//! blocks): the flexural branch is dispersive (ω grows like ξ² at long waves), so a pulse has no
//! single front speed; its energy at frequency ω travels at the group velocity ∇_ξ ω on the
//! iso-frequency contour ω_f(ξ) = ω. The wave surface at time t is
//! { x₀ + t ∇_ξ ω_f(ξ) : ω_f(ξ) = ω }, from 3D ISC.
//!
//! # Method
//! The flexural branch at ξ: of one block per cell, the eigenvector of the mass-weighted 6 × 6
//! ISC matrix with the largest u3 weight; of a cell, the lowest band whose kinetic energy is
//! mostly u3 (label f). Along each of `n` directions of ξ, ξ with ω_f = ω is bracketed (around
//! the previous direction's, else by doubling from a tiny ξ up to the zone's edge along the
//! direction) and found by Newton's method on dω_f/dξ = ∇ω_f·ê, safeguarded by the bracket (to
//! 1e-12 relative); ∇ω_f is Hellmann–Feynman's on the same mode (for a cell, the solver's group
//! velocity of the band), from the same solve. Directions in which the band ends below ω
//! (ω above the flexural branch's maximum) are left out.

use continuumnize_runtime::any_dispersion::AnyDispersion;
use continuumnize_runtime::any_dispersion::AnyDispersionError;
use continuumnize_runtime::bond::{BondDispersion, BondError};
use continuumnize_runtime::characteristic::Model;
use continuumnize_runtime::dispersion::{Dispersion, DispersionError};
use continuumnize_runtime::label::Label;
use continuumnize_runtime::nalgebra::{Matrix6, SymmetricEigen, Vector3};

/// ω (rad/s) of the flexural branch at ξ (rad/m): the mode with the largest u3 weight.
pub fn flexural_omega(disp: &Dispersion<'_>, xi: Vector3<f64>) -> Result<f64, DispersionError> {
    flexural_wave(disp, xi).map(|(omega, _)| omega)
}

/// ω (rad/s) of the flexural branch at ξ (rad/m), the mode of [`flexural_omega`], and its
/// in-plane group velocity (m/s) by Hellmann–Feynman, yᵀ (∂A/∂ξ_k) y / 2ω (0 at ω = 0).
pub fn flexural_wave(
    disp: &Dispersion<'_>,
    xi: Vector3<f64>,
) -> Result<(f64, [f64; 2]), DispersionError> {
    let a = disp.assemble3(Model::Isc, &xi, true)?;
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
    let omega = e.eigenvalues[best].max(0.0).sqrt();
    let y: [f64; 6] = std::array::from_fn(|i| e.eigenvectors[(i, best)] * s[i]);
    let slope = |k: usize| -> f64 {
        if omega == 0.0 {
            return 0.0;
        }
        let g = &a.grad[k];
        let q: f64 = (0..6)
            .map(|i| (0..6).map(|j| y[i] * g[(i, j)] * y[j]).sum::<f64>())
            .sum();
        q / (2.0 * omega)
    };
    Ok((omega, [slope(0), slope(1)]))
}

/// ω (rad/s) of a cell's flexural band at ξ (rad/m): the lowest band labelled f (most of its
/// kinetic energy in u3), else the band with the largest u3 share.
pub fn flexural_omega_cell(bond: &BondDispersion, xi: Vector3<f64>) -> Result<f64, BondError> {
    flexural_wave_cell(bond, xi).map(|(omega, _)| omega)
}

/// ω (rad/s) of a cell's flexural band at ξ (rad/m), the band of [`flexural_omega_cell`], and
/// its in-plane group velocity (m/s; the solver's Hellmann–Feynman, 0 where it has none).
pub fn flexural_wave_cell(
    bond: &BondDispersion,
    xi: Vector3<f64>,
) -> Result<(f64, [f64; 2]), BondError> {
    let point = bond.solve_at(Model::Isc, xi)?;
    let band = point
        .branches
        .iter()
        .filter(|b| b.label == Label::F)
        .min_by(|a, b| a.omega2.total_cmp(&b.omega2))
        .or_else(|| {
            point
                .branches
                .iter()
                .max_by(|a, b| a.shares[2].total_cmp(&b.shares[2]))
        });
    Ok(band.map_or((0.0, [0.0; 2]), |b| {
        let g = b.group_velocity.unwrap_or([0.0; 3]);
        (b.omega2.max(0.0).sqrt(), [g[0], g[1]])
    }))
}

/// ω_f at ξ (rad/m) and its in-plane group velocity for either kind of packing.
fn wave_f(
    disp: &AnyDispersion<'_>,
    xi: Vector3<f64>,
) -> Result<(f64, [f64; 2]), AnyDispersionError> {
    Ok(match disp {
        AnyDispersion::Block(d) => flexural_wave(d, xi)?,
        AnyDispersion::Cell(b) => flexural_wave_cell(b, xi)?,
    })
}

/// The edge of the first Brillouin zone along the in-plane unit vector `e`, rad/m: of one block
/// per cell π/(2|r|) with |r| the longest contact half-vector (beyond, the branch folds back);
/// of a cell, the nearest Bragg plane of the in-plane reciprocal lattice, min |G|²/(2 e·G).
fn zone_edge(disp: &AnyDispersion<'_>, e: [f64; 2]) -> f64 {
    match disp {
        AnyDispersion::Block(d) => std::f64::consts::PI / (2.0 * d.discrete().max_r()),
        AnyDispersion::Cell(b) => {
            let l = &b.cell().lattice;
            let (a1, a2) = ([l[0].x, l[0].y], [l[1].x, l[1].y]);
            let det = a1[0] * a2[1] - a1[1] * a2[0];
            let tau = std::f64::consts::TAU;
            let b1 = [tau * a2[1] / det, -tau * a2[0] / det];
            let b2 = [-tau * a1[1] / det, tau * a1[0] / det];
            let mut edge = f64::INFINITY;
            for m1 in -3i32..=3 {
                for m2 in -3i32..=3 {
                    let g = [
                        f64::from(m1) * b1[0] + f64::from(m2) * b2[0],
                        f64::from(m1) * b1[1] + f64::from(m2) * b2[1],
                    ];
                    let along = g[0] * e[0] + g[1] * e[1];
                    if along > 1e-12 * g[0].hypot(g[1]) {
                        edge = edge.min((g[0] * g[0] + g[1] * g[1]) / (2.0 * along));
                    }
                }
            }
            edge
        }
    }
}

/// The group velocities (m/s, in the wall plane) of the flexural branch at frequency `omega`
/// (rad/s), one per direction of ξ (θ = 2πk/n) in which the branch reaches ω: the wave surface
/// at t is x₀ + t·v. The directions are solved in parallel, in runs of consecutive directions
/// (each run brackets from its previous direction's root).
pub fn flexural_velocities(
    disp: &AnyDispersion<'_>,
    omega: f64,
    n: usize,
) -> Result<Vec<[f64; 2]>, AnyDispersionError> {
    use rayon::prelude::*;
    const RUN: usize = 24;
    let runs: Vec<Vec<Option<[f64; 2]>>> = (0..n.div_ceil(RUN))
        .into_par_iter()
        .map(|r| {
            let mut previous: Option<f64> = None;
            (r * RUN..((r + 1) * RUN).min(n))
                .map(|k| {
                    let theta = std::f64::consts::TAU * k as f64 / n as f64;
                    let v = velocity_along(disp, omega, [theta.cos(), theta.sin()], previous)?;
                    previous = v.map(|(xi, _)| xi);
                    Ok(v.map(|(_, g)| g))
                })
                .collect::<Result<Vec<_>, AnyDispersionError>>()
        })
        .collect::<Result<_, _>>()?;
    Ok(runs.into_iter().flatten().flatten().collect())
}

/// ξ (rad/m) on the contour ω_f = ω along the unit vector `e` and the group velocity there
/// (m/s), or `None` when the branch stays below ω up to the zone's edge; `previous` is a nearby
/// direction's ξ to bracket around.
fn velocity_along(
    disp: &AnyDispersion<'_>,
    omega: f64,
    e: [f64; 2],
    previous: Option<f64>,
) -> Result<Option<(f64, [f64; 2])>, AnyDispersionError> {
    let wave = |xi: f64| wave_f(disp, Vector3::new(xi * e[0], xi * e[1], 0.0));
    let w = |xi: f64| wave(xi).map(|(omega, _)| omega);
    let Some((lo, hi)) = bracket(&w, omega, zone_edge(disp, e), previous)? else {
        return Ok(None);
    };
    Ok(Some(newton(&wave, e, omega, lo, hi)?))
}

/// An interval [lo, hi] of ξ (rad/m) with ω_f(lo) < ω ≤ ω_f(hi): around the previous
/// direction's root when that brackets, else by doubling from 1e-6 of the zone's edge;
/// `None` when the branch stays below ω up to the edge.
fn bracket<E>(
    w: &impl Fn(f64) -> Result<f64, E>,
    omega: f64,
    xi_end: f64,
    previous: Option<f64>,
) -> Result<Option<(f64, f64)>, E> {
    if let Some(p) = previous {
        let (lo, hi) = (0.8 * p, (1.25 * p).min(xi_end));
        if lo < hi && w(lo)? < omega && w(hi)? >= omega {
            return Ok(Some((lo, hi)));
        }
    }
    let (mut lo, mut hi) = (0.0, 1e-6 * xi_end);
    while hi < xi_end && w(hi)? < omega {
        (lo, hi) = (hi, 2.0 * hi);
    }
    let hi = hi.min(xi_end);
    Ok((w(hi)? >= omega).then_some((lo, hi)))
}

/// The root ξ of ω_f(ξ) = ω in [lo, hi] (ω_f(lo) < ω ≤ ω_f(hi)) and the group velocity there:
/// Newton's method on the slope dω_f/dξ = ∇ω_f·ê (Hellmann–Feynman, from the same solve as
/// ω_f), kept inside the bracket, which every evaluation shrinks (a step out of it, or a slope
/// that is not positive, bisects), to 1e-12 relative in ξ.
fn newton<E>(
    wave: &impl Fn(f64) -> Result<(f64, [f64; 2]), E>,
    e: [f64; 2],
    omega: f64,
    mut lo: f64,
    mut hi: f64,
) -> Result<(f64, [f64; 2]), E> {
    let mut x = 0.5 * (lo + hi);
    for _ in 0..200 {
        let (w, g) = wave(x)?;
        let f = w - omega;
        if f < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let slope = g[0] * e[0] + g[1] * e[1];
        let step = f / slope;
        // Converged: the next step (Newton's estimate of the error) is below 1e-12 of ξ, or
        // the bracket is.
        if f == 0.0 || (slope > 0.0 && step.abs() <= 1e-12 * x) || hi - lo <= 1e-12 * hi {
            return Ok((x, g));
        }
        let next = x - step;
        x = if slope > 0.0 && next > lo && next < hi {
            next
        } else {
            0.5 * (lo + hi)
        };
    }
    Ok((x, wave(x)?.1))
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
