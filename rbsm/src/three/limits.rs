//! The stability limit of a 3D lattice from the ISC dispersion of its packing (the exact Bloch
//! symbol of the infinite lattice): ω_max over the 3D Brillouin zone, and Δt < 2/ω_max.
//!
//! # Method
//! ISC is periodic over the reciprocal lattice, so one reciprocal cell ξ = s1 B1 + s2 B2 (+ s3 B3
//! with contacts along z, B3 = 2π/pitch ẑ), s ∈ [0, 1)^d, covers the zone. The largest ω² of the
//! 6 × 6 mass-weighted characteristic matrix is sampled on a 64 × 64 grid in the plane (× 8
//! through the thickness with contacts along z) and the six largest samples are refined by a
//! compass search down to 1e-7 of the cell, as the 2D [`crate::limits`] does.
//! ISC is symmetric under time reversal (ω(−ξ) = ω(ξ), the group velocity reversed), and −ξ
//! is again a grid point of the reciprocal cell, so only half the grid is solved; a cell's
//! grid point takes one eigen-solve for both its largest ω² and its in-plane group speeds.
//!
//! Without contacts along z (an open single leaf) ξ3 does not enter the matrix, and the zone is
//! the plane's. A cell of several blocks is searched the same way on the general Bloch engine's
//! ISC, over a 3D zone when a third lattice vector (0, 0, h) repeats it through the thickness. A finite wall (free or fixed faces, any number of leaves) cannot exceed the
//! band maximum, by interlacing (its stiffness is the infinite lattice's restricted to its
//! blocks, minus positive semi-definite contact terms).

use super::lattice::Lattice3;
use continuumnize_runtime::bond::{self, BondDispersion, BondError, Cell};
use continuumnize_runtime::characteristic::Model;
use continuumnize_runtime::dispersion::{Dispersion, DispersionError};
use continuumnize_runtime::nalgebra::{Matrix6, SymmetricEigen, Vector3};
use continuumnize_runtime::packing::Discrete;
use rayon::prelude::*;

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

const GRID: usize = 64;
const GRID_Z: usize = 8;
const MAX_MOVES: usize = 16;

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
    /// 2 shared cores) 2.0 s against 8.4 s for [`Self::of_cell_reference`], the same result.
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

/// Which grid points the search solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Grid {
    /// Every point.
    Whole,
    /// Half of them, the others taken from their time-reversed twin −ξ.
    Mirrored,
}

/// The grid search and refinement of the largest ω² (rad²/s²) and in-plane group speed (m/s)
/// at a wave vector ξ (rad/m) over the reciprocal cell of `lat` (3D with contacts along z):
/// `both_at` gives the two at a grid point (one solve, when it can share one), `omega2_at` and
/// `speed_at` each alone for the refinement.
fn search<E: Send>(
    lat: &Lattice3,
    solve: Grid,
    both_at: &(dyn Fn(Vector3<f64>) -> Result<(f64, f64), E> + Sync),
    omega2_at: &(dyn Fn(Vector3<f64>) -> Result<f64, E> + Sync),
    speed_at: &(dyn Fn(Vector3<f64>) -> Result<f64, E> + Sync),
) -> Result<Limits3, E> {
    let (rec, b3) = lat.reciprocal();
    let dims = if b3.is_some() { 3 } else { 2 };
    let at = |s: [f64; 3]| {
        Vector3::new(
            s[0] * rec[0][0] + s[1] * rec[1][0],
            s[0] * rec[0][1] + s[1] * rec[1][1],
            s[2] * b3.unwrap_or(0.0),
        )
    };
    let nz = if dims == 3 { GRID_Z } else { 1 };
    let grid = |i: usize| {
        [
            (i / (GRID * nz)) as f64 / GRID as f64,
            ((i / nz) % GRID) as f64 / GRID as f64,
            (i % nz) as f64 / nz as f64,
        ]
    };
    // ISC is symmetric under time reversal (H(−ξ) is the conjugate of H(ξ): the same ω², and
    // group velocities of opposite sign), and −ξ is the grid point −i mod the grid of the same
    // reciprocal cell: half the grid is solved, the other half is its mirror.
    let n = GRID * GRID * nz;
    let mirror = |i: usize| {
        let (i1, i2, i3) = (i / (GRID * nz), (i / nz) % GRID, i % nz);
        (((GRID - i1) % GRID) * GRID + (GRID - i2) % GRID) * nz + (nz - i3) % nz
    };
    let solved: Vec<usize> = (0..n)
        .filter(|&i| solve == Grid::Whole || i <= mirror(i))
        .collect();
    let values: Vec<(f64, f64)> = solved
        .par_iter()
        .map(|&i| both_at(at(grid(i))))
        .collect::<Result<_, E>>()?;
    let mut samples = vec![(0.0, 0.0); n];
    for (&i, v) in solved.iter().zip(values) {
        samples[i] = v;
        samples[mirror(i)] = v;
    }
    // The six largest samples of each, ties in grid order (a stable sort).
    let top = |pick: fn(&(f64, f64)) -> f64| -> Vec<(f64, [f64; 3])> {
        let mut v: Vec<(f64, [f64; 3])> = samples
            .iter()
            .enumerate()
            .map(|(i, p)| (pick(p), grid(i)))
            .collect();
        v.sort_by(|a, b| b.0.total_cmp(&a.0));
        v.truncate(6);
        v
    };
    let omega2_s = |s: [f64; 3]| omega2_at(at(s));
    let speed_s = |s: [f64; 3]| speed_at(at(s));
    // Twelve independent compass searches: ω² from its six best samples, the speed from its.
    let starts: Vec<(bool, f64, [f64; 3])> = top(|p| p.0)
        .into_iter()
        .map(|(v, s)| (true, v, s))
        .chain(top(|p| p.1).into_iter().map(|(v, s)| (false, v, s)))
        .collect();
    let refined: Vec<(bool, f64)> = starts
        .into_par_iter()
        .map(|(is_omega, v0, s0)| {
            let f: &dyn Fn([f64; 3]) -> Result<f64, E> =
                if is_omega { &omega2_s } else { &speed_s };
            Ok((is_omega, refine(s0, v0, dims, f)?))
        })
        .collect::<Result<_, E>>()?;
    let best = |which: bool| {
        refined
            .iter()
            .filter(|r| r.0 == which)
            .fold(f64::NEG_INFINITY, |m, r| m.max(r.1))
    };
    let omega_max = best(true).max(0.0).sqrt();
    let fastest = best(false).max(0.0);
    Ok(Limits3 {
        omega_max,
        dt_limit: 2.0 / omega_max,
        max_group_velocity: fastest,
    })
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

/// Compass search for the maximum of `f` from `s` (value `v`) over the first `dims` coordinates.
fn refine<E>(
    mut s: [f64; 3],
    mut v: f64,
    dims: usize,
    f: &dyn Fn([f64; 3]) -> Result<f64, E>,
) -> Result<f64, E> {
    let mut h = 1.0 / GRID as f64;
    let mut moves = 0;
    while h > 1e-7 {
        let mut moved = false;
        for axis in 0..dims {
            for sign in [1.0, -1.0] {
                let mut t = s;
                t[axis] += sign * h;
                let w = f(t)?;
                if w > v {
                    (s, v, moved) = (t, w, true);
                }
            }
        }
        // Diagonals in the plane, where the 2D search finds the zone's corners.
        for d in [[h, h], [-h, -h], [h, -h], [-h, h]] {
            let t = [s[0] + d[0], s[1] + d[1], s[2]];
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
    Ok(v)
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
