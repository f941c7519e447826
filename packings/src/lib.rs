//! Built-in packings, declared with `packing!`; each has a TOML twin in `packings/toml/`.

// The generated code names `::continuumnize`; here that is the runtime itself.
extern crate continuumnize_runtime as continuumnize;

use continuumnize_macros::packing;
use continuumnize_runtime::Packing;

mod resolve;
pub use resolve::{ResolveError, resolve, resolve_for_scene};

packing! {
    /// Running (stretcher) bond of the paper's Fig. 2: bricks 2a1 × 2a2 × 2b, each course
    /// shifted by half a brick. Defaults: the paper's 60 × 30 × 40 mm bricks.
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
