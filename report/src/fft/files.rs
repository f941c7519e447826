//! What an analysis writes into its output directory (every file atomically):
//!
//! | file | content |
//! |---|---|
//! | `spectrum-NAME.json` + `spectrum-NAME.f64` | the amplitude spectrum: JSON header (bins, resolution, layers) and little-endian f64 `[layer][ω row][ξ column]`, layers `combined` then each component |
//! | `ridges-NAME.csv` | every peak: ξ, ξa, ω, amplitude, floor, polarisation |
//! | `points.csv` | every peak's assignment for every model: branch, model ω, deviation, allowance, counted deviation |
//! | `deviations.csv`, `deviations.md` | per strip, model and branch: largest deviations over ξa ≤ 0.5 and the whole range, agreement range |
//! | `fft-NAME-MODEL.png` | the spectrum with the model's branches (Figs. 8–10) |
//! | `spectrum-NAME.png` | the spectrum with the ridge peaks |
//! | `fft.json` | all of the above as one JSON summary |
//!
//! CSV columns and JSON keys are a stable interface ([`DEVIATION_COLUMNS`], [`POINT_COLUMNS`],
//! [`RIDGE_COLUMNS`]).

use crate::ReportError;
use continuumnize_analysis::StripAnalysis;
use continuumnize_formats::output::{Csv, CsvValue, write_atomic, write_atomic_with};
use std::path::{Path, PathBuf};

/// Columns of `deviations.csv`.
pub const DEVIATION_COLUMNS: [&str; 26] = [
    "strip",
    "direction",
    "a_name",
    "model",
    "branch",
    "image",
    "columns",
    "points",
    "resolved_from_xia",
    "max_dev_low",
    "max_dev_all",
    "max_counted_low",
    "max_counted_all",
    "first_xia",
    "last_xia",
    "agree_to_xia",
    "first_disagree_xia",
    "disagreeing_points",
    "isolated_points",
    "agrees_whole_range",
    "label_mismatches",
    "d_omega",
    "d_xia",
    "xia_max",
    "low_range",
    "tolerance",
];

/// Columns of `points.csv`.
pub const POINT_COLUMNS: [&str; 14] = [
    "strip",
    "model",
    "branch",
    "image",
    "xi",
    "xia",
    "omega",
    "omega_model",
    "deviation",
    "allowance",
    "counted",
    "ridge_point",
    "peak_label",
    "model_label",
];

/// Columns of `ridges-NAME.csv`.
pub const RIDGE_COLUMNS: [&str; 12] = [
    "strip",
    "direction",
    "xi",
    "xia",
    "omega",
    "amplitude",
    "floor",
    "label",
    "share_p",
    "share_s",
    "share_r",
    "share_other",
];

/// A model name usable in a file name (`order:4` → `order4`, others kept to `[a-z0-9_-]`).
pub fn file_token(name: &str) -> String {
    let mut s: String = name
        .chars()
        .filter_map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                Some(c.to_ascii_lowercase())
            } else if c == '.' {
                Some('p')
            } else if c.is_whitespace() || c == '×' || c == '*' {
                Some('-')
            } else {
                None
            }
        })
        .collect();
    while s.contains("--") {
        s = s.replace("--", "-");
    }
    s.trim_matches('-').to_string()
}

fn opt(v: Option<f64>) -> CsvValue {
    v.map_or(CsvValue::Empty, CsvValue::finite_or_empty)
}

