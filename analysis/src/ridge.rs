//! Ridge extraction: in every ξ column of the combined spectrum, the peaks in ω that stand above
//! a noise floor.
//!
//! Rules:
//!
//! * **Noise floor** of a column = the larger of `floor_median` (default 10, i.e. +20 dB) times
//!   the median of that column over all ω ≥ 0, and `floor_dynamic` (default 1e-4, −80 dB) times
//!   the largest amplitude anywhere in the analysed range ξa ≤ ξa_max. The median of a column is
//!   its noise-and-leakage level (ridges occupy few of its bins); the dynamic limit keeps
//!   round-off and far leakage of noiseless data from producing peaks.
//! * **Peak**: a bin above the floor that is the largest within ±one resolution bin Δω (±`pad`
//!   padded bins; ties go to the lower bin). Hann sidelobes fall monotonically, so a sidelobe is
//!   always exceeded by a stronger flank within one bin and is never a peak; two ridges closer
//!   than Δω are one peak (they are not resolved).
//! * Rows below two resolution bins (ω < 2Δω, the time window's main lobe around ω = 0, where
//!   what is left of static offsets and drift leaks) have no peaks, nor
//!   columns within the space window's main lobe of ξ = 0 (ξ < 4Δξ), where the waves running
//!   either way fold onto |ξ| unseparated: the analysed range is 4Δξ·a ≤ ξa ≤ ξa_max.
//! * **Position**: the peak's ω is refined by a parabola through the logarithms of the three
//!   padded bins around it (exact for a Gaussian-shaped lobe; for Hann the bias is below 0.05
//!   bin), clamped to ±half a padded bin.
//! * **Polarisation**: the components' amplitudes at the peak bin give its kinetic-energy shares
//!   (p, s, f, r, t) and a dominant label (see [`super::combine`]).

use super::combine::polarisation;
use super::spectrum::Spectrum;
use super::window::SPACE_LOBE_BINS;
use continuumnize_runtime::label::Label;

/// How ridges are extracted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RidgeOptions {
    /// A peak must exceed this many times its column's median (default 10).
    pub floor_median: f64,
    /// A peak must exceed this fraction of the largest amplitude in range (default 1e-4).
    pub floor_dynamic: f64,
}

impl Default for RidgeOptions {
    /// 10 × median, 1e-4 × maximum.
    fn default() -> Self {
        RidgeOptions {
            floor_median: 10.0,
            floor_dynamic: 1e-4,
        }
    }
}

/// One spectral peak.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Peak {
    /// Column index.
    pub column: usize,
    /// ξ of the column, rad/m.
    pub xi: f64,
    /// ξa of the column.
    pub xia: f64,
    /// Row index of the peak bin.
    pub row: usize,
    /// Refined frequency, rad/s.
    pub omega: f64,
    /// Combined amplitude at the peak bin, √kg·m.
    pub amplitude: f64,
    /// The column's noise floor, √kg·m.
    pub floor: f64,
    /// Kinetic-energy shares (p, s, f, r, t) at the peak.
    pub shares: [f64; 5],
    /// The dominant share.
    pub label: Label,
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The columns with ξa ≤ `xia_max` (from 0).
pub fn columns(spec: &Spectrum, xia_max: f64) -> usize {
    (0..spec.n_xi())
        .take_while(|&k| spec.xia(k) <= xia_max * (1.0 + 1e-12))
        .count()
}

/// The first analysed column: ξ ≥ [`SPACE_LOBE_BINS`]·Δξ (nearer to 0 the waves running either
/// way are not separated by the space window's main lobe).
pub fn first_column(spec: &Spectrum) -> usize {
    let min = SPACE_LOBE_BINS * spec.resolution.d_xi * (1.0 - 1e-9);
    (0..spec.n_xi())
        .find(|&k| spec.xi[k] >= min)
        .unwrap_or(spec.n_xi())
}

/// Every peak of every column with ξa ≤ `xia_max`, by column then ω.
pub fn ridges(spec: &Spectrum, xia_max: f64, opts: RidgeOptions) -> Vec<Peak> {
    let nk = columns(spec, xia_max);
    let nw = spec.n_omega();
    let mut global: f64 = 0.0;
    for m in 0..nw {
        for k in 0..nk {
            global = global.max(spec.at(m, k));
        }
    }
    let reach = spec.omega_bins_per_resolution().round().max(1.0) as usize;
    let first_row = 2 * reach;
    let mut out = Vec::new();
    let mut amps = vec![0.0; spec.components.len()];
    for k in first_column(spec)..nk {
        let col: Vec<f64> = (0..nw).map(|m| spec.at(m, k)).collect();
        let floor = (opts.floor_median * median(col.clone())).max(opts.floor_dynamic * global);
        for m in first_row..nw {
            let v = col[m];
            if v.partial_cmp(&floor) != Some(std::cmp::Ordering::Greater) {
                continue;
            }
            let lo = m.saturating_sub(reach);
            let hi = (m + reach).min(nw - 1);
            let is_peak = (lo..m).all(|i| col[i] < v) && (m + 1..=hi).all(|i| col[i] <= v);
            if !is_peak {
                continue;
            }
            let delta = if m > 0 && m + 1 < nw && col[m - 1] > 0.0 && col[m + 1] > 0.0 {
                let (a, b, c) = (col[m - 1].ln(), v.ln(), col[m + 1].ln());
                let den = a - 2.0 * b + c;
                if den < 0.0 {
                    (0.5 * (a - c) / den).clamp(-0.5, 0.5)
                } else {
                    0.0
                }
            } else {
                0.0
            };
            let d_bin = spec.omega.get(1).copied().unwrap_or(0.0);
            for (c, a) in amps.iter_mut().enumerate() {
                *a = spec.amplitude[c][m * spec.n_xi() + k];
            }
            let (shares, label) =
                polarisation(&spec.components, &spec.weights, &amps, spec.direction);
            out.push(Peak {
                column: k,
                xi: spec.xi[k],
                xia: spec.xia(k),
                row: m,
                omega: spec.omega[m] + delta * d_bin,
                amplitude: v,
                floor,
                shares,
                label,
            });
        }
    }
    out
}
