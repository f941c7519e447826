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
//! # Storage
//! The strict upper triangle, column-major, and the eigenvectors, column-major, each with its
//! real and imaginary parts in separate arrays, the diagonal apart: a rotation's runs of
//! contiguous entries (the rows above p, both eigenvector columns) are updated in vector lanes,
//! compiled for AVX2 where the processor has it (no FMA). Every entry gets the bits of the
//! textbook update of the full Hermitian matrix (module tests).
//!
//! # Performance
//! O(n³) per sweep, heap-allocated, no trigonometric calls. On the Flemish wall's reduced
//! 18 × 18 matrix (six rotating sweeps) about 0.9 M instructions (`point_profile wall` under
//! callgrind), 1.5 M with the full matrix stored row-major; see [`super::BondDispersion`] for
//! the times of the whole solve.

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
    // The strict upper triangle, column-major ((i, j), i < j, at j n + i, so that the entries
    // above a pivot's row are contiguous), real and imaginary parts apart (so that a run of
    // entries is updated in vector lanes), the diagonal apart and real.
    let mut m = Parts::zeros(n * n);
    let mut d: Vec<f64> = (0..n).map(|i| a[(i, i)].re * scale).collect();
    for j in 0..n {
        for i in 0..j {
            let z = a[(i, j)] * scale;
            m.re[j * n + i] = z.re;
            m.im[j * n + i] = z.im;
        }
    }
    // Eigenvectors column-major (column j at j n), so a rotation's two columns are contiguous.
    let mut v = if vectors {
        let mut v = Parts::zeros(n * n);
        (0..n).for_each(|i| v.re[i * n + i] = 1.0);
        v
    } else {
        Parts::zeros(0)
    };
    let sweeps = sweeps(&mut m, &mut d, &mut v, n)?;
    let diag: Vec<f64> = d.iter().map(|d| d / scale + 0.0).collect();
    if diag.iter().any(|d| !d.is_finite()) {
        return Err(EigenError::NotFinite);
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| diag[i].total_cmp(&diag[j]));
    let values = order.iter().map(|&i| diag[i]).collect();
    let vectors = if vectors {
        DMatrix::from_fn(n, n, |k, j| {
            C64::new(v.re[order[j] * n + k], v.im[order[j] * n + k])
        })
    } else {
        DMatrix::zeros(0, 0)
    };
    Ok(HermitianEigen {
        values,
        vectors,
        sweeps,
    })
}

/// yᴴ a y of every column y of `ys` (a Hermitian, as many rows as `ys`; its upper triangle
/// and the real part of its diagonal are read), the Hellmann–Feynman slopes of a point's
/// branches: with a = P + iQ and y = u + iv, the sum Σ_i P_ii |y_i|² plus twice
/// Σ_{i<j} [P_ij (u_i u_j + v_i v_j) + Q_ij (v_i u_j − u_i v_j)], for all columns at once in
/// vector lanes (AVX2 where the processor has it).
pub fn hermitian_forms(a: &DMatrix<C64>, ys: &DMatrix<C64>) -> Vec<f64> {
    let (n, k) = ys.shape();
    assert_eq!(a.shape(), (n, n), "a square matrix of the vectors' length");
    // Row j of the columns' parts at j k.
    let mut u = vec![0.0; n * k];
    let mut v = vec![0.0; n * k];
    for c in 0..k {
        for j in 0..n {
            u[j * k + c] = ys[(j, c)].re;
            v[j * k + c] = ys[(j, c)].im;
        }
    }
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        fn wide(a: &DMatrix<C64>, u: &[f64], v: &[f64], n: usize, k: usize) -> Vec<f64> {
            forms(a, u, v, n, k)
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked on the line above).
            return unsafe { wide(a, &u, &v, n, k) };
        }
    }
    forms(a, &u, &v, n, k)
}

