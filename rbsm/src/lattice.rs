//! The blocks of a 2D packing over a rectangular domain (or a periodic cell), stored as a
//! structure of arrays over rows of a regular lattice index, with every contact's neighbour
//! precomputed as a constant index offset over runs of blocks.
//!
//! # Geometry
//! The block centroids are the lattice spanned by the vectors 2r^γ of the packing's contacts.
//! A basis (b1, b2) is chosen with b1 the shortest horizontal lattice vector (when there is one)
//! and 0 ≤ b2·x̂ < b1·x̂, so that row j holds the blocks x = o + i b1 + j b2: for the running
//! bond b1 = (2a1, 0) and b2 = (a1, 2a2), rows offset by half a brick; for the stack bond
//! b2 = (0, 2a2). The anchor o (default: the domain centre) is a block centroid, so a source at
//! the anchor sits exactly on a block.
//!
//! # Boundary
//! A block is kept when its whole cuboid (half-sizes from the packing's `block`) lies in the
//! domain [0, W] × [0, H]; blocks cut by the boundary are dropped (for the running bond every
//! other row ends half a brick short: the wall's sides are toothed). A contact whose neighbour
//! is missing is absent on a free edge, and connects to fixed ground (neighbour u = θ = 0) on a
//! fixed edge — so the dropped half bricks of a fixed side belong to the support. The edge of a
//! missing neighbour is decided by lattice index: a neighbour in a row below the first row is
//! `bottom`, above the last row `top`, else before the row's first block `left`, after its last
//! `right`. A fixed base is `bottom = fixed`.
//!
//! # Storage
//! Rows are contiguous runs of the flat block index, in order of j. For each row and each
//! directed contact (γ+ and γ− of every contact), the row's blocks split into at most a few runs
//! with the same neighbour offset (or ground); these [`Segment`]s are all the kernel needs, and
//! its inner loops over a segment are branch-free and contiguous in memory. Periodic lattices
//! (for tests against the Bloch dispersion) are tori of n1 × n2 cells in lattice coordinates;
//! their wrap-around is just more segments.
//!
//! The layout is 2D (u1, u2, θ3) but nothing in the row/segment machinery depends on that: a 3D
//! lattice would index rows by (j, k) and change only the per-contact coefficients and fields.
//!
//! # Several blocks per cell
//! [`Lattice::from_cell`] builds the lattice of a [`Cell`]: block b of cell R sits at
//! x = o + R + x_b, with the basis (b1, b2) found from the cell's lattice vectors as above. Each
//! block of the cell is a *kind* ([`BlockKind`]: its offset x_b, mass, J_zz and outline); a row
//! is one kind at one j, rows ordered by (j, kind), so every row is still a contiguous run of
//! blocks of one mass along b1. A block is kept when its whole outline (every vertex) lies in
//! the domain. Each contact of the cell gives two directed contacts, γ+ acting on kind `from`
//! with its neighbour of kind `to` at the cell offset R, γ− the reverse, each with the
//! lever-arm law ([`Law::Lever`]); the neighbour of a row's blocks through a directed contact
//! lies in one other row, so the segments keep constant offsets. A missing neighbour's edge
//! is `bottom` when its cell row is below (or, in the same cell row, it lies below), `top`
//! likewise above, else `left`/`right` as above. The one-block lattice of [`Lattice::new`] is
//! the special case of one kind, with the packing's own law ([`Law::Sym`]).

use super::error::LatticeError;
use super::stiffness::{Coeffs2, Law, Lever2};
use continuumnize_runtime::bond::Cell;
use continuumnize_runtime::packing::{Dim, Discrete, Packing, Params};

/// How an edge of the domain holds the blocks next to it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EdgeKind {
    /// Contacts across the edge are absent.
    #[default]
    Free,
    /// Contacts across the edge connect to fixed ground.
    Fixed,
}

/// The four edges of a rectangular domain.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Boundary {
    /// x = 0.
    pub left: EdgeKind,
    /// x = W.
    pub right: EdgeKind,
    /// y = 0 (`Fixed`: a fixed base).
    pub bottom: EdgeKind,
    /// y = H.
    pub top: EdgeKind,
}

impl Boundary {
    /// Whether any edge is fixed (the lattice then has no rigid-body modes).
    pub fn any_fixed(&self) -> bool {
        [self.left, self.right, self.bottom, self.top].contains(&EdgeKind::Fixed)
    }
}

/// Which edge a missing neighbour lies beyond.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Edge {
    /// x = 0.
    Left,
    /// x = W.
    Right,
    /// y = 0.
    Bottom,
    /// y = H.
    Top,
}

/// The region the lattice covers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Extent {
    /// The blocks that fit in [0, width] × [0, height] m, one centroid at `anchor` (m).
    Rect {
        /// Width W, m.
        width: f64,
        /// Height H, m.
        height: f64,
        /// A block centroid, m.
        anchor: [f64; 2],
        /// How each edge holds the blocks.
        boundary: Boundary,
    },
    /// A torus of n1 × n2 lattice cells (block (i, j) at i b1 + j b2), for Bloch tests.
    Periodic {
        /// Cells along b1.
        n1: usize,
        /// Cells along b2.
        n2: usize,
    },
}

