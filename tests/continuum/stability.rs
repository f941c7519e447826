//! Numerical hard cases of the dispersion engine, each with its stated tolerance: tiny and zero
//! wave numbers, the zone edge and beyond, extreme aspect and stiffness ratios, high orders,
//! branch crossings, invariants, and truncated models that lose positive definiteness.

use continuumnize::any_dispersion::AnyDispersion;
use continuumnize::bond::{self, BondDispersion};
use continuumnize::packings::{
    EnglishBond, FlemishBond, FlemishWall, MultiLeafWall, RunningBond, RunningBondWall,
};
use continuumnize::velocities::{long_waves, spin_frequency};
use continuumnize::{
    Direction, Dispersion, Label, Material, Model, Packing, Params, Status, packing_file,
};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::Path;

const MODELS: [Model; 5] = [
    Model::Isc,
    Model::Oc,
    Model::SOC,
    Model::order_const(8),
    Model::order_const(40),
];

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

fn running(a1: f64, a2: f64) -> Params {
    let mut p = RunningBond.default_params();
    p.set("a1", a1).unwrap();
    p.set("a2", a2).unwrap();
    p
}

/// Exact ISC p-branch of the running bond at 0° and 90° (decoupled; DERIVATION.md §4).
fn running_p_exact(a1: f64, a2: f64, m: &Material, theta: f64, xi: f64) -> f64 {
    if theta == 0.0 {
        (2.0 * m.k * (xi * a1).sin().powi(2) / a1 + 2.0 * m.h * (xi * a1 / 2.0).sin().powi(2) / a2)
            / m.rho
    } else {
        2.0 * m.k * (xi * a2).sin().powi(2) / (m.rho * a2)
    }
}

/// Every branch at tiny ξa against the long-wave limit: acoustic ω²/ξ² = c², rotational ω² =
/// ω_spin²; the O((ξa)²) dispersion correction is below 1e-12 for ξa ≤ 1e-6.
fn check_long_wave_limit(p: &dyn Packing, params: &Params, m: &Material, tol: f64) {
    let solver = Dispersion::new(p, params, m).unwrap();
    let d = solver.discrete().clone();
    let a = d.max_r();
    for theta in [0.0, 0.3, FRAC_PI_2] {
        let waves = long_waves(&d, Direction::radians(theta)).unwrap();
        for xia in [1e-12, 1e-10, 1e-8, 1e-6] {
            let xi = xia / a;
            for model in MODELS {
                let pt = solver.solve(model, Direction::radians(theta), xi).unwrap();
                let mut acoustic: Vec<f64> =
                    pt.branches.iter().map(|b| b.omega2 / (xi * xi)).collect();
                acoustic.sort_by(f64::total_cmp);
                for (w, got) in waves.iter().zip(&acoustic) {
                    if w.velocity == 0.0 {
                        continue; // flexural: ω ∝ ξ², checked elsewhere
                    }
                    let e = rel(got.sqrt(), w.velocity);
                    assert!(
                        e <= tol,
                        "{model} θ = {theta} ξa = {xia:e}: {} vs {} ({e:e})",
                        got.sqrt(),
                        w.velocity
                    );
                }
                if d.dim == continuumnize::Dim::Two {
                    let spin = pt
                        .branches
                        .iter()
                        .map(|b| b.omega2)
                        .fold(0.0, f64::max)
                        .sqrt();
                    assert!(rel(spin, spin_frequency(&d)) <= tol, "{model}: spin {spin}");
                }
            }
        }
    }
}

#[test]
fn tiny_wave_numbers_keep_full_relative_accuracy() {
    // Tolerance 1e-10 relative on every branch, ξa from 1e-12 to 1e-6, every model.
    check_long_wave_limit(
        &RunningBond,
        &RunningBond.default_params(),
        &Material::PAPER,
        1e-10,
    );
    check_long_wave_limit(
        &MultiLeafWall,
        &MultiLeafWall.default_params(),
        &Material::PAPER,
        1e-10,
    );
}

/// The tiny ξa at which a flexural branch is checked against its limit.
const TINY: [f64; 6] = [1e-12, 1e-10, 1e-8, 1e-7, 1e-6, 1e-5];

/// ω²/ξ⁴ at ξ = 0 from `f` (ω²/ξ⁴ at ξa) at ξa = 0.01, 0.02, 0.04: two Richardson steps in
/// h = ξ² (h, 4h, 16h) take out the h and h² terms.
fn flexural_limit(f: impl Fn(f64) -> f64) -> f64 {
    let (f1, f2, f4) = (f(0.01), f(0.02), f(0.04));
    let (g1, g2) = ((4.0 * f1 - f2) / 3.0, (4.0 * f2 - f4) / 3.0);
    (16.0 * g1 - g2) / 15.0
}

/// A cell's solver and its length a, m (the longest centroid distance of a contact).
fn cell_solver(cell: bond::Cell) -> (BondDispersion, f64) {
    let a = cell.contacts.iter().map(|c| c.d.norm()).fold(0.0, f64::max);
    (BondDispersion::new(cell).unwrap(), a)
}

