//! The strip file format: a thin line of blocks (a row, or one block per row up a column)
//! recorded over time, for the double FFT of `continuumnize-analysis`. The simulator writes it, and
//! so can any other RBSM code whose results are to be checked against the continuum models.
//!
//! A strip `NAME` is two files side by side:
//!
//! * `strip-NAME.json`, the header ([`StripHeader`]), UTF-8 JSON:
//!
//!   | key | meaning |
//!   |---|---|
//!   | `format` | `"continuumnize-strip"` |
//!   | `version` | `1` |
//!   | `name` | the strip's name (letters, digits, `-`, `_`) |
//!   | `packing` | a built-in packing (`running-bond`, …) or a packing TOML file (relative to the header) |
//!   | `params` | geometric parameters overriding the packing's defaults, m (object; may be empty) |
//!   | `material` | `{"rho": kg/m³, "k": N/m³, "h": N/m³}` |
//!   | `direction` | `"horizontal"` (a row: ξ along x, ξa = ξ·a1) or `"vertical"` (ξ along y, ξa = ξ·a2) |
//!   | `n_blocks` | number of blocks along the strip |
//!   | `positions` | each block's coordinate along the strip (x or y), m, increasing, uniformly spaced to 0.1 % |
//!   | `centroids` | optional: each block's centroid `[x, y]`, m (a vertical strip in running bond zig-zags by a1) |
//!   | `kinds` | optional: each block's kind, the name of its block in a cell of several blocks (masses differ) |
//!   | `a` | optional: the length that normalises ξ, m (default: `a1`/`a2` from the packing, else half the spacing) |
//!   | `n_times` | number of samples in time |
//!   | `dt` | time between samples, s |
//!   | `t0` | time of the first sample, s |
//!   | `components` | what is recorded per block, any of `u1 u2 u3 theta1 theta2 theta3`, e.g. `["u1", "u2", "theta3"]` |
//!   | `units` | one per component: `"m"` for u, `"rad"` for theta |
//!   | `byte_order` | `"little-endian"` |
//!   | `layout` | `"time, block, component"` |
//!   | `data` | optional: the data file's name, next to the header (default `strip-NAME.f64`) |
//!   | `source` | optional, free-form: what excited the wave (e.g. component, ω, amplitude) |
//!   | `notes` | optional, free-form |
//!
//!   Any other key is an error (a misspelt key is reported, never silently ignored).
//!
//! * `strip-NAME.f64`: `n_times × n_blocks × n_components` IEEE-754 binary64 values,
//!   little-endian, no header, time-major: value(time `i`, block `j`, component `c`) at index
//!   `(i · n_blocks + j) · n_components + c`. In NumPy:
//!   `np.fromfile("strip-NAME.f64", "<f8").reshape(n_times, n_blocks, n_components)`.
//!
//! [`read`] checks everything and names the file and the field in each error: a missing file,
//! a data size that does not match the header, NaN or infinite values, non-uniform or
//! non-increasing positions, fewer than [`MIN_BLOCKS`] blocks or [`MIN_TIMES`] samples. [`write()`]
//! applies the same checks, then writes the data and then the header, each atomically.

use crate::output::{OutputError, write_atomic, write_atomic_with};
use continuumnize_runtime::packing::Material;
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The format name in every strip header.
pub const FORMAT: &str = "continuumnize-strip";
/// The format version this code reads and writes.
pub const VERSION: u32 = 1;
/// The only byte order: little-endian f64.
pub const BYTE_ORDER: &str = "little-endian";
/// The only layout: time-major, then block, then component.
pub const LAYOUT: &str = "time, block, component";
/// The fewest blocks a strip may have.
pub const MIN_BLOCKS: usize = 8;
/// The fewest samples in time a strip may have.
pub const MIN_TIMES: usize = 8;
/// Largest relative departure of any gap between neighbouring positions from the mean gap (0.1 %).
pub const SPACING_TOLERANCE: f64 = 1e-3;
/// The component names a strip may record, with their units.
pub const COMPONENTS: [(&str, &str); 6] = [
    ("u1", "m"),
    ("u2", "m"),
    ("u3", "m"),
    ("theta1", "rad"),
    ("theta2", "rad"),
    ("theta3", "rad"),
];

/// Which way a strip runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// A row of blocks: positions are x, ξ is along x (θ = 0), ξa uses a1.
    Horizontal,
    /// One block per row up a column: positions are y, ξ is along y (θ = 90°), ξa uses a2.
    Vertical,
}

