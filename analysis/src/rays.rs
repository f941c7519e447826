//! Oblique stationary rays: why a ridge can leave its band and still be the model's.
//!
//! A strip through a point source records, at each of its blocks, the waves whose energy
//! travels along the strip: by stationary phase, the wave vectors ξ = ξ_∥ e + η e⊥ whose group
//! velocity has no component across it, ∂ω/∂η = 0. The spatial FFT along the strip sees their
//! component ξ_∥. η = 0 is such a ray wherever the lattice is mirror-symmetric across the strip
//! (the band drawn on the figures); but a band that is not monotonic in η has further
//! stationary points η ≠ 0, and there the strip also shows a ridge, at ω(ξ_∥, η) — off the
//! drawn band and still exactly the model's. Optical bands of cells with several blocks do this
//! often (measured on the Flemish bond: most of the ridge points that leave their band by
//! 2–6 % lie within 0.5 % of such a ray).
//!
//! [`oblique_rays`] finds them by scanning η over one period of the lattice across the strip
//! for sign changes of the across component of every band's group velocity.

use crate::solver::{AnyDispersion, AnyDispersionError};
use continuumnize_formats::strips::Direction as StripDirection;
use continuumnize_runtime::characteristic::Model;
use continuumnize_runtime::direction::Direction;
use continuumnize_runtime::nalgebra::Vector3;
use continuumnize_runtime::velocities::direction;
use std::f64::consts::PI;

/// Samples of η per period across the strip.
pub const STEPS: usize = 160;

/// The shortest lattice translation's component across the strip that is not zero, m: the
/// bands repeat in η every 2π over it (or less).
pub fn across_period(solver: &AnyDispersion<'_>, dir: StripDirection) -> Option<f64> {
    let e = direction(dir.theta());
    let perp = Vector3::new(-e.y, e.x, 0.0);
    let steps = solver.steps();
    let mut best: Option<f64> = None;
    for s in &steps {
        let c = s.dot(&perp).abs();
        if c > 1e-9 * s.norm() && best.is_none_or(|b| c < b) {
            best = Some(c);
        }
    }
    best
}

/// ω (rad/s) of every oblique stationary ray at the wave number `xi` along the strip (rad/m):
/// every band at every η ∈ (0, 2π/p) (p from [`across_period`]) where the across component of
/// its group velocity changes sign, ω interpolated to the crossing. η = 0 is left out (it is
/// the band itself).
pub fn oblique_rays(
    solver: &AnyDispersion<'_>,
    model: Model,
    dir: StripDirection,
    xi: f64,
    period: f64,
) -> Result<Vec<f64>, AnyDispersionError> {
    let e = direction(dir.theta());
    let perp = Vector3::new(-e.y, e.x, 0.0);
    let at = |eta: f64| -> Result<Vec<(f64, f64)>, AnyDispersionError> {
        let k = e * xi + perp * eta;
        let p = solver.solve(model, Direction::radians(k.y.atan2(k.x)), k.norm())?;
        Ok(p.branches
            .iter()
            .map(|b| {
                let v = b
                    .group_velocity
                    .map_or(f64::NAN, |g| Vector3::new(g[0], g[1], g[2]).dot(&perp));
                (b.omega().unwrap_or(f64::NAN), v)
            })
            .collect())
    };
    let top = 2.0 * PI / period;
    let samples: Vec<Vec<(f64, f64)>> = (1..STEPS)
        .map(|i| at(top * i as f64 / STEPS as f64))
        .collect::<Result<_, _>>()?;
    let mut out = Vec::new();
    // A zero of the velocity across between samples i and i + 1 of one band (in ascending order)
    // whose change there is like its change in the neighbouring steps: a smooth zero crossing,
    // not the kink where two bands cross and swap places.
    for i in 1..samples.len().saturating_sub(2) {
        for k in 0..samples[i].len() {
            let v = |j: usize| samples[j].get(k).map_or(f64::NAN, |x| x.1);
            let (w0, v0) = samples[i][k];
            let Some(&(w1, v1)) = samples[i + 1].get(k) else {
                continue;
            };
            let finite = [w0, w1, v0, v1].iter().all(|x| x.is_finite());
            if !finite || v0 * v1 > 0.0 || v0 == v1 {
                continue;
            }
            let step = (v1 - v0).abs();
            let around = (v0 - v(i - 1)).abs().max((v(i + 2) - v1).abs());
            if around.is_finite() && step <= 4.0 * around {
                out.push(w0 + (w1 - w0) * v0 / (v0 - v1));
            }
        }
    }
    Ok(out)
}

/// The disagreeing ridge points of one model that an oblique ray explains.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Oblique {
    /// Ridge points that disagree with their branch (counted deviation above tolerance).
    pub disagreeing: usize,
    /// Of those, the ones within `within` of an oblique stationary ray.
    pub on_rays: usize,
    /// The relative distance that counts as on a ray.
    pub within: f64,
    /// The control: how many would be on a ray by chance, the mean count with every ω moved by
    /// the factors of [`CONTROL_SHIFTS`].
    pub by_chance: f64,
}

/// The factors the control moves the ridge points' ω by (±3 %, ±5 %).
pub const CONTROL_SHIFTS: [f64; 4] = [0.95, 0.97, 1.03, 1.05];
