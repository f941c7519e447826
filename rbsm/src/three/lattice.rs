//! The blocks of a one-block 3D packing over a wall: width × height in the wall plane (x, y),
//! one or more leaves through the thickness (z), stored as rows of a structure of arrays with
//! every contact's neighbour a constant index offset over runs of blocks, as in 2D. A cell of
//! several blocks is laid out into the same [`Lattice3`] by [`super::cell_lattice`].
//!
//! # Geometry
//! The contacts with r_z = 0 lie in the wall plane: their 2r generate the plane lattice, and one
//! leaf is laid out exactly as the 2D lattice of the same contacts (`Lattice::plane`: the same
//! basis, rows, block order and toothed edges), so a single-leaf wall has the block order of
//! the 2D running bond. Contacts with r_z ≠ 0 join leaves: they must go straight through the
//! thickness (r_x = r_y = 0); the leaf pitch is the smallest |2r_z| and each directed contact
//! steps an integer number of leaves. Leaf l of L has its centroids at z = (l − (L − 1)/2)·pitch,
//! so the wall's mid-plane is z = 0.
//!
//! # Boundary
//! The four edges of the plane (left, right, bottom, top) hold each leaf as in 2D. Across the
//! thickness, a contact whose neighbour leaf is missing is absent (`free`) or connects to fixed
//! ground (`fixed`) on the `back` (z < 0) or `front` (z > 0) face; a packing without contacts
//! along z (an open single leaf) has free faces and no front or back to fix.
//!
//! # Storage
//! Rows are (leaf, j) in that order, each a contiguous run of the flat index; leaf l's blocks
//! are `l·N..(l + 1)·N` with N the blocks of one leaf, so a contact through the thickness has
//! the constant offset ±N·(leaves stepped) over a whole row. A periodic lattice (for the Bloch
//! tests) is a torus of n1 × n2 plane cells, and of the leaves too when there are contacts
//! along z.

use super::fields::DOFS;
use super::law::{Coeffs3, Law3};
use super::split::Kernel3;
use crate::error::LatticeError;
use crate::lattice::{Boundary, EdgeKind, Extent, Lattice, Target};
use continuumnize_runtime::packing::{Dim, Discrete, Packing, Params};

/// A face of the wall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Face {
    /// x = 0.
    Left,
    /// x = W.
    Right,
    /// y = 0.
    Bottom,
    /// y = H.
    Top,
    /// The face at z < 0 (behind the first leaf).
    Back,
    /// The face at z > 0 (in front of the last leaf).
    Front,
}

impl Face {
    /// The face's name as a scene writes it.
    pub fn name(self) -> &'static str {
        match self {
            Face::Left => "left",
            Face::Right => "right",
            Face::Bottom => "bottom",
            Face::Top => "top",
            Face::Back => "back",
            Face::Front => "front",
        }
    }
}

/// How each of the six faces holds the blocks next to it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Boundary3 {
    /// The four edges of the wall plane.
    pub plane: Boundary,
    /// z < 0.
    pub back: EdgeKind,
    /// z > 0.
    pub front: EdgeKind,
}

impl Boundary3 {
    /// Whether any face is fixed (the lattice then has no rigid-body modes).
    pub fn any_fixed(&self) -> bool {
        self.plane.any_fixed() || self.back == EdgeKind::Fixed || self.front == EdgeKind::Fixed
    }
}

/// The region a 3D lattice covers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Extent3 {
    /// The blocks that fit in [0, width] × [0, height] m, one centroid at `anchor` (m), in
    /// `leaves` leaves.
    Rect {
        /// Width W, m.
        width: f64,
        /// Height H, m.
        height: f64,
        /// A block centroid in the wall plane, m.
        anchor: [f64; 2],
        /// How each face holds the blocks.
        boundary: Boundary3,
        /// Leaves through the thickness (1 for a packing without contacts along z).
        leaves: usize,
    },
    /// A torus of n1 × n2 plane cells and `leaves` leaves (wrapped when contacts go along z).
    Periodic {
        /// Cells along b1.
        n1: usize,
        /// Cells along b2.
        n2: usize,
        /// Leaves.
        leaves: usize,
    },
}

/// One direction of one contact.
#[derive(Clone, Debug, PartialEq)]
pub struct Contact3 {
    /// Index of the contact in the packing.
    pub contact: usize,
    /// +1 for γ+ (neighbour at +2r), −1 for γ−.
    pub sign: i8,
    /// The neighbour's offset, centroid to centroid (2s·r), m.
    pub step: [f64; 3],
    /// Leaves stepped (0 for a contact in the wall plane).
    pub leaf_step: i64,
    /// The kind of block it acts on (0 for a one-block packing).
    pub kind: u16,
    /// Its six-DOF force law.
    pub law: Law3,
    /// The same law in the form the kernel runs.
    pub kernel: Kernel3,
}

