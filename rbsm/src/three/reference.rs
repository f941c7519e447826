//! Obviously-correct references for the six-DOF kernel: the lattice stiffness as a CSR sparse
//! matrix assembled from each contact's 12×12 Hessian ([`super::law::Coeffs3::hessian`]),
//! independently of the force code; a plain CSR leapfrog step; and the dense stiffness obtained
//! by applying the force kernel to unit displacements (for the periodic Bloch test).

use super::fields::{DOFS, Dofs6};
use super::kernel::forces;
use super::lattice::Lattice3;
use crate::lattice::Target;
use crate::reference::Csr;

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
                for a in 0..size {
                    for b in 0..size {
                        if h[a][b] != 0.0 {
                            let ra = DOFS * blocks[a / DOFS] + a % DOFS;
                            let cb = DOFS * blocks[b / DOFS] + b % DOFS;
                            trip.push((ra as u32, cb as u32, h[a][b]));
                        }
                    }
                }
            }
        }
    }
    trip.sort_by_key(|x| (x.0, x.1));
    let mut row_ptr = vec![0usize; n + 1];
    let mut cols = Vec::with_capacity(trip.len());
    let mut vals: Vec<f64> = Vec::with_capacity(trip.len());
    let mut last: Option<(u32, u32)> = None;
    for (r, c, v) in trip {
        if last == Some((r, c)) {
            *vals.last_mut().expect("an entry") += v;
        } else {
            cols.push(c);
            vals.push(v);
            row_ptr[r as usize + 1] += 1;
            last = Some((r, c));
        }
    }
    for r in 0..n {
        row_ptr[r + 1] += row_ptr[r];
    }
    Csr {
        n,
        row_ptr,
        cols,
        vals,
    }
}

/// State of the CSR reference integrator (interleaved DOFs).
pub struct CsrState3 {
    /// u^n.
    pub u: Vec<f64>,
    /// v^{n−½}.
    pub v: Vec<f64>,
    ku: Vec<f64>,
    dt_m: Vec<f64>,
    dt: f64,
}

impl CsrState3 {
    /// At rest at u = 0, time step `dt` (s).
    pub fn new(lat: &Lattice3, dt: f64) -> Self {
        let n = DOFS * lat.len();
        CsrState3 {
            u: vec![0.0; n],
            v: vec![0.0; n],
            ku: vec![0.0; n],
            dt_m: lat.dof_masses().iter().map(|m| dt / m).collect(),
            dt,
        }
    }

    /// One leapfrog step: v += Δt M⁻¹ (−K u), u += Δt v.
    pub fn step(&mut self, k: &Csr) {
        k.mul(&self.u, &mut self.ku);
        for i in 0..self.u.len() {
            self.v[i] -= self.dt_m[i] * self.ku[i];
            self.u[i] += self.dt * self.v[i];
        }
    }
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
