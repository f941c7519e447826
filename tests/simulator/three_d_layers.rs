//! The 3D simulator on cells that repeat through the thickness (a third lattice vector
//! (0, 0, h), `domain.leaves` layers of cells): the multi-leaf wall declared as a cell (one
//! brick per cell, or a back and a front brick) against the one-block `multi-leaf-wall`, the
//! flemish-wall stacked into wythes joined by a collar joint, the periodic torus's
//! eigenfrequencies against the general Bloch engine's 3D ISC, forces against the CSR and
//! pair-block assemblies and −∇U, momentum and modified energy on a free wall, a static state on
//! a fixed back face, and the check's refusals.

use super::cells::spectrum_against_isc;
use super::three_d::{FreeDrift, assert_minus_gradient, free_wall_drift, random_field, wall};
use super::three_d_cells::pair_block_stiffness;
use continuumnize::bond::{BondDispersion, Cell};
use continuumnize::nalgebra::{DMatrix, Vector3};
use continuumnize::packings::MultiLeafWall;
use continuumnize::rbsm::error::LatticeError;
use continuumnize::rbsm::lattice::{Boundary, EdgeKind};
use continuumnize::rbsm::packing::{half_thicknesses, outlines};
use continuumnize::rbsm::source::{Component, Prescribed, Pulse};
use continuumnize::rbsm::three::check::{Plan3, plan, plan_cell};
use continuumnize::rbsm::three::fields::DOFS;
use continuumnize::rbsm::three::kernel::{StepCoef3, forces, potential_energy};
use continuumnize::rbsm::three::reference::{dense_stiffness, stiffness_csr};
use continuumnize::rbsm::three::{Boundary3, Dofs6, Extent3, Lattice3, Limits3, Simulation3};
use continuumnize::{CellPacking, Material, Model, Packing};
use std::collections::HashMap;
use std::path::Path;

continuumnize::packing! {
    /// The multi-leaf wall as a cell of two leaves (a back and a front brick joined by a collar
    /// joint) repeating through the thickness every 4b, the next cell's back brick on this
    /// cell's front one: L cells are the `multi-leaf-wall` of 2L leaves.
    MultiLeafCell {
        name: "multi-leaf-cell",
        dim: 3,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        blocks: {
            back:  { shape: cuboid(a1, a2, b), at: [0, 0, -b] },
            front: { shape: cuboid(a1, a2, b), at: [0, 0, b] },
        },
        lattice: [[2*a1, 0, 0], [a1, 2*a2, 0], [0, 0, 4*b]],
        contacts: {
            head_b:   { from: back, to: back, cell: [1, 0, 0],    n: [1, 0, 0], t: [0, 1, 0],  half: [a2, b] },
            bed_rb:   { from: back, to: back, cell: [0, 1, 0],    n: [0, 1, 0], t: [-1, 0, 0], half: [a1/2, b] },
            bed_lb:   { from: back, to: back, cell: [-1, 1, 0],   n: [0, 1, 0], t: [-1, 0, 0], half: [a1/2, b] },
            head_f:   { from: front, to: front, cell: [1, 0, 0],  n: [1, 0, 0], t: [0, 1, 0],  half: [a2, b] },
            bed_rf:   { from: front, to: front, cell: [0, 1, 0],  n: [0, 1, 0], t: [-1, 0, 0], half: [a1/2, b] },
            bed_lf:   { from: front, to: front, cell: [-1, 1, 0], n: [0, 1, 0], t: [-1, 0, 0], half: [a1/2, b] },
            collar:   { from: back, to: front, cell: [0, 0, 0],   n: [0, 0, 1], t: [1, 0, 0],  half: [a1, a2] },
            collar_up: { from: front, to: back, cell: [0, 0, 1],  n: [0, 0, 1], t: [1, 0, 0],  half: [a1, a2] },
        },
    }
}

continuumnize::packing! {
    /// The flemish-wall stacked through the thickness: wythes 2b thick, each joined to the next
    /// by a collar joint between its z > 0 stretcher and the next wythe's z < 0 stretcher, and
    /// header to header. Its TOML twin is `tests/data/flemish-stack.toml`.
    FlemishStack {
        name: "flemish-stack",
        dim: 3,
        params: { a1 = 0.1125, a3 = 0.05625, a2 = 0.0375, b = 0.1075 },
        blocks: {
            front: { shape: cuboid(a1, a2, b/2), at: [0, 0, -b/2] },
            back: { shape: cuboid(a1, a2, b/2), at: [0, 0, b/2] },
            header: { shape: cuboid(a3, a2, b), at: [a1 + a3, 0, 0] },
        },
        lattice: [[2*a1 + 2*a3, 0, 0], [a1 + a3, 2*a2, 0], [0, 0, 2*b]],
        contacts: {
            collar: { from: front, to: back, cell: [0, 0, 0], n: [0, 0, 1], t: [1, 0, 0], half: [a1, a2] },
            wythe_s: { from: back, to: front, cell: [0, 0, 1], n: [0, 0, 1], t: [1, 0, 0], half: [a1, a2] },
            wythe_h: { from: header, to: header, cell: [0, 0, 1], n: [0, 0, 1], t: [1, 0, 0], half: [a3, a2] },
            head_fh: { from: front, to: header, cell: [0, 0, 0], at: [a1, 0, -b/2], n: [1, 0, 0], t: [0, 1, 0], half: [a2, b/2] },
            head_bh: { from: back, to: header, cell: [0, 0, 0], at: [a1, 0, b/2], n: [1, 0, 0], t: [0, 1, 0], half: [a2, b/2] },
            head_hf: { from: header, to: front, cell: [1, 0, 0], at: [a1 + 2*a3, 0, -b/2], n: [1, 0, 0], t: [0, 1, 0], half: [a2, b/2] },
            head_hb: { from: header, to: back, cell: [1, 0, 0], at: [a1 + 2*a3, 0, b/2], n: [1, 0, 0], t: [0, 1, 0], half: [a2, b/2] },
            bed_fh: { from: front, to: header, cell: [-1, 1, 0], at: [0, a2, -b/2], n: [0, 1, 0], t: [-1, 0, 0], half: [a3, b/2] },
            bed_bh: { from: back, to: header, cell: [-1, 1, 0], at: [0, a2, b/2], n: [0, 1, 0], t: [-1, 0, 0], half: [a3, b/2] },
            bed_ff_right: { from: front, to: front, cell: [0, 1, 0], n: [0, 1, 0], t: [-1, 0, 0], half: [(a1 - a3)/2, b/2] },
            bed_ff_left: { from: front, to: front, cell: [-1, 1, 0], n: [0, 1, 0], t: [-1, 0, 0], half: [(a1 - a3)/2, b/2] },
            bed_bb_right: { from: back, to: back, cell: [0, 1, 0], n: [0, 1, 0], t: [-1, 0, 0], half: [(a1 - a3)/2, b/2] },
            bed_bb_left: { from: back, to: back, cell: [-1, 1, 0], n: [0, 1, 0], t: [-1, 0, 0], half: [(a1 - a3)/2, b/2] },
            bed_hf: { from: header, to: front, cell: [0, 1, 0], at: [a1 + a3, a2, -b/2], n: [0, 1, 0], t: [-1, 0, 0], half: [a3, b/2] },
            bed_hb: { from: header, to: back, cell: [0, 1, 0], at: [a1 + a3, a2, b/2], n: [0, 1, 0], t: [-1, 0, 0], half: [a3, b/2] },
        },
    }
}

