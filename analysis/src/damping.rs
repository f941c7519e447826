//! Equivalent viscous damping of a free translational response: the fundamental frequency
//! and the logarithmic decrement of its peaks.
//!
//! # Method
//! The signal (a displacement at a point, say) is first smoothed by a moving average over a
//! tenth of the fundamental period, which removes the high-frequency content that the sudden
//! release excites (the paper's Fig. 13) without touching the fundamental; the period for that
//! comes from the lowest strong peak of the Hann-windowed spectrum. The fundamental frequency is then
//! the mean spacing of the upward zero crossings of the band-passed signal (moving averages
//! over T/10 less over T). The positive peaks between crossings give the logarithmic decrement by a least-squares
//! line through ln(peak) against peak time: δ = −slope · T, ζ = δ / √(4π² + δ²). A least-squares
//! fit over every peak is far less sensitive to one noisy peak than the two-peak formula.

/// The estimate.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct DampingEstimate {
    /// Fundamental frequency, Hz.
    pub frequency_hz: f64,
    /// Logarithmic decrement per period.
    pub log_decrement: f64,
    /// Equivalent viscous damping ratio.
    pub damping_ratio: f64,
    /// Peaks used.
    pub peaks: usize,
}

/// Why no estimate can be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DampingError {
    /// Too few samples, crossings or peaks.
    #[error("cannot estimate damping: {0}")]
    TooShort(String),
    /// A time or value that is not finite, or times not increasing.
    #[error("cannot estimate damping: {0}")]
    BadInput(String),
}

/// Estimates the fundamental frequency and damping ratio of `values` sampled at `times`
/// (seconds, increasing); only samples at `t ≥ skip` are used.
pub fn estimate(times: &[f64], values: &[f64], skip: f64) -> Result<DampingEstimate, DampingError> {
    if times.len() != values.len() {
        return Err(DampingError::BadInput(
            "times and values differ in length".into(),
        ));
    }
    if times.iter().chain(values).any(|v| !v.is_finite()) {
        return Err(DampingError::BadInput("non-finite sample".into()));
    }
    if times.windows(2).any(|w| w[1] <= w[0]) {
        return Err(DampingError::BadInput("times must increase".into()));
    }
    let start = times.partition_point(|t| *t < skip);
    let (t, x) = (&times[start..], &values[start..]);
    if t.len() < 16 {
        return Err(DampingError::TooShort(format!(
            "{} samples after t = {skip} s",
            t.len()
        )));
    }
    // A first estimate of the period from the spectrum, then smooth over T/10 and count crossings.
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let raw_period =
        spectral_period(x, dt).ok_or_else(|| DampingError::TooShort("no spectral peak".into()))?;
    // Band-pass: a moving average over T/10 less one over T. A linear filter keeps the decay
    // rate of a damped sinusoid exactly, and removes the slow drift of the mean that would bias
    // crossings late in the record; half a period at each end (edge effects) is dropped.
    let width = ((raw_period / 10.0 / dt).round() as usize).max(1);
    let long = ((raw_period / dt).round() as usize).max(1);
    let (fast, slow) = (moving_average(x, width), moving_average(x, long));
    let edge = (long / 2).min(t.len() / 4);
    let band: Vec<f64> = fast.iter().zip(&slow).map(|(a, b)| a - b).collect();
    let (t, smooth) = (&t[edge..t.len() - edge], &band[edge..band.len() - edge]);
    let period = period(t, smooth)
        .ok_or_else(|| DampingError::TooShort("fewer than two zero crossings".into()))?;
    // Peaks: the maximum of each positive half-cycle.
    let mut peaks: Vec<(f64, f64)> = Vec::new();
    let mut best: Option<(f64, f64)> = None;
    for i in 0..smooth.len() {
        let y = smooth[i];
        if y > 0.0 {
            if best.is_none_or(|b| y > b.1) {
                best = Some((t[i], y));
            }
        } else if let Some(b) = best.take() {
            peaks.push(b);
        }
    }
    if peaks.len() < 3 {
        return Err(DampingError::TooShort(format!(
            "{} peaks (need 3)",
            peaks.len()
        )));
    }
    let n = peaks.len() as f64;
    let (st, sy) = peaks
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1.ln()));
    let (mt, my) = (st / n, sy / n);
    let (num, den) = peaks.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.0 - mt) * (p.1.ln() - my), b + (p.0 - mt).powi(2))
    });
    let slope = num / den;
    let delta = -slope * period;
    Ok(DampingEstimate {
        frequency_hz: 1.0 / period,
        log_decrement: delta,
        damping_ratio: delta / (4.0 * std::f64::consts::PI.powi(2) + delta * delta).sqrt(),
        peaks: peaks.len(),
    })
}

