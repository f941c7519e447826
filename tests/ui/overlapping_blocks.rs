// The upper block (y from a/2 to 5a/2) overlaps the lower one (y up to a).

continuumnize::packing! {
    pub Squares {
        dim: 2,
        params: { a = 0.05, b = 0.02 },
        blocks: {
            lower: { shape: cuboid(a, a, b), at: [0, 0] },
            upper: { shape: cuboid(a, a, b), at: [0, 1.5*a] },
        },
        lattice: [[2*a, 0], [0, 4*a]],
        contacts: {
            head_lo: { from: lower, to: lower, cell: [1, 0], n: [1, 0], t: [0, 1], half: [a, b] },
        },
    }
}

fn main() {}
