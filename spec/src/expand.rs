//! Exact symbolic expansion of a validated description: per-contact springs and stiffness
//! blocks K, K̂, K̄, K̿ from the contact energy (DERIVATION.md §2), block volume and inertia per
//! density, and the continuum tensors c, q, d, v (§5) with their structurally zero components
//! removed. [`crate::ir::Ir`] gathers these; each formula is written here once.
//!
//! Symbols: the description's parameters, and `k`, `h` for the normal and tangential stiffness.

use crate::algebra::{Poly, Scalar};
use crate::model::{Contact, Description, Dim};
use crate::validate::cross;

/// A 3×3 matrix of exact polynomials.
pub type Mat3 = [[Poly; 3]; 3];

/// The four stiffness blocks of one contact as exact polynomials, N/m (K), N (K̂), N·m (K̄, K̿).
#[derive(Clone, Debug, PartialEq)]
pub struct SymbolicBlocks {
    /// K = 4 b_t b_s (k n⊗n + h t⊗t + h s⊗s).
    pub k: Mat3,
    /// K̂ = 4 b_t b_s (k n⊗(r×n) + h t⊗(r×t) + h s⊗(r×s)).
    pub k_hat: Mat3,
    /// K̄ = 4 b_t b_s (k (r×n)⊗(r×n) + h (r×t)⊗(r×t) + h (r×s)⊗(r×s)).
    pub k_bar: Mat3,
    /// K̿ = (4/3)(h (b_t b_s³ + b_t³ b_s) n⊗n + k b_t b_s³ t⊗t + k b_t³ b_s s⊗s).
    pub k_bbar: Mat3,
}

fn outer(a: &[Poly; 3], b: &[Poly; 3], w: &Poly) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i].mul(&b[j]).mul(w)))
}

fn sum_outer(terms: [(&[Poly; 3], &[Poly; 3], &Poly); 3]) -> Mat3 {
    let mut out: Mat3 = Default::default();
    for (a, b, w) in terms {
        let m = outer(a, b, w);
        for (row, mrow) in out.iter_mut().zip(&m) {
            for (x, y) in row.iter_mut().zip(mrow) {
                *x = x.add(y);
            }
        }
    }
    out
}

/// The terms of one contact: frame, stiffness (the joint's own k_n, k_t; by default the
/// material's k, h), springs and blocks.
pub fn contact_terms(c: &Contact) -> ContactTerms {
    let stiffness = c.stiffness.clone();
    let (bt, bs) = (&c.half[0], &c.half[1]);
    let area4 = Poly::int(4).mul(bt).mul(bs);
    let springs = [
        area4.mul(&stiffness[0]),
        area4.mul(&stiffness[1]),
        area4.mul(&stiffness[1]),
    ];
    let frame = [c.n.clone(), c.t.clone(), c.s.clone()];
    let lever = frame.clone().map(|d| cross(&c.r, &d));
    let [n, t, s] = &frame;
    let [wn, wt, ws] = &springs;
    let (rn, rt, rs) = (&lever[0], &lever[1], &lever[2]);
    // The face's second moments (§1): ∫x_t² dA = (4/3) b_t³ b_s, ∫x_s² dA = (4/3) b_t b_s³.
    let third4 = Poly::ratio(4, 3);
    let bt3 = bt.mul(bt).mul(bt);
    let bs3 = bs.mul(bs).mul(bs);
    let (kn, kt) = (&stiffness[0], &stiffness[1]);
    let twist_n = third4.mul(kt).mul(&bt.mul(&bs3).add(&bt3.mul(bs)));
    let twist_t = third4.mul(kn).mul(&bt.mul(&bs3));
    let twist_s = third4.mul(kn).mul(&bt3.mul(bs));
    let blocks = SymbolicBlocks {
        k: sum_outer([(n, n, wn), (t, t, wt), (s, s, ws)]),
        k_hat: sum_outer([(n, rn, wn), (t, rt, wt), (s, rs, ws)]),
        k_bar: sum_outer([(rn, rn, wn), (rt, rt, wt), (rs, rs, ws)]),
        k_bbar: sum_outer([(n, n, &twist_n), (t, t, &twist_t), (s, s, &twist_s)]),
    };
    ContactTerms {
        name: c.name.clone(),
        r: c.r.clone(),
        frame,
        stiffness,
        springs,
        blocks,
    }
}

