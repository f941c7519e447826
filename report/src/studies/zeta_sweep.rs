//! A run over several rotational damping ratios ζ (paper section 4, Figs. 12–13): the total
//! energy against time per ζ, the horizontal acceleration at point A, and a table of the
//! fundamental frequency and the equivalent viscous damping ratio of the translational response.
//! 2D and 3D runs alike ([`SweepRun`] is what the sweep reads from either).
//!
//! # Point A
//! By convention point A is the probe named [`PROBE`] (`A`); a scene without one uses its first
//! probe (the table says which). Its horizontal displacement `u1` is the signal whose damping is
//! estimated and its horizontal acceleration `a1` is the one plotted; on a 3D wall that moves
//! more out of its plane than along it at A (the stone wall released from an out-of-plane load),
//! `u3` and `a3` ([`OUT_OF_PLANE`]), and the files and figures name them.
//!
//! # Files (in the sweep's output directory, beside the `zeta-<ζ>/` folders)
//! - `energy-vs-zeta.csv`: `t` and one column `total_zeta-<ζ>` (T + U, J) per ζ;
//!   `energy-vs-zeta.png`: one curve per ζ (Fig. 12).
//! - `acceleration-A.csv`: `t` and one column `a1_zeta-<ζ>` (m/s²) per ζ; `acceleration-A.png`:
//!   the ζ nearest 0.05 alone (Fig. 13); `acceleration-A-zeta-<ζ>.png`: each ζ, on the same
//!   scale (the plots draw the minimum and maximum of each of 2000 time bins; the CSV has every
//!   sample).
//! - `damping.csv` and `damping.md`: one row per ζ (see [`ZetaRow`]). A single ζ is a sweep of
//!   one: its run in `zeta-<ζ>/` and these files beside it. `continuumnize simulate` writes
//!   none of them for a scene without dampers.
//!
//! # Method
//! The damping ratio is that of the fundamental mode, from [`continuumnize_analysis::damping::estimate`] on `u1`
//! at A for t ≥ skip (default [`SKIP_FRACTION`] of the duration, dropping the release
//! transient): a band-pass (moving averages over T/10 less over T), the fundamental frequency
//! from the spacing of upward zero crossings, and the logarithmic decrement δ from a
//! least-squares line through ln(peak) against time, ζ_eq = δ/√(4π² + δ²).
//!
//! The band-pass keeps the second mode of a cantilever wall (at ≈ 3f₁; 10 % of the fundamental's
//! amplitude at the top of the stone wall), whose phase drifts slowly against the fundamental's
//! and tilts the line through the peaks: on the undamped stone wall the estimate on `u1` as it is
//! gives ζ_eq ≈ 3e-4 instead of 0. So [`fundamental`] first low-passes `u1` by
//! [`LOW_PASS_PASSES`] moving averages over T₁/2 (T₁ from the first estimate; a linear filter
//! keeps the decay rate of each mode exactly) and estimates again: that is the reported ratio,
//! the first one is kept as `raw` for comparison. Also for comparison, ζ_E is fitted to the
//! energy envelope, T + U ∝ exp(−2 ζ_E ω₁ t) over the same window; it includes every mode.
//!
//! # Energy
//! T + U of velocity Verlet fluctuates by O((ωΔt)²) about the exactly conserved modified energy
//! ½ v^{n+½}·M v^{n−½} + U (see [`crate::recorders::energy`]): both are reported. "Decreases
//! monotonically" means no rise at all between consecutive `energy.csv` samples.

use crate::ReportError;
use crate::plot::{LinePlot, LineStyle, Series, line_plot};
use continuumnize_analysis::damping::{self, DampingEstimate};
use continuumnize_formats::output::{Csv, CsvRows, CsvValue, OutputError, write_atomic};
use continuumnize_rbsm::check::zeta_label;
use continuumnize_rbsm::probes::ProbeSeries;
use continuumnize_rbsm::run::RunResult;
use continuumnize_rbsm::three::run::RunResult3;
use std::path::Path;

/// The lattice's lowest mode, the modal prediction of the table (computed by the simulator).
pub use continuumnize_rbsm::modal::{MODE_MAX_BLOCKS, Mode, fundamental_mode};

/// The name of the probe at point A.
pub const PROBE: &str = "A";

/// Default start of the damping window, as a fraction of the duration (0.5 s of a 3 s run:
/// the paper's Fig. 13 transient is over by then).
pub const SKIP_FRACTION: f64 = 1.0 / 6.0;

/// Moving averages over T₁/2 applied before the estimate of the fundamental's damping.
pub const LOW_PASS_PASSES: usize = 3;

/// The component of point A the sweep follows: its displacement (damping estimate) and
/// acceleration (plots), and the word for its direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Signal {
    /// The displacement's name (`u1`).
    pub u: &'static str,
    /// The acceleration's name (`a1`).
    pub a: &'static str,
    /// Its direction, in words (`horizontal`).
    pub direction: &'static str,
    /// Its index among the block's DOFs.
    pub index: usize,
}

