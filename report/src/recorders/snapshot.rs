//! Field snapshots rasterised to a grid of cells over the domain: each cell takes the value of
//! the block that contains its centre (cells outside every block — the toothed sides of a
//! running-bond wall — are grey in the PNG and 0 with `inside` = 0 in the .vti).
//!
//! PNG: a colour map of |u| (m), |θ3| (rad), u1 or u2, with the predicted p and s fronts (white
//! solid and dashed curves, see [`continuumnize_rbsm::fronts`]). VTK: `snapshot-….vti` with cell arrays
//! `u1`, `u2`, `theta3`, `translation` (|u|) and `inside`.

use crate::ReportError;
use crate::plot::{ColorMap, LineStyle, PlotError, Series, WHITE_COLOR, color_map};
use crate::vti;
use continuumnize_rbsm::active::Origin;
use continuumnize_rbsm::check::{Plan, PlannedSnapshot};
use continuumnize_rbsm::fields::Dofs;
use continuumnize_rbsm::fronts;
use continuumnize_rbsm::lattice::Lattice;
use continuumnize_rbsm::observe::{Observer, ObserverError, SnapshotDue};
use continuumnize_rbsm::scene::Field;
use continuumnize_runtime::label::Label;
use std::path::{Path, PathBuf};

/// The block under each cell of a grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Raster {
    /// Cells along x and y.
    pub cells: [usize; 2],
    /// Cell size, m.
    pub spacing: [f64; 2],
    /// Block index of every cell (row-major, row 0 at y = 0), `u32::MAX` outside.
    pub block: Vec<u32>,
}

impl Raster {
    /// The grid of `cells` over the lattice's domain.
    pub fn new(lat: &Lattice, cells: [usize; 2]) -> Self {
        Self::among(lat, cells, &[])
    }

    /// [`Raster::new`] showing only the kinds of block `keep` marks (empty: every kind): a 3D
    /// cell's front face.
    pub fn among(lat: &Lattice, cells: [usize; 2], keep: &[bool]) -> Self {
        let size = lat.size();
        let spacing = [size[0] / cells[0] as f64, size[1] / cells[1] as f64];
        let mut block = Vec::with_capacity(cells[0] * cells[1]);
        for j in 0..cells[1] {
            for i in 0..cells[0] {
                let p = [(i as f64 + 0.5) * spacing[0], (j as f64 + 0.5) * spacing[1]];
                block.push(lat.block_at_among(p, keep).map_or(u32::MAX, |n| n as u32));
            }
        }
        Raster {
            cells,
            spacing,
            block,
        }
    }

    /// The value of `field` in every cell, `outside` where there is no block.
    pub fn values(&self, u: &Dofs, field: Field, outside: f64) -> Vec<f64> {
        self.block
            .iter()
            .map(|&b| {
                if b == u32::MAX {
                    return outside;
                }
                let n = b as usize;
                match field {
                    Field::Translation => u.u1[n].hypot(u.u2[n]),
                    Field::Rotation => u.th[n].abs(),
                    Field::U1 => u.u1[n],
                    Field::U2 => u.u2[n],
                    Field::U3 => {
                        unreachable!("u3 snapshots are refused on 2D packings by the check")
                    }
                }
            })
            .collect()
    }
}

/// Colour-bar label of a field.
pub fn field_label(field: Field) -> &'static str {
    match field {
        Field::Translation => "|u| (m)",
        Field::Rotation => "|θ3| (rad)",
        Field::U1 => "u1 (m)",
        Field::U2 => "u2 (m)",
        Field::U3 => "u3 (m)",
    }
}

/// Writes the PNG of one snapshot with overlay curves.
pub fn write_png(
    path: &Path,
    lat: &Lattice,
    raster: &Raster,
    u: &Dofs,
    field: Field,
    title: &str,
    overlays: Vec<Series>,
) -> Result<(), PlotError> {
    let size = lat.size();
    let values = raster.values(u, field, f64::NAN);
    let aspect = size[1] / size[0];
    let width = 1100u32;
    // The frame's share of the width: less the colour bar and an outside legend.
    let frame_w = width as f64
        - if overlays.iter().any(|o| !o.label.is_empty()) {
            400.0
        } else {
            250.0
        };
    let height = (frame_w * aspect + 150.0).clamp(300.0, 2400.0) as u32;
    let map = ColorMap {
        title: title.to_string(),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        nx: raster.cells[0],
        ny: raster.cells[1],
        values,
        x_range: (0.0, size[0]),
        y_range: (0.0, size[1]),
        value_range: None,
        log_scale: false,
        colorbar_label: field_label(field).into(),
        overlays,
        equal_aspect: true,
        size: (width, height),
    };
    color_map(path, &map)
}

