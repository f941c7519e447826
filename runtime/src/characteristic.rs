//! Characteristic matrices of the continuum models (DERIVATION.md §4), in the real symmetric
//! form used by the solver.
//!
//! The Hermitian matrix H(ξ) has real translational and rotational blocks and an imaginary
//! coupling. With P = diag(1, i·1), R = Pᴴ H P is real symmetric with the same eigenvalues:
//!
//! ```text
//! R_uu = Σ_γ f_uu(x) K        R_uθ = −Σ_γ f_uθ(x) K̂        R_θθ = Σ_γ f_bar(x) K̄ + f_bbar(x) K̿
//! ```
//!
//! with x = ξ·r and, for ISC, f_uu = f_bbar = 4 sin²x, f_uθ = 2 sin 2x, f_bar = 4 cos²x. Order N
//! replaces cos 2x, sin 2x by their Taylor polynomials C_N, S_N of degree ≤ N: f_uu = f_bbar =
//! 2(1 − C_N), f_uθ = 2 S_N, f_bar = 2(1 + C_N). SOC is order 2; OC is SOC with f_bar = 4.
//! A mode Y of R is the mode X = P Y of H: rotations carry a factor i.
//!
//! These rules (the contact terms, the weights as phases, each model's truncation, the Taylor
//! terms) are data in `continuumnize_spec::ir`; this module interprets them numerically, and
//! `packing!` prints the same data as specialised code.

use crate::discrete::{ContactBlocks, Discrete, dof_map};
use continuumnize_spec::ir::{
    BlockKind, MATRIX_TERMS, MatrixTerm, Phase, TaylorSum, Truncation, Weight, axis, is_rotation,
    taylor_term,
};
use nalgebra::{Matrix3, SMatrix, Vector3};

pub use continuumnize_spec::ir::{EvenOrder, MAX_ORDER, Model, ModelError};

/// The phase functions of y = 2ξ·r under one truncation (see [`Phase`]), each to full
/// relative accuracy.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Phases {
    /// 1 − C(y).
    pub one_minus_cos: f64,
    /// 1 + C(y).
    pub one_plus_cos: f64,
    /// S(y).
    pub sin: f64,
    /// dS/dy.
    pub cos: f64,
}

impl Phases {
    /// The value of one phase.
    #[inline(always)]
    pub fn get(&self, phase: Phase) -> f64 {
        match phase {
            Phase::OneMinusCos => self.one_minus_cos,
            Phase::OnePlusCos => self.one_plus_cos,
            Phase::Sin => self.sin,
            Phase::Cos => self.cos,
        }
    }

    /// The trigonometric phases at x = ξ·r: 1 − cos 2x = 2 sin²x and 1 + cos 2x = 2 cos²x,
    /// so that neither cancels.
    #[inline(always)]
    pub fn exact(x: f64) -> Self {
        let (s, c) = x.sin_cos();
        Self::of_sin_cos(s, c)
    }

    /// [`Phases::exact`] from s = sin x and c = cos x already at hand.
    #[inline(always)]
    pub fn of_sin_cos(s: f64, c: f64) -> Self {
        Phases {
            one_minus_cos: 2.0 * s * s,
            one_plus_cos: 2.0 * c * c,
            sin: 2.0 * s * c,
            cos: c * c - s * s,
        }
    }

    /// The phases of degree ≤ n from the Taylor sums 1 − C_n, S_n and 1 − C_{n−2} (as
    /// [`taylor`] returns them, or as specialised code evaluates them).
    #[inline(always)]
    pub fn from_taylor_sums(
        n: u32,
        one_minus_cos: f64,
        sin: f64,
        one_minus_cos_lower: f64,
    ) -> Self {
        Phases {
            one_minus_cos,
            one_plus_cos: 2.0 - one_minus_cos,
            sin,
            // dS_n/dy = C_{n−1} = C_{n−2} for even n; S_0 = 0 has no derivative.
            cos: if n == 0 {
                0.0
            } else {
                1.0 - one_minus_cos_lower
            },
        }
    }

    /// The phases at x = ξ·r under a truncation.
    #[inline]
    pub fn at(x: f64, truncation: Truncation) -> Self {
        match truncation {
            Truncation::Exact => Phases::exact(x),
            Truncation::Degree(n) => {
                let (omc, s, lower) = taylor(2.0 * x, n);
                Phases::from_taylor_sums(n, omc, s, lower)
            }
        }
    }
}

/// Taylor sums at y of degree ≤ n: (1 − C_n(y), S_n(y), 1 − C_{n−2}(y)), over the terms of
/// [`taylor_term`] by their recurrence (no factorials or powers: no overflow before the true
/// value overflows, no cancellation at small y).
pub fn taylor(y: f64, n: u32) -> (f64, f64, f64) {
    let mut one_minus_c = 0.0;
    let mut one_minus_c_lower = 0.0;
    let mut s = 0.0;
    let mut term = 1.0; // y^m / m!
    for m in 1..=n {
        let t = taylor_term(m);
        term *= y * t.step.0 as f64 / t.step.1 as f64;
        let signed = if t.negative { -term } else { term };
        match t.sum {
            TaylorSum::Sin => s += signed,
            TaylorSum::OneMinusCos => {
                one_minus_c += signed;
                if m + 2 <= n {
                    one_minus_c_lower += signed;
                }
            }
        }
    }
    (one_minus_c, s, one_minus_c_lower)
}

