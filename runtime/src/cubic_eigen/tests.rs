//! Tests of the certified cubic: whenever it certifies, its eigenvalues are within the
//! certified radius of a double-double reference and its eigenvectors are Jacobi's; the cases
//! that must fall back do; the certification rate on well-conditioned graded matrices.

use super::*;
use crate::eigen::tests::{
    Rng, dd_reference, graded, proptest_config, random_orthogonal, random_spd,
};
use proptest::prelude::*;

/// Largest `1 − |⟨v_fast, v_jacobi⟩|` over the columns.
fn vector_misfit(a: &SymEigen<3>, b: &SymEigen<3>) -> f64 {
    (0..3)
        .map(|j| 1.0 - a.vectors.column(j).dot(&b.vectors.column(j)).abs())
        .fold(0.0, f64::max)
}

fn check_certified(a: &Matrix3<f64>) -> Result<bool, TestCaseError> {
    let Some(fast) = certified3(a) else {
        return Ok(false);
    };
    let reference = dd_reference(a);
    for (z, r) in fast.values.iter().zip(&reference) {
        prop_assert!(
            (z - r).abs() <= CERT_TOL * r.abs(),
            "certified {z:e} against reference {r:e} for {a}"
        );
    }
    let jacobi = sym_eigen(a).unwrap();
    let misfit = vector_misfit(&fast, &jacobi);
    prop_assert!(misfit <= 1e-9, "eigenvectors differ by {misfit:e} for {a}");
    Ok(true)
}

proptest! {
    #![proptest_config(proptest_config(0x5EED_C0B1, 2048))]
    /// Graded `D B D`, `D = diag(s, s, 1)` as in the 2D dispersion matrices.
    #[test]
    fn graded_certified_values_are_within_the_radius(
        seed in any::<u64>(),
        s_exp in 0.0f64..8.0,
        log_kappa in 0.0f64..6.0,
    ) {
        let mut rng = Rng::new(seed);
        let s = 10f64.powf(-s_exp);
        let b = random_spd::<3>(&mut rng, 10f64.powf(log_kappa));
        let a = graded(&b, &[s, s, 1.0]);
        check_certified(&a)?;
    }

    /// Any symmetric matrix, indefinite ones included.
    #[test]
    fn symmetric_certified_values_are_within_the_radius(
        entries in proptest::collection::vec(-1.0f64..1.0, 6),
        exp in -30i32..30,
    ) {
        let scale = 2f64.powi(exp);
        let mut a = Matrix3::zeros();
        let mut k = 0;
        for j in 0..3 {
            for i in j..3 {
                a[(i, j)] = entries[k] * scale;
                a[(j, i)] = entries[k] * scale;
                k += 1;
            }
        }
        check_certified(&a)?;
    }
}

#[test]
fn well_conditioned_graded_matrices_are_mostly_certified() {
    let mut rng = Rng::new(0xC0B1);
    let trials = 2000;
    let mut certified = 0;
    for _ in 0..trials {
        let s = 10f64.powf(-8.0 * rng.unif());
        let kappa = 10f64.powf(3.0 * rng.unif());
        let b = random_spd::<3>(&mut rng, kappa);
        if certified3(&graded(&b, &[s, s, 1.0])).is_some() {
            certified += 1;
        }
    }
    assert!(
        certified * 100 >= 95 * trials,
        "{certified} of {trials} certified"
    );
}

/// `Q diag(λ) Qᵀ` for a random orthogonal `Q`.
fn with_eigenvalues(rng: &mut Rng, lambda: [f64; 3]) -> Matrix3<f64> {
    let q = random_orthogonal::<3>(rng);
    let a = q * Matrix3::from_diagonal(&lambda.into()) * q.transpose();
    (a + a.transpose()) * 0.5
}

