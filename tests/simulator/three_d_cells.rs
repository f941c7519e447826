//! The 3D simulator on a cell of several blocks one leaf thick (`flemish-wall`: front and back
//! stretchers joined by a collar joint, a header through the wall), with the lever-arm law: the
//! periodic lattice's eigenfrequencies against the general Bloch engine's 3D ISC, forces against
//! an independent CSR assembly of the contact Hessians and against the energy, momentum and
//! modified energy on a free wall, and in-plane motion against the 2D Flemish bond.

use super::three_d::{FreeDrift, assert_minus_gradient, free_wall_drift, random_field};
use super::three_d_layers::torus_matches_isc;
use continuumnize::bond::{BondDispersion, Cell};
use continuumnize::nalgebra::{DMatrix, Vector3};
use continuumnize::packings::{FlemishBond, FlemishWall};
use continuumnize::rbsm::lattice::{Boundary, EdgeKind, Extent, Lattice};
use continuumnize::rbsm::packing::{half_thicknesses, outlines};
use continuumnize::rbsm::source::{Component, Prescribed, Pulse};
use continuumnize::rbsm::three::fields::DOFS;
use continuumnize::rbsm::three::kernel::{StepCoef3, forces, potential_energy};
use continuumnize::rbsm::three::reference::stiffness_csr;
use continuumnize::rbsm::three::{Boundary3, Dofs6, Extent3, Lattice3, Simulation3};
use continuumnize::{Material, Model};

fn wall_cell(extent: Extent3) -> (Lattice3, Cell) {
    let p = FlemishWall::packing();
    let params = p.default_params();
    let cell = p.cell(&params, &Material::PAPER).unwrap();
    let m = Material::PAPER;
    let lat = Lattice3::from_cell(
        &cell,
        &outlines(&p, &params, &m),
        &half_thicknesses(&p, &params, &m),
        extent,
    )
    .unwrap();
    (lat, cell)
}

fn wall(w: f64, h: f64, plane: Boundary) -> Extent3 {
    Extent3::Rect {
        width: w,
        height: h,
        anchor: [0.5 * w, 0.5 * h],
        boundary: Boundary3 {
            plane,
            ..Boundary3::default()
        },
        leaves: 1,
    }
}

#[test]
fn the_wall_cell_is_laid_out_with_its_three_kinds() {
    let (lat, cell) = wall_cell(Extent3::Periodic {
        n1: 3,
        n2: 2,
        leaves: 1,
    });
    assert_eq!(lat.len(), 3 * 2 * 3);
    assert_eq!(lat.kinds.len(), 3);
    assert_eq!(lat.contacts.len(), 2 * cell.contacts.len());
    for row in &lat.rows {
        let b = &cell.blocks[usize::from(row.kind)];
        for n in row.start..row.start + row.len {
            assert_eq!(lat.z[n], b.centroid.z);
            assert_eq!(lat.masses_of(n)[0], b.mass);
        }
    }
    // The wall's thickness is the cell's: 2b.
    let b = FlemishWall::packing().default_params().get("b").unwrap();
    assert!((lat.half[2] - b).abs() <= 1e-12 * b, "{}", lat.half[2]);
}

#[test]
fn periodic_flemish_wall_eigenfrequencies_are_3d_isc() {
    let (n1, n2) = (4, 3);
    let (lat, cell) = wall_cell(Extent3::Periodic { n1, n2, leaves: 1 });
    let err = torus_matches_isc(&lat, &cell, n1, n2);
    assert!(err <= 1e-10, "{err:e}");
}

fn boundaries() -> Vec<Boundary> {
    vec![
        Boundary::default(),
        Boundary {
            left: EdgeKind::Fixed,
            bottom: EdgeKind::Fixed,
            ..Boundary::default()
        },
    ]
}

