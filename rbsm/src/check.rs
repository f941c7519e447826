//! The scene checker, in three steps: every value of a parsed scene is checked here (all
//! problems are collected, each naming its field), then [`build`] makes the model
//! (packing, lattice, limits) and [`place`] puts the sources, loads and outputs on
//! blocks. The result, a [`Plan`], is everything a run needs; nothing is written before a plan
//! exists.

use super::build::{self, Model};
use super::error::{Problem, SceneError};
use super::lattice::{Boundary, EdgeKind, Lattice};
use super::limits::Limits;
use super::packing::ScenePacking;
use super::place::{self, Placed};
use super::scene::{Direction, Field, LoadMode, SceneFile};
use super::source::{Component, Prescribed};
use super::three::check::Plan3;
use super::three::lattice::Face;
/// A number as every output file writes it (an exponent outside 1e-5 … 1e16: a scene's 1e300
/// is quoted as `1e300`, not as 301 digits).
pub(crate) use continuumnize_formats::output::number as num;
use continuumnize_runtime::AnyPacking;
use continuumnize_runtime::packing::{Dim, Material, Params};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

pub use super::place::{MAX_STRIP_BYTES, edge_blocks};

/// Finds a packing of either kind by the scene's `packing.name` (built-in name or file,
/// relative to `dir`).
pub type Resolver<'a> = &'a dyn Fn(&str, &Path) -> Result<AnyPacking, String>;

/// The largest number of steps a scene may ask for.
pub const MAX_STEPS: f64 = 2e9;

/// A load placed on blocks.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedLoad {
    /// The edge's outermost blocks.
    pub blocks: Vec<usize>,
    /// Force on each, N (the total split equally).
    pub per_block: [f64; 2],
    /// Released at t = 0 (static state first) or held.
    pub mode: LoadMode,
    /// Start from the static state (always for released loads).
    pub start_static: bool,
}

/// A snapshot placed in time.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedSnapshot {
    /// Step index.
    pub step: usize,
    /// Its time, s.
    pub time: f64,
    /// What is shown.
    pub field: Field,
    /// Raster cells.
    pub cells: [usize; 2],
    /// Fronts drawn and measured.
    pub fronts: bool,
}

/// A probe placed on a block.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedProbe {
    /// Name.
    pub name: String,
    /// The block.
    pub block: usize,
    /// Cadence, steps.
    pub every: usize,
}

/// A strip placed on blocks.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedStrip {
    /// Name.
    pub name: String,
    /// Direction.
    pub direction: Direction,
    /// Its blocks, ordered along the strip.
    pub blocks: Vec<usize>,
    /// Cadence, steps.
    pub every: usize,
    /// First step recorded.
    pub start_step: usize,
    /// The one kind of block it records, when the blocks of several kinds along its line are
    /// not evenly spaced ([`super::lattice::Lattice::strip_line`]); `None`: every block.
    pub kind: Option<u16>,
    /// For a cell: the kind (the cell's block name) of every block of the strip.
    pub kinds: Option<Vec<String>>,
    /// For a cell: what the strip samples, in words (every block of its line, or one kind).
    pub sampling: Option<String>,
}

/// A checked scene, ready to run.
pub struct Plan {
    /// The scene file.
    pub file: PathBuf,
    /// The parsed scene.
    pub scene: SceneFile,
    /// The packing with its evaluated model (discrete blocks or cell).
    pub packing: ScenePacking,
    /// Its parameters.
    pub params: Params,
    /// The material.
    pub material: Material,
    /// The lattice.
    pub lattice: Lattice,
    /// ω_max, stability limit, fastest group velocity.
    pub limits: Limits,
    /// Spin frequency (Eq. 8), rad/s (several blocks: the lowest optical frequency).
    pub omega_spin: f64,
    /// Time step, s.
    pub dt: f64,
    /// Number of steps.
    pub steps: usize,
    /// Active region on.
    pub active_region: bool,
    /// Safety margin of the active region.
    pub margin: f64,
    /// Prescribed pulses.
    pub sources: Vec<Prescribed>,
    /// Loads.
    pub loads: Vec<PlannedLoad>,
    /// The damping ratios to run (one run each; `[0.0]` without dampers). A run takes its ζ
    /// from [`super::run::RunOptions::zeta`], not from here.
    pub zetas: Vec<f64>,
    /// Whether this is a damping study: the scene has a `[damping]` table or ζ values were
    /// given (`--zeta`), even a single one or 0. Without it `zetas` is `[0.0]` and there is
    /// nothing to compare.
    pub damped: bool,
    /// Energy cadence, steps.
    pub energy_every: Option<usize>,
    /// Snapshots.
    pub snapshots: Vec<PlannedSnapshot>,
    /// Probes.
    pub probes: Vec<PlannedProbe>,
    /// Strips.
    pub strips: Vec<PlannedStrip>,
}

