//! A validated packing with several blocks per cell, faces anywhere on a block and joints with
//! their own stiffness (DERIVATION.md §8), and its geometry evaluated at parameter values.
//!
//! A one-block declaration whose faces all sit midway between the centroids is lowered to the
//! one-block [`Description`](crate::Description) instead (the specialised one-block engine);
//! everything else is a [`CellDescription`].

use crate::algebra::{Poly, Scalar};
use crate::expand::{self, Mat3};
use crate::model::{Contact, Dim, Param};

/// A validated several-block packing: every component an exact polynomial in the parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct CellDescription {
    /// The packing's name.
    pub name: String,
    /// 2D in-plane or 3D.
    pub dim: Dim,
    /// Faces need not tessellate the blocks.
    pub open: bool,
    /// Parameters with default values.
    pub params: Vec<Param>,
    /// The blocks of the cell.
    pub blocks: Vec<Block>,
    /// The lattice vectors, metres (2 in 2D; 2 or 3 in 3D).
    pub lattice: Vec<[Poly; 3]>,
    /// The contacts.
    pub contacts: Vec<CellContact>,
    /// Taylor orders requested.
    pub orders: Vec<u32>,
}

/// One block of the cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    /// Its name.
    pub name: String,
    /// Its shape and place in the cell frame.
    pub shape: Shape,
    /// Its density, a polynomial in the parameters and the material's `rho`, kg/m³.
    pub rho: Poly,
}

/// A block's shape, placed in the cell frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// An axis-aligned cuboid.
    Cuboid {
        /// Its centre, metres.
        centre: [Poly; 3],
        /// Half-sizes along x, y, z, metres.
        half: [Poly; 3],
    },
    /// A convex polygon in the x–y plane, counter-clockwise, extruded over ±`half_z`.
    Polygon {
        /// The vertices [x, y], metres.
        vertices: Vec<[Poly; 2]>,
        /// Half the thickness, metres.
        half_z: Poly,
    },
}

/// A validated contact: block `from` of cell 0 touches block `to` of the cell at `cell`.
#[derive(Clone, Debug, PartialEq)]
pub struct CellContact {
    /// Its name.
    pub name: String,
    /// Index of the block it leaves.
    pub from: usize,
    /// Index of the block it reaches.
    pub to: usize,
    /// The lattice offset of `to`'s cell (integers).
    pub cell: [i64; 3],
    /// The face centre in the cell frame, metres (`None`: midway between the centroids).
    pub at: Option<[Poly; 3]>,
    /// Face normal, from `from` towards `to`.
    pub n: [Poly; 3],
    /// Face tangent.
    pub t: [Poly; 3],
    /// s = n × t.
    pub s: [Poly; 3],
    /// Half-sizes b_t, b_s, metres.
    pub half: [Poly; 2],
    /// The joint's (k_n, k_t) per unit area, polynomials in the parameters and k, h, N/m³.
    pub stiffness: [Poly; 2],
}

impl CellContact {
    /// The face stiffness K and face-rotation stiffness K̿ as exact polynomials (they depend on
    /// the face only), from the one formula of [`expand::contact_terms`].
    pub fn face_blocks(&self) -> (Mat3, Mat3) {
        let terms = expand::contact_terms(&Contact {
            name: self.name.clone(),
            r: Default::default(),
            n: self.n.clone(),
            t: self.t.clone(),
            s: self.s.clone(),
            half: self.half.clone(),
            stiffness: self.stiffness.clone(),
        });
        (terms.blocks.k, terms.blocks.k_bbar)
    }
}

impl CellDescription {
    /// The default value of every parameter.
    pub fn defaults(&self) -> Vec<(String, f64)> {
        self.params
            .iter()
            .map(|p| (p.name.clone(), p.default))
            .collect()
    }
}

/// A 3-vector of numbers.
pub type V3 = [f64; 3];

/// One block's geometry at parameter values.
#[derive(Clone, Debug, PartialEq)]
pub struct BlockGeometry {
    /// Centroid in the cell frame, m.
    pub centroid: V3,
    /// Volume, m³.
    pub volume: f64,
    /// Principal moments of inertia per density about x, y, z through the centroid, m⁵
    /// (a polygon's are about its centroid; only the z moment enters in 2D).
    pub inertia_per_density: V3,
    /// The outline in the x–y plane, counter-clockwise, m (a cuboid's four corners).
    pub outline: Vec<[f64; 2]>,
    /// Half the thickness (z), m.
    pub half_z: f64,
    /// Centre and half-sizes of the bounding box (cuboids: the block itself), m.
    pub bounds: (V3, V3),
    /// Whether the block is a cuboid.
    pub cuboid: bool,
}

