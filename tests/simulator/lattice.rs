//! The simulator's lattice and forces: block layout of the paper's wall, forces derived from the
//! contact energy (against an independent CSR assembly of the contact Hessians), and the
//! eigenfrequencies of a periodic lattice equal to ISC from the dispersion engine.

use continuumnize::nalgebra::{DMatrix, SymmetricEigen};
use continuumnize::packings::{RunningBond, StackBond};
use continuumnize::rbsm::fields::Dofs;
use continuumnize::rbsm::kernel::{forces, potential_energy};
use continuumnize::rbsm::lattice::{Boundary, EdgeKind, Extent, Lattice, Target};
use continuumnize::rbsm::limits::Limits;
use continuumnize::rbsm::reference::{dense_stiffness, stiffness_csr};
use continuumnize::{Direction, Dispersion, Material, Model, Packing};

fn lattice(p: &dyn Packing, extent: Extent) -> Lattice {
    let params = p.default_params();
    let d = p.discrete(&params, &Material::PAPER);
    Lattice::new(p, &params, &d, extent).unwrap()
}

fn rect(w: f64, h: f64, boundary: Boundary) -> Extent {
    Extent::Rect {
        width: w,
        height: h,
        anchor: [0.5 * w, 0.5 * h],
        boundary,
    }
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

#[test]
fn the_paper_wall_has_146_thousand_bricks_in_433_offset_rows() {
    let lat = lattice(&RunningBond, rect(20.3, 13.0, Boundary::default()));
    assert_eq!(lat.rows.len(), 433);
    assert!(
        (145_500..=146_500).contains(&lat.len()),
        "{} blocks",
        lat.len()
    );
    // Rows alternate 337 and 338 bricks, offset by half a brick (a1 = 30 mm).
    let lens: Vec<usize> = lat.rows.iter().map(|r| r.len).collect();
    assert!(lens.iter().all(|&l| l == 337 || l == 338), "{lens:?}");
    let (r0, r1) = (&lat.rows[0], &lat.rows[1]);
    let dx = (lat.x[r1.start] - lat.x[r0.start]).rem_euclid(0.06);
    assert!((dx - 0.03).abs() < 1e-12, "row offset {dx}");
    // Every block lies in the domain and is the block found at its own centroid (no overlap).
    for n in 0..lat.len() {
        assert!(lat.x[n] - 0.03 >= -1e-9 && lat.x[n] + 0.03 <= 20.3 + 1e-9);
        assert!(lat.y[n] - 0.015 >= -1e-9 && lat.y[n] + 0.015 <= 13.0 + 1e-9);
        assert_eq!(lat.block_at([lat.x[n], lat.y[n]]), Some(n));
    }
}

#[test]
fn every_contact_is_seen_from_both_sides() {
    let lat = lattice(
        &RunningBond,
        rect(
            1.0,
            0.7,
            Boundary {
                left: EdgeKind::Fixed,
                bottom: EdgeKind::Fixed,
                ..Boundary::default()
            },
        ),
    );
    let mut pairs = std::collections::BTreeSet::new();
    for row in &lat.rows {
        for seg in lat.row_segments(row) {
            let c = &lat.contacts[seg.contact as usize];
            if let Target::Block(d) = seg.target {
                for k in seg.lo..seg.hi {
                    let a = row.start + k as usize;
                    let b = (a as isize + d) as usize;
                    // The neighbour sits at 2s·r.
                    assert!(
                        (lat.x[b] - lat.x[a] - c.step[0]).abs() < 1e-12
                            && (lat.y[b] - lat.y[a] - c.step[1]).abs() < 1e-12
                    );
                    pairs.insert((c.contact, c.sign, a, b));
                }
            }
        }
    }
    for &(ci, s, a, b) in &pairs {
        assert!(
            pairs.contains(&(ci, -s, b, a)),
            "contact {ci} {a}→{b} has no reverse"
        );
    }
}

#[test]
fn forces_are_minus_the_gradient_of_the_contact_energy() {
    for boundary in [
        Boundary::default(),
        Boundary {
            left: EdgeKind::Fixed,
            bottom: EdgeKind::Fixed,
            ..Boundary::default()
        },
        Boundary {
            left: EdgeKind::Fixed,
            right: EdgeKind::Fixed,
            bottom: EdgeKind::Fixed,
            top: EdgeKind::Fixed,
        },
    ] {
        for p in [&RunningBond as &dyn Packing, &StackBond] {
            let lat = lattice(p, rect(0.9, 0.5, boundary));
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
            for i in 0..x.len() {
                assert!(
                    (fi[i] + ku[i]).abs() <= 1e-12 * scale,
                    "{boundary:?} dof {i}: {} vs {}",
                    fi[i],
                    -ku[i]
                );
            }
            // U counted contact by contact equals ½ uᵀKu and −½ u·F.
            let e = potential_energy(&lat, &u);
            let quad: f64 = 0.5 * x.iter().zip(&ku).map(|(a, b)| a * b).sum::<f64>();
            let uf: f64 = -0.5 * x.iter().zip(&fi).map(|(a, b)| a * b).sum::<f64>();
            assert!(
                (e - quad).abs() <= 1e-12 * e && (e - uf).abs() <= 1e-12 * e,
                "{e} {quad} {uf}"
            );
            // F·δ = −(U(u + δ) − U(u − δ)) / 2 exactly for a quadratic energy.
            let d = random_field(lat.len(), 11);
            let (mut up, mut um) = (u.clone(), u.clone());
            for n in 0..lat.len() {
                for c in 0..3 {
                    up.set(n, c, u.get(n, c) + d.get(n, c));
                    um.set(n, c, u.get(n, c) - d.get(n, c));
                }
            }
            let fd: f64 = (0..lat.len())
                .map(|n| (0..3).map(|c| f.get(n, c) * d.get(n, c)).sum::<f64>())
                .sum();
            let de = -(potential_energy(&lat, &up) - potential_energy(&lat, &um)) / 2.0;
            assert!(
                (fd - de).abs()
                    <= 1e-10 * (potential_energy(&lat, &up) + potential_energy(&lat, &um)),
                "{fd} vs {de}"
            );
        }
    }
}

#[test]
fn a_free_lattice_has_no_net_force_or_torque() {
    let lat = lattice(&RunningBond, rect(1.2, 0.8, Boundary::default()));
    let u = random_field(lat.len(), 3);
    let mut f = Dofs::zeros(lat.len());
    forces(&lat, &u, &mut f);
    let scale: f64 = f.u1.iter().chain(&f.u2).map(|v| v.abs()).sum();
    let (fx, fy): (f64, f64) = (f.u1.iter().sum(), f.u2.iter().sum());
    let tz: f64 = (0..lat.len())
        .map(|n| lat.x[n] * f.u2[n] - lat.y[n] * f.u1[n] + f.th[n])
        .sum();
    assert!(
        fx.abs() < 1e-13 * scale && fy.abs() < 1e-13 * scale,
        "{fx} {fy}"
    );
    assert!(tz.abs() < 1e-12 * scale, "{tz}");
}

/// Eigenvalues of M^{-1/2} K M^{-1/2} of the periodic lattice against ISC at the allowed ξ.
fn periodic_spectrum_matches_isc(p: &dyn Packing, n1: usize, n2: usize) {
    let lat = lattice(p, Extent::Periodic { n1, n2 });
    let k = dense_stiffness(&lat);
    let n = lat.len();
    let minv: Vec<f64> = lat.dof_masses().iter().map(|m| 1.0 / m).collect();
    let a = DMatrix::from_fn(3 * n, 3 * n, |i, j| k[(i, j)] * (minv[i] * minv[j]).sqrt());
    assert!(
        (&a - a.transpose()).amax() <= 1e-14 * a.amax(),
        "K is symmetric"
    );
    let mut lattice_w2: Vec<f64> = SymmetricEigen::new(a).eigenvalues.iter().copied().collect();
    lattice_w2.sort_by(f64::total_cmp);
    let params = p.default_params();
    let disp = Dispersion::new(p, &params, &Material::PAPER).unwrap();
    let rec = lat.reciprocal();
    let mut isc = Vec::new();
    for m1 in 0..n1 {
        for m2 in 0..n2 {
            let (s1, s2) = (m1 as f64 / n1 as f64, m2 as f64 / n2 as f64);
            let xi = [
                s1 * rec[0][0] + s2 * rec[1][0],
                s1 * rec[0][1] + s2 * rec[1][1],
            ];
            isc.extend(
                disp.omega2(
                    Model::Isc,
                    Direction::of_vector(xi[0], xi[1]),
                    xi[0].hypot(xi[1]),
                )
                .unwrap(),
            );
        }
    }
    isc.sort_by(f64::total_cmp);
    let top = isc.last().copied().unwrap();
    for (a, b) in lattice_w2.iter().zip(&isc) {
        assert!(
            (a - b).abs() <= 1e-10 * top,
            "{}: lattice ω² = {a}, ISC ω² = {b}",
            p.description().name
        );
    }
    // And the stability limit's ω_max bounds them all.
    let lim = Limits::of(&lat, &disp).unwrap();
    assert!(lattice_w2.last().unwrap().sqrt() <= lim.omega_max * (1.0 + 1e-12));
}

#[test]
fn periodic_running_bond_eigenfrequencies_are_isc() {
    periodic_spectrum_matches_isc(&RunningBond, 6, 5);
}

#[test]
fn periodic_stack_bond_eigenfrequencies_are_isc() {
    periodic_spectrum_matches_isc(&StackBond, 5, 4);
}

#[test]
fn the_stability_limit_is_the_isc_maximum() {
    let p = RunningBond;
    let params = p.default_params();
    let lat = lattice(&p, rect(1.0, 1.0, Boundary::default()));
    let disp = Dispersion::new(&p, &params, &Material::PAPER).unwrap();
    let lim = Limits::of(&lat, &disp).unwrap();
    // No sample of the zone exceeds it.
    let rec = lat.reciprocal();
    let mut best = 0.0f64;
    for a in 0..200 {
        for b in 0..200 {
            let (s1, s2) = (a as f64 / 200.0, b as f64 / 200.0);
            let xi = [
                s1 * rec[0][0] + s2 * rec[1][0],
                s1 * rec[0][1] + s2 * rec[1][1],
            ];
            let w = disp
                .omega2(
                    Model::Isc,
                    Direction::of_vector(xi[0], xi[1]),
                    xi[0].hypot(xi[1]),
                )
                .unwrap();
            best = best.max(w.iter().copied().fold(0.0, f64::max));
        }
    }
    assert!(
        best.sqrt() <= lim.omega_max * (1.0 + 1e-9) && best.sqrt() >= lim.omega_max * (1.0 - 1e-3),
        "{} vs {}",
        best.sqrt(),
        lim.omega_max
    );
    assert!((lim.dt_limit - 2.0 / lim.omega_max).abs() < 1e-20);
    // The fastest wave is at least the long-wave p velocity along x, 4.49 km/s.
    assert!(
        lim.max_group_velocity >= 4494.0,
        "{}",
        lim.max_group_velocity
    );
}

#[test]
fn the_kernel_steps_like_the_csr_reference() {
    use continuumnize::rbsm::Simulation;
    use continuumnize::rbsm::active::ActiveRegion;
    use continuumnize::rbsm::effects::Fx;
    use continuumnize::rbsm::kernel::StepCoef;
    use continuumnize::rbsm::reference::CsrState;
    type Plain = Fx<false, false, false, false, false>;
    let b = Boundary {
        bottom: EdgeKind::Fixed,
        right: EdgeKind::Fixed,
        ..Boundary::default()
    };
    let lat = lattice(&RunningBond, rect(1.5, 1.0, b));
    let dt = 1e-6;
    let u0 = random_field(lat.len(), 5);
    let mut sim = Simulation::new(
        &lat,
        StepCoef::new(&lat, dt, 0.0),
        u0.clone(),
        None,
        Vec::new(),
        ActiveRegion::full(&lat),
    );
    let k = stiffness_csr(&lat);
    let mut csr = CsrState::new(&lat, dt);
    csr.u = u0.interleaved();
    csr.v = sim.v.interleaved();
    for _ in 0..200 {
        sim.advance::<Plain, false>();
        sim.finish_step::<Plain>();
        csr.step(&k);
    }
    let a = sim.u().interleaved();
    let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = a
        .iter()
        .zip(&csr.u)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(diff <= 1e-12 * scale, "{diff:e} of {scale:e}");
}
