//! The certified fast eigen-solve against the Jacobi-only solver: every built-in one-block
//! packing (2D, with extreme aspect and stiffness ratios of the running bond; 3D walls from
//! ξa = 1e-3), every model, ξa from 1e-8 to beyond the zone edge, many directions. Where the fast path answers,
//! ω² agrees to 1e-10 relative and the group velocity, shares and modes to about the same
//! level; the fallback is taken near crossings and at ξ = 0.

use continuumnize::packings::{
    MultiLeafWall, RunningBond, RunningBondWall, RunningBondWeakHead, StackBond,
};
use continuumnize::{
    Direction, Dispersion, EigenPath, EigenSolver, Material, Model, Packing, Params, Point,
};

const MODELS: [Model; 6] = [
    Model::Isc,
    Model::Oc,
    Model::SOC,
    Model::order_const(4),
    Model::order_const(8),
    Model::order_const(24),
];

const THETAS: [f64; 8] = [
    0.0,
    0.1,
    0.3,
    0.6,
    std::f64::consts::FRAC_PI_4,
    1.0,
    std::f64::consts::FRAC_PI_2,
    2.5,
];

/// ξa (`a` the longest lever arm, a₁ for the running bond): 30 points log-spaced on
/// [1e-8, 1] and 40 linear on (1, 7], beyond the zone edge in every direction (ξa₁ = π/2
/// along x, ξa₂ = π/2 along y, a₁ = 2a₂ at the defaults).
fn xias() -> Vec<f64> {
    let mut v: Vec<f64> = (0..30)
        .map(|i| 10f64.powf(-8.0 + 8.0 * i as f64 / 29.0))
        .collect();
    v.extend((1..=40).map(|i| 1.0 + 6.0 * i as f64 / 40.0));
    v
}

/// Sorted by ω² (both solvers return ascending ω², the sort only guards ties).
fn sorted(p: &Point) -> Vec<&continuumnize::Branch> {
    let mut b: Vec<_> = p.branches.iter().collect();
    b.sort_by(|x, y| x.omega2.total_cmp(&y.omega2));
    b
}

#[derive(Default)]
struct Worst {
    omega2: f64,
    velocity: f64,
    shares: f64,
    mode: f64,
    /// Where the shares differ most.
    shares_at: String,
    fast: usize,
    total: usize,
}

fn compare(
    p: &dyn Packing,
    params: &Params,
    m: &Material,
    tol: f64,
    min_xia: f64,
    worst: &mut Worst,
) {
    let fast = Dispersion::new(p, params, m).unwrap();
    let jacobi = Dispersion::new(p, params, m)
        .unwrap()
        .with_solver(EigenSolver::Jacobi);
    let a = fast.discrete().max_r();
    for model in MODELS {
        for theta in THETAS {
            let dir = Direction::radians(theta);
            for xia in xias().into_iter().filter(|x| *x >= min_xia) {
                let xi = xia / a;
                let path = fast.eigen_path(model, dir, xi).unwrap();
                worst.total += 1;
                if path != EigenPath::Fast {
                    continue;
                }
                worst.fast += 1;
                let (f, j) = (
                    fast.solve(model, dir, xi).unwrap(),
                    jacobi.solve(model, dir, xi).unwrap(),
                );
                let scale = sorted(&j)
                    .iter()
                    .map(|b| b.omega2.abs())
                    .fold(0.0, f64::max);
                for (bf, bj) in sorted(&f).into_iter().zip(sorted(&j)) {
                    let e = ((bf.omega2 - bj.omega2) / bj.omega2).abs();
                    assert!(
                        e <= tol,
                        "{model} θ = {theta} ξa = {xia:e}: ω² {} vs {} ({e:e})",
                        bf.omega2,
                        bj.omega2
                    );
                    worst.omega2 = worst.omega2.max(e);
                    assert_eq!(bf.label, bj.label, "{model} θ = {theta} ξa = {xia:e}");
                    assert_eq!(bf.status, bj.status);
                    for (x, y) in bf.shares.iter().zip(&bj.shares) {
                        if (x - y).abs() > worst.shares {
                            worst.shares = (x - y).abs();
                            worst.shares_at = format!(
                                "{} {model} θ = {theta} ξa = {xia:e}",
                                p.description().name
                            );
                        }
                    }
                    let overlap: f64 = bf.y.iter().zip(bj.y.iter()).map(|(x, y)| x * y).sum();
                    worst.mode = worst.mode.max(1.0 - overlap);
                    match (bf.group_velocity, bj.group_velocity) {
                        (Some(vf), Some(vj)) => {
                            let norm = vj.iter().map(|x| x * x).sum::<f64>().sqrt();
                            let diff = vf
                                .iter()
                                .zip(&vj)
                                .map(|(x, y)| (x - y) * (x - y))
                                .sum::<f64>()
                                .sqrt();
                            if norm > 0.0 {
                                worst.velocity = worst.velocity.max(diff / norm);
                            }
                        }
                        (None, None) => {}
                        other => panic!("{model} θ = {theta} ξa = {xia:e}: {other:?} ({scale})"),
                    }
                }
            }
        }
    }
}

