//! The double FFT's files and figures: spectra, ridges, deviation tables, Figs. 8–10 images.

pub mod figure;
pub mod files;