continuumnize::packing! {
    /// The multi-leaf cell with each layer shifted half a brick along x: a third lattice vector
    /// with an in-plane component, which the simulator refuses.
    ObliqueLeaves {
        name: "oblique-leaves",
        dim: 3,
        open: true,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        blocks: {
            back:  { shape: cuboid(a1, a2, b), at: [0, 0, -b] },
            front: { shape: cuboid(a1, a2, b), at: [0, 0, b] },
        },
        lattice: [[2*a1, 0, 0], [a1, 2*a2, 0], [a1, 0, 4*b]],
        contacts: {
            head_b:   { from: back, to: back, cell: [1, 0, 0],    n: [1, 0, 0], t: [0, 1, 0],  half: [a2, b] },
            head_f:   { from: front, to: front, cell: [1, 0, 0],  n: [1, 0, 0], t: [0, 1, 0],  half: [a2, b] },
            bed_rb:   { from: back, to: back, cell: [0, 1, 0],    n: [0, 1, 0], t: [-1, 0, 0], half: [a1/2, b] },
            bed_rf:   { from: front, to: front, cell: [0, 1, 0],  n: [0, 1, 0], t: [-1, 0, 0], half: [a1/2, b] },
            collar:   { from: back, to: front, cell: [0, 0, 0],   n: [0, 0, 1], t: [1, 0, 0],  half: [a1, a2] },
        },
    }
}

continuumnize::packing! {
    /// The two-brick multi-leaf cell with every next layer shifted by half a brick along the
    /// course (a3 = (a1, 0, 4b)): a front brick's top face meets two half bricks of the layer
    /// above. It repeats straight through the thickness every 2 layers.
    StaggeredLeaves {
        name: "staggered-leaves",
        dim: 3,
        open: true,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        blocks: {
            back:  { shape: cuboid(a1, a2, b), at: [0, 0, -b] },
            front: { shape: cuboid(a1, a2, b), at: [0, 0, b] },
        },
        lattice: [[2*a1, 0, 0], [a1, 2*a2, 0], [a1, 0, 4*b]],
        contacts: {
            head_b:   { from: back, to: back, cell: [1, 0, 0],    n: [1, 0, 0], t: [0, 1, 0],  half: [a2, b] },
            head_f:   { from: front, to: front, cell: [1, 0, 0],  n: [1, 0, 0], t: [0, 1, 0],  half: [a2, b] },
            bed_rb:   { from: back, to: back, cell: [0, 1, 0],    n: [0, 1, 0], t: [-1, 0, 0], half: [a1/2, b] },
            bed_rf:   { from: front, to: front, cell: [0, 1, 0],  n: [0, 1, 0], t: [-1, 0, 0], half: [a1/2, b] },
            collar:   { from: back, to: front, cell: [0, 0, 0],   n: [0, 0, 1], t: [1, 0, 0],  half: [a1, a2] },
            up_right: { from: front, to: back, cell: [0, 0, 1],   at: [a1/2, 0, 2*b],  n: [0, 0, 1], t: [1, 0, 0], half: [a1/2, a2] },
            up_left:  { from: front, to: back, cell: [-1, 0, 1],  at: [-a1/2, 0, 2*b], n: [0, 0, 1], t: [1, 0, 0], half: [a1/2, a2] },
        },
    }
}

/// The packing's cell, outlines and half thicknesses at its defaults.
fn cell_of(p: &CellPacking) -> (Cell, Vec<Vec<[f64; 2]>>, Vec<f64>) {
    let (params, m) = (p.default_params(), Material::PAPER);
    (
        p.cell(&params, &m).unwrap(),
        outlines(p, &params, &m),
        half_thicknesses(p, &params, &m),
    )
}

