//! The static state of a 3D wall under its loads and body force: K u = F by conjugate gradients,
//! matrix-free through the force kernel (K u = −F(u)), with a Jacobi preconditioner — the 2D
//! [`crate::static_solve`] with six DOFs.
//!
//! The residual is measured in force units: torques are divided by the block's radius of
//! gyration about each axis, L_i = √(J_ii/m), so ‖r‖² = Σ |r_u|² + Σ_i (r_θi/L_i)², and the
//! reported relative residual ‖F − K u‖ / ‖F‖ is recomputed from scratch at the end.

use super::fields::{DOFS, Dofs6};
use super::kernel::forces;
use super::lattice::Lattice3;
use crate::static_solve::StaticSolution;

/// The diagonal of the lattice stiffness (N/m ×3, N·m ×3).
pub fn stiffness_diagonal(lat: &Lattice3) -> Dofs6 {
    let mut d = Dofs6::zeros(lat.len());
    for row in &lat.rows {
        for seg in lat.row_segments(row) {
            // Ground and block neighbours contribute the same self term.
            let h = lat.contacts[seg.contact as usize].law.hessian();
            for k in seg.lo as usize..seg.hi as usize {
                for (c, dc) in d.c.iter_mut().enumerate() {
                    dc[row.start + k] += h[c][c];
                }
            }
        }
    }
    d
}

fn dot(a: &Dofs6, b: &Dofs6, w: &[f64; DOFS]) -> f64 {
    (0..DOFS)
        .map(|c| w[c] * a.c[c].iter().zip(&b.c[c]).map(|(x, y)| x * y).sum::<f64>())
        .sum()
}

fn axpy(y: &mut Dofs6, a: f64, x: &Dofs6) {
    for c in 0..DOFS {
        for (yv, xv) in y.c[c].iter_mut().zip(&x.c[c]) {
            *yv += a * xv;
        }
    }
}

/// K u: the negated lattice forces.
fn apply(lat: &Lattice3, u: &Dofs6, out: &mut Dofs6) {
    forces(lat, u, out);
    out.c.iter_mut().flatten().for_each(|v| *v = -*v);
}

/// Solves K u = `load` to relative residual `tol`, in at most `max_iter` iterations; the
/// displacements are in the returned pair's second member.
pub fn solve(lat: &Lattice3, load: &Dofs6, tol: f64, max_iter: usize) -> (StaticSolution, Dofs6) {
    let n = lat.len();
    let m = lat.block_masses();
    let w: [f64; DOFS] = std::array::from_fn(|c| if c < 3 { 1.0 } else { m[0] / m[c] });
    let unit = [1.0; DOFS];
    let diag = stiffness_diagonal(lat);
    let norm_b = dot(load, load, &w).sqrt();
    let mut x = Dofs6::zeros(n);
    let done = |it, res| StaticSolution {
        iterations: it,
        relative_residual: res,
        u: crate::fields::Dofs::default(),
    };
    if norm_b == 0.0 {
        return (done(0, 0.0), x);
    }
    let precond = |r: &Dofs6, z: &mut Dofs6| {
        for c in 0..DOFS {
            for k in 0..n {
                z.c[c][k] = r.c[c][k] / diag.c[c][k];
            }
        }
    };
    let mut r = load.clone();
    let mut z = Dofs6::zeros(n);
    precond(&r, &mut z);
    let mut p = z.clone();
    let mut q = Dofs6::zeros(n);
    // The preconditioned inner products are plain: M⁻¹ carries the scaling.
    let mut rz = dot(&r, &z, &unit);
    let mut it = 0;
    while it < max_iter {
        apply(lat, &p, &mut q);
        let alpha = rz / dot(&p, &q, &unit);
        axpy(&mut x, alpha, &p);
        axpy(&mut r, -alpha, &q);
        it += 1;
        if dot(&r, &r, &w).sqrt() <= tol * norm_b * 0.5 {
            break;
        }
        precond(&r, &mut z);
        let rz_new = dot(&r, &z, &unit);
        let beta = rz_new / rz;
        rz = rz_new;
        for c in 0..DOFS {
            for k in 0..n {
                p.c[c][k] = z.c[c][k] + beta * p.c[c][k];
            }
        }
    }
    apply(lat, &x, &mut q);
    let mut res = load.clone();
    axpy(&mut res, -1.0, &q);
    (done(it, dot(&res, &res, &w).sqrt() / norm_b), x)
}
