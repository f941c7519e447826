//! ISC of the general several-block engine is the spectrum of the finite periodic lattice, for
//! every 2D built-in. The lattice here is assembled independently of the declarations' blocks
//! and contacts: from each packing's geometry only (the blocks' outlines, extruded over ±half_z,
//! their density and the lattice vectors) the blocks are placed on an N1 × N2 torus, the faces
//! are FOUND as shared edges of neighbouring outlines, and the stiffness is assembled from each
//! face's energy written out from DERIVATION.md §1–2 and §8:
//!
//! ```text
//! δ_c = (u_j + θ_j × ℓ_j) − (u_i + θ_i × ℓ_i),   ℓ = face centre − block centroid
//! V   = ½ δ_c·K·δ_c + ½ Δθ·K̿·Δθ,                  Δθ = θ_j − θ_i
//! K   = 4 b_t b_s (k n⊗n + h t⊗t + h s⊗s)
//! K̿   = (4/3) (h (b_t b_s³ + b_t³ b_s) n⊗n + k b_t b_s³ t⊗t + k b_t³ b_s s⊗s)
//! ```
//!
//! Its eigenfrequencies are compared with the union of `BondDispersion::solve_at(Isc, ξ)` over
//! the torus's allowed wave vectors (ξ·L_k ∈ 2πℤ/N_k).
//!
//! The one thing a shared-edge finder cannot know is a joint's own stiffness (the weak head
//! joints of `running-bond-weak-head`): each found face takes (k_n, k_t) from the declared
//! contact whose face centre coincides with it modulo the lattice. The match also checks that
//! every found face is declared exactly once and every declared contact is found.

use continuumnize::bond::{BondDispersion, Cell};
use continuumnize::nalgebra::{DMatrix, Matrix3, Vector3};
use continuumnize::packings::{
    BasketWeave, EnglishBond, FlemishBond, Herringbone, Hexagonal, RunningBond,
    RunningBondWeakHead, StackBond,
};
use continuumnize::spec::algebra::Poly;
use continuumnize::{CellPacking, Material, Model, Packing, Params};
use std::f64::consts::PI;

type V2 = [f64; 2];

/// One block of the geometry: its outline (counter-clockwise, cell frame) and density.
struct Outline {
    vertices: Vec<V2>,
    rho: f64,
}

/// A declared contact, reduced to what a shared-edge finder cannot see: its face centre (cell
/// frame) and its joint springs (k_n, k_t) per unit area.
struct Declared {
    name: String,
    centre: V2,
    springs: [f64; 2],
}

/// A packing's geometry, its declared joints, and the engine's cell.
pub(super) struct Layout {
    name: String,
    lattice: [V2; 2],
    half_z: f64,
    blocks: Vec<Outline>,
    declared: Vec<Declared>,
    cell: Cell,
}

fn values<'a>(params: &'a Params, m: &'a Material) -> impl Fn(&str) -> f64 + 'a {
    move |n: &str| match n {
        "k" => m.k,
        "h" => m.h,
        "rho" => m.rho,
        _ => params.get(n).unwrap_or(f64::NAN),
    }
}

fn eval2(p: &[Poly; 2], v: &dyn Fn(&str) -> f64) -> [f64; 2] {
    [p[0].eval(v), p[1].eval(v)]
}

/// A one-block packing: the block cuboid at the origin, the lattice the first two independent
/// 2r vectors, the engine's cell `Cell::from_discrete`.
fn one_block(p: &dyn Packing) -> Layout {
    let m = Material::PAPER;
    let params = p.default_params();
    let desc = p.description();
    let v = values(&params, &m);
    let half = desc.block.each_ref().map(|x| x.eval(&v));
    let mut lattice: Vec<V2> = Vec::new();
    for c in &desc.contacts {
        let s = [2.0 * c.r[0].eval(&v), 2.0 * c.r[1].eval(&v)];
        let independent = lattice
            .first()
            .is_none_or(|l| (l[0] * s[1] - l[1] * s[0]).abs() > 1e-9 * norm(*l) * norm(s));
        if lattice.len() < 2 && independent {
            lattice.push(s);
        }
    }
    let (a1, a2) = (half[0], half[1]);
    Layout {
        name: desc.name.clone(),
        lattice: [lattice[0], lattice[1]],
        half_z: half[2],
        blocks: vec![Outline {
            vertices: vec![[-a1, -a2], [a1, -a2], [a1, a2], [-a1, a2]],
            rho: m.rho,
        }],
        declared: desc
            .contacts
            .iter()
            .map(|c| Declared {
                name: c.name.clone(),
                centre: [c.r[0].eval(&v), c.r[1].eval(&v)],
                springs: eval2(&c.stiffness, &v),
            })
            .collect(),
        cell: Cell::from_discrete(&p.checked_discrete(&params, &m).unwrap()),
    }
}

