//! The rules of the several-block form (DERIVATION.md §8): blocks, lattice, contacts between
//! named blocks with their faces anywhere on the blocks and their own stiffness. Symbolic
//! problems (names, expressions, counts) are found first, all at once; the geometric rules are
//! checked numerically at the defaults by [`check_cell`], which the runtime repeats at the values
//! a user sets.

use super::{Validated, expr_message, header, is_identifier, lower_exprs, lower_stiffness, orders};
use crate::algebra::Poly;
use crate::cell::{
    Block, CellContact, CellDescription, CellGeometry, Shape, V3, add, cross, dot, norm, scale, sub,
};
use crate::expr::Expr;
use crate::model::*;
use crate::validate::{TOLERANCE, check_geometry, cross as cross_poly};

/// Validates the several-block form; a one-block cell with every face midway between the
/// centroids is lowered to the one-block [`Description`].
pub(super) fn validate_cell(raw: &RawDescription) -> Result<Validated, Violations> {
    let problems = std::cell::RefCell::new(Vec::new());
    let push =
        |place: Place, message: String| problems.borrow_mut().push(Violation { place, message });
    let (dim, params) = header(raw, &push);
    let is_param = |n: &str| raw.params.iter().any(|(p, _)| p == n);
    let ncomp = dim.components();
    let pad = |v: Vec<Poly>| -> [Poly; 3] {
        let mut it = v.into_iter();
        [
            it.next().unwrap_or_default(),
            it.next().unwrap_or_default(),
            it.next().unwrap_or_default(),
        ]
    };

    if !raw.block.is_empty() {
        push(
            Place::top(FieldName::Block),
            "give either `block` (one block per cell) or `blocks`, not both".into(),
        );
    }

    // Blocks.
    let mut blocks = Vec::new();
    for (bi, b) in raw.blocks.iter().enumerate() {
        let at = |field: FieldName| Place {
            block: Some((bi, b.name.clone())),
            ..Place::top(field)
        };
        if !is_identifier(&b.name) {
            push(
                at(FieldName::Blocks),
                format!("`{}` is not a valid block name", b.name),
            );
        }
        if raw.blocks[..bi].iter().any(|o| o.name == b.name) {
            push(
                at(FieldName::Blocks),
                format!("block name `{}` is used twice", b.name),
            );
        }
        let shape = match &b.shape {
            RawShape::Cuboid(half) => {
                let half = lower_exprs(
                    half,
                    3,
                    at(FieldName::Shape),
                    "cuboid (half-sizes x, y, z)",
                    &is_param,
                    &push,
                );
                let centre = match &b.at {
                    None => Some(vec![Poly::zero(); ncomp]),
                    Some(c) => lower_exprs(
                        c,
                        ncomp,
                        at(FieldName::At),
                        &format!("at (the centre, dim {})", raw.dim),
                        &is_param,
                        &push,
                    ),
                };
                match (half, centre) {
                    (Some(h), Some(c)) => Some(Shape::Cuboid {
                        centre: pad(c),
                        half: pad(h),
                    }),
                    _ => None,
                }
            }
            RawShape::Polygon { vertices, half_z } => {
                if dim == Dim::Three {
                    push(
                        at(FieldName::Shape),
                        "polygon blocks are 2D only (dim = 2); in 3D use cuboids".into(),
                    );
                }
                if b.at.is_some() {
                    push(
                        at(FieldName::At),
                        "a polygon is placed by its vertices (in the cell frame); `at` is for cuboids".into(),
                    );
                }
                if vertices.len() < 3 {
                    push(
                        at(FieldName::Shape),
                        format!(
                            "a polygon needs at least 3 vertices, found {}",
                            vertices.len()
                        ),
                    );
                }
                // The shape's components: vertex i is component i, half_z follows them.
                let mut out = Vec::new();
                for (vi, v) in vertices.iter().enumerate() {
                    if let Some(p) = lower_item(
                        v,
                        2,
                        Place {
                            component: Some(vi),
                            ..at(FieldName::Shape)
                        },
                        &format!("vertex {}", vi + 1),
                        &is_param,
                        &push,
                    ) {
                        out.push([p[0].clone(), p[1].clone()]);
                    }
                }
                let hz = lower_item(
                    std::slice::from_ref(half_z),
                    1,
                    Place {
                        component: Some(vertices.len()),
                        ..at(FieldName::Shape)
                    },
                    "half_z",
                    &is_param,
                    &push,
                );
                match hz {
                    Some(h) if out.len() == vertices.len() && vertices.len() >= 3 => {
                        Some(Shape::Polygon {
                            vertices: out,
                            half_z: h[0].clone(),
                        })
                    }
                    _ => None,
                }
            }
        };
        let with_rho = |n: &str| is_param(n) || n == "rho";
        let rho = match &b.rho {
            None => Some(Poly::sym("rho")),
            Some(text) => match Expr::parse(text).and_then(|e| e.lower(&with_rho)) {
                Ok(p) => Some(p),
                Err(e) => {
                    push(at(FieldName::Rho), expr_message(&e));
                    None
                }
            },
        };
        if let (Some(shape), Some(rho)) = (shape, rho) {
            blocks.push(Block {
                name: b.name.clone(),
                shape,
                rho,
            });
        }
    }

    // Lattice.
    let lattice: Option<Vec<[Poly; 3]>> = raw.lattice.as_ref().map(|vs| {
        let allowed = match dim {
            Dim::Two => "2",
            Dim::Three => "2 (a wall, open through its thickness) or 3",
        };
        let count_ok = match dim {
            Dim::Two => vs.len() == 2,
            Dim::Three => vs.len() == 3 || (vs.len() == 2 && raw.open),
        };
        if !count_ok {
            push(
                Place::top(FieldName::Lattice),
                format!(
                    "a {}D lattice needs {allowed} vectors, found {}",
                    raw.dim,
                    vs.len()
                ),
            );
        }
        vs.iter()
            .enumerate()
            .filter_map(|(li, v)| {
                lower_item(
                    v,
                    ncomp,
                    Place {
                        component: Some(li),
                        ..Place::top(FieldName::Lattice)
                    },
                    &format!("lattice vector {}", li + 1),
                    &is_param,
                    &push,
                )
                .map(pad)
            })
            .collect()
    });

    // Contacts.
    let block_index = |name: &str| raw.blocks.iter().position(|b| b.name == name);
    let mut contacts = Vec::new();
    // Contacts given by `d` keep it until the lattice offset is known at the defaults.
    let mut by_d: Vec<(usize, [Poly; 3])> = Vec::new();
    for (ci, c) in raw.contacts.iter().enumerate() {
        let at = |field: FieldName| super::contact_place(ci, &c.name, field);
        super::check_contact_name(raw, ci, &push);
        if !c.r.is_empty() {
            push(
                at(FieldName::R),
                "`r` is the one-block form; with `blocks`, name `from` and `to`, give `to`'s `cell` (or `d`) and, if the face is not midway, its centre `at`".into(),
            );
        }
        let end = |name: &Option<String>, field: FieldName, what: &str| match name {
            None => {
                push(
                    at(field),
                    format!("`{what}` is missing: name a block of `blocks`"),
                );
                None
            }
            Some(n) => {
                let i = block_index(n);
                if i.is_none() {
                    push(
                        at(field),
                        format!(
                            "unknown block `{n}` (blocks: {})",
                            raw.blocks
                                .iter()
                                .map(|b| b.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    );
                }
                i
            }
        };
        let from = end(&c.from, FieldName::From, "from");
        let to = end(&c.to, FieldName::To, "to");
        let cell = match (&c.cell, &c.d) {
            (Some(_), Some(_)) => {
                push(
                    at(FieldName::D),
                    "give `to`'s cell either as `cell` (integer lattice offset) or as `d` (centroid to centroid), not both".into(),
                );
                None
            }
            (Some(cell), None) => {
                let nvec = raw.lattice.as_ref().map_or(ncomp, |l| l.len());
                if cell.len() != nvec {
                    push(
                        at(FieldName::Cell),
                        format!(
                            "cell needs {nvec} integer components (one per lattice vector), found {}",
                            cell.len()
                        ),
                    );
                    None
                } else {
                    let mut out = [0i64; 3];
                    let mut ok = true;
                    for (k, text) in cell.iter().enumerate() {
                        match text.trim().parse::<i64>() {
                            Ok(v) if v.unsigned_abs() <= 1000 => out[k] = v,
                            _ => {
                                ok = false;
                                push(
                                    Place {
                                        component: Some(k),
                                        ..at(FieldName::Cell)
                                    },
                                    format!(
                                        "`{text}` is not an integer lattice offset (|n| ≤ 1000)"
                                    ),
                                );
                            }
                        }
                    }
                    ok.then_some(out)
                }
            }
            (None, Some(d)) => {
                if let Some(d) = lower_exprs(
                    d,
                    ncomp,
                    at(FieldName::D),
                    &format!("d (dim {})", raw.dim),
                    &is_param,
                    &push,
                ) {
                    by_d.push((ci, pad(d)));
                }
                Some([0; 3])
            }
            (None, None) => Some([0; 3]),
        };
        if c.cell.is_some() && raw.lattice.is_none() {
            push(
                at(FieldName::Cell),
                "a lattice offset needs the `lattice` vectors".into(),
            );
        }
        let face = match &c.at {
            None => Some(None),
            Some(a) => lower_exprs(
                a,
                ncomp,
                at(FieldName::At),
                &format!("at (the face centre, dim {})", raw.dim),
                &is_param,
                &push,
            )
            .map(|v| Some(pad(v))),
        };
        let n = lower_exprs(
            &c.n,
            ncomp,
            at(FieldName::N),
            &format!("n (dim {})", raw.dim),
            &is_param,
            &push,
        );
        let t = lower_exprs(
            &c.t,
            ncomp,
            at(FieldName::T),
            &format!("t (dim {})", raw.dim),
            &is_param,
            &push,
        );
        let half = lower_exprs(
            &c.half,
            2,
            at(FieldName::Half),
            "half (b_t, b_s)",
            &is_param,
            &push,
        );
        let stiffness = lower_stiffness(
            c.stiffness.as_deref(),
            &is_param,
            at(FieldName::Stiffness),
            &push,
        );
        if let (
            Some(from),
            Some(to),
            Some(cell),
            Some(face),
            Some(n),
            Some(t),
            Some(half),
            Some(stiffness),
        ) = (from, to, cell, face, n, t, half, stiffness)
        {
            let (n, t) = (pad(n), pad(t));
            contacts.push(CellContact {
                name: c.name.clone(),
                from,
                to,
                cell,
                at: face,
                s: cross_poly(&n, &t),
                n,
                t,
                half: [half[0].clone(), half[1].clone()],
                stiffness,
            });
        }
    }
    if raw.contacts.is_empty() {
        push(
            Place::top(FieldName::Contacts),
            "declare at least one contact (neighbour pair)".into(),
        );
    }
    let orders = orders(raw, &push);
    let problems = problems.into_inner();
    if !problems.is_empty() {
        return Err(Violations(problems));
    }

    // One cuboid block with every face midway between the centroids is the one-block form.
    if let Some(d) = one_block(&blocks, lattice.as_deref(), &contacts, &by_d) {
        let desc = Description {
            name: raw.name.clone(),
            dim,
            open: raw.open,
            params,
            block: d.0,
            contacts: d.1,
            orders,
        };
        let geometry = check_geometry(&desc, &desc.defaults());
        return if geometry.is_empty() {
            Ok(Validated::Block(desc))
        } else {
            Err(Violations(geometry))
        };
    }
    let Some(lattice) = lattice else {
        return Err(Violations(vec![Violation {
            place: Place::top(FieldName::Lattice),
            message: "several blocks per cell (or a face away from the midpoint) need the `lattice` vectors".into(),
        }]));
    };
    let mut desc = CellDescription {
        name: raw.name.clone(),
        dim,
        open: raw.open,
        params,
        blocks,
        lattice,
        contacts,
        orders,
    };
    let defaults = desc.defaults();
    let mut problems = offsets_from_d(&mut desc, &by_d, &defaults);
    if problems.is_empty() {
        problems = check_cell(&desc, &defaults);
    }
    if problems.is_empty() {
        Ok(Validated::Cell(desc))
    } else {
        Err(Violations(problems))
    }
}

/// Lowers one item of a list field (a polygon vertex, a lattice vector), whose place is the
/// item's (`component` is the item's index): a problem in one of its components names it in
/// the message, so that the place still points at the item.
fn lower_item(
    exprs: &[String],
    want: usize,
    place: Place,
    what: &str,
    is_name: &dyn Fn(&str) -> bool,
    push: &dyn Fn(Place, String),
) -> Option<Vec<Poly>> {
    super::lower_each(exprs, want, &place, what, is_name, push, &|i, e| {
        let message = if want == 1 {
            format!("{what}: {}", expr_message(e))
        } else {
            format!("{what}, component {}: {}", i + 1, expr_message(e))
        };
        (place.clone(), message)
    })
}

/// The one-block form of a cell, if it is one: a single cuboid block and every face midway
/// between the centroids (r = d/2 exactly), with d from `d` or from the lattice offset.
fn one_block(
    blocks: &[Block],
    lattice: Option<&[[Poly; 3]]>,
    contacts: &[CellContact],
    by_d: &[(usize, [Poly; 3])],
) -> Option<([Poly; 3], Vec<Contact>)> {
    let [
        Block {
            shape: Shape::Cuboid { centre, half },
            rho,
            ..
        },
    ] = blocks
    else {
        return None;
    };
    if *rho != Poly::sym("rho") {
        return None;
    }
    let mut out = Vec::new();
    for (ci, c) in contacts.iter().enumerate() {
        let d = match by_d.iter().find(|(i, _)| *i == ci) {
            Some((_, d)) => d.clone(),
            None => {
                let lattice = lattice?;
                let mut d: [Poly; 3] = Default::default();
                for (k, l) in lattice.iter().enumerate() {
                    let n = Poly::int(c.cell[k]);
                    for (dj, lj) in d.iter_mut().zip(l) {
                        *dj = dj.add(&lj.mul(&n));
                    }
                }
                d
            }
        };
        let r = d.clone().map(|x| x.mul(&Poly::ratio(1, 2)));
        if let Some(a) = &c.at {
            let rel: Vec<Poly> = a.iter().zip(centre).map(|(x, c)| x.sub(c)).collect();
            if rel.iter().zip(&r).any(|(x, y)| x != y) {
                return None;
            }
        }
        out.push(Contact {
            name: c.name.clone(),
            r,
            n: c.n.clone(),
            t: c.t.clone(),
            s: c.s.clone(),
            half: c.half.clone(),
            stiffness: c.stiffness.clone(),
        });
    }
    Some((half.clone(), out))
}

/// Lattice offsets of the contacts given by `d`, found at the defaults: d − (x_to − x_from)
/// must be an integer combination of the lattice vectors.
fn offsets_from_d(
    desc: &mut CellDescription,
    by_d: &[(usize, [Poly; 3])],
    values: &[(String, f64)],
) -> Vec<Violation> {
    let value = lookup(values);
    let g = desc.geometry(&value);
    let mut problems = Vec::new();
    // No offset is found in a degenerate lattice: that is the problem to report.
    if !by_d.is_empty()
        && let Some(p) = degenerate_lattice(&g.lattice)
    {
        problems.push(p);
        return problems;
    }
    for (ci, d) in by_d {
        let c = &desc.contacts[*ci];
        let d = crate::cell::eval3(d, &value);
        let shift = sub(d, sub(g.blocks[c.to].centroid, g.blocks[c.from].centroid));
        match integer_offset(&g.lattice, shift) {
            Some(n) => desc.contacts[*ci].cell = n,
            None => problems.push(Violation {
                place: contact_place(desc, *ci, FieldName::D),
                message: format!(
                    "d does not reach a lattice translate of block `{}`: d − (x_to − x_from) = {} is not an integer combination of the lattice vectors",
                    desc.blocks[c.to].name,
                    show(shift)
                ),
            }),
        }
    }
    problems
}

/// The integer n with Σ n_k L_k = v, if there is one (to the tolerance of the checks).
// A NaN determinant (a bad parameter value) must give no offset: the negated comparison.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn integer_offset(lattice: &[V3], v: V3) -> Option<[i64; 3]> {
    // Solve the normal equations G n = Lᵀ v (G = Lᵀ L, 2×2 or 3×3) by Cramer's rule.
    let m = lattice.len();
    let g: Vec<Vec<f64>> = (0..m)
        .map(|i| (0..m).map(|j| dot(lattice[i], lattice[j])).collect())
        .collect();
    let rhs: Vec<f64> = (0..m).map(|i| dot(lattice[i], v)).collect();
    let det = |a: &Vec<Vec<f64>>| match m {
        2 => a[0][0] * a[1][1] - a[0][1] * a[1][0],
        3 => {
            a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
        }
        _ => f64::NAN,
    };
    let dg = det(&g);
    if !(dg.abs() > 0.0) {
        return None;
    }
    let mut n = [0i64; 3];
    let mut back = [0.0; 3];
    for k in 0..m {
        let mut a = g.clone();
        for (row, r) in a.iter_mut().zip(&rhs) {
            row[k] = *r;
        }
        let x = det(&a) / dg;
        if !x.is_finite() || x.abs() > 1000.0 {
            return None;
        }
        n[k] = x.round() as i64;
        back = add(back, scale(lattice[k], n[k] as f64));
    }
    let size = lattice.iter().map(|l| norm(*l)).fold(0.0, f64::max);
    (norm(sub(back, v)) <= 1e-7 * size).then_some(n)
}

fn lookup(values: &[(String, f64)]) -> impl Fn(&str) -> f64 + '_ {
    move |n: &str| {
        values
            .iter()
            .find(|(k, _)| k == n)
            .map(|(_, v)| *v)
            .unwrap_or(match n {
                // The geometry does not depend on the material; densities and stiffnesses are
                // checked as multiples of it.
                "rho" | "k" | "h" => 1.0,
                _ => f64::NAN,
            })
    }
}

