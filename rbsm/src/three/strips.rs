//! Strips of a 3D run for the double FFT, in the shared strip format
//! ([`continuumnize_formats::strips`]) with all six components u1, u2, u3, θ1, θ2, θ3: the
//! blocks of the front leaf on the line through the strip's point, chosen as in 2D
//! ([`crate::lattice::Lattice::strip_line`] on the leaf's plane layout). Of a cell, the strip
//! records the wall's front face: the kinds of block behind another at the same position in
//! the plane (a back stretcher behind the front one) are left out ([`front_kinds`]), and the
//! header names every block's kind as in 2D. The analysis reads the
//! packing from the header and compares the ridges with its 3D branches (p, s, the flexural f,
//! the rotations).

use super::check::Plan3;
use super::fields::{Dofs6, NAMES};
use super::lattice::Lattice3;
use crate::check::PlannedStrip;
use crate::strips::Recording;
use continuumnize_formats::strips::Strip;

/// An empty strip for `s`, ready to receive samples.
pub fn start(plan: &Plan3, s: &PlannedStrip) -> Strip {
    let lat = &plan.lattice;
    let mut strip = crate::strips::empty(
        &Recording {
            file: &plan.file,
            packing: &plan.scene.packing.name,
            params: &plan.params,
            material: plan.material,
            dt: plan.dt,
            steps: plan.steps,
            source: plan.sources.first(),
            centroids: (&lat.x, &lat.y),
            half: [lat.half[0], lat.half[1]],
        },
        s,
        &NAMES,
    );
    let mut notes = serde_json::json!({
        "leaf": format!("the front leaf ({} of {})", lat.leaves, lat.leaves),
    });
    if let Some(t) = &s.sampling {
        notes["sampling"] = serde_json::json!(format!("{t}; on the front face"));
    }
    strip.header.notes = Some(notes);
    strip
}

/// Appends one sample of the six DOFs of the strip's blocks.
pub fn record(strip: &mut Strip, s: &PlannedStrip, u: &Dofs6) {
    for &b in &s.blocks {
        strip.data.extend_from_slice(&u.block(b));
    }
    strip.header.n_times += 1;
}

/// Which of the lattice's kinds of block show on the wall's front face: all but those behind
/// another kind at the same position in the wall plane (a larger z). One entry per kind.
pub fn front_kinds(lat: &Lattice3) -> Vec<bool> {
    face_kinds(lat, true)
}

/// Which of the lattice's kinds of block show on the wall's front face (`front`) or back face:
/// all but those covered by another kind at the same position in the wall plane (at a larger
/// z for the front, a smaller one for the back). One entry per kind.
pub fn face_kinds(lat: &Lattice3, front: bool) -> Vec<bool> {
    let kinds = &lat.plane.kinds;
    let z_of = |k: usize| {
        lat.plane
            .rows
            .iter()
            .find(|r| usize::from(r.kind) == k && r.len > 0)
            .map(|r| lat.z[r.start])
    };
    let z: Vec<Option<f64>> = (0..kinds.len()).map(z_of).collect();
    let tol = 1e-9 * lat.half[0].hypot(lat.half[1]);
    (0..kinds.len())
        .map(|k| {
            !(0..kinds.len()).any(|j| {
                let (a, b) = (kinds[j].offset, kinds[k].offset);
                j != k
                    && (a[0] - b[0]).abs() <= tol
                    && (a[1] - b[1]).abs() <= tol
                    && matches!((z[j], z[k]), (Some(zj), Some(zk)) if (zj > zk) == front && zj != zk)
            })
        })
        .collect()
}