#[test]
fn near_double_roots_fall_back() {
    let mut rng = Rng::new(7);
    for lambda in [
        [1.0, 1.0, 2.0],
        [1.0, 1.0 + 1e-7, 3.0],
        [0.5, 2.0, 2.0 * (1.0 + 1e-9)],
        [-1.0, -1.0 + 1e-8, 1.0],
    ] {
        let a = with_eigenvalues(&mut rng, lambda);
        assert!(certified3(&a).is_none(), "{lambda:?} certified");
        let (e, path) = sym_eigen3(&a).unwrap();
        assert_eq!(path, EigenPath::Jacobi);
        assert_eq!(e, sym_eigen(&a).unwrap());
    }
    // Exact double roots in a decoupled graded matrix (two equal translations).
    let a = Matrix3::new(1e-6, 0.0, 0.0, 0.0, 1e-6, 0.0, 0.0, 0.0, 1.0);
    assert!(certified3(&a).is_none());
    // The long-wave limit ξ = 0: translations exactly zero.
    let a = Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 3.0);
    assert!(certified3(&a).is_none());
    let (e, path) = sym_eigen3(&a).unwrap();
    assert_eq!((e.values, path), ([0.0, 0.0, 3.0], EigenPath::Decoupled));
}

#[test]
fn graded_branch_crossing_falls_back() {
    // Two acoustic eigenvalues crossing at s²: B with a double eigenvalue in its condensed
    // translation block.
    let s = 1e-4;
    let b = Matrix3::new(1.0, 0.0, 0.3, 0.0, 1.0 - 0.09, 0.0, 0.3, 0.0, 1.0);
    // Schur complements: 1 − 0.09 on both translations, so the two small eigenvalues cross.
    let a = graded(&b, &[s, s, 1.0]);
    assert!(certified3(&a).is_none(), "{a}");
}

#[test]
fn non_finite_input_is_the_jacobi_error() {
    let mut a = Matrix3::identity();
    a[(1, 0)] = f64::NAN;
    assert!(certified3(&a).is_none());
    assert_eq!(sym_eigen3(&a).unwrap_err(), EigenError::NotFinite);
}

#[test]
fn decoupled_graded_blocks_are_certified_exactly_enough() {
    // The 0° ray: one translation decoupled from the rotation.
    let a = Matrix3::new(9e-12, 0.0, 2e-6, 0.0, 1e-12, 0.0, 2e-6, 0.0, 1.0);
    let e = certified3(&a).expect("certified");
    let r = dd_reference(&a);
    for (z, r) in e.values.iter().zip(&r) {
        assert!((z - r).abs() <= 1e-14 * r.abs(), "{z:e} vs {r:e}");
    }
}

/// The mass-scaled running-bond ISC matrix at ξ = 25 rad/m along θ (the bench point).
fn bench_matrix(theta: f64, xi: f64) -> Matrix3<f64> {
    use crate::{Direction, Dispersion, Material, Model, Packing, packing_file};
    let text = include_str!("../../../packings/toml/running-bond.toml");
    let p = packing_file::from_str(text, std::path::Path::new("running-bond.toml")).unwrap();
    let d = Dispersion::new(&p, &p.default_params(), &Material::PAPER).unwrap();
    let k = Direction::radians(theta).unit() * xi;
    let r = d.assemble2(Model::Isc, &k, false).unwrap().r;
    let m = d.discrete().dof_masses();
    Matrix3::from_fn(|i, j| r[(i, j)] / (m[i] * m[j]).sqrt())
}

/// Timing of the certified cubic against Jacobi (best of 40 runs; the machine is shared):
/// `cargo test --release -p continuumnize-runtime cubic_eigen::tests::timing -- --ignored
/// --nocapture`.
#[test]
#[ignore]
fn timing() {
    use std::hint::black_box;
    use std::time::Instant;
    let best = |f: &dyn Fn(&Matrix3<f64>) -> f64, mats: &[Matrix3<f64>]| {
        let mut best = f64::INFINITY;
        let mut acc = 0.0;
        for _ in 0..40 {
            let t0 = Instant::now();
            for _ in 0..200 {
                for a in mats {
                    acc += f(black_box(a));
                }
            }
            best = best.min(t0.elapsed().as_nanos() as f64 / (200 * mats.len()) as f64);
        }
        black_box(acc);
        best
    };
    let fast = |a: &Matrix3<f64>| certified3(a).map_or(0.0, |e| e.values[0]);
    let jacobi = |a: &Matrix3<f64>| sym_eigen(a).unwrap().values[0];
    for (name, theta, xi) in [
        ("general", 0.6, 25.0),
        ("graded", 0.6, 1e-5),
        ("edge", 0.6, 50.0),
    ] {
        let a = [bench_matrix(theta, xi)];
        assert!(certified3(&a[0]).is_some(), "{name}");
        eprintln!(
            "{name}: certified cubic {:.1} ns, Jacobi {:.1} ns",
            best(&fast, &a),
            best(&jacobi, &a)
        );
    }
}

