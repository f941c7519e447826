//! Scenes: what to simulate, as TOML. The serde types below are the schema (every table denies
//! unknown fields); [`parse`] reports every unknown field at once (see [`continuumnize_runtime::toml_schema`]), then
//! any type error or missing field with its line; [`super::check`] then checks every value and
//! builds the run's [`super::check::Plan`].
//!
//! Units are SI: metres, seconds, kilograms, radians, newtons. Points are `[x, y]` in metres
//! from the domain's lower-left corner; on a 3D wall they lie on its face (the front leaf, see
//! [`crate::three::check`]).

use super::error::{Problem, SceneError};
use super::lattice::{Edge, EdgeKind};
use super::source::Component;
use super::three::lattice::Face;
use continuumnize_runtime::toml_schema::{self, line_col};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// A scene file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// A title for pictures and the summary.
    #[serde(default)]
    pub title: Option<String>,
    /// Which packing.
    pub packing: PackingSection,
    /// The material (default: the paper's section 3.1 values).
    #[serde(default)]
    pub material: Option<MaterialSection>,
    /// The rectangular domain.
    pub domain: DomainSection,
    /// Free or fixed edges.
    #[serde(default)]
    pub boundary: BoundarySection,
    /// Duration, time step, active region.
    pub time: TimeSection,
    /// Prescribed Eq. 10 pulses.
    #[serde(default)]
    pub source: Vec<SourceSection>,
    /// Distributed edge loads.
    #[serde(default)]
    pub load: Vec<LoadSection>,
    /// Rotational dampers.
    #[serde(default)]
    pub damping: Option<DampingSection>,
    /// A body force (3D packings).
    #[serde(default)]
    pub body: Option<BodySection>,
    /// What to record.
    #[serde(default)]
    pub output: OutputSection,
}

/// `[packing]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PackingSection {
    /// A built-in 2D packing of either kind (`running-bond`, `stack-bond`, `flemish-bond`,
    /// `hexagonal`, …) or a packing TOML file, relative to the scene.
    pub name: String,
    /// Geometric parameters to override, m.
    #[serde(default)]
    pub params: BTreeMap<String, f64>,
}

/// `[material]`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialSection {
    /// Density ρ, kg/m³.
    pub rho: f64,
    /// Normal stiffness k, N/m³.
    pub k: f64,
    /// Tangential stiffness h, N/m³.
    pub h: f64,
}

/// `[domain]`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DomainSection {
    /// Width W, m.
    pub width: f64,
    /// Height H, m.
    pub height: f64,
    /// A block centroid, m (default: the domain centre).
    #[serde(default)]
    pub anchor: Option<[f64; 2]>,
    /// Leaves through the thickness (3D packings with contacts along z only; default 1).
    #[serde(default)]
    pub leaves: Option<usize>,
}

/// `[boundary]`.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoundarySection {
    /// x = 0: `free` or `fixed`.
    #[serde(default)]
    pub left: EdgeKind,
    /// x = W.
    #[serde(default)]
    pub right: EdgeKind,
    /// y = 0 (`fixed`: a fixed base).
    #[serde(default)]
    pub bottom: EdgeKind,
    /// y = H.
    #[serde(default)]
    pub top: EdgeKind,
    /// The face at z < 0 (3D packings with contacts along z only; default free).
    #[serde(default)]
    pub back: Option<EdgeKind>,
    /// The face at z > 0 (3D packings with contacts along z only; default free).
    #[serde(default)]
    pub front: Option<EdgeKind>,
}

/// `[time]`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TimeSection {
    /// Simulated time, s.
    pub duration: f64,
    /// Time step Δt, s (must be below 2/ω_max).
    pub dt: f64,
    /// Update only blocks the fastest wave can have reached (default true).
    #[serde(default = "yes")]
    pub active_region: bool,
    /// Relative safety margin on the largest group velocity (default 0.25).
    #[serde(default)]
    pub margin: Option<f64>,
}

fn yes() -> bool {
    true
}

/// `[source.region]`: the blocks whose centroid lies in x0 ≤ x ≤ x1, y0 ≤ y ≤ y1.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RegionSection {
    /// [x0, x1], m.
    pub x: [f64; 2],
    /// [y0, y1], m.
    pub y: [f64; 2],
}

/// `[[source]]`: an Eq. 10 pulse prescribed on one DOF of a block or a set of blocks.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SourceSection {
    /// The block containing (or nearest to) this point, m.
    #[serde(default)]
    pub at: Option<[f64; 2]>,
    /// Or every block in this rectangle.
    #[serde(default)]
    pub region: Option<RegionSection>,
    /// `u1`, `u2` or `theta3`; on a 3D packing also `u3`, `theta1` or `theta2`.
    pub component: Component,
    /// A, m or rad (Eq. 10: f swings between ±A/2).
    pub amplitude: f64,
    /// ω, rad/s.
    pub omega: f64,
    /// After 4π/ω hold the DOF at 0 instead of releasing it (default false).
    #[serde(default)]
    pub hold: bool,
}

