//! The straight-line code `packing!` compiles for a several-block packing against the
//! interpreter of the same description: the numeric cell, the contacts' stiffness blocks, the
//! Bloch matrix and its gradient for every model, and the dispersion, all to 1e-12 relative;
//! and the code steps aside for a cell it does not fit.

use continuumnize::bond::{Bloch, BondDispersion, Cell, ContactStiffness};
use continuumnize::nalgebra::{DMatrix, Vector3};
use continuumnize::packings::{
    BasketWeave, EnglishBond, FlemishBond, FlemishWall, Herringbone, Hexagonal,
};
use continuumnize::{CellPacking, Direction, Material, Model, Params};
use proptest::prelude::*;
use std::f64::consts::PI;

continuumnize::packing! {
    /// A 3D wall of two aligned running-bond leaves joined by a collar joint: two blocks per
    /// cell, open through the thickness (its outer faces are free).
    TwoLeafWall {
        name: "two-leaf-wall",
        dim: 3,
        open: true,
        params: { a1 = 0.03, a2 = 0.015, b = 0.02 },
        blocks: {
            front: { shape: cuboid(a1, a2, b), at: [0, 0, 0] },
            back:  { shape: cuboid(a1, a2, b), at: [0, 0, 2*b] },
        },
        lattice: [[2*a1, 0, 0], [a1, 2*a2, 0]],
        contacts: {
            head_f:  { from: front, to: front, cell: [1, 0],  n: [1, 0, 0], t: [0, 1, 0],  half: [a2, b] },
            bed_rf:  { from: front, to: front, cell: [0, 1],  n: [0, 1, 0], t: [-1, 0, 0], half: [a1/2, b] },
            bed_lf:  { from: front, to: front, cell: [-1, 1], n: [0, 1, 0], t: [-1, 0, 0], half: [a1/2, b] },
            head_b:  { from: back, to: back, cell: [1, 0],    n: [1, 0, 0], t: [0, 1, 0],  half: [a2, b] },
            bed_rb:  { from: back, to: back, cell: [0, 1],    n: [0, 1, 0], t: [-1, 0, 0], half: [a1/2, b], stiffness: [0.5*k, 0.5*h] },
            bed_lb:  { from: back, to: back, cell: [-1, 1],   n: [0, 1, 0], t: [-1, 0, 0], half: [a1/2, b], stiffness: [0.5*k, 0.5*h] },
            collar:  { from: front, to: back, cell: [0, 0],   n: [0, 0, 1], t: [1, 0, 0],  half: [a1, a2] },
        },
    }
}

/// Every several-block packing declared with `packing!` here and in the built-ins.
fn compiled() -> Vec<CellPacking> {
    vec![
        FlemishBond::packing(),
        EnglishBond::packing(),
        BasketWeave::packing(),
        Hexagonal::packing(),
        Herringbone::packing(),
        FlemishWall::packing(),
        TwoLeafWall::packing(),
    ]
}

/// The same description without its compiled code.
fn interpreted(p: &CellPacking) -> CellPacking {
    CellPacking::new(p.description().clone())
}

fn rel(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-12 * scale
}

fn max_abs<'a>(xs: impl Iterator<Item = &'a f64>) -> f64 {
    xs.fold(f64::MIN_POSITIVE, |m, x| m.max(x.abs()))
}

/// Two cells agree number by number, each against the scale of its kind of quantity.
fn cells_agree(a: &Cell, b: &Cell) -> Result<(), String> {
    let length = max_abs(a.lattice.iter().flat_map(|l| l.iter()));
    let chk = |x: f64, y: f64, s: f64, what: String| {
        if rel(x, y, s) {
            Ok(())
        } else {
            Err(format!("{what}: {x} vs {y}"))
        }
    };
    if (a.dim, a.blocks.len(), a.contacts.len()) != (b.dim, b.blocks.len(), b.contacts.len()) {
        return Err("different shapes".into());
    }
    chk(a.volume, b.volume, a.volume, "volume".into())?;
    for (la, lb) in a.lattice.iter().zip(&b.lattice) {
        for k in 0..3 {
            chk(la[k], lb[k], length, "lattice".into())?;
        }
    }
    for (x, y) in a.blocks.iter().zip(&b.blocks) {
        chk(x.mass, y.mass, x.mass, format!("{} mass", x.name))?;
        for k in 0..3 {
            chk(
                x.centroid[k],
                y.centroid[k],
                length,
                format!("{} centroid", x.name),
            )?;
            let s = max_abs(x.inertia.iter());
            chk(x.inertia[k], y.inertia[k], s, format!("{} inertia", x.name))?;
        }
    }
    for (x, y) in a.contacts.iter().zip(&b.contacts) {
        if (x.from, x.to) != (y.from, y.to) {
            return Err(format!("{}: other blocks", x.name));
        }
        for k in 0..3 {
            chk(x.d[k], y.d[k], length, format!("{} d", x.name))?;
            chk(x.p[k], y.p[k], length, format!("{} p", x.name))?;
        }
        let (sk, sb) = (max_abs(x.k.iter()), max_abs(x.k_bbar.iter()));
        for (u, v) in x.k.iter().zip(y.k.iter()) {
            chk(*u, *v, sk, format!("{} K", x.name))?;
        }
        for (u, v) in x.k_bbar.iter().zip(y.k_bbar.iter()) {
            chk(*u, *v, sb, format!("{} K̿", x.name))?;
        }
    }
    Ok(())
}