/// Writes the spectrum of `a` as `spectrum-NAME.json` and `spectrum-NAME.f64` into `dir`.
pub fn write_spectrum(dir: &Path, a: &StripAnalysis) -> Result<Vec<PathBuf>, ReportError> {
    let s = &a.spectrum;
    let data = dir.join(format!("spectrum-{}.f64", s.name));
    write_atomic_with(&data, |w| {
        let mut layers: Vec<&Vec<f64>> = vec![&s.combined];
        layers.extend(s.amplitude.iter());
        let mut buf = Vec::with_capacity(8 * 4096);
        for layer in layers {
            for chunk in layer.chunks(4096) {
                buf.clear();
                for v in chunk {
                    buf.extend_from_slice(&v.to_le_bytes());
                }
                w.write_all(&buf)?;
            }
        }
        Ok(())
    })?;
    let mut layers = vec!["combined".to_string()];
    layers.extend(s.components.iter().cloned());
    let mut units = vec!["sqrt(kg)*m".to_string()];
    units.extend(a.header.units.iter().cloned());
    let header = serde_json::json!({
        "format": "continuumnize-spectrum",
        "version": 1,
        "strip": s.name,
        "direction": s.direction,
        "a_name": s.a_name,
        "a": s.a,
        "n_omega": s.n_omega(),
        "n_xi": s.n_xi(),
        "omega_step": s.omega.get(1).copied().unwrap_or(0.0),
        "xi_step": s.xi.get(1).copied().unwrap_or(0.0),
        "xia_step": s.xi.get(1).copied().unwrap_or(0.0) * s.a,
        "layers": layers,
        "units": units,
        "weights": s.weights,
        "resolution": s.resolution,
        "padded": [s.padded.0, s.padded.1],
        "record": [s.record.0, s.record.1],
        "window": "hann (time) × hann (along the strip)",
        "byte_order": "little-endian",
        "layout": "layer, omega, xi",
        "data": format!("spectrum-{}.f64", s.name),
        "notes": "row m is ω = m·omega_step (rad/s), column k is ξ = k·xi_step (rad/m), ξ folded over ±ξ; \
                  numpy: np.fromfile(data, '<f8').reshape(len(layers), n_omega, n_xi)",
    });
    let json = dir.join(format!("spectrum-{}.json", s.name));
    write_atomic(
        &json,
        serde_json::to_string_pretty(&header)
            .expect("serialisable")
            .as_bytes(),
    )?;
    Ok(vec![json, data])
}

/// Writes `ridges-NAME.csv` into `dir`.
pub fn write_ridges(dir: &Path, a: &StripAnalysis) -> Result<PathBuf, ReportError> {
    let mut t = Csv::new(&RIDGE_COLUMNS);
    for p in &a.peaks {
        t.push_row(&[
            CsvValue::Text(a.spectrum.name.clone()),
            CsvValue::Text(a.spectrum.direction.name().into()),
            p.xi.into(),
            p.xia.into(),
            p.omega.into(),
            p.amplitude.into(),
            p.floor.into(),
            CsvValue::Text(p.label.name().into()),
            p.shares[0].into(),
            p.shares[1].into(),
            p.shares[3].into(),
            (p.shares[2] + p.shares[4]).into(),
        ])?;
    }
    let path = dir.join(format!("ridges-{}.csv", a.spectrum.name));
    t.write(&path)?;
    Ok(path)
}

/// The table of deviations of every strip, model and branch.
pub fn deviations_csv(all: &[StripAnalysis]) -> Result<Csv, ReportError> {
    let mut t = Csv::new(&DEVIATION_COLUMNS);
    for a in all {
        let res = a.spectrum.resolution;
        for m in &a.models {
            let c = &m.comparison;
            for b in &c.branches {
                t.push_row(&[
                    CsvValue::Text(a.spectrum.name.clone()),
                    CsvValue::Text(a.spectrum.direction.name().into()),
                    CsvValue::Text(a.spectrum.a_name.clone()),
                    CsvValue::Text(c.model.clone()),
                    CsvValue::Text(b.branch.clone()),
                    (b.image as usize).into(),
                    b.columns.into(),
                    b.points.into(),
                    opt(b.resolved_from),
                    opt(b.max_dev_low),
                    opt(b.max_dev_all),
                    opt(b.max_counted_low),
                    opt(b.max_counted_all),
                    opt(b.first_xia),
                    opt(b.last_xia),
                    opt(b.agree_to),
                    opt(b.first_disagree),
                    b.disagreeing.into(),
                    b.isolated.into(),
                    CsvValue::Text(
                        if b.points > 0 && b.first_disagree.is_none() {
                            "yes"
                        } else {
                            "no"
                        }
                        .into(),
                    ),
                    b.label_mismatches.into(),
                    res.d_omega.into(),
                    res.d_xia.into(),
                    a.xia_max.into(),
                    c.low_range.into(),
                    c.tolerance.into(),
                ])?;
            }
        }
    }
    Ok(t)
}

