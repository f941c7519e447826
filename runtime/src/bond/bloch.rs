//! The Bloch matrix H(ξ) of a cell for every model (DERIVATION.md §8), its gradient, and its
//! graded form in the basis W = [T, Q] that the solver uses.
//!
//! Per contact δ_c = B q, q = (u_i, θ_i, u_j, θ_j), B = \[−1, \[ℓ_i\]×, 1, −\[ℓ_j\]×\]; the contact
//! stiffness is k = BᵀKB plus K̿ on (θ_i, θ_j) as [[K̿, −K̿], [−K̿, K̿]] (the one formula of
//! [`continuumnize_spec::pair_blocks`]), restricted to the kept DOFs. With φ = e^{iy}, y = ξ·d:
//!
//! ```text
//! H_ii += k^{ii}   H_jj += k^{jj}   H_ij += k^{ij} φ   H_ji += k^{ji} φ̄
//! ```
//!
//! Order N replaces φ by its Taylor polynomial of degree ≤ N (SOC: N = 2); OC is order 2 except
//! the lever–lever part \[ℓ_i\]×ᵀK\[ℓ_j\]× of k^{ij}_{θθ} (and its transpose), taken at order 0.
//!
//! # Cancellation at small ξ
//! H(0) is O(k) while the acoustic ω² are O(ξ²). Writing φ = 1 + ψ splits H = H(0) + H_ψ(ξ):
//! - ψ is computed without cancellation: ISC ψ = e^{iy} − 1 = 2i sin(y/2) e^{iy/2}, so
//!   Re ψ = −2 sin²(y/2), Im ψ = sin y; order N ψ = Σ_{m=1..N} (iy)^m/m! by recurrence.
//! - W = M^{-1/2} V, V orthogonal in mass-weighted coordinates: its first columns are the rigid
//!   translation T of all blocks together, then relative translations (a Householder
//!   complement of √m per axis) and the rotations. In that basis H(0)'s T rows and columns are
//!   set to exactly zero (H(0)T = 0 analytically: B T = 0 for every contact).
//! - The T–T block of WᴴH_ψW is formed per contact as −2 Re ψ K (real, a sum of terms of one
//!   sign for ISC), never as a sum of O(ξ) entries that cancel; the T–Q block is the O(ξ)
//!   product WᴴH_ψW directly; Q–Q is O(1).
//!
//! The graded matrix A = Wᴴ H W (T rows O(ξ), T–T O(ξ²)) then goes to the relative-accuracy
//! Jacobi of [`super::hermitian`]. The same holds for ∂A/∂ξ_k (T–T per contact as
//! −2 d_k Re ψ' K, ψ' = dφ/dy).

use super::BondError;
use super::cell::{Cell, CellContact};
use super::compiled::CellCode;
use super::hermitian::C64;
use crate::characteristic::Model;
use crate::discrete::dof_map;
use continuumnize_spec::ir::{Truncation, Weight};
use continuumnize_spec::pair_blocks::{Block6, pair_blocks};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// A complex matrix as its real and imaginary parts.
type ReIm = (DMatrix<f64>, DMatrix<f64>);

/// One contact's stiffness blocks over the kept DOFs (dofs × dofs each), N/m, N, N·m.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactStiffness {
    /// Block i.
    pub from: usize,
    /// Block j.
    pub to: usize,
    /// d, m.
    pub d: Vector3<f64>,
    /// k^{ii}.
    pub k_ii: DMatrix<f64>,
    /// k^{jj}.
    pub k_jj: DMatrix<f64>,
    /// k^{ij} without its lever–lever rotation part (k^{ji} is its transpose).
    pub k_ij_rest: DMatrix<f64>,
    /// The lever–lever rotation part −\[ℓ_i\]×ᵀK\[ℓ_j\]× of k^{ij}.
    pub k_ij_lever: DMatrix<f64>,
    /// K over the kept translations (nt × nt), N/m.
    pub k_tt: DMatrix<f64>,
}