/// The body of [`hermitian_forms`] on the columns' parts `u`, `v` (row j at j k).
#[inline(always)]
fn forms(a: &DMatrix<C64>, u: &[f64], v: &[f64], n: usize, k: usize) -> Vec<f64> {
    let mut out = vec![0.0; k];
    let (mut sr, mut si) = (vec![0.0; k], vec![0.0; k]);
    for i in 0..n {
        let (ui, vi) = (&u[i * k..(i + 1) * k], &v[i * k..(i + 1) * k]);
        sr.iter_mut().for_each(|x| *x = 0.0);
        si.iter_mut().for_each(|x| *x = 0.0);
        for j in i + 1..n {
            let (p, q) = (a[(i, j)].re, a[(i, j)].im);
            let (uj, vj) = (&u[j * k..(j + 1) * k], &v[j * k..(j + 1) * k]);
            for (((r, i), &u), &v) in sr.iter_mut().zip(si.iter_mut()).zip(uj).zip(vj) {
                *r += p * u - q * v;
                *i += p * v + q * u;
            }
        }
        let pii = a[(i, i)].re;
        for (c, o) in out.iter_mut().enumerate() {
            *o += pii * (ui[c] * ui[c] + vi[c] * vi[c]) + 2.0 * (ui[c] * sr[c] + vi[c] * si[c]);
        }
    }
    out
}

/// The cyclic sweeps until one rotates nothing; the rotating sweeps' count. Compiled for AVX2
/// when the processor has it (without FMA: the same operations, so the same bits, either way).
fn sweeps(m: &mut Parts, d: &mut [f64], v: &mut Parts, n: usize) -> Result<u32, EigenError> {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        fn wide(m: &mut Parts, d: &mut [f64], v: &mut Parts, n: usize) -> Result<u32, EigenError> {
            cyclic(m, d, v, n)
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked on the line above).
            return unsafe { wide(m, d, v, n) };
        }
    }
    cyclic(m, d, v, n)
}

/// The body of [`sweeps`].
#[inline(always)]
fn cyclic(m: &mut Parts, d: &mut [f64], v: &mut Parts, n: usize) -> Result<u32, EigenError> {
    let mut sweeps = 0;
    loop {
        let mut rotated = false;
        for p in 0..n {
            for q in p + 1..n {
                rotated |= rotate(m, d, v, n, p, q);
            }
        }
        if !rotated {
            return Ok(sweeps);
        }
        sweeps += 1;
        if sweeps >= MAX_SWEEPS {
            return Err(EigenError::NotConverged { sweeps });
        }
    }
}

/// Complex entries as their real and imaginary parts, each contiguous.
struct Parts {
    re: Vec<f64>,
    im: Vec<f64>,
}

impl Parts {
    fn zeros(len: usize) -> Self {
        Self {
            re: vec![0.0; len],
            im: vec![0.0; len],
        }
    }
}

/// One rotation's coefficients: (x, y) ← (x c − y s w̄, x s + y c w̄).
#[derive(Clone, Copy)]
struct Rotation {
    c: f64,
    s: f64,
    /// s w̄.
    sw: C64,
    /// c w̄.
    cw: C64,
}

impl Rotation {
    /// The rotated pair (x c − y s w̄, x s + y c w̄), each product in num-complex's order of
    /// operations.
    #[inline(always)]
    fn apply(&self, (xr, xi): (f64, f64), (yr, yi): (f64, f64)) -> ((f64, f64), (f64, f64)) {
        let (c, s, sw, cw) = (self.c, self.s, self.sw, self.cw);
        let xp = (
            xr * c - (yr * sw.re - yi * sw.im),
            xi * c - (yr * sw.im + yi * sw.re),
        );
        let yq = (
            xr * s + (yr * cw.re - yi * cw.im),
            xi * s + (yr * cw.im + yi * cw.re),
        );
        (xp, yq)
    }

    /// Rotates two contiguous runs of entries (x in `p`, y in `q`).
    #[inline(always)]
    fn runs(&self, pr: &mut [f64], pi: &mut [f64], qr: &mut [f64], qi: &mut [f64]) {
        let len = pr.len();
        let (pi, qr, qi) = (&mut pi[..len], &mut qr[..len], &mut qi[..len]);
        for k in 0..len {
            let ((a, b), (e, f)) = self.apply((pr[k], pi[k]), (qr[k], qi[k]));
            pr[k] = a;
            pi[k] = b;
            qr[k] = e;
            qi[k] = f;
        }
    }
}

/// Splits `x` into its runs `[p n, p n + len)` and `[q n, q n + len)`, p < q.
fn two_runs(x: &mut [f64], n: usize, p: usize, q: usize, len: usize) -> (&mut [f64], &mut [f64]) {
    let (head, tail) = x.split_at_mut(q * n);
    (&mut head[p * n..p * n + len], &mut tail[..len])
}