/// In the plane of a 2D wall (and of a 3D wall moving in its plane): u1.
pub const HORIZONTAL: Signal = Signal {
    u: "u1",
    a: "a1",
    direction: "horizontal",
    index: 0,
};

/// Out of the plane of a 3D wall: u3.
pub const OUT_OF_PLANE: Signal = Signal {
    u: "u3",
    a: "a3",
    direction: "out-of-plane",
    index: 2,
};

/// One energy sample, J.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergySample {
    /// Time, s.
    pub t: f64,
    /// T + U, J.
    pub total: f64,
    /// The modified energy, J.
    pub modified_total: f64,
    /// Removed by the dampers so far, J.
    pub dissipated: f64,
    /// Done by the sources so far, J.
    pub work: f64,
}

/// Point A's record of the followed component.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointA {
    /// The probe's name.
    pub name: String,
    /// Its block centroid in the wall's plane, m.
    pub at: [f64; 2],
    /// Times, s.
    pub t: Vec<f64>,
    /// The displacement, m.
    pub u: Vec<f64>,
    /// The acceleration, m/s².
    pub a: Vec<f64>,
}

/// One ζ's run as the sweep reads it, from a 2D or a 3D simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRun {
    /// The scene's title.
    pub title: Option<String>,
    /// Simulated time, s.
    pub duration: f64,
    /// Time step, s.
    pub dt: f64,
    /// When the sources end, s.
    pub sources_end: f64,
    /// T + U then, J.
    pub energy_at_sources_end: f64,
    /// T + U at the end, J.
    pub energy_at_end: f64,
    /// Static solve: CG iterations and relative residual.
    pub static_solve: Option<(usize, f64)>,
    /// The energy record.
    pub energy: Vec<EnergySample>,
    /// The followed component.
    pub signal: Signal,
    /// Point A ([`PROBE`], else the first probe), if any.
    pub point_a: Option<PointA>,
}

impl SweepRun {
    /// The summary figures and energy record shared by 2D and 3D results.
    fn of(
        s: SummaryFigures<'_>,
        energy: impl Iterator<Item = EnergySample>,
        signal: Signal,
        point_a: Option<PointA>,
    ) -> Self {
        SweepRun {
            title: s.title.cloned(),
            duration: s.duration,
            dt: s.dt,
            sources_end: s.sources_end,
            energy_at_sources_end: s.energy_at_sources_end,
            energy_at_end: s.energy_at_end,
            static_solve: s.static_solve,
            energy: energy.collect(),
            signal,
            point_a,
        }
    }
}

/// The figures of a run's summary the sweep reads.
struct SummaryFigures<'a> {
    title: Option<&'a String>,
    duration: f64,
    dt: f64,
    sources_end: f64,
    energy_at_sources_end: f64,
    energy_at_end: f64,
    static_solve: Option<(usize, f64)>,
}

macro_rules! summary_figures {
    ($s:expr) => {
        SummaryFigures {
            title: $s.title.as_ref(),
            duration: $s.duration,
            dt: $s.dt,
            sources_end: $s.sources_end,
            energy_at_sources_end: $s.energy_at_sources_end,
            energy_at_end: $s.energy_at_end,
            static_solve: $s
                .static_solve
                .as_ref()
                .map(|st| (st.iterations, st.relative_residual)),
        }
    };
}

macro_rules! energy_samples {
    ($rows:expr) => {
        $rows.iter().map(|e| EnergySample {
            t: e.t,
            total: e.total,
            modified_total: e.modified_total,
            dissipated: e.dissipated,
            work: e.work,
        })
    };
}

impl From<&RunResult> for SweepRun {
    /// A 2D run: u1 at A.
    fn from(r: &RunResult) -> Self {
        let a = point_a(r).map(|p| PointA {
            name: p.name.clone(),
            at: p.at,
            t: p.t.clone(),
            u: p.u.iter().map(|u| u[0]).collect(),
            a: p.a.iter().map(|a| a[0]).collect(),
        });
        SweepRun::of(
            summary_figures!(r.summary),
            energy_samples!(r.energy),
            HORIZONTAL,
            a,
        )
    }
}

impl From<&RunResult3> for SweepRun {
    /// A 3D run: at A, u3 if it moves more out of the plane than along it (a wall rocking out
    /// of its plane), else u1.
    fn from(r: &RunResult3) -> Self {
        let p = r
            .probes
            .iter()
            .find(|p| p.name == PROBE)
            .or_else(|| r.probes.first());
        let peak = |k: usize| p.map_or(0.0, |p| p.u.iter().fold(0.0f64, |m, u| m.max(u[k].abs())));
        let signal = if peak(2) > peak(0) {
            OUT_OF_PLANE
        } else {
            HORIZONTAL
        };
        let a = p.map(|p| PointA {
            name: p.name.clone(),
            at: [p.at[0], p.at[1]],
            t: p.t.clone(),
            u: p.u.iter().map(|u| u[signal.index]).collect(),
            a: p.a.iter().map(|a| a[signal.index]).collect(),
        });
        SweepRun::of(
            summary_figures!(r.summary),
            energy_samples!(r.energy),
            signal,
            a,
        )
    }
}

