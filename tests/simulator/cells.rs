//! Lattices of several blocks per cell (DERIVATION.md §8): the running bond declared as a
//! 2-block supercell simulates the same wall as the one-block running bond; a periodic
//! several-block lattice's eigenfrequencies are ISC of the general Bloch engine; forces are
//! minus the gradient of the contact energy, a free wall keeps its momentum, and a Flemish-bond
//! wall conserves its energy without dampers.

use continuumnize::bond::{BondDispersion, Cell};
use continuumnize::nalgebra::{DMatrix, SymmetricEigen, Vector3};
use continuumnize::packings;
use continuumnize::rbsm::fields::Dofs;
use continuumnize::rbsm::kernel::{forces, potential_energy};
use continuumnize::rbsm::lattice::{Boundary, EdgeKind, Extent, Lattice};
use continuumnize::rbsm::packing::outlines;
use continuumnize::rbsm::reference::{dense_stiffness, stiffness_csr};
use continuumnize::rbsm::run::{RunOptions, run_plan};
use continuumnize::rbsm::{EnergyRow, Plan, check};
use continuumnize::{AnyPacking, CellPacking, Material, Model};
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn cell_packing(name: &str) -> CellPacking {
    match packings::resolve_any(name, &data("")).unwrap() {
        AnyPacking::Cell(c) => c,
        AnyPacking::Block(_) => panic!("{name} is a one-block packing"),
    }
}

fn cell_lattice(name: &str, extent: Extent) -> (Lattice, Cell) {
    let p = cell_packing(name);
    let params = p.default_params();
    let cell = p.cell(&params, &Material::PAPER).unwrap();
    let lat = Lattice::from_cell(&cell, &outlines(&p, &params, &Material::PAPER), extent).unwrap();
    (lat, cell)
}

