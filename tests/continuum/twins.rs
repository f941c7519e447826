//! The generated code of `packing!` and the generic interpreter of the same description (and of
//! its TOML twin) agree on every quantity: discrete blocks, tensors, characteristic matrices.

use continuumnize::Dim;
use continuumnize::nalgebra::Vector3;
use continuumnize::packings::{
    BasketWeave, EnglishBond, FlemishBond, FlemishWall, Herringbone, Hexagonal, MultiLeafWall,
    RunningBond, RunningBondWall, RunningBondWeakHead, StackBond, TOML_TWINS,
};
use continuumnize::{
    AssemblyPath, Dispersion, Interpreted, Material, Model, Packing, Params, packing_file,
};
use proptest::prelude::*;
use std::path::Path;

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-12 * scale.max(f64::MIN_POSITIVE)
}

fn twin(name: &str) -> Interpreted {
    let text = TOML_TWINS.iter().find(|(n, _)| *n == name).unwrap().1;
    packing_file::from_str(text, Path::new(name)).unwrap()
}

/// Every quantity of `a` and `b` agrees to 1e-12 relative (per matrix, against its largest entry).
fn agree(a: &dyn Packing, b: &dyn Packing, params: &Params, m: &Material) -> Result<(), String> {
    let (da, db) = (a.discrete(params, m), b.discrete(params, m));
    let scalar = |x: f64, y: f64, what: &str| {
        if close(x, y, x.abs()) {
            Ok(())
        } else {
            Err(format!("{what}: {x} vs {y}"))
        }
    };
    scalar(da.volume, db.volume, "volume")?;
    scalar(da.mass, db.mass, "mass")?;
    for i in 0..3 {
        scalar(da.inertia[i], db.inertia[i], "inertia")?;
    }
    for (ca, cb) in da.contacts.iter().zip(&db.contacts) {
        for (x, y, what) in [
            (&ca.k, &cb.k, "K"),
            (&ca.k_hat, &cb.k_hat, "K̂"),
            (&ca.k_bar, &cb.k_bar, "K̄"),
            (&ca.k_bbar, &cb.k_bbar, "K̿"),
        ] {
            let s = x.amax();
            if !x.iter().zip(y.iter()).all(|(p, q)| close(*p, *q, s)) {
                return Err(format!("{what} of {}: {x} vs {y}", ca.name));
            }
        }
        if (ca.r - cb.r).amax() > 1e-15 * ca.r.amax() {
            return Err(format!("r of {}", ca.name));
        }
    }
    let (ta, tb) = (a.tensor_values(params, m), b.tensor_values(params, m));
    if ta.len() != tb.len() {
        return Err("different tensor component lists".into());
    }
    // Relative to the tensor's largest component: v subtracts K̄ from K̿, so a small component
    // carries the rounding of its large summands in the numeric path (the formula has none).
    let norm = |t: continuumnize::Tensor| {
        ta.iter()
            .filter(|c| c.tensor == t)
            .fold(0.0f64, |m, c| m.max(c.value.abs()))
    };
    for (x, y) in ta.iter().zip(&tb) {
        if x.label() != y.label() || !close(x.value, y.value, norm(x.tensor)) {
            return Err(format!(
                "{}: {} vs {} {}",
                x.label(),
                x.value,
                y.label(),
                y.value
            ));
        }
    }
    Ok(())
}

/// R and its three gradients as flat vectors.
fn flatten<const N: usize>(a: &continuumnize::Assembly<N>) -> Vec<Vec<f64>> {
    std::iter::once(&a.r)
        .chain(&a.grad)
        .map(|m| m.iter().copied().collect())
        .collect()
}

