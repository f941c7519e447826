//! The numeric model of a packing at given parameters and material: parameters, material, the
//! contact stiffness blocks, block mass and inertia. Plain data, used by every computation; the
//! `Packing` trait that produces it is in [`crate::packing`].

use continuumnize_spec as spec;
use nalgebra::{Matrix3, Vector3};

pub use spec::Dim;
pub use spec::ir::dof_map;

/// Material constants of the contact springs and the blocks.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Material {
    /// Block density ρ, kg/m³.
    pub rho: f64,
    /// Normal spring stiffness k per unit area, N/m³.
    pub k: f64,
    /// Tangential spring stiffness h per unit area, N/m³.
    pub h: f64,
}

impl Material {
    /// The paper's section 3.1 case: ρ = 1850 kg/m³, k = 5.12e11 N/m³, h = 2.22e11 N/m³.
    pub const PAPER: Material = Material {
        rho: 1850.0,
        k: 5.12e11,
        h: 2.22e11,
    };

    /// The accepted range of each constant: ρ in kg/m³ (aerogel to twice osmium), k and h in
    /// N/m³ (wide around real mortars and joints, 1e6 … 1e14). Outside it the numbers of the
    /// models overflow or underflow in f64 long before anything physical is described.
    pub const RANGES: [(&'static str, f64, f64, &'static str); 3] = [
        ("rho", 1e-3, 1e5, "kg/m³"),
        (
            "k",
            spec::STIFFNESS_RANGE.0,
            spec::STIFFNESS_RANGE.1,
            "N/m³",
        ),
        (
            "h",
            spec::STIFFNESS_RANGE.0,
            spec::STIFFNESS_RANGE.1,
            "N/m³",
        ),
    ];

    /// Checks that every constant is positive, finite and within [`Material::RANGES`].
    pub fn check(&self) -> Result<(), PackingError> {
        for ((name, lo, hi, unit), v) in Self::RANGES.into_iter().zip([self.rho, self.k, self.h]) {
            if !(v.is_finite() && v > 0.0) {
                return Err(PackingError::Material { name, value: v });
            }
            if !(lo..=hi).contains(&v) {
                return Err(PackingError::MaterialRange {
                    name,
                    value: v,
                    low: lo,
                    high: hi,
                    unit,
                });
            }
        }
        Ok(())
    }
}

/// Why a numeric packing cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PackingError {
    /// A material constant is not positive.
    #[error("material constant `{name}` must be positive and finite, got {value}")]
    Material {
        /// `rho`, `k` or `h`.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A material constant outside the range the models can evaluate.
    #[error(
        "material constant `{name}` = {value:e} {unit} is out of range: it must lie between {low:e} and {high:e} {unit} (beyond, the models' numbers overflow or underflow)"
    )]
    MaterialRange {
        /// `rho`, `k` or `h`.
        name: &'static str,
        /// The value given.
        value: f64,
        /// Smallest accepted value.
        low: f64,
        /// Largest accepted value.
        high: f64,
        /// Its unit.
        unit: &'static str,
    },
    /// A parameter name the packing does not declare.
    #[error("packing `{packing}` has no parameter `{name}` (it has: {known})")]
    UnknownParameter {
        /// The packing.
        packing: String,
        /// The name given.
        name: String,
        /// The declared names.
        known: String,
    },
    /// A parameter value that is not finite.
    #[error("parameter `{name}` must be a finite number, got {value}")]
    BadParameter {
        /// The name.
        name: String,
        /// The value.
        value: f64,
    },
    /// A parameter value too small or too large to describe a block.
    #[error(
        "parameter `{name}` = {value:e} m is out of range: a length must be 0 or between {:e} m and {:e} m in magnitude (the geometry checks cannot tell neighbours apart beyond)",
        Params::RANGE.0,
        Params::RANGE.1
    )]
    ParameterRange {
        /// The name.
        name: String,
        /// The value.
        value: f64,
    },
    /// The geometry is invalid at these parameter values.
    #[error("{0}")]
    Geometry(spec::Violations),
}

