//! The blocks of a 3D cell of several blocks over a wall ([`Lattice3::from_cell`]): one leaf
//! when the cell has two lattice vectors in the wall plane (its faces z = ±t/2 open), or
//! `leaves` layers of cells when a third vector a3 = (0, 0, h) repeats it through the
//! thickness. A third vector that also shifts the cell in the plane is first made straight by
//! re-declaring the cell over several layers ([`straight_through`]).
//!
//! # Layout
//! The in-plane layout is the 2D lattice of the cell's projection onto the wall plane
//! ([`Lattice::from_cell`]: the same basis, kinds, rows, segments and clipping), one copy per
//! leaf, as the one-block wall of [`super::lattice`] lays out its leaves: leaf l's blocks are
//! the flat indices `l·N..(l + 1)·N` and sit at z = (l − (L − 1)/2)·h plus their kind's z.
//!
//! A contact at cell offset R = n1 a1 + n2 a2 + n3 a3 joins leaf l to leaf l + n3: its in-plane
//! part is the projected cell's contact (a run of neighbours at a constant offset within a
//! leaf), shifted by n3·N. A contact from a block to the same block of the cell above or below
//! (R = n3 a3, the collar joint of a one-brick cell) projects onto no in-plane contact (a block
//! does not touch itself); it joins every block of a row to the same block n3 leaves away, one
//! run per row, as the one-block wall's contacts through the thickness.
//!
//! # Boundary
//! The four plane edges hold each leaf as in 2D. A contact whose neighbour leaf is missing is
//! absent (`free`) or tied to fixed ground (`fixed`) on the `back` (z < 0) or `front` (z > 0)
//! face; a periodic lattice is a torus through the leaves too.

use super::lattice::{Contact3, Extent3, Kind3, Lattice3, Row3, Segment3, Stack};
use super::law::Law3;
use super::lever::Lever3;
use super::split::Kernel3;
use crate::error::LatticeError;
use crate::lattice::{EdgeKind, Extent, Lattice, Target};
use continuumnize_runtime::bond::{Cell, CellBlock, CellContact};
use continuumnize_runtime::nalgebra::Vector3;
use continuumnize_runtime::packing::Dim;

/// The most layers a cell with an oblique third vector is re-declared over
/// ([`straight_through`]).
pub const MAX_LAYERS: usize = 8;