/// One ζ's figures.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ZetaRow {
    /// Rotational damping ratio ζ (Eq. 12).
    pub zeta: f64,
    /// The followed component of point A (u1; u3 for a 3D wall rocking out of its plane).
    pub signal: &'static str,
    /// Its direction, in words.
    pub direction: &'static str,
    /// The probe used as point A, if any.
    pub probe: Option<String>,
    /// Its block centroid, m.
    pub probe_at: Option<[f64; 2]>,
    /// Start of the damping window, s.
    pub skip: f64,
    /// The estimate from the signal at A low-passed to its fundamental (see the module): the
    /// result.
    pub estimate: Option<DampingEstimate>,
    /// [`damping::estimate`] on the signal at A as it is (higher modes left in), for comparison.
    pub raw_estimate: Option<DampingEstimate>,
    /// Why there is none.
    pub estimate_error: Option<String>,
    /// The fundamental mode's frequency from the lattice (see [`fundamental_mode`]), Hz.
    pub modal_frequency_hz: Option<f64>,
    /// Its first-order damping ratio ζ · [`Mode::damping_per_zeta`].
    pub modal_damping_ratio: Option<f64>,
    /// ζ_E from the energy envelope (needs the estimate's frequency).
    pub energy_damping_ratio: Option<f64>,
    /// T + U at t = 0 (at the end of the sources, for a scene with sources), J: E₀. The
    /// energy figures below are over the record from then on.
    pub e0: f64,
    /// Simulated time, s.
    pub t_end: f64,
    /// T + U at the end, J.
    pub e_end: f64,
    /// (E_end − E_0)/E_0 for T + U.
    pub total_change: f64,
    /// (max − min)/E_0 of T + U over the record.
    pub total_spread: Option<f64>,
    /// (E_end − E_0)/E_0 for the modified energy.
    pub modified_change: Option<f64>,
    /// (max − min)/E_0 of the modified energy.
    pub modified_spread: Option<f64>,
    /// (max − min)/E_0 of modified energy + dissipated − work (0 to round-off).
    pub balance_spread: Option<f64>,
    /// Energy samples.
    pub samples: usize,
    /// Rises of T + U between consecutive samples.
    pub total_rises: Option<usize>,
    /// The largest rise of T + U, relative to E_0 (negative: it always fell).
    pub largest_total_rise: Option<f64>,
    /// Rises of the modified energy.
    pub modified_rises: Option<usize>,
    /// The largest rise of the modified energy, relative to E_0.
    pub largest_modified_rise: Option<f64>,
    /// Static solve: CG iterations and relative residual.
    pub static_solve: Option<(usize, f64)>,
    /// The signal at A at t = 0 (the static deflection when a load is released), m.
    pub signal_at_a_initial: Option<f64>,
}

impl ZetaRow {
    /// Whether T + U decreased monotonically (no rise between samples), when recorded.
    pub fn monotone(&self) -> Option<bool> {
        self.total_rises.map(|n| n == 0)
    }
}

/// Point A of a run: the probe named `A`, else the first.
pub fn point_a(result: &RunResult) -> Option<&ProbeSeries> {
    result
        .probes
        .iter()
        .find(|p| p.name == PROBE)
        .or_else(|| result.probes.first())
}

fn rises(v: &[f64]) -> (usize, f64) {
    v.windows(2).fold((0, f64::NEG_INFINITY), |(n, m), w| {
        let d = w[1] - w[0];
        (n + usize::from(d > 0.0), m.max(d))
    })
}

fn spread(v: &[f64]) -> f64 {
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    hi - lo
}

/// Least-squares slope of y against x.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (num, den) = x.iter().zip(y).fold((0.0, 0.0), |(a, b), (xi, yi)| {
        (a + (xi - mx) * (yi - my), b + (xi - mx).powi(2))
    });
    num / den
}

