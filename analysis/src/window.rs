//! The window applied before the double FFT: Hann in time, Blackman–Harris along the strip.
//!
//! Why a window at all: the recorded field does not vanish at either end of the record (the
//! waves are still running when the recording stops, and the wall's edges cut the strip), so
//! without one every ridge leaks over the whole spectrum with sidelobes falling only as
//! 1/distance, and the weak p and s ridges beside the strong r ridge would drown.
//!
//! Why two different windows: the two directions leak differently.
//!
//! * **In time (Hann)**, leakage stays in the ridge's own ξ column, where the ridge rule of
//!   [`super::ridge`] compares every bin with its neighbours within one resolution bin. Hann's
//!   sidelobes (first at −31.5 dB, falling 18 dB per octave) decrease monotonically, so each is
//!   exceeded by a stronger flank within one bin and is never taken for a ridge; its main lobe
//!   (half-width two bins) is the narrowest of the usual windows with that property, which
//!   matters because the frequency resolution Δω = 2π/T is the scarce one (records are a few
//!   milliseconds).
//! * **Along the strip (Blackman–Harris, 4 terms)**, leakage goes into neighbouring columns; a
//!   dispersive ridge with group velocity v_g puts its ξ-sidelobes 2.5Δξ away, that is v_g·2.5Δξ
//!   away in ω within a column, where they are separate local maxima. With Hann they would stand
//!   at −31 dB and be extracted as spurious ridges; Blackman–Harris keeps every sidelobe below
//!   −92 dB, under the ridge rule's dynamic floor (−80 dB), at the price of a main lobe of
//!   half-width four bins — cheap, because a wall a few hundred blocks long gives Δξ·a ≈ 0.01.
//!
//! Both are the symmetric forms (zero, or nearly, at both ends). Amplitudes are normalised by
//! the coherent gains (Σ w): a plane wave A cos(ξx − ωt + φ) whose ξ and ω fall on bin centres
//! reads A at its peak.

use std::f64::consts::PI;

/// The symmetric Hann window of `n` points, w_i = sin²(π i / (n − 1)) (dimensionless).
pub fn hann(n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![1.0],
        _ => (0..n)
            .map(|i| {
                let s = (PI * i as f64 / (n - 1) as f64).sin();
                s * s
            })
            .collect(),
    }
}

/// Coefficients of the 4-term Blackman–Harris window (−92 dB sidelobes).
pub const BLACKMAN_HARRIS: [f64; 4] = [0.35875, 0.48829, 0.14128, 0.01168];

/// The symmetric 4-term Blackman–Harris window of `n` points (dimensionless).
pub fn blackman_harris(n: usize) -> Vec<f64> {
    let [a0, a1, a2, a3] = BLACKMAN_HARRIS;
    match n {
        0 => Vec::new(),
        1 => vec![1.0],
        _ => (0..n)
            .map(|i| {
                let x = 2.0 * PI * i as f64 / (n - 1) as f64;
                a0 - a1 * x.cos() + a2 * (2.0 * x).cos() - a3 * (3.0 * x).cos()
            })
            .collect(),
    }
}

/// Half-width of the space window's main lobe, in resolution bins Δξ (Blackman–Harris: 4).
/// Columns closer than this to ξ = 0 mix the waves running either way (ξ and −ξ fold onto |ξ|)
/// and are not analysed.
pub const SPACE_LOBE_BINS: f64 = 4.0;

/// The window in time (Hann), `n` samples.
pub fn time_window(n: usize) -> Vec<f64> {
    hann(n)
}

/// The window along the strip (Blackman–Harris), `n` blocks.
pub fn space_window(n: usize) -> Vec<f64> {
    blackman_harris(n)
}

/// The coherent gain Σ w of a window (dimensionless), by which amplitudes are divided.
pub fn coherent_gain(w: &[f64]) -> f64 {
    w.iter().sum()
}

/// The window-weighted least-squares line c0 + c1·i through x_i (i the sample index), as
/// (c0, c1): subtracted from every block's record before the transform, so that a static
/// offset or a slow drift (a rigid motion of the wall after the pulse) does not leak from ω = 0.
pub fn weighted_trend(w: &[f64], x: &[f64]) -> (f64, f64) {
    let (mut sw, mut si, mut sii, mut sx, mut six) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (i, (wi, xi)) in w.iter().zip(x).enumerate() {
        let t = i as f64;
        sw += wi;
        si += wi * t;
        sii += wi * t * t;
        sx += wi * xi;
        six += wi * t * xi;
    }
    let det = sw * sii - si * si;
    if sw <= 0.0 {
        return (0.0, 0.0);
    }
    if det.abs() <= 1e-12 * sw * sii.max(1.0) {
        return (sx / sw, 0.0);
    }
    ((sii * sx - si * six) / det, (sw * six - si * sx) / det)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_are_symmetric_and_peak_in_the_middle() {
        for w in [hann(9), blackman_harris(9)] {
            assert!(w[0].abs() < 1e-4);
            assert!((w[4] - 1.0).abs() < 1e-12);
            for i in 0..9 {
                assert!((w[i] - w[8 - i]).abs() < 1e-15);
            }
        }
        assert!((coherent_gain(&hann(1001)) - 500.0).abs() < 1e-9);
        assert!((coherent_gain(&blackman_harris(1001)) / 1000.0 - 0.35875).abs() < 1e-6);
    }

    #[test]
    fn trend_removes_a_weighted_line() {
        let w = hann(50);
        let x: Vec<f64> = (0..50).map(|i| 3.0 - 0.25 * i as f64).collect();
        let (c0, c1) = weighted_trend(&w, &x);
        assert!((c0 - 3.0).abs() < 1e-12 && (c1 + 0.25).abs() < 1e-12);
    }
}
