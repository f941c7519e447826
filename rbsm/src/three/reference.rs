//! Obviously-correct references for the six-DOF kernel: the lattice stiffness as a CSR sparse
//! matrix assembled from each contact's 12×12 Hessian ([`super::law::Coeffs3::hessian`]),
//! independently of the force code; a plain CSR leapfrog step; and the dense stiffness obtained
//! by applying the force kernel to unit displacements (for the periodic Bloch test).

use super::fields::{DOFS, Dofs6};
use super::kernel::forces;
use super::lattice::Lattice3;
use crate::lattice::Target;
use crate::reference::{Csr, CsrState, push_hessian};

/// The lattice stiffness K (6N × 6N, DOFs interleaved u1, u2, u3, θ1, θ2, θ3 per block) from
/// the contact Hessians: each contact once, fixed faces on the block's own DOFs only.
pub fn stiffness_csr(lat: &Lattice3) -> Csr {
    let n = DOFS * lat.len();
    let mut trip: Vec<(u32, u32, f64)> = Vec::new();
    for row in &lat.rows {
        for seg in lat.row_segments(row) {
            let dc = &lat.contacts[seg.contact as usize];
            let h = dc.law.hessian();
            for k in seg.lo as usize..seg.hi as usize {
                let me = row.start + k;
                let (blocks, size) = match seg.target {
                    Target::Block(d) if dc.sign > 0 => ([me, (me as isize + d) as usize], 12),
                    Target::Block(_) => continue,
                    Target::Ground => ([me, me], 6),
                };
                push_hessian(&mut trip, &h, size, DOFS, blocks);
            }
        }
    }
    Csr::from_triplets(n, trip)
}

/// The CSR reference integrator (leapfrog on the CSR stiffness) of `lat` at rest, time step
/// `dt` (s).
pub fn csr_state(lat: &Lattice3, dt: f64) -> CsrState {
    CsrState::with_masses(&lat.dof_masses(), dt)
}

/// The dense stiffness (6N × 6N, interleaved) from the force kernel applied to unit vectors.
pub fn dense_stiffness(lat: &Lattice3) -> nalgebra::DMatrix<f64> {
    let n = lat.len();
    let mut k = nalgebra::DMatrix::zeros(DOFS * n, DOFS * n);
    let mut u = Dofs6::zeros(n);
    let mut f = Dofs6::zeros(n);
    for col in 0..DOFS * n {
        u.set(col / DOFS, col % DOFS, 1.0);
        forces(lat, &u, &mut f);
        u.set(col / DOFS, col % DOFS, 0.0);
        for b in 0..n {
            for c in 0..DOFS {
                k[(DOFS * b + c, col)] = -f.get(b, c);
            }
        }
    }
    k
}