/// The figures of one run at damping ratio `zeta`, with the damping window from `skip` s and
/// the prediction from `mode` if given.
pub fn analyse(zeta: f64, run: &SweepRun, skip: f64, mode: Option<&Mode>) -> ZetaRow {
    let a = run.point_a.as_ref();
    let (raw_estimate, estimate, estimate_error) = match a {
        None => (None, None, Some("the scene has no probe".to_string())),
        Some(p) => match damping::estimate(&p.t, &p.u, skip) {
            Ok(raw) => match fundamental(&p.t, &p.u, skip, 1.0 / raw.frequency_hz) {
                Ok(e) => (Some(raw), Some(e), None),
                Err(e) => (Some(raw), None, Some(e.to_string())),
            },
            Err(e) => (None, None, Some(e.to_string())),
        },
    };
    // From the end of the sources on (t = 0 for a released load), as summary.json's drift.
    let from = run
        .energy
        .partition_point(|r| r.t < run.sources_end - 0.5 * run.dt);
    let rows = &run.energy[from..];
    let e0 = rows.first().map_or(run.energy_at_sources_end, |r| r.total);
    let rel = |x: f64| if e0 == 0.0 { 0.0 } else { x / e0.abs() };
    let have = !rows.is_empty();
    let col = |f: fn(&EnergySample) -> f64| -> Vec<f64> { rows.iter().map(f).collect() };
    let total = col(|r| r.total);
    let modified = col(|r| r.modified_total);
    let balance = col(|r| r.modified_total + r.dissipated - r.work);
    let (tr, tmax) = rises(&total);
    let (mr, mmax) = rises(&modified);
    let energy_damping_ratio = estimate.as_ref().and_then(|e| {
        let (t, ln): (Vec<f64>, Vec<f64>) = rows
            .iter()
            .filter(|r| r.t >= skip && r.total > 0.0)
            .map(|r| (r.t, r.total.ln()))
            .unzip();
        (t.len() >= 3)
            .then(|| -slope(&t, &ln) / (2.0 * 2.0 * std::f64::consts::PI * e.frequency_hz))
    });
    let e_end = rows.last().map_or(run.energy_at_end, |r| r.total);
    ZetaRow {
        zeta,
        signal: run.signal.u,
        direction: run.signal.direction,
        probe: a.map(|p| p.name.clone()),
        probe_at: a.map(|p| p.at),
        skip,
        raw_estimate,
        estimate,
        estimate_error,
        modal_frequency_hz: mode.map(|m| m.frequency_hz),
        modal_damping_ratio: mode.map(|m| zeta * m.damping_per_zeta),
        energy_damping_ratio,
        e0,
        t_end: rows.last().map_or(run.duration, |r| r.t),
        e_end,
        total_change: rel(e_end - e0),
        total_spread: have.then(|| rel(spread(&total))),
        modified_change: have.then(|| rel(modified[modified.len() - 1] - modified[0])),
        modified_spread: have.then(|| rel(spread(&modified))),
        balance_spread: have.then(|| rel(spread(&balance))),
        samples: rows.len(),
        total_rises: have.then_some(tr),
        largest_total_rise: (rows.len() > 1).then(|| rel(tmax)),
        modified_rises: have.then_some(mr),
        largest_modified_rise: (rows.len() > 1).then(|| rel(mmax)),
        static_solve: run.static_solve,
        signal_at_a_initial: a.and_then(|p| p.u.first().copied()),
    }
}

/// [`damping::estimate`] of the fundamental alone: `x` low-passed by [`LOW_PASS_PASSES`]
/// moving averages over half the fundamental period `period` (zero response at 2f₁, 4f₁, …;
/// 0.4 % of f₁'s at 3f₁), the last period (where the averages shrink) dropped.
pub fn fundamental(
    t: &[f64],
    x: &[f64],
    skip: f64,
    period: f64,
) -> Result<DampingEstimate, damping::DampingError> {
    if t.len() < 2 || !period.is_finite() || period <= 0.0 {
        return Err(damping::DampingError::TooShort("no period".into()));
    }
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let width = ((0.5 * period / dt).round() as usize).max(1) | 1;
    let mut y = x.to_vec();
    for _ in 0..LOW_PASS_PASSES {
        y = damping::moving_average(&y, width);
    }
    let end = t.partition_point(|&ti| ti <= t[t.len() - 1] - period);
    damping::estimate(&t[..end], &y[..end], skip.max(t[0] + period))
}

