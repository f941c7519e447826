//! The rules that make a packing valid: raw description → validated `Description`, or every problem
//! at once. Used by `packing!` at compile time and by the TOML loader at run time.

use crate::algebra::Poly;
use crate::cell::CellDescription;
use crate::expr::{Expr, ExprError};
use crate::model::*;

mod cell;
pub use cell::check_cell;

/// Relative tolerance of the numeric checks (unit length, orthogonality, tessellation).
pub const TOLERANCE: f64 = 1e-9;

/// A validated packing: one block per cell (the one-block engine), or several.
#[derive(Clone, Debug, PartialEq)]
pub enum Validated {
    /// One block, every face midway between the centroids.
    Block(Description),
    /// Several blocks per cell, or faces elsewhere.
    Cell(CellDescription),
}

/// Validates a raw description in either form; on failure returns every problem found. A
/// several-block declaration that has one cuboid block with every face midway between the
/// centroids is lowered to the one-block form.
pub fn validate_any(raw: &RawDescription) -> Result<Validated, Violations> {
    if raw.blocks.is_empty() {
        return validate(raw).map(Validated::Block);
    }
    cell::validate_cell(raw)
}

/// Validates a one-block description (`block` and `r`); on failure returns every problem
/// found. A description with `blocks` is the several-block form: see [`validate_any`].
pub fn validate(raw: &RawDescription) -> Result<Description, Violations> {
    if !raw.blocks.is_empty() {
        return match validate_any(raw)? {
            Validated::Block(d) => Ok(d),
            Validated::Cell(_) => Err(Violations(vec![Violation {
                place: Place::top(FieldName::Blocks),
                message: "this packing has several blocks per cell (or faces away from the midpoint): it needs the several-block engine".into(),
            }])),
        };
    }
    let problems = std::cell::RefCell::new(Vec::new());
    let push =
        |place: Place, message: String| problems.borrow_mut().push(Violation { place, message });

    let (dim, params) = header(raw, &push);
    let is_param = |n: &str| raw.params.iter().any(|(p, _)| p == n);

    let lower_vec = |exprs: &[String], want: usize, place: Place, what: &str| {
        lower_exprs(exprs, want, place, what, &is_param, &push)
    };

    let block = lower_vec(
        &raw.block,
        3,
        Place::top(FieldName::Block),
        "block (cuboid half-sizes x, y, z)",
    );

    let ncomp = dim.components();
    let mut contacts = Vec::new();
    for (ci, c) in raw.contacts.iter().enumerate() {
        let at = |field: FieldName| contact_place(ci, &c.name, field);
        check_contact_name(raw, ci, &push);
        let dims = if ncomp == 2 {
            "2 (in-plane; s = e3)"
        } else {
            "3"
        };
        let r = lower_vec(
            &c.r,
            ncomp,
            at(FieldName::R),
            &format!("r (dim {})", raw.dim),
        );
        let n = lower_vec(
            &c.n,
            ncomp,
            at(FieldName::N),
            &format!("n (dim {})", raw.dim),
        );
        let t = lower_vec(
            &c.t,
            ncomp,
            at(FieldName::T),
            &format!("t (dim {})", raw.dim),
        );
        let _ = dims;
        let half = lower_vec(&c.half, 2, at(FieldName::Half), "half (b_t, b_s)");
        for (present, field, name) in [
            (c.from.is_some(), FieldName::From, "from"),
            (c.to.is_some(), FieldName::To, "to"),
            (c.cell.is_some(), FieldName::Cell, "cell"),
            (c.d.is_some(), FieldName::D, "d"),
            (c.at.is_some(), FieldName::At, "at"),
        ] {
            if present {
                push(
                    at(field),
                    format!(
                        "`{name}` belongs to the several-block form: declare the cell's `blocks` (and `lattice`), or give only r, n, t, half here"
                    ),
                );
            }
        }
        let stiffness = lower_stiffness(
            c.stiffness.as_deref(),
            &is_param,
            at(FieldName::Stiffness),
            &push,
        );
        if let (Some(r), Some(n), Some(t), Some(half), Some(stiffness)) = (r, n, t, half, stiffness)
        {
            let pad = |v: Vec<Poly>| -> [Poly; 3] {
                let mut it = v.into_iter();
                [
                    it.next().unwrap_or_default(),
                    it.next().unwrap_or_default(),
                    it.next().unwrap_or_default(),
                ]
            };
            let (r, n, t) = (pad(r), pad(n), pad(t));
            let s = cross(&n, &t);
            contacts.push(Contact {
                name: c.name.clone(),
                r,
                n,
                t,
                s,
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
    let packing = Description {
        name: raw.name.clone(),
        dim,
        open: raw.open,
        params,
        block: block
            .expect("block validated")
            .try_into()
            .expect("three components"),
        contacts,
        orders,
    };
    let defaults = packing.defaults();
    let geometry = check_geometry(&packing, &defaults);
    if geometry.is_empty() {
        Ok(packing)
    } else {
        Err(Violations(geometry))
    }
}

/// The name, dimension and parameters of either form, with their problems pushed.
pub(crate) fn header(raw: &RawDescription, push: &dyn Fn(Place, String)) -> (Dim, Vec<Param>) {
    if raw.name.trim().is_empty() {
        push(
            Place::top(FieldName::Name),
            "the packing needs a name".into(),
        );
    }
    // The name heads every table, report and CSV header: a line break in it would split them.
    if let Some(c) = raw.name.chars().find(|c| c.is_control()) {
        push(
            Place::top(FieldName::Name),
            format!(
                "the packing's name `{}` holds the control character U+{:04X}; a name is printed in headers and reports",
                raw.name, c as u32
            ),
        );
    }
    let dim = match raw.dim {
        2 => Dim::Two,
        3 => Dim::Three,
        d => {
            push(
                Place::top(FieldName::Dim),
                format!("dim must be 2 (in-plane u1, u2, θ3) or 3 (six DOFs), not {d}"),
            );
            Dim::Two
        }
    };

    // Parameters: unique names, not reserved, numeric defaults.
    let mut params: Vec<Param> = Vec::new();
    for (name, value) in &raw.params {
        let place = Place::top(FieldName::Param(Some(name.clone())));
        if !is_identifier(name) {
            push(
                place.clone(),
                format!("`{name}` is not a valid parameter name"),
            );
            continue;
        }
        if RESERVED.contains(&name.as_str()) || name.starts_with("__") {
            push(
                place.clone(),
                format!(
                    "`{name}` is reserved (k, h, rho are the material constants, sqrt is a function, names starting with `__` belong to the generated code)"
                ),
            );
            continue;
        }
        if params.iter().any(|p| &p.name == name) {
            push(
                place.clone(),
                format!("parameter `{name}` is declared twice"),
            );
            continue;
        }
        match Expr::parse(value).map_err(|e| e.to_string()).and_then(|e| {
            if let Some(n) = e.names().first() {
                return Err(format!(
                    "the default of `{name}` must be a number, not a formula in `{n}`"
                ));
            }
            e.eval(&|_| None)
                .ok_or_else(|| format!("the default of `{name}` is not a finite number"))
        }) {
            Ok(v) => params.push(Param {
                name: name.clone(),
                default: v,
            }),
            Err(m) => push(place, m),
        }
    }
    if raw.params.is_empty() {
        push(
            Place::top(FieldName::Param(None)),
            "declare at least one geometric parameter".into(),
        );
    }
    (dim, params)
}

/// The Taylor orders to specialise, with their problems pushed.
pub(crate) fn orders(raw: &RawDescription, push: &dyn Fn(Place, String)) -> Vec<u32> {
    match &raw.orders {
        None => DEFAULT_ORDERS.to_vec(),
        Some(list) => {
            let mut out = Vec::new();
            for &o in list {
                if !(0..=200).contains(&o) || o % 2 != 0 {
                    push(
                        Place::top(FieldName::Orders),
                        format!("order {o} is not an even number from 0 to 200"),
                    );
                } else if !out.contains(&(o as u32)) {
                    out.push(o as u32);
                }
            }
            out
        }
    }
}

/// The place of a field of contact `ci`.
pub(crate) fn contact_place(ci: usize, name: &str, field: FieldName) -> Place {
    Place {
        block: None,
        contact: Some((ci, name.to_string())),
        field,
        component: None,
    }
}

/// A contact's name must be an identifier and used once (either form).
pub(crate) fn check_contact_name(raw: &RawDescription, ci: usize, push: &dyn Fn(Place, String)) {
    let name = &raw.contacts[ci].name;
    let at = || contact_place(ci, name, FieldName::ContactName);
    if !is_identifier(name) {
        push(at(), format!("`{name}` is not a valid contact name"));
    }
    if raw.contacts[..ci].iter().any(|o| &o.name == name) {
        push(at(), format!("contact name `{name}` is used twice"));
    }
}

/// Lowers `want` expressions in the names `is_name` accepts; problems are pushed at `place`
/// (per component) and give `None`.
pub(crate) fn lower_exprs(
    exprs: &[String],
    want: usize,
    place: Place,
    what: &str,
    is_name: &dyn Fn(&str) -> bool,
    push: &dyn Fn(Place, String),
) -> Option<Vec<Poly>> {
    lower_each(exprs, want, &place, what, is_name, push, &|i, e| {
        (
            Place {
                component: Some(i),
                ..place.clone()
            },
            expr_message(e),
        )
    })
}

/// Lowers `want` expressions; a wrong count is pushed at `place`, and the problem of component
/// i is placed and worded by `problem`.
pub(crate) fn lower_each(
    exprs: &[String],
    want: usize,
    place: &Place,
    what: &str,
    is_name: &dyn Fn(&str) -> bool,
    push: &dyn Fn(Place, String),
    problem: &dyn Fn(usize, &ExprError) -> (Place, String),
) -> Option<Vec<Poly>> {
    if exprs.len() != want {
        push(
            place.clone(),
            format!("{what} needs {want} components here, found {}", exprs.len()),
        );
        return None;
    }
    let mut out = Vec::new();
    for (i, text) in exprs.iter().enumerate() {
        match Expr::parse(text).and_then(|e| e.lower(is_name)) {
            Ok(p) => out.push(p),
            Err(e) => {
                let (at, message) = problem(i, &e);
                push(at, message);
            }
        }
    }
    (out.len() == want).then_some(out)
}

/// Lowers a contact's `stiffness = [k_n, k_t]` (expressions in the parameters and k, h); `None`
/// gives the material's [k, h]. A problem is pushed at `place`.
pub(crate) fn lower_stiffness(
    exprs: Option<&[String]>,
    is_param: &dyn Fn(&str) -> bool,
    place: Place,
    push: &dyn Fn(Place, String),
) -> Option<[Poly; 2]> {
    let Some(exprs) = exprs else {
        return Some([Poly::sym("k"), Poly::sym("h")]);
    };
    if exprs.len() != 2 {
        push(
            place,
            format!(
                "stiffness needs 2 components [k_n, k_t], found {}",
                exprs.len()
            ),
        );
        return None;
    }
    let material = |n: &str| is_param(n) || n == "k" || n == "h";
    let mut out = Vec::new();
    for (i, text) in exprs.iter().enumerate() {
        match Expr::parse(text).and_then(|e| e.lower(&material)) {
            Ok(p) => out.push(p),
            Err(e) => push(
                Place {
                    component: Some(i),
                    ..place.clone()
                },
                match e {
                    ExprError::UnknownParameter(n) => format!(
                        "unknown name `{n}` (a stiffness is an expression in the parameters and the material's k, h)"
                    ),
                    other => expr_message(&other),
                },
            ),
        }
    }
    (out.len() == 2).then(|| [out[0].clone(), out[1].clone()])
}

/// The accepted range of a spring stiffness per unit area, N/m³: of the material's k and h and
/// of a joint's own k_n, k_t (wide around real mortars and joints, 1e6 … 1e14). Beyond it the
/// models' numbers overflow, underflow, or (for a joint 1e25 times stiffer than its neighbours)
/// lose every digit of the slow waves to the fast one.
pub const STIFFNESS_RANGE: (f64, f64) = (1e-3, 1e20);

/// Why a joint stiffness is not positive at these values (k, h default to 1 where the values
/// do not give the material), or, where they give it, not within [`STIFFNESS_RANGE`], if so.
pub(crate) fn stiffness_problem(stiffness: &[Poly; 2], values: &[(String, f64)]) -> Option<String> {
    let value = |n: &str| {
        values
            .iter()
            .find(|(k, _)| k == n)
            .map(|(_, v)| *v)
            .unwrap_or(if n == "k" || n == "h" { 1.0 } else { f64::NAN })
    };
    let v = [stiffness[0].eval(&value), stiffness[1].eval(&value)];
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    let bad = v.iter().any(|x| !(x.is_finite() && *x > 0.0));
    if bad {
        return Some(format!(
            "the joint stiffness [k_n, k_t] must be positive and finite; it is [{}, {}] here (k = {}, h = {})",
            v[0],
            v[1],
            value("k"),
            value("h")
        ));
    }
    let material = values.iter().any(|(n, _)| n == "k" || n == "h");
    let (low, high) = STIFFNESS_RANGE;
    let out = v.iter().any(|x| !(low..=high).contains(x));
    (material && out).then(|| {
        format!(
            "the joint stiffness [k_n, k_t] = [{:e}, {:e}] N/m³ (k = {:e}, h = {:e}) is out of range: each must lie between {low:e} and {high:e} N/m³, as the material's k and h",
            v[0],
            v[1],
            value("k"),
            value("h")
        )
    })
}

pub(crate) fn expr_message(e: &ExprError) -> String {
    match e {
        ExprError::UnknownParameter(n) => format!("unknown parameter `{n}`"),
        ExprError::Algebra(crate::algebra::AlgebraError::DivisionByZero) => {
            "division by zero".into()
        }
        other => other.to_string(),
    }
}

pub(crate) fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    chars.next().is_some_and(|c| c.is_alphabetic() || c == '_')
        && chars.all(|c| c.is_alphanumeric() || c == '_')
}

/// `a × b` for exact 3-vectors.
pub fn cross(a: &[Poly; 3], b: &[Poly; 3]) -> [Poly; 3] {
    [
        a[1].mul(&b[2]).sub(&a[2].mul(&b[1])),
        a[2].mul(&b[0]).sub(&a[0].mul(&b[2])),
        a[0].mul(&b[1]).sub(&a[1].mul(&b[0])),
    ]
}

/// `a · b` for exact 3-vectors.
pub fn dot(a: &[Poly; 3], b: &[Poly; 3]) -> Poly {
    a[0].mul(&b[0]).add(&a[1].mul(&b[1])).add(&a[2].mul(&b[2]))
}

/// The numeric rules, checked at the given parameter values (the defaults at validation; any
/// values a user sets at run time): unit, orthogonal frames; r·n > 0; positive sizes; distinct
/// neighbours; faces that tessellate the block unless the packing is open.
// Negated comparisons on purpose: a NaN (from a bad parameter value) must fail every check.
#[allow(clippy::neg_cmp_op_on_partial_ord)]
pub fn check_geometry(p: &Description, values: &[(String, f64)]) -> Vec<Violation> {
    let mut problems = Vec::new();
    let value = |n: &str| {
        values
            .iter()
            .find(|(k, _)| k == n)
            .map(|(_, v)| *v)
            .unwrap_or(f64::NAN)
    };
    let ev = |x: &Poly| x.eval(&value);
    let ev3 = |v: &[Poly; 3]| [ev(&v[0]), ev(&v[1]), ev(&v[2])];
    let d3 = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let at = |ci: usize, field: FieldName| Place {
        block: None,
        contact: Some((ci, p.contacts[ci].name.clone())),
        field,
        component: None,
    };
    let fmt = |x: f64| format!("{x:.6}");

    let block = ev3(&p.block);
    for (i, h) in block.iter().enumerate() {
        if !(h.is_finite() && *h > 0.0) {
            problems.push(Violation {
                place: Place {
                    component: Some(i),
                    ..Place::top(FieldName::Block)
                },
                message: format!("block half-size must be positive, is {h} here"),
            });
        }
    }
    let volume = 8.0 * block[0] * block[1] * block[2];

    let mut rs: Vec<[f64; 3]> = Vec::new();
    let mut tessellation = 0.0;
    for (ci, c) in p.contacts.iter().enumerate() {
        let (r, n, t) = (ev3(&c.r), ev3(&c.n), ev3(&c.t));
        // A field that does not evaluate to finite numbers (a square root of a negative value,
        // a division by zero) is named as such; the rules below would only see its NaN.
        let half_v = [ev(&c.half[0]), ev(&c.half[1]), 1.0];
        let mut non_finite = false;
        for (field, name, v) in [
            (FieldName::R, "r", r),
            (FieldName::N, "n", n),
            (FieldName::T, "t", t),
            (FieldName::Half, "half", half_v),
        ] {
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                problems.push(Violation {
                    place: Place {
                        component: Some(k),
                        ..at(ci, field)
                    },
                    message: format!(
                        "{name} evaluates to {} at these parameter values ({}): a square root of a negative number, a division by zero or an overflow in its expression",
                        v[k],
                        values
                            .iter()
                            .map(|(k, v)| format!("{k} = {v}"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                });
                non_finite = true;
            }
        }
        if non_finite {
            continue;
        }
        let nn = d3(n, n).sqrt();
        let tt = d3(t, t).sqrt();
        if !((nn - 1.0).abs() <= TOLERANCE) {
            problems.push(Violation {
                place: at(ci, FieldName::N),
                message: format!("n must be a unit vector; |n| = {} here", fmt(nn)),
            });
        }
        if !((tt - 1.0).abs() <= TOLERANCE) {
            problems.push(Violation {
                place: at(ci, FieldName::T),
                message: format!("t must be a unit vector; |t| = {} here", fmt(tt)),
            });
        }
        let nt = d3(n, t);
        if !(nt.abs() <= TOLERANCE) {
            problems.push(Violation {
                place: at(ci, FieldName::T),
                message: format!("t must be orthogonal to n; n·t = {} here", fmt(nt)),
            });
        }
        let rn = d3(r, n);
        if !(rn > 0.0) {
            problems.push(Violation {
                place: at(ci, FieldName::R),
                message: format!(
                    "r·n must be positive (n points from the block to the neighbour); r·n = {rn} here"
                ),
            });
        }
        let half = [ev(&c.half[0]), ev(&c.half[1])];
        for (i, b) in half.iter().enumerate() {
            if !(b.is_finite() && *b > 0.0) {
                problems.push(Violation {
                    place: Place {
                        component: Some(i),
                        ..at(ci, FieldName::Half)
                    },
                    message: format!(
                        "contact half-size {} must be positive, is {b} here",
                        if i == 0 { "b_t" } else { "b_s" }
                    ),
                });
            }
        }
        if let Some(problem) = stiffness_problem(&c.stiffness, values) {
            problems.push(Violation {
                place: at(ci, FieldName::Stiffness),
                message: problem,
            });
        }
        let scale = d3(r, r).sqrt();
        for (oi, o) in rs.iter().enumerate() {
            let same = (0..3).map(|k| (r[k] - o[k]).abs()).fold(0.0, f64::max) <= TOLERANCE * scale;
            let opposite =
                (0..3).map(|k| (r[k] + o[k]).abs()).fold(0.0, f64::max) <= TOLERANCE * scale;
            if same || opposite {
                problems.push(Violation {
                    place: at(ci, FieldName::R),
                    message: format!(
                        "describes the {} neighbour as contact `{}` (each pair γ± once; γ− is implied at −r)",
                        if same { "same" } else { "opposite" },
                        p.contacts[oi].name
                    ),
                });
            }
        }
        rs.push(r);
        tessellation += 4.0 * half[0] * half[1] * rn;
    }

    if !p.open && problems.is_empty() {
        // 2D: prisms over the faces fill the block, Σ 4 b_t b_s (r·n) = V; 3D: pyramids,
        // (2/3) Σ 4 b_t b_s (r·n) = V.
        let filled = match p.dim {
            Dim::Two => tessellation,
            Dim::Three => tessellation * 2.0 / 3.0,
        };
        if !((filled - volume).abs() <= TOLERANCE * volume) {
            let rule = match p.dim {
                Dim::Two => "Σ_γ 4 b_t b_s (r·n)",
                Dim::Three => "(2/3) Σ_γ 4 b_t b_s (r·n)",
            };
            problems.push(Violation {
                place: Place::top(FieldName::Contacts),
                message: format!(
                    "contact faces do not tessellate the block: {rule} = {filled:.6e} but the block volume is {volume:.6e} (mark the packing `open` if that is intended)"
                ),
            });
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    fn running_bond() -> RawDescription {
        let v = |xs: &[&str]| xs.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        RawDescription {
            name: "running-bond".into(),
            dim: 2,
            open: false,
            params: vec![
                ("a1".into(), "0.03".into()),
                ("a2".into(), "0.015".into()),
                ("b".into(), "0.02".into()),
            ],
            block: v(&["a1", "a2", "b"]),
            blocks: vec![],
            lattice: None,
            contacts: vec![
                RawContact {
                    name: "head".into(),
                    r: v(&["a1", "0"]),
                    n: v(&["1", "0"]),
                    t: v(&["0", "1"]),
                    half: v(&["a2", "b"]),
                    ..Default::default()
                },
                RawContact {
                    name: "bed_right".into(),
                    r: v(&["a1/2", "a2"]),
                    n: v(&["0", "1"]),
                    t: v(&["-1", "0"]),
                    half: v(&["a1/2", "b"]),
                    ..Default::default()
                },
                RawContact {
                    name: "bed_left".into(),
                    r: v(&["-a1/2", "a2"]),
                    n: v(&["0", "1"]),
                    t: v(&["-1", "0"]),
                    half: v(&["a1/2", "b"]),
                    ..Default::default()
                },
            ],
            orders: None,
        }
    }

    fn messages(raw: &RawDescription) -> Vec<String> {
        match validate(raw) {
            Ok(_) => vec![],
            Err(Violations(ps)) => ps.iter().map(|p| p.to_string()).collect(),
        }
    }

    #[test]
    fn the_running_bond_is_valid() {
        let p = validate(&running_bond()).unwrap();
        assert_eq!(p.contacts.len(), 3);
        assert_eq!(p.contacts[0].s[2], Poly::int(1));
    }

    #[test]
    fn every_rule_names_its_place() {
        let mut raw = running_bond();
        raw.contacts[0].r[0] = "a3".into();
        assert_eq!(
            messages(&raw),
            vec!["contact `head`, field `r` component 1: unknown parameter `a3`"]
        );

        let mut raw = running_bond();
        raw.contacts[1].n = vec!["0".into(), "2".into()];
        assert!(
            messages(&raw)[0].contains("contact `bed_right`, field `n`: n must be a unit vector")
        );

        let mut raw = running_bond();
        raw.contacts[1].t = vec!["1".into(), "1".into()];
        let m = messages(&raw);
        assert!(
            m.iter().any(|m| m.contains("t must be a unit vector")),
            "{m:?}"
        );
        assert!(
            m.iter().any(|m| m.contains("t must be orthogonal to n")),
            "{m:?}"
        );

        let mut raw = running_bond();
        raw.contacts[0].n = vec!["-1".into(), "0".into()];
        assert!(messages(&raw)[0].contains("r·n must be positive"));

        let mut raw = running_bond();
        raw.contacts[0].half[0] = "-a2".into();
        assert!(messages(&raw)[0].contains("half-size b_t must be positive"));

        let mut raw = running_bond();
        raw.block[2] = "0".into();
        assert!(messages(&raw)[0].contains("block half-size must be positive"));

        let mut raw = running_bond();
        raw.contacts[2].r = vec!["-a1/2".into(), "-a2".into()];
        raw.contacts[2].n = vec!["0".into(), "-1".into()];
        assert!(messages(&raw)[0].contains("opposite neighbour as contact `bed_right`"));

        let mut raw = running_bond();
        raw.contacts.pop();
        assert!(messages(&raw)[0].contains("do not tessellate"));
        raw.open = true;
        assert!(messages(&raw).is_empty());

        let mut raw = running_bond();
        raw.contacts[0].r = vec!["a1".into()];
        assert!(messages(&raw)[0].contains("r (dim 2) needs 2 components here, found 1"));

        let mut raw = running_bond();
        raw.contacts[0].half[1] = "b/(a1 - a1)".into();
        assert_eq!(
            messages(&raw),
            vec!["contact `head`, field `half` component 2: division by zero"]
        );
    }

    #[test]
    fn all_problems_are_reported_at_once() {
        let mut raw = running_bond();
        raw.contacts[0].r[0] = "a3".into();
        raw.contacts[1].half[0] = "q".into();
        raw.dim = 4;
        assert_eq!(messages(&raw).len(), 3);
    }
}
