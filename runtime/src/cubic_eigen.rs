//! A fast 3×3 symmetric eigen-solve from the characteristic cubic, certified a posteriori by a
//! root-inclusion theorem, with the Jacobi solver of [`crate::eigen`] as its fallback.
//!
//! # Method
//!
//! The coefficients of `det(λI − A) = λ³ − t λ² + m λ − d` are formed from the entries as sums
//! of principal minors (`m`) and the six-term determinant (`d`). On the graded matrices of the
//! dispersion engine (`A = D B D`, translations `~ξ²`, coupling `~ξ`, rotation `~1`) each
//! coefficient then carries only the cancellation that is inherent in the entries (the Schur
//! complement of the rotation), never a subtraction of `O(1)` numbers for an `O(ξ⁴)` result.
//! The largest root (the spin branch) is found by Halley's iteration from one secular step
//! `c + bᵀ(c − T)⁻¹b` (c = a₂₂, b the coupling, T the translation block; Gershgorin's bound
//! where the rotation diagonal does not dominate); the other two are the roots of `z² − s z + q` with `q = d/λ₃` and
//! `s = (m − q)/λ₃` (no cancellation for a positive definite matrix), the smaller one as
//! `q/λ_big`. Every step keeps each root to a relative error of `O(ε)` times the conditioning of
//! its coefficients, whatever the grading.
//!
//! Eigenvectors: for each root `z`, the largest column of the adjugate of `A − zI` (the largest
//! of the three cross products of its rows). On a graded matrix that is the Schur-complement null vector (translations from
//! the 2×2 condensed block, rotation by back-substitution), accurate componentwise to
//! `O(ε)·κ/gap`.
//!
//! # Certificate
//!
//! Braess–Hadeler (a Gershgorin theorem for polynomials): for a monic cubic `p` and distinct
//! `z₁, z₂, z₃`, every root lies in the union of the disks `|z − zᵢ| ≤ 3|p(zᵢ)|/∏_{j≠i}|zᵢ − zⱼ|`,
//! and a disk disjoint from the others holds exactly one root. `p(zᵢ)` is bounded by its
//! computed value plus a rounding bound that covers the forming of the coefficients from the
//! entries and the Horner evaluation (twice the first-order error terms, so that the bound's
//! own rounding is covered). The fast result is returned only if every radius is at most
//! [`CERT_TOL`]`·|zᵢ|` and the roots are separated by [`MIN_REL_GAP`] relatively (so the disks
//! are disjoint and the real roots, sorted, are matched to the right eigenvalues). The
//! eigenvalues are then certified to `1e-10` relative to the exact eigenvalues of the given
//! (floating-point) matrix; Jacobi's own error is `O(ε·κ(B̃))` of the same. The eigenvectors
//! are not bounded by a theorem: their componentwise error is `O(ε κ / gap)` (first order,
//! as Jacobi's), which the gap condition keeps below `~1e-11 κ`, and the tests compare them
//! and the group velocities with Jacobi's.
//!
//! Refusals (any non-finite value, a largest entry outside `[2^-300, 2^300]`, a Halley
//! iteration that does not settle, a near-double root, a radius above the tolerance) give `None` from
//! [`certified3`]; [`sym_eigen3`] then runs [`crate::eigen::sym_eigen`]. It also sends a matrix
//! with an exactly decoupled DOF (the 0° and 90° rays of symmetric packings, ξ = 0) straight to
//! Jacobi, which needs one rotation there and is cheaper than the cubic.
//!
//! # Lanes
//!
//! The kernel is written once over [`Lane`] and branch-free (a refusal clears a mask): as
//! `f64` it is [`certified3`], as [`Wide`] it solves several matrices in vector lanes
//! ([`CubicLanes`], compiled for AVX2 where the processor has it), with the same bits lane by
//! lane. A sweep solves its points four at a time this way, and a 3D point its two decoupled
//! 3×3 blocks together.
//!
//! # Performance
//!
//! `cargo bench --bench dispersion -- piece_eigen_2d` (2026-12-23 17:03): about 106 ns on the
//! running bond's ISC matrix at θ = 0.6 rad, ξa = 0.75 (Jacobi: 220 ns), 90 ns at ξ = 1e-5 rad/m
//! (Jacobi: 92 ns); a refusal plus Jacobi 150 ns; eight sweep matrices 596 ns as two fours in
//! lanes, 460 ns as one eight, 1026 ns one at a time. The cost is one chain of divisions and
//! square roots: two or three Halley steps, the deflation, the eigenvectors.

