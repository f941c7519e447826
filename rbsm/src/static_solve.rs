//! The static state under a load: K u = F solved by conjugate gradients on the lattice
//! stiffness, applied matrix-free through the same force code as the dynamics (K u = −F(u)),
//! with a Jacobi (block-diagonal) preconditioner.
//!
//! The residual is measured in force units throughout: torques are divided by the blocks'
//! radius of gyration L = √(I33/m) (with several kinds of block, the first kind's), so ‖r‖ = (Σ r1² + r2² + (r3/L)²)^½ and the reported
//! relative residual is ‖F − K u‖ / ‖F‖, recomputed from scratch at the end.

use super::fields::Dofs;
use super::kernel::forces;
use super::lattice::Lattice;

/// The result of a static solve.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StaticSolution {
    /// Conjugate-gradient iterations.
    pub iterations: usize,
    /// ‖F − K u‖ / ‖F‖, recomputed at the end (force units, see the module).
    pub relative_residual: f64,
    /// The displacements, m and rad.
    #[serde(skip)]
    pub u: Dofs,
}

/// The diagonal of the lattice stiffness (N/m, N/m, N·m).
pub fn stiffness_diagonal(lat: &Lattice) -> Dofs {
    let mut d = Dofs::zeros(lat.len());
    for row in &lat.rows {
        // Ground and block neighbours contribute the same self term.
        for seg in lat.row_segments(row) {
            let s = lat.contacts[seg.contact as usize].coeffs.self_diagonal();
            for k in seg.lo as usize..seg.hi as usize {
                let n = row.start + k;
                d.u1[n] += s[0];
                d.u2[n] += s[1];
                d.th[n] += s[2];
            }
        }
    }
    d
}

fn dot(a: &Dofs, b: &Dofs, w: f64) -> f64 {
    let mut s = 0.0;
    for n in 0..a.len() {
        s += a.u1[n] * b.u1[n] + a.u2[n] * b.u2[n] + w * a.th[n] * b.th[n];
    }
    s
}

fn axpy(y: &mut Dofs, a: f64, x: &Dofs) {
    for n in 0..y.len() {
        y.u1[n] += a * x.u1[n];
        y.u2[n] += a * x.u2[n];
        y.th[n] += a * x.th[n];
    }
}

/// K u: the negated lattice forces.
fn apply(lat: &Lattice, u: &Dofs, out: &mut Dofs) {
    forces(lat, u, out);
    for v in out
        .u1
        .iter_mut()
        .chain(out.u2.iter_mut())
        .chain(out.th.iter_mut())
    {
        *v = -*v;
    }
}

/// Solves K u = `load` to relative residual `tol`, in at most `max_iter` iterations.
pub fn solve(lat: &Lattice, load: &Dofs, tol: f64, max_iter: usize) -> StaticSolution {
    let n = lat.len();
    // Residual norm in force units: torques / L, L² = I/m (of the first kind of block).
    let w = lat.kinds[0].mass / lat.kinds[0].inertia;
    let diag = stiffness_diagonal(lat);
    let norm_b = dot(load, load, w).sqrt();
    let mut x = Dofs::zeros(n);
    if norm_b == 0.0 {
        return StaticSolution {
            iterations: 0,
            relative_residual: 0.0,
            u: x,
        };
    }
    let precond = |r: &Dofs, z: &mut Dofs| {
        for k in 0..n {
            z.u1[k] = r.u1[k] / diag.u1[k];
            z.u2[k] = r.u2[k] / diag.u2[k];
            z.th[k] = r.th[k] / diag.th[k];
        }
    };
    let mut r = load.clone();
    let mut z = Dofs::zeros(n);
    precond(&r, &mut z);
    let mut p = z.clone();
    let mut q = Dofs::zeros(n);
    // The preconditioned CG inner products are plain (unit weight): M⁻¹ carries the scaling.
    let mut rz = dot(&r, &z, 1.0);
    let mut it = 0;
    while it < max_iter {
        apply(lat, &p, &mut q);
        let alpha = rz / dot(&p, &q, 1.0);
        axpy(&mut x, alpha, &p);
        axpy(&mut r, -alpha, &q);
        it += 1;
        if dot(&r, &r, w).sqrt() <= tol * norm_b * 0.5 {
            break;
        }
        precond(&r, &mut z);
        let rz_new = dot(&r, &z, 1.0);
        let beta = rz_new / rz;
        rz = rz_new;
        for k in 0..n {
            p.u1[k] = z.u1[k] + beta * p.u1[k];
            p.u2[k] = z.u2[k] + beta * p.u2[k];
            p.th[k] = z.th[k] + beta * p.th[k];
        }
    }
    // The true residual, from scratch.
    apply(lat, &x, &mut q);
    let mut res = load.clone();
    axpy(&mut res, -1.0, &q);
    StaticSolution {
        iterations: it,
        relative_residual: dot(&res, &res, w).sqrt() / norm_b,
        u: x,
    }
}