/// A run of blocks of one row with the same neighbour for one directed contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Segment3 {
    /// Index into [`Lattice3::contacts`].
    pub contact: u16,
    /// First local index in the row.
    pub lo: u32,
    /// One past the last local index.
    pub hi: u32,
    /// The neighbour.
    pub target: Target,
}

/// One row: a plane row of one leaf, flat indices `start..start + len`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Row3 {
    /// Leaf index, 0 at the back.
    pub leaf: u32,
    /// Lattice row index j in the plane.
    pub j: i64,
    /// The kind of its blocks (index into [`Lattice3::kinds`]; 0 for a one-block packing).
    pub kind: u16,
    /// Flat index of the first block.
    pub start: usize,
    /// Number of blocks.
    pub len: usize,
    /// Range of this row's segments in [`Lattice3::segments`].
    pub segments: (u32, u32),
}

/// The mass and inertia of one kind of block (a block of the cell; one kind for a one-block
/// packing).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kind3 {
    /// Mass, kg.
    pub mass: f64,
    /// Principal moments of inertia J11, J22, J33 about the centroid, kg·m².
    pub inertia: [f64; 3],
}

impl Kind3 {
    /// Mass (three times) and J11, J22, J33, kg and kg·m².
    pub fn dof_masses(&self) -> [f64; 6] {
        let [j1, j2, j3] = self.inertia;
        [self.mass, self.mass, self.mass, j1, j2, j3]
    }
}

/// The blocks and contacts of a 3D packing over a wall (one block per cell, or a cell of
/// several blocks: one leaf, or layers of cells through the thickness).
#[derive(Clone, Debug)]
pub struct Lattice3 {
    /// One leaf's layout in the wall plane (the block order of every leaf).
    pub plane: Lattice,
    /// Number of leaves.
    pub leaves: usize,
    /// Leaf spacing along z, m (the block's thickness 2b_z without contacts along z; a cell's
    /// |h| of its third lattice vector, or its own thickness without one).
    pub pitch: f64,
    /// Whether the packing has contacts along z (a cell: a third lattice vector).
    pub through: bool,
    /// Block half-sizes along x, y, z, m.
    pub half: [f64; 3],
    /// Mass of the first kind of block (every block of a one-block packing), kg.
    pub mass: f64,
    /// Principal moments of inertia J11, J22, J33 of the first kind of block, kg·m².
    pub inertia: [f64; 3],
    /// Every kind of block, indexed by [`Row3::kind`] (one for a one-block packing).
    pub kinds: Vec<Kind3>,
    /// What region, with which boundary.
    pub extent: Extent3,
    /// The directed contacts (2 per packing contact).
    pub contacts: Vec<Contact3>,
    /// The rows, leaf by leaf, each in order of j.
    pub rows: Vec<Row3>,
    /// Every row's segments.
    pub segments: Vec<Segment3>,
    /// Centroid x of every block, m.
    pub x: Vec<f64>,
    /// Centroid y of every block, m.
    pub y: Vec<f64>,
    /// Centroid z of every block, m.
    pub z: Vec<f64>,
}