// `!(x > y)` is the refusal that also catches NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::eigen::{EigenError, SymEigen, sym_eigen};
use crate::lanes::{Lane, Wide};
use nalgebra::Matrix3;

/// Relative radius that each eigenvalue's inclusion disk must not exceed.
pub const CERT_TOL: f64 = 1e-10;

/// Smallest relative separation `|zᵢ − zⱼ|/max(|zᵢ|, |zⱼ|)` accepted (branch crossings fall
/// back: there the eigenvectors, the labels and the group velocities are ill-determined).
pub const MIN_REL_GAP: f64 = 1e-4;

/// Halley iterations before the fast path gives up.
const MAX_HALLEY: u32 = 8;

/// The largest entry must lie in `[SMALL, BIG]` so that no triple product overflows and the
/// products that matter do not underflow (the bound's absolute term covers the rest).
const BIG: f64 = 2.037035976334486e90; // 2^300
const SMALL: f64 = 4.909093465297727e-91; // 2^-300

/// Which solver produced an eigen-decomposition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EigenPath {
    /// The certified cubic ([`certified3`]).
    Fast,
    /// Jacobi on a matrix with a DOF decoupled to Jacobi's tolerance (the 0° and 90° rays of
    /// symmetric packings): one rotation, cheaper than the cubic.
    Decoupled,
    /// Jacobi because the certificate did not hold (or Jacobi was asked for).
    Jacobi,
}

/// Whether some row of `a` has both off-diagonal entries zero to Jacobi's own tolerance
/// (`|a_ij| ≤ ε √|a_ii a_jj|`, which Jacobi skips: exactly zero on the 0° ray, 1e-17 of the
/// diagonal on the 90° ray, where cos 90° rounds to 6e-17). Lower triangle read.
#[inline(always)]
pub fn has_decoupled_dof(a: &Matrix3<f64>) -> bool {
    let off = |i: usize, j: usize| crate::eigen::negligible(a[(i, j)], a[(i, i)], a[(j, j)]);
    let (z10, z20, z21) = (off(1, 0), off(2, 0), off(2, 1));
    (z10 & z20) | (z10 & z21) | (z20 & z21)
}

/// Jacobi where a DOF decouples, else the fast path and, where it does not certify, Jacobi;
/// with which one answered.
///
/// Only the lower triangle of `a` is read, as by [`sym_eigen`]. Eigenvalues ascending,
/// eigenvectors orthonormal to `O(ε/gap)`.
pub fn sym_eigen3(a: &Matrix3<f64>) -> Result<(SymEigen<3>, EigenPath), EigenError> {
    choose(a, has_decoupled_dof(a), || certified3(a))
}

/// The rule of [`sym_eigen3`] for `a`: Jacobi where a DOF decouples (the cubic is then not
/// asked), the cubic's result where it is certified, else Jacobi.
#[inline(always)]
fn choose(
    a: &Matrix3<f64>,
    decoupled: bool,
    certified: impl FnOnce() -> Option<SymEigen<3>>,
) -> Result<(SymEigen<3>, EigenPath), EigenError> {
    if decoupled {
        return Ok((sym_eigen(a)?, EigenPath::Decoupled));
    }
    match certified() {
        Some(e) => Ok((e, EigenPath::Fast)),
        None => Ok((sym_eigen(a)?, EigenPath::Jacobi)),
    }
}

