//! The 3D simulator (six DOFs per block): forces against an independent CSR assembly of the
//! contact Hessians and against the energy, the periodic lattice's eigenfrequencies against
//! 3D ISC, momentum and modified energy on a free wall, and the in-plane motion of a single
//! leaf against the 2D simulator.

use continuumnize::any_dispersion::AnyDispersion;
use continuumnize::bond::BondDispersion;
use continuumnize::nalgebra::{DMatrix, SymmetricEigen, Vector3};
use continuumnize::packings::{MultiLeafWall, RunningBond, RunningBondWall};
use continuumnize::rbsm::lattice::{Boundary, EdgeKind, Extent, Lattice};
use continuumnize::rbsm::source::{Component, Prescribed, Pulse};
use continuumnize::rbsm::three::fields::DOFS;
use continuumnize::rbsm::three::fronts::{
    flexural_omega, flexural_omega_cell, flexural_velocities,
};
use continuumnize::rbsm::three::kernel::{StepCoef3, forces, potential_energy};
use continuumnize::rbsm::three::limits::all_omega2;
use continuumnize::rbsm::three::reference::{csr_state, dense_stiffness, stiffness_csr};
use continuumnize::rbsm::three::{Boundary3, Dofs6, Extent3, Lattice3, Limits3, Simulation3};
use continuumnize::{Dispersion, Material, Packing};

fn lattice3(p: &dyn Packing, extent: Extent3) -> Lattice3 {
    let params = p.default_params();
    let d = p.discrete(&params, &Material::PAPER);
    Lattice3::new(p, &params, &d, extent).unwrap()
}

pub(crate) fn wall(w: f64, h: f64, boundary: Boundary3, leaves: usize) -> Extent3 {
    Extent3::Rect {
        width: w,
        height: h,
        anchor: [0.5 * w, 0.5 * h],
        boundary,
        leaves,
    }
}

/// A deterministic pseudo-random field, translations ~1e-3 m, rotations ~1e-2 rad.
pub(crate) fn random_field(n: usize, seed: u64) -> Dofs6 {
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut u = Dofs6::zeros(n);
    for c in 0..DOFS {
        let scale = if c < 3 { 1e-3 } else { 1e-2 };
        for k in 0..n {
            u.c[c][k] = scale * (rng.f64() - 0.5);
        }
    }
    u
}

/// F·δ = −(U(u + δ) − U(u − δ))/2, exactly for a quadratic energy, for a random δ: the forces
/// `f` at `u` are −∇U.
pub(crate) fn assert_minus_gradient(lat: &Lattice3, u: &Dofs6, f: &Dofs6) {
    let d = random_field(lat.len(), 11);
    let (mut up, mut um) = (u.clone(), u.clone());
    for c in 0..DOFS {
        for n in 0..lat.len() {
            up.c[c][n] += d.c[c][n];
            um.c[c][n] -= d.c[c][n];
        }
    }
    let fd: f64 = (0..DOFS)
        .map(|c| (0..lat.len()).map(|n| f.c[c][n] * d.c[c][n]).sum::<f64>())
        .sum();
    let (ep, em) = (potential_energy(lat, &up), potential_energy(lat, &um));
    let de = -(ep - em) / 2.0;
    assert!((fd - de).abs() <= 1e-10 * (ep + em), "{fd} vs {de}");
}

/// What a free wall keeps over `steps` steps of `dt` (s), started from a random state with a
/// random velocity (seeds 21 and 22, so that it carries linear and angular momentum).
pub(crate) struct FreeDrift {
    /// Largest |Δp| of any component, N·s.
    pub dp: f64,
    /// Largest |ΔL| of any component, kg·m²/s.
    pub dl: f64,
    /// Largest |ΔẼ|/Ẽ of the modified energy.
    pub de: f64,
    /// |p| of the first row (summed components), N·s.
    pub p0: f64,
    /// |T + U − Ẽ|/(T + U) one step after the last.
    pub fluctuation: f64,
}

