//! Checking a scene on a 3D packing (one block per cell, or a cell of several blocks:
//! [`plan_cell`]) and building its [`Plan3`]: the same scene format
//! and the same treatment as in 2D — every problem collected, each naming its field, nothing
//! built or written before the plan exists.
//!
//! What a 3D scene adds: `domain.leaves` (leaves through the thickness, for packings with
//! contacts along z — a cell: layers of cells, for a cell with a third lattice vector
//! (0, 0, h); default 1), `boundary.back` and `boundary.front` (the faces z < 0 and z > 0 of
//! such packings; default free), and sources on every DOF (`u1`, `u2`, `u3`, `theta1`,
//! `theta2`, `theta3`). Points (`source.at`, `source.region`, `probe.at`) lie on the wall's
//! face: they name blocks of the front leaf (the last one, at the largest z), the face a
//! hammer or a sensor touches.
//!
//! Snapshots show the front leaf's face (`field` = `translation` |u|, `rotation` |θ|, `u1`, `u2`
//! or `u3`), with the predicted flexural fronts of the out-of-plane sources ([`super::fronts`]).
//!
//! Rotational dampers (`damping.zeta`, `--zeta`) act on every rotation axis:
//! C̄_ii = 2ζ J_ii ω_i with ω_i the optical cut-off of that rotation
//! ([`super::limits::rotation_cutoffs`]; in 2D: Eq. 12).
//!
//! Strips record the front leaf's blocks on a line, with all six DOFs ([`super::strips`]).
//!
//! The active region works as in 2D, from the largest in-plane group velocity of 3D ISC.
//!
//! Loads act on every leaf's outermost blocks along an edge with a force [Fx, Fy] or
//! [Fx, Fy, Fz] (`released`: the static state first, removed at t = 0; `held`), and `[body]
//! acceleration = [ax, ay, az]` puts m·a on every block, held, from its static state by
//! default ([`super::static_solve`]). The active region is not used: a 3D run updates the whole
//! wall.

use super::cell_lattice::{layer_pitch, straight_through};
use super::fronts::{FlexuralFront, flexural_velocities};
use super::lattice::{Boundary3, Extent3, Face, Lattice3};
use super::limits::{Limits3, rotation_cutoffs, rotation_cutoffs_cell};
use crate::check::edge_blocks;
use crate::check::{
    MAX_LOAD, PlannedProbe, PlannedSnapshot, PlannedStrip, check_values, list, num,
};
use crate::error::{LatticeError, Problem, SceneError};
use crate::estimate::{available_memory, bytes};
use crate::lattice::Boundary;
use crate::lattice::EdgeKind;
use crate::packing::{half_thicknesses, outlines};
use crate::place::plan_strip;
use crate::scene::Direction;
use crate::scene::{LoadMode, SceneFile};
use crate::source::{Prescribed, Pulse};
use continuumnize_runtime::CellPacking;
use continuumnize_runtime::any_dispersion::AnyDispersion;
use continuumnize_runtime::bond::{BondDispersion, Cell};
use continuumnize_runtime::dispersion::Dispersion;
use continuumnize_runtime::packing::{Discrete, Material, Packing, Params};
use std::path::{Path, PathBuf};

/// Memory of a 3D run's state per block, bytes: u (two buffers) and v, six f64 each (144 B),
/// the centroids (40 B); 184 B/block measured (peak RSS) on a 2.0 M-block single leaf, rounded
/// up.
pub const BYTES_PER_BLOCK: f64 = 200.0;

