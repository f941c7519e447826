//! Comparing the extracted ridges with a model: each peak is assigned to the nearest branch,
//! and each branch's deviation is summarised over ξa.
//!
//! Rules:
//!
//! * **Assignment**: every peak goes to the branch (primary or image) whose ω at the peak's
//!   column is nearest in ω. Branches that are unstable there (ω² < 0), below one resolution
//!   bin (ω < Δω, e.g. the acoustic branches at ξ → 0) or above the Nyquist frequency cannot take
//!   peaks there.
//! * **Ridge point** of a branch in a column: of the peaks assigned to it there, the one nearest
//!   to its curve, if it lies within the capture radius of 50 % of ω_model (or within the
//!   resolution allowance below); a peak farther away is some other feature of the spectrum
//!   (the branch's own ridge is too weak there to be seen) and does not stand for the branch.
//! * **Deviation**: (ω_ridge − ω_model) / ω_model, signed. Its largest magnitude is reported
//!   over ξa ≤ 0.5 and over the whole analysed range 4Δξ·a ≤ ξa ≤ ξa_max, taken over the *resolved*
//!   ridge points only: those whose resolution allowance (below) is at most 2 % of ω_model.
//!   Elsewhere (the acoustic branches at small ξa, where ω spans only a few bins Δω) the
//!   relative deviation measures the FFT, not the model; `resolved_from` gives the first ξa
//!   where it means something.
//! * **Resolution rule**: the spectrum cannot place a ridge better than its resolution cell,
//!   ±Δω/2 in ω and ±Δξ/2 in ξ (Δω = 2π/T, Δξ = 2π/L). Only the part of a deviation beyond the
//!   cell counts: counted = max(0, |ω_ridge − ω_model| − Δω/2 − |dω/dξ|·Δξ/2) / ω_model, i.e. the
//!   model agrees if its curve passes through the ridge point's cell (dω/dξ: the branch's group
//!   velocity along the strip). A point disagrees when counted > 2 %.
//! * **Agreement range**: from the first ridge point up to the last agreeing one before the first
//!   *run* of disagreeing ridge points spanning at least two resolution bins 2Δξ (the whole range
//!   if there is none); a branch with no ridge point has none. Shorter runs — a ridge crossing
//!   another, a weak ridge fading into the noise for a column or two — do not end the range;
//!   they are counted in `disagreeing` and `isolated`, listed in `points.csv`, and left out of
//!   the maxima, which describe the sustained behaviour.
//! * **Unexplained peaks**: peaks that lie outside every branch's footprint in the spectrum,
//!   i.e. farther than Δω/2 + |dω/dξ|·4Δξ (the space window's main lobe smears a ridge over
//!   ±4Δξ, which a steep ridge turns into a spread in ω within a column) plus 2 % of ω_model
//!   from their nearest branch: ridges the model does not predict at all.

use super::curves::Curves;
use super::ridge::Peak;
use super::spectrum::Spectrum;
use super::window::SPACE_LOBE_BINS;

/// Agreement tolerance on the relative deviation beyond resolution (2 %).
pub const TOLERANCE: f64 = 0.02;
/// The long-wave range the paper quotes SOC for: ξa ≤ 0.5.
pub const LOW_RANGE: f64 = 0.5;
/// Largest relative distance of a peak from a branch for it to be that branch's ridge point.
pub const CAPTURE: f64 = 0.5;

/// How ridges are compared.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompareOptions {
    /// Relative tolerance (default 0.02).
    pub tolerance: f64,
    /// Upper end of the long-wave range, ξa (default 0.5).
    pub low_range: f64,
    /// Capture radius of a ridge point, relative to ω_model (default 0.5).
    pub capture: f64,
}

impl Default for CompareOptions {
    /// 2 %, ξa ≤ 0.5, capture radius 50 %.
    fn default() -> Self {
        CompareOptions {
            tolerance: TOLERANCE,
            low_range: LOW_RANGE,
            capture: CAPTURE,
        }
    }
}

