//! Degree-of-freedom fields as a structure of arrays: u1, u2 (m or m/s or N) and θ3 (rad,
//! rad/s or N·m), one value per block in flat lattice order.

/// One value of each in-plane DOF per block.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Dofs {
    /// First translation component.
    pub u1: Vec<f64>,
    /// Second translation component.
    pub u2: Vec<f64>,
    /// Rotation about e3.
    pub th: Vec<f64>,
}

impl Dofs {
    /// `n` blocks of zeros.
    pub fn zeros(n: usize) -> Self {
        Dofs {
            u1: vec![0.0; n],
            u2: vec![0.0; n],
            th: vec![0.0; n],
        }
    }

    /// Number of blocks.
    pub fn len(&self) -> usize {
        self.u1.len()
    }

    /// Whether there are no blocks.
    pub fn is_empty(&self) -> bool {
        self.u1.is_empty()
    }

    /// Read-only view.
    pub fn view(&self) -> DofsRef<'_> {
        DofsRef {
            u1: &self.u1,
            u2: &self.u2,
            th: &self.th,
        }
    }

    /// Mutable view.
    pub fn view_mut(&mut self) -> DofsMut<'_> {
        DofsMut {
            u1: &mut self.u1,
            u2: &mut self.u2,
            th: &mut self.th,
        }
    }

    /// Component `c` (0: u1, 1: u2, 2: θ3) of block `n`.
    pub fn get(&self, n: usize, c: usize) -> f64 {
        match c {
            0 => self.u1[n],
            1 => self.u2[n],
            _ => self.th[n],
        }
    }

    /// Sets component `c` of block `n`.
    pub fn set(&mut self, n: usize, c: usize, v: f64) {
        match c {
            0 => self.u1[n] = v,
            1 => self.u2[n] = v,
            _ => self.th[n] = v,
        }
    }

    /// The DOFs as one vector (u1, u2, θ3 of block 0, then block 1, ...).
    pub fn interleaved(&self) -> Vec<f64> {
        (0..self.len())
            .flat_map(|n| [self.u1[n], self.u2[n], self.th[n]])
            .collect()
    }

    /// Fields from an interleaved vector.
    pub fn from_interleaved(v: &[f64]) -> Self {
        let n = v.len() / 3;
        Dofs {
            u1: (0..n).map(|i| v[3 * i]).collect(),
            u2: (0..n).map(|i| v[3 * i + 1]).collect(),
            th: (0..n).map(|i| v[3 * i + 2]).collect(),
        }
    }

    /// Whether every value is finite.
    pub fn all_finite(&self) -> bool {
        self.u1
            .iter()
            .chain(&self.u2)
            .chain(&self.th)
            .all(|v| v.is_finite())
    }
}

/// Read-only view of [`Dofs`].
#[derive(Clone, Copy, Debug)]
pub struct DofsRef<'a> {
    /// u1.
    pub u1: &'a [f64],
    /// u2.
    pub u2: &'a [f64],
    /// θ3.
    pub th: &'a [f64],
}

/// Mutable view of [`Dofs`] over flat indices `base..base + len`.
#[derive(Debug)]
pub struct DofsMut<'a> {
    /// u1.
    pub u1: &'a mut [f64],
    /// u2.
    pub u2: &'a mut [f64],
    /// θ3.
    pub th: &'a mut [f64],
}

impl<'a> DofsMut<'a> {
    /// Splits at local index `at`.
    pub fn split_at(self, at: usize) -> (DofsMut<'a>, DofsMut<'a>) {
        let (a1, b1) = self.u1.split_at_mut(at);
        let (a2, b2) = self.u2.split_at_mut(at);
        let (at_, bt) = self.th.split_at_mut(at);
        (
            DofsMut {
                u1: a1,
                u2: a2,
                th: at_,
            },
            DofsMut {
                u1: b1,
                u2: b2,
                th: bt,
            },
        )
    }
}
