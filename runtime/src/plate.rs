//! The out-of-plane block (u3, θ1, θ2) of a single-leaf wall with the Kirchhoff part of its
//! rotations taken out exactly, so that the flexural branch keeps full relative accuracy at
//! small ξ.
//!
//! In R(ξ) the flexural ω² ∝ ξ⁴ is what is left of entries ∝ ξ² once the rotations that follow
//! the slope of u3 cancel them: assembled and then solved, it carries an error ε/(ξa)² (3e-3 at
//! ξa = 1e-6). With every contact in the mid-plane (r₃ = 0), the substitution
//! Y_θ = ψ + g u3, g = (ξ_y, −ξ_x) (θ1, θ2 in the real form of `characteristic`), makes each
//! contact's terms exact: K̂ g = x K e₃ and gᵀK̄g = x² K₃₃ with x = ξ·r, so
//!
//! ```text
//! R'₀₀ = Σ_γ φ(x) K₃₃ + f̿(x) gᵀK̿g          φ = f_uu − 2x f_uθ + x² f̄
//! R'₀ⱼ = Σ_γ χ(x) K̂₃ⱼ + f̿(x) (K̿g)ⱼ          χ = x f̄ − f_uθ
//! R'ⱼₖ = R_θⱼθₖ
//! ```
//!
//! where φ and χ are evaluated from their own series (ISC: φ = 4h², χ = −4h cos x with
//! h = sin x − x cos x; order N: the Taylor coefficients combined in integers, so the exact
//! zeros of the x², x⁴ and x terms stay exact). The mass becomes M' = TᵀMT; in the mass-scaled
//! form the problem is A'w = λNw, reduced by the Cholesky factor of N taken with u3 first, so
//! that the u3 row sees only the small entries.

use crate::characteristic::{Assembly, Factors, Model, Phases, factors};
use crate::packing::{Dim, Discrete};
use continuumnize_spec::ir::{Truncation, Weight};
use nalgebra::{Matrix3, Vector3};

/// The kept-DOF indices of u3, θ1, θ2 in a 3D point (the out-of-plane block).
pub const OUT: [usize; 3] = [2, 3, 4];

/// φ, dφ/dx, χ, dχ/dx of a model at x = ξ·r.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Condensed {
    /// φ = f_uu − 2x f_uθ + x² f̄.
    pub phi: f64,
    /// dφ/dx.
    pub d_phi: f64,
    /// χ = x f̄ − f_uθ.
    pub chi: f64,
    /// dχ/dx.
    pub d_chi: f64,
    /// f̿, the weight of K̿ (as [`crate::characteristic::Factors::bbar`]).
    pub bbar: f64,
    /// df̿/dx.
    pub d_bbar: f64,
}

/// The coefficients (−1)^{k+1} 2k/(2k+1)! of x^{2k+1} in h(x), k = 1 … 9: at |x| < 0.5 the
/// tenth term is below 1e-21 of the first.
const H_SERIES: [f64; 9] = {
    let mut c = [0.0; 9];
    let mut fact = 6.0; // (2k+1)! at k = 1
    let mut k = 1;
    while k <= 9 {
        let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
        c[k - 1] = sign * (2 * k) as f64 / fact;
        fact *= ((2 * k + 2) * (2 * k + 3)) as f64;
        k += 1;
    }
    c
};

/// h(x) = sin x − x cos x and h'(x) = x sin x from s = sin x, c = cos x, h to full relative
/// accuracy.
fn h_of(x: f64, s: f64, c: f64) -> (f64, f64) {
    let h = if x.abs() < 0.5 {
        // The leading terms of sin x and x cos x cancel exactly in the coefficients, not in
        // the sum; the series alternates with terms falling by ≥ 80× per step.
        let x2 = x * x;
        let tail = H_SERIES.iter().rev().fold(0.0, |acc, &k| acc * x2 + k);
        x * x2 * tail
    } else {
        s - x * c
    };
    (h, x * s)
}

/// The degree each weight is truncated at (`None`: exact), for φ and χ.
fn degrees(model: Model) -> [Option<u32>; 3] {
    [Weight::Uu, Weight::Ut, Weight::Bar].map(|w| match model.truncation(w) {
        Truncation::Exact => None,
        Truncation::Degree(n) => Some(n),
    })
}

