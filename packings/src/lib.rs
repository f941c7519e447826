//! Built-in packings, declared with `packing!`; each has a TOML twin in `packings/toml/`. The
//! running and stack bonds carry their closed forms (DERIVATION.md §6).

use continuumnize_macros::packing;
use continuumnize_runtime::closed_forms::{Closed, ClosedForms};
use continuumnize_runtime::{Material, Packing, Params};

mod resolve;
pub use resolve::{ResolveError, resolve, resolve_for_scene};

packing! {
    /// Running (stretcher) bond of the paper's Fig. 2: bricks 2a1 × 2a2 × 2b, each course
    /// shifted by half a brick. Defaults: the paper's 60 × 30 × 40 mm bricks.
    #[packing(crate = ::continuumnize_runtime, closed_forms = RunningBondForms)]
    pub RunningBond {
        name: "running-bond",
        dim: 2,
        orders: [2, 4, 6, 8, 12, 16, 24, 32],
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        block: cuboid(a1, a2, b),
        contacts: {
            head:      { r: [a1, 0],     n: [1, 0], t: [0, 1],  half: [a2, b] },
            bed_right: { r: [a1/2, a2],  n: [0, 1], t: [-1, 0], half: [a1/2, b] },
            bed_left:  { r: [-a1/2, a2], n: [0, 1], t: [-1, 0], half: [a1/2, b] },
        },
    }
}

packing! {
    /// Stack bond: bricks 2a1 × 2a2 × 2b in aligned columns (continuous head joints).
    #[packing(crate = ::continuumnize_runtime, closed_forms = StackBondForms)]
    pub StackBond {
        name: "stack-bond",
        dim: 2,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        block: cuboid(a1, a2, b),
        contacts: {
            head: { r: [a1, 0], n: [1, 0], t: [0, 1],  half: [a2, b] },
            bed:  { r: [0, a2], n: [0, 1], t: [-1, 0], half: [a1, b] },
        },
    }
}

packing! {
    /// Single-leaf running-bond wall with all six DOFs per brick: the in-plane running bond of
    /// Fig. 2, plus the out-of-plane motions (u3, θ1, θ2) that give flexural and torsional
    /// branches. Open: the faces of the wall (±z) are free, so they do not tessellate the brick.
    #[packing(crate = ::continuumnize_runtime)]
    pub RunningBondWall {
        name: "running-bond-wall",
        dim: 3,
        open: true,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        block: cuboid(a1, a2, b),
        contacts: {
            head:      { r: [a1, 0, 0],     n: [1, 0, 0], t: [0, 1, 0],  half: [a2, b] },
            bed_right: { r: [a1/2, a2, 0],  n: [0, 1, 0], t: [-1, 0, 0], half: [a1/2, b] },
            bed_left:  { r: [-a1/2, a2, 0], n: [0, 1, 0], t: [-1, 0, 0], half: [a1/2, b] },
        },
    }
}

packing! {
    /// Multi-leaf running-bond wall: running-bond leaves of thickness 2b stacked through the
    /// thickness (z) and joined by collar joints over the whole brick face. Closed: the faces
    /// tessellate the brick, (2/3) Σ 4 b_t b_s (r·n) = V.
    #[packing(crate = ::continuumnize_runtime)]
    pub MultiLeafWall {
        name: "multi-leaf-wall",
        dim: 3,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        block: cuboid(a1, a2, b),
        contacts: {
            head:      { r: [a1, 0, 0],     n: [1, 0, 0], t: [0, 1, 0],  half: [a2, b] },
            bed_right: { r: [a1/2, a2, 0],  n: [0, 1, 0], t: [-1, 0, 0], half: [a1/2, b] },
            bed_left:  { r: [-a1/2, a2, 0], n: [0, 1, 0], t: [-1, 0, 0], half: [a1/2, b] },
            collar:    { r: [0, 0, b],      n: [0, 0, 1], t: [1, 0, 0],  half: [a1, a2] },
        },
    }
}

