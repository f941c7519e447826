//! Built-in packings, declared with `packing!`; each has a TOML twin in `packings/toml/`. The
//! running and stack bonds carry their closed forms (DERIVATION.md §6).

use continuumnize_macros::packing;
use continuumnize_runtime::closed_forms::{Closed, ClosedForms};
use continuumnize_runtime::{AnyPacking, Material, Packing, Params};

mod resolve;
pub use resolve::{ResolveError, resolve_any, resolve_for_scene};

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

packing! {
    /// The running bond of Fig. 2 with weak head joints (unfilled perpends): the head joints'
    /// springs are 0.2 k and 0.2 h, the bed joints keep the material's.
    #[packing(crate = ::continuumnize_runtime)]
    pub RunningBondWeakHead {
        name: "running-bond-weak-head",
        dim: 2,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        block: cuboid(a1, a2, b),
        contacts: {
            head:      { r: [a1, 0],     n: [1, 0], t: [0, 1],  half: [a2, b], stiffness: [0.2*k, 0.2*h] },
            bed_right: { r: [a1/2, a2],  n: [0, 1], t: [-1, 0], half: [a1/2, b] },
            bed_left:  { r: [-a1/2, a2], n: [0, 1], t: [-1, 0], half: [a1/2, b] },
        },
    }
}

packing! {
    /// Flemish bond (a wall face): every course alternates a stretcher and a header, each
    /// header centred over the stretcher below. Blocks are the bricks (215 × 65 mm stretcher
    /// face, 102.5 × 65 mm header face) with half the 10 mm joint all round, the RBSM convention
    /// of joints of zero thickness: 225 × 75 and 112.5 × 75 mm; a one-brick wall (2b = 215 mm).
    #[packing(crate = ::continuumnize_runtime)]
    pub FlemishBond {
        name: "flemish-bond",
        dim: 2,
        params: { a1 = 0.1125, a3 = 0.05625, a2 = 0.0375, b = 0.1075 },
        blocks: {
            stretcher: { shape: cuboid(a1, a2, b), at: [0, 0] },
            header: { shape: cuboid(a3, a2, b), at: [a1 + a3, 0] },
        },
        lattice: [[2*a1 + 2*a3, 0], [a1 + a3, 2*a2]],
        contacts: {
            head_sh: { from: stretcher, to: header, cell: [0, 0], at: [a1, 0], n: [1, 0], t: [0, 1], half: [a2, b] },
            head_hs: { from: header, to: stretcher, cell: [1, 0], at: [a1 + 2*a3, 0], n: [1, 0], t: [0, 1], half: [a2, b] },
            bed_sh: { from: stretcher, to: header, cell: [-1, 1], n: [0, 1], t: [-1, 0], half: [a3, b] },
            bed_ss_right: { from: stretcher, to: stretcher, cell: [0, 1], n: [0, 1], t: [-1, 0], half: [(a1 - a3)/2, b] },
            bed_ss_left: { from: stretcher, to: stretcher, cell: [-1, 1], n: [0, 1], t: [-1, 0], half: [(a1 - a3)/2, b] },
            bed_hs: { from: header, to: stretcher, cell: [0, 1], n: [0, 1], t: [-1, 0], half: [a3, b] },
        },
    }
}