/// [`FreeDrift`] of the lattice `lat` stepped at `dt` (s) for `steps` steps.
pub(crate) fn free_wall_drift(lat: &Lattice3, dt: f64, steps: usize) -> FreeDrift {
    let mut sim = Simulation3::new(
        lat,
        StepCoef3::new(lat, dt),
        random_field(lat.len(), 21),
        Vec::new(),
    );
    let v0 = random_field(lat.len(), 22);
    for c in 0..DOFS {
        for k in 0..lat.len() {
            sim.v.c[c][k] += 1e3 * v0.c[c][k];
        }
    }
    let sums = sim.advance::<true>();
    let first = sim.energy_row(&sums);
    sim.finish_step();
    let max_diff =
        |a: [f64; 3], b: [f64; 3]| (0..3).fold(0.0f64, |m, i| m.max((a[i] - b[i]).abs()));
    let (mut dp, mut dl, mut de) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..steps {
        let sums = sim.advance::<true>();
        let r = sim.energy_row(&sums);
        sim.finish_step();
        dp = dp.max(max_diff([r.px, r.py, r.pz], [first.px, first.py, first.pz]));
        dl = dl.max(max_diff([r.lx, r.ly, r.lz], [first.lx, first.ly, first.lz]));
        de = de.max(((r.modified_total - first.modified_total) / first.modified_total).abs());
    }
    let sums = sim.advance::<true>();
    let r = sim.energy_row(&sums);
    FreeDrift {
        dp,
        dl,
        de,
        p0: first.px.abs() + first.py.abs() + first.pz.abs(),
        fluctuation: ((r.total - r.modified_total) / r.total).abs(),
    }
}

fn boundaries() -> Vec<Boundary3> {
    let fixed_base = Boundary {
        left: EdgeKind::Fixed,
        bottom: EdgeKind::Fixed,
        ..Boundary::default()
    };
    vec![
        Boundary3::default(),
        Boundary3 {
            plane: fixed_base,
            ..Boundary3::default()
        },
        Boundary3 {
            plane: fixed_base,
            back: EdgeKind::Fixed,
            front: EdgeKind::Free,
        },
    ]
}

#[test]
fn forces_are_the_csr_hessians_and_minus_the_gradient_of_the_energy() {
    let cases: [(&dyn Packing, usize); 3] = [
        (&RunningBondWall, 1),
        (&MultiLeafWall, 1),
        (&MultiLeafWall, 3),
    ];
    for (p, leaves) in cases {
        for boundary in boundaries() {
            if !p.description().name.starts_with("multi") && boundary.back == EdgeKind::Fixed {
                continue;
            }
            let lat = lattice3(p, wall(0.5, 0.3, boundary, leaves));
            let u = random_field(lat.len(), 7);
            let mut f = Dofs6::zeros(lat.len());
            forces(&lat, &u, &mut f);
            let k = stiffness_csr(&lat);
            let x = u.interleaved();
            let mut ku = vec![0.0; x.len()];
            k.mul(&x, &mut ku);
            let fi = f.interleaved();
            let scale = ku.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let worst = fi
                .iter()
                .zip(&ku)
                .fold(0.0f64, |m, (a, b)| m.max((a + b).abs()));
            assert!(
                worst <= 1e-12 * scale,
                "{leaves} leaves, {boundary:?}: |F + Ku| = {worst:e} of {scale:e}"
            );
            // K is symmetric.
            for r in 0..k.n {
                for q in k.row_ptr[r]..k.row_ptr[r + 1] {
                    let c = k.cols[q] as usize;
                    assert!((k.vals[q] - k.get(c, r)).abs() <= 1e-12 * scale / 1e-3);
                }
            }
            // U counted contact by contact equals ½ uᵀKu and −½ u·F.
            let e = potential_energy(&lat, &u);
            let quad = 0.5 * x.iter().zip(&ku).map(|(a, b)| a * b).sum::<f64>();
            let uf = -0.5 * x.iter().zip(&fi).map(|(a, b)| a * b).sum::<f64>();
            assert!(
                (e - quad).abs() <= 1e-12 * e && (e - uf).abs() <= 1e-12 * e,
                "{e} {quad} {uf}"
            );
            // F·δ = −(U(u + δ) − U(u − δ))/2 exactly for a quadratic energy.
            assert_minus_gradient(&lat, &u, &f);
        }
    }
}