fn matrices_agree(
    gen_: &dyn Packing,
    params: &Params,
    m: &Material,
    xi: Vector3<f64>,
) -> Result<(), String> {
    let fast = Dispersion::new(gen_, params, m)
        .unwrap()
        .with_path(AssemblyPath::Specialised);
    let slow = Dispersion::new(gen_, params, m)
        .unwrap()
        .with_path(AssemblyPath::Generic);
    let mut models = vec![Model::Isc, Model::Oc];
    models.extend(
        gen_.specialised()
            .unwrap()
            .orders()
            .iter()
            .map(|&n| Model::order(n).unwrap()),
    );
    for model in models {
        let (a, b) = match gen_.description().dim {
            Dim::Two => (
                flatten(&fast.assemble2(model, &xi, true).unwrap()),
                flatten(&slow.assemble2(model, &xi, true).unwrap()),
            ),
            Dim::Three => (
                flatten(&fast.assemble3(model, &xi, true).unwrap()),
                flatten(&slow.assemble3(model, &xi, true).unwrap()),
            ),
        };
        // A derivative's own entries can vanish by cancellation (a truncated phase's derivative
        // has roots: 4(y − y³/6) at y ≈ 2.45 for order 4), so its rounding is measured against
        // the scale it is made of, |R| · max |r|, as well as against itself.
        let biggest = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let r_scale = a.first().map_or(0.0, |r| biggest(r)) * gen_.discrete(params, m).max_r();
        let pairs = a
            .into_iter()
            .zip(b)
            .zip(["R", "dR/dξx", "dR/dξy", "dR/dξz"])
            .map(|((x, y), w)| (x, y, w));
        for (x, y, what) in pairs {
            let own = biggest(&x).max(biggest(&y));
            let s = if what == "R" { own } else { own.max(r_scale) };
            for (p, q) in x.iter().zip(&y) {
                if (p - q).abs() > 1e-12 * s {
                    return Err(format!("{model} {what} at ξ = {xi:?}: {x:?} vs {y:?}"));
                }
            }
        }
    }
    Ok(())
}

fn all() -> [(&'static str, &'static dyn Packing); 5] {
    [
        ("running-bond", &RunningBond),
        ("stack-bond", &StackBond),
        ("running-bond-wall", &RunningBondWall),
        ("multi-leaf-wall", &MultiLeafWall),
        ("running-bond-weak-head", &RunningBondWeakHead),
    ]
}

fn random_params(p: &dyn Packing, a1: f64, gamma: f64, b: f64) -> Params {
    let mut q = p.default_params();
    q.set("a1", a1).unwrap();
    q.set("a2", a1 * gamma).unwrap();
    q.set("b", b).unwrap();
    q
}

#[test]
fn toml_twins_give_identical_results() {
    for (name, gen_) in all() {
        let t = twin(name);
        assert_eq!(
            t.description(),
            gen_.description(),
            "{name}: descriptions differ"
        );
        let params = gen_.default_params();
        agree(gen_, &t, &params, &Material::PAPER).unwrap();
        // The interpreted twin and the interpreted generated description are the same model.
        let via_gen = Interpreted::new(gen_.description().clone());
        assert_eq!(
            t.discrete(&params, &Material::PAPER),
            via_gen.discrete(&params, &Material::PAPER)
        );
    }
}