fn matrices_agree(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    scale: f64,
    what: &str,
) -> Result<(), String> {
    for (x, y) in a.iter().zip(b.iter()) {
        if !rel(*x, *y, scale) {
            return Err(format!("{what}: {x} vs {y} (scale {scale})"));
        }
    }
    Ok(())
}

fn stiffness_agree(a: &[ContactStiffness], b: &[ContactStiffness]) -> Result<(), String> {
    for (x, y) in a.iter().zip(b) {
        let s = max_abs(x.k_ii.iter().chain(x.k_jj.iter()).chain(x.k_ij_rest.iter()));
        matrices_agree(&x.k_ii, &y.k_ii, s, "k_ii")?;
        matrices_agree(&x.k_jj, &y.k_jj, s, "k_jj")?;
        matrices_agree(&x.k_ij_rest, &y.k_ij_rest, s, "k_ij_rest")?;
        matrices_agree(&x.k_ij_lever, &y.k_ij_lever, s, "k_ij_lever")?;
        matrices_agree(&x.k_tt, &y.k_tt, s, "k_tt")?;
    }
    Ok(())
}

const MODELS: [Model; 5] = [
    Model::Isc,
    Model::Oc,
    Model::SOC,
    Model::order_const(4),
    Model::order_const(8),
];

/// A wave vector of size ξa = `xa` (a: the shortest lattice vector) in direction θ, tilted out
/// of the plane in 3D.
fn wave(cell: &Cell, xa: f64, theta: f64) -> Vector3<f64> {
    let a = cell
        .lattice
        .iter()
        .map(|l| l.norm())
        .fold(f64::INFINITY, f64::min);
    let z = if cell.dim == continuumnize::Dim::Three {
        0.4
    } else {
        0.0
    };
    Vector3::new(theta.cos(), theta.sin(), z).normalize() * (xa / a)
}