/// A finite number, else an empty cell.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// One line of `damping.csv`: one ζ's damping estimates and energy record.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct DampingRow {
    /// ζ of the rotational dampers.
    pub zeta: f64,
    /// Fundamental frequency from the low-passed response, Hz.
    pub frequency_hz: Option<f64>,
    /// Its logarithmic decrement.
    pub log_decrement: Option<f64>,
    /// Its damping ratio.
    pub damping_ratio: Option<f64>,
    /// Peaks the fit used.
    pub peaks: Option<usize>,
    /// Frequency from the raw (not low-passed) response, Hz.
    pub raw_frequency_hz: Option<f64>,
    /// Damping ratio from the raw response.
    pub raw_damping_ratio: Option<f64>,
    /// The lattice's lowest mode, Hz.
    pub modal_frequency_hz: Option<f64>,
    /// The modal damping ratio φᵀC̄φ/(2ω₁φᵀMφ).
    pub modal_damping_ratio: Option<f64>,
    /// Damping ratio from the energy decay.
    pub energy_damping_ratio: Option<f64>,
    /// What signal the estimate used.
    pub signal: Option<String>,
    /// The probe's x, m.
    pub probe_x: Option<f64>,
    /// The probe's y, m.
    pub probe_y: Option<f64>,
    /// Time skipped before fitting, s.
    pub skip_s: f64,
    /// Energy at t = 0, J.
    #[serde(rename = "e0_J")]
    pub e0_j: Option<f64>,
    /// End of the run, s.
    pub t_end_s: f64,
    /// Energy at the end, J.
    #[serde(rename = "e_end_J")]
    pub e_end_j: Option<f64>,
    /// E(end)/E₀.
    pub e_end_over_e0: Option<f64>,
    /// Relative change of T + U over the run.
    pub total_change: Option<f64>,
    /// Spread of T + U.
    pub total_spread: Option<f64>,
    /// Relative change of the modified energy.
    pub modified_change: Option<f64>,
    /// Spread of the modified energy.
    pub modified_spread: Option<f64>,
    /// Spread of modified energy + dissipated.
    pub balance_spread: Option<f64>,
    /// Energy samples.
    pub energy_samples: usize,
    /// Samples where T + U rose.
    pub total_rises: Option<usize>,
    /// The largest such rise, J.
    pub largest_total_rise: Option<f64>,
    /// Whether the energy decreased monotonically (`yes`/`no`).
    pub monotone: Option<&'static str>,
    /// Relative residual of the static solve.
    pub static_residual: Option<f64>,
    /// The signal (column `signal`) at A in the static state, m.
    #[serde(rename = "static_A_m")]
    pub static_a_m: Option<f64>,
}

impl DampingRow {
    /// The row of one run.
    pub fn of(r: &ZetaRow) -> Self {
        let opt = |v: Option<f64>| v.and_then(finite);
        let e = r.estimate.as_ref();
        DampingRow {
            zeta: r.zeta,
            frequency_hz: opt(e.map(|e| e.frequency_hz)),
            log_decrement: opt(e.map(|e| e.log_decrement)),
            damping_ratio: opt(e.map(|e| e.damping_ratio)),
            peaks: e.map(|e| e.peaks),
            raw_frequency_hz: opt(r.raw_estimate.map(|e| e.frequency_hz)),
            raw_damping_ratio: opt(r.raw_estimate.map(|e| e.damping_ratio)),
            modal_frequency_hz: opt(r.modal_frequency_hz),
            modal_damping_ratio: opt(r.modal_damping_ratio),
            energy_damping_ratio: opt(r.energy_damping_ratio),
            signal: r.probe.as_ref().map(|p| {
                format!(
                    "{} at probe {p} low-passed by 3 moving averages over T1/2",
                    r.signal
                )
            }),
            probe_x: opt(r.probe_at.map(|a| a[0])),
            probe_y: opt(r.probe_at.map(|a| a[1])),
            skip_s: r.skip,
            e0_j: finite(r.e0),
            t_end_s: r.t_end,
            e_end_j: finite(r.e_end),
            e_end_over_e0: finite(r.e_end / r.e0),
            total_change: finite(r.total_change),
            total_spread: opt(r.total_spread),
            modified_change: opt(r.modified_change),
            modified_spread: opt(r.modified_spread),
            balance_spread: opt(r.balance_spread),
            energy_samples: r.samples,
            total_rises: r.total_rises,
            largest_total_rise: opt(r.largest_total_rise),
            monotone: r.monotone().map(|m| if m { "yes" } else { "no" }),
            static_residual: opt(r.static_solve.map(|s| s.1)),
            static_a_m: opt(r.signal_at_a_initial),
        }
    }
}

/// `damping.csv` as a table.
pub fn damping_table(rows: &[ZetaRow]) -> Result<CsvRows<DampingRow>, OutputError> {
    CsvRows::from_rows(rows.iter().map(DampingRow::of))
}

fn sci(v: f64) -> String {
    format!("{v:.2e}")
}

/// A time for text: up to 6 significant digits, no trailing zeros.
fn secs(v: f64) -> String {
    crate::plot::format_significant(v, 6)
}

