//! Symmetric eigen-solver with high relative accuracy for graded matrices.
//!
//! The dispersion engine solves `A y = λ y` with `A = M^{-1/2} R M^{-1/2}`. At small wave number
//! `A = D B D` is strongly graded (`D = diag(s, …, 1, …)`, `s ~ ξa` down to 1e-8) and a dense
//! QR-type solver only resolves the small (acoustic) eigenvalues to `ε·λ_max` absolutely. Two-sided
//! cyclic Jacobi with the relative stopping criterion of Demmel & Veselić ("Jacobi's method is more
//! accurate than QR", SIAM J. Matrix Anal. Appl. 13, 1992) resolves every eigenvalue of such a
//! matrix to `O(ε·κ(B̃))` relative to itself (`B̃` the unit-diagonal scaling of `A`), independently
//! of the grading; see [`sym_eigen`].

use nalgebra::SMatrix;

/// Eigen-decomposition of a real symmetric matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct SymEigen<const N: usize> {
    /// Eigenvalues, ascending.
    pub values: [f64; N],
    /// Eigenvectors as columns, orthonormal, in the order of `values`.
    pub vectors: SMatrix<f64, N, N>,
    /// Jacobi sweeps used (sweeps that performed at least one rotation; 0 for a diagonal input).
    pub sweeps: u32,
}

/// Failure of [`sym_eigen`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum EigenError {
    /// The off-diagonal part was still not negligible after the maximum number of sweeps.
    #[error("Jacobi eigen-solver did not converge within {sweeps} sweeps")]
    NotConverged {
        /// Sweeps performed before giving up.
        sweeps: u32,
    },
    /// The input had a NaN or infinite entry (or an eigenvalue overflowed `f64`).
    #[error("eigen-solver input contains a NaN or infinite entry (or an eigenvalue overflows f64)")]
    NotFinite,
}

/// Maximum number of Jacobi sweeps before [`EigenError::NotConverged`] is reported.
pub const MAX_SWEEPS: u32 = 30;

/// Relative off-diagonal tolerance: `a_pq` is negligible if `|a_pq| ≤ TOL·sqrt(|a_pp a_qq|)`.
const TOL: f64 = f64::EPSILON;
const TOL2: f64 = TOL * TOL;
/// Beyond `|a_qq − a_pp| > 2^8 |a_pq|` (`|t| < 2^-8`) `t` and `c` are evaluated from short series
/// in `(a_pq/(a_qq − a_pp))²`: one division instead of two divisions and two square roots.
const MODERATE_ANGLE: f64 = 256.0;
/// Beyond `|a_qq − a_pp| > 2^27 |a_pq|` the series reduce to `t = a_pq/(a_qq − a_pp)`, `c = 1`
/// (the neglected terms are below `ε/4` relative).
const SMALL_ANGLE: f64 = 134_217_728.0;
/// Matrices whose largest entry lies outside `[2^-500, 2^500]` are rescaled by an exact power of
/// two so that no intermediate product (`a_pq²`, `a_pp a_qq`, `a_qq − a_pp`) can overflow.
const SAFE_MAX: f64 = pow2(500);
const SAFE_MIN: f64 = pow2(-500);

/// `2^k` for `k` in the normal exponent range, without a call to `powi`.
const fn pow2(k: i32) -> f64 {
    f64::from_bits(((k + 1023) as u64) << 52)
}

