//! sin and cos of one argument together, for the phases of the characteristic matrices: within
//! about one ulp of the exact values, branch-free below 1.6e6 rad and about three times cheaper
//! than the C library's `sincos` (which handles every argument with tables and a slow path).
//!
//! # Method
//!
//! Cody–Waite reduction x = k·π/2 + r with |r| ≤ π/4 and π/2 split into three parts (two of
//! 33 bits, so that k·P₁ and k·P₂ are exact for |k| < 2²⁰), the reduced argument carried as
//! r + y with its rounding error y (error-free sums), then minimax polynomials for sin and cos on
//! [−π/4, π/4] (degree 13 and 14; fdlibm's coefficients, error below 2⁻⁵⁸) with the first-order
//! correction of y, and the quadrant from k mod 4. Beyond [`LIMIT`] (and for NaN and ±∞) the
//! standard library answers.
//!
//! One kernel over [`Lane`]: [`sin_cos`] and [`sin_cos4`] (four arguments in vector lanes) give
//! the same bits.

// The coefficients as fdlibm prints them (more digits than a double holds, rounded once).
#![allow(clippy::excessive_precision)]
// `!(a < b)` is the test that also catches NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::lanes::{F4, Lane};

/// Largest |x| (rad) reduced here: 2²⁰·π/2, where k·P₁ and k·P₂ stop being exact.
pub const LIMIT: f64 = 1_647_099.3291652855;

/// π/2 to 33 bits, its next 33 bits, and the rest rounded (the three sum to π/2 within 2⁻¹²⁰).
const P1: f64 = 1.570_796_326_734_125_6;
const P2: f64 = 6.077_100_506_303_966e-11;
const P3: f64 = 2.022_266_248_795_950_6e-21;
/// 1.5·2⁵²: adding and subtracting it rounds to the nearest integer (|v| < 2⁵¹).
const ROUNDER: f64 = 6_755_399_441_055_744.0;

const S1: f64 = -1.666_666_666_666_663_2e-1;
const S2: f64 = 8.333_333_333_322_49e-3;
const S3: f64 = -1.984_126_982_985_795e-4;
const S4: f64 = 2.755_731_370_707_006_8e-6;
const S5: f64 = -2.505_076_025_340_686_3e-8;
const S6: f64 = 1.589_690_995_211_55e-10;

const C1: f64 = 4.166_666_666_666_660_2e-2;
const C2: f64 = -1.388_888_888_887_411e-3;
const C3: f64 = 2.480_158_728_947_673e-5;
const C4: f64 = -2.755_731_435_139_066_3e-7;
const C5: f64 = 2.087_572_321_298_175e-9;
const C6: f64 = -1.135_964_755_778_819_5e-11;

/// (sin x, cos x), each within about one ulp (tested against the standard library: 1 ulp at
/// worst over the phases of a dispersion sweep).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // `!(a < b)` also sends NaN to the standard library.
    if !(x.abs() < LIMIT) {
        return x.sin_cos();
    }
    reduced(x)
}

/// [`sin_cos`] of four arguments at once, the same bits lane by lane (AVX2 where the processor
/// has it).
#[inline]
pub fn sin_cos4(x: F4) -> (F4, F4) {
    let (s, c) = reduced4(x);
    if F4::all(F4::splat(LIMIT).gt(x.abs())) {
        (s, c)
    } else {
        beyond_limit(x, s, c)
    }
}

/// The lanes of `x` beyond [`LIMIT`] (or not finite) from the standard library. Out of line:
/// inlined, the compiler may compute the library's sin and cos for every lane and select.
#[cold]
#[inline(never)]
fn beyond_limit(x: F4, mut s: F4, mut c: F4) -> (F4, F4) {
    for l in 0..4 {
        if !(x.0[l].abs() < LIMIT) {
            (s.0[l], c.0[l]) = x.0[l].sin_cos();
        }
    }
    (s, c)
}

fn reduced4(x: F4) -> (F4, F4) {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2")]
        fn wide(x: F4) -> (F4, F4) {
            reduced(x)
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked on the line above).
            return unsafe { wide(x) };
        }
    }
    reduced(x)
}

/// sin and cos of |x| < [`LIMIT`]: the reduction, the kernels and the quadrant, branch-free.
#[inline(always)]
fn reduced<L: Lane>(x: L) -> (L, L) {
    let k = L::splat;
    // k = x·2/π rounded, held in the low bits of `big` (its last two bits are k mod 4).
    let big = x * k(std::f64::consts::FRAC_2_PI) + k(ROUNDER);
    let kf = big - k(ROUNDER);
    // x − k·P₁ is exact (Sterbenz), k·P₂ and k·P₃'s leading part are exact products.
    let t1 = x - kf * k(P1);
    let (t2, e2) = two_sum(t1, (kf * k(P2)).neg());
    let (r, e3) = two_sum(t2, (kf * k(P3)).neg());
    let y = e2 + e3;
    let (s, c) = kernels(r, y);
    let odd = big.bit(1);
    let (s, c) = (L::select(odd, c, s), L::select(odd, s.neg(), c));
    let half = big.bit(2);
    (L::select(half, s.neg(), s), L::select(half, c.neg(), c))
}

