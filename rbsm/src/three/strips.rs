//! Strips of a 3D run for the double FFT, in the shared strip format
//! ([`continuumnize_formats::strips`]) with all six components u1, u2, u3, θ1, θ2, θ3: the
//! blocks of the front leaf on the line through the strip's point, chosen as in 2D
//! ([`crate::lattice::Lattice::strip_line`] on the leaf's plane layout). The analysis reads the
//! packing from the header and compares the ridges with its 3D branches (p, s, the flexural f,
//! the rotations).

use super::check::Plan3;
use super::fields::{Dofs6, NAMES};
use crate::check::PlannedStrip;
use continuumnize_formats::strips::{Direction, Strip, StripHeader};
use std::collections::BTreeMap;

/// An empty strip for `s`, ready to receive samples.
pub fn start(plan: &Plan3, s: &PlannedStrip) -> Strip {
    let lat = &plan.lattice;
    let horizontal = s.direction == Direction::Horizontal;
    let centroids: Vec<[f64; 2]> = s.blocks.iter().map(|&b| [lat.x[b], lat.y[b]]).collect();
    let positions = centroids
        .iter()
        .map(|p| if horizontal { p[0] } else { p[1] })
        .collect();
    let samples = (plan.steps.saturating_sub(s.start_step)) / s.every + 1;
    let params: BTreeMap<String, f64> = plan.params.pairs().into_iter().collect();
    let mut h = StripHeader::new(
        &s.name,
        &plan.scene.packing.name,
        params,
        plan.material,
        s.direction,
        positions,
        0,
        s.every as f64 * plan.dt,
        s.start_step as f64 * plan.dt,
        &NAMES,
    );
    h.centroids = Some(centroids);
    h.a = Some(if horizontal { lat.half[0] } else { lat.half[1] });
    h.source = plan.sources.first().map(|src| {
        serde_json::json!({ "component": src.component.name(), "omega": src.pulse.omega, "amplitude": src.pulse.amplitude })
    });
    h.notes = Some(serde_json::json!({
        "leaf": format!("the front leaf ({} of {})", lat.leaves, lat.leaves),
    }));
    Strip {
        header: h,
        data: Vec::with_capacity(samples * s.blocks.len() * NAMES.len()),
    }
}

/// Appends one sample of the six DOFs of the strip's blocks.
pub fn record(strip: &mut Strip, s: &PlannedStrip, u: &Dofs6) {
    for &b in &s.blocks {
        strip.data.extend_from_slice(&u.block(b));
    }
    strip.header.n_times += 1;
}
