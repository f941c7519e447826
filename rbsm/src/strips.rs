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
use continuumnize_formats::strips::{Direction, Strip, StripHeader};
use std::collections::BTreeMap;
use std::path::Path;

/// An empty strip for `s`, ready to receive samples.
pub fn start(plan: &Plan, s: &PlannedStrip) -> Strip {
    let lat = &plan.lattice;
    let horizontal = s.direction == Direction::Horizontal;
    let centroids: Vec<[f64; 2]> = s.blocks.iter().map(|&b| [lat.x[b], lat.y[b]]).collect();
    let positions = centroids
        .iter()
        .map(|p| if horizontal { p[0] } else { p[1] })
        .collect();
    let samples = (plan.steps.saturating_sub(s.start_step)) / s.every + 1;
    // A packing file is named relative to the scene; the header needs it relative to itself,
    // so it gets the absolute path.
    let name = &plan.scene.packing.name;
    let dir = plan.file.parent().unwrap_or(Path::new("."));
    let packing = if dir.join(name).is_file() {
        std::fs::canonicalize(dir.join(name)).map_or(name.clone(), |p| p.display().to_string())
    } else {
        name.clone()
    };
    let params: BTreeMap<String, f64> = plan.params.pairs().into_iter().collect();
    let mut h = StripHeader::new(
        &s.name,
        &packing,
        params,
        plan.material,
        s.direction,
        positions,
        0,
        s.every as f64 * plan.dt,
        s.start_step as f64 * plan.dt,
        &["u1", "u2", "theta3"],
    );
    h.centroids = Some(centroids);
    h.kinds = s.kinds.clone();
    h.notes = s
        .sampling
        .as_ref()
        .map(|t| serde_json::json!({ "sampling": t }));
    h.a = Some(if horizontal { lat.half[0] } else { lat.half[1] });
    h.source = plan.sources.first().map(|src| {
        serde_json::json!({ "component": src.component.name(), "omega": src.pulse.omega, "amplitude": src.pulse.amplitude })
    });
    Strip {
        header: h,
        data: Vec::with_capacity(samples * s.blocks.len() * 3),
    }
}

/// Appends one sample of u1, u2, θ3 of the strip's blocks.
pub fn record(strip: &mut Strip, s: &PlannedStrip, u: &Dofs) {
    for &b in &s.blocks {
        strip.data.extend_from_slice(&[u.u1[b], u.u2[b], u.th[b]]);
    }
    strip.header.n_times += 1;
}
