//! How the recorded components are combined into one spectrum, and the polarisation of a
//! spectral peak.
//!
//! Each component's amplitude spectrum is kept. The combined spectrum weights each component by
//! the square root of its inertia — √m for a translation, √I for a rotation — and adds powers:
//! A = √(Σ_c m_c |S_c|²). This is the spectrum of the square root of kinetic energy per block
//! (units √kg·m), the same weighting as the kinetic-energy shares that label the branches of
//! the dispersion engine: a mass-normalised mode of any branch has combined amplitude 1, so a
//! weak p ridge is neither hidden by nor mistaken for the strong rotation of the r ridge, and a
//! ridge's polarisation (which component carries its energy) can be read off and compared with
//! the label of the branch it is assigned to.

use continuumnize_formats::strips::Direction;
use continuumnize_runtime::label::{Label, dominant};
use continuumnize_runtime::packing::Discrete;

/// √(inertia) of each component, √kg for translations and √(kg·m²) for rotations.
pub fn component_weights(discrete: &Discrete, components: &[String]) -> Vec<f64> {
    components
        .iter()
        .map(|c| match c.as_str() {
            "theta1" => discrete.inertia[0].sqrt(),
            "theta2" => discrete.inertia[1].sqrt(),
            "theta3" => discrete.inertia[2].sqrt(),
            _ => discrete.mass.sqrt(),
        })
        .collect()
}

/// The share slot (p, s, f, r, t) a component's energy counts towards along a strip.
pub fn share_slot(component: &str, direction: Direction) -> usize {
    match (component, direction) {
        ("u1", Direction::Horizontal) | ("u2", Direction::Vertical) => 0,
        ("u2", Direction::Horizontal) | ("u1", Direction::Vertical) => 1,
        ("u3", _) => 2,
        ("theta3", _) => 3,
        _ => 4,
    }
}

/// Kinetic-energy shares (p, s, f, r, t) of a peak from the components' amplitudes there
/// (`amplitudes[c]` in m or rad, `weights[c]` from [`component_weights`]), and the dominant label.
pub fn polarisation(
    components: &[String],
    weights: &[f64],
    amplitudes: &[f64],
    direction: Direction,
) -> ([f64; 5], Label) {
    let mut sh = [0.0; 5];
    for ((c, w), a) in components.iter().zip(weights).zip(amplitudes) {
        sh[share_slot(c, direction)] += (w * a).powi(2);
    }
    let total: f64 = sh.iter().sum();
    if total > 0.0 {
        sh.iter_mut().for_each(|s| *s /= total);
    }
    (sh, dominant(&sh))
}