/// The certified cubic solve alone: `None` where the certificate does not hold (see the module
/// documentation). `sweeps` is 0.
pub fn certified3(a: &Matrix3<f64>) -> Option<SymEigen<3>> {
    let c = cubic::<f64>(&lower(|i, j| a[(i, j)]));
    c.certified.then(|| SymEigen {
        values: c.values,
        vectors: Matrix3::from_fn(|i, j| c.vectors[j][i]),
        sweeps: 0,
    })
}

/// [`sym_eigen3`] of `W` matrices at once: the same decompositions and paths, bit for bit,
/// with the cubic solved in `W` vector lanes (AVX2 where the processor has it).
pub fn sym_eigen3_lanes<const W: usize>(
    a: &[Matrix3<f64>; W],
) -> [Result<(SymEigen<3>, EigenPath), EigenError>; W] {
    let lanes = CubicLanes::of(a);
    std::array::from_fn(|l| lanes.solve(l, &a[l]))
}

/// The certified cubics of `W` matrices (two: a 3D point's blocks; four: a sweep), solved
/// together in vector lanes; each lane's decomposition is then taken with [`CubicLanes::solve`].
pub struct CubicLanes<const W: usize> {
    cubic: Option<Cubic<Wide<W>>>,
    decoupled: [bool; W],
}

impl<const W: usize> CubicLanes<W> {
    /// The cubics of `a` (skipped when every matrix has a decoupled DOF: Jacobi answers those).
    #[inline]
    pub fn of(a: &[Matrix3<f64>; W]) -> CubicLanes<W> {
        let decoupled: [bool; W] = std::array::from_fn(|l| has_decoupled_dof(&a[l]));
        let cubic = (!decoupled.iter().all(|&d| d))
            .then(|| cubic_wide(&lower(|i, j| Wide(std::array::from_fn(|l| a[l][(i, j)])))));
        CubicLanes { cubic, decoupled }
    }

    /// [`sym_eigen3`] of lane `l`, whose matrix is `a` (the one given to [`CubicLanes::of`]).
    #[inline(always)]
    pub fn solve(
        &self,
        l: usize,
        a: &Matrix3<f64>,
    ) -> Result<(SymEigen<3>, EigenPath), EigenError> {
        choose(a, self.decoupled[l], || {
            let c = self.cubic.as_ref().filter(|c| c.certified.get(l))?;
            Some(SymEigen {
                values: [c.values[0].0[l], c.values[1].0[l], c.values[2].0[l]],
                vectors: Matrix3::from_fn(|i, j| c.vectors[j][i].0[l]),
                sweeps: 0,
            })
        })
    }
}

/// The lower triangle (a00, a10, a11, a20, a21, a22) of `a`, each entry through `at`.
#[inline(always)]
fn lower<L>(at: impl Fn(usize, usize) -> L) -> [L; 6] {
    [at(0, 0), at(1, 0), at(1, 1), at(2, 0), at(2, 1), at(2, 2)]
}

/// The cubic of `W` matrices, compiled for AVX2 when the processor has it (the same
/// operations, so the same bits, either way).
fn cubic_wide<const W: usize>(a: &[Wide<W>; 6]) -> Cubic<Wide<W>> {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        fn wide<const W: usize>(a: &[Wide<W>; 6]) -> Cubic<Wide<W>> {
            cubic::<Wide<W>>(a)
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked on the line above).
            return unsafe { wide(a) };
        }
    }
    cubic::<Wide<W>>(a)
}

/// What the cubic gives: eigenvalues ascending, unit eigenvectors (as columns), and whether the
/// certificate holds (per lane).
struct Cubic<L: Lane> {
    values: [L; 3],
    vectors: [[L; 3]; 3],
    certified: L::Mask,
}