/// φ, χ and their derivatives at x for `model`.
pub fn condensed(model: Model, x: f64) -> Condensed {
    match degrees(model) {
        [None, None, None] => {
            let (s, c) = x.sin_cos();
            let (h, dh) = h_of(x, s, c);
            // f̿ by the weights' own rule, from the same sin x and cos x.
            let f = Factors::of(model, |_| Phases::of_sin_cos(s, c));
            Condensed {
                phi: 4.0 * h * h,
                d_phi: 8.0 * h * dh,
                chi: -4.0 * c * h,
                d_chi: 4.0 * s * h - 4.0 * c * dh,
                bbar: f.bbar,
                d_bbar: f.d_bbar,
            }
        }
        d => {
            // Mixed truncations (no model has them): exact weights count as very high degree.
            let n = |o: Option<u32>| o.unwrap_or(crate::characteristic::MAX_ORDER);
            let f = factors(model, x);
            Condensed {
                bbar: f.bbar,
                d_bbar: f.d_bbar,
                ..taylor_condensed(n(d[0]), n(d[1]), n(d[2]), x)
            }
        }
    }
}

/// φ and χ of Taylor-truncated weights (f_uu to degree `nu` in y = 2x, f_uθ's S to `nt`, f̄'s C
/// to `nb`), summed by powers of x with integer brackets: with σ_p = (−1)^{p/2+1} and
/// t_p = 2^{p−1}x^p/p!, the x^p term of φ is σ_p t_p (4[p ≤ nu] − 4p[p−1 ≤ nt] + p(p−1)[p−2 ≤ nb])
/// (p ≥ 4; at p = 2 the bracket is 4[2 ≤ nu] − 8[1 ≤ nt] + 4); with τ_q = (−1)^{(q−1)/2} and
/// v_q = 2^q x^q/q!, the x^q term of χ is τ_q v_q (q[q−1 ≤ nb] − 2[q ≤ nt]) (q ≥ 3; at q = 1,
/// (4 − 4[1 ≤ nt]) x).
fn taylor_condensed(nu: u32, nt: u32, nb: u32, x: f64) -> Condensed {
    let x2 = x * x;
    let b = |c: bool| i64::from(c);
    // φ over t_p, its derivative u_p = 2^{p−1}x^{p−1}/(p−1)!.
    let (phi, d_phi) = series(2, nu.max(nt + 1).max(nb + 2), x2, 2.0 * x, x2, |p| {
        let pi = i64::from(p);
        let bracket = if p == 2 {
            4 * b(2 <= nu) - 8 * b(1 <= nt) + 4
        } else {
            4 * b(p <= nu) - 4 * pi * b(p - 1 <= nt) + pi * (pi - 1) * b(p - 2 <= nb)
        };
        if (p / 2) % 2 == 1 { bracket } else { -bracket }
    });
    // χ over v_q, its derivative w_q = 2^q x^{q−1}/(q−1)!.
    let (chi, d_chi) = series(1, (nb + 1).max(nt).max(1), 2.0 * x, 2.0, x2, |q| {
        let bracket = if q == 1 {
            2 - 2 * b(1 <= nt)
        } else {
            i64::from(q) * b(q - 1 <= nb) - 2 * b(q <= nt)
        };
        if (q / 2).is_multiple_of(2) {
            bracket
        } else {
            -bracket
        }
    });
    Condensed {
        phi,
        d_phi,
        chi,
        d_chi,
        bbar: 0.0,
        d_bbar: 0.0,
    }
}

/// Σ c(n) t_n and Σ c(n) u_n over n = first, first + 2, … ≤ top, where t and u start at `t0`,
/// `u0` and step as 2^n x^n/n! and its derivative do (t_{n+2} = t_n 4x²/((n+1)(n+2)),
/// u_{n+2} = u_n 4x²/(n(n+1))), `c` an integer.
fn series(first: u32, top: u32, t0: f64, u0: f64, x2: f64, c: impl Fn(u32) -> i64) -> (f64, f64) {
    let step = 4.0 * x2;
    let (mut t, mut u) = (t0, u0);
    let (mut sum, mut d_sum) = (0.0, 0.0);
    let mut n = first;
    while n <= top {
        let k = c(n);
        if k != 0 {
            sum += k as f64 * t;
            d_sum += k as f64 * u;
        }
        t *= step / f64::from((n + 1) * (n + 2));
        u *= step / f64::from(n * (n + 1));
        n += 2;
    }
    (sum, d_sum)
}

