//! Building the model of a checked scene: the packing with its parameters, the discrete
//! blocks (one block per cell) or the numeric cell (several), the lattice over the domain and
//! the limits (stability limit and fastest group velocity from ISC: the one-block dispersion
//! engine or the general Bloch engine), and the time step against that limit.

use super::error::{LatticeError, Problem};
use super::estimate::{Estimate, available_memory};
use super::lattice::{Boundary, Extent, Lattice};
use super::limits::Limits;
use super::packing::{ScenePacking, outlines};
use super::scene::SceneFile;
use crate::check::Resolver;
use continuumnize_runtime::AnyPacking;
use continuumnize_runtime::bond::BondDispersion;
use continuumnize_runtime::dispersion::Dispersion;
use continuumnize_runtime::packing::{Material, Params};
use std::path::Path;

/// The model a scene runs on.
pub struct Model {
    /// The packing with its evaluated model.
    pub packing: ScenePacking,
    /// Its parameters.
    pub params: Params,
    /// The lattice.
    pub lattice: Lattice,
    /// ω_max, stability limit, fastest group velocity.
    pub limits: Limits,
    /// Time step, s.
    pub dt: f64,
    /// Number of steps.
    pub steps: usize,
}

/// Builds the model of `scene` (packing files relative to `dir`) of material `m`. A time step
/// that is not below the stability limit is pushed onto `p`; when the model cannot be built the
/// error holds every problem to report (those of `p` so far, or the one that stopped it).
pub fn build(
    scene: &SceneFile,
    dir: &Path,
    resolve: Resolver<'_>,
    m: &Material,
    p: &mut Vec<Problem>,
) -> Result<Model, Vec<Problem>> {
    let d = &scene.domain;
    let t = &scene.time;
    let packing = match resolve(&scene.packing.name, dir) {
        Ok(pk) => Some(pk),
        Err(e) => {
            p.push(Problem::new("packing.name", e));
            None
        }
    };
    let Some(packing) = packing else {
        return Err(std::mem::take(p));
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
        return Err(std::mem::take(p));
    }
    let evaluated = match packing {
        AnyPacking::Block(pk) => {
            pk.checked_discrete(&params, m)
                .map(|discrete| ScenePacking::One {
                    packing: pk,
                    discrete,
                })
        }
        AnyPacking::Cell(pk) => pk.cell(&params, m).map(|cell| ScenePacking::Cell {
            outlines: outlines(&pk, &params, m),
            packing: pk,
            cell,
        }),
    };
    let packing = match evaluated {
        Ok(pk) => pk,
        Err(e) => {
            p.extend(packing_problems(&e, scene.material.is_some()));
            return Err(std::mem::take(p));
        }
    };
    let boundary = Boundary {
        left: scene.boundary.left,
        right: scene.boundary.right,
        bottom: scene.boundary.bottom,
        top: scene.boundary.top,
    };
    let anchor = d.anchor.unwrap_or([0.5 * d.width, 0.5 * d.height]);
    // Before allocating anything per block: will the run fit in memory?
    let est = area_estimate(scene, &packing, &params);
    if let Some(avail) = available_memory()
        && est.bytes > avail
    {
        return Err(vec![Problem::new(
            "domain",
            format!(
                "{} m × {} m holds about {:.3e} blocks, which need about {} of memory; {} is available ({}). Use a smaller domain or larger blocks",
                crate::check::num(d.width),
                crate::check::num(d.height),
                est.blocks,
                super::estimate::bytes(est.bytes),
                super::estimate::bytes(avail),
                "MemAvailable in /proc/meminfo"
            ),
        )]);
    }
    let lattice = match packing.lattice(
        &params,
        Extent::Rect {
            width: d.width,
            height: d.height,
            anchor,
            boundary,
        },
    ) {
        Ok(l) => l,
        Err(e @ LatticeError::Empty { .. }) => {
            return Err(vec![Problem::new("domain", e.to_string())]);
        }
        Err(e) => return Err(vec![Problem::new("packing.name", e.to_string())]),
    };
    let limits = match &packing {
        ScenePacking::One { packing: pk, .. } => {
            let disp = match Dispersion::new(pk.as_ref(), &params, m) {
                Ok(dd) => dd,
                Err(e) => return Err(vec![Problem::new("packing", e.to_string())]),
            };
            Limits::of(&lattice, &disp).map_err(|e| e.to_string())
        }
        ScenePacking::Cell { cell, .. } => {
            let disp = match BondDispersion::new(cell.clone()) {
                Ok(dd) => dd,
                Err(e) => return Err(vec![Problem::new("packing", e.to_string())]),
            };
            Limits::of_cell(&lattice, &disp).map_err(|e| e.to_string())
        }
    };
    let limits = match limits {
        Ok(l) => l,
        Err(e) => {
            return Err(vec![Problem::new(
                "packing",
                format!("cannot compute the stability limit: {e}"),
            )]);
        }
    };
    if t.dt >= limits.dt_limit {
        p.push(Problem::new(
            "time.dt",
            format!(
                "{} s is not below the stability limit 2/ω_max = {:.6e} s (ω_max = {:.6e} rad/s, the ISC maximum over the Brillouin zone)",
                crate::check::num(t.dt),
                limits.dt_limit,
                limits.omega_max
            ),
        ));
    }
    let dt = t.dt;
    let steps = (t.duration / dt).round() as usize;
    Ok(Model {
        packing,
        params,
        lattice,
        limits,
        dt,
        steps,
    })
}

/// Whether a scene solves a static state first (a released load, or one that starts static).
pub fn solves_static(scene: &SceneFile) -> bool {
    scene
        .load
        .iter()
        .any(|l| l.mode == super::scene::LoadMode::Released || l.start_static.unwrap_or(true))
}

/// The cost of a scene estimated from its domain's area and the block size (blocks ≈ area ÷
/// block area), before the lattice exists.
pub fn area_estimate(scene: &SceneFile, packing: &ScenePacking, params: &Params) -> Estimate {
    let block = packing.block_area(params);
    let d = &scene.domain;
    let blocks = if block > 0.0 {
        d.width * d.height / block
    } else {
        0.0
    };
    let steps = (scene.time.duration / scene.time.dt).round() as usize;
    Estimate::new(blocks, steps, solves_static(scene), 0.0)
}

/// The problems of a packing that cannot be evaluated at the scene's parameters and material:
/// a material constant under `material.<name>`; a joint stiffness out of range under
/// `material` where the scene gives one (its k and h scale the joint), else under
/// `packing.name` (the packing's own joint is out of range at the default material); any
/// other line of the packing's message under `packing.params` (a geometry check lists
/// several).
pub(crate) fn packing_problems(
    e: &continuumnize_runtime::PackingError,
    material_given: bool,
) -> Vec<Problem> {
    use continuumnize_runtime::PackingError::{Geometry, Material, MaterialRange};
    match e {
        Material { name, .. } | MaterialRange { name, .. } => {
            vec![Problem::new(format!("material.{name}"), e.to_string())]
        }
        Geometry(v) => v
            .0
            .iter()
            .flat_map(|v| {
                let field = if v.place.field != continuumnize_runtime::spec::FieldName::Stiffness {
                    "packing.params"
                } else if material_given {
                    "material"
                } else {
                    "packing.name"
                };
                let text = v.to_string();
                text.lines()
                    .map(|l| Problem::new(field, l))
                    .collect::<Vec<_>>()
            })
            .collect(),
        _ => e
            .to_string()
            .lines()
            .map(|l| Problem::new("packing.params", l))
            .collect(),
    }
}
