//! The stability limit of a 3D lattice from the ISC dispersion of its packing (the exact Bloch
//! symbol of the infinite lattice): ω_max over the 3D Brillouin zone, and Δt < 2/ω_max.
//!
//! # Method
//! [`crate::zone::search`], as in 2D, over one reciprocal cell ξ = s1 B1 + s2 B2 (+ s3 B3 with
//! contacts along z, B3 = 2π/pitch ẑ) of the 6 × 6 mass-weighted characteristic matrix (of a
//! cell, the general Bloch engine's); a cell's grid point takes one eigen-solve for both its
//! largest ω² and its in-plane group speeds.
//!
//! Without contacts along z (an open single leaf) ξ3 does not enter the matrix, and the zone is
//! the plane's. A cell of several blocks is searched the same way on the general Bloch engine's
//! ISC, over a 3D zone when a third lattice vector (0, 0, h) repeats it through the thickness.
//! A finite wall (free or fixed faces, any number of leaves) cannot exceed the band maximum,
//! by interlacing (its stiffness is the infinite lattice's restricted to its blocks, minus
//! positive semi-definite contact terms).

use super::lattice::Lattice3;
use crate::zone::{self, Grid};
use continuumnize_runtime::bond::{self, BondDispersion, BondError, Cell};
use continuumnize_runtime::characteristic::Model;
use continuumnize_runtime::dispersion::{Dispersion, DispersionError};
use continuumnize_runtime::nalgebra::{Matrix6, SymmetricEigen, Vector3};
use continuumnize_runtime::packing::Discrete;

/// The frequency and speed limits of a 3D lattice.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Limits3 {
    /// Highest frequency of the lattice, rad/s.
    pub omega_max: f64,
    /// Velocity Verlet is stable for Δt < 2/ω_max, s.
    pub dt_limit: f64,
    /// Largest group velocity in the wall plane over every branch, m/s (bounds how far a
    /// disturbance can have travelled in the plane: the active region).
    pub max_group_velocity: f64,
}

/// The largest ω² (rad²/s²) of the ISC matrix of `disp` at ξ (rad/m), mass-weighted.
pub fn top_omega2(disp: &Dispersion<'_>, xi: Vector3<f64>) -> Result<f64, DispersionError> {
    all_omega2(disp, xi).map(|w| w.iter().copied().fold(0.0, f64::max))
}

/// Every ω² (rad²/s², unsorted) of the ISC matrix of `disp` at ξ (rad/m), mass-weighted.
pub fn all_omega2(disp: &Dispersion<'_>, xi: Vector3<f64>) -> Result<[f64; 6], DispersionError> {
    let a = disp.assemble3(Model::Isc, &xi, false)?;
    let m = disp.discrete().dof_masses();
    let s: Vec<f64> = m.iter().map(|v| 1.0 / v.sqrt()).collect();
    let scaled = Matrix6::from_fn(|i, j| a.r[(i, j)] * s[i] * s[j]);
    let e = SymmetricEigen::new(scaled).eigenvalues;
    Ok(std::array::from_fn(|i| e[i]))
}

impl Limits3 {
    /// The limit of `lat` from the ISC dispersion `disp` of the same (3D, one-block) packing.
    pub fn of(lat: &Lattice3, disp: &Dispersion<'_>) -> Result<Self, DispersionError> {
        let (rec, _) = lat.reciprocal();
        let h = 1e-6 * rec[0][0].hypot(rec[0][1]).min(rec[1][0].hypot(rec[1][1]));
        let omega2 = |xi| top_omega2(disp, xi);
        let speed = |xi| group_speed(disp, xi, h);
        search(
            lat,
            Grid::Mirrored,
            &|xi| Ok((omega2(xi)?, speed(xi)?)),
            &omega2,
            &speed,
        )
    }

    /// The limit of a cell's lattice `lat` from the general Bloch engine's ISC `disp` of the
    /// same cell. With two lattice vectors (one leaf) ξ3 does not enter its matrix, so the zone
    /// is the plane's, searched as in 2D ([`crate::limits::Limits::of_cell`] over the six DOFs
    /// of every block); with a third vector (0, 0, h) the zone is 3D, searched as for a
    /// one-block packing with contacts along z (B3 = 2π/h ẑ), the group speeds those of the
    /// Hermitian solve.
    ///
    /// # Performance
    /// Half the grid is solved (the other half mirrored), each point with one eigen-solve for
    /// both searches ([`BondDispersion::speeds_at`]: the largest ω² and the in-plane group
    /// speeds, no modes, shares or labels), and the twelve refinements run in parallel. On the
    /// stacked flemish wall (three blocks, 18 DOFs; `cargo bench --bench simulator -- limits`,
    /// 2 cores) about 3× faster than [`Self::of_cell_reference`], the same result.
    pub fn of_cell(lat: &Lattice3, disp: &BondDispersion) -> Result<Self, BondError> {
        if !lat.through {
            return Self::of_plane(lat, disp);
        }
        let both = |xi: Vector3<f64>| -> Result<(f64, f64), BondError> {
            let s = disp.speeds_at(Model::Isc, xi)?;
            Ok((
                s.omega2.iter().copied().fold(0.0, f64::max),
                s.in_plane.iter().flatten().copied().fold(0.0, f64::max),
            ))
        };
        let speed = |xi: Vector3<f64>| -> Result<f64, BondError> { Ok(both(xi)?.1) };
        search(
            lat,
            Grid::Mirrored,
            &both,
            &|xi| cell_top_omega2(disp, xi),
            &speed,
        )
    }

