//! Tests of the packed Jacobi: every sweep gives each entry the bits of the textbook update on
//! the full Hermitian matrix, and the AVX2 build the bits of the portable one; the batched
//! quadratic forms are the columns' own.

use super::*;

/// The textbook cyclic Jacobi on the full Hermitian matrix (row-major, both triangles written,
/// eigenvectors row-major), with the rotation angle of [`angle`]: the reference whose bits the
/// packed storage must keep. Returns the diagonal, the eigenvectors (column j at j n) and the sweeps.
fn full_reference(a: &[C64], n: usize) -> (Vec<f64>, Vec<C64>, u32) {
    let mut m = a.to_vec();
    let mut v = vec![C64::new(0.0, 0.0); n * n];
    (0..n).for_each(|i| v[i * n + i] = C64::new(1.0, 0.0));
    let mut sweeps = 0;
    loop {
        let mut rotated = false;
        for p in 0..n {
            for q in p + 1..n {
                let b = m[p * n + q];
                let babs = b.re.hypot(b.im);
                let (app, aqq) = (m[p * n + p].re, m[q * n + q].re);
                if babs == 0.0 || babs <= f64::EPSILON * (app.abs().sqrt() * aqq.abs().sqrt()) {
                    continue;
                }
                rotated = true;
                let wc = (b / babs).conj();
                let (t, c, s) = angle(babs, aqq - app);
                let (sw, cw) = (wc * s, wc * c);
                for r in (0..n).filter(|&r| r != p && r != q) {
                    let (x, y) = (m[r * n + p], m[r * n + q]);
                    let (xp, yq) = (x * c - y * sw, x * s + y * cw);
                    (m[r * n + p], m[r * n + q]) = (xp, yq);
                    (m[p * n + r], m[q * n + r]) = (xp.conj(), yq.conj());
                }
                m[p * n + p] = C64::new(app - t * babs, 0.0);
                m[q * n + q] = C64::new(aqq + t * babs, 0.0);
                m[p * n + q] = C64::new(0.0, 0.0);
                m[q * n + p] = C64::new(0.0, 0.0);
                for k in 0..n {
                    let (x, y) = (v[k * n + p], v[k * n + q]);
                    (v[k * n + p], v[k * n + q]) = (x * c - y * sw, x * s + y * cw);
                }
            }
        }
        if !rotated {
            break;
        }
        sweeps += 1;
    }
    let d = (0..n).map(|i| m[i * n + i].re).collect();
    let columns = (0..n * n).map(|i| v[(i % n) * n + i / n]).collect();
    (d, columns, sweeps)
}

/// A random Hermitian matrix, graded as the Bloch matrices are at small ξ (rows scaled by
/// `s^k`), full and row-major, with a largest entry near 1.
fn graded_hermitian(rng: &mut fastrand::Rng, n: usize, s: f64) -> Vec<C64> {
    let scale: Vec<f64> = (0..n).map(|i| s.powi((i % 3) as i32)).collect();
    let mut a = vec![C64::new(0.0, 0.0); n * n];
    for i in 0..n {
        a[i * n + i] = C64::new(n as f64 * (1.0 + rng.f64()) * scale[i] * scale[i], 0.0);
        for j in i + 1..n {
            let z = C64::new(rng.f64() - 0.5, rng.f64() - 0.5) * (scale[i] * scale[j]);
            a[i * n + j] = z;
            a[j * n + i] = z.conj();
        }
    }
    a
}

/// The packed storage of a full Hermitian matrix, as [`hermitian_eigen`] fills it.
fn packed(a: &[C64], n: usize) -> (Parts, Vec<f64>) {
    let mut m = Parts::zeros(n * n);
    for j in 0..n {
        for i in 0..j {
            m.re[j * n + i] = a[i * n + j].re;
            m.im[j * n + i] = a[i * n + j].im;
        }
    }
    (m, (0..n).map(|i| a[i * n + i].re).collect())
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|x| x.to_bits()).collect()
}

