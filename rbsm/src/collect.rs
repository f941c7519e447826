//! The in-memory observer: a run's energy record, probe series, strips and front profiles kept
//! in memory, for tests, studies and library users ([`crate::run_plan`] returns them).

use crate::fields::Dofs;
use crate::fronts::SectionProfile;
use crate::integrator::EnergyRow;
use crate::observe::{
    FrontsMeasured, Observer, ObserverError, ProbeSample, RunEnd, RunStart, StripSample,
};
use crate::probes::ProbeSeries;
use crate::strips;
use crate::summary::Summary;
use continuumnize_formats::strips::Strip;

/// What a run produced.
pub struct RunResult {
    /// The summary (also in summary.json).
    pub summary: Summary,
    /// The energy record.
    pub energy: Vec<EnergyRow>,
    /// The probes' time series.
    pub probes: Vec<ProbeSeries>,
    /// The strips in the shared strip format, as written to `strip-NAME.json/.f64`.
    pub strips: Vec<Strip>,
    /// The final displacements u^N, if asked.
    pub final_u: Option<Dofs>,
    /// The initial displacements (the static state, or zero), if asked.
    pub initial_u: Option<Dofs>,
    /// The P–P and S–S profiles at each snapshot with fronts.
    pub profiles: Vec<SectionProfile>,
}

/// Collects a run in memory: everything by default, the initial and final states if asked.
#[derive(Default)]
pub struct Collector {
    keep_state: bool,
    skip_strips: bool,
    energy: Vec<EnergyRow>,
    probes: Vec<ProbeSeries>,
    strips: Vec<Strip>,
    initial_u: Option<Dofs>,
    final_u: Option<Dofs>,
    profiles: Vec<SectionProfile>,
}

impl Collector {
    /// Collects the energy, probes, strips and profiles, not the states.
    pub fn new() -> Self {
        Self::default()
    }

    /// Also keeps the initial and final displacements (when `keep`).
    pub fn keep_state(mut self, keep: bool) -> Self {
        self.keep_state = keep;
        self
    }

    /// Leaves the strips out (they can be large, and a recorder may write them already).
    pub fn without_strips(mut self) -> Self {
        self.skip_strips = true;
        self
    }

    /// The result of the run that ended with `summary`.
    pub fn into_result(self, summary: Summary) -> RunResult {
        RunResult {
            summary,
            energy: self.energy,
            probes: self.probes,
            strips: self.strips,
            final_u: self.final_u,
            initial_u: self.initial_u,
            profiles: self.profiles,
        }
    }
}

impl Observer for Collector {
    fn start(&mut self, run: &RunStart<'_>) -> Result<(), ObserverError> {
        let plan = run.plan;
        self.probes = ProbeSeries::empty_for(plan);
        if !self.skip_strips {
            self.strips = plan.strips.iter().map(|s| strips::start(plan, s)).collect();
        }
        if self.keep_state {
            self.initial_u = Some(run.initial_u.clone());
        }
        Ok(())
    }

    fn probe(&mut self, s: &ProbeSample<'_>) -> Result<(), ObserverError> {
        self.probes[s.index].push(s);
        Ok(())
    }

    fn strip(&mut self, s: &StripSample<'_>) -> Result<(), ObserverError> {
        if !self.skip_strips {
            strips::record(&mut self.strips[s.index], s.strip, s.u);
        }
        Ok(())
    }

    fn energy(&mut self, row: &EnergyRow) -> Result<(), ObserverError> {
        self.energy.push(*row);
        Ok(())
    }

    fn fronts(&mut self, f: &FrontsMeasured<'_>) -> Result<(), ObserverError> {
        self.profiles.extend_from_slice(f.profiles);
        Ok(())
    }

    fn end(&mut self, end: &RunEnd<'_>) -> Result<(), ObserverError> {
        if self.keep_state {
            self.final_u = Some(end.u.clone());
        }
        Ok(())
    }
}