fn plan(text: &str) -> Plan {
    check::from_str(
        text,
        &data("scene.toml"),
        &packings::resolve_for_scene,
        None,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

/// A deterministic pseudo-random field (seeded), translations ~1e-3 m, rotations ~1e-2 rad.
fn random_field(n: usize, seed: u64) -> Dofs {
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut next = || rng.f64() - 0.5;
    let mut u = Dofs::zeros(n);
    for k in 0..n {
        u.u1[k] = 1e-3 * next();
        u.u2[k] = 1e-3 * next();
        u.th[k] = 1e-2 * next();
    }
    u
}

fn wall(packing: &str) -> String {
    format!(
        r#"
[packing]
name = "{packing}"
[domain]
width = 1.2
height = 0.9
[boundary]
bottom = "fixed"
left = "fixed"
[time]
duration = 4.0e-4
dt = 1.0e-6
[[source]]
at = [0.6, 0.45]
component = "u2"
amplitude = 0.002
omega = 6.0e4
[output]
energy_every = 10
[[output.probe]]
name = "source"
at = [0.6, 0.45]
[[output.probe]]
name = "above"
at = [0.6, 0.75]
[[output.probe]]
name = "right"
at = [1.0, 0.45]
[[output.probe]]
name = "corner"
at = [0.05, 0.05]
[[output.probe]]
name = "tooth"
at = [1.17, 0.2]
"#
    )
}

#[test]
fn the_running_bond_as_a_2_block_supercell_simulates_the_same_wall() {
    same_walls(0.0);
}

/// With rotational dampers (C̄33 = 2ζ I33 ω_spin, the supercell's ω_spin its in-phase rotation)
/// the supercell is still the same wall.
#[test]
fn the_damped_supercell_is_the_damped_running_bond() {
    same_walls(0.2);
}

fn same_walls(zeta: f64) {
    let opts = || RunOptions {
        zeta,
        ..RunOptions::default()
    };
    let one = plan(&wall("running-bond"));
    let two = plan(&wall("running-bond-2.toml"));
    let (a, b) = (&one.lattice, &two.lattice);
    assert_eq!(b.kinds.len(), 2);
    // Both keep every brick wholly inside the domain, at the same places, in the same order
    // (rows (j, kind) of the supercell are the one-block rows 2j + kind): the toothed sides,
    // fixed left and base included, are the same, so every probe can be compared.
    assert_eq!(a.len(), b.len());
    assert_eq!(a.rows.len(), b.rows.len());
    let pos = (0..a.len())
        .map(|n| (a.x[n] - b.x[n]).abs().max((a.y[n] - b.y[n]).abs()))
        .fold(0.0, f64::max);
    assert!(pos <= 1e-15, "positions differ by {pos:e} m");
    let (ra, rb) = (
        run_plan(&one, opts()).unwrap(),
        run_plan(&two, opts()).unwrap(),
    );
    let ds = (one.omega_spin - two.omega_spin).abs() / one.omega_spin;
    assert!(
        ds <= 1e-13,
        "ω_spin {} vs {}",
        one.omega_spin,
        two.omega_spin
    );
    for (pa, pb) in ra.probes.iter().zip(&rb.probes) {
        let dx = (pa.at[0] - pb.at[0]).abs().max((pa.at[1] - pb.at[1]).abs());
        assert!(dx <= 1e-15, "{}: {:?} vs {:?}", pa.name, pa.at, pb.at);
        assert_eq!(pa.t.len(), pb.t.len());
        // Displacements and velocities, translations against their largest magnitude (both
        // components together: at the source u1 is round-off), rotations against theirs or
        // the translations' divided by the half brick a1, whichever is larger (the rounding of
        // a torque is relative to the forces times the lever arm; at the source of a vertical
        // pulse the rotation is a small by-product, ω·a1 ≈ 1/2000 of v).
        let a1 = a.half[0];
        for (what, xa, xb) in [("u", &pa.u, &pb.u), ("v", &pa.v, &pb.v)] {
            let trans = xa
                .iter()
                .flat_map(|v| [v[0].abs(), v[1].abs()])
                .fold(0.0f64, f64::max);
            for c in [0, 1, 2] {
                let scale = if c == 2 {
                    xa.iter().fold(trans / a1, |m, v| m.max(v[2].abs()))
                } else {
                    trans
                };
                let diff = xa
                    .iter()
                    .zip(xb)
                    .map(|(p, q)| (p[c] - q[c]).abs())
                    .fold(0.0f64, f64::max);
                println!(
                    "probe {} {what}[{c}]: max |Δ| = {diff:.2e} of {scale:.2e} ({:.1e})",
                    pa.name,
                    diff / scale
                );
                assert!(scale > 0.0, "{}: nothing arrived", pa.name);
                assert!(
                    diff <= 1e-12 * scale,
                    "{} {what}[{c}]: {diff:e} of {scale:e}",
                    pa.name
                );
            }
        }
    }
    let (ea, eb) = (ra.energy.last().unwrap(), rb.energy.last().unwrap());
    let de = (ea.total - eb.total).abs() / ea.total;
    println!(
        "energy at the end: {:.6e} J vs {:.6e} J ({de:.1e})",
        ea.total, eb.total
    );
    assert!(de <= 1e-12, "{de:e}");
    // And the same limits: the supercell's ISC is the one-block ISC folded.
    let dl = (one.limits.omega_max - two.limits.omega_max).abs() / one.limits.omega_max;
    assert!(
        dl <= 1e-9,
        "ω_max {} vs {}",
        one.limits.omega_max,
        two.limits.omega_max
    );
}

/// The sorted eigenvalues ω² of M^{-1/2} K M^{-1/2} (`k` the dense stiffness of a periodic
/// lattice, symmetric to `symmetric` of its largest entry; `masses` per DOF) against the
/// general Bloch engine's ISC ω² at the lattice's allowed wave vectors `xis` (rad/m): the
/// largest |Δω²| over ω²_max, and the lattice's largest ω² (rad²/s²).
pub(crate) fn spectrum_against_isc(
    k: &DMatrix<f64>,
    masses: &[f64],
    symmetric: f64,
    disp: &BondDispersion,
    xis: &[Vector3<f64>],
) -> (f64, f64) {
    let minv: Vec<f64> = masses.iter().map(|m| 1.0 / m).collect();
    let n = masses.len();
    let a = DMatrix::from_fn(n, n, |i, j| k[(i, j)] * (minv[i] * minv[j]).sqrt());
    assert!(
        (&a - a.transpose()).amax() <= symmetric * a.amax(),
        "K is symmetric"
    );
    let mut lattice_w2: Vec<f64> = SymmetricEigen::new(a).eigenvalues.iter().copied().collect();
    lattice_w2.sort_by(f64::total_cmp);
    let mut isc: Vec<f64> = xis
        .iter()
        .flat_map(|&xi| {
            let p = disp.solve_at(Model::Isc, xi).unwrap();
            p.branches.into_iter().map(|b| b.omega2)
        })
        .collect();
    isc.sort_by(f64::total_cmp);
    assert_eq!(isc.len(), lattice_w2.len());
    let top = isc.last().copied().unwrap();
    let err = lattice_w2
        .iter()
        .zip(&isc)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / top;
    (err, lattice_w2.last().copied().unwrap())
}

/// Eigenvalues of M^{-1/2} K M^{-1/2} of a periodic cell lattice against the general Bloch
/// engine's ISC at the allowed wave vectors.
fn periodic_cell_spectrum_matches_isc(name: &str, n1: usize, n2: usize) {
    let (lat, cell) = cell_lattice(name, Extent::Periodic { n1, n2 });
    assert_eq!(lat.len(), n1 * n2 * cell.blocks.len());
    let disp = BondDispersion::new(cell).unwrap();
    let rec = lat.reciprocal();
    let mut xis = Vec::new();
    for m1 in 0..n1 {
        for m2 in 0..n2 {
            let (s1, s2) = (m1 as f64 / n1 as f64, m2 as f64 / n2 as f64);
            xis.push(Vector3::new(
                s1 * rec[0][0] + s2 * rec[1][0],
                s1 * rec[0][1] + s2 * rec[1][1],
                0.0,
            ));
        }
    }
    let n = 3 * lat.len();
    let (err, _) = spectrum_against_isc(
        &dense_stiffness(&lat),
        &lat.dof_masses(),
        1e-14,
        &disp,
        &xis,
    );
    println!("{name}: {n} eigenvalues, max |Δω²| = {err:.2e} of ω²_max");
    assert!(err <= 1e-10, "{name}: {err:e}");
}

#[test]
fn periodic_flemish_bond_eigenfrequencies_are_isc() {
    periodic_cell_spectrum_matches_isc("flemish-bond", 5, 4);
}

#[test]
fn periodic_hexagonal_eigenfrequencies_are_isc() {
    periodic_cell_spectrum_matches_isc("hexagonal", 5, 4);
}

#[test]
fn periodic_running_bond_supercell_eigenfrequencies_are_isc() {
    periodic_cell_spectrum_matches_isc("running-bond-2.toml", 4, 3);
}

fn rect(w: f64, h: f64, boundary: Boundary) -> Extent {
    Extent::Rect {
        width: w,
        height: h,
        anchor: [0.5 * w, 0.5 * h],
        boundary,
    }
}

#[test]
fn cell_forces_are_minus_the_gradient_of_the_contact_energy() {
    for name in ["flemish-bond", "hexagonal", "english-bond"] {
        for boundary in [
            Boundary::default(),
            Boundary {
                left: EdgeKind::Fixed,
                bottom: EdgeKind::Fixed,
                ..Boundary::default()
            },
        ] {
            let (lat, _) = cell_lattice(name, rect(1.6, 1.1, boundary));
            let u = random_field(lat.len(), 7);
            let mut f = Dofs::zeros(lat.len());
            forces(&lat, &u, &mut f);
            // Against an independent assembly of the contact Hessians.
            let k = stiffness_csr(&lat);
            let x = u.interleaved();
            let mut ku = vec![0.0; x.len()];
            k.mul(&x, &mut ku);
            let fi = f.interleaved();
            let scale = ku.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let csr = (0..x.len())
                .map(|i| (fi[i] + ku[i]).abs())
                .fold(0.0, f64::max);
            assert!(
                csr <= 1e-12 * scale,
                "{name} {boundary:?}: {csr:e} of {scale:e}"
            );
            // F·δ = −(U(u + δ) − U(u − δ)) / 2 (a central difference, exact for a quadratic).
            let d = random_field(lat.len(), 11);
            let (mut up, mut um) = (u.clone(), u.clone());
            for n in 0..lat.len() {
                for c in 0..3 {
                    up.set(n, c, u.get(n, c) + 1e-3 * d.get(n, c));
                    um.set(n, c, u.get(n, c) - 1e-3 * d.get(n, c));
                }
            }
            let fd: f64 = (0..lat.len())
                .map(|n| {
                    (0..3)
                        .map(|c| f.get(n, c) * 1e-3 * d.get(n, c))
                        .sum::<f64>()
                })
                .sum();
            let (eu, ep, em) = (
                potential_energy(&lat, &u),
                potential_energy(&lat, &up),
                potential_energy(&lat, &um),
            );
            let de = -(ep - em) / 2.0;
            let rel = (fd - de).abs() / eu;
            println!(
                "{name} {:?}: {} blocks, |F·δ + ΔU/2| = {rel:.1e} of U, CSR {:.1e}",
                boundary.left,
                lat.len(),
                csr / scale
            );
            assert!(rel <= 1e-10, "{name}: {fd} vs {de}");
            // U counted contact by contact is −½ u·F.
            let uf: f64 = -0.5 * x.iter().zip(&fi).map(|(a, b)| a * b).sum::<f64>();
            assert!((eu - uf).abs() <= 1e-12 * eu, "{eu} vs {uf}");
        }
    }
}

#[test]
fn a_free_cell_wall_has_no_net_force_or_torque() {
    for name in ["flemish-bond", "hexagonal", "herringbone", "basket-weave"] {
        let (lat, _) = cell_lattice(name, rect(1.5, 1.0, Boundary::default()));
        let u = random_field(lat.len(), 3);
        let mut f = Dofs::zeros(lat.len());
        forces(&lat, &u, &mut f);
        let scale: f64 = f.u1.iter().chain(&f.u2).map(|v| v.abs()).sum();
        let (fx, fy): (f64, f64) = (f.u1.iter().sum(), f.u2.iter().sum());
        let tz: f64 = (0..lat.len())
            .map(|n| lat.x[n] * f.u2[n] - lat.y[n] * f.u1[n] + f.th[n])
            .sum();
        println!(
            "{name}: {} blocks, Σf = ({:.1e}, {:.1e}), Στ = {:.1e} of Σ|f|",
            lat.len(),
            fx / scale,
            fy / scale,
            tz / scale
        );
        assert!(
            fx.abs() < 1e-13 * scale && fy.abs() < 1e-13 * scale,
            "{name}: {fx} {fy}"
        );
        assert!(tz.abs() < 1e-12 * scale, "{name}: {tz}");
    }
}

fn spread(rows: &[EnergyRow], f: impl Fn(&EnergyRow) -> f64) -> f64 {
    let v: Vec<f64> = rows.iter().map(&f).collect();
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - v.iter().copied().fold(f64::INFINITY, f64::min)
}

/// A Flemish wall with rotational dampers on both kinds of block (C̄33 = 2ζ I33 ω_spin, each
/// kind with its own I33): the energy balance Ẽ + dissipated − work closes to round-off at every
/// row, and the energy falls once the source has stopped.
#[test]
fn a_damped_flemish_wall_closes_its_energy_balance() {
    let omega = 3.0e4;
    let t_end = 4.0 * std::f64::consts::PI / omega;
    let text = format!(
        r#"
[packing]
name = "flemish-bond"
[domain]
width = 4.0
height = 3.0
[time]
duration = {duration}
dt = 2.0e-6
[[source]]
at = [2.0, 1.5]
component = "theta3"
amplitude = 0.01
omega = {omega}
[damping]
zeta = 0.2
[output]
energy_every = 5
"#,
        duration = 3.0 * t_end
    );
    let p = plan(&text);
    assert_eq!(p.lattice.kinds.len(), 2);
    let r = run_plan(
        &p,
        RunOptions {
            zeta: 0.2,
            ..RunOptions::default()
        },
    )
    .unwrap();
    let e_max = r
        .energy
        .iter()
        .map(|r| r.modified_total)
        .fold(0.0, f64::max);
    for row in &r.energy {
        let bal = row.modified_total + row.dissipated - row.work;
        assert!(
            bal.abs() <= 1e-11 * e_max,
            "balance {bal:e} at t = {}",
            row.t
        );
    }
    let rows: Vec<EnergyRow> = r
        .energy
        .iter()
        .copied()
        .filter(|e| e.t >= t_end + p.dt)
        .collect();
    let (first, last) = (rows.first().unwrap(), rows.last().unwrap());
    assert!(last.dissipated > first.dissipated);
    assert!(
        last.modified_total < 0.95 * first.modified_total,
        "{} → {}",
        first.modified_total,
        last.modified_total
    );
}

#[test]
fn a_free_flemish_wall_conserves_energy_and_momentum_without_dampers() {
    let omega = 3.0e4;
    let t_end = 4.0 * std::f64::consts::PI / omega;
    let text = format!(
        r#"
[packing]
name = "flemish-bond"
[domain]
width = 4.0
height = 3.0
[time]
duration = {duration}
dt = 2.0e-6
[[source]]
at = [2.0, 1.5]
component = "u2"
amplitude = 0.002
omega = {omega}
[output]
energy_every = 5
"#,
        duration = 2.0 * t_end
    );
    let p = plan(&text);
    let r = run_plan(&p, RunOptions::default()).unwrap();
    let rows: Vec<EnergyRow> = r
        .energy
        .iter()
        .copied()
        .filter(|e| e.t >= t_end + p.dt)
        .collect();
    assert!(rows.len() > 10);
    let e = rows[0].total;
    let drift = spread(&rows, |r| r.total) / e;
    let drift_mod = spread(&rows, |r| r.modified_total) / e;
    let w_err = (rows[0].work - rows[0].modified_total).abs() / e;
    let m_total: f64 = lat_mass(&p);
    let scale = (2.0 * m_total * e).sqrt();
    let (sx, sy) = (
        spread(&rows, |r| r.px) / scale,
        spread(&rows, |r| r.py) / scale,
    );
    let sl = spread(&rows, |r| r.lz) / (scale * p.lattice.size()[0]);
    println!(
        "flemish wall, {} blocks: E = {e:.4e} J, spread of T + U {drift:.1e}, modified {drift_mod:.1e}, |W − Ẽ|/E {w_err:.1e}; momentum spread px {sx:.1e}, py {sy:.1e}, lz {sl:.1e}",
        p.lattice.len()
    );
    // T + U fluctuates by O((ωΔt)²) around the modified energy, which is the conserved one.
    assert!(drift < 1e-3, "T + U varies by {drift:e}");
    assert!(
        drift_mod < 1e-12,
        "the modified energy varies by {drift_mod:e}"
    );
    assert!(w_err < 1e-10, "work {w_err:e}");
    assert!(
        sx < 1e-12 && sy < 1e-12 && sl < 1e-12,
        "{sx:e} {sy:e} {sl:e}"
    );
}

fn lat_mass(p: &Plan) -> f64 {
    p.lattice.dof_masses().iter().step_by(3).sum()
}

#[test]
fn bad_several_block_input_is_named() {
    let flemish = |extra: &str| {
        format!(
            r#"
[packing]
name = "flemish-bond"
[domain]
width = 2.0
height = 1.5
[time]
duration = 1.0e-4
dt = 1.0e-6
[[source]]
at = [1.0, 0.75]
component = "u2"
amplitude = 0.002
omega = 3.0e4
{extra}
"#
        )
    };
    let err = |text: &str, zetas: Option<Vec<f64>>| match check::from_str(
        text,
        Path::new("s.toml"),
        &packings::resolve_for_scene,
        zetas,
    ) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    };
    // A 3D packing stays refused, naming the packing.
    let e = err(
        &flemish("").replace("flemish-bond", "multi-leaf-wall"),
        None,
    );
    assert!(
        e.contains("packing.name") && e.contains("2D in-plane"),
        "{e}"
    );
    let e = err(
        &flemish("").replace("[domain]", "[packing.params]\na1 = -1\n[domain]"),
        None,
    );
    assert!(e.contains("packing.params"), "{e}");
    let e = err(
        &flemish("").replace("[packing.params]", "").replace(
            "name = \"flemish-bond\"",
            "name = \"flemish-bond\"\n[packing.params]\nnope = 1",
        ),
        None,
    );
    assert!(e.contains("packing.params.nope"), "{e}");
    let e = err(
        &flemish("")
            .replace("width = 2.0", "width = 0.1")
            .replace("at = [1.0, 0.75]", "at = [0.05, 0.75]"),
        None,
    );
    assert!(e.contains("domain") && e.contains("fits"), "{e}");
}

#[test]
fn a_loaded_flemish_wall_starts_from_its_static_state() {
    // Loads on a several-block wall: the edge's blocks are taken by height (the top course's
    // stretchers and headers), the static state is solved through the same force code.
    let text = r#"
[packing]
name = "flemish-bond"
[domain]
width = 2.0
height = 1.5
[boundary]
bottom = "fixed"
[time]
duration = 1.0e-4
dt = 2.0e-6
[[load]]
edge = "top"
force = [0.0, -1.0e4]
mode = "released"
[output]
energy_every = 5
"#;
    let p = plan(text);
    let top = &p.loads[0].blocks;
    let kinds: std::collections::BTreeSet<u16> = top
        .iter()
        .map(|&b| p.lattice.row_of_block(b).kind)
        .collect();
    assert_eq!(kinds.len(), 2, "stretchers and headers on top");
    let y_top = top.iter().map(|&b| p.lattice.y[b]).fold(f64::NAN, f64::max);
    let y_max = p.lattice.y.iter().copied().fold(f64::NAN, f64::max);
    assert_eq!(y_top, y_max);
    let r = run_plan(&p, RunOptions::default()).unwrap();
    let s = r.summary.static_solve.expect("a static solve");
    println!(
        "static solve: {} iterations, residual {:.1e}",
        s.iterations, s.relative_residual
    );
    assert!(s.relative_residual < 1e-8, "{}", s.relative_residual);
    assert!(r.energy.iter().all(|e| e.total.is_finite()));
}

#[test]
fn a_one_block_packing_as_a_cell_gives_the_one_block_forces() {
    // Cell::from_discrete: one kind, faces midway, the lever-arm law with p = r; against the
    // one-block lattice with the packing's own K̂, K̄.
    use continuumnize::Packing;
    use continuumnize::packings::{RunningBond, StackBond};
    for p in [&RunningBond as &dyn Packing, &StackBond] {
        let params = p.default_params();
        let d = p.discrete(&params, &Material::PAPER);
        let cell = Cell::from_discrete(&d);
        let value = |n: &str| params.get(n).unwrap_or(f64::NAN);
        let h = [
            p.description().block[0].eval(&value),
            p.description().block[1].eval(&value),
        ];
        let outline = vec![vec![
            [-h[0], -h[1]],
            [h[0], -h[1]],
            [h[0], h[1]],
            [-h[0], h[1]],
        ]];
        let boundary = Boundary {
            left: EdgeKind::Fixed,
            bottom: EdgeKind::Fixed,
            ..Boundary::default()
        };
        let one = Lattice::new(p, &params, &d, rect(0.9, 0.5, boundary)).unwrap();
        let general = Lattice::from_cell(&cell, &outline, rect(0.9, 0.5, boundary)).unwrap();
        assert_eq!(one.len(), general.len());
        assert_eq!(
            (one.x.clone(), one.y.clone()),
            (general.x.clone(), general.y.clone())
        );
        let u = random_field(one.len(), 5);
        let (mut fa, mut fb) = (Dofs::zeros(one.len()), Dofs::zeros(one.len()));
        forces(&one, &u, &mut fa);
        forces(&general, &u, &mut fb);
        let (a, b) = (fa.interleaved(), fb.interleaved());
        let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let diff = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        println!(
            "{}: one-block law vs lever-arm law, max |ΔF| = {:.1e} of max |F|",
            p.description().name,
            diff / scale
        );
        assert!(diff <= 1e-13 * scale, "{diff:e} of {scale:e}");
    }
}