/// A cell whose third lattice vector a3 shifts it in the wall plane as it repeats through the
/// thickness (a3 = s + (0, 0, h), s ≠ 0), re-declared as the same packing over k layers of
/// cells, whose third vector k·a3 − m1 a1 − m2 a2 = (0, 0, k h) goes straight through: k is the
/// smallest (≤ [`MAX_LAYERS`]) for which k·s = m1 a1 + m2 a2 is a lattice vector of the plane.
/// Block b of layer q is block b at x_b + q a3 (named `b@q`); every contact is repeated from
/// each layer, to the layer its offset's n3 reaches (mod k), with the same d, p, K and K̿ —
/// the physical contacts, so the supercell's ISC is the cell's, folded. Also returns k, by
/// which every per-block list of the cell (outlines, half thicknesses) repeats. A cell with no
/// contact across a3 is one leaf: it comes back with its two plane vectors (k = 1). `None`
/// when the cell has no third vector or a straight one; an error when no k ≤ [`MAX_LAYERS`]
/// fits.
pub fn straight_through(cell: &Cell) -> Result<Option<(Cell, usize)>, LatticeError> {
    let Some(a3) = cell.lattice.get(2).copied() else {
        return Ok(None);
    };
    let scale = cell.lattice.iter().map(|v| v.norm()).fold(0.0, f64::max);
    let tol = 1e-9 * scale;
    if (a3.x.abs() <= 1e-12 * scale && a3.y.abs() <= 1e-12 * scale) || a3.z.abs() <= tol {
        return Ok(None);
    }
    let n3 = |c: &CellContact| {
        let r = c.d - (cell.blocks[c.to].centroid - cell.blocks[c.from].centroid);
        (r.z / a3.z).round() as i64
    };
    if cell.contacts.iter().all(|c| n3(c) == 0) {
        // Nothing crosses a3: the cell is one leaf whatever a3's shift (two vectors).
        let mut one = cell.clone();
        one.lattice.truncate(2);
        one.code = None;
        return Ok(Some((one, 1)));
    }
    let (a1, a2) = (cell.lattice[0], cell.lattice[1]);
    let det = a1.x * a2.y - a1.y * a2.x;
    let in_plane = |v: Vector3<f64>| {
        let c1 = (v.x * a2.y - v.y * a2.x) / det;
        let c2 = (a1.x * v.y - a1.y * v.x) / det;
        let (m1, m2) = (c1.round(), c2.round());
        let off = (v.x - m1 * a1.x - m2 * a2.x).hypot(v.y - m1 * a1.y - m2 * a2.y);
        (off <= tol).then_some((m1, m2))
    };
    let Some((k, (m1, m2))) =
        (1..=MAX_LAYERS).find_map(|k| in_plane(a3 * k as f64).map(|m| (k, m)))
    else {
        return Err(LatticeError::CellOblique {
            vector: [a3.x, a3.y, a3.z],
        });
    };
    let nb = cell.blocks.len();
    let layers = k as i64;
    let mut blocks = Vec::with_capacity(k * nb);
    for q in 0..k {
        for b in &cell.blocks {
            blocks.push(CellBlock {
                name: format!("{}@{q}", b.name),
                centroid: b.centroid + a3 * q as f64,
                ..b.clone()
            });
        }
    }
    let mut contacts = Vec::with_capacity(k * cell.contacts.len());
    for q in 0..k {
        for c in &cell.contacts {
            // n3 of the contact's offset R = d − (x_to − x_from) = n1 a1 + n2 a2 + n3 a3.
            let to_layer = (q as i64 + n3(c)).rem_euclid(layers) as usize;
            contacts.push(CellContact {
                name: format!("{}@{q}", c.name),
                from: q * nb + c.from,
                to: to_layer * nb + c.to,
                ..c.clone()
            });
        }
    }
    let straight = a3 * k as f64 - a1 * m1 - a2 * m2;
    let supercell = Cell {
        name: cell.name.clone(),
        dim: cell.dim,
        lattice: vec![a1, a2, Vector3::new(0.0, 0.0, straight.z)],
        volume: cell.volume * k as f64,
        blocks,
        contacts,
        code: None,
    };
    supercell
        .check()
        .map_err(|e| LatticeError::Cell(e.to_string()))?;
    Ok(Some((supercell, k)))
}

/// The leaf pitch |h| (m) of a cell's third lattice vector (0, 0, h), or `None` for a cell of
/// two vectors in the wall plane; an error for a vector the layout does not take.
fn third_vector_pitch(cell: &Cell) -> Result<Option<f64>, LatticeError> {
    let scale = cell
        .lattice
        .iter()
        .map(|v| v.norm())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    let flat = |v: f64| v.abs() <= 1e-12 * scale;
    let xyz = |v: &Vector3<f64>| [v.x, v.y, v.z];
    for (i, a) in cell.lattice.iter().take(2).enumerate() {
        if !flat(a.z) {
            return Err(LatticeError::CellPlane {
                index: i + 1,
                vector: xyz(a),
            });
        }
    }
    match cell.lattice.get(2) {
        None => Ok(None),
        Some(a) if flat(a.x) && flat(a.y) && !flat(a.z) => Ok(Some(a.z.abs())),
        Some(a) => Err(LatticeError::CellOblique { vector: xyz(a) }),
    }
}

/// The leaf pitch (m) of a cell that repeats through the thickness: a third lattice vector
/// (0, 0, ±h) and at least one contact to another layer of cells; `None` for a cell one leaf
/// thick (two lattice vectors, or no contact along the third), whose faces are open.
pub fn layer_pitch(cell: &Cell) -> Result<Option<f64>, LatticeError> {
    let pitch = third_vector_pitch(cell)?;
    let steps = leaf_steps(cell, pitch)?;
    Ok(pitch.filter(|_| steps.iter().any(|&n| n != 0)))
}

/// Leaves stepped by each contact of `cell` (n3 of its cell offset R = n1 a1 + n2 a2 + n3 a3,
/// counted along +z), with leaf pitch `pitch` (m; `None`: every contact in one leaf).
fn leaf_steps(cell: &Cell, pitch: Option<f64>) -> Result<Vec<i64>, LatticeError> {
    cell.contacts
        .iter()
        .map(|c| {
            let rz = c.d.z - (cell.blocks[c.to].centroid.z - cell.blocks[c.from].centroid.z);
            let why = match pitch {
                None if rz.abs() > 1e-12 * c.d.norm() => {
                    "but a cell with two lattice vectors (in the wall plane) has no cell offset through the thickness".to_string()
                }
                None => return Ok(0),
                Some(h) if ((rz / h) - (rz / h).round()).abs() <= 1e-9 => {
                    return Ok((rz / h).round() as i64);
                }
                Some(h) => format!("which is not a multiple of the third lattice vector's {h} m"),
            };
            Err(LatticeError::Cell(format!(
                "contact `{}`: d − (x_to − x_from) has z = {rz} m, {why}",
                c.name
            )))
        })
        .collect()
}