/// The several-block built-ins: `packing!` and the TOML twin validate to the same description,
/// and so interpret to the same numeric cell (the compiled code against the interpreter:
/// `compiled_cells`).
#[test]
fn several_block_twins_are_the_same_cell() {
    for (name, generated) in [
        ("flemish-bond", FlemishBond::packing()),
        ("english-bond", EnglishBond::packing()),
        ("basket-weave", BasketWeave::packing()),
        ("hexagonal", Hexagonal::packing()),
        ("herringbone", Herringbone::packing()),
        ("flemish-wall", FlemishWall::packing()),
    ] {
        let text = TOML_TWINS.iter().find(|(n, _)| *n == name).unwrap().1;
        let Ok(continuumnize::AnyPacking::Cell(t)) =
            packing_file::from_str_any(text, Path::new(name))
        else {
            panic!("{name}: the twin is not a several-block packing");
        };
        assert_eq!(t.description(), generated.description(), "{name}");
        let params = generated.default_params();
        assert!(t.code().is_none() && generated.code().is_some(), "{name}");
        assert_eq!(
            t.cell(&params, &Material::PAPER).unwrap(),
            generated.interpreted_cell(&params, &Material::PAPER),
            "{name}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn generated_and_generic_paths_agree(
        a1 in 0.005f64..0.5, gamma in 0.05f64..20.0, b in 0.005f64..0.5,
        log_k in 8.0f64..13.0, log_eta in -4.0f64..1.0, rho in 100.0f64..10000.0,
        xa in -1.5f64..1.5, ya in -1.5f64..1.5,
    ) {
        let m = Material { rho, k: 10f64.powf(log_k), h: 10f64.powf(log_k + log_eta) };
        for (name, gen_) in all() {
            let params = random_params(gen_, a1, gamma, b);
            let t = twin(name);
            agree(gen_, &t, &params, &m).map_err(TestCaseError::fail)?;
            let za = if gen_.description().dim == Dim::Three { xa * ya } else { 0.0 };
            let xi = Vector3::new(xa / a1, ya / (a1 * gamma), za / b);
            matrices_agree(gen_, &params, &m, xi)
                .map_err(|e| TestCaseError::fail(format!("{name}: {e}")))?;
        }
    }
}

continuumnize::packing! {
    /// The running bond with soft bed joints (their own stiffness, one in the parameters).
    SoftBedRunningBond {
        name: "soft-bed-running-bond",
        dim: 2,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        block: cuboid(a1, a2, b),
        contacts: {
            head:      { r: [a1, 0],     n: [1, 0], t: [0, 1],  half: [a2, b] },
            bed_right: { r: [a1/2, a2],  n: [0, 1], t: [-1, 0], half: [a1/2, b], stiffness: [0.2*k, 0.2*h] },
            bed_left:  { r: [-a1/2, a2], n: [0, 1], t: [-1, 0], half: [a1/2, b], stiffness: [k*a2/a1, 0.2*h] },
        },
        orders: [2, 4],
    }
}

/// `SoftBedRunningBond` as a packing file.
const SOFT_BED_TOML: &str = r#"
name = "soft-bed-running-bond"
dim = 2
orders = [2, 4]
[params]
a1 = 0.03
a2 = 0.015
b = 0.02
[block]
cuboid = ["a1", "a2", "b"]
[[contact]]
name = "head"
r = ["a1", "0"]
n = ["1", "0"]
t = ["0", "1"]
half = ["a2", "b"]
[[contact]]
name = "bed_right"
r = ["a1/2", "a2"]
n = ["0", "1"]
t = ["-1", "0"]
half = ["a1/2", "b"]
stiffness = ["0.2*k", "0.2*h"]
[[contact]]
name = "bed_left"
r = ["-a1/2", "a2"]
n = ["0", "1"]
t = ["-1", "0"]
half = ["a1/2", "b"]
stiffness = ["k*a2/a1", "0.2*h"]
"#;

continuumnize::packing! {
    /// The running bond declared in the several-block form: one cuboid, every face midway, so
    /// it is lowered to the one-block form and gets the specialised code.
    RunningBondAsCell {
        name: "running-bond",
        dim: 2,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        blocks: { brick: { shape: cuboid(a1, a2, b) } },
        lattice: [[2*a1, 0], [a1, 2*a2]],
        contacts: {
            head:      { from: brick, to: brick, cell: [1, 0],  n: [1, 0], t: [0, 1],  half: [a2, b] },
            bed_right: { from: brick, to: brick, cell: [0, 1],  n: [0, 1], t: [-1, 0], half: [a1/2, b] },
            bed_left:  { from: brick, to: brick, d: [-a1, 2*a2], n: [0, 1], t: [-1, 0], half: [a1/2, b] },
        },
    }
}

#[test]
fn a_joint_stiffness_gives_the_same_blocks_as_its_toml_twin() {
    let gen_ = SoftBedRunningBond;
    let t = packing_file::from_str(SOFT_BED_TOML, Path::new("soft-bed.toml")).unwrap();
    assert_eq!(t.description(), gen_.description());
    let params = gen_.default_params();
    let m = Material::PAPER;
    agree(&gen_, &t, &params, &m).unwrap();
    let via_gen = Interpreted::new(gen_.description().clone());
    assert_eq!(t.discrete(&params, &m), via_gen.discrete(&params, &m));
    matrices_agree(&gen_, &params, &m, Vector3::new(20.0, -35.0, 0.0)).unwrap();
    // The joint stiffness is in the generated blocks: 0.2 k on bed_right, k a2/a1 = k/2 on
    // bed_left, against the material's k on the running bond's bed joints.
    let (soft, stiff) = (
        gen_.discrete(&params, &m),
        RunningBond.discrete(&RunningBond.default_params(), &m),
    );
    assert_eq!(soft.contacts[0].k, stiff.contacts[0].k);
    for (c, f) in [(1, 0.2), (2, 0.5)] {
        let ratio = soft.contacts[c].k[(1, 1)] / stiff.contacts[c].k[(1, 1)];
        assert!(
            (ratio - f).abs() < 1e-12,
            "{}: {ratio}",
            soft.contacts[c].name
        );
    }
}

#[test]
fn a_one_block_cell_declaration_is_the_one_block_packing() {
    let (a, b) = (RunningBondAsCell, RunningBond);
    assert_eq!(RunningBondAsCell::raw().blocks.len(), 1);
    assert_eq!(a.description().contacts, b.description().contacts);
    assert!(a.specialised().is_some());
    let params = a.default_params();
    agree(&a, &b, &params, &Material::PAPER).unwrap();
    matrices_agree(
        &a,
        &params,
        &Material::PAPER,
        Vector3::new(20.0, -35.0, 0.0),
    )
    .unwrap();
}
