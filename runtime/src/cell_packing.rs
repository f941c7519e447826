//! Packings with several blocks per cell (or faces away from the midpoint, DERIVATION.md §8):
//! the validated [`spec::CellDescription`], checked at the parameters and material a user sets
//! and evaluated into the numeric [`Cell`] that the general Bloch engine ([`crate::bond`])
//! solves. Every one-block packing keeps the one-block engine ([`crate::Packing`]); a name
//! resolves to either through [`AnyPacking`].

use crate::bond::{Cell, CellBlock, CellCode, CellContact};
use crate::discrete::{Material, PackingError, Params};
use crate::packing::{Interpreted, Packing};
use continuumnize_spec as spec;
use continuumnize_spec::expand::Mat3;
use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;

/// A several-block packing: its validated description, interpreted, and the code `packing!`
/// compiled for it if it was declared in Rust.
#[derive(Clone, Debug)]
pub struct CellPacking {
    desc: Arc<spec::CellDescription>,
    /// Per contact, K and K̿ as exact polynomials (they depend on the face only).
    faces: Arc<Vec<(Mat3, Mat3)>>,
    /// The code `packing!` compiled for it (`None`: interpreted, as from TOML).
    code: Option<CellCode>,
}

impl CellPacking {
    /// Wraps a validated description, expanding each face's stiffness once.
    pub fn new(desc: spec::CellDescription) -> Self {
        let faces = desc.contacts.iter().map(|c| c.face_blocks()).collect();
        CellPacking {
            desc: Arc::new(desc),
            faces: Arc::new(faces),
            code: None,
        }
    }

    /// The same packing with the straight-line code `packing!` compiled for it.
    pub fn with_code(mut self, code: CellCode) -> Self {
        self.code = Some(code);
        self
    }

    /// The compiled code, if any.
    pub fn code(&self) -> Option<&CellCode> {
        self.code.as_ref()
    }

    /// Validates a raw description that must be of the several-block kind.
    pub fn from_raw(raw: &spec::RawDescription) -> Result<Self, spec::Violations> {
        match spec::validate_any(raw)? {
            spec::Validated::Cell(c) => Ok(CellPacking::new(c)),
            spec::Validated::Block(_) => Err(spec::Violations(vec![spec::Violation {
                place: spec::Place::top(spec::FieldName::Blocks),
                message: "this is a one-block packing (one cuboid, every face midway): use the one-block engine".into(),
            }])),
        }
    }

    /// The validated description.
    pub fn description(&self) -> &spec::CellDescription {
        &self.desc
    }

    /// The declared defaults.
    pub fn default_params(&self) -> Params {
        Params::of(&self.desc.name, &self.desc.params)
    }

    /// Checks the material and the geometry at these parameters (every rule of the
    /// several-block form, as at validation).
    pub fn check(&self, params: &Params, material: &Material) -> Result<(), PackingError> {
        material.check()?;
        let mut values = params.pairs();
        values.extend([
            ("rho".to_string(), material.rho),
            ("k".to_string(), material.k),
            ("h".to_string(), material.h),
        ]);
        let problems = spec::check_cell(&self.desc, &values);
        if problems.is_empty() {
            Ok(())
        } else {
            Err(PackingError::Geometry(spec::Violations(problems)))
        }
    }
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

impl CellPacking {
    /// The numeric cell at these parameters and material, after [`CellPacking::check`]: built
    /// by the compiled code if there is some, else interpreted.
    pub fn cell(&self, params: &Params, material: &Material) -> Result<Cell, PackingError> {
        self.check(params, material)?;
        match &self.code {
            Some(code) => Ok((code.cell)(params, material)),
            None => Ok(self.interpreted_cell(params, material)),
        }
    }

    /// The blocks' and contacts' geometry at these parameters and material (m): the
    /// description evaluated, every name read from `params` or the material (k, h, rho).
    pub fn geometry(&self, params: &Params, material: &Material) -> spec::cell::CellGeometry {
        self.desc.geometry(&value_of(params, material))
    }

    /// The numeric cell evaluated from the description (no checks; the compiled code is not
    /// used): the interpreter that TOML packings run and that compiled code is tested against.
    pub fn interpreted_cell(&self, params: &Params, material: &Material) -> Cell {
        let value = value_of(params, material);
        let g = self.desc.geometry(&value);
        let blocks = self
            .desc
            .blocks
            .iter()
            .zip(&g.blocks)
            .map(|(b, bg)| {
                let rho = b.rho.eval(&value);
                CellBlock {
                    name: b.name.clone(),
                    centroid: v3(bg.centroid),
                    mass: rho * bg.volume,
                    inertia: v3(bg.inertia_per_density) * rho,
                }
            })
            .collect();
        let eval33 = |m: &Mat3| Matrix3::from_fn(|i, j| m[i][j].eval(&value));
        let contacts = self
            .desc
            .contacts
            .iter()
            .zip(&g.contacts)
            .zip(self.faces.iter())
            .map(|((c, cg), (k, k_bbar))| CellContact {
                name: c.name.clone(),
                from: c.from,
                to: c.to,
                d: v3(cg.d),
                p: v3(cg.p),
                k: eval33(k),
                k_bbar: eval33(k_bbar),
            })
            .collect();
        Cell {
            name: self.desc.name.clone(),
            dim: self.desc.dim,
            lattice: g.lattice.iter().map(|l| v3(*l)).collect(),
            volume: g.volume,
            blocks,
            contacts,
            code: None,
        }
    }
}

/// A packing of either kind: one block per cell (specialised or interpreted), or several.
pub enum AnyPacking {
    /// One block per cell.
    Block(Box<dyn Packing>),
    /// Several blocks per cell.
    Cell(CellPacking),
}

impl AnyPacking {
    /// From a validated description of either kind.
    pub fn from_validated(v: spec::Validated) -> Self {
        match v {
            spec::Validated::Block(d) => AnyPacking::Block(Box::new(Interpreted::new(d))),
            spec::Validated::Cell(c) => AnyPacking::Cell(CellPacking::new(c)),
        }
    }

    /// The packing's name.
    pub fn name(&self) -> &str {
        match self {
            AnyPacking::Block(p) => &p.description().name,
            AnyPacking::Cell(c) => &c.description().name,
        }
    }

    /// The declared defaults.
    pub fn default_params(&self) -> Params {
        match self {
            AnyPacking::Block(p) => p.default_params(),
            AnyPacking::Cell(c) => c.default_params(),
        }
    }
}

/// The value of a name of a description: a parameter, or the material's k, h, rho.
fn value_of<'a>(params: &'a Params, material: &'a Material) -> impl Fn(&str) -> f64 + 'a {
    move |n: &str| match n {
        "k" => material.k,
        "h" => material.h,
        "rho" => material.rho,
        _ => params.get(n).unwrap_or(f64::NAN),
    }
}
