//! The scene checker: every value of a parsed scene is checked (all problems are collected, each
//! naming its field), then the packing, lattice and limits are built and the sources, loads and
//! outputs are placed on blocks. The result, a [`Plan`], is everything a run needs; nothing is
//! written before a plan exists.

use super::error::{LatticeError, Problem, SceneError};
use super::lattice::{Boundary, Edge, Extent, Lattice};
use super::limits::Limits;
use super::scene::{Direction, Field, LoadMode, SceneFile};
use super::source::{Component, Prescribed, Pulse};
use continuumnize_runtime::dispersion::Dispersion;
use continuumnize_runtime::packing::{Discrete, Material, Packing, Params};
use continuumnize_runtime::velocities::spin_frequency;
use std::path::{Path, PathBuf};

/// Finds a packing by the scene's `packing.name` (built-in name or file, relative to `dir`).
pub type Resolver<'a> = &'a dyn Fn(&str, &Path) -> Result<Box<dyn Packing>, String>;

/// The largest number of steps a scene may ask for.
pub const MAX_STEPS: f64 = 2e9;

/// The largest strip recording, bytes.
pub const MAX_STRIP_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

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
}

/// A checked scene, ready to run.
pub struct Plan {
    /// The scene file.
    pub file: PathBuf,
    /// The parsed scene.
    pub scene: SceneFile,
    /// The packing.
    pub packing: Box<dyn Packing>,
    /// Its parameters.
    pub params: Params,
    /// The material.
    pub material: Material,
    /// The discrete model.
    pub discrete: Discrete,
    /// The lattice.
    pub lattice: Lattice,
    /// ω_max, stability limit, fastest group velocity.
    pub limits: Limits,
    /// Spin frequency (Eq. 8), rad/s.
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
            format!("must be a positive number ({unit}), got {v}"),
        ));
    }
}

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
    } else if seen.iter().any(|s| s == name) {
        p.push(Problem::new(field, format!("`{name}` is used twice")));
    } else {
        seen.push(name.to_string());
    }
}

/// The outermost blocks along an edge: the first row (bottom), last row (top), or each row's
/// first (left) or last (right) block.
pub fn edge_blocks(lat: &Lattice, edge: Edge) -> Vec<usize> {
    match edge {
        Edge::Bottom => lat
            .rows
            .first()
            .map(|r| (r.start..r.start + r.len).collect())
            .unwrap_or_default(),
        Edge::Top => lat
            .rows
            .last()
            .map(|r| (r.start..r.start + r.len).collect())
            .unwrap_or_default(),
        Edge::Left => lat.rows.iter().map(|r| r.start).collect(),
        Edge::Right => lat.rows.iter().map(|r| r.start + r.len - 1).collect(),
    }
}

