//! Limits of a run from the dispersion of the infinite lattice (ISC is its exact Bloch symbol):
//! the highest frequency ω_max, hence the velocity-Verlet stability limit Δt < 2/ω_max, and the
//! largest group velocity, which bounds how far a disturbance can have travelled (the active
//! region).
//!
//! # Method
//! ISC is periodic over the reciprocal lattice of the block lattice, so one reciprocal cell
//! ξ = s1 B1 + s2 B2, (s1, s2) ∈ [0, 1)², covers the Brillouin zone: [`crate::zone::search`]
//! samples it on a 64 × 64 grid (half of it solved, the other half its time-reversed twin) and
//! refines the largest ω² and the largest group speed |∇ω| of every branch (analytic ∂R/∂ξ
//! from the dispersion engine) by a compass search, both from one solve per grid point.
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

fn polar(xi: [f64; 2]) -> (f64, f64) {
    (xi[1].atan2(xi[0]), xi[0].hypot(xi[1]))
}

impl Limits {
    /// The limits of `lat` from the ISC dispersion `disp` of the same (one-block) packing.
    pub fn of(lat: &Lattice, disp: &Dispersion<'_>) -> Result<Self, DispersionError> {
        let omega2 = |xi: Vector3<f64>| -> Result<f64, DispersionError> {
            let (theta, xi) = polar([xi.x, xi.y]);
            Ok(disp
                .omega2(Model::Isc, Direction::radians(theta), xi)?
                .iter()
                .copied()
                .fold(0.0, f64::max))
        };
        // ω² and group speeds from one solve (the same matrix as `omega2`'s).
        let both = |xi: Vector3<f64>| -> Result<(f64, f64), DispersionError> {
            let (theta, xi) = polar([xi.x, xi.y]);
            let p = disp.solve(Model::Isc, Direction::radians(theta), xi)?;
            Ok((
                p.branches.iter().map(|b| b.omega2).fold(0.0, f64::max),
                p.branches
                    .iter()
                    .filter_map(|b| b.group_velocity)
                    .map(|g| g[0].hypot(g[1]))
                    .fold(0.0, f64::max),
            ))
        };
        let group = |xi: Vector3<f64>| Ok(both(xi)?.1);
        Self::search(lat, &both, &omega2, &group)
    }

    /// The limits of `lat` from the ISC dispersion `disp` of the same cell (several blocks).
    pub fn of_cell(lat: &Lattice, disp: &BondDispersion) -> Result<Self, BondError> {
        let omega2 = |xi: Vector3<f64>| -> Result<f64, BondError> {
            let (theta, xi) = polar([xi.x, xi.y]);
            Ok(disp
                .omega2(Model::Isc, Direction::radians(theta), xi)?
                .iter()
                .copied()
                .fold(0.0, f64::max))
        };
        // ω² and in-plane group speeds from one solve without modes, shares or labels.
        let both = |xi: Vector3<f64>| -> Result<(f64, f64), BondError> {
            let s = disp.speeds_at(Model::Isc, xi)?;
            Ok((
                s.omega2.iter().copied().fold(0.0, f64::max),
                s.in_plane.iter().flatten().copied().fold(0.0, f64::max),
            ))
        };
        let group = |xi: Vector3<f64>| Ok(both(xi)?.1);
        Self::search(lat, &both, &omega2, &group)
    }

    /// The zone search of `lat` ([`crate::zone::search`], half the grid solved) as limits.
    fn search<E: Send>(
        lat: &Lattice,
        both_at: &(dyn Fn(Vector3<f64>) -> Result<(f64, f64), E> + Sync),
        omega2_at: &(dyn Fn(Vector3<f64>) -> Result<f64, E> + Sync),
        group_at: &(dyn Fn(Vector3<f64>) -> Result<f64, E> + Sync),
    ) -> Result<Self, E> {
        let found = crate::zone::search(
            lat.reciprocal(),
            None,
            crate::zone::Grid::Mirrored,
            both_at,
            omega2_at,
            group_at,
        )?;
        let omega_max = found.omega2.max(0.0).sqrt();
        Ok(Limits {
            omega_max,
            dt_limit: 2.0 / omega_max,
            max_group_velocity: found.speed,
        })
    }
}
