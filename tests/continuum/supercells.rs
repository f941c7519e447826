//! The running bond declared as a supercell of 2 and of 4 bricks (TOML, several-block form:
//! tests/data/running-bond-{2,4}.toml) is the same packing as the one-block running bond:
//! its ISC spectrum is the folded one-block spectrum, its long-wave velocities and spin
//! frequency are the one-block ones.
//!
//! # Truncated models do not fold
//! Take the one-block Bloch mode at ξ + G (G a supercell reciprocal vector): on the supercell
//! it is U_b = U e^{iG·x_b}. A contact from block i to block j at offset R has the same
//! centroid-to-centroid d = x_j + R − x_i in both declarations (it is the physical separation),
//! and e^{iG·x_j} = e^{iG·x_i} e^{iG·d} (G·R ∈ 2πℤ). Every brick of the running bond sees the
//! same contacts, so each class G (modulo the one-block reciprocal lattice) is an invariant
//! subspace of the supercell's H(ξ), and on it the supercell's model of order N acts as
//!
//! ```text
//! H_G(ξ) = Σ_γ [ k^{ii} + k^{jj} + e^{iG·d} T_N(ξ·d) k^{ij} + e^{−iG·d} T̄_N(ξ·d) k^{ji} ]
//! ```
//!
//! (T_N the degree-N Taylor polynomial of e^{iy}; OC: the lever–lever part at degree 0),
//! while the one-block model at ξ + G has T_N((ξ + G)·d). These agree for ISC (T = exp), and
//! for G = 0; for G ≠ 0 some d has G·d ∉ 2πℤ and T_N(y + G·d) ≠ e^{iG·d} T_N(y). So, tested
//! below for SOC, OC and order 4:
//! - the supercell's truncated spectrum at ξ is the one-block truncated spectrum at ξ (the
//!   in-phase class G = 0, exactly) together with the eigenvalues of H_G(ξ) for G ≠ 0;
//! - it is NOT the one-block truncated spectrum folded (ξ + G): at ξa1 = 0.5 they differ by
//!   far more than rounding;
//! - both converge to the same long-wave limit: T_N(0) = 1, so at ξ = 0 every model of the
//!   supercell is its ISC (= the one-block ISC folded), and the difference from ISC vanishes
//!   as ξ → 0 (the acoustic branches are the one-block model's, which shares the long-wave
//!   limit) — but OC's folded optical branches of the 4-block supercell only linearly in ξ
//!   (its lever–lever phase is taken at degree 0; see the test).

use crate::bond_lattice;
use continuumnize::bond::{
    Bloch, BlochPhase, BondDispersion, Cell, hermitian_eigen, long_waves, optical_frequencies,
};
use continuumnize::nalgebra::{Complex, DMatrix, Matrix3, Vector3};
use continuumnize::packings::{RunningBond, TOML_TWINS};
use continuumnize::spec::ir::Weight;
use continuumnize::velocities;
use continuumnize::{
    AnyPacking, CellPacking, Direction, Discrete, Dispersion, Material, Model, Packing,
    packing_file,
};
use std::f64::consts::PI;
use std::path::Path;

type V2 = [f64; 2];

const TWO: &str = include_str!("../data/running-bond-2.toml");
const FOUR: &str = include_str!("../data/running-bond-4.toml");

fn load(text: &str, name: &str) -> CellPacking {
    match packing_file::from_str_any(text, Path::new(name)).unwrap() {
        AnyPacking::Cell(c) => c,
        AnyPacking::Block(_) => panic!("{name}: lowered to one block"),
    }
}

fn supercells() -> Vec<(CellPacking, Cell)> {
    [(TWO, "running-bond-2.toml"), (FOUR, "running-bond-4.toml")]
        .iter()
        .map(|(text, name)| {
            let p = load(text, name);
            let cell = p.cell(&p.default_params(), &Material::PAPER).unwrap();
            (p, cell)
        })
        .collect()
}

fn one_block() -> Discrete {
    RunningBond
        .checked_discrete(&RunningBond.default_params(), &Material::PAPER)
        .unwrap()
}

fn a1() -> f64 {
    RunningBond.default_params().get("a1").unwrap()
}

/// Reciprocal vectors: G_i·L_j = 2π δ_ij.
fn reciprocal(l: [V2; 2]) -> [V2; 2] {
    let [a, b] = l;
    let det = a[0] * b[1] - a[1] * b[0];
    [
        [2.0 * PI * b[1] / det, -2.0 * PI * b[0] / det],
        [-2.0 * PI * a[1] / det, 2.0 * PI * a[0] / det],
    ]
}

