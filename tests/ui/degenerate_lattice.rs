// Parallel lattice vectors.

continuumnize::packing! {
    pub Squares {
        dim: 2,
        params: { a = 0.05, b = 0.02 },
        blocks: {
            lower: { shape: cuboid(a, a, b), at: [0, 0] },
            upper: { shape: cuboid(a, a, b), at: [0, 2*a] },
        },
        lattice: [[2*a, 0], [4*a, 0]],
        contacts: {
            bed:     { from: lower, to: upper, n: [0, 1], t: [-1, 0], half: [a, b] },
            bed_up:  { from: upper, to: lower, cell: [0, 1], at: [0, 3*a], n: [0, 1], t: [-1, 0], half: [a, b] },
            head_lo: { from: lower, to: lower, cell: [1, 0], n: [1, 0], t: [0, 1], half: [a, b] },
            head_up: { from: upper, to: upper, cell: [1, 0], n: [1, 0], t: [0, 1], half: [a, b] },
        },
    }
}

fn main() {}
