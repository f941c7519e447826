//! Wave fronts: the predicted p and s fronts of a point source from the long-wave velocities,
//! and the fronts measured along the sections P–P and S–S through the source (Figs. 4–6).
//!
//! # Predicted
//! A point source's front at time t is the wave (ray) surface: the envelope of the plane fronts
//! n(θ)·x = c(θ) t, i.e. x(θ) = t (c(θ) n + c′(θ) n⊥) with c the long-wave velocity of
//! [`continuumnize_runtime::velocities::long_waves`] (several blocks: [`continuumnize_runtime::bond::long_waves`];
//! shared by SOC, ISC and every order ≥ 2) and c′ = dc/dθ.
//! On the axes of the running and stack bonds c′ = 0, so there it is c(θ)·t·(cos θ, sin θ).
//!
//! # Measured
//! Along a section (the row through the source, or the column of blocks through it) the
//! relevant component is taken — along the section for the p front (P–P), across it for the s
//! front (S–S): for a vertical input P–P is vertical and S–S horizontal, for a horizontal input
//! the other way round. On each side of the source (beyond 3 blocks):
//!
//! 1. the leading packet is found: the outermost point where |value| exceeds 30 % of the side's
//!    maximum, followed inward to its local maximum A_lead;
//! 2. the leading edge is where |value|, going outward from that peak, first falls below
//!    ε = 20 % of A_lead (linear interpolation between blocks) — high enough to stay clear of
//!    the weak near field that runs ahead of the s pulse between the p and s arrivals;
//! 3. the leading edge lags the true front by the time the pulse takes to rise to ε of its
//!    peak; once the pulse has left the source that lag is nearly constant, so it is removed by
//!    following the leading edge in time: it is measured at 11 times evenly spread over
//!    [t_a, t] (t_a = max(t/2, min(1.25 T, 0.8 t)), T = 4π/ω the pulse duration), the front
//!    speed c_meas is the least-squares slope of edge position against time, and the measured
//!    front position is c_meas · t. The raw leading edge at t is reported too.
//!
//! The leading edge moves at the fastest group velocity present in the pulse: for the running
//! bond that is the long-wave velocity on every axis except the s wave along x, whose group
//! velocity rises with ξ (+4 % at ξa1 = 0.3), so the s front along x is the long-wave one only
//! for pulses long against the bricks (the paper's ω = 1.57e4 rad/s is).

use crate::active::Origin;
use crate::check::{Plan, long_wave};
use crate::fields::Dofs;
use crate::lattice::Lattice;
use crate::packing::ScenePacking;
use continuumnize_runtime::label::Label;
use std::f64::consts::PI;

/// Fraction of the leading packet's peak that marks its edge.
pub const EDGE_FRACTION: f64 = 0.2;
/// Fraction of the side's maximum that identifies the leading packet.
pub const PACKET_FRACTION: f64 = 0.3;
/// Number of times the leading edge is followed over.
pub const SAMPLES: usize = 11;

/// The times (steps) at which a snapshot at `step` follows the leading edge, for a pulse of
/// duration `pulse` (s) and time step `dt` (s).
pub fn sample_steps(step: usize, dt: f64, pulse: f64) -> Vec<usize> {
    let t = step as f64 * dt;
    let ta = (0.5 * t).max((1.25 * pulse).min(0.8 * t));
    let mut v: Vec<usize> = (0..SAMPLES)
        .map(|k| ((ta + (t - ta) * k as f64 / (SAMPLES - 1) as f64) / dt).round() as usize)
        .map(|s| s.min(step))
        .collect();
    v.dedup();
    v
}

/// The predicted front of wave `label` (p or s) around `centre` (m) at time `t` (s): the ray
/// surface, as a closed curve of `n` points.
pub fn wave_surface(
    d: &ScenePacking,
    centre: [f64; 2],
    t: f64,
    label: Label,
    n: usize,
) -> Vec<(f64, f64)> {
    let c: Vec<f64> = (0..n)
        .map(|k| {
            let th = 2.0 * PI * k as f64 / n as f64;
            let (p, s) = long_wave(d, th);
            if label == Label::P { p } else { s }
        })
        .collect();
    let h = 2.0 * PI / n as f64;
    let mut pts: Vec<(f64, f64)> = (0..n)
        .map(|k| {
            let th = h * k as f64;
            let dc = (c[(k + 1) % n] - c[(k + n - 1) % n]) / (2.0 * h);
            let (s, co) = th.sin_cos();
            (
                centre[0] + t * (c[k] * co - dc * s),
                centre[1] + t * (c[k] * s + dc * co),
            )
        })
        .collect();
    pts.push(pts[0]);
    pts
}

/// A line of blocks through the source and one component along it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Profile {
    /// Signed distance from the source along the section, m.
    pub s: Vec<f64>,
    /// The component (m).
    pub value: Vec<f64>,
}