/// The rotation (t, c, s) that annihilates a pivot of modulus `babs` between diagonal entries
/// `d` = a_qq − a_pp apart: t = 2|b| sign(d)/(|d| + √(d² + 4|b|²)), 1 + t² = 2r/h, or t = |b|/d,
/// c = 1 once |d| > 1e8 |b|.
#[inline(always)]
pub(super) fn angle(babs: f64, d: f64) -> (f64, f64, f64) {
    if d.abs() > 1e8 * babs {
        let t = babs / d;
        (t, 1.0, t)
    } else {
        let r = d.hypot(2.0 * babs);
        let h = d.abs() + r;
        let two_b = if d < 0.0 { -2.0 * babs } else { 2.0 * babs };
        let inv = 1.0 / (2.0 * r * h).sqrt();
        (two_b / h, h * inv, two_b * inv)
    }
}

/// Annihilates the entry (p, q), p < q, unless negligible; returns whether it rotated. `m` is
/// the strict upper triangle ((i, j), i < j, at j n + i), `d` the diagonal, `v` the accumulated
/// eigenvectors (column j at j n; may be empty).
///
/// The entries below the diagonal are the conjugates of those stored, and conj(x c − y s w̄) =
/// x̄ c − ȳ s w bit for bit (negation is exact), so each stored entry gets exactly the value a
/// full Hermitian update would give it.
#[inline(always)]
fn rotate(m: &mut Parts, d: &mut [f64], v: &mut Parts, n: usize, p: usize, q: usize) -> bool {
    assert!(p < q && q < n, "a pair of the matrix");
    let b = C64::new(m.re[q * n + p], m.im[q * n + p]);
    let babs = b.re.hypot(b.im);
    let app = d[p];
    let aqq = d[q];
    if babs == 0.0 || babs <= f64::EPSILON * (app.abs().sqrt() * aqq.abs().sqrt()) {
        return false;
    }
    let w = b / babs;
    let wc = w.conj();
    let (t, c, s) = angle(babs, aqq - app);
    let rot = Rotation {
        c,
        s,
        sw: wc * s,
        cw: wc * c,
    };
    // r < p: (r, p) and (r, q) both stored, contiguous in their columns.
    {
        let (pr, qr) = two_runs(&mut m.re, n, p, q, p);
        let (pi, qi) = two_runs(&mut m.im, n, p, q, p);
        rot.runs(pr, pi, qr, qi);
    }
    // p < r < q: (r, p) is stored as (p, r) in column r, (r, q) in column q.
    {
        let (re_head, re_tail) = m.re.split_at_mut(q * n);
        let (im_head, im_tail) = m.im.split_at_mut(q * n);
        let columns = re_head[(p + 1) * n..]
            .chunks_exact_mut(n)
            .zip(im_head[(p + 1) * n..].chunks_exact_mut(n));
        let in_q = re_tail[p + 1..q].iter_mut().zip(&mut im_tail[p + 1..q]);
        for ((cr, ci), (yr, yi)) in columns.zip(in_q) {
            let (xp, yq) = rot.apply((cr[p], -ci[p]), (*yr, *yi));
            (cr[p], ci[p]) = (xp.0, -xp.1);
            (*yr, *yi) = yq;
        }
    }
    // r > q: both stored as (p, r) and (q, r) in column r.
    let columns = m.re[(q + 1) * n..]
        .chunks_exact_mut(n)
        .zip(m.im[(q + 1) * n..].chunks_exact_mut(n));
    for (cr, ci) in columns {
        let (xp, yq) = rot.apply((cr[p], -ci[p]), (cr[q], -ci[q]));
        (cr[p], ci[p]) = (xp.0, -xp.1);
        (cr[q], ci[q]) = (yq.0, -yq.1);
    }
    d[p] = app - t * babs;
    d[q] = aqq + t * babs;
    m.re[q * n + p] = 0.0;
    m.im[q * n + p] = 0.0;
    if !v.re.is_empty() {
        let (pr, qr) = two_runs(&mut v.re, n, p, q, n);
        let (pi, qi) = two_runs(&mut v.im, n, p, q, n);
        rot.runs(pr, pi, qr, qi);
    }
    true
}

#[cfg(test)]
mod tests;
