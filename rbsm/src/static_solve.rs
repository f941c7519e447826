//! The static state under a load: K u = F solved by [`conjugate_gradient`] on the lattice
//! stiffness, applied matrix-free through the same force code as the dynamics (K u = −F(u)),
//! with a Jacobi (diagonal) preconditioner.
//!
//! The residual is measured in force units throughout: torques are divided by the blocks'
//! radius of gyration L = √(I33/m) (with several kinds of block, the first kind's), so ‖r‖ = (Σ r1² + r2² + (r3/L)²)^½ and the reported
//! relative residual is ‖F − K u‖ / ‖F‖, recomputed from scratch at the end.

use super::conjugate_gradient::{self, Components};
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
    /// The normwise backward error ‖F − K u‖ / (‖K‖ ‖u‖ + ‖F‖) (see [`conjugate_gradient`]).
    pub backward_error: f64,
    /// The displacements, m and rad.
    #[serde(skip)]
    pub u: Dofs,
}

impl StaticSolution {
    /// Whether the solve met `tol`: as a relative residual (within 10 `tol`, the residual's own
    /// rounding), or as a backward error where the residual cannot be computed that finely.
    pub fn converged(&self, tol: f64) -> bool {
        self.relative_residual <= 10.0 * tol || self.backward_error <= tol
    }

    /// The solve's line for the terminal.
    pub fn text(&self) -> String {
        format!(
            "static solve: {} CG iterations, relative residual {:.3e}, backward error {:.3e}\n",
            self.iterations, self.relative_residual, self.backward_error
        )
    }

    /// The run's error when the solve did not meet `tol`, or none.
    pub fn check(&self, tol: f64) -> Result<(), crate::error::RunError> {
        if self.converged(tol) {
            return Ok(());
        }
        Err(crate::error::RunError::StaticSolve {
            iterations: self.iterations,
            residual: self.relative_residual,
            backward_error: self.backward_error,
            tolerance: tol,
        })
    }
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

impl Components<3> for Dofs {
    fn parts(&self) -> [&[f64]; 3] {
        [&self.u1, &self.u2, &self.th]
    }
    fn parts_mut(&mut self) -> [&mut [f64]; 3] {
        [&mut self.u1, &mut self.u2, &mut self.th]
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
    // Residual norm in force units: torques / L, L² = I/m (of the first kind of block).
    let w = lat.kinds[0].mass / lat.kinds[0].inertia;
    let diag = stiffness_diagonal(lat);
    let weights = [1.0, 1.0, w];
    let (reached, u) = conjugate_gradient::solve(
        |u, out| apply(lat, u, out),
        &diag,
        load,
        weights,
        tol,
        max_iter,
    );
    StaticSolution {
        iterations: reached.iterations,
        relative_residual: reached.relative_residual,
        backward_error: reached.backward_error,
        u,
    }
}