/// `damping.md`: the table and the energy figures, for a README.
pub fn damping_markdown(rows: &[ZetaRow], title: Option<&str>, duration: f64) -> String {
    let mut s = format!(
        "# Damping by decaying spins{}\n\n",
        title.map_or(String::new(), |t| format!(": {t}"))
    );
    let a = rows.iter().find_map(|r| r.probe.clone().zip(r.probe_at));
    let (u, direction) = rows
        .first()
        .map_or((HORIZONTAL.u, HORIZONTAL.direction), |r| {
            (r.signal, r.direction)
        });
    let skip = rows.first().map_or(0.0, |r| r.skip);
    let end = secs(rows.first().map_or(duration, |r| r.t_end));
    s += "E₀: T + U at t = 0 (when the sources end, for a scene with sources); energies are over the record from then on.\n\n";
    match &a {
        Some((name, at)) => {
            s += &format!(
                "Signal: the {direction} displacement {u} of point A (probe `{name}`, block centroid ({:.4}, {:.4}) m) for t ≥ {} s of the {} s run.\n\n",
                at[0],
                at[1],
                secs(skip),
                secs(duration)
            );
            s += &format!(
                "Method: {u} low-passed to its fundamental by three moving averages over T₁/2 (zero response at 2f₁, 4f₁, …; 0.4 % at 3f₁, \
                  where a cantilever's second mode is), then `damping::estimate`: band-pass (moving average over T/10 less one over T), \
                  fundamental frequency f₁ from the spacing of upward zero crossings, equivalent viscous damping ratio ζ_eq = δ/√(4π² + δ²) \
                  from the logarithmic decrement δ of a least-squares line through ln(peak) against time. \
                  \"raw\": `damping::estimate` on {u} as it is (the second mode left in biases it). \
                  ζ_E: the ratio fitted to the energy envelope, T + U ∝ exp(−2 ζ_E · 2πf₁ · t), over the same window (every mode, not only the fundamental). \
                  Modal: the lattice's lowest mode by inverse iteration and its first-order damping ratio ζ₁ = φᵀC̄φ / (2ω₁ φᵀMφ), a prediction independent of the run.\n\n"
            );
        }
        None => s += "No probe: no translational signal to estimate the damping from.\n\n",
    }
    s += &format!(
        "| ζ (spin dampers) | f₁ (Hz) | ζ_eq (fundamental, {u} at A) | peaks | ζ_eq raw | ζ_E (energy) | modal f₁ (Hz) | modal ζ₁ | E₀ (J) | E({end} s)/E₀ | T + U decreases monotonically |\n\
         |---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|:---|\n"
    );
    for r in rows {
        let e = r.estimate.as_ref();
        let mono = match (r.zeta > 0.0, r.total_rises) {
            (false, _) => "— (ζ = 0: conserved)".to_string(),
            (true, None) => "— (no energy record)".to_string(),
            (true, Some(0)) => format!(
                "yes ({} samples; modified energy: {} rises)",
                r.samples,
                r.modified_rises.unwrap_or(0)
            ),
            (true, Some(n)) => format!(
                "no: {n} rises in {} samples, largest {} E₀",
                r.samples,
                sci(r.largest_total_rise.unwrap_or(f64::NAN))
            ),
        };
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.4} | {:.4} | {mono} |\n",
            zeta_label(r.zeta),
            e.map_or("—".into(), |e| format!("{:.3}", e.frequency_hz)),
            e.map_or_else(
                || format!("— ({})", r.estimate_error.clone().unwrap_or_default()),
                |e| format!("{:.5}", e.damping_ratio)
            ),
            e.map_or("—".into(), |e| e.peaks.to_string()),
            r.raw_estimate
                .map_or("—".into(), |e| format!("{:.5}", e.damping_ratio)),
            r.energy_damping_ratio
                .map_or("—".into(), |z| format!("{z:.5}")),
            r.modal_frequency_hz
                .map_or("—".into(), |f| format!("{f:.3}")),
            r.modal_damping_ratio
                .map_or("—".into(), |z| format!("{z:.5}")),
            r.e0,
            r.e_end / r.e0,
        );
    }
    if let Some(r) = rows.iter().find(|r| r.zeta == 0.0) {
        s += "\n## Energy conservation at ζ = 0\n\n";
        s += &format!(
            "- T + U: relative change over the run {}, largest excursion (max − min)/E₀ {}. \
             Velocity Verlet's T + U fluctuates by O((ωΔt)²) about the modified energy.\n",
            sci(r.total_change),
            r.total_spread.map_or("—".into(), sci)
        );
        s += &format!(
            "- Modified energy ½ v^(n+½)·M v^(n−½) + U (conserved exactly by velocity Verlet): relative change {}, largest excursion {}.\n",
            r.modified_change.map_or("—".into(), sci),
            r.modified_spread.map_or("—".into(), sci)
        );
    }
    let damped: Vec<&ZetaRow> = rows.iter().filter(|r| r.zeta > 0.0).collect();
    if !damped.is_empty() {
        s += "\n## Energy balance with dampers\n\n\
              modified energy + dissipated − work is constant: its largest excursion relative to E₀ is ";
        s += &damped
            .iter()
            .map(|r| {
                format!(
                    "{} (ζ = {})",
                    r.balance_spread.map_or("—".into(), sci),
                    zeta_label(r.zeta)
                )
            })
            .collect::<Vec<_>>()
            .join(", ");
        s += ".\n";
    }
    if let Some(r) = rows.first()
        && let Some((it, res)) = r.static_solve
    {
        s += &format!(
            "\n## Static state\n\nPreconditioned CG: {it} iterations, relative residual {}; {u} at A before the release {} m.\n",
            sci(res),
            r.signal_at_a_initial
                .map_or("—".into(), |x| format!("{x:.4e}"))
        );
    }
    s
}

