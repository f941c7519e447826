//! The IR of a several-block cell: what `packing!` prints as straight-line code (DERIVATION.md
//! §8). Two parts, each from the one formula of its quantity:
//!
//! - the cell at parameter values: every block's centre, volume and inertia (cuboids:
//!   [`cuboid_mass`]; polygons: the exact polygon integrals at run time), every contact's d, p, K
//!   and K̿, as exact polynomials (a polygon's centroid enters as the symbols `__g{b}x`,
//!   `__g{b}y`, computed first);
//! - the stiffness blocks of every contact over the kept DOFs ([`crate::pair_blocks`]) as polynomials
//!   in that contact's own numbers ℓ_i = p, ℓ_j = p − d, K, K̿ (symbols `p0`…, `l0`…, `k00`…,
//!   `kb00`…; products of the lever arms, so nothing cancels where an arm is short), with every
//!   number that is structurally zero in the description set to 0, so the blocks' structural
//!   zeros are known at compile time and the emitted code drops them.
//!
//! The zero pattern is part of the IR ([`ContactIr::zero`]): the emitted code applies to a
//! numeric cell only if every number it takes as zero is exactly zero there (the cell the code
//! itself builds always is: a zero polynomial prints as `0.0`).

use crate::algebra::Poly;
use crate::cell::{CellDescription, Shape, cuboid_mass};
use crate::expand::Mat3;
use crate::model::{Dim, dof_map};
use crate::pair_blocks::{lever_j, pair_blocks_of_levers};

/// A block of the IR.
#[derive(Clone, Debug, PartialEq)]
pub enum BlockIr {
    /// A cuboid: everything a polynomial in the parameters.
    Cuboid {
        /// Centre, m.
        centre: [Poly; 3],
        /// Half-sizes, m.
        half: [Poly; 3],
        /// Volume, m³.
        volume: Poly,
        /// Principal moments of inertia per density, m⁵.
        inertia_per_density: [Poly; 3],
    },
    /// A polygon: its vertices and half-thickness; centroid, area and polar moment follow from
    /// the polygon integrals at run time.
    Polygon {
        /// Vertices [x, y], m.
        vertices: Vec<[Poly; 2]>,
        /// Half the thickness, m.
        half_z: Poly,
    },
}

/// One contact of the IR.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactIr {
    /// Its name.
    pub name: String,
    /// Block i.
    pub from: usize,
    /// Block j.
    pub to: usize,
    /// d = x_j + R − x_i, m.
    pub d: [Poly; 3],
    /// p = face centre − x_i, m.
    pub p: [Poly; 3],
    /// K, N/m.
    pub k: Mat3,
    /// K̿, N·m.
    pub k_bbar: Mat3,
    /// Which of the contact's numbers are structurally zero: ℓ_i = p (3), ℓ_j = p − d (3),
    /// K (9, row-major), K̿ (9), in that order (the order of [`ContactIr::symbols`]).
    pub zero: Vec<bool>,
    /// k^{ii} over the kept DOFs, in the contact's own symbols.
    pub ii: Vec<Vec<Poly>>,
    /// k^{jj}.
    pub jj: Vec<Vec<Poly>>,
    /// k^{ij} without its lever–lever part.
    pub ij_rest: Vec<Vec<Poly>>,
    /// The lever–lever part of k^{ij}.
    pub ij_lever: Vec<Vec<Poly>>,
}

/// Where a contact's symbol reads its number from a numeric contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// `p[k]` (ℓ_i).
    P(usize),
    /// `p[k] − d[k]` (ℓ_j).
    LeverJ(usize),
    /// `K[(r, s)]`.
    K(usize, usize),
    /// `K̿[(r, s)]`.
    KBbar(usize, usize),
}

impl ContactIr {
    /// The 24 symbols of a contact's numbers with their sources, in the order of `zero`.
    pub fn symbols() -> Vec<(String, Source)> {
        let mut out = Vec::with_capacity(24);
        for k in 0..3 {
            out.push((format!("p{k}"), Source::P(k)));
        }
        for k in 0..3 {
            out.push((format!("l{k}"), Source::LeverJ(k)));
        }
        for r in 0..3 {
            for s in 0..3 {
                out.push((format!("k{r}{s}"), Source::K(r, s)));
            }
        }
        for r in 0..3 {
            for s in 0..3 {
                out.push((format!("kb{r}{s}"), Source::KBbar(r, s)));
            }
        }
        out
    }
}