impl Direction {
    /// Lower-case name as in headers and CSV.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Horizontal => "horizontal",
            Direction::Vertical => "vertical",
        }
    }

    /// The direction of ξ, radians from x (0 or π/2).
    pub fn theta(self) -> f64 {
        match self {
            Direction::Horizontal => 0.0,
            Direction::Vertical => std::f64::consts::FRAC_PI_2,
        }
    }

    /// The packing parameter that normalises ξ along this direction (`a1` or `a2`).
    pub fn length_param(self) -> &'static str {
        match self {
            Direction::Horizontal => "a1",
            Direction::Vertical => "a2",
        }
    }
}

impl std::fmt::Display for Direction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The header of a strip: the JSON file (see the module documentation for every key).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StripHeader {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u32,
    /// The strip's name (letters, digits, `-`, `_`).
    pub name: String,
    /// A built-in packing name or a packing TOML file (relative to the header).
    pub packing: String,
    /// Geometric parameters overriding the packing's defaults, m.
    #[serde(default)]
    pub params: BTreeMap<String, f64>,
    /// Density ρ (kg/m³) and spring stiffnesses k, h (N/m³).
    pub material: Material,
    /// `horizontal` or `vertical`.
    pub direction: Direction,
    /// Number of blocks along the strip.
    pub n_blocks: usize,
    /// Each block's coordinate along the strip, m (increasing, uniform spacing).
    pub positions: Vec<f64>,
    /// Each block's centroid [x, y], m (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centroids: Option<Vec<[f64; 2]>>,
    /// Optional: the kind (the cell's block name) of every block, for packings of several blocks
    /// per cell; the analysis weights each block by its own mass and inertia.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinds: Option<Vec<String>>,
    /// The length that normalises ξ (ξa), m (optional; default a1/a2, else half the spacing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a: Option<f64>,
    /// Number of samples in time.
    pub n_times: usize,
    /// Time between samples, s.
    pub dt: f64,
    /// Time of the first sample, s.
    pub t0: f64,
    /// Recorded components, e.g. `["u1", "u2", "theta3"]`.
    pub components: Vec<String>,
    /// Units, one per component (`m` or `rad`).
    pub units: Vec<String>,
    /// Always [`BYTE_ORDER`].
    pub byte_order: String,
    /// Always [`LAYOUT`].
    pub layout: String,
    /// The data file's name next to the header (optional; default `strip-NAME.f64`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub data: Option<String>,
    /// What excited the wave, free-form (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<serde_json::Value>,
    /// Anything else, free-form (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub notes: Option<serde_json::Value>,
}

impl StripHeader {
    /// A header with the fixed keys filled in and `positions` = `x0 + i·spacing` (m).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: &str,
        packing: &str,
        params: BTreeMap<String, f64>,
        material: Material,
        direction: Direction,
        positions: Vec<f64>,
        n_times: usize,
        dt: f64,
        t0: f64,
        components: &[&str],
    ) -> Self {
        let units = components
            .iter()
            .map(|c| unit_of(c).unwrap_or("?").to_string())
            .collect();
        StripHeader {
            format: FORMAT.into(),
            version: VERSION,
            name: name.into(),
            packing: packing.into(),
            params,
            material,
            direction,
            n_blocks: positions.len(),
            positions,
            centroids: None,
            kinds: None,
            a: None,
            n_times,
            dt,
            t0,
            components: components.iter().map(|c| c.to_string()).collect(),
            units,
            byte_order: BYTE_ORDER.into(),
            layout: LAYOUT.into(),
            data: Some(data_file_name(name)),
            source: None,
            notes: None,
        }
    }

    /// Mean spacing of the blocks along the strip, m.
    pub fn spacing(&self) -> f64 {
        let n = self.positions.len();
        if n < 2 {
            return f64::NAN;
        }
        (self.positions[n - 1] - self.positions[0]) / (n - 1) as f64
    }

    /// Strip length L = n_blocks · spacing (the spatial DFT period), m.
    pub fn length(&self) -> f64 {
        self.n_blocks as f64 * self.spacing()
    }

    /// Record length T = n_times · dt (the temporal DFT period), s.
    pub fn duration(&self) -> f64 {
        self.n_times as f64 * self.dt
    }

    /// Index of a component by name.
    pub fn component(&self, name: &str) -> Option<usize> {
        self.components.iter().position(|c| c == name)
    }

    /// Number of f64 values the data file must hold.
    pub fn values(&self) -> usize {
        self.n_times * self.n_blocks * self.components.len()
    }
}

/// The unit a component must be given in (`m` or `rad`), or `None` for an unknown component.
pub fn unit_of(component: &str) -> Option<&'static str> {
    COMPONENTS
        .iter()
        .find(|(c, _)| *c == component)
        .map(|(_, u)| *u)
}