/// Whether a packing's flexural block can be condensed: 3D, every contact in the mid-plane.
pub fn applies(d: &Discrete) -> bool {
    d.dim == Dim::Three && d.contacts.iter().all(|c| c.r.z == 0.0)
}

/// The condensed out-of-plane block at one ξ, mass-scaled and reduced: what the eigen-solver
/// takes, and what turns its eigenvectors back into modes and group velocities.
#[derive(Clone, Debug, PartialEq)]
pub struct Plate {
    /// L⁻¹ A' L⁻ᵀ, symmetric (u3, θ1, θ2), 1/s².
    pub a: Matrix3<f64>,
    /// L⁻ᵀ: the eigenvectors v of `a` are w = L⁻ᵀ v in the substituted DOFs.
    pub linv_t: Matrix3<f64>,
    /// G (mass-scaled g) on θ1, θ2: the modes are z = (w₀, w₁ + G₀ w₀, w₂ + G₁ w₀).
    pub g: [f64; 2],
    /// ∂A'/∂ξ_k, k = x, y (zeros unless asked; ∂/∂ξ_z is zero in the mid-plane).
    pub grad_a: [Matrix3<f64>; 2],
    /// ∂G/∂ξ_k, k = x, y: ∂N/∂ξ_k is [[2 G·∂G, ∂Gᵀ], [∂G, 0]].
    pub grad_g: [[f64; 2]; 2],
}

impl Plate {
    /// The condensed block of `model` at ξ from the assembly `full` of the same point (its
    /// θθ entries and their gradients are kept) and the kept DOFs' 1/√m `s`; `None` where its
    /// numbers overflow (ξ beyond 1e150 rad/m or so: the plain solve answers there).
    pub fn new(
        d: &Discrete,
        model: Model,
        xi: &Vector3<f64>,
        full: &Assembly<6>,
        s: &[f64; 6],
        grad: bool,
    ) -> Option<Plate> {
        let g = [xi.y, -xi.x];
        // ∂g/∂ξ_k on (θ1, θ2).
        const DG: [[f64; 2]; 3] = [[0.0, -1.0], [1.0, 0.0], [0.0, 0.0]];
        let mut r00 = 0.0;
        let mut r0 = [0.0; 2];
        let mut d00 = [0.0; 3];
        let mut d0 = [[0.0; 2]; 3];
        for c in &d.contacts {
            let x = xi.dot(&c.r);
            let f = condensed(model, x);
            let kb = |i: usize, j: usize| c.k_bbar[(i, j)];
            let kbg = [
                kb(0, 0) * g[0] + kb(0, 1) * g[1],
                kb(1, 0) * g[0] + kb(1, 1) * g[1],
            ];
            let gkg = g[0] * kbg[0] + g[1] * kbg[1];
            let k33 = c.k[(2, 2)];
            let kh = [c.k_hat[(2, 0)], c.k_hat[(2, 1)]];
            r00 += f.phi * k33 + f.bbar * gkg;
            for j in 0..2 {
                r0[j] += f.chi * kh[j] + f.bbar * kbg[j];
            }
            if grad {
                // ∂/∂ξ_z is zero: every contact is in the mid-plane and g has no ξ_z.
                for k in 0..2 {
                    let rk = c.r[k];
                    let dg = DG[k];
                    let kbdg = [
                        kb(0, 0) * dg[0] + kb(0, 1) * dg[1],
                        kb(1, 0) * dg[0] + kb(1, 1) * dg[1],
                    ];
                    let dgkg = dg[0] * kbg[0] + dg[1] * kbg[1];
                    d00[k] += rk * (f.d_phi * k33 + f.d_bbar * gkg) + 2.0 * f.bbar * dgkg;
                    for j in 0..2 {
                        d0[k][j] += rk * (f.d_chi * kh[j] + f.d_bbar * kbg[j]) + f.bbar * kbdg[j];
                    }
                }
            }
        }
        let su = s[OUT[0]];
        let st = [s[OUT[1]], s[OUT[2]]];
        // The mass-scaled g: G_j = g_j √(J_j/m).
        let scale = [su / st[0], su / st[1]];
        let gg = [g[0] * scale[0], g[1] * scale[1]];
        let mut ap = Matrix3::zeros();
        ap[(0, 0)] = r00 * su * su;
        for j in 0..2 {
            let v = r0[j] * su * st[j];
            ap[(0, j + 1)] = v;
            ap[(j + 1, 0)] = v;
            for k in 0..2 {
                ap[(j + 1, k + 1)] = full.r[(OUT[j + 1], OUT[k + 1])] * st[j] * st[k];
            }
        }
        let linv = cholesky_inverse(gg)?;
        let a = linv * ap * linv.transpose();
        let a = (a + a.transpose()) * 0.5;
        if !a.iter().all(|v| v.is_finite()) {
            return None;
        }
        let mut grad_a = [Matrix3::zeros(); 2];
        let grad_g = [
            [DG[0][0] * scale[0], DG[0][1] * scale[1]],
            [DG[1][0] * scale[0], DG[1][1] * scale[1]],
        ];
        if grad {
            for k in 0..2 {
                let m = &mut grad_a[k];
                m[(0, 0)] = d00[k] * su * su;
                for j in 0..2 {
                    let v = d0[k][j] * su * st[j];
                    m[(0, j + 1)] = v;
                    m[(j + 1, 0)] = v;
                    for l in 0..2 {
                        m[(j + 1, l + 1)] = full.grad[k][(OUT[j + 1], OUT[l + 1])] * st[j] * st[l];
                    }
                }
            }
        }
        Some(Plate {
            a,
            linv_t: linv.transpose(),
            g: gg,
            grad_a,
            grad_g,
        })
    }