/// Two-sided Jacobi with relative stopping criterion.
///
/// Only the lower triangle (with the diagonal) of `a` is read, as in nalgebra's
/// `SymmetricEigen`; every entry must be finite, else [`EigenError::NotFinite`]. Pairs are swept
/// in row-cyclic order; `a_pq` is rotated away unless `|a_pq| ≤ ε·sqrt(|a_pp a_qq|)`, and the
/// iteration stops after the first sweep without a rotation (at most [`MAX_SWEEPS`] rotating
/// sweeps, then [`EigenError::NotConverged`]). Rotations use `t = sign(ζ)/(|ζ| + sqrt(1 + ζ²))`,
/// `ζ = (a_qq − a_pp)/(2 a_pq)` (evaluated as `2a_pq·sign(d)/(|d| + sqrt(d² + 4a_pq²))`,
/// `d = a_qq − a_pp`, or by its Taylor series for `|t| < 2^-8`) and the diagonal updates
/// `a_pp − t a_pq`, `a_qq + t a_pq`.
/// An exactly zero row/column of `a` is never touched by a rotation, so it yields an exact `0.0`
/// eigenvalue with a unit-vector eigenvector.
///
/// # Accuracy
///
/// For `A = D B D` (`D` diagonal, `B` SPD) every eigenvalue is obtained to a relative error of
/// `O(ε·κ(B̃))`, `B̃ = diag(A)^{-1/2} A diag(A)^{-1/2}`, whatever the grading `D` (Demmel–Veselić).
/// That is also the intrinsic limit: perturbing each entry of `A` by ±ε relative moves the
/// exact eigenvalues by ~0.5–1 ε·κ(B̃), so no f64 algorithm does better on such input.
/// Measured against a double-double Jacobi reference (module tests) on `D = diag(s, s, 1)`
/// and `diag(s, s, s, 1, 1, 1)`, `s = 1e-1 … 1e-8`, random `B` with `κ(B)` log-uniform in
/// `[1, 1e6]`: relative error of every eigenvalue ≤ 2.3·ε·κ(B̃) (tests assert ≤ 4·ε·κ(B̃)),
/// i.e. ≤ 1.3e-13 for κ(B̃) ≤ 1e3, ≤ 1.1e-12 for κ(B̃) ≤ 1e4, ≤ 8e-11 at κ(B̃) ≈ 1e6,
/// independent of `s`; on decoupled 2×2 blocks with closed-form eigenvalues ≤ 1.3e-14.
/// nalgebra's `SymmetricEigen` has relative errors of 2e4–8e5 (worst per test) at `s = 1e-8`.
/// Sweeps: 3×3 mean 2.3 (max 3), 6×6 mean 5.3 (max 7). For indefinite or nearly singular
/// matrices relative accuracy is not guaranteed, but the result is backward stable: eigenvalues
/// agree with nalgebra to `1e-13·‖A‖_F` (tests), `V Λ Vᵀ = A` and `Vᵀ V = I` to ~1e-15, and no
/// NaN is ever produced.
///
/// # Performance
///
/// No heap allocation, no trigonometric calls; the 3×3 sweep is unrolled. A rotation costs two
/// square roots and two divisions, or one division once `|t| < 2^-8`; the final sweep only
/// checks. Measured (test profile, opt-level 2, AMD EPYC Zen 4, shared machine, best of 40 runs
/// over 1000 matrices): 3×3 graded (s = 1e-1 … 1e-8, κ(B) ≤ 1e3) 108 ns, 3×3 ungraded SPD
/// 178 ns, 3×3 diagonal 20 ns; 6×6 graded 1.24 µs, ungraded 1.7 µs. nalgebra's fixed-size
/// `SymmetricEigen` on the same inputs: 395 ns, 440 ns, 97 ns; 1.54 µs, 1.83 µs.
pub fn sym_eigen<const N: usize>(a: &SMatrix<f64, N, N>) -> Result<SymEigen<N>, EigenError> {
    jacobi(a, MAX_SWEEPS)
}

/// `|b| ≤ TOL·sqrt(|app·aqq|)`, evaluated without a square root where that is safe. Requires the
/// entries to be at most `~2^500` in magnitude (guaranteed by the rescaling in [`jacobi`]).
#[inline(always)]
pub(crate) fn negligible(b: f64, app: f64, aqq: f64) -> bool {
    let b2 = b * b;
    if b2 >= f64::MIN_POSITIVE {
        // `app·aqq` cannot overflow; if it underflows the test answers "not negligible", which
        // is also the exact answer since then |b| ≥ 2^-511 > TOL·sqrt(|app·aqq|).
        b2 <= TOL2 * (app * aqq).abs()
    } else {
        // `b²` underflowed (or b = 0): use the square-root form, exact in its zero handling.
        b == 0.0 || b.abs() <= TOL * (app.abs().sqrt() * aqq.abs().sqrt())
    }
}