/// One direction of one contact: γ+ (sign +1, neighbour at +2r, or of a cell contact: block
/// `from` → `to`) or γ− (−1, the reverse).
#[derive(Clone, Debug, PartialEq)]
pub struct DirectedContact {
    /// Index of the contact in the packing (or cell).
    pub contact: usize,
    /// +1 for γ+, −1 for γ−.
    pub sign: i8,
    /// The kind of the block it acts on.
    pub kind: u16,
    /// The kind of the neighbour.
    pub to: u16,
    /// The neighbour's cell offset in the basis: (p, q) with cell R = p b1 + q b2.
    pub offset: [i64; 2],
    /// The neighbour's offset in metres, centroid to centroid (one block: 2s·r).
    pub step: [f64; 2],
    /// Its in-plane force law.
    pub coeffs: Law,
}

/// One block of the cell: every block of a lattice is of one kind.
#[derive(Clone, Debug, PartialEq)]
pub struct BlockKind {
    /// Offset x_b of its centroid in the cell, m.
    pub offset: [f64; 2],
    /// Mass, kg.
    pub mass: f64,
    /// Moment of inertia J_zz about the centroid, kg·m².
    pub inertia: f64,
    /// Lowest corner of its bounding box relative to the centroid, m.
    pub lo: [f64; 2],
    /// Highest corner of its bounding box relative to the centroid, m.
    pub hi: [f64; 2],
    /// Its outline relative to the centroid, counter-clockwise, m (`None`: the box lo..hi).
    pub outline: Option<Vec<[f64; 2]>>,
}

impl BlockKind {
    /// Its area in the plane, m²: of its outline, or of its box.
    pub fn area(&self) -> f64 {
        match &self.outline {
            None => (self.hi[0] - self.lo[0]) * (self.hi[1] - self.lo[1]),
            Some(v) => {
                0.5 * (0..v.len())
                    .map(|k| cross(v[k], v[(k + 1) % v.len()]))
                    .sum::<f64>()
                    .abs()
            }
        }
    }

    /// Whether `q` (relative to the centroid, m) lies in the block (to `tol` m).
    fn contains(&self, q: [f64; 2], tol: f64) -> bool {
        match &self.outline {
            None => {
                q[0] >= self.lo[0] - tol
                    && q[0] <= self.hi[0] + tol
                    && q[1] >= self.lo[1] - tol
                    && q[1] <= self.hi[1] + tol
            }
            Some(v) => (0..v.len()).all(|k| {
                let (a, b) = (v[k], v[(k + 1) % v.len()]);
                let e = [b[0] - a[0], b[1] - a[1]];
                cross(e, [q[0] - a[0], q[1] - a[1]]) >= -tol * norm(e)
            }),
        }
    }
}

/// Where the neighbour of a segment's blocks is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// Another block, at this flat-index offset.
    Block(isize),
    /// Fixed ground (u = θ = 0).
    Ground,
}

/// A run of blocks of one row with the same neighbour for one directed contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Segment {
    /// Index into [`Lattice::contacts`].
    pub contact: u16,
    /// First local index in the row.
    pub lo: u32,
    /// One past the last local index.
    pub hi: u32,
    /// The neighbour.
    pub target: Target,
}

/// One row of blocks of one kind: flat indices `start..start + len`, lattice indices (i0.., j).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Row {
    /// Lattice row index j.
    pub j: i64,
    /// The kind of its blocks.
    pub kind: u16,
    /// Lattice index i of the first block.
    pub i0: i64,
    /// Flat index of the first block.
    pub start: usize,
    /// Number of blocks.
    pub len: usize,
    /// Range of this row's segments in [`Lattice::segments`].
    pub segments: (u32, u32),
}

