//! The double FFT: the amplitude spectrum of a strip over circular frequency ω ≥ 0 (rad/s) and
//! wave number ξ ≥ 0 along the strip (rad/m; shown as ξa).
//!
//! For each component: the window-weighted least-squares line through every block's record is
//! subtracted (static offsets and a slow drift do not leak from ω = 0), the record is multiplied by the separable window
//! of [`super::window`] (Hann in time, Blackman–Harris along the strip), zero-padded to the next power of two at or above `pad` times its
//! length in each dimension (this interpolates the spectrum for peak finding; it does not
//! change the resolution), and transformed in time and along the strip with rustfft. A real
//! field's spectrum at (−ξ, −ω) is the conjugate of that at (ξ, ω), so only ω ≥ 0 is kept; waves
//! running either way along the strip (ξ and −ξ) are added in power into one column |ξ|:
//! A(|ξ|, ω) = √(|S(ξ, ω)|² + |S(−ξ, ω)|²). Amplitudes are scaled by 2 / (Σw_t Σw_x), so a
//! plane wave A cos(ξx − ωt + φ) on bin centres reads A.
//!
//! Bins: ω_m = 2π m / (N_t Δt) for m = 0 … N_t/2 and ξ_k = 2π k / (N_x d) for k = 0 … N_x/2
//! (N_t, N_x the padded lengths, Δt the sampling interval, d the block spacing). The resolution
//! is that of the record, not of the padding: Δω = 2π/T with T = n_times·Δt, Δξ = 2π/L with
//! L = n_blocks·d. The Nyquist limits are ω_N = π/Δt and ξ_N = π/d; along a row of the
//! running bond (d = 2a1) ξ_N·a1 = π/2 ≈ 1.571, and up a column (d = 2a2) ξ_N·a2 = π/2 too.

use super::window::{coherent_gain, space_window, time_window, weighted_trend};
use continuumnize_formats::strips::{Direction, Strip};
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use std::f64::consts::PI;

/// How the spectrum is computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpectrumOptions {
    /// Zero-padding factor in each dimension (1 = none; default 2).
    pub pad: usize,
}

impl Default for SpectrumOptions {
    /// Padding 2.
    fn default() -> Self {
        SpectrumOptions { pad: 2 }
    }
}

/// The resolution and the limits of a strip's spectrum.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Resolution {
    /// Record length T = n_times·Δt, s.
    pub duration: f64,
    /// Strip length L = n_blocks·d, m.
    pub length: f64,
    /// Sampling interval Δt, s.
    pub dt: f64,
    /// Block spacing d, m.
    pub spacing: f64,
    /// Frequency resolution Δω = 2π/T, rad/s.
    pub d_omega: f64,
    /// Wave-number resolution Δξ = 2π/L, rad/m.
    pub d_xi: f64,
    /// Δξ·a (dimensionless).
    pub d_xia: f64,
    /// Nyquist frequency ω_N = π/Δt, rad/s.
    pub nyquist_omega: f64,
    /// Nyquist wave number ξ_N = π/d, rad/m.
    pub nyquist_xi: f64,
    /// ξ_N·a (dimensionless).
    pub nyquist_xia: f64,
}

impl Resolution {
    /// The resolution of a strip whose ξ is normalised by `a` (m).
    pub fn of(strip: &Strip, a: f64) -> Self {
        let h = &strip.header;
        let (duration, length, spacing) = (h.duration(), h.length(), h.spacing());
        Resolution {
            duration,
            length,
            dt: h.dt,
            spacing,
            d_omega: 2.0 * PI / duration,
            d_xi: 2.0 * PI / length,
            d_xia: 2.0 * PI / length * a,
            nyquist_omega: PI / h.dt,
            nyquist_xi: PI / spacing,
            nyquist_xia: PI / spacing * a,
        }
    }
}

/// The amplitude spectrum of one strip: rows ω (ascending), columns ξ (ascending).
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    /// The strip's name.
    pub name: String,
    /// Along which direction ξ runs.
    pub direction: Direction,
    /// The length that normalises ξ, m.
    pub a: f64,
    /// Its name (`a1`, `a2`, `a` from the header, or `d/2`).
    pub a_name: String,
    /// Column wave numbers ξ_k ≥ 0, rad/m.
    pub xi: Vec<f64>,
    /// Row frequencies ω_m ≥ 0, rad/s.
    pub omega: Vec<f64>,
    /// The recorded components.
    pub components: Vec<String>,
    /// Their weights √m or √I (see [`super::combine`]).
    pub weights: Vec<f64>,
    /// Per component, row-major `[row · n_xi + column]` amplitudes, m or rad.
    pub amplitude: Vec<Vec<f64>>,
    /// The combined (mass-weighted) amplitude, row-major, √kg·m.
    pub combined: Vec<f64>,
    /// Resolution and Nyquist limits.
    pub resolution: Resolution,
    /// Padded transform lengths (time, space).
    pub padded: (usize, usize),
    /// Unpadded record lengths (n_times, n_blocks).
    pub record: (usize, usize),
}

impl Spectrum {
    /// Number of ξ columns.
    pub fn n_xi(&self) -> usize {
        self.xi.len()
    }

