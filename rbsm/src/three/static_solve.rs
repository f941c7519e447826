//! The static state of a 3D wall under its loads and body force: K u = F by [`conjugate_gradient`],
//! matrix-free through the force kernel (K u = −F(u)), with a Jacobi preconditioner — the 2D
//! [`crate::static_solve`] with six DOFs.
//!
//! The residual is measured in force units: torques are divided by the block's radius of
//! gyration about each axis, L_i = √(J_ii/m), so ‖r‖² = Σ |r_u|² + Σ_i (r_θi/L_i)², and the
//! reported relative residual ‖F − K u‖ / ‖F‖ is recomputed from scratch at the end.

use super::fields::{DOFS, Dofs6};
use super::kernel::forces;
use super::lattice::Lattice3;
use crate::conjugate_gradient::{self, Components};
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

impl Components<DOFS> for Dofs6 {
    fn parts(&self) -> [&[f64]; DOFS] {
        self.c.each_ref().map(Vec::as_slice)
    }
    fn parts_mut(&mut self) -> [&mut [f64]; DOFS] {
        self.c.each_mut().map(Vec::as_mut_slice)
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
    let m = lat.block_masses();
    let w: [f64; DOFS] = std::array::from_fn(|c| if c < 3 { 1.0 } else { m[0] / m[c] });
    let diag = stiffness_diagonal(lat);
    let (reached, u) =
        conjugate_gradient::solve(|u, out| apply(lat, u, out), &diag, load, w, tol, max_iter);
    let solution = StaticSolution {
        iterations: reached.iterations,
        relative_residual: reached.relative_residual,
        backward_error: reached.backward_error,
        u: crate::fields::Dofs::default(),
    };
    (solution, u)
}