/// A several-block packing: outlines and lattice from `geometry()`, densities from the blocks'
/// declared ρ, the engine's cell `CellPacking::cell`.
pub(super) fn several(p: &CellPacking) -> Layout {
    let m = Material::PAPER;
    let params = p.default_params();
    let desc = p.description();
    let v = values(&params, &m);
    let g = desc.geometry(&v);
    let half_z = g.blocks[0].half_z;
    assert!(g.blocks.iter().all(|b| b.half_z == half_z), "one thickness");
    Layout {
        name: desc.name.clone(),
        lattice: [
            [g.lattice[0][0], g.lattice[0][1]],
            [g.lattice[1][0], g.lattice[1][1]],
        ],
        half_z,
        blocks: desc
            .blocks
            .iter()
            .zip(&g.blocks)
            .map(|(b, bg)| Outline {
                vertices: bg.outline.clone(),
                rho: b.rho.eval(&v),
            })
            .collect(),
        declared: desc
            .contacts
            .iter()
            .zip(&g.contacts)
            .map(|(c, cg)| Declared {
                name: c.name.clone(),
                centre: [cg.at[0], cg.at[1]],
                springs: eval2(&c.stiffness, &v),
            })
            .collect(),
        cell: p.cell(&params, &m).unwrap(),
    }
}

fn norm(a: V2) -> f64 {
    a[0].hypot(a[1])
}

fn sub(a: V2, b: V2) -> V2 {
    [a[0] - b[0], a[1] - b[1]]
}