/// The compiled and the interpreted paths of one packing at `params` agree on everything.
fn paths_agree(p: &CellPacking, params: &Params, m: &Material) -> Result<(), String> {
    let compiled = p.cell(params, m).map_err(|e| e.to_string())?;
    let plain = interpreted(p).cell(params, m).map_err(|e| e.to_string())?;
    if compiled.code.is_none() || plain.code.is_some() {
        return Err("the compiled cell must carry its code, the interpreted one none".into());
    }
    cells_agree(&compiled, &plain)?;
    let (bc, bp) = (
        Bloch::new(&compiled).map_err(|e| e.to_string())?,
        Bloch::new(&plain).map_err(|e| e.to_string())?,
    );
    if bc.code.is_none() {
        return Err("the compiled code does not apply to its own cell".into());
    }
    stiffness_agree(&bc.contacts, &bp.contacts)?;
    // Against the largest contact entry: H(0) itself cancels to far less in its translations.
    let scale = bp
        .contacts
        .iter()
        .map(|c| {
            max_abs(
                c.k_ii
                    .iter()
                    .chain(c.k_jj.iter())
                    .chain(c.k_ij_rest.iter())
                    .chain(c.k_ij_lever.iter()),
            )
        })
        .fold(f64::MIN_POSITIVE, f64::max);
    for model in MODELS {
        for (xa, theta) in [(1e-8, 0.3), (0.37, 1.1), (2.9, 2.4)] {
            let xi = wave(&plain, xa, theta);
            let (hc, hp) = (bc.matrix(model, &xi), bp.matrix(model, &xi));
            let what = format!("H {model} ξa {xa}");
            matrices_agree(&hc.map(|z| z.re), &hp.map(|z| z.re), scale, &what)?;
            matrices_agree(&hc.map(|z| z.im), &hp.map(|z| z.im), scale, &what)?;
            let (gc, gp) = (bc.gradient(model, &xi), bp.gradient(model, &xi));
            let length = max_abs(plain.lattice.iter().flat_map(|l| l.iter()));
            for k in 0..3 {
                let what = format!("∂H/∂ξ_{k} {model} ξa {xa}");
                matrices_agree(
                    &gc[k].map(|z| z.re),
                    &gp[k].map(|z| z.re),
                    scale * length,
                    &what,
                )?;
                matrices_agree(
                    &gc[k].map(|z| z.im),
                    &gp[k].map(|z| z.im),
                    scale * length,
                    &what,
                )?;
            }
        }
    }
    let (dc, dp) = (
        BondDispersion::new(compiled).map_err(|e| e.to_string())?,
        BondDispersion::new(plain).map_err(|e| e.to_string())?,
    );
    // A 3D cell repeating through the thickness keeps only a relative accuracy of ε/(ξa)² in
    // its flexural-like branch in either path: it starts at ξa = 1e-3, and there each ω² is
    // compared to 1e-12/(ξa)² of itself. A wall open in z condenses its flexural branch
    // (ω² ∝ ξ⁴) in both paths under every model: it starts at ξa = 1e-8, where each ω² is
    // compared to 1e-12 of itself, with no floor.
    let three = dp.cell().dim == continuumnize::Dim::Three;
    let open = three && dp.cell().lattice.len() == 2;
    let tiny = if three && !open { 1e-3 } else { 1e-8 };
    for model in MODELS {
        for (xa, deg) in [(tiny, 17.0), (0.5, 63.0), (2.0, 90.0)] {
            let a = dp
                .cell()
                .lattice
                .iter()
                .map(|l| l.norm())
                .fold(f64::INFINITY, f64::min);
            let dir = Direction::degrees(deg);
            let (wc, wp) = (
                dc.omega2(model, dir, xa / a).map_err(|e| e.to_string())?,
                dp.omega2(model, dir, xa / a).map_err(|e| e.to_string())?,
            );
            // Each ω² to 1e-12 of itself (ISC's acoustic ones at ξa = 1e-8 included); a
            // truncated model's ω² (not graded as ISC's: its small and negative ones far below
            // ω²_max) to 10 ε ω²_max at least, the rounding of H's entries.
            let top = max_abs(wp.iter());
            let loss = if three && !open {
                (1.0 / (xa * xa)).max(1.0)
            } else {
                1.0
            };
            // A 3D cell's flexural ω² can sit far below ω²_max (soft shear: η = h/k down to
            // 1e-3), where both paths keep only an absolute accuracy of a few ε·ω²_max (the
            // rounding of H's entries, which the ungraded flexural block does not scale):
            // compared to 10 ε ω²_max at least.
            let floor = if three && !(open && xa == tiny) {
                10.0 * f64::EPSILON * top / 1e-12
            } else {
                0.0
            };
            for (x, y) in wc.iter().zip(&wp) {
                let own = (y.abs() * loss).max(floor);
                let s = if model == Model::Isc || (open && xa == tiny) {
                    own
                } else {
                    own.max(10.0 * f64::EPSILON * top / 1e-12)
                };
                if !rel(*x, *y, s) {
                    return Err(format!("ω² {model} ξa {xa} θ {deg}°: {x} vs {y}"));
                }
            }
        }
    }
    Ok(())
}