/// Everything a 3D run needs.
pub struct Plan3 {
    /// The scene file.
    pub file: PathBuf,
    /// The parsed scene.
    pub scene: SceneFile,
    /// The packing's name.
    pub packing: String,
    /// Its parameters.
    pub params: Params,
    /// The material.
    pub material: Material,
    /// The lattice.
    pub lattice: Lattice3,
    /// ω_max and the stability limit.
    pub limits: Limits3,
    /// Time step, s.
    pub dt: f64,
    /// Number of steps.
    pub steps: usize,
    /// The sources on blocks (components as [`crate::source::Component::dof`]).
    pub sources: Vec<Prescribed>,
    /// The probes on blocks.
    pub probes: Vec<PlannedProbe>,
    /// The snapshots in time (of the front leaf).
    pub snapshots: Vec<PlannedSnapshot>,
    /// The strips on blocks (of the front leaf).
    pub strips: Vec<PlannedStrip>,
    /// The predicted flexural fronts of the out-of-plane sources (when a snapshot draws fronts).
    pub fronts: Vec<FlexuralFront>,
    /// Energy cadence, steps.
    pub energy_every: Option<usize>,
    /// The damping ratios to run (one run each; `[0]` without dampers).
    pub zetas: Vec<f64>,
    /// Whether the scene asks for dampers (`damping` or `--zeta`): one folder per ζ.
    pub damped: bool,
    /// The optical cut-off of each rotation axis ω_i, rad/s: the dampers are C̄_ii = 2ζ J_ii ω_i
    /// (a cell: [`super::limits::rotation_cutoffs_cell`], each kind with its own J_ii).
    pub omega_rotation: [f64; 3],
    /// Update only the blocks the fastest wave can have reached (`time.active_region`).
    pub active_region: bool,
    /// Relative safety margin on the fastest group velocity (`time.margin`).
    pub margin: f64,
    /// The edge loads on blocks (every leaf's outermost blocks on that side).
    pub loads: Vec<PlannedLoad3>,
    /// The body force: acceleration (m/s²) and whether the run starts from its static state.
    pub body: Option<([f64; 3], bool)>,
}

/// A load of a 3D wall placed on blocks: an edge's or a face's.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedLoad3 {
    /// The edge's outermost blocks, in every leaf; or the blocks showing on the face.
    pub blocks: Vec<usize>,
    /// Each block's share of the total (summing to 1): equal on an edge, by face area on a
    /// face.
    pub shares: Vec<f64>,
    /// The total force, N.
    pub total: [f64; 3],
    /// Released at t = 0 (static state first) or held.
    pub mode: LoadMode,
    /// Start from the static state (always for released loads).
    pub start_static: bool,
}

impl PlannedLoad3 {
    /// The force on the `k`-th of its blocks, N.
    pub fn on(&self, k: usize) -> [f64; 3] {
        self.total.map(|f| f * self.shares[k])
    }
}

impl Plan3 {
    /// The dampers C̄11, C̄22, C̄33 (N·m·s) of damping ratio ζ.
    pub fn dampers(&self, zeta: f64) -> [f64; 3] {
        std::array::from_fn(|i| 2.0 * zeta * self.lattice.inertia[i] * self.omega_rotation[i])
    }
}

impl Plan3 {
    /// Estimated memory of the run, bytes (state and recorded series).
    pub fn bytes(&self) -> f64 {
        let samples: f64 = self
            .probes
            .iter()
            .map(|p| 19.0 * (self.steps / p.every.max(1) + 1) as f64)
            .sum::<f64>()
            + self
                .energy_every
                .map_or(0.0, |e| 12.0 * (self.steps / e.max(1) + 1) as f64);
        self.lattice.len() as f64 * BYTES_PER_BLOCK + 8.0 * samples
    }

    /// Estimated cost of one run: memory ([`Plan3::bytes`]) and time at the assumed 3D rate.
    pub fn estimate(&self) -> crate::estimate::Estimate {
        crate::estimate::Estimate::three(self.lattice.len() as f64, self.steps, self.bytes())
    }
}