    /// Number of ω rows.
    pub fn n_omega(&self) -> usize {
        self.omega.len()
    }

    /// ξ_k·a of column `k` (dimensionless).
    pub fn xia(&self, k: usize) -> f64 {
        self.xi[k] * self.a
    }

    /// Combined amplitude at row `m`, column `k`, √kg·m.
    pub fn at(&self, m: usize, k: usize) -> f64 {
        self.combined[m * self.n_xi() + k]
    }

    /// Padded ω bins per resolution bin Δω (≥ 1).
    pub fn omega_bins_per_resolution(&self) -> f64 {
        self.padded.0 as f64 / self.record.0 as f64
    }

    /// Padded ξ bins per resolution bin Δξ (≥ 1).
    pub fn xi_bins_per_resolution(&self) -> f64 {
        self.padded.1 as f64 / self.record.1 as f64
    }
}

/// The double FFT of `strip` (see the module documentation); `a` (m) normalises ξ, `weights`
/// are the components' √m or √I.
pub fn spectrum(
    strip: &Strip,
    a: (String, f64),
    weights: &[f64],
    opts: SpectrumOptions,
) -> Spectrum {
    spectrum_scaled(strip, a, weights, None, opts)
}

/// [`spectrum`] of a strip whose blocks differ in mass: `block_scale[c][j]` multiplies component c
/// of block j before the transforms (√(m_j/m̄) for a translation, √(I_j/Ī) for a rotation, with
/// `weights` the √m̄ and √Ī of the reference), so the combined spectrum is that of √(m_j)·u_j.
pub fn spectrum_scaled(
    strip: &Strip,
    a: (String, f64),
    weights: &[f64],
    block_scale: Option<&[Vec<f64>]>,
    opts: SpectrumOptions,
) -> Spectrum {
    let h = &strip.header;
    let (nt, nb, nc) = (h.n_times, h.n_blocks, h.components.len());
    let pad = opts.pad.max(1);
    let nt_pad = (nt * pad).next_power_of_two();
    let nx_pad = (nb * pad).next_power_of_two();
    let nw = nt_pad / 2 + 1;
    let nk = nx_pad / 2 + 1;
    let wt = time_window(nt);
    let wx = space_window(nb);
    let scale = 2.0 / (coherent_gain(&wt) * coherent_gain(&wx));
    let mut planner = FftPlanner::<f64>::new();
    let ft = planner.plan_fft_forward(nt_pad);
    let fx = planner.plan_fft_forward(nx_pad);
    let mut amplitude = Vec::with_capacity(nc);
    let mut rows = vec![Complex::new(0.0, 0.0); nw * nx_pad];
    let mut buf = vec![Complex::new(0.0, 0.0); nt_pad];
    let mut record = vec![0.0; nt];
    for c in 0..nc {
        rows.iter_mut().for_each(|z| *z = Complex::new(0.0, 0.0));
        for j in 0..nb {
            for (i, r) in record.iter_mut().enumerate() {
                *r = strip.value(i, j, c);
            }
            if let Some(f) = block_scale.map(|s| s[c][j]) {
                record.iter_mut().for_each(|r| *r *= f);
            }
            let (c0, c1) = weighted_trend(&wt, &record);
            for (i, z) in buf.iter_mut().enumerate() {
                *z = if i < nt {
                    Complex::new((record[i] - c0 - c1 * i as f64) * wt[i] * wx[j], 0.0)
                } else {
                    Complex::new(0.0, 0.0)
                };
            }
            ft.process(&mut buf);
            for m in 0..nw {
                rows[m * nx_pad + j] = buf[m];
            }
        }
        // Every row of `rows` is one FFT of length nx_pad.
        fx.process(&mut rows);
        let mut amp = vec![0.0; nw * nk];
        for m in 0..nw {
            let row = &rows[m * nx_pad..(m + 1) * nx_pad];
            for k in 0..nk {
                let p = if k == 0 || 2 * k == nx_pad {
                    row[k].norm_sqr()
                } else {
                    row[k].norm_sqr() + row[nx_pad - k].norm_sqr()
                };
                amp[m * nk + k] = p.sqrt() * scale;
            }
        }
        amplitude.push(amp);
    }
    let mut combined = vec![0.0; nw * nk];
    for (amp, w) in amplitude.iter().zip(weights) {
        for (s, v) in combined.iter_mut().zip(amp) {
            *s += (w * v).powi(2);
        }
    }
    combined.iter_mut().for_each(|v| *v = v.sqrt());
    let resolution = Resolution::of(strip, a.1);
    Spectrum {
        name: h.name.clone(),
        direction: h.direction,
        a: a.1,
        a_name: a.0,
        xi: (0..nk)
            .map(|k| 2.0 * PI * k as f64 / (nx_pad as f64 * resolution.spacing))
            .collect(),
        omega: (0..nw)
            .map(|m| 2.0 * PI * m as f64 / (nt_pad as f64 * h.dt))
            .collect(),
        components: h.components.clone(),
        weights: weights.to_vec(),
        amplitude,
        combined,
        resolution,
        padded: (nt_pad, nx_pad),
        record: (nt, nb),
    }
}