#[test]
fn a_free_wall_has_no_net_force_or_torque() {
    for (p, leaves) in [(&RunningBondWall as &dyn Packing, 1), (&MultiLeafWall, 2)] {
        let lat = lattice3(p, wall(0.6, 0.4, Boundary3::default(), leaves));
        let u = random_field(lat.len(), 3);
        let mut f = Dofs6::zeros(lat.len());
        forces(&lat, &u, &mut f);
        let scale: f64 = f.c[..3].iter().flatten().map(|v| v.abs()).sum();
        let n = lat.len();
        let net: [f64; 3] = std::array::from_fn(|c| f.c[c].iter().sum());
        let (x, y, z) = (&lat.x, &lat.y, &lat.z);
        let torque = [
            (0..n)
                .map(|k| y[k] * f.c[2][k] - z[k] * f.c[1][k] + f.c[3][k])
                .sum::<f64>(),
            (0..n)
                .map(|k| z[k] * f.c[0][k] - x[k] * f.c[2][k] + f.c[4][k])
                .sum::<f64>(),
            (0..n)
                .map(|k| x[k] * f.c[1][k] - y[k] * f.c[0][k] + f.c[5][k])
                .sum::<f64>(),
        ];
        for v in net {
            assert!(v.abs() < 1e-13 * scale, "net force {net:?}");
        }
        for v in torque {
            assert!(v.abs() < 1e-12 * scale, "net torque {torque:?}");
        }
    }
}

/// Eigenvalues of M^{-1/2} K M^{-1/2} of the periodic lattice against 3D ISC at the allowed ξ;
/// returns the largest deviation relative to the top of the band.
fn periodic_spectrum_matches_isc(p: &dyn Packing, n1: usize, n2: usize, leaves: usize) -> f64 {
    let lat = lattice3(p, Extent3::Periodic { n1, n2, leaves });
    let k = dense_stiffness(&lat);
    let n = DOFS * lat.len();
    let minv: Vec<f64> = lat.dof_masses().iter().map(|m| 1.0 / m).collect();
    let a = DMatrix::from_fn(n, n, |i, j| k[(i, j)] * (minv[i] * minv[j]).sqrt());
    assert!(
        (&a - a.transpose()).amax() <= 1e-14 * a.amax(),
        "K is symmetric"
    );
    let mut lattice_w2: Vec<f64> = SymmetricEigen::new(a).eigenvalues.iter().copied().collect();
    lattice_w2.sort_by(f64::total_cmp);
    let params = p.default_params();
    let disp = Dispersion::new(p, &params, &Material::PAPER).unwrap();
    let (rec, b3) = lat.reciprocal();
    let nz = if b3.is_some() { leaves } else { 1 };
    let mut isc = Vec::new();
    for m1 in 0..n1 {
        for m2 in 0..n2 {
            for m3 in 0..nz {
                let (s1, s2, s3) = (
                    m1 as f64 / n1 as f64,
                    m2 as f64 / n2 as f64,
                    m3 as f64 / nz as f64,
                );
                let xi = Vector3::new(
                    s1 * rec[0][0] + s2 * rec[1][0],
                    s1 * rec[0][1] + s2 * rec[1][1],
                    s3 * b3.unwrap_or(0.0),
                );
                isc.extend(all_omega2(&disp, xi).unwrap());
            }
        }
    }
    isc.sort_by(f64::total_cmp);
    assert_eq!(isc.len(), lattice_w2.len());
    let top = isc.last().copied().unwrap();
    let worst = lattice_w2
        .iter()
        .zip(&isc)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs() / top));
    assert!(
        worst <= 1e-10,
        "{}: largest |Δω²|/ω²_max = {worst:e}",
        p.description().name
    );
    // The frequencies themselves, away from the rigid modes (ω² ≥ 1e-6 ω²_max).
    let wdev = lattice_w2
        .iter()
        .zip(&isc)
        .filter(|(_, b)| **b >= 1e-6 * top)
        .fold(0.0f64, |m, (a, b)| {
            m.max((a.sqrt() - b.sqrt()).abs() / b.sqrt())
        });
    assert!(wdev <= 1e-10, "largest relative |Δω| = {wdev:e}");
    // And the stability limit's ω_max bounds them all.
    let lim = Limits3::of(&lat, &disp).unwrap();
    assert!(lattice_w2.last().unwrap().sqrt() <= lim.omega_max * (1.0 + 1e-12));
    eprintln!(
        "{} {n1}×{n2}×{leaves}: max |Δω²|/ω²_max = {worst:.2e}, max |Δω|/ω = {wdev:.2e}, ω_max = {:.6e} rad/s",
        p.description().name,
        lim.omega_max
    );
    worst
}

