//! Strips for the double FFT, recorded in the shared strip format of [`continuumnize_formats::strips`]
//! (`strip-NAME.json` header + `strip-NAME.f64` little-endian f64, time-major
//! value(time, block, component) with components u1, u2, θ3): one source of truth for the files
//! the simulator's recorders write and the analysis reads, whichever RBSM code wrote them.
//! This module builds the strips in memory; writing them is a recorder's business.
//!
//! A horizontal strip is the row of blocks through the point; a vertical strip is one block per
//! row, the one containing (x, y_row) — for the running bond its centroids zig-zag by ±a1/2
//! (recorded in `centroids`), while `positions` (y) are evenly spaced by 2a2.
//!
//! With several kinds of block per cell the header also names every block's kind (`kinds`, the
//! cell's block names) and says in `notes.sampling` what the strip samples: every block of the
//! line when they are evenly spaced along it (a Flemish course: stretcher, header, stretcher, …
//! at the constant step a1 + a3), else only the blocks of the kind nearest the strip point, which
//! repeat at a lattice period ([`crate::lattice::Lattice::strip_line`]).

use crate::check::{Plan, PlannedStrip};
use crate::fields::Dofs;
use crate::source::Prescribed;
use continuumnize_formats::strips::{Direction, Strip, StripHeader};
use continuumnize_runtime::packing::{Material, Params};
use std::collections::BTreeMap;
use std::path::Path;

/// An empty strip for `s`, ready to receive samples.
pub fn start(plan: &Plan, s: &PlannedStrip) -> Strip {
    let lat = &plan.lattice;
    let mut strip = empty(
        &Recording {
            file: &plan.file,
            packing: &plan.scene.packing.name,
            params: &plan.params,
            material: plan.material,
            dt: plan.dt,
            steps: plan.steps,
            source: plan.sources.first(),
            centroids: (&lat.x, &lat.y),
            half: lat.half,
        },
        s,
        &["u1", "u2", "theta3"],
    );
    strip.header.notes = s
        .sampling
        .as_ref()
        .map(|t| serde_json::json!({ "sampling": t }));
    strip
}

/// What a strip's header takes from a plan of either dimension.
pub struct Recording<'a> {
    /// The scene file (a packing file is named relative to it).
    pub file: &'a Path,
    /// The packing's name as the scene gives it.
    pub packing: &'a str,
    /// The packing's parameters.
    pub params: &'a Params,
    /// The material.
    pub material: Material,
    /// Time step, s.
    pub dt: f64,
    /// Steps of the run.
    pub steps: usize,
    /// The first source, if any.
    pub source: Option<&'a Prescribed>,
    /// Block centroids x and y, m (by flat index).
    pub centroids: (&'a [f64], &'a [f64]),
    /// The blocks' half-sizes along x and y, m.
    pub half: [f64; 2],
}

/// An empty strip for `s` recording `components` of each block: positions and centroids, the
/// packing (a file by its absolute path), parameters, material, time step and source.
pub fn empty(r: &Recording<'_>, s: &PlannedStrip, components: &[&str]) -> Strip {
    let horizontal = s.direction == Direction::Horizontal;
    let (x, y) = r.centroids;
    let centroids: Vec<[f64; 2]> = s.blocks.iter().map(|&b| [x[b], y[b]]).collect();
    let positions = centroids
        .iter()
        .map(|p| if horizontal { p[0] } else { p[1] })
        .collect();
    let samples = (r.steps.saturating_sub(s.start_step)) / s.every + 1;
    // A packing file is named relative to the scene; the header needs it relative to itself,
    // so it gets the absolute path.
    let name = r.packing;
    let dir = r.file.parent().unwrap_or(Path::new("."));
    let packing = if dir.join(name).is_file() {
        std::fs::canonicalize(dir.join(name)).map_or(name.to_string(), |p| p.display().to_string())
    } else {
        name.to_string()
    };
    let params: BTreeMap<String, f64> = r.params.pairs().into_iter().collect();
    let mut h = StripHeader::new(
        &s.name,
        &packing,
        params,
        r.material,
        s.direction,
        positions,
        0,
        s.every as f64 * r.dt,
        s.start_step as f64 * r.dt,
        components,
    );
    h.centroids = Some(centroids);
    h.kinds = s.kinds.clone();
    h.a = Some(if horizontal { r.half[0] } else { r.half[1] });
    h.source = r.source.map(|src| {
        serde_json::json!({ "component": src.component.name(), "omega": src.pulse.omega, "amplitude": src.pulse.amplitude })
    });
    Strip {
        header: h,
        data: Vec::with_capacity(samples * s.blocks.len() * components.len()),
    }
}

/// Appends one sample of u1, u2, θ3 of the strip's blocks.
pub fn record(strip: &mut Strip, s: &PlannedStrip, u: &Dofs) {
    for &b in &s.blocks {
        strip.data.extend_from_slice(&[u.u1[b], u.u2[b], u.th[b]]);
    }
    strip.header.n_times += 1;
}
