//! Six-DOF fields as a structure of arrays: u1, u2, u3 (m, m/s or N) and θ1, θ2, θ3 (rad,
//! rad/s or N·m), one value per block in flat lattice order.

/// Number of DOFs per block.
pub const DOFS: usize = 6;

/// The names of the six DOFs, as in scenes and CSV headers.
pub const NAMES: [&str; DOFS] = ["u1", "u2", "u3", "theta1", "theta2", "theta3"];

/// One value of each of the six DOFs per block.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Dofs6 {
    /// Components u1, u2, u3, θ1, θ2, θ3, each one value per block.
    pub c: [Vec<f64>; DOFS],
}

impl Dofs6 {
    /// `n` blocks of zeros.
    pub fn zeros(n: usize) -> Self {
        Dofs6 {
            c: std::array::from_fn(|_| vec![0.0; n]),
        }
    }

    /// Number of blocks.
    pub fn len(&self) -> usize {
        self.c[0].len()
    }

    /// Whether there are no blocks.
    pub fn is_empty(&self) -> bool {
        self.c[0].is_empty()
    }

    /// Component `c` (0..3 translations, 3..6 rotations) of block `n`.
    pub fn get(&self, n: usize, c: usize) -> f64 {
        self.c[c][n]
    }

    /// Sets component `c` of block `n`.
    pub fn set(&mut self, n: usize, c: usize, v: f64) {
        self.c[c][n] = v;
    }

    /// The six DOFs of block `n`.
    #[inline(always)]
    pub fn block(&self, n: usize) -> [f64; DOFS] {
        std::array::from_fn(|c| self.c[c][n])
    }

    /// The DOFs as one vector (the six of block 0, then block 1, ...).
    pub fn interleaved(&self) -> Vec<f64> {
        (0..self.len()).flat_map(|n| self.block(n)).collect()
    }

    /// Fields from an interleaved vector.
    pub fn from_interleaved(v: &[f64]) -> Self {
        let n = v.len() / DOFS;
        Dofs6 {
            c: std::array::from_fn(|c| (0..n).map(|i| v[DOFS * i + c]).collect()),
        }
    }

    /// Whether every value is finite.
    pub fn all_finite(&self) -> bool {
        self.c.iter().flatten().all(|v| v.is_finite())
    }

    /// Read-only view.
    pub fn view(&self) -> View6<'_> {
        View6 {
            c: std::array::from_fn(|c| self.c[c].as_slice()),
        }
    }

    /// Mutable view.
    pub fn view_mut(&mut self) -> ViewMut6<'_> {
        let [a, b, c, d, e, f] = &mut self.c;
        ViewMut6 {
            c: [a, b, c, d, e, f],
        }
    }
}

/// Read-only view of [`Dofs6`].
#[derive(Clone, Copy, Debug)]
pub struct View6<'a> {
    /// The six components.
    pub c: [&'a [f64]; DOFS],
}

/// Mutable view of [`Dofs6`] over flat indices `base..base + len`.
#[derive(Debug)]
pub struct ViewMut6<'a> {
    /// The six components.
    pub c: [&'a mut [f64]; DOFS],
}

impl<'a> ViewMut6<'a> {
    /// Splits at local index `at`.
    pub fn split_at(self, at: usize) -> (ViewMut6<'a>, ViewMut6<'a>) {
        let [a, b, c, d, e, f] = self.c.map(|s| s.split_at_mut(at));
        (
            ViewMut6 {
                c: [a.0, b.0, c.0, d.0, e.0, f.0],
            },
            ViewMut6 {
                c: [a.1, b.1, c.1, d.1, e.1, f.1],
            },
        )
    }
}