fn finite_pos(p: &mut Vec<Problem>, field: &str, v: f64, unit: &str) {
    if !(v.is_finite() && v > 0.0) {
        p.push(Problem::new(
            field,
            format!("must be a positive number ({unit}), got {}", num(v)),
        ));
    }
}

/// Most cells of a snapshot's raster.
pub const MAX_RASTER: usize = 2048 * 2048;

/// Longest probe or strip name (ASCII characters).
pub const MAX_NAME: usize = 64;

fn valid_name(p: &mut Vec<Problem>, field: &str, name: &str, seen: &mut Vec<String>) {
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    {
        p.push(Problem::new(
            field,
            format!("`{name}` is not a valid name (letters, digits, `-`, `_`)"),
        ));
    } else if name.len() > MAX_NAME {
        // A file name of its own (`probe-NAME.csv`, `strip-NAME.json`) must fit the file
        // system's 255 bytes; refused here, not after the run.
        p.push(Problem::new(
            field,
            format!(
                "a name of {} characters is too long (at most {MAX_NAME})",
                name.len()
            ),
        ));
    } else if seen.iter().any(|s| s == name) {
        p.push(Problem::new(field, format!("`{name}` is used twice")));
    } else {
        seen.push(name.to_string());
    }
}

/// The domain a scene's points must lie in.
pub struct Bounds {
    width: f64,
    height: f64,
    /// `W m × H m`, for messages.
    pub text: String,
}

impl Bounds {
    fn new(width: f64, height: f64) -> Self {
        Bounds {
            width,
            height,
            text: format!("{} m × {} m", num(width), num(height)),
        }
    }

    /// Whether `q` (m) is a finite point inside the domain (edges included).
    pub fn contains(&self, q: [f64; 2]) -> bool {
        q.iter().all(|v| v.is_finite())
            && q[0] >= 0.0
            && q[0] <= self.width
            && q[1] >= 0.0
            && q[1] <= self.height
    }
}

/// The values of a scene that need nothing else, checked.
pub struct Values {
    /// The material.
    pub material: Material,
    /// The domain.
    pub bounds: Bounds,
    /// Safety margin of the active region.
    pub margin: f64,
    /// The damping ratios to run.
    pub zetas: Vec<f64>,
}

/// Checks every value that needs nothing else, in the order of the file, pushing each problem
/// onto `p`.
pub(crate) fn check_values(
    scene: &SceneFile,
    zetas: Option<&[f64]>,
    p: &mut Vec<Problem>,
) -> Values {
    let material = check_material(scene, p);
    let bounds = check_domain(scene, p);
    let margin = check_time(scene, p);
    check_sources(scene, &bounds, p);
    check_loads(scene, p);
    let zetas = check_damping(scene, zetas, p);
    check_outputs(scene, &bounds, p);
    Values {
        material,
        bounds,
        margin,
        zetas,
    }
}

fn check_material(scene: &SceneFile, p: &mut Vec<Problem>) -> Material {
    let m = scene.material.map_or(Material::PAPER, |m| Material {
        rho: m.rho,
        k: m.k,
        h: m.h,
    });
    finite_pos(p, "material.rho", m.rho, "kg/m³");
    finite_pos(p, "material.k", m.k, "N/m³");
    finite_pos(p, "material.h", m.h, "N/m³");
    m
}