impl Lattice3 {
    /// The lattice of `packing` (3D, one block per cell) at `params` over `extent`;
    /// `discrete` is its evaluated model.
    pub fn new(
        packing: &dyn Packing,
        params: &Params,
        discrete: &Discrete,
        extent: Extent3,
    ) -> Result<Self, LatticeError> {
        if discrete.dim != Dim::Three {
            return Err(LatticeError::NotThreeD);
        }
        let desc = packing.description();
        let value = |n: &str| params.get(n).unwrap_or(f64::NAN);
        let half: [f64; 3] = std::array::from_fn(|k| desc.block[k].eval(&value));
        let scale = discrete.max_r().max(f64::MIN_POSITIVE);
        let flat = |v: f64| v.abs() <= 1e-12 * scale;
        let pitch = discrete
            .contacts
            .iter()
            .filter(|c| !flat(c.r.z))
            .map(|c| 2.0 * c.r.z.abs())
            .fold(f64::INFINITY, f64::min);
        let through = pitch.is_finite();
        let pitch = if through { pitch } else { 2.0 * half[2] };
        let mut gens = Vec::new();
        let mut contacts = Vec::new();
        for (ci, c) in discrete.contacts.iter().enumerate() {
            let in_plane = flat(c.r.z);
            if in_plane {
                gens.push([2.0 * c.r.x, 2.0 * c.r.y]);
            } else if !(flat(c.r.x) && flat(c.r.y)) {
                return Err(LatticeError::ThroughThickness {
                    name: c.name.clone(),
                    why: "joins leaves with an in-plane shift; only contacts straight through the thickness (r = (0, 0, r_z)) are laid out".into(),
                });
            }
            for sign in [1i8, -1] {
                let s = f64::from(sign);
                let step = [2.0 * s * c.r.x, 2.0 * s * c.r.y, 2.0 * s * c.r.z];
                let leaf_step = if in_plane {
                    0
                } else {
                    let l = step[2] / pitch;
                    if (l - l.round()).abs() > 1e-9 {
                        return Err(LatticeError::ThroughThickness {
                            name: c.name.clone(),
                            why: format!(
                                "2r_z = {} m is not a multiple of the leaf pitch {pitch} m",
                                step[2]
                            ),
                        });
                    }
                    l.round() as i64
                };
                let law = Coeffs3::from_blocks(c, s);
                contacts.push(Contact3 {
                    contact: ci,
                    sign,
                    step,
                    leaf_step,
                    kind: 0,
                    law: Law3::Blocks(law),
                    kernel: Kernel3::of(&law),
                });
            }
        }
        let leaves = match extent {
            Extent3::Rect { leaves, .. } | Extent3::Periodic { leaves, .. } => leaves,
        };
        if leaves == 0 || (!through && leaves > 1) {
            return Err(LatticeError::Leaves { leaves });
        }
        let plane_extent = match extent {
            Extent3::Rect {
                width,
                height,
                anchor,
                boundary,
                ..
            } => Extent::Rect {
                width,
                height,
                anchor,
                boundary: boundary.plane,
            },
            Extent3::Periodic { n1, n2, .. } => Extent::Periodic { n1, n2 },
        };
        // The plane lattice's contacts are the in-plane directed contacts, in this order.
        let in_plane: Vec<usize> = (0..contacts.len())
            .filter(|&k| contacts[k].leaf_step == 0)
            .collect();
        let steps: Vec<[f64; 2]> = in_plane
            .iter()
            .map(|&k| [contacts[k].step[0], contacts[k].step[1]])
            .collect();
        let plane = Lattice::plane(
            &gens,
            &steps,
            [half[0], half[1]],
            discrete.mass,
            plane_extent,
        )?;
        let n = plane.len();
        let total = n as u64 * leaves as u64;
        if total >= 1 << 31 {
            return Err(LatticeError::TooLarge(total));
        }
        let stack = match extent {
            Extent3::Rect { boundary, .. } => Stack {
                n,
                leaves,
                periodic: false,
                back: boundary.back,
                front: boundary.front,
            },
            Extent3::Periodic { .. } => Stack {
                n,
                leaves,
                periodic: true,
                back: EdgeKind::Free,
                front: EdgeKind::Free,
            },
        };
        let mut rows = Vec::with_capacity(plane.rows.len() * leaves);
        let mut segments = Vec::new();
        for leaf in 0..leaves {
            for row in &plane.rows {
                let first = segments.len() as u32;
                for seg in plane.row_segments(row) {
                    segments.push(Segment3 {
                        contact: in_plane[seg.contact as usize] as u16,
                        lo: seg.lo,
                        hi: seg.hi,
                        target: seg.target,
                    });
                }
                for (ci, c) in contacts.iter().enumerate() {
                    if c.leaf_step == 0 {
                        continue;
                    }
                    let target = stack.across(leaf, c.leaf_step, Target::Block(0));
                    if let Some(target) = target {
                        segments.push(Segment3 {
                            contact: ci as u16,
                            lo: 0,
                            hi: row.len as u32,
                            target,
                        });
                    }
                }
                rows.push(Row3 {
                    leaf: leaf as u32,
                    j: row.j,
                    kind: 0,
                    start: leaf * n + row.start,
                    len: row.len,
                    segments: (first, segments.len() as u32),
                });
            }
        }
        let mid = 0.5 * (leaves as f64 - 1.0);
        let z = (0..leaves)
            .flat_map(|l| std::iter::repeat_n((l as f64 - mid) * pitch, n))
            .collect();
        let x = (0..leaves).flat_map(|_| plane.x.iter().copied()).collect();
        let y = (0..leaves).flat_map(|_| plane.y.iter().copied()).collect();
        Ok(Lattice3 {
            leaves,
            pitch,
            through,
            half,
            mass: discrete.mass,
            inertia: [
                discrete.inertia[0],
                discrete.inertia[1],
                discrete.inertia[2],
            ],
            kinds: vec![Kind3 {
                mass: discrete.mass,
                inertia: [
                    discrete.inertia[0],
                    discrete.inertia[1],
                    discrete.inertia[2],
                ],
            }],
            extent,
            contacts,
            rows,
            segments,
            x,
            y,
            z,
            plane,
        })
    }