/// A 3D packing a scene runs on: one block per cell, or a cell of several blocks.
#[derive(Clone, Copy)]
pub enum Packing3<'a> {
    /// One block per cell (`running-bond-wall`, `multi-leaf-wall`).
    One(&'a dyn Packing),
    /// Several blocks per cell (`flemish-wall`).
    Cell(&'a CellPacking),
}

/// The evaluated model of a [`Packing3`].
enum Model3 {
    One(Discrete),
    Cell(Cell),
}

/// The plan of a parsed scene on the one-block 3D packing `packing`; `zetas` is `--zeta`.
pub fn plan(
    scene: SceneFile,
    file: &Path,
    packing: &dyn Packing,
    zetas: Option<Vec<f64>>,
) -> Result<Plan3, SceneError> {
    plan_any(scene, file, Packing3::One(packing), zetas)
}

/// The plan of a parsed scene on the 3D cell packing `packing` (several blocks per cell: two
/// lattice vectors in the wall plane, one leaf of its own thickness; or a third vector
/// (0, 0, h), `domain.leaves` layers of cells with back and front faces free or fixed);
/// `zetas` is `--zeta`. A third vector with an in-plane component runs as the straight
/// supercell of [`straight_through`] (`domain.leaves` counting the declared layers).
///
/// Rotational dampers use the optical cut-off of each rotation of the cell
/// ([`super::limits::rotation_cutoffs_cell`]), kind k's C̄_ii = 2ζ J_ii,k ω_i. Strips record
/// the wall's front face ([`super::strips::front_kinds`]).
pub fn plan_cell(
    scene: SceneFile,
    file: &Path,
    packing: &CellPacking,
    zetas: Option<Vec<f64>>,
) -> Result<Plan3, SceneError> {
    plan_any(scene, file, Packing3::Cell(packing), zetas)
}

fn plan_any(
    scene: SceneFile,
    file: &Path,
    packing: Packing3<'_>,
    zetas: Option<Vec<f64>>,
) -> Result<Plan3, SceneError> {
    let fail = |problems: Vec<Problem>| SceneError {
        file: file.to_path_buf(),
        problems,
    };
    let mut p = Vec::new();
    let values = check_values(&scene, zetas.as_deref(), &mut p);
    let damped = zetas.is_some() || scene.damping.is_some();
    check_body(&scene, &mut p);
    let mut params = match packing {
        Packing3::One(pk) => pk.default_params(),
        Packing3::Cell(pk) => pk.default_params(),
    };
    for (k, v) in &scene.packing.params {
        if let Err(e) = params.set(k, *v) {
            p.push(Problem::new(format!("packing.params.{k}"), e.to_string()));
        }
    }
    let needed = ["packing", "material", "domain", "time.dt", "time.duration"];
    if p.iter()
        .any(|q| needed.iter().any(|n| q.field.starts_with(n)))
    {
        return Err(fail(p));
    }
    let m = values.material;
    let model = match packing {
        Packing3::One(pk) => pk.checked_discrete(&params, &m).map(Model3::One),
        Packing3::Cell(pk) => pk.cell(&params, &m).map(Model3::Cell),
    };
    let model = match model {
        Ok(d) => d,
        Err(e) => {
            p.extend(crate::build::packing_problems(&e, scene.material.is_some()));
            return Err(fail(p));
        }
    };
    let name = match packing {
        Packing3::One(pk) => pk.description().name.clone(),
        Packing3::Cell(pk) => pk.description().name.clone(),
    };
    // A cell shifted in the plane as it repeats through the thickness is laid out as the same
    // packing over k layers whose third vector goes straight through; `domain.leaves` still
    // counts the declared cell's layers.
    let (model, layers) = match model {
        Model3::Cell(cell) => match straight_through(&cell) {
            Ok(Some((supercell, k))) => (Model3::Cell(supercell), k),
            Ok(None) => (Model3::Cell(cell), 1),
            Err(e) => {
                p.push(Problem::new(
                    "packing.name",
                    format!("packing `{name}`: {e}"),
                ));
                return Err(fail(p));
            }
        },
        one => (one, 1),
    };
    // A cell repeats through the thickness by a third lattice vector (0, 0, h) with contacts
    // across it; otherwise it is one leaf (its own thickness) thick: nothing joins it to
    // another leaf.
    let through = match &model {
        Model3::One(discrete) => {
            let scale = discrete.max_r();
            discrete
                .contacts
                .iter()
                .any(|c| c.r.z.abs() > 1e-12 * scale)
        }
        Model3::Cell(cell) => match layer_pitch(cell) {
            Ok(pitch) => pitch.is_some(),
            Err(e) => {
                p.push(Problem::new(
                    "packing.name",
                    format!("packing `{name}`: {e}"),
                ));
                return Err(fail(p));
            }
        },
    };
    let is_cell = matches!(model, Model3::Cell(_));
    let d = &scene.domain;
    let asked = d.leaves.unwrap_or(1);
    if asked == 0 {
        p.push(Problem::new("domain.leaves", "must be ≥ 1"));
    } else if asked > 1 && is_cell && !through {
        p.push(Problem::new(
            "domain.leaves",
            format!("{asked} leaves: packing `{name}` has several blocks per cell and no contact to another layer of cells (two lattice vectors in the wall plane), so it is laid out one leaf (the cell's own thickness) thick; a cell with a third lattice vector (0, 0, h) and contacts across it takes any number of leaves"),
        ));
    } else if asked > 1 && !through {
        p.push(Problem::new(
            "domain.leaves",
            format!("{asked} leaves: packing `{name}` has no contact along z (through the thickness), so it is one leaf"),
        ));
    }
    if through && layers > 1 && !asked.is_multiple_of(layers) {
        p.push(Problem::new(
            "domain.leaves",
            format!("{asked} leaves: the cell of packing `{name}` is shifted in the wall plane from one layer to the next and repeats straight through the thickness only every {layers} layers, so the number of leaves must be a multiple of {layers}"),
        ));
    }
    // A bad number of leaves or a bad face is reported; the rest of the scene is still checked
    // on one leaf with free faces, so that every problem comes out at once.
    let leaves = if asked == 0 || !through {
        1
    } else {
        (asked / layers).max(1)
    };
    let b = &scene.boundary;
    for (field, face) in [("boundary.back", b.back), ("boundary.front", b.front)] {
        if face.is_some() && is_cell && !through {
            p.push(Problem::new(
                field,
                format!("packing `{name}` is a cell laid out one leaf thick (no contact to another layer of cells): its faces z = ±t/2 are free and no contact reaches them, so there is nothing to fix"),
            ));
        } else if face.is_some() && !through {
            p.push(Problem::new(
                field,
                format!("packing `{name}` has no contact along z: its faces z = ±b are free and there is nothing to fix"),
            ));
        }
    }
    // Before allocating anything per block: will the run fit in memory?
    let per_area = match (&model, packing) {
        (Model3::One(_), Packing3::One(pk)) => {
            let desc = pk.description();
            let value = |n: &str| params.get(n).unwrap_or(f64::NAN);
            let (hx, hy) = (desc.block[0].eval(&value), desc.block[1].eval(&value));
            1.0 / (4.0 * hx * hy)
        }
        // Per layer of cells: the leaves multiply it below.
        (Model3::Cell(cell), _) => {
            cell.blocks.len() as f64 / cell.lattice[0].cross(&cell.lattice[1]).norm()
        }
        _ => unreachable!("the model is of its packing"),
    };
    let blocks = d.width * d.height * per_area * leaves as f64;
    let need = blocks * BYTES_PER_BLOCK;
    if let Some(avail) = available_memory()
        && need > avail
    {
        p.push(Problem::new(
            "domain",
            format!(
                "{} m × {} m × {leaves} {} holds about {blocks:.3e} blocks, which need about {} of memory ({BYTES_PER_BLOCK} B per block); {} is available (MemAvailable in /proc/meminfo). Use a smaller wall or larger blocks",
                num(d.width),
                num(d.height),
                if leaves == 1 { "leaf" } else { "leaves" },
                bytes(need),
                bytes(avail)
            ),
        ));
        return Err(fail(p));
    } else if blocks >= (1u64 << 31) as f64 {
        p.push(Problem::new(
            "domain",
            format!("about {blocks:.3e} blocks: more than the 2^31 a lattice can index"),
        ));
        return Err(fail(p));
    }
    let boundary = Boundary3 {
        plane: Boundary {
            left: b.left,
            right: b.right,
            bottom: b.bottom,
            top: b.top,
        },
        back: b.back.filter(|_| through).unwrap_or_default(),
        front: b.front.filter(|_| through).unwrap_or_default(),
    };
    let extent = Extent3::Rect {
        width: d.width,
        height: d.height,
        anchor: d.anchor.unwrap_or([0.5 * d.width, 0.5 * d.height]),
        boundary,
        leaves,
    };
    let built = match (&model, packing) {
        (Model3::One(discrete), Packing3::One(pk)) => Lattice3::new(pk, &params, discrete, extent),
        (Model3::Cell(cell), Packing3::Cell(pk)) => Lattice3::from_cell(
            cell,
            &outlines(pk, &params, &m)
                .iter()
                .cycle()
                .take(cell.blocks.len())
                .cloned()
                .collect::<Vec<_>>(),
            &half_thicknesses(pk, &params, &m).repeat(layers),
            extent,
        ),
        _ => unreachable!("the model is of its packing"),
    };
    let lattice = match built {
        Ok(l) => l,
        Err(e @ LatticeError::Empty { .. }) => {
            p.push(Problem::new("domain", e.to_string()));
            return Err(fail(p));
        }
        Err(e) => {
            p.push(Problem::new("packing.name", e.to_string()));
            return Err(fail(p));
        }
    };
    let limit_failed = |e: String| {
        fail(vec![Problem::new(
            "packing",
            format!("cannot compute the stability limit: {e}"),
        )])
    };
    let (disp, limits) = match (&model, packing) {
        (Model3::One(_), Packing3::One(pk)) => {
            let disp = Dispersion::new(pk, &params, &m)
                .map_err(|e| fail(vec![Problem::new("packing", e.to_string())]))?;
            let limits = Limits3::of(&lattice, &disp).map_err(|e| limit_failed(e.to_string()))?;
            (AnyDispersion::Block(disp), limits)
        }
        (Model3::Cell(cell), _) => {
            let bond = BondDispersion::new(cell.clone())
                .map_err(|e| fail(vec![Problem::new("packing", e.to_string())]))?;
            let limits =
                Limits3::of_cell(&lattice, &bond).map_err(|e| limit_failed(e.to_string()))?;
            (AnyDispersion::Cell(Box::new(bond)), limits)
        }
        _ => unreachable!("the model is of its packing"),
    };
    let omega_rotation = match &model {
        Model3::One(discrete) => rotation_cutoffs(discrete),
        Model3::Cell(cell) => rotation_cutoffs_cell(cell).map_err(|e| {
            fail(vec![Problem::new(
                "packing",
                format!("cannot compute the rotation cut-offs: {e}"),
            )])
        })?,
    };
    let t = &scene.time;
    if t.dt >= limits.dt_limit {
        p.push(Problem::new(
            "time.dt",
            format!(
                "{} s is not below the 3D stability limit 2/ω_max = {:.6e} s (ω_max = {:.6e} rad/s, the ISC maximum over the 3D Brillouin zone)",
                num(t.dt),
                limits.dt_limit,
                limits.omega_max
            ),
        ));
    }
    let steps = (t.duration / t.dt).round() as usize;
    let sources = place_sources(&scene, &lattice, &mut p);
    let probes = place_probes(&scene, &lattice, &mut p);
    let loads: Vec<PlannedLoad3> = scene
        .load
        .iter()
        .map(|l| {
            let (blocks, shares) = match (l.edge, l.face) {
                (Some(edge), _) => {
                    let plane = edge_blocks(&lattice.plane, edge);
                    let blocks: Vec<usize> = (0..lattice.leaves)
                        .flat_map(|leaf| plane.iter().map(move |&b| (leaf, b)))
                        .map(|(leaf, b)| lattice.in_leaf(leaf, b))
                        .collect();
                    let n = blocks.len().max(1) as f64;
                    let shares = vec![1.0 / n; blocks.len()];
                    (blocks, shares)
                }
                (None, Some(face)) => face_blocks(&lattice, face == Face::Front),
                // Reported by the check.
                (None, None) => (Vec::new(), Vec::new()),
            };
            PlannedLoad3 {
                blocks,
                shares,
                total: l.force_xyz(),
                mode: l.mode,
                start_static: l.mode == LoadMode::Released || l.start_static.unwrap_or(true),
            }
        })
        .collect();
    let kind_names: Vec<String> = match &model {
        Model3::One(_) => Vec::new(),
        Model3::Cell(cell) => cell.blocks.iter().map(|b| b.name.clone()).collect(),
    };
    let strips = place_strips(
        &scene,
        &lattice,
        &kind_names,
        &sources,
        (t.dt, steps),
        &mut p,
    );
    if !p.is_empty() {
        return Err(fail(p));
    }
    let snapshots = place_snapshots(&scene, &lattice, t.dt, steps);
    let mut fronts = Vec::new();
    if snapshots.iter().any(|s| s.fronts) {
        for s in sources.iter().filter(|s| !s.component.in_plane()) {
            let c = |k: usize| {
                s.blocks
                    .iter()
                    .map(|&b| [lattice.x[b], lattice.y[b]][k])
                    .sum::<f64>()
                    / s.blocks.len() as f64
            };
            let omega = s.pulse.omega;
            let front = flexural_velocities(&disp, omega, FRONT_DIRECTIONS).and_then(|a| {
                Ok(FlexuralFront {
                    centre: [c(0), c(1)],
                    omega,
                    at_omega: a,
                    at_half: flexural_velocities(&disp, 0.5 * omega, FRONT_DIRECTIONS)?,
                })
            });
            fronts.push(front.map_err(|e| {
                fail(vec![Problem::new(
                    "output.snapshot",
                    format!("cannot predict the flexural front: {e}"),
                )])
            })?);
        }
    }
    Ok(Plan3 {
        file: file.to_path_buf(),
        energy_every: scene.output.energy_every,
        packing: name,
        params,
        material: m,
        lattice,
        limits,
        dt: t.dt,
        steps,
        sources,
        probes,
        snapshots,
        strips,
        fronts,
        zetas: values.zetas,
        damped,
        omega_rotation,
        active_region: scene.time.active_region,
        loads,
        body: scene
            .body
            .map(|b| (b.acceleration, b.start_static.unwrap_or(true))),
        margin: values.margin,
        scene,
    })
}

/// Pushes a problem for every part of a scene the 3D simulator does not run yet.
/// The body force's own checks: finite, and a fixed face for its static state.
fn check_body(scene: &SceneFile, p: &mut Vec<Problem>) {
    let Some(b) = scene.body else { return };
    if !b.acceleration.iter().all(|v| v.abs() <= MAX_LOAD) {
        p.push(Problem::new(
            "body.acceleration",
            format!(
                "must be finite numbers of at most {} m/s² in magnitude, got {}",
                num(MAX_LOAD),
                list(&b.acceleration)
            ),
        ));
    }
    let d = &scene.boundary;
    let fixed = [d.left, d.right, d.bottom, d.top].contains(&EdgeKind::Fixed)
        || [d.back, d.front].contains(&Some(EdgeKind::Fixed));
    if b.start_static.unwrap_or(true) && !fixed {
        p.push(Problem::new(
            "body.static",
            "the static state needs at least one fixed face (`boundary.*` = \"fixed\"): a free wall has rigid-body modes",
        ));
    }
}

fn place_sources(scene: &SceneFile, lat: &Lattice3, p: &mut Vec<Problem>) -> Vec<Prescribed> {
    let front = lat.leaves - 1;
    let mut sources: Vec<Prescribed> = Vec::new();
    for (i, s) in scene.source.iter().enumerate() {
        let blocks: Vec<usize> = match (s.at, s.region) {
            (Some(a), None) => lat.nearest(a, front).into_iter().collect(),
            (None, Some(r)) => (0..lat.per_leaf())
                .filter(|&n| {
                    let (x, y) = (lat.plane.x[n], lat.plane.y[n]);
                    x >= r.x[0] && x <= r.x[1] && y >= r.y[0] && y <= r.y[1]
                })
                .map(|n| lat.in_leaf(front, n))
                .collect(),
            _ => Vec::new(),
        };
        let named = p
            .iter()
            .any(|q| q.field.starts_with(&format!("source[{i}]")));
        if blocks.is_empty() && !named {
            p.push(Problem::new(
                format!("source[{i}]"),
                match s.region {
                    Some(r) => format!(
                        "no block centroid lies in the rectangle x {}, y {} m",
                        list(&r.x),
                        list(&r.y)
                    ),
                    None => "no block of the lattice is there".to_string(),
                },
            ));
        }
        for (a, sa) in sources.iter().enumerate() {
            if sa.component == s.component && sa.blocks.iter().any(|n| blocks.contains(n)) {
                p.push(Problem::new(
                    format!("source[{i}]"),
                    format!(
                        "prescribes {} of a block that source[{a}] already prescribes",
                        s.component.name()
                    ),
                ));
            }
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
    sources
}

/// The strips on the wall's front face (the front leaf; of a cell, the kinds not behind
/// others, [`super::strips::front_kinds`]), with the strip format's limits checked;
/// `kind_names` are a cell's block names (empty for one block per cell).
fn place_strips(
    scene: &SceneFile,
    lat: &Lattice3,
    kind_names: &[String],
    sources: &[Prescribed],
    time: (f64, usize),
    p: &mut Vec<Problem>,
) -> Vec<PlannedStrip> {
    let front = lat.leaves - 1;
    let keep = super::strips::front_kinds(lat);
    let kind_of = |n: usize| lat.row_of_block(n).kind;
    let names = (!kind_names.is_empty()).then_some((kind_names, &kind_of as &dyn Fn(usize) -> u16));
    let mut strips = Vec::new();
    for (i, s) in scene.output.strip.iter().enumerate() {
        let through = s.through.or_else(|| {
            sources
                .first()
                .and_then(|src| src.blocks.first())
                .map(|&n| [lat.x[n], lat.y[n]])
        });
        let Some(through) = through else { continue };
        let (plane, kind) =
            lat.plane
                .strip_line_among(through, s.direction == Direction::Horizontal, &keep);
        let blocks = plane.iter().map(|&b| lat.in_leaf(front, b)).collect();
        strips.push(plan_strip(i, s, (blocks, kind), names, time, 6, p));
    }
    strips
}

/// Directions of ξ on a predicted front.
const FRONT_DIRECTIONS: usize = 360;

fn place_snapshots(
    scene: &SceneFile,
    lat: &Lattice3,
    dt: f64,
    steps: usize,
) -> Vec<PlannedSnapshot> {
    let d = &scene.domain;
    let default_cells = |h: f64, len: f64| ((len / h).round() as usize).clamp(2, 2000);
    scene
        .output
        .snapshot
        .iter()
        .map(|s| {
            let step = ((s.time / dt).round() as usize).min(steps);
            PlannedSnapshot {
                step,
                time: step as f64 * dt,
                field: s.field,
                cells: s.cells.unwrap_or([
                    default_cells(lat.half[0], d.width),
                    default_cells(lat.half[1], d.height),
                ]),
                fronts: s.fronts,
            }
        })
        .collect()
}

fn place_probes(scene: &SceneFile, lat: &Lattice3, p: &mut Vec<Problem>) -> Vec<PlannedProbe> {
    let front = lat.leaves - 1;
    let mut probes = Vec::new();
    for (i, pr) in scene.output.probe.iter().enumerate() {
        match lat.nearest(pr.at, front) {
            Some(block) => probes.push(PlannedProbe {
                name: pr.name.clone(),
                block,
                every: pr.every.unwrap_or(1),
            }),
            None if !p.iter().any(|q| q.field == format!("output.probe[{i}].at")) => {
                p.push(Problem::new(
                    format!("output.probe[{i}].at"),
                    "no block of the lattice is near this point",
                ))
            }
            None => {}
        }
    }
    probes
}

/// The blocks showing on the wall's front (or back) face — of the front (back) leaf, the kinds
/// of block not covered by another at the same plane position ([`super::strips::face_kinds`])
/// — and each one's share of the face's area (summing to 1), as a uniform pressure loads them.
fn face_blocks(lat: &Lattice3, front: bool) -> (Vec<usize>, Vec<f64>) {
    let keep = super::strips::face_kinds(lat, front);
    let leaf = if front { lat.leaves - 1 } else { 0 };
    let mut blocks = Vec::new();
    let mut areas = Vec::new();
    for row in lat.plane.rows.iter().filter(|r| keep[usize::from(r.kind)]) {
        let area = lat.plane.kinds[usize::from(row.kind)].area();
        for b in row.start..row.start + row.len {
            blocks.push(lat.in_leaf(leaf, b));
            areas.push(area);
        }
    }
    let sum: f64 = areas.iter().sum();
    (blocks, areas.iter().map(|a| a / sum).collect())
}
