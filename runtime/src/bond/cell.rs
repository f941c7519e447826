//! The numeric model of a periodic cell of several blocks (DERIVATION.md §8): blocks with
//! centroid, mass and inertia; contacts between a block of cell 0 and a block of the cell at a
//! lattice offset, with their face stiffness K and face-rotation stiffness K̿.

use super::BondError;
use crate::discrete::{Dim, Discrete, dof_map};
use nalgebra::{Matrix3, Vector3};

/// One block of the cell.
#[derive(Clone, Debug, PartialEq)]
pub struct CellBlock {
    /// The block's name.
    pub name: String,
    /// Centroid x_b, m.
    pub centroid: Vector3<f64>,
    /// Mass m_b, kg.
    pub mass: f64,
    /// Principal moments of inertia about x, y, z through the centroid, kg·m² (only J_zz
    /// matters in 2D).
    pub inertia: Vector3<f64>,
}

/// One contact γ: block `from` of cell 0 touches block `to` of the cell at lattice offset R.
#[derive(Clone, Debug, PartialEq)]
pub struct CellContact {
    /// The contact's name.
    pub name: String,
    /// Index of block i (cell 0).
    pub from: usize,
    /// Index of block j (cell R).
    pub to: usize,
    /// d = x_to + R − x_from, centroid to centroid, m.
    pub d: Vector3<f64>,
    /// p = face centre − x_from, m (lever arms ℓ_i = p, ℓ_j = p − d).
    pub p: Vector3<f64>,
    /// Face stiffness K = 4 b_t b_s (k n⊗n + h t⊗t + h s⊗s), N/m.
    pub k: Matrix3<f64>,
    /// Face-rotation stiffness K̿ (DERIVATION.md §2), N·m.
    pub k_bbar: Matrix3<f64>,
}

/// The numeric model of a periodic cell at given parameters and material.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// The cell's (packing's) name.
    pub name: String,
    /// 2D in-plane or 3D.
    pub dim: Dim,
    /// Lattice vectors L_1, L_2 (3D: 2 or 3 of them; 2 for a wall open in z), m.
    pub lattice: Vec<Vector3<f64>>,
    /// Cell volume, m³ (2D: area × thickness).
    pub volume: f64,
    /// The blocks of the cell.
    pub blocks: Vec<CellBlock>,
    /// The contacts, each physical contact once.
    pub contacts: Vec<CellContact>,
    /// The code `packing!` compiled for this cell's packing, if any (used where it applies).
    pub code: Option<super::CellCode>,
}

impl Cell {
    /// The one-block cell of a [`Discrete`]: one block at the origin, each contact from block
    /// 0 to block 0 with d = 2r, p = r and the contact's K and K̿; volume = block volume.
    ///
    /// The lattice is derived: the first linearly independent 2r vectors in contact order, at
    /// most `dim` of them (2 in 2D; 2 or 3 in 3D). For every built-in packing these form a
    /// basis of the lattice the 2r vectors generate; where they only span a sublattice, set
    /// [`Cell::lattice`] afterwards (the lattice is only used by checks and tests; the Bloch
    /// matrix does not need it).
    pub fn from_discrete(d: &Discrete) -> Cell {
        let mut lattice: Vec<Vector3<f64>> = Vec::new();
        let want = d.dim.components();
        for c in &d.contacts {
            if lattice.len() == want {
                break;
            }
            let v = 2.0 * c.r;
            if independent(&lattice, &v) {
                lattice.push(v);
            }
        }
        Cell {
            name: "one-block".into(),
            dim: d.dim,
            lattice,
            volume: d.volume,
            blocks: vec![CellBlock {
                name: "block".into(),
                centroid: Vector3::zeros(),
                mass: d.mass,
                inertia: d.inertia,
            }],
            contacts: d
                .contacts
                .iter()
                .map(|c| CellContact {
                    name: c.name.clone(),
                    from: 0,
                    to: 0,
                    d: 2.0 * c.r,
                    p: c.r,
                    k: c.k,
                    k_bbar: c.k_bbar,
                })
                .collect(),
            code: None,
        }
    }