#[test]
fn the_fast_path_agrees_with_jacobi_on_every_one_block_packing_and_model() {
    let mut worst = Worst::default();
    let mat = Material::PAPER;
    for p in [
        &RunningBond as &dyn Packing,
        &StackBond,
        &RunningBondWeakHead,
    ] {
        compare(p, &p.default_params(), &mat, 1e-10, 0.0, &mut worst);
    }
    // Extreme aspect and stiffness ratios of the running bond.
    for (ratio, hk) in [
        (0.05, 1.0),
        (20.0, 1.0),
        (1.0, 1e-4),
        (1.0, 10.0),
        (20.0, 1e-4),
    ] {
        let mut params = RunningBond.default_params();
        let a1 = params.get("a1").unwrap();
        params.set("a2", a1 * ratio).unwrap();
        let m = Material {
            h: mat.k * hk,
            ..mat
        };
        compare(&RunningBond, &params, &m, 1e-10, 0.0, &mut worst);
    }
    // Shares to 1e-8: the worst (1.5e-9) is order 4 at ξa = 6.25, far beyond the zone, where
    // the truncated model's eigenvectors are determined only to ε·κ/gap by either solver.
    report("2D", &worst, 1e-8);
    // 3D walls, in-plane ξ: two decoupled 3×3 blocks (a single leaf's out-of-plane one
    // condensed, `runtime/src/plate.rs`). The plain 6×6 Jacobi solve's flexural error grows
    // like ε/(ξa)² (README, Accuracy), so the comparison starts at ξa = 1e-3, with 1e-9 on ω²
    // and 1e-8 on the shares.
    let mut worst = Worst::default();
    for p in [&RunningBondWall as &dyn Packing, &MultiLeafWall] {
        compare(p, &p.default_params(), &mat, 1e-9, 1e-3, &mut worst);
    }
    report("3D", &worst, 1e-8);
}

fn report(what: &str, worst: &Worst, shares: f64) {
    eprintln!(
        "{what}: fast path on {} of {} points; worst against Jacobi: ω² {:.1e}, group velocity {:.1e}, shares {:.1e} ({}), mode {:.1e}",
        worst.fast,
        worst.total,
        worst.omega2,
        worst.velocity,
        worst.shares,
        worst.shares_at,
        worst.mode
    );
    assert!(
        worst.fast * 2 >= worst.total,
        "{what}: the fast path is rarely taken"
    );
    assert!(
        worst.velocity <= 1e-9,
        "{what}: group velocity {:e}",
        worst.velocity
    );
    assert!(worst.shares <= shares, "{what}: shares {:e}", worst.shares);
    assert!(worst.mode <= 1e-12, "{what}: mode {:e}", worst.mode);
}