/// Block volume V_b = 8 h_x h_y h_z, m³.
pub fn volume(p: &Description) -> Poly {
    Poly::int(8)
        .mul(&p.block[0])
        .mul(&p.block[1])
        .mul(&p.block[2])
}

/// Principal moments of inertia per density (about x, y, z through the centroid), m⁵.
pub fn inertia_per_density(p: &Description) -> [Poly; 3] {
    let v = volume(p);
    let sq: Vec<Poly> = p.block.iter().map(|h| h.mul(h)).collect();
    let third = Poly::ratio(1, 3);
    [
        v.mul(&third).mul(&sq[1].add(&sq[2])),
        v.mul(&third).mul(&sq[0].add(&sq[2])),
        v.mul(&third).mul(&sq[0].add(&sq[1])),
    ]
}

/// Which tensor a component belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Tensor {
    /// c_iajb, N/m²: ∇·(c:∇u).
    C,
    /// q_aib, N/m²: q:∇θ.
    Q,
    /// d_ab, N/m²: d·θ.
    D,
    /// v_ibjc, N: ∇·(v:∇θ).
    V,
}

impl Tensor {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Tensor::C => "c",
            Tensor::Q => "q",
            Tensor::D => "d",
            Tensor::V => "v",
        }
    }
}

/// One non-zero tensor component with its exact formula.
#[derive(Clone, Debug, PartialEq)]
pub struct TensorFormula {
    /// The tensor.
    pub tensor: Tensor,
    /// 1-based indices, in the tensor's index order (c_iajb, q_aib, d_ab, v_ibjc).
    pub indices: Vec<usize>,
    /// The exact formula in the parameters and k, h.
    pub formula: Poly,
}

impl TensorFormula {
    /// `c_1111` style label.
    pub fn label(&self) -> String {
        let idx: String = self.indices.iter().map(|i| i.to_string()).collect();
        format!("{}_{idx}", self.tensor.name())
    }
}

/// One contact's contribution to a component of Eq. 7 (corrected, DERIVATION.md §5), with
/// `scale` = 4/V_b and 0-based indices in the tensor's index order:
/// c_iajb = scale r_i r_j K_ab, q_aib = scale K̂_ab r_i, d_ab = scale K̄_ab,
/// v_ibjc = scale r_i r_j (K̿ − K̄)_bc. The one definition of the tensors, for exact
/// polynomials and for f64.
#[inline]
pub fn tensor_term<S: Scalar>(
    tensor: Tensor,
    idx: &[usize],
    scale: &S,
    r: &[S; 3],
    block: impl Fn(BlockKind, usize, usize) -> S,
) -> S {
    match tensor {
        Tensor::C => {
            scale
                .times(&r[idx[0]])
                .times(&r[idx[2]])
                .times(&block(BlockKind::K, idx[1], idx[3]))
        }
        Tensor::Q => scale
            .times(&block(BlockKind::KHat, idx[0], idx[2]))
            .times(&r[idx[1]]),
        Tensor::D => scale.times(&block(BlockKind::KBar, idx[0], idx[1])),
        Tensor::V => {
            let (b, c) = (idx[1], idx[3]);
            scale
                .times(&r[idx[0]])
                .times(&r[idx[2]])
                .times(&block(BlockKind::KBbar, b, c).minus(&block(BlockKind::KBar, b, c)))
        }
    }
}

