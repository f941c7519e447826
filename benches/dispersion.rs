//! Hot paths of the dispersion engine: characteristic-matrix assembly per model (compile-time
//! specialised against generic), the eigen-solve (2D and 3D), a full point with labels and
//! group velocities, and a sweep; a several-block cell (Flemish bond) compiled by `packing!`
//! against the interpreter. After divan's table, prints the specialised/generic and
//! compiled/interpreted ratios measured in the same run.

use continuumnize::bond::BondDispersion;
use continuumnize::nalgebra::{Matrix3, Matrix6, Vector3};
use continuumnize::packings::{
    FlemishBond, FlemishWall, MultiLeafWall, RunningBond, RunningBondWall,
};
use continuumnize::{
    AssemblyPath, CellPacking, Direction, Dispersion, EigenSolver, Material, Model, Packing,
    cubic_eigen, eigen,
};
use divan::black_box;
use std::time::Instant;

const MODELS: [Model; 5] = [
    Model::Oc,
    Model::SOC,
    Model::order_const(8),
    Model::order_const(16),
    Model::Isc,
];

fn solver(p: &'static dyn Packing, path: AssemblyPath) -> Dispersion<'static> {
    Dispersion::new(p, &p.default_params(), &Material::PAPER)
        .unwrap()
        .with_path(path)
}

fn xi() -> Vector3<f64> {
    Vector3::new(20.0, 15.0, 0.0)
}

#[divan::bench(args = MODELS)]
fn assemble_specialised(b: divan::Bencher, model: Model) {
    let s = solver(&RunningBond, AssemblyPath::Specialised);
    b.bench(|| {
        s.assemble2(black_box(model), black_box(&xi()), false)
            .unwrap()
    });
}

#[divan::bench(args = MODELS)]
fn assemble_generic(b: divan::Bencher, model: Model) {
    let s = solver(&RunningBond, AssemblyPath::Generic);
    b.bench(|| {
        s.assemble2(black_box(model), black_box(&xi()), false)
            .unwrap()
    });
}

#[divan::bench]
fn eigen_2d(b: divan::Bencher) {
    let s = solver(&RunningBond, AssemblyPath::Auto);
    let r = s.assemble2(Model::Isc, &xi(), false).unwrap().r;
    let m = s.discrete().dof_masses();
    let a: Matrix3<f64> = Matrix3::from_fn(|i, j| r[(i, j)] / (m[i] * m[j]).sqrt());
    b.bench(|| eigen::sym_eigen(black_box(&a)).unwrap());
}

#[divan::bench]
fn eigen_3d(b: divan::Bencher) {
    let s = solver(&MultiLeafWall, AssemblyPath::Auto);
    let r = s
        .assemble3(Model::Isc, &Vector3::new(20.0, 15.0, 5.0), false)
        .unwrap()
        .r;
    let m = s.discrete().dof_masses();
    let a: Matrix6<f64> = Matrix6::from_fn(|i, j| r[(i, j)] / (m[i] * m[j]).sqrt());
    b.bench(|| eigen::sym_eigen(black_box(&a)).unwrap());
}

/// Directions of the point benches: a general one (0.6 rad) and the x axis.
const DIRECTIONS: [&str; 2] = ["general", "0deg"];

fn theta_of(name: &str) -> f64 {
    if name == "0deg" { 0.0 } else { 0.6 }
}

/// Benches the ISC point at ξ = 25 rad/m along θ (rad) with every output (labels, shares,
/// modes, group velocities).
fn bench_point(b: divan::Bencher, s: &Dispersion, theta: f64) {
    b.bench(|| {
        s.solve(
            Model::Isc,
            Direction::radians(black_box(theta)),
            black_box(25.0),
        )
        .unwrap()
    });
}

/// A full point (labels, shares, modes, group velocities), specialised assembly.
#[divan::bench(args = DIRECTIONS)]
fn isc_point_2d_with_labels(b: divan::Bencher, dir: &str) {
    let s = solver(&RunningBond, AssemblyPath::Auto);
    bench_point(b, &s, theta_of(dir));
}

/// The same point through the generic (interpreted) assembly.
#[divan::bench]
fn isc_point_2d_generic_assembly(b: divan::Bencher) {
    let s = solver(&RunningBond, AssemblyPath::Generic);
    bench_point(b, &s, 0.6);
}

/// Pieces of a point, one by one: the direction's unit vector (one `sin_cos`).
#[divan::bench]
fn piece_direction_unit(b: divan::Bencher) {
    b.bench(|| Direction::radians(black_box(0.6)).unit());
}

/// Pieces: the specialised ISC assembly with the three gradients, as a point needs it.
#[divan::bench(args = DIRECTIONS)]
fn piece_assemble_isc_with_grad(b: divan::Bencher, dir: &str) {
    let s = solver(&RunningBond, AssemblyPath::Specialised);
    let k = Direction::radians(theta_of(dir)).unit() * 25.0;
    b.bench(|| s.assemble2(Model::Isc, black_box(&k), true).unwrap());
}

/// Pieces: the eigen-solve of the mass-scaled matrix of the point bench, per direction, and
/// of a strongly graded one (ξa = 3e-7).
#[divan::bench(args = ["general", "0deg", "graded"])]
fn piece_eigen_2d_of_point(b: divan::Bencher, dir: &str) {
    let s = solver(&RunningBond, AssemblyPath::Auto);
    let xi = if dir == "graded" { 1e-5 } else { 25.0 };
    let k = Direction::radians(theta_of(dir)).unit() * xi;
    let r = s.assemble2(Model::Isc, &k, false).unwrap().r;
    let m = s.discrete().dof_masses();
    let a: Matrix3<f64> = Matrix3::from_fn(|i, j| r[(i, j)] / (m[i] * m[j]).sqrt());
    b.bench(|| eigen::sym_eigen(black_box(&a)).unwrap());
}

/// The mass-scaled matrix of the point bench (or the graded one, ξ = 1e-5 rad/m).
fn point_matrix(dir: &str) -> Matrix3<f64> {
    let s = solver(&RunningBond, AssemblyPath::Auto);
    let xi = if dir == "graded" { 1e-5 } else { 25.0 };
    let k = Direction::radians(theta_of(dir)).unit() * xi;
    let r = s.assemble2(Model::Isc, &k, false).unwrap().r;
    let m = s.discrete().dof_masses();
    Matrix3::from_fn(|i, j| r[(i, j)] / (m[i] * m[j]).sqrt())
}

/// Pieces: the certified cubic alone on the same matrices as `piece_eigen_2d_of_point`.
#[divan::bench(args = ["general", "0deg", "graded"])]
fn piece_eigen_2d_certified(b: divan::Bencher, dir: &str) {
    let a = point_matrix(dir);
    assert!(cubic_eigen::certified3(&a).is_some(), "{dir} not certified");
    b.bench(|| cubic_eigen::certified3(black_box(&a)).unwrap());
}

/// Eight matrices of a sweep (0.6 rad, ξ = 20, 25, …, 55 rad/m).
fn eight_sweep_matrices() -> [Matrix3<f64>; 8] {
    let s = solver(&RunningBond, AssemblyPath::Auto);
    let m = s.discrete().dof_masses();
    std::array::from_fn(|l| {
        let k = Direction::radians(0.6).unit() * (20.0 + 5.0 * l as f64);
        let r = s.assemble2(Model::Isc, &k, false).unwrap().r;
        Matrix3::from_fn(|i, j| r[(i, j)] / (m[i] * m[j]).sqrt())
    })
}

/// The eight matrices' eigen-solves in vector lanes of `W` (`sym_eigen3_lanes`).
fn eight_in_lanes_of<const W: usize>(eight: &[Matrix3<f64>; 8]) {
    for group in eight.chunks_exact(W) {
        let group: &[Matrix3<f64>; W] = group.try_into().unwrap();
        black_box(cubic_eigen::sym_eigen3_lanes(black_box(group)));
    }
}

/// Pieces: the eigen-solves of eight sweep points, one by one (`sym_eigen3`), as two fours in
/// vector lanes (as `sweep` runs them) or as one eight.
#[divan::bench(args = ["one_by_one", "fours", "eight"])]
fn piece_eigen_2d_eight(b: divan::Bencher, how: &str) {
    let eight = eight_sweep_matrices();
    match how {
        "fours" => b.bench(|| eight_in_lanes_of::<4>(&eight)),
        "eight" => b.bench(|| eight_in_lanes_of::<8>(&eight)),
        _ => b.bench(|| black_box(&eight).each_ref().map(cubic_eigen::sym_eigen3)),
    }
}

/// Pieces: a matrix the certificate refuses (two close acoustic eigenvalues): the cubic, its
/// refusal and the Jacobi fallback, as a point pays them.
#[divan::bench]
fn piece_eigen_2d_forced_fallback(b: divan::Bencher) {
    // Translation block rotated by 45° so that no DOF decouples.
    let (t, o, c) = (0.955e-6, 0.045e-6, 0.212_132_034_355_964_26e-3);
    let a = Matrix3::new(t, o, c, o, t, c, c, c, 1.0);
    assert_eq!(
        cubic_eigen::sym_eigen3(&a).unwrap().1,
        cubic_eigen::EigenPath::Jacobi
    );
    b.bench(|| cubic_eigen::sym_eigen3(black_box(&a)).unwrap());
}

/// A full point written into a reused `Point` (`solve_into`: no allocation).
#[divan::bench(args = DIRECTIONS)]
fn isc_point_2d_into(b: divan::Bencher, dir: &str) {
    let s = solver(&RunningBond, AssemblyPath::Auto);
    let theta = theta_of(dir);
    let mut out = s.solve(Model::Isc, Direction::X, 1.0).unwrap();
    b.bench_local(|| {
        s.solve_into(
            Model::Isc,
            Direction::radians(black_box(theta)),
            black_box(25.0),
            &mut out,
        )
        .unwrap();
        black_box(&out);
    });
}

/// A full point with the Jacobi solver only (the path before the certified cubic).
#[divan::bench(args = DIRECTIONS)]
fn isc_point_2d_jacobi_only(b: divan::Bencher, dir: &str) {
    let s = solver(&RunningBond, AssemblyPath::Auto).with_solver(EigenSolver::Jacobi);
    bench_point(b, &s, theta_of(dir));
}

#[divan::bench(args = [AssemblyPath::Specialised, AssemblyPath::Generic])]
fn isc_omega2_2d(b: divan::Bencher, path: AssemblyPath) {
    let s = solver(&RunningBond, path);
    b.bench(|| {
        s.omega2(
            Model::Isc,
            Direction::radians(black_box(0.6)),
            black_box(25.0),
        )
        .unwrap()
    });
}

#[divan::bench]
fn isc_point_3d_with_labels(b: divan::Bencher) {
    let s = solver(&MultiLeafWall, AssemblyPath::Auto);
    bench_point(b, &s, 0.6);
}

/// The 3D point of a single leaf, whose flexural block is condensed (`runtime/src/plate.rs`).
#[divan::bench]
fn isc_point_3d_single_leaf(b: divan::Bencher) {
    let s = solver(&RunningBondWall, AssemblyPath::Auto);
    bench_point(b, &s, 0.6);
}

/// The 3D point with the Jacobi solver only (the 6×6 solve before the block split).
#[divan::bench]
fn isc_point_3d_jacobi_only(b: divan::Bencher) {
    let s = solver(&MultiLeafWall, AssemblyPath::Auto).with_solver(EigenSolver::Jacobi);
    bench_point(b, &s, 0.6);
}

/// The sweep of 301 points along θ = 0.6 rad (no DOF decouples: the certified cubic answers),
/// with the default solver (four points at a time, the cubic in lanes) and with Jacobi only
/// (point by point), into a reused buffer (`sweep_into`); and its 301 points solved one by one
/// (`solve`, untracked: the per-point path that the sweep batches).
#[divan::bench(args = ["auto", "reused", "jacobi", "one_by_one"])]
fn sweep_301_points_isc_general(b: divan::Bencher, which: &str) {
    let mut s = solver(&RunningBond, AssemblyPath::Auto);
    if which == "jacobi" {
        s = s.with_solver(EigenSolver::Jacobi);
    }
    let xis: Vec<f64> = (0..=300).map(|i| i as f64 * 1.5 / 300.0 / 0.03).collect();
    let dir = Direction::radians(0.6);
    if which == "reused" {
        let mut out = Vec::new();
        b.bench_local(|| {
            s.sweep_into(Model::Isc, dir, black_box(&xis), &mut out)
                .unwrap();
            black_box(&out);
        });
    } else if which == "one_by_one" {
        b.bench(|| {
            black_box(&xis)
                .iter()
                .map(|&xi| s.solve(Model::Isc, dir, xi).unwrap())
                .collect::<Vec<_>>()
        });
    } else {
        b.bench(|| s.sweep(Model::Isc, dir, black_box(&xis)).unwrap());
    }
}

/// A sweep of 301 points from ξ = 0 to the zone edge (ξa = 1.5) along x, tracked.
#[divan::bench]
fn sweep_301_points_isc(b: divan::Bencher) {
    let s = solver(&RunningBond, AssemblyPath::Auto);
    let xis: Vec<f64> = (0..=300).map(|i| i as f64 * 1.5 / 300.0 / 0.03).collect();
    b.bench(|| s.sweep(Model::Isc, Direction::X, black_box(&xis)).unwrap());
}

/// The same sweep with the Jacobi solver only.
#[divan::bench]
fn sweep_301_points_isc_jacobi_only(b: divan::Bencher) {
    let s = solver(&RunningBond, AssemblyPath::Auto).with_solver(EigenSolver::Jacobi);
    let xis: Vec<f64> = (0..=300).map(|i| i as f64 * 1.5 / 300.0 / 0.03).collect();
    b.bench(|| s.sweep(Model::Isc, Direction::X, black_box(&xis)).unwrap());
}

/// Median time per call, ns, over `rounds` rounds of `n` calls.
/// The Flemish bond's cell with its compiled code, or interpreted (the same description).
fn flemish(path: &str) -> BondDispersion {
    let p = FlemishBond::packing();
    let p = if path == "compiled" {
        p
    } else {
        CellPacking::new(p.description().clone())
    };
    BondDispersion::new(p.cell(&p.default_params(), &Material::PAPER).unwrap()).unwrap()
}

/// A several-block cell (Flemish bond, 6 × 6): the graded Bloch matrix with its gradient,
/// compiled by `packing!` or interpreted.
#[divan::bench(args = ["compiled", "interpreted"])]
fn cell_graded_with_grad(b: divan::Bencher, path: &str) {
    let d = flemish(path);
    let xi = Vector3::new(9.0, 6.0, 0.0);
    b.bench(|| d.bloch().graded(Model::Isc, black_box(&xi), true).unwrap());
}

/// A several-block point (Flemish bond): every band, labels and group velocities.
#[divan::bench(args = ["compiled", "interpreted"])]
fn cell_point(b: divan::Bencher, path: &str) {
    let d = flemish(path);
    b.bench(|| {
        d.solve(Model::Isc, Direction::radians(0.6), black_box(15.0))
            .unwrap()
    });
}

/// A several-block 3D point (the Flemish wall, 18 DOFs, in-plane ξ: its flexural column
/// condensed, `runtime/src/bond/plate.rs`, under both models), under ISC and order 8.
#[divan::bench(args = ["isc", "order8"])]
fn cell_point_wall(b: divan::Bencher, model: &str) {
    let p = FlemishWall::packing();
    let d = BondDispersion::new(p.cell(&p.default_params(), &Material::PAPER).unwrap()).unwrap();
    let model = if model == "isc" {
        Model::Isc
    } else {
        Model::order_const(8)
    };
    b.bench(|| {
        d.solve(model, Direction::radians(0.6), black_box(15.0))
            .unwrap()
    });
}

fn median_ns(mut f: impl FnMut(), n: u32, rounds: usize) -> f64 {
    let mut times: Vec<f64> = (0..rounds)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..n {
                f();
            }
            t.elapsed().as_nanos() as f64 / n as f64
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[rounds / 2]
}

fn main() {
    divan::main();
    println!(
        "\nSpecialised (packing!) against generic assembly, same run, median of 15 × 20000 calls:"
    );
    println!(
        "{:<10} {:>14} {:>12} {:>8}",
        "model", "specialised ns", "generic ns", "ratio"
    );
    let (fast, slow) = (
        solver(&RunningBond, AssemblyPath::Specialised),
        solver(&RunningBond, AssemblyPath::Generic),
    );
    for model in MODELS {
        let a = median_ns(
            || {
                black_box(fast.assemble2(model, &black_box(xi()), true).unwrap());
            },
            20000,
            15,
        );
        let g = median_ns(
            || {
                black_box(slow.assemble2(model, &black_box(xi()), true).unwrap());
            },
            20000,
            15,
        );
        println!(
            "{:<10} {:>14.1} {:>12.1} {:>7.2}×",
            model.to_string(),
            a,
            g,
            g / a
        );
    }
    let p = median_ns(
        || {
            black_box(
                fast.solve(Model::Isc, Direction::radians(0.6), black_box(25.0))
                    .unwrap(),
            );
        },
        20000,
        15,
    );
    let q = median_ns(
        || {
            black_box(
                slow.solve(Model::Isc, Direction::radians(0.6), black_box(25.0))
                    .unwrap(),
            );
        },
        20000,
        15,
    );
    println!(
        "2D ISC point with labels and group velocities: specialised {p:.1} ns, generic {q:.1} ns ({:.2}×); target ≤ 150 ns (issue 14)",
        q / p
    );
    let jac = solver(&RunningBond, AssemblyPath::Specialised).with_solver(EigenSolver::Jacobi);
    for (name, theta) in [("general", 0.6), ("0deg", 0.0)] {
        let f = median_ns(
            || {
                black_box(
                    fast.solve(Model::Isc, Direction::radians(theta), black_box(25.0))
                        .unwrap(),
                );
            },
            20000,
            15,
        );
        let j = median_ns(
            || {
                black_box(
                    jac.solve(Model::Isc, Direction::radians(theta), black_box(25.0))
                        .unwrap(),
                );
            },
            20000,
            15,
        );
        println!(
            "2D ISC point ({name}): certified fast path {f:.1} ns, Jacobi only {j:.1} ns ({:.2}×)",
            j / f
        );
    }
    for (name, g) in [
        ("general", "general"),
        ("0deg", "0deg"),
        ("graded", "graded"),
    ] {
        let a = point_matrix(g);
        let f = median_ns(
            || {
                black_box(cubic_eigen::certified3(black_box(&a)));
            },
            20000,
            15,
        );
        let j = median_ns(
            || {
                black_box(eigen::sym_eigen(black_box(&a)).unwrap());
            },
            20000,
            15,
        );
        println!(
            "3×3 eigen-solve ({name}): certified cubic {f:.1} ns, Jacobi {j:.1} ns ({:.2}×)",
            j / f
        );
    }
    let eight = eight_sweep_matrices();
    let one = median_ns(
        || {
            let _ = black_box(black_box(&eight).each_ref().map(cubic_eigen::sym_eigen3));
        },
        20000,
        15,
    );
    let fours = median_ns(|| eight_in_lanes_of::<4>(&eight), 20000, 15);
    let lanes = median_ns(|| eight_in_lanes_of::<8>(&eight), 20000, 15);
    println!(
        "Eight sweep points' 3×3 eigen-solves: one by one {one:.1} ns, as two fours in lanes {fours:.1} ns ({:.2}×), as one eight {lanes:.1} ns ({:.2}×)",
        one / fours,
        one / lanes
    );
    let xis: Vec<f64> = (0..=300).map(|i| i as f64 * 1.5 / 300.0 / 0.03).collect();
    let general = Direction::radians(0.6);
    let sweep_of = |d: &Dispersion| {
        median_ns(
            || {
                black_box(d.sweep(Model::Isc, general, black_box(&xis)).unwrap());
            },
            200,
            15,
        )
    };
    let (sf, sj) = (sweep_of(&fast), sweep_of(&jac));
    let so = median_ns(
        || {
            for &xi in black_box(&xis) {
                black_box(fast.solve(Model::Isc, general, xi).unwrap());
            }
        },
        200,
        15,
    );
    let mut reuse = Vec::new();
    let sr = median_ns(
        || {
            fast.sweep_into(Model::Isc, general, black_box(&xis), &mut reuse)
                .unwrap();
            black_box(&reuse);
        },
        200,
        15,
    );
    println!(
        "Sweep of 301 points along 0.6 rad: {:.1} µs (four at a time, the cubic in lanes), {:.1} µs into a reused buffer ({:.2}×); its points one by one {:.1} µs ({:.2}×); Jacobi only {:.1} µs ({:.2}×); target ≤ 40 µs",
        sf / 1e3,
        sr / 1e3,
        sf / sr,
        so / 1e3,
        so / sf,
        sj / 1e3,
        sj / sf
    );
    let (c, i) = (flemish("compiled"), flemish("interpreted"));
    let xi = Vector3::new(9.0, 6.0, 0.0);
    let gc = median_ns(
        || {
            black_box(c.bloch().graded(Model::Isc, black_box(&xi), true).unwrap());
        },
        5000,
        15,
    );
    let gi = median_ns(
        || {
            black_box(i.bloch().graded(Model::Isc, black_box(&xi), true).unwrap());
        },
        5000,
        15,
    );
    let pc = median_ns(
        || {
            black_box(
                c.solve(Model::Isc, Direction::radians(0.6), black_box(15.0))
                    .unwrap(),
            );
        },
        2000,
        15,
    );
    let pi = median_ns(
        || {
            black_box(
                i.solve(Model::Isc, Direction::radians(0.6), black_box(15.0))
                    .unwrap(),
            );
        },
        2000,
        15,
    );
    println!(
        "Flemish bond (2 blocks, 6 × 6), ISC: graded matrix with gradient compiled {gc:.0} ns, interpreted {gi:.0} ns ({:.2}×); point with labels compiled {pc:.0} ns, interpreted {pi:.0} ns ({:.2}×)",
        gi / gc,
        pi / pc
    );
}
