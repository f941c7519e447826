//! Closed forms of long-wave properties (DERIVATION.md §6), to print beside the computed values
//! and to test against. A packing that has them returns them from `Packing::closed_forms`; the
//! built-in running and stack bonds do (`continuumnize-packings`).

use crate::discrete::{Material, Params};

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

impl Closed {
    /// A named value with its source.
    pub fn new(name: &str, value: f64, source: &'static str) -> Self {
        Closed {
            name: name.to_string(),
            value,
            source,
        }
    }
}

/// The closed forms of one packing.
pub trait ClosedForms: Send + Sync {
    /// Every closed-form quantity at these parameters and material (`None` if the parameters
    /// they need are missing).
    fn evaluate(&self, params: &Params, material: &Material) -> Option<Vec<Closed>>;
}