/// sin and cos of r + y, |r| ≤ π/4 + 2⁻³⁰, |y| ≤ ulp(r).
#[inline(always)]
fn kernels<L: Lane>(r: L, y: L) -> (L, L) {
    let k = L::splat;
    let z = r * r;
    let w = z * z;
    let v = z * r;
    let ps = k(S2) + z * (k(S3) + z * k(S4)) + z * w * (k(S5) + z * k(S6));
    // sin(r + y) ≈ sin r + y cos r, cos r ≈ 1 − z/2.
    let s = r + (v * (k(S1) + z * ps) + y * (k(1.0) - k(0.5) * z));
    // r = 0 only at x = ±0 (no other double is a multiple of π/2): keep the sign of zero.
    let zero = r.ge(k(0.0)) & k(0.0).ge(r);
    let s = L::select(zero, r, s);
    let pc = z * (k(C1) + z * (k(C2) + z * k(C3))) + w * w * (k(C4) + z * (k(C5) + z * k(C6)));
    let hz = k(0.5) * z;
    let one_minus = k(1.0) - hz;
    // cos r = 1 − z/2 + z²·pc/z, with the rounding of 1 − z/2 added back; cos(r + y) ≈ cos r − y r.
    let c = one_minus + (((k(1.0) - one_minus) - hz) + (z * pc - r * y));
    (s, c)
}

/// a + b as the rounded sum and its exact error (Knuth's two-sum: no condition on the order).
#[inline(always)]
fn two_sum<L: Lane>(a: L, b: L) -> (L, L) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Distance in units of the last place of the standard library's value (a subnormal-safe
    /// floor of 2⁻¹⁰⁷⁴ for values that are zero).
    fn ulps(ours: f64, reference: f64) -> f64 {
        let ulp = if reference == 0.0 {
            f64::from_bits(1)
        } else {
            let bits = reference.abs().to_bits();
            f64::from_bits(bits + 1) - reference.abs()
        };
        (ours - reference).abs() / ulp
    }

    fn check(x: f64) {
        let (s, c) = sin_cos(x);
        let (rs, rc) = x.sin_cos();
        // Values below 1e-300 in magnitude cannot occur (|sin x| ≥ 1e-20 for |x| < LIMIT away
        // from 0, where sin x = x), so an absolute floor is not needed.
        assert!(ulps(s, rs) <= 2.0, "sin({x:e}): {s:e} against {rs:e}");
        assert!(ulps(c, rc) <= 2.0, "cos({x:e}): {c:e} against {rc:e}");
    }

    #[test]
    fn hard_arguments_are_within_two_ulp() {
        let mut xs = vec![
            0.0, -0.0, 1e-300, 5e-324, 1e-8, 0.5, 1.0, 2.0, 3.0, 100.0, 1e5,
        ];
        // Multiples of π/2 as close as doubles get, and the reduction's edges.
        for k in [1.0f64, 2.0, 3.0, 4.0, 7.0, 1e3, 1e5, 6.0e5] {
            let near = k * std::f64::consts::FRAC_PI_2;
            xs.extend([
                near,
                f64::from_bits(near.to_bits() + 1),
                f64::from_bits(near.to_bits() - 1),
            ]);
            let edge = (k + 0.5) * std::f64::consts::FRAC_PI_2;
            xs.extend([edge, f64::from_bits(edge.to_bits() + 1)]);
        }
        xs.extend([
            LIMIT,
            f64::from_bits(LIMIT.to_bits() - 1),
            2.0 * LIMIT,
            1e300,
        ]);
        for x in xs {
            check(x);
            check(-x);
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert!(sin_cos(-0.0).0.is_sign_negative());
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos(f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
    }

    #[test]
    fn a_dense_scan_of_the_phase_range_is_within_one_ulp_and_mostly_exact() {
        // The phases ξ·r of a dispersion sweep: 0 to a few zone edges, densely.
        let n = 200_000;
        let mut worst: f64 = 0.0;
        let mut exact = 0;
        for i in 0..n {
            let x = i as f64 * (20.0 / n as f64) + 1e-9;
            let (s, c) = sin_cos(x);
            let (rs, rc) = x.sin_cos();
            worst = worst.max(ulps(s, rs)).max(ulps(c, rc));
            exact += usize::from(s == rs && c == rc);
        }
        // Measured: 1 ulp at worst, 94 % identical.
        assert!(worst <= 1.0, "worst {worst} ulp");
        assert!(
            exact * 10 >= 8 * n,
            "only {exact} of {n} identical to the C library"
        );
    }

    #[test]
    fn four_in_lanes_are_four_one_at_a_time() {
        let xs = [
            0.3,
            -0.0,
            2.0e6,
            f64::NAN,
            1e-300,
            1.0,
            3.0,
            -7.5,
            1e5,
            0.785,
            f64::INFINITY,
            12.0,
        ];
        for four in xs.chunks_exact(4) {
            let x = F4([four[0], four[1], four[2], four[3]]);
            let (s, c) = sin_cos4(x);
            for l in 0..4 {
                let (ws, wc) = sin_cos(x.0[l]);
                assert_eq!(s.0[l].to_bits(), ws.to_bits(), "sin {}", x.0[l]);
                assert_eq!(c.0[l].to_bits(), wc.to_bits(), "cos {}", x.0[l]);
            }
        }
    }

    proptest! {
        #[test]
        fn four_random_arguments_in_lanes_are_one_at_a_time(
            x in proptest::array::uniform4(-3e6f64..3e6),
        ) {
            let (s, c) = sin_cos4(F4(x));
            for (l, &xl) in x.iter().enumerate() {
                let (ws, wc) = sin_cos(xl);
                prop_assert_eq!(s.0[l].to_bits(), ws.to_bits());
                prop_assert_eq!(c.0[l].to_bits(), wc.to_bits());
            }
        }

        #[test]
        fn any_argument_is_within_two_ulp(x in -2e6f64..2e6) {
            check(x);
        }

        #[test]
        fn small_arguments_are_within_two_ulp(e in -30.0f64..1.0, m in 1.0f64..10.0) {
            check(m * 10f64.powf(e));
        }
    }
}
