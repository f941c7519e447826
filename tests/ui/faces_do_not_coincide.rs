// The bed face, 2a wide, fits the lower block's top face but not the narrower upper block's
// bottom face.

continuumnize::packing! {
    pub Squares {
        dim: 2,
        params: { a = 0.05, b = 0.02 },
        blocks: {
            lower: { shape: cuboid(2*a, a, b), at: [0, 0] },
            upper: { shape: cuboid(a, a, b), at: [0, 2*a] },
        },
        lattice: [[4*a, 0], [0, 4*a]],
        contacts: {
            bed: { from: lower, to: upper, n: [0, 1], t: [-1, 0], half: [2*a, b] },
        },
    }
}

fn main() {}
