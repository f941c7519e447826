// A packing declares at least one contact.

continuumnize::packing! {
    pub RunningBond {
        name: "running-bond",
        dim: 2,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        block: cuboid(a1, a2, b),
        contacts: {
        },
    }
}

fn main() {}