    /// Number of blocks.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no blocks (never, for a built lattice).
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Blocks in one leaf.
    pub fn per_leaf(&self) -> usize {
        self.plane.len()
    }

    /// The segments of one row.
    pub fn row_segments(&self, row: &Row3) -> &[Segment3] {
        &self.segments[row.segments.0 as usize..row.segments.1 as usize]
    }

    /// The row holding flat index `n`.
    pub fn row_of_block(&self, n: usize) -> &Row3 {
        &self.rows[self.rows.partition_point(|r| r.start + r.len <= n)]
    }

    /// Mass or moment of inertia of every DOF, interleaved (six per block), kg, kg·m².
    pub fn dof_masses(&self) -> Vec<f64> {
        let mut out = vec![0.0; DOFS * self.len()];
        for row in &self.rows {
            let m = self.kinds[usize::from(row.kind)].dof_masses();
            for n in row.start..row.start + row.len {
                out[DOFS * n..DOFS * (n + 1)].copy_from_slice(&m);
            }
        }
        out
    }

    /// Mass (three times) and J11, J22, J33 of the first kind of block (every block of a
    /// one-block packing), kg and kg·m².
    pub fn block_masses(&self) -> [f64; 6] {
        self.kinds[0].dof_masses()
    }

    /// Mass (three times) and J11, J22, J33 of block `n`, kg and kg·m².
    pub fn masses_of(&self, n: usize) -> [f64; 6] {
        self.kinds[usize::from(self.row_of_block(n).kind)].dof_masses()
    }

    /// The flat index of block `plane_index` of one leaf in leaf `leaf`.
    pub fn in_leaf(&self, leaf: usize, plane_index: usize) -> usize {
        leaf * self.per_leaf() + plane_index
    }

    /// The block of leaf `leaf` whose centroid is nearest to `p` in the wall plane (m); of a
    /// cell's blocks sharing that position (front and back stretchers), the one at the largest
    /// z, whose face z = +t/2 a hammer or a sensor touches.
    pub fn nearest(&self, p: [f64; 2], leaf: usize) -> Option<usize> {
        let b = (leaf < self.leaves)
            .then(|| self.plane.nearest(p))
            .flatten()
            .map(|b| self.in_leaf(leaf, b))?;
        if self.kinds.len() == 1 {
            return Some(b);
        }
        let (x, y) = (self.x[b], self.y[b]);
        let n = self.per_leaf();
        (leaf * n..(leaf + 1) * n)
            .filter(|&n| self.x[n] == x && self.y[n] == y)
            .max_by(|&m, &n| self.z[m].total_cmp(&self.z[n]))
    }

    /// The reciprocal basis in the wall plane (B1, B2, rad/m) and, with contacts along z, the
    /// reciprocal vector of the leaf pitch 2π/pitch ẑ.
    pub fn reciprocal(&self) -> ([[f64; 2]; 2], Option<f64>) {
        (
            self.plane.reciprocal(),
            self.through.then(|| std::f64::consts::TAU / self.pitch),
        )
    }
}

/// The leaves of a wall, laid out one after the other (`n` blocks each): a torus through the
/// thickness, or ending at the back and front faces with their boundary.
#[derive(Clone, Copy, Debug)]
pub(super) struct Stack {
    /// Blocks per leaf.
    pub n: usize,
    /// Number of leaves.
    pub leaves: usize,
    /// Whether the leaves wrap around (a periodic lattice).
    pub periodic: bool,
    /// The face z < 0 past the first leaf.
    pub back: EdgeKind,
    /// The face z > 0 past the last leaf.
    pub front: EdgeKind,
}

impl Stack {
    /// The neighbour of a block of leaf `leaf` across `leaf_step` leaves, given its neighbour
    /// `within` the leaf's own layout: the same flat-index offset moved into the leaf it
    /// reaches (wrapped on a torus); past the back or front face, ground if that face is fixed,
    /// else `None` (the contact is absent). Ground within the leaf stays ground.
    pub(super) fn across(&self, leaf: usize, leaf_step: i64, within: Target) -> Option<Target> {
        let Target::Block(d) = within else {
            return Some(within);
        };
        let to = leaf as i64 + leaf_step;
        let shift = if (0..self.leaves as i64).contains(&to) {
            leaf_step
        } else if self.periodic {
            to.rem_euclid(self.leaves as i64) - leaf as i64
        } else {
            let face = if to < 0 { self.back } else { self.front };
            return (face == EdgeKind::Fixed).then_some(Target::Ground);
        };
        Some(Target::Block(d + shift as isize * self.n as isize))
    }
}
