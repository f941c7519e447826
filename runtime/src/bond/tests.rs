//! Tests of the general Bloch engine: one-block equivalence with the existing engine, supercell
//! folding, invariants, bad input.

use super::*;
use crate::characteristic::Model;
use crate::direction::Direction;
use crate::discrete::{Dim, Discrete, Material};
use crate::dispersion::Dispersion;
use crate::packing::{Interpreted, Packing};
use crate::packing_file;
use nalgebra::Vector3;
use std::path::Path;

const A1: f64 = 0.03;

fn packing(name: &str) -> Interpreted {
    let text = match name {
        "running-bond" => include_str!("../../../packings/toml/running-bond.toml"),
        "stack-bond" => include_str!("../../../packings/toml/stack-bond.toml"),
        "running-bond-wall" => include_str!("../../../packings/toml/running-bond-wall.toml"),
        "multi-leaf-wall" => include_str!("../../../packings/toml/multi-leaf-wall.toml"),
        _ => unreachable!("no packing {name}"),
    };
    packing_file::from_str(text, Path::new(name)).unwrap()
}

fn discrete(p: &Interpreted) -> Discrete {
    p.checked_discrete(&p.default_params(), &Material::PAPER)
        .unwrap()
}

fn one_block(name: &str) -> (Interpreted, Cell) {
    let p = packing(name);
    let cell = Cell::from_discrete(&discrete(&p));
    (p, cell)
}

const PACKINGS: [&str; 4] = [
    "running-bond",
    "stack-bond",
    "running-bond-wall",
    "multi-leaf-wall",
];

fn models() -> [Model; 5] {
    [
        Model::Isc,
        Model::Oc,
        Model::SOC,
        Model::order_const(4),
        Model::order_const(8),
    ]
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b { 0.0 } else { (a - b).abs() / b.abs() }
}

#[test]
fn one_block_spectra_equal_the_one_block_engine() {
    let mut worst = [0.0f64; 2];
    for name in PACKINGS {
        let (p, cell) = one_block(name);
        let three = cell.dim == Dim::Three;
        let reference = Dispersion::new(&p, &p.default_params(), &Material::PAPER).unwrap();
        let bond = BondDispersion::new(cell).unwrap();
        for model in models() {
            for deg in [0.0, 30.0, 90.0] {
                for xa in [1e-8, 1e-4, 0.1, 1.0, 3.0] {
                    if three && xa < 1e-2 {
                        continue; // the 3D flexural branch is ill-conditioned at small ξ
                    }
                    let (dir, xi) = (Direction::degrees(deg), xa / A1);
                    let want = reference.solve(model, dir, xi).unwrap();
                    let got = bond.solve(model, dir, xi).unwrap();
                    let w2 = bond.omega2(model, dir, xi).unwrap();
                    let tol = if three { 1e-9 } else { 1e-10 };
                    let max = want
                        .branches
                        .iter()
                        .fold(0.0f64, |m, b| m.max(b.omega2.abs()));
                    for ((w, g), o) in want.branches.iter().zip(&got.branches).zip(&w2) {
                        let ctx = format!("{name} {model} {deg}° ξa={xa}");
                        for v in [g.omega2, *o] {
                            let e = if w.omega2 == 0.0 {
                                (v.abs() / max <= 1e-12).then_some(0.0).unwrap_or(1.0)
                            } else {
                                rel(v, w.omega2)
                            };
                            worst[usize::from(three)] = worst[usize::from(three)].max(e);
                            assert!(e <= tol, "{ctx}: ω² {v} vs {} (rel {e:e})", w.omega2);
                        }
                        assert_eq!(
                            g.label, w.label,
                            "{ctx}: labels {:?} {:?}",
                            g.shares, w.shares
                        );
                        assert_eq!(g.status, w.status, "{ctx}");
                        assert_eq!(g.shares[5] < 1e-20, true, "{ctx}: o share {}", g.shares[5]);
                        match (&g.group_velocity, &w.group_velocity) {
                            (Some(a), Some(b)) if w.omega2 > 0.0 => {
                                let d = (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt();
                                let n = (0..3).map(|k| b[k].powi(2)).sum::<f64>().sqrt();
                                assert!(d <= 1e-8 * n, "{ctx}: group velocity {a:?} vs {b:?}");
                            }
                            (a, b) => assert_eq!(a.is_some(), b.is_some(), "{ctx}"),
                        }
                    }
                }
            }
        }
    }
    eprintln!(
        "worst relative ω² error: 2D {:e}, 3D {:e}",
        worst[0], worst[1]
    );
}