/// The profile of component `comp` (0: u1, 1: u2) over `blocks`, distances from `centre`.
pub fn profile(
    lat: &Lattice,
    u: &Dofs,
    blocks: &[usize],
    centre: [f64; 2],
    horizontal: bool,
    comp: usize,
) -> Profile {
    let s = blocks
        .iter()
        .map(|&n| {
            if horizontal {
                lat.x[n] - centre[0]
            } else {
                lat.y[n] - centre[1]
            }
        })
        .collect();
    let value = blocks.iter().map(|&n| u.get(n, comp)).collect();
    Profile { s, value }
}

/// The leading edge (distance from the source, m) on side `side` (+1 or −1) of a profile.
pub fn leading_edge(p: &Profile, side: f64, min_distance: f64) -> Option<f64> {
    let mut pts: Vec<(f64, f64)> =
        p.s.iter()
            .zip(&p.value)
            .filter(|(s, _)| side * **s >= min_distance)
            .map(|(s, v)| (side * s, v.abs()))
            .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let amax = pts.iter().map(|q| q.1).fold(0.0, f64::max);
    if amax.is_nan() || amax <= 0.0 {
        return None;
    }
    let mut k = pts.iter().rposition(|q| q.1 >= PACKET_FRACTION * amax)?;
    while k > 0 && pts[k - 1].1 >= pts[k].1 {
        k -= 1;
    }
    let lead = pts[k].1;
    let level = EDGE_FRACTION * lead;
    let j = (k + 1..pts.len()).find(|&j| pts[j].1 < level)?;
    let (a, b) = (pts[j - 1], pts[j]);
    Some(a.0 + (b.0 - a.0) * (a.1 - level) / (a.1 - b.1))
}

/// One measured front.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Front {
    /// Snapshot time, s.
    pub time: f64,
    /// `P-P` or `S-S`.
    pub section: String,
    /// Direction of the side measured, degrees (0: +x, 90: +y, 180: −x, 270: −y).
    pub angle_deg: f64,
    /// `p` or `s`.
    pub wave: String,
    /// Component measured: `u1` or `u2`.
    pub component: String,
    /// Predicted position c·t from the source, m.
    pub predicted: f64,
    /// Measured position c_meas·t from the source (leading edge followed in time), m; null if
    /// no front was found.
    pub measured: Option<f64>,
    /// The raw leading edge at the snapshot time, m.
    pub leading_edge: Option<f64>,
    /// Number of times the leading edge was found at.
    pub samples: usize,
    /// Long-wave velocity, m/s.
    pub velocity_predicted: f64,
    /// Measured front speed (slope of the leading edge against time), m/s.
    pub velocity_measured: Option<f64>,
    /// (measured − predicted) / predicted.
    pub relative_error: Option<f64>,
}

/// A section to measure: which line, which component, which wave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectionSpec {
    /// `P-P` or `S-S`.
    pub name: &'static str,
    /// Horizontal line (the source's row) or vertical (a column of blocks).
    pub horizontal: bool,
    /// 0 (u1) or 1 (u2).
    pub component: usize,
    /// p or s.
    pub wave: Label,
}

/// The P–P and S–S sections for a translational input along component `input` (0: u1, 1: u2).
pub fn sections_for(input: usize) -> [SectionSpec; 2] {
    let vertical_input = input == 1;
    [
        // P–P runs along the input; the p wave's motion is along it.
        SectionSpec {
            name: "P-P",
            horizontal: !vertical_input,
            component: input,
            wave: Label::P,
        },
        // S–S runs across the input; the s wave's motion is the input component, across it.
        SectionSpec {
            name: "S-S",
            horizontal: vertical_input,
            component: input,
            wave: Label::S,
        },
    ]
}

/// Least-squares slope and the number of points used.
fn slope(pts: &[(f64, f64)]) -> Option<f64> {
    if pts.len() < 3 {
        return None;
    }
    let n = pts.len() as f64;
    let (mt, ms) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = pts.iter().map(|p| (p.0 - mt).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - ms)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The fronts measured on both sides of one section from its profiles at the sample times
/// (`(t, profile)`, the last at the snapshot time t).
pub fn measure(
    d: &ScenePacking,
    spec: &SectionSpec,
    samples: &[(f64, Profile)],
    min_distance: f64,
) -> Vec<Front> {
    let Some((t, last)) = samples.last() else {
        return Vec::new();
    };
    let t = *t;
    let mut out = Vec::new();
    for side in [1.0, -1.0] {
        let angle = match (spec.horizontal, side > 0.0) {
            (true, true) => 0.0f64,
            (false, true) => 90.0,
            (true, false) => 180.0,
            (false, false) => 270.0,
        };
        let (cp, cs) = long_wave(d, angle.to_radians());
        let c = if spec.wave == Label::P { cp } else { cs };
        let edges: Vec<(f64, f64)> = samples
            .iter()
            .filter_map(|(ts, p)| leading_edge(p, side, min_distance).map(|e| (*ts, e)))
            .collect();
        let v = slope(&edges);
        let measured = v.map(|v| v * t);
        out.push(Front {
            time: t,
            section: spec.name.to_string(),
            angle_deg: angle,
            wave: if spec.wave == Label::P { "p" } else { "s" }.to_string(),
            component: if spec.component == 0 { "u1" } else { "u2" }.to_string(),
            predicted: c * t,
            measured,
            leading_edge: leading_edge(last, side, min_distance),
            samples: edges.len(),
            velocity_predicted: c,
            velocity_measured: v,
            relative_error: measured.map(|m| (m - c * t) / (c * t)),
        });
    }
    out
}

/// A section's profile at a snapshot.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionProfile {
    /// Time, s.
    pub time: f64,
    /// The section, with its component and wave.
    pub spec: SectionSpec,
    /// Distances from the source and values.
    pub profile: Profile,
}