/// `multi-leaf-wall` as a cell of one brick with a third lattice vector (0, 0, 2b): the
/// one-block cell of its contacts (the collar joint from the brick to the same brick of the
/// next layer), its outline and half thickness.
fn one_brick_cell() -> (Cell, Vec<Vec<[f64; 2]>>, Vec<f64>) {
    let p = MultiLeafWall;
    let params = p.default_params();
    let [a1, a2, b] = ["a1", "a2", "b"].map(|n| params.get(n).unwrap());
    let mut cell = Cell::from_discrete(&p.discrete(&params, &Material::PAPER));
    cell.name = "one-brick-cell".into();
    cell.lattice = vec![
        Vector3::new(2.0 * a1, 0.0, 0.0),
        Vector3::new(a1, 2.0 * a2, 0.0),
        Vector3::new(0.0, 0.0, 2.0 * b),
    ];
    (
        cell,
        vec![vec![[-a1, -a2], [a1, -a2], [a1, a2], [-a1, a2]]],
        vec![b],
    )
}

fn one_block_wall(extent: Extent3) -> Lattice3 {
    let p = MultiLeafWall;
    let params = p.default_params();
    let d = p.discrete(&params, &Material::PAPER);
    Lattice3::new(&p, &params, &d, extent).unwrap()
}

fn layered(c: &(Cell, Vec<Vec<[f64; 2]>>, Vec<f64>), extent: Extent3) -> Lattice3 {
    Lattice3::from_cell(&c.0, &c.1, &c.2, extent).unwrap()
}

/// For every block of `a`, the block of `b` at the same centroid (to 1e-9 m); both lattices
/// must hold the same blocks.
fn same_blocks(a: &Lattice3, b: &Lattice3) -> Vec<usize> {
    let key = |l: &Lattice3, n: usize| [l.x[n], l.y[n], l.z[n]].map(|v| (v * 1e9).round() as i64);
    let at: HashMap<_, usize> = (0..b.len()).map(|n| (key(b, n), n)).collect();
    assert_eq!(a.len(), b.len(), "the two layouts hold the same blocks");
    (0..a.len()).map(|n| at[&key(a, n)]).collect()
}

/// The torus's ω² (dense stiffness from the force code) against the Bloch engine's 3D ISC at
/// its n1 × n2 × leaves allowed wave vectors: the largest |Δω²| over ω²_max.
pub(crate) fn torus_matches_isc(lat: &Lattice3, cell: &Cell, n1: usize, n2: usize) -> f64 {
    let n = DOFS * lat.len();
    let disp = BondDispersion::new(cell.clone()).unwrap();
    let (rec, b3) = lat.reciprocal();
    let nz = if b3.is_some() { lat.leaves } else { 1 };
    let mut xis = Vec::new();
    for m1 in 0..n1 {
        for m2 in 0..n2 {
            for m3 in 0..nz {
                let s = [
                    m1 as f64 / n1 as f64,
                    m2 as f64 / n2 as f64,
                    m3 as f64 / nz as f64,
                ];
                xis.push(Vector3::new(
                    s[0] * rec[0][0] + s[1] * rec[1][0],
                    s[0] * rec[0][1] + s[1] * rec[1][1],
                    s[2] * b3.unwrap_or(0.0),
                ));
            }
        }
    }
    let (err, lattice_top) =
        spectrum_against_isc(&dense_stiffness(lat), &lat.dof_masses(), 1e-13, &disp, &xis);
    // The stability limit's ω_max, over the 3D zone, bounds them all.
    let lim = Limits3::of_cell(lat, &disp).unwrap();
    assert!(
        lattice_top.sqrt() <= lim.omega_max * (1.0 + 1e-12),
        "{} above ω_max {}",
        lattice_top.sqrt(),
        lim.omega_max
    );
    eprintln!(
        "{} {n1}×{n2}×{}: {n} eigenvalues, max |Δω²| = {err:.2e} of ω²_max; ω_max {:.6e} rad/s",
        cell.name, lat.leaves, lim.omega_max
    );
    err
}

#[test]
fn a_layered_cell_is_laid_out_leaf_by_leaf_as_the_one_block_wall() {
    let b = Boundary3 {
        plane: Boundary {
            bottom: EdgeKind::Fixed,
            ..Boundary::default()
        },
        back: EdgeKind::Fixed,
        front: EdgeKind::Free,
    };
    let one = one_block_wall(wall(0.4, 0.3, b, 4));
    let brick = layered(&one_brick_cell(), wall(0.4, 0.3, b, 4));
    let two = layered(&cell_of(&MultiLeafCell::packing()), wall(0.4, 0.3, b, 2));
    assert!((brick.through, two.through) == (true, true));
    assert_eq!((brick.leaves, two.leaves), (4, 2));
    for lat in [&brick, &two] {
        let map = same_blocks(lat, &one);
        // Leaf l's blocks are one contiguous run, each row one leaf.
        for row in &lat.rows {
            let (lo, hi) = (
                row.leaf as usize * lat.per_leaf(),
                (row.leaf as usize + 1) * lat.per_leaf(),
            );
            assert!(row.start >= lo && row.start + row.len <= hi);
        }
        // Every block has the one-block wall's number of neighbours and ground ties.
        let count = |l: &Lattice3| {
            let mut c = vec![(0usize, 0usize); l.len()];
            for row in &l.rows {
                for seg in l.row_segments(row) {
                    for k in seg.lo as usize..seg.hi as usize {
                        match seg.target {
                            continuumnize::rbsm::lattice::Target::Block(_) => {
                                c[row.start + k].0 += 1
                            }
                            continuumnize::rbsm::lattice::Target::Ground => c[row.start + k].1 += 1,
                        }
                    }
                }
            }
            c
        };
        let (ca, cb) = (count(lat), count(&one));
        assert!((0..lat.len()).all(|n| ca[n] == cb[map[n]]));
    }
    // A third vector pointing back, (0, 0, −2b), lays out the same wall.
    let mut back = one_brick_cell();
    back.0.lattice[2] = -back.0.lattice[2];
    let flipped = layered(&back, wall(0.4, 0.3, b, 4));
    assert_eq!((&flipped.z, &flipped.segments), (&brick.z, &brick.segments));
    // The thickness: 4 leaves of 2b.
    let bz = MultiLeafWall.default_params().get("b").unwrap();
    let (lo, hi) = two
        .z
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), z| {
            (a.min(*z), c.max(*z))
        });
    assert!((hi - lo - 6.0 * bz).abs() <= 1e-12 * bz);
    assert!((two.pitch - 4.0 * bz).abs() <= 1e-15 && (two.half[2] - 2.0 * bz).abs() <= 1e-15);
}