/// The per-contact phase weights at x = ξ·r and their derivatives d/dx.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Factors {
    /// Multiplies K in R_uu.
    pub uu: f64,
    /// Multiplies −K̂ in R_uθ.
    pub ut: f64,
    /// Multiplies K̄ in R_θθ.
    pub bar: f64,
    /// Multiplies K̿ in R_θθ.
    pub bbar: f64,
    /// d uu / dx.
    pub d_uu: f64,
    /// d ut / dx.
    pub d_ut: f64,
    /// d bar / dx.
    pub d_bar: f64,
    /// d bbar / dx.
    pub d_bbar: f64,
}

impl Factors {
    /// The weights of a model from its phases (`phases(t)` at this contact's x under each
    /// truncation the model uses), by the IR's weight rules and the model's truncation.
    #[inline(always)]
    pub fn of(model: Model, phases: impl Fn(Truncation) -> Phases) -> Factors {
        let main = model.truncation(Weight::Uu);
        let at_main = phases(main);
        let weight = |w: Weight| -> (f64, f64) {
            let t = model.truncation(w);
            let p = if t == main { at_main } else { phases(t) };
            let r = w.rule();
            (
                r.scale * p.get(r.phase),
                r.scale * (r.derivative_scale * p.get(r.derivative_phase)),
            )
        };
        let (uu, d_uu) = weight(Weight::Uu);
        let (ut, d_ut) = weight(Weight::Ut);
        let (bar, d_bar) = weight(Weight::Bar);
        let (bbar, d_bbar) = weight(Weight::Bbar);
        Factors {
            uu,
            ut,
            bar,
            bbar,
            d_uu,
            d_ut,
            d_bar,
            d_bbar,
        }
    }

    /// One weight.
    #[inline(always)]
    pub fn weight(&self, w: Weight) -> f64 {
        match w {
            Weight::Uu => self.uu,
            Weight::Ut => self.ut,
            Weight::Bar => self.bar,
            Weight::Bbar => self.bbar,
        }
    }

    /// One weight's derivative d/dx.
    #[inline(always)]
    pub fn derivative(&self, w: Weight) -> f64 {
        match w {
            Weight::Uu => self.d_uu,
            Weight::Ut => self.d_ut,
            Weight::Bar => self.d_bar,
            Weight::Bbar => self.d_bbar,
        }
    }
}

/// The factors of a model at x = ξ·r.
pub fn factors(model: Model, x: f64) -> Factors {
    Factors::of(model, |t| Phases::at(x, t))
}

/// The characteristic matrix R(ξ) (N×N over the kept DOFs) and, if asked, ∂R/∂ξ_k.
#[derive(Clone, Debug, PartialEq)]
pub struct Assembly<const N: usize> {
    /// R(ξ), N/m.
    pub r: SMatrix<f64, N, N>,
    /// ∂R/∂ξ_k for k = x, y, z (zero if not requested), N.
    pub grad: [SMatrix<f64, N, N>; 3],
}

impl<const N: usize> Assembly<N> {
    /// All zero (a buffer for [`assemble_into`] and [`Specialised`]).
    pub fn zeros() -> Self {
        Assembly {
            r: SMatrix::zeros(),
            grad: [SMatrix::zeros(); 3],
        }
    }
}

fn block_of(c: &ContactBlocks, kind: BlockKind) -> &Matrix3<f64> {
    match kind {
        BlockKind::K => &c.k,
        BlockKind::KHat => &c.k_hat,
        BlockKind::KBar => &c.k_bar,
        BlockKind::KBbar => &c.k_bbar,
    }
}

/// Adds `w · m` restricted to the kept DOFs into the term's quadrant of `out` (`m` already
/// transposed if the term says so).
#[inline]
fn add_term<const N: usize>(
    out: &mut SMatrix<f64, N, N>,
    map: &[usize],
    term: &MatrixTerm,
    w: f64,
    m: &Matrix3<f64>,
) {
    for (i, &gi) in map.iter().enumerate() {
        if is_rotation(gi) != term.rows_rotation {
            continue;
        }
        for (j, &gj) in map.iter().enumerate() {
            if is_rotation(gj) != term.cols_rotation {
                continue;
            }
            out[(i, j)] += w * m[(axis(gi), axis(gj))];
        }
    }
}