/// The IR of a cell.
#[derive(Clone, Debug, PartialEq)]
pub struct CellIr {
    /// 2D or 3D.
    pub dim: Dim,
    /// The kept DOFs of a block (indices into u1, u2, u3, θ1, θ2, θ3).
    pub dofs: Vec<usize>,
    /// The blocks.
    pub blocks: Vec<BlockIr>,
    /// Each block's density, kg/m³ (a polynomial in the parameters and `rho`).
    pub rho: Vec<Poly>,
    /// The lattice vectors, m.
    pub lattice: Vec<[Poly; 3]>,
    /// The contacts.
    pub contacts: Vec<ContactIr>,
}

/// The symbols of a polygon block's centroid.
pub fn centroid_symbols(block: usize) -> [String; 2] {
    [format!("__g{block}x"), format!("__g{block}y")]
}

fn v3(f: impl Fn(usize) -> Poly) -> [Poly; 3] {
    std::array::from_fn(f)
}

impl CellIr {
    /// The IR of a validated cell.
    pub fn of(desc: &CellDescription) -> CellIr {
        let blocks: Vec<BlockIr> = desc
            .blocks
            .iter()
            .map(|b| match &b.shape {
                Shape::Cuboid { centre, half } => {
                    let (volume, inertia_per_density) = cuboid_mass(half);
                    BlockIr::Cuboid {
                        centre: centre.clone(),
                        half: half.clone(),
                        volume,
                        inertia_per_density,
                    }
                }
                Shape::Polygon { vertices, half_z } => BlockIr::Polygon {
                    vertices: vertices.clone(),
                    half_z: half_z.clone(),
                },
            })
            .collect();
        let centres: Vec<[Poly; 3]> = blocks
            .iter()
            .enumerate()
            .map(|(i, b)| match b {
                BlockIr::Cuboid { centre, .. } => centre.clone(),
                BlockIr::Polygon { .. } => {
                    let [x, y] = centroid_symbols(i);
                    [Poly::sym(&x), Poly::sym(&y), Poly::zero()]
                }
            })
            .collect();
        let keep = dof_map(desc.dim);
        let half = Poly::ratio(1, 2);
        let contacts = desc
            .contacts
            .iter()
            .map(|c| {
                let mut d = v3(|k| centres[c.to][k].sub(&centres[c.from][k]));
                for (m, l) in desc.lattice.iter().enumerate() {
                    let times = Poly::int(c.cell[m]);
                    for (dk, lk) in d.iter_mut().zip(l) {
                        *dk = dk.add(&lk.mul(&times));
                    }
                }
                let p = match &c.at {
                    Some(a) => v3(|k| a[k].sub(&centres[c.from][k])),
                    None => v3(|k| d[k].mul(&half)),
                };
                let (k, k_bbar) = c.face_blocks();
                let lj = lever_j(&p, &d);
                let mut zero: Vec<bool> = p.iter().chain(&lj).map(Poly::is_zero).collect();
                zero.extend(k.iter().flatten().map(Poly::is_zero));
                zero.extend(k_bbar.iter().flatten().map(Poly::is_zero));
                let sym: Vec<Poly> = ContactIr::symbols()
                    .iter()
                    .zip(&zero)
                    .map(|((s, _), &z)| if z { Poly::zero() } else { Poly::sym(s) })
                    .collect();
                let ps: [Poly; 3] = v3(|k| sym[k].clone());
                let ls: [Poly; 3] = v3(|k| sym[3 + k].clone());
                let ks: [[Poly; 3]; 3] =
                    std::array::from_fn(|r| v3(|s| sym[6 + 3 * r + s].clone()));
                let kbs: [[Poly; 3]; 3] =
                    std::array::from_fn(|r| v3(|s| sym[15 + 3 * r + s].clone()));
                let b = pair_blocks_of_levers(&ps, &ls, &ks, &kbs);
                let kept = |m: &[[Poly; 6]; 6]| -> Vec<Vec<Poly>> {
                    keep.iter()
                        .map(|&r| keep.iter().map(|&s| m[r][s].clone()).collect())
                        .collect()
                };
                ContactIr {
                    name: c.name.clone(),
                    from: c.from,
                    to: c.to,
                    ii: kept(&b.ii),
                    jj: kept(&b.jj),
                    ij_rest: kept(&b.ij_rest),
                    ij_lever: kept(&b.ij_lever),
                    d,
                    p,
                    k,
                    k_bbar,
                    zero,
                }
            })
            .collect();
        CellIr {
            dim: desc.dim,
            dofs: keep.to_vec(),
            blocks,
            rho: desc.blocks.iter().map(|b| b.rho.clone()).collect(),
            lattice: desc.lattice.clone(),
            contacts,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pair_blocks::pair_blocks;
    use crate::validate::{Validated, validate_any};

    /// The fixtures' two stacked squares, validated.
    fn squares() -> CellDescription {
        match validate_any(&crate::fixtures::squares()) {
            Ok(Validated::Cell(c)) => c,
            other => panic!("not a cell: {other:?}"),
        }
    }

    #[test]
    fn an_axis_aligned_bed_joint_has_the_expected_structural_zeros() {
        let ir = CellIr::of(&squares());
        let bed = &ir.contacts[0];
        // p = (0, a, 0), ℓ_j = (0, −a, 0); K = diag(4ab h, 4ab k, 4ab h) (n = y, t = −x).
        let z = &bed.zero;
        assert_eq!(&z[..6], &[true, false, true, true, false, true]);
        let k_zero: Vec<bool> = z[6..15].to_vec();
        assert_eq!(
            k_zero,
            vec![false, true, true, true, false, true, true, true, false]
        );
        // k^{ii}: u1 couples to θ3 through ℓ_y, u2 does not (ℓ_x = 0).
        assert!(!bed.ii[0][2].is_zero());
        assert!(bed.ii[1][2].is_zero());
        assert!(bed.ii[0][1].is_zero());
        // No lever–lever part outside θθ.
        assert!(bed.ij_lever[0][0].is_zero() && !bed.ij_lever[2][2].is_zero());
    }

    #[test]
    fn the_blocks_at_a_contacts_numbers_are_the_numeric_formula() {
        let desc = squares();
        let ir = CellIr::of(&desc);
        let value = |n: &str| match n {
            "a" => 0.05,
            "b" => 0.02,
            "k" => 5.12e11,
            "h" => 2.22e11,
            _ => f64::NAN,
        };
        let g = desc.geometry(&value);
        for (c, (ci, cg)) in desc
            .contacts
            .iter()
            .zip(ir.contacts.iter().zip(&g.contacts))
        {
            let (k, kb) = c.face_blocks();
            let k: [[f64; 3]; 3] =
                std::array::from_fn(|r| std::array::from_fn(|s| k[r][s].eval(&value)));
            let kb: [[f64; 3]; 3] =
                std::array::from_fn(|r| std::array::from_fn(|s| kb[r][s].eval(&value)));
            let lj = lever_j(&cg.p, &cg.d);
            let numbers: Vec<f64> =
                cg.p.iter()
                    .chain(&lj)
                    .copied()
                    .chain(k.iter().flatten().copied())
                    .chain(kb.iter().flatten().copied())
                    .collect();
            let syms = ContactIr::symbols();
            let at = |n: &str| {
                let i = syms
                    .iter()
                    .position(|(s, _)| s == n)
                    .expect("a contact symbol");
                numbers[i]
            };
            let want = pair_blocks(&cg.p, &cg.d, &k, &kb);
            for (got, want) in [
                (&ci.ii, &want.ii),
                (&ci.jj, &want.jj),
                (&ci.ij_rest, &want.ij_rest),
                (&ci.ij_lever, &want.ij_lever),
            ] {
                for (r, &gr) in ir.dofs.iter().enumerate() {
                    for (s, &gs) in ir.dofs.iter().enumerate() {
                        let x = got[r][s].eval(&at);
                        let w = want[gr][gs];
                        assert!(
                            (x - w).abs() <= 1e-15 * w.abs().max(1.0),
                            "{} ({r}, {s}): {x} vs {w}",
                            c.name
                        );
                        if got[r][s].is_zero() {
                            assert_eq!(w, 0.0, "{}: a structural zero that is not zero", c.name);
                        }
                    }
                }
            }
            // A structural zero of the numbers is an exact zero of the geometry.
            for (&z, &x) in ci.zero.iter().zip(&numbers) {
                if z {
                    assert_eq!(x, 0.0, "{}", c.name);
                }
            }
        }
    }
}