/// The data file's name for a strip name: `strip-NAME.f64`.
pub fn data_file_name(name: &str) -> String {
    format!("strip-{name}.f64")
}

/// The header file's name for a strip name: `strip-NAME.json`.
pub fn header_file_name(name: &str) -> String {
    format!("strip-{name}.json")
}

/// A strip: its header and its values (time-major, then block, then component).
#[derive(Clone, Debug, PartialEq)]
pub struct Strip {
    /// The header.
    pub header: StripHeader,
    /// `n_times · n_blocks · n_components` values, see the module documentation.
    pub data: Vec<f64>,
}

impl Strip {
    /// Value of component `c` of block `j` at sample `i` (m or rad).
    pub fn value(&self, i: usize, j: usize, c: usize) -> f64 {
        let h = &self.header;
        self.data[(i * h.n_blocks + j) * h.components.len() + c]
    }
}

/// Why a strip cannot be read or written; every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum StripError {
    /// A file cannot be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The header is not valid JSON or does not match the schema.
    #[error("{}: not a valid strip header: {message}", path.display())]
    Json {
        /// The header file.
        path: PathBuf,
        /// serde's message (names the key, line and column).
        message: String,
    },
    /// A header field has a bad value.
    #[error("{}: field `{field}`: {message}", path.display())]
    Field {
        /// The header file.
        path: PathBuf,
        /// The field, e.g. `positions` or `units[2]`.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// Fewer blocks or samples than the format allows.
    #[error("{}: field `{field}`: {got} is too few (at least {min} are needed)", path.display())]
    TooFew {
        /// The header file.
        path: PathBuf,
        /// `n_blocks` or `n_times`.
        field: &'static str,
        /// The number given.
        got: usize,
        /// The minimum.
        min: usize,
    },
    /// The data file's size does not match the header.
    #[error(
        "{}: {got} bytes, but the header {} asks for n_times × n_blocks × n_components × 8 = {n_times} × {n_blocks} × {n_components} × 8 = {want} bytes",
        path.display(), header.display()
    )]
    Size {
        /// The data file.
        path: PathBuf,
        /// The header file.
        header: PathBuf,
        /// Its size, bytes.
        got: u64,
        /// The expected size, bytes.
        want: u64,
        /// From the header.
        n_times: usize,
        /// From the header.
        n_blocks: usize,
        /// From the header.
        n_components: usize,
    },
    /// A value in the data is NaN, infinite or beyond [`MAX_VALUE`] in magnitude.
    #[error(
        "{}: value {} at time index {time}, block {block}, component `{component}` is not a finite number of at most {MAX_VALUE:e} in magnitude",
        path.display(),
        crate::output::number(*value)
    )]
    NonFinite {
        /// The data file.
        path: PathBuf,
        /// Sample index.
        time: usize,
        /// Block index.
        block: usize,
        /// Component name.
        component: String,
        /// The value.
        value: f64,
    },
    /// Writing failed.
    #[error(transparent)]
    Write(#[from] OutputError),
}

fn field(path: &Path, field: impl Into<String>, message: impl Into<String>) -> StripError {
    StripError::Field {
        path: path.to_path_buf(),
        field: field.into(),
        message: message.into(),
    }
}

