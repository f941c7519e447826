//! The files of a 3D run ([`continuumnize_rbsm::three`]), written atomically at its end:
//!
//! - `summary.json`: the run's [`Summary3`] (keys shared with 2D mean the same; 3D adds
//!   `dofs_per_block` and `leaves`);
//! - `energy.csv`: `t,kinetic,potential,total,work,modified_total,dissipated,px,py,pz,lx,ly,lz` — as in 2D
//!   (J), the linear momentum (N·s) and the angular momentum vector about the origin
//!   Σ m x × v + J ω (kg·m²/s), with the origin at the wall's lower-left corner, mid-thickness;
//! - `probe-NAME.csv`: `t,x,y,z` then the six DOFs `u1,u2,u3,theta1,theta2,theta3` (m, rad),
//!   their velocities `v1,v2,v3,omega1,omega2,omega3` (m/s, rad/s) and accelerations
//!   `a1,a2,a3,alpha1,alpha2,alpha3` (m/s², rad/s²), exactly the integrator's;
//! - snapshots of the front face, PNG and VTK ([`Snapshots3`]), as they fall due.

use super::snapshot::{Raster, time_label};
use crate::ReportError;
use crate::plot::{ColorMap, LineStyle, Series, WHITE_COLOR, color_map};
use crate::vti;
use continuumnize_formats::output::{CsvRows, OutputError, write_atomic};
use continuumnize_rbsm::check::PlannedSnapshot;
use continuumnize_rbsm::scene::Field;
use continuumnize_rbsm::three::Dofs6;
use continuumnize_rbsm::three::check::Plan3;
use continuumnize_rbsm::three::fields::NAMES;
use continuumnize_rbsm::three::run::{ProbeSeries3, RunResult3, Summary3};
use std::path::{Path, PathBuf};

/// One line of a 3D probe file.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct ProbeRow3 {
    /// t_n, s.
    pub t: f64,
    /// Centroid x, m.
    pub x: f64,
    /// Centroid y, m.
    pub y: f64,
    /// Centroid z, m.
    pub z: f64,
    /// u1, m.
    pub u1: f64,
    /// u2, m.
    pub u2: f64,
    /// u3, m.
    pub u3: f64,
    /// θ1, rad.
    pub theta1: f64,
    /// θ2, rad.
    pub theta2: f64,
    /// θ3, rad.
    pub theta3: f64,
    /// v1, m/s.
    pub v1: f64,
    /// v2, m/s.
    pub v2: f64,
    /// v3, m/s.
    pub v3: f64,
    /// ω1, rad/s.
    pub omega1: f64,
    /// ω2, rad/s.
    pub omega2: f64,
    /// ω3, rad/s.
    pub omega3: f64,
    /// a1, m/s².
    pub a1: f64,
    /// a2, m/s².
    pub a2: f64,
    /// a3, m/s².
    pub a3: f64,
    /// α1, rad/s².
    pub alpha1: f64,
    /// α2, rad/s².
    pub alpha2: f64,
    /// α3, rad/s².
    pub alpha3: f64,
}

/// A probe's series as a table.
pub fn probe_table(p: &ProbeSeries3) -> Result<CsvRows<ProbeRow3>, OutputError> {
    CsvRows::from_rows((0..p.t.len()).map(|k| {
        let (u, v, a) = (p.u[k], p.v[k], p.a[k]);
        ProbeRow3 {
            t: p.t[k],
            x: p.at[0],
            y: p.at[1],
            z: p.at[2],
            u1: u[0],
            u2: u[1],
            u3: u[2],
            theta1: u[3],
            theta2: u[4],
            theta3: u[5],
            v1: v[0],
            v2: v[1],
            v3: v[2],
            omega1: v[3],
            omega2: v[4],
            omega3: v[5],
            a1: a[0],
            a2: a[1],
            a3: a[2],
            alpha1: a[3],
            alpha2: a[4],
            alpha3: a[5],
        }
    }))
}

/// The summary as written to `summary.json`.
pub fn summary_json(summary: &Summary3) -> String {
    serde_json::to_string_pretty(summary).expect("the summary serialises")
}

/// The snapshots of a run written as they fall due (progress untold).
impl continuumnize_rbsm::three::run::Hooks3 for Snapshots3<'_> {
    fn snapshot(
        &mut self,
        snap: &PlannedSnapshot,
        u: &Dofs6,
    ) -> Result<(), continuumnize_rbsm::ObserverError> {
        Ok(self.write(snap, u)?)
    }
}

/// Writes every file of a 3D run into `dir`: energy.csv (when the scene records energy), the
/// probes, the strips (`strip-NAME.json` + `.f64`, six components), then summary.json.
pub fn write(dir: &Path, run: &RunResult3, energy: bool) -> Result<(), ReportError> {
    if energy {
        CsvRows::from_rows(run.energy.iter().copied())?.write(&dir.join("energy.csv"))?;
    }
    for p in &run.probes {
        probe_table(p)?.write(&dir.join(format!("probe-{}.csv", p.name)))?;
    }
    for s in &run.strips {
        continuumnize_formats::strips::write(dir, &s.header.name, s)?;
    }
    write_atomic(
        &dir.join("summary.json"),
        summary_json(&run.summary).as_bytes(),
    )?;
    Ok(())
}