/// Values of a packing's geometric parameters, metres, in declaration order.
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    names: Vec<String>,
    values: Vec<f64>,
    packing: String,
}

impl Params {
    /// Accepted magnitudes of a non-zero parameter, m: a micrometre to a kilometre.
    pub const RANGE: (f64, f64) = (1e-6, 1e3);

    /// The declared defaults.
    pub fn defaults(desc: &spec::Description) -> Self {
        Self::of(&desc.name, &desc.params)
    }

    /// The defaults of `params`, the parameters of packing `packing`.
    pub fn of(packing: &str, params: &[spec::Param]) -> Self {
        Params {
            names: params.iter().map(|p| p.name.clone()).collect(),
            values: params.iter().map(|p| p.default).collect(),
            packing: packing.to_string(),
        }
    }

    /// Sets one parameter by name.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), PackingError> {
        let Some(i) = self.names.iter().position(|n| n == name) else {
            return Err(PackingError::UnknownParameter {
                packing: self.packing.clone(),
                name: name.to_string(),
                known: self.names.join(", "),
            });
        };
        if !value.is_finite() {
            return Err(PackingError::BadParameter {
                name: name.to_string(),
                value,
            });
        }
        if value != 0.0 && !(Self::RANGE.0..=Self::RANGE.1).contains(&value.abs()) {
            return Err(PackingError::ParameterRange {
                name: name.to_string(),
                value,
            });
        }
        self.values[i] = value;
        Ok(())
    }

    /// A parameter's value by name.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.values[i])
    }

    /// Values in declaration order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Names in declaration order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// (name, value) pairs.
    pub fn pairs(&self) -> Vec<(String, f64)> {
        self.names
            .iter()
            .cloned()
            .zip(self.values.iter().copied())
            .collect()
    }

    /// Every parameter multiplied by `factor` (all lengths scaled).
    pub fn scaled(&self, factor: f64) -> Self {
        let mut out = self.clone();
        out.values.iter_mut().for_each(|v| *v *= factor);
        out
    }
}

/// One neighbour pair γ, evaluated: geometry and stiffness blocks in 3D components.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactBlocks {
    /// The contact's name.
    pub name: String,
    /// Half-vector r to the face centroid, m (the neighbour sits at 2r).
    pub r: Vector3<f64>,
    /// K, N/m.
    pub k: Matrix3<f64>,
    /// K̂, N.
    pub k_hat: Matrix3<f64>,
    /// K̄, N·m.
    pub k_bar: Matrix3<f64>,
    /// K̿, N·m.
    pub k_bbar: Matrix3<f64>,
    /// The face frame n, t, s (unit vectors).
    pub frame: [Vector3<f64>; 3],
    /// Spring stiffness of the face along n, t, s: 4 b_t b_s (k, h, h), N/m.
    pub springs: [f64; 3],
}

/// The discrete model of a packing at given parameters and material.
#[derive(Clone, Debug, PartialEq)]
pub struct Discrete {
    /// 2D in-plane or 3D.
    pub dim: Dim,
    /// Block volume V_b, m³.
    pub volume: f64,
    /// Block mass m, kg.
    pub mass: f64,
    /// Principal moments of inertia about x, y, z, kg·m².
    pub inertia: Vector3<f64>,
    /// The neighbour pairs.
    pub contacts: Vec<ContactBlocks>,
}

impl Discrete {
    /// The global DOF indices (0..3 translations, 3..6 rotations) this dimension keeps.
    pub fn dof_map(&self) -> &'static [usize] {
        dof_map(self.dim)
    }

    /// Mass (or inertia) of each kept DOF, kg or kg·m².
    pub fn dof_masses(&self) -> Vec<f64> {
        self.dof_map()
            .iter()
            .map(|&g| {
                if g < 3 {
                    self.mass
                } else {
                    self.inertia[g - 3]
                }
            })
            .collect()
    }

    /// The largest |r| over contacts, m.
    pub fn max_r(&self) -> f64 {
        self.contacts.iter().map(|c| c.r.norm()).fold(0.0, f64::max)
    }
}
