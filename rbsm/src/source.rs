//! Sources: the Eq. 10 pulse prescribed on one DOF of a set of blocks, and distributed edge
//! loads.
//!
//! Eq. 10 as printed: f(t) = 2/(3√3) · A · (sin(ωt/2) − ½ sin ωt) for 0 ≤ t ≤ 4π/ω, 0 after.
//! Its extremes are ±A/2 (at ωt = 4π/3 and 8π/3), so A is the peak-to-peak amplitude; f, f′ and
//! f″ vanish at both ends, so releasing the block when the pulse ends is smooth.

/// A DOF of a block: u1, u2 or θ3 (every packing), or u3, θ1, θ2 (3D packings only).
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
    /// Translation along z (out of the wall plane), m; 3D only.
    #[serde(rename = "u3")]
    U3,
    /// Rotation about x, rad; 3D only.
    #[serde(rename = "theta1")]
    Theta1,
    /// Rotation about y, rad; 3D only.
    #[serde(rename = "theta2")]
    Theta2,
}

impl Component {
    /// Index in (u1, u2, θ3), the DOFs of a 2D block.
    ///
    /// # Panics
    /// For u3, θ1 or θ2, which the scene check refuses on 2D packings.
    pub fn index(self) -> usize {
        match self {
            Component::U1 => 0,
            Component::U2 => 1,
            Component::Theta3 => 2,
            Component::U3 | Component::Theta1 | Component::Theta2 => {
                panic!("`{}` is not a DOF of a 2D block", self.name())
            }
        }
    }

    /// Index in (u1, u2, u3, θ1, θ2, θ3), the DOFs of a 3D block.
    pub fn dof(self) -> usize {
        match self {
            Component::U1 => 0,
            Component::U2 => 1,
            Component::U3 => 2,
            Component::Theta1 => 3,
            Component::Theta2 => 4,
            Component::Theta3 => 5,
        }
    }

    /// Whether it is a DOF of a 2D block (u1, u2, θ3).
    pub fn in_plane(self) -> bool {
        matches!(self, Component::U1 | Component::U2 | Component::Theta3)
    }

    /// Whether it is a translation.
    pub fn is_translation(self) -> bool {
        matches!(self, Component::U1 | Component::U2 | Component::U3)
    }

    /// Name as in scenes and CSV headers.
    pub fn name(self) -> &'static str {
        match self {
            Component::U1 => "u1",
            Component::U2 => "u2",
            Component::Theta3 => "theta3",
            Component::U3 => "u3",
            Component::Theta1 => "theta1",
            Component::Theta2 => "theta2",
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
