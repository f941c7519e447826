//! Tests of the Jacobi eigen-solver: accuracy against nalgebra and exact cases, relative
//! accuracy on graded matrices, and properties over random inputs.

// Index loops read as the matrix formulas they check.
#![allow(clippy::needless_range_loop)]

use super::*;
use nalgebra::{DMatrix, SymmetricEigen};
use proptest::prelude::*;
use proptest::test_runner::{Config as ProptestConfig, RngSeed};

// ----------------------------------------------------------------------------------------
// Seeded random numbers for the non-proptest tests.
pub(crate) struct Rng(fastrand::Rng);
impl Rng {
    pub(crate) fn new(seed: u64) -> Self {
        Rng(fastrand::Rng::with_seed(seed))
    }
    /// Uniform in [0, 1).
    pub(crate) fn unif(&mut self) -> f64 {
        self.0.f64()
    }
    /// Uniform in [-1, 1).
    pub(crate) fn sym(&mut self) -> f64 {
        2.0 * self.unif() - 1.0
    }
}

/// Random orthogonal matrix (Gram–Schmidt, applied twice, on a random matrix).
pub(crate) fn random_orthogonal<const N: usize>(rng: &mut Rng) -> SMatrix<f64, N, N> {
    let mut g = SMatrix::<f64, N, N>::from_fn(|_, _| rng.sym());
    for j in 0..N {
        for _ in 0..2 {
            for k in 0..j {
                let proj = g.column(k).dot(&g.column(j));
                let ck = g.column(k).into_owned();
                g.column_mut(j).axpy(-proj, &ck, 1.0);
            }
        }
        let n = g.column(j).norm();
        g.column_mut(j).unscale_mut(n);
    }
    g
}

/// Random symmetric positive definite matrix with eigenvalues log-uniform in `[1, kappa]`
/// (both ends included).
pub(crate) fn random_spd<const N: usize>(rng: &mut Rng, kappa: f64) -> SMatrix<f64, N, N> {
    let q = random_orthogonal::<N>(rng);
    let mut mu = [0.0; N];
    for (i, m) in mu.iter_mut().enumerate() {
        let u = match i {
            0 => 0.0,
            1 => 1.0,
            _ => rng.unif(),
        };
        *m = kappa.powf(u);
    }
    let d = SMatrix::<f64, N, N>::from_fn(|i, j| if i == j { mu[i] } else { 0.0 });
    let b = q * d * q.transpose();
    (b + b.transpose()) * 0.5
}

/// `A_ij = d_i B_ij d_j`, exactly symmetric.
pub(crate) fn graded<const N: usize>(b: &SMatrix<f64, N, N>, d: &[f64; N]) -> SMatrix<f64, N, N> {
    SMatrix::<f64, N, N>::from_fn(|i, j| {
        let (i, j) = if i <= j { (i, j) } else { (j, i) };
        d[i] * b[(i, j)] * d[j]
    })
}

fn norm2<const N: usize>(a: &SMatrix<f64, N, N>) -> f64 {
    a.norm() // Frobenius, an upper bound of the spectral norm
}

/// Checks `V Λ Vᵀ ≈ A` and `Vᵀ V ≈ I`, returns (reconstruction, orthogonality) errors.
fn residuals<const N: usize>(a: &SMatrix<f64, N, N>, e: &SymEigen<N>) -> (f64, f64) {
    let lam = SMatrix::<f64, N, N>::from_fn(|i, j| if i == j { e.values[i] } else { 0.0 });
    let rec = e.vectors * lam * e.vectors.transpose() - a;
    let orth = e.vectors.transpose() * e.vectors - SMatrix::<f64, N, N>::identity();
    (rec.norm(), orth.norm())
}

fn nalgebra_sorted<const N: usize>(a: &SMatrix<f64, N, N>) -> [f64; N] {
    // Dynamic copy: nalgebra's fixed-size SymmetricEigen needs typenum bounds on N.
    let ev = DMatrix::from_iterator(N, N, a.iter().copied())
        .symmetric_eigen()
        .eigenvalues;
    let mut v: [f64; N] = std::array::from_fn(|i| ev[i]);
    v.sort_by(|x, y| x.partial_cmp(y).unwrap());
    v
}