/// The blocks and contacts of a packing over a domain.
#[derive(Clone, Debug)]
pub struct Lattice {
    /// Lattice basis b1, b2, m.
    pub basis: [[f64; 2]; 2],
    /// The cell origin o (block (i, j) = (0, 0) of kind b is at o + x_b), m.
    pub origin: [f64; 2],
    /// Half-sizes along x and y of the largest block bounding box (one block: the cuboid's), m.
    pub half: [f64; 2],
    /// The kinds of block, one per block of the cell.
    pub kinds: Vec<BlockKind>,
    /// What region, with which boundary.
    pub extent: Extent,
    /// The rows, in order of j (only rows with blocks).
    pub rows: Vec<Row>,
    /// Every row's segments.
    pub segments: Vec<Segment>,
    /// The directed contacts (2 per packing contact).
    pub contacts: Vec<DirectedContact>,
    /// Centroid x of every block, m.
    pub x: Vec<f64>,
    /// Centroid y of every block, m.
    pub y: Vec<f64>,
    /// Lowest row index j.
    j_min: i64,
    /// Position in `rows` of row (j, kind) at (j − j_min)·kinds + kind, or `u32::MAX`.
    row_of: Vec<u32>,
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn add(a: [f64; 2], b: [f64; 2], ma: i64, mb: i64) -> [f64; 2] {
    [
        ma as f64 * a[0] + mb as f64 * b[0],
        ma as f64 * a[1] + mb as f64 * b[1],
    ]
}

fn norm(a: [f64; 2]) -> f64 {
    a[0].hypot(a[1])
}

/// Coordinates of v in the basis (a, b), if they are integers (to 1e-9).
fn integer_coords(v: [f64; 2], a: [f64; 2], b: [f64; 2]) -> Option<[i64; 2]> {
    let det = cross(a, b);
    let p = cross(v, b) / det;
    let q = cross(a, v) / det;
    let (pr, qr) = (p.round(), q.round());
    ((p - pr).abs() < 1e-9 && (q - qr).abs() < 1e-9).then_some([pr as i64, qr as i64])
}

fn egcd(a: i64, b: i64) -> (i64, i64, i64) {
    if b == 0 {
        (a.abs(), a.signum(), 0)
    } else {
        let (g, x, y) = egcd(b, a.rem_euclid(b));
        (g, y, x - a.div_euclid(b) * y)
    }
}

/// A basis of the lattice generated by `gens`, with rows made horizontal where possible.
fn find_basis(gens: &[[f64; 2]]) -> Option<[[f64; 2]; 2]> {
    let scale = gens.iter().map(|g| norm(*g)).fold(0.0, f64::max);
    let mut cands: Vec<[f64; 2]> = Vec::new();
    for (i, &a) in gens.iter().enumerate() {
        cands.push(a);
        for &b in &gens[i + 1..] {
            cands.push(add(a, b, 1, 1));
            cands.push(add(a, b, 1, -1));
        }
    }
    cands.retain(|c| norm(*c) > 1e-9 * scale);
    // The pair with the smallest cell that generates every vector is a basis of the lattice.
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for i in 0..cands.len() {
        for j in i + 1..cands.len() {
            let area = cross(cands[i], cands[j]).abs();
            if area > 1e-9 * scale * scale {
                pairs.push((area, i, j));
            }
        }
    }
    pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (a, b) = pairs.iter().find_map(|&(_, i, j)| {
        let (a, b) = (cands[i], cands[j]);
        gens.iter()
            .all(|g| integer_coords(*g, a, b).is_some())
            .then_some((a, b))
    })?;
    // The shortest horizontal lattice vector becomes b1.
    let mut best: Option<(f64, i64, i64)> = None;
    for m1 in -12i64..=12 {
        for m2 in -12i64..=12 {
            if (m1, m2) == (0, 0) {
                continue;
            }
            let v = add(a, b, m1, m2);
            if v[1].abs() <= 1e-9 * scale
                && v[0] > 0.0
                && best.is_none_or(|(l, _, _)| v[0] < l - 1e-12 * scale)
            {
                best = Some((v[0], m1, m2));
            }
        }
    }
    let Some((_, m1, m2)) = best else {
        let (a, b) = if cross(a, b) > 0.0 {
            (a, b)
        } else {
            (a, [-b[0], -b[1]])
        };
        return Some([a, b]);
    };
    let (g, x, y) = egcd(m1, m2);
    debug_assert_eq!(g, 1, "the shortest lattice vector is primitive");
    let b1 = add(a, b, m1, m2);
    let mut b2 = add(a, b, -y, x);
    if b2[1] < 0.0 {
        b2 = [-b2[0], -b2[1]];
    }
    let shift = (b2[0] / b1[0] + 1e-9).floor();
    b2 = [b2[0] - shift * b1[0], b2[1] - shift * b1[1]];
    Some([b1, b2])
}

impl Lattice {
    /// The lattice of `packing` (2D) at `params` over `extent`; `discrete` is its evaluated model.
    pub fn new(
        packing: &dyn Packing,
        params: &Params,
        discrete: &Discrete,
        extent: Extent,
    ) -> Result<Self, LatticeError> {
        if discrete.dim != Dim::Two {
            return Err(LatticeError::NotTwoD);
        }
        let desc = packing.description();
        let value = |n: &str| params.get(n).unwrap_or(f64::NAN);
        let half = [desc.block[0].eval(&value), desc.block[1].eval(&value)];
        let gens: Vec<[f64; 2]> = discrete
            .contacts
            .iter()
            .map(|c| [2.0 * c.r.x, 2.0 * c.r.y])
            .collect();
        let basis = find_basis(&gens).ok_or(LatticeError::NoBasis)?;
        let mut contacts = Vec::new();
        for (ci, c) in discrete.contacts.iter().enumerate() {
            for sign in [1i8, -1] {
                let s = f64::from(sign);
                let step = [2.0 * s * c.r.x, 2.0 * s * c.r.y];
                let offset =
                    integer_coords(step, basis[0], basis[1]).ok_or(LatticeError::NoBasis)?;
                contacts.push(DirectedContact {
                    contact: ci,
                    sign,
                    kind: 0,
                    to: 0,
                    offset,
                    step,
                    coeffs: Law::Sym(Coeffs2::from_blocks(c, s)),
                });
            }
        }
        let kind = BlockKind {
            offset: [0.0, 0.0],
            mass: discrete.mass,
            inertia: discrete.inertia[2],
            lo: [-half[0], -half[1]],
            hi: half,
            outline: None,
        };
        Self::build(basis, half, vec![kind], contacts, extent)
    }

