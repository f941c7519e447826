//! `probe-NAME.csv`: `t,x,y,u1,u2,theta3,v1,v2,omega3,a1,a2,alpha3` at the probe's block —
//! displacement (m, rad) at t_n, velocity (m/s, rad/s) v^n = (v^{n−½} + v^{n+½})/2 and
//! acceleration (m/s², rad/s²) (v^{n+½} − v^{n−½})/Δt, exactly the integrator's. `x`, `y`: the
//! block's centroid (m).

use continuumnize_formats::output::{Csv, OutputError};
use continuumnize_rbsm::observe::{Observer, ObserverError, ProbeSample, RunEnd, RunStart};
use continuumnize_rbsm::probes::ProbeSeries;
use std::path::{Path, PathBuf};

/// The column names of a probe file.
pub const HEADER: [&str; 12] = [
    "t", "x", "y", "u1", "u2", "theta3", "v1", "v2", "omega3", "a1", "a2", "alpha3",
];

/// A probe's series as a table.
pub fn table(p: &ProbeSeries) -> Result<Csv, OutputError> {
    let mut csv = Csv::new(&HEADER);
    for k in 0..p.t.len() {
        let (u, v, a) = (p.u[k], p.v[k], p.a[k]);
        csv.push([
            p.t[k], p.at[0], p.at[1], u[0], u[1], u[2], v[0], v[1], v[2], a[0], a[1], a[2],
        ])?;
    }
    Ok(csv)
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
        let lat = &run.plan.lattice;
        self.series = run
            .plan
            .probes
            .iter()
            .map(|p| ProbeSeries {
                name: p.name.clone(),
                at: [lat.x[p.block], lat.y[p.block]],
                ..Default::default()
            })
            .collect();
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