/// How a load acts.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LoadMode {
    /// The static state under the load is solved first; the load is removed at t = 0.
    #[default]
    Released,
    /// The load stays on during the run (from the static state if `static = true`).
    Held,
}

/// `[[load]]`: a force distributed equally over the blocks along an edge, or (3D walls) as a
/// uniform pressure over the blocks of the front or back face.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LoadSection {
    /// `top`, `bottom`, `left` or `right`: the outermost blocks on that side.
    #[serde(default)]
    pub edge: Option<Edge>,
    /// `front` or `back` (3D walls): the blocks showing on that face, each loaded by its share
    /// of the face's area.
    #[serde(default)]
    pub face: Option<Face>,
    /// Total force [Fx, Fy] (on a 3D packing also [Fx, Fy, Fz]), N, split equally over the
    /// edge's blocks (or by area over the face's). A list rather than an enum of arrays: the
    /// schema of unknown fields is read from these types, and an untagged enum would hide every
    /// table after it.
    pub force: Vec<f64>,
    /// `released` (default) or `held`.
    #[serde(default)]
    pub mode: LoadMode,
    /// For a held load: start from the static state under it (default true); else from rest.
    #[serde(default, rename = "static")]
    pub start_static: Option<bool>,
}

impl LoadSection {
    /// The force's three components, N: Fz = 0 for a force in the plane (a list of another
    /// length is reported by the check; its missing components read 0 here).
    pub fn force_xyz(&self) -> [f64; 3] {
        std::array::from_fn(|k| self.force.get(k).copied().unwrap_or(0.0))
    }
}

/// `[body]`: a body force on every block (3D packings), held during the run.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BodySection {
    /// Acceleration [ax, ay, az], m/s² (gravity: [0, -9.81, 0]).
    pub acceleration: [f64; 3],
    /// Start from the static state under it (default true); else from rest.
    #[serde(default, rename = "static")]
    pub start_static: Option<bool>,
}

/// One ζ or a list (a sweep: one run per value).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum Zeta {
    /// One damping ratio.
    One(f64),
    /// A sweep.
    Many(Vec<f64>),
}

impl Zeta {
    /// The values.
    pub fn values(&self) -> Vec<f64> {
        match self {
            Zeta::One(z) => vec![*z],
            Zeta::Many(v) => v.clone(),
        }
    }
}

/// `[damping]`: rotational dampers C̄33 = 2ζ I33 ω_spin on every block (Eqs. 11–12).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DampingSection {
    /// ζ ≥ 0, or a list of them.
    pub zeta: Zeta,
}

/// What a snapshot shows.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Field {
    /// |u|, m.
    #[default]
    Translation,
    /// |θ3|, rad.
    Rotation,
    /// u1, m.
    U1,
    /// u2, m.
    U2,
    /// u3 (out of the wall plane), m; 3D packings only.
    U3,
}

impl Field {
    /// Name as in scenes.
    pub fn name(self) -> &'static str {
        match self {
            Field::Translation => "translation",
            Field::Rotation => "rotation",
            Field::U1 => "u1",
            Field::U2 => "u2",
            Field::U3 => "u3",
        }
    }
}

/// `[[output.snapshot]]`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SnapshotSection {
    /// Time, s (rounded to the nearest step).
    pub time: f64,
    /// `translation` (default), `rotation`, `u1` or `u2`; on a 3D packing also `u3`.
    #[serde(default)]
    pub field: Field,
    /// Raster cells [nx, ny] (default: one cell per half block each way, at most 2000 a side).
    #[serde(default)]
    pub cells: Option<[usize; 2]>,
    /// Draw the predicted p and s fronts and measure the fronts (default true).
    #[serde(default = "yes")]
    pub fronts: bool,
}

/// `[[output.probe]]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ProbeSection {
    /// Name (letters, digits, `-`, `_`): the file is `probe-NAME.csv`.
    pub name: String,
    /// The block containing (or nearest to) this point, m.
    pub at: [f64; 2],
    /// Record every this many steps (default 1).
    #[serde(default)]
    pub every: Option<usize>,
}

/// Direction of a strip: `horizontal` (the row through the point) or `vertical` (one block
/// per row on the vertical line through it) — the shared strip format's direction.
pub use continuumnize_formats::strips::Direction;

