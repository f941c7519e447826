//! The packing description: raw (as written, before validation) and validated (exact
//! polynomials in the parameters).

use crate::algebra::Poly;
use std::fmt;

/// Names that parameters may not take: the material symbols of the expansion.
pub const RESERVED: [&str; 4] = ["k", "h", "rho", "sqrt"];

/// A packing as written, in TOML or in `packing!`, before any check.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawDescription {
    /// The packing's name.
    pub name: String,
    /// 2 (in-plane: u1, u2, θ3) or 3 (all six degrees of freedom).
    pub dim: i64,
    /// Faces need not tessellate the block (a single-leaf wall in 3D, say).
    pub open: bool,
    /// Geometric parameters and their default values (expressions of numbers), metres.
    pub params: Vec<(String, String)>,
    /// Block half-sizes along x, y, z (expressions), metres: the one-block form (empty when
    /// `blocks` is given).
    pub block: Vec<String>,
    /// The named blocks of the cell (empty: the one-block form with `block`).
    pub blocks: Vec<RawBlock>,
    /// The lattice vectors (expressions per component), metres; `None`: derived from the
    /// contacts (one block only).
    pub lattice: Option<Vec<Vec<String>>>,
    /// One entry per neighbour pair γ.
    pub contacts: Vec<RawContact>,
    /// Taylor orders to specialise at compile time (`None`: the default set).
    pub orders: Option<Vec<i64>>,
}

/// One block of the cell as written.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawBlock {
    /// The block's name.
    pub name: String,
    /// Its shape.
    pub shape: RawShape,
    /// A cuboid's centre in the cell frame (`None`: the origin), metres.
    pub at: Option<Vec<String>>,
    /// Its density as an expression in the parameters and the material's `rho` (`None`: rho).
    pub rho: Option<String>,
}

/// A block's shape as written.
#[derive(Clone, Debug, PartialEq)]
pub enum RawShape {
    /// An axis-aligned cuboid: half-sizes along x, y, z.
    Cuboid(Vec<String>),
    /// A convex polygon (2D), counter-clockwise vertices [x, y] in the cell frame, extruded over
    /// ±`half_z`.
    Polygon {
        /// The vertices.
        vertices: Vec<Vec<String>>,
        /// Half the thickness.
        half_z: String,
    },
}

impl Default for RawShape {
    fn default() -> Self {
        RawShape::Cuboid(Vec::new())
    }
}

/// One neighbour pair γ as written.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawContact {
    /// The contact's name.
    pub name: String,
    /// Half-vector r from the block centroid to the contact face centroid (the one-block form;
    /// empty when `from`/`to` are given).
    pub r: Vec<String>,
    /// The block the contact leaves (several-block form).
    pub from: Option<String>,
    /// The block it reaches.
    pub to: Option<String>,
    /// The integer lattice offset of `to`'s cell.
    pub cell: Option<Vec<String>>,
    /// Or the vector from `from`'s centroid to `to`'s, metres.
    pub d: Option<Vec<String>>,
    /// The face centre in the cell frame (`None`: midway between the centroids), metres.
    pub at: Option<Vec<String>>,
    /// The joint's own stiffness [k_n, k_t] per unit area, expressions in the parameters and
    /// k, h (`None`: [k, h]), N/m³.
    pub stiffness: Option<Vec<String>>,
    /// Face normal n (unit).
    pub n: Vec<String>,
    /// Face tangent t (unit, ⟂ n); s = n × t.
    pub t: Vec<String>,
    /// Face half-sizes b_t, b_s.
    pub half: Vec<String>,
}

/// The spatial setting of a packing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Dim {
    /// In-plane: u1, u2, θ3; s = e3 on every face.
    Two,
    /// All six degrees of freedom.
    Three,
}

impl Dim {
    /// Number of spatial components of r, n, t.
    pub fn components(self) -> usize {
        match self {
            Dim::Two => 2,
            Dim::Three => 3,
        }
    }

    /// Number of degrees of freedom per block.
    pub fn dofs(self) -> usize {
        dof_map(self).len()
    }

    /// The translation axes (0-based x, y, z) this dimension keeps.
    pub fn translations(self) -> impl Iterator<Item = usize> + Clone {
        dof_map(self).iter().copied().filter(|&g| g < 3)
    }

    /// The rotation axes (0-based x, y, z) this dimension keeps.
    pub fn rotations(self) -> impl Iterator<Item = usize> + Clone {
        dof_map(self).iter().filter(|&&g| g >= 3).map(|g| g - 3)
    }
}

/// The global DOF indices kept in a dimension (0..3 translations u1..u3, 3..6 rotations
/// θ1..θ3): (u1, u2, θ3) in 2D, all six in 3D. The one place the DOF map is written.
pub fn dof_map(dim: Dim) -> &'static [usize] {
    match dim {
        Dim::Two => &[0, 1, 5],
        Dim::Three => &[0, 1, 2, 3, 4, 5],
    }
}

