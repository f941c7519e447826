//! `probe-NAME.csv`: `t,x,y,u1,u2,theta3,v1,v2,omega3,a1,a2,alpha3` at the probe's block —
//! displacement (m, rad) at t_n, velocity (m/s, rad/s) v^n = (v^{n−½} + v^{n+½})/2 and
//! acceleration (m/s², rad/s²) (v^{n+½} − v^{n−½})/Δt, exactly the integrator's. `x`, `y`: the
//! block's centroid (m).

use crate::check::PlannedProbe;
use crate::fields::Dofs;
use crate::lattice::Lattice;
use continuumnize_formats::output::{Csv, OutputError};
use std::path::Path;

/// The column names of a probe file.
pub const HEADER: [&str; 12] = [
    "t", "x", "y", "u1", "u2", "theta3", "v1", "v2", "omega3", "a1", "a2", "alpha3",
];

/// A probe's time series.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ProbeSeries {
    /// Name.
    pub name: String,
    /// Block centroid, m.
    pub at: [f64; 2],
    /// Times, s.
    pub t: Vec<f64>,
    /// (u1, u2, θ3) per sample.
    pub u: Vec<[f64; 3]>,
    /// (v1, v2, ω3) per sample.
    pub v: Vec<[f64; 3]>,
    /// (a1, a2, α3) per sample.
    pub a: Vec<[f64; 3]>,
}

impl ProbeSeries {
    /// The table.
    pub fn table(&self) -> Result<Csv, OutputError> {
        let mut csv = Csv::new(&HEADER);
        for k in 0..self.t.len() {
            let (u, v, a) = (self.u[k], self.v[k], self.a[k]);
            csv.push([
                self.t[k], self.at[0], self.at[1], u[0], u[1], u[2], v[0], v[1], v[2], a[0], a[1],
                a[2],
            ])?;
        }
        Ok(csv)
    }

    /// Writes `probe-NAME.csv` in `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), OutputError> {
        self.table()?
            .write(&dir.join(format!("probe-{}.csv", self.name)))
    }
}

/// Records every probe at its cadence: the half-step velocity before the step is kept so that
/// velocity and acceleration at t_n come out exactly as the integrator has them.
pub struct ProbeRecorder<'p> {
    probes: &'p [PlannedProbe],
    v_old: Vec<[f64; 3]>,
    /// The series, one per probe.
    pub series: Vec<ProbeSeries>,
}

impl<'p> ProbeRecorder<'p> {
    /// Empty series for `probes`.
    pub fn new(lat: &Lattice, probes: &'p [PlannedProbe]) -> Self {
        let series = probes
            .iter()
            .map(|p| ProbeSeries {
                name: p.name.clone(),
                at: [lat.x[p.block], lat.y[p.block]],
                ..Default::default()
            })
            .collect();
        ProbeRecorder {
            probes,
            v_old: vec![[0.0; 3]; probes.len()],
            series,
        }
    }

    /// Whether any probe records at `step`.
    pub fn due(&self, step: usize) -> bool {
        self.probes.iter().any(|p| step.is_multiple_of(p.every))
    }

    /// Before step `step`: keeps v^{n−½} of the probes due.
    pub fn before(&mut self, step: usize, v: &Dofs) {
        for (k, p) in self.probes.iter().enumerate() {
            if step.is_multiple_of(p.every) {
                self.v_old[k] = [v.u1[p.block], v.u2[p.block], v.th[p.block]];
            }
        }
    }

    /// After step `step`: records u^n, v^n and a^n from `u` (u^n) and `v` (v^{n+½}).
    pub fn after(&mut self, step: usize, t: f64, dt: f64, u: &Dofs, v: &Dofs) {
        for (k, p) in self.probes.iter().enumerate() {
            if !step.is_multiple_of(p.every) {
                continue;
            }
            let b = p.block;
            let (vo, vn) = (self.v_old[k], [v.u1[b], v.u2[b], v.th[b]]);
            let s = &mut self.series[k];
            s.t.push(t);
            s.u.push([u.u1[b], u.u2[b], u.th[b]]);
            s.v.push(std::array::from_fn(|c| 0.5 * (vo[c] + vn[c])));
            s.a.push(std::array::from_fn(|c| (vn[c] - vo[c]) / dt));
        }
    }
}
