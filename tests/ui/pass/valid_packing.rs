// A valid declaration in a user crate: the expansion compiles, and the generated type works
// through `continuumnize::Packing` (defaults, discrete model, specialised orders).

use continuumnize::{Material, Packing};

continuumnize::packing! {
    /// The running bond, declared in a user crate.
    pub RunningBond {
        name: "running-bond",
        dim: 2,
        params: { a1 = 0.03, a2 = 0.015, b = 1/50 },
        block: cuboid(a1, a2, b),
        contacts: {
            head:      { r: [a1, 0],     n: [1, 0], t: [0, 1],  half: [a2, b] },
            bed_right: { r: [a1/2, a2],  n: [0, 1], t: [-1, 0], half: [a1/2, b] },
            bed_left:  { r: [-a1/2, a2], n: [0, 1], t: [-1, 0], half: [a1/2, b] },
        },
        orders: [2, 4],
    }
}

continuumnize::packing! {
    /// A 3D cuboid stack, private to this crate, with expressions using `sqrt` and `^`.
    Stack3 {
        dim: 3,
        params: { a = 0.02, c = 0.01 },
        block: cuboid(a, a, c),
        contacts: {
            x: { r: [a, 0, 0], n: [1, 0, 0], t: [0, 1, 0],  half: [a, c] },
            y: { r: [0, a, 0], n: [0, 1, 0], t: [0, 0, 1],  half: [c, a] },
            z: { r: [0, 0, c], n: [0, 0, 1], t: [sqrt(2)/2, sqrt(2)/2, 0], half: [a^2/a, a] },
        },
    }
}

fn main() {
    let packing = RunningBond;
    let params = packing.default_params();
    assert_eq!(params.names(), ["a1", "a2", "b"]);
    assert_eq!(params.get("b"), Some(0.02));
    let d = packing.discrete(&params, &Material::PAPER);
    assert_eq!(d.contacts.len(), 3);
    assert_eq!(d.contacts[1].name, "bed_right");
    assert!((d.volume - 8.0 * 0.03 * 0.015 * 0.02).abs() < 1e-15);
    assert!(packing.specialised().is_some());
    assert!(packing.closed_forms().is_none());
    assert_eq!(packing.specialised().unwrap().orders(), &[2, 4]);
    assert_eq!(RunningBond::raw().name, "running-bond");

    let boxed: Box<dyn Packing> = Box::new(Stack3);
    let d = boxed.discrete(&boxed.default_params(), &Material::PAPER);
    assert_eq!(d.contacts.len(), 3);
    assert_eq!(boxed.description().name, "stack3");
}