fn show(v: V3) -> String {
    format!("[{:.6}, {:.6}, {:.6}]", v[0], v[1], v[2])
}

fn contact_place(desc: &CellDescription, ci: usize, field: FieldName) -> Place {
    Place {
        block: None,
        contact: Some((ci, desc.contacts[ci].name.clone())),
        field,
        component: None,
    }
}

fn block_place(desc: &CellDescription, bi: usize, field: FieldName) -> Place {
    Place {
        block: Some((bi, desc.blocks[bi].name.clone())),
        ..Place::top(field)
    }
}

/// Where a point lies on a block's boundary: the outward normal of the face it is on and the
/// face's extent as a segment (2D outline edge) or rectangle (cuboid face), if it is on one.
struct OnFace {
    normal: V3,
    /// Whether the rectangle p ± b_t t ± b_s s lies within this face.
    covers: bool,
}

/// The face of block `b` (geometry `bg`) that point `p` lies on, and whether the face rectangle
/// of half-sizes `half` along `t`, `s` around p lies within it.
fn face_at(
    bg: &crate::cell::BlockGeometry,
    p: V3,
    t: V3,
    s: V3,
    half: [f64; 2],
    dim: Dim,
) -> Option<OnFace> {
    let size = norm(bg.bounds.1);
    let tol = TOLERANCE.sqrt() * size;
    if dim == Dim::Three || bg.cuboid {
        let (c, h) = bg.bounds;
        let rel = sub(p, c);
        let axes = if dim == Dim::Three { 3 } else { 2 };
        if (0..3).any(|k| rel[k].abs() > h[k] + tol) {
            return None;
        }
        let k = (0..axes).find(|&k| (rel[k].abs() - h[k]).abs() <= tol)?;
        let mut normal = [0.0; 3];
        normal[k] = rel[k].signum();
        let covers = (0..3).filter(|&j| j != k).all(|j| {
            let reach = half[0] * t[j].abs() + half[1] * s[j].abs();
            rel[j].abs() + reach <= h[j] + tol
        });
        return Some(OnFace { normal, covers });
    }
    // A polygon: the edge containing p.
    let v = &bg.outline;
    for e in 0..v.len() {
        let (a, b) = (v[e], v[(e + 1) % v.len()]);
        let edge = [b[0] - a[0], b[1] - a[1], 0.0];
        let len = norm(edge);
        let u = scale(edge, 1.0 / len);
        let rel = [p[0] - a[0], p[1] - a[1], 0.0];
        let along = dot(rel, u);
        let off = cross(u, rel)[2];
        if off.abs() <= tol && along >= -tol && along <= len + tol {
            let reach = half[0] * dot(t, u).abs();
            let covers = along - reach >= -tol
                && along + reach <= len + tol
                && half[1] <= bg.half_z + tol
                && p[2].abs() <= tol;
            return Some(OnFace {
                normal: [u[1], -u[0], 0.0],
                covers,
            });
        }
    }
    None
}