// ----------------------------------------------------------------------------------------
// Double-double arithmetic for the high-precision reference.
#[derive(Clone, Copy, Debug)]
struct Dd {
    hi: f64,
    lo: f64,
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}
fn quick_two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    Dd {
        hi: s,
        lo: b - (s - a),
    }
}
fn two_prod(a: f64, b: f64) -> Dd {
    let p = a * b;
    Dd {
        hi: p,
        lo: a.mul_add(b, -p),
    }
}
impl Dd {
    const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };
    fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }
    fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let r = quick_two_sum(s, e + t);
        quick_two_sum(r.hi, r.lo + f)
    }
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
    fn sub(self, o: Dd) -> Dd {
        self.add(o.neg())
    }
    fn mul(self, o: Dd) -> Dd {
        let p = two_prod(self.hi, o.hi);
        quick_two_sum(p.hi, p.lo + (self.hi * o.lo + self.lo * o.hi))
    }
    fn mulf(self, o: f64) -> Dd {
        self.mul(Dd::from(o))
    }
    fn div(self, o: Dd) -> Dd {
        let q1 = self.hi / o.hi;
        let r = self.sub(o.mulf(q1));
        let q2 = r.hi / o.hi;
        let r = r.sub(o.mulf(q2));
        let q3 = r.hi / o.hi;
        quick_two_sum(q1, q2).add(Dd::from(q3))
    }
    fn sqrt(self) -> Dd {
        if self.hi <= 0.0 {
            return Dd::ZERO;
        }
        let s = self.hi.sqrt();
        let e = self.sub(two_prod(s, s)).hi / (2.0 * s);
        quick_two_sum(s, e)
    }
    fn abs(self) -> Dd {
        if self.hi < 0.0 { self.neg() } else { self }
    }
    fn le(self, o: Dd) -> bool {
        self.hi < o.hi || (self.hi == o.hi && self.lo <= o.lo)
    }
    fn to_f64(self) -> f64 {
        self.hi + self.lo
    }
}

/// Eigenvalues (ascending) of the f64 matrix `a` by cyclic Jacobi in double-double with the
/// relative criterion at tolerance 1e-30 (Demmel–Veselić: relative accuracy ~1e-30·κ(B̃)).
pub(crate) fn dd_reference<const N: usize>(a: &SMatrix<f64, N, N>) -> [f64; N] {
    let mut m = [[Dd::ZERO; N]; N];
    for i in 0..N {
        for j in 0..N {
            m[i][j] = Dd::from(a[(i, j)]);
        }
    }
    let tol = Dd::from(1e-30);
    let mut converged = false;
    for _ in 0..60 {
        let mut rotated = false;
        for p in 0..N {
            for q in p + 1..N {
                let b = m[p][q];
                let lim = tol.mul(m[p][p].mul(m[q][q]).abs().sqrt());
                if b.abs().le(lim) {
                    continue;
                }
                rotated = true;
                let zeta = m[q][q].sub(m[p][p]).div(b.mulf(2.0));
                let r = Dd::from(1.0).add(zeta.mul(zeta)).sqrt();
                let mut t = Dd::from(1.0).div(zeta.abs().add(r));
                if zeta.hi < 0.0 {
                    t = t.neg();
                }
                let c = Dd::from(1.0).div(Dd::from(1.0).add(t.mul(t)).sqrt());
                let s = t.mul(c);
                let tb = t.mul(b);
                m[p][p] = m[p][p].sub(tb);
                m[q][q] = m[q][q].add(tb);
                m[p][q] = Dd::ZERO;
                m[q][p] = Dd::ZERO;
                for r in 0..N {
                    if r == p || r == q {
                        continue;
                    }
                    let x = m[r][p];
                    let y = m[r][q];
                    let nx = c.mul(x).sub(s.mul(y));
                    let ny = s.mul(x).add(c.mul(y));
                    m[r][p] = nx;
                    m[p][r] = nx;
                    m[r][q] = ny;
                    m[q][r] = ny;
                }
            }
        }
        if !rotated {
            converged = true;
            break;
        }
    }
    assert!(converged, "double-double reference did not converge");
    let mut v: [f64; N] = std::array::from_fn(|i| m[i][i].to_f64());
    v.sort_by(|x, y| x.partial_cmp(y).unwrap());
    v
}

