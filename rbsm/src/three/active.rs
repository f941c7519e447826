//! The active region of a 3D wall: the 2D active region ([`crate::active`]) of the leaf's plane
//! layout, the same for every leaf. A disturbance that has travelled a distance R has moved at
//! most R in the wall plane, so the plane's discs (radius (1 + margin) v_g t + pad, with v_g
//! the largest in-plane group speed of 3D ISC, [`super::limits::Limits3`]) cover what it can
//! have reached in every leaf.

use super::lattice::Lattice3;
use crate::active::{ActiveRegion, Origin};

/// The active range of every row of a 3D lattice.
#[derive(Clone, Debug)]
pub struct ActiveRegion3 {
    plane: ActiveRegion,
    /// Local active range [lo, hi) of each row (leaf by leaf, as the lattice's rows).
    pub ranges: Vec<(u32, u32)>,
}

impl ActiveRegion3 {
    /// Every block active.
    pub fn full(lat: &Lattice3) -> Self {
        let plane = ActiveRegion::full(&lat.plane);
        Self::spread(lat, plane)
    }

    /// Growing from the blocks `sources` (each a set of flat indices) at `speed` (m/s, margin
    /// included).
    pub fn growing(lat: &Lattice3, sources: &[&[usize]], speed: f64) -> Self {
        let n = lat.per_leaf();
        let origins = sources
            .iter()
            .map(|b| {
                let plane: Vec<usize> = b.iter().map(|&k| k % n).collect();
                Origin::of(&lat.plane, &plane)
            })
            .collect();
        Self::spread(lat, ActiveRegion::growing(&lat.plane, origins, speed))
    }

    fn spread(lat: &Lattice3, plane: ActiveRegion) -> Self {
        let ranges = (0..lat.leaves)
            .flat_map(|_| plane.ranges.iter().copied())
            .collect();
        ActiveRegion3 { plane, ranges }
    }

    /// Grows the region to cover what can be reached by time `t` (s).
    pub fn update(&mut self, lat: &Lattice3, t: f64) {
        if self.plane.is_full() {
            return;
        }
        self.plane.update(&lat.plane, t);
        let m = self.plane.ranges.len();
        for (k, r) in self.ranges.iter_mut().enumerate() {
            *r = self.plane.ranges[k % m];
        }
    }

    /// Whether every block is active.
    pub fn is_full(&self) -> bool {
        self.plane.is_full()
    }
}
