//! The multi-field tensors of a several-block cell as exact formulas (DERIVATION.md §8): the
//! coefficients of the Taylor expansion of the Bloch matrix per block pair,
//! H_ab(ξ) = h0 + i Σ_k ξ_k h1_k + Σ_kl ξ_k ξ_l h2_kl + O(ξ³). For one block they are V d,
//! V q and V (c, v) of §5 in matrix form.
//!
//! Per contact γ from block i (cell 0) to block j (cell R), with d = x_j + R − x_i, lever arms
//! ℓ_i = p and ℓ_j = p − d, B_i = \[−1, \[ℓ_i\]×\], B_j = \[1, −\[ℓ_j\]×\] and the contact blocks
//! k^{ab} = B_aᵀ K B_b (plus ±K̿ on the rotations; [`crate::pair_blocks`]), H gains k^{ii}, k^{jj}, k^{ij} e^{iξ·d} and
//! k^{ji} e^{−iξ·d}; so h0 = Σ k^{ab}, h1_k = Σ (k^{ij} d_k at (i, j), −k^{ji} d_k at (j, i)),
//! h2_kl = −½ Σ d_k d_l (k^{ij} at (i, j), k^{ji} at (j, i)).
//!
//! The formulas exist when every block is a cuboid (its centre is a polynomial in the
//! parameters); a polygon's centroid divides by its area, so polygon cells have numbers only.

use crate::algebra::Poly;
use crate::cell::{CellDescription, Shape};
use crate::cell_ir::CellIr;
use crate::model::dof_map;
use crate::pair_blocks::{Block6, pair_blocks};

/// Which coefficient of the expansion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PairOrder {
    /// h0 (N/m, N or N·m by quadrant).
    Zero,
    /// h1_k, the coefficient of i ξ_k (times m).
    One(usize),
    /// h2_kl (times m²), one entry of the symmetric h2 (h2_kl = h2_lk; the sum over k, l in
    /// H counts both), listed for k ≤ l.
    Two(usize, usize),
}

/// One non-zero coefficient as a formula in the parameters and k, h.
#[derive(Clone, Debug, PartialEq)]
pub struct PairFormula {
    /// The order.
    pub order: PairOrder,
    /// Block a (rows).
    pub from: usize,
    /// Block b (columns).
    pub to: usize,
    /// Row over the kept DOFs of a block.
    pub row: usize,
    /// Column over the kept DOFs of a block.
    pub col: usize,
    /// The formula.
    pub formula: Poly,
}

type Mat = Vec<Vec<Poly>>;

fn zeros(n: usize, m: usize) -> Mat {
    vec![vec![Poly::zero(); m]; n]
}

fn to_mat(b: &Block6<Poly>) -> Mat {
    b.iter().map(|r| r.to_vec()).collect()
}

/// Every structurally non-zero coefficient of h0, h1 and h2 per ordered block pair, over the
/// kept DOFs; `None` when a block is a polygon (no polynomial centroid).
pub fn pair_formulas(desc: &CellDescription) -> Option<Vec<PairFormula>> {
    if desc
        .blocks
        .iter()
        .any(|b| matches!(b.shape, Shape::Polygon { .. }))
    {
        return None;
    }
    // The contacts' d, p, K and K̿ as polynomials, from the cell IR (cuboids: no centroid
    // symbols).
    let ir = CellIr::of(desc);
    let n = desc.blocks.len();
    let keep = dof_map(desc.dim);
    // h[order][a][b]: 6 × 6 over all DOFs, restricted at the end.
    let orders: Vec<PairOrder> = std::iter::once(PairOrder::Zero)
        .chain((0..3).map(PairOrder::One))
        .chain((0..3).flat_map(|k| (k..3).map(move |l| PairOrder::Two(k, l))))
        .collect();
    let mut h: Vec<Vec<Vec<Mat>>> = vec![vec![vec![zeros(6, 6); n]; n]; orders.len()];
    let half = Poly::ratio(1, 2);
    for c in &ir.contacts {
        let d = &c.d;
        let blocks = pair_blocks(&c.p, d, &c.k, &c.k_bbar);
        let kij: Mat = (0..6)
            .map(|r| {
                (0..6)
                    .map(|s| blocks.ij_rest[r][s].add(&blocks.ij_lever[r][s]))
                    .collect()
            })
            .collect();
        let kji: Mat = (0..6)
            .map(|r| (0..6).map(|s| kij[s][r].clone()).collect())
            .collect();
        let (kii, kjj) = (to_mat(&blocks.ii), to_mat(&blocks.jj));
        let (i, j) = (c.from, c.to);
        for (o, order) in orders.iter().enumerate() {
            // The coefficient of this order in e^{iξ·d} (for (i, j)) and e^{−iξ·d} (for (j, i)).
            let (fwd, back) = match *order {
                PairOrder::Zero => (Poly::int(1), Poly::int(1)),
                PairOrder::One(k) => (d[k].clone(), d[k].neg()),
                PairOrder::Two(k, l) => {
                    let w = d[k].mul(&d[l]).mul(&half).neg();
                    (w.clone(), w)
                }
            };
            let mut add = |a: usize, b: usize, m: &Mat, w: &Poly| {
                for (r, row) in m.iter().enumerate() {
                    for (s, x) in row.iter().enumerate() {
                        if !x.is_zero() {
                            h[o][a][b][r][s] = h[o][a][b][r][s].add(&x.mul(w));
                        }
                    }
                }
            };
            if *order == PairOrder::Zero {
                add(i, i, &kii, &Poly::int(1));
                add(j, j, &kjj, &Poly::int(1));
            }
            add(i, j, &kij, &fwd);
            add(j, i, &kji, &back);
        }
    }
    let mut out = Vec::new();
    for (order, by_pair) in orders.iter().zip(&h) {
        for (a, row) in by_pair.iter().enumerate() {
            for (b, m) in row.iter().enumerate() {
                for (r, &gr) in keep.iter().enumerate() {
                    for (s, &gs) in keep.iter().enumerate() {
                        let f = &m[gr][gs];
                        if !f.is_zero() {
                            out.push(PairFormula {
                                order: *order,
                                from: a,
                                to: b,
                                row: r,
                                col: s,
                                formula: f.clone(),
                            });
                        }
                    }
                }
            }
        }
    }
    Some(out)
}