fn max_rel_err<const N: usize>(got: &[f64; N], reference: &[f64; N]) -> f64 {
    got.iter()
        .zip(reference)
        .map(|(g, r)| ((g - r) / r).abs())
        .fold(0.0, f64::max)
}

pub(crate) fn proptest_config(seed: u64, cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

fn symmetric_from<const N: usize>(entries: &[f64], scale: f64) -> SMatrix<f64, N, N> {
    let mut a = SMatrix::<f64, N, N>::zeros();
    let mut k = 0;
    for j in 0..N {
        for i in j..N {
            a[(i, j)] = entries[k] * scale;
            a[(j, i)] = entries[k] * scale;
            k += 1;
        }
    }
    a
}

/// Compares with nalgebra (absolute accuracy) and checks the decomposition itself.
fn check_against_nalgebra<const N: usize>(a: &SMatrix<f64, N, N>) -> Result<(), TestCaseError> {
    let e = sym_eigen(a).map_err(|err| TestCaseError::fail(format!("{err}")))?;
    let na = nalgebra_sorted(a);
    let norm = norm2(a);
    for i in 0..N {
        prop_assert!(e.values[i].is_finite());
        prop_assert!(
            (e.values[i] - na[i]).abs() <= 1e-13 * norm,
            "eigenvalue {i}: jacobi {} nalgebra {} (|A| = {norm})",
            e.values[i],
            na[i]
        );
    }
    for i in 1..N {
        prop_assert!(e.values[i - 1] <= e.values[i]);
    }
    let (rec, orth) = residuals(a, &e);
    prop_assert!(
        rec <= 1e-13 * norm,
        "reconstruction error {rec} (|A| = {norm})"
    );
    prop_assert!(orth <= 1e-13, "orthogonality error {orth}");
    prop_assert!(e.sweeps <= 12, "too many sweeps: {}", e.sweeps);
    Ok(())
}

// (1) Random symmetric (generally indefinite) matrices vs nalgebra.
proptest! {
    #![proptest_config(proptest_config(0x5EED_0003, 1024))]
    #[test]
    fn random_symmetric_3x3_matches_nalgebra(
        entries in proptest::collection::vec(-1.0f64..1.0, 6),
        exp in -30i32..30,
    ) {
        let a = symmetric_from::<3>(&entries, 10f64.powi(exp));
        check_against_nalgebra(&a)?;
    }
}

proptest! {
    #![proptest_config(proptest_config(0x5EED_0006, 512))]
    #[test]
    fn random_symmetric_6x6_matches_nalgebra(
        entries in proptest::collection::vec(-1.0f64..1.0, 21),
        exp in -30i32..30,
    ) {
        let a = symmetric_from::<6>(&entries, 10f64.powi(exp));
        check_against_nalgebra(&a)?;
    }
}

// (4) Indefinite matrices whose entries span many orders of magnitude.
proptest! {
    #![proptest_config(proptest_config(0x5EED_0004, 256))]
    #[test]
    fn wide_range_indefinite_6x6_is_backward_stable(
        entries in proptest::collection::vec(-1.0f64..1.0, 21),
        exps in proptest::collection::vec(-40i32..40, 21),
    ) {
        let scaled: Vec<f64> =
            entries.iter().zip(&exps).map(|(x, e)| x * 10f64.powi(*e)).collect();
        let a = symmetric_from::<6>(&scaled, 1.0);
        check_against_nalgebra(&a)?;
    }
}

/// `κ(B̃)` for the unit-diagonal scaling `B̃ = diag(A)^{-1/2} A diag(A)^{-1/2}` of an SPD `A`:
/// the relative condition number of the eigenvalues of `A` under relative perturbations of
/// its entries. `B̃` is not graded, so nalgebra's absolute accuracy is enough here.
pub(crate) fn kappa_scaled<const N: usize>(a: &SMatrix<f64, N, N>) -> f64 {
    let d: [f64; N] = std::array::from_fn(|i| 1.0 / a[(i, i)].sqrt());
    let ev = nalgebra_sorted(&graded(a, &d));
    ev[N - 1] / ev[0]
}

/// Every eigenvalue of an SPD `D B D` is determined by its f64 entries only to about
/// `ε·κ(B̃)` relative (perturbing each entry by ±ε relative moves the exact eigenvalues by
/// 0.5–0.9 ε·κ(B̃)); Jacobi attains this, independently of the grading. Measured max of
/// `err/(ε·κ(B̃))` is 2.3 (6×6 interleaved); the bound asserted is 4.
const GRADED_C: f64 = 4.0;

// (2) Graded matrices D B D: relative accuracy of every eigenvalue (proptest version).
proptest! {
    #![proptest_config(proptest_config(0x5EED_0002, 512))]
    #[test]
    fn graded_relative_accuracy_proptest(
        seed in any::<u64>(),
        s_exp in 1i32..=8,
        log_kappa in 0.0f64..6.0,
    ) {
        let mut rng = Rng::new(seed);
        let s = 10f64.powi(-s_exp);
        let b = random_spd::<6>(&mut rng, 10f64.powf(log_kappa));
        let a = graded(&b, &[s, s, s, 1.0, 1.0, 1.0]);
        let e = sym_eigen(&a).unwrap();
        let err = max_rel_err(&e.values, &dd_reference(&a));
        let kt = kappa_scaled(&a);
        prop_assert!(
            err <= GRADED_C * f64::EPSILON * kt,
            "relative error {err:e} at s = {s}, kappa(B~) = {kt:e}"
        );
    }
}

/// Statistics of a graded test run.
#[derive(Debug, Default)]
struct GradedStats {
    /// Max relative eigenvalue error overall.
    worst: f64,
    /// Max relative error among cases with κ(B̃) ≤ 1e3.
    worst_kappa_1e3: f64,
    /// Max relative error among cases with κ(B̃) ≤ 1e4.
    worst_kappa_1e4: f64,
    /// Max of err/(ε κ(B̃)).
    worst_ratio: f64,
    /// Max relative error of nalgebra's SymmetricEigen at s = 1e-8.
    worst_nalgebra: f64,
    max_sweeps: u32,
    mean_sweeps: f64,
}

/// `D = diag(s or 1 per `pattern`)`, `s = 1e-1 … 1e-8`, `B` random SPD with κ(B)
/// log-uniform in `[1, 1e6]`; asserts `err ≤ GRADED_C·ε·κ(B̃)` for every eigenvalue.
fn graded_stats<const N: usize>(seed: u64, trials: usize, pattern: [bool; N]) -> GradedStats {
    let mut rng = Rng::new(seed);
    let mut st = GradedStats::default();
    let mut sum_sweeps = 0u64;
    let mut count = 0u64;
    for k in 1..=8 {
        let s = 10f64.powi(-k);
        let d: [f64; N] = std::array::from_fn(|i| if pattern[i] { s } else { 1.0 });
        for _ in 0..trials {
            let kappa = 10f64.powf(6.0 * rng.unif());
            let b = random_spd::<N>(&mut rng, kappa);
            let a = graded(&b, &d);
            let reference = dd_reference(&a);
            let kt = kappa_scaled(&a);
            let e = sym_eigen(&a).unwrap();
            let err = max_rel_err(&e.values, &reference);
            assert!(
                err <= GRADED_C * f64::EPSILON * kt,
                "N = {N}, s = {s}, kappa(B~) = {kt:e}: relative error {err:e}\n\
                 jacobi {:?}\nreference {reference:?}",
                e.values
            );
            let (rec, orth) = residuals(&a, &e);
            assert!(
                rec <= 1e-14 * norm2(&a) && orth <= 1e-13,
                "{rec:e} {orth:e}"
            );
            st.worst = st.worst.max(err);
            if kt <= 1e3 {
                st.worst_kappa_1e3 = st.worst_kappa_1e3.max(err);
            }
            if kt <= 1e4 {
                st.worst_kappa_1e4 = st.worst_kappa_1e4.max(err);
            }
            st.worst_ratio = st.worst_ratio.max(err / (f64::EPSILON * kt));
            st.max_sweeps = st.max_sweeps.max(e.sweeps);
            sum_sweeps += u64::from(e.sweeps);
            count += 1;
            if k == 8 {
                let na = max_rel_err(&nalgebra_sorted(&a), &reference);
                st.worst_nalgebra = st.worst_nalgebra.max(na);
            }
        }
    }
    st.mean_sweeps = sum_sweeps as f64 / count as f64;
    // The test can fail: a QR-type solver is hopeless on these matrices.
    assert!(
        st.worst_nalgebra > 1e-3,
        "nalgebra unexpectedly accurate: {st:?}"
    );
    assert!(st.worst_kappa_1e3 <= 1e-12, "{st:?}");
    st
}

// (2) Graded matrices with the 2D and 3D grading patterns, s = 1e-1 … 1e-8, κ(B) ≤ 1e6.
#[test]
fn graded_relative_accuracy_2d() {
    let st = graded_stats::<3>(0xD2D2, 150, [true, true, false]);
    eprintln!("3x3 graded: {st:?}");
    assert!(st.max_sweeps <= 10);
}

#[test]
fn graded_relative_accuracy_3d() {
    let st = graded_stats::<6>(0xD3D3, 60, [true, true, true, false, false, false]);
    eprintln!("6x6 graded: {st:?}");
    assert!(st.max_sweeps <= 12);
}

#[test]
fn graded_relative_accuracy_interleaved() {
    // Grading that is not in block order must not matter.
    let st = graded_stats::<6>(0x1EAF, 25, [false, true, false, true, true, false]);
    eprintln!("6x6 interleaved graded: {st:?}");
}

// (2) Known-answer graded test: decoupled 2×2 blocks whose eigenvalues are computed
// independently (determinant / larger root in double-double), interleaved as in 3D.
#[test]
fn graded_known_answer_blocks() {
    let mut rng = Rng::new(0xB10C);
    let mut worst = 0.0f64;
    let mut worst_na = 0.0f64;
    for k in 1..=8 {
        let s = 10f64.powi(-k);
        for _ in 0..30 {
            let mut a = SMatrix::<f64, 6, 6>::zeros();
            let mut exact = Vec::new();
            for i in 0..3 {
                // Block [[s² b11, s b12], [s b12, b22]] on indices (i, i + 3).
                let b11 = 0.5 + rng.unif();
                let b22 = 0.5 + rng.unif();
                let rho = 0.999 * rng.sym(); // correlation, κ up to ~2e3
                let b12 = rho * (b11 * b22).sqrt();
                let (x, y, z) = (s * s * b11, s * b12, b22);
                a[(i, i)] = x;
                a[(i + 3, i + 3)] = z;
                a[(i, i + 3)] = y;
                a[(i + 3, i)] = y;
                // Exact eigenvalues of [[x, y], [y, z]] from the f64 entries.
                let (x, y, z) = (Dd::from(x), Dd::from(y), Dd::from(z));
                let half = x.add(z).mulf(0.5);
                let dh = x.sub(z).mulf(0.5);
                let big = half.add(dh.mul(dh).add(y.mul(y)).sqrt());
                let det = x.mul(z).sub(y.mul(y));
                exact.push(big.to_f64());
                exact.push(det.div(big).to_f64());
            }
            exact.sort_by(|p, q| p.partial_cmp(q).unwrap());
            let exact: [f64; 6] = exact.try_into().unwrap();
            let e = sym_eigen(&a).unwrap();
            worst = worst.max(max_rel_err(&e.values, &exact));
            // The double-double Jacobi reference agrees with the closed form.
            assert!(max_rel_err(&dd_reference(&a), &exact) <= 1e-15);
            if k == 8 {
                worst_na = worst_na.max(max_rel_err(&nalgebra_sorted(&a), &exact));
            }
        }
    }
    eprintln!("known-answer blocks: max rel err {worst:.2e}, nalgebra {worst_na:.2e}");
    assert!(worst <= 1e-13, "relative error {worst:e}");
    assert!(worst_na > 1e-3);
}

// (3) Exact zero rows/columns give exact zero eigenvalues.
#[test]
fn exact_zero_rows_give_exact_zero_eigenvalues() {
    let mut rng = Rng::new(0x2E60);
    for _ in 0..50 {
        // 2D at ξ = 0: only the rotational entry survives.
        let r = 0.1 + rng.unif();
        let a = SMatrix::<f64, 3, 3>::from_fn(|i, j| if i == 2 && j == 2 { r } else { 0.0 });
        let e = sym_eigen(&a).unwrap();
        assert_eq!(e.values, [0.0, 0.0, r]);
        assert!(e.values[0].is_sign_positive() && e.values[1].is_sign_positive());

        // 3D at ξ = 0: translational rows zero, rotational block a random SPD (or
        // indefinite) matrix; plus a zero row in the middle of a random matrix.
        let b = random_spd::<3>(&mut rng, 100.0);
        let mut a = SMatrix::<f64, 6, 6>::zeros();
        a.fixed_view_mut::<3, 3>(3, 3).copy_from(&b);
        let e = sym_eigen(&a).unwrap();
        assert_eq!(&e.values[..3], &[0.0, 0.0, 0.0]);
        let nb = nalgebra_sorted(&b);
        for i in 0..3 {
            assert!((e.values[3 + i] - nb[i]).abs() <= 1e-14 * nb[2]);
            // Zero-eigenvalue eigenvectors are exactly the translational unit vectors.
            for k in 3..6 {
                assert_eq!(e.vectors[(k, i)], 0.0);
            }
        }

        let mut c = SMatrix::<f64, 6, 6>::from_fn(|_, _| rng.sym());
        c = c + c.transpose();
        for k in 0..6 {
            c[(2, k)] = 0.0;
            c[(k, 2)] = 0.0;
        }
        let e = sym_eigen(&c).unwrap();
        let zeros = e.values.iter().filter(|v| **v == 0.0).count();
        assert_eq!(zeros, 1, "{:?}", e.values);
        let iz = e.values.iter().position(|v| *v == 0.0).unwrap();
        for k in 0..6 {
            assert_eq!(e.vectors[(k, iz)].abs(), if k == 2 { 1.0 } else { 0.0 });
        }
    }
    let z = sym_eigen(&SMatrix::<f64, 6, 6>::zeros()).unwrap();
    assert_eq!(z.values, [0.0; 6]);
    assert_eq!(z.vectors, SMatrix::<f64, 6, 6>::identity());
    assert_eq!(z.sweeps, 0);
}

// (4) Indefinite matrices: specific cases.
#[test]
fn indefinite_cases() {
    // Zero diagonal: exact ±1.
    let a = SMatrix::<f64, 3, 3>::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let e = sym_eigen(&a).unwrap();
    assert_eq!(e.values, [-1.0, 0.0, 1.0]);

    // Graded indefinite D B D and nearly singular indefinite Q diag(1, -1, 0, …) Qᵀ:
    // backward stable, never NaN.
    let mut rng = Rng::new(0x1DEF);
    for k in 0..200 {
        let q = random_orthogonal::<6>(&mut rng);
        let lam = [1.0, -1.0, 0.0, 1e-12, -3.0, 2.0];
        let l = SMatrix::<f64, 6, 6>::from_fn(|i, j| if i == j { lam[i] } else { 0.0 });
        let mut a = q * l * q.transpose();
        a = (a + a.transpose()) * 0.5;
        if k % 2 == 1 {
            let s = 10f64.powi(-(k % 9) - 1);
            a = graded(&a, &[s, s, s, 1.0, 1.0, 1.0]);
        }
        let e = sym_eigen(&a).unwrap();
        let na = nalgebra_sorted(&a);
        let norm = norm2(&a);
        for i in 0..6 {
            assert!(e.values[i].is_finite());
            assert!((e.values[i] - na[i]).abs() <= 1e-14 * norm);
        }
        let (rec, orth) = residuals(&a, &e);
        assert!(rec <= 1e-14 * norm && orth <= 1e-14, "{rec:e} {orth:e}");
        assert!(e.sweeps <= 12, "sweeps {}", e.sweeps);
    }
}

// Extreme magnitudes: exact power-of-two rescaling is transparent.
#[test]
fn extreme_scales_are_exact() {
    let mut rng = Rng::new(0x5CA1);
    for _ in 0..20 {
        let b = random_spd::<6>(&mut rng, 1e4);
        let a = graded(&b, &[1e-6, 1e-6, 1e-6, 1.0, 1.0, 1.0]);
        let e = sym_eigen(&a).unwrap();
        for k in [-900, -700, -600, 600, 700, 900] {
            let f = 2f64.powi(k);
            let ek = sym_eigen(&(a * f)).unwrap();
            for i in 0..6 {
                assert_eq!(ek.values[i], e.values[i] * f, "k = {k}");
            }
            assert_eq!(ek.vectors, e.vectors);
        }
    }
    // Largest finite entries: no overflow inside.
    let big = f64::MAX / 8.0;
    let a = SMatrix::<f64, 3, 3>::new(big, big, 0.0, big, -big, 0.0, 0.0, 0.0, 1.0);
    let e = sym_eigen(&a).unwrap();
    let r = big * std::f64::consts::SQRT_2;
    assert!((e.values[0] + r).abs() <= 1e-15 * r && (e.values[2] - r).abs() <= 1e-15 * r);
    assert_eq!(e.values[1], 1.0);
    // Eigenvalue overflow is reported, not returned as inf.
    let m = f64::MAX;
    let a = SMatrix::<f64, 2, 2>::new(m, m, m, m);
    assert!(matches!(sym_eigen(&a), Err(EigenError::NotFinite)));
    // Subnormal entries.
    let tiny = 5e-324;
    let a = SMatrix::<f64, 2, 2>::new(0.0, tiny, tiny, 0.0);
    assert_eq!(sym_eigen(&a).unwrap().values, [-tiny, tiny]);
}

// (5) Degenerate eigenvalues.
#[test]
fn degenerate_eigenvalues() {
    let e = sym_eigen(&SMatrix::<f64, 6, 6>::identity()).unwrap();
    assert_eq!(e.values, [1.0; 6]);
    assert_eq!(e.vectors, SMatrix::<f64, 6, 6>::identity());
    assert_eq!(e.sweeps, 0);
    let e = sym_eigen(&(SMatrix::<f64, 3, 3>::identity() * 2.5)).unwrap();
    assert_eq!(e.values, [2.5; 3]);

    let mut rng = Rng::new(0xDE6E);
    for _ in 0..100 {
        let q = random_orthogonal::<6>(&mut rng);
        let lam = [1.0, 1.0, 2.0, 2.0, -3.0, -3.0];
        let l = SMatrix::<f64, 6, 6>::from_fn(|i, j| if i == j { lam[i] } else { 0.0 });
        let a = q * l * q.transpose();
        let a = (a + a.transpose()) * 0.5;
        let e = sym_eigen(&a).unwrap();
        let expect = [-3.0, -3.0, 1.0, 1.0, 2.0, 2.0];
        for i in 0..6 {
            assert!((e.values[i] - expect[i]).abs() <= 1e-14, "{:?}", e.values);
        }
        let (rec, orth) = residuals(&a, &e);
        assert!(rec <= 1e-14 && orth <= 1e-14, "{rec:e} {orth:e}");

        // Triple eigenvalue in 3×3 after an orthogonal similarity (= 4·I up to rounding),
        // and the rank-one all-ones matrix (eigenvalues 0, 0, 3).
        let q3 = random_orthogonal::<3>(&mut rng);
        let a3 = q3 * SMatrix::<f64, 3, 3>::identity() * 4.0 * q3.transpose();
        let a3 = (a3 + a3.transpose()) * 0.5;
        let e3 = sym_eigen(&a3).unwrap();
        assert!(e3.values.iter().all(|v| (v - 4.0).abs() <= 1e-14));
        let (rec, orth) = residuals(&a3, &e3);
        assert!(rec <= 1e-14 && orth <= 1e-14);
    }
    let ones = SMatrix::<f64, 3, 3>::repeat(1.0);
    let e = sym_eigen(&ones).unwrap();
    assert!(e.values[0].abs() <= 1e-15 && e.values[1].abs() <= 1e-15);
    assert!((e.values[2] - 3.0).abs() <= 1e-15);
}

// (6) Non-finite input.
#[test]
fn non_finite_input_is_an_error() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for (i, j) in [(0, 0), (1, 0), (0, 1), (2, 2)] {
            let mut a = SMatrix::<f64, 3, 3>::identity();
            a[(i, j)] = bad;
            assert!(matches!(sym_eigen(&a), Err(EigenError::NotFinite)));
        }
    }
}