/// The certified cubic of a symmetric matrix given by its lower triangle (see the module
/// documentation), branch-free so that it runs in lanes: every refusal clears the lane's
/// `certified`, and a refused lane's numbers are meaningless.
#[inline(always)]
fn cubic<L: Lane>(a: &[L; 6]) -> Cubic<L> {
    let [a00, a10, a11, a20, a21, a22] = *a;
    let k = L::splat;
    let amax = a00
        .abs()
        .max(a11.abs())
        .max(a22.abs())
        .max(a10.abs())
        .max(a20.abs())
        .max(a21.abs());
    // Every test is written so that NaN fails it.
    let mut ok = amax.ge(k(SMALL)) & k(BIG).ge(amax);

    let t = a00 + a11 + a22;
    let m01 = a00 * a11 - a10 * a10;
    let m02 = a00 * a22 - a20 * a20;
    let m12 = a11 * a22 - a21 * a21;
    let m = m01 + m02 + m12;
    let d = a22 * m01 - (a00 * (a21 * a21) + a11 * (a20 * a20)) + k(2.0) * (a10 * a20 * a21);
    // Rounding of the coefficients (first order, with a factor two for the bound itself).
    let eps = f64::EPSILON;
    let et = k(2.0 * eps) * (a00.abs() + a11.abs() + a22.abs());
    let em = k(8.0 * eps)
        * ((a00 * a11).abs()
            + a10 * a10
            + (a00 * a22).abs()
            + a20 * a20
            + (a11 * a22).abs()
            + a21 * a21);
    let ed = k(12.0 * eps)
        * (a22 * m01.abs()
            + a22 * ((a00 * a11).abs() + a10 * a10)
            + (a00 * (a21 * a21)).abs()
            + (a11 * (a20 * a20)).abs()
            + k(2.0) * (a10 * a20 * a21).abs());

    // The spin root by Halley's iteration (cubic convergence). Where the rotation diagonal
    // dominates, the start is one secular step λ₃ ≈ c + bᵀ(c − T)⁻¹b (c = a₂₂, b the coupling,
    // T the translation block), within O(|b|⁴/c³) of the root; otherwise Gershgorin's upper
    // bound, from which the iteration descends onto the largest root.
    let p = |z: L| ((t - z) * z - m) * z + d;
    let (c0, c1) = (a22 - a00, a22 - a11);
    let det_c = c0 * c1 - a10 * a10;
    let secular = a22.gt(a00.abs() + a11.abs()) & det_c.gt(k(0.0));
    let num = a20 * a20 * c1 + k(2.0) * (a20 * a21 * a10) + a21 * a21 * c0;
    let gershgorin = (a00 + a10.abs() + a20.abs())
        .max(a11 + a10.abs() + a21.abs())
        .max(a22 + a20.abs() + a21.abs());
    let mut z3 = L::select(secular, a22 + num / det_c, gershgorin);
    let mut settled = L::none();
    for _ in 0..MAX_HALLEY {
        let pz = p(z3);
        let dp = (k(2.0) * t - k(3.0) * z3) * z3 - m;
        let ddp = k(2.0) * t - k(6.0) * z3;
        let step = k(2.0) * pz * dp / (k(2.0) * dp * dp - pz * ddp);
        let next = z3 - step;
        // Cubic convergence: a step of 1e-5 leaves an error of order K·1e-15 (K = 4 on the
        // running bond at ξa = 0.75, where this saves the third of three iterations); the
        // certificate checks it, and refuses where a large K leaves more.
        let now = !settled & (k(1e-5) * next.abs()).ge(step.abs());
        z3 = L::select(settled, z3, next);
        settled = settled | now;
        if L::all(settled) {
            break;
        }
    }
    ok = ok & settled;
    // Deflation: the two other roots solve z² − s z + q = 0.
    let inv3 = k(1.0) / z3;
    let q = d * inv3;
    let s = (m - q) * inv3;
    let disc = s * s - k(4.0) * q;
    ok = ok & disc.gt(k(0.0));
    let r = disc.sqrt();
    let positive = s.ge(k(0.0));
    let big = L::select(positive, k(0.5) * (s + r), k(0.5) * (s - r));
    let small = q / big;
    let (lo, hi) = (
        L::select(positive, small, big),
        L::select(positive, big, small),
    );
    // Halley may have settled on another root; the deflation then gives the other two.
    let sort = |x: L, y: L| {
        let swap = x.gt(y);
        (L::select(swap, y, x), L::select(swap, x, y))
    };
    let (z0, z1, z2) = (lo, hi, z3);
    let (z1, z2) = sort(z1, z2);
    let (z0, z1) = sort(z0, z1);
    let (z1, z2) = sort(z1, z2);
    let z = [z0, z1, z2];

    // Gaps: relative separation, and the products for the inclusion radii.
    let g01 = z[1] - z[0];
    let g12 = z[2] - z[1];
    let g02 = z[2] - z[0];
    let sep = |g: L, x: L, y: L| g.ge(k(MIN_REL_GAP) * x.abs().max(y.abs()));
    ok = ok & sep(g01, z[0], z[1]) & sep(g12, z[1], z[2]);
    let prods = [g01 * g02, g01 * g12, g02 * g12];
    for (zi, prod) in z.iter().zip(prods) {
        let zi = *zi;
        let za = zi.abs();
        // Horner: γ₆ = 6ε times the sum of the absolute terms.
        let horner = k(6.0 * eps) * (((za + t.abs()) * za + m.abs()) * za + d.abs());
        // The last term covers underflow in the products (never reached by dispersion input).
        let bound = p(zi).abs() + horner + ed + za * (em + za * et) + k(16.0 * f64::MIN_POSITIVE);
        // Radius 3·bound/prod ≤ CERT_TOL·|zᵢ|, with 2 for the rounding of this test.
        ok = ok & (k(CERT_TOL) * za * prod).ge(k(6.0) * bound);
    }

    let (v0, f0) = null_vector(a00 - z0, a10, a11 - z0, a20, a21, a22 - z0);
    let (v1, f1) = null_vector(a00 - z1, a10, a11 - z1, a20, a21, a22 - z1);
    let (v2, f2) = null_vector(a00 - z2, a10, a11 - z2, a20, a21, a22 - z2);
    Cubic {
        values: z,
        vectors: [v0, v1, v2],
        certified: ok & f0 & f1 & f2,
    }
}

