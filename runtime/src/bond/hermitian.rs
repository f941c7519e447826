//! A dynamic-size cyclic Jacobi eigen-solver for complex Hermitian matrices with the relative
//! stopping criterion of Demmel & Veselić, the complex counterpart of [`crate::eigen`].
//!
//! Each rotation first turns the pivot a_pq real by a diagonal phase (D = diag(1, w̄) on p, q,
//! a_pq = |a_pq| w) and then applies the real Jacobi rotation of [`crate::eigen`], so the
//! unitary J = D G acts on columns p, q as
//!
//! ```text
//! col_p ← c col_p − s w̄ col_q        col_q ← s col_p + c w̄ col_q
//! ```
//!
//! with t = sign(ζ)/(|ζ| + √(1 + ζ²)), ζ = (a_qq − a_pp)/(2|a_pq|), c = 1/√(1 + t²), s = t c.
//! A pivot is left alone when |a_pq| ≤ ε √|a_pp a_qq|; an exactly zero row and column is never
//! rotated, so it keeps an exact 0 eigenvalue.
//!
//! # Accuracy
//! For a graded Hermitian positive semi-definite A = D B D (D diagonal) every eigenvalue is
//! found to O(ε κ(B̃)) relative to itself, B̃ the unit-diagonal scaling of A, whatever the
//! grading — the property the Bloch solve needs at small ξ, where the acoustic rows are O(ξ).
//!
//! # Performance
//! O(n³) per sweep, heap-allocated, no trigonometric calls; the whole Bloch solve it serves
//! takes about 14 µs at n = 3 and 100 µs at n = 12 (see [`super::BondDispersion`]).

use crate::eigen::EigenError;
use nalgebra::{Complex, DMatrix};

/// A complex number, f64 parts.
pub type C64 = Complex<f64>;

/// Eigen-decomposition of a Hermitian matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct HermitianEigen {
    /// Eigenvalues, ascending (the unit of the matrix).
    pub values: Vec<f64>,
    /// Unitary eigenvectors as columns in the order of `values` (empty unless asked for).
    pub vectors: DMatrix<C64>,
    /// Sweeps that performed at least one rotation.
    pub sweeps: u32,
}

/// The most rotating sweeps before [`EigenError::NotConverged`].
pub const MAX_SWEEPS: u32 = 60;

/// Eigenvalues (and, if `vectors`, eigenvectors) of the Hermitian matrix `a` (its upper
/// triangle and the real part of its diagonal are read). Every entry must be finite, else
/// [`EigenError::NotFinite`].
pub fn hermitian_eigen(a: &DMatrix<C64>, vectors: bool) -> Result<HermitianEigen, EigenError> {
    let n = a.nrows();
    if a.ncols() != n || !a.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
        return Err(EigenError::NotFinite);
    }
    // Exact power-of-two scaling to a largest entry near 1 (no overflow in |a_pq|², d²).
    let amax = a
        .iter()
        .fold(0.0f64, |m, z| m.max(z.re.abs()).max(z.im.abs()));
    let scale = if amax > 0.0 {
        2f64.powi(-(amax.log2().round() as i32))
    } else {
        1.0
    };
    let mut m = vec![C64::new(0.0, 0.0); n * n];
    for i in 0..n {
        m[i * n + i] = C64::new(a[(i, i)].re * scale, 0.0);
        for j in i + 1..n {
            let z = a[(i, j)] * scale;
            m[i * n + j] = z;
            m[j * n + i] = z.conj();
        }
    }
    let mut v = if vectors {
        let mut v = vec![C64::new(0.0, 0.0); n * n];
        (0..n).for_each(|i| v[i * n + i] = C64::new(1.0, 0.0));
        v
    } else {
        Vec::new()
    };
    let mut sweeps = 0;
    loop {
        let mut rotated = false;
        for p in 0..n {
            for q in p + 1..n {
                rotated |= rotate(&mut m, &mut v, n, p, q);
            }
        }
        if !rotated {
            break;
        }
        sweeps += 1;
        if sweeps >= MAX_SWEEPS {
            return Err(EigenError::NotConverged { sweeps });
        }
    }
    let diag: Vec<f64> = (0..n).map(|i| m[i * n + i].re / scale + 0.0).collect();
    if diag.iter().any(|d| !d.is_finite()) {
        return Err(EigenError::NotFinite);
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| diag[i].total_cmp(&diag[j]));
    let values = order.iter().map(|&i| diag[i]).collect();
    let vectors = if vectors {
        DMatrix::from_fn(n, n, |k, j| v[k * n + order[j]])
    } else {
        DMatrix::zeros(0, 0)
    };
    Ok(HermitianEigen {
        values,
        vectors,
        sweeps,
    })
}

/// Annihilates m[p][q] unless negligible; returns whether it rotated. `m` is the full
/// Hermitian matrix (row-major), `v` the accumulated eigenvectors (row-major, may be empty).
fn rotate(m: &mut [C64], v: &mut [C64], n: usize, p: usize, q: usize) -> bool {
    let b = m[p * n + q];
    let babs = b.re.hypot(b.im);
    let app = m[p * n + p].re;
    let aqq = m[q * n + q].re;
    if babs == 0.0 || babs <= f64::EPSILON * (app.abs().sqrt() * aqq.abs().sqrt()) {
        return false;
    }
    let w = b / babs;
    let wc = w.conj();
    let d = aqq - app;
    let (t, c, s);
    if d.abs() > 1e8 * babs {
        t = babs / d;
        c = 1.0;
        s = t;
    } else {
        // t = 2|b| sign(d)/(|d| + √(d² + 4|b|²)), 1 + t² = 2r/h.
        let r = d.hypot(2.0 * babs);
        let h = d.abs() + r;
        let two_b = if d < 0.0 { -2.0 * babs } else { 2.0 * babs };
        t = two_b / h;
        let inv = 1.0 / (2.0 * r * h).sqrt();
        c = h * inv;
        s = two_b * inv;
    }
    let sw = wc * s;
    let cw = wc * c;
    for r in 0..n {
        if r == p || r == q {
            continue;
        }
        let x = m[r * n + p];
        let y = m[r * n + q];
        let xp = x * c - y * sw;
        let yq = x * s + y * cw;
        m[r * n + p] = xp;
        m[r * n + q] = yq;
        m[p * n + r] = xp.conj();
        m[q * n + r] = yq.conj();
    }
    m[p * n + p] = C64::new(app - t * babs, 0.0);
    m[q * n + q] = C64::new(aqq + t * babs, 0.0);
    m[p * n + q] = C64::new(0.0, 0.0);
    m[q * n + p] = C64::new(0.0, 0.0);
    if !v.is_empty() {
        for k in 0..n {
            let x = v[k * n + p];
            let y = v[k * n + q];
            v[k * n + p] = x * c - y * sw;
            v[k * n + q] = x * s + y * cw;
        }
    }
    true
}