packing! {
    /// Flemish bond through a one-brick wall (3D, six DOFs per block): every course alternates
    /// a header, which runs through the wall, and a pair of stretchers back to back (front and
    /// back leaf, joined by a collar joint); each header is centred over the stretchers below.
    /// The bricks of `FlemishBond` (225 × 75 mm faces, headers 112.5 × 75 mm, half the joint all
    /// round) in a wall 2b = 215 mm thick whose faces z = ±b are free (`open`), the front leaf
    /// at z > 0 (the wall face the simulator calls `front`). In-plane motion that keeps front
    /// and back together is exactly the 2D `flemish-bond`.
    #[packing(crate = ::continuumnize_runtime)]
    pub FlemishWall {
        name: "flemish-wall",
        dim: 3,
        open: true,
        params: { a1 = 0.1125, a3 = 0.05625, a2 = 0.0375, b = 0.1075 },
        blocks: {
            front: { shape: cuboid(a1, a2, b/2), at: [0, 0, b/2] },
            back: { shape: cuboid(a1, a2, b/2), at: [0, 0, -b/2] },
            header: { shape: cuboid(a3, a2, b), at: [a1 + a3, 0, 0] },
        },
        lattice: [[2*a1 + 2*a3, 0, 0], [a1 + a3, 2*a2, 0]],
        contacts: {
            collar: { from: front, to: back, cell: [0, 0], n: [0, 0, -1], t: [1, 0, 0], half: [a1, a2] },
            head_fh: { from: front, to: header, cell: [0, 0], at: [a1, 0, b/2], n: [1, 0, 0], t: [0, 1, 0], half: [a2, b/2] },
            head_bh: { from: back, to: header, cell: [0, 0], at: [a1, 0, -b/2], n: [1, 0, 0], t: [0, 1, 0], half: [a2, b/2] },
            head_hf: { from: header, to: front, cell: [1, 0], at: [a1 + 2*a3, 0, b/2], n: [1, 0, 0], t: [0, 1, 0], half: [a2, b/2] },
            head_hb: { from: header, to: back, cell: [1, 0], at: [a1 + 2*a3, 0, -b/2], n: [1, 0, 0], t: [0, 1, 0], half: [a2, b/2] },
            bed_fh: { from: front, to: header, cell: [-1, 1], at: [0, a2, b/2], n: [0, 1, 0], t: [-1, 0, 0], half: [a3, b/2] },
            bed_bh: { from: back, to: header, cell: [-1, 1], at: [0, a2, -b/2], n: [0, 1, 0], t: [-1, 0, 0], half: [a3, b/2] },
            bed_ff_right: { from: front, to: front, cell: [0, 1], n: [0, 1, 0], t: [-1, 0, 0], half: [(a1 - a3)/2, b/2] },
            bed_ff_left: { from: front, to: front, cell: [-1, 1], n: [0, 1, 0], t: [-1, 0, 0], half: [(a1 - a3)/2, b/2] },
            bed_bb_right: { from: back, to: back, cell: [0, 1], n: [0, 1, 0], t: [-1, 0, 0], half: [(a1 - a3)/2, b/2] },
            bed_bb_left: { from: back, to: back, cell: [-1, 1], n: [0, 1, 0], t: [-1, 0, 0], half: [(a1 - a3)/2, b/2] },
            bed_hf: { from: header, to: front, cell: [0, 1], at: [a1 + a3, a2, b/2], n: [0, 1, 0], t: [-1, 0, 0], half: [a3, b/2] },
            bed_hb: { from: header, to: back, cell: [0, 1], at: [a1 + a3, a2, -b/2], n: [0, 1, 0], t: [-1, 0, 0], half: [a3, b/2] },
        },
    }
}

packing! {
    /// English bond (a wall face): alternate courses of stretchers and headers, the stretcher
    /// courses aligned; blocks are the bricks with half the 10 mm joint all round (225 × 75 mm
    /// stretchers, 112.5 × 75 mm headers).
    #[packing(crate = ::continuumnize_runtime)]
    pub EnglishBond {
        name: "english-bond",
        dim: 2,
        params: { a1 = 0.1125, a2 = 0.0375, b = 0.1075 },
        blocks: {
            stretcher: { shape: cuboid(a1, a2, b), at: [0, 0] },
            header1: { shape: cuboid(a1/2, a2, b), at: [0, 2*a2] },
            header2: { shape: cuboid(a1/2, a2, b), at: [a1, 2*a2] },
        },
        lattice: [[2*a1, 0], [0, 4*a2]],
        contacts: {
            head_s: { from: stretcher, to: stretcher, cell: [1, 0], n: [1, 0], t: [0, 1], half: [a2, b] },
            head_h12: { from: header1, to: header2, cell: [0, 0], n: [1, 0], t: [0, 1], half: [a2, b] },
            head_h21: { from: header2, to: header1, cell: [1, 0], n: [1, 0], t: [0, 1], half: [a2, b] },
            bed_s_h1: { from: stretcher, to: header1, cell: [0, 0], n: [0, 1], t: [-1, 0], half: [a1/2, b] },
            bed_s_h2: { from: stretcher, to: header2, cell: [0, 0], at: [3*a1/4, a2], n: [0, 1], t: [-1, 0], half: [a1/4, b] },
            bed_s_h2_left: { from: stretcher, to: header2, cell: [-1, 0], at: [-3*a1/4, a2], n: [0, 1], t: [-1, 0], half: [a1/4, b] },
            bed_h1_s: { from: header1, to: stretcher, cell: [0, 1], n: [0, 1], t: [-1, 0], half: [a1/2, b] },
            bed_h2_s: { from: header2, to: stretcher, cell: [0, 1], at: [3*a1/4, 3*a2], n: [0, 1], t: [-1, 0], half: [a1/4, b] },
            bed_h2_s_right: { from: header2, to: stretcher, cell: [1, 1], at: [5*a1/4, 3*a2], n: [0, 1], t: [-1, 0], half: [a1/4, b] },
        },
    }
}