fn check_domain(scene: &SceneFile, p: &mut Vec<Problem>) -> Bounds {
    let d = &scene.domain;
    finite_pos(p, "domain.width", d.width, "m");
    finite_pos(p, "domain.height", d.height, "m");
    let bounds = Bounds::new(d.width, d.height);
    if let Some(a) = d.anchor
        && !bounds.contains(a)
    {
        p.push(Problem::new(
            "domain.anchor",
            format!(
                "point ({}, {}) m is outside the domain {}",
                num(a[0]),
                num(a[1]),
                bounds.text
            ),
        ));
    }
    bounds
}

/// Checks `time`; returns the active region's margin.
fn check_time(scene: &SceneFile, p: &mut Vec<Problem>) -> f64 {
    let t = &scene.time;
    finite_pos(p, "time.duration", t.duration, "s");
    finite_pos(p, "time.dt", t.dt, "s");
    if t.duration.is_finite() && t.dt.is_finite() && t.dt > 0.0 && t.duration / t.dt > MAX_STEPS {
        p.push(Problem::new(
            "time.dt",
            format!(
                "{} steps is more than the {MAX_STEPS:e} allowed",
                num((t.duration / t.dt).round())
            ),
        ));
    }
    let margin = t.margin.unwrap_or(0.25);
    if !(margin.is_finite() && margin >= 0.0) {
        p.push(Problem::new(
            "time.margin",
            format!("must be a number ≥ 0, got {}", num(margin)),
        ));
    }
    margin
}

fn check_sources(scene: &SceneFile, bounds: &Bounds, p: &mut Vec<Problem>) {
    let dom = &bounds.text;
    let inside = |q: [f64; 2]| bounds.contains(q);
    for (i, s) in scene.source.iter().enumerate() {
        let f = format!("source[{i}]");
        match (s.at, s.region) {
            (Some(_), Some(_)) => {
                p.push(Problem::new(&f, "give either `at` or `region`, not both"))
            }
            (None, None) => p.push(Problem::new(
                &f,
                "give `at` (a point) or `region` (a rectangle)",
            )),
            (Some(a), None) if !inside(a) => p.push(Problem::new(
                format!("{f}.at"),
                format!(
                    "point ({}, {}) m is outside the domain {dom}",
                    num(a[0]),
                    num(a[1])
                ),
            )),
            (None, Some(r)) => {
                for (name, v) in [("x", r.x), ("y", r.y)] {
                    if !(v[0].is_finite() && v[1].is_finite() && v[0] <= v[1]) {
                        p.push(Problem::new(
                            format!("{f}.region.{name}"),
                            format!("must be [low, high] with low ≤ high, got {}", list(&v)),
                        ));
                    }
                }
                if !(inside([r.x[0], r.y[0]]) && inside([r.x[1], r.y[1]])) {
                    p.push(Problem::new(
                        format!("{f}.region"),
                        format!(
                            "rectangle x {}, y {} m is not inside the domain {dom}",
                            list(&r.x),
                            list(&r.y)
                        ),
                    ));
                }
            }
            _ => {}
        }
        if !s.amplitude.is_finite() {
            p.push(Problem::new(
                format!("{f}.amplitude"),
                format!(
                    "must be a finite number (m or rad), got {}",
                    num(s.amplitude)
                ),
            ));
        } else if s.amplitude.abs() > MAX_AMPLITUDE {
            p.push(Problem::new(
                format!("{f}.amplitude"),
                format!(
                    "{:e} is out of range: at most {MAX_AMPLITUDE} m (or rad) in magnitude (the model is linear and small-strain; larger amplitudes describe nothing it models and overflow its energies)",
                    s.amplitude
                ),
            ));
        }
        finite_pos(p, &format!("{f}.omega"), s.omega, "rad/s");
        // Sampled every Δt, a source above π/Δt is another (aliased) frequency; and since
        // Δt < 2/ω_max, it lies above every frequency the lattice carries.
        let dt = scene.time.dt;
        if s.omega.is_finite() && dt.is_finite() && dt > 0.0 && s.omega * dt > PI {
            p.push(Problem::new(
                format!("{f}.omega"),
                format!(
                    "{} rad/s is above the Nyquist frequency π/Δt = {} rad/s of the time step: the source would be sampled as another frequency",
                    num(s.omega),
                    num(PI / dt)
                ),
            ));
        }
    }
}