/// The geometric rules of the several-block form at these parameter values: sizes, convex
/// counter-clockwise polygons, densities and stiffnesses positive, a non-degenerate lattice,
/// unit orthogonal frames, each face centre on the boundary of `from` with n its outward
/// normal and its mirror (face centre − lattice shift) on a face of `to` with normal −n, the
/// face within both, no contact twice or as its reverse, no overlapping blocks, and the faces
/// tessellating each block unless the packing is open (DERIVATION.md §8).
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub fn check_cell(desc: &CellDescription, values: &[(String, f64)]) -> Vec<Violation> {
    let value = lookup(values);
    let mut problems = Vec::new();
    let g: CellGeometry = desc.geometry(&value);
    let fin = |v: V3| v.iter().all(|x| x.is_finite());

    // Blocks.
    for (bi, (b, bg)) in desc.blocks.iter().zip(&g.blocks).enumerate() {
        let mut bad = |m: String| {
            problems.push(Violation {
                place: block_place(desc, bi, FieldName::Shape),
                message: m,
            })
        };
        match &b.shape {
            Shape::Cuboid { .. } => {
                if !(fin(bg.bounds.0) && bg.bounds.1.iter().all(|h| h.is_finite() && *h > 0.0)) {
                    bad(format!(
                        "cuboid half-sizes must be positive and the centre finite; half-sizes {} and centre {} here",
                        show(bg.bounds.1),
                        show(bg.bounds.0)
                    ));
                }
            }
            Shape::Polygon { .. } => {
                let v = &bg.outline;
                let n = v.len();
                let size = norm(bg.bounds.1);
                let mut turn_bad = None;
                for k in 0..n {
                    let (a, b, c) = (v[k], v[(k + 1) % n], v[(k + 2) % n]);
                    let z = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
                    if !(z > TOLERANCE * size * size) {
                        turn_bad = Some((k + 2) % n);
                        break;
                    }
                }
                // Twice the signed area (shoelace): negative for clockwise vertices.
                let area2: f64 = (0..n)
                    .map(|k| {
                        let (a, b) = (v[k], v[(k + 1) % n]);
                        a[0] * b[1] - a[1] * b[0]
                    })
                    .sum();
                if turn_bad.is_some() && area2 < 0.0 {
                    bad(
                        "the polygon's vertices go clockwise: list them counter-clockwise (the outward normals are to the right of each edge)"
                            .into(),
                    );
                } else if let Some(k) = turn_bad {
                    bad(format!(
                        "the polygon must be convex with its vertices counter-clockwise; it does not turn left at vertex {}",
                        if k == 0 { n } else { k }
                    ));
                }
                if !(bg.half_z.is_finite() && bg.half_z > 0.0) {
                    bad(format!("half_z must be positive, is {} here", bg.half_z));
                }
            }
        }
        let rho = b.rho.eval(&value);
        if !(rho.is_finite() && rho > 0.0) {
            problems.push(Violation {
                place: block_place(desc, bi, FieldName::Rho),
                message: format!(
                    "the density must be positive; it is {rho} here (with rho = {})",
                    value("rho")
                ),
            });
        }
    }
    if desc.dim == Dim::Two
        && let Some(first) = g.blocks.first()
    {
        for (bi, bg) in g.blocks.iter().enumerate().skip(1) {
            if (bg.half_z - first.half_z).abs() > TOLERANCE * first.half_z {
                problems.push(Violation {
                    place: block_place(desc, bi, FieldName::Shape),
                    message: format!(
                        "in 2D every block has the same thickness; half_z = {} here but {} for block `{}`",
                        bg.half_z, first.half_z, desc.blocks[0].name
                    ),
                });
            }
        }
    }
    if !problems.is_empty() {
        return problems;
    }

    // Lattice.
    if let Some(p) = degenerate_lattice(&g.lattice) {
        problems.push(p);
        return problems;
    }

    // Overlaps first: a block placed wrongly also breaks its contacts, but this is the cause.
    problems.extend(overlaps(desc, &g));

    // Contacts.
    let mut tessellation = vec![0.0; desc.blocks.len()];
    for (ci, (c, cg)) in desc.contacts.iter().zip(&g.contacts).enumerate() {
        let at = |f: FieldName| contact_place(desc, ci, f);
        let [n, t, s] = cg.frame;
        if !(fin(n) && fin(t) && fin(cg.at) && cg.half.iter().all(|x| x.is_finite())) {
            problems.push(Violation {
                place: at(FieldName::At),
                message: "the face does not evaluate to finite numbers at these parameter values"
                    .into(),
            });
            continue;
        }
        let mut local = Vec::new();
        if !((norm(n) - 1.0).abs() <= TOLERANCE) {
            local.push((
                FieldName::N,
                format!("n must be a unit vector; |n| = {:.6} here", norm(n)),
            ));
        }
        if !((norm(t) - 1.0).abs() <= TOLERANCE) {
            local.push((
                FieldName::T,
                format!("t must be a unit vector; |t| = {:.6} here", norm(t)),
            ));
        }
        if !(dot(n, t).abs() <= TOLERANCE) {
            local.push((
                FieldName::T,
                format!("t must be orthogonal to n; n·t = {:.6} here", dot(n, t)),
            ));
        }
        for (i, b) in cg.half.iter().enumerate() {
            if !(*b > 0.0) {
                local.push((
                    FieldName::Half,
                    format!(
                        "contact half-size {} must be positive, is {b} here",
                        if i == 0 { "b_t" } else { "b_s" }
                    ),
                ));
            }
        }
        if let Some(m) = super::stiffness_problem(&c.stiffness, values) {
            local.push((FieldName::Stiffness, m));
        }
        if c.from == c.to && c.cell == [0, 0, 0] {
            local.push((
                FieldName::Cell,
                "a block does not touch itself: a contact from a block to the same block needs a non-zero lattice offset".into(),
            ));
        }
        let bad = !local.is_empty();
        problems.extend(local.into_iter().map(|(f, m)| Violation {
            place: at(f),
            message: m,
        }));
        if bad {
            continue;
        }
        let (bi, bj) = (&g.blocks[c.from], &g.blocks[c.to]);
        let names = (&desc.blocks[c.from].name, &desc.blocks[c.to].name);
        // A wrong n is reported once, at `from`'s face; `to`'s face is then not compared with it.
        let mut from_normal_bad = false;
        match face_at(bi, cg.at, t, s, cg.half, desc.dim) {
            None => problems.push(Violation {
                place: at(FieldName::At),
                message: format!(
                    "the face centre {} is not on the boundary of block `{}`",
                    show(cg.at),
                    names.0
                ),
            }),
            Some(f) => {
                if norm(sub(f.normal, n)) > TOLERANCE.sqrt() {
                    from_normal_bad = true;
                    problems.push(Violation {
                        place: at(FieldName::N),
                        message: format!(
                            "n must be the outward normal of the face of `{}` the centre is on, {} here",
                            names.0,
                            show(f.normal)
                        ),
                    });
                } else if !f.covers {
                    problems.push(Violation {
                        place: at(FieldName::Half),
                        message: format!(
                            "the face (half-sizes b_t, b_s around its centre) reaches beyond the face of block `{}`",
                            names.0
                        ),
                    });
                }
            }
        }
        let mirror = sub(cg.at, cg.shift);
        match face_at(bj, mirror, t, s, cg.half, desc.dim) {
            None => problems.push(Violation {
                place: at(FieldName::At),
                message: format!(
                    "the face's mirror in `{}`'s cell (face centre − lattice shift = {}) is not on the boundary of block `{}`: the two faces do not meet",
                    names.1,
                    show(mirror),
                    names.1
                ),
            }),
            Some(_) if from_normal_bad => {}
            Some(f) => {
                if norm(add(f.normal, n)) > TOLERANCE.sqrt() {
                    problems.push(Violation {
                        place: at(FieldName::N),
                        message: format!(
                            "the face of `{}` it reaches has outward normal {}, not −n: the faces are not opposite",
                            names.1,
                            show(f.normal)
                        ),
                    });
                } else if !f.covers {
                    problems.push(Violation {
                        place: at(FieldName::Half),
                        message: format!(
                            "the faces do not coincide over the declared half-sizes: the face reaches beyond the face of block `{}`",
                            names.1
                        ),
                    });
                }
            }
        }
        for (oi, o) in desc.contacts[..ci].iter().enumerate() {
            let same = o.from == c.from && o.to == c.to && o.cell == c.cell;
            let neg = [-c.cell[0], -c.cell[1], -c.cell[2]];
            let reverse = o.from == c.to && o.to == c.from && o.cell == neg;
            if same || reverse {
                problems.push(Violation {
                    place: at(FieldName::Cell),
                    message: format!(
                        "describes the same pair of blocks as contact `{}`{} (each contact once; its reverse is implied)",
                        o.name,
                        if same { "" } else { ", reversed" }
                    ),
                });
                let _ = oi;
            }
        }
        let area = 4.0 * cg.half[0] * cg.half[1];
        tessellation[c.from] += area * dot(cg.p, n);
        tessellation[c.to] += area * dot(sub(mirror, bj.centroid), scale(n, -1.0));
    }
    if !problems.is_empty() {
        return problems;
    }

    if !desc.open && problems.is_empty() {
        let factor = match desc.dim {
            Dim::Two => 2.0,
            Dim::Three => 3.0,
        };
        for (bi, bg) in g.blocks.iter().enumerate() {
            let filled = tessellation[bi];
            let want = factor * bg.volume;
            if !((filled - want).abs() <= TOLERANCE.sqrt() * want) {
                problems.push(Violation {
                    place: block_place(desc, bi, FieldName::Contacts),
                    message: format!(
                        "the faces of block `{}` do not tessellate it: Σ over its faces of 4 b_t b_s (p·n_out) = {filled:.6e} but {}·V = {want:.6e} (mark the packing `open` if that is intended)",
                        desc.blocks[bi].name,
                        factor as u32
                    ),
                });
            }
        }
    }
    problems
}