#[test]
fn periodic_layered_cells_eigenfrequencies_are_3d_isc() {
    let torus = |n1, n2, leaves| Extent3::Periodic { n1, n2, leaves };
    let brick = one_brick_cell();
    let e1 = torus_matches_isc(&layered(&brick, torus(4, 3, 3)), &brick.0, 4, 3);
    let two = cell_of(&MultiLeafCell::packing());
    let e2 = torus_matches_isc(&layered(&two, torus(3, 3, 2)), &two.0, 3, 3);
    let stack = cell_of(&FlemishStack::packing());
    let e3 = torus_matches_isc(&layered(&stack, torus(3, 2, 3)), &stack.0, 3, 2);
    for e in [e1, e2, e3] {
        assert!(e <= 1e-10, "{e:e}");
    }
}

fn boundaries() -> Vec<Boundary3> {
    let base = Boundary {
        left: EdgeKind::Fixed,
        bottom: EdgeKind::Fixed,
        ..Boundary::default()
    };
    vec![
        Boundary3::default(),
        Boundary3 {
            plane: base,
            back: EdgeKind::Fixed,
            front: EdgeKind::Free,
        },
        Boundary3 {
            plane: Boundary::default(),
            back: EdgeKind::Free,
            front: EdgeKind::Fixed,
        },
    ]
}

#[test]
fn layered_forces_are_the_pair_blocks_the_csr_hessians_and_minus_the_gradient() {
    let cases = [
        (one_brick_cell(), 0.3, 0.2, 3),
        (cell_of(&MultiLeafCell::packing()), 0.3, 0.2, 2),
        (cell_of(&FlemishStack::packing()), 0.9, 0.45, 2),
    ];
    for (c, w, h, leaves) in &cases {
        for b in boundaries() {
            let lat = layered(c, wall(*w, *h, b, *leaves));
            let u = random_field(lat.len(), 3);
            let mut f = Dofs6::zeros(lat.len());
            forces(&lat, &u, &mut f);
            let (x, fi) = (u.interleaved(), f.interleaved());
            let mut ku = vec![0.0; x.len()];
            stiffness_csr(&lat).mul(&x, &mut ku);
            let kp = pair_block_stiffness(&lat, &c.0) * DMatrix::from_column_slice(x.len(), 1, &x);
            let scale = ku.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let (mut w_csr, mut w_pair) = (0.0f64, 0.0f64);
            for i in 0..x.len() {
                w_csr = w_csr.max((fi[i] + ku[i]).abs() / scale);
                w_pair = w_pair.max((fi[i] + kp[i]).abs() / scale);
            }
            eprintln!(
                "{} ×{leaves}, {b:?}: {} blocks, |F + K_csr u| = {w_csr:.1e}, |F + K_pair u| = {w_pair:.1e}",
                c.0.name,
                lat.len()
            );
            assert!(w_csr <= 1e-12 && w_pair <= 1e-12, "{w_csr:e} {w_pair:e}");
            let e = potential_energy(&lat, &u);
            let uf = -0.5 * x.iter().zip(&fi).map(|(a, b)| a * b).sum::<f64>();
            assert!((e - uf).abs() <= 1e-12 * e, "{e} {uf}");
            assert_minus_gradient(&lat, &u, &f);
        }
    }
}