/// Checks every header field (`path` names the header file in errors).
pub fn check_header(h: &StripHeader, path: &Path) -> Result<(), StripError> {
    if h.format != FORMAT {
        return Err(field(
            path,
            "format",
            format!("`{}` is not `{FORMAT}`", h.format),
        ));
    }
    if h.version != VERSION {
        return Err(field(
            path,
            "version",
            format!(
                "version {} is not supported (this code reads {VERSION})",
                h.version
            ),
        ));
    }
    if h.name.is_empty()
        || !h
            .name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    {
        return Err(field(
            path,
            "name",
            format!(
                "`{}` is not a valid name (letters, digits, `-`, `_`)",
                h.name
            ),
        ));
    }
    if h.packing.trim().is_empty() {
        return Err(field(path, "packing", "is empty"));
    }
    for (k, v) in &h.params {
        if !v.is_finite() {
            return Err(field(
                path,
                format!("params.{k}"),
                format!("{v} is not finite"),
            ));
        }
    }
    for (name, v) in [
        ("rho", h.material.rho),
        ("k", h.material.k),
        ("h", h.material.h),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(field(
                path,
                format!("material.{name}"),
                format!("must be a positive number, got {v}"),
            ));
        }
    }
    if h.byte_order != BYTE_ORDER {
        return Err(field(
            path,
            "byte_order",
            format!("`{}` is not supported (only `{BYTE_ORDER}`)", h.byte_order),
        ));
    }
    if h.layout != LAYOUT {
        return Err(field(
            path,
            "layout",
            format!("`{}` is not supported (only `{LAYOUT}`)", h.layout),
        ));
    }
    if h.n_blocks < MIN_BLOCKS {
        return Err(StripError::TooFew {
            path: path.to_path_buf(),
            field: "n_blocks",
            got: h.n_blocks,
            min: MIN_BLOCKS,
        });
    }
    if h.n_times < MIN_TIMES {
        return Err(StripError::TooFew {
            path: path.to_path_buf(),
            field: "n_times",
            got: h.n_times,
            min: MIN_TIMES,
        });
    }
    if !(h.dt.is_finite() && h.dt > 0.0) {
        return Err(field(
            path,
            "dt",
            format!("must be a positive number of seconds, got {}", h.dt),
        ));
    }
    if !h.t0.is_finite() {
        return Err(field(path, "t0", format!("must be finite, got {}", h.t0)));
    }
    if h.positions.len() != h.n_blocks {
        return Err(field(
            path,
            "positions",
            format!(
                "{} positions for n_blocks = {}",
                h.positions.len(),
                h.n_blocks
            ),
        ));
    }
    if let Some(i) = h.positions.iter().position(|p| !p.is_finite()) {
        return Err(field(
            path,
            format!("positions[{i}]"),
            format!("{} is not finite", h.positions[i]),
        ));
    }
    let mean = h.spacing();
    if mean.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return Err(field(
            path,
            "positions",
            "must increase along the strip (last position ≤ first)",
        ));
    }
    for (i, w) in h.positions.windows(2).enumerate() {
        let gap = w[1] - w[0];
        if (gap - mean).abs() > SPACING_TOLERANCE * mean {
            return Err(field(
                path,
                "positions",
                format!(
                    "the spacing is not uniform: positions[{}] − positions[{i}] = {gap} m, mean spacing {mean} m \
                     (tolerance {} %); the FFT needs equally spaced blocks",
                    i + 1,
                    SPACING_TOLERANCE * 100.0
                ),
            ));
        }
    }
    if let Some(c) = &h.centroids {
        if c.len() != h.n_blocks {
            return Err(field(
                path,
                "centroids",
                format!("{} centroids for n_blocks = {}", c.len(), h.n_blocks),
            ));
        }
        if let Some(i) = c
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(field(path, format!("centroids[{i}]"), "is not finite"));
        }
    }
    if let Some(k) = &h.kinds
        && k.len() != h.n_blocks
    {
        return Err(field(
            path,
            "kinds",
            format!("{} kinds for n_blocks = {}", k.len(), h.n_blocks),
        ));
    }
    if let Some(a) = h.a
        && !(a.is_finite() && a > 0.0)
    {
        return Err(field(
            path,
            "a",
            format!("must be a positive length in m, got {a}"),
        ));
    }
    if h.components.is_empty() {
        return Err(field(path, "components", "is empty"));
    }
    for (i, c) in h.components.iter().enumerate() {
        if unit_of(c).is_none() {
            return Err(field(
                path,
                format!("components[{i}]"),
                format!(
                    "`{c}` is not a component (use {})",
                    COMPONENTS.map(|(c, _)| c).join(", ")
                ),
            ));
        }
        if h.components[..i].contains(c) {
            return Err(field(
                path,
                format!("components[{i}]"),
                format!("`{c}` appears twice"),
            ));
        }
    }
    if h.units.len() != h.components.len() {
        return Err(field(
            path,
            "units",
            format!(
                "{} units for {} components",
                h.units.len(),
                h.components.len()
            ),
        ));
    }
    for (i, (c, u)) in h.components.iter().zip(&h.units).enumerate() {
        let want = unit_of(c).expect("checked above");
        if u != want {
            return Err(field(
                path,
                format!("units[{i}]"),
                format!("`{u}`: {c} must be given in {want}"),
            ));
        }
    }
    if let Some(d) = &h.data
        && (d.is_empty() || d.contains('/') || d.contains('\\'))
    {
        return Err(field(
            path,
            "data",
            format!("`{d}` must be a file name next to the header"),
        ));
    }
    Ok(())
}

/// Largest |value| a strip may hold: the double FFT squares sums of up to 10⁹ of them.
pub const MAX_VALUE: f64 = 1e100;