    /// The in-plane layout of one leaf of a one-block 3D wall (rows, segments, centroids; the
    /// force laws are the 3D lattice's, so every contact here carries an empty law): `gens` are
    /// the in-plane 2r of the contacts (the basis is found from them as in [`Lattice::new`],
    /// so a leaf has the block order of the 2D packing with the same contacts), `steps` the
    /// neighbour offsets of the directed contacts (m), `half` the block's half-sizes.
    pub(crate) fn plane(
        gens: &[[f64; 2]],
        steps: &[[f64; 2]],
        half: [f64; 2],
        mass: f64,
        extent: Extent,
    ) -> Result<Self, LatticeError> {
        let basis = find_basis(gens).ok_or(LatticeError::NoBasis)?;
        let mut contacts = Vec::with_capacity(steps.len());
        for (ci, &step) in steps.iter().enumerate() {
            let offset = integer_coords(step, basis[0], basis[1]).ok_or(LatticeError::NoBasis)?;
            contacts.push(DirectedContact {
                contact: ci,
                sign: 1,
                kind: 0,
                to: 0,
                offset,
                step,
                coeffs: Law::Sym(Coeffs2::default()),
            });
        }
        let kind = BlockKind {
            offset: [0.0, 0.0],
            mass,
            inertia: 0.0,
            lo: [-half[0], -half[1]],
            hi: half,
            outline: None,
        };
        Self::build(basis, half, vec![kind], contacts, extent)
    }

    /// The lattice of a 2D cell over `extent`: block b of cell R at o + R + x_b, kept when its
    /// whole outline lies in the domain. `outlines[b]` is block b's outline relative to its
    /// centroid, counter-clockwise (m; a cuboid's four corners). Every contact gets the
    /// lever-arm law of its K, K̿ and lever arms ℓ_i = p, ℓ_j = p − d.
    pub fn from_cell(
        cell: &Cell,
        outlines: &[Vec<[f64; 2]>],
        extent: Extent,
    ) -> Result<Self, LatticeError> {
        if cell.dim != Dim::Two {
            return Err(LatticeError::SeveralBlocks3D {
                blocks: cell.blocks.len(),
            });
        }
        cell.check()
            .map_err(|e| LatticeError::Cell(e.to_string()))?;
        if outlines.len() != cell.blocks.len() || outlines.iter().any(|o| o.len() < 3) {
            return Err(LatticeError::Cell(format!(
                "{} blocks need {} outlines of at least 3 vertices each",
                cell.blocks.len(),
                cell.blocks.len()
            )));
        }
        if cell.blocks.len() > usize::from(u16::MAX) {
            return Err(LatticeError::Cell("too many blocks in the cell".into()));
        }
        let gens: Vec<[f64; 2]> = cell.lattice.iter().map(|l| [l.x, l.y]).collect();
        let basis = find_basis(&gens).ok_or(LatticeError::NoBasis)?;
        let xy = |v: &nalgebra::Vector3<f64>| [v.x, v.y];
        let mut kinds = Vec::with_capacity(cell.blocks.len());
        let mut half = [0.0f64; 2];
        for (b, o) in cell.blocks.iter().zip(outlines) {
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for v in o {
                for k in 0..2 {
                    lo[k] = lo[k].min(v[k]);
                    hi[k] = hi[k].max(v[k]);
                }
            }
            if !(lo.iter().chain(&hi).all(|v| v.is_finite()) && lo[0] < hi[0] && lo[1] < hi[1]) {
                return Err(LatticeError::Cell(format!(
                    "block `{}` has no area in its outline",
                    b.name
                )));
            }
            for k in 0..2 {
                half[k] = half[k].max(0.5 * (hi[k] - lo[k]));
            }
            kinds.push(BlockKind {
                offset: xy(&b.centroid),
                mass: b.mass,
                inertia: b.inertia[2],
                lo,
                hi,
                outline: Some(o.clone()),
            });
        }
        let mut contacts = Vec::new();
        for (ci, c) in cell.contacts.iter().enumerate() {
            let (xi, xj) = (kinds[c.from].offset, kinds[c.to].offset);
            let d = xy(&c.d);
            // R = d − (x_j − x_i), a lattice vector.
            let r = [d[0] - (xj[0] - xi[0]), d[1] - (xj[1] - xi[1])];
            let offset = integer_coords(r, basis[0], basis[1]).ok_or_else(|| {
                LatticeError::Cell(format!(
                    "contact `{}`: d − (x_to − x_from) is not a lattice vector",
                    c.name
                ))
            })?;
            let li = xy(&c.p);
            let lj = [li[0] - d[0], li[1] - d[1]];
            let kbb = c.k_bbar[(2, 2)];
            for (sign, kind, to, offset, step, a, b) in [
                (1i8, c.from, c.to, offset, d, li, lj),
                (
                    -1,
                    c.to,
                    c.from,
                    [-offset[0], -offset[1]],
                    [-d[0], -d[1]],
                    lj,
                    li,
                ),
            ] {
                contacts.push(DirectedContact {
                    contact: ci,
                    sign,
                    kind: kind as u16,
                    to: to as u16,
                    offset,
                    step,
                    coeffs: Law::Lever(Lever2::new(&c.k, kbb, a, b)),
                });
            }
        }
        Self::build(basis, half, kinds, contacts, extent)
    }

