//! Limits of a run from the dispersion of the infinite lattice (ISC is its exact Bloch symbol):
//! the highest frequency ω_max, hence the velocity-Verlet stability limit Δt < 2/ω_max, and the
//! largest group velocity, which bounds how far a disturbance can have travelled (the active
//! region).
//!
//! # Method
//! ISC is periodic over the reciprocal lattice of the block lattice, so one reciprocal cell
//! ξ = s1 B1 + s2 B2, (s1, s2) ∈ [0, 1)², covers the Brillouin zone. ω² of every branch is
//! sampled on a 64 × 64 grid of that cell; the largest samples are refined by a compass search
//! (step halving down to 1e-7 of the cell) on the largest eigenvalue. The group velocity |∇ω| of
//! every branch is sampled on the same grid (analytic ∂R/∂ξ from the dispersion engine) and its
//! maximum refined the same way.
//!
//! A finite lattice (free or fixed edges) cannot exceed ω_max: its stiffness is the infinite
//! lattice's restricted to its blocks (fixed edges) minus positive semi-definite contact terms
//! (free edges), so by interlacing its highest frequency is at most the band maximum.

use super::lattice::Lattice;
use continuumnize_runtime::Direction;
use continuumnize_runtime::bond::{BondDispersion, BondError};
use continuumnize_runtime::characteristic::Model;
use continuumnize_runtime::dispersion::{Dispersion, DispersionError};
use continuumnize_runtime::nalgebra::Vector3;

/// The frequency and speed limits of a lattice.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Limits {
    /// Highest frequency of the lattice, rad/s.
    pub omega_max: f64,
    /// Velocity Verlet is stable for Δt < 2/ω_max, s.
    pub dt_limit: f64,
    /// Largest group velocity over every branch, m/s.
    pub max_group_velocity: f64,
}

const GRID: usize = 64;

/// Compass-search moves per step length before the step is halved.
const MAX_MOVES: usize = 16;

fn polar(xi: [f64; 2]) -> (f64, f64) {
    (xi[1].atan2(xi[0]), xi[0].hypot(xi[1]))
}

fn at(rec: &[[f64; 2]; 2], s: [f64; 2]) -> [f64; 2] {
    [
        s[0] * rec[0][0] + s[1] * rec[1][0],
        s[0] * rec[0][1] + s[1] * rec[1][1],
    ]
}

/// Maximises `f` from each start by compass search over the reciprocal cell coordinates.
fn refine<E>(starts: &[[f64; 2]], f: &dyn Fn([f64; 2]) -> Result<f64, E>) -> Result<f64, E> {
    let mut best = f64::NEG_INFINITY;
    for &s0 in starts {
        let mut s = s0;
        let mut v = f(s)?;
        let mut h = 1.0 / GRID as f64;
        // Moves at one step length, at most MAX_MOVES: along a ridge that rises slowly (a group
        // speed along a zone boundary) the walk would otherwise take distance/h tiny steps.
        let mut moves = 0;
        while h > 1e-7 {
            let mut moved = false;
            for d in [
                [h, 0.0],
                [-h, 0.0],
                [0.0, h],
                [0.0, -h],
                [h, h],
                [-h, -h],
                [h, -h],
                [-h, h],
            ] {
                let t = [s[0] + d[0], s[1] + d[1]];
                let w = f(t)?;
                if w > v {
                    (s, v, moved) = (t, w, true);
                }
            }
            if moved {
                moves += 1;
            }
            if !moved || moves >= MAX_MOVES {
                h *= 0.5;
                moves = 0;
            }
        }
        best = best.max(v);
    }
    Ok(best)
}

fn top_starts(samples: &mut [(f64, [f64; 2])]) -> Vec<[f64; 2]> {
    samples.sort_by(|a, b| b.0.total_cmp(&a.0));
    samples.iter().take(6).map(|s| s.1).collect()
}

impl Limits {
    /// The limits of `lat` from the ISC dispersion `disp` of the same (one-block) packing.
    pub fn of(lat: &Lattice, disp: &Dispersion<'_>) -> Result<Self, DispersionError> {
        let omega2 = |xi: [f64; 2]| -> Result<f64, DispersionError> {
            let (theta, xi) = polar(xi);
            Ok(disp
                .omega2(Model::Isc, Direction::radians(theta), xi)?
                .iter()
                .copied()
                .fold(0.0, f64::max))
        };
        let group = |xi: [f64; 2]| -> Result<f64, DispersionError> {
            let (theta, xi) = polar(xi);
            let p = disp.solve(Model::Isc, Direction::radians(theta), xi)?;
            Ok(p.branches
                .iter()
                .filter_map(|b| b.group_velocity)
                .map(|g| g[0].hypot(g[1]))
                .fold(0.0, f64::max))
        };
        Self::search(lat, &omega2, &group)
    }

    /// The limits of `lat` from the ISC dispersion `disp` of the same cell (several blocks).
    pub fn of_cell(lat: &Lattice, disp: &BondDispersion) -> Result<Self, BondError> {
        let omega2 = |xi: [f64; 2]| -> Result<f64, BondError> {
            let (theta, xi) = polar(xi);
            Ok(disp
                .omega2(Model::Isc, Direction::radians(theta), xi)?
                .iter()
                .copied()
                .fold(0.0, f64::max))
        };
        let group = |xi: [f64; 2]| -> Result<f64, BondError> {
            let p = disp.solve_at(Model::Isc, Vector3::new(xi[0], xi[1], 0.0))?;
            Ok(p.branches
                .iter()
                .filter_map(|b| b.group_velocity)
                .map(|g| g[0].hypot(g[1]))
                .fold(0.0, f64::max))
        };
        Self::search(lat, &omega2, &group)
    }

    /// The grid search and refinement over the reciprocal cell of `lat`, from the largest ω²
    /// and the largest group speed at a wave vector ξ (rad/m).
    fn search<E: Send>(
        lat: &Lattice,
        omega2_at: &(dyn Fn([f64; 2]) -> Result<f64, E> + Sync),
        group_at: &(dyn Fn([f64; 2]) -> Result<f64, E> + Sync),
    ) -> Result<Self, E> {
        let rec = lat.reciprocal();
        let omega2 = |s: [f64; 2]| omega2_at(at(&rec, s));
        let group = |s: [f64; 2]| group_at(at(&rec, s));
        // The grid in parallel over points (rayon), collected in grid order, so the samples and
        // hence the refined limits are those of the sequential loop.
        use rayon::prelude::*;
        // (ω², point) and (group speed, point) at one grid point.
        type Sample = ((f64, [f64; 2]), (f64, [f64; 2]));
        let samples: Vec<Sample> = (0..GRID * GRID)
            .into_par_iter()
            .map(|i| {
                let s = [
                    (i / GRID) as f64 / GRID as f64,
                    (i % GRID) as f64 / GRID as f64,
                ];
                Ok(((omega2(s)?, s), (group(s)?, s)))
            })
            .collect::<Result<_, E>>()?;
        let (mut w_samples, mut g_samples): (Vec<_>, Vec<_>) = samples.into_iter().unzip();
        let w2 = refine(&top_starts(&mut w_samples), &omega2)?;
        // Away from ξ = 0 (the long-wave point, where the solver's branches are replaced by the
        // long-wave modes), group velocities are those of the Hermitian solve.
        let g = refine(&top_starts(&mut g_samples), &group)?;
        let omega_max = w2.max(0.0).sqrt();
        Ok(Limits {
            omega_max,
            dt_limit: 2.0 / omega_max,
            max_group_velocity: g,
        })
    }
}