/// A u3 and a u1 pulse and the same random initial field on the multi-leaf wall laid out as
/// one block per cell (2L leaves), as one brick per cell (2L layers) and as the two-brick cell
/// (L layers): the same blocks, contacts and faces, so the same motion, block by block, and
/// the same energy and momenta.
#[test]
fn the_multi_leaf_wall_as_a_cell_is_the_one_block_simulation() {
    let b = Boundary3 {
        plane: Boundary {
            bottom: EdgeKind::Fixed,
            ..Boundary::default()
        },
        back: EdgeKind::Fixed,
        front: EdgeKind::Free,
    };
    let (w, h) = (0.42, 0.3);
    let one = one_block_wall(wall(w, h, b, 4));
    let params = MultiLeafWall.default_params();
    let disp = continuumnize::Dispersion::new(&MultiLeafWall, &params, &Material::PAPER).unwrap();
    let dt = 0.5 * Limits3::of(&one, &disp).unwrap().dt_limit;
    let steps = 400;
    let front = |lat: &Lattice3, p: [f64; 2]| lat.nearest(p, lat.leaves - 1).unwrap();
    let sources = |lat: &Lattice3| {
        [
            (Component::U3, [0.5 * w, 0.5 * h]),
            (Component::U1, [0.3 * w, 0.7 * h]),
        ]
        .map(|(component, at)| Prescribed {
            blocks: vec![front(lat, at)],
            component,
            pulse: Pulse {
                amplitude: 1e-4,
                omega: 0.2 / dt,
            },
            hold: false,
        })
        .to_vec()
    };
    let run = |lat: &Lattice3, u0: Dofs6| {
        let mut sim = Simulation3::new(lat, StepCoef3::new(lat, dt), u0, sources(lat));
        let mut rows = Vec::new();
        for _ in 0..steps {
            let sums = sim.advance::<true>();
            rows.push(sim.energy_row(&sums));
            sim.finish_step();
        }
        (sim.u().clone(), sim.v.clone(), rows)
    };
    let u0 = random_field(one.len(), 9);
    let (u1, v1, e1) = run(&one, u0.clone());
    for cell in [one_brick_cell(), cell_of(&MultiLeafCell::packing())] {
        let leaves = if cell.0.blocks.len() == 1 { 4 } else { 2 };
        let lat = layered(&cell, wall(w, h, b, leaves));
        let map = same_blocks(&lat, &one);
        let mut u0c = Dofs6::zeros(lat.len());
        for c in 0..DOFS {
            for (n, &m) in map.iter().enumerate() {
                u0c.c[c][n] = u0.c[c][m];
            }
        }
        assert_eq!(
            sources(&lat)
                .iter()
                .map(|s| map[s.blocks[0]])
                .collect::<Vec<_>>(),
            sources(&one)
                .iter()
                .map(|s| s.blocks[0])
                .collect::<Vec<_>>(),
            "the sources are on the same blocks"
        );
        let (u2, v2, e2) = run(&lat, u0c);
        let (mut du, mut dv) = (0.0f64, 0.0f64);
        for c in 0..DOFS {
            let su = u1.c[c].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let sv = v1.c[c].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (n, &m) in map.iter().enumerate() {
                du = du.max((u2.c[c][n] - u1.c[c][m]).abs() / su);
                dv = dv.max((v2.c[c][n] - v1.c[c][m]).abs() / sv);
            }
        }
        let (mut de, mut dp) = (0.0f64, 0.0f64);
        let (escale, pscale) = e1.iter().fold((0.0f64, 0.0f64), |(a, p), r| {
            (
                a.max(r.total.abs()).max(r.work.abs()),
                p.max(r.px.abs().max(r.py.abs()).max(r.pz.abs())),
            )
        });
        let lscale = e1.iter().fold(0.0f64, |m, r| {
            m.max(r.lx.abs().max(r.ly.abs()).max(r.lz.abs()))
        });
        let mut dl = 0.0f64;
        for (r1, r2) in e1.iter().zip(&e2) {
            for (a, b2) in [
                (r1.total, r2.total),
                (r1.modified_total, r2.modified_total),
                (r1.work, r2.work),
                (r1.potential, r2.potential),
            ] {
                de = de.max((a - b2).abs() / escale);
            }
            for (a, b2) in [(r1.px, r2.px), (r1.py, r2.py), (r1.pz, r2.pz)] {
                dp = dp.max((a - b2).abs() / pscale);
            }
            for (a, b2) in [(r1.lx, r2.lx), (r1.ly, r2.ly), (r1.lz, r2.lz)] {
                dl = dl.max((a - b2).abs() / lscale);
            }
        }
        eprintln!(
            "{} ×{leaves} vs multi-leaf-wall ×4, {} blocks, {steps} steps: max |Δu| {du:.1e}, |Δv| {dv:.1e} (of each DOF's max), energy {de:.1e}, p {dp:.1e}, L {dl:.1e}",
            cell.0.name,
            lat.len()
        );
        assert!(du <= 1e-12 && dv <= 1e-12, "{du:e} {dv:e}");
        assert!(
            de <= 1e-12 && dp <= 1e-12 && dl <= 1e-12,
            "{de:e} {dp:e} {dl:e}"
        );
    }
    // The stability limit over the cell's 3D zone (folded through the thickness for the
    // two-brick cell) is the one-block wall's.
    let w_one = Limits3::of(&one, &disp).unwrap().omega_max;
    for cell in [one_brick_cell(), cell_of(&MultiLeafCell::packing())] {
        let lat = layered(&cell, wall(w, h, b, 2));
        let bond = BondDispersion::new(cell.0.clone()).unwrap();
        let w_cell = Limits3::of_cell(&lat, &bond).unwrap().omega_max;
        eprintln!(
            "{}: ω_max {w_cell:.9e} rad/s, one-block {w_one:.9e} rad/s",
            cell.0.name
        );
        assert!(
            (w_cell - w_one).abs() <= 1e-9 * w_one,
            "{w_cell} vs {w_one}"
        );
    }
}

/// The stacked flemish wall's limit by the fast search (half the grid mirrored, one solve per
/// point for ω² and the group speeds) is the reference search's (the whole grid, an
/// eigenvalue-only solve and the full solve per point).
#[test]
fn a_layered_cells_limit_is_its_reference_searchs() {
    let stack = cell_of(&FlemishStack::packing());
    let lat = layered(&stack, wall(0.9, 0.45, Boundary3::default(), 2));
    let disp = BondDispersion::new(stack.0.clone()).unwrap();
    let fast = Limits3::of_cell(&lat, &disp).unwrap();
    let reference = Limits3::of_cell_reference(&lat, &disp).unwrap();
    eprintln!("flemish-stack: {fast:?}, reference {reference:?}");
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    assert!(
        rel(fast.omega_max, reference.omega_max) <= 1e-12,
        "{fast:?} {reference:?}"
    );
    assert!(
        rel(fast.dt_limit, reference.dt_limit) <= 1e-12,
        "{fast:?} {reference:?}"
    );
    assert!(
        rel(fast.max_group_velocity, reference.max_group_velocity) <= 1e-12,
        "{fast:?} {reference:?}"
    );
}

