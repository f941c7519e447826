//! Branch labels from the polarisation: the share of kinetic energy along ξ (p), across ξ in
//! the plane (s), out of the plane (f, 3D), in rotation about z (r), in rotation about the
//! in-plane axes (t, 3D), and, for cells of several blocks, in relative translation of the
//! blocks (o, optical).

use nalgebra::Vector3;
use std::fmt;

/// A branch label.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Label {
    /// Pressure: translation along ξ.
    P,
    /// Shear: in-plane translation across ξ.
    S,
    /// Flexural: out-of-plane translation (3D).
    F,
    /// Rotation about z (the in-plane spin).
    R,
    /// Rotation about an in-plane axis: twist and tilt (3D).
    T,
    /// Relative translation of the blocks of a cell (an optical branch; several blocks only).
    O,
}

impl Label {
    /// Lower-case name as in CSV and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Label::P => "p",
            Label::S => "s",
            Label::F => "f",
            Label::R => "r",
            Label::T => "t",
            Label::O => "o",
        }
    }

    /// Every label, in share order (p, s, f, r, t, o). The one-block engine's shares are the
    /// first five; [`Label::O`] is last so that their indices are unchanged.
    pub const ALL: [Label; 6] = [Label::P, Label::S, Label::F, Label::R, Label::T, Label::O];
}

impl fmt::Display for Label {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl serde::Serialize for Label {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

/// Kinetic-energy shares (p, s, f, r, t), summing to one, of a mode given by its
/// mass-weighted amplitudes: translations `u` (√m·|U|) and rotations `w` (√I·|Θ|, per axis).
pub fn shares(u: &Vector3<f64>, w: &Vector3<f64>, along: &Vector3<f64>) -> [f64; 5] {
    let across = Vector3::new(-along.y, along.x, 0.0);
    let p = u.dot(along).powi(2);
    let s = u.dot(&across).powi(2);
    let f = u.z * u.z;
    let r = w.z * w.z;
    let t = w.x * w.x + w.y * w.y;
    let total = p + s + f + r + t;
    if total == 0.0 {
        return [0.0; 5];
    }
    let inv = 1.0 / total;
    [p * inv, s * inv, f * inv, r * inv, t * inv]
}

/// The label with the largest share, for shares in the order of [`Label::ALL`] (five for one
/// block, six with o; at most six are read).
pub fn dominant(shares: &[f64]) -> Label {
    // The best value kept in a register (the same strict `>`: the first of equal largest wins).
    let shares = &shares[..shares.len().min(Label::ALL.len())];
    let Some((&first, rest)) = shares.split_first() else {
        return Label::ALL[0];
    };
    let (mut best, mut value) = (0, first);
    for (i, &v) in rest.iter().enumerate() {
        if v > value {
            best = i + 1;
            value = v;
        }
    }
    Label::ALL[best]
}
