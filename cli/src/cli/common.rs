//! Options shared by the subcommands: which packing, its parameters, the material; and the
//! input error that exits with status 2.

use continuumnize::any_dispersion::AnyDispersion;
use continuumnize::bond::Cell;
use continuumnize::packings::{self, ResolveError};
use continuumnize::{AnyPacking, CellPacking, Material, Packing, Params};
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

/// A several-block packing ready to evaluate, with its numeric cell.
pub struct CellResolved {
    /// The packing.
    pub packing: CellPacking,
    /// Its parameter values.
    pub params: Params,
    /// Its material.
    pub material: Material,
    /// The numeric cell at these values.
    pub cell: Cell,
}

/// A resolved packing of either kind.
pub enum Target {
    /// One block per cell: the one-block engine.
    One(Resolved),
    /// Several blocks per cell: the general Bloch engine.
    Cell(Box<CellResolved>),
}

impl Target {
    /// The packing's name.
    pub fn name(&self) -> &str {
        match self {
            Target::One(r) => &r.packing.description().name,
            Target::Cell(c) => &c.packing.description().name,
        }
    }

    /// Its parameter values.
    pub fn params(&self) -> &Params {
        match self {
            Target::One(r) => &r.params,
            Target::Cell(c) => &c.params,
        }
    }

    /// Its material.
    pub fn material(&self) -> &Material {
        match self {
            Target::One(r) => &r.material,
            Target::Cell(c) => &c.material,
        }
    }

    /// Its dispersion solver.
    pub fn solver(&self) -> Result<AnyDispersion<'_>, InputError> {
        let e = |e: &dyn std::fmt::Display| InputError::one(e.to_string());
        Ok(match self {
            Target::One(r) => AnyDispersion::Block(
                continuumnize::Dispersion::new(r.packing.as_ref(), &r.params, &r.material)
                    .map_err(|x| e(&x))?,
            ),
            Target::Cell(c) => AnyDispersion::Cell(Box::new(
                continuumnize::bond::BondDispersion::new(c.cell.clone()).map_err(|x| e(&x))?,
            )),
        })
    }
}

/// Refuses a list option that names one item twice (`--model isc,isc` computed and wrote
/// every row twice): the first repeated item, as the option shows it.
pub fn each_once<T: PartialEq + std::fmt::Display>(
    flag: &str,
    items: &[T],
) -> Result<(), InputError> {
    match items
        .iter()
        .enumerate()
        .find(|(i, x)| items[..*i].contains(x))
    {
        Some((_, x)) => Err(InputError::one(format!("{flag}: `{x}` is given twice"))),
        None => Ok(()),
    }
}

/// Finds a packing of either kind by built-in name or file path (relative to the working
/// directory).
pub fn load_any(spec: &str) -> Result<AnyPacking, InputError> {
    packings::resolve_any(spec, Path::new("")).map_err(resolve_error)
}

fn resolve_error(e: ResolveError) -> InputError {
    match e {
        ResolveError::File(f) => InputError(f.to_string().lines().map(String::from).collect()),
        other => InputError::one(format!("--packing: {other}")),
    }
}

impl PackingArgs {
    /// Loads a packing of either kind and checks parameters and material.
    pub fn resolve_any(&self) -> Result<Target, InputError> {
        self.resolve_any_of(load_any(&self.packing)?)
    }

    fn resolve_any_of(&self, packing: AnyPacking) -> Result<Target, InputError> {
        let mut params = packing.default_params();
        let mut problems = Vec::new();
        let mut given: Vec<(&str, &str)> = Vec::new();
        for p in &self.params {
            let Some((name, value)) = p.split_once('=') else {
                problems.push(format!("--param `{p}`: expected NAME=VALUE"));
                continue;
            };
            // Which of two values was meant is the user's to say, not the order's.
            if let Some((_, first)) = given.iter().find(|(n, _)| *n == name.trim()) {
                problems.push(format!(
                    "--param {p}: `{}` is given twice (first as {})",
                    name.trim(),
                    first.trim()
                ));
                continue;
            }
            given.push((name.trim(), value));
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
        let geometry = |e: continuumnize::PackingError| {
            e.to_string()
                .lines()
                .map(|l| format!("{}: {l}", self.packing))
                .collect::<Vec<_>>()
        };
        let target = match packing {
            AnyPacking::Block(packing) => {
                if problems.is_empty()
                    && let Err(e) = packing.checked_discrete(&params, &material)
                {
                    problems.extend(geometry(e));
                }
                Target::One(Resolved {
                    packing,
                    params,
                    material,
                })
            }
            AnyPacking::Cell(packing) => {
                let cell = if problems.is_empty() {
                    match packing.cell(&params, &material) {
                        Ok(c) => Some(c),
                        Err(e) => {
                            problems.extend(geometry(e));
                            None
                        }
                    }
                } else {
                    None
                };
                match cell {
                    Some(cell) => Target::Cell(Box::new(CellResolved {
                        packing,
                        params,
                        material,
                        cell,
                    })),
                    None => return Err(InputError(problems)),
                }
            }
        };
        if !problems.is_empty() {
            return Err(InputError(problems));
        }
        Ok(target)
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
