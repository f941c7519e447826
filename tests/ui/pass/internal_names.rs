// Parameters named like the generated code's locals (mass, volume, material, params) are the
// user's own: the expansion must not capture them.
use continuumnize::{Material, Packing};

continuumnize::packing! {
    pub Bond {
        dim: 2,
        params: { mass = 0.03, volume = 0.015, material = 0.02, params = 1 },
        block: cuboid(mass, volume, material),
        contacts: {
            head: { r: [mass, 0], n: [1, 0], t: [0, 1], half: [volume, material] },
            bed: { r: [0, volume], n: [0, 1], t: [-1, 0], half: [mass, material] },
        },
    }
}

fn main() {
    let d = Bond.discrete(&Bond.default_params(), &Material::PAPER);
    let interpreted = continuumnize::Interpreted::new(Bond.description().clone());
    let e = interpreted.discrete(&Bond.default_params(), &Material::PAPER);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    assert!(close(d.mass, e.mass) && close(d.volume, e.volume));
    for (x, y) in d.contacts.iter().zip(&e.contacts) {
        assert!(close(x.springs[0], y.springs[0]) && close(x.k_bar[(2, 2)], y.k_bar[(2, 2)]));
    }
}
