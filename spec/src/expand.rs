//! Exact symbolic expansion of a validated packing: per-contact stiffness blocks K, K̂, K̄, K̿
//! from the contact energy (DERIVATION.md §2), block volume and inertia per density, and the
//! continuum tensors c, q, d, v (§5) with their structurally zero components removed.
//!
//! Symbols: the packing's parameters, and `k`, `h` for the normal and tangential stiffness.

use crate::algebra::Poly;
use crate::model::{Contact, Dim, Packing};
use crate::validate::cross;

/// A 3×3 matrix of exact polynomials.
pub type Mat3 = [[Poly; 3]; 3];

/// The four stiffness blocks of one contact, N/m (K), N (K̂), N·m (K̄, K̿).
#[derive(Clone, Debug, PartialEq)]
pub struct ContactBlocks {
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

fn add3(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[i][j].add(&b[i][j])))
}

/// The stiffness blocks of one contact.
pub fn contact_blocks(c: &Contact) -> ContactBlocks {
    let (k, h) = (Poly::sym("k"), Poly::sym("h"));
    let (bt, bs) = (&c.half[0], &c.half[1]);
    let area4 = Poly::int(4).mul(bt).mul(bs);
    let (kk, hh) = (area4.mul(&k), area4.mul(&h));
    let (rn, rt, rs) = (cross(&c.r, &c.n), cross(&c.r, &c.t), cross(&c.r, &c.s));
    let sum3 = |a: Mat3, b: Mat3, c: Mat3| add3(&add3(&a, &b), &c);
    let bt3 = bt.mul(bt).mul(bt);
    let bs3 = bs.mul(bs).mul(bs);
    let third4 = Poly::ratio(4, 3);
    ContactBlocks {
        k: sum3(
            outer(&c.n, &c.n, &kk),
            outer(&c.t, &c.t, &hh),
            outer(&c.s, &c.s, &hh),
        ),
        k_hat: sum3(
            outer(&c.n, &rn, &kk),
            outer(&c.t, &rt, &hh),
            outer(&c.s, &rs, &hh),
        ),
        k_bar: sum3(
            outer(&rn, &rn, &kk),
            outer(&rt, &rt, &hh),
            outer(&rs, &rs, &hh),
        ),
        k_bbar: sum3(
            outer(
                &c.n,
                &c.n,
                &third4.mul(&h).mul(&bt.mul(&bs3).add(&bt3.mul(bs))),
            ),
            outer(&c.t, &c.t, &third4.mul(&k).mul(&bt.mul(&bs3))),
            outer(&c.s, &c.s, &third4.mul(&k).mul(&bt3.mul(bs))),
        ),
    }
}

/// Block volume V_b = 8 h_x h_y h_z, m³.
pub fn volume(p: &Packing) -> Poly {
    Poly::int(8)
        .mul(&p.block[0])
        .mul(&p.block[1])
        .mul(&p.block[2])
}

/// Principal moments of inertia per density (about x, y, z through the centroid), m⁵.
pub fn inertia_per_density(p: &Packing) -> [Poly; 3] {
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
pub struct Component {
    /// The tensor.
    pub tensor: Tensor,
    /// 1-based indices, in the tensor's index order (c_iajb, q_aib, d_ab, v_ibjc).
    pub indices: Vec<usize>,
    /// The exact formula in the parameters and k, h.
    pub formula: Poly,
}

impl Component {
    /// `c_1111` style label.
    pub fn label(&self) -> String {
        let idx: String = self.indices.iter().map(|i| i.to_string()).collect();
        format!("{}_{idx}", self.tensor.name())
    }
}

/// The continuum tensors of Eq. 7 (corrected, DERIVATION.md §5), non-zero components only:
/// c_iajb = (4/V) Σ r_i r_j K_ab, q_aib = (4/V) Σ K̂_ab r_i, d = (4/V) Σ K̄,
/// v_ibjc = (4/V) Σ r_i r_j (K̿ − K̄)_bc. In 2D translations run over 1, 2 and rotations over 3.
pub fn tensors(p: &Packing) -> Vec<Component> {
    let blocks: Vec<ContactBlocks> = p.contacts.iter().map(contact_blocks).collect();
    let scale = Poly::int(4)
        .div(&volume(p))
        .expect("validated block volume is non-zero");
    let (tr, rot): (Vec<usize>, Vec<usize>) = match p.dim {
        Dim::Two => (vec![0, 1], vec![2]),
        Dim::Three => (vec![0, 1, 2], vec![0, 1, 2]),
    };
    let space = tr.clone();
    let sum = |f: &dyn Fn(&Contact, &ContactBlocks) -> Poly| -> Poly {
        p.contacts
            .iter()
            .zip(&blocks)
            .fold(Poly::zero(), |acc, (c, b)| acc.add(&f(c, b)))
            .mul(&scale)
    };
    let mut out = Vec::new();
    let mut keep = |tensor: Tensor, indices: Vec<usize>, formula: Poly| {
        if !formula.is_zero() {
            out.push(Component {
                tensor,
                indices: indices.iter().map(|i| i + 1).collect(),
                formula,
            });
        }
    };
    for &i in &space {
        for &a in &tr {
            for &j in &space {
                for &b in &tr {
                    keep(
                        Tensor::C,
                        vec![i, a, j, b],
                        sum(&|c, k| c.r[i].mul(&c.r[j]).mul(&k.k[a][b])),
                    );
                }
            }
        }
    }
    for &a in &tr {
        for &i in &space {
            for &b in &rot {
                keep(
                    Tensor::Q,
                    vec![a, i, b],
                    sum(&|c, k| k.k_hat[a][b].mul(&c.r[i])),
                );
            }
        }
    }
    for &a in &rot {
        for &b in &rot {
            keep(Tensor::D, vec![a, b], sum(&|_, k| k.k_bar[a][b].clone()));
        }
    }
    for &i in &space {
        for &b in &rot {
            for &j in &space {
                for &c_ in &rot {
                    keep(
                        Tensor::V,
                        vec![i, b, j, c_],
                        sum(&|c, k| {
                            c.r[i]
                                .mul(&c.r[j])
                                .mul(&k.k_bbar[b][c_].sub(&k.k_bar[b][c_]))
                        }),
                    );
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::Expr;
    use crate::model::{RawContact, RawPacking};

    fn raw(
        name: &str,
        contacts: &[(&str, [&str; 2], [&str; 2], [&str; 2], [&str; 2])],
    ) -> RawPacking {
        let v = |xs: &[&str]| xs.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        RawPacking {
            name: name.into(),
            dim: 2,
            open: false,
            params: vec![
                ("a1".into(), "0.03".into()),
                ("a2".into(), "0.015".into()),
                ("b".into(), "0.02".into()),
            ],
            block: v(&["a1", "a2", "b"]),
            contacts: contacts
                .iter()
                .map(|(n, r, nn, t, h)| RawContact {
                    name: n.to_string(),
                    r: v(r),
                    n: v(nn),
                    t: v(t),
                    half: v(h),
                })
                .collect(),
            orders: None,
        }
    }

    fn formula(text: &str) -> Poly {
        Expr::parse(text).unwrap().lower(&|_| true).unwrap()
    }

    fn check(components: &[Component], expected: &[(&str, &str)]) {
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
