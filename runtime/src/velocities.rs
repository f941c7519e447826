//! Long-wave properties (ξ → 0, common to every model of order ≥ 2 and to ISC): the acoustic
//! tensor with the rotations condensed out, p and s velocities with mode shapes, and the spin
//! frequencies (rotational branches at ξ = 0).
//!
//! Γ(ê) = c:êê − (q·ê) d⁻¹ (q·ê)ᵀ, ρ c² U = Γ U; the rotation that rides along is
//! θ = iξ d⁻¹ (q·ê)ᵀ U (convention e^{+iξ·x}).
//!
//! # Accuracy
//! The subtraction in Γ cancels badly when the rotation is stiff against shear (small η γ²: at
//! a2/a1 = 0.05 and h/k = 1e-4 about six digits). [`long_waves`] therefore forms Γ without any
//! subtraction: the long-wave matrix is a Gram matrix FᵀWF over the springs (one row per face
//! direction n, t, s: translations (ê·r) m, rotations r × m, weight 4 b_t b_s k or h), so by
//! Cauchy–Binet Γ_ab = (4/V) Σ_S w_S det F_S(a, θ) det F_S(b, θ) / Σ_T w_T det F_T(θ)², sums of
//! products of minors of the geometry. [`acoustic_tensor`] is the plain formula, kept as the
//! reference it is tested against.

use crate::discrete::{Dim, Discrete};
use crate::label::Label;
use crate::tensors::Tensors;
use nalgebra::{DMatrix, DVector, Vector3};

/// One long-wave (acoustic) branch in a direction.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Wave {
    /// p, s (in-plane) or f (out-of-plane, 3D).
    pub label: Label,
    /// Phase velocity as ξ → 0, m/s.
    pub velocity: f64,
    /// Mode {translations…, β…}: translations as a unit vector (largest component positive)
    /// and β with θ = iξ β (per rotational DOF), m.
    pub mode: Vec<f64>,
}

/// Why long-wave properties cannot be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum VelocityError {
    /// d (the rotational stiffness) is singular: rotations cannot be condensed.
    #[error("the rotational stiffness d is singular; rotations cannot be condensed out")]
    SingularD,
}

/// The kept translation axes and rotation axes of a dimension (from the one DOF map, in spec).
fn axes(dim: Dim) -> (Vec<usize>, Vec<usize>) {
    (dim.translations().collect(), dim.rotations().collect())
}

/// Unit direction of angle θ (radians) from x in the x–y plane.
pub fn direction(theta: f64) -> Vector3<f64> {
    let (s, c) = theta.sin_cos();
    Vector3::new(c, s, 0.0)
}

/// The condensed acoustic tensor Γ(ê) over translational DOFs, N/m², and d⁻¹(q·ê)ᵀ.
pub fn acoustic_tensor(
    t: &Tensors,
    dim: Dim,
    e: &Vector3<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), VelocityError> {
    let (tr, rot) = axes(dim);
    let space = &tr;
    let mut cee = DMatrix::zeros(tr.len(), tr.len());
    let mut qe = DMatrix::zeros(tr.len(), rot.len());
    let mut d = DMatrix::zeros(rot.len(), rot.len());
    for (ai, &a) in tr.iter().enumerate() {
        for (bi, &b) in tr.iter().enumerate() {
            for &i in space {
                for &j in space {
                    cee[(ai, bi)] += t.c[i][a][j][b] * e[i] * e[j];
                }
            }
        }
        for (bi, &b) in rot.iter().enumerate() {
            for &i in space {
                qe[(ai, bi)] += t.q[a][i][b] * e[i];
            }
        }
    }
    for (ai, &a) in rot.iter().enumerate() {
        for (bi, &b) in rot.iter().enumerate() {
            d[(ai, bi)] = t.d[a][b];
        }
    }
    let chol = d.cholesky().ok_or(VelocityError::SingularD)?;
    let beta = chol.solve(&qe.transpose());
    let gamma = &cee - &qe * &beta;
    Ok(((&gamma + gamma.transpose()) * 0.5, beta))
}