/// The value of `field` for block `n` of a 3D state.
fn field_value(u: &Dofs6, n: usize, field: Field) -> f64 {
    let c = |k: usize| u.c[k][n];
    match field {
        Field::Translation => (c(0) * c(0) + c(1) * c(1) + c(2) * c(2)).sqrt(),
        Field::Rotation => (c(3) * c(3) + c(4) * c(4) + c(5) * c(5)).sqrt(),
        Field::U1 => c(0),
        Field::U2 => c(1),
        Field::U3 => c(2),
    }
}

/// Colour-bar label of a 3D field.
fn field_label(field: Field) -> &'static str {
    match field {
        Field::Translation => "|u| (m)",
        Field::Rotation => "|θ| (rad)",
        Field::U1 => "u1 (m)",
        Field::U2 => "u2 (m)",
        Field::U3 => "u3 (m)",
    }
}

/// Writes the snapshots of a 3D run as they fall due: the front leaf's face rasterised as in
/// 2D (each cell takes the block containing its centre), `snapshot-<t>ms-<field>.png` with the
/// predicted flexural fronts (white: at the pulse's ω, solid; at ω/2, dashed) and `.vti` with
/// cell arrays `u1, u2, u3, theta1, theta2, theta3`, `translation` (|u|) and `inside`.
pub struct Snapshots3<'p> {
    plan: &'p Plan3,
    dir: PathBuf,
    rasters: Vec<Raster>,
}

impl<'p> Snapshots3<'p> {
    /// A writer for runs of `plan` into `dir`.
    pub fn new(plan: &'p Plan3, dir: &Path) -> Self {
        Snapshots3 {
            plan,
            dir: dir.to_path_buf(),
            rasters: Vec::new(),
        }
    }

    /// Writes the PNG and the .vti of `snap` from the state `u`.
    pub fn write(&mut self, snap: &PlannedSnapshot, u: &Dofs6) -> Result<(), ReportError> {
        let plan = self.plan;
        let lat = &plan.lattice;
        let i = match self.rasters.iter().position(|r| r.cells == snap.cells) {
            Some(i) => i,
            None => {
                let front = continuumnize_rbsm::three::strips::front_kinds(lat);
                self.rasters
                    .push(Raster::among(&lat.plane, snap.cells, &front));
                self.rasters.len() - 1
            }
        };
        let raster = &self.rasters[i];
        let front = lat.leaves - 1;
        let block = |b: u32| (b != u32::MAX).then(|| lat.in_leaf(front, b as usize));
        let values = |field: Field, outside: f64| -> Vec<f64> {
            raster
                .block
                .iter()
                .map(|&b| block(b).map_or(outside, |n| field_value(u, n, field)))
                .collect()
        };
        let t = snap.time;
        let mut overlays = Vec::new();
        if snap.fronts && t > 0.0 {
            for (k, f) in plan.fronts.iter().enumerate() {
                let (fast, slow) = f.at(t);
                let (a, b) = if k == 0 {
                    ("flexural front at ω", "flexural front at ω/2")
                } else {
                    ("", "")
                };
                overlays.push(Series::new(a, WHITE_COLOR, LineStyle::Solid, fast));
                overlays.push(Series::new(b, WHITE_COLOR, LineStyle::Dashed, slow));
            }
        }
        let size = lat.plane.size();
        let width = 1100u32;
        let frame_w = width as f64 - if overlays.is_empty() { 250.0 } else { 400.0 };
        let height = (frame_w * size[1] / size[0] + 150.0).clamp(300.0, 2400.0) as u32;
        let name = plan
            .scene
            .title
            .clone()
            .unwrap_or_else(|| plan.packing.clone());
        let stem = format!("snapshot-{}-{}", time_label(t), snap.field.name());
        color_map(
            &self.dir.join(format!("{stem}.png")),
            &ColorMap {
                title: if lat.leaves > 1 || lat.kinds.len() > 1 {
                    format!("{name} at t = {:.3} ms (front face)", t * 1e3)
                } else {
                    format!("{name} at t = {:.3} ms", t * 1e3)
                },
                x_label: "x (m)".into(),
                y_label: "y (m)".into(),
                nx: raster.cells[0],
                ny: raster.cells[1],
                values: values(snap.field, f64::NAN),
                x_range: (0.0, size[0]),
                y_range: (0.0, size[1]),
                value_range: None,
                log_scale: false,
                colorbar_label: field_label(snap.field).into(),
                overlays,
                equal_aspect: true,
                size: (width, height),
            },
        )?;
        let comps: Vec<Vec<f64>> = (0..6)
            .map(|c| {
                raster
                    .block
                    .iter()
                    .map(|&b| block(b).map_or(0.0, |n| u.c[c][n]))
                    .collect()
            })
            .collect();
        let mag = values(Field::Translation, 0.0);
        let inside: Vec<f64> = raster
            .block
            .iter()
            .map(|&b| if b == u32::MAX { 0.0 } else { 1.0 })
            .collect();
        let mut arrays: Vec<(&str, &[f64])> = vec![("translation", &mag)];
        for (name, c) in NAMES.iter().zip(&comps) {
            arrays.push((name, c));
        }
        arrays.push(("inside", &inside));
        vti::write(
            &self.dir.join(format!("{stem}.vti")),
            &vti::Image {
                cells: raster.cells,
                origin: [0.0, 0.0],
                spacing: raster.spacing,
                time: t,
                arrays,
            },
        )?;
        Ok(())
    }
}
