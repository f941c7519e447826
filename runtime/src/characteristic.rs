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

use crate::packing::{Discrete, dof_map};
use nalgebra::{SMatrix, Vector3};
use std::fmt;
use std::str::FromStr;

/// A continuum model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Model {
    /// Original continuumnization (Hori et al.): SOC with θ⁺ + 2θ + θ⁻ taken as 4θ.
    Oc,
    /// Taylor order N (even); SOC is order 2.
    Order(u32),
    /// Infinite series: the exact Bloch symbol of the lattice.
    Isc,
}

/// The highest Taylor order accepted.
pub const MAX_ORDER: u32 = 400;

impl Model {
    /// Second-order continuumnization.
    pub const SOC: Model = Model::Order(2);

    /// Whether the model is positive semi-definite by construction (ISC and OC).
    pub fn is_psd(self) -> bool {
        matches!(self, Model::Isc | Model::Oc)
    }
}

impl fmt::Display for Model {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Model::Oc => write!(f, "oc"),
            Model::Order(2) => write!(f, "soc"),
            Model::Order(n) => write!(f, "order:{n}"),
            Model::Isc => write!(f, "isc"),
        }
    }
}

/// Why a model name is not understood.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown model `{0}`: use isc, soc, oc or order:N with N even, 0 ≤ N ≤ {MAX_ORDER}")]
pub struct ModelError(pub String);

impl FromStr for Model {
    type Err = ModelError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim().to_ascii_lowercase();
        match t.as_str() {
            "isc" => Ok(Model::Isc),
            "soc" => Ok(Model::SOC),
            "oc" => Ok(Model::Oc),
            _ => {
                let n = t
                    .strip_prefix("order:")
                    .and_then(|n| n.parse::<u32>().ok())
                    .filter(|n| n % 2 == 0 && *n <= MAX_ORDER)
                    .ok_or_else(|| ModelError(s.to_string()))?;
                Ok(Model::Order(n))
            }
        }
    }
}

/// The per-contact trigonometric factors at x = ξ·r and their derivatives d/dx.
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

/// Taylor sums at y of degree ≤ n: (1 − C_n(y), S_n(y), 1 − C_{n−2}(y)), by term recurrence
/// (no factorials or powers: no overflow before the true value overflows, no cancellation at
/// small y).
pub fn taylor(y: f64, n: u32) -> (f64, f64, f64) {
    let mut one_minus_c = 0.0;
    let mut one_minus_c_lower = 0.0;
    let mut s = 0.0;
    let mut term = 1.0; // y^m / m!
    for m in 1..=n {
        term *= y / m as f64;
        match m % 4 {
            1 => s += term,
            2 => {
                one_minus_c += term;
                if m + 2 <= n {
                    one_minus_c_lower += term;
                }
            }
            3 => s -= term,
            _ => {
                one_minus_c -= term;
                if m + 2 <= n {
                    one_minus_c_lower -= term;
                }
            }
        }
    }
    (one_minus_c, s, one_minus_c_lower)
}

/// The factors of a model at x = ξ·r.
pub fn factors(model: Model, x: f64) -> Factors {
    match model {
        Model::Isc => {
            let (s, c) = x.sin_cos();
            let (s2, c2) = (2.0 * s * c, c * c - s * s);
            Factors {
                uu: 4.0 * s * s,
                ut: 2.0 * s2,
                bar: 4.0 * c * c,
                bbar: 4.0 * s * s,
                d_uu: 4.0 * s2,
                d_ut: 4.0 * c2,
                d_bar: -4.0 * s2,
                d_bbar: 4.0 * s2,
            }
        }
        Model::Order(n) => {
            let (omc, s, omc_lower) = taylor(2.0 * x, n);
            Factors {
                uu: 2.0 * omc,
                ut: 2.0 * s,
                bar: 2.0 * (2.0 - omc),
                bbar: 2.0 * omc,
                d_uu: 4.0 * s,
                d_ut: if n == 0 { 0.0 } else { 4.0 * (1.0 - omc_lower) },
                d_bar: -4.0 * s,
                d_bbar: 4.0 * s,
            }
        }
        Model::Oc => Factors {
            uu: 4.0 * x * x,
            ut: 4.0 * x,
            bar: 4.0,
            bbar: 4.0 * x * x,
            d_uu: 8.0 * x,
            d_ut: 4.0,
            d_bar: 0.0,
            d_bbar: 8.0 * x,
        },
    }
}