/// Writes the .vti of one snapshot.
pub fn write_vti(
    path: &Path,
    raster: &Raster,
    u: &Dofs,
    time: f64,
) -> Result<(), continuumnize_formats::output::OutputError> {
    let u1 = raster.values(u, Field::U1, 0.0);
    let u2 = raster.values(u, Field::U2, 0.0);
    let th: Vec<f64> = raster
        .block
        .iter()
        .map(|&b| if b == u32::MAX { 0.0 } else { u.th[b as usize] })
        .collect();
    let mag = raster.values(u, Field::Translation, 0.0);
    let inside: Vec<f64> = raster
        .block
        .iter()
        .map(|&b| if b == u32::MAX { 0.0 } else { 1.0 })
        .collect();
    vti::write(
        path,
        &vti::Image {
            cells: raster.cells,
            origin: [0.0, 0.0],
            spacing: raster.spacing,
            time,
            arrays: vec![
                ("translation", &mag),
                ("u1", &u1),
                ("u2", &u2),
                ("theta3", &th),
                ("inside", &inside),
            ],
        },
    )
}

/// `<t>ms` with four decimals, as in the output file names.
pub fn time_label(t: f64) -> String {
    format!("{:.4}ms", t * 1e3)
}

/// Writes snapshots, keeping the rasters of the grids used so far.
#[derive(Default)]
pub struct SnapshotWriter {
    rasters: Vec<Raster>,
}

impl SnapshotWriter {
    /// No raster yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Writes `snapshot-<t>ms-<field>.png` (with the predicted fronts of every source) and
    /// `.vti` of `u` at time `t` into `dir`.
    pub fn write(
        &mut self,
        plan: &Plan,
        snap: &PlannedSnapshot,
        t: f64,
        u: &Dofs,
        dir: &Path,
    ) -> Result<(), ReportError> {
        let lat = &plan.lattice;
        let i = match self.rasters.iter().position(|r| r.cells == snap.cells) {
            Some(i) => i,
            None => {
                self.rasters.push(Raster::new(lat, snap.cells));
                self.rasters.len() - 1
            }
        };
        let raster = &self.rasters[i];
        let mut overlays = Vec::new();
        if snap.fronts && t > 0.0 {
            for o in plan.sources.iter().map(|s| Origin::of(lat, &s.blocks)) {
                for (label, style, name) in [
                    (Label::P, LineStyle::Solid, "p front"),
                    (Label::S, LineStyle::Dashed, "s front"),
                ] {
                    let pts = fronts::wave_surface(&plan.packing, o.centre, t, label, 720);
                    let name = if overlays.len() < 2 { name } else { "" };
                    overlays.push(Series::new(name, WHITE_COLOR, style, pts));
                }
            }
        }
        let stem = format!("snapshot-{}-{}", time_label(t), snap.field.name());
        let name = plan
            .scene
            .title
            .clone()
            .unwrap_or_else(|| plan.packing.name().to_string());
        let title = format!("{name} at t = {:.3} ms", t * 1e3);
        write_png(
            &dir.join(format!("{stem}.png")),
            lat,
            raster,
            u,
            snap.field,
            &title,
            overlays,
        )?;
        write_vti(&dir.join(format!("{stem}.vti")), raster, u, t)?;
        Ok(())
    }
}

/// Writes every snapshot of a run of `plan` into a directory as it falls due.
pub struct SnapshotRecorder<'p> {
    plan: &'p Plan,
    dir: PathBuf,
    writer: SnapshotWriter,
}

impl<'p> SnapshotRecorder<'p> {
    /// A recorder for runs of `plan`, writing into `dir`.
    pub fn new(plan: &'p Plan, dir: &Path) -> Self {
        SnapshotRecorder {
            plan,
            dir: dir.to_path_buf(),
            writer: SnapshotWriter::new(),
        }
    }
}

impl Observer for SnapshotRecorder<'_> {
    fn snapshot(&mut self, s: &SnapshotDue<'_>) -> Result<(), ObserverError> {
        self.writer
            .write(self.plan, s.snapshot, s.t, s.u, &self.dir)?;
        Ok(())
    }
}