/// Unit null vector of the symmetric `[[x00, x10, x20], [x10, x11, x21], [x20, x21, x22]]`
/// (singular to working precision): the largest column of its adjugate, i.e. the largest cross
/// product of two rows; and whether that column is non-zero and finite.
#[inline(always)]
fn null_vector<L: Lane>(x00: L, x10: L, x11: L, x20: L, x21: L, x22: L) -> ([L; 3], L::Mask) {
    // The adjugate is symmetric: six distinct cofactors.
    let a00 = x11 * x22 - x21 * x21;
    let a11 = x00 * x22 - x20 * x20;
    let a22 = x00 * x11 - x10 * x10;
    let a01 = x20 * x21 - x10 * x22;
    let a02 = x10 * x21 - x11 * x20;
    let a12 = x10 * x20 - x00 * x21;
    // Columns: r1 × r2, r2 × r0, r0 × r1.
    let norm2 = |c: [L; 3]| c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    let (c0, c1, c2) = ([a00, a01, a02], [a01, a11, a12], [a02, a12, a22]);
    let (n0, n1, n2) = (norm2(c0), norm2(c1), norm2(c2));
    let take2 = n2.ge(n1) & n2.ge(n0);
    let take1 = n1.ge(n0);
    let pick = |i: usize| L::select(take2, c2[i], L::select(take1, c1[i], c0[i]));
    let n = L::select(take2, n2, L::select(take1, n1, n0));
    let found = n.gt(L::splat(0.0)) & n.is_finite();
    let scale = L::splat(1.0) / n.sqrt();
    ([pick(0) * scale, pick(1) * scale, pick(2) * scale], found)
}

#[cfg(test)]
mod tests;
