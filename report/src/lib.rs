//! Reports: the figures and output files of every stage (dispersion plots, spectra, snapshots),
//! and the recorders and studies that produce them.

pub mod fft;
pub mod plot;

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
}