fn check_loads(scene: &SceneFile, p: &mut Vec<Problem>) {
    let any_fixed = Boundary {
        left: scene.boundary.left,
        right: scene.boundary.right,
        bottom: scene.boundary.bottom,
        top: scene.boundary.top,
    }
    .any_fixed()
        // A 3D wall's back or front face (refused on 2D packings) holds it as well.
        || [scene.boundary.back, scene.boundary.front].contains(&Some(EdgeKind::Fixed));
    for (i, l) in scene.load.iter().enumerate() {
        let f = format!("load[{i}]");
        match (l.edge, l.face) {
            (None, None) => p.push(Problem::new(
                f.clone(),
                "give the `edge` it acts on (left, right, bottom, top) or, on a 3D wall, the `face` (front, back)",
            )),
            (Some(_), Some(_)) => p.push(Problem::new(
                f.clone(),
                "give `edge` or `face`, not both: a load acts on one of them",
            )),
            (None, Some(face)) if !matches!(face, Face::Front | Face::Back) => {
                p.push(Problem::new(
                    format!("{f}.face"),
                    format!(
                        "`{}` is an edge of the wall: write edge = \"{}\"; `face` takes front or back",
                        face.name(),
                        face.name()
                    ),
                ))
            }
            _ => {}
        }
        if !(2..=3).contains(&l.force.len()) {
            p.push(Problem::new(
                format!("{f}.force"),
                format!(
                    "must be [Fx, Fy] (or, on a 3D packing, [Fx, Fy, Fz]) in N, got {}",
                    list(&l.force)
                ),
            ));
        } else if !l.force.iter().all(|v| v.abs() <= MAX_LOAD) {
            p.push(Problem::new(
                format!("{f}.force"),
                format!(
                    "must be finite numbers of at most {} N in magnitude, got {}",
                    num(MAX_LOAD),
                    list(&l.force)
                ),
            ));
        }
        let wants_static = l.mode == LoadMode::Released || l.start_static.unwrap_or(true);
        if l.mode == LoadMode::Released && l.start_static == Some(false) {
            p.push(Problem::new(
                format!("{f}.static"),
                "a released load always starts from its static state",
            ));
        }
        if wants_static && !any_fixed {
            p.push(Problem::new(
                format!("{f}.mode"),
                "the static state needs at least one fixed edge (`boundary.*` = \"fixed\"): a free lattice has rigid-body modes",
            ));
        }
    }
}

/// Largest magnitude of a load's force component (N) and of a body acceleration (m/s²): the
/// squares in the static solve's norms stay finite below it.
pub const MAX_LOAD: f64 = 1e100;
/// Largest source amplitude, m or rad.
pub const MAX_AMPLITUDE: f64 = 1.0;
/// Largest damping ratio ζ (ζ = 1 damps the spin critically).
pub const MAX_ZETA: f64 = 10.0;

/// What is wrong with one damping ratio, if anything.
fn zeta_problem(z: f64) -> Option<String> {
    if !(z.is_finite() && z >= 0.0) {
        Some(format!(
            "damping ratio must be a number ≥ 0, got {}",
            num(z)
        ))
    } else if z > MAX_ZETA {
        Some(format!(
            "damping ratio ζ = {z:e} is out of range: at most {MAX_ZETA} (ζ = 1 damps the spin critically; far beyond, the explicit dampers need ever smaller time steps)"
        ))
    } else {
        None
    }
}

/// The name of ζ's run (its folder `zeta-<label>`, its columns and figures): the number as
/// output files write it, so that ζ = 1e-300 is `1e-300` (and −0 is 0).
pub fn zeta_label(z: f64) -> String {
    num(if z == 0.0 { 0.0 } else { z })
}

/// Checks the damping ratios (`zetas` from `--zeta` overrides `damping.zeta`); each ζ is one
/// run, so one given twice (as the same number, however written) is refused.
fn check_damping(scene: &SceneFile, zetas: Option<&[f64]>, p: &mut Vec<Problem>) -> Vec<f64> {
    let field = if zetas.is_some() {
        "--zeta"
    } else {
        "damping.zeta"
    };
    let v = damping_ratios(scene, zetas, p);
    for (i, z) in v.iter().enumerate() {
        // A non-finite ζ is reported by its own check.
        let label = zeta_label(*z);
        if z.is_finite() && v[..i].iter().any(|w| zeta_label(*w) == label) {
            p.push(Problem::new(
                field,
                format!("ζ = {label} is given twice (each ζ is one run, into zeta-{label}/)"),
            ));
        }
    }
    v
}

