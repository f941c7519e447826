// The face centre (1.5a, a) is beyond the lower block's top face (|x| ≤ a), though on the
// wider upper block's bottom face.

continuumnize::packing! {
    pub Squares {
        dim: 2,
        params: { a = 0.05, b = 0.02 },
        blocks: {
            lower: { shape: cuboid(a, a, b), at: [0, 0] },
            upper: { shape: cuboid(2*a, a, b), at: [0, 2*a] },
        },
        lattice: [[4*a, 0], [0, 4*a]],
        contacts: {
            bed: { from: lower, to: upper, at: [1.5*a, a], n: [0, 1], t: [-1, 0], half: [a/2, b] },
        },
    }
}

fn main() {}
