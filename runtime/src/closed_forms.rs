//! Closed forms of the long-wave properties (DERIVATION.md §6) for the running and stack bonds,
//! to print beside the computed values and to test against.

use crate::packing::{Material, Params};

/// One closed-form quantity.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Closed {
    /// What it is, e.g. `c_p(0°)`.
    pub name: String,
    /// Its value (m/s, rad/s or dimensionless).
    pub value: f64,
    /// Where it comes from, e.g. `Table 2`.
    pub source: &'static str,
}

/// The closed forms for a built-in bond by name, if it has them.
pub fn closed_forms(packing: &str, params: &Params, m: &Material) -> Option<Vec<Closed>> {
    let (a1, a2) = (params.get("a1")?, params.get("a2")?);
    let (k, h, rho) = (m.k, m.h, m.rho);
    let c = |name: &str, value: f64, source| Closed {
        name: name.to_string(),
        value,
        source,
    };
    match packing {
        "running-bond" => {
            let (eta, gamma) = (h / k, a2 / a1);
            let alpha =
                (1.0 + 4.0 * eta * gamma) / (1.0 + 4.0 * eta * gamma + 4.0 * eta * gamma * gamma);
            let cs = (2.0 * k * a2 * eta * alpha / rho).sqrt();
            Some(vec![
                c(
                    "c_p(0°)",
                    (k * a2 * (eta + 4.0 * gamma) / (2.0 * rho * gamma * gamma)).sqrt(),
                    "Table 2",
                ),
                c("c_s(0°)", cs, "Table 2"),
                c("s-mode θ3/(iξ u2) at 0°", alpha, "Table 2, corrected"),
                c("c_p(90°)", (2.0 * k * a2 / rho).sqrt(), "Table 1"),
                c("c_s(90°)", cs, "Table 1"),
                c(
                    "s-mode θ3/(iξ u1) at 90°",
                    -(1.0 - alpha),
                    "Table 1, corrected",
                ),
                c(
                    "ω_spin",
                    ((3.0 * k * a1 * a1 + 12.0 * h * a1 * a2 + 12.0 * h * a2 * a2)
                        / (2.0 * rho * a1 * a1 * a2 + 2.0 * rho * a2.powi(3)))
                    .sqrt(),
                    "Eq. 8",
                ),
            ])
        }
        "stack-bond" => {
            let cs = (2.0 * h * a1 * a2 / (rho * (a1 + a2))).sqrt();
            Some(vec![
                c("c_p(0°)", (2.0 * k * a1 / rho).sqrt(), "DERIVATION §6"),
                c("c_s(0°)", cs, "DERIVATION §6"),
                c("c_p(90°)", (2.0 * k * a2 / rho).sqrt(), "DERIVATION §6"),
                c("c_s(90°)", cs, "DERIVATION §6"),
                c(
                    "ω_spin",
                    (6.0 * h * (a1 + a2) / (rho * (a1 * a1 + a2 * a2))).sqrt(),
                    "DERIVATION §6",
                ),
            ])
        }
        _ => None,
    }
}