fn check_values(h: &StripHeader, data: &[f64], path: &Path) -> Result<(), StripError> {
    // 1e308 passed as finite and made the whole power spectrum NaN.
    if let Some(k) = data
        .iter()
        .position(|v| !v.is_finite() || v.abs() > MAX_VALUE)
    {
        let nc = h.components.len();
        return Err(StripError::NonFinite {
            path: path.to_path_buf(),
            time: k / (nc * h.n_blocks),
            block: (k / nc) % h.n_blocks,
            component: h.components[k % nc].clone(),
            value: data[k],
        });
    }
    Ok(())
}

/// The data file of a header at `header_path`: its `data` key, or the same name with `.f64`.
pub fn data_path(h: &StripHeader, header_path: &Path) -> PathBuf {
    match &h.data {
        Some(d) => header_path.parent().unwrap_or(Path::new("")).join(d),
        None => header_path.with_extension("f64"),
    }
}

/// Reads and checks a strip from its header file `strip-NAME.json` (the data is found next to it).
pub fn read(json_path: &Path) -> Result<Strip, StripError> {
    let text = std::fs::read_to_string(json_path).map_err(|e| StripError::Io {
        path: json_path.to_path_buf(),
        source: e,
    })?;
    // The format first, so that a file that is not a strip header says so.
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| StripError::Json {
        path: json_path.to_path_buf(),
        message: e.to_string(),
    })?;
    match value.get("format").and_then(|f| f.as_str()) {
        Some(FORMAT) => {}
        Some(other) => {
            return Err(field(
                json_path,
                "format",
                format!("`{other}` is not `{FORMAT}`"),
            ));
        }
        None => {
            return Err(field(
                json_path,
                "format",
                format!("missing: a strip header starts with \"format\": \"{FORMAT}\""),
            ));
        }
    }
    if let Some(v) = value.get("version").and_then(|v| v.as_u64())
        && v != VERSION as u64
    {
        return Err(field(
            json_path,
            "version",
            format!("version {v} is not supported (this code reads {VERSION})"),
        ));
    }
    let header: StripHeader = serde_json::from_str(&text).map_err(|e| StripError::Json {
        path: json_path.to_path_buf(),
        message: e.to_string(),
    })?;
    check_header(&header, json_path)?;
    let path = data_path(&header, json_path);
    let io = |e| StripError::Io {
        path: path.clone(),
        source: e,
    };
    let mut file = std::fs::File::open(&path).map_err(io)?;
    let got = file.metadata().map_err(io)?.len();
    let want = header.values() as u64 * 8;
    if got != want {
        return Err(StripError::Size {
            path,
            header: json_path.to_path_buf(),
            got,
            want,
            n_times: header.n_times,
            n_blocks: header.n_blocks,
            n_components: header.components.len(),
        });
    }
    let mut bytes = Vec::with_capacity(want as usize);
    file.read_to_end(&mut bytes).map_err(io)?;
    let data: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect();
    check_values(&header, &data, &path)?;
    Ok(Strip { header, data })
}

/// Writes `strip-NAME.f64` then `strip-NAME.json` into `dir`, each atomically, after the checks
/// of [`read`]; the header's `name` and `data` are set from `name`. Returns the header's path.
pub fn write(dir: &Path, name: &str, strip: &Strip) -> Result<PathBuf, StripError> {
    let mut header = strip.header.clone();
    header.name = name.to_string();
    header.data = Some(data_file_name(name));
    let json_path = dir.join(header_file_name(name));
    check_header(&header, &json_path)?;
    let data_path = dir.join(data_file_name(name));
    if strip.data.len() != header.values() {
        return Err(StripError::Size {
            path: data_path,
            header: json_path,
            got: strip.data.len() as u64 * 8,
            want: header.values() as u64 * 8,
            n_times: header.n_times,
            n_blocks: header.n_blocks,
            n_components: header.components.len(),
        });
    }
    check_values(&header, &strip.data, &data_path)?;
    write_atomic_with(&data_path, |w| {
        let mut buf = Vec::with_capacity(8 * 4096);
        for chunk in strip.data.chunks(4096) {
            buf.clear();
            for v in chunk {
                buf.extend_from_slice(&v.to_le_bytes());
            }
            w.write_all(&buf)?;
        }
        Ok(())
    })?;
    let json = serde_json::to_string_pretty(&header).expect("a strip header serialises");
    write_atomic(&json_path, json.as_bytes())?;
    Ok(json_path)
}

/// The strip headers `strip-*.json` in `dir`, sorted by name.
pub fn list(dir: &Path) -> Result<Vec<PathBuf>, StripError> {
    let entries = std::fs::read_dir(dir).map_err(|e| StripError::Io {
        path: dir.to_path_buf(),
        source: e,
    })?;
    let mut out: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("strip-") && n.ends_with(".json"))
        })
        .collect();
    out.sort();
    Ok(out)
}