fn damping_ratios(scene: &SceneFile, zetas: Option<&[f64]>, p: &mut Vec<Problem>) -> Vec<f64> {
    match (zetas, &scene.damping) {
        (Some(z), _) => {
            for v in z {
                if let Some(why) = zeta_problem(*v) {
                    p.push(Problem::new("--zeta", why));
                }
            }
            z.to_vec()
        }
        (None, Some(dmp)) => {
            let v = dmp.zeta.values();
            if v.is_empty() {
                p.push(Problem::new(
                    "damping.zeta",
                    "give at least one damping ratio",
                ));
            }
            for z in &v {
                if let Some(why) = zeta_problem(*z) {
                    p.push(Problem::new("damping.zeta", why));
                }
            }
            v
        }
        (None, None) => vec![0.0],
    }
}

fn check_outputs(scene: &SceneFile, bounds: &Bounds, p: &mut Vec<Problem>) {
    let dom = &bounds.text;
    let inside = |q: [f64; 2]| bounds.contains(q);
    let t = &scene.time;
    let o = &scene.output;
    if o.energy_every == Some(0) {
        p.push(Problem::new(
            "output.energy_every",
            "must be ≥ 1 step (leave it out for no energy.csv)",
        ));
    }
    for (i, s) in o.snapshot.iter().enumerate() {
        let f = format!("output.snapshot[{i}]");
        if !(s.time.is_finite() && s.time >= 0.0 && s.time <= t.duration * (1.0 + 1e-12)) {
            p.push(Problem::new(
                format!("{f}.time"),
                format!(
                    "must be within [0, time.duration = {} s], got {}",
                    num(t.duration),
                    num(s.time)
                ),
            ));
        }
        if let Some(c) = s.cells {
            // Each way, not only the smaller one (which let [2, 10⁹] through).
            if !c.iter().all(|n| (2..=8192).contains(n)) {
                p.push(Problem::new(
                    format!("{f}.cells"),
                    format!(
                        "must be between 2 and 8192 each way, got [{}, {}]",
                        c[0], c[1]
                    ),
                ));
            } else if c[0] * c[1] > MAX_RASTER {
                // 8192 × 8192 wrote a 2.7 GB image after a minute.
                p.push(Problem::new(
                    format!("{f}.cells"),
                    format!(
                        "[{}, {}] is {} cells; a snapshot holds at most {MAX_RASTER} (2048 × 2048)",
                        c[0],
                        c[1],
                        c[0] * c[1]
                    ),
                ));
            }
        }
    }
    let mut names = Vec::new();
    for (i, pr) in o.probe.iter().enumerate() {
        let f = format!("output.probe[{i}]");
        valid_name(p, &format!("{f}.name"), &pr.name, &mut names);
        if !inside(pr.at) {
            p.push(Problem::new(
                format!("{f}.at"),
                format!(
                    "point ({}, {}) m is outside the domain {dom}",
                    num(pr.at[0]),
                    num(pr.at[1])
                ),
            ));
        }
        if pr.every == Some(0) {
            p.push(Problem::new(format!("{f}.every"), "must be ≥ 1 step"));
        }
    }
    let mut names = Vec::new();
    for (i, s) in o.strip.iter().enumerate() {
        let f = format!("output.strip[{i}]");
        valid_name(p, &format!("{f}.name"), &s.name, &mut names);
        match s.through {
            Some(q) if !inside(q) => p.push(Problem::new(
                format!("{f}.through"),
                format!(
                    "point ({}, {}) m is outside the domain {dom}",
                    num(q[0]),
                    num(q[1])
                ),
            )),
            None if scene.source.is_empty() => p.push(Problem::new(
                format!("{f}.through"),
                "give a point: the scene has no source to default to",
            )),
            _ => {}
        }
        if s.every == Some(0) {
            p.push(Problem::new(format!("{f}.every"), "must be ≥ 1 step"));
        }
        if let Some(st) = s.start
            && !(st.is_finite() && st >= 0.0 && st <= t.duration)
        {
            p.push(Problem::new(
                format!("{f}.start"),
                format!("must be within [0, time.duration], got {}", num(st)),
            ));
        }
    }
}