/// The flexural ω²/ξ⁴ at ξ = 0 of a wall under `model` along `dir`: its plain solve (the
/// graded matrix's own lowest eigenvalue, through the public API) at ξa = 0.01, 0.02, 0.04,
/// extrapolated by [`flexural_limit`].
fn plain_flexural_limit(solver: &BondDispersion, a: f64, model: Model, dir: Direction) -> f64 {
    flexural_limit(|xia: f64| {
        let xi = xia / a;
        let g = solver
            .bloch()
            .graded(model, &(dir.unit() * xi), false)
            .unwrap();
        bond::hermitian_eigen(&g.a, false).unwrap().values[0] / xi.powi(4)
    })
}

/// A flexural branch (ω², rad²/s², and group velocity, m/s) at ξ (rad/m) along θ = `deg`:
/// ω²/ξ⁴ within `tol` of `limit` (1e-9 where the limit is ISC's size: its own ξ² term is
/// 0.5 (ξa)² relative, 5e-11 at ξa = 1e-5), and, ω ∝ ξ², the group velocity along the ray 2ω/ξ
/// to 1e-8.
fn check_flexural(
    omega2: f64,
    v: [f64; 3],
    deg: f64,
    xi: f64,
    (limit, tol): (f64, f64),
    ctx: &str,
) {
    let e = rel(omega2 / xi.powi(4), limit);
    assert!(e <= tol, "θ = {deg}° {ctx}: ω²/ξ⁴ {e:e} off");
    let (c, s) = (deg.to_radians().cos(), deg.to_radians().sin());
    let along = v[0] * c + v[1] * s;
    let omega = omega2.sqrt();
    assert!(
        rel(along, 2.0 * omega / xi) <= 1e-8,
        "θ = {deg}° {ctx}: group velocity {along} vs 2ω/ξ {}",
        2.0 * omega / xi
    );
}

#[test]
fn the_flexural_branch_keeps_full_relative_accuracy_at_tiny_wave_numbers() {
    // ω² ∝ ξ⁴ of a single leaf came out of entries ∝ ξ² that cancel: 3e-3 wrong at ξa = 1e-6,
    // 7 % at 1e-7. The reference is independent of the condensed block: ω²/ξ⁴ of the plain 6×6
    // Jacobi solve at ξa = 0.01, 0.02, 0.04 (its error there ≤ 1e-11), extrapolated to ξ = 0
    // (Richardson in ξ², error O(ξa⁶)).
    let p = &RunningBondWall;
    let params = p.default_params();
    let fast = Dispersion::new(p, &params, &Material::PAPER).unwrap();
    let plain = Dispersion::new(p, &params, &Material::PAPER)
        .unwrap()
        .with_solver(continuumnize::EigenSolver::Jacobi);
    let a = fast.discrete().max_r();
    let flexural = |d: &Dispersion, model: Model, dir: Direction, xi: f64| {
        let point = d.solve(model, dir, xi).unwrap();
        let b = point
            .branches
            .iter()
            .min_by(|x, y| x.omega2.total_cmp(&y.omega2))
            .unwrap()
            .clone();
        assert_eq!(b.label, Label::F, "{model} {dir:?} ξ = {xi}");
        b
    };
    for model in [Model::Isc, Model::order_const(8)] {
        for deg in [0.0, 30.0, 90.0, 137.0] {
            let dir = Direction::degrees(deg);
            let f = |xia: f64| {
                let xi = xia / a;
                flexural(&plain, model, dir, xi).omega2 / xi.powi(4)
            };
            let limit = flexural_limit(f);
            for xia in TINY {
                let xi = xia / a;
                let b = flexural(&fast, model, dir, xi);
                let v = b.group_velocity.unwrap();
                check_flexural(
                    b.omega2,
                    v,
                    deg,
                    xi,
                    (limit, 1e-9),
                    &format!("{model} ξa = {xia:e}"),
                );
            }
        }
    }
}

/// The models whose condensed Flemish-wall flexural branch is checked: SOC's is unstable
/// (ω² < 0, no group velocity), OC's and order 4's limits differ from ISC's.
const WALL_MODELS: [Model; 5] = [
    Model::Isc,
    Model::order_const(8),
    Model::order_const(4),
    Model::Oc,
    Model::SOC,
];