    /// The substituted-DOF vector w = L⁻ᵀ v of an eigenvector v of [`Plate::a`].
    pub fn w(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.linv_t * v
    }

    /// The mass-scaled mode z (u3, θ1, θ2) of w: unit length when v is.
    pub fn z(&self, w: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(w[0], w[1] + self.g[0] * w[0], w[2] + self.g[1] * w[0])
    }

    /// dλ/dξ_k (k = x, y, z) of the eigenpair (λ, w), 1/s² per rad/m: wᵀ(∂A' − λ ∂N)w.
    pub fn d_lambda(&self, lambda: f64, w: &Vector3<f64>) -> [f64; 3] {
        let d = |k: usize| {
            let (m, dg) = (&self.grad_a[k], self.grad_g[k]);
            let wa = w[0] * w[0] * m[(0, 0)]
                + w[1] * w[1] * m[(1, 1)]
                + w[2] * w[2] * m[(2, 2)]
                + 2.0 * (w[0] * (w[1] * m[(1, 0)] + w[2] * m[(2, 0)]) + w[1] * w[2] * m[(2, 1)]);
            // wᵀ ∂N w = 2 w₀ (w₀ G·∂G + ∂G·(w₁, w₂)).
            let wn = 2.0
                * w[0]
                * (w[0] * (self.g[0] * dg[0] + self.g[1] * dg[1]) + dg[0] * w[1] + dg[1] * w[2]);
            wa - lambda * wn
        };
        [d(0), d(1), 0.0]
    }
}

