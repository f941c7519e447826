//! The double-FFT verification of section 3.3 (Figs. 7–10): the ω–ξ spectrum of a recorded
//! strip of blocks, its ridges, and how well each continuum model's branches agree with them.
//!
//! Stages, one module each:
//!
//! 1. [`checks`] refuses strips too short, too sparse or too coarsely sampled for the range;
//! 2. [`window`] (Hann in time, Blackman–Harris along the strip) and [`spectrum`] (rustfft over time and
//!    space, ω ≥ 0 and |ξ|, resolution Δω = 2π/T and Δξ = 2π/L, Nyquist π/Δt and π/d);
//! 3. [`combine`] weights the components by √m and √I into one spectrum and reads a peak's
//!    polarisation;
//! 4. [`ridge`] finds the peaks of every ξ column above its noise floor;
//! 5. [`curves`] evaluates each model's branches (and their folded images) at the columns;
//! 6. [`compare`] assigns peaks to the nearest branch and summarises each branch's deviation,
//!    counting only what lies beyond the resolution;
//!
//! The figures and files (spectra, ridges, deviation tables, Figs. 8–10 images) are drawn and
//! written by `continuumnize-report`; this crate writes nothing.
//!
//! [`damping`] estimates the fundamental frequency and damping ratio of a free response.
//!
//! ξ is normalised by a = a1 along a horizontal strip and a2 along a vertical one (or the
//! header's `a`, or half the block spacing for a packing without a1/a2).

pub mod checks;
pub mod combine;
pub mod compare;
pub mod curves;
pub mod damping;
pub mod ridge;
pub mod spectrum;
pub mod window;

#[cfg(test)]
mod tests;

pub use checks::Rejection;
pub use compare::{Assignment, BranchStats, CompareOptions, Comparison};
pub use curves::{CurveBranch, Curves};
pub use ridge::{Peak, RidgeOptions};
pub use spectrum::{Resolution, Spectrum, SpectrumOptions};

use continuumnize_formats::strips::{Strip, StripError, StripHeader};
use continuumnize_runtime::characteristic::Model;
use continuumnize_runtime::dispersion::{Dispersion, DispersionError};
use continuumnize_runtime::packing::{Material, Packing, PackingError, Params};

/// A model to compare with, optionally with its own material (e.g. a deliberately wrong k).
#[derive(Clone, Debug, PartialEq)]
pub struct ModelSpec {
    /// Its name in tables and file names.
    pub name: String,
    /// The model.
    pub model: Model,
    /// A material replacing the strip's (`None`: the strip's).
    pub material: Option<Material>,
}

impl ModelSpec {
    /// The model with the strip's material, named as the model (`isc`, `soc`, `oc`, `order:N`).
    pub fn new(model: Model) -> Self {
        ModelSpec {
            name: model.to_string(),
            model,
            material: None,
        }
    }
}

/// Everything that can be set about an analysis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Upper end of the analysed range, ξa (default 1.5, as in the paper).
    pub xia_max: f64,
    /// The spectrum.
    pub spectrum: SpectrumOptions,
    /// Ridge extraction.
    pub ridge: RidgeOptions,
    /// Comparison.
    pub compare: CompareOptions,
    /// Add the folded images of the branches (default true).
    pub images: bool,
    /// Periods of the slowest branch of interest the record must hold (default 8).
    pub min_periods: f64,
}

impl Default for Options {
    /// ξa ≤ 1.5, padding 2, the default floors, 2 %, images on, 8 periods.
    fn default() -> Self {
        Options {
            xia_max: 1.5,
            spectrum: SpectrumOptions::default(),
            ridge: RidgeOptions::default(),
            compare: CompareOptions::default(),
            images: true,
            min_periods: checks::MIN_PERIODS,
        }
    }
}

/// One model's curves and its comparison with the ridges.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelResult {
    /// The model as asked for.
    pub spec: ModelSpec,
    /// Its branches at the spectrum's columns.
    pub curves: Curves,
    /// The comparison.
    pub comparison: Comparison,
}

