//! Sources: the Eq. 10 pulse prescribed on one DOF of a set of blocks, and distributed edge
//! loads.
//!
//! Eq. 10 as printed: f(t) = 2/(3√3) · A · (sin(ωt/2) − ½ sin ωt) for 0 ≤ t ≤ 4π/ω, 0 after.
//! Its extremes are ±A/2 (at ωt = 4π/3 and 8π/3), so A is the peak-to-peak amplitude; f, f′ and
//! f″ vanish at both ends, so releasing the block when the pulse ends is smooth.

/// A DOF of a block: u1, u2 or θ3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Component {
    /// Translation along x, m.
    #[serde(rename = "u1")]
    U1,
    /// Translation along y, m.
    #[serde(rename = "u2")]
    U2,
    /// Rotation about z, rad.
    #[serde(rename = "theta3")]
    Theta3,
}

impl Component {
    /// Index in (u1, u2, θ3).
    pub fn index(self) -> usize {
        match self {
            Component::U1 => 0,
            Component::U2 => 1,
            Component::Theta3 => 2,
        }
    }

    /// Name as in scenes and CSV headers.
    pub fn name(self) -> &'static str {
        match self {
            Component::U1 => "u1",
            Component::U2 => "u2",
            Component::Theta3 => "theta3",
        }
    }
}

/// The Eq. 10 pulse.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Pulse {
    /// Amplitude A, m or rad (peak-to-peak of f).
    pub amplitude: f64,
    /// Circular frequency ω, rad/s.
    pub omega: f64,
}

impl Pulse {
    /// Duration 4π/ω, s.
    pub fn duration(&self) -> f64 {
        4.0 * std::f64::consts::PI / self.omega
    }

    /// f(t), m or rad.
    pub fn value(&self, t: f64) -> f64 {
        if t <= 0.0 || t >= self.duration() {
            return 0.0;
        }
        let x = self.omega * t;
        2.0 / (3.0 * 3f64.sqrt()) * self.amplitude * ((0.5 * x).sin() - 0.5 * x.sin())
    }

    /// f′(t), m/s or rad/s.
    pub fn rate(&self, t: f64) -> f64 {
        if t <= 0.0 || t >= self.duration() {
            return 0.0;
        }
        let x = self.omega * t;
        2.0 / (3.0 * 3f64.sqrt()) * self.amplitude * 0.5 * self.omega * ((0.5 * x).cos() - x.cos())
    }
}

/// A pulse prescribed on one component of a set of blocks.
#[derive(Clone, Debug, PartialEq)]
pub struct Prescribed {
    /// The blocks (flat indices).
    pub blocks: Vec<usize>,
    /// The prescribed DOF.
    pub component: Component,
    /// The waveform.
    pub pulse: Pulse,
    /// Keep the DOF at 0 after the pulse (a fixed point) instead of releasing it.
    pub hold: bool,
}

impl Prescribed {
    /// Whether the motion from t to t + Δt is prescribed (the kick at t).
    pub fn active_at(&self, t: f64) -> bool {
        self.hold || t < self.pulse.duration()
    }
}
