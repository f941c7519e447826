//! The active region: the blocks a disturbance can have reached. Every row keeps a local range
//! of blocks that are updated; it only grows, as a disc of radius
//!
//! ```text
//! R(t) = (1 + margin) · v_g,max · t + pad,      pad = 16 max|2r| + the source's own extent
//! ```
//!
//! around each source (v_g,max: the largest ISC group velocity over the Brillouin zone). Blocks
//! outside have u = v = 0 exactly and are not touched; the lattice's response ahead of the
//! fastest wave front decays faster than exponentially, so a run with the active region matches
//! a full-domain run to round-off (tested to 1e-12).

use super::lattice::Lattice;

/// Neighbour spacings added to the radius (what the lattice lets through ahead of the fastest
/// wave at early times, when the margin on v_g,max·t is still small).
pub const PAD_HOPS: f64 = 16.0;

/// A disc a disturbance starts from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Origin {
    /// Centre, m.
    pub centre: [f64; 2],
    /// Radius of the source itself, m.
    pub radius: f64,
}

impl Origin {
    /// The centroid of `blocks` and the largest distance of one of them from it.
    pub fn of(lat: &Lattice, blocks: &[usize]) -> Origin {
        let n = blocks.len().max(1) as f64;
        let centre = [
            blocks.iter().map(|&b| lat.x[b]).sum::<f64>() / n,
            blocks.iter().map(|&b| lat.y[b]).sum::<f64>() / n,
        ];
        let radius = blocks
            .iter()
            .map(|&b| (lat.x[b] - centre[0]).hypot(lat.y[b] - centre[1]))
            .fold(0.0, f64::max);
        Origin { centre, radius }
    }
}

/// The active range of every row.
#[derive(Clone, Debug)]
pub struct ActiveRegion {
    origins: Vec<Origin>,
    speed: f64,
    pad: f64,
    /// Local active range [lo, hi) of each row.
    pub ranges: Vec<(u32, u32)>,
    full: bool,
}

impl ActiveRegion {
    /// Every block active.
    pub fn full(lat: &Lattice) -> Self {
        ActiveRegion {
            origins: Vec::new(),
            speed: 0.0,
            pad: 0.0,
            ranges: lat.rows.iter().map(|r| (0, r.len as u32)).collect(),
            full: true,
        }
    }

    /// Growing from `origins` at `speed` (m/s, margin included).
    pub fn growing(lat: &Lattice, origins: Vec<Origin>, speed: f64) -> Self {
        let pad = PAD_HOPS * lat.max_step() + lat.half[0].hypot(lat.half[1]);
        let mut a = ActiveRegion {
            origins,
            speed,
            pad,
            ranges: vec![(0, 0); lat.rows.len()],
            full: false,
        };
        a.update(lat, 0.0);
        a
    }

    /// Whether every block is active.
    pub fn is_full(&self) -> bool {
        self.full
    }

    /// Grows the region to cover what can be reached by time `t` (s).
    pub fn update(&mut self, lat: &Lattice, t: f64) {
        if self.full {
            return;
        }
        let b1 = lat.basis[0];
        let aa = b1[0] * b1[0] + b1[1] * b1[1];
        let mut all = true;
        for (row, range) in lat.rows.iter().zip(self.ranges.iter_mut()) {
            let p0 = [lat.x[row.start], lat.y[row.start]];
            for o in &self.origins {
                let r = self.speed * t + self.pad + o.radius;
                let d = [p0[0] - o.centre[0], p0[1] - o.centre[1]];
                let bb = 2.0 * (d[0] * b1[0] + d[1] * b1[1]);
                let cc = d[0] * d[0] + d[1] * d[1] - r * r;
                let disc = bb * bb - 4.0 * aa * cc;
                if disc < 0.0 {
                    continue;
                }
                let sq = disc.sqrt();
                let lo = ((-bb - sq) / (2.0 * aa)).ceil().max(0.0);
                let hi = ((-bb + sq) / (2.0 * aa)).floor().min(row.len as f64 - 1.0);
                if hi < lo {
                    continue;
                }
                let (lo, hi) = (lo as u32, hi as u32 + 1);
                *range = if range.0 == range.1 {
                    (lo, hi)
                } else {
                    (range.0.min(lo), range.1.max(hi))
                };
            }
            all &= *range == (0, row.len as u32);
        }
        self.full = all;
    }

    /// Number of active blocks.
    pub fn count(&self) -> usize {
        self.ranges.iter().map(|r| (r.1 - r.0) as usize).sum()
    }
}
