// The several-block form (DERIVATION.md §8): a cell of two blocks (cuboids, triangles) is
// validated at compile time and interpreted by `packing()` at run time; a one-block packing
// may give a contact its own joint stiffness.

use continuumnize::{Material, Packing};

continuumnize::packing! {
    /// Two squares stacked in a cell, the upper one twice as dense.
    pub Squares {
        dim: 2,
        params: { a = 0.05, b = 0.02 },
        blocks: {
            lower: { shape: cuboid(a, a, b), at: [0, 0] },
            upper: { shape: cuboid(a, a, b), at: [0, 2*a], rho: 2*rho },
        },
        lattice: [[2*a, 0], [0, 4*a]],
        contacts: {
            bed:     { from: lower, to: upper, n: [0, 1], t: [-1, 0], half: [a, b] },
            bed_up:  { from: upper, to: lower, cell: [0, 1], at: [0, 3*a], n: [0, 1], t: [-1, 0], half: [a, b] },
            head_lo: { from: lower, to: lower, cell: [1, 0], n: [1, 0], t: [0, 1], half: [a, b], stiffness: [0.5*k, 0.5*h] },
            head_up: { from: upper, to: upper, d: [2*a, 0], n: [1, 0], t: [0, 1], half: [a, b] },
        },
    }
}

continuumnize::packing! {
    /// A square cell cut along its diagonal into two triangles.
    Triangles {
        dim: 2,
        params: { a = 0.05, b = 0.02 },
        blocks: {
            lower: { shape: polygon([[0, 0], [2*a, 0], [2*a, 2*a]], b) },
            upper: { shape: polygon([[0, 0], [2*a, 2*a], [0, 2*a]], b) },
        },
        lattice: [[2*a, 0], [0, 2*a]],
        contacts: {
            diagonal: { from: lower, to: upper, at: [a, a], n: [-sqrt(2)/2, sqrt(2)/2], t: [-sqrt(2)/2, -sqrt(2)/2], half: [sqrt(2)*a, b] },
            right:    { from: lower, to: upper, cell: [1, 0], at: [2*a, a], n: [1, 0], t: [0, 1], half: [a, b] },
            bottom:   { from: lower, to: upper, cell: [0, -1], at: [a, 0], n: [0, -1], t: [1, 0], half: [a, b] },
        },
    }
}

continuumnize::packing! {
    /// A stack bond whose bed joints are five times softer than the material's.
    pub SoftBeds {
        dim: 2,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        block: cuboid(a1, a2, b),
        contacts: {
            head: { r: [a1, 0], n: [1, 0], t: [0, 1],  half: [a2, b] },
            bed:  { r: [0, a2], n: [0, 1], t: [-1, 0], half: [a1, b], stiffness: [0.2*k, 0.2*h] },
        },
        orders: [2],
    }
}

continuumnize::packing! {
    /// The same stack bond with the material's joints.
    pub Stiff {
        dim: 2,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        block: cuboid(a1, a2, b),
        contacts: {
            head: { r: [a1, 0], n: [1, 0], t: [0, 1],  half: [a2, b] },
            bed:  { r: [0, a2], n: [0, 1], t: [-1, 0], half: [a1, b] },
        },
        orders: [2],
    }
}

fn main() {
    let m = Material::PAPER;

    let squares = Squares::packing();
    assert_eq!(squares.description().blocks.len(), 2);
    assert_eq!(squares.description().contacts.len(), 4);
    assert_eq!(squares.description().contacts[3].cell, [1, 0, 0]);
    squares.check(&squares.default_params(), &m).unwrap();
    let raw = Squares::raw();
    assert_eq!(raw.blocks[1].rho.as_deref(), Some("2 * rho"));
    assert_eq!(raw.contacts[1].cell, Some(vec!["0".to_string(), "1".to_string()]));
    assert_eq!(raw.contacts[2].stiffness.as_ref().unwrap().len(), 2);
    assert_eq!(raw.lattice.as_ref().unwrap().len(), 2);

    let triangles = Triangles::packing();
    assert_eq!(triangles.description().blocks.len(), 2);
    assert_eq!(triangles.description().contacts[2].cell, [0, -1, 0]);
    triangles.check(&triangles.default_params(), &m).unwrap();

    // The joint stiffness scales the bed's blocks, and only the bed's.
    let (soft, stiff) = (
        SoftBeds.discrete(&SoftBeds.default_params(), &m),
        Stiff.discrete(&Stiff.default_params(), &m),
    );
    assert_eq!(soft.contacts[0].k, stiff.contacts[0].k);
    let ratio = soft.contacts[1].k[(0, 0)] / stiff.contacts[1].k[(0, 0)];
    assert!((ratio - 0.2).abs() < 1e-12, "{ratio}");
    assert!((soft.contacts[1].k_bbar - stiff.contacts[1].k_bbar * 0.2).amax() < 1e-9 * stiff.contacts[1].k_bbar.amax());
    assert!(SoftBeds.specialised().is_some());
    assert_eq!(SoftBeds::raw().contacts[1].stiffness, Some(vec!["0.2 * k".to_string(), "0.2 * h".to_string()]));
}