/// The supercell's reciprocal vectors distinct modulo the one-block reciprocal lattice (0
/// first): one per block of the supercell.
fn folds(cell: &Cell, one: [V2; 2]) -> Vec<V2> {
    let g = reciprocal([
        [cell.lattice[0].x, cell.lattice[0].y],
        [cell.lattice[1].x, cell.lattice[1].y],
    ]);
    let same = |p: V2, q: V2| {
        one.iter().all(|l| {
            let c = ((p[0] - q[0]) * l[0] + (p[1] - q[1]) * l[1]) / (2.0 * PI);
            (c - c.round()).abs() < 1e-9
        })
    };
    let mut out: Vec<V2> = Vec::new();
    for n1 in 0..4 {
        for n2 in 0..4 {
            let v = [
                f64::from(n1) * g[0][0] + f64::from(n2) * g[1][0],
                f64::from(n1) * g[0][1] + f64::from(n2) * g[1][1],
            ];
            if !out.iter().any(|q| same(v, *q)) {
                out.push(v);
            }
        }
    }
    assert_eq!(out.len(), cell.blocks.len(), "index of the supercell");
    out
}

/// The one-block lattice: (2a1, 0), (a1, 2a2), the 2r of head and bed_right.
fn one_lattice(d: &Discrete) -> [V2; 2] {
    let l = Cell::from_discrete(d).lattice;
    [[l[0].x, l[0].y], [l[1].x, l[1].y]]
}

/// ω² of the one-block engine at the wave vector v, ascending.
fn one_at(solver: &Dispersion, model: Model, v: V2) -> Vec<f64> {
    let xi = v[0].hypot(v[1]);
    solver
        .omega2(model, Direction::radians(v[1].atan2(v[0])), xi)
        .unwrap()
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

/// Max relative difference of two sorted lists, each entry against its own magnitude.
fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| ((x - y) / y).abs())
        .fold(0.0, f64::max)
}

/// The wave vectors tested: ξa1 from 1e-6 to 3 in general directions.
fn wave_vectors() -> Vec<V2> {
    let mut out = Vec::new();
    for xa in [1e-6, 1e-3, 0.1, 0.5, 1.2, 3.0] {
        for theta in [0.0, 0.3, 1.1, PI / 2.0, 2.5] {
            let xi = xa / a1();
            out.push([xi * f64::cos(theta), xi * f64::sin(theta)]);
        }
    }
    out
}

#[test]
fn the_supercells_load_as_cells_with_every_joint_declared() {
    let d = one_block();
    for (p, cell) in supercells() {
        let nb = cell.blocks.len();
        assert_eq!(cell.contacts.len(), 3 * nb, "{}", cell.name);
        assert!((cell.volume - nb as f64 * d.volume).abs() <= 1e-15 * cell.volume);
        assert!((cell.total_mass() - nb as f64 * d.mass).abs() <= 1e-15 * d.mass);
        // The shared-edge finder of bond_lattice finds exactly the declared faces, and the
        // supercell's ISC is its periodic lattice's spectrum.
        let (rel, rigid) = bond_lattice::compare(&bond_lattice::several(&p), Model::Isc, [3, 4]);
        assert!(
            rel <= 1e-10 && rigid <= 1e-12,
            "{}: {rel:e} {rigid:e}",
            cell.name
        );
    }
}

#[test]
fn isc_of_the_supercells_is_the_folded_one_block_spectrum() {
    let d = one_block();
    let one = Dispersion::new(
        &RunningBond,
        &RunningBond.default_params(),
        &Material::PAPER,
    )
    .unwrap();
    let l0 = one_lattice(&d);
    for (_, cell) in supercells() {
        let g = folds(&cell, l0);
        let sc = BondDispersion::new(cell.clone()).unwrap();
        let mut worst = 0.0f64;
        for v in wave_vectors() {
            let got = sc
                .solve_at(Model::Isc, Vector3::new(v[0], v[1], 0.0))
                .unwrap()
                .branches
                .iter()
                .map(|b| b.omega2)
                .collect();
            let want = g
                .iter()
                .flat_map(|gv| one_at(&one, Model::Isc, [v[0] + gv[0], v[1] + gv[1]]))
                .collect();
            let err = max_rel(&sorted(got), &sorted(want));
            assert!(err <= 1e-10, "{} at ξ = {v:?}: {err:e}", cell.name);
            worst = worst.max(err);
        }
        eprintln!("{}: ISC folding, max relative {worst:.2e}", cell.name);
    }
}