/// The running bond's closed forms: Tables 1–2 (corrected) and Eq. 8.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunningBondForms;

impl ClosedForms for RunningBondForms {
    fn evaluate(&self, params: &Params, m: &Material) -> Option<Vec<Closed>> {
        let (a1, a2) = (params.get("a1")?, params.get("a2")?);
        let (k, h, rho) = (m.k, m.h, m.rho);
        let (eta, gamma) = (h / k, a2 / a1);
        let alpha =
            (1.0 + 4.0 * eta * gamma) / (1.0 + 4.0 * eta * gamma + 4.0 * eta * gamma * gamma);
        let cs = (2.0 * k * a2 * eta * alpha / rho).sqrt();
        Some(vec![
            Closed::new(
                "c_p(0°)",
                (k * a2 * (eta + 4.0 * gamma) / (2.0 * rho * gamma * gamma)).sqrt(),
                "Table 2",
            ),
            Closed::new("c_s(0°)", cs, "Table 2"),
            Closed::new("s-mode θ3/(iξ u2) at 0°", alpha, "Table 2, corrected"),
            Closed::new("c_p(90°)", (2.0 * k * a2 / rho).sqrt(), "Table 1"),
            Closed::new("c_s(90°)", cs, "Table 1"),
            Closed::new(
                "s-mode θ3/(iξ u1) at 90°",
                -(1.0 - alpha),
                "Table 1, corrected",
            ),
            Closed::new(
                "ω_spin",
                ((3.0 * k * a1 * a1 + 12.0 * h * a1 * a2 + 12.0 * h * a2 * a2)
                    / (2.0 * rho * a1 * a1 * a2 + 2.0 * rho * a2.powi(3)))
                .sqrt(),
                "Eq. 8",
            ),
        ])
    }
}

/// The stack bond's closed forms (DERIVATION.md §6).
#[derive(Clone, Copy, Debug, Default)]
pub struct StackBondForms;

impl ClosedForms for StackBondForms {
    fn evaluate(&self, params: &Params, m: &Material) -> Option<Vec<Closed>> {
        let (a1, a2) = (params.get("a1")?, params.get("a2")?);
        let (k, h, rho) = (m.k, m.h, m.rho);
        let cs = (2.0 * h * a1 * a2 / (rho * (a1 + a2))).sqrt();
        Some(vec![
            Closed::new("c_p(0°)", (2.0 * k * a1 / rho).sqrt(), "DERIVATION §6"),
            Closed::new("c_s(0°)", cs, "DERIVATION §6"),
            Closed::new("c_p(90°)", (2.0 * k * a2 / rho).sqrt(), "DERIVATION §6"),
            Closed::new("c_s(90°)", cs, "DERIVATION §6"),
            Closed::new(
                "ω_spin",
                (6.0 * h * (a1 + a2) / (rho * (a1 * a1 + a2 * a2))).sqrt(),
                "DERIVATION §6",
            ),
        ])
    }
}

/// The TOML twin of each built-in packing, by name.
pub const TOML_TWINS: &[(&str, &str)] = &[
    ("running-bond", include_str!("../toml/running-bond.toml")),
    ("stack-bond", include_str!("../toml/stack-bond.toml")),
    (
        "running-bond-wall",
        include_str!("../toml/running-bond-wall.toml"),
    ),
    (
        "multi-leaf-wall",
        include_str!("../toml/multi-leaf-wall.toml"),
    ),
];

/// Names of the built-in packings.
pub fn names() -> Vec<&'static str> {
    TOML_TWINS.iter().map(|(n, _)| *n).collect()
}

/// A built-in packing by name.
pub fn builtin(name: &str) -> Option<Box<dyn Packing>> {
    match name {
        "running-bond" => Some(Box::new(RunningBond)),
        "stack-bond" => Some(Box::new(StackBond)),
        "running-bond-wall" => Some(Box::new(RunningBondWall)),
        "multi-leaf-wall" => Some(Box::new(MultiLeafWall)),
        _ => None,
    }
}
