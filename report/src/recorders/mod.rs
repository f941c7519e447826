//! The recorders that observe an RBSM run and write its files, each atomically (temporary
//! file, fsync, rename), none before the scene is checked, no NaN in any numeric file:
//! snapshots (PNG + VTK .vti), section profiles, `energy.csv`, `probe-NAME.csv`,
//! `strip-NAME.json/.f64` and `summary.json`. [`RunFiles`] is all of them, as
//! `continuumnize simulate` writes them.

pub mod energy;
pub mod manifest;
pub mod probes;
pub mod profiles;
pub mod snapshot;
pub mod strips;
pub mod summary;
pub mod three;

use continuumnize_rbsm::EnergyRow;
use continuumnize_rbsm::check::Plan;
use continuumnize_rbsm::observe::{
    FrontsMeasured, Observer, ObserverError, ProbeSample, RunEnd, RunStart, SnapshotDue,
    StripSample,
};
use std::path::Path;

/// Every file of a run in one directory: snapshots and profiles as they fall due; energy,
/// probes, strips and the summary, in that order, at the end.
pub struct RunFiles<'p> {
    snapshots: snapshot::SnapshotRecorder<'p>,
    profiles: profiles::ProfileRecorder<'p>,
    energy: energy::EnergyRecorder,
    probes: probes::ProbeRecorder,
    strips: strips::StripRecorder,
    summary: summary::SummaryRecorder,
}

impl<'p> RunFiles<'p> {
    /// The recorders of runs of `plan`, writing into `dir`.
    pub fn new(plan: &'p Plan, dir: &Path) -> Self {
        RunFiles {
            snapshots: snapshot::SnapshotRecorder::new(plan, dir),
            profiles: profiles::ProfileRecorder::new(plan, dir),
            energy: energy::EnergyRecorder::new(dir),
            probes: probes::ProbeRecorder::new(dir),
            strips: strips::StripRecorder::new(dir),
            summary: summary::SummaryRecorder::new(dir),
        }
    }
}

impl Observer for RunFiles<'_> {
    fn start(&mut self, run: &RunStart<'_>) -> Result<(), ObserverError> {
        self.energy.start(run)?;
        self.probes.start(run)?;
        self.strips.start(run)
    }

    fn probe(&mut self, s: &ProbeSample<'_>) -> Result<(), ObserverError> {
        self.probes.probe(s)
    }

    fn strip(&mut self, s: &StripSample<'_>) -> Result<(), ObserverError> {
        self.strips.strip(s)
    }

    fn energy(&mut self, row: &EnergyRow) -> Result<(), ObserverError> {
        self.energy.energy(row)
    }

    fn snapshot(&mut self, s: &SnapshotDue<'_>) -> Result<(), ObserverError> {
        self.snapshots.snapshot(s)
    }

    fn fronts(&mut self, f: &FrontsMeasured<'_>) -> Result<(), ObserverError> {
        self.profiles.fronts(f)
    }

    fn end(&mut self, end: &RunEnd<'_>) -> Result<(), ObserverError> {
        self.energy.end(end)?;
        self.probes.end(end)?;
        self.strips.end(end)?;
        self.summary.end(end)
    }
}
