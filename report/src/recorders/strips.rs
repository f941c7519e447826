//! `strip-NAME.json` + `strip-NAME.f64`: the strips of a run in the shared strip format
//! ([`continuumnize_formats::strips`]), built by [`continuumnize_rbsm::strips`] and written at
//! the end of the run.

use continuumnize_formats::strips::{self as format, Strip};
use continuumnize_rbsm::observe::{Observer, ObserverError, RunEnd, RunStart, StripSample};
use continuumnize_rbsm::strips;
use std::path::{Path, PathBuf};

/// Records every strip of a run and writes them into its directory at the end.
pub struct StripRecorder {
    dir: PathBuf,
    strips: Vec<Strip>,
}

impl StripRecorder {
    /// A recorder writing into `dir`.
    pub fn new(dir: &Path) -> Self {
        StripRecorder {
            dir: dir.to_path_buf(),
            strips: Vec::new(),
        }
    }
}

impl Observer for StripRecorder {
    fn start(&mut self, run: &RunStart<'_>) -> Result<(), ObserverError> {
        let plan = run.plan;
        self.strips = plan.strips.iter().map(|s| strips::start(plan, s)).collect();
        Ok(())
    }

    fn strip(&mut self, s: &StripSample<'_>) -> Result<(), ObserverError> {
        strips::record(&mut self.strips[s.index], s.strip, s.u);
        Ok(())
    }

    fn end(&mut self, _: &RunEnd<'_>) -> Result<(), ObserverError> {
        for s in &self.strips {
            format::write(&self.dir, &s.header.name, s)?;
        }
        Ok(())
    }
}