/// Follows the P–P and S–S sections of the first translational source: samples their profiles
/// at the steps the snapshots' front measurements need, and measures at each snapshot.
pub struct FrontTracker {
    centre: [f64; 2],
    specs: [SectionSpec; 2],
    lines: [Vec<usize>; 2],
    /// Per snapshot, the steps its leading edges are followed at.
    sample_steps: Vec<Vec<usize>>,
    sampled: Vec<(usize, [Profile; 2])>,
    /// The fronts measured so far.
    pub fronts: Vec<Front>,
    /// The profiles at the snapshots so far.
    pub profiles: Vec<SectionProfile>,
}

impl FrontTracker {
    /// A tracker for the plan's first translational source (`None` without one).
    pub fn new(plan: &Plan) -> Option<Self> {
        let (comp, _) = plan.translational_input()?;
        let lat = &plan.lattice;
        let srcs: Vec<_> = plan
            .sources
            .iter()
            .filter(|s| s.component == comp)
            .collect();
        let o = Origin::of(lat, &srcs[0].blocks);
        let pulse = srcs.iter().map(|s| s.pulse.duration()).fold(0.0, f64::max);
        let specs = sections_for(comp.index());
        let b = lat.nearest(o.centre)?;
        let centre = [lat.x[b], lat.y[b]];
        let lines = [
            lat.line(centre, specs[0].horizontal),
            lat.line(centre, specs[1].horizontal),
        ];
        let sample_steps = plan
            .snapshots
            .iter()
            .map(|s| {
                if s.fronts {
                    sample_steps(s.step, plan.dt, pulse)
                } else {
                    Vec::new()
                }
            })
            .collect();
        Some(FrontTracker {
            centre,
            specs,
            lines,
            sample_steps,
            sampled: Vec::new(),
            fronts: Vec::new(),
            profiles: Vec::new(),
        })
    }

    fn profiles_of(&self, lat: &Lattice, u: &Dofs) -> [Profile; 2] {
        [0, 1].map(|k| {
            profile(
                lat,
                u,
                &self.lines[k],
                self.centre,
                self.specs[k].horizontal,
                self.specs[k].component,
            )
        })
    }

    /// Samples the section profiles of u^n if a measurement needs step `step`.
    pub fn observe(&mut self, lat: &Lattice, step: usize, u: &Dofs) {
        if self.sample_steps.iter().any(|v| v.contains(&step)) {
            let p = self.profiles_of(lat, u);
            self.sampled.push((step, p));
        }
    }

    /// At snapshot `index` (time `t`, field `u`): measures the fronts and keeps the section
    /// profiles at `t` (nothing when this snapshot measures none).
    pub fn at_snapshot(&mut self, plan: &Plan, index: usize, t: f64, u: &Dofs) {
        if t <= 0.0 || self.sample_steps[index].is_empty() {
            return;
        }
        let lat = &plan.lattice;
        let late = self.profiles_of(lat, u);
        let min_distance = 3.0 * lat.max_step();
        for (k, spec) in self.specs.iter().enumerate() {
            let series: Vec<(f64, Profile)> = self
                .sampled
                .iter()
                .filter(|(st, _)| self.sample_steps[index].contains(st))
                .map(|(st, p)| (*st as f64 * plan.dt, p[k].clone()))
                .collect();
            self.fronts
                .extend(measure(&plan.packing, spec, &series, min_distance));
            self.profiles.push(SectionProfile {
                time: t,
                spec: *spec,
                profile: late[k].clone(),
            });
        }
    }
}

/// The predicted front positions on a section's two sides at time `t` (s): ahead (+) and
/// behind (−) the source, from the long-wave velocity of the section's wave, m.
pub fn predicted_positions(d: &ScenePacking, spec: &SectionSpec, t: f64) -> [f64; 2] {
    let (ahead, behind) = if spec.horizontal {
        (0.0, PI)
    } else {
        (0.5 * PI, 1.5 * PI)
    };
    let speed = |th: f64| {
        let (p, s) = long_wave(d, th);
        if spec.wave == Label::P { p } else { s }
    };
    [speed(ahead) * t, -speed(behind) * t]
}