/// One contact's geometry at parameter values.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactGeometry {
    /// Centroid of `to` (in its cell) minus centroid of `from`, m.
    pub d: V3,
    /// Face centre minus the centroid of `from`, m.
    pub p: V3,
    /// The face centre in the cell frame, m.
    pub at: V3,
    /// The lattice translation of `to`'s cell, m.
    pub shift: V3,
    /// n, t, s.
    pub frame: [V3; 3],
    /// b_t, b_s, m.
    pub half: [f64; 2],
}

/// The whole cell's geometry at parameter values.
#[derive(Clone, Debug, PartialEq)]
pub struct CellGeometry {
    /// The lattice vectors, m.
    pub lattice: Vec<V3>,
    /// The cell's volume, m³ (2D: area × thickness; an open 3D wall with two lattice vectors:
    /// area × the blocks' thickness).
    pub volume: f64,
    /// The blocks.
    pub blocks: Vec<BlockGeometry>,
    /// The contacts.
    pub contacts: Vec<ContactGeometry>,
}

/// a − b.
pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// a + b.
pub fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// a · b.
pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// a × b.
pub fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// c · a.
pub fn scale(a: V3, c: f64) -> V3 {
    [a[0] * c, a[1] * c, a[2] * c]
}

/// |a|.
pub fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

