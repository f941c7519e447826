//! Figures of dispersion results, built as [`LinePlot`]s so that the command line, the gallery
//! and the tests draw the same thing.
//!
//! Dispersion ω(ξa), one style per (model, θ):
//! * colour: the tracked branch, by the label it starts with (p red, s green, r gold, f blue,
//!   t purple); a branch keeps its colour when its label changes, and a black diamond marks
//!   where it does (the legend names the change, e.g. "r branch (→ s at ◆)");
//! * line style: the model — ISC a thin solid reference line (normal width when alone), OC
//!   solid, SOC dashed, order 4 dash-dot, order 8 long dashes, further orders alternating
//!   dash-dot and long dashes; unstable parts dotted at √|ω²|;
//! * θ (when there are several): a marker every tenth of the axis (none, ■, ▲, ◆ …) and a
//!   shade (darker, lighter) of the branch colour.
//!
//! The legend is factorised: one entry per branch colour, per model and per θ.

use crate::plot::{
    self, Annotation, LinePlot, LineStyle, Marker, PlotError, Series, format_significant,
};
use continuumnize_runtime::{Label, Model, Point, Status};
use std::path::Path;

/// One swept ray of one model, as drawn.
pub struct DispersionRay<'a> {
    /// The model.
    pub model: Model,
    /// θ, degrees.
    pub theta_deg: f64,
    /// The name of the length that normalises ξ (`a1`, `a2`, …).
    pub length_name: &'a str,
    /// Its value, m.
    pub length: f64,
    /// The tracked points.
    pub points: &'a [Point],
}

/// The colour of a label: p red, s green, r gold, f blue, t purple, o brown.
pub fn label_color(l: Label) -> (u8, u8, u8) {
    match l {
        Label::P => plot::P_COLOR,
        Label::S => plot::S_COLOR,
        Label::R => plot::R_COLOR,
        Label::F => plot::BLUE,
        Label::T => plot::PURPLE,
        Label::O => plot::BROWN,
    }
}

/// `c` darkened (`f` < 1) or lightened towards white (`f` > 1).
fn shade(c: (u8, u8, u8), f: f64) -> (u8, u8, u8) {
    let g = |v: u8| {
        let v = f64::from(v);
        let out = if f <= 1.0 {
            v * f
        } else {
            v + (255.0 - v) * (f - 1.0)
        };
        out.round().clamp(0.0, 255.0) as u8
    };
    (g(c.0), g(c.1), g(c.2))
}

/// The shade factor and marker of the `k`-th direction.
fn theta_cue(k: usize) -> (f64, Option<Marker>) {
    const SHADES: [f64; 4] = [1.0, 0.62, 1.4, 0.8];
    const MARKERS: [Option<Marker>; 5] = [
        None,
        Some(Marker::Square),
        Some(Marker::Triangle),
        Some(Marker::Diamond),
        Some(Marker::Circle),
    ];
    (SHADES[k % SHADES.len()], MARKERS[k % MARKERS.len()])
}

/// Line style and relative width of a model; `orders_before` counts the Taylor orders listed
/// before it (other than SOC), `alone` whether it is the only model.
fn model_style(model: Model, orders_before: usize, alone: bool) -> (LineStyle, f64) {
    match model {
        Model::Isc => (LineStyle::Solid, if alone { 1.0 } else { 0.6 }),
        Model::Oc => (LineStyle::Solid, 1.0),
        m if m == Model::SOC => (LineStyle::Dashed, 1.0),
        _ => (
            if orders_before.is_multiple_of(2) {
                LineStyle::DashDot
            } else {
                LineStyle::LongDash
            },
            1.0,
        ),
    }
}

/// How a model is named in legends.
fn model_name(m: Model) -> String {
    match m {
        Model::Isc => "ISC".into(),
        Model::Oc => "OC".into(),
        m if m == Model::SOC => "SOC".into(),
        Model::Order(n) => format!("order {n}"),
    }
}