/// One peak assigned to one branch.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Assignment {
    /// Index into the peaks.
    pub peak: usize,
    /// Index into the model's branches.
    pub branch: usize,
    /// The model's ω there, rad/s.
    pub model_omega: f64,
    /// (ω_ridge − ω_model)/ω_model.
    pub deviation: f64,
    /// The resolution allowance Δω/2 + |dω/dξ|·Δξ/2, rad/s.
    pub allowance: f64,
    /// Deviation beyond the allowance, relative to ω_model (≥ 0).
    pub counted: f64,
    /// Whether the peak's polarisation label equals the branch's label there.
    pub label_match: bool,
    /// Whether this is its branch's ridge point in its column.
    pub ridge_point: bool,
    /// Whether the peak lies within the branch's footprint (see the unexplained-peak rule).
    pub explained: bool,
}

/// The summary of one branch.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BranchStats {
    /// The branch's name (`p`, `s`, `r`; `′` for images).
    pub branch: String,
    /// 0 for a primary branch, else the image index.
    pub image: u32,
    /// Columns in range where the branch can take peaks.
    pub columns: usize,
    /// Columns with a ridge point.
    pub points: usize,
    /// ξa of the first resolved ridge point (allowance ≤ tolerance · ω_model).
    pub resolved_from: Option<f64>,
    /// Largest |deviation| of resolved ridge points with ξa ≤ low range.
    pub max_dev_low: Option<f64>,
    /// Largest |deviation| of resolved ridge points over the whole range.
    pub max_dev_all: Option<f64>,
    /// Largest counted deviation over ξa ≤ low range.
    pub max_counted_low: Option<f64>,
    /// Largest counted deviation over the whole range.
    pub max_counted_all: Option<f64>,
    /// ξa of the first ridge point.
    pub first_xia: Option<f64>,
    /// ξa of the last ridge point.
    pub last_xia: Option<f64>,
    /// Upper end of the agreement range, ξa.
    pub agree_to: Option<f64>,
    /// ξa where the first run of disagreeing ridge points (≥ 2Δξ long) starts.
    pub first_disagree: Option<f64>,
    /// Ridge points that disagree (counted deviation above tolerance), isolated or not.
    pub disagreeing: usize,
    /// Of those, the isolated ones (in runs shorter than 2Δξ), left out of the maxima.
    pub isolated: usize,
    /// Ridge points whose polarisation label differs from the branch's label.
    pub label_mismatches: usize,
}

/// The comparison of one strip's ridges with one model.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Comparison {
    /// The model's name.
    pub model: String,
    /// The strip's name.
    pub strip: String,
    /// Every assigned peak.
    pub assignments: Vec<Assignment>,
    /// Per branch.
    pub branches: Vec<BranchStats>,
    /// Peaks in range.
    pub peaks: usize,
    /// Peaks that no branch explains within tolerance.
    pub unexplained: usize,
    /// Analysed range, ξa.
    pub xia_max: f64,
    /// Upper end of the long-wave range, ξa.
    pub low_range: f64,
    /// Relative tolerance.
    pub tolerance: f64,
}

