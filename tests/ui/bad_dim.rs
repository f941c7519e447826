// dim is 2 or 3.

continuumnize::packing! {
    pub RunningBond {
        name: "running-bond",
        dim: 4,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        block: cuboid(a1, a2, b),
        contacts: {
            head:      { r: [a1, 0],     n: [1, 0], t: [0, 1],  half: [a2, b] },
            bed_right: { r: [a1/2, a2],  n: [0, 1], t: [-1, 0], half: [a1/2, b] },
            bed_left:  { r: [-a1/2, a2], n: [0, 1], t: [-1, 0], half: [a1/2, b] },
        },
    }
}

fn main() {}