packing! {
    /// Basket weave (a pavement seen from above): squares of two bricks 2w × w side by side,
    /// alternating between horizontal and vertical pairs like a chessboard; four blocks per
    /// cell.
    #[packing(crate = ::continuumnize_runtime)]
    pub BasketWeave {
        name: "basket-weave",
        dim: 2,
        params: { w = 0.1, b = 0.04 },
        blocks: {
            h1: { shape: cuboid(w, w/2, b), at: [0, -w/2] },
            h2: { shape: cuboid(w, w/2, b), at: [0, w/2] },
            v1: { shape: cuboid(w/2, w, b), at: [3*w/2, 0] },
            v2: { shape: cuboid(w/2, w, b), at: [5*w/2, 0] },
        },
        lattice: [[2*w, 2*w], [2*w, -2*w]],
        contacts: {
            h1_h2: { from: h1, to: h2, cell: [0, 0], n: [0, 1], t: [-1, 0], half: [w, b] },
            v1_v2: { from: v1, to: v2, cell: [0, 0], n: [1, 0], t: [0, 1], half: [w, b] },
            h1_v1: { from: h1, to: v1, cell: [0, 0], at: [w, -w/2], n: [1, 0], t: [0, 1], half: [w/2, b] },
            h2_v1: { from: h2, to: v1, cell: [0, 0], at: [w, w/2], n: [1, 0], t: [0, 1], half: [w/2, b] },
            h1_v2_west: { from: h1, to: v2, cell: [-1, -1], at: [-w, -w/2], n: [-1, 0], t: [0, -1], half: [w/2, b] },
            h2_v2_west: { from: h2, to: v2, cell: [-1, -1], at: [-w, w/2], n: [-1, 0], t: [0, -1], half: [w/2, b] },
            h2_v1_north: { from: h2, to: v1, cell: [0, -1], at: [-w/2, w], n: [0, 1], t: [-1, 0], half: [w/2, b] },
            h2_v2_north: { from: h2, to: v2, cell: [0, -1], at: [w/2, w], n: [0, 1], t: [-1, 0], half: [w/2, b] },
            h1_v1_south: { from: h1, to: v1, cell: [-1, 0], at: [-w/2, -w], n: [0, -1], t: [1, 0], half: [w/2, b] },
            h1_v2_south: { from: h1, to: v2, cell: [-1, 0], at: [w/2, -w], n: [0, -1], t: [1, 0], half: [w/2, b] },
        },
    }
}

packing! {
    /// Regular hexagonal blocks of side s (Bacigalupo & Gambarotta 2017's blocky material): one
    /// polygon per cell, six faces, neighbours at 30°, 90° and 150°.
    #[packing(crate = ::continuumnize_runtime)]
    pub Hexagonal {
        name: "hexagonal",
        dim: 2,
        params: { s = 0.05, b = 0.05 },
        blocks: {
            hex: { shape: polygon([[s, 0], [s/2, sqrt(3)*s/2], [-s/2, sqrt(3)*s/2], [-s, 0], [-s/2, -sqrt(3)*s/2], [s/2, -sqrt(3)*s/2]], b) },
        },
        lattice: [[3*s/2, sqrt(3)*s/2], [0, sqrt(3)*s]],
        contacts: {
            right: { from: hex, to: hex, cell: [1, 0], n: [sqrt(3)/2, 1/2], t: [-1/2, sqrt(3)/2], half: [s/2, b] },
            up: { from: hex, to: hex, cell: [0, 1], n: [0, 1], t: [-1, 0], half: [s/2, b] },
            left: { from: hex, to: hex, cell: [-1, 1], n: [-sqrt(3)/2, 1/2], t: [-1/2, -sqrt(3)/2], half: [s/2, b] },
        },
    }
}