impl Lattice3 {
    /// The lattice of a 3D cell with several blocks over `extent`: two lattice vectors in the
    /// wall plane (one leaf; open faces z = ±t/2), or a third a3 = (0, 0, h) through the
    /// thickness with contacts to the next layer (`leaves` layers of cells, pitch |h|, faces
    /// z < 0 and z > 0 free or fixed; [`layer_pitch`]).
    /// Block b of cell R sits at o + R + x_b and is kept when its outline in the wall plane
    /// (`outlines[b]`, relative to its centroid, counter-clockwise, m) lies wholly in the wall;
    /// `half_z[b]` is its half thickness (m), which places the faces z = ±t/2 of one leaf; rows
    /// are per (leaf, j, kind) and every contact gets the lever-arm law [`Lever3`] of its K, K̿
    /// and lever arms ℓ_i = p, ℓ_j = p − d (the module's doc has the layout).
    pub fn from_cell(
        cell: &Cell,
        outlines: &[Vec<[f64; 2]>],
        half_z: &[f64],
        extent: Extent3,
    ) -> Result<Self, LatticeError> {
        if cell.dim != Dim::Three {
            return Err(LatticeError::NotThreeD);
        }
        cell.check()
            .map_err(|e| LatticeError::Cell(e.to_string()))?;
        let steps = leaf_steps(cell, third_vector_pitch(cell)?)?;
        // Without a contact to another layer, nothing joins the leaves: one leaf, open faces.
        let pitch = layer_pitch(cell)?;
        let (leaves, plane_extent, back, front, periodic) = match extent {
            Extent3::Rect {
                width,
                height,
                anchor,
                boundary,
                leaves,
            } => (
                leaves,
                Extent::Rect {
                    width,
                    height,
                    anchor,
                    boundary: boundary.plane,
                },
                boundary.back,
                boundary.front,
                false,
            ),
            Extent3::Periodic { n1, n2, leaves } => (
                leaves,
                Extent::Periodic { n1, n2 },
                EdgeKind::Free,
                EdgeKind::Free,
                true,
            ),
        };
        if pitch.is_none() {
            if back == EdgeKind::Fixed || front == EdgeKind::Fixed {
                return Err(LatticeError::CellFaces);
            }
            if leaves != 1 {
                return Err(LatticeError::CellLeaves { leaves });
            }
        } else if leaves == 0 {
            return Err(LatticeError::Cell(
                "0 leaves asked: a wall needs at least one layer of cells".into(),
            ));
        }
        if half_z.len() != cell.blocks.len() || half_z.iter().any(|h| !(h.is_finite() && *h > 0.0))
        {
            return Err(LatticeError::Cell(format!(
                "{} blocks need {} positive half thicknesses",
                cell.blocks.len(),
                cell.blocks.len()
            )));
        }
        // A contact to the same block of another layer has no in-plane part: it is laid out
        // here, not by the projected cell, where it would be a block touching itself.
        let scale = cell.contacts.iter().map(|c| c.d.norm()).fold(0.0, f64::max);
        let straight: Vec<bool> = cell
            .contacts
            .iter()
            .zip(&steps)
            .map(|(c, &n3)| {
                n3 != 0
                    && c.from == c.to
                    && c.d.x.hypot(c.d.y) <= 1e-12 * scale.max(f64::MIN_POSITIVE)
            })
            .collect();
        let kept: Vec<usize> = (0..cell.contacts.len()).filter(|&c| !straight[c]).collect();
        let flat = |v: &Vector3<f64>| Vector3::new(v.x, v.y, 0.0);
        let projected = Cell {
            name: cell.name.clone(),
            dim: Dim::Two,
            lattice: cell.lattice.iter().take(2).map(flat).collect(),
            volume: cell.volume,
            blocks: cell
                .blocks
                .iter()
                .map(|b| CellBlock {
                    centroid: flat(&b.centroid),
                    ..b.clone()
                })
                .collect(),
            contacts: kept
                .iter()
                .map(|&ci| {
                    let c = &cell.contacts[ci];
                    CellContact {
                        d: flat(&c.d),
                        p: flat(&c.p),
                        ..c.clone()
                    }
                })
                .collect(),
            code: None,
        };
        let plane = Lattice::from_cell(&projected, outlines, plane_extent)?;
        let mut contacts = Vec::with_capacity(2 * cell.contacts.len());
        for (ci, c) in cell.contacts.iter().enumerate() {
            let li: [f64; 3] = [c.p.x, c.p.y, c.p.z];
            let lj = [c.p.x - c.d.x, c.p.y - c.d.y, c.p.z - c.d.z];
            let d = [c.d.x, c.d.y, c.d.z];
            for (sign, kind, step, a, b) in
                [(1i8, c.from, d, li, lj), (-1, c.to, d.map(|v| -v), lj, li)]
            {
                let law = Lever3::new(&c.k, &c.k_bbar, a, b);
                contacts.push(Contact3 {
                    contact: ci,
                    sign,
                    step,
                    leaf_step: i64::from(sign) * steps[ci],
                    kind: kind as u16,
                    law: Law3::Lever(law),
                    kernel: Kernel3::Lever(law),
                });
            }
        }
        // The plane lattice's directed contacts are the kept contacts' two directions, in
        // order: plane contact 2k + s is this lattice's 2·kept[k] + s.
        let of_plane = |pc: usize| 2 * kept[pc / 2] + pc % 2;
        debug_assert!(plane.contacts.iter().enumerate().all(|(pc, p)| {
            let c = &contacts[of_plane(pc)];
            p.contact == pc / 2 && p.sign == c.sign && p.kind == c.kind
        }));
        let n = plane.len();
        let total = n as u64 * leaves as u64;
        if total >= 1 << 31 {
            return Err(LatticeError::TooLarge(total));
        }
        let stack = Stack {
            n,
            leaves,
            periodic,
            back,
            front,
        };
        let across =
            |leaf: usize, leaf_step: i64, within: Target| stack.across(leaf, leaf_step, within);
        let mut rows = Vec::with_capacity(plane.rows.len() * leaves);
        let mut segments = Vec::new();
        for leaf in 0..leaves {
            for row in &plane.rows {
                let first = segments.len() as u32;
                for seg in plane.row_segments(row) {
                    let ci = of_plane(seg.contact as usize);
                    if let Some(target) = across(leaf, contacts[ci].leaf_step, seg.target) {
                        segments.push(Segment3 {
                            contact: ci as u16,
                            lo: seg.lo,
                            hi: seg.hi,
                            target,
                        });
                    }
                }
                for (ci, c) in contacts.iter().enumerate() {
                    if !straight[c.contact] || c.kind != row.kind {
                        continue;
                    }
                    if let Some(target) = across(leaf, c.leaf_step, Target::Block(0)) {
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
                    kind: row.kind,
                    start: leaf * n + row.start,
                    len: row.len,
                    segments: (first, segments.len() as u32),
                });
            }
        }
        let mut own_z = vec![0.0; n];
        for r in &plane.rows {
            own_z[r.start..r.start + r.len].fill(cell.blocks[usize::from(r.kind)].centroid.z);
        }
        let h = pitch.unwrap_or(0.0);
        let mid = 0.5 * (leaves as f64 - 1.0);
        let z = (0..leaves)
            .flat_map(|l| own_z.iter().map(move |zb| (l as f64 - mid) * h + zb))
            .collect();
        let x = (0..leaves).flat_map(|_| plane.x.iter().copied()).collect();
        let y = (0..leaves).flat_map(|_| plane.y.iter().copied()).collect();
        let kinds: Vec<Kind3> = cell
            .blocks
            .iter()
            .map(|b| Kind3 {
                mass: b.mass,
                inertia: [b.inertia.x, b.inertia.y, b.inertia.z],
            })
            .collect();
        // One leaf's thickness t: from the back of the deepest block to the front of the
        // foremost.
        let (lo, hi) = cell
            .blocks
            .iter()
            .zip(half_z)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (b, h)| {
                (lo.min(b.centroid.z - h), hi.max(b.centroid.z + h))
            });
        let thickness = hi - lo;
        Ok(Lattice3 {
            leaves,
            pitch: pitch.unwrap_or(thickness),
            through: pitch.is_some(),
            half: [plane.half[0], plane.half[1], 0.5 * thickness],
            mass: kinds[0].mass,
            inertia: kinds[0].inertia,
            kinds,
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
}