/// The stiffness (6N × 6N, interleaved) from the spec's pair blocks k^{ii}, k^{jj}, k^{ij}
/// of every contact (`continuumnize_spec::pair_blocks`), over the lattice's neighbours: a
/// formula written apart from the simulator's law and from its Hessian.
pub(crate) fn pair_block_stiffness(lat: &Lattice3, cell: &Cell) -> DMatrix<f64> {
    use continuumnize::rbsm::lattice::Target;
    use continuumnize::spec::pair_blocks::pair_blocks;
    let n = DOFS * lat.len();
    let mut k = DMatrix::zeros(n, n);
    let v3 = |v: &Vector3<f64>| [v.x, v.y, v.z];
    let m3 = |m: &continuumnize::nalgebra::Matrix3<f64>| -> [[f64; 3]; 3] {
        std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
    };
    let add = |k: &mut DMatrix<f64>, a: usize, b: usize, blk: &[[f64; 6]; 6]| {
        for r in 0..6 {
            for c in 0..6 {
                k[(DOFS * a + r, DOFS * b + c)] += blk[r][c];
            }
        }
    };
    for row in &lat.rows {
        for seg in lat.row_segments(row) {
            let dc = &lat.contacts[seg.contact as usize];
            let c = &cell.contacts[dc.contact];
            let pb = pair_blocks(&v3(&c.p), &v3(&c.d), &m3(&c.k), &m3(&c.k_bbar));
            let ij: [[f64; 6]; 6] = std::array::from_fn(|r| {
                std::array::from_fn(|q| pb.ij_rest[r][q] + pb.ij_lever[r][q])
            });
            let ji: [[f64; 6]; 6] = std::array::from_fn(|r| std::array::from_fn(|q| ij[q][r]));
            for local in seg.lo as usize..seg.hi as usize {
                let me = row.start + local;
                match (seg.target, dc.sign > 0) {
                    (Target::Block(d), true) => {
                        let nb = (me as isize + d) as usize;
                        add(&mut k, me, me, &pb.ii);
                        add(&mut k, nb, nb, &pb.jj);
                        add(&mut k, me, nb, &ij);
                        add(&mut k, nb, me, &ji);
                    }
                    (Target::Block(_), false) => {}
                    (Target::Ground, true) => add(&mut k, me, me, &pb.ii),
                    (Target::Ground, false) => add(&mut k, me, me, &pb.jj),
                }
            }
        }
    }
    k
}

#[test]
fn forces_are_the_pair_blocks_the_csr_hessians_and_minus_the_gradient_of_the_energy() {
    for boundary in boundaries() {
        let (lat, cell) = wall_cell(wall(0.9, 0.45, boundary));
        assert!(lat.len() > 20, "{} blocks", lat.len());
        let u = random_field(lat.len(), 7);
        let mut f = Dofs6::zeros(lat.len());
        forces(&lat, &u, &mut f);
        let x = u.interleaved();
        let fi = f.interleaved();
        // Against the pair blocks (dense) and the CSR of the law's Hessians.
        let kp = pair_block_stiffness(&lat, &cell);
        let kpu = &kp * DMatrix::from_column_slice(x.len(), 1, &x);
        let csr = stiffness_csr(&lat);
        let mut ku = vec![0.0; x.len()];
        csr.mul(&x, &mut ku);
        let scale = ku.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let (mut w_csr, mut w_pair) = (0.0f64, 0.0f64);
        for i in 0..x.len() {
            w_csr = w_csr.max((fi[i] + ku[i]).abs());
            w_pair = w_pair.max((fi[i] + kpu[i]).abs());
        }
        eprintln!(
            "{boundary:?}: |F + K_csr u| = {:.1e}, |F + K_pair u| = {:.1e} of {scale:.2e}",
            w_csr / scale,
            w_pair / scale
        );
        assert!(w_csr <= 1e-12 * scale, "CSR: {w_csr:e} of {scale:e}");
        assert!(
            w_pair <= 1e-12 * scale,
            "pair blocks: {w_pair:e} of {scale:e}"
        );
        // U contact by contact = −½ u·F, and F·δ = −(U(u + δ) − U(u − δ))/2 exactly.
        let e = potential_energy(&lat, &u);
        let uf = -0.5 * x.iter().zip(&fi).map(|(a, b)| a * b).sum::<f64>();
        assert!((e - uf).abs() <= 1e-12 * e, "{e} {uf}");
        assert_minus_gradient(&lat, &u, &f);
    }
}