/// Every index tuple (0-based) of a tensor over the axes a dimension keeps: space and
/// translations over its translation axes, rotations over its rotation axes.
pub fn tensor_indices(tensor: Tensor, dim: Dim) -> Vec<Vec<usize>> {
    let tr: Vec<usize> = dim.translations().collect();
    let rot: Vec<usize> = dim.rotations().collect();
    let space = &tr;
    let axes: Vec<&[usize]> = match tensor {
        Tensor::C => vec![space, &tr, space, &tr],
        Tensor::Q => vec![&tr, space, &rot],
        Tensor::D => vec![&rot, &rot],
        Tensor::V => vec![space, &rot, space, &rot],
    };
    let mut out = vec![Vec::new()];
    for a in axes {
        out = out
            .into_iter()
            .flat_map(|prefix| {
                a.iter().map(move |&i| {
                    let mut p = prefix.clone();
                    p.push(i);
                    p
                })
            })
            .collect();
    }
    out
}

/// The continuum tensors' structurally non-zero components as exact formulas, from the
/// contacts' terms and the block volume.
pub fn tensors_of(dim: Dim, contacts: &[ContactTerms], volume: &Poly) -> Vec<TensorFormula> {
    let scale = Poly::int(4)
        .div(volume)
        .expect("validated block volume is non-zero");
    let mut out = Vec::new();
    for tensor in [Tensor::C, Tensor::Q, Tensor::D, Tensor::V] {
        for idx in tensor_indices(tensor, dim) {
            let formula = contacts.iter().fold(Poly::zero(), |acc, c| {
                acc.add(&tensor_term(tensor, &idx, &scale, &c.r, |kind, a, b| {
                    c.block(kind)[a][b].clone()
                }))
            });
            if !formula.is_zero() {
                out.push(TensorFormula {
                    tensor,
                    indices: idx.iter().map(|i| i + 1).collect(),
                    formula,
                });
            }
        }
    }
    out
}

/// The continuum tensors of a description, non-zero components only (as [`crate::ir::Ir`]
/// holds them). In 2D translations run over 1, 2 and rotations over 3.
pub fn tensors(p: &Description) -> Vec<TensorFormula> {
    let contacts: Vec<ContactTerms> = p.contacts.iter().map(contact_terms).collect();
    tensors_of(p.dim, &contacts, &volume(p))
}

// Contact terms: what the IR (`crate::ir`) assembles into every model's matrix.

/// One of the four stiffness blocks of a contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BlockKind {
    /// K, N/m.
    K,
    /// K̂, N.
    KHat,
    /// K̄, N·m.
    KBar,
    /// K̿, N·m.
    KBbar,
}

/// One contact's terms: geometry, springs and symbolic stiffness blocks.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactTerms {
    /// The contact's name.
    pub name: String,
    /// Half-vector r to the face centroid, m.
    pub r: [Poly; 3],
    /// The face frame n, t, s.
    pub frame: [[Poly; 3]; 3],
    /// Spring stiffness per unit area along n and along t, s (today the material's k, h),
    /// N/m³.
    pub stiffness: [Poly; 2],
    /// Spring stiffness of the face along n, t, s: 4 b_t b_s (k_n, k_t, k_t), N/m.
    pub springs: [Poly; 3],
    /// K, K̂, K̄, K̿.
    pub blocks: SymbolicBlocks,
}