    /// [`Self::of_cell`] by the straightforward route, kept as its reference: at every point
    /// of the whole grid (no mirrored half) the largest ω² of an eigenvalue-only solve, and
    /// the fastest in-plane group velocity of the full [`BondDispersion::solve_at`] (modes,
    /// shares and labels of every branch).
    pub fn of_cell_reference(lat: &Lattice3, disp: &BondDispersion) -> Result<Self, BondError> {
        if !lat.through {
            return Self::of_plane(lat, disp);
        }
        let omega2 = |xi| cell_top_omega2(disp, xi);
        let speed = |xi: Vector3<f64>| -> Result<f64, BondError> {
            Ok(disp
                .solve_at(Model::Isc, xi)?
                .branches
                .iter()
                .filter_map(|b| b.group_velocity)
                .map(|g| g[0].hypot(g[1]))
                .fold(0.0, f64::max))
        };
        search(
            lat,
            Grid::Whole,
            &|xi| Ok((omega2(xi)?, speed(xi)?)),
            &omega2,
            &speed,
        )
    }

    /// A single leaf of a cell: the plane's zone, as the 2D search.
    fn of_plane(lat: &Lattice3, disp: &BondDispersion) -> Result<Self, BondError> {
        let l = crate::limits::Limits::of_cell(&lat.plane, disp)?;
        Ok(Limits3 {
            omega_max: l.omega_max,
            dt_limit: l.dt_limit,
            max_group_velocity: l.max_group_velocity,
        })
    }
}

/// The largest ω² (rad²/s²) of a cell's ISC at ξ (rad/m), eigenvalues only.
fn cell_top_omega2(disp: &BondDispersion, xi: Vector3<f64>) -> Result<f64, BondError> {
    let g = disp.bloch().graded(Model::Isc, &xi, false)?;
    Ok(bond::hermitian_eigen(&g.a, false)?
        .values
        .iter()
        .copied()
        .fold(0.0, f64::max))
}

/// The largest in-plane group speed |(∂ω/∂ξ1, ∂ω/∂ξ2)| of the six branches at ξ, m/s, by
/// central differences of step `h` (rad/m) on the sorted frequencies: where branches cross, the
/// sorted ones are still Lipschitz with the crossing branches' slopes, so the maximum is kept.
fn group_speed(disp: &Dispersion<'_>, xi: Vector3<f64>, h: f64) -> Result<f64, DispersionError> {
    let sorted = |x: Vector3<f64>| -> Result<[f64; 6], DispersionError> {
        let mut w = all_omega2(disp, x)?.map(|v| v.max(0.0).sqrt());
        w.sort_by(f64::total_cmp);
        Ok(w)
    };
    let (xp, xm) = (
        sorted(xi + Vector3::x() * h)?,
        sorted(xi - Vector3::x() * h)?,
    );
    let (yp, ym) = (
        sorted(xi + Vector3::y() * h)?,
        sorted(xi - Vector3::y() * h)?,
    );
    Ok((0..6)
        .map(|k| ((xp[k] - xm[k]) / (2.0 * h)).hypot((yp[k] - ym[k]) / (2.0 * h)))
        .fold(0.0, f64::max))
}

/// The optical cut-off of each rotation axis at ξ = 0, rad/s: ω_i² = (4 Σ_γ K̄)_ii / J_ii, the
/// frequency of rotation i alone (every block alike, the other DOFs held). At ξ = 0 the Bloch
/// matrix is H_θθ = 4 Σ_γ K̄ (DERIVATION.md §4), so when Σ_γ K̄ is diagonal — both built-in
/// walls: the off-diagonal terms of the ± bed joints cancel — these are its optical branches
/// exactly; ω_3 is Eq. 8's spin frequency of the 2D in-plane packing with the same contacts.
pub fn rotation_cutoffs(discrete: &Discrete) -> [f64; 3] {
    std::array::from_fn(|i| {
        let kb: f64 = discrete.contacts.iter().map(|c| c.k_bar[(i, i)]).sum();
        (4.0 * kb / discrete.inertia[i]).sqrt()
    })
}

/// The optical cut-off of each rotation axis of a cell at ξ = 0, rad/s: of the optical
/// branches at ξ = 0 (the eigenvalues of Wᵀ H(0) W off the translations, as
/// `bond::optical_frequencies`), the one closest to every block rotating alike about axis i
/// (largest M-weighted overlap with that rigid-rotation field): `bond::rotation_frequency` of
/// each axis. For one block with Σ_γ K̄ diagonal these are [`rotation_cutoffs`]:
/// the three rotation branches themselves.
pub fn rotation_cutoffs_cell(cell: &Cell) -> Result<[f64; 3], BondError> {
    if cell.dim != continuumnize_runtime::Dim::Three {
        return Err(BondError::NoBlocks);
    }
    Ok([
        bond::rotation_frequency(cell, 0)?,
        bond::rotation_frequency(cell, 1)?,
        bond::rotation_frequency(cell, 2)?,
    ])
}

/// The zone search of `lat` ([`zone::search`]) as limits.
fn search<E: Send>(
    lat: &Lattice3,
    solve: Grid,
    both_at: &(dyn Fn(Vector3<f64>) -> Result<(f64, f64), E> + Sync),
    omega2_at: &(dyn Fn(Vector3<f64>) -> Result<f64, E> + Sync),
    speed_at: &(dyn Fn(Vector3<f64>) -> Result<f64, E> + Sync),
) -> Result<Limits3, E> {
    let (rec, b3) = lat.reciprocal();
    let found = zone::search(rec, b3, solve, both_at, omega2_at, speed_at)?;
    let omega_max = found.omega2.max(0.0).sqrt();
    Ok(Limits3 {
        omega_max,
        dt_limit: 2.0 / omega_max,
        max_group_velocity: found.speed.max(0.0),
    })
}