/// The plan of a parsed scene: its values checked, the model built, sources, loads and outputs
/// placed; `zetas` overrides `damping.zeta` (the `--zeta` option).
pub fn plan(
    scene: SceneFile,
    file: &Path,
    resolve: Resolver<'_>,
    zetas: Option<Vec<f64>>,
) -> Result<Plan, SceneError> {
    let fail = |problems: Vec<Problem>| SceneError {
        file: file.to_path_buf(),
        problems,
    };
    let dir = file.parent().unwrap_or(Path::new(".")).to_path_buf();
    let mut p: Vec<Problem> = Vec::new();
    let damped = zetas.is_some() || scene.damping.is_some();
    let values = check_values(&scene, zetas.as_deref(), &mut p);
    check_plane_only(&scene, &mut p);
    let Model {
        packing,
        params,
        lattice,
        limits,
        dt,
        steps,
    } = build::build(&scene, &dir, resolve, &values.material, &mut p).map_err(fail)?;
    let Placed {
        sources,
        loads,
        snapshots,
        probes,
        strips,
    } = place::place(
        &scene,
        &values.bounds,
        &lattice,
        dt,
        steps,
        &packing.kind_names(),
        &mut p,
    );
    if !p.is_empty() {
        return Err(fail(p));
    }
    let omega_spin = packing.omega_spin();
    Ok(Plan {
        file: file.to_path_buf(),
        active_region: scene.time.active_region,
        energy_every: scene.output.energy_every,
        scene,
        packing,
        params,
        material: values.material,
        lattice,
        limits,
        omega_spin,
        dt,
        steps,
        margin: values.margin,
        sources,
        loads,
        zetas: values.zetas,
        damped,
        snapshots,
        probes,
        strips,
    })
}

/// Pushes a problem for every field a 2D packing has no use for: leaves, the front and back
/// faces, and sources on the out-of-plane DOFs.
fn check_plane_only(scene: &SceneFile, p: &mut Vec<Problem>) {
    if let Some(l) = scene.domain.leaves {
        p.push(Problem::new(
            "domain.leaves",
            format!("{l} leaves: leaves are for 3D packings with contacts through the thickness; a 2D packing is one in-plane layer"),
        ));
    }
    for (name, face) in [
        ("back", scene.boundary.back),
        ("front", scene.boundary.front),
    ] {
        if face.is_some() {
            p.push(Problem::new(
                format!("boundary.{name}"),
                "the front and back faces are for 3D packings with contacts through the thickness; a 2D packing has left, right, bottom and top",
            ));
        }
    }
    for (i, l) in scene.load.iter().enumerate() {
        if l.face.is_some() {
            p.push(Problem::new(
                format!("load[{i}].face"),
                "a load on the front or back face needs a 3D packing; a 2D wall is loaded on its edges (`edge`)",
            ));
        }
        if l.force.len() == 3 {
            p.push(Problem::new(
                format!("load[{i}].force"),
                "[Fx, Fy, Fz] needs a 3D packing: give [Fx, Fy] on a 2D packing",
            ));
        }
    }
    if scene.body.is_some() {
        p.push(Problem::new(
            "body",
            "a body force is simulated on 3D packings only for now",
        ));
    }
    for (i, s) in scene.output.snapshot.iter().enumerate() {
        if s.field == Field::U3 {
            p.push(Problem::new(
                format!("output.snapshot[{i}].field"),
                "`u3` needs a 3D packing: a 2D block moves in its plane",
            ));
        }
    }
    for (i, s) in scene.source.iter().enumerate() {
        if !s.component.in_plane() {
            p.push(Problem::new(
                format!("source[{i}].component"),
                format!(
                    "`{}` needs a 3D packing: the DOFs of a 2D block are u1, u2 and theta3",
                    s.component.name()
                ),
            ));
        }
    }
}

/// The long-wave p and s velocities of a 2D packing in direction θ (radians), m/s: the faster
/// and the slower of the two in-plane long waves (0 if the rotations cannot be condensed).
pub fn long_wave(packing: &ScenePacking, theta: f64) -> (f64, f64) {
    packing.long_wave(theta)
}