impl ContactStiffness {
    /// The blocks of a contact in a cell of dimension `dim`.
    pub fn of(c: &CellContact, dim: crate::Dim) -> Self {
        let v = |x: &Vector3<f64>| [x.x, x.y, x.z];
        let m = |x: &Matrix3<f64>| -> [[f64; 3]; 3] {
            std::array::from_fn(|r| std::array::from_fn(|s| x[(r, s)]))
        };
        let b = pair_blocks(&v(&c.p), &v(&c.d), &m(&c.k), &m(&c.k_bbar));
        let map = dof_map(dim);
        let n = map.len();
        let pick = |x: &Block6<f64>| DMatrix::from_fn(n, n, |a, e| x[map[a]][map[e]]);
        let nt = dim.translations().count();
        ContactStiffness {
            from: c.from,
            to: c.to,
            d: c.d,
            k_ii: pick(&b.ii),
            k_jj: pick(&b.jj),
            k_ij_rest: pick(&b.ij_rest),
            k_ij_lever: pick(&b.ij_lever),
            k_tt: DMatrix::from_fn(nt, nt, |a, e| c.k[(map[a], map[e])]),
        }
    }
}

/// ψ = φ − 1 and φ' = dφ/dy of one truncation at y, as (re, im) pairs, each part without
/// cancellation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlochPhase {
    /// ψ(y) = φ(y) − 1.
    pub psi: C64,
    /// dφ/dy.
    pub dphi: C64,
}

impl BlochPhase {
    /// The phase of `truncation` at y (rad).
    pub fn at(y: f64, truncation: Truncation) -> BlochPhase {
        match truncation {
            Truncation::Exact => {
                let (s, c) = (0.5 * y).sin_cos();
                let (sy, cy) = y.sin_cos();
                BlochPhase {
                    psi: C64::new(-2.0 * s * s, 2.0 * s * c),
                    dphi: C64::new(-sy, cy),
                }
            }
            Truncation::Degree(n) => {
                let psi = taylor_psi(y, n);
                let dphi = if n == 0 {
                    C64::new(0.0, 0.0)
                } else {
                    // i (1 + ψ_{n−1}).
                    let lower = taylor_psi(y, n - 1);
                    C64::new(-lower.im, 1.0 + lower.re)
                };
                BlochPhase { psi, dphi }
            }
        }
    }
}

/// Σ_{m=1..n} (iy)^m/m!, real and imaginary parts summed separately by the recurrence
/// t_m = t_{m−1} y/m (no factorials, no cancellation at small y).
pub fn taylor_psi(y: f64, n: u32) -> C64 {
    let (mut re, mut im) = (0.0, 0.0);
    let mut term = 1.0;
    for m in 1..=n {
        term *= y / f64::from(m);
        match m % 4 {
            1 => im += term,
            2 => re -= term,
            3 => im -= term,
            _ => re += term,
        }
    }
    C64::new(re, im)
}

/// The phase truncations of a model: (main, lever–lever).
fn truncations(model: Model) -> (Truncation, Truncation) {
    (model.truncation(Weight::Uu), model.truncation(Weight::Bar))
}

/// The graded, mass-normalised Bloch matrix A = Wᴴ H W and, if asked, ∂A/∂ξ_k.
#[derive(Clone, Debug, PartialEq)]
pub struct Graded {
    /// A(ξ), rad²/s².
    pub a: DMatrix<C64>,
    /// ∂A/∂ξ_k, k = x, y, z, rad²·m/s² (empty unless asked for).
    pub grad: Vec<DMatrix<C64>>,
}

/// The Bloch operator of a cell: contact stiffness, basis W and H(0) in it.
#[derive(Clone, Debug, PartialEq)]
pub struct Bloch {
    /// Per-contact stiffness blocks.
    pub contacts: Vec<ContactStiffness>,
    /// W = M^{-1/2} V (n_dof × n_dof): columns T (nt), relative translations, rotations.
    pub w: DMatrix<f64>,
    /// W's non-zero entries, column by column: (row, value). A column involves one kind of
    /// DOF, so Wᵀ X W costs the square of their count, not two dense products.
    support: Vec<Vec<(usize, f64)>>,
    /// H(0) in the original DOFs, N/m, N, N·m.
    pub h0: DMatrix<f64>,
    /// Wᵀ H(0) W with its T rows and columns exactly zero, rad²/s².
    pub a0: DMatrix<f64>,
    /// Translations kept per block.
    pub nt: usize,
    /// DOFs per block.
    pub dofs: usize,
    /// Total mass, kg.
    pub total_mass: f64,
    /// Mass or inertia per DOF, kg or kg·m².
    pub masses: Vec<f64>,
    /// The compiled code used for the contacts and the per-ξ accumulation, if the cell has
    /// some that applies to it.
    pub code: Option<CellCode>,
}

