//! `summary.json`: the run's [`Summary`] (its keys are documented there), written at the end.

use continuumnize_formats::output::write_atomic;
use continuumnize_rbsm::Summary;
use continuumnize_rbsm::observe::{Observer, ObserverError, RunEnd};
use std::path::{Path, PathBuf};

/// Writes `summary.json` into its directory at the end of a run.
pub struct SummaryRecorder {
    dir: PathBuf,
}

impl SummaryRecorder {
    /// A recorder writing into `dir`.
    pub fn new(dir: &Path) -> Self {
        SummaryRecorder {
            dir: dir.to_path_buf(),
        }
    }
}

/// The summary as written to `summary.json`.
pub fn json(summary: &Summary) -> String {
    serde_json::to_string_pretty(summary).expect("the summary serialises")
}

impl Observer for SummaryRecorder {
    fn end(&mut self, end: &RunEnd<'_>) -> Result<(), ObserverError> {
        write_atomic(&self.dir.join("summary.json"), json(end.summary).as_bytes())?;
        Ok(())
    }
}