#[test]
fn compiled_code_equals_the_interpreter_at_the_defaults() {
    for p in compiled() {
        let name = p.description().name.clone();
        paths_agree(&p, &p.default_params(), &Material::PAPER)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn the_code_steps_aside_for_a_cell_it_does_not_fit() {
    let p = FlemishBond::packing();
    let mut cell = p.cell(&p.default_params(), &Material::PAPER).unwrap();
    // A lever arm with a z component: a structural zero of the 2D description made non-zero,
    // which changes nothing in 2D but is not the cell the code was compiled for.
    cell.contacts[0].p.z = 1e-3;
    let b = Bloch::new(&cell).unwrap();
    assert!(b.code.is_none());
    let mut plain = cell.clone();
    plain.code = None;
    let xi = wave(&cell, 0.7, 0.4);
    assert_eq!(
        b.matrix(Model::Isc, &xi),
        Bloch::new(&plain).unwrap().matrix(Model::Isc, &xi)
    );
    // The untouched cell does use it.
    let own = p.cell(&p.default_params(), &Material::PAPER).unwrap();
    assert!(Bloch::new(&own).unwrap().code.is_some());
}

#[test]
fn the_two_leaf_wall_is_solved_by_its_compiled_code() {
    // The compiled 3D cell: 12 DOFs, 12 finite bands, the code applies to its own cell.
    let p = TwoLeafWall::packing();
    let d = BondDispersion::new(p.cell(&p.default_params(), &Material::PAPER).unwrap()).unwrap();
    assert_eq!(d.bloch().masses.len(), 12);
    assert!(d.bloch().code.is_some());
    let w = d.omega2(Model::Isc, Direction::degrees(0.0), 1.0).unwrap();
    assert_eq!(w.len(), 12);
    assert!(w.iter().all(|x| x.is_finite()));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    /// At parameters away from the defaults (each scaled by 0.7–1.4; skipped where the
    /// geometry is no longer valid) and any material.
    #[test]
    fn compiled_code_equals_the_interpreter_anywhere(
        scales in proptest::collection::vec(0.7f64..1.4, 4),
        log_k in 9.0f64..13.0, log_eta in -3.0f64..0.5, rho in 300.0f64..8000.0,
    ) {
        let m = Material { rho, k: 10f64.powf(log_k), h: 10f64.powf(log_k + log_eta) };
        for p in compiled() {
            let mut params = p.default_params();
            for (i, (n, v)) in params.pairs().into_iter().enumerate() {
                params.set(&n, v * scales[i % scales.len()]).unwrap();
            }
            if p.check(&params, &m).is_err() {
                continue;
            }
            paths_agree(&p, &params, &m)
                .map_err(|e| TestCaseError::fail(format!("{}: {e}", p.description().name)))?;
        }
    }
}

/// At the zone edge of the herringbone three pairs of branches are degenerate (ξa = π along
/// −45°): the solver's basis of each pair is arbitrary, and Hellmann–Feynman in it gave group
/// velocities that changed with θ → θ + 360° (502 against 106 m/s for a slope of 509). In the
/// basis that diagonalises ∂A/∂ξ along the ray they are the branches' slopes, whatever θ's
/// turn.
#[test]
fn group_velocities_at_a_degeneracy_are_the_slopes_of_the_branches_along_the_ray() {
    let p = Herringbone::packing();
    let params = p.default_params();
    let a = params.get("w").unwrap();
    let solver = BondDispersion::new(p.cell(&params, &Material::PAPER).unwrap()).unwrap();
    let xi = PI / a;
    let along = |theta: f64| -> Vec<(f64, f64)> {
        let pt = solver
            .solve(Model::Isc, Direction::degrees(theta), xi)
            .unwrap();
        let e = Direction::degrees(theta).unit();
        pt.branches
            .iter()
            .map(|b| {
                let v = b.group_velocity.expect("stable");
                (b.omega2, v[0] * e.x + v[1] * e.y)
            })
            .collect()
    };
    let (minus, plus) = (along(-45.0), along(315.0));
    // The slopes either side of the edge, by central differences of ω along the ray.
    let h = 1e-4 / a;
    let omegas = |x: f64| -> Vec<f64> {
        let pt = solver
            .solve(Model::Isc, Direction::degrees(-45.0), x)
            .unwrap();
        pt.branches.iter().map(|b| b.omega2.sqrt()).collect()
    };
    let (below, at) = (omegas(xi - h), omegas(xi));
    let mut degenerate = 0;
    for (i, ((w2, v), (w2b, vb))) in minus.iter().zip(&plus).enumerate() {
        assert!((w2 - w2b).abs() <= 1e-12 * w2, "{i}");
        assert!(
            (v - vb).abs() <= 1e-6 * v.abs().max(1.0),
            "branch {i}: {v} against {vb}"
        );
        let paired = minus
            .iter()
            .enumerate()
            .any(|(j, (x, _))| j != i && (x - w2).abs() <= 1e-10 * w2);
        if paired {
            degenerate += 1;
            // One branch of the pair arrives with slope +s, the other leaves with −s: the
            // slope below the edge of one of them is |v|.
            let slopes: Vec<f64> = (0..at.len()).map(|j| (at[j] - below[j]) / h).collect();
            assert!(
                slopes
                    .iter()
                    .any(|s| (s.abs() - v.abs()).abs() <= 2e-3 * v.abs()),
                "branch {i}: v = {v}, slopes below the edge {slopes:?}"
            );
        }
    }
    assert!(degenerate >= 6, "{degenerate} degenerate branches");
}