#[test]
fn a_free_stacked_flemish_wall_keeps_its_momentum_and_modified_energy() {
    let stack = cell_of(&FlemishStack::packing());
    let lat = layered(&stack, wall(0.9, 0.45, Boundary3::default(), 2));
    let disp = BondDispersion::new(stack.0.clone()).unwrap();
    let dt = 0.5 * Limits3::of_cell(&lat, &disp).unwrap().dt_limit;
    let FreeDrift { dp, dl, de, .. } = free_wall_drift(&lat, dt, 400);
    let mass: f64 = lat.dof_masses().iter().step_by(DOFS).sum();
    eprintln!(
        "flemish-stack ×2, {} blocks: |Δp| = {dp:.2e} N·s, |ΔL| = {dl:.2e} kg·m²/s (of {mass:.2e} kg × 1 m/s), |ΔẼ|/Ẽ = {de:.2e}",
        lat.len()
    );
    assert!(dp <= 1e-12 * mass, "linear momentum drifts by {dp:e}");
    assert!(dl <= 1e-12 * mass, "angular momentum drifts by {dl:e}");
    assert!(de <= 1e-12, "modified energy drifts by {de:e}");
}

fn gravity_scene(name: &str, leaves: usize) -> String {
    format!(
        r#"
[packing]
name = "{name}"
[domain]
width = 0.3
height = 0.2
leaves = {leaves}
[boundary]
back = "fixed"
[body]
acceleration = [0, -9.81, -9.81]
[time]
duration = 2e-4
dt = 2e-7
[output]
energy_every = 10
[[output.probe]]
name = "top"
at = [0.15, 0.18]
"#
    )
}

fn cell_plan(text: &str, p: &CellPacking) -> Plan3 {
    let file = Path::new("t.toml");
    let scene = continuumnize::rbsm::scene::parse(text, file).unwrap();
    plan_cell(scene, file, p, None).unwrap_or_else(|e| panic!("{e}"))
}

/// Gravity in the plane and through the thickness on a wall held only by its back face: the
/// static state (K u = m g by the CSR stiffness) of the two-brick cell is the one-block wall's,
/// block by block, the run stays at rest, and the fundamental mode on the fixed face is the
/// one-block wall's.
#[test]
fn a_layered_wall_on_a_fixed_back_face_solves_its_static_state_and_mode() {
    use continuumnize::rbsm::three::modal::fundamental_mode;
    use continuumnize::rbsm::three::run::run;
    let cell = cell_plan(
        &gravity_scene("multi-leaf-cell", 2),
        &MultiLeafCell::packing(),
    );
    let file = Path::new("t.toml");
    let scene =
        continuumnize::rbsm::scene::parse(&gravity_scene("multi-leaf-wall", 4), file).unwrap();
    let one = plan(scene, file, &MultiLeafWall, None).unwrap();
    assert_eq!((cell.lattice.leaves, one.lattice.leaves), (2, 4));
    let map = same_blocks(&cell.lattice, &one.lattice);
    assert_eq!(
        map[cell.probes[0].block], one.probes[0].block,
        "the probe is on the same front block"
    );
    let (rc, ro) = (
        run(&cell, 0.0, &mut ()).unwrap(),
        run(&one, 0.0, &mut ()).unwrap(),
    );
    let st = rc.summary.static_solve.as_ref().expect("a static solve");
    assert!(st.relative_residual <= 1e-11, "{}", st.relative_residual);
    let lat = &cell.lattice;
    let x = rc.final_u.interleaved();
    let mut ku = vec![0.0; x.len()];
    stiffness_csr(lat).mul(&x, &mut ku);
    let m = lat.dof_masses();
    let top = m.iter().fold(0.0f64, |a, v| a.max(*v)) * 9.81;
    let worst = ku.iter().enumerate().fold(0.0f64, |w, (i, v)| {
        let want = if matches!(i % 6, 1 | 2) {
            -m[i] * 9.81
        } else {
            0.0
        };
        w.max((v - want).abs())
    });
    let scale = (0..DOFS)
        .flat_map(|c| ro.final_u.c[c].iter())
        .fold(0.0f64, |a, v| a.max(v.abs()));
    let dev = (0..DOFS).fold(0.0f64, |a, c| {
        (0..lat.len()).fold(a, |a, n| {
            a.max((rc.final_u.c[c][n] - ro.final_u.c[c][map[n]]).abs())
        })
    }) / scale;
    let p = &rc.probes[0];
    let (first, last) = (p.u[0], *p.u.last().unwrap());
    let moved = (0..6).fold(0.0f64, |a, c| a.max((first[c] - last[c]).abs())) / scale;
    let (mc, mo) = (
        fundamental_mode(&cell).unwrap(),
        fundamental_mode(&one).unwrap(),
    );
    let dw = (mc.omega - mo.omega).abs() / mo.omega;
    eprintln!(
        "multi-leaf-cell ×2 on a fixed back face: {} CG iterations, residual {:.1e}, K u − m g {:.1e} of the heaviest weight, static u vs multi-leaf-wall ×4 {dev:.1e} of {scale:.2e} m, moved {moved:.1e}; f1 {:.6} Hz vs {:.6} Hz ({dw:.1e})",
        st.iterations,
        st.relative_residual,
        worst / top,
        mc.frequency_hz,
        mo.frequency_hz
    );
    assert!(worst <= 1e-8 * top, "K u − m g = {worst:e} N of {top:e}");
    assert!(scale > 1e-12 && dev <= 1e-8, "{dev:e} of {scale:e}");
    assert!(moved <= 1e-9, "the static state moves by {moved:e}");
    assert!(dw <= 1e-9, "{} vs {}", mc.omega, mo.omega);
    // The dampers' cut-offs: the cell's rotation branches at ξ = 0 are the one-block ones.
    for i in 0..3 {
        let (c, o) = (cell.omega_rotation[i], one.omega_rotation[i]);
        assert!((c - o).abs() <= 1e-10 * o, "axis {i}: {c} vs {o}");
    }
}