/// The characteristic matrix R(ξ) (N×N over the kept DOFs) and, if asked, ∂R/∂ξ_k.
#[derive(Clone, Debug, PartialEq)]
pub struct Assembly<const N: usize> {
    /// R(ξ), N/m.
    pub r: SMatrix<f64, N, N>,
    /// ∂R/∂ξ_k for k = x, y, z (zero if not requested), N.
    pub grad: [SMatrix<f64, N, N>; 3],
}

/// Adds `w · M` restricted to the kept DOFs into the (row-block, column-block) of `out`.
#[inline]
fn add_block<const N: usize>(
    out: &mut SMatrix<f64, N, N>,
    map: &[usize],
    rows_rot: bool,
    cols_rot: bool,
    w: f64,
    m: &nalgebra::Matrix3<f64>,
) {
    for (i, &gi) in map.iter().enumerate() {
        if (gi >= 3) != rows_rot {
            continue;
        }
        for (j, &gj) in map.iter().enumerate() {
            if (gj >= 3) != cols_rot {
                continue;
            }
            out[(i, j)] += w * m[(gi % 3, gj % 3)];
        }
    }
}

/// The generic (interpreted) assembly of R(ξ) for any model and packing.
pub fn assemble<const N: usize>(
    d: &Discrete,
    model: Model,
    xi: &Vector3<f64>,
    grad: bool,
) -> Assembly<N> {
    let map = dof_map(d.dim);
    assert_eq!(map.len(), N, "matrix size must match the packing's DOFs");
    let mut out = Assembly {
        r: SMatrix::zeros(),
        grad: [SMatrix::zeros(); 3],
    };
    for c in &d.contacts {
        let x = xi.dot(&c.r);
        let f = factors(model, x);
        let kh_t = c.k_hat.transpose();
        add_block(&mut out.r, map, false, false, f.uu, &c.k);
        add_block(&mut out.r, map, false, true, -f.ut, &c.k_hat);
        add_block(&mut out.r, map, true, false, -f.ut, &kh_t);
        add_block(&mut out.r, map, true, true, f.bar, &c.k_bar);
        add_block(&mut out.r, map, true, true, f.bbar, &c.k_bbar);
        if grad {
            for k in 0..3 {
                let rk = c.r[k];
                if rk == 0.0 {
                    continue;
                }
                let g = &mut out.grad[k];
                add_block(g, map, false, false, f.d_uu * rk, &c.k);
                add_block(g, map, false, true, -f.d_ut * rk, &c.k_hat);
                add_block(g, map, true, false, -f.d_ut * rk, &kh_t);
                add_block(g, map, true, true, f.d_bar * rk, &c.k_bar);
                add_block(g, map, true, true, f.d_bbar * rk, &c.k_bbar);
            }
        }
    }
    out
}

/// Compile-time specialised characteristic matrices emitted by `packing!`.
pub trait Specialised: Send + Sync {
    /// The Taylor orders with specialised code (OC and ISC always are).
    fn orders(&self) -> &'static [u32];

    /// R(ξ) for a 2D packing, or `None` if this model is not specialised.
    fn assemble2(
        &self,
        d: &Discrete,
        model: Model,
        xi: &Vector3<f64>,
        grad: bool,
    ) -> Option<Assembly<3>>;

    /// R(ξ) for a 3D packing, or `None` if this model is not specialised.
    fn assemble3(
        &self,
        d: &Discrete,
        model: Model,
        xi: &Vector3<f64>,
        grad: bool,
    ) -> Option<Assembly<6>>;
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
        for m in [Model::Isc, Model::SOC, Model::Order(8), Model::Oc] {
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