    fn build(
        basis: [[f64; 2]; 2],
        half: [f64; 2],
        kinds: Vec<BlockKind>,
        contacts: Vec<DirectedContact>,
        extent: Extent,
    ) -> Result<Self, LatticeError> {
        let mut lat = Lattice {
            basis,
            origin: [0.0, 0.0],
            half,
            kinds,
            extent,
            rows: Vec::new(),
            segments: Vec::new(),
            contacts,
            x: Vec::new(),
            y: Vec::new(),
            j_min: 0,
            row_of: Vec::new(),
        };
        match extent {
            Extent::Rect {
                width,
                height,
                anchor,
                ..
            } => lat.clip_rect(width, height, anchor)?,
            Extent::Periodic { n1, n2 } => {
                if n1 == 0 || n2 == 0 {
                    return Err(LatticeError::BadPeriod { n1, n2 });
                }
                let nk = lat.kinds.len() as u16;
                let rows: Vec<(i64, u16, i64, usize)> = (0..n2 as i64)
                    .flat_map(|j| (0..nk).map(move |k| (j, k, 0, n1)))
                    .collect();
                lat.set_rows(&rows)?;
            }
        }
        lat.build_segments();
        Ok(lat)
    }

    /// The cell origin plus kind `k`'s offset: where block (0, 0) of kind k sits, m.
    fn kind_origin(&self, k: usize) -> [f64; 2] {
        let o = self.kinds[k].offset;
        [self.origin[0] + o[0], self.origin[1] + o[1]]
    }