/// The stacked flemish wall as a scene: two wythes on a fixed base and a fixed back face, an
/// out-of-plane hit on the front face; the modified energy is the sources' work.
#[test]
fn a_stacked_flemish_wall_runs_as_a_scene() {
    use continuumnize::rbsm::three::run::run;
    let text = r#"
[packing]
name = "flemish-stack"
[domain]
width = 1.35
height = 0.9
leaves = 2
[boundary]
bottom = "fixed"
back = "fixed"
[time]
duration = 6e-4
dt = 2e-6
[[source]]
at = [0.675, 0.45]
component = "u3"
amplitude = 1e-4
omega = 2e4
[output]
energy_every = 5
[[output.probe]]
name = "p"
at = [0.9, 0.6]
"#;
    let plan = cell_plan(text, &FlemishStack::packing());
    let lat = &plan.lattice;
    assert_eq!((lat.kinds.len(), lat.leaves), (3, 2));
    assert!(plan.dt < plan.limits.dt_limit);
    // The source and the probe are on the front face: the largest z.
    let z_max = lat.z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(lat.z[plan.sources[0].blocks[0]], z_max);
    assert_eq!(lat.z[plan.probes[0].block], z_max);
    let r = run(&plan, 0.0, &mut ()).unwrap();
    let scale = r.energy.iter().map(|e| e.work.abs()).fold(0.0, f64::max);
    let worst = r.energy.iter().fold(0.0f64, |m, e| {
        m.max((e.modified_total - e.work).abs() / scale)
    });
    eprintln!(
        "flemish-stack ×2: {} blocks, ω_max {:.6e} rad/s, |Ẽ − W| {worst:.1e} of W = {scale:.3e} J",
        lat.len(),
        plan.limits.omega_max
    );
    assert!(scale > 0.0 && worst <= 1e-10, "{worst:e}");
    assert!(r.probes[0].u.iter().any(|u| u[2].abs() > 1e-9));
    // Too many leaves for memory are refused before anything is built, at `domain`.
    let file = Path::new("t.toml");
    let huge = text.replace("leaves = 2", "leaves = 100000000");
    let scene = continuumnize::rbsm::scene::parse(&huge, file).unwrap();
    let e = plan_cell(scene, file, &FlemishStack::packing(), None)
        .err()
        .expect("refused");
    assert!(e.problems.iter().any(|p| p.field == "domain"), "{e}");
}

/// A third lattice vector with an in-plane component and no contact across it joins nothing:
/// the check lays the cell out one leaf thick (refusing several leaves at their field); the
/// lattice itself takes only a straight third vector, and a two-vector cell still refuses
/// several leaves and fixed faces.
#[test]
fn a_third_vector_out_of_the_thickness_is_refused_with_its_field() {
    let text = gravity_scene("oblique-leaves", 2);
    let file = Path::new("t.toml");
    let scene = continuumnize::rbsm::scene::parse(&text, file).unwrap();
    let e = match plan_cell(scene, file, &ObliqueLeaves::packing(), None) {
        Ok(_) => panic!("planned"),
        Err(e) => e,
    };
    assert!(
        e.problems.iter().any(|p| p.field == "domain.leaves"),
        "no domain.leaves problem: {e}"
    );
    // The lattice refuses an oblique vector, and the two-vector cell's leaves and faces.
    let (mut cell, o, hz) = cell_of(&ObliqueLeaves::packing());
    let torus = Extent3::Periodic {
        n1: 2,
        n2: 2,
        leaves: 2,
    };
    assert!(matches!(
        Lattice3::from_cell(&cell, &o, &hz, torus),
        Err(LatticeError::CellOblique { .. })
    ));
    cell.lattice.truncate(2);
    assert_eq!(
        Lattice3::from_cell(&cell, &o, &hz, torus).unwrap_err(),
        LatticeError::CellLeaves { leaves: 2 }
    );
    let fixed = Boundary3 {
        back: EdgeKind::Fixed,
        ..Boundary3::default()
    };
    assert_eq!(
        Lattice3::from_cell(&cell, &o, &hz, wall(0.3, 0.2, fixed, 1)).unwrap_err(),
        LatticeError::CellFaces
    );
    // A third vector with no contact across it joins nothing: one leaf, as two vectors.
    let (mut cell, o, hz) = cell_of(&MultiLeafCell::packing());
    cell.contacts.retain(|c| c.name != "collar_up");
    assert_eq!(
        Lattice3::from_cell(&cell, &o, &hz, torus).unwrap_err(),
        LatticeError::CellLeaves { leaves: 2 }
    );
    let one = Lattice3::from_cell(&cell, &o, &hz, wall(0.3, 0.2, Boundary3::default(), 1)).unwrap();
    assert!(!one.through && one.leaves == 1);
}