/// One row-cyclic sweep over all pairs `p < q`; returns whether any rotation was applied.
///
/// `m` holds the upper triangle (`m[i][j]`, `i ≤ j`) of the working matrix, `vt[j]` is the
/// `j`-th accumulated eigenvector.
#[inline(always)]
fn sweep<const N: usize>(m: &mut [[f64; N]; N], vt: &mut [[f64; N]; N]) -> bool {
    if N == 3 {
        // Unrolled so that every index is a constant and the arrays stay in registers.
        let r01 = rotate(m, vt, 0, 1);
        let r02 = rotate(m, vt, 0, 2);
        let r12 = rotate(m, vt, 1, 2);
        return r01 | r02 | r12;
    }
    let mut rotated = false;
    for p in 0..N {
        for q in p + 1..N {
            rotated |= rotate(m, vt, p, q);
        }
    }
    rotated
}

/// Annihilates `m[p][q]` (`p < q`) by a Jacobi rotation unless it is negligible; returns
/// whether a rotation was applied.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // index loops over the triangle storage are clearer
fn rotate<const N: usize>(
    m: &mut [[f64; N]; N],
    vt: &mut [[f64; N]; N],
    p: usize,
    q: usize,
) -> bool {
    let b = m[p][q];
    let app = m[p][p];
    let aqq = m[q][q];
    if negligible(b, app, aqq) {
        return false;
    }
    let d = aqq - app;
    let (t, c, s);
    if d.abs() > MODERATE_ANGLE * b.abs() {
        // u = 1/(2ζ), |u| < 2^-8: t = 2u/(1 + sqrt(1 + 4u²)) = u(1 − w + 2w² − 5w³ + …) and
        // c = (1 + t²)^(-1/2) = 1 − w/2 + 11w²/8 − 69w³/16 + … with w = u² ≤ 2^-16 (truncation
        // < 1e-18 relative); for |u| ≤ 2^-27 these are u and 1 to within rounding.
        let u = b / d;
        if d.abs() > SMALL_ANGLE * b.abs() {
            t = u;
            c = 1.0;
        } else {
            let w = u * u;
            let w2 = w * w;
            t = u * ((1.0 - w) + w2 * (2.0 - 5.0 * w));
            c = (1.0 - 0.5 * w) + w2 * (11.0 / 8.0 - (69.0 / 16.0) * w);
        }
        s = t * c;
    } else {
        // Closed form without forming ζ = d/(2b): with r = sqrt(d² + 4b²), h = |d| + r,
        // t = sign(ζ)/(|ζ| + sqrt(1 + ζ²)) = 2b·sign(d)/h and 1 + t² = 2r/h, so
        // c = h/sqrt(2rh), s = 2b·sign(d)/sqrt(2rh). |d| ≤ 2^8 |b| here, so d² + 4b² cannot
        // overflow (entries ≤ 2^502); an exact power-of-two scaling (t, c, s are
        // scale-invariant) keeps it from underflowing.
        let (dd, bb) = if b.abs() < SAFE_MIN {
            (d * SAFE_MAX, b * SAFE_MAX)
        } else {
            (d, b)
        };
        let r = (dd * dd + 4.0 * (bb * bb)).sqrt();
        let h = dd.abs() + r;
        let two_b = if dd < 0.0 { -2.0 * bb } else { 2.0 * bb };
        t = two_b / h;
        let inv_w = 1.0 / (2.0 * r * h).sqrt();
        c = h * inv_w;
        s = two_b * inv_w;
    }
    let tb = t * b;
    m[p][p] = app - tb;
    m[q][q] = aqq + tb;
    m[p][q] = 0.0;
    for r in 0..p {
        let x = m[r][p];
        let y = m[r][q];
        m[r][p] = c * x - s * y;
        m[r][q] = s * x + c * y;
    }
    for r in p + 1..q {
        let x = m[p][r];
        let y = m[r][q];
        m[p][r] = c * x - s * y;
        m[r][q] = s * x + c * y;
    }
    for r in q + 1..N {
        let x = m[p][r];
        let y = m[q][r];
        m[p][r] = c * x - s * y;
        m[q][r] = s * x + c * y;
    }
    let (vp, vq) = two_rows(vt, p, q);
    for k in 0..N {
        let x = vp[k];
        let y = vq[k];
        vp[k] = c * x - s * y;
        vq[k] = s * x + c * y;
    }
    true
}

