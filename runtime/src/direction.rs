//! A direction of propagation in the x–y plane, with its unit explicit at construction.
//!
//! The dispersion solver works in radians and the command line in degrees; a bare `f64` made the
//! two easy to confuse (and easy to swap with the wave number ξ). [`Direction`] says which unit
//! it was given:
//!
//! ```
//! use continuumnize_runtime::Direction;
//! let d = Direction::degrees(90.0);
//! assert_eq!(d.as_radians(), 90f64.to_radians());
//! assert_eq!(Direction::radians(0.5).as_radians(), 0.5);
//! assert_eq!(Direction::X, Direction::degrees(0.0));
//! ```

use nalgebra::Vector3;

/// An angle θ from the x axis in the x–y plane (stored in radians).
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Default)]
pub struct Direction {
    radians: f64,
}

impl Direction {
    /// Along x (θ = 0).
    pub const X: Direction = Direction { radians: 0.0 };
    /// Along y (θ = 90°).
    pub const Y: Direction = Direction {
        radians: std::f64::consts::FRAC_PI_2,
    };

    /// θ given in degrees (converted with [`f64::to_radians`]).
    pub fn degrees(theta_deg: f64) -> Direction {
        Direction {
            radians: theta_deg.to_radians(),
        }
    }

    /// θ given in radians.
    pub const fn radians(theta: f64) -> Direction {
        Direction { radians: theta }
    }

    /// The direction of the in-plane vector (x, y) (`atan2(y, x)`).
    pub fn of_vector(x: f64, y: f64) -> Direction {
        Direction {
            radians: y.atan2(x),
        }
    }

    /// θ in radians.
    pub const fn as_radians(self) -> f64 {
        self.radians
    }

    /// θ in degrees.
    pub fn as_degrees(self) -> f64 {
        self.radians.to_degrees()
    }

    /// The unit vector (cos θ, sin θ, 0).
    pub fn unit(self) -> Vector3<f64> {
        crate::velocities::direction(self.radians)
    }
}

impl std::ops::Add for Direction {
    type Output = Direction;
    fn add(self, other: Direction) -> Direction {
        Direction::radians(self.radians + other.radians)
    }
}

impl std::fmt::Display for Direction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}°", self.as_degrees())
    }
}
