//! What a strip must resolve before its spectrum means anything: the tool refuses a strip that is
//! too short, too sparse or too coarsely sampled for the requested range ξa ≤ ξa_max, with the
//! reason and what would fix it, instead of printing numbers that only measure the FFT.
//!
//! Requirements (the lattice's own ISC dispersion gives the frequencies):
//!
//! * ξa_max ≤ the Nyquist wave number ξ_N·a = π·a/d (d the block spacing);
//! * at least [`MIN_BLOCKS`] blocks and [`MIN_TIMES`] samples;
//! * at least [`MIN_XI_BINS`] resolution bins Δξ = 2π/L below ξ_max (L ≥ 8·2π/ξ_max);
//! * the Nyquist frequency π/Δt above the highest ISC frequency for ξa ≤ ξa_max (else ridges
//!   fold in time);
//! * a record of at least `min_periods` (default [`MIN_PERIODS`]) periods of the slowest branch
//!   of interest — the lowest ISC branch at ξa_max — i.e. that ridge at least 8 bins Δω = 2π/T
//!   above ω = 0.

use super::spectrum::Resolution;
use crate::solver::{AnyDispersion, AnyDispersionError};
use continuumnize_formats::strips::Strip;
use continuumnize_runtime::Direction;
use continuumnize_runtime::characteristic::Model;
use std::f64::consts::PI;
use std::fmt;

/// The fewest blocks the analysis accepts.
pub const MIN_BLOCKS: usize = 16;
/// The fewest samples in time the analysis accepts.
pub const MIN_TIMES: usize = 32;
/// The fewest wave-number resolution bins below ξ_max.
pub const MIN_XI_BINS: f64 = 8.0;
/// The fewest periods of the slowest branch of interest in the record.
pub const MIN_PERIODS: f64 = 8.0;

/// One reason a strip cannot be analysed.
#[derive(Clone, Debug, PartialEq)]
pub enum Rejection {
    /// ξa_max lies beyond the Nyquist wave number of the block spacing.
    BeyondNyquist {
        /// Requested ξa_max.
        xia_max: f64,
        /// π·a/d.
        nyquist_xia: f64,
        /// d, m.
        spacing: f64,
        /// The normalising length's name.
        a_name: String,
    },
    /// Too few blocks.
    TooFewBlocks {
        /// n_blocks.
        got: usize,
        /// Minimum.
        min: usize,
    },
    /// Too few samples.
    TooFewSamples {
        /// n_times.
        got: usize,
        /// Minimum.
        min: usize,
    },
    /// The strip is too short to resolve ξ.
    TooFewXiBins {
        /// Resolution bins below ξ_max.
        bins: f64,
        /// Δξ·a.
        d_xia: f64,
        /// L, m.
        length: f64,
        /// The length needed, m.
        needed: f64,
    },
    /// Time sampling too coarse for the lattice's frequencies.
    SamplingTooCoarse {
        /// Δt, s.
        dt: f64,
        /// π/Δt, rad/s.
        nyquist_omega: f64,
        /// The highest ISC ω for ξa ≤ ξa_max, rad/s.
        omega_max: f64,
    },
    /// The record is too short in time.
    TooShort {
        /// T, s.
        duration: f64,
        /// Periods of the slowest branch in T.
        periods: f64,
        /// Required.
        min: f64,
        /// The slowest branch's label.
        branch: String,
        /// Its ω at ξa_max, rad/s.
        omega: f64,
        /// T needed, s.
        needed: f64,
    },
}

