//! Joints with their own stiffness (issue 12): closed forms of the stack bond with weak head
//! joints, and the invariant that scaling every joint is scaling the material.

use continuumnize::packing_file::from_str;
use continuumnize::velocities::{long_waves, spin_frequency};
use continuumnize::{Direction, Dispersion, Label, Material, Model, Packing};
use std::path::Path;

const STACK: &str = include_str!("../../packings/toml/stack-bond.toml");
const RUNNING: &str = include_str!("../../packings/toml/running-bond.toml");
const WEAK_HEAD: &str = include_str!("../../packings/toml/running-bond-weak-head.toml");

fn load(text: &str) -> continuumnize::Interpreted {
    from_str(text, Path::new("joints.toml")).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// The stack bond with its head joint at [f k, f h]: the head joints are in series along x,
/// so c_p(0°) = √(2 f k a1/ρ); the bed joints alone carry c_p(90°) = √(2 k a2/ρ).
#[test]
fn stack_bond_with_weak_head_joints_has_the_closed_form_velocities() {
    for f in [0.2, 1.0, 3.5] {
        let text = STACK.replacen(
            "half = [\"a2\", \"b\"]",
            &format!("half = [\"a2\", \"b\"]\nstiffness = [\"{f}*k\", \"{f}*h\"]"),
            1,
        );
        let p = load(&text);
        let m = Material::PAPER;
        let d = p.checked_discrete(&p.default_params(), &m).unwrap();
        let (a1, a2) = (0.03, 0.015);
        let p0 = long_waves(&d, Direction::X).unwrap();
        let cp0 = p0.iter().find(|w| w.label == Label::P).unwrap().velocity;
        assert!(
            rel(cp0, (2.0 * f * m.k * a1 / m.rho).sqrt()) < 1e-12,
            "f = {f}: {cp0}"
        );
        let p90 = long_waves(&d, Direction::Y).unwrap();
        let cp90 = p90.iter().find(|w| w.label == Label::P).unwrap().velocity;
        assert!(
            rel(cp90, (2.0 * m.k * a2 / m.rho).sqrt()) < 1e-12,
            "f = {f}: {cp90}"
        );
    }
}

/// Every joint at [f k, f h] is the same packing with the material's k, h scaled by f: every
/// model's spectrum, to rounding.
#[test]
fn scaling_every_joint_is_scaling_the_material() {
    let f = 0.2;
    let all_weak = RUNNING.replace("half = [", "stiffness = [\"k/5\", \"h/5\"]\nhalf = [");
    let weak = load(&all_weak);
    let base = load(RUNNING);
    let m = Material::PAPER;
    let scaled = Material {
        k: f * m.k,
        h: f * m.h,
        ..m
    };
    let dw = Dispersion::new(&weak, &weak.default_params(), &m).unwrap();
    let db = Dispersion::new(&base, &base.default_params(), &scaled).unwrap();
    for model in [Model::Isc, Model::Oc, Model::SOC, Model::order(8).unwrap()] {
        for (theta, xi) in [(0.0, 1e-3), (30.0, 20.0), (90.0, 80.0)] {
            let a = dw.omega2(model, Direction::degrees(theta), xi).unwrap();
            let b = db.omega2(model, Direction::degrees(theta), xi).unwrap();
            for (x, y) in a.iter().zip(&b) {
                assert!(rel(*x, *y) < 1e-12, "{model} θ = {theta}: {x} vs {y}");
            }
        }
    }
    let (dw, db) = (
        weak.checked_discrete(&weak.default_params(), &m).unwrap(),
        base.checked_discrete(&base.default_params(), &scaled)
            .unwrap(),
    );
    assert!(rel(spin_frequency(&dw), spin_frequency(&db)) < 1e-13);
}

/// The built-in running bond with weak head joints: its head joints soften c_p(0°) and the spin
/// frequency and leave c_p(90°) (carried by the bed joints alone) unchanged.
#[test]
fn weak_head_joints_soften_the_running_bond_along_the_courses() {
    let (weak, base) = (load(WEAK_HEAD), load(RUNNING));
    let m = Material::PAPER;
    let dw = weak.checked_discrete(&weak.default_params(), &m).unwrap();
    let db = base.checked_discrete(&base.default_params(), &m).unwrap();
    let cp = |d, dir| {
        long_waves(d, dir)
            .unwrap()
            .into_iter()
            .find(|w| w.label == Label::P)
            .unwrap()
            .velocity
    };
    assert!(cp(&dw, Direction::X) < 0.99 * cp(&db, Direction::X));
    assert!(rel(cp(&dw, Direction::Y), cp(&db, Direction::Y)) < 1e-12);
    assert!(spin_frequency(&dw) < spin_frequency(&db));
}
