//! Reports: the figures and output files of every stage (dispersion plots, spectra, snapshots),
//! the [`recorders`] that observe a simulator run and write its files, and the [`studies`] over
//! several runs (the ζ sweep).

pub mod fft;
pub mod figures;
pub mod plot;
pub mod recorders;
pub mod studies;
pub mod vti;

use continuumnize_formats::output::OutputError;
use continuumnize_formats::strips::StripError;
use plot::PlotError;

/// Why a report could not be written: a file, a figure or a strip, each naming the path.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// A strip could not be written.
    #[error(transparent)]
    Strip(#[from] StripError),
    /// A directory could not be made.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The directory.
        path: std::path::PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}