/// Colours of a second, third, … branch that starts with the same label (several blocks per
/// cell), distinct from every label colour (a 3D cell has f and t branches too), the grey of
/// the model samples and the black markers: enough for the 18 bands of a 3-block 3D cell.
const EXTRA: [(u8, u8, u8); 12] = [
    (23, 190, 207),
    (227, 119, 194),
    (255, 127, 14),
    (128, 128, 0),
    (0, 128, 128),
    (128, 0, 0),
    (0, 0, 128),
    (188, 189, 34),
    (199, 21, 133),
    (72, 61, 139),
    (255, 152, 150),
    (0, 51, 204),
];

/// A legend family: (starting label, ordinal among the branches starting with it), its colour,
/// and the labels it turns into.
type Family = ((Label, usize), (u8, u8, u8), Vec<Label>);

/// A label's place in the legend.
fn label_rank(l: Label) -> usize {
    Label::ALL.iter().position(|x| *x == l).unwrap_or(0)
}

/// `n` in subscript digits (o₂).
pub fn subscript(n: usize) -> String {
    n.to_string()
        .chars()
        .map(|c| char::from_u32(0x2080 + c.to_digit(10).unwrap_or(0)).unwrap_or(c))
        .collect()
}

/// ω against ξa for every ray (see the module for the styles).
pub fn dispersion_plot(rays: &[DispersionRay<'_>], title: &str) -> LinePlot {
    let mut models: Vec<Model> = Vec::new();
    let mut thetas: Vec<f64> = Vec::new();
    for r in rays {
        if !models.contains(&r.model) {
            models.push(r.model);
        }
        if !thetas.contains(&r.theta_deg) {
            thetas.push(r.theta_deg);
        }
    }
    let alone = models.len() == 1;
    let orders_before = |m: Model| {
        models
            .iter()
            .take_while(|x| **x != m)
            .filter(|x| matches!(x, Model::Order(n) if n.get() != 2))
            .count()
    };
    let x_max = rays
        .iter()
        .flat_map(|r| r.points.iter().map(move |p| p.xi * r.length))
        .fold(0.0f64, f64::max)
        .max(1e-12);
    let mut series = Vec::new();
    let mut changes: Vec<(f64, f64)> = Vec::new();
    // Per starting label: the labels its branches turn into.
    // Per starting label and ordinal among the branches that start with it (a cell with several
    // blocks has several o and r branches): its colour and the labels it turns into.
    let mut families: Vec<Family> = Vec::new();
    let mut any_unstable = false;
    // ISC last, thin, on top: a reference that hides nothing.
    let mut order: Vec<&DispersionRay<'_>> = rays.iter().collect();
    order.sort_by_key(|r| r.model == Model::Isc);
    for ray in order {
        let (style, width) = model_style(ray.model, orders_before(ray.model), alone);
        let k = thetas.iter().position(|t| *t == ray.theta_deg).unwrap_or(0);
        let (f, marker) = if thetas.len() > 1 {
            theta_cue(k)
        } else {
            (1.0, None)
        };
        let nb = ray.points.first().map_or(0, |p| p.branches.len());
        let mi = models.iter().position(|m| *m == ray.model).unwrap_or(0);
        for bi in 0..nb {
            let start = ray
                .points
                .iter()
                .find(|p| p.xi > 0.0)
                .or(ray.points.first())
                .map_or(Label::P, |p| p.branches[bi].label);
            let same_before = (0..bi)
                .filter(|&j| {
                    ray.points
                        .iter()
                        .find(|p| p.xi > 0.0)
                        .is_some_and(|p| p.branches[j].label == start)
                })
                .count();
            let key = (start, same_before);
            let fam = match families.iter_mut().position(|(k, _, _)| *k == key) {
                Some(i) => &mut families[i],
                None => {
                    // The first branch of a label takes the label's colour; further ones the
                    // next unused extra colour.
                    let base = if same_before == 0 {
                        label_color(start)
                    } else {
                        let used = families.iter().filter(|((_, j), _, _)| *j > 0).count();
                        EXTRA[used % EXTRA.len()]
                    };
                    families.push((key, base, Vec::new()));
                    families.last_mut().expect("just pushed")
                }
            };
            let color = shade(fam.1, f);
            // Runs of equal status; a label change only adds a marker.
            let mut run: Vec<(f64, f64)> = Vec::new();
            let mut run_status: Option<Status> = None;
            let mut last_label: Option<Label> = None;
            let flush = |run: &mut Vec<(f64, f64)>, st: Option<Status>, out: &mut Vec<Series>| {
                if let Some(st) = st
                    && run.len() > 1
                {
                    let style = if st == Status::Unstable {
                        LineStyle::Dotted
                    } else {
                        style
                    };
                    let mut s =
                        Series::new("", color, style, std::mem::take(run)).with_width(width);
                    if let Some(mk) = marker {
                        // A marker every tenth of the axis, shifted per model so they do not stack.
                        let step = x_max / 10.0;
                        let off = step * (0.15 + 0.17 * mi as f64 % 0.85);
                        let pts: Vec<(f64, f64)> = (0..10)
                            .filter_map(|j| {
                                let x = off + step * j as f64;
                                let w = s.points.windows(2).find(|w| w[0].0 <= x && x <= w[1].0)?;
                                let t = (x - w[0].0) / (w[1].0 - w[0].0).max(1e-300);
                                Some((x, w[0].1 + t * (w[1].1 - w[0].1)))
                            })
                            .collect();
                        s = s.with_markers(mk, pts);
                    }
                    out.push(s);
                }
                run.clear();
            };
            for p in ray.points {
                let b = &p.branches[bi];
                let pt = (p.xi * ray.length, b.omega2.abs().sqrt());
                if Some(b.status) != run_status {
                    // Keep the curve joined across a status change.
                    let last = run.last().copied();
                    flush(&mut run, run_status, &mut series);
                    if let Some(l) = last {
                        run.push(l);
                    }
                    run_status = Some(b.status);
                }
                any_unstable |= b.status == Status::Unstable;
                if let Some(l) = last_label
                    && l != b.label
                    && p.xi > 0.0
                {
                    changes.push(pt);
                    if !fam.2.contains(&b.label) && b.label != start {
                        fam.2.push(b.label);
                    }
                }
                if p.xi > 0.0 {
                    last_label = Some(b.label);
                }
                run.push(pt);
            }
            flush(&mut run, run_status, &mut series);
        }
    }
    if !changes.is_empty() {
        series.push(
            Series::new("", plot::BLACK_COLOR, LineStyle::Points, changes)
                .with_markers(Marker::Diamond, Vec::new())
                .with_width(1.1),
        );
    }
    // The factorised legend.
    families.sort_by_key(|((l, k), _, _)| (label_rank(*l), *k));
    for ((l, k), colour, into) in &families {
        let note = if into.is_empty() {
            String::new()
        } else {
            let names: Vec<String> = into.iter().map(|x| x.to_string()).collect();
            format!(" (→ {} at ◆)", names.join(", "))
        };
        let several = families.iter().any(|((m, j), _, _)| m == l && *j > 0);
        let name = if several {
            format!("{l}{} branch{note}", subscript(k + 1))
        } else {
            format!("{l} branch{note}")
        };
        series.push(Series::legend_only(name, *colour, LineStyle::Solid));
    }
    if models.len() > 1 || any_unstable {
        for m in &models {
            let (style, width) = model_style(*m, orders_before(*m), alone);
            let name = if *m == Model::Isc && !alone {
                "ISC (exact, thin)".to_string()
            } else {
                model_name(*m)
            };
            series.push(Series::legend_only(name, plot::GREY, style).with_width(width.max(0.8)));
        }
    }
    if any_unstable {
        series.push(Series::legend_only(
            "unstable: √|ω²|",
            plot::GREY,
            LineStyle::Dotted,
        ));
    }
    if thetas.len() > 1 {
        for (k, t) in thetas.iter().enumerate() {
            let (f, marker) = theta_cue(k);
            let shade_name = match k % 4 {
                0 => "",
                1 => ", darker",
                2 => ", lighter",
                _ => ", dark",
            };
            let mut s = Series::legend_only(
                format!("θ = {}°{shade_name}", format_significant(*t, 4)),
                shade(plot::GREY, f),
                LineStyle::Solid,
            );
            if let Some(mk) = marker {
                s = s.with_markers(mk, Vec::new());
            }
            series.push(s);
        }
    }
    let mut lengths: Vec<String> = Vec::new();
    for r in rays {
        let l = format!(
            "{}° → ξ·{}",
            format_significant(r.theta_deg, 4),
            r.length_name
        );
        if !lengths.contains(&l) {
            lengths.push(l);
        }
    }
    LinePlot {
        title: title.to_string(),
        x_label: format!("ξa ({})", lengths.join(", ")),
        y_label: "ω (rad/s)".into(),
        series,
        x_range: Some((0.0, x_max)),
        ..LinePlot::default()
    }
}

/// The long-wave velocities against direction: `waves[i]` = (label, velocity m/s) at θ = i°
/// for i = 0…360, drawn as closed curves v·(cos θ, sin θ) on equal axes.
pub fn polar_plot(waves: &[Vec<(Label, f64)>], name: &str) -> LinePlot {
    let mut by_label: Vec<(Label, Vec<(f64, f64)>)> = Vec::new();
    let mut vmax: f64 = 0.0;
    for (i, ws) in waves.iter().enumerate() {
        let t = (i as f64).to_radians();
        let (s, c) = t.sin_cos();
        for &(l, v) in ws {
            vmax = vmax.max(v.abs());
            match by_label.iter_mut().find(|(x, _)| *x == l) {
                Some((_, pts)) => pts.push((v * c, v * s)),
                None => by_label.push((l, vec![(v * c, v * s)])),
            }
        }
    }
    by_label.sort_by_key(|(l, _)| *l);
    let r = 1.12 * vmax.max(1e-300);
    LinePlot {
        title: format!("Long-wave velocities of {name} against direction"),
        x_label: "v cos θ (m/s)".into(),
        y_label: "v sin θ (m/s)".into(),
        series: by_label
            .into_iter()
            .map(|(l, pts)| Series::new(format!("{l} wave"), label_color(l), LineStyle::Solid, pts))
            .collect(),
        x_range: Some((-r, r)),
        y_range: Some((-r, r)),
        equal_aspect: true,
        size: (800, 800),
        ..LinePlot::default()
    }
}

/// One measured row of the cost study.
pub struct CostPoint<'a> {
    /// Model name (`oc`, `soc`, `order:N`, `isc`, `long-wave`).
    pub model: &'a str,
    /// `specialised`, `generic` or `closed form`.
    pub path: &'a str,
    /// Median time per point, ns.
    pub ns: f64,
    /// Max relative error for ξa ≤ 0.5 and ≤ 1.5 (0 = exact; infinite = unstable).
    pub errors: [f64; 2],
}