impl ContactTerms {
    /// One block as exact polynomials.
    pub fn block(&self, kind: BlockKind) -> &Mat3 {
        match kind {
            BlockKind::K => &self.blocks.k,
            BlockKind::KHat => &self.blocks.k_hat,
            BlockKind::KBar => &self.blocks.k_bar,
            BlockKind::KBbar => &self.blocks.k_bbar,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::Expr;
    use crate::model::{RawContact, RawDescription};

    /// A contact as (name, r, n, t, half) component strings.
    type ContactStrings<'a> = (
        &'a str,
        [&'a str; 2],
        [&'a str; 2],
        [&'a str; 2],
        [&'a str; 2],
    );

    fn raw(name: &str, contacts: &[ContactStrings<'_>]) -> RawDescription {
        let v = |xs: &[&str]| xs.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        RawDescription {
            name: name.into(),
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
            contacts: contacts
                .iter()
                .map(|(n, r, nn, t, h)| RawContact {
                    name: n.to_string(),
                    r: v(r),
                    n: v(nn),
                    t: v(t),
                    half: v(h),
                    ..Default::default()
                })
                .collect(),
            orders: None,
        }
    }

    fn formula(text: &str) -> Poly {
        Expr::parse(text).unwrap().lower(&|_| true).unwrap()
    }

    fn check(components: &[TensorFormula], expected: &[(&str, &str)]) {
        for (label, text) in expected {
            let c = components
                .iter()
                .find(|c| c.label() == *label)
                .unwrap_or_else(|| panic!("{label} missing"));
            assert_eq!(c.formula, formula(text), "{label}: got {}", c.formula);
        }
        assert_eq!(
            components.len(),
            expected.len(),
            "{:?}",
            components.iter().map(|c| c.label()).collect::<Vec<_>>()
        );
    }

    #[test]
    fn running_bond_tensors_match_the_derivation() {
        let p = crate::validate(&raw(
            "running",
            &[
                ("head", ["a1", "0"], ["1", "0"], ["0", "1"], ["a2", "b"]),
                (
                    "bed_right",
                    ["a1/2", "a2"],
                    ["0", "1"],
                    ["-1", "0"],
                    ["a1/2", "b"],
                ),
                (
                    "bed_left",
                    ["-a1/2", "a2"],
                    ["0", "1"],
                    ["-1", "0"],
                    ["a1/2", "b"],
                ),
            ],
        ))
        .unwrap();
        check(
            &tensors(&p),
            &[
                ("c_1111", "a1*(a1*h + 4*a2*k)/(2*a2)"),
                ("c_1212", "a1*(a1*k + 4*a2*h)/(2*a2)"),
                ("c_2121", "2*a2*h"),
                ("c_2222", "2*a2*k"),
                ("q_123", "-2*a2*h"),
                ("q_213", "a1*(a1*k + 4*a2*h)/(2*a2)"),
                ("d_33", "a1^2*k/(2*a2) + 2*a1*h + 2*a2*h"),
                (
                    "v_1313",
                    "a1*(-a1^3*k - 24*a1^2*a2*h - 6*a1*a2^2*h + 8*a2^3*k)/(12*a2)",
                ),
                ("v_2323", "-a2*(a1^2*k + 6*a2^2*h)/3"),
            ],
        );
    }

    #[test]
    fn stack_bond_tensors() {
        let p = crate::validate(&raw(
            "stack",
            &[
                ("head", ["a1", "0"], ["1", "0"], ["0", "1"], ["a2", "b"]),
                ("bed", ["0", "a2"], ["0", "1"], ["-1", "0"], ["a1", "b"]),
            ],
        ))
        .unwrap();
        let comps = tensors(&p);
        let get = |l: &str| {
            comps
                .iter()
                .find(|c| c.label() == l)
                .map(|c| c.formula.clone())
                .unwrap_or_default()
        };
        assert_eq!(get("c_1111"), formula("2*a1*k"));
        assert_eq!(get("c_2222"), formula("2*a2*k"));
        assert_eq!(get("c_1212"), formula("2*a1*h"));
        assert_eq!(get("c_2121"), formula("2*a2*h"));
        assert_eq!(get("d_33"), formula("2*h*(a1 + a2)"));
    }

    #[test]
    fn cuboid_inertia() {
        let p = crate::validate(&raw(
            "stack",
            &[
                ("head", ["a1", "0"], ["1", "0"], ["0", "1"], ["a2", "b"]),
                ("bed", ["0", "a2"], ["0", "1"], ["-1", "0"], ["a1", "b"]),
            ],
        ))
        .unwrap();
        assert_eq!(volume(&p), formula("8*a1*a2*b"));
        assert_eq!(
            inertia_per_density(&p)[2],
            formula("8*a1*a2*b*(a1^2 + a2^2)/3")
        );
    }
}