/// The period of the lowest strong peak of the Hann-windowed amplitude spectrum (parabolic
/// interpolation between bins), s.
fn spectral_period(x: &[f64], dt: f64) -> Option<f64> {
    use rustfft::{FftPlanner, num_complex::Complex};
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut buf: Vec<Complex<f64>> = x
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1) as f64).cos();
            Complex::new((v - mean) * w, 0.0)
        })
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let amp: Vec<f64> = buf[..n / 2].iter().map(|c| c.norm()).collect();
    // The fundamental is the lowest mode: the lowest-frequency local maximum within a factor 3
    // of the largest (a strong high-frequency transient must not be taken for it).
    let top = amp.iter().skip(2).copied().fold(0.0, f64::max);
    let k = (2..amp.len().saturating_sub(1))
        .find(|&i| amp[i] >= top / 3.0 && amp[i] >= amp[i - 1] && amp[i] >= amp[i + 1])?;
    let (a, b, c) = (amp[k - 1], amp[k], amp[k + 1]);
    let shift = 0.5 * (a - c) / (a - 2.0 * b + c);
    let f = (k as f64 + if shift.is_finite() { shift } else { 0.0 }) / (n as f64 * dt);
    (f > 0.0).then(|| 1.0 / f)
}

/// Mean spacing of upward zero crossings (linear interpolation), s.
fn period(t: &[f64], x: &[f64]) -> Option<f64> {
    let mut crossings = Vec::new();
    for i in 1..x.len() {
        let (a, b) = (x[i - 1], x[i]);
        if a < 0.0 && b >= 0.0 {
            crossings.push(t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a));
        }
    }
    (crossings.len() >= 2)
        .then(|| (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64)
}

/// Centred moving average of odd width ≥ `width` (shrinking at the ends).
pub fn moving_average(x: &[f64], width: usize) -> Vec<f64> {
    let half = width / 2;
    let mut prefix = vec![0.0; x.len() + 1];
    for (i, v) in x.iter().enumerate() {
        prefix[i + 1] = prefix[i] + v;
    }
    (0..x.len())
        .map(|i| {
            let (lo, hi) = (i.saturating_sub(half), (i + half + 1).min(x.len()));
            (prefix[hi] - prefix[lo]) / (hi - lo) as f64
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn damped(zeta: f64, f: f64, noise: f64) -> (Vec<f64>, Vec<f64>) {
        let w = 2.0 * std::f64::consts::PI * f;
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let mut seed = 12345u64;
        let mut rand = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let t: Vec<f64> = (0..20000).map(|i| i as f64 * 1e-4).collect();
        let x = t
            .iter()
            .map(|&t| {
                (-zeta * w * t).exp() * (wd * t).cos()
                    + noise * (2.0 * std::f64::consts::PI * 40.0 * f * t).sin() * (-t).exp()
                    + 1e-4 * rand()
            })
            .collect();
        (t, x)
    }

    #[test]
    fn recovers_known_damping_and_frequency() {
        for zeta in [0.005, 0.02, 0.05, 0.1] {
            let (t, x) = damped(zeta, 5.0, 0.2);
            let e = estimate(&t, &x, 0.0).unwrap();
            assert!(
                (e.frequency_hz - 5.0 * (1.0 - zeta * zeta).sqrt()).abs() < 0.02,
                "{e:?}"
            );
            assert!(
                (e.damping_ratio - zeta).abs() < 0.1 * zeta + 2e-4,
                "ζ = {zeta}: {e:?}"
            );
        }
    }

    #[test]
    fn undamped_gives_zero() {
        let (t, x) = damped(0.0, 3.0, 0.0);
        let e = estimate(&t, &x, 0.0).unwrap();
        assert!(e.damping_ratio.abs() < 1e-3, "{e:?}");
    }

    #[test]
    fn rejects_what_it_cannot_use() {
        assert!(estimate(&[0.0, 1.0], &[1.0, 2.0], 0.0).is_err());
        assert!(estimate(&[0.0, 1.0], &[1.0], 0.0).is_err());
        assert!(estimate(&[0.0, f64::NAN], &[1.0, 1.0], 0.0).is_err());
        let t: Vec<f64> = (0..100).map(|i| i as f64).collect();
        assert!(matches!(
            estimate(&t, &t, 0.0),
            Err(DampingError::TooShort(_))
        ));
    }
}