/// A model name as a point label: `order:4` → `order 4`.
fn cost_label(model: &str) -> String {
    match model.strip_prefix("order:") {
        Some(n) => format!("order {n}"),
        None => model.to_string(),
    }
}

/// The cost Pareto figure: error against time per point for ξa ≤ 0.5 and ≤ 1.5 (one panel each,
/// every point labelled with its model, exact results on a marked "exact (0)" floor), and the
/// simulator's scene `(name, seconds per scene, error)` in a panel of its own.
pub fn cost_pareto(
    path: &Path,
    points: &[CostPoint<'_>],
    scene: Option<(&str, f64, f64)>,
    packing: &str,
) -> Result<(), PlotError> {
    let nonzero = points
        .iter()
        .flat_map(|p| p.errors)
        .chain(scene.map(|s| s.2))
        .filter(|e| e.is_finite() && *e > 0.0)
        .fold(f64::INFINITY, f64::min);
    let k = if nonzero.is_finite() {
        nonzero.log10().floor()
    } else {
        -15.0
    };
    // The floor sits half a decade below the smallest error, between tick decades.
    let floor = 10f64.powf(k - 0.5);
    let y_lo = 10f64.powf(k - 0.85);
    let y_hi = points
        .iter()
        .flat_map(|p| p.errors)
        .chain(scene.map(|s| s.2))
        .filter(|e| e.is_finite())
        .fold(floor, f64::max)
        .max(floor * 10.0);
    let y_hi = 10f64.powf(y_hi.log10().ceil() + 0.1);
    // `compiled` / `interpreted`: the Bloch engine of a several-block packing with the code
    // `packing!` compiled for it, or interpreted.
    let paths: [(&str, (u8, u8, u8), Marker); 6] = [
        ("specialised", plot::BLUE, Marker::Circle),
        ("generic", plot::P_COLOR, Marker::Square),
        ("compiled", plot::BLUE, Marker::Circle),
        ("interpreted", plot::PURPLE, Marker::Square),
        ("closed form", plot::S_COLOR, Marker::Diamond),
        ("condensed", plot::S_COLOR, Marker::Triangle),
    ];
    let floor_line = |x: (f64, f64)| {
        Series::new(
            "",
            plot::GREY,
            LineStyle::Dashed,
            vec![(x.0, floor), (x.1, floor)],
        )
        .with_width(0.6)
    };
    let (t_lo, t_hi) = points
        .iter()
        .map(|p| p.ns)
        .filter(|t| t.is_finite() && *t > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), t| (a.min(t), b.max(t)));
    let x_range = if t_lo.is_finite() {
        (
            10f64.powf(t_lo.log10().floor()),
            10f64.powf(t_hi.log10().ceil()),
        )
    } else {
        (1.0, 1e4)
    };
    let mut panels = Vec::new();
    for (li, limit) in ["ξa ≤ 0.5", "ξa ≤ 1.5"].iter().enumerate() {
        let mut series = vec![floor_line(x_range)];
        let mut annotations = vec![Annotation {
            at: (x_range.0 * 1.02, floor),
            text: "exact (0)".into(),
        }];
        for (name, color, marker) in paths {
            let pts: Vec<(f64, f64)> = points
                .iter()
                .filter(|p| p.path == name && p.errors[li].is_finite())
                .map(|p| (p.ns, p.errors[li].max(floor)))
                .collect();
            if !pts.is_empty() {
                series.push(
                    Series::new(name, color, LineStyle::Points, pts)
                        .with_markers(marker, Vec::new()),
                );
            }
        }
        // One label per model, at its fastest point.
        let mut models: Vec<&str> = Vec::new();
        for p in points {
            if !models.contains(&p.model) {
                models.push(p.model);
            }
        }
        for m in models {
            let best = points
                .iter()
                .filter(|p| p.model == m && p.errors[li].is_finite())
                .min_by(|a, b| a.ns.total_cmp(&b.ns));
            match best {
                Some(p) => annotations.push(Annotation {
                    at: (p.ns, p.errors[li].max(floor)),
                    text: cost_label(m),
                }),
                None => annotations.push(Annotation {
                    at: (
                        points
                            .iter()
                            .filter(|p| p.model == m)
                            .map(|p| p.ns)
                            .fold(f64::INFINITY, f64::min),
                        y_hi / 2.0,
                    ),
                    text: format!("{} unstable", cost_label(m)),
                }),
            }
        }
        panels.push(LinePlot {
            title: if li == 0 {
                format!("{packing}: error against time, {limit}")
            } else {
                limit.to_string()
            },
            x_label: "time per dispersion point (ns)".into(),
            y_label: if li == 0 {
                "max relative error of ω against ISC".into()
            } else {
                String::new()
            },
            series,
            annotations,
            x_range: Some(x_range),
            y_range: Some((y_lo, y_hi)),
            log_x: true,
            log_y: true,
            ..LinePlot::default()
        });
    }
    let mut widths = vec![1.0, 1.0];
    if let Some((name, seconds, err)) = scene {
        // Whole decades with the point well inside (never on the frame).
        let x_range = (
            10f64.powf((seconds / 3.0).log10().floor()),
            10f64.powf((seconds * 3.0).log10().ceil()),
        );
        panels.push(LinePlot {
            title: "simulator + double FFT".into(),
            x_label: "time per scene (s)".into(),
            y_label: String::new(),
            series: vec![
                floor_line(x_range),
                Series::new(
                    name,
                    plot::BROWN,
                    LineStyle::Points,
                    vec![(seconds, err.max(floor))],
                )
                .with_markers(Marker::Triangle, Vec::new()),
            ],
            // The legend names the scene; the floor says what 0 means here: the ridges'
            // deviation beyond the FFT's resolution.
            annotations: vec![Annotation {
                at: (x_range.0 * 1.05, floor),
                text: "0: within resolution".into(),
            }],
            x_range: Some(x_range),
            y_range: Some((y_lo, y_hi)),
            log_x: true,
            log_y: true,
            ..LinePlot::default()
        });
        widths.push(0.55);
    }
    plot::line_panels(path, (1500, 620), &panels, &widths)
}
