//! Figures like the paper's Figs. 8–10: the combined amplitude spectrum as a colour map (log
//! scale, colour bar), ω (rad/s) against ξa, with a model's branches drawn over it — p red, s
//! green, r yellow (solid), their folded images dashed — one PNG per model and strip; and the
//! spectrum with the extracted ridge points alone.

use crate::plot::{self, ColorMap, LineStyle, PlotError, Series, label_color};
use continuumnize_analysis::StripAnalysis;
use continuumnize_analysis::curves::Curves;
use continuumnize_runtime::label::Label;
use std::path::Path;

/// The highest ω shown, rad/s: 15 % above the highest ridge point or primary model curve in
/// range, at most the Nyquist frequency.
pub fn omega_top(a: &StripAnalysis, curves: &[&Curves]) -> f64 {
    let mut top: f64 = a.peaks.iter().map(|p| p.omega).fold(0.0, f64::max);
    for c in curves {
        for b in c.branches.iter().filter(|b| b.image == 0) {
            for w in b.omega.iter().flatten() {
                top = top.max(*w);
            }
        }
    }
    let nyq = a.spectrum.resolution.nyquist_omega;
    if top <= 0.0 {
        nyq
    } else {
        (1.15 * top).min(nyq)
    }
}

fn base_map(a: &StripAnalysis, top: f64, title: String) -> ColorMap {
    let s = &a.spectrum;
    let ncols = continuumnize_analysis::ridge::columns(s, a.xia_max);
    let dw = s.omega.get(1).copied().unwrap_or(1.0);
    let nrows = ((top / dw).ceil() as usize + 1).min(s.n_omega());
    let dx = s.xia(1.min(s.n_xi() - 1)).max(1e-12);
    let mut values = Vec::with_capacity(ncols * nrows);
    for m in 0..nrows {
        for k in 0..ncols {
            values.push(s.at(m, k));
        }
    }
    ColorMap {
        title,
        x_label: format!(
            "ξ·{} ({} strip; {} = {} m)",
            s.a_name, s.direction, s.a_name, s.a
        ),
        y_label: "ω (rad/s)".into(),
        nx: ncols,
        ny: nrows,
        values,
        x_range: (-0.5 * dx, (ncols as f64 - 0.5) * dx),
        y_range: (-0.5 * dw, (nrows as f64 - 0.5) * dw),
        value_range: None,
        log_scale: true,
        // Displacement records (m, rad) weighted by √m, √I and added in power.
        colorbar_label: "displacement amplitude √(Σ m_c|S_c|²) (m·√kg)".into(),
        overlays: Vec::new(),
        equal_aspect: false,
        size: (1300, 720),
    }
}

/// The branches of `curves` as overlay series: coloured by the label each branch starts with
/// (a branch keeps its colour; a white diamond marks where its label changes), solid for
/// primary branches, dashed for their folded images.
pub fn curve_series(curves: &Curves, a: f64) -> Vec<Series> {
    curve_series_of(curves, a, false)
}

/// Colours of the bands of a cell beyond the first of each label (`r2`, `o2`, …).
const MORE_COLORS: [(u8, u8, u8); 6] = [
    (31, 119, 180),
    (148, 103, 189),
    (227, 119, 194),
    (23, 190, 207),
    (255, 127, 14),
    (255, 0, 255),
];

/// The colour of a cell's band by its name: the label's colour for the first band of a label,
/// one of [`MORE_COLORS`] for a numbered one (`r2`); its folded images (`r2′`) share it.
fn band_color(name: &str, start: Label) -> (u8, u8, u8) {
    let base = name.split('′').next().unwrap_or(name);
    let digits: String = base.chars().filter(|c| c.is_ascii_digit()).collect();
    match digits.parse::<usize>() {
        Ok(k) if k >= 2 => {
            let l = Label::ALL.iter().position(|x| *x == start).unwrap_or(0);
            MORE_COLORS[(l + k - 2) % MORE_COLORS.len()]
        }
        _ => match base.chars().next().map(|c| c.to_string()) {
            Some(c) => Label::ALL
                .iter()
                .find(|x| x.to_string() == c)
                .map_or(label_color(start), |l| label_color(*l)),
            None => label_color(start),
        },
    }
}