#[test]
fn periodic_single_leaf_eigenfrequencies_are_3d_isc() {
    periodic_spectrum_matches_isc(&RunningBondWall, 5, 4, 1);
}

#[test]
fn periodic_multi_leaf_eigenfrequencies_are_3d_isc() {
    periodic_spectrum_matches_isc(&MultiLeafWall, 4, 3, 3);
}

#[test]
fn the_3d_stability_limit_is_the_isc_maximum_over_the_zone() {
    let p = MultiLeafWall;
    let params = p.default_params();
    let lat = lattice3(&p, wall(0.5, 0.5, Boundary3::default(), 2));
    let disp = Dispersion::new(&p, &params, &Material::PAPER).unwrap();
    let lim = Limits3::of(&lat, &disp).unwrap();
    let (rec, b3) = lat.reciprocal();
    let mut best = 0.0f64;
    let n = 40;
    for a in 0..n {
        for b in 0..n {
            for c in 0..n / 4 {
                let s = [a, b, 4 * c].map(|v| v as f64 / n as f64);
                let xi = Vector3::new(
                    s[0] * rec[0][0] + s[1] * rec[1][0],
                    s[0] * rec[0][1] + s[1] * rec[1][1],
                    s[2] * b3.unwrap(),
                );
                let w = all_omega2(&disp, xi).unwrap();
                best = best.max(w.iter().copied().fold(0.0, f64::max));
            }
        }
    }
    assert!(
        best.sqrt() <= lim.omega_max * (1.0 + 1e-9) && best.sqrt() >= lim.omega_max * (1.0 - 1e-3),
        "{} vs {}",
        best.sqrt(),
        lim.omega_max
    );
}

