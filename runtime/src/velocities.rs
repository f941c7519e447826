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
use nalgebra::{Const, DMatrix, DVector, DimMin, SMatrix, Vector3};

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
    acoustic_tensor_with_slope(m, e, &Vector3::zeros()).map(|(g, _)| g)
}

/// Γ(ê) as [`acoustic_tensor_exact`] and its derivative along `de` (dΓ/dθ for de = dê/dθ),
/// N/m², both by Cauchy–Binet: the minors are linear in ê (their first column is (ê·r) m),
/// so dΓ_ab = (4/V) Σ_S w_S (M_a(de) M_b(ê) + M_a(ê) M_b(de)) / det D exactly, with no
/// difference quotient.
pub fn acoustic_tensor_with_slope(
    m: &Discrete,
    e: &Vector3<f64>,
    de: &Vector3<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), VelocityError> {
    // The minors on the stack, of the fixed size of each dimension (q rotations, q + 1 for
    // the mixed minors): no allocation per subset, the same determinant formulas.
    match m.dim {
        Dim::Two => cauchy_binet::<2, 1, 2>(m, e, de),
        Dim::Three => cauchy_binet::<3, 3, 4>(m, e, de),
    }
}

/// One spring's row of the long-wave Gram matrix: weight, translational parts (ê·r) m and
/// (de·r) m, rotational part r × m.
struct SpringRow<const T: usize, const Q: usize> {
    w: f64,
    f: [f64; T],
    df: [f64; T],
    g: [f64; Q],
}

/// [`acoustic_tensor_with_slope`] for `T` translations, `Q` rotations and `Q1` = Q + 1.
fn cauchy_binet<const T: usize, const Q: usize, const Q1: usize>(
    m: &Discrete,
    e: &Vector3<f64>,
    de: &Vector3<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), VelocityError>
where
    Const<Q>: DimMin<Const<Q>, Output = Const<Q>>,
    Const<Q1>: DimMin<Const<Q1>, Output = Const<Q1>>,
{
    let (tr, rot) = axes(m.dim);
    debug_assert!(tr.len() == T && rot.len() == Q && Q1 == Q + 1);
    let mut rows: Vec<SpringRow<T, Q>> = Vec::with_capacity(3 * m.contacts.len());
    for c in &m.contacts {
        let (er, der) = (e.dot(&c.r), de.dot(&c.r));
        for (dir, &w) in c.frame.iter().zip(&c.springs) {
            let f: [f64; T] = std::array::from_fn(|a| er * dir[tr[a]]);
            let df: [f64; T] = std::array::from_fn(|a| der * dir[tr[a]]);
            let rm = c.r.cross(dir);
            let g: [f64; Q] = std::array::from_fn(|b| rm[rot[b]]);
            let moves = f.iter().chain(&df).chain(&g).any(|v| *v != 0.0);
            if w != 0.0 && moves {
                rows.push(SpringRow { w, f, df, g });
            }
        }
    }
    let mut det_d = 0.0;
    let mut subset: Vec<usize> = Vec::with_capacity(Q1);
    // det D = Σ_T w_T det(G_T)², |T| = q.
    for_subsets(rows.len(), Q, &mut subset, &mut |t| {
        let g = SMatrix::<f64, Q, Q>::from_fn(|i, j| rows[t[i]].g[j]);
        let w: f64 = t.iter().map(|&r| rows[r].w).product();
        let dt = g.determinant();
        det_d += w * dt * dt;
    });
    if det_d.is_nan() || det_d <= 0.0 {
        return Err(VelocityError::SingularD);
    }
    // Γ_ab = Σ_S w_S det[f_a | G]_S det[f_b | G]_S / det D, |S| = q + 1.
    let mut gamma = SMatrix::<f64, T, T>::zeros();
    let mut slope = SMatrix::<f64, T, T>::zeros();
    for_subsets(rows.len(), Q1, &mut subset, &mut |s| {
        let w: f64 = s.iter().map(|&r| rows[r].w).product();
        let minor = |first: &dyn Fn(&SpringRow<T, Q>) -> f64| {
            SMatrix::<f64, Q1, Q1>::from_fn(|i, j| {
                let row = &rows[s[i]];
                if j == 0 { first(row) } else { row.g[j - 1] }
            })
            .determinant()
        };
        let minors: [f64; T] = std::array::from_fn(|a| minor(&|r| r.f[a]));
        let dminors: [f64; T] = std::array::from_fn(|a| minor(&|r| r.df[a]));
        for a in 0..T {
            for b in 0..T {
                gamma[(a, b)] += w * minors[a] * minors[b];
                slope[(a, b)] += w * (dminors[a] * minors[b] + minors[a] * dminors[b]);
            }
        }
    });
    let scale = 4.0 / (m.volume * det_d);
    let dynamic = |x: SMatrix<f64, T, T>| DMatrix::from_fn(T, T, |i, j| x[(i, j)] * scale);
    Ok((dynamic(gamma), dynamic(slope)))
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
    long_waves_with_slopes(m, direction).map(|w| w.into_iter().map(|(w, _)| w).collect())
}

/// The long-wave branches in direction θ, slowest first, each with dc/dθ, m/s per radian:
/// by Hellmann–Feynman on Γ, dc/dθ = Uᵀ (dΓ/dθ) U / (2ρc) (0 where c = 0), with dΓ/dθ exact
/// ([`acoustic_tensor_with_slope`]). The group velocity at ξ → 0 is c ê + (dc/dθ) ê⊥.
pub fn long_waves_with_slopes(
    m: &Discrete,
    direction: crate::Direction,
) -> Result<Vec<(Wave, f64)>, VelocityError> {
    let t = Tensors::of(m);
    let e = direction.unit();
    let across = Vector3::new(-e.y, e.x, 0.0);
    let (_, beta) = acoustic_tensor(&t, m.dim, &e)?;
    let (gamma, slope) = acoustic_tensor_with_slope(m, &e, &across)?;
    Ok(waves_with_slopes(
        &gamma,
        &slope,
        &beta,
        &e,
        m.dim,
        m.mass / m.volume,
    ))
}

/// [`waves_of`] with each wave's dc/dθ, m/s per radian, from `slope` = dΓ/dθ (in Γ's units):
/// Hellmann–Feynman on Γ, dc/dθ = Uᵀ (dΓ/dθ) U / (2 `inertia` c), 0 where c = 0.
pub fn waves_with_slopes(
    gamma: &DMatrix<f64>,
    slope: &DMatrix<f64>,
    beta: &DMatrix<f64>,
    e: &Vector3<f64>,
    dim: Dim,
    inertia: f64,
) -> Vec<(Wave, f64)> {
    let n = gamma.nrows();
    waves_of(gamma, beta, e, dim, inertia)
        .into_iter()
        .map(|w| {
            let u = &w.mode[..n];
            let dlambda: f64 = (0..n)
                .map(|a| (0..n).map(|b| u[a] * slope[(a, b)] * u[b]).sum::<f64>())
                .sum();
            let dc = if w.velocity > 0.0 {
                dlambda / (2.0 * inertia * w.velocity)
            } else {
                0.0
            };
            (w, dc)
        })
        .collect()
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