/// Assigns `peaks` to the branches of `curves` and summarises them (see the module rules).
pub fn compare(
    spec: &Spectrum,
    peaks: &[Peak],
    curves: &Curves,
    xia_max: f64,
    opts: CompareOptions,
) -> Comparison {
    let res = spec.resolution;
    let usable = |b: usize, k: usize| -> Option<f64> {
        curves.branches[b]
            .omega
            .get(k)
            .copied()
            .flatten()
            .filter(|w| *w >= res.d_omega && *w <= res.nyquist_omega)
    };
    let mut assignments: Vec<Assignment> = Vec::new();
    for (i, p) in peaks.iter().enumerate() {
        let best = (0..curves.branches.len())
            .filter_map(|b| usable(b, p.column).map(|w| (b, w)))
            .min_by(|x, y| (x.1 - p.omega).abs().total_cmp(&(y.1 - p.omega).abs()));
        let Some((b, w)) = best else { continue };
        let cb = &curves.branches[b];
        let allowance = 0.5 * res.d_omega + cb.slope[p.column] * 0.5 * res.d_xi;
        let diff = p.omega - w;
        assignments.push(Assignment {
            peak: i,
            branch: b,
            model_omega: w,
            deviation: diff / w,
            allowance,
            counted: ((diff.abs() - allowance).max(0.0)) / w,
            label_match: cb.labels[p.column] == p.label,
            ridge_point: false,
            explained: diff.abs()
                <= 0.5 * res.d_omega
                    + cb.slope[p.column] * SPACE_LOBE_BINS * res.d_xi
                    + opts.tolerance * w,
        });
    }
    // Ridge points: per (branch, column) the nearest assigned peak.
    let mut best: std::collections::BTreeMap<(usize, usize), usize> = Default::default();
    for (ai, a) in assignments.iter().enumerate() {
        let captured =
            a.deviation.abs() <= opts.capture || (a.deviation.abs() * a.model_omega) <= a.allowance;
        if !captured {
            continue;
        }
        let key = (a.branch, peaks[a.peak].column);
        match best.get(&key) {
            Some(&bi) if assignments[bi].deviation.abs() <= a.deviation.abs() => {}
            _ => {
                best.insert(key, ai);
            }
        }
    }
    for &ai in best.values() {
        assignments[ai].ridge_point = true;
    }
    let ncols = super::ridge::columns(spec, xia_max);
    let first = super::ridge::first_column(spec);
    let branches = curves
        .branches
        .iter()
        .enumerate()
        .map(|(b, cb)| {
            let columns = (first..ncols).filter(|&k| usable(b, k).is_some()).count();
            let pts: Vec<&Assignment> = best
                .range((b, 0)..(b + 1, 0))
                .map(|(_, &ai)| &assignments[ai])
                .collect();
            let xia = |a: &Assignment| peaks[a.peak].xia;
            let resolved = |a: &Assignment| a.allowance <= opts.tolerance * a.model_omega;
            // Runs of disagreeing ridge points, as index ranges into `pts`.
            let bad = |a: &Assignment| a.counted > opts.tolerance;
            let run_length = 2.0 * res.d_xia * (1.0 - 1e-9);
            let mut runs: Vec<(usize, usize)> = Vec::new();
            let mut i = 0;
            while i < pts.len() {
                if bad(pts[i]) {
                    let mut j = i;
                    while j + 1 < pts.len() && bad(pts[j + 1]) {
                        j += 1;
                    }
                    runs.push((i, j));
                    i = j + 1;
                } else {
                    i += 1;
                }
            }
            let sustained = |r: &(usize, usize)| xia(pts[r.1]) - xia(pts[r.0]) >= run_length;
            let mut isolated = vec![false; pts.len()];
            for r in runs.iter().filter(|r| !sustained(r)) {
                isolated[r.0..=r.1].iter_mut().for_each(|v| *v = true);
            }
            let first_run = runs.iter().find(|r| sustained(r));
            let first_disagree = first_run.map(|r| xia(pts[r.0]));
            let limit = first_run.map_or(pts.len(), |r| r.0);
            let agree_to = pts[..limit].iter().rev().find(|a| !bad(a)).map(|a| xia(a));
            let max_of = |f: &dyn Fn(&Assignment) -> Option<f64>, low: bool| {
                pts.iter()
                    .zip(&isolated)
                    .filter(|(_, iso)| !**iso)
                    .map(|(a, _)| a)
                    .filter(|a| !low || xia(a) <= opts.low_range * (1.0 + 1e-12))
                    .filter_map(|a| f(a))
                    .reduce(f64::max)
            };
            BranchStats {
                branch: cb.name.clone(),
                image: cb.image,
                columns,
                points: pts.len(),
                resolved_from: pts.iter().find(|a| resolved(a)).map(|a| xia(a)),
                max_dev_low: max_of(&|a| resolved(a).then_some(a.deviation.abs()), true),
                max_dev_all: max_of(&|a| resolved(a).then_some(a.deviation.abs()), false),
                max_counted_low: max_of(&|a| Some(a.counted), true),
                max_counted_all: max_of(&|a| Some(a.counted), false),
                first_xia: pts.first().map(|a| xia(a)),
                last_xia: pts.last().map(|a| xia(a)),
                agree_to,
                first_disagree,
                disagreeing: pts.iter().filter(|a| bad(a)).count(),
                isolated: isolated.iter().filter(|v| **v).count(),
                label_mismatches: pts.iter().filter(|a| !a.label_match).count(),
            }
        })
        .collect();
    let unexplained = peaks.len() - assignments.iter().filter(|a| a.explained).count();
    Comparison {
        model: curves.name.clone(),
        strip: spec.name.clone(),
        assignments,
        branches,
        peaks: peaks.len(),
        unexplained,
        xia_max,
        low_range: opts.low_range,
        tolerance: opts.tolerance,
    }
}