/// The problem with lattice vectors that are parallel or zero, if they are.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn degenerate_lattice(lattice: &[V3]) -> Option<Violation> {
    let size: f64 = lattice.iter().map(|l| norm(*l)).product();
    let measure = match lattice.len() {
        3 => dot(lattice[0], cross(lattice[1], lattice[2])).abs(),
        _ => norm(cross(lattice[0], lattice[1])),
    };
    (!(measure > TOLERANCE * size)).then(|| Violation {
        place: Place::top(FieldName::Lattice),
        message: format!(
            "the lattice vectors are degenerate (parallel or zero): they span {measure:e} here"
        ),
    })
}

/// Blocks that overlap (with positive area or volume) any block of the cell or of a
/// neighbouring cell (lattice offsets −2…2).
fn overlaps(desc: &CellDescription, g: &CellGeometry) -> Vec<Violation> {
    let mut out = Vec::new();
    let m = g.lattice.len();
    let range: Vec<i64> = (-2..=2).collect();
    let mut offsets = vec![[0i64; 3]];
    for k in 0..m {
        offsets = offsets
            .into_iter()
            .flat_map(|o| {
                range.iter().map(move |&v| {
                    let mut n = o;
                    n[k] = v;
                    n
                })
            })
            .collect();
    }
    for a in 0..g.blocks.len() {
        for b in a..g.blocks.len() {
            for n in &offsets {
                if a == b && *n == [0, 0, 0] {
                    continue;
                }
                let mut shift = [0.0; 3];
                for (k, l) in g.lattice.iter().enumerate() {
                    shift = add(shift, scale(*l, n[k] as f64));
                }
                if overlap(&g.blocks[a], &g.blocks[b], shift, desc.dim) {
                    out.push(Violation {
                        place: block_place(desc, b, FieldName::Shape),
                        message: format!(
                            "block `{}`{} overlaps block `{}`",
                            desc.blocks[b].name,
                            if *n == [0, 0, 0] {
                                String::new()
                            } else {
                                format!(" of the cell at lattice offset {:?}", &n[..m])
                            },
                            desc.blocks[a].name
                        ),
                    });
                    return out;
                }
            }
        }
    }
    out
}

