//! Anti-aliased strokes on a pixel grid, because plotters' bitmap backend draws lines without
//! anti-aliasing (thick lines become runs of dots). Coverage is the exact-ish distance of each
//! pixel centre to the stroke's centre line, combined by maximum within one shape so joints and
//! overlapping dashes are not darkened twice; it also records which pixels any curve touched,
//! which is what legend placement and the figure tests look at.
//!
//! Coordinates are continuous pixels: pixel (i, j) covers [i, i+1) × [j, j+1).

/// Marker shapes (drawn filled).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// A disc.
    Circle,
    /// An axis-aligned square.
    Square,
    /// A square standing on a corner.
    Diamond,
    /// An upward triangle.
    Triangle,
}

/// A coverage buffer for one shape at a time, plus the union of everything drawn.
pub(crate) struct Canvas {
    w: usize,
    h: usize,
    /// Drawing is confined to this pixel rectangle `[x0, x1) × [y0, y1)`.
    clip: (i64, i64, i64, i64),
    cov: Vec<f32>,
    touched: Vec<u32>,
    /// Pixels some curve covers by at least 5 %.
    pub occupied: Vec<bool>,
}

impl Canvas {
    /// An empty canvas of `w`×`h` pixels drawing only inside `clip` (`x0, y0, x1, y1`, exclusive ends).
    pub fn new(w: usize, h: usize, clip: (i64, i64, i64, i64)) -> Self {
        Canvas {
            w,
            h,
            clip,
            cov: vec![0.0; w * h],
            touched: Vec::new(),
            occupied: vec![false; w * h],
        }
    }

    fn put(&mut self, x: i64, y: i64, c: f32) {
        let (x0, y0, x1, y1) = self.clip;
        if c <= 0.0 || x < x0.max(0) || y < y0.max(0) || x >= x1.min(self.w as i64) {
            return;
        }
        if y >= y1.min(self.h as i64) {
            return;
        }
        let i = y as usize * self.w + x as usize;
        if self.cov[i] == 0.0 {
            self.touched.push(i as u32);
        }
        if c > self.cov[i] {
            self.cov[i] = c.min(1.0);
        }
    }