/// The generic (interpreted) assembly of R(ξ) for any model and packing: every contact term
/// of the IR, dense over the kept DOFs.
pub fn assemble<const N: usize>(
    d: &Discrete,
    model: Model,
    xi: &Vector3<f64>,
    grad: bool,
) -> Assembly<N> {
    let mut out = Assembly::zeros();
    assemble_into(d, model, xi, grad, &mut out);
    out
}

/// [`assemble`] into a caller's buffer (overwritten).
pub fn assemble_into<const N: usize>(
    d: &Discrete,
    model: Model,
    xi: &Vector3<f64>,
    grad: bool,
    out: &mut Assembly<N>,
) {
    let map = dof_map(d.dim);
    assert_eq!(map.len(), N, "matrix size must match the packing's DOFs");
    out.r.fill(0.0);
    for g in out.grad.iter_mut() {
        g.fill(0.0);
    }
    for c in &d.contacts {
        let f = factors(model, xi.dot(&c.r));
        for term in &MATRIX_TERMS {
            let block = block_of(c, term.block);
            let m = if term.transpose {
                block.transpose()
            } else {
                *block
            };
            add_term(&mut out.r, map, term, term.sign * f.weight(term.weight), &m);
            if grad {
                for k in 0..3 {
                    let rk = c.r[k];
                    if rk == 0.0 {
                        continue;
                    }
                    let w = term.sign * f.derivative(term.weight) * rk;
                    add_term(&mut out.grad[k], map, term, w, &m);
                }
            }
        }
    }
}

/// Compile-time specialised characteristic matrices emitted by `packing!`.
pub trait Specialised: Send + Sync {
    /// The Taylor orders with specialised code (OC and ISC always are).
    fn orders(&self) -> &'static [u32];

    /// R(ξ) (and ∂R/∂ξ if `grad`, else zeros) of a 2D packing written into `out`; `false`
    /// (and `out` untouched) if this model is not specialised. In place, so that the hot path
    /// copies no matrices.
    fn assemble2(
        &self,
        d: &Discrete,
        model: Model,
        xi: &Vector3<f64>,
        grad: bool,
        out: &mut Assembly<3>,
    ) -> bool;

    /// R(ξ) of a 3D packing into `out`, as [`Specialised::assemble2`].
    fn assemble3(
        &self,
        d: &Discrete,
        model: Model,
        xi: &Vector3<f64>,
        grad: bool,
        out: &mut Assembly<6>,
    ) -> bool;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_names_round_trip() {
        for s in ["isc", "soc", "oc", "order:0", "order:8", "order:200"] {
            let m: Model = s.parse().unwrap();
            assert_eq!(
                m.to_string(),
                if s == "order:2" {
                    "soc".into()
                } else {
                    s.to_string()
                }
            );
        }
        assert_eq!("order:2".parse::<Model>().unwrap(), Model::SOC);
        for bad in ["order:3", "order:", "isc2", "order:-2", "order:1000"] {
            assert!(bad.parse::<Model>().is_err(), "{bad}");
        }
    }

    #[test]
    fn taylor_converges_to_trigonometry() {
        for &y in &[1e-8, 0.3, 1.0, 3.0, 6.0] {
            let (omc, s, _) = taylor(y, 120);
            assert!(
                (omc - 2.0 * (y / 2.0).sin().powi(2)).abs() <= 1e-15 * (1.0 + omc.abs()),
                "{y}"
            );
            assert!((s - y.sin()).abs() <= 4e-16 * (1.0 + y), "{y}");
        }
        // Small y: relative accuracy, no cancellation.
        let (omc, s, _) = taylor(1e-9, 2);
        assert_eq!(omc, 0.5e-18);
        assert_eq!(s, 1e-9);
    }

    #[test]
    fn order_factors_match_soc_and_oc() {
        let x = 0.37;
        let soc = factors(Model::SOC, x);
        let oc = factors(Model::Oc, x);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * (1.0 + b.abs());
        assert!(close(soc.uu, 4.0 * x * x));
        assert!(close(soc.ut, 4.0 * x));
        assert!(close(soc.bar, 4.0 * (1.0 - x * x)));
        assert!(close(soc.bbar, 4.0 * x * x));
        assert!(close(oc.bar, 4.0) && close(oc.bbar, soc.bbar) && close(oc.uu, soc.uu));
        // Derivatives by central differences.
        for m in [Model::Isc, Model::SOC, Model::order_const(8), Model::Oc] {
            let (h, f) = (1e-6, factors(m, x));
            let (p, q) = (factors(m, x + h), factors(m, x - h));
            let fd = |a: f64, b: f64| (a - b) / (2.0 * h);
            assert!((fd(p.uu, q.uu) - f.d_uu).abs() < 1e-8, "{m}");
            assert!((fd(p.ut, q.ut) - f.d_ut).abs() < 1e-8, "{m}");
            assert!((fd(p.bar, q.bar) - f.d_bar).abs() < 1e-8, "{m}");
            assert!((fd(p.bbar, q.bbar) - f.d_bbar).abs() < 1e-8, "{m}");
        }
    }
}