/// Area, centroid and polar second moment ∫(x² + y²) dA about the centroid of a
/// counter-clockwise polygon (exact for straight edges; shifted to the first vertex so that
/// a polygon far from the origin keeps its digits).
pub fn polygon_properties(v: &[[f64; 2]]) -> (f64, [f64; 2], f64) {
    let o = v[0];
    let (mut a2, mut cx, mut cy, mut ixx, mut iyy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in 0..v.len() {
        let (x0, y0) = (v[k][0] - o[0], v[k][1] - o[1]);
        let next = v[(k + 1) % v.len()];
        let (x1, y1) = (next[0] - o[0], next[1] - o[1]);
        let c = x0 * y1 - x1 * y0;
        a2 += c;
        cx += (x0 + x1) * c;
        cy += (y0 + y1) * c;
        ixx += (y0 * y0 + y0 * y1 + y1 * y1) * c;
        iyy += (x0 * x0 + x0 * x1 + x1 * x1) * c;
    }
    let area = a2 / 2.0;
    let (gx, gy) = (cx / (3.0 * a2), cy / (3.0 * a2));
    // Second moments about the first vertex, then moved to the centroid (parallel axes).
    let polar = (ixx + iyy) / 12.0 - area * (gx * gx + gy * gy);
    (area, [gx + o[0], gy + o[1]], polar)
}

/// Volume and principal moments of inertia per density about the centre (m³, m⁵) of a cuboid
/// with these half-sizes: the one formula for numbers and for the code `packing!` emits.
pub fn cuboid_mass<S: Scalar>(h: &[S; 3]) -> (S, [S; 3]) {
    let volume = S::ratio_value(8, 1).times(&h[0]).times(&h[1]).times(&h[2]);
    let sq: [S; 3] = std::array::from_fn(|k| h[k].times(&h[k]));
    let third = S::ratio_value(1, 3);
    let moment = |a: usize, b: usize| volume.times(&sq[a].plus(&sq[b])).times(&third);
    let inertia = [moment(1, 2), moment(0, 2), moment(0, 1)];
    (volume, inertia)
}

/// The volume of a cell with these lattice vectors, m³: |L1 · (L2 × L3)|, or for two vectors
/// (2D, or a 3D wall open through its thickness) |L1 × L2| times the blocks' thickness.
pub fn cell_volume(lattice: &[V3], thickness: f64) -> f64 {
    match lattice.len() {
        3 => dot(lattice[0], cross(lattice[1], lattice[2])).abs(),
        2 => norm(cross(lattice[0], lattice[1])) * thickness,
        _ => f64::NAN,
    }
}

/// Evaluates a polynomial vector.
pub fn eval3(p: &[Poly; 3], value: &dyn Fn(&str) -> f64) -> V3 {
    [p[0].eval(value), p[1].eval(value), p[2].eval(value)]
}

impl Block {
    /// The block's geometry at these values.
    pub fn geometry(&self, value: &dyn Fn(&str) -> f64) -> BlockGeometry {
        match &self.shape {
            Shape::Cuboid { centre, half } => {
                let c = eval3(centre, value);
                let h = eval3(half, value);
                let (volume, inertia_per_density) = cuboid_mass(&h);
                BlockGeometry {
                    centroid: c,
                    volume,
                    inertia_per_density,
                    outline: vec![
                        [c[0] - h[0], c[1] - h[1]],
                        [c[0] + h[0], c[1] - h[1]],
                        [c[0] + h[0], c[1] + h[1]],
                        [c[0] - h[0], c[1] + h[1]],
                    ],
                    half_z: h[2],
                    bounds: (c, h),
                    cuboid: true,
                }
            }
            Shape::Polygon { vertices, half_z } => {
                let v: Vec<[f64; 2]> = vertices
                    .iter()
                    .map(|p| [p[0].eval(value), p[1].eval(value)])
                    .collect();
                let hz = half_z.eval(value);
                let (area, g, polar) = polygon_properties(&v);
                let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
                for p in &v {
                    for k in 0..2 {
                        lo[k] = lo[k].min(p[k]);
                        hi[k] = hi[k].max(p[k]);
                    }
                }
                let volume = 2.0 * hz * area;
                // The x, y moments of an extruded polygon are not needed in 2D (polygons are
                // 2D only); the z moment is the polar moment times the thickness.
                BlockGeometry {
                    centroid: [g[0], g[1], 0.0],
                    volume,
                    inertia_per_density: [0.0, 0.0, 2.0 * hz * polar],
                    outline: v,
                    half_z: hz,
                    bounds: (
                        [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0, 0.0],
                        [(hi[0] - lo[0]) / 2.0, (hi[1] - lo[1]) / 2.0, hz],
                    ),
                    cuboid: false,
                }
            }
        }
    }
}

impl CellDescription {
    /// The geometry at these parameter values (no checks: see
    /// [`check_cell`](crate::validate::check_cell)).
    pub fn geometry(&self, value: &dyn Fn(&str) -> f64) -> CellGeometry {
        let lattice: Vec<V3> = self.lattice.iter().map(|l| eval3(l, value)).collect();
        let blocks: Vec<BlockGeometry> = self.blocks.iter().map(|b| b.geometry(value)).collect();
        let thickness = blocks.first().map_or(0.0, |b| 2.0 * b.half_z);
        let volume = cell_volume(&lattice, thickness);
        let contacts = self
            .contacts
            .iter()
            .map(|c| {
                let mut shift = [0.0; 3];
                for (k, l) in lattice.iter().enumerate() {
                    shift = add(shift, scale(*l, c.cell[k] as f64));
                }
                let (xi, xj) = (blocks[c.from].centroid, blocks[c.to].centroid);
                let d = sub(add(xj, shift), xi);
                let at = match &c.at {
                    Some(a) => eval3(a, value),
                    None => add(xi, scale(d, 0.5)),
                };
                ContactGeometry {
                    d,
                    p: sub(at, xi),
                    at,
                    shift,
                    frame: [eval3(&c.n, value), eval3(&c.t, value), eval3(&c.s, value)],
                    half: [c.half[0].eval(value), c.half[1].eval(value)],
                }
            })
            .collect();
        CellGeometry {
            lattice,
            volume,
            blocks,
            contacts,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygon_properties_of_a_unit_square_far_from_the_origin() {
        let v = [
            [1e3, 1e3],
            [1e3 + 2.0, 1e3],
            [1e3 + 2.0, 1e3 + 1.0],
            [1e3, 1e3 + 1.0],
        ];
        let (a, g, j) = polygon_properties(&v);
        assert_eq!(a, 2.0);
        assert!((g[0] - (1e3 + 1.0)).abs() < 1e-12 && (g[1] - (1e3 + 0.5)).abs() < 1e-12);
        // ∫(x² + y²) dA of a 2 × 1 rectangle about its centre: (2·1/12)(4 + 1).
        assert!((j - 10.0 / 12.0).abs() < 1e-12, "{j}");
    }

    #[test]
    fn regular_hexagon_moment_is_the_closed_form() {
        let s = 0.1;
        let v: Vec<[f64; 2]> = (0..6)
            .map(|k| {
                let a = std::f64::consts::FRAC_PI_3 * k as f64;
                [s * a.cos(), s * a.sin()]
            })
            .collect();
        let (a, _, j) = polygon_properties(&v);
        assert!((a - 1.5 * 3f64.sqrt() * s * s).abs() < 1e-15);
        // Regular hexagon of side s: J = (5√3/8) s⁴.
        assert!((j - 5.0 * 3f64.sqrt() / 8.0 * s.powi(4)).abs() < 1e-16);
    }
}
