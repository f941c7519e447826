// The polygon turns right at its third vertex.

continuumnize::packing! {
    pub Squares {
        dim: 2,
        params: { a = 0.05, b = 0.02 },
        blocks: {
            dart: { shape: polygon([[0, 0], [2*a, 0], [a, a/2], [a, 2*a]], b) },
        },
        lattice: [[2*a, 0], [0, 2*a]],
        contacts: {
            x: { from: dart, to: dart, cell: [1, 0], at: [2*a, a], n: [1, 0], t: [0, 1], half: [a/2, b] },
        },
    }
}

fn main() {}