    /// Degrees of freedom per block (3 in 2D, 6 in 3D).
    pub fn dofs(&self) -> usize {
        dof_map(self.dim).len()
    }

    /// Size of the Bloch matrix, n_blocks · dofs.
    pub fn n_dof(&self) -> usize {
        self.blocks.len() * self.dofs()
    }

    /// Total mass Σ m_b, kg.
    pub fn total_mass(&self) -> f64 {
        self.blocks.iter().map(|b| b.mass).sum()
    }

    /// Mass or moment of inertia of every DOF (block after block), kg or kg·m².
    pub fn dof_masses(&self) -> Vec<f64> {
        let map = dof_map(self.dim);
        self.blocks
            .iter()
            .flat_map(|b| {
                map.iter()
                    .map(move |&g| if g < 3 { b.mass } else { b.inertia[g - 3] })
            })
            .collect()
    }

    /// Checks that the cell can be solved: at least one block, contact indices in range,
    /// every number finite, masses and the kept moments of inertia positive, a positive
    /// volume, the lattice count of the dimension, and no contact of a block with itself at
    /// zero offset.
    pub fn check(&self) -> Result<(), BondError> {
        if self.blocks.is_empty() {
            return Err(BondError::NoBlocks);
        }
        if !(self.volume.is_finite() && self.volume > 0.0) {
            return Err(BondError::Volume(self.volume));
        }
        let range = match self.dim {
            Dim::Two => 2..=2,
            Dim::Three => 2..=3,
        };
        if !range.contains(&self.lattice.len()) {
            return Err(BondError::Lattice {
                got: self.lattice.len(),
            });
        }
        if self.lattice.iter().any(|v| !finite3(v)) {
            return Err(BondError::NotFinite("a lattice vector".into()));
        }
        let rotations: Vec<usize> = self.dim.rotations().collect();
        for b in &self.blocks {
            if !(b.mass.is_finite() && b.mass > 0.0) {
                return Err(BondError::Mass {
                    block: b.name.clone(),
                    value: b.mass,
                });
            }
            if !finite3(&b.centroid) || !finite3(&b.inertia) {
                return Err(BondError::NotFinite(format!("block `{}`", b.name)));
            }
            for &a in &rotations {
                if b.inertia[a] <= 0.0 {
                    return Err(BondError::Inertia {
                        block: b.name.clone(),
                        axis: a,
                        value: b.inertia[a],
                    });
                }
            }
        }
        let n = self.blocks.len();
        for c in &self.contacts {
            for index in [c.from, c.to] {
                if index >= n {
                    return Err(BondError::BlockIndex {
                        contact: c.name.clone(),
                        index,
                        blocks: n,
                    });
                }
            }
            let finite = finite3(&c.d)
                && finite3(&c.p)
                && c.k.iter().all(|v| v.is_finite())
                && c.k_bbar.iter().all(|v| v.is_finite());
            if !finite {
                return Err(BondError::NotFinite(format!("contact `{}`", c.name)));
            }
            if c.from == c.to && c.d == Vector3::zeros() {
                return Err(BondError::SelfContact(c.name.clone()));
            }
        }
        Ok(())
    }
}

fn finite3(v: &Vector3<f64>) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Whether `v` is linearly independent of `basis` (relative tolerance 1e-9).
fn independent(basis: &[Vector3<f64>], v: &Vector3<f64>) -> bool {
    let scale = v.norm();
    if scale == 0.0 {
        return false;
    }
    // Gram–Schmidt residual of v against the basis.
    let mut q: Vec<Vector3<f64>> = Vec::new();
    for b in basis {
        let mut w = *b;
        for e in &q {
            w -= e * e.dot(&w);
        }
        q.push(w.normalize());
    }
    let mut r = *v;
    for e in &q {
        r -= e * e.dot(&r);
    }
    r.norm() > 1e-9 * scale
}
