// `#[packing(crate = path)]`: the emitted code names the runtime by the given path, so a crate
// can use `packing!` without a dependency called `continuumnize`: here the runtime itself, and
// a re-export of it under another name. `closed_forms = …` attaches closed forms to the type.

use continuumnize_macros::packing;
use continuumnize_runtime::closed_forms::{Closed, ClosedForms};
use continuumnize_runtime::{Material, Packing, Params};

/// The runtime re-exported under another name.
mod engine {
    pub use continuumnize_runtime::*;
}

/// Closed forms of the stack bond (DERIVATION.md §6), one of them.
struct StackForms;

impl ClosedForms for StackForms {
    fn evaluate(&self, params: &Params, m: &Material) -> Option<Vec<Closed>> {
        let a1 = params.get("a1")?;
        Some(vec![Closed::new(
            "c_p(0°)",
            (2.0 * m.k * a1 / m.rho).sqrt(),
            "DERIVATION §6",
        )])
    }
}

packing! {
    /// Stack bond, naming the runtime crate directly.
    #[packing(crate = ::continuumnize_runtime, closed_forms = StackForms)]
    pub Direct {
        dim: 2,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        block: cuboid(a1, a2, b),
        contacts: {
            head: { r: [a1, 0], n: [1, 0], t: [0, 1],  half: [a2, b] },
            bed:  { r: [0, a2], n: [0, 1], t: [-1, 0], half: [a1, b] },
        },
        orders: [2],
    }
}

packing! {
    /// The same bond through the re-export.
    #[packing(crate = crate::engine)]
    Renamed {
        dim: 2,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        block: cuboid(a1, a2, b),
        contacts: {
            head: { r: [a1, 0], n: [1, 0], t: [0, 1],  half: [a2, b] },
            bed:  { r: [0, a2], n: [0, 1], t: [-1, 0], half: [a1, b] },
        },
    }
}

fn main() {
    let m = Material::PAPER;
    let a = Direct.discrete(&Direct.default_params(), &m);
    let b = Renamed.discrete(&Renamed.default_params(), &m);
    assert_eq!(a.contacts, b.contacts);
    let forms = Direct
        .closed_forms()
        .unwrap()
        .evaluate(&Direct.default_params(), &m)
        .unwrap();
    assert_eq!(forms[0].name, "c_p(0°)");
    assert!(Renamed.closed_forms().is_none());
    assert_eq!(Direct.specialised().unwrap().orders(), &[2]);
}