/// The eigenvalues of H_G(ξ) (module doc): the one-block contact blocks with each phase
/// e^{iG·d} T_N(ξ·d), mass-normalised.
fn phase_shifted(bloch: &Bloch, model: Model, xi: V2, g: V2) -> Vec<f64> {
    let n = bloch.masses.len();
    let mut h = DMatrix::<Complex<f64>>::zeros(n, n);
    let real = |m: &DMatrix<f64>| m.map(|x| Complex::new(x, 0.0));
    for c in &bloch.contacts {
        let y = xi[0] * c.d.x + xi[1] * c.d.y;
        let shift = Complex::from_polar(1.0, g[0] * c.d.x + g[1] * c.d.y);
        h += real(&c.k_ii) + real(&c.k_jj);
        for (m, weight) in [(&c.k_ij_rest, Weight::Uu), (&c.k_ij_lever, Weight::Bar)] {
            let psi = BlochPhase::at(y, model.truncation(weight)).psi;
            let phi = shift * (Complex::new(1.0, 0.0) + psi);
            h += real(m) * phi + real(&m.transpose()) * phi.conj();
        }
    }
    let s: Vec<f64> = bloch.masses.iter().map(|m| 1.0 / m.sqrt()).collect();
    let a = DMatrix::from_fn(n, n, |i, j| h[(i, j)] * (s[i] * s[j]));
    hermitian_eigen(&a, false).unwrap().values
}

#[test]
fn truncated_models_of_the_supercells_fold_only_their_in_phase_class() {
    let d = one_block();
    let one = Dispersion::new(
        &RunningBond,
        &RunningBond.default_params(),
        &Material::PAPER,
    )
    .unwrap();
    let bloch = Bloch::new(&Cell::from_discrete(&d)).unwrap();
    let l0 = one_lattice(&d);
    for (_, cell) in supercells() {
        let g = folds(&cell, l0);
        let sc = BondDispersion::new(cell.clone()).unwrap();
        for model in [Model::SOC, Model::Oc, Model::order(4).unwrap()] {
            let (mut exact, mut folded_05) = (0.0f64, 0.0f64);
            for v in wave_vectors() {
                let xi = v[0].hypot(v[1]);
                let dir = Direction::radians(v[1].atan2(v[0]));
                let got = sorted(sc.omega2(model, dir, xi).unwrap());
                // The in-phase class is the one-block model at ξ; the others are H_G(ξ).
                let mut want = one_at(&one, model, v);
                for gv in &g[1..] {
                    want.extend(phase_shifted(&bloch, model, v, *gv));
                }
                let want = sorted(want);
                let top = want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                // Relative to each value (a truncated ω² may cross zero: floor 1e-12 × top).
                let err = got
                    .iter()
                    .zip(&want)
                    .map(|(x, y)| (x - y).abs() / y.abs().max(1e-12 * top))
                    .fold(0.0, f64::max);
                assert!(err <= 1e-10, "{} {model} at {v:?}: {err:e}", cell.name);
                exact = exact.max(err);
                if (xi * a1() - 0.5).abs() < 1e-12 {
                    let folded = sorted(
                        g.iter()
                            .flat_map(|gv| one_at(&one, model, [v[0] + gv[0], v[1] + gv[1]]))
                            .collect(),
                    );
                    folded_05 = folded_05.max(
                        got.iter()
                            .zip(&folded)
                            .map(|(x, y)| (x - y).abs() / top)
                            .fold(0.0, f64::max),
                    );
                }
            }
            eprintln!(
                "{} {model}: in-phase ∪ H_G max relative {exact:.2e}; vs the one-block model \
                 folded at ξa1 = 0.5: {folded_05:.2e} of the largest ω²",
                cell.name
            );
            assert!(folded_05 > 1e-2, "{} {model}: {folded_05:e}", cell.name);
        }
    }
}

