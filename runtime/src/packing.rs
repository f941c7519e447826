//! The `Packing` trait that `packing!` types and the generic TOML interpreter both implement,
//! and the interpreter. The interpreter evaluates the description's IR
//! (`continuumnize_spec::ir`); it derives no formula of its own. The numeric model it produces
//! is in [`crate::discrete`] (re-exported here).

use crate::closed_forms::ClosedForms;
use crate::tensors::{TensorValue, Tensors};
use continuumnize_spec as spec;
use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;

pub use crate::discrete::{ContactBlocks, Dim, Discrete, Material, PackingError, Params, dof_map};

/// A packing: either a `packing!` type (specialised code) or an interpreted description.
pub trait Packing: Send + Sync {
    /// The validated description (names, parameters, contacts as exact formulas).
    fn description(&self) -> &spec::Description;

    /// The discrete model at these parameters and material.
    fn discrete(&self, params: &Params, material: &Material) -> Discrete;

    /// The non-zero continuum tensor components at these parameters and material.
    fn tensor_values(&self, params: &Params, material: &Material) -> Vec<TensorValue>;

    /// Compile-time specialised characteristic matrices, if this packing has them.
    fn specialised(&self) -> Option<&dyn crate::characteristic::Specialised> {
        None
    }

    /// Closed forms of the long-wave properties, if this packing has them.
    fn closed_forms(&self) -> Option<&dyn ClosedForms> {
        None
    }

    /// The defaults of the description.
    fn default_params(&self) -> Params {
        Params::defaults(self.description())
    }

    /// Checks parameters and material, then evaluates the discrete model.
    fn checked_discrete(
        &self,
        params: &Params,
        material: &Material,
    ) -> Result<Discrete, PackingError> {
        material.check()?;
        // With the material, a joint's own stiffness is checked at its real value.
        let mut values = params.pairs();
        values.extend([("k".to_string(), material.k), ("h".to_string(), material.h)]);
        let problems = spec::check_geometry(self.description(), &values);
        if !problems.is_empty() {
            return Err(PackingError::Geometry(spec::Violations(problems)));
        }
        Ok(self.discrete(params, material))
    }
}

/// A packing interpreted from its description at run time (every TOML packing).
#[derive(Clone, Debug)]
pub struct Interpreted {
    desc: Arc<spec::Description>,
    ir: Arc<spec::Ir>,
}

impl Interpreted {
    /// Wraps a validated description, lowering it to the IR once.
    pub fn new(desc: spec::Description) -> Self {
        let ir = spec::Ir::of(&desc);
        Interpreted {
            desc: Arc::new(desc),
            ir: Arc::new(ir),
        }
    }

    /// The IR it interprets.
    pub fn ir(&self) -> &spec::Ir {
        &self.ir
    }
}

fn eval3(p: &[spec::Poly; 3], value: &dyn Fn(&str) -> f64) -> Vector3<f64> {
    Vector3::new(p[0].eval(value), p[1].eval(value), p[2].eval(value))
}

fn eval33(p: &spec::expand::Mat3, value: &dyn Fn(&str) -> f64) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| p[i][j].eval(value))
}

impl Packing for Interpreted {
    fn description(&self) -> &spec::Description {
        &self.desc
    }

    fn discrete(&self, params: &Params, material: &Material) -> Discrete {
        let value = |n: &str| match n {
            "k" => material.k,
            "h" => material.h,
            _ => params.get(n).unwrap_or(f64::NAN),
        };
        let block = &self.ir.blocks[0];
        let volume = block.volume.eval(&value);
        let contacts = self
            .ir
            .contacts
            .iter()
            .map(|c| ContactBlocks {
                name: c.name.clone(),
                r: eval3(&c.r, &value),
                k: eval33(&c.blocks.k, &value),
                k_hat: eval33(&c.blocks.k_hat, &value),
                k_bar: eval33(&c.blocks.k_bar, &value),
                k_bbar: eval33(&c.blocks.k_bbar, &value),
                frame: c.frame.each_ref().map(|d| eval3(d, &value)),
                springs: c.springs.each_ref().map(|w| w.eval(&value)),
            })
            .collect();
        Discrete {
            dim: self.ir.dim,
            volume,
            mass: material.rho * volume,
            inertia: material.rho * eval3(&block.inertia_per_density, &value),
            contacts,
        }
    }

    fn tensor_values(&self, params: &Params, material: &Material) -> Vec<TensorValue> {
        Tensors::of(&self.discrete(params, material)).components(&self.ir.tensors)
    }
}
