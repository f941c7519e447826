//! The search of a lattice's Brillouin zone for its largest ω² and group speed, shared by the
//! 2D ([`crate::limits`]) and 3D ([`crate::three::limits`]) limits.
//!
//! ISC is periodic over the reciprocal lattice, so one reciprocal cell ξ = s1 B1 + s2 B2
//! (+ s3 B3 with contacts along z), s ∈ [0, 1)^d, covers the zone. Both maxima are sampled on a
//! 64 × 64 grid (× 8 through the thickness) and the six largest samples of each are refined by
//! a compass search (step halving down to 1e-7 of the cell; the axes, then the in-plane
//! diagonals, where the zone's corners lie). ISC is symmetric under time reversal
//! (ω(−ξ) = ω(ξ), the group velocity reversed), and −ξ is again a grid point, so only half the
//! grid is solved ([`Grid::Mirrored`]); the twelve refinements run in parallel.

use continuumnize_runtime::nalgebra::Vector3;
use rayon::prelude::*;

/// Grid points per reciprocal vector in the plane.
pub const GRID: usize = 64;
/// Grid points along B3 (contacts along z).
pub const GRID_Z: usize = 8;
/// Compass-search moves per step length before the step is halved: along a ridge that rises
/// slowly (a group speed along a zone boundary) the walk would otherwise take distance/h tiny
/// steps.
const MAX_MOVES: usize = 16;

/// The maxima a search found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZoneMax {
    /// The largest ω², rad²/s².
    pub omega2: f64,
    /// The largest group speed, m/s.
    pub speed: f64,
}

/// Which grid points the search solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grid {
    /// Every point.
    Whole,
    /// Half of them, the others taken from their time-reversed twin −ξ.
    Mirrored,
}

/// The grid search and refinement of the largest ω² (rad²/s²) and group speed (m/s) at a wave
/// vector ξ (rad/m) over the reciprocal cell `rec` of the plane (rows B1, B2, rad/m) and, with
/// contacts along z, `b3` (rad/m): `both_at` gives the two at a grid point (one solve, when it
/// can share one), `omega2_at` and `speed_at` each alone for the refinement.
pub fn search<E: Send>(
    rec: [[f64; 2]; 2],
    b3: Option<f64>,
    solve: Grid,
    both_at: &(dyn Fn(Vector3<f64>) -> Result<(f64, f64), E> + Sync),
    omega2_at: &(dyn Fn(Vector3<f64>) -> Result<f64, E> + Sync),
    speed_at: &(dyn Fn(Vector3<f64>) -> Result<f64, E> + Sync),
) -> Result<ZoneMax, E> {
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
    Ok(ZoneMax {
        omega2: best(true),
        speed: best(false),
    })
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
        // Diagonals in the plane, where the zone's corners lie.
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