#[test]
fn a_several_block_walls_flexural_branch_keeps_full_relative_accuracy_at_tiny_wave_numbers() {
    // The Flemish wall (two blocks per cell, headers through the thickness): the cell engine's
    // bending column (`runtime/src/bond/plate.rs`), under ISC and, through the tails of their
    // phases, the truncated models. Solved plainly its ISC flexural ω² was 2e-4 off at ξa =
    // 1e-6, 3.5 % at 1e-7, and at 1e-8 less than half with a negative group velocity; order 8
    // likewise (less than half at 1e-8). The reference is the plain solve (the graded matrix's
    // own eigenvalues, through the public API) at ξa = 0.01, 0.02, 0.04, extrapolated to ξ = 0
    // as for the single leaf. That reference's error is the plain solve's, relative to ISC's
    // flexural ω²: a model whose own limit is c times smaller (SOC along 0°: −263 against
    // 2.5e5, c = 958) is checked to c·1e-9, and its tiny-ξ values against each other to
    // c·1e-13, ε beside the condensed row's own cancellation.
    let p = FlemishWall::packing();
    let (solver, a) = cell_solver(p.cell(&p.default_params(), &Material::PAPER).unwrap());
    let mut worst = 0.0f64;
    for model in WALL_MODELS {
        for deg in [0.0, 30.0, 90.0, 137.0] {
            let dir = Direction::degrees(deg);
            let limit_of = |model: Model| plain_flexural_limit(&solver, a, model, dir);
            let limit = limit_of(model);
            let c = (limit_of(Model::Isc) / limit).abs().max(1.0);
            let tol = 1e-9 * c;
            let at = |xia: f64| solver.omega2(model, dir, xia / a).unwrap()[0] / (xia / a).powi(4);
            let spread = rel(at(1e-12), at(1e-8)).max(rel(at(1e-10), at(1e-8)));
            assert!(
                spread <= 1e-13 * c,
                "{model} θ = {deg}°: ω²/ξ⁴ spread {spread:e}"
            );
            for xia in TINY {
                let xi = xia / a;
                let point = solver.solve(model, dir, xi).unwrap();
                let b = &point.branches[0];
                let ctx = format!("{model} ξa = {xia:e}");
                assert_eq!(b.label, Label::F, "θ = {deg}° {ctx}");
                let w2 = solver.omega2(model, dir, xi).unwrap()[0];
                assert_eq!(w2, b.omega2, "θ = {deg}° {ctx}");
                worst = worst.max(rel(b.omega2 / xi.powi(4), limit) / c);
                match b.group_velocity {
                    Some(v) => check_flexural(b.omega2, v, deg, xi, (limit, tol), &ctx),
                    None => {
                        assert!(b.omega2 < 0.0, "θ = {deg}° {ctx}: no group velocity");
                        let e = rel(b.omega2 / xi.powi(4), limit);
                        assert!(e <= tol, "θ = {deg}° {ctx}: ω²/ξ⁴ {e:e} off");
                    }
                }
            }
        }
    }
    eprintln!("Flemish wall's flexural ω²/ξ⁴ against the plain reference, over c: {worst:.1e}");
}

#[test]
fn isotropic_joints_leave_the_walls_flexural_branch_condensed() {
    // With k = h four branches of the Flemish wall (t, o, o, o) coincide as ξ → 0, to 1e-12 of
    // themselves. The condensed solve used to step aside there for the plain one, whose flexural
    // ω² was 0 at ξa = 1e-9; it now keeps the cluster, in the basis that diagonalises the
    // derivative along the ray.
    let p = FlemishWall::packing();
    let m = Material {
        h: Material::PAPER.k,
        ..Material::PAPER
    };
    let (solver, a) = cell_solver(p.cell(&p.default_params(), &m).unwrap());
    for deg in [0.0, 30.0, 90.0] {
        let dir = Direction::degrees(deg);
        let limit = plain_flexural_limit(&solver, a, Model::Isc, dir);
        let point = solver.solve(Model::Isc, dir, 1e-9 / a).unwrap();
        let cluster = point
            .branches
            .windows(2)
            .filter(|w| (w[1].omega2 - w[0].omega2).abs() <= 1e-12 * w[1].omega2)
            .count();
        assert!(cluster >= 1, "θ = {deg}°: no pair of equal ω²");
        assert!(point.branches.iter().all(|b| {
            b.group_velocity
                .is_some_and(|v| v.iter().all(|x| x.is_finite()))
        }));
        for xia in [1e-12, 1e-9, 1e-7] {
            let xi = xia / a;
            let b = &solver.solve(Model::Isc, dir, xi).unwrap().branches[0];
            let ctx = format!("k = h, ξa = {xia:e}");
            assert_eq!(b.label, Label::F, "θ = {deg}° {ctx}");
            check_flexural(
                b.omega2,
                b.group_velocity.unwrap(),
                deg,
                xi,
                (limit, 1e-8),
                &ctx,
            );
        }
    }
}