/// Writes `damping.csv` and `damping.md` in `dir`.
pub fn write_damping(
    dir: &Path,
    rows: &[ZetaRow],
    title: Option<&str>,
    duration: f64,
) -> Result<(), OutputError> {
    damping_table(rows)?.write(&dir.join("damping.csv"))?;
    write_atomic(
        &dir.join("damping.md"),
        damping_markdown(rows, title, duration).as_bytes(),
    )
}

fn label(z: f64) -> String {
    format!("ζ = {}", zeta_label(z))
}

/// At most `bins` pairs of points: the minimum and maximum of each time bin, in time order —
/// a dense oscillating signal keeps its envelope on a plot a few thousand pixels wide.
fn envelope(points: &[(f64, f64)], bins: usize) -> Vec<(f64, f64)> {
    if points.len() <= 2 * bins {
        return points.to_vec();
    }
    let per = points.len().div_ceil(bins);
    points
        .chunks(per)
        .flat_map(|c| {
            let lo = c.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1));
            let hi = c.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1));
            match (lo, hi) {
                (Some(l), Some(h)) if l.0 <= h.0 => vec![l, h],
                (Some(l), Some(h)) => vec![h, l],
                _ => Vec::new(),
            }
        })
        .collect()
}

/// One column per run, `t` from the first; rows past a shorter run are left empty.
fn merged(
    runs: &[(f64, &SweepRun)],
    prefix: &str,
    t: impl Fn(&SweepRun) -> Vec<f64>,
    y: impl Fn(&SweepRun) -> Vec<f64>,
) -> Result<Csv, OutputError> {
    let names: Vec<String> = std::iter::once("t".to_string())
        .chain(
            runs.iter()
                .map(|(z, _)| format!("{prefix}_zeta-{}", zeta_label(*z))),
        )
        .collect();
    let refs: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut csv = Csv::new(&refs);
    let cols: Vec<Vec<f64>> = runs.iter().map(|(_, r)| y(r)).collect();
    let times = runs.first().map_or(Vec::new(), |(_, r)| t(r));
    for (i, &ti) in times.iter().enumerate() {
        let mut row = vec![CsvValue::Number(ti)];
        row.extend(cols.iter().map(|c| {
            c.get(i)
                .copied()
                .map_or(CsvValue::Empty, CsvValue::finite_or_empty)
        }));
        csv.push_row(&row)?;
    }
    Ok(csv)
}