fn identity(n: usize) -> Parts {
    let mut v = Parts::zeros(n * n);
    (0..n).for_each(|i| v.re[i * n + i] = 1.0);
    v
}

#[test]
fn the_packed_sweeps_keep_the_bits_of_the_full_hermitian_update() {
    let mut rng = fastrand::Rng::with_seed(11);
    for n in [2usize, 3, 5, 6, 11, 18, 24] {
        for s in [1.0, 1e-3, 1e-8] {
            let a = graded_hermitian(&mut rng, n, s);
            let (want_d, want_v, want_sweeps) = full_reference(&a, n);
            assert!(want_sweeps > 0, "n = {n}: the matrix needs rotations");
            let (mut m, mut d) = packed(&a, n);
            let mut v = identity(n);
            let got = sweeps(&mut m, &mut d, &mut v, n).unwrap();
            assert_eq!(got, want_sweeps, "n = {n}, s = {s:e}: sweeps");
            assert_eq!(bits(&d), bits(&want_d), "n = {n}, s = {s:e}: diagonal");
            let (wr, wi): (Vec<f64>, Vec<f64>) = want_v.iter().map(|z| (z.re, z.im)).unzip();
            assert_eq!(bits(&v.re), bits(&wr), "n = {n}, s = {s:e}: vectors (re)");
            assert_eq!(bits(&v.im), bits(&wi), "n = {n}, s = {s:e}: vectors (im)");
        }
    }
}

#[test]
fn the_portable_sweeps_give_the_bits_of_the_dispatched_ones() {
    let mut rng = fastrand::Rng::with_seed(12);
    for n in [3usize, 7, 18] {
        let a = graded_hermitian(&mut rng, n, 1e-4);
        let (mut m1, mut d1) = packed(&a, n);
        let (mut m2, mut d2) = (
            Parts {
                re: m1.re.clone(),
                im: m1.im.clone(),
            },
            d1.clone(),
        );
        let (mut v1, mut v2) = (identity(n), identity(n));
        let s1 = sweeps(&mut m1, &mut d1, &mut v1, n).unwrap();
        let s2 = cyclic(&mut m2, &mut d2, &mut v2, n).unwrap();
        assert_eq!(s1, s2);
        assert_eq!(bits(&d1), bits(&d2), "n = {n}: diagonal");
        for (x, y) in [
            (&v1.re, &v2.re),
            (&v1.im, &v2.im),
            (&m1.re, &m2.re),
            (&m1.im, &m2.im),
        ] {
            assert_eq!(bits(x), bits(y), "n = {n}: vectors and off-diagonal");
        }
    }
}

#[test]
fn the_forms_are_each_columns_quadratic_form_in_either_build() {
    let mut rng = fastrand::Rng::with_seed(13);
    for (n, k) in [(1usize, 1usize), (3, 3), (6, 6), (7, 4), (18, 18), (24, 5)] {
        let full = graded_hermitian(&mut rng, n, 1.0);
        let a = DMatrix::from_fn(n, n, |i, j| full[i * n + j]);
        let ys = DMatrix::from_fn(n, k, |_, _| C64::new(rng.f64() - 0.5, rng.f64() - 0.5));
        let got = hermitian_forms(&a, &ys);
        let scale = a.norm() * ys.norm_squared();
        for (c, g) in got.iter().enumerate() {
            let y = ys.column(c);
            let want = (y.adjoint() * &a * y)[(0, 0)];
            assert!(
                want.im.abs() <= 1e-14 * scale,
                "n = {n}: a Hermitian form is real"
            );
            assert!(
                (g - want.re).abs() <= 1e-14 * scale,
                "n = {n}, column {c}: {g} against {}",
                want.re
            );
        }
        let (mut u, mut v) = (vec![0.0; n * k], vec![0.0; n * k]);
        for c in 0..k {
            for j in 0..n {
                (u[j * k + c], v[j * k + c]) = (ys[(j, c)].re, ys[(j, c)].im);
            }
        }
        assert_eq!(
            bits(&forms(&a, &u, &v, n, k)),
            bits(&got),
            "n = {n}: portable build"
        );
    }
}