impl Bloch {
    /// Precomputes the contact blocks, W and H(0); checks the cell first.
    pub fn new(cell: &Cell) -> Result<Self, BondError> {
        cell.check()?;
        let code = cell.code.filter(|c| (c.applies)(cell));
        let contacts: Vec<ContactStiffness> = match &code {
            Some(c) => (c.stiffness)(cell),
            None => cell
                .contacts
                .iter()
                .map(|c| ContactStiffness::of(c, cell.dim))
                .collect(),
        };
        let dofs = cell.dofs();
        let nt = cell.dim.translations().count();
        let n = cell.n_dof();
        let masses = cell.dof_masses();
        let total_mass = cell.total_mass();
        let w = basis(cell, nt, dofs);
        let support = w
            .column_iter()
            .map(|col| {
                (col.iter().enumerate())
                    .filter(|(_, v)| **v != 0.0)
                    .map(|(l, v)| (l, *v))
                    .collect()
            })
            .collect();
        let mut h0 = DMatrix::zeros(n, n);
        for c in &contacts {
            let k_ij = &c.k_ij_rest + &c.k_ij_lever;
            add(&mut h0, c.from, c.from, dofs, &c.k_ii, 1.0);
            add(&mut h0, c.to, c.to, dofs, &c.k_jj, 1.0);
            add(&mut h0, c.from, c.to, dofs, &k_ij, 1.0);
            add(&mut h0, c.to, c.from, dofs, &k_ij.transpose(), 1.0);
        }
        let mut a0 = w.transpose() * &h0 * &w;
        for t in 0..nt {
            a0.row_mut(t).fill(0.0);
            a0.column_mut(t).fill(0.0);
        }
        let a0 = (&a0 + a0.transpose()) * 0.5;
        if !a0.iter().all(|v| v.is_finite()) {
            return Err(BondError::NotFinite("the stiffness of the cell".into()));
        }
        Ok(Bloch {
            contacts,
            w,
            support,
            h0,
            a0,
            nt,
            dofs,
            total_mass,
            masses,
            code,
        })
    }

    /// H_ψ(ξ) = H(ξ) − H(0) in the original DOFs as (re, im), and ∂H/∂ξ_k for the first
    /// `axes` of x, y, z.
    fn psi_parts(&self, model: Model, xi: &Vector3<f64>, axes: usize) -> (ReIm, Vec<ReIm>) {
        let n = self.masses.len();
        let (main, lever) = truncations(model);
        let mut re = DMatrix::zeros(n, n);
        let mut im = DMatrix::zeros(n, n);
        let mut g = vec![(DMatrix::zeros(n, n), DMatrix::zeros(n, n)); axes];
        if let Some(code) = &self.code {
            // The compiled accumulation: per contact the phase of each part, then one
            // straight-line pass per matrix (ψ, and dφ/dy · d_k for each gradient).
            let phases: Vec<(BlochPhase, BlochPhase)> = self
                .contacts
                .iter()
                .map(|c| {
                    let y = xi.dot(&c.d);
                    let pm = BlochPhase::at(y, main);
                    let pl = if lever == main {
                        pm
                    } else {
                        BlochPhase::at(y, lever)
                    };
                    (pm, pl)
                })
                .collect();
            let z: Vec<C64> = phases.iter().map(|p| p.0.psi).collect();
            let zl: Vec<C64> = phases.iter().map(|p| p.1.psi).collect();
            (code.add_phased)(&self.contacts, &z, &zl, &mut re, &mut im);
            for (k, (gr, gi)) in g.iter_mut().enumerate() {
                let z: Vec<C64> = self
                    .contacts
                    .iter()
                    .zip(&phases)
                    .map(|(c, p)| p.0.dphi * c.d[k])
                    .collect();
                let zl: Vec<C64> = self
                    .contacts
                    .iter()
                    .zip(&phases)
                    .map(|(c, p)| p.1.dphi * c.d[k])
                    .collect();
                (code.add_phased)(&self.contacts, &z, &zl, gr, gi);
            }
            return ((re, im), g);
        }
        for c in &self.contacts {
            let y = xi.dot(&c.d);
            let pm = BlochPhase::at(y, main);
            let pl = if lever == main {
                pm
            } else {
                BlochPhase::at(y, lever)
            };
            for (m, ph) in [(&c.k_ij_rest, pm), (&c.k_ij_lever, pl)] {
                add_phased(&mut re, &mut im, c, self.dofs, m, ph.psi);
                for (k, (gr, gi)) in g.iter_mut().enumerate() {
                    if c.d[k] != 0.0 {
                        add_phased(gr, gi, c, self.dofs, m, ph.dphi * c.d[k]);
                    }
                }
            }
        }
        ((re, im), g)
    }