/// Default Taylor orders specialised at compile time.
pub const DEFAULT_ORDERS: [u32; 6] = [2, 4, 6, 8, 12, 16];

/// A validated packing: every component an exact polynomial in the parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Description {
    /// The packing's name.
    pub name: String,
    /// 2D in-plane or 3D.
    pub dim: Dim,
    /// Faces need not tessellate the block.
    pub open: bool,
    /// Parameters with default values.
    pub params: Vec<Param>,
    /// Block half-sizes along x, y, z, metres.
    pub block: [Poly; 3],
    /// The neighbour pairs γ.
    pub contacts: Vec<Contact>,
    /// Taylor orders to specialise.
    pub orders: Vec<u32>,
}

/// A geometric parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    /// Its name, as used in expressions.
    pub name: String,
    /// Its default value, metres.
    pub default: f64,
}

/// A validated neighbour pair: vectors in 3D components (z = 0 in 2D).
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// The contact's name.
    pub name: String,
    /// Half-vector r, metres.
    pub r: [Poly; 3],
    /// Face normal.
    pub n: [Poly; 3],
    /// Face tangent.
    pub t: [Poly; 3],
    /// s = n × t.
    pub s: [Poly; 3],
    /// Half-sizes b_t, b_s, metres.
    pub half: [Poly; 2],
    /// The joint's normal and tangential stiffness per unit area (k_n, k_t), polynomials in
    /// the parameters and the material's k, h, N/m³.
    pub stiffness: [Poly; 2],
}

/// A field of the description, for error messages.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FieldName {
    /// `name`
    Name,
    /// `dim`
    Dim,
    /// `params`, or one parameter.
    Param(Option<String>),
    /// `block`
    Block,
    /// `contacts` as a whole (tessellation).
    Contacts,
    /// A contact's name.
    ContactName,
    /// `r`
    R,
    /// `n`
    N,
    /// `t`
    T,
    /// `half`
    Half,
    /// `orders`
    Orders,
    /// `blocks` as a whole, or one block's name.
    Blocks,
    /// A block's `cuboid` or `polygon`.
    Shape,
    /// A block's `at` or a contact's face centre `at`.
    At,
    /// A block's `rho`.
    Rho,
    /// `lattice`
    Lattice,
    /// A contact's `from`.
    From,
    /// A contact's `to`.
    To,
    /// A contact's `cell`.
    Cell,
    /// A contact's `d`.
    D,
    /// A contact's `stiffness`.
    Stiffness,
}

impl fmt::Display for FieldName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            FieldName::Name => "name",
            FieldName::Dim => "dim",
            FieldName::Param(None) => "params",
            FieldName::Param(Some(p)) => return write!(f, "params.{p}"),
            FieldName::Block => "block",
            FieldName::Contacts => "contact",
            FieldName::ContactName => "name",
            FieldName::R => "r",
            FieldName::N => "n",
            FieldName::T => "t",
            FieldName::Half => "half",
            FieldName::Orders => "orders",
            FieldName::Blocks => "blocks",
            FieldName::Shape => "shape",
            FieldName::At => "at",
            FieldName::Rho => "rho",
            FieldName::Lattice => "lattice",
            FieldName::From => "from",
            FieldName::To => "to",
            FieldName::Cell => "cell",
            FieldName::D => "d",
            FieldName::Stiffness => "stiffness",
        };
        write!(f, "{s}")
    }
}

/// Where in the description a problem is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Place {
    /// The block, by index and name, if the problem is in one.
    pub block: Option<(usize, String)>,
    /// The contact, by index and name, if the problem is in one.
    pub contact: Option<(usize, String)>,
    /// The field.
    pub field: FieldName,
    /// The component (0-based) within the field, if one.
    pub component: Option<usize>,
}

impl Place {
    /// A top-level field.
    pub fn top(field: FieldName) -> Self {
        Place {
            block: None,
            contact: None,
            field,
            component: None,
        }
    }
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some((_, name)) = &self.block {
            write!(f, "block `{name}`, ")?;
        }
        if let Some((_, name)) = &self.contact {
            write!(f, "contact `{name}`, ")?;
        }
        write!(f, "field `{}`", self.field)?;
        if let Some(c) = self.component {
            write!(f, " component {}", c + 1)?;
        }
        Ok(())
    }
}

/// One validation problem, with its place.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{place}: {message}")]
pub struct Violation {
    /// Where it is.
    pub place: Place,
    /// What is wrong, in words that name the rule.
    pub message: String,
}

/// Every problem found in a description.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", .0.iter().map(|p| p.to_string()).collect::<Vec<_>>().join("\n"))]
pub struct Violations(pub Vec<Violation>);

impl Description {
    /// The default value of every parameter.
    pub fn defaults(&self) -> Vec<(String, f64)> {
        self.params
            .iter()
            .map(|p| (p.name.clone(), p.default))
            .collect()
    }

    /// Index of a parameter by name.
    pub fn param_index(&self, name: &str) -> Option<usize> {
        self.params.iter().position(|p| p.name == name)
    }
}