#[test]
fn truncated_models_of_the_supercells_tend_to_isc_in_the_long_wave_limit() {
    // The rate p of max|ω²_model/ω²_ISC − 1| ∝ (ξa1)^p. The acoustic branches (class G = 0,
    // the one-block model) give p = 2 for SOC and OC, 4 for order 4. The folded optical
    // branches carry e^{iG·d} T_N(ξ·d) against e^{iG·d} e^{iξ·d}: O(y^{N+1}) for order N, but
    // OC's lever–lever term is taken at degree 0, so it carries Re e^{iG·d} against
    // Re e^{iG·d}(1 + iy + …): a first-order error −y sin(G·d). In the 2-block supercell
    // G·d ∈ {0, π} (sin = 0, and p = 2 survives); the 4-block has G·d = ±π/2, and its OC
    // converges only linearly (measured 6.5e-3 at ξa1 = 1e-2, 6.5e-4 at 1e-3).
    for (_, cell) in supercells() {
        let sc = BondDispersion::new(cell.clone()).unwrap();
        let dir = Direction::radians(0.7);
        let diff = |model: Model, xa: f64| {
            let xi = xa / a1();
            let isc = sc.omega2(Model::Isc, dir, xi).unwrap();
            let m = sc.omega2(model, dir, xi).unwrap();
            max_rel(&m, &isc)
        };
        let four = cell.blocks.len() == 4;
        for (model, rate) in [
            (Model::SOC, 2.0),
            (Model::Oc, if four { 1.0 } else { 2.0 }),
            (Model::order(4).unwrap(), 4.0),
        ] {
            // ξ = 0: T_N(0) = 1, every model is ISC exactly (the two rigid modes aside).
            let at_zero = max_rel(
                &sc.omega2(model, dir, 0.0).unwrap()[2..],
                &sc.omega2(Model::Isc, dir, 0.0).unwrap()[2..],
            );
            let (coarse, fine) = (diff(model, 1e-2), diff(model, 1e-3));
            let p = (coarse / fine).log10();
            eprintln!(
                "{} {model}: vs ISC at ξa1 = 0: {at_zero:.1e}, 1e-2: {coarse:.2e}, 1e-3: \
                 {fine:.2e}, rate {p:.3}",
                cell.name
            );
            assert!(at_zero <= 1e-14, "{at_zero:e}");
            assert!((p - rate).abs() < 0.1, "{} {model}: rate {p}", cell.name);
        }
    }
}

#[test]
fn long_waves_of_the_supercells_are_the_one_block_ones() {
    let d = one_block();
    let spin = velocities::spin_frequency(&d);
    for (_, cell) in supercells() {
        let mut worst = 0.0f64;
        for deg in [0.0, 30.0, 90.0] {
            let dir = Direction::degrees(deg);
            let got = long_waves(&cell, dir).unwrap();
            let want = velocities::long_waves(&d, dir).unwrap();
            assert_eq!(got.len(), want.len());
            for (a, b) in got.iter().zip(&want) {
                assert_eq!(a.label, b.label, "{} at {deg}°", cell.name);
                let err = ((a.velocity - b.velocity) / b.velocity).abs();
                assert!(err <= 1e-12, "{} {} at {deg}°: {err:e}", cell.name, a.label);
                worst = worst.max(err);
            }
        }
        let optical = optical_frequencies(&cell).unwrap();
        let nearest = optical
            .iter()
            .map(|(w, _)| ((w - spin) / spin).abs())
            .fold(f64::INFINITY, f64::min);
        eprintln!(
            "{}: velocities max relative {worst:.2e}; spin frequency {spin:.6e} rad/s within \
             {nearest:.2e}",
            cell.name
        );
        assert!(nearest <= 1e-12, "{}: {nearest:e}", cell.name);
    }
}

#[test]
fn the_optical_frequencies_of_the_supercells_are_the_one_block_isc_at_the_folds() {
    // At ξ = 0 the supercell's optical branches are the one-block ISC at ξ = G (every fold),
    // the spin (G = 0) among them.
    let d = one_block();
    let one = Dispersion::new(
        &RunningBond,
        &RunningBond.default_params(),
        &Material::PAPER,
    )
    .unwrap();
    for (_, cell) in supercells() {
        let got = sorted(
            optical_frequencies(&cell)
                .unwrap()
                .iter()
                .map(|(w, _)| w * w)
                .collect(),
        );
        let want = sorted(
            folds(&cell, one_lattice(&d))
                .iter()
                .flat_map(|g| one_at(&one, Model::Isc, *g))
                .collect(),
        );
        // The one-block list has the two rigid translations (G = 0) first.
        assert!(want[0].abs() <= 1e-12 * want[want.len() - 1] && want[1].abs() <= 1e-12 * want[2]);
        let err = max_rel(&got, &want[2..]);
        eprintln!("{}: optical ω² max relative {err:.2e}", cell.name);
        assert!(err <= 1e-10, "{}: {err:e}", cell.name);
    }
}