/// Mutable references to rows `p < q` of `v`.
#[inline(always)]
fn two_rows<const N: usize>(
    v: &mut [[f64; N]; N],
    p: usize,
    q: usize,
) -> (&mut [f64; N], &mut [f64; N]) {
    let (lo, hi) = v.split_at_mut(q);
    (&mut lo[p], &mut hi[0])
}

/// Whether every off-diagonal entry is negligible.
fn converged<const N: usize>(m: &[[f64; N]; N]) -> bool {
    (0..N).all(|p| (p + 1..N).all(|q| negligible(m[p][q], m[p][p], m[q][q])))
}

/// [`sym_eigen`] with an explicit sweep cap.
#[allow(clippy::needless_range_loop)]
fn jacobi<const N: usize>(
    a: &SMatrix<f64, N, N>,
    max_sweeps: u32,
) -> Result<SymEigen<N>, EigenError> {
    // Branch-free scan (`fold` with `&`, not a short-circuiting `all`).
    if !a.iter().fold(true, |ok, x| ok & x.is_finite()) {
        return Err(EigenError::NotFinite);
    }
    // Upper-triangle working copy of the lower triangle of `a`.
    let mut m = [[0.0f64; N]; N];
    let mut amax = 0.0f64;
    for j in 0..N {
        for i in j..N {
            let x = a[(i, j)];
            m[j][i] = x;
            amax = amax.max(x.abs());
        }
    }
    // Exact power-of-two rescaling for extreme magnitudes (never for ordinary inputs).
    let mut unscale = 1.0;
    if amax > SAFE_MAX || (amax < SAFE_MIN && amax > 0.0) {
        let (f, g) = if amax > SAFE_MAX {
            (pow2(-600), pow2(600))
        } else {
            (pow2(600), pow2(-600))
        };
        unscale = g;
        for j in 0..N {
            for i in j..N {
                m[j][i] *= f;
            }
        }
    }

    let mut vt = [[0.0f64; N]; N];
    for (j, row) in vt.iter_mut().enumerate() {
        row[j] = 1.0;
    }

    let mut sweeps = 0u32;
    loop {
        if !sweep(&mut m, &mut vt) {
            break;
        }
        sweeps += 1;
        if sweeps >= max_sweeps {
            if converged(&m) {
                break;
            }
            return Err(EigenError::NotConverged { sweeps });
        }
    }

    let mut diag = [0.0f64; N];
    for (j, v) in diag.iter_mut().enumerate() {
        // `+ 0.0` turns a -0.0 into +0.0.
        *v = m[j][j] * unscale + 0.0;
        if !v.is_finite() {
            return Err(EigenError::NotFinite);
        }
    }
    // Stable ranks, branch-free (N² comparisons; N ≤ 6 in practice), then a gather.
    let mut perm = [0usize; N];
    for j in 0..N {
        let v = diag[j];
        let mut rank = 0usize;
        for (k, &w) in diag.iter().enumerate() {
            rank += usize::from(w < v) + usize::from(k < j && w == v);
        }
        perm[rank] = j;
    }
    let values: [f64; N] = std::array::from_fn(|j| diag[perm[j]]);
    let vectors = SMatrix::<f64, N, N>::from_fn(|i, j| vt[perm[j]][i]);
    Ok(SymEigen {
        values,
        vectors,
        sweeps,
    })
}

#[cfg(test)]
pub(crate) mod tests;
