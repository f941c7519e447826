// A gap of a between the blocks: the lower block's top face (y = a) does not meet the upper
// block (y from 2a to 4a).

continuumnize::packing! {
    pub Squares {
        dim: 2,
        params: { a = 0.05, b = 0.02 },
        blocks: {
            lower: { shape: cuboid(a, a, b), at: [0, 0] },
            upper: { shape: cuboid(a, a, b), at: [0, 3*a] },
        },
        lattice: [[2*a, 0], [0, 6*a]],
        contacts: {
            bed: { from: lower, to: upper, at: [0, a], n: [0, 1], t: [-1, 0], half: [a, b] },
        },
    }
}

fn main() {}