/// The stacked flemish wall's TOML twin (`tests/data/flemish-stack.toml`, interpreted), named
/// by a scene as a file beside it, is the compiled `FlemishStack`: the same blocks, and the
/// same forces for a random field.
#[test]
fn the_stacked_flemish_toml_twin_is_the_compiled_packing() {
    use continuumnize::packings;
    use continuumnize::rbsm::check::{self, AnyPlan};
    let text = r#"
[packing]
name = "flemish-stack.toml"
[domain]
width = 0.9
height = 0.45
leaves = 3
[boundary]
back = "fixed"
[time]
duration = 1e-5
dt = 1e-6
"#;
    let file = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/scene.toml"
    ));
    let toml = match check::from_str_any(text, file, &packings::resolve_for_scene, None) {
        Ok(AnyPlan::Three(p)) => p.lattice,
        Ok(AnyPlan::Two(_)) => panic!("a 3D packing ran the 2D check"),
        Err(e) => panic!("{e}"),
    };
    let fixed = Boundary3 {
        back: EdgeKind::Fixed,
        ..Boundary3::default()
    };
    let compiled = layered(
        &cell_of(&FlemishStack::packing()),
        wall(0.9, 0.45, fixed, 3),
    );
    let map = same_blocks(&toml, &compiled);
    assert!(map.iter().enumerate().all(|(n, &m)| n == m), "same order");
    let u = random_field(toml.len(), 5);
    let (mut a, mut b) = (Dofs6::zeros(toml.len()), Dofs6::zeros(toml.len()));
    forces(&toml, &u, &mut a);
    forces(&compiled, &u, &mut b);
    let (a, b) = (a.interleaved(), b.interleaved());
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let dev = a
        .iter()
        .zip(&b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale;
    eprintln!(
        "flemish-stack.toml vs compiled, {} blocks: |ΔF| {dev:.1e}",
        toml.len()
    );
    assert!(dev <= 1e-13, "{dev:e}");
}

/// A cell shifted by half a brick from one layer to the next (a3 = (a1, 0, 4b)) is laid out
/// as the same packing over 2 layers, whose third vector (0, 0, 8b) goes straight through:
/// `domain.leaves` counts the declared layers (a multiple of 2, else refused at its field); the
/// supercell's ISC holds every band of the declared cell at the same ξ (folding), and the
/// periodic torus's eigenfrequencies are that ISC.
#[test]
fn a_cell_shifted_from_layer_to_layer_runs_as_its_straight_supercell() {
    use continuumnize::rbsm::three::cell_lattice::straight_through;
    let (cell, o, hz) = cell_of(&StaggeredLeaves::packing());
    let (sup, k) = straight_through(&cell).unwrap().expect("re-declared");
    assert_eq!(k, 2);
    assert_eq!(sup.blocks.len(), 4);
    assert_eq!(sup.contacts.len(), 2 * cell.contacts.len());
    let a3 = sup.lattice[2];
    assert!(a3.x == 0.0 && a3.y == 0.0 && (a3.z - 2.0 * cell.lattice[2].z).abs() < 1e-15);
    // Folding: every band of the declared cell at ξ is a band of the supercell at ξ.
    let (one, two) = (
        BondDispersion::new(cell.clone()).unwrap(),
        BondDispersion::new(sup.clone()).unwrap(),
    );
    let mut worst = 0.0f64;
    for xi in [
        Vector3::new(3.0, 0.0, 0.0),
        Vector3::new(10.0, -7.0, 4.0),
        Vector3::new(-2.0, 30.0, 25.0),
    ] {
        let w1 = one.solve_at(Model::Isc, xi).unwrap();
        let w2 = two.solve_at(Model::Isc, xi).unwrap();
        let top = w2.branches.iter().map(|b| b.omega2).fold(0.0, f64::max);
        for b in &w1.branches {
            let near = w2
                .branches
                .iter()
                .map(|c| (c.omega2 - b.omega2).abs())
                .fold(f64::INFINITY, f64::min);
            worst = worst.max(near / top);
        }
    }
    eprintln!("declared bands in the supercell's: {worst:.1e} of ω²_max");
    assert!(worst <= 1e-12, "{worst:e}");
    // The torus of supercells.
    let o2: Vec<_> = o.iter().chain(&o).cloned().collect();
    let hz2: Vec<f64> = hz.iter().chain(&hz).copied().collect();
    let torus = Extent3::Periodic {
        n1: 3,
        n2: 2,
        leaves: 2,
    };
    let lat = Lattice3::from_cell(&sup, &o2, &hz2, torus).unwrap();
    let err = torus_matches_isc(&lat, &sup, 3, 2);
    eprintln!("staggered torus 3 × 2 × 2 supercells: max |Δω²|/ω²_max = {err:.1e}");
    assert!(err <= 1e-10, "{err:e}");
    // A scene counts the declared layers: 4 leaves are 2 supercells; 3 are refused.
    let plan = cell_plan(
        &gravity_scene("staggered-leaves", 4),
        &StaggeredLeaves::packing(),
    );
    assert_eq!(plan.lattice.leaves, 2);
    let z: std::collections::BTreeSet<i64> = plan
        .lattice
        .z
        .iter()
        .map(|v| (v * 1e9).round() as i64)
        .collect();
    assert_eq!(z.len(), 8, "4 layers of two bricks each: {z:?}");
    let r = continuumnize::rbsm::three::run::run(&plan, 0.0, &mut ()).unwrap();
    let st = r.summary.static_solve.as_ref().expect("a static solve");
    assert!(st.relative_residual <= 1e-11, "{}", st.relative_residual);
    let file = Path::new("t.toml");
    let scene =
        continuumnize::rbsm::scene::parse(&gravity_scene("staggered-leaves", 3), file).unwrap();
    let e = plan_cell(scene, file, &StaggeredLeaves::packing(), None)
        .err()
        .expect("refused");
    assert!(
        e.problems
            .iter()
            .any(|p| p.field == "domain.leaves" && p.message.contains("multiple of 2")),
        "{e}"
    );
    // A shift no multiple of which (up to 8 layers) is a plane lattice vector is refused.
    let mut odd = cell.clone();
    odd.lattice[2].x *= 0.37;
    assert!(matches!(
        straight_through(&odd),
        Err(LatticeError::CellOblique { .. })
    ));
}