    /// A segment `a`–`b` of half-width `hw` with round caps.
    pub fn segment(&mut self, a: (f64, f64), b: (f64, f64), hw: f64) {
        if !(a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite()) {
            return;
        }
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let len2 = dx * dx + dy * dy;
        let reach = hw + 1.0;
        let steep = dy.abs() > dx.abs();
        // Walk the major axis; on each line only the pixels within reach of the segment.
        let (ma, mb, na, nb) = if steep {
            (a.1, b.1, a.0, b.0)
        } else {
            (a.0, b.0, a.1, b.1)
        };
        let (lo, hi) = (ma.min(mb), ma.max(mb));
        let minor_at = |m: f64| {
            if (mb - ma).abs() < 1e-12 {
                na.min(nb)..=na.max(nb)
            } else {
                let t = ((m - ma) / (mb - ma)).clamp(0.0, 1.0);
                let v = na + t * (nb - na);
                v..=v
            }
        };
        let m_start = (lo - reach).floor() as i64;
        let m_end = (hi + reach).ceil() as i64;
        for m in m_start..=m_end {
            let mc = m as f64 + 0.5;
            let r1 = minor_at(mc - reach);
            let r2 = minor_at(mc + reach);
            let n_lo = r1.start().min(*r2.start()) - reach;
            let n_hi = r1.end().max(*r2.end()) + reach;
            for n in (n_lo.floor() as i64)..=(n_hi.ceil() as i64) {
                let (x, y) = if steep { (n, m) } else { (m, n) };
                let p = (x as f64 + 0.5, y as f64 + 0.5);
                let t = if len2 > 0.0 {
                    (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (qx, qy) = (a.0 + t * dx - p.0, a.1 + t * dy - p.1);
                let d = (qx * qx + qy * qy).sqrt();
                self.put(x, y, (hw + 0.5 - d).clamp(0.0, 1.0) as f32);
            }
        }
    }

    /// A polyline of width `width` px; `dash` alternates on/off lengths in px (empty = solid;
    /// an on-length of 0 gives round dots of diameter `width`).
    pub fn polyline(&mut self, pts: &[(f64, f64)], width: f64, dash: &[f64]) {
        let hw = 0.5 * width.max(0.5);
        if pts.len() == 1 {
            self.segment(pts[0], pts[0], hw);
            return;
        }
        if dash.is_empty() || dash.iter().sum::<f64>() <= 0.0 {
            for w in pts.windows(2) {
                self.segment(w[0], w[1], hw);
            }
            return;
        }
        // Position in the pattern carries across vertices so dashes do not restart at each one.
        let (mut k, mut left) = (0usize, dash[0]);
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
            let mut s = 0.0;
            while s < len || (len == 0.0 && s == 0.0) {
                let step = left.min(len - s);
                let at = |u: f64| {
                    if len > 0.0 {
                        (a.0 + (b.0 - a.0) * u / len, a.1 + (b.1 - a.1) * u / len)
                    } else {
                        a
                    }
                };
                if k % 2 == 0 {
                    self.segment(at(s), at(s + step), hw);
                }
                s += step;
                left -= step;
                if left <= 1e-9 {
                    k = (k + 1) % dash.len();
                    left = dash[k];
                }
                if len == 0.0 {
                    break;
                }
            }
        }
    }

    /// A filled marker of radius `r` px centred at `c`.
    pub fn marker(&mut self, c: (f64, f64), shape: Marker, r: f64) {
        if !(c.0.is_finite() && c.1.is_finite()) {
            return;
        }
        let reach = r * 1.5 + 1.0;
        for y in ((c.1 - reach).floor() as i64)..=((c.1 + reach).ceil() as i64) {
            for x in ((c.0 - reach).floor() as i64)..=((c.0 + reach).ceil() as i64) {
                let (px, py) = (x as f64 + 0.5 - c.0, y as f64 + 0.5 - c.1);
                // Signed distance to the shape's edge (negative inside), in px.
                let d = match shape {
                    Marker::Circle => (px * px + py * py).sqrt() - r,
                    Marker::Square => (px.abs().max(py.abs())) - 0.88 * r,
                    Marker::Diamond => (px.abs() + py.abs()) / std::f64::consts::SQRT_2 - 0.85 * r,
                    Marker::Triangle => {
                        // Equilateral, centroid at c, apex up (y grows downwards).
                        let s = 1.25 * r;
                        let e1 = py - 0.5 * s;
                        let e2 = (-py * 0.5 + px * 0.866) - 0.5 * s;
                        let e3 = (-py * 0.5 - px * 0.866) - 0.5 * s;
                        e1.max(e2).max(e3)
                    }
                };
                self.put(x, y, (0.5 - d).clamp(0.0, 1.0) as f32);
            }
        }
    }

    /// Hands every touched pixel with its coverage to `f`, marks them occupied and clears the shape.
    pub fn drain(&mut self, mut f: impl FnMut(i32, i32, f32)) {
        let w = self.w;
        for &i in &self.touched {
            let i = i as usize;
            let c = self.cov[i];
            if c > 0.05 {
                self.occupied[i] = true;
            }
            f((i % w) as i32, (i / w) as i32, c);
            self.cov[i] = 0.0;
        }
        self.touched.clear();
    }

    /// Whether any occupied pixel lies in `[x0, x1) × [y0, y1)`.
    pub fn any_occupied(&self, (x0, y0, x1, y1): (i64, i64, i64, i64)) -> bool {
        let (x0, x1) = (x0.max(0) as usize, (x1.max(0) as usize).min(self.w));
        let (y0, y1) = (y0.max(0) as usize, (y1.max(0) as usize).min(self.h));
        (y0..y1).any(|y| self.occupied[y * self.w + x0..y * self.w + x1.max(x0)].contains(&true))
    }

    /// Marks a rectangle as occupied (text that a legend must not cover either).
    pub fn occupy(&mut self, (x0, y0, x1, y1): (i64, i64, i64, i64)) {
        for y in y0.max(0)..y1.min(self.h as i64) {
            for x in x0.max(0)..x1.min(self.w as i64) {
                self.occupied[y as usize * self.w + x as usize] = true;
            }
        }
    }
}

/// A polyline with more than two vertices per pixel column reduced to each column's minimum
/// and maximum in the order they occur: every extreme is kept, the line stays connected, and
/// the drawing costs what the figure's width costs, not what the record's length does.
pub(crate) fn column_envelope(pts: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in pts {
        lo = lo.min(p.0);
        hi = hi.max(p.0);
    }
    let cols = (hi - lo).max(0.0) + 1.0;
    if (pts.len() as f64) <= 2.0 * cols + 2.0 {
        return pts.to_vec();
    }
    let mut out = Vec::with_capacity(2 * cols as usize + 4);
    let mut i = 0;
    while i < pts.len() {
        let col = pts[i].0.floor();
        let (mut jmin, mut jmax) = (i, i);
        let mut j = i;
        while j < pts.len() && pts[j].0.floor() == col {
            if pts[j].1 < pts[jmin].1 {
                jmin = j;
            }
            if pts[j].1 > pts[jmax].1 {
                jmax = j;
            }
            j += 1;
        }
        let last = j - 1;
        // First and last keep the joins to the neighbouring columns where they really are.
        let mut idx = vec![i, jmin, jmax, last];
        idx.sort_unstable();
        idx.dedup();
        out.extend(idx.into_iter().map(|k| pts[k]));
        i = j;
    }
    out
}