    /// Rows of the blocks whose outline lies in [0, w] × [0, h].
    fn clip_rect(&mut self, w: f64, h: f64, anchor: [f64; 2]) -> Result<(), LatticeError> {
        self.origin = anchor;
        let [b1, b2] = self.basis;
        let det = cross(b1, b2);
        // β of the domain's corners bounds the rows.
        let (mut bmin, mut bmax) = (f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..self.kinds.len() {
            let o = self.kind_origin(k);
            for c in [[0.0, 0.0], [w, 0.0], [0.0, h], [w, h]] {
                let beta = cross(b1, [c[0] - o[0], c[1] - o[1]]) / det;
                bmin = bmin.min(beta);
                bmax = bmax.max(beta);
            }
        }
        let jlo = bmin.floor() as i64 - 1;
        let jhi = bmax.ceil() as i64 + 1;
        let tol = 1e-9;
        let mut rows = Vec::new();
        for j in jlo..=jhi {
            for (k, kind) in self.kinds.iter().enumerate() {
                let (lo, hi) = ([-kind.lo[0], -kind.lo[1]], [w - kind.hi[0], h - kind.hi[1]]);
                if lo[0] > hi[0] + tol * norm(b1) || lo[1] > hi[1] + tol * norm(b1) {
                    // The block is wider or taller than the domain.
                    continue;
                }
                let o = self.kind_origin(k);
                let base = [o[0] + j as f64 * b2[0], o[1] + j as f64 * b2[1]];
                let (mut imin, mut imax) = (f64::NEG_INFINITY, f64::INFINITY);
                for c in 0..2 {
                    if b1[c].abs() <= 1e-12 * norm(b1) {
                        let scale = norm(b1);
                        if base[c] < lo[c] - tol * scale || base[c] > hi[c] + tol * scale {
                            imin = f64::INFINITY;
                        }
                    } else {
                        let (a, b) = ((lo[c] - base[c]) / b1[c], (hi[c] - base[c]) / b1[c]);
                        imin = imin.max(a.min(b));
                        imax = imax.min(a.max(b));
                    }
                }
                let (i0, i1) = ((imin - tol).ceil(), (imax + tol).floor());
                if i0.is_finite() && i1 >= i0 {
                    rows.push((j, k as u16, i0 as i64, (i1 - i0) as usize + 1));
                }
            }
        }
        if rows.is_empty() {
            return Err(LatticeError::Empty {
                hx2: 2.0 * self.half[0],
                hy2: 2.0 * self.half[1],
                width: w,
                height: h,
            });
        }
        self.set_rows(&rows)
    }

    /// Lays out rows (j, kind, i0, len), in order of (j, kind), and the block positions.
    fn set_rows(&mut self, rows: &[(i64, u16, i64, usize)]) -> Result<(), LatticeError> {
        let total: u64 = rows.iter().map(|r| r.3 as u64).sum();
        if total >= 1 << 31 {
            return Err(LatticeError::TooLarge(total));
        }
        let [b1, b2] = self.basis;
        let nk = self.kinds.len();
        self.j_min = rows[0].0;
        let j_max = rows.last().map_or(self.j_min, |r| r.0);
        self.row_of = vec![u32::MAX; (j_max - self.j_min + 1) as usize * nk];
        let mut start = 0;
        for &(j, kind, i0, len) in rows {
            self.row_of[(j - self.j_min) as usize * nk + usize::from(kind)] =
                self.rows.len() as u32;
            self.rows.push(Row {
                j,
                kind,
                i0,
                start,
                len,
                segments: (0, 0),
            });
            let o = self.kind_origin(usize::from(kind));
            for i in i0..i0 + len as i64 {
                self.x.push(o[0] + i as f64 * b1[0] + j as f64 * b2[0]);
                self.y.push(o[1] + i as f64 * b1[1] + j as f64 * b2[1]);
            }
            start += len;
        }
        Ok(())
    }

    /// The row with lattice index j of kind 0.
    pub fn row_j(&self, j: i64) -> Option<&Row> {
        self.row_jk(j, 0)
    }

    /// The row with lattice index j of kind `kind`.
    pub fn row_jk(&self, j: i64, kind: u16) -> Option<&Row> {
        let k = j.checked_sub(self.j_min)?;
        let at = usize::try_from(k)
            .ok()?
            .checked_mul(self.kinds.len())?
            .checked_add(usize::from(kind))?;
        let r = *self.row_of.get(at)?;
        (r != u32::MAX).then(|| &self.rows[r as usize])
    }

    /// Flat index of block (i, j) of kind 0, if it exists (periodic: wrapped).
    pub fn index(&self, i: i64, j: i64) -> Option<usize> {
        self.index_k(i, j, 0)
    }

    /// Flat index of block (i, j) of kind `kind`, if it exists (periodic: wrapped).
    pub fn index_k(&self, i: i64, j: i64, kind: u16) -> Option<usize> {
        let (i, j) = match self.extent {
            Extent::Periodic { n1, n2 } => (i.rem_euclid(n1 as i64), j.rem_euclid(n2 as i64)),
            Extent::Rect { .. } => (i, j),
        };
        let row = self.row_jk(j, kind)?;
        (i >= row.i0 && i < row.i0 + row.len as i64).then(|| row.start + (i - row.i0) as usize)
    }

    /// What the neighbour of block (i, j) of `kind` through directed contact `c` is: a block,
    /// ground, or nothing (a free edge).
    fn neighbour(&self, i: i64, j: i64, kind: u16, c: &DirectedContact) -> Option<Target> {
        let (ni, nj) = (i + c.offset[0], j + c.offset[1]);
        let me = self.index_k(i, j, kind).expect("block exists");
        if let Some(n) = self.index_k(ni, nj, c.to) {
            return Some(Target::Block(n as isize - me as isize));
        }
        let Extent::Rect { boundary, .. } = self.extent else {
            unreachable!("a periodic lattice has every neighbour")
        };
        let edge = match self.row_jk(nj, c.to) {
            Some(r) if ni < r.i0 => Edge::Left,
            Some(_) => Edge::Right,
            None if c.offset[1] < 0 || (c.offset[1] == 0 && c.step[1] < 0.0) => Edge::Bottom,
            None if c.offset[1] == 0 && c.step[1] == 0.0 && c.step[0] < 0.0 => Edge::Left,
            None if c.offset[1] == 0 && c.step[1] == 0.0 => Edge::Right,
            None => Edge::Top,
        };
        let kind = match edge {
            Edge::Left => boundary.left,
            Edge::Right => boundary.right,
            Edge::Bottom => boundary.bottom,
            Edge::Top => boundary.top,
        };
        (kind == EdgeKind::Fixed).then_some(Target::Ground)
    }

    fn build_segments(&mut self) {
        let mut segments = Vec::new();
        let mut ranges = Vec::with_capacity(self.rows.len());
        for row in &self.rows {
            let first = segments.len() as u32;
            for (ci, c) in self.contacts.iter().enumerate() {
                if c.kind != row.kind {
                    continue;
                }
                let mut run: Option<(u32, Target)> = None;
                for k in 0..=row.len as u32 {
                    let t = (k < row.len as u32)
                        .then(|| self.neighbour(row.i0 + k as i64, row.j, row.kind, c))
                        .flatten();
                    let same = matches!((run, t), (Some((_, a)), Some(b)) if a == b);
                    if !same {
                        if let Some((lo, target)) = run.take() {
                            segments.push(Segment {
                                contact: ci as u16,
                                lo,
                                hi: k,
                                target,
                            });
                        }
                        run = t.map(|t| (k, t));
                    }
                }
            }
            ranges.push((first, segments.len() as u32));
        }
        for (row, r) in self.rows.iter_mut().zip(ranges) {
            row.segments = r;
        }
        self.segments = segments;
    }

    /// Number of blocks.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no blocks (never, for a built lattice).
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The segments of one row.
    pub fn row_segments(&self, row: &Row) -> &[Segment] {
        &self.segments[row.segments.0 as usize..row.segments.1 as usize]
    }

    /// The row holding flat index `n`.
    pub fn row_of_block(&self, n: usize) -> &Row {
        &self.rows[self.rows.partition_point(|r| r.start + r.len <= n)]
    }

    /// Lattice index (i, j) of a flat index.
    pub fn ij(&self, n: usize) -> (i64, i64) {
        let row = self.row_of_block(n);
        (row.i0 + (n - row.start) as i64, row.j)
    }

    /// The kind of block `n`.
    pub fn kind_of(&self, n: usize) -> &BlockKind {
        &self.kinds[usize::from(self.row_of_block(n).kind)]
    }

    /// Mass or moment of inertia of every DOF, interleaved (u1, u2, θ3 per block), kg, kg·m².
    pub fn dof_masses(&self) -> Vec<f64> {
        let mut m = Vec::with_capacity(3 * self.len());
        for row in &self.rows {
            let k = &self.kinds[usize::from(row.kind)];
            for _ in 0..row.len {
                m.extend([k.mass, k.mass, k.inertia]);
            }
        }
        m
    }

    /// The block whose outline contains point `p` (m), if any.
    pub fn block_at(&self, p: [f64; 2]) -> Option<usize> {
        self.block_at_among(p, &[])
    }

    /// [`Lattice::block_at`] among the kinds `keep` marks (empty: every kind).
    pub fn block_at_among(&self, p: [f64; 2], keep: &[bool]) -> Option<usize> {
        self.candidates(p, 2, keep).into_iter().find(|&n| {
            let k = self.kind_of(n);
            let q = [p[0] - self.x[n], p[1] - self.y[n]];
            if k.outline.is_none() {
                // One block: the cuboid of half-sizes `half`.
                q[0].abs() <= self.half[0] * (1.0 + 1e-12)
                    && q[1].abs() <= self.half[1] * (1.0 + 1e-12)
            } else {
                k.contains(q, 1e-12 * norm(self.half))
            }
        })
    }

    /// The block whose centroid is nearest to `p` (m) among those within `reach` cells.
    pub fn nearest(&self, p: [f64; 2]) -> Option<usize> {
        self.nearest_among(p, &[])
    }

    /// [`Lattice::nearest`] among the kinds `keep` marks (empty: every kind).
    fn nearest_among(&self, p: [f64; 2], keep: &[bool]) -> Option<usize> {
        if let Some(n) = self.block_at_among(p, keep) {
            return Some(n);
        }
        self.candidates(p, 3, keep).into_iter().min_by(|&a, &b| {
            let da = (p[0] - self.x[a]).hypot(p[1] - self.y[a]);
            let db = (p[0] - self.x[b]).hypot(p[1] - self.y[b]);
            da.total_cmp(&db)
        })
    }

    fn candidates(&self, p: [f64; 2], reach: i64, keep: &[bool]) -> Vec<usize> {
        let [b1, b2] = self.basis;
        let det = cross(b1, b2);
        let mut out = Vec::new();
        for kind in (0..self.kinds.len()).filter(|&k| kept(keep, k)) {
            let o = self.kind_origin(kind);
            let d = [p[0] - o[0], p[1] - o[1]];
            let (al, be) = (cross(d, b2) / det, cross(b1, d) / det);
            let (ic, jc) = (al.round() as i64, be.round() as i64);
            for j in jc - reach..=jc + reach {
                for i in ic - reach..=ic + reach {
                    if let Some(n) = self.index_k(i, j, kind as u16)
                        && !out.contains(&n)
                    {
                        out.push(n);
                    }
                }
            }
        }
        out
    }

    /// Whether point `p` (m) lies in the domain (rectangular lattices; periodic: always).
    pub fn contains_point(&self, p: [f64; 2]) -> bool {
        match self.extent {
            Extent::Rect { width, height, .. } => {
                p[0] >= 0.0 && p[0] <= width && p[1] >= 0.0 && p[1] <= height
            }
            Extent::Periodic { .. } => true,
        }
    }

    /// The domain's width and height, m (periodic: the bounding box of the centroids).
    pub fn size(&self) -> [f64; 2] {
        match self.extent {
            Extent::Rect { width, height, .. } => [width, height],
            Extent::Periodic { .. } => {
                let span = |v: &[f64]| {
                    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                        - v.iter().copied().fold(f64::INFINITY, f64::min)
                };
                [
                    span(&self.x) + 2.0 * self.half[0],
                    span(&self.y) + 2.0 * self.half[1],
                ]
            }
        }
    }

    /// The largest neighbour distance |2r|, m.
    pub fn max_step(&self) -> f64 {
        self.contacts
            .iter()
            .map(|c| norm(c.step))
            .fold(0.0, f64::max)
    }

    /// The reciprocal basis B_i with B_i·b_j = 2π δ_ij, rad/m.
    pub fn reciprocal(&self) -> [[f64; 2]; 2] {
        let [b1, b2] = self.basis;
        let det = cross(b1, b2);
        let tau = std::f64::consts::TAU;
        [
            [tau * b2[1] / det, -tau * b2[0] / det],
            [-tau * b1[1] / det, tau * b1[0] / det],
        ]
    }

    /// The blocks a strip through `p` records, ordered by position, and the one kind it keeps
    /// when it keeps only one. One kind of block, or several kinds whose blocks on the
    /// [`Lattice::line`] are evenly spaced along it (a course of the Flemish bond: stretchers
    /// and headers alternate at a constant step): every block of the line, `None`. Otherwise
    /// (basket weave; vertical lines through courses of blocks at different heights): only the
    /// blocks of the kind of the block nearest to `p`, which repeat at a lattice period —
    /// horizontally its row through `p`, vertically in every row of that kind the block whose
    /// centroid is nearest to p.x — and `Some(kind)`.
    pub fn strip_line(&self, p: [f64; 2], horizontal: bool) -> (Vec<usize>, Option<u16>) {
        self.strip_line_among(p, horizontal, &[])
    }

    /// [`Lattice::strip_line`] over the blocks of the kinds `keep` marks (empty: every kind):
    /// a 3D cell's strip on the wall's front face leaves out the kinds behind it.
    pub fn strip_line_among(
        &self,
        p: [f64; 2],
        horizontal: bool,
        keep: &[bool],
    ) -> (Vec<usize>, Option<u16>) {
        let all = self.line_among(p, horizontal, keep);
        let kinds = (0..self.kinds.len()).filter(|&k| kept(keep, k)).count();
        if kinds <= 1 || self.evenly_spaced(&all, horizontal) {
            return (all, None);
        }
        let Some(n) = self.nearest_among(p, keep) else {
            return (all, None);
        };
        let kind = self.row_of_block(n).kind;
        let mut v: Vec<usize> = if horizontal {
            let row = self.row_of_block(n);
            (row.start..row.start + row.len).collect()
        } else {
            let step = self.basis[0][0];
            self.rows
                .iter()
                .filter(|r| r.kind == kind && r.len > 0)
                .filter_map(|r| {
                    let i = ((p[0] - self.x[r.start]) / step).round();
                    let i = i.clamp(0.0, (r.len - 1) as f64) as usize;
                    let b = r.start + i;
                    ((self.x[b] - p[0]).abs() <= step).then_some(b)
                })
                .collect()
        };
        v.sort_by(|&a, &b| {
            let (pa, pb) = if horizontal {
                (self.x[a], self.x[b])
            } else {
                (self.y[a], self.y[b])
            };
            pa.total_cmp(&pb)
        });
        (v, Some(kind))
    }

    /// Whether the blocks `v` (ordered along the line) are evenly spaced along it (to 1e-6).
    fn evenly_spaced(&self, v: &[usize], horizontal: bool) -> bool {
        let pos: Vec<f64> = v
            .iter()
            .map(|&b| if horizontal { self.x[b] } else { self.y[b] })
            .collect();
        if pos.len() < 3 {
            return true;
        }
        let mean = (pos[pos.len() - 1] - pos[0]) / (pos.len() - 1) as f64;
        mean > 0.0
            && pos
                .windows(2)
                .all(|w| ((w[1] - w[0]) - mean).abs() <= 1e-6 * mean)
    }

    /// The blocks of the row through `p` (horizontal line; with several kinds, the rows at the
    /// height of the block nearest to `p`) or of the column through `p` (one block per row,
    /// the one containing (p.x, y_row)), ordered by position.
    pub fn line(&self, p: [f64; 2], horizontal: bool) -> Vec<usize> {
        self.line_among(p, horizontal, &[])
    }

    /// [`Lattice::line`] through the blocks of the kinds `keep` marks (empty: every kind).
    fn line_among(&self, p: [f64; 2], horizontal: bool, keep: &[bool]) -> Vec<usize> {
        if horizontal {
            let Some(n) = self.nearest_among(p, keep) else {
                return Vec::new();
            };
            let row = self.row_of_block(n);
            let mut v: Vec<usize> = if self.kinds.len() == 1 {
                (row.start..row.start + row.len).collect()
            } else {
                let (y, tol) = (self.y[n], 1e-9 * norm(self.half));
                self.rows
                    .iter()
                    .filter(|r| kept(keep, usize::from(r.kind)))
                    .filter(|r| (self.y[r.start] - y).abs() <= tol)
                    .flat_map(|r| r.start..r.start + r.len)
                    .collect()
            };
            v.sort_by(|&a, &b| self.x[a].total_cmp(&self.x[b]));
            v
        } else {
            let mut v: Vec<usize> = Vec::new();
            for row in &self.rows {
                let y = self.y[row.start];
                if let Some(n) = self.block_at_among([p[0], y], keep)
                    && !v.contains(&n)
                {
                    v.push(n);
                }
            }
            v.sort_by(|&a, &b| self.y[a].total_cmp(&self.y[b]));
            v
        }
    }
}

/// Whether kind `k` is among those `keep` marks (an empty `keep` marks every kind).
fn kept(keep: &[bool], k: usize) -> bool {
    keep.get(k).copied().unwrap_or(keep.is_empty())
}
