//! Long waves of a cell (DERIVATION.md §8 "Long waves"): the acoustic tensor with every
//! internal DOF condensed out, the acoustic velocities and modes, the optical frequencies at
//! ξ = 0, and the pair tensors (the Taylor coefficients of H(ξ) at ξ = 0).
//!
//! With the ISC phases expanded at ξ = 0, H = H0 + H1 + H2 + …, H1 = iξ G (G real,
//! antisymmetric: Σ_γ (ê·d)(k^{ij} at (i, j) − k^{ji} at (j, i))) and H2 = ξ² H2' (H2' =
//! −½ Σ_γ (ê·d)² (k^{ij} at (i, j) + k^{ji} at (j, i))). With T the rigid translation (u_b = U
//! on every block, unnormalised) and Q the M-orthonormal complement of [`super::bloch`]:
//!
//! ```text
//! Γ/ξ² = Tᵀ H2' T − F (QᵀH0Q)⁻¹ Fᵀ,   F = Tᵀ G Q,   ω² (Σ m_b) U = Γ U
//! ```
//!
//! Tᵀ H2' T = Σ_γ (ê·d)² K is formed per contact (no cancellation). The internal DOFs ride
//! along as x = T U + iξ β, β = Q (QᵀH0Q)⁻¹ Fᵀ U (for one block β is the rotation amplitude
//! of [`crate::velocities`], θ = iξβ).

use super::BondError;
use super::bloch::Bloch;
use super::cell::Cell;
use super::hermitian::{C64, hermitian_eigen};
use super::solve::shares;
use crate::direction::Direction;
use crate::label::{Label, dominant};
use crate::velocities::Wave;
use nalgebra::{DMatrix, Vector3};

/// The acoustic tensor Γ(ξ)/ξ² in direction ê over the kept translations, N·m (the cell
/// volume times the one-block Γ of [`crate::velocities::acoustic_tensor`], N/m²).
pub fn acoustic_tensor(cell: &Cell, direction: Direction) -> Result<DMatrix<f64>, BondError> {
    let bloch = Bloch::new(cell)?;
    Ok(condensed(&bloch, &direction.unit())?.0)
}

/// Γ/ξ² (N·m) and the map U ↦ β (n_dof × nt, m).
fn condensed(bloch: &Bloch, e: &Vector3<f64>) -> Result<(DMatrix<f64>, DMatrix<f64>), BondError> {
    condensed_with_slope(bloch, e, &Vector3::zeros()).map(|c| (c.gamma, c.beta))
}

/// The condensed long-wave quantities of one direction.
struct Condensed {
    /// Γ/ξ², N·m.
    gamma: DMatrix<f64>,
    /// The map U ↦ β (n_dof × nt), m.
    beta: DMatrix<f64>,
    /// d(Γ/ξ²) along the given `de`, N·m.
    slope: DMatrix<f64>,
}

/// Γ/ξ² and β as [`condensed`], and the derivative of Γ/ξ² along `de` (dΓ/dθ for
/// de = dê/dθ), N·m, exactly: Tᵀ H2' T is quadratic in ê per contact and F = Tᵀ G Q linear,
/// so d(Γ/ξ²) = d(TᵀH2'T) − dF Z − (dF Z)ᵀ with Z = (QᵀH0Q)⁻¹ Fᵀ.
fn condensed_with_slope(
    bloch: &Bloch,
    e: &Vector3<f64>,
    de: &Vector3<f64>,
) -> Result<Condensed, BondError> {
    let n = bloch.masses.len();
    let (nt, dofs) = (bloch.nt, bloch.dofs);
    let mut g = DMatrix::<f64>::zeros(n, n);
    let mut dg = DMatrix::<f64>::zeros(n, n);
    let mut tt = DMatrix::<f64>::zeros(nt, nt);
    let mut dtt = DMatrix::<f64>::zeros(nt, nt);
    for c in &bloch.contacts {
        let (ed, ded) = (e.dot(&c.d), de.dot(&c.d));
        let k_ij = &c.k_ij_rest + &c.k_ij_lever;
        for r in 0..dofs {
            for s in 0..dofs {
                let (i, j) = (c.from * dofs + r, c.to * dofs + s);
                g[(i, j)] += ed * k_ij[(r, s)];
                g[(j, i)] -= ed * k_ij[(r, s)];
                dg[(i, j)] += ded * k_ij[(r, s)];
                dg[(j, i)] -= ded * k_ij[(r, s)];
            }
        }
        tt += &c.k_tt * (ed * ed);
        dtt += &c.k_tt * (2.0 * ed * ded);
    }
    let t = DMatrix::from_fn(n, nt, |i, a| f64::from(u8::from(i % dofs == a)));
    let q = bloch.w.columns(nt, n - nt).into_owned();
    let q0 = bloch.a0.view((nt, nt), (n - nt, n - nt)).into_owned();
    let f = t.transpose() * &g * &q;
    let df = t.transpose() * &dg * &q;
    let chol = q0.cholesky().ok_or(BondError::Mechanism)?;
    let z = chol.solve(&f.transpose()); // (QᵀH0Q)⁻¹ Fᵀ
    let gamma = &tt - &f * &z;
    let gamma = (&gamma + gamma.transpose()) * 0.5;
    let dfz = &df * &z;
    let slope = &dtt - &dfz - dfz.transpose();
    let slope = (&slope + slope.transpose()) * 0.5;
    Ok(Condensed {
        gamma,
        beta: &q * z,
        slope,
    })
}

