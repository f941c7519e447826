//! The stiffness blocks of one contact of a cell (DERIVATION.md §8), written once for exact
//! polynomials (the multi-field tensors, the code `packing!` emits) and for f64 (the general
//! Bloch engine's interpreter).
//!
//! A contact from block i (cell 0) to block j (cell R) has lever arms ℓ_i = p and ℓ_j = p − d
//! (p: face centre − x_i, d: x_j + R − x_i). Its face jump is δ = B_i q_i + B_j q_j with
//! q = (u, θ), B_i = \[−1, \[ℓ_i\]×\], B_j = \[1, −\[ℓ_j\]×\], and its energy
//! ½ δ·Kδ + ½ (θ_j − θ_i)·K̿(θ_j − θ_i), so
//!
//! ```text
//! k^{ii} = B_iᵀ K B_i + K̿_θθ     k^{jj} = B_jᵀ K B_j + K̿_θθ     k^{ij} = B_iᵀ K B_j − K̿_θθ
//! ```
//!
//! and k^{ji} = (k^{ij})ᵀ. The θθ part of k^{ij} that pairs the two lever arms,
//! \[ℓ_i\]×ᵀ K (−\[ℓ_j\]×), is kept apart: OC takes it at order 0. Products with exact zeros
//! are skipped, so the polynomial blocks carry the structural zeros the emitted code drops.

use crate::algebra::Scalar;

/// A 6 × 6 block over (u1, u2, u3, θ1, θ2, θ3).
pub type Block6<S> = [[S; 6]; 6];

/// The stiffness blocks of one contact over all six DOFs of each block, N/m, N, N·m.
#[derive(Clone, Debug, PartialEq)]
pub struct PairBlocks<S> {
    /// k^{ii}.
    pub ii: Block6<S>,
    /// k^{jj}.
    pub jj: Block6<S>,
    /// k^{ij} without its lever–lever part.
    pub ij_rest: Block6<S>,
    /// The lever–lever part \[ℓ_i\]×ᵀ K (−\[ℓ_j\]×) of k^{ij} (θθ only).
    pub ij_lever: Block6<S>,
}

fn neg<S: Scalar>(x: &S) -> S {
    if x.is_exact_zero() {
        S::zero_value()
    } else {
        S::zero_value().minus(x)
    }
}

/// The end map B (3 × 6) of an end with lever arm ℓ: [s·1, −s·\[ℓ\]×], s = +1 for j, −1 for i.
fn end_map<S: Scalar>(plus: bool, l: &[S; 3]) -> [[S; 6]; 3] {
    let z = S::zero_value;
    // −s [ℓ]×, [ℓ]× = [[0, −ℓz, ℓy], [ℓz, 0, −ℓx], [−ℓy, ℓx, 0]].
    let c = |x: &S, minus_in_cross: bool| {
        // The entry of [ℓ]× is ±x; the end carries −s times it.
        if minus_in_cross == plus {
            x.clone()
        } else {
            neg(x)
        }
    };
    let rot = [
        [z(), c(&l[2], true), c(&l[1], false)],
        [c(&l[2], false), z(), c(&l[0], true)],
        [c(&l[1], true), c(&l[0], false), z()],
    ];
    std::array::from_fn(|k| {
        std::array::from_fn(|m| {
            if m < 3 {
                if m == k {
                    if plus {
                        S::one_value()
                    } else {
                        neg(&S::one_value())
                    }
                } else {
                    z()
                }
            } else {
                rot[k][m - 3].clone()
            }
        })
    })
}

/// aᵀ K b for 3 × 6 a, b and 3 × 3 K, skipping exact zeros.
fn sandwich<S: Scalar>(a: &[[S; 6]; 3], k: &[[S; 3]; 3], b: &[[S; 6]; 3]) -> Block6<S> {
    let kb: [[S; 6]; 3] = std::array::from_fn(|r| {
        std::array::from_fn(|s| {
            let mut acc = S::zero_value();
            for m in 0..3 {
                if !k[r][m].is_exact_zero() && !b[m][s].is_exact_zero() {
                    acc = acc.plus(&k[r][m].times(&b[m][s]));
                }
            }
            acc
        })
    });
    std::array::from_fn(|r| {
        std::array::from_fn(|s| {
            let mut acc = S::zero_value();
            for m in 0..3 {
                if !a[m][r].is_exact_zero() && !kb[m][s].is_exact_zero() {
                    acc = acc.plus(&a[m][r].times(&kb[m][s]));
                }
            }
            acc
        })
    })
}

/// The blocks of a contact with face-centre offset p = face centre − x_i, centroid offset
/// d = x_j + R − x_i (m), face stiffness K (N/m) and face-rotation stiffness K̿ (N·m).
pub fn pair_blocks<S: Scalar>(
    p: &[S; 3],
    d: &[S; 3],
    k: &[[S; 3]; 3],
    k_bbar: &[[S; 3]; 3],
) -> PairBlocks<S> {
    pair_blocks_of_levers(p, &lever_j(p, d), k, k_bbar)
}

/// ℓ_j = p − d, m.
pub fn lever_j<S: Scalar>(p: &[S; 3], d: &[S; 3]) -> [S; 3] {
    std::array::from_fn(|m| {
        if d[m].is_exact_zero() {
            p[m].clone()
        } else {
            p[m].minus(&d[m])
        }
    })
}

/// The blocks of a contact from its lever arms ℓ_i, ℓ_j (m), K (N/m) and K̿ (N·m): products
/// of the arms, never of p and d apart (which would cancel where ℓ_j is short).
pub fn pair_blocks_of_levers<S: Scalar>(
    li: &[S; 3],
    lj: &[S; 3],
    k: &[[S; 3]; 3],
    k_bbar: &[[S; 3]; 3],
) -> PairBlocks<S> {
    let b_i = end_map(false, li);
    let b_j = end_map(true, lj);
    let mut ii = sandwich(&b_i, k, &b_i);
    let mut jj = sandwich(&b_j, k, &b_j);
    let k_ij = sandwich(&b_i, k, &b_j);
    // The lever–lever part: the θθ block of B_iᵀ K B_j is exactly [ℓ_i]×ᵀ K (−[ℓ_j]×).
    let mut ij_lever: Block6<S> = std::array::from_fn(|_| std::array::from_fn(|_| S::zero_value()));
    let mut ij_rest = k_ij;
    for r in 3..6 {
        for s in 3..6 {
            ij_lever[r][s] = std::mem::replace(&mut ij_rest[r][s], S::zero_value());
        }
    }
    for r in 0..3 {
        for s in 0..3 {
            let kb = &k_bbar[r][s];
            if kb.is_exact_zero() {
                continue;
            }
            let add = |x: &S| {
                if x.is_exact_zero() {
                    kb.clone()
                } else {
                    x.plus(kb)
                }
            };
            let sub = |x: &S| {
                if x.is_exact_zero() {
                    neg(kb)
                } else {
                    x.minus(kb)
                }
            };
            ii[3 + r][3 + s] = add(&ii[3 + r][3 + s]);
            jj[3 + r][3 + s] = add(&jj[3 + r][3 + s]);
            ij_rest[3 + r][3 + s] = sub(&ij_rest[3 + r][3 + s]);
        }
    }
    PairBlocks {
        ii,
        jj,
        ij_rest,
        ij_lever,
    }
}
