//! The files of a 3D run ([`continuumnize_rbsm::three`]), written atomically at its end:
//!
//! - `summary.json`: the run's [`Summary3`] (keys shared with 2D mean the same; 3D adds
//!   `dofs_per_block` and `leaves`);
//! - `energy.csv`: `t,kinetic,potential,total,work,modified_total,px,py,pz,lx,ly,lz` — as in 2D
//!   (J), the linear momentum (N·s) and the angular momentum vector about the origin
//!   Σ m x × v + J ω (kg·m²/s), with the origin at the wall's lower-left corner, mid-thickness;
//! - `probe-NAME.csv`: `t,x,y,z` then the six DOFs `u1,u2,u3,theta1,theta2,theta3` (m, rad),
//!   their velocities `v1,v2,v3,omega1,omega2,omega3` (m/s, rad/s) and accelerations
//!   `a1,a2,a3,alpha1,alpha2,alpha3` (m/s², rad/s²), exactly the integrator's.

use continuumnize_formats::output::{CsvRows, OutputError, write_atomic};
use continuumnize_rbsm::three::run::{ProbeSeries3, RunResult3, Summary3};
use std::path::Path;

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

/// Writes every file of a 3D run into `dir`: energy.csv (when the scene records energy), the
/// probes, then summary.json.
pub fn write(dir: &Path, run: &RunResult3, energy: bool) -> Result<(), OutputError> {
    if energy {
        CsvRows::from_rows(run.energy.iter().copied())?.write(&dir.join("energy.csv"))?;
    }
    for p in &run.probes {
        probe_table(p)?.write(&dir.join(format!("probe-{}.csv", p.name)))?;
    }
    write_atomic(
        &dir.join("summary.json"),
        summary_json(&run.summary).as_bytes(),
    )
}