/// A DOF counts as decoupled when both its couplings are below Jacobi's own tolerance
/// (ε √|a_ii a_jj|), not only when they are exactly zero; a coupling above it does not.
#[test]
fn a_dof_decoupled_to_jacobi_tolerance_goes_to_jacobi() {
    let a = Matrix3::new(2.0, 1e-17, 0.5, 1e-17, 1.0, 3e-18, 0.5, 3e-18, 4.0);
    assert!(has_decoupled_dof(&a));
    let (e, path) = sym_eigen3(&a).unwrap();
    assert_eq!(path, EigenPath::Decoupled);
    assert_eq!(e, sym_eigen(&a).unwrap());
    let b = Matrix3::new(2.0, 1e-7, 0.5, 1e-7, 1.0, 3e-8, 0.5, 3e-8, 4.0);
    assert!(!has_decoupled_dof(&b));
}

/// Bitwise equality of two decompositions (or of the same error).
fn same_bits(
    a: &Result<(SymEigen<3>, EigenPath), EigenError>,
    b: &Result<(SymEigen<3>, EigenPath), EigenError>,
) -> bool {
    match (a, b) {
        (Ok((x, px)), Ok((y, py))) => {
            px == py
                && x.sweeps == y.sweeps
                && x.values
                    .iter()
                    .zip(&y.values)
                    .all(|(u, v)| u.to_bits() == v.to_bits())
                && x.vectors
                    .iter()
                    .zip(y.vectors.iter())
                    .all(|(u, v)| u.to_bits() == v.to_bits())
        }
        (Err(x), Err(y)) => x == y,
        _ => false,
    }
}

proptest! {
    #![proptest_config(proptest_config(0x1A4E_5000, 512))]
    /// Four (eight, two) matrices in lanes give, lane by lane, the bits and the path of one at a
    /// time:
    /// certified graded ones, near double roots (refused: Jacobi), a decoupled DOF (the 0° ray),
    /// and a non-finite entry (the error), in every lane position.
    #[test]
    fn four_in_lanes_are_four_one_at_a_time(
        seed in any::<u64>(),
        s_exp in 0.0f64..8.0,
        log_kappa in 0.0f64..6.0,
        rotate in 0usize..4,
    ) {
        let mut rng = Rng::new(seed);
        let s = 10f64.powf(-s_exp);
        let b = random_spd::<3>(&mut rng, 10f64.powf(log_kappa));
        let mut decoupled = graded(&b, &[s, s, 1.0]);
        decoupled[(1, 0)] = 0.0;
        decoupled[(0, 1)] = 0.0;
        decoupled[(2, 1)] = 0.0;
        decoupled[(1, 2)] = 0.0;
        let mut broken = graded(&b, &[s, s, 1.0]);
        broken[(2, 0)] = f64::NAN;
        let mut four = [
            graded(&b, &[s, s, 1.0]),
            with_eigenvalues(&mut rng, [1.0, 1.0 + 1e-9, 2.0]),
            decoupled,
            broken,
        ];
        four.rotate_left(rotate);
        let lanes = sym_eigen3_lanes(&four);
        for (a, got) in four.iter().zip(&lanes) {
            let want = sym_eigen3(a);
            prop_assert!(same_bits(got, &want), "{a}: {got:?} against {want:?}");
        }
        // Eight lanes (a sweep) and two (a 3D point's blocks): the same, lane by lane.
        let eight: [Matrix3<f64>; 8] = std::array::from_fn(|l| four[(l * 3 + rotate) % 4]);
        for (a, got) in eight.iter().zip(&sym_eigen3_lanes(&eight)) {
            prop_assert!(same_bits(got, &sym_eigen3(a)), "{a}: eight lanes");
        }
        let two = [four[0], four[1]];
        for (a, got) in two.iter().zip(&sym_eigen3_lanes(&two)) {
            prop_assert!(same_bits(got, &sym_eigen3(a)), "{a}: two lanes");
        }
    }
}
