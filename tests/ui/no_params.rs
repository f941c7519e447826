// A packing declares at least one geometric parameter.

continuumnize::packing! {
    pub RunningBond {
        name: "running-bond",
        dim: 2,
        params: {},
        block: cuboid(0.03, 0.015, 0.02),
        contacts: {
            head:      { r: [0.03, 0],     n: [1, 0], t: [0, 1],  half: [0.015, 0.02] },
            bed_right: { r: [0.015, 0.015],  n: [0, 1], t: [-1, 0], half: [0.015, 0.02] },
            bed_left:  { r: [-0.015, 0.015], n: [0, 1], t: [-1, 0], half: [0.015, 0.02] },
        },
    }
}

fn main() {}
