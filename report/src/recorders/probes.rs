//! `probe-NAME.csv`: `t,x,y,u1,u2,theta3,v1,v2,omega3,a1,a2,alpha3` at the probe's block —
//! displacement (m, rad) at t_n, velocity (m/s, rad/s) v^n = (v^{n−½} + v^{n+½})/2 and
//! acceleration (m/s², rad/s²) (v^{n+½} − v^{n−½})/Δt, exactly the integrator's. `x`, `y`: the
//! block's centroid (m).

use continuumnize_formats::output::{CsvRows, OutputError};
use continuumnize_rbsm::observe::{Observer, ObserverError, ProbeSample, RunEnd, RunStart};
use continuumnize_rbsm::probes::ProbeSeries;
use std::path::{Path, PathBuf};

/// One line of a probe file: time (s), centroid (m), displacement, velocity, acceleration.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct ProbeRow {
    /// t_n, s.
    pub t: f64,
    /// Centroid x, m.
    pub x: f64,
    /// Centroid y, m.
    pub y: f64,
    /// u1, m.
    pub u1: f64,
    /// u2, m.
    pub u2: f64,
    /// θ3, rad.
    pub theta3: f64,
    /// v1, m/s.
    pub v1: f64,
    /// v2, m/s.
    pub v2: f64,
    /// ω3, rad/s.
    pub omega3: f64,
    /// a1, m/s².
    pub a1: f64,
    /// a2, m/s².
    pub a2: f64,
    /// α3, rad/s².
    pub alpha3: f64,
}

/// A probe's series as a table.
pub fn table(p: &ProbeSeries) -> Result<CsvRows<ProbeRow>, OutputError> {
    CsvRows::from_rows((0..p.t.len()).map(|k| {
        let (u, v, a) = (p.u[k], p.v[k], p.a[k]);
        ProbeRow {
            t: p.t[k],
            x: p.at[0],
            y: p.at[1],
            u1: u[0],
            u2: u[1],
            theta3: u[2],
            v1: v[0],
            v2: v[1],
            omega3: v[2],
            a1: a[0],
            a2: a[1],
            alpha3: a[2],
        }
    }))
}

/// Writes `probe-NAME.csv` in `dir`.
pub fn write(dir: &Path, p: &ProbeSeries) -> Result<(), OutputError> {
    table(p)?.write(&dir.join(format!("probe-{}.csv", p.name)))
}

/// Writes every probe's file into its directory at the end of a run.
pub struct ProbeRecorder {
    dir: PathBuf,
    series: Vec<ProbeSeries>,
}

impl ProbeRecorder {
    /// A recorder writing into `dir`.
    pub fn new(dir: &Path) -> Self {
        ProbeRecorder {
            dir: dir.to_path_buf(),
            series: Vec::new(),
        }
    }
}

impl Observer for ProbeRecorder {
    fn start(&mut self, run: &RunStart<'_>) -> Result<(), ObserverError> {
        self.series = ProbeSeries::empty_for(run.plan);
        Ok(())
    }

    fn probe(&mut self, s: &ProbeSample<'_>) -> Result<(), ObserverError> {
        self.series[s.index].push(s);
        Ok(())
    }

    fn end(&mut self, _: &RunEnd<'_>) -> Result<(), ObserverError> {
        for p in &self.series {
            write(&self.dir, p)?;
        }
        Ok(())
    }
}