fn dot(a: V2, b: V2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Area, centroid and polar moment ∫|x − x_c|² dA of a counter-clockwise polygon, by a fan of
/// triangles from its first vertex (each triangle's own closed forms).
fn section(v: &[V2]) -> (f64, V2, f64) {
    let o = v[0];
    let (mut area, mut sx, mut sy, mut j_o) = (0.0, 0.0, 0.0, 0.0);
    for k in 1..v.len() - 1 {
        let (p, q) = (sub(v[k], o), sub(v[k + 1], o));
        let a = 0.5 * (p[0] * q[1] - p[1] * q[0]);
        // Triangle (0, p, q): centroid (p + q)/3; ∫|x|² dA = (a/6)(|p|² + p·q + |q|²).
        area += a;
        sx += a * (p[0] + q[0]) / 3.0;
        sy += a * (p[1] + q[1]) / 3.0;
        j_o += a / 6.0 * (dot(p, p) + dot(p, q) + dot(q, q));
    }
    let g = [sx / area, sy / area];
    (area, [g[0] + o[0], g[1] + o[1]], j_o - area * dot(g, g))
}

/// A face found between block `i` of cell 0 and block `j` of the cell at lattice offset `r`.
#[derive(Debug)]
struct Face {
    i: usize,
    j: usize,
    r: [i64; 2],
    /// Face centre, cell frame.
    centre: V2,
    /// Unit normal from i towards j.
    n: V2,
    /// Half the overlap's length.
    b_t: f64,
}

/// Every shared edge between neighbouring outlines, each physical face once: segments of two
/// outlines that are collinear, with opposite outward normals, overlapping with positive length.
fn find_faces(l: &Layout) -> Vec<Face> {
    let scale = l
        .blocks
        .iter()
        .flat_map(|b| b.vertices.iter())
        .map(|p| norm(*p))
        .fold(norm(l.lattice[0]).max(norm(l.lattice[1])), f64::max);
    let tol = 1e-9 * scale;
    let edges = |v: &[V2], shift: V2| -> Vec<(V2, V2)> {
        (0..v.len())
            .map(|k| {
                let (a, b) = (v[k], v[(k + 1) % v.len()]);
                (
                    [a[0] + shift[0], a[1] + shift[1]],
                    [b[0] + shift[0], b[1] + shift[1]],
                )
            })
            .collect()
    };
    let mut faces = Vec::new();
    const W: i64 = 3;
    for i in 0..l.blocks.len() {
        let ei = edges(&l.blocks[i].vertices, [0.0, 0.0]);
        for j in 0..l.blocks.len() {
            for r1 in -W..=W {
                for r2 in -W..=W {
                    // Each physical face once: i < j, or i = j at a positive offset.
                    let positive = r1 > 0 || (r1 == 0 && r2 > 0);
                    if !(i < j || (i == j && positive)) {
                        continue;
                    }
                    let shift = [
                        r1 as f64 * l.lattice[0][0] + r2 as f64 * l.lattice[1][0],
                        r1 as f64 * l.lattice[0][1] + r2 as f64 * l.lattice[1][1],
                    ];
                    for (p, q) in &ei {
                        let len = norm(sub(*q, *p));
                        let t = [(q[0] - p[0]) / len, (q[1] - p[1]) / len];
                        // Outward normal of a counter-clockwise outline: the tangent turned
                        // clockwise.
                        let n = [t[1], -t[0]];
                        for (p2, q2) in edges(&l.blocks[j].vertices, shift) {
                            let len2 = norm(sub(q2, p2));
                            let t2 = [(q2[0] - p2[0]) / len2, (q2[1] - p2[1]) / len2];
                            let n2 = [t2[1], -t2[0]];
                            let opposite = dot(n, n2) < -1.0 + 1e-12;
                            let collinear =
                                dot(sub(p2, *p), n).abs() < tol && dot(sub(q2, *p), n).abs() < tol;
                            if !(opposite && collinear) {
                                continue;
                            }
                            let (s0, s1) = (dot(sub(p2, *p), t), dot(sub(q2, *p), t));
                            let lo = s0.min(s1).max(0.0);
                            let hi = s0.max(s1).min(len);
                            if hi - lo > tol {
                                let mid = 0.5 * (lo + hi);
                                faces.push(Face {
                                    i,
                                    j,
                                    r: [r1, r2],
                                    centre: [p[0] + mid * t[0], p[1] + mid * t[1]],
                                    n,
                                    b_t: 0.5 * (hi - lo),
                                });
                            }
                        }
                    }
                }
            }
        }
    }
    faces
}

/// The declared contact of each found face, matched by face centre modulo the lattice; panics
/// unless every face matches exactly one declaration and every declaration exactly one face.
fn match_declared(l: &Layout, faces: &[Face]) -> Vec<usize> {
    let [a, b] = l.lattice;
    let det = a[0] * b[1] - a[1] * b[0];
    let on_lattice = |v: V2| {
        let c1 = (v[0] * b[1] - v[1] * b[0]) / det;
        let c2 = (a[0] * v[1] - a[1] * v[0]) / det;
        (c1 - c1.round()).abs() < 1e-9 && (c2 - c2.round()).abs() < 1e-9
    };
    let mut hits = vec![0usize; l.declared.len()];
    let matched = faces
        .iter()
        .map(|f| {
            let found: Vec<usize> = (0..l.declared.len())
                .filter(|&k| on_lattice(sub(f.centre, l.declared[k].centre)))
                .collect();
            assert_eq!(
                found.len(),
                1,
                "{}: face {f:?} matches declarations {found:?}",
                l.name
            );
            hits[found[0]] += 1;
            found[0]
        })
        .collect();
    for (d, h) in l.declared.iter().zip(&hits) {
        assert_eq!(
            *h, 1,
            "{}: declared contact `{}` found {h} times",
            l.name, d.name
        );
    }
    matched
}

fn outer(a: &Vector3<f64>, b: &Vector3<f64>) -> Matrix3<f64> {
    a * b.transpose()
}

/// The 6 × 6 stiffness (u1, u2, θ3 of i, then of j) of one face: the Hessian of
/// V = ½ δ_c·K·δ_c + ½ Δθ·K̿·Δθ with δ_c = (u_j + θ_j × ℓ_j) − (u_i + θ_i × ℓ_i).
fn face_stiffness(n: V2, b_t: f64, b_s: f64, springs: [f64; 2], li: V2, lj: V2) -> DMatrix<f64> {
    let [k, h] = springs;
    let n = Vector3::new(n[0], n[1], 0.0);
    let s = Vector3::z();
    let t = s.cross(&n); // n × t = s
    let kk = (k * outer(&n, &n) + h * outer(&t, &t) + h * outer(&s, &s)) * (4.0 * b_t * b_s);
    let kbb = (h * (b_t * b_s.powi(3) + b_t.powi(3) * b_s) * outer(&n, &n)
        + k * b_t * b_s.powi(3) * outer(&t, &t)
        + k * b_t.powi(3) * b_s * outer(&s, &s))
        * (4.0 / 3.0);
    // In-plane DOFs: θ = θ3 e3, so θ × ℓ = θ3 (−ℓ_y, ℓ_x, 0) and δ_c = B q.
    let mut bm = DMatrix::<f64>::zeros(3, 6);
    bm[(0, 0)] = -1.0;
    bm[(1, 1)] = -1.0;
    bm[(0, 2)] = li[1];
    bm[(1, 2)] = -li[0];
    bm[(0, 3)] = 1.0;
    bm[(1, 4)] = 1.0;
    bm[(0, 5)] = -lj[1];
    bm[(1, 5)] = lj[0];
    let k3 = DMatrix::from_fn(3, 3, |a, b| kk[(a, b)]);
    let mut st = bm.transpose() * k3 * bm;
    // Δθ = (θ3_j − θ3_i) e3: ½ K̿_33 Δθ3².
    let kb = kbb[(2, 2)];
    st[(2, 2)] += kb;
    st[(5, 5)] += kb;
    st[(2, 5)] -= kb;
    st[(5, 2)] -= kb;
    st
}

/// Sorted ω² of the N1 × N2 torus.
fn torus_spectrum(l: &Layout, faces: &[Face], matched: &[usize], nn: [usize; 2]) -> Vec<f64> {
    let nb = l.blocks.len();
    let sections: Vec<(f64, V2, f64)> = l.blocks.iter().map(|b| section(&b.vertices)).collect();
    let thick = 2.0 * l.half_z;
    let cells = nn[0] * nn[1];
    let n = cells * nb * 3;
    let block = |c1: i64, c2: i64, b: usize| -> usize {
        let (c1, c2) = (
            c1.rem_euclid(nn[0] as i64) as usize,
            c2.rem_euclid(nn[1] as i64) as usize,
        );
        (c1 * nn[1] + c2) * nb + b
    };
    let mut k = DMatrix::<f64>::zeros(n, n);
    for (f, &d) in faces.iter().zip(matched) {
        let xi = sections[f.i].1;
        let xj = sections[f.j].1;
        let shift = [
            f.r[0] as f64 * l.lattice[0][0] + f.r[1] as f64 * l.lattice[1][0],
            f.r[0] as f64 * l.lattice[0][1] + f.r[1] as f64 * l.lattice[1][1],
        ];
        let li = sub(f.centre, xi);
        let lj = sub(f.centre, [xj[0] + shift[0], xj[1] + shift[1]]);
        let st = face_stiffness(f.n, f.b_t, l.half_z, l.declared[d].springs, li, lj);
        for c1 in 0..nn[0] as i64 {
            for c2 in 0..nn[1] as i64 {
                let gi = block(c1, c2, f.i);
                let gj = block(c1 + f.r[0], c2 + f.r[1], f.j);
                let dof = |a: usize| if a < 3 { gi * 3 + a } else { gj * 3 + a - 3 };
                for a in 0..6 {
                    for b in 0..6 {
                        k[(dof(a), dof(b))] += st[(a, b)];
                    }
                }
            }
        }
    }
    let inv_sqrt: Vec<f64> = (0..n)
        .map(|g| {
            let (area, _, polar) = sections[(g / 3) % nb];
            let rho = l.blocks[(g / 3) % nb].rho;
            let mass = if g % 3 < 2 { area } else { polar } * thick * rho;
            1.0 / mass.sqrt()
        })
        .collect();
    let a = DMatrix::from_fn(n, n, |i, j| k[(i, j)] * inv_sqrt[i] * inv_sqrt[j]);
    let mut w2: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().copied().collect();
    w2.sort_by(f64::total_cmp);
    w2
}

/// Sorted ISC ω² of the engine over the torus's allowed wave vectors.
fn isc_spectrum(l: &Layout, model: Model, nn: [usize; 2]) -> Vec<f64> {
    let [a, b] = l.lattice;
    let det = a[0] * b[1] - a[1] * b[0];
    // G_i·L_j = 2π δ_ij.
    let g1 = [2.0 * PI * b[1] / det, -2.0 * PI * b[0] / det];
    let g2 = [-2.0 * PI * a[1] / det, 2.0 * PI * a[0] / det];
    let solver = BondDispersion::new(l.cell.clone()).unwrap();
    let mut w2 = Vec::new();
    for m1 in 0..nn[0] {
        for m2 in 0..nn[1] {
            let (f1, f2) = (m1 as f64 / nn[0] as f64, m2 as f64 / nn[1] as f64);
            let xi = Vector3::new(f1 * g1[0] + f2 * g2[0], f1 * g1[1] + f2 * g2[1], 0.0);
            let p = solver.solve_at(model, xi).unwrap();
            w2.extend(p.branches.iter().map(|br| br.omega2));
        }
    }
    w2.sort_by(f64::total_cmp);
    w2
}

/// The largest differences between the torus's and the engine's sorted ω²: (relative, each
/// against its own magnitude; rigid translations — exactly zero in the engine — against the
/// largest ω²).
pub(super) fn compare(l: &Layout, model: Model, nn: [usize; 2]) -> (f64, f64) {
    let faces = find_faces(l);
    assert_eq!(
        faces.len(),
        l.declared.len(),
        "{}: {} faces found, {} contacts declared",
        l.name,
        faces.len(),
        l.declared.len()
    );
    let matched = match_declared(l, &faces);
    let lattice = torus_spectrum(l, &faces, &matched, nn);
    let isc = isc_spectrum(l, model, nn);
    assert_eq!(lattice.len(), isc.len());
    let top = isc.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (mut rel, mut rigid, mut zeros) = (0.0f64, 0.0f64, 0);
    for (x, y) in lattice.iter().zip(&isc) {
        if *y == 0.0 {
            zeros += 1;
            rigid = rigid.max(x.abs() / top);
        } else {
            rel = rel.max(((x - y) / y).abs());
        }
    }
    if model == Model::Isc {
        assert_eq!(zeros, 2, "{}: the two rigid translations", l.name);
    }
    (rel, rigid)
}

fn layouts() -> Vec<Layout> {
    vec![
        one_block(&RunningBond),
        one_block(&StackBond),
        one_block(&RunningBondWeakHead),
        several(&FlemishBond::packing()),
        several(&EnglishBond::packing()),
        several(&BasketWeave::packing()),
        several(&Hexagonal::packing()),
        several(&Herringbone::packing()),
    ]
}

#[test]
fn every_built_in_isc_is_the_spectrum_of_its_periodic_lattice_from_face_geometry() {
    let mut report = Vec::new();
    for l in layouts() {
        for nn in [[4, 4], [3, 5]] {
            let (rel, rigid) = compare(&l, Model::Isc, nn);
            report.push(format!(
                "{} {nn:?}: {rel:.2e} relative, rigid {rigid:.2e}",
                l.name
            ));
            assert!(rel <= 1e-10, "{} on {nn:?}: {rel:e} relative", l.name);
            assert!(
                rigid <= 1e-12,
                "{} on {nn:?}: rigid modes {rigid:e}",
                l.name
            );
        }
    }
    eprintln!("{}", report.join("\n"));
}

#[test]
fn the_lattice_comparison_detects_a_truncated_model() {
    // SOC is not the lattice's Bloch symbol: the same comparison must fail clearly.
    for l in [several(&FlemishBond::packing()), one_block(&RunningBond)] {
        let (err, _) = compare(&l, Model::SOC, [4, 4]);
        assert!(err > 1e-3, "{}: SOC should differ, got {err:e}", l.name);
    }
}

#[test]
fn the_weak_head_joints_change_the_spectrum() {
    // The matched joint stiffness matters: with the material's springs on every face the weak
    // head bond would be the running bond, whose lattice spectrum differs.
    let (weak, plain) = (one_block(&RunningBondWeakHead), one_block(&RunningBond));
    let spectrum = |l: &Layout| {
        let faces = find_faces(l);
        let matched = match_declared(l, &faces);
        torus_spectrum(l, &faces, &matched, [4, 4])
    };
    let (a, b) = (spectrum(&weak), spectrum(&plain));
    let top = b.last().copied().unwrap();
    let diff = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs() / top)
        .fold(0.0, f64::max);
    assert!(diff > 1e-2, "{diff:e}");
}
