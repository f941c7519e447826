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

use super::error::LatticeError;
use super::stiffness::Coeffs2;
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

/// One direction of one contact: γ+ (sign +1, neighbour at +2r) or γ− (−1, at −2r).
#[derive(Clone, Debug, PartialEq)]
pub struct DirectedContact {
    /// Index of the contact in the packing.
    pub contact: usize,
    /// +1 for γ+, −1 for γ−.
    pub sign: i8,
    /// The neighbour's lattice offset: 2s·r = p b1 + q b2.
    pub offset: [i64; 2],
    /// The neighbour's offset in metres, 2s·r.
    pub step: [f64; 2],
    /// Its in-plane stiffness.
    pub coeffs: Coeffs2,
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

/// One row of blocks: flat indices `start..start + len`, lattice indices (i0.., j).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Row {
    /// Lattice row index j.
    pub j: i64,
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
    /// Centroid of block (i, j) = (0, 0), m.
    pub origin: [f64; 2],
    /// Block half-sizes along x and y, m.
    pub half: [f64; 2],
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
    /// Block mass, kg.
    pub mass: f64,
    /// Block moment of inertia I33, kg·m².
    pub inertia: f64,
    /// Lowest row index j.
    j_min: i64,
    /// Position in `rows` of row j − j_min, or `u32::MAX`.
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
                    offset,
                    step,
                    coeffs: Coeffs2::from_blocks(c, s),
                });
            }
        }
        let mut lat = Lattice {
            basis,
            origin: [0.0, 0.0],
            half,
            extent,
            rows: Vec::new(),
            segments: Vec::new(),
            contacts,
            x: Vec::new(),
            y: Vec::new(),
            mass: discrete.mass,
            inertia: discrete.inertia[2],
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
                let rows: Vec<(i64, i64, usize)> = (0..n2 as i64).map(|j| (j, 0, n1)).collect();
                lat.set_rows(&rows)?;
            }
        }
        lat.build_segments();
        Ok(lat)
    }

    /// Keeps the blocks whose cuboid lies in [0, w] × [0, h].
    fn clip_rect(&mut self, w: f64, h: f64, anchor: [f64; 2]) -> Result<(), LatticeError> {
        self.origin = anchor;
        let [b1, b2] = self.basis;
        let (lo, hi) = (
            [self.half[0], self.half[1]],
            [w - self.half[0], h - self.half[1]],
        );
        let det = cross(b1, b2);
        // β of the domain's corners bounds the rows.
        let betas: Vec<f64> = [[0.0, 0.0], [w, 0.0], [0.0, h], [w, h]]
            .iter()
            .map(|c| cross(b1, [c[0] - anchor[0], c[1] - anchor[1]]) / det)
            .collect();
        let jlo = betas.iter().copied().fold(f64::INFINITY, f64::min).floor() as i64 - 1;
        let jhi = betas
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil() as i64
            + 1;
        let tol = 1e-9;
        let mut rows = Vec::new();
        for j in jlo..=jhi {
            let base = [anchor[0] + j as f64 * b2[0], anchor[1] + j as f64 * b2[1]];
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
                rows.push((j, i0 as i64, (i1 - i0) as usize + 1));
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

    /// Lays out rows (j, i0, len) and the block positions.
    fn set_rows(&mut self, rows: &[(i64, i64, usize)]) -> Result<(), LatticeError> {
        let total: u64 = rows.iter().map(|r| r.2 as u64).sum();
        if total >= 1 << 31 {
            return Err(LatticeError::TooLarge(total));
        }
        let [b1, b2] = self.basis;
        self.j_min = rows[0].0;
        let j_max = rows.last().map_or(self.j_min, |r| r.0);
        self.row_of = vec![u32::MAX; (j_max - self.j_min + 1) as usize];
        let mut start = 0;
        for &(j, i0, len) in rows {
            self.row_of[(j - self.j_min) as usize] = self.rows.len() as u32;
            self.rows.push(Row {
                j,
                i0,
                start,
                len,
                segments: (0, 0),
            });
            for i in i0..i0 + len as i64 {
                self.x
                    .push(self.origin[0] + i as f64 * b1[0] + j as f64 * b2[0]);
                self.y
                    .push(self.origin[1] + i as f64 * b1[1] + j as f64 * b2[1]);
            }
            start += len;
        }
        Ok(())
    }

    /// The row with lattice index j.
    pub fn row_j(&self, j: i64) -> Option<&Row> {
        let k = j.checked_sub(self.j_min)?;
        let r = *self.row_of.get(usize::try_from(k).ok()?)?;
        (r != u32::MAX).then(|| &self.rows[r as usize])
    }

    /// Flat index of block (i, j), if it exists (periodic: wrapped).
    pub fn index(&self, i: i64, j: i64) -> Option<usize> {
        let (i, j) = match self.extent {
            Extent::Periodic { n1, n2 } => (i.rem_euclid(n1 as i64), j.rem_euclid(n2 as i64)),
            Extent::Rect { .. } => (i, j),
        };
        let row = self.row_j(j)?;
        (i >= row.i0 && i < row.i0 + row.len as i64).then(|| row.start + (i - row.i0) as usize)
    }

    /// What the neighbour of block (i, j) through directed contact `c` is: a block, ground, or
    /// nothing (a free edge).
    fn neighbour(&self, i: i64, j: i64, c: &DirectedContact) -> Option<Target> {
        let (ni, nj) = (i + c.offset[0], j + c.offset[1]);
        let me = self.index(i, j).expect("block exists");
        if let Some(n) = self.index(ni, nj) {
            return Some(Target::Block(n as isize - me as isize));
        }
        let Extent::Rect { boundary, .. } = self.extent else {
            unreachable!("a periodic lattice has every neighbour")
        };
        let edge = match self.row_j(nj) {
            None if c.offset[1] < 0 => Edge::Bottom,
            None => Edge::Top,
            Some(r) if ni < r.i0 => Edge::Left,
            Some(_) => Edge::Right,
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
                let mut run: Option<(u32, Target)> = None;
                for k in 0..=row.len as u32 {
                    let t = (k < row.len as u32)
                        .then(|| self.neighbour(row.i0 + k as i64, row.j, c))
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

    /// Lattice index (i, j) of a flat index.
    pub fn ij(&self, n: usize) -> (i64, i64) {
        let r = self.rows.partition_point(|r| r.start + r.len <= n);
        let row = &self.rows[r];
        (row.i0 + (n - row.start) as i64, row.j)
    }

    /// The block whose cuboid contains point `p` (m), if any.
    pub fn block_at(&self, p: [f64; 2]) -> Option<usize> {
        self.candidates(p, 2).into_iter().find(|&n| {
            (p[0] - self.x[n]).abs() <= self.half[0] * (1.0 + 1e-12)
                && (p[1] - self.y[n]).abs() <= self.half[1] * (1.0 + 1e-12)
        })
    }

    /// The block whose centroid is nearest to `p` (m) among those within `reach` cells.
    pub fn nearest(&self, p: [f64; 2]) -> Option<usize> {
        if let Some(n) = self.block_at(p) {
            return Some(n);
        }
        self.candidates(p, 3).into_iter().min_by(|&a, &b| {
            let da = (p[0] - self.x[a]).hypot(p[1] - self.y[a]);
            let db = (p[0] - self.x[b]).hypot(p[1] - self.y[b]);
            da.total_cmp(&db)
        })
    }

    fn candidates(&self, p: [f64; 2], reach: i64) -> Vec<usize> {
        let [b1, b2] = self.basis;
        let d = [p[0] - self.origin[0], p[1] - self.origin[1]];
        let det = cross(b1, b2);
        let (al, be) = (cross(d, b2) / det, cross(b1, d) / det);
        let (ic, jc) = (al.round() as i64, be.round() as i64);
        let mut out = Vec::new();
        for j in jc - reach..=jc + reach {
            for i in ic - reach..=ic + reach {
                if let Some(n) = self.index(i, j)
                    && !out.contains(&n)
                {
                    out.push(n);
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

    /// The blocks of the row through `p` (horizontal line) or of the column through `p` (one
    /// block per row, the one containing (p.x, y_row)), ordered by position.
    pub fn line(&self, p: [f64; 2], horizontal: bool) -> Vec<usize> {
        if horizontal {
            let Some(n) = self.nearest(p) else {
                return Vec::new();
            };
            let (_, j) = self.ij(n);
            let row = self.row_j(j).expect("row of a block");
            let mut v: Vec<usize> = (row.start..row.start + row.len).collect();
            v.sort_by(|&a, &b| self.x[a].total_cmp(&self.x[b]));
            v
        } else {
            let mut v: Vec<usize> = Vec::new();
            for row in &self.rows {
                let y = self.y[row.start];
                if let Some(n) = self.block_at([p[0], y])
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
