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
//! 7. [`rays`] finds which disagreeing ridge points lie on an oblique stationary ray (a wave
//!    vector across the strip whose energy travels along it);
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
pub mod rays;
pub mod ridge;
pub mod solver;
pub mod spectrum;
pub mod window;

#[cfg(test)]
mod tests;

pub use checks::Rejection;
pub use compare::{Assignment, BranchStats, CompareOptions, Comparison};
pub use curves::{CurveBranch, Curves};
pub use ridge::{Peak, RidgeOptions};
pub use solver::{AnyDispersion, AnyDispersionError, StripPacking};
pub use spectrum::{Resolution, Spectrum, SpectrumOptions};

use continuumnize_formats::strips::{Direction, Strip, StripError, StripHeader};
use continuumnize_runtime::AnyPacking;
use continuumnize_runtime::bond::{BondDispersion, BondError};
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
    /// The disagreeing ridge points that oblique stationary rays explain.
    pub oblique: rays::Oblique,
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
    /// The period q of the strip's offsets across itself (1 straight, 2 zig-zag) and, with
    /// several kinds of block, of their kinds along it (2 for a Flemish course).
    pub across: u32,
    /// With several blocks per cell: what the strip samples and how the bands are folded.
    pub cell: Option<CellSampling>,
}

/// How a strip through a cell of several blocks samples it, and how its bands are folded.
#[derive(Clone, Debug, PartialEq)]
pub struct CellSampling {
    /// The cell's blocks, in order.
    pub blocks: Vec<String>,
    /// The kinds of the strip's first q blocks (the pattern that repeats along it).
    pub pattern: Vec<String>,
    /// What the strip samples (the header's `notes.sampling`, or what the analysis assumed).
    pub sampling: String,
    /// The shortest lattice period of the cell along the strip, m (`None`: not a lattice
    /// direction within 8 cells).
    pub lattice_period: Option<f64>,
    /// The bands of the cell each model has (every branch).
    pub bands: usize,
    /// The folded images drawn per band (0 without images).
    pub folds: usize,
    /// The folding as a sentence, for figures and reports.
    pub folding: String,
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
    /// A model's dispersion of a cell of several blocks cannot be computed.
    #[error("strip `{strip}`, model {model}: {source}")]
    Bond {
        /// The strip's name.
        strip: String,
        /// The model.
        model: String,
        /// The cause.
        #[source]
        source: BondError,
    },
    /// The header's `kinds` do not match the packing's blocks.
    #[error("strip `{strip}`: kinds: {message}")]
    Kinds {
        /// The strip's name.
        strip: String,
        /// What is wrong.
        message: String,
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
    with_overrides(packing.default_params(), header)
}

fn with_overrides(mut params: Params, header: &StripHeader) -> Result<Params, AnalysisError> {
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

/// Largest `xia_max` accepted (a few hundred Brillouin zones; no strip resolves more).
pub const MAX_XIA_MAX: f64 = 1000.0;

/// The first option out of its range, named by its field ([`AnalysisError::Option`]); every
/// analysis checks them first, and a caller that analyses several strips can check once.
pub fn check_options(opts: &Options) -> Result<(), AnalysisError> {
    let bad = |option, message: String| Err(AnalysisError::Option { option, message });
    if !(opts.xia_max.is_finite() && opts.xia_max > 0.0 && opts.xia_max <= MAX_XIA_MAX) {
        return bad(
            "xia_max",
            format!(
                "must be a positive number at most {MAX_XIA_MAX}, got {}",
                continuumnize_formats::output::number(opts.xia_max)
            ),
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
    analyse_packing(strip, StripPacking::Block(packing), models, opts)
}

/// [`analyse`] for a packing of one block or several blocks per cell
/// ([`continuumnize_runtime::AnyPacking`], as `resolve_any` gives it).
pub fn analyse_any(
    strip: &Strip,
    packing: &AnyPacking,
    models: &[ModelSpec],
    opts: &Options,
) -> Result<StripAnalysis, AnalysisError> {
    let p = match packing {
        AnyPacking::Block(p) => StripPacking::Block(p.as_ref()),
        AnyPacking::Cell(c) => StripPacking::Cell(c),
    };
    analyse_packing(strip, p, models, opts)
}

fn solver_error(strip: &str, model: &str, e: AnyDispersionError) -> AnalysisError {
    match e {
        AnyDispersionError::Dispersion(DispersionError::Packing(source)) => {
            AnalysisError::Packing {
                strip: strip.into(),
                source,
            }
        }
        AnyDispersionError::Dispersion(source) => AnalysisError::Dispersion {
            strip: strip.into(),
            model: model.into(),
            source,
        },
        AnyDispersionError::Bond(source) => AnalysisError::Bond {
            strip: strip.into(),
            model: model.into(),
            source,
        },
    }
}

fn make_solver<'a>(
    packing: StripPacking<'a>,
    params: &Params,
    material: &Material,
    strip: &str,
    model: &str,
) -> Result<AnyDispersion<'a>, AnalysisError> {
    match packing {
        StripPacking::Block(p) => Dispersion::new(p, params, material)
            .map(AnyDispersion::Block)
            .map_err(|e| solver_error(strip, model, e.into())),
        StripPacking::Cell(c) => {
            let cell = c
                .cell(params, material)
                .map_err(|source| AnalysisError::Packing {
                    strip: strip.into(),
                    source,
                })?;
            BondDispersion::new(cell)
                .map(|b| AnyDispersion::Cell(Box::new(b)))
                .map_err(|e| solver_error(strip, model, e.into()))
        }
    }
}

/// The component weights and, for a strip through blocks of several masses, the per-block
/// scale of [`spectrum::spectrum_scaled`], with what was assumed when the header names no kinds.
#[allow(clippy::type_complexity)]
fn block_weights(
    solver: &AnyDispersion<'_>,
    h: &StripHeader,
) -> Result<(Vec<f64>, Option<Vec<Vec<f64>>>, Option<String>), AnalysisError> {
    if let Some(d) = solver.discrete() {
        return Ok((combine::component_weights(d, &h.components), None, None));
    }
    let blocks = solver.blocks();
    let inertia_of = |b: &solver::BlockMass, c: &str| match c {
        "theta1" => b.inertia[0],
        "theta2" => b.inertia[1],
        "theta3" => b.inertia[2],
        _ => b.mass,
    };
    let Some(kinds) = &h.kinds else {
        let n = blocks.len() as f64;
        let w = h
            .components
            .iter()
            .map(|c| (blocks.iter().map(|b| inertia_of(b, c)).sum::<f64>() / n).sqrt())
            .collect();
        return Ok((
            w,
            None,
            Some("the header names no kinds: every block is weighted by the cell's mean block mass and inertia".into()),
        ));
    };
    let mut of_block = Vec::with_capacity(kinds.len());
    for (j, k) in kinds.iter().enumerate() {
        let Some(b) = blocks.iter().find(|b| &b.name == k) else {
            return Err(AnalysisError::Kinds {
                strip: h.name.clone(),
                message: format!(
                    "kinds[{j}] = `{k}` is not a block of the cell (its blocks: {})",
                    blocks
                        .iter()
                        .map(|b| b.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        };
        of_block.push(b);
    }
    let n = of_block.len().max(1) as f64;
    let mut weights = Vec::with_capacity(h.components.len());
    let mut scale = Vec::with_capacity(h.components.len());
    for c in &h.components {
        let reference = of_block.iter().map(|b| inertia_of(b, c)).sum::<f64>() / n;
        weights.push(reference.sqrt());
        scale.push(
            of_block
                .iter()
                .map(|b| (inertia_of(b, c) / reference).sqrt())
                .collect(),
        );
    }
    Ok((weights, Some(scale), None))
}

/// The shortest lattice vector of the cell parallel to the strip, m (within 8 cells).
fn lattice_period(solver: &AnyDispersion<'_>, dir: Direction) -> Option<f64> {
    let AnyDispersion::Cell(b) = solver else {
        return None;
    };
    let l = &b.cell().lattice;
    let e = continuumnize_runtime::velocities::direction(dir.theta());
    let mut best: Option<f64> = None;
    let (l1, l2) = (l.first()?, l.get(1)?);
    for n1 in -8i32..=8 {
        for n2 in -8i32..=8 {
            let v = l1 * f64::from(n1) + l2 * f64::from(n2);
            let along = v.dot(&e);
            let across = (v - e * along).norm();
            if along > 1e-12 && across <= 1e-9 * v.norm() && best.is_none_or(|x| along < x) {
                best = Some(along);
            }
        }
    }
    best
}

/// [`analyse`] for either kind of packing.
pub fn analyse_packing(
    strip: &Strip,
    packing: StripPacking<'_>,
    models: &[ModelSpec],
    opts: &Options,
) -> Result<StripAnalysis, AnalysisError> {
    check_options(opts)?;
    let h = &strip.header;
    let name = h.name.clone();
    let defaults = match packing {
        StripPacking::Block(p) => p.default_params(),
        StripPacking::Cell(c) => c.default_params(),
    };
    let params = with_overrides(defaults, h)?;
    let lattice = make_solver(packing, &params, &h.material, &name, "isc")?;
    let a = xi_length(h, &params);
    let reasons = checks::rejections(strip, &lattice, (&a.0, a.1), opts.xia_max, opts.min_periods)
        .map_err(|e| solver_error(&name, "isc", e))?;
    if !reasons.is_empty() {
        return Err(AnalysisError::Rejected {
            strip: name,
            xia_max: opts.xia_max,
            reasons,
        });
    }
    let (weights, scale, assumed) = block_weights(&lattice, h)?;
    let spec = spectrum::spectrum_scaled(strip, a, &weights, scale.as_deref(), opts.spectrum);
    let peaks = ridge::ridges(&spec, opts.xia_max, opts.ridge);
    let ncols = ridge::columns(&spec, opts.xia_max);
    let xis = &spec.xi[..ncols];
    let fold = curves::fold_count_steps(&lattice.steps(), h.direction, spec.resolution.spacing);
    let across_offsets: Option<Vec<f64>> = h.centroids.as_ref().map(|c| {
        c.iter()
            .map(|p| match h.direction {
                Direction::Horizontal => p[1],
                Direction::Vertical => p[0],
            })
            .collect()
    });
    let across = if lattice.is_cell() {
        curves::strip_period(
            across_offsets.as_deref(),
            h.kinds.as_deref(),
            spec.resolution.spacing,
        )
    } else {
        curves::across_period(across_offsets.as_deref(), spec.resolution.spacing)
    };
    let mut results = Vec::with_capacity(models.len());
    for m in models {
        let material = m.material.unwrap_or(h.material);
        let solver = make_solver(packing, &params, &material, &name, &m.name)?;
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
        .map_err(|e| solver_error(&name, &m.name, e))?;
        let comparison = compare::compare(&spec, &peaks, &curves, opts.xia_max, opts.compare);
        let oblique = on_oblique_rays(
            &solver,
            m.model,
            h.direction,
            (&curves, &comparison, &peaks),
            2.0 * std::f64::consts::PI / (across.max(1) as f64 * spec.resolution.spacing),
            opts.compare.tolerance / 2.0,
        )
        .map_err(|e| solver_error(&name, &m.name, e))?;
        results.push(ModelResult {
            spec: m.clone(),
            curves,
            comparison,
            oblique,
        });
    }
    let cell = match packing {
        StripPacking::Block(_) => None,
        StripPacking::Cell(_) => Some(cell_sampling(
            &lattice, h, &results, fold, across, &spec, assumed,
        )),
    };
    Ok(StripAnalysis {
        header: h.clone(),
        spectrum: spec,
        peaks,
        models: results,
        xia_max: opts.xia_max,
        fold,
        across,
        cell,
    })
}

/// Counts the disagreeing ridge points of one model that lie within `within` (relative) of an
/// oblique stationary ray at their wave number along the strip (for an image, the wave number
/// n·g ± ξ it stands for; g = 2π/(q·d)).
fn on_oblique_rays(
    solver: &AnyDispersion<'_>,
    model: Model,
    dir: Direction,
    (curves, comparison, peaks): (&Curves, &Comparison, &[Peak]),
    g: f64,
    within: f64,
) -> Result<rays::Oblique, AnyDispersionError> {
    let mut out = rays::Oblique {
        within,
        ..Default::default()
    };
    let Some(period) = rays::across_period(solver, dir) else {
        return Ok(out);
    };
    let mut cache: Vec<(f64, Vec<f64>)> = Vec::new();
    for a in &comparison.assignments {
        if !a.ridge_point || a.counted <= comparison.tolerance {
            continue;
        }
        out.disagreeing += 1;
        let peak = &peaks[a.peak];
        let image = curves.branches[a.branch].image;
        let xi = if image == 0 {
            peak.xi
        } else {
            let n = image.div_ceil(2) as f64;
            let sign = if image % 2 == 1 { -1.0 } else { 1.0 };
            n * g + sign * peak.xi
        };
        // Several ridge points share a wave number (one per band in a column): scan it once.
        let rays = match cache.iter().position(|(x, _)| *x == xi) {
            Some(i) => &cache[i].1,
            None => {
                cache.push((xi, rays::oblique_rays(solver, model, dir, xi, period)?));
                &cache[cache.len() - 1].1
            }
        };
        let near = |omega: f64| rays.iter().any(|w| (w - omega).abs() <= within * w.abs());
        if near(peak.omega) {
            out.on_rays += 1;
        }
        for f in rays::CONTROL_SHIFTS {
            if near(peak.omega * f) {
                out.by_chance += 1.0 / rays::CONTROL_SHIFTS.len() as f64;
            }
        }
    }
    Ok(out)
}

#[allow(clippy::too_many_arguments)]
fn cell_sampling(
    solver: &AnyDispersion<'_>,
    h: &StripHeader,
    results: &[ModelResult],
    fold: u32,
    across: u32,
    spec: &Spectrum,
    assumed: Option<String>,
) -> CellSampling {
    let blocks: Vec<String> = solver.blocks().into_iter().map(|b| b.name).collect();
    let pattern: Vec<String> = h.kinds.as_ref().map_or(Vec::new(), |k| {
        k.iter().take(across as usize).cloned().collect()
    });
    let mut sampling = h
        .notes
        .as_ref()
        .and_then(|n| n.get("sampling"))
        .and_then(|s| s.as_str())
        .map(String::from)
        .unwrap_or_else(|| "every block of the strip (the header does not say which)".into());
    if let Some(a) = assumed {
        sampling = format!("{sampling}; {a}");
    }
    let bands = results.first().map_or(0, |r| {
        r.curves.branches.iter().filter(|b| b.image == 0).count()
    });
    let mut images: Vec<u32> = results.first().map_or(Vec::new(), |r| {
        r.curves
            .branches
            .iter()
            .map(|b| b.image)
            .filter(|i| *i > 0)
            .collect()
    });
    images.sort_unstable();
    images.dedup();
    let folds = images.len();
    let d = spec.resolution.spacing;
    let period = lattice_period(solver, h.direction);
    let a = spec.a;
    let an = &spec.a_name;
    let mut folding = format!(
        "{} bands of the {}-block cell; the strip samples every d = {d:.5} m",
        bands,
        blocks.len()
    );
    if !pattern.is_empty() && pattern.iter().any(|k| *k != pattern[0]) {
        folding += &format!(
            " ({}, repeating every {} blocks = {:.5} m)",
            pattern.join(", "),
            across,
            across as f64 * d
        );
    } else if across > 1 {
        folding += &format!(
            " (its offsets across repeat every {} blocks = {:.5} m)",
            across,
            across as f64 * d
        );
    }
    if let Some(p) = period {
        folding += &format!("; the cell's lattice period along it is {p:.5} m");
    }
    folding += &format!(
        "; the cell's dispersion along the strip repeats every {fold}·2π/d; bands folded into ξ·{an} ≤ π·{an}/d = {:.4} ({} fold{} per band: ξ′ = n·2π/({}d) ± ξ, dashed)",
        std::f64::consts::PI * a / d,
        folds,
        if folds == 1 { "" } else { "s" },
        across
    );
    CellSampling {
        blocks,
        pattern,
        sampling,
        lattice_period: period,
        bands,
        folds,
        folding,
    }
}