/// The running bond declared in TOML in the several-block form: one cuboid, the lattice, every
/// face midway (no `at`).
const ONE_AS_CELL: &str = r#"
name = "running-bond"
dim = 2
lattice = [["2*a1", "0"], ["a1", "2*a2"]]
[params]
a1 = 0.03
a2 = 0.015
b = 0.02
[[blocks]]
name = "brick"
cuboid = ["a1", "a2", "b"]
at = ["0", "0"]
[[contact]]
name = "head"
from = "brick"
to = "brick"
cell = [1, 0]
n = ["1", "0"]
t = ["0", "1"]
half = ["a2", "b"]
[[contact]]
name = "bed_right"
from = "brick"
to = "brick"
cell = [0, 1]
n = ["0", "1"]
t = ["-1", "0"]
half = ["a1/2", "b"]
[[contact]]
name = "bed_left"
from = "brick"
to = "brick"
cell = [-1, 1]
n = ["0", "1"]
t = ["-1", "0"]
half = ["a1/2", "b"]
"#;

/// Largest relative difference of two matrices' entries, against the largest entry.
fn rel_matrix(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    (a - b).abs().max() / b.abs().max()
}

#[test]
fn a_one_block_toml_cell_declaration_is_lowered_to_the_running_bond() {
    // twins.rs checks the packing! form of this declaration to 1e-12; here the TOML form. The
    // lowering is bit for bit: the same Discrete as the one-block TOML twin. Against the
    // generated code of `RunningBond` it is not bit for bit: the generated polynomials round
    // differently (measured: 1 ulp in J_yy and in K̿_zz), so that comparison is to 4 ε.
    let AnyPacking::Block(p) =
        packing_file::from_str_any(ONE_AS_CELL, Path::new("one-as-cell.toml")).unwrap()
    else {
        panic!("not lowered to the one-block engine");
    };
    let twin = TOML_TWINS
        .iter()
        .find(|(n, _)| *n == "running-bond")
        .unwrap()
        .1;
    let twin = packing_file::from_str(twin, Path::new("running-bond.toml")).unwrap();
    assert_eq!(p.description().contacts, twin.description().contacts);
    assert_eq!(p.description().block, twin.description().block);
    let params = p.default_params();
    assert_eq!(params, RunningBond.default_params());
    let m = Material::PAPER;
    let (lowered, generated) = (p.discrete(&params, &m), RunningBond.discrete(&params, &m));
    assert_eq!(lowered, twin.discrete(&params, &m));
    let mut worst = ((lowered.inertia - generated.inertia).abs().max()) / generated.inertia.max();
    assert_eq!(lowered.contacts.len(), generated.contacts.len());
    for (a, b) in lowered.contacts.iter().zip(&generated.contacts) {
        assert_eq!((&a.name, a.r, a.frame), (&b.name, b.r, b.frame));
        for (x, y) in [
            (a.k, b.k),
            (a.k_hat, b.k_hat),
            (a.k_bar, b.k_bar),
            (a.k_bbar, b.k_bbar),
        ] {
            worst = worst.max(rel_matrix(&x, &y));
        }
    }
    assert_eq!(
        (lowered.volume, lowered.mass),
        (generated.volume, generated.mass)
    );
    eprintln!("lowered vs generated running bond: max relative {worst:.2e}");
    assert!(worst <= 4.0 * f64::EPSILON, "{worst:e}");
}

/// The spin frequency of a cell is its in-phase rotation: Eq. 8's ω_spin for one block, and the
/// same for the supercells (not their folded, antiphase rotations).
#[test]
fn the_spin_frequency_of_the_supercells_is_the_one_block_one() {
    let one = one_block();
    let spin = velocities::spin_frequency(&one);
    let as_cell = continuumnize::bond::Cell::from_discrete(&one);
    let w = continuumnize::bond::spin_frequency(&as_cell).unwrap();
    assert!(((w - spin) / spin).abs() < 1e-13, "{w} vs {spin}");
    for (_, cell) in supercells() {
        let w = continuumnize::bond::spin_frequency(&cell).unwrap();
        assert!(((w - spin) / spin).abs() < 1e-13, "{w} vs {spin}");
    }
}