/// Effective density Σ m_b / cell volume, kg/m³.
pub fn rho_eff(cell: &Cell) -> f64 {
    cell.total_mass() / cell.volume
}

/// The acoustic branches in direction θ, slowest first: velocity c = √(λ(Γ/ξ²)/Σm_b) m/s,
/// label p, s (3D: f), and mode = the unit translation U (nt values, largest component
/// positive) followed by β over every DOF of the cell, block after block (n_dof values, m;
/// x = T U + iξ β: the relative translations and rotations that ride along). For one block
/// the translation entries of β are zero and its rotation entries equal
/// [`crate::velocities::long_waves`]'s β.
pub fn long_waves(cell: &Cell, direction: Direction) -> Result<Vec<Wave>, BondError> {
    let bloch = Bloch::new(cell)?;
    let e = direction.unit();
    let (gamma, beta) = condensed(&bloch, &e)?;
    Ok(crate::velocities::waves_of(
        &gamma,
        &beta,
        &e,
        cell.dim,
        bloch.total_mass,
    ))
}

/// The acoustic branches of [`long_waves`] from a built `bloch` of the cell, each with dc/dθ,
/// m/s per radian (exact: [`crate::velocities::waves_with_slopes`] on d(Γ/ξ²)/dθ). The
/// group velocity at ξ → 0 is c ê + (dc/dθ) ê⊥.
pub(crate) fn long_waves_with_slopes(
    bloch: &Bloch,
    dim: crate::discrete::Dim,
    direction: Direction,
) -> Result<Vec<(Wave, f64)>, BondError> {
    let e = direction.unit();
    let across = Vector3::new(-e.y, e.x, 0.0);
    let c = condensed_with_slope(bloch, &e, &across)?;
    Ok(crate::velocities::waves_with_slopes(
        &c.gamma,
        &c.slope,
        &c.beta,
        &e,
        dim,
        bloch.total_mass,
    ))
}

/// The optical branches at ξ = 0, ascending: ω (rad/s) from the eigenvalues of
/// (QᵀH0Q, QᵀMQ), labelled r, t or o by the dominant kinetic-energy share. For one block these
/// are [`crate::velocities::spin_frequencies`] (Eq. 8).
pub fn optical_frequencies(cell: &Cell) -> Result<Vec<(f64, Label)>, BondError> {
    Ok(optical_modes(cell)?
        .into_iter()
        .map(|(w, x)| (w, dominant(&shares(cell, &x, &Vector3::x()))))
        .collect())
}

/// The optical branches at ξ = 0, ascending: ω (rad/s) and the mode over every DOF of the cell.
fn optical_modes(cell: &Cell) -> Result<Vec<(f64, Vec<C64>)>, BondError> {
    let bloch = Bloch::new(cell)?;
    let n = bloch.masses.len();
    let nt = bloch.nt;
    let q0 = bloch
        .a0
        .view((nt, nt), (n - nt, n - nt))
        .map(|v| C64::new(v, 0.0));
    let eig = hermitian_eigen(&q0, true)?;
    let q = bloch.w.columns(nt, n - nt);
    Ok(eig
        .values
        .iter()
        .enumerate()
        .map(|(k, &l)| {
            let x: Vec<C64> = (0..n)
                .map(|i| (0..n - nt).map(|j| eig.vectors[(j, k)] * q[(i, j)]).sum())
                .collect();
            (l.max(0.0).sqrt(), x)
        })
        .collect())
}