packing! {
    /// Herringbone pavement: bricks 2w × w at ±45°, two per cell (the 90° herringbone of
    /// axis-aligned bricks rotated by 45°, so the blocks are polygons).
    #[packing(crate = ::continuumnize_runtime)]
    pub Herringbone {
        name: "herringbone",
        dim: 2,
        params: { w = 0.1, b = 0.04 },
        blocks: {
            h: { shape: polygon([[0, 0], [sqrt(2)*w, sqrt(2)*w], [sqrt(2)*w/2, sqrt(2)*3*w/2], [-sqrt(2)*w/2, sqrt(2)*w/2]], b) },
            v: { shape: polygon([[-sqrt(2)*w/2, sqrt(2)*w/2], [0, sqrt(2)*w], [-sqrt(2)*w, sqrt(2)*2*w], [-sqrt(2)*3*w/2, sqrt(2)*3*w/2]], b) },
        },
        lattice: [[0, sqrt(2)*w], [2*sqrt(2)*w, 0]],
        contacts: {
            h_h0: { from: h, to: h, cell: [-1, 0], at: [sqrt(2)*w/4, sqrt(2)*w/4], n: [sqrt(2)/2, -sqrt(2)/2], t: [sqrt(2)/2, sqrt(2)/2], half: [w/2, b] },
            h_v1: { from: h, to: v, cell: [-1, 0], at: [-sqrt(2)*w/4, sqrt(2)*w/4], n: [-sqrt(2)/2, -sqrt(2)/2], t: [sqrt(2)/2, -sqrt(2)/2], half: [w/2, b] },
            h_v2: { from: h, to: v, cell: [-1, 1], at: [sqrt(2)*3*w/4, sqrt(2)*3*w/4], n: [sqrt(2)/2, -sqrt(2)/2], t: [sqrt(2)/2, sqrt(2)/2], half: [w/2, b] },
            h_v3: { from: h, to: v, cell: [0, 0], at: [-sqrt(2)*w/4, sqrt(2)*3*w/4], n: [-sqrt(2)/2, sqrt(2)/2], t: [-sqrt(2)/2, -sqrt(2)/2], half: [w/2, b] },
            h_v4: { from: h, to: v, cell: [0, 1], at: [sqrt(2)*3*w/4, sqrt(2)*5*w/4], n: [sqrt(2)/2, sqrt(2)/2], t: [-sqrt(2)/2, sqrt(2)/2], half: [w/2, b] },
            v_v5: { from: v, to: v, cell: [-1, 0], at: [-sqrt(2)*3*w/4, sqrt(2)*3*w/4], n: [-sqrt(2)/2, -sqrt(2)/2], t: [sqrt(2)/2, -sqrt(2)/2], half: [w/2, b] },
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
    (
        "running-bond-weak-head",
        include_str!("../toml/running-bond-weak-head.toml"),
    ),
    ("flemish-bond", include_str!("../toml/flemish-bond.toml")),
    ("english-bond", include_str!("../toml/english-bond.toml")),
    ("basket-weave", include_str!("../toml/basket-weave.toml")),
    ("hexagonal", include_str!("../toml/hexagonal.toml")),
    ("herringbone", include_str!("../toml/herringbone.toml")),
    ("flemish-wall", include_str!("../toml/flemish-wall.toml")),
];

/// Names of the built-in packings.
pub fn names() -> Vec<&'static str> {
    TOML_TWINS.iter().map(|(n, _)| *n).collect()
}

/// A built-in one-block packing by name (`None` for an unknown name or a several-block bond).
pub fn builtin(name: &str) -> Option<Box<dyn Packing>> {
    match builtin_any(name)? {
        AnyPacking::Block(p) => Some(p),
        AnyPacking::Cell(_) => None,
    }
}

/// A built-in packing of either kind by name.
pub fn builtin_any(name: &str) -> Option<AnyPacking> {
    let one: Box<dyn Packing> = match name {
        "running-bond" => Box::new(RunningBond),
        "stack-bond" => Box::new(StackBond),
        "running-bond-wall" => Box::new(RunningBondWall),
        "multi-leaf-wall" => Box::new(MultiLeafWall),
        "running-bond-weak-head" => Box::new(RunningBondWeakHead),
        "flemish-bond" => return Some(AnyPacking::Cell(FlemishBond::packing())),
        "english-bond" => return Some(AnyPacking::Cell(EnglishBond::packing())),
        "basket-weave" => return Some(AnyPacking::Cell(BasketWeave::packing())),
        "hexagonal" => return Some(AnyPacking::Cell(Hexagonal::packing())),
        "herringbone" => return Some(AnyPacking::Cell(Herringbone::packing())),
        "flemish-wall" => return Some(AnyPacking::Cell(FlemishWall::packing())),
        _ => return None,
    };
    Some(AnyPacking::Block(one))
}