/// L⁻¹ of the Cholesky factor L (lower, u3 first) of N = [[1 + |G|², Gᵀ], [G, I]], in closed
/// form: with s = √(1 + |G|²) and q = √(1 + G₁²),
/// L⁻¹ = [[1/s, 0, 0], [−G₀/(s q), s/q, 0], [−G₁/q, G₀G₁/q, q]] (`None` if it overflows).
fn cholesky_inverse(g: [f64; 2]) -> Option<Matrix3<f64>> {
    let s = 1f64.hypot(g[0].hypot(g[1]));
    let q = 1f64.hypot(g[1]);
    #[rustfmt::skip]
    let linv = Matrix3::new(
        1.0 / s, 0.0, 0.0,
        -g[0] / (s * q), s / q, 0.0,
        -g[1] / q, g[0] * g[1] / q, q,
    );
    linv.iter().all(|v| v.is_finite()).then_some(linv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::characteristic::factors;

    /// φ and χ from the weights directly, where they do not cancel (x not small).
    fn direct(model: Model, x: f64) -> (f64, f64) {
        let f = factors(model, x);
        (f.uu - 2.0 * x * f.ut + x * x * f.bar, x * f.bar - f.ut)
    }

    #[test]
    fn the_series_are_the_weights_combined() {
        let models = [
            Model::Isc,
            Model::Oc,
            Model::SOC,
            Model::order_const(0),
            Model::order_const(4),
            Model::order_const(8),
            Model::order_const(32),
        ];
        for m in models {
            for x in [0.3, 0.7, 1.2, -0.9, 2.5] {
                let c = condensed(m, x);
                let (phi, chi) = direct(m, x);
                let scale = factors(m, x).uu.abs() + 1.0;
                assert!(
                    (c.phi - phi).abs() <= 1e-13 * scale,
                    "{m} {x}: {} {phi}",
                    c.phi
                );
                assert!(
                    (c.chi - chi).abs() <= 1e-13 * scale,
                    "{m} {x}: {} {chi}",
                    c.chi
                );
                let f = factors(m, x);
                assert_eq!((c.bbar, c.d_bbar), (f.bbar, f.d_bbar), "{m} {x}");
                // Derivatives by central differences.
                let e = 1e-6;
                let (p, q) = (condensed(m, x + e), condensed(m, x - e));
                let tol = |d: f64| 1e-8 * (1.0 + d.abs());
                assert!(
                    ((p.phi - q.phi) / (2.0 * e) - c.d_phi).abs() < tol(c.d_phi),
                    "{m} {x}"
                );
                assert!(
                    ((p.chi - q.chi) / (2.0 * e) - c.d_chi).abs() < tol(c.d_chi),
                    "{m} {x}"
                );
            }
        }
    }

    #[test]
    fn the_closed_form_factor_reduces_the_mass_to_the_identity() {
        for g in [
            [0.0, 0.0],
            [0.3, -1.7],
            [-25.0, 4.0],
            [1e-9, 3e5],
            [2e3, -7e2],
        ] {
            let n = Matrix3::new(
                1.0 + g[0] * g[0] + g[1] * g[1],
                g[0],
                g[1],
                g[0],
                1.0,
                0.0,
                g[1],
                0.0,
                1.0,
            );
            let l = cholesky_inverse(g).unwrap();
            // L⁻¹ lower triangular, and L⁻¹ N L⁻ᵀ = I to the rounding of products of N's
            // entries (up to 1 + |G|²) with L⁻¹'s.
            assert_eq!((l[(0, 1)], l[(0, 2)], l[(1, 2)]), (0.0, 0.0, 0.0));
            let i = l * n * l.transpose();
            let scale = 1.0 + g[0] * g[0] + g[1] * g[1];
            assert!(
                (i - Matrix3::identity()).abs().max() <= 8.0 * f64::EPSILON * scale,
                "{g:?}: {i}"
            );
        }
        assert!(cholesky_inverse([1e300, 1e300]).is_none());
    }

    #[test]
    fn the_leading_terms_are_exact_at_small_x() {
        let x = 1e-9;
        // ISC and orders ≥ 6: φ = 4x⁶/9, χ = −4x³/3 to first order.
        for m in [Model::Isc, Model::order_const(6), Model::order_const(32)] {
            let c = condensed(m, x);
            assert!((c.phi / (4.0 * x.powi(6) / 9.0) - 1.0).abs() < 1e-15, "{m}");
            assert!(
                (c.chi / (-4.0 * x.powi(3) / 3.0) - 1.0).abs() < 1e-15,
                "{m}"
            );
        }
        // SOC: φ = −4x⁴, χ = −4x³; OC: both exactly zero; order 0: φ = 4x², χ = 4x.
        let soc = condensed(Model::SOC, x);
        assert!((soc.phi / (-4.0 * x.powi(4)) - 1.0).abs() < 1e-15);
        assert!((soc.chi / (-4.0 * x.powi(3)) - 1.0).abs() < 1e-15);
        let oc = condensed(Model::Oc, 0.4);
        assert_eq!((oc.phi, oc.chi, oc.d_phi, oc.d_chi), (0.0, 0.0, 0.0, 0.0));
        let zero = condensed(Model::order_const(0), x);
        assert_eq!((zero.phi, zero.chi), (4.0 * x * x, 4.0 * x));
    }
}