#[test]
fn the_3d_kernel_steps_like_the_csr_reference() {
    let b = Boundary3 {
        plane: Boundary {
            bottom: EdgeKind::Fixed,
            right: EdgeKind::Fixed,
            ..Boundary::default()
        },
        front: EdgeKind::Fixed,
        back: EdgeKind::Free,
    };
    let lat = lattice3(&MultiLeafWall, wall(0.6, 0.4, b, 2));
    let dt = 1e-6;
    let u0 = random_field(lat.len(), 5);
    let mut sim = Simulation3::new(&lat, StepCoef3::new(&lat, dt), u0.clone(), Vec::new());
    let k = stiffness_csr(&lat);
    let mut csr = csr_state(&lat, dt);
    csr.u = u0.interleaved();
    csr.v = sim.v.interleaved();
    for _ in 0..200 {
        sim.advance::<false>();
        sim.finish_step();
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

#[test]
fn a_free_wall_keeps_its_momentum_and_modified_energy() {
    for (p, leaves) in [(&RunningBondWall as &dyn Packing, 1), (&MultiLeafWall, 2)] {
        let lat = lattice3(p, wall(0.6, 0.4, Boundary3::default(), leaves));
        let params = p.default_params();
        let disp = Dispersion::new(p, &params, &Material::PAPER).unwrap();
        let dt = 0.5 * Limits3::of(&lat, &disp).unwrap().dt_limit;
        let FreeDrift {
            dp,
            dl,
            de,
            fluctuation,
            ..
        } = free_wall_drift(&lat, dt, 400);
        let pscale = lat.mass * 1.0 * lat.len() as f64;
        let lscale = pscale * 0.6;
        eprintln!(
            "{} leaves: |Δp| = {dp:.2e} N·s (of {pscale:.2e}), |ΔL| = {dl:.2e} kg·m²/s, |ΔẼ|/Ẽ = {de:.2e}",
            leaves
        );
        assert!(dp <= 1e-12 * pscale, "linear momentum drifts by {dp:e}");
        assert!(dl <= 1e-12 * lscale, "angular momentum drifts by {dl:e}");
        assert!(de <= 1e-12, "modified energy drifts by {de:e}");
        // The total T + U only fluctuates by O((ωΔt)²) around it.
        assert!(fluctuation < 0.5);
    }
}

/// A free wall with a u1 or u2 pulse at its centre, in 2D (running bond) and as a single 3D leaf
/// (running-bond-wall, the same bricks): the same blocks in the same order, the same motion.
#[test]
fn in_plane_motion_of_a_single_leaf_is_the_2d_simulation() {
    use continuumnize::rbsm::Simulation;
    use continuumnize::rbsm::active::ActiveRegion;
    use continuumnize::rbsm::effects::Fx;
    use continuumnize::rbsm::kernel::StepCoef;
    type Src = Fx<false, false, true, false, false>;
    let (w, h) = (0.9, 0.6);
    let b = Boundary {
        bottom: EdgeKind::Fixed,
        ..Boundary::default()
    };
    let p2 = RunningBond;
    let params = p2.default_params();
    let d2 = p2.discrete(&params, &Material::PAPER);
    let lat2 = Lattice::new(
        &p2,
        &params,
        &d2,
        Extent::Rect {
            width: w,
            height: h,
            anchor: [0.5 * w, 0.5 * h],
            boundary: b,
        },
    )
    .unwrap();
    let lat3 = lattice3(
        &RunningBondWall,
        wall(
            w,
            h,
            Boundary3 {
                plane: b,
                ..Boundary3::default()
            },
            1,
        ),
    );
    assert_eq!(lat2.len(), lat3.len());
    assert!(
        lat2.x == lat3.x && lat2.y == lat3.y,
        "the same blocks in the same order"
    );
    let centre = lat2.nearest([0.5 * w, 0.5 * h]).unwrap();
    let dt = 2e-7;
    for comp in [Component::U1, Component::U2] {
        let src = vec![Prescribed {
            blocks: vec![centre],
            component: comp,
            pulse: Pulse {
                amplitude: 1e-4,
                omega: 4e4,
            },
            hold: false,
        }];
        let mut s2 = Simulation::new(
            &lat2,
            StepCoef::new(&lat2, dt, 0.0),
            continuumnize::rbsm::Dofs::zeros(lat2.len()),
            None,
            src.clone(),
            ActiveRegion::full(&lat2),
        );
        let mut s3 = Simulation3::new(
            &lat3,
            StepCoef3::new(&lat3, dt),
            Dofs6::zeros(lat3.len()),
            src,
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
        assert!(scale > 1e-7, "the wave has spread: {scale:e}");
        let dev = (0..lat2.len()).fold(0.0f64, |m, k| {
            m.max((u2.u1[k] - u3.c[0][k]).abs() / scale)
                .max((u2.u2[k] - u3.c[1][k]).abs() / scale)
                .max((u2.th[k] - u3.c[5][k]).abs() / tscale)
        });
        eprintln!("{}: max relative 2D–3D deviation {dev:.2e}", comp.name());
        assert!(
            dev <= 1e-10,
            "{}: the 3D leaf departs from 2D by {dev:e}",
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

/// The kernel's decoupled law is used exactly where the couplings are zero: every contact of
/// the single leaf, the in-plane contacts of the multi-leaf wall; its collar joint couples u1
/// with θ2 (and u2 with θ1) and keeps the full law. The CSR test above covers both forms.
#[test]
fn the_kernel_runs_the_decoupled_law_where_it_is_exact() {
    use continuumnize::rbsm::three::split::Kernel3;
    let single = lattice3(&RunningBondWall, wall(0.5, 0.3, Boundary3::default(), 1));
    assert!(
        single
            .contacts
            .iter()
            .all(|c| matches!(c.kernel, Kernel3::Split(_)))
    );
    let multi = lattice3(&MultiLeafWall, wall(0.5, 0.3, Boundary3::default(), 2));
    for c in &multi.contacts {
        assert_eq!(
            matches!(c.kernel, Kernel3::Full(_)),
            c.leaf_step != 0,
            "contact {}",
            c.contact
        );
    }
}

/// The engines of the flexural front tests: a one-block wall (running-bond-wall) and a cell
/// (flemish-wall, its lowest f band).
fn flexural_engines() -> [AnyDispersion<'static>; 2] {
    let block = Dispersion::new(
        &RunningBondWall,
        &RunningBondWall.default_params(),
        &Material::PAPER,
    );
    let wall = continuumnize::packings::FlemishWall::packing();
    let cell = wall.cell(&wall.default_params(), &Material::PAPER).unwrap();
    [
        AnyDispersion::Block(block.unwrap()),
        AnyDispersion::Cell(Box::new(BondDispersion::new(cell).unwrap())),
    ]
}

/// ω_f (rad/s) at the wave vector `k` (rad/m) of either engine.
fn omega_f(disp: &AnyDispersion<'_>, k: Vector3<f64>) -> f64 {
    match disp {
        AnyDispersion::Block(d) => flexural_omega(d, k).unwrap(),
        AnyDispersion::Cell(b) => flexural_omega_cell(b, k).unwrap(),
    }
}

/// The predicted front's group velocity is Hellmann–Feynman's on the flexural mode at the
/// contour point: equal to a central difference of ω_f at the point of the contour ω_f = ω
/// found independently by bisection (dispersive ω, both engines; a root off the contour would
/// show as a different slope).
#[test]
fn the_flexural_group_velocity_is_the_slope_of_the_branch() {
    let [block, cell] = flexural_engines();
    for (name, disp, omega) in [
        ("running-bond-wall", &block, 2e4),
        ("flemish-wall", &cell, 2e4),
    ] {
        let w = |k: Vector3<f64>| omega_f(disp, k);
        let n = 12;
        let v = flexural_velocities(disp, omega, n).unwrap();
        assert_eq!(v.len(), n, "{name}");
        for (k, g) in v.iter().enumerate() {
            let theta = std::f64::consts::TAU * k as f64 / n as f64;
            let e = Vector3::new(theta.cos(), theta.sin(), 0.0);
            let (mut lo, mut hi) = (0.0, 200.0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if w(e * mid) < omega {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let at = e * lo;
            let h = 1e-4 * lo;
            let fd = |d: Vector3<f64>| (w(at + d * h) - w(at - d * h)) / (2.0 * h);
            let (gx, gy) = (fd(Vector3::x()), fd(Vector3::y()));
            let size = gx.hypot(gy);
            let err = (g[0] - gx).hypot(g[1] - gy) / size;
            assert!(
                err < 1e-6,
                "{name}, θ = {theta}: {g:?} vs ({gx}, {gy}): {err:e}"
            );
        }
    }
}

/// The flexural branch at long waves: ω ∝ ξ², so its group velocity is twice its phase
/// velocity; and the predicted front is the group velocity on the iso-frequency contour — of a
/// one-block wall and of a cell (flemish-wall, its lowest f band).
#[test]
fn the_flexural_front_moves_at_twice_the_phase_velocity_at_long_waves() {
    let [block, cell] = flexural_engines();
    // ω low enough for ω ∝ ξ² to 1e-3 (the thick flemish-wall's shear and rotary inertia show
    // at ξ·t ≈ 0.05); both engines condense the flexural branch, so no ξ is too small for ω_f.
    for (name, disp, omega) in [
        ("running-bond-wall", &block, 20.0),
        ("flemish-wall", &cell, 5.0),
    ] {
        let w = |xi: f64, e: [f64; 2]| omega_f(disp, Vector3::new(xi * e[0], xi * e[1], 0.0));
        // ω ∝ ξ²: halving ξ quarters ω along x and along y.
        for e in [[1.0, 0.0], [0.0, 1.0]] {
            let ratio = w(0.1, e) / w(0.05, e);
            assert!((ratio - 4.0).abs() < 1e-3, "{name}: ω(2ξ)/ω(ξ) = {ratio}");
        }
        let v = flexural_velocities(disp, omega, 8).unwrap();
        assert_eq!(v.len(), 8, "{name}");
        for (k, g) in v.iter().enumerate() {
            let theta = std::f64::consts::TAU * k as f64 / 8.0;
            let e = [theta.cos(), theta.sin()];
            // ξ on the contour along e, by bisection on the same branch.
            let (mut lo, mut hi) = (0.0, 100.0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if w(mid, e) < omega {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let phase = omega / lo;
            let along = g[0] * e[0] + g[1] * e[1];
            assert!(
                (along / phase - 2.0).abs() < 1e-3,
                "{name}, θ = {theta}: c_g·e / c = {}",
                along / phase
            );
        }
    }
}