#[test]
fn a_free_wall_keeps_its_momentum_and_modified_energy() {
    let (lat, cell) = wall_cell(wall(0.9, 0.45, Boundary::default()));
    // Half the 3D stability limit, from the same ISC as the periodic test.
    let disp = BondDispersion::new(cell).unwrap();
    let (rec, _) = lat.reciprocal();
    let mut w2max = 0.0f64;
    for i in 0..16 {
        for j in 0..16 {
            let (s1, s2) = (i as f64 / 16.0, j as f64 / 16.0);
            let xi = Vector3::new(
                s1 * rec[0][0] + s2 * rec[1][0],
                s1 * rec[0][1] + s2 * rec[1][1],
                0.0,
            );
            let p = disp.solve_at(Model::Isc, xi).unwrap();
            w2max = p.branches.iter().fold(w2max, |m, b| m.max(b.omega2));
        }
    }
    let dt = 0.5 * 2.0 / w2max.sqrt();
    let FreeDrift { dp, dl, de, p0, .. } = free_wall_drift(&lat, dt, 400);
    let mass: f64 = lat.dof_masses().iter().step_by(DOFS).sum();
    let (pscale, lscale) = (mass * 1.0, mass * 1.0 * 0.9);
    eprintln!(
        "flemish-wall, {} blocks: |Δp| = {dp:.2e} N·s (of {pscale:.2e}), |ΔL| = {dl:.2e} kg·m²/s, |ΔẼ|/Ẽ = {de:.2e}",
        lat.len()
    );
    assert!(p0 > 1e-3 * pscale);
    assert!(dp <= 1e-12 * pscale, "linear momentum drifts by {dp:e}");
    assert!(dl <= 1e-12 * lscale, "angular momentum drifts by {dl:e}");
    assert!(de <= 1e-12, "modified energy drifts by {de:e}");
}