/// [`curve_series`]; `bands`: the curves are the bands of a cell, each named and coloured on
/// its own (`isc r2 band`), their folded images dashed in the same colour under one legend
/// entry.
pub fn curve_series_of(curves: &Curves, a: f64, bands: bool) -> Vec<Series> {
    let mut out = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut changes = Vec::new();
    let mut folded = false;
    for b in &curves.branches {
        let style = if b.image == 0 {
            LineStyle::Solid
        } else {
            LineStyle::Dashed
        };
        let Some(start) = b
            .omega
            .iter()
            .zip(&b.labels)
            .find_map(|(w, l)| w.map(|_| *l))
        else {
            continue;
        };
        let legend = match (bands, b.image) {
            (false, 0) => format!("{} {start} branch", curves.name),
            (false, _) => format!("{} {start} (folded image)", curves.name),
            (true, 0) => format!("{} {} band", curves.name, b.name),
            // One legend entry names every band's folded image (below): a cell of many bands
            // would otherwise list each twice.
            (true, _) => String::new(),
        };
        folded |= bands && b.image > 0;
        let color = if bands {
            band_color(&b.name, start)
        } else {
            label_color(start)
        };
        let mut legend = if seen.insert(legend.clone()) {
            legend
        } else {
            String::new()
        };
        let mut run: Vec<(f64, f64)> = Vec::new();
        let mut last: Option<Label> = None;
        for (k, w) in b.omega.iter().enumerate() {
            let Some(w) = w else {
                if run.len() > 1 {
                    out.push(Series::new(
                        std::mem::take(&mut legend),
                        color,
                        style,
                        std::mem::take(&mut run),
                    ));
                }
                run.clear();
                continue;
            };
            let pt = (curves.xi[k] * a, *w);
            let l = b.labels[k];
            if last.is_some_and(|x| x != l) && b.image == 0 {
                changes.push(pt);
            }
            last = Some(l);
            run.push(pt);
        }
        if run.len() > 1 {
            out.push(Series::new(legend, color, style, run));
        }
    }
    if folded {
        out.push(Series::legend_only(
            format!("{} folded images (′, dashed)", curves.name),
            (110, 110, 110),
            LineStyle::Dashed,
        ));
    }
    if !changes.is_empty() {
        out.push(
            Series::new(
                "label changes along a branch",
                plot::WHITE_COLOR,
                LineStyle::Points,
                changes,
            )
            .with_markers(plot::Marker::Diamond, Vec::new())
            .with_width(1.1),
        );
    }
    out
}

/// "Strip NAME (DIRECTION)", without repeating a name that already says the direction.
fn strip_name(a: &StripAnalysis) -> String {
    let s = &a.spectrum;
    if s.name.eq_ignore_ascii_case(&s.direction.to_string()) {
        let mut name = s.name.clone();
        if let Some(c) = name.get(0..1) {
            name.replace_range(0..1, &c.to_uppercase());
        }
        format!("{name} strip")
    } else {
        format!("Strip {} ({})", s.name, s.direction)
    }
}

/// Draws the spectrum of `a` with the branches of its model number `model` to `path` (PNG/SVG).
pub fn model_figure(path: &Path, a: &StripAnalysis, model: usize) -> Result<(), PlotError> {
    let r = &a.models[model];
    let top = omega_top(a, &[&r.curves]);
    let title = match &a.cell {
        None => format!(
            "{}: double-FFT spectrum and {} branches",
            strip_name(a),
            r.spec.name
        ),
        Some(c) => format!(
            "{}: double FFT and the {} {} bands of the {}-block cell ({} fold{}, dashed)",
            strip_name(a),
            c.bands,
            r.spec.name,
            c.blocks.len(),
            c.folds,
            if c.folds == 1 { "" } else { "s" },
        ),
    };
    let mut map = base_map(a, top, title);
    if let Some(c) = &a.cell {
        let s = &a.spectrum;
        let d = s.resolution.spacing;
        let kinds = if c.pattern.len() > 1 {
            format!(": {}", c.pattern.join(", "))
        } else {
            c.pattern
                .first()
                .map_or(String::new(), |k| format!(": only {k}"))
        };
        map.x_label = format!(
            "ξ·{an} ({an} = {a} m; step d = {d} m{kinds}; Nyquist ξ·{an} = {nyq:.3})",
            an = s.a_name,
            a = s.a,
            d = (d * 1e6).round() / 1e6,
            nyq = s.resolution.nyquist_xia,
        );
    }
    map.overlays = curve_series_of(&r.curves, a.spectrum.a, a.cell.is_some());
    plot::color_map(path, &map)
}

/// Draws the spectrum of `a` with its extracted ridge points (white) to `path` (PNG/SVG).
pub fn ridge_figure(path: &Path, a: &StripAnalysis) -> Result<(), PlotError> {
    let curves: Vec<&Curves> = a.models.iter().map(|m| &m.curves).collect();
    let top = omega_top(a, &curves);
    let mut map = base_map(
        a,
        top,
        format!("{}: double-FFT spectrum and its ridge peaks", strip_name(a)),
    );
    map.overlays = vec![Series::new(
        "ridge peaks",
        plot::WHITE_COLOR,
        LineStyle::Points,
        a.peaks.iter().map(|p| (p.xia, p.omega)).collect(),
    )];
    plot::color_map(path, &map)
}