/// The spin frequency of a cell, rad/s: the optical branch at ξ = 0 closest to every block
/// rotating alike about z (largest M-weighted overlap with that rigid-rotation field). For one
/// block it is Eq. 8's ω_spin; a supercell gives the same, not its folded rotations.
pub fn spin_frequency(cell: &Cell) -> Result<f64, BondError> {
    rotation_frequency(cell, 2)
}

/// The optical branch at ξ = 0 closest to every block rotating alike about axis `axis`
/// (0, 1, 2: x, y, z; largest M-weighted overlap with that rigid-rotation field), rad/s: the
/// cut-off of the dampers on that axis. An error if the cell does not keep that rotation.
pub fn rotation_frequency(cell: &Cell, axis: usize) -> Result<f64, BondError> {
    let dofs = crate::discrete::dof_map(cell.dim);
    let Some(rz) = dofs.iter().position(|&g| g == 3 + axis) else {
        return Err(BondError::NoBlocks);
    };
    let masses = cell.dof_masses();
    let overlap = |x: &[C64]| {
        let (mut dot, mut norm, mut rot) = (C64::new(0.0, 0.0), 0.0, 0.0);
        for (i, (v, m)) in x.iter().zip(&masses).enumerate() {
            norm += m * v.norm_sqr();
            if i % dofs.len() == rz {
                dot += v * *m;
                rot += m;
            }
        }
        dot.norm_sqr() / (norm * rot).max(f64::MIN_POSITIVE)
    };
    optical_modes(cell)?
        .into_iter()
        .map(|(w, x)| (overlap(&x), w))
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, w)| w)
        .ok_or(BondError::NoBlocks)
}

/// The Taylor coefficients of one block pair's part of H(ξ) at ξ = 0 (ISC):
/// H_ab(ξ) = h0 + i Σ_k ξ_k `h1[k]` + Σ_kl ξ_k ξ_l `h2[k][l]` + O(ξ³), each dofs × dofs over the
/// kept DOFs of a (rows) and b (columns); units N/m (translation–translation), N
/// (translation–rotation), N·m (rotation–rotation), times m for h1 and m² for h2. For one
/// block h0, h1, h2 are V d, V q, V (c, v) of DERIVATION.md §5 in matrix form.
#[derive(Clone, Debug, PartialEq)]
pub struct PairTensor {
    /// Block a (rows).
    pub from: usize,
    /// Block b (columns).
    pub to: usize,
    /// 0th order.
    pub h0: DMatrix<f64>,
    /// 1st order, the coefficient of i ξ_k.
    pub h1: [DMatrix<f64>; 3],
    /// 2nd order, the coefficient of ξ_k ξ_l (symmetric in k, l).
    pub h2: [[DMatrix<f64>; 3]; 3],
}

/// The pair tensors of every ordered block pair (a, b), a-major.
pub fn pair_tensors(cell: &Cell) -> Result<Vec<PairTensor>, BondError> {
    let bloch = Bloch::new(cell)?;
    let nb = cell.blocks.len();
    let dofs = bloch.dofs;
    let zero = || DMatrix::<f64>::zeros(dofs, dofs);
    let mut out: Vec<PairTensor> = (0..nb * nb)
        .map(|ab| PairTensor {
            from: ab / nb,
            to: ab % nb,
            h0: bloch
                .h0
                .view(((ab / nb) * dofs, (ab % nb) * dofs), (dofs, dofs))
                .into_owned(),
            h1: std::array::from_fn(|_| zero()),
            h2: std::array::from_fn(|_| std::array::from_fn(|_| zero())),
        })
        .collect();
    for c in &bloch.contacts {
        let k_ij = &c.k_ij_rest + &c.k_ij_lever;
        let k_ji = k_ij.transpose();
        let (ij, ji) = (c.from * nb + c.to, c.to * nb + c.from);
        for k in 0..3 {
            out[ij].h1[k] += &k_ij * c.d[k];
            out[ji].h1[k] -= &k_ji * c.d[k];
            for l in 0..3 {
                let s = -0.5 * c.d[k] * c.d[l];
                out[ij].h2[k][l] += &k_ij * s;
                out[ji].h2[k][l] += &k_ji * s;
            }
        }
    }
    Ok(out)
}
