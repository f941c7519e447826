//! Options shared by the subcommands: which packing, its parameters, the material; and the
//! input error that exits with status 2.

use continuumnize::packings::{self, ResolveError};
use continuumnize::{Material, Packing, Params};
use std::fmt;
use std::path::Path;

/// Bad input: one line per problem on stderr, exit status 2.
#[derive(Debug)]
pub struct InputError(pub Vec<String>);

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0.join("\n"))
    }
}

impl std::error::Error for InputError {}

impl InputError {
    /// One problem.
    pub fn one(msg: impl Into<String>) -> Self {
        InputError(vec![msg.into()])
    }
}

/// Which packing, with which parameters and material.
#[derive(clap::Args, Debug, Clone)]
pub struct PackingArgs {
    /// A built-in packing (running-bond, stack-bond, ...) or a packing TOML file.
    #[arg(long, default_value = "running-bond")]
    pub packing: String,
    /// Set a geometric parameter, metres (repeatable).
    #[arg(long = "param", value_name = "NAME=VALUE")]
    pub params: Vec<String>,
    /// Block density, kg/m³.
    #[arg(long, default_value_t = Material::PAPER.rho, allow_negative_numbers = true)]
    pub rho: f64,
    /// Normal spring stiffness per unit area, N/m³.
    #[arg(long, default_value_t = Material::PAPER.k, allow_negative_numbers = true)]
    pub k: f64,
    /// Tangential spring stiffness per unit area, N/m³.
    #[arg(long, default_value_t = Material::PAPER.h, allow_negative_numbers = true)]
    pub h: f64,
}

/// A packing ready to evaluate.
pub struct Resolved {
    /// The packing.
    pub packing: Box<dyn Packing>,
    /// Its parameter values.
    pub params: Params,
    /// Its material.
    pub material: Material,
}

/// Finds a packing by built-in name or file path (relative to the working directory).
pub fn load_packing(spec: &str) -> Result<Box<dyn Packing>, InputError> {
    packings::resolve(spec, Path::new("")).map_err(|e| match e {
        ResolveError::Unknown { .. } => InputError::one(format!("--packing: {e}")),
        ResolveError::File(f) => InputError(f.to_string().lines().map(String::from).collect()),
        other => InputError::one(format!("--packing: {other}")),
    })
}

impl PackingArgs {
    /// Loads the packing and checks parameters and material.
    pub fn resolve(&self) -> Result<Resolved, InputError> {
        let packing = load_packing(&self.packing)?;
        let mut params = packing.default_params();
        let mut problems = Vec::new();
        for p in &self.params {
            let Some((name, value)) = p.split_once('=') else {
                problems.push(format!("--param `{p}`: expected NAME=VALUE"));
                continue;
            };
            match value.trim().parse::<f64>() {
                Ok(v) => {
                    if let Err(e) = params.set(name.trim(), v) {
                        problems.push(format!("--param {p}: {e}"));
                    }
                }
                Err(_) => problems.push(format!("--param {p}: `{value}` is not a number")),
            }
        }
        let material = Material {
            rho: self.rho,
            k: self.k,
            h: self.h,
        };
        for ((name, v), (_, lo, hi, unit)) in
            [("--rho", self.rho), ("--k", self.k), ("--h", self.h)]
                .into_iter()
                .zip(Material::RANGES)
        {
            if !(v.is_finite() && v > 0.0) {
                problems.push(format!("{name}: must be a positive number, got {v}"));
            } else if !(lo..=hi).contains(&v) {
                problems.push(format!(
                    "{name}: {} {unit} is out of range (must lie between {lo:e} and {hi:e} {unit})",
                    continuumnize::formats::output::number(v)
                ));
            }
        }
        if problems.is_empty()
            && let Err(e) = packing.checked_discrete(&params, &material)
        {
            problems.extend(
                e.to_string()
                    .lines()
                    .map(|l| format!("{}: {l}", self.packing)),
            );
        }
        if !problems.is_empty() {
            return Err(InputError(problems));
        }
        Ok(Resolved {
            packing,
            params,
            material,
        })
    }
}

/// Checks, before anything is computed, that files can be written into the output directory
/// `dir` (created if missing): `what` names the option in the message.
pub fn check_out_dir(what: &str, dir: &Path) -> Result<(), InputError> {
    if dir.exists() && !dir.is_dir() {
        return Err(InputError::one(format!(
            "{what} {}: exists and is not a directory",
            dir.display()
        )));
    }
    continuumnize::formats::output::check_writable(&dir.join("report.md"))
        .map_err(|e| InputError::one(format!("{what} {}: {e}", dir.display())))
}

/// One angle in degrees of a comma-separated list (clap splits the list), −360 … 360.
pub fn degrees(s: &str) -> Result<f64, String> {
    let v = s
        .trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("`{s}` is not an angle in degrees"))?;
    if v.abs() > 360.0 {
        return Err(format!(
            "{}° is out of range: give a direction between -360° and 360°",
            continuumnize::formats::output::number(v)
        ));
    }
    Ok(v)
}

/// One finite number of a comma-separated list.
pub fn number(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("`{s}` is not a number"))
}

/// One model name of a comma-separated list: isc, soc, oc, order:N.
pub fn model(s: &str) -> Result<continuumnize::Model, String> {
    s.parse::<continuumnize::Model>().map_err(|e| e.to_string())
}

/// Output format of `tensors` and `velocities`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Format {
    /// Human-readable text.
    #[default]
    Text,
    /// JSON.
    Json,
}

/// Output format of `dispersion`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TableFormat {
    /// CSV, one line per branch and wave number.
    #[default]
    Csv,
    /// JSON, with group-velocity vectors, energy shares and mode shapes.
    Json,
}
