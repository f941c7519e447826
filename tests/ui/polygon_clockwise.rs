// The triangle's vertices go clockwise.

continuumnize::packing! {
    pub Squares {
        dim: 2,
        params: { a = 0.05, b = 0.02 },
        blocks: {
            tri: { shape: polygon([[0, 0], [0, 2*a], [2*a, 0]], b) },
        },
        lattice: [[2*a, 0], [0, 2*a]],
        contacts: {
            x: { from: tri, to: tri, cell: [1, 0], at: [2*a, a], n: [1, 0], t: [0, 1], half: [a/2, b] },
        },
    }
}

fn main() {}
