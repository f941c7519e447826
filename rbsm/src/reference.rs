//! Obviously-correct references for the fast code: the lattice stiffness as a CSR sparse matrix
//! assembled from each contact's 6×6 Hessian (DERIVATION.md §2), independently of the force
//! kernel; a plain CSR velocity-Verlet step (the "straightforward sparse-matrix implementation"
//! the benchmarks compare with); and the dense stiffness obtained by applying the force kernel
//! to unit vectors (for the periodic Bloch test).

use super::fields::Dofs;
use super::kernel::forces;
use super::lattice::{Lattice, Target};
use rayon::prelude::*;

/// A square sparse matrix in compressed sparse row form.
#[derive(Clone, Debug, PartialEq)]
pub struct Csr {
    /// Number of rows (= columns).
    pub n: usize,
    /// Row starts into `cols` / `vals` (length n + 1).
    pub row_ptr: Vec<usize>,
    /// Column indices.
    pub cols: Vec<u32>,
    /// Values.
    pub vals: Vec<f64>,
}

impl Csr {
    /// y = A x.
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        y.par_chunks_mut(1024).enumerate().for_each(|(c, ys)| {
            for (k, yk) in ys.iter_mut().enumerate() {
                let r = c * 1024 + k;
                let mut s = 0.0;
                for p in self.row_ptr[r]..self.row_ptr[r + 1] {
                    s += self.vals[p] * x[self.cols[p] as usize];
                }
                *yk = s;
            }
        });
    }

    /// Entry (r, c).
    pub fn get(&self, r: usize, c: usize) -> f64 {
        (self.row_ptr[r]..self.row_ptr[r + 1])
            .find(|&p| self.cols[p] as usize == c)
            .map_or(0.0, |p| self.vals[p])
    }
}

/// The lattice stiffness K (3N × 3N, DOFs interleaved u1, u2, θ3 per block) from the contact
/// Hessians: each contact once, ground contacts on the block's own DOFs only.
pub fn stiffness_csr(lat: &Lattice) -> Csr {
    let n = 3 * lat.len();
    let mut trip: Vec<(u32, u32, f64)> = Vec::new();
    for row in &lat.rows {
        for seg in lat.row_segments(row) {
            let dc = &lat.contacts[seg.contact as usize];
            let h = dc.coeffs.hessian();
            for k in seg.lo as usize..seg.hi as usize {
                let me = row.start + k;
                let (blocks, size) = match seg.target {
                    Target::Block(d) if dc.sign > 0 => ([me, (me as isize + d) as usize], 6),
                    Target::Block(_) => continue,
                    Target::Ground => ([me, me], 3),
                };
                push_hessian(&mut trip, &h, size, 3, blocks);
            }
        }
    }
    Csr::from_triplets(n, trip)
}

/// Adds the first `size` rows and columns of a contact's Hessian `h` (both blocks' `dofs` DOFs
/// each, interleaved, or the first block's alone for a contact to ground) to the triplets of
/// the stiffness, at the DOFs of `blocks`.
pub(crate) fn push_hessian<const S: usize>(
    trip: &mut Vec<(u32, u32, f64)>,
    h: &[[f64; S]; S],
    size: usize,
    dofs: usize,
    blocks: [usize; 2],
) {
    for a in 0..size {
        for b in 0..size {
            if h[a][b] != 0.0 {
                let ra = dofs * blocks[a / dofs] + a % dofs;
                let cb = dofs * blocks[b / dofs] + b % dofs;
                trip.push((ra as u32, cb as u32, h[a][b]));
            }
        }
    }
}

impl Csr {
    /// The n × n matrix of the (row, column, value) triplets, the values of repeated entries
    /// summed.
    pub fn from_triplets(n: usize, mut trip: Vec<(u32, u32, f64)>) -> Self {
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
}

/// State of the CSR reference integrator (interleaved DOFs).
pub struct CsrState {
    /// u^n.
    pub u: Vec<f64>,
    /// v^{n−½}.
    pub v: Vec<f64>,
    /// Scratch: K u.
    ku: Vec<f64>,
    /// Δt / (mass of each DOF).
    dt_m: Vec<f64>,
    dt: f64,
}

impl CsrState {
    /// At rest at u = 0, time step `dt` (s).
    pub fn new(lat: &Lattice, dt: f64) -> Self {
        Self::with_masses(&lat.dof_masses(), dt)
    }

    /// At rest at u = 0 for DOFs of masses (moments of inertia) `masses` (kg, kg·m²), time
    /// step `dt` (s).
    pub fn with_masses(masses: &[f64], dt: f64) -> Self {
        let n = masses.len();
        CsrState {
            u: vec![0.0; n],
            v: vec![0.0; n],
            ku: vec![0.0; n],
            dt_m: masses.iter().map(|m| dt / m).collect(),
            dt,
        }
    }

    /// One leapfrog step: v += Δt M⁻¹ (−K u), u += Δt v.
    pub fn step(&mut self, k: &Csr) {
        k.mul(&self.u, &mut self.ku);
        let dt = self.dt;
        self.v
            .par_chunks_mut(4096)
            .zip(self.u.par_chunks_mut(4096))
            .zip(self.ku.par_chunks(4096).zip(self.dt_m.par_chunks(4096)))
            .for_each(|((v, u), (ku, dm))| {
                for i in 0..v.len() {
                    v[i] -= dm[i] * ku[i];
                    u[i] += dt * v[i];
                }
            });
    }
}

/// The dense stiffness (3N × 3N, interleaved) from the force kernel applied to unit vectors.
pub fn dense_stiffness(lat: &Lattice) -> nalgebra::DMatrix<f64> {
    let n = lat.len();
    let mut k = nalgebra::DMatrix::zeros(3 * n, 3 * n);
    let mut u = Dofs::zeros(n);
    let mut f = Dofs::zeros(n);
    for col in 0..3 * n {
        u.set(col / 3, col % 3, 1.0);
        forces(lat, &u, &mut f);
        u.set(col / 3, col % 3, 0.0);
        for b in 0..n {
            for c in 0..3 {
                k[(3 * b + c, col)] = -f.get(b, c);
            }
        }
    }
    k
}