/// A wall with a fixed base and a u1 or u2 pulse at one brick, as the 2D Flemish bond and as the
/// flemish-wall (the same bricks, split through the thickness into front and back stretchers
/// and a header): in-plane motion keeps front and back together, the collar joint unstrained,
/// so every 3D block moves as its 2D brick (the stretchers' masses and faces add up to the 2D
/// stretcher's), and u3, θ1, θ2 stay exactly zero.
#[test]
fn in_plane_motion_of_the_flemish_wall_is_the_2d_flemish_bond() {
    use continuumnize::rbsm::Simulation;
    use continuumnize::rbsm::active::ActiveRegion;
    use continuumnize::rbsm::effects::Fx;
    use continuumnize::rbsm::kernel::StepCoef;
    type Src = Fx<false, false, true, false, false>;
    let (w, h) = (1.35, 0.9);
    let b = Boundary {
        bottom: EdgeKind::Fixed,
        ..Boundary::default()
    };
    let p2 = FlemishBond::packing();
    let params = p2.default_params();
    let m = Material::PAPER;
    let cell2 = p2.cell(&params, &m).unwrap();
    let lat2 = Lattice::from_cell(
        &cell2,
        &outlines(&p2, &params, &m),
        Extent::Rect {
            width: w,
            height: h,
            anchor: [0.5 * w, 0.5 * h],
            boundary: b,
        },
    )
    .unwrap();
    let (lat3, _) = wall_cell(wall(w, h, b));
    // Each 3D block's 2D brick, by position in the wall plane.
    let key = |x: f64, y: f64| ((x * 1e9).round() as i64, (y * 1e9).round() as i64);
    let at2: std::collections::HashMap<_, usize> = (0..lat2.len())
        .map(|k| (key(lat2.x[k], lat2.y[k]), k))
        .collect();
    let brick: Vec<usize> = (0..lat3.len())
        .map(|n| at2[&key(lat3.x[n], lat3.y[n])])
        .collect();
    let headers = lat3
        .rows
        .iter()
        .filter(|r| r.kind == 2)
        .map(|r| r.len)
        .sum::<usize>();
    assert_eq!(lat3.len(), lat2.len() + (lat3.len() - headers) / 2);
    let source2 = lat2.nearest([0.5 * w, 0.5 * h]).unwrap();
    let source3: Vec<usize> = (0..lat3.len()).filter(|&n| brick[n] == source2).collect();
    let dt = 2e-7;
    for comp in [Component::U1, Component::U2] {
        let pulse = Pulse {
            amplitude: 1e-4,
            omega: 4e4,
        };
        let src = |blocks: Vec<usize>| {
            vec![Prescribed {
                blocks,
                component: comp,
                pulse,
                hold: false,
            }]
        };
        let mut s2 = Simulation::new(
            &lat2,
            StepCoef::new(&lat2, dt, 0.0),
            continuumnize::rbsm::Dofs::zeros(lat2.len()),
            None,
            src(vec![source2]),
            ActiveRegion::full(&lat2),
        );
        let mut s3 = Simulation3::new(
            &lat3,
            StepCoef3::new(&lat3, dt),
            Dofs6::zeros(lat3.len()),
            src(source3.clone()),
        );
        for _ in 0..1500 {
            s2.advance::<Src, false>();
            s2.finish_step::<Src>();
            s3.advance::<false>();
            s3.finish_step();
        }
        let (u2, u3) = (s2.u(), s3.u());
        let scale = u2
            .u1
            .iter()
            .chain(&u2.u2)
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let tscale = u2.th.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(
            scale > 1e-7 && tscale > 0.0,
            "the wave has spread: {scale:e}"
        );
        let moved = (0..lat2.len())
            .filter(|&k| u2.u1[k].abs() + u2.u2[k].abs() > 1e-6 * scale)
            .count();
        assert!(
            moved > lat2.len() / 4,
            "the wave reached {moved} of {} bricks",
            lat2.len()
        );
        let dev = (0..lat3.len()).fold(0.0f64, |acc, n| {
            let k = brick[n];
            acc.max((u2.u1[k] - u3.c[0][n]).abs() / scale)
                .max((u2.u2[k] - u3.c[1][n]).abs() / scale)
                .max((u2.th[k] - u3.c[5][n]).abs() / tscale)
        });
        eprintln!(
            "{}: {} bricks, {} blocks; max relative 2D–3D deviation {dev:.2e}",
            comp.name(),
            lat2.len(),
            lat3.len()
        );
        assert!(
            dev <= 1e-10,
            "{}: the wall departs from 2D by {dev:e}",
            comp.name()
        );
        for c in [2, 3, 4] {
            assert!(
                u3.c[c].iter().chain(&s3.v.c[c]).all(|&v| v == 0.0),
                "out-of-plane DOF {c} moved"
            );
        }
    }
}

#[test]
fn a_cell_of_several_leaves_or_through_the_thickness_askew_is_refused() {
    use continuumnize::rbsm::error::LatticeError;
    let p = FlemishWall::packing();
    let params = p.default_params();
    let m = Material::PAPER;
    let (o, hz) = (outlines(&p, &params, &m), half_thicknesses(&p, &params, &m));
    let mut cell = p.cell(&params, &m).unwrap();
    let two = Extent3::Periodic {
        n1: 2,
        n2: 2,
        leaves: 2,
    };
    assert_eq!(
        Lattice3::from_cell(&cell, &o, &hz, two).unwrap_err(),
        LatticeError::CellLeaves { leaves: 2 }
    );
    // A third vector that shifts the next layer in the wall plane.
    cell.lattice.push(Vector3::new(0.05, 0.0, 0.215));
    let one = Extent3::Periodic {
        n1: 2,
        n2: 2,
        leaves: 1,
    };
    assert_eq!(
        Lattice3::from_cell(&cell, &o, &hz, one).unwrap_err(),
        LatticeError::CellOblique {
            vector: [0.05, 0.0, 0.215]
        }
    );
}