/// Γ(ê) by Cauchy–Binet over the springs (see the module's accuracy note), N/m².
pub fn acoustic_tensor_exact(
    m: &Discrete,
    e: &Vector3<f64>,
) -> Result<DMatrix<f64>, VelocityError> {
    let (tr, rot) = axes(m.dim);
    let q = rot.len();
    // Spring rows: weight, translational part (ê·r) m, rotational part r × m.
    let mut rows: Vec<(f64, Vec<f64>, Vec<f64>)> = Vec::new();
    for c in &m.contacts {
        let er = e.dot(&c.r);
        for (dir, &w) in c.frame.iter().zip(&c.springs) {
            let f: Vec<f64> = tr.iter().map(|&a| er * dir[a]).collect();
            let rm = c.r.cross(dir);
            let g: Vec<f64> = rot.iter().map(|&b| rm[b]).collect();
            if w != 0.0 && (f.iter().any(|v| *v != 0.0) || g.iter().any(|v| *v != 0.0)) {
                rows.push((w, f, g));
            }
        }
    }
    let mut gamma = DMatrix::zeros(tr.len(), tr.len());
    let mut det_d = 0.0;
    let mut subset: Vec<usize> = Vec::new();
    // det D = Σ_T w_T det(G_T)², |T| = q.
    for_subsets(rows.len(), q, &mut subset, &mut |t| {
        let mut g = DMatrix::zeros(q, q);
        let mut w = 1.0;
        for (i, &r) in t.iter().enumerate() {
            w *= rows[r].0;
            for j in 0..q {
                g[(i, j)] = rows[r].2[j];
            }
        }
        let dt = g.determinant();
        det_d += w * dt * dt;
    });
    if det_d.is_nan() || det_d <= 0.0 {
        return Err(VelocityError::SingularD);
    }
    // Γ_ab = Σ_S w_S det[f_a | G]_S det[f_b | G]_S / det D, |S| = q + 1.
    for_subsets(rows.len(), q + 1, &mut subset, &mut |s| {
        let mut w = 1.0;
        for &r in s {
            w *= rows[r].0;
        }
        let minors: Vec<f64> = (0..tr.len())
            .map(|a| {
                let mut mm = DMatrix::zeros(q + 1, q + 1);
                for (i, &r) in s.iter().enumerate() {
                    mm[(i, 0)] = rows[r].1[a];
                    for j in 0..q {
                        mm[(i, j + 1)] = rows[r].2[j];
                    }
                }
                mm.determinant()
            })
            .collect();
        for a in 0..tr.len() {
            for b in 0..tr.len() {
                gamma[(a, b)] += w * minors[a] * minors[b];
            }
        }
    });
    Ok(gamma * (4.0 / (m.volume * det_d)))
}

fn for_subsets(n: usize, k: usize, cur: &mut Vec<usize>, f: &mut dyn FnMut(&[usize])) {
    if cur.len() == k {
        f(cur);
        return;
    }
    let start = cur.last().map_or(0, |l| l + 1);
    for i in start..n {
        if n - i < k - cur.len() {
            break;
        }
        cur.push(i);
        for_subsets(n, k, cur, f);
        cur.pop();
    }
}

/// The long-wave branches in direction θ, slowest first.
pub fn long_waves(m: &Discrete, direction: crate::Direction) -> Result<Vec<Wave>, VelocityError> {
    let t = Tensors::of(m);
    let e = direction.unit();
    let (_, beta) = acoustic_tensor(&t, m.dim, &e)?;
    let gamma = acoustic_tensor_exact(m, &e)?;
    Ok(waves_of(&gamma, &beta, &e, m.dim, m.mass / m.volume))
}

/// The long-wave branches of an acoustic tensor Γ (translations × translations) with the
/// amplitudes β = B U that ride along, slowest first: velocity √(λ/`inertia`) (ρ for Γ in N/m²;
/// the cell's mass for Γ/ξ² of a cell), the label p, s or f by polarisation, and the mode U
/// (a unit vector, largest component positive) followed by β. λ is the Rayleigh quotient of the
/// eigenvector, to the accuracy of Γ's entries.
pub fn waves_of(
    gamma: &DMatrix<f64>,
    beta: &DMatrix<f64>,
    e: &Vector3<f64>,
    dim: Dim,
    inertia: f64,
) -> Vec<Wave> {
    let eig = gamma.clone().symmetric_eigen();
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let mut waves = Vec::new();
    for i in order {
        let mut u: DVector<f64> = eig.eigenvectors.column(i).into_owned();
        let big = u
            .iter()
            .copied()
            .fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a });
        if big < 0.0 {
            u = -u;
        }
        let lambda = (u.transpose() * gamma * &u)[(0, 0)].max(0.0);
        let b = beta * &u;
        let along: f64 = (0..u.len()).map(|k| u[k] * e[k]).sum::<f64>().abs();
        let label = if dim == Dim::Three && u[2].abs() > 0.5_f64.sqrt() {
            Label::F
        } else if along * along > 0.5 {
            Label::P
        } else {
            Label::S
        };
        waves.push(Wave {
            label,
            velocity: (lambda / inertia).sqrt(),
            mode: u.iter().chain(b.iter()).map(|v| v + 0.0).collect(),
        });
    }
    waves
}

/// Spin frequencies, rad/s: the rotational branches at ξ = 0, ω² = eig(V d, I); in 2D the one
/// of Eq. 8.
pub fn spin_frequencies(m: &Discrete) -> Vec<f64> {
    let t = Tensors::of(m);
    let (_, rot) = axes(m.dim);
    let n = rot.len();
    let mut a = DMatrix::zeros(n, n);
    for (i, &p) in rot.iter().enumerate() {
        for (j, &q) in rot.iter().enumerate() {
            a[(i, j)] = m.volume * t.d[p][q] / (m.inertia[p] * m.inertia[q]).sqrt();
        }
    }
    let mut w: Vec<f64> = a
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .map(|l| l.max(0.0).sqrt())
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

/// The in-plane spin frequency (rotation about z), rad/s.
pub fn spin_frequency(m: &Discrete) -> f64 {
    let t = Tensors::of(m);
    (m.volume * t.d[2][2] / m.inertia[2]).sqrt()
}