    /// The Bloch matrix H(ξ) = H(0) + H_ψ(ξ) in the original DOFs (block after block), N/m,
    /// N, N·m.
    pub fn matrix(&self, model: Model, xi: &Vector3<f64>) -> DMatrix<C64> {
        let ((re, im), _) = self.psi_parts(model, xi, 0);
        DMatrix::from_fn(re.nrows(), re.ncols(), |i, j| {
            C64::new(self.h0[(i, j)] + re[(i, j)], im[(i, j)])
        })
    }

    /// ∂H/∂ξ_k, k = x, y, z, in the original DOFs, N, N·m, N·m².
    pub fn gradient(&self, model: Model, xi: &Vector3<f64>) -> [DMatrix<C64>; 3] {
        let (_, g) = self.psi_parts(model, xi, 3);
        std::array::from_fn(|k| {
            let (r, i) = &g[k];
            DMatrix::from_fn(r.nrows(), r.ncols(), |a, b| C64::new(r[(a, b)], i[(a, b)]))
        })
    }

    /// Wᵀ X W from W's non-zero entries (X n_dof × n_dof). A non-finite entry of X still
    /// makes some entry non-finite: W is invertible, so every row of it has a non-zero entry.
    pub(super) fn congruence(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        let (rows, n) = (x.nrows(), self.support.len());
        let x = x.as_slice();
        // X W, column-major.
        let mut xw = vec![0.0; rows * n];
        for (out, s) in xw.chunks_exact_mut(rows).zip(&self.support) {
            for &(m, wm) in s {
                let column = &x[m * rows..(m + 1) * rows];
                out.iter_mut().zip(column).for_each(|(o, x)| *o += wm * x);
            }
        }
        let mut a = DMatrix::zeros(n, n);
        for (j, column) in xw.chunks_exact(rows).enumerate() {
            for (i, s) in self.support.iter().enumerate() {
                a[(i, j)] = s.iter().map(|&(l, wl)| wl * column[l]).sum();
            }
        }
        a
    }

    /// The graded matrix A = Wᴴ H W (and ∂A/∂ξ_k if `grad`), built without cancellation (see
    /// the module doc). An error if it is not finite (a Taylor polynomial overflowing).
    pub fn graded(&self, model: Model, xi: &Vector3<f64>, grad: bool) -> Result<Graded, BondError> {
        self.graded_axes(model, xi, if grad { 3 } else { 0 })
    }