/// Everything computed from one strip.
#[derive(Clone, Debug, PartialEq)]
pub struct StripAnalysis {
    /// The strip's header.
    pub header: StripHeader,
    /// The spectrum.
    pub spectrum: Spectrum,
    /// The peaks in range.
    pub peaks: Vec<Peak>,
    /// One per model, in the order asked for.
    pub models: Vec<ModelResult>,
    /// The analysed range, ξa.
    pub xia_max: f64,
    /// The lattice's fold count m along the strip.
    pub fold: u32,
    /// The period q of the strip's offsets across itself (1 straight, 2 zig-zag).
    pub across: u32,
}

/// Why a strip cannot be analysed.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// The strip is rejected; every reason is listed.
    #[error("strip `{strip}` cannot be analysed up to ξa = {xia_max}:\n{}", reasons.iter().map(|r| format!("  - {r}")).collect::<Vec<_>>().join("\n"))]
    Rejected {
        /// The strip's name.
        strip: String,
        /// The requested range.
        xia_max: f64,
        /// Every reason.
        reasons: Vec<Rejection>,
    },
    /// The strip's packing, parameters or material are invalid.
    #[error("strip `{strip}`: {source}")]
    Packing {
        /// The strip's name.
        strip: String,
        /// The cause.
        #[source]
        source: PackingError,
    },
    /// A model's dispersion cannot be computed.
    #[error("strip `{strip}`, model {model}: {source}")]
    Dispersion {
        /// The strip's name.
        strip: String,
        /// The model.
        model: String,
        /// The cause.
        #[source]
        source: DispersionError,
    },
    /// An option is out of range.
    #[error("option `{option}`: {message}")]
    Option {
        /// The option.
        option: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The strip cannot be read.
    #[error(transparent)]
    Strip(#[from] StripError),
}

/// The packing's parameters with the header's overrides.
pub fn strip_params(packing: &dyn Packing, header: &StripHeader) -> Result<Params, AnalysisError> {
    let mut params = packing.default_params();
    for (k, v) in &header.params {
        params.set(k, *v).map_err(|e| AnalysisError::Packing {
            strip: header.name.clone(),
            source: e,
        })?;
    }
    Ok(params)
}

/// The length that normalises ξ along the strip and its name: the header's `a` (named `a1` or
/// `a2` when it equals that parameter), else `a1` (horizontal) or `a2` (vertical) of the
/// packing, else half the block spacing (`d/2`), m.
pub fn xi_length(header: &StripHeader, params: &Params) -> (String, f64) {
    let name = header.direction.length_param();
    if let Some(a) = header.a {
        let same = params
            .get(name)
            .is_some_and(|v| (v - a).abs() <= 1e-9 * a.abs());
        return (if same { name.into() } else { "a".into() }, a);
    }
    match params.get(name) {
        Some(v) => (name.into(), v),
        None => ("d/2".into(), header.spacing() / 2.0),
    }
}

fn check_options(opts: &Options) -> Result<(), AnalysisError> {
    let bad = |option, message: String| Err(AnalysisError::Option { option, message });
    if !(opts.xia_max.is_finite() && opts.xia_max > 0.0) {
        return bad(
            "xia_max",
            format!("must be a positive number, got {}", opts.xia_max),
        );
    }
    if opts.spectrum.pad == 0 || opts.spectrum.pad > 16 {
        return bad("pad", format!("must be 1 … 16, got {}", opts.spectrum.pad));
    }
    if !(opts.ridge.floor_median.is_finite() && opts.ridge.floor_median >= 0.0) {
        return bad(
            "floor_median",
            format!("must be ≥ 0, got {}", opts.ridge.floor_median),
        );
    }
    if !(opts.ridge.floor_dynamic.is_finite() && (0.0..1.0).contains(&opts.ridge.floor_dynamic)) {
        return bad(
            "floor_dynamic",
            format!("must be in [0, 1), got {}", opts.ridge.floor_dynamic),
        );
    }
    if !(opts.compare.capture.is_finite() && opts.compare.capture > 0.0) {
        return bad(
            "capture",
            format!("must be positive, got {}", opts.compare.capture),
        );
    }
    if !(opts.compare.tolerance.is_finite() && opts.compare.tolerance > 0.0) {
        return bad(
            "tolerance",
            format!("must be positive, got {}", opts.compare.tolerance),
        );
    }
    if !(opts.min_periods.is_finite() && opts.min_periods >= 0.0) {
        return bad(
            "min_periods",
            format!("must be ≥ 0, got {}", opts.min_periods),
        );
    }
    Ok(())
}

/// Checks, transforms and compares one strip with every model in `models`; `packing` is the
/// strip's packing (its header names it; the caller resolves the name).
pub fn analyse(
    strip: &Strip,
    packing: &dyn Packing,
    models: &[ModelSpec],
    opts: &Options,
) -> Result<StripAnalysis, AnalysisError> {
    check_options(opts)?;
    let h = &strip.header;
    let name = h.name.clone();
    let params = strip_params(packing, h)?;
    let lattice = Dispersion::new(packing, &params, &h.material).map_err(|e| match e {
        DispersionError::Packing(source) => AnalysisError::Packing {
            strip: name.clone(),
            source,
        },
        source => AnalysisError::Dispersion {
            strip: name.clone(),
            model: "isc".into(),
            source,
        },
    })?;
    let a = xi_length(h, &params);
    let reasons = checks::rejections(strip, &lattice, (&a.0, a.1), opts.xia_max, opts.min_periods)
        .map_err(|source| AnalysisError::Dispersion {
            strip: name.clone(),
            model: "isc".into(),
            source,
        })?;
    if !reasons.is_empty() {
        return Err(AnalysisError::Rejected {
            strip: name,
            xia_max: opts.xia_max,
            reasons,
        });
    }
    let weights = combine::component_weights(lattice.discrete(), &h.components);
    let spec = spectrum::spectrum(strip, a, &weights, opts.spectrum);
    let peaks = ridge::ridges(&spec, opts.xia_max, opts.ridge);
    let ncols = ridge::columns(&spec, opts.xia_max);
    let xis = &spec.xi[..ncols];
    let fold = curves::fold_count(lattice.discrete(), h.direction, spec.resolution.spacing);
    let across_offsets: Option<Vec<f64>> = h.centroids.as_ref().map(|c| {
        c.iter()
            .map(|p| match h.direction {
                continuumnize_formats::strips::Direction::Horizontal => p[1],
                continuumnize_formats::strips::Direction::Vertical => p[0],
            })
            .collect()
    });
    let across = curves::across_period(across_offsets.as_deref(), spec.resolution.spacing);
    let mut results = Vec::with_capacity(models.len());
    for m in models {
        let material = m.material.unwrap_or(h.material);
        let solver = Dispersion::new(packing, &params, &material).map_err(|e| match e {
            DispersionError::Packing(source) => AnalysisError::Packing {
                strip: name.clone(),
                source,
            },
            source => AnalysisError::Dispersion {
                strip: name.clone(),
                model: m.name.clone(),
                source,
            },
        })?;
        let curves = curves::model_curves(
            &solver,
            m.model,
            &m.name,
            h.direction,
            spec.resolution.spacing,
            across,
            xis,
            opts.images,
        )
        .map_err(|source| AnalysisError::Dispersion {
            strip: name.clone(),
            model: m.name.clone(),
            source,
        })?;
        let comparison = compare::compare(&spec, &peaks, &curves, opts.xia_max, opts.compare);
        results.push(ModelResult {
            spec: m.clone(),
            curves,
            comparison,
        });
    }
    Ok(StripAnalysis {
        header: h.clone(),
        spectrum: spec,
        peaks,
        models: results,
        xia_max: opts.xia_max,
        fold,
        across,
    })
}
