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
use proptest::prelude::*;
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
        let thick = cell.lattice.len() == 3;
        let reference = Dispersion::new(&p, &p.default_params(), &Material::PAPER).unwrap();
        let bond = BondDispersion::new(cell).unwrap();
        for model in models() {
            for deg in [0.0, 30.0, 90.0] {
                for xa in [1e-8, 1e-4, 0.1, 1.0, 3.0] {
                    if three && xa < 1e-2 && thick {
                        // Through the thickness the flexural-like branch keeps ε/(ξa)²; a
                        // single leaf's is condensed in both engines.
                        continue;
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
                                if v.abs() / max <= 1e-12 { 0.0 } else { 1.0 }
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
                        assert!(g.shares[5] < 1e-20, "{ctx}: o share {}", g.shares[5]);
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

#[test]
fn the_condensed_flexural_branch_equals_the_one_block_engines_down_to_tiny_wave_numbers() {
    // Both engines condense a single leaf's flexural branch under every model, by two
    // derivations (the bending column of the cell with its phases' tails here, the substituted
    // θ of `crate::plate` with each weight's own series there): without either, ω² of the
    // flexural branch is ε/(ξa)² off (3e-3 at ξa = 1e-6) and the two disagree.
    let (p, cell) = one_block("running-bond-wall");
    let reference = Dispersion::new(&p, &p.default_params(), &Material::PAPER).unwrap();
    let bond = BondDispersion::new(cell).unwrap();
    let mut worst = [0.0f64; 2];
    for model in models() {
        for deg in [0.0, 30.0, 90.0, 137.0] {
            for xa in [1e-12, 1e-9, 1e-6, 1e-3, 0.1, 1.0] {
                let (dir, xi) = (Direction::degrees(deg), xa / A1);
                let want = reference.solve(model, dir, xi).unwrap();
                let got = bond.solve(model, dir, xi).unwrap();
                let w2 = bond.omega2(model, dir, xi).unwrap();
                for ((w, g), o) in want.branches.iter().zip(&got.branches).zip(&w2) {
                    let ctx = format!("{model} {deg}° ξa={xa} {:?}", w.label);
                    for v in [g.omega2, *o] {
                        let e = rel(v, w.omega2);
                        worst[0] = worst[0].max(e);
                        assert!(e <= 1e-11, "{ctx}: ω² {v} vs {} (rel {e:e})", w.omega2);
                    }
                    assert_eq!(g.label, w.label, "{ctx}");
                    assert_eq!(g.status, w.status, "{ctx}");
                    match (g.group_velocity, w.group_velocity) {
                        (Some(a), Some(b)) => {
                            let d = (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt();
                            let n = (0..3).map(|k| b[k].powi(2)).sum::<f64>().sqrt();
                            worst[1] = worst[1].max(d / n);
                            assert!(d <= 1e-10 * n, "{ctx}: group velocity {a:?} vs {b:?}");
                        }
                        // SOC's flexural branch is unstable (ω² < 0): no group velocity.
                        (a, b) => assert!(a.is_none() && b.is_none(), "{ctx}: {a:?} vs {b:?}"),
                    }
                }
            }
        }
    }
    eprintln!(
        "single leaf, cell engine against one-block engine: ω² {:e}, group velocity {:e}",
        worst[0], worst[1]
    );
}

#[test]
fn one_block_long_waves_and_optical_frequencies_equal_the_one_block_engine() {
    let mut worst = 0.0f64;
    for name in PACKINGS {
        let (p, cell) = one_block(name);
        let d = discrete(&p);
        let nt = cell.dim.translations().count();
        let rot: Vec<usize> = (nt..cell.dofs()).collect();
        for deg in [0.0, 30.0, 60.0, 90.0, 137.0] {
            let dir = Direction::degrees(deg);
            let want = crate::velocities::long_waves(&d, dir).unwrap();
            let got = long_waves(&cell, dir).unwrap();
            assert_eq!(want.len(), got.len());
            let fastest = want.iter().fold(0.0f64, |m, w| m.max(w.velocity));
            for (w, g) in want.iter().zip(&got) {
                // The open wall's flexural wave has c = 0 (ω ∝ ξ²), which both engines give only
                // to rounding of Γ: there the floor is on c², relative to the fastest c².
                let e = if w.velocity <= 1e-6 * fastest {
                    (g.velocity.powi(2) - w.velocity.powi(2)).abs() / fastest.powi(2)
                } else {
                    rel(g.velocity, w.velocity)
                };
                worst = worst.max(e);
                assert!(
                    e <= 1e-12,
                    "{name} {deg}°: c {} vs {}",
                    g.velocity,
                    w.velocity
                );
                assert_eq!(g.label, w.label, "{name} {deg}°");
                let scale = w.mode.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for a in 0..nt {
                    assert!((g.mode[a] - w.mode[a]).abs() <= 1e-12, "{name} {deg}° U");
                    assert_eq!(g.mode[nt + a], 0.0, "{name}: one block has no relative β");
                }
                for (r, &l) in rot.iter().enumerate() {
                    let (a, b) = (g.mode[nt + l], w.mode[nt + r]);
                    assert!((a - b).abs() <= 1e-12 * scale, "{name} {deg}° β {a} vs {b}");
                }
            }
        }
        let spin = crate::velocities::spin_frequencies(&d);
        let optical = optical_frequencies(&cell).unwrap();
        assert_eq!(spin.len(), optical.len());
        for (s, (o, label)) in spin.iter().zip(&optical) {
            assert!(rel(*o, *s) <= 1e-12, "{name}: optical {o} vs spin {s}");
            assert!(matches!(label, crate::Label::R | crate::Label::T), "{name}");
        }
        let gamma = acoustic_tensor(&cell, Direction::degrees(30.0)).unwrap();
        let exact =
            crate::velocities::acoustic_tensor_exact(&d, &Direction::degrees(30.0).unit()).unwrap();
        let err = (&gamma / cell.volume - &exact).norm() / exact.norm();
        assert!(err <= 1e-12, "{name}: Γ/(ξ² V) vs the one-block Γ: {err:e}");
        assert!(rel(rho_eff(&cell), d.mass / d.volume) <= 1e-15);
    }
    eprintln!("worst relative long-wave velocity error {worst:e}");
}

/// The lattice as the columns of a 3 × 3 matrix (a lattice of two vectors completed by e_z).
fn lattice_matrix(l: &[Vector3<f64>]) -> nalgebra::Matrix3<f64> {
    let third = l.get(2).copied().unwrap_or_else(Vector3::z);
    nalgebra::Matrix3::from_columns(&[l[0], l[1], third])
}

/// A supercell of a one-block 2D cell: a copy of the block at each of `positions` (one-block
/// lattice points), each one-block contact of each copy mapped to the copy it reaches and the
/// supercell offset of that copy.
fn supercell(one: &Cell, lattice: [Vector3<f64>; 2], positions: &[Vector3<f64>]) -> Cell {
    supercell_of(one, &lattice, positions)
}

/// [`supercell`] for any lattice of 2 or 3 vectors (3D too).
fn supercell_of(one: &Cell, lattice: &[Vector3<f64>], positions: &[Vector3<f64>]) -> Cell {
    let inv = lattice_matrix(lattice).try_inverse().unwrap();
    let integral = |v: Vector3<f64>| {
        let c = inv * v;
        let near = |t: f64| (t - t.round()).abs() < 1e-9;
        near(c.x)
            && near(c.y)
            && if lattice.len() == 3 {
                near(c.z)
            } else {
                c.z.abs() < 1e-9
            }
    };
    let mut contacts = Vec::new();
    for (b, x) in positions.iter().enumerate() {
        for c in &one.contacts {
            let target = x + c.d;
            let to = (0..positions.len())
                .find(|&t| integral(target - positions[t]))
                .expect("the supercell holds every block the contact reaches");
            contacts.push(CellContact {
                name: format!("{}@{b}", c.name),
                from: b,
                to,
                ..c.clone()
            });
        }
    }
    Cell {
        name: format!("{}x{}", one.name, positions.len()),
        dim: one.dim,
        lattice: lattice.to_vec(),
        volume: one.volume * positions.len() as f64,
        blocks: positions
            .iter()
            .enumerate()
            .map(|(b, x)| CellBlock {
                name: format!("block{b}"),
                centroid: *x,
                ..one.blocks[0].clone()
            })
            .collect(),
        contacts,
        code: None,
    }
}

/// Reciprocal vectors B_i (B_i·L_j = 2π δ_ij) of a lattice of 2 (in-plane) or 3 vectors.
fn reciprocal(l: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    let inv = lattice_matrix(l).try_inverse().unwrap() * (2.0 * std::f64::consts::PI);
    (0..l.len()).map(|i| inv.row(i).transpose()).collect()
}

/// The supercell reciprocal vectors that are distinct modulo the one-block reciprocal lattice.
fn folding_vectors(one: &Cell, sup: &Cell) -> Vec<Vector3<f64>> {
    let b = reciprocal(&sup.lattice);
    let in_one = |g: Vector3<f64>| {
        one.lattice.iter().all(|l| {
            let t = g.dot(l) / (2.0 * std::f64::consts::PI);
            (t - t.round()).abs() < 1e-9
        })
    };
    // Shortest representatives first (G = 0 for the acoustic class: the one-block solve at
    // ξ + G keeps its relative accuracy only for small ξ + G).
    let m3 = if b.len() == 3 { -3i32..=3 } else { 0..=0 };
    let mut candidates: Vec<Vector3<f64>> = Vec::new();
    for m1 in -3i32..=3 {
        for m2 in -3i32..=3 {
            for k in m3.clone() {
                let third = b.get(2).map_or(Vector3::zeros(), |v| v * f64::from(k));
                candidates.push(b[0] * f64::from(m1) + b[1] * f64::from(m2) + third);
            }
        }
    }
    candidates.sort_by(|g, h| g.norm().total_cmp(&h.norm()));
    let mut out: Vec<Vector3<f64>> = Vec::new();
    for g in candidates {
        if out.iter().all(|h| !in_one(g - h)) {
            out.push(g);
        }
    }
    assert_eq!(out.len(), sup.blocks.len());
    out
}

fn running_bond_supercells() -> (Cell, Cell, Cell) {
    let (_, one) = one_block("running-bond");
    let a2 = 0.015;
    let v = |x: f64, y: f64| Vector3::new(x, y, 0.0);
    let two = supercell(
        &one,
        [v(2.0 * A1, 0.0), v(0.0, 4.0 * a2)],
        &[v(0.0, 0.0), v(A1, 2.0 * a2)],
    );
    let four = supercell(
        &one,
        [v(4.0 * A1, 0.0), v(0.0, 4.0 * a2)],
        &[
            v(0.0, 0.0),
            v(2.0 * A1, 0.0),
            v(A1, 2.0 * a2),
            v(3.0 * A1, 2.0 * a2),
        ],
    );
    (one, two, four)
}

fn sorted_omega2(d: &BondDispersion, model: Model, xi: Vector3<f64>) -> Vec<f64> {
    let mut w: Vec<f64> = d
        .solve_at(model, xi)
        .unwrap()
        .branches
        .iter()
        .map(|b| b.omega2)
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

#[test]
fn supercells_fold_the_one_block_spectrum() {
    let (one, two, four) = running_bond_supercells();
    let one_d = BondDispersion::new(one.clone()).unwrap();
    let mut worst = 0.0f64;
    for sup in [two, four] {
        let gs = folding_vectors(&one, &sup);
        let sup_d = BondDispersion::new(sup.clone()).unwrap();
        let dir = |deg: f64, xa: f64| Direction::degrees(deg).unit() * (xa / A1);
        for xi in [
            dir(20.0, 1e-6),
            dir(0.0, 0.3),
            dir(90.0, 1.0),
            dir(37.0, 0.7),
            dir(-115.0, 2.2),
        ] {
            let got = sorted_omega2(&sup_d, Model::Isc, xi);
            let mut want: Vec<f64> = gs
                .iter()
                .flat_map(|g| sorted_omega2(&one_d, Model::Isc, xi + g))
                .collect();
            want.sort_by(f64::total_cmp);
            assert_eq!(got.len(), want.len());
            for (g, w) in got.iter().zip(&want) {
                let e = rel(*g, *w);
                worst = worst.max(e);
                assert!(e <= 1e-10, "{}: {xi:?}: {g} vs {w} ({e:e})", sup.name);
            }
        }
        // Long waves.
        for deg in [0.0, 30.0, 90.0] {
            let a = long_waves(&one, Direction::degrees(deg)).unwrap();
            let b = long_waves(&sup, Direction::degrees(deg)).unwrap();
            for (x, y) in a.iter().zip(&b) {
                assert!(rel(y.velocity, x.velocity) <= 1e-12, "{} {deg}°", sup.name);
                assert_eq!(x.label, y.label);
            }
            // Acoustic ω² at ξa = 1e-8.
            let xi = 1e-8 / A1;
            let w1 = one_d
                .omega2(Model::Isc, Direction::degrees(deg), xi)
                .unwrap();
            let w2 = sup_d
                .omega2(Model::Isc, Direction::degrees(deg), xi)
                .unwrap();
            for k in 0..2 {
                let e = rel(w2[k], w1[k]);
                worst = worst.max(e);
                assert!(
                    e <= 1e-10,
                    "{} {deg}° acoustic {k}: {} vs {} ({e:e})",
                    sup.name,
                    w2[k],
                    w1[k]
                );
            }
        }
        // The folded branches are optical: labelled o somewhere.
        let p = sup_d
            .solve(Model::Isc, Direction::degrees(30.0), 0.5 / A1)
            .unwrap();
        assert!(
            p.branches.iter().any(|b| b.label == crate::Label::O),
            "{}",
            sup.name
        );
        let optical = optical_frequencies(&sup).unwrap();
        assert_eq!(optical.len(), sup.n_dof() - 2);
    }
    eprintln!("worst relative folding error {worst:e}");
}

#[test]
fn sweep_tracks_branches_and_zero_uses_long_waves() {
    let (_, two, _) = running_bond_supercells();
    let d = BondDispersion::new(two.clone()).unwrap();
    let xis: Vec<f64> = (0..40).map(|i| f64::from(i) * 0.05 / A1).collect();
    let pts = d.sweep(Model::Isc, Direction::degrees(30.0), &xis).unwrap();
    assert_eq!(pts.len(), xis.len());
    for p in &pts {
        let mut idx: Vec<usize> = p.branches.iter().map(|b| b.index).collect();
        idx.sort_unstable();
        assert_eq!(idx, (0..two.n_dof()).collect::<Vec<_>>());
    }
    // ξ = 0: the acoustic branches are the long waves (labels, velocities).
    let waves = long_waves(&two, Direction::degrees(30.0)).unwrap();
    let zero = &pts[0].branches;
    for (b, w) in zero.iter().zip(&waves) {
        assert_eq!(b.omega2, 0.0);
        assert_eq!(b.label, w.label);
        let g = b.group_velocity.unwrap();
        let e = Direction::degrees(30.0).unit();
        assert!(rel(g[0] * e.x + g[1] * e.y, w.velocity) <= 1e-9);
    }
    // The acoustic branches stay acoustic along the first steps of the ray.
    for p in &pts[1..5] {
        for b in &p.branches[..2] {
            assert!(b.omega2 < pts[1].branches[2].omega2, "{}", b.index);
        }
    }
}

#[test]
fn pair_tensors_are_the_taylor_coefficients_of_h() {
    let (_, two, _) = running_bond_supercells();
    let bloch = Bloch::new(&two).unwrap();
    let pairs = pair_tensors(&two).unwrap();
    let dofs = two.dofs();
    let residual = |xa: f64| {
        let xi = Direction::degrees(25.0).unit() * (xa / A1);
        let h = bloch.matrix(Model::Isc, &xi);
        let mut worst = 0.0f64;
        for pt in &pairs {
            for r in 0..dofs {
                for c in 0..dofs {
                    let mut re = pt.h0[(r, c)];
                    let mut im = 0.0;
                    for k in 0..3 {
                        im += xi[k] * pt.h1[k][(r, c)];
                        for l in 0..3 {
                            re += xi[k] * xi[l] * pt.h2[k][l][(r, c)];
                        }
                    }
                    let z = h[(pt.from * dofs + r, pt.to * dofs + c)];
                    worst = worst.max((z.re - re).abs() + (z.im - im).abs());
                }
            }
        }
        worst / bloch.h0.norm()
    };
    let (a, b) = (residual(1e-2), residual(2e-2));
    assert!(a < 1e-5 && (b / a - 8.0).abs() < 0.5, "O(ξ³): {a:e} {b:e}");
}

fn spectra_close(a: &[f64], b: &[f64], rel_tol: f64) -> Result<(), String> {
    let max = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (x, y) in a.iter().zip(b) {
        if (x - y).abs() > rel_tol * y.abs() + 1e-12 * max {
            return Err(format!("{x} vs {y}"));
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn bloch_invariants(
        xa in -3.0f64..3.0,
        ya in -3.0f64..3.0,
        m1 in -2i32..=2,
        m2 in -2i32..=2,
        which in 0usize..3,
    ) {
        let (one, two, four) = running_bond_supercells();
        let cell = vec![one, two, four].swap_remove(which);
        let d = BondDispersion::new(cell.clone()).unwrap();
        let xi = Vector3::new(xa, ya, 0.0) / A1;
        for model in models() {
            let h = d.bloch().matrix(model, &xi);
            let skew = (&h - h.adjoint()).norm();
            prop_assert!(skew <= 1e-15 * h.norm(), "{model}: H not Hermitian ({skew:e})");
        }
        let w = sorted_omega2(&d, Model::Isc, xi);
        let max = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        prop_assert!(w[0] >= -1e-12 * max, "ISC not PSD: {}", w[0]);
        for model in models() {
            let plus = sorted_omega2(&d, model, xi);
            let minus = sorted_omega2(&d, model, -xi);
            prop_assert!(spectra_close(&plus, &minus, 1e-10).is_ok(), "{model}: ω(ξ) ≠ ω(−ξ)");
        }
        let b = reciprocal(&cell.lattice);
        let g = b[0] * f64::from(m1) + b[1] * f64::from(m2);
        let shifted = sorted_omega2(&d, Model::Isc, xi + g);
        let r = spectra_close(&shifted, &w, 1e-9);
        prop_assert!(r.is_ok(), "ω(ξ + G) ≠ ω(ξ): {:?}", r);
    }

    #[test]
    fn taylor_orders_converge_to_isc(theta in 0.0f64..360.0, which in 0usize..2) {
        let (one, two, _) = running_bond_supercells();
        let cell = vec![one, two].swap_remove(which);
        let d = BondDispersion::new(cell).unwrap();
        let dir = Direction::degrees(theta);
        let xi = 0.5 / A1;
        let isc = d.omega2(Model::Isc, dir, xi).unwrap();
        let err = |n: u32| {
            let w = d.omega2(Model::order(n).unwrap(), dir, xi).unwrap();
            w.iter().zip(&isc).map(|(a, b)| rel(*a, *b)).fold(0.0f64, f64::max)
        };
        let e: Vec<f64> = [2, 4, 8, 16, 24].into_iter().map(err).collect();
        for k in 1..e.len() {
            prop_assert!(e[k] <= e[k - 1] + 1e-14, "errors not decreasing: {e:?}");
        }
        prop_assert!(e[0] > 1e-6 && e[4] < 1e-12, "{e:?}");
    }
}

#[test]
fn bad_cells_are_errors() {
    let (_, good) = one_block("running-bond");
    let bad = |f: &dyn Fn(&mut Cell)| {
        let mut c = good.clone();
        f(&mut c);
        let e = BondDispersion::new(c.clone()).unwrap_err();
        assert!(!e.to_string().is_empty());
        let same = |other: BondError| assert_eq!(other.to_string(), e.to_string());
        same(long_waves(&c, Direction::X).unwrap_err());
        same(optical_frequencies(&c).unwrap_err());
        same(pair_tensors(&c).unwrap_err());
        e
    };
    assert!(matches!(
        bad(&|c| c.contacts[1].to = 3),
        BondError::BlockIndex { index: 3, .. }
    ));
    assert!(matches!(
        bad(&|c| c.contacts[0].from = 1),
        BondError::BlockIndex { .. }
    ));
    assert!(matches!(
        bad(&|c| c.blocks[0].mass = 0.0),
        BondError::Mass { .. }
    ));
    assert!(matches!(
        bad(&|c| c.blocks[0].mass = f64::NAN),
        BondError::Mass { .. }
    ));
    assert!(matches!(
        bad(&|c| c.blocks[0].inertia.z = 0.0),
        BondError::Inertia { axis: 2, .. }
    ));
    assert!(matches!(
        bad(&|c| c.contacts[2].k[(0, 1)] = f64::NAN),
        BondError::NotFinite(_)
    ));
    assert!(matches!(
        bad(&|c| c.contacts[0].p.x = f64::INFINITY),
        BondError::NotFinite(_)
    ));
    assert!(matches!(
        bad(&|c| c.blocks[0].centroid.y = f64::NAN),
        BondError::NotFinite(_)
    ));
    assert!(matches!(bad(&|c| c.blocks.clear()), BondError::NoBlocks));
    assert!(matches!(bad(&|c| c.volume = -1.0), BondError::Volume(_)));
    assert!(matches!(
        bad(&|c| c.lattice.truncate(1)),
        BondError::Lattice { got: 1 }
    ));
    assert!(matches!(
        bad(&|c| c.contacts[0].d = Vector3::zeros()),
        BondError::SelfContact(_)
    ));
    // A cell with no contacts is a mechanism.
    let mut loose = good.clone();
    loose.contacts.clear();
    assert_eq!(
        long_waves(&loose, Direction::X).unwrap_err(),
        BondError::Mechanism
    );
    // Non-finite waves.
    let d = BondDispersion::new(good).unwrap();
    for (theta, xi) in [(0.0, f64::NAN), (f64::INFINITY, 1.0)] {
        let dir = Direction::radians(theta);
        let e = d.solve(Model::Isc, dir, xi).unwrap_err();
        assert!(matches!(e, BondError::NotFiniteWave { .. }));
        assert_eq!(
            d.omega2(Model::Isc, dir, xi).unwrap_err().to_string(),
            e.to_string()
        );
    }
    let v = Vector3::new(f64::NAN, 0.0, 0.0);
    assert!(matches!(
        d.solve_at(Model::Isc, v),
        Err(BondError::NotFiniteWave { .. })
    ));
    // A Taylor polynomial that overflows is an error, not a panic.
    let huge = d.omega2(Model::order_const(400), Direction::X, 1e6 / A1);
    assert!(matches!(huge, Err(BondError::Overflow { .. })), "{huge:?}");
}

#[test]
fn group_velocities_are_the_gradient_of_omega() {
    let (_, two, four) = running_bond_supercells();
    for cell in [two, four] {
        let d = BondDispersion::new(cell.clone()).unwrap();
        for model in [Model::Isc, Model::Oc, Model::order_const(4)] {
            let xi = Vector3::new(0.37, -0.81, 0.0) / A1;
            let p = d.solve_at(model, xi).unwrap();
            let h = 1e-6 / A1;
            let omega = |v: Vector3<f64>| -> Vec<f64> {
                sorted_omega2(&d, model, v)
                    .iter()
                    .map(|w| w.max(0.0).sqrt())
                    .collect()
            };
            let w = omega(xi);
            for (i, b) in p.branches.iter().enumerate() {
                let gap = |j: usize| j < w.len() && (w[j] - w[i]).abs() < 1e-3 * w[i];
                if b.omega2 <= 0.0 || (i > 0 && gap(i - 1)) || gap(i + 1) {
                    continue; // unstable or degenerate: no gradient of a sorted branch
                }
                let g = b.group_velocity.unwrap();
                for k in 0..2 {
                    let mut e = Vector3::zeros();
                    e[k] = h;
                    let fd = (omega(xi + e)[i] - omega(xi - e)[i]) / (2.0 * h);
                    let scale = g[0].hypot(g[1]).max(1e-3 * w[i] * A1);
                    assert!(
                        (fd - g[k]).abs() <= 1e-5 * scale,
                        "{} {model} branch {i}: ∂ω/∂ξ_{k} {} vs {fd}",
                        cell.name,
                        g[k]
                    );
                }
            }
        }
    }
}

/// Two leaves of the multi-leaf wall per cell (the one-block cell doubled through the
/// thickness, a 3D cell with a third lattice vector).
fn two_leaves() -> (Cell, Cell) {
    let (b, a2) = (0.02, 0.015);
    let v = Vector3::new;
    let (_, leaf) = one_block("multi-leaf-wall");
    let leaves = supercell_of(
        &leaf,
        &[
            v(2.0 * A1, 0.0, 0.0),
            v(A1, 2.0 * a2, 0.0),
            v(0.0, 0.0, 4.0 * b),
        ],
        &[v(0.0, 0.0, 0.0), v(0.0, 0.0, 2.0 * b)],
    );
    (leaf, leaves)
}

/// The lean speeds of a search are the full solve's ω² and in-plane group speeds, at ξ = 0
/// (the long-wave velocities) and away from it, in 2D and on a 3D cell through the thickness.
#[test]
fn speeds_at_are_the_solves_in_plane_group_speeds() {
    let (_, two, four) = running_bond_supercells();
    let v = Vector3::new;
    let (_, leaves) = two_leaves();
    let mut worst = 0.0f64;
    for cell in [two, four, leaves] {
        let d = BondDispersion::new(cell.clone()).unwrap();
        for model in [Model::Isc, Model::Oc, Model::order_const(4)] {
            for xi in [
                v(0.0, 0.0, 0.0),
                v(1e-8, 0.0, 0.0),
                v(0.37, -0.81, 0.0),
                v(0.2, 0.5, 0.7),
                v(-2.9, 1.3, -0.4),
            ] {
                let xi = xi / A1;
                let p = d.solve_at(model, xi).unwrap();
                let s = d.speeds_at(model, xi).unwrap();
                assert_eq!(s.omega2.len(), p.branches.len());
                let top = p.branches.iter().fold(0.0f64, |m, b| {
                    m.max(b.group_velocity.map_or(0.0, |g| g[0].hypot(g[1])))
                });
                for (k, b) in p.branches.iter().enumerate() {
                    assert_eq!(s.omega2[k], b.omega2, "{} {model} {xi:?}", cell.name);
                    let want = b.group_velocity.map(|g| g[0].hypot(g[1]));
                    match (s.in_plane[k], want) {
                        (Some(got), Some(want)) => {
                            let e = (got - want).abs() / top.max(f64::MIN_POSITIVE);
                            worst = worst.max(e);
                            assert!(
                                e <= 1e-12,
                                "{} {model} {xi:?} branch {k}: {got} vs {want}",
                                cell.name
                            );
                        }
                        (None, None) => {}
                        other => panic!("{} {model} {xi:?} branch {k}: {other:?}", cell.name),
                    }
                }
            }
        }
    }
    eprintln!("speeds_at vs solve_at: largest |Δ| {worst:.1e} of the fastest branch");
}

#[test]
fn three_d_supercells_fold_the_one_block_spectrum() {
    let a2 = 0.015;
    let v = Vector3::new;
    // Two leaves of the multi-leaf wall per cell (doubled through the thickness), and the
    // open running-bond wall doubled along x.
    let (leaf, leaves) = two_leaves();
    let (_, wall) = one_block("running-bond-wall");
    let walls = supercell_of(
        &wall,
        &[v(2.0 * A1, 0.0, 0.0), v(0.0, 4.0 * a2, 0.0)],
        &[v(0.0, 0.0, 0.0), v(A1, 2.0 * a2, 0.0)],
    );
    let mut worst = 0.0f64;
    for (one, sup) in [(leaf, leaves), (wall, walls)] {
        let gs = folding_vectors(&one, &sup);
        let (one_d, sup_d) = (
            BondDispersion::new(one.clone()).unwrap(),
            BondDispersion::new(sup.clone()).unwrap(),
        );
        for xi in [
            v(0.3, 0.0, 0.0),
            v(0.4, -0.9, 0.0),
            v(0.2, 0.5, 0.7),
            v(1.3, 2.1, -0.4),
        ] {
            let xi = xi / A1;
            let got = sorted_omega2(&sup_d, Model::Isc, xi);
            let mut want: Vec<f64> = gs
                .iter()
                .flat_map(|g| sorted_omega2(&one_d, Model::Isc, xi + g))
                .collect();
            want.sort_by(f64::total_cmp);
            for (g, w) in got.iter().zip(&want) {
                let e = rel(*g, *w);
                worst = worst.max(e);
                assert!(e <= 1e-9, "{}: {xi:?}: {g} vs {w} ({e:e})", sup.name);
            }
        }
        for deg in [0.0, 30.0, 90.0] {
            let a = long_waves(&one, Direction::degrees(deg)).unwrap();
            let c = long_waves(&sup, Direction::degrees(deg)).unwrap();
            let fastest = a.iter().fold(0.0f64, |m, w| m.max(w.velocity));
            for (x, y) in a.iter().zip(&c) {
                let e = (y.velocity.powi(2) - x.velocity.powi(2)).abs() / fastest.powi(2);
                assert!(
                    e <= 1e-12,
                    "{} {deg}°: {} vs {}",
                    sup.name,
                    y.velocity,
                    x.velocity
                );
            }
        }
    }
    eprintln!("worst relative 3D folding error {worst:e}");
}

#[test]
fn hermitian_jacobi_agrees_with_nalgebra_and_keeps_exact_zeros() {
    use super::hermitian::C64;
    use nalgebra::DMatrix;
    let mut rng = fastrand::Rng::with_seed(7);
    for n in [2usize, 3, 6, 11, 24] {
        for _ in 0..5 {
            let mut a = DMatrix::from_fn(n, n, |_, _| C64::new(rng.f64() - 0.5, rng.f64() - 0.5));
            a = &a + a.adjoint();
            // An exactly zero row and column.
            a.row_mut(n - 1).fill(C64::new(0.0, 0.0));
            a.column_mut(n - 1).fill(C64::new(0.0, 0.0));
            let e = hermitian_eigen(&a, true).unwrap();
            let mut want: Vec<f64> = a
                .clone()
                .symmetric_eigen()
                .eigenvalues
                .iter()
                .copied()
                .collect();
            want.sort_by(f64::total_cmp);
            let norm = a.norm();
            for (x, y) in e.values.iter().zip(&want) {
                assert!((x - y).abs() <= 1e-13 * norm, "n = {n}: {x} vs {y}");
            }
            assert!(
                e.values.contains(&0.0),
                "n = {n}: the zero row keeps an exact 0"
            );
            let lambda = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
                n,
                e.values.iter().map(|v| C64::new(*v, 0.0)),
            ));
            let v = &e.vectors;
            assert!(
                (&a * v - v * lambda).norm() <= 1e-13 * norm,
                "n = {n}: AV ≠ VΛ"
            );
            let eye = DMatrix::<C64>::identity(n, n);
            assert!(
                (v.adjoint() * v - eye).norm() <= 1e-13,
                "n = {n}: V not unitary"
            );
            let values = hermitian_eigen(&a, false).unwrap().values;
            assert_eq!(values, e.values);
        }
    }
    let nan = DMatrix::from_element(2, 2, C64::new(f64::NAN, 0.0));
    assert!(hermitian_eigen(&nan, false).is_err());
}

#[test]
fn the_sparse_congruence_is_the_dense_product_for_every_cell() {
    let mut rng = fastrand::Rng::with_seed(21);
    let (_, two, four) = running_bond_supercells();
    let cells = [one_block("running-bond-wall").1, two, four];
    for cell in &cells {
        let bloch = bloch::Bloch::new(cell).unwrap();
        let n = bloch.w.nrows();
        let x = nalgebra::DMatrix::from_fn(n, n, |_, _| rng.f64() - 0.5);
        let want = bloch.w.transpose() * &x * &bloch.w;
        let got = bloch.congruence(&x);
        let scale = x.norm() * bloch.w.norm_squared();
        assert!(
            (&got - &want).norm() <= 1e-14 * scale,
            "n = {n}: {:e} against {scale:e}",
            (&got - &want).norm()
        );
        let mut inf = x.clone();
        inf[(n - 1, 0)] = f64::INFINITY;
        assert!(
            bloch.congruence(&inf).iter().any(|v| !v.is_finite()),
            "n = {n}: a non-finite entry is not lost"
        );
    }
}