    /// [`Self::graded`] with ∂A/∂ξ_k for the first `axes` of x, y, z only (`grad` holds
    /// `axes` matrices): 2 for the in-plane group velocities.
    pub(crate) fn graded_axes(
        &self,
        model: Model,
        xi: &Vector3<f64>,
        axes: usize,
    ) -> Result<Graded, BondError> {
        let ((re, im), g) = self.psi_parts(model, xi, axes);
        let (main, _) = truncations(model);
        let nt = self.nt;
        // T–T blocks per contact: −2 Re ψ K and −2 d_k Re φ' K, over Σm.
        let mut tt = DMatrix::<f64>::zeros(nt, nt);
        let mut tt_grad = vec![DMatrix::<f64>::zeros(nt, nt); g.len()];
        for c in &self.contacts {
            let ph = BlochPhase::at(xi.dot(&c.d), main);
            tt += &c.k_tt * (-2.0 * ph.psi.re / self.total_mass);
            for (k, t) in tt_grad.iter_mut().enumerate() {
                *t += &c.k_tt * (-2.0 * c.d[k] * ph.dphi.re / self.total_mass);
            }
        }
        let build = |re: &DMatrix<f64>,
                     im: &DMatrix<f64>,
                     base: Option<&DMatrix<f64>>,
                     tt: &DMatrix<f64>| {
            let ar = self.congruence(re);
            let ai = self.congruence(im);
            let n = ar.nrows();
            let mut a = DMatrix::from_fn(n, n, |i, j| {
                let b = base.map_or(0.0, |b| b[(i, j)]);
                C64::new(b + ar[(i, j)], ai[(i, j)])
            });
            for i in 0..nt {
                for j in 0..nt {
                    a[(i, j)] = C64::new(tt[(i, j)], 0.0);
                }
            }
            // Exactly Hermitian.
            DMatrix::from_fn(n, n, |i, j| (a[(i, j)] + a[(j, i)].conj()) * 0.5)
        };
        let a = build(&re, &im, Some(&self.a0), &tt);
        let grad = g
            .iter()
            .zip(&tt_grad)
            .map(|((r, i), t)| build(r, i, None, t))
            .collect();
        if !a.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            return Err(BondError::Overflow {
                model,
                xi: xi.norm(),
            });
        }
        Ok(Graded { a, grad })
    }
}

/// Adds `s · m` into block (a, b) of `h`.
fn add(h: &mut DMatrix<f64>, a: usize, b: usize, dofs: usize, m: &DMatrix<f64>, s: f64) {
    for r in 0..dofs {
        for c in 0..dofs {
            h[(a * dofs + r, b * dofs + c)] += s * m[(r, c)];
        }
    }
}

/// Adds m·z at (i, j) and mᵀ·z̄ at (j, i) into (re, im).
fn add_phased(
    re: &mut DMatrix<f64>,
    im: &mut DMatrix<f64>,
    c: &ContactStiffness,
    dofs: usize,
    m: &DMatrix<f64>,
    z: C64,
) {
    add(re, c.from, c.to, dofs, m, z.re);
    add(im, c.from, c.to, dofs, m, z.im);
    // mᵀ read in place (no transposed copy per contact and matrix).
    for r in 0..dofs {
        for col in 0..dofs {
            let (i, j) = (c.to * dofs + r, c.from * dofs + col);
            re[(i, j)] += z.re * m[(col, r)];
            im[(i, j)] += -z.im * m[(col, r)];
        }
    }
}

/// W = M^{-1/2} V: V's first nt columns are the rigid translation per axis (√m_b/√Σm on each
/// block's axis), then per axis the Householder complement of √m, then the rotations.
fn basis(cell: &Cell, nt: usize, dofs: usize) -> DMatrix<f64> {
    let nb = cell.blocks.len();
    let n = nb * dofs;
    let sq: Vec<f64> = cell.blocks.iter().map(|b| b.mass.sqrt()).collect();
    let norm = sq.iter().map(|s| s * s).sum::<f64>().sqrt();
    let s: Vec<f64> = sq.iter().map(|v| v / norm).collect();
    // Householder H = I − 2vvᵀ/vᵀv with v = s + e1 maps s to −e1; columns 1.. span s^⊥.
    let mut v = s.clone();
    v[0] += 1.0;
    let vv: f64 = v.iter().map(|x| x * x).sum();
    let house = DMatrix::from_fn(nb, nb, |i, j| {
        f64::from(u8::from(i == j)) - 2.0 * v[i] * v[j] / vv
    });
    let mut vmat = DMatrix::zeros(n, n);
    let mut col = 0;
    for a in 0..nt {
        for b in 0..nb {
            vmat[(b * dofs + a, col)] = s[b];
        }
        col += 1;
    }
    for a in 0..nt {
        for k in 1..nb {
            for b in 0..nb {
                vmat[(b * dofs + a, col)] = house[(b, k)];
            }
            col += 1;
        }
    }
    for b in 0..nb {
        for r in nt..dofs {
            vmat[(b * dofs + r, col)] = 1.0;
            col += 1;
        }
    }
    let masses = cell.dof_masses();
    DMatrix::from_fn(n, n, |i, j| vmat[(i, j)] / masses[i].sqrt())
}
