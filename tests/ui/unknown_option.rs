// An option of `#[packing(...)]` other than `crate` and `closed_forms` is an error at its name.

continuumnize::packing! {
    #[packing(krate = ::continuumnize_runtime)]
    pub Bond {
        dim: 2,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        block: cuboid(a1, a2, b),
        contacts: {
            head: { r: [a1, 0], n: [1, 0], t: [0, 1],  half: [a2, b] },
            bed:  { r: [0, a2], n: [0, 1], t: [-1, 0], half: [a1, b] },
        },
    }
}

fn main() {}