/// `[[output.strip]]`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StripSection {
    /// Name: the files are `strip-NAME.json` and `strip-NAME.f64`.
    pub name: String,
    /// `horizontal` or `vertical`.
    pub direction: Direction,
    /// A point on the strip, m (default: the first source).
    #[serde(default)]
    pub through: Option<[f64; 2]>,
    /// Record every this many steps (default 1).
    #[serde(default)]
    pub every: Option<usize>,
    /// First time recorded, s (default 0).
    #[serde(default)]
    pub start: Option<f64>,
}

/// `[output]`.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Write `energy.csv` every this many steps (absent: no energy.csv).
    #[serde(default)]
    pub energy_every: Option<usize>,
    /// Field snapshots.
    #[serde(default)]
    pub snapshot: Vec<SnapshotSection>,
    /// Time series at points.
    #[serde(default)]
    pub probe: Vec<ProbeSection>,
    /// Strips for the double FFT.
    #[serde(default)]
    pub strip: Vec<StripSection>,
}

/// The table a byte offset is in, as a field path (`source[1]`, `domain`, or `` at the root).
fn table_at(text: &str, at: usize) -> String {
    // Through the end of `at`'s line: a missing field's span is its table's header.
    let at = at.min(text.len());
    let end = text[at..].find('\n').map_or(text.len(), |i| at + i);
    let before = &text[..end];
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut current = String::new();
    for line in before.lines() {
        let l = line.trim();
        if let Some(name) = l.strip_prefix("[[").and_then(|r| r.split("]]").next()) {
            let name = name.trim().to_string();
            let i = counts.entry(name.clone()).or_insert(0);
            current = format!("{name}[{i}]");
            *i += 1;
        } else if let Some(name) = l.strip_prefix('[').and_then(|r| r.split(']').next()) {
            current = name.trim().to_string();
        }
    }
    current
}

/// Parses scene text: every unknown field and array of the wrong length, or else the first
/// type error, each naming its field and its line.
pub fn parse(text: &str, file: &Path) -> Result<SceneFile, SceneError> {
    let fail = |problems: Vec<Problem>| SceneError {
        file: file.to_path_buf(),
        problems,
    };
    let root = toml::de::DeTable::parse(text).map_err(|e| {
        let (line, col) = e.span().map_or((0, 0), |s| line_col(text, s.start));
        fail(vec![Problem::new(
            "",
            format!("line {line}, column {col}: not valid TOML: {}", e.message()),
        )])
    })?;
    let schema = toml_schema::fields_of::<SceneFile>();
    // Each problem with its place, as serde's own errors have it.
    let placed = |at: usize, field: String, m: String| {
        let (line, col) = line_col(text, at);
        (
            at,
            Problem::new(field, format!("{m} (line {line}, column {col})")),
        )
    };
    let mut problems: Vec<(usize, Problem)> = toml_schema::unknown_keys(&schema, root.get_ref())
        .into_iter()
        .map(|u| {
            let m = format!("unknown field (expected one of: {})", u.expected.join(", "));
            placed(u.span.start, u.path, m)
        })
        .collect();
    // serde fills `at = [x, y]` from `[x, y, z]` and drops z without a word.
    problems.extend(
        toml_schema::wrong_lengths(&schema, root.get_ref())
            .into_iter()
            .map(|w| placed(w.span.start, w.path.clone(), w.message())),
    );
    if !problems.is_empty() {
        problems.sort_by_key(|p| p.0);
        return Err(fail(problems.into_iter().map(|p| p.1).collect()));
    }
    toml::from_str::<SceneFile>(text).map_err(|e| {
        let start = e.span().map_or(0, |s| s.start);
        let (line, col) = line_col(text, start);
        let msg = e.message().to_string();
        let table = table_at(text, start);
        // Name the field: serde's message names it for missing fields; else the key on that line.
        let named = msg
            .split('`')
            .nth(1)
            .filter(|_| msg.starts_with("missing field"))
            .map(str::to_string);
        // The span may point at the key or at its value: take the key of the line it is on.
        let line_start = text[..start.min(text.len())]
            .rfind('\n')
            .map_or(0, |i| i + 1);
        let key = named.or_else(|| {
            text[line_start..]
                .lines()
                .next()
                .and_then(|l| l.split_once('='))
                .map(|(k, _)| k.trim().to_string())
        });
        let field = match (table.as_str(), key.as_deref()) {
            (t, Some(k)) if !k.is_empty() && !k.starts_with('[') && !t.is_empty() => {
                format!("{t}.{k}")
            }
            (_, Some(k)) if !k.is_empty() && !k.starts_with('[') => k.to_string(),
            (t, _) if !t.is_empty() => t.to_string(),
            _ => "(scene)".to_string(),
        };
        fail(vec![Problem::new(
            field,
            format!("{msg} (line {line}, column {col})"),
        )])
    })
}