/// The table of every assigned peak of every strip and model.
pub fn points_csv(all: &[StripAnalysis]) -> Result<Csv, ReportError> {
    let mut t = Csv::new(&POINT_COLUMNS);
    for a in all {
        for m in &a.models {
            for s in &m.comparison.assignments {
                let p = &a.peaks[s.peak];
                let b = &m.curves.branches[s.branch];
                t.push_row(&[
                    CsvValue::Text(a.spectrum.name.clone()),
                    CsvValue::Text(m.comparison.model.clone()),
                    CsvValue::Text(b.name.clone()),
                    (b.image as usize).into(),
                    p.xi.into(),
                    p.xia.into(),
                    p.omega.into(),
                    s.model_omega.into(),
                    s.deviation.into(),
                    s.allowance.into(),
                    s.counted.into(),
                    (s.ridge_point as usize).into(),
                    CsvValue::Text(p.label.name().into()),
                    CsvValue::Text(b.labels[p.column].name().into()),
                ])?;
            }
        }
    }
    Ok(t)
}

fn pct(v: Option<f64>) -> String {
    v.map_or("—".into(), |x| format!("{:.2} %", 100.0 * x))
}

fn xia(v: Option<f64>) -> String {
    v.map_or("—".into(), |x| format!("{x:.3}"))
}

/// The Markdown report of deviations.
pub fn deviations_markdown(all: &[StripAnalysis]) -> String {
    let mut md = String::from("# Double-FFT ridges against the continuum models\n\n");
    for a in all {
        let s = &a.spectrum;
        let r = s.resolution;
        md += &format!(
            "## Strip `{}` ({}, ξa = ξ·{}, {} = {} m)\n\n",
            s.name, s.direction, s.a_name, s.a_name, s.a
        );
        md += &format!(
            "{} blocks at d = {:.6} m (L = {:.4} m), {} samples at Δt = {:.4e} s (T = {:.4e} s). \
             Resolution Δω = 2π/T = {:.1} rad/s, Δξ·{} = 2π{}/L = {:.4}; Nyquist ω = π/Δt = {:.4e} rad/s, \
             ξ·{} = π{}/d = {:.4}. {} peaks for ξa ≤ {}{}.\n\n",
            s.record.1,
            r.spacing,
            r.length,
            s.record.0,
            r.dt,
            r.duration,
            r.d_omega,
            s.a_name,
            s.a_name,
            r.d_xia,
            r.nyquist_omega,
            s.a_name,
            s.a_name,
            r.nyquist_xia,
            a.peaks.len(),
            a.xia_max,
            if a.fold > 1 || a.across > 1 {
                format!(
                    "; the lattice repeats every {}·2π/d along the strip and the strip's blocks every {} across it, \
                     so other wave numbers fold onto each column (images: dashed, ′ rows)",
                    a.fold, a.across
                )
            } else {
                String::new()
            }
        );
        let low = a.models.first().map_or(0.5, |m| m.comparison.low_range);
        md += &format!(
            "| model | branch | ridge points | resolved from ξa | max \\|dev\\| ξa ≤ {low} | max \\|dev\\| all | beyond resolution ξa ≤ {low} | beyond resolution all | agrees up to ξa | first disagrees at ξa | disagreeing (isolated) points | label mismatches |\n"
        );
        md += "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
        for m in &a.models {
            let c = &m.comparison;
            for b in &c.branches {
                if b.image > 0 && b.points == 0 {
                    continue;
                }
                md += &format!(
                    "| {} | {} | {}/{} | {} | {} | {} | {} | {} | {} | {} | {} ({}) | {} |\n",
                    c.model,
                    b.branch,
                    b.points,
                    b.columns,
                    xia(b.resolved_from),
                    pct(b.max_dev_low),
                    pct(b.max_dev_all),
                    pct(b.max_counted_low),
                    pct(b.max_counted_all),
                    xia(b.agree_to),
                    xia(b.first_disagree),
                    b.disagreeing,
                    b.isolated,
                    b.label_mismatches
                );
            }
        }
        md += "\n";
        for m in &a.models {
            let c = &m.comparison;
            md += &format!(
                "- {}: {} of {} peaks unexplained (outside every branch's footprint Δω/2 + |dω/dξ|·4Δξ + 2 %).\n",
                c.model, c.unexplained, c.peaks
            );
        }
        md += "\n";
    }
    md += "Rules: Hann window in time, Blackman–Harris along the strip; peaks are local maxima within ±Δω above \
           max(10 × column median, 1e-4 × spectrum maximum); each is assigned to the nearest branch in ω; \
           a branch's ridge point in a column is its nearest assigned peak within 50 % of its ω. dev = (ω_ridge − ω_model)/ω_model, \
           its maxima over resolved points (resolution allowance ≤ 2 % of ω_model). \
           A deviation counts only beyond the resolution cell: max(0, |Δω| − Δω_res/2 − |dω/dξ|·Δξ/2)/ω_model, \
           and disagrees above 2 %. The agreement range ends before the first run of disagreeing ridge points \
           spanning at least 2Δξ (shorter, isolated runs are counted but neither end it nor enter the maxima).\n";
    md
}