/// A checked scene of either dimension: a 2D packing's [`Plan`] or a 3D packing's
/// [`Plan3`], decided once by the packing.
pub enum AnyPlan {
    /// A 2D packing: the 2D simulator.
    Two(Box<Plan>),
    /// A 3D packing (one block per cell, or a cell one leaf thick): the six-DOF simulator
    /// ([`crate::three`]).
    Three(Box<Plan3>),
}

/// Parses and checks a scene file on a packing of either dimension.
pub fn load_any(
    file: &Path,
    resolve: Resolver<'_>,
    zetas: Option<Vec<f64>>,
) -> Result<AnyPlan, SceneError> {
    let text = std::fs::read_to_string(file).map_err(|e| SceneError {
        file: file.to_path_buf(),
        problems: vec![Problem::new("", format!("cannot read: {e}"))],
    })?;
    from_str_any(&text, file, resolve, zetas)
}

/// Parses and checks scene text on a packing of either dimension.
pub fn from_str_any(
    text: &str,
    file: &Path,
    resolve: Resolver<'_>,
    zetas: Option<Vec<f64>>,
) -> Result<AnyPlan, SceneError> {
    let scene = super::scene::parse(text, file)?;
    let dir = file.parent().unwrap_or(Path::new("."));
    // The packing decides the simulator; a name that does not resolve is reported by the 2D
    // check with every other problem of the scene.
    if let Ok(AnyPacking::Block(pk)) = resolve(&scene.packing.name, dir)
        && pk.description().dim == Dim::Three
    {
        return super::three::check::plan(scene, file, pk.as_ref(), zetas)
            .map(|p| AnyPlan::Three(Box::new(p)));
    }
    if let Ok(AnyPacking::Cell(pk)) = resolve(&scene.packing.name, dir)
        && pk.description().dim == Dim::Three
    {
        return super::three::check::plan_cell(scene, file, &pk, zetas)
            .map(|p| AnyPlan::Three(Box::new(p)));
    }
    plan(scene, file, resolve, zetas).map(|p| AnyPlan::Two(Box::new(p)))
}

/// Parses and checks a scene file.
pub fn load(
    file: &Path,
    resolve: Resolver<'_>,
    zetas: Option<Vec<f64>>,
) -> Result<Plan, SceneError> {
    let text = std::fs::read_to_string(file).map_err(|e| SceneError {
        file: file.to_path_buf(),
        problems: vec![Problem::new("", format!("cannot read: {e}"))],
    })?;
    let scene = super::scene::parse(&text, file)?;
    plan(scene, file, resolve, zetas)
}

impl Plan {
    /// The run's estimated cost from the built lattice: memory and time of one run (one ζ).
    pub fn estimate(&self) -> super::estimate::Estimate {
        let probe_samples: f64 = self
            .probes
            .iter()
            .map(|p| 8.0 * (self.steps / p.every.max(1)) as f64)
            .sum();
        let energy_samples = self
            .energy_every
            .map_or(0.0, |e| 8.0 * (self.steps / e.max(1)) as f64);
        super::estimate::Estimate::new(
            self.lattice.len() as f64,
            self.steps,
            super::build::solves_static(&self.scene),
            probe_samples + energy_samples,
        )
    }

    /// The predicted long-wave p and s velocities in direction θ (radians), m/s.
    pub fn long_wave(&self, theta: f64) -> (f64, f64) {
        self.packing.long_wave(theta)
    }

    /// The first pulse source's component, if it is a translation.
    pub fn translational_input(&self) -> Option<(Component, usize)> {
        self.sources
            .iter()
            .find(|s| s.component != Component::Theta3)
            .map(|s| (s.component, s.blocks[0]))
    }
}

/// Parses and checks scene text (`file` names it in messages and anchors relative packing paths).
pub fn from_str(
    text: &str,
    file: &Path,
    resolve: Resolver<'_>,
    zetas: Option<Vec<f64>>,
) -> Result<Plan, SceneError> {
    let scene = super::scene::parse(text, file)?;
    plan(scene, file, resolve, zetas)
}

/// A list of numbers as written in a scene file: `[1, 2.5]`.
pub(crate) fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|&x| num(x)).collect();
    format!("[{}]", items.join(", "))
}