#[test]
fn sweep_cap_reports_not_converged() {
    let mut rng = Rng::new(0xCA9);
    let b = random_spd::<6>(&mut rng, 1e3);
    assert_eq!(jacobi(&b, 1), Err(EigenError::NotConverged { sweeps: 1 }));
    assert!(jacobi(&b, MAX_SWEEPS).is_ok());
    let msg = EigenError::NotConverged { sweeps: 1 }.to_string();
    assert!(msg.contains('1'));
}

/// Throwaway timing loop: `cargo test -p continuumnize-runtime --lib eigen -- --ignored
/// --nocapture`.
#[test]
#[ignore]
fn timing() {
    use std::hint::black_box;
    use std::time::Instant;
    // Best of several short runs (the machine is shared).
    macro_rules! run {
        ($n:literal, $mats:expr) => {{
            let mats: &[SMatrix<f64, $n, $n>] = $mats;
            let reps = 20;
            let mut acc = 0.0;
            let (mut ours, mut theirs) = (f64::INFINITY, f64::INFINITY);
            for _ in 0..40 {
                let t0 = Instant::now();
                for _ in 0..reps {
                    for a in mats {
                        acc += sym_eigen(black_box(a)).unwrap().values[0];
                    }
                }
                let ns = t0.elapsed().as_nanos() as f64 / (reps * mats.len()) as f64;
                ours = ours.min(ns);
                let t0 = Instant::now();
                for _ in 0..reps / 4 {
                    for a in mats {
                        acc += SymmetricEigen::new(*black_box(a)).eigenvalues[0];
                    }
                }
                let ns = t0.elapsed().as_nanos() as f64 / (reps / 4 * mats.len()) as f64;
                theirs = theirs.min(ns);
            }
            let sweeps: u32 = mats.iter().map(|a| sym_eigen(a).unwrap().sweeps).sum();
            eprintln!(
                "{}x{}: jacobi {ours:.0} ns, nalgebra {theirs:.0} ns, mean sweeps {:.2} ({acc:e})",
                $n,
                $n,
                sweeps as f64 / mats.len() as f64
            );
        }};
    }
    let mut rng = Rng::new(0x7137);
    let m3: Vec<SMatrix<f64, 3, 3>> = (0..1000)
        .map(|i| {
            let s = 10f64.powi(-(i % 8) - 1);
            let kappa = 10f64.powf(3.0 * rng.unif());
            let b = random_spd::<3>(&mut rng, kappa);
            graded(&b, &[s, s, 1.0])
        })
        .collect();
    let m6: Vec<SMatrix<f64, 6, 6>> = (0..1000)
        .map(|i| {
            let s = 10f64.powi(-(i % 8) - 1);
            let kappa = 10f64.powf(3.0 * rng.unif());
            let b = random_spd::<6>(&mut rng, kappa);
            graded(&b, &[s, s, s, 1.0, 1.0, 1.0])
        })
        .collect();
    let u3: Vec<SMatrix<f64, 3, 3>> = (0..1000)
        .map(|_| {
            let kappa = 10f64.powf(3.0 * rng.unif());
            random_spd::<3>(&mut rng, kappa)
        })
        .collect();
    let u6: Vec<SMatrix<f64, 6, 6>> = (0..1000)
        .map(|_| {
            let kappa = 10f64.powf(3.0 * rng.unif());
            random_spd::<6>(&mut rng, kappa)
        })
        .collect();
    let diag3: Vec<SMatrix<f64, 3, 3>> = (0..1000)
        .map(|_| SMatrix::<f64, 3, 3>::from_fn(|i, j| if i == j { rng.unif() } else { 0.0 }))
        .collect();
    eprintln!("graded (s = 1e-1 … 1e-8, κ(B) ≤ 1e3):");
    run!(3, &m3);
    run!(6, &m6);
    eprintln!("ungraded SPD (κ ≤ 1e3):");
    run!(3, &u3);
    run!(6, &u6);
    eprintln!("diagonal (no rotation):");
    run!(3, &diag3);
}