/// The JSON summary of every strip.
pub fn summary_json(all: &[StripAnalysis], files: &[PathBuf]) -> serde_json::Value {
    serde_json::json!({
        "format": "continuumnize-fft",
        "version": 1,
        "strips": all.iter().map(|a| serde_json::json!({
            "strip": a.spectrum.name,
            "direction": a.spectrum.direction,
            "a_name": a.spectrum.a_name,
            "a": a.spectrum.a,
            "resolution": a.spectrum.resolution,
            "xia_max": a.xia_max,
            "fold": a.fold,
            "across_period": a.across,
            "peaks": a.peaks.len(),
            "models": a.models.iter().map(|m| serde_json::json!({
                "model": m.comparison.model,
                "peaks": m.comparison.peaks,
                "unexplained": m.comparison.unexplained,
                "branches": m.comparison.branches,
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "files": files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
    })
}

/// Writes every output file of `all` into `dir` (see the module table); returns their paths.
pub fn write_all(dir: &Path, all: &[StripAnalysis]) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = Vec::new();
    for a in all {
        files.extend(write_spectrum(dir, a)?);
        files.push(write_ridges(dir, a)?);
        for (i, m) in a.models.iter().enumerate() {
            let png = dir.join(format!(
                "fft-{}-{}.png",
                a.spectrum.name,
                file_token(&m.spec.name)
            ));
            super::figure::model_figure(&png, a, i)?;
            files.push(png);
        }
        let png = dir.join(format!("spectrum-{}.png", a.spectrum.name));
        super::figure::ridge_figure(&png, a)?;
        files.push(png);
    }
    let dev = dir.join("deviations.csv");
    deviations_csv(all)?.write(&dev)?;
    files.push(dev);
    let md = dir.join("deviations.md");
    write_atomic(&md, deviations_markdown(all).as_bytes())?;
    files.push(md);
    let pts = dir.join("points.csv");
    points_csv(all)?.write(&pts)?;
    files.push(pts);
    let json = dir.join("fft.json");
    files.push(json.clone());
    write_atomic(
        &json,
        serde_json::to_string_pretty(&summary_json(all, &files))
            .expect("serialisable")
            .as_bytes(),
    )?;
    Ok(files)
}