impl fmt::Display for Rejection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Rejection::BeyondNyquist {
                xia_max,
                nyquist_xia,
                spacing,
                a_name,
            } => write!(
                f,
                "ξa_max = {xia_max} is beyond the strip's Nyquist wave number ξa = π·{a_name}/d = {nyquist_xia:.4} \
                 (block spacing d = {spacing} m): record every block along the strip, or lower ξa_max"
            ),
            Rejection::TooFewBlocks { got, min } => write!(
                f,
                "{got} blocks along the strip: at least {min} are needed for a spatial FFT"
            ),
            Rejection::TooFewSamples { got, min } => write!(
                f,
                "{got} samples in time: at least {min} are needed for a temporal FFT"
            ),
            Rejection::TooFewXiBins {
                bins,
                d_xia,
                length,
                needed,
            } => write!(
                f,
                "the strip is too short: L = {length:.4} m gives Δξa = 2π·a/L = {d_xia:.4}, only {bins:.1} resolution bins \
                 up to ξa_max (at least {MIN_XI_BINS} needed): use a strip of at least {needed:.3} m"
            ),
            Rejection::SamplingTooCoarse {
                dt,
                nyquist_omega,
                omega_max,
            } => write!(
                f,
                "sampling too coarse in time: Δt = {dt:.4e} s gives the Nyquist frequency π/Δt = {nyquist_omega:.4e} rad/s, \
                 below the lattice's highest frequency in range ({omega_max:.4e} rad/s, ISC): record at least every {:.3e} s",
                PI / (1.1 * omega_max)
            ),
            Rejection::TooShort {
                duration,
                periods,
                min,
                branch,
                omega,
                needed,
            } => write!(
                f,
                "the record is too short: T = {duration:.4e} s holds {periods:.1} periods of the slowest branch of interest \
                 ({branch} at ξa_max, ω = {omega:.4e} rad/s), at least {min} are needed: record at least {needed:.3e} s"
            ),
        }
    }
}

/// Every reason `strip` cannot be analysed up to `xia_max` (empty = it can); `solver` is the
/// lattice's own dispersion (ISC is evaluated), `a` the length normalising ξ (m).
pub fn rejections(
    strip: &Strip,
    solver: &AnyDispersion<'_>,
    a: (&str, f64),
    xia_max: f64,
    min_periods: f64,
) -> Result<Vec<Rejection>, AnyDispersionError> {
    let h = &strip.header;
    let res = Resolution::of(strip, a.1);
    let mut out = Vec::new();
    if xia_max > res.nyquist_xia * (1.0 + 1e-9) {
        out.push(Rejection::BeyondNyquist {
            xia_max,
            nyquist_xia: res.nyquist_xia,
            spacing: res.spacing,
            a_name: a.0.to_string(),
        });
    }
    if h.n_blocks < MIN_BLOCKS {
        out.push(Rejection::TooFewBlocks {
            got: h.n_blocks,
            min: MIN_BLOCKS,
        });
    }
    if h.n_times < MIN_TIMES {
        out.push(Rejection::TooFewSamples {
            got: h.n_times,
            min: MIN_TIMES,
        });
    }
    let bins = xia_max / res.d_xia;
    if bins < MIN_XI_BINS {
        out.push(Rejection::TooFewXiBins {
            bins,
            d_xia: res.d_xia,
            length: res.length,
            needed: MIN_XI_BINS * 2.0 * PI * a.1 / xia_max,
        });
    }
    let theta = h.direction.theta();
    let xi_max = xia_max / a.1;
    let mut omega_max: f64 = 0.0;
    for i in 0..=64 {
        let xi = xi_max * i as f64 / 64.0;
        for w2 in solver.omega2(Model::Isc, Direction::radians(theta), xi)? {
            omega_max = omega_max.max(w2.max(0.0).sqrt());
        }
    }
    if res.nyquist_omega < omega_max {
        out.push(Rejection::SamplingTooCoarse {
            dt: h.dt,
            nyquist_omega: res.nyquist_omega,
            omega_max,
        });
    }
    let top = solver.solve(Model::Isc, Direction::radians(theta), xi_max)?;
    if let Some(slow) = top
        .branches
        .iter()
        .filter_map(|b| b.omega().map(|w| (w, b.label)))
        .filter(|(w, _)| *w > 0.0)
        .min_by(|x, y| x.0.total_cmp(&y.0))
    {
        let periods = res.duration * slow.0 / (2.0 * PI);
        if periods < min_periods {
            out.push(Rejection::TooShort {
                duration: res.duration,
                periods,
                min: min_periods,
                branch: slow.1.to_string(),
                omega: slow.0,
                needed: min_periods * 2.0 * PI / slow.0,
            });
        }
    }
    Ok(out)
}