/// Whether block a and block b shifted by `shift` share an area (2D: convex outlines by the
/// separating axis test) or volume (3D: boxes), beyond the tolerance.
fn overlap(
    a: &crate::cell::BlockGeometry,
    b: &crate::cell::BlockGeometry,
    shift: V3,
    dim: Dim,
) -> bool {
    let size = norm(a.bounds.1).max(norm(b.bounds.1));
    let tol = TOLERANCE.sqrt() * size;
    if dim == Dim::Three {
        let (ca, ha) = a.bounds;
        let cb = add(b.bounds.0, shift);
        let hb = b.bounds.1;
        return (0..3).all(|k| (ca[k] - cb[k]).abs() < ha[k] + hb[k] - tol);
    }
    let pb: Vec<[f64; 2]> = b
        .outline
        .iter()
        .map(|p| [p[0] + shift[0], p[1] + shift[1]])
        .collect();
    for poly in [&a.outline, &pb] {
        for e in 0..poly.len() {
            let (p, q) = (poly[e], poly[(e + 1) % poly.len()]);
            let axis = [q[1] - p[1], p[0] - q[0]];
            let len = (axis[0] * axis[0] + axis[1] * axis[1]).sqrt();
            let proj = |v: &Vec<[f64; 2]>| {
                v.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                        let d = (x[0] * axis[0] + x[1] * axis[1]) / len;
                        (lo.min(d), hi.max(d))
                    })
            };
            let (alo, ahi) = proj(&a.outline);
            let (blo, bhi) = proj(&pb);
            if ahi <= blo + tol || bhi <= alo + tol {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate::validate_any;

    use crate::fixtures::{contact, squares, v};

    fn problems(raw: &RawDescription) -> Vec<Violation> {
        match validate_any(raw) {
            Ok(_) => vec![],
            Err(Violations(ps)) => ps,
        }
    }

    #[test]
    fn the_squares_are_a_cell() {
        assert!(matches!(validate_any(&squares()), Ok(Validated::Cell(_))));
    }

    #[test]
    fn a_wrong_normal_is_reported_once_at_n() {
        let mut raw = squares();
        raw.contacts[0].n = v(&["0", "-1"]);
        raw.contacts[0].t = v(&["1", "0"]);
        let ps = problems(&raw);
        assert_eq!(ps.len(), 1, "{ps:?}");
        assert_eq!(ps[0].place.field, FieldName::N);
        assert!(
            ps[0]
                .message
                .contains("outward normal of the face of `lower`")
        );
    }

    #[test]
    fn a_degenerate_lattice_is_named_even_with_d() {
        let mut raw = squares();
        raw.lattice = Some(vec![v(&["2*a", "0"]), v(&["4*a", "0"])]);
        let ps = problems(&raw);
        assert_eq!(ps.len(), 1, "{ps:?}");
        assert_eq!(ps[0].place, Place::top(FieldName::Lattice));
        assert!(ps[0].message.contains("degenerate"));
    }

    fn triangle(vertices: &[[&str; 2]], half_z: &str) -> RawDescription {
        RawDescription {
            blocks: vec![RawBlock {
                name: "tri".into(),
                shape: RawShape::Polygon {
                    vertices: vertices.iter().map(|p| v(p)).collect(),
                    half_z: half_z.into(),
                },
                at: None,
                rho: None,
            }],
            lattice: Some(vec![v(&["4*a", "0"]), v(&["0", "4*a"])]),
            contacts: vec![RawContact {
                cell: Some(v(&["1", "0"])),
                ..contact("x", "tri", "tri", &["1", "0"], &["0", "1"])
            }],
            ..squares()
        }
    }

    #[test]
    fn a_clockwise_polygon_is_named_so() {
        let ps = problems(&triangle(&[["0", "0"], ["0", "2*a"], ["2*a", "0"]], "b"));
        assert_eq!(ps.len(), 1, "{ps:?}");
        assert!(ps[0].message.contains("clockwise"), "{ps:?}");
        let ps = problems(&triangle(
            &[["0", "0"], ["2*a", "0"], ["a", "a/2"], ["a", "2*a"]],
            "b",
        ));
        assert!(
            ps[0].message.contains("does not turn left at vertex 3"),
            "{ps:?}"
        );
    }

    #[test]
    fn a_vertex_or_half_z_problem_keeps_its_place() {
        let ps = problems(&triangle(&[["0", "0"], ["2*a", "q"], ["2*a", "2*a"]], "b"));
        assert_eq!(ps.len(), 1, "{ps:?}");
        assert_eq!(ps[0].place.component, Some(1));
        assert_eq!(
            ps[0].message,
            "vertex 2, component 2: unknown parameter `q`"
        );
        let ps = problems(&triangle(&[["0", "0"], ["2*a", "0"], ["2*a", "2*a"]], "w"));
        assert_eq!(ps[0].place.component, Some(3));
        assert_eq!(ps[0].message, "half_z: unknown parameter `w`");
        let mut raw = squares();
        raw.lattice = Some(vec![v(&["2*a", "0"]), v(&["0", "q"])]);
        let ps = problems(&raw);
        assert_eq!(ps[0].place.component, Some(1));
        assert_eq!(
            ps[0].message,
            "lattice vector 2, component 2: unknown parameter `q`"
        );
    }
}