/// Checks a parsed scene; `zetas` overrides `damping.zeta` (the `--zeta` option).
pub fn check(
    scene: SceneFile,
    file: &Path,
    resolve: Resolver<'_>,
    zetas: Option<Vec<f64>>,
) -> Result<Plan, SceneError> {
    let mut p: Vec<Problem> = Vec::new();
    let fail = |problems: Vec<Problem>| SceneError {
        file: file.to_path_buf(),
        problems,
    };
    let dir = file.parent().unwrap_or(Path::new(".")).to_path_buf();

    // Values that need nothing else.
    let m = scene.material.map_or(Material::PAPER, |m| Material {
        rho: m.rho,
        k: m.k,
        h: m.h,
    });
    finite_pos(&mut p, "material.rho", m.rho, "kg/m³");
    finite_pos(&mut p, "material.k", m.k, "N/m³");
    finite_pos(&mut p, "material.h", m.h, "N/m³");
    let d = scene.domain;
    finite_pos(&mut p, "domain.width", d.width, "m");
    finite_pos(&mut p, "domain.height", d.height, "m");
    let inside = |q: [f64; 2]| {
        q.iter().all(|v| v.is_finite())
            && q[0] >= 0.0
            && q[0] <= d.width
            && q[1] >= 0.0
            && q[1] <= d.height
    };
    let dom = format!("{} m × {} m", d.width, d.height);
    if let Some(a) = d.anchor
        && !inside(a)
    {
        p.push(Problem::new(
            "domain.anchor",
            format!("point ({}, {}) m is outside the domain {dom}", a[0], a[1]),
        ));
    }
    let t = scene.time;
    finite_pos(&mut p, "time.duration", t.duration, "s");
    finite_pos(&mut p, "time.dt", t.dt, "s");
    if t.duration.is_finite() && t.dt.is_finite() && t.dt > 0.0 && t.duration / t.dt > MAX_STEPS {
        p.push(Problem::new(
            "time.dt",
            format!(
                "{} steps is more than the {MAX_STEPS:e} allowed",
                t.duration / t.dt
            ),
        ));
    }
    let margin = t.margin.unwrap_or(0.25);
    if !(margin.is_finite() && margin >= 0.0) {
        p.push(Problem::new(
            "time.margin",
            format!("must be a number ≥ 0, got {margin}"),
        ));
    }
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
                format!("point ({}, {}) m is outside the domain {dom}", a[0], a[1]),
            )),
            (None, Some(r)) => {
                for (name, v) in [("x", r.x), ("y", r.y)] {
                    if !(v[0].is_finite() && v[1].is_finite() && v[0] <= v[1]) {
                        p.push(Problem::new(
                            format!("{f}.region.{name}"),
                            format!("must be [low, high] with low ≤ high, got {v:?}"),
                        ));
                    }
                }
                if !(inside([r.x[0], r.y[0]]) && inside([r.x[1], r.y[1]])) {
                    p.push(Problem::new(
                        format!("{f}.region"),
                        format!(
                            "rectangle x {:?}, y {:?} m is not inside the domain {dom}",
                            r.x, r.y
                        ),
                    ));
                }
            }
            _ => {}
        }
        if !s.amplitude.is_finite() {
            p.push(Problem::new(
                format!("{f}.amplitude"),
                format!("must be a finite number (m or rad), got {}", s.amplitude),
            ));
        }
        finite_pos(&mut p, &format!("{f}.omega"), s.omega, "rad/s");
    }
    let any_fixed = Boundary {
        left: scene.boundary.left,
        right: scene.boundary.right,
        bottom: scene.boundary.bottom,
        top: scene.boundary.top,
    }
    .any_fixed();
    for (i, l) in scene.load.iter().enumerate() {
        let f = format!("load[{i}]");
        if !l.force.iter().all(|v| v.is_finite()) {
            p.push(Problem::new(
                format!("{f}.force"),
                format!("must be finite numbers (N), got {:?}", l.force),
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
    let zetas = match (&zetas, &scene.damping) {
        (Some(z), _) => {
            for v in z {
                if !(v.is_finite() && *v >= 0.0) {
                    p.push(Problem::new(
                        "--zeta",
                        format!("damping ratio must be a number ≥ 0, got {v}"),
                    ));
                }
            }
            z.clone()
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
                if !(z.is_finite() && *z >= 0.0) {
                    p.push(Problem::new(
                        "damping.zeta",
                        format!("damping ratio must be a number ≥ 0, got {z}"),
                    ));
                }
            }
            v
        }
        (None, None) => vec![0.0],
    };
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
                    t.duration, s.time
                ),
            ));
        }
        if let Some(c) = s.cells
            && !(2..=8192).contains(&c[0].min(c[1]))
        {
            p.push(Problem::new(
                format!("{f}.cells"),
                format!("must be between 2 and 8192 each way, got {c:?}"),
            ));
        }
    }
    let mut names = Vec::new();
    for (i, pr) in o.probe.iter().enumerate() {
        let f = format!("output.probe[{i}]");
        valid_name(&mut p, &format!("{f}.name"), &pr.name, &mut names);
        if !inside(pr.at) {
            p.push(Problem::new(
                format!("{f}.at"),
                format!(
                    "point ({}, {}) m is outside the domain {dom}",
                    pr.at[0], pr.at[1]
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
        valid_name(&mut p, &format!("{f}.name"), &s.name, &mut names);
        match s.through {
            Some(q) if !inside(q) => p.push(Problem::new(
                format!("{f}.through"),
                format!("point ({}, {}) m is outside the domain {dom}", q[0], q[1]),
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
                format!("must be within [0, time.duration], got {st}"),
            ));
        }
    }

    // The packing.
    let packing = match resolve(&scene.packing.name, &dir) {
        Ok(pk) => Some(pk),
        Err(e) => {
            p.push(Problem::new("packing.name", e));
            None
        }
    };
    let Some(packing) = packing else {
        return Err(fail(p));
    };
    let mut params = packing.default_params();
    for (k, v) in &scene.packing.params {
        if let Err(e) = params.set(k, *v) {
            p.push(Problem::new(format!("packing.params.{k}"), e.to_string()));
        }
    }
    // The lattice and the limits need a good packing, material, domain and time step.
    let needed = ["packing", "material", "domain", "time.dt", "time.duration"];
    if p.iter()
        .any(|q| needed.iter().any(|n| q.field.starts_with(n)))
    {
        return Err(fail(p));
    }
    let bad_source: Vec<bool> = (0..scene.source.len())
        .map(|i| {
            p.iter()
                .any(|q| q.field.starts_with(&format!("source[{i}]")))
        })
        .collect();
    let discrete = match packing.checked_discrete(&params, &m) {
        Ok(dd) => dd,
        Err(e) => {
            p.push(Problem::new("packing.params", e.to_string()));
            return Err(fail(p));
        }
    };
    let boundary = Boundary {
        left: scene.boundary.left,
        right: scene.boundary.right,
        bottom: scene.boundary.bottom,
        top: scene.boundary.top,
    };
    let anchor = d.anchor.unwrap_or([0.5 * d.width, 0.5 * d.height]);
    let lattice = match Lattice::new(
        packing.as_ref(),
        &params,
        &discrete,
        Extent::Rect {
            width: d.width,
            height: d.height,
            anchor,
            boundary,
        },
    ) {
        Ok(l) => l,
        Err(e @ LatticeError::Empty { .. }) => {
            return Err(fail(vec![Problem::new("domain", e.to_string())]));
        }
        Err(e) => return Err(fail(vec![Problem::new("packing.name", e.to_string())])),
    };
    let disp = match Dispersion::new(packing.as_ref(), &params, &m) {
        Ok(dd) => dd,
        Err(e) => return Err(fail(vec![Problem::new("packing", e.to_string())])),
    };
    let limits = match Limits::of(&lattice, &disp) {
        Ok(l) => l,
        Err(e) => {
            return Err(fail(vec![Problem::new(
                "packing",
                format!("cannot compute the stability limit: {e}"),
            )]));
        }
    };
    if t.dt >= limits.dt_limit {
        p.push(Problem::new(
            "time.dt",
            format!(
                "{} s is not below the stability limit 2/ω_max = {:.6e} s (ω_max = {:.6e} rad/s, the ISC maximum over the Brillouin zone)",
                t.dt, limits.dt_limit, limits.omega_max
            ),
        ));
    }
    let dt = t.dt;
    let steps = (t.duration / dt).round() as usize;

    // Place sources, loads and outputs on blocks.
    let mut sources = Vec::new();
    for (i, s) in scene.source.iter().enumerate() {
        let blocks: Vec<usize> = match (s.at, s.region) {
            (Some(a), None) => lattice.nearest(a).into_iter().collect(),
            (None, Some(r)) => (0..lattice.len())
                .filter(|&n| {
                    let (x, y) = (lattice.x[n], lattice.y[n]);
                    x >= r.x[0] && x <= r.x[1] && y >= r.y[0] && y <= r.y[1]
                })
                .collect(),
            _ => Vec::new(),
        };
        if blocks.is_empty() && !bad_source[i] {
            p.push(Problem::new(
                format!("source[{i}]"),
                "no block of the lattice is there",
            ));
        }
        sources.push(Prescribed {
            blocks,
            component: s.component,
            pulse: Pulse {
                amplitude: s.amplitude,
                omega: s.omega,
            },
            hold: s.hold,
        });
    }
    for (a, sa) in sources.iter().enumerate() {
        for (b, sb) in sources.iter().enumerate().skip(a + 1) {
            if sa.component == sb.component && sa.blocks.iter().any(|n| sb.blocks.contains(n)) {
                p.push(Problem::new(
                    format!("source[{b}]"),
                    format!(
                        "prescribes {} of a block that source[{a}] already prescribes",
                        sb.component.name()
                    ),
                ));
            }
        }
    }
    let loads: Vec<PlannedLoad> = scene
        .load
        .iter()
        .map(|l| {
            let blocks = edge_blocks(&lattice, l.edge);
            let n = blocks.len().max(1) as f64;
            PlannedLoad {
                blocks,
                per_block: [l.force[0] / n, l.force[1] / n],
                mode: l.mode,
                start_static: l.mode == LoadMode::Released || l.start_static.unwrap_or(true),
            }
        })
        .collect();
    let size = [d.width, d.height];
    let default_cells = |h: f64, len: f64| ((len / h).round() as usize).clamp(2, 2000);
    let snapshots = o
        .snapshot
        .iter()
        .map(|s| PlannedSnapshot {
            step: ((s.time / dt).round() as usize).min(steps),
            time: ((s.time / dt).round() as usize).min(steps) as f64 * dt,
            field: s.field,
            cells: s.cells.unwrap_or([
                default_cells(lattice.half[0], size[0]),
                default_cells(lattice.half[1], size[1]),
            ]),
            fronts: s.fronts,
        })
        .collect();
    let mut probes = Vec::new();
    for (i, pr) in o.probe.iter().enumerate() {
        match lattice.nearest(pr.at) {
            Some(block) => probes.push(PlannedProbe {
                name: pr.name.clone(),
                block,
                every: pr.every.unwrap_or(1),
            }),
            None if inside(pr.at) => p.push(Problem::new(
                format!("output.probe[{i}].at"),
                "no block of the lattice is near this point",
            )),
            None => {}
        }
    }
    let mut strips = Vec::new();
    for (i, s) in o.strip.iter().enumerate() {
        let through = s.through.or_else(|| {
            sources
                .first()
                .and_then(|src| src.blocks.first())
                .map(|&n| [lattice.x[n], lattice.y[n]])
        });
        let Some(through) = through else { continue };
        let blocks = lattice.line(through, s.direction == Direction::Horizontal);
        let every = s.every.unwrap_or(1);
        let start_step = (s.start.unwrap_or(0.0) / dt).round() as usize;
        let samples = (steps.saturating_sub(start_step)) / every + 1;
        let bytes = samples as f64 * blocks.len() as f64 * 24.0;
        if bytes > MAX_STRIP_BYTES {
            p.push(Problem::new(
                format!("output.strip[{i}].every"),
                format!(
                    "the strip would hold {:.1} GiB; record less often",
                    bytes / 1024f64.powi(3)
                ),
            ));
        }
        if blocks.len() < continuumnize_formats::strips::MIN_BLOCKS {
            p.push(Problem::new(
                format!("output.strip[{i}].through"),
                format!(
                    "the strip has {} blocks; the strip format needs at least {}",
                    blocks.len(),
                    continuumnize_formats::strips::MIN_BLOCKS
                ),
            ));
        }
        if samples < continuumnize_formats::strips::MIN_TIMES {
            p.push(Problem::new(
                format!("output.strip[{i}].every"),
                format!(
                    "the strip would have {samples} samples; the strip format needs at least {}",
                    continuumnize_formats::strips::MIN_TIMES
                ),
            ));
        }
        strips.push(PlannedStrip {
            name: s.name.clone(),
            direction: s.direction,
            blocks,
            every,
            start_step,
        });
    }
    if !p.is_empty() {
        return Err(fail(p));
    }
    let omega_spin = spin_frequency(&discrete);
    Ok(Plan {
        file: file.to_path_buf(),
        active_region: t.active_region,
        energy_every: o.energy_every,
        scene,
        packing,
        params,
        material: m,
        discrete,
        lattice,
        limits,
        omega_spin,
        dt,
        steps,
        margin,
        sources,
        loads,
        zetas,
        snapshots,
        probes,
        strips,
    })
}

/// The long-wave p and s velocities of a 2D packing in direction θ (radians), m/s: the faster
/// and the slower of the two in-plane long waves (0 if the rotations cannot be condensed).
pub fn long_wave(discrete: &Discrete, theta: f64) -> (f64, f64) {
    let w = continuumnize_runtime::velocities::long_waves(discrete, theta).unwrap_or_default();
    let v: Vec<f64> = w.iter().map(|x| x.velocity).collect();
    (
        v.last().copied().unwrap_or(0.0),
        v.first().copied().unwrap_or(0.0),
    )
}

/// Parses and checks a scene file.
pub fn load(
    file: &Path,
    resolve: Resolver<'_>,
    zetas: Option<Vec<f64>>,
) -> Result<Plan, SceneError> {
    let text = std::fs::read_to_string(file).map_err(|e| SceneError {
        file: file.to_path_buf(),
        problems: vec![Problem::new("(file)", format!("cannot read: {e}"))],
    })?;
    let scene = super::scene::parse(&text, file)?;
    check(scene, file, resolve, zetas)
}

impl Plan {
    /// The predicted long-wave p and s velocities in direction θ (radians), m/s.
    pub fn long_wave(&self, theta: f64) -> (f64, f64) {
        long_wave(&self.discrete, theta)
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
    check(scene, file, resolve, zetas)
}