#[test]
fn the_condensed_wall_equals_its_plain_solve_where_that_is_accurate() {
    // Away from small ξ the plain solve of the graded matrix is accurate to 1e-10 or better:
    // there the condensed column must give the same spectrum, branch by branch, through the
    // zone and beyond it, under every model. The plain solve's error is relative to ISC's
    // branch: a model's branch c = |ISC ω²|/|ω²| times smaller (SOC's flexural along 0°) is
    // checked to c·1e-10. The printed worst per ξa (over the models, over c) is how far the
    // plain solve has drifted.
    let p = FlemishWall::packing();
    let (solver, a) = cell_solver(p.cell(&p.default_params(), &Material::PAPER).unwrap());
    const XIA: [f64; 7] = [0.05, 0.1, 0.3, 1.0, 2.0, 3.1, 5.0];
    let mut worst = [0.0f64; XIA.len()];
    for model in WALL_MODELS {
        for deg in [0.0, 17.0, 45.0, 90.0, 137.0, 251.0] {
            let dir = Direction::degrees(deg);
            for (slot, &xia) in XIA.iter().enumerate() {
                let xi = xia / a;
                let g = solver
                    .bloch()
                    .graded(model, &(dir.unit() * xi), false)
                    .unwrap();
                let plain = bond::hermitian_eigen(&g.a, false).unwrap().values;
                let isc = solver.omega2(Model::Isc, dir, xi).unwrap();
                let point = solver.solve(model, dir, xi).unwrap();
                for ((b, w), wi) in point.branches.iter().zip(&plain).zip(&isc) {
                    let c = (wi / w).abs().max(1.0);
                    let e = (b.omega2 - w).abs() / w.abs() / c;
                    worst[slot] = worst[slot].max(e);
                    assert!(
                        e <= 1e-10,
                        "{model} θ = {deg}° ξa = {xia}: ω² {} vs {w}",
                        b.omega2
                    );
                }
            }
        }
    }
    for (xia, w) in XIA.iter().zip(worst) {
        eprintln!("condensed against plain at ξa = {xia}: {w:.1e}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    /// The Flemish wall's condensed flexural branch at other geometries (each parameter scaled
    /// by 0.7–1.4; skipped where the geometry is no longer valid), materials and directions,
    /// under every model: ω²/ξ⁴ at ξa = 1e-9 against its plain solve at ξa = 0.01, 0.02, 0.04
    /// extrapolated to ξ = 0, to c·1e-8 (c as in the test at the defaults: the plain solve's
    /// error is relative to ISC's flexural ω²; the extrapolation's own remainder, O((ξa)⁶) of
    /// a geometry's ξ² coefficients, is larger here than at the defaults).
    #[test]
    fn a_walls_condensed_flexural_branch_is_its_plain_limit_at_any_geometry(
        scales in proptest::collection::vec(0.7f64..1.4, 4),
        log_k in 9.0f64..13.0, log_eta in -1.0f64..0.5, rho in 300.0f64..8000.0,
        deg in 0.0f64..180.0, which in 0usize..WALL_MODELS.len(),
    ) {
        let m = Material { rho, k: 10f64.powf(log_k), h: 10f64.powf(log_k + log_eta) };
        let p = FlemishWall::packing();
        let mut params = p.default_params();
        for (i, (n, v)) in params.pairs().into_iter().enumerate() {
            params.set(&n, v * scales[i]).unwrap();
        }
        if p.check(&params, &m).is_err() {
            return Ok(());
        }
        let (solver, a) = cell_solver(p.cell(&params, &m).unwrap());
        let dir = Direction::degrees(deg);
        let limit_of = |model: Model| plain_flexural_limit(&solver, a, model, dir);
        let model = WALL_MODELS[which];
        let limit = limit_of(model);
        let c = (limit_of(Model::Isc) / limit).abs().max(1.0);
        let xi = 1e-9 / a;
        let got = solver.omega2(model, dir, xi).unwrap()[0] / xi.powi(4);
        let e = rel(got, limit);
        prop_assert!(e <= 1e-8 * c, "{model} θ = {deg}° {params:?} {m:?}: ω²/ξ⁴ {got} against {limit} (c = {c:.1}, {e:e})");
    }
}

#[test]
fn xi_zero_gives_exact_zeros_and_the_spin() {
    for p in [
        &RunningBond as &dyn Packing,
        &RunningBondWall,
        &MultiLeafWall,
    ] {
        let solver = Dispersion::new(p, &p.default_params(), &Material::PAPER).unwrap();
        for model in MODELS {
            let pt = solver.solve(model, Direction::radians(0.4), 0.0).unwrap();
            let zeros = pt.branches.iter().filter(|b| b.omega2 == 0.0).count();
            assert_eq!(
                zeros,
                3.min(pt.branches.len() - 1).max(2),
                "{model}: acoustic ω² must be exactly 0"
            );
            for b in &pt.branches {
                assert_eq!(b.status, Status::Stable);
                assert!(
                    b.group_velocity
                        .is_some_and(|v| v.iter().all(|x| x.is_finite()))
                );
            }
        }
    }
}

/// The acoustic group velocities at ξ = 0 (`at0`), at ξa = 1e-6 (`near`), and the long-wave
/// velocities (`c`) of one engine, per direction (degrees).
struct ZeroLimit<'a> {
    name: &'a str,
    at0: &'a dyn Fn(f64) -> Vec<[f64; 3]>,
    near: &'a dyn Fn(f64) -> Vec<[f64; 3]>,
    c: &'a dyn Fn(f64) -> Vec<f64>,
}

/// At ξ = 0 the acoustic group velocity is c ê + (dc/dθ) ê⊥ with dc/dθ exact; at ξa = 1e-6
/// Hellmann–Feynman on ISC gives the same to O((ξa)²) = 1e-12, so the two agree to rounding;
/// and its component across ê is the slope of the long-wave velocities (a Richardson
/// difference, itself good to ~1e-10). Returns the worst relative difference to ξa = 1e-6.
fn check_zero_limit(z: &ZeroLimit) -> f64 {
    let speed = |v: &[f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut worst = 0.0f64;
    for deg in [0.0, 17.0, 30.0, 45.0, 61.0, 90.0, 133.0] {
        let (at0, near) = ((z.at0)(deg), (z.near)(deg));
        let fastest = near.iter().map(speed).fold(0.0, f64::max);
        for (v0, v1) in at0.iter().zip(&near) {
            if speed(v0) <= 1e-6 * fastest {
                // A flexural branch of an open wall: ω ∝ ξ², so its group velocity is O(ξ) (and
                // its long-wave velocity zero, to the rounding of Γ: 3e-8 of c_p on a cell).
                assert!(speed(v1) < 1e-5 * fastest, "{} at {deg}°: {v1:?}", z.name);
                continue;
            }
            let err = (0..3).map(|k| (v0[k] - v1[k]).abs()).fold(0.0, f64::max) / speed(v1);
            worst = worst.max(err);
            assert!(
                err < 1e-9,
                "{} at {deg}°: {v0:?} vs {v1:?} ({err:e})",
                z.name
            );
        }
        let h = 1e-3f64;
        let c = |t: f64| (z.c)(deg + t.to_degrees());
        let (p1, m1, p2, m2) = (c(h), c(-h), c(2.0 * h), c(-2.0 * h));
        let c_max = c(0.0).iter().copied().fold(0.0, f64::max);
        let (s, co) = deg.to_radians().sin_cos();
        for (k, v0) in at0.iter().enumerate() {
            if speed(v0) <= 1e-6 * fastest {
                continue;
            }
            let fd = (8.0 * (p1[k] - m1[k]) - (p2[k] - m2[k])) / (12.0 * h);
            let across = -s * v0[0] + co * v0[1];
            assert!(
                (across - fd).abs() <= 1e-9 * c_max,
                "{} at {deg}°, wave {k}: dc/dθ {across} vs {fd}",
                z.name
            );
        }
    }
    worst
}

#[test]
fn the_group_velocity_at_zero_is_the_limit_of_small_wave_numbers() {
    // Each engine: its name, its solver, its longest contact half-vector a (m) and its
    // long-wave velocities per direction (degrees).
    type Velocities = Box<dyn Fn(f64) -> Vec<f64>>;
    let mut engines: Vec<(String, AnyDispersion, f64, Velocities)> = Vec::new();
    for p in [
        &RunningBond as &'static dyn Packing,
        &RunningBondWall,
        &MultiLeafWall,
    ] {
        let params = p.default_params();
        let d = p.discrete(&params, &Material::PAPER);
        let solver = Dispersion::new(p, &params, &Material::PAPER).unwrap();
        let a = d.max_r();
        let c: Velocities = Box::new(move |deg| {
            let waves = long_waves(&d, Direction::degrees(deg)).unwrap();
            waves.iter().map(|w| w.velocity).collect()
        });
        engines.push((
            p.description().name.clone(),
            AnyDispersion::Block(solver),
            a,
            c,
        ));
    }
    for p in [FlemishBond::packing(), FlemishWall::packing()] {
        let cell = p.cell(&p.default_params(), &Material::PAPER).unwrap();
        let a = cell.contacts.iter().map(|c| c.d.norm()).fold(0.0, f64::max);
        let solver = BondDispersion::new(cell.clone()).unwrap();
        let c: Velocities = Box::new(move |deg| {
            let waves = bond::long_waves(&cell, Direction::degrees(deg)).unwrap();
            waves.iter().map(|w| w.velocity).collect()
        });
        engines.push((
            p.description().name.clone(),
            AnyDispersion::Cell(Box::new(solver)),
            a,
            c,
        ));
    }
    for (name, solver, a, c) in &engines {
        // The acoustic branches: those at exactly ω² = 0 at ξ = 0, the lowest ones.
        let n = solver
            .solve(Model::Isc, Direction::X, 0.0)
            .unwrap()
            .branches
            .iter()
            .filter(|b| b.omega2 == 0.0)
            .count();
        let gv = |xi: f64| {
            move |deg: f64| -> Vec<[f64; 3]> {
                let pt = solver
                    .solve(Model::Isc, Direction::degrees(deg), xi)
                    .unwrap();
                pt.branches[..n]
                    .iter()
                    .map(|b| b.group_velocity.unwrap())
                    .collect()
            }
        };
        let worst = check_zero_limit(&ZeroLimit {
            name,
            at0: &gv(0.0),
            near: &gv(1e-6 / a),
            c,
        });
        eprintln!("{name}: ξ = 0 against ξa = 1e-6: {worst:.1e}");
    }
}

#[test]
fn exact_p_branch_at_extreme_ratios() {
    // a2/a1 from 1e-3 to 1e3 and h/k from 1e-8 to 1e4, stiff and soft materials: the decoupled
    // ISC p-branch at 0° and 90° to 1e-10 relative, from ξa = 1e-8 to the zone edge.
    for gamma in [1e-3, 1e-1, 1.0, 10.0, 1e3] {
        for eta in [1e-8, 1e-4, 1.0, 1e4] {
            for k in [1e6, 5.12e11, 1e16] {
                let m = Material {
                    rho: 1850.0,
                    k,
                    h: k * eta,
                };
                let (a1, a2) = (0.03, 0.03 * gamma);
                let params = running(a1, a2);
                let solver = Dispersion::new(&RunningBond, &params, &m).unwrap();
                for (theta, a) in [(0.0, a1), (FRAC_PI_2, a2)] {
                    for xia in [1e-8, 1e-3, 0.5, 1.5, FRAC_PI_2] {
                        let xi = xia / a;
                        let pt = solver
                            .solve(Model::Isc, Direction::radians(theta), xi)
                            .unwrap();
                        let exact = running_p_exact(a1, a2, &m, theta, xi);
                        let p = pt
                            .branches
                            .iter()
                            .filter(|b| b.shares[0] > 0.5)
                            .map(|b| rel(b.omega2, exact))
                            .fold(f64::INFINITY, f64::min);
                        assert!(
                            p <= 1e-10,
                            "γ = {gamma}, η = {eta}, k = {k}, θ = {theta}, ξa = {xia}: {p:e}"
                        );
                        assert!(
                            pt.branches
                                .iter()
                                .all(|b| b.omega2 >= 0.0 && b.omega2.is_finite())
                        );
                    }
                }
                // The shear branch at long waves, where it is well conditioned: its ω² is a Schur
                // complement that cancels by 1/(4ηγ²) (the rotation is that much stiffer than
                // the shear), so entry-wise rounding is amplified by that factor in any solver
                // that works from the matrix; we test up to a factor 1e6 (at 1e-9).
                if 4.0 * eta * gamma * gamma >= 1e-6 {
                    let d = solver.discrete().clone();
                    let cs = long_waves(&d, Direction::X).unwrap()[0].velocity;
                    let xi = 1e-9 / a1.max(a2);
                    let w = solver.solve(Model::Isc, Direction::X, xi).unwrap();
                    let s = w
                        .branches
                        .iter()
                        .map(|b| b.omega2)
                        .fold(f64::INFINITY, f64::min)
                        .sqrt()
                        / xi;
                    assert!(
                        rel(s, cs) <= 1e-9,
                        "γ = {gamma}, η = {eta}, k = {k}: c_s {s} vs {cs}"
                    );
                }
            }
        }
    }
}

#[test]
fn isc_is_periodic_in_the_reciprocal_lattice_and_finite_beyond_the_zone() {
    let m = Material::PAPER;
    let params = RunningBond.default_params();
    let (a1, a2) = (0.03, 0.015);
    let solver = Dispersion::new(&RunningBond, &params, &m).unwrap();
    // Reciprocal vectors of A1 = (2a1, 0), A2 = (a1, 2a2): G1 = (π/a1, −π/(2a2)), G2 = (0, π/a2).
    let g = [(PI / a1, -PI / (2.0 * a2)), (0.0, PI / a2)];
    for &(x, y) in &[(3.0, 1.0), (10.0, -20.0), (40.0, 55.0)] {
        let base = solver
            .omega2(Model::Isc, Direction::of_vector(x, y), f64::hypot(x, y))
            .unwrap();
        for (gx, gy) in g {
            let (x2, y2) = (x + gx, y + gy);
            let shifted = solver
                .omega2(Model::Isc, Direction::of_vector(x2, y2), f64::hypot(x2, y2))
                .unwrap();
            for (a, b) in base.iter().zip(&shifted) {
                assert!(
                    rel(*a, *b) <= 1e-9,
                    "ω² {a} vs {b} after a reciprocal shift"
                );
            }
        }
    }
    // Far beyond the zone: ISC stays bounded; a high order is reported, finite or as an error.
    for xia in [5.0, 50.0, 500.0] {
        let w = solver
            .omega2(Model::Isc, Direction::radians(0.2), xia / a1)
            .unwrap();
        assert!(w.iter().all(|v| v.is_finite() && *v >= 0.0));
        match solver.solve(Model::order_const(200), Direction::radians(0.2), xia / a1) {
            Ok(pt) => assert!(pt.branches.iter().all(|b| b.omega2.is_finite())),
            Err(e) => assert!(e.to_string().contains("not finite"), "{e}"),
        }
    }
}

#[test]
fn order_n_converges_to_isc() {
    // At ξa = 1.5 the error falls with N and is ≤ 1e-12 by N = 30; order 200 keeps every digit.
    let params = RunningBond.default_params();
    let solver = Dispersion::new(&RunningBond, &params, &Material::PAPER).unwrap();
    for (theta, a) in [(0.0, 0.03), (FRAC_PI_2, 0.015), (0.7, 0.03)] {
        let xi = 1.5 / a;
        let isc = solver
            .omega2(Model::Isc, Direction::radians(theta), xi)
            .unwrap();
        let err = |n: u32| -> f64 {
            let w = solver
                .omega2(Model::order(n).unwrap(), Direction::radians(theta), xi)
                .unwrap();
            w.iter()
                .zip(&isc)
                .map(|(a, b)| rel(*a, *b))
                .fold(0.0, f64::max)
        };
        let errors: Vec<f64> = [4, 8, 12, 16, 20, 24].iter().map(|&n| err(n)).collect();
        for pair in errors.windows(2) {
            assert!(pair[1] < pair[0], "error must fall with N: {errors:?}");
        }
        for n in [30, 50, 100, 200] {
            assert!(err(n) <= 1e-12, "order {n} at θ = {theta}: {:e}", err(n));
        }
    }
}

#[test]
fn soc_loses_positive_definiteness_and_says_so() {
    // SOC for the running bond at 0° turns unstable near ξa1 ≈ 0.667; never NaN.
    let solver = Dispersion::new(
        &RunningBond,
        &RunningBond.default_params(),
        &Material::PAPER,
    )
    .unwrap();
    let xis: Vec<f64> = (1..=300).map(|i| i as f64 * 0.005 / 0.03).collect();
    let pts = solver.sweep(Model::SOC, Direction::X, &xis).unwrap();
    let first = pts
        .iter()
        .find(|p| p.branches.iter().any(|b| b.status == Status::Unstable))
        .map(|p| p.xi * 0.03)
        .unwrap();
    assert!(
        (first - 0.667).abs() < 0.01,
        "SOC turns unstable at ξa1 = {first}"
    );
    for p in &pts {
        for b in &p.branches {
            assert!(b.omega2.is_finite());
            assert_eq!(b.status == Status::Unstable, b.omega2 < 0.0);
            assert_eq!(b.omega().is_none(), b.status == Status::Unstable);
            if b.status == Status::Unstable {
                assert!(b.group_velocity.is_none());
            }
        }
    }
    // ISC and OC never do.
    for model in [Model::Isc, Model::Oc] {
        for p in solver.sweep(model, Direction::X, &xis).unwrap() {
            assert!(p.branches.iter().all(|b| b.status == Status::Stable));
        }
    }
}

/// The label sequence of each tracked branch along a sweep.
fn labels(solver: &Dispersion, model: Model, theta: f64, xis: &[f64]) -> Vec<Vec<Label>> {
    let pts = solver.sweep(model, Direction::radians(theta), xis).unwrap();
    let n = pts[0].branches.len();
    (0..n)
        .map(|i| pts.iter().map(|p| p.branches[i].label).collect())
        .collect()
}

#[test]
fn branches_are_tracked_through_crossings() {
    let solver = Dispersion::new(
        &RunningBond,
        &RunningBond.default_params(),
        &Material::PAPER,
    )
    .unwrap();
    let xis: Vec<f64> = (1..=200).map(|i| i as f64 * 1.5 / 200.0 / 0.03).collect();
    // At 0° the p motion decouples exactly, so its branch crosses the others: it must stay p.
    let exact = labels(&solver, Model::Isc, 0.0, &xis);
    let p_branch = exact.iter().find(|b| b[0] == Label::P).unwrap();
    assert!(p_branch.iter().all(|l| *l == Label::P), "{p_branch:?}");
    // Slightly off the axis the crossing is avoided by a tiny gap: tracking follows the mode.
    let near = labels(&solver, Model::Isc, 1e-7, &xis);
    let p_near = near.iter().find(|b| b[0] == Label::P).unwrap();
    assert!(p_near.iter().all(|l| *l == Label::P), "{p_near:?}");
    // Tracking returns the same branch set as sorting, only permuted.
    let pts = solver.sweep(Model::Isc, Direction::X, &xis).unwrap();
    for (p, &xi) in pts.iter().zip(&xis) {
        let mut a: Vec<f64> = p.branches.iter().map(|b| b.omega2).collect();
        a.sort_by(f64::total_cmp);
        assert_eq!(a, solver.omega2(Model::Isc, Direction::X, xi).unwrap());
    }
}

/// A running bond with every vector rotated by φ (numbers only, from TOML).
fn rotated_running_bond(phi: f64) -> continuumnize::Interpreted {
    let (s, c) = phi.sin_cos();
    let rot = |x: f64, y: f64| (c * x - s * y, s * x + c * y);
    let (a1, a2) = (0.03, 0.015);
    let v = |x: f64, y: f64| {
        let (p, q) = rot(x, y);
        format!("[{p:?}, {q:?}]")
    };
    let contact = |name: &str, r: (f64, f64), n: (f64, f64), t: (f64, f64), half: &str| {
        format!(
            "[[contact]]\nname = \"{name}\"\nr = {}\nn = {}\nt = {}\nhalf = {half}\n",
            v(r.0, r.1),
            v(n.0, n.1),
            v(t.0, t.1)
        )
    };
    let text = format!(
        "name = \"rotated\"\ndim = 2\n[params]\nb = 0.02\n[block]\ncuboid = [{a1}, {a2}, \"b\"]\n{}{}{}",
        contact("head", (a1, 0.0), (1.0, 0.0), (0.0, 1.0), "[0.015, \"b\"]"),
        contact(
            "bed_right",
            (a1 / 2.0, a2),
            (0.0, 1.0),
            (-1.0, 0.0),
            "[0.015, \"b\"]"
        ),
        contact(
            "bed_left",
            (-a1 / 2.0, a2),
            (0.0, 1.0),
            (-1.0, 0.0),
            "[0.015, \"b\"]"
        ),
    );
    packing_file::from_str(&text, Path::new("rotated.toml")).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn invariants(
        gamma in 0.05f64..20.0, log_eta in -4.0f64..1.0,
        theta in -PI..PI, xia in 0.0f64..3.0, phi in -PI..PI, lambda in 0.01f64..100.0,
    ) {
        let m = Material { rho: 1850.0, k: 5.12e11, h: 5.12e11 * 10f64.powf(log_eta) };
        let params = running(0.03, 0.03 * gamma);
        let solver = Dispersion::new(&RunningBond, &params, &m).unwrap();
        let xi = xia / 0.03;
        for model in [Model::Isc, Model::Oc, Model::SOC, Model::order_const(6)] {
            let a = solver.assemble2(model, &(continuumnize::velocities::direction(theta) * xi), false).unwrap().r;
            // R (hence H = P R Pᴴ) is symmetric (Hermitian) exactly.
            prop_assert_eq!(a, a.transpose());
            let w = solver.omega2(model, Direction::radians(theta), xi).unwrap();
            // ω(ξ) = ω(−ξ).
            let back = solver.omega2(model, Direction::radians(theta + PI), xi).unwrap();
            for (x, y) in w.iter().zip(&back) {
                prop_assert!((x - y).abs() <= 1e-10 * w[2].abs().max(1.0), "{} vs {}", x, y);
            }
            // ISC and OC are positive semi-definite.
            if model.is_psd() {
                prop_assert!(w.iter().all(|v| *v >= 0.0), "{:?}", w);
            }
        }
        // Scaling every length by λ (joints too, so k, h per unit area scale by 1/λ) scales ω by
        // 1/λ at fixed ξa; lengths alone (k, h fixed) scale ω² by 1/λ.
        let w = solver.omega2(Model::Isc, Direction::radians(theta), xi).unwrap();
        let joints = Material { rho: m.rho, k: m.k / lambda, h: m.h / lambda };
        for (mat, power) in [(joints, 2.0), (m, 1.0)] {
            let scaled = Dispersion::new(&RunningBond, &params.scaled(lambda), &mat).unwrap();
            let ws = scaled.omega2(Model::Isc, Direction::radians(theta), xi / lambda).unwrap();
            for (x, y) in w.iter().zip(&ws) {
                prop_assert!((y * lambda.powf(power) - x).abs() <= 1e-10 * w[2], "{} vs {}", y * lambda.powf(power), x);
            }
        }
        // Rotating the whole packing by φ rotates the dispersion.
        let rotated = rotated_running_bond(phi);
        let base = Dispersion::new(&RunningBond, &RunningBond.default_params(), &Material::PAPER).unwrap();
        let turned = Dispersion::new(&rotated, &rotated.default_params(), &Material::PAPER).unwrap();
        let w0 = base.omega2(Model::Isc, Direction::radians(theta), xi).unwrap();
        let w1 = turned.omega2(Model::Isc, Direction::radians(theta + phi), xi).unwrap();
        for (x, y) in w0.iter().zip(&w1) {
            prop_assert!((x - y).abs() <= 1e-9 * w0[2], "{} vs {}", x, y);
        }
    }
}

/// A branch through ω² = 0 with a slope has an infinite group velocity there: the English
/// bond's under OC along 90°, which turns unstable at ξa = 1 (a = a2, the half course height,
/// as `dispersion` takes it along 90°). Where its ω² is
/// zero to rounding the solver gives no group velocity, not its slope over noise (−3.3e11 m/s
/// before); just before, a finite one; every other branch keeps its own.
#[test]
fn a_branch_through_zero_frequency_has_no_group_velocity_there() {
    let p = EnglishBond::packing();
    let params = p.default_params();
    let cell = p.cell(&params, &Material::PAPER).unwrap();
    let solver = BondDispersion::new(cell).unwrap();
    let dir = Direction::degrees(90.0);
    let xi = 1.0 / params.get("a2").unwrap();
    let point = solver.solve(Model::Oc, dir, xi).unwrap();
    let largest = point
        .branches
        .iter()
        .map(|b| b.omega2.abs())
        .fold(0.0, f64::max);
    let tiny = |w: f64| w.abs() <= 1e-12 * largest;
    let zero: Vec<_> = point.branches.iter().filter(|b| tiny(b.omega2)).collect();
    assert_eq!(
        zero.len(),
        1,
        "one branch at ω² = 0 to rounding: {:?}",
        point.branches
    );
    assert_eq!(zero[0].group_velocity, None, "{:?}", zero[0]);
    for b in point
        .branches
        .iter()
        .filter(|b| b.omega2 > 0.0 && !tiny(b.omega2))
    {
        assert!(b.group_velocity.is_some(), "{b:?}");
    }
    let speeds = solver.speeds_at(Model::Oc, dir.unit() * xi).unwrap();
    for (w, v) in speeds.omega2.iter().zip(&speeds.in_plane) {
        assert_eq!(
            v.is_none(),
            *w <= 0.0 || tiny(*w),
            "ω² {w:e}: in-plane speed {v:?}"
        );
    }
    let before = solver.solve(Model::Oc, dir, 0.99 * xi).unwrap();
    for b in before.branches.iter().filter(|b| b.omega2 > 0.0) {
        let v = b.group_velocity.expect("a stable branch's group velocity");
        assert!(v.iter().all(|x| x.is_finite() && x.abs() < 1e6), "{b:?}");
    }
}