/// Writes the sweep's files (see the module) for `runs` (ζ, run) into `dir` and returns the
/// table's rows; `skip` is the start of the damping window, s.
pub fn write_sweep(
    dir: &Path,
    runs: &[(f64, &SweepRun)],
    skip: f64,
    mode: Option<&Mode>,
) -> Result<Vec<ZetaRow>, ReportError> {
    std::fs::create_dir_all(dir).map_err(|e| ReportError::Io {
        path: dir.to_path_buf(),
        source: e,
    })?;
    let rows: Vec<ZetaRow> = runs
        .iter()
        .map(|(z, r)| analyse(*z, r, skip, mode))
        .collect();
    let first = runs.first().map(|(_, r)| *r);
    let title = first.and_then(|s| s.title.as_deref());
    let duration = first.map_or(0.0, |s| s.duration);
    let signal = first.map_or(HORIZONTAL, |s| s.signal);
    // A sequential map in ζ order (viridis without its pale yellow end), whatever the run order.
    let color = |i: usize| {
        let z = runs[i].0;
        let rank = runs.iter().filter(|(x, _)| *x < z).count();
        let n = runs.len().max(2) - 1;
        crate::plot::viridis(0.85 * rank as f64 / n as f64)
    };
    if runs.iter().any(|(_, r)| !r.energy.is_empty()) {
        merged(
            runs,
            "total",
            |r| r.energy.iter().map(|e| e.t).collect(),
            |r| r.energy.iter().map(|e| e.total).collect(),
        )?
        .write(&dir.join("energy-vs-zeta.csv"))?;
        let plot = LinePlot {
            title: "Total energy T + U, rotational dampers ζ".into(),
            x_label: "t (s)".into(),
            y_label: "T + U (J)".into(),
            series: runs
                .iter()
                .enumerate()
                .map(|(i, (z, r))| {
                    Series::new(
                        label(*z),
                        color(i),
                        LineStyle::Solid,
                        r.energy.iter().map(|e| (e.t, e.total)).collect(),
                    )
                })
                .collect(),
            ..LinePlot::default()
        };
        line_plot(&dir.join("energy-vs-zeta.png"), &plot)?;
    }
    if runs.iter().all(|(_, r)| r.point_a.is_some()) && !runs.is_empty() {
        let a = |r: &SweepRun| r.point_a.clone().unwrap_or_default();
        merged(runs, signal.a, |r| a(r).t, |r| a(r).a)?.write(&dir.join("acceleration-A.csv"))?;
        let points = |r: &SweepRun| {
            let p = a(r);
            envelope(
                &p.t.iter()
                    .copied()
                    .zip(p.a.iter().copied())
                    .collect::<Vec<_>>(),
                2000,
            )
        };
        // One y range for every panel, so they compare.
        let all: Vec<Vec<(f64, f64)>> = runs.iter().map(|(_, r)| points(r)).collect();
        let peak = all.iter().flatten().fold(0.0f64, |m, p| m.max(p.1.abs()));
        let name = a(runs[0].1).name;
        let what = capitalised(signal.direction);
        let panel = |i: usize, z: f64| LinePlot {
            title: if name == "A" {
                format!("{what} acceleration at point A, ζ = {}", zeta_label(z))
            } else {
                format!(
                    "{what} acceleration at point A (probe {name}), ζ = {}",
                    zeta_label(z)
                )
            },
            x_label: "t (s)".into(),
            y_label: format!("{} (m/s²)", signal.a),
            // The title names ζ; a one-entry legend would only repeat it.
            series: vec![Series::new("", color(i), LineStyle::Solid, all[i].clone())],
            y_range: (peak > 0.0).then_some((-1.05 * peak, 1.05 * peak)),
            ..LinePlot::default()
        };
        for (i, (z, _)) in runs.iter().enumerate() {
            line_plot(
                &dir.join(format!("acceleration-A-zeta-{}.png", zeta_label(*z))),
                &panel(i, *z),
            )?;
        }
        // Fig. 13: the ζ nearest 0.05.
        let (k, (z, _)) = runs
            .iter()
            .enumerate()
            .min_by(|x, y| (x.1.0 - 0.05).abs().total_cmp(&(y.1.0 - 0.05).abs()))
            .expect("at least one run");
        line_plot(&dir.join("acceleration-A.png"), &panel(k, *z))?;
    }
    write_damping(dir, &rows, title, duration)?;
    Ok(rows)
}

/// `horizontal` → `Horizontal`.
fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map_or(String::new(), |f| f.to_uppercase().chain(c).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A damped fundamental plus a 10 % second mode at 2.99 f₁ (as at the top of the stone
    /// wall), undamped or damped alike.
    fn two_modes(zeta: f64) -> (Vec<f64>, Vec<f64>) {
        let (f1, f2) = (12.0, 2.99 * 12.0);
        let w1 = 2.0 * std::f64::consts::PI * f1;
        let w2 = 2.0 * std::f64::consts::PI * f2;
        let t: Vec<f64> = (0..30_000).map(|i| i as f64 * 1e-4).collect();
        let x = t
            .iter()
            .map(|&t| {
                (-zeta * w1 * t).exp() * (w1 * t).cos()
                    + 0.1 * (-zeta * w2 * t).exp() * (w2 * t + 0.3).cos()
            })
            .collect();
        (t, x)
    }

    #[test]
    fn the_low_pass_removes_the_second_modes_bias() {
        for zeta in [0.0, 0.0005, 0.002] {
            let (t, x) = two_modes(zeta);
            let raw = damping::estimate(&t, &x, 0.5).unwrap();
            let e = fundamental(&t, &x, 0.5, 1.0 / raw.frequency_hz).unwrap();
            assert!((e.frequency_hz - 12.0).abs() < 1e-3, "{e:?}");
            assert!(
                (e.damping_ratio - zeta).abs() < 3e-5,
                "ζ = {zeta}: {e:?} (raw {raw:?})"
            );
        }
        // Without the low-pass the undamped signal looks damped.
        let (t, x) = two_modes(0.0);
        assert!(damping::estimate(&t, &x, 0.5).unwrap().damping_ratio.abs() > 1e-4);
    }

    #[test]
    fn envelope_keeps_extremes_in_time_order() {
        let p: Vec<(f64, f64)> = (0..10_000)
            .map(|i| (i as f64, ((i * 7919) % 101) as f64 - 50.0))
            .collect();
        let e = envelope(&p, 100);
        assert!(e.len() <= 200);
        assert!(e.windows(2).all(|w| w[1].0 > w[0].0));
        assert_eq!(
            e.iter().map(|q| q.1).fold(f64::NEG_INFINITY, f64::max),
            50.0
        );
        assert_eq!(e.iter().map(|q| q.1).fold(f64::INFINITY, f64::min), -50.0);
        assert_eq!(envelope(&p[..10], 100), p[..10].to_vec());
    }
}
