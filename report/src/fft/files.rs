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
//! CSV columns and JSON keys are a stable interface: the columns are the fields of
//! [`DeviationRow`], [`PointRow`] and [`RidgeRow`], in order.

use crate::ReportError;
use continuumnize_analysis::StripAnalysis;
use continuumnize_formats::output::{CsvRows, write_atomic, write_atomic_with};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One line of `deviations.csv`: one strip, model and branch (ξa normalised by `a_name`).
#[derive(Debug, Default, Serialize)]
pub struct DeviationRow<'a> {
    /// Strip name.
    pub strip: &'a str,
    /// Strip direction (`horizontal` or `vertical`).
    pub direction: &'a str,
    /// The length parameter of ξa.
    pub a_name: &'a str,
    /// Model name.
    pub model: &'a str,
    /// Branch name.
    pub branch: &'a str,
    /// Folded image index (0 = the branch itself).
    pub image: u32,
    /// Spectrum columns the branch crosses.
    pub columns: usize,
    /// Ridge points assigned to the branch.
    pub points: usize,
    /// ξa from which the branch is resolved.
    pub resolved_from_xia: Option<f64>,
    /// Largest relative deviation over ξa ≤ `low_range`.
    pub max_dev_low: Option<f64>,
    /// Largest relative deviation over the whole range.
    pub max_dev_all: Option<f64>,
    /// Largest deviation beyond resolution over ξa ≤ `low_range`.
    pub max_counted_low: Option<f64>,
    /// Largest deviation beyond resolution over the whole range.
    pub max_counted_all: Option<f64>,
    /// First ξa with a ridge point.
    pub first_xia: Option<f64>,
    /// Last ξa with a ridge point.
    pub last_xia: Option<f64>,
    /// ξa up to which the branch agrees.
    pub agree_to_xia: Option<f64>,
    /// First ξa where the branch disagrees.
    pub first_disagree_xia: Option<f64>,
    /// Number of disagreeing ridge points.
    pub disagreeing_points: usize,
    /// Number of isolated disagreeing ridge points.
    pub isolated_points: usize,
    /// `yes` when ridge points exist and none disagrees, else `no`.
    pub agrees_whole_range: &'a str,
    /// Ridge points whose label differs from the branch's.
    pub label_mismatches: usize,
    /// Frequency resolution Δω, rad/s.
    pub d_omega: f64,
    /// Wave-number resolution Δξa.
    pub d_xia: f64,
    /// Upper end of the analysed ξa range.
    pub xia_max: f64,
    /// Upper end of the low range of ξa.
    pub low_range: f64,
    /// Relative deviation above which a ridge point disagrees.
    pub tolerance: f64,
}

/// One line of `points.csv`: one peak assigned to one branch of one model.
#[derive(Debug, Default, Serialize)]
pub struct PointRow<'a> {
    /// Strip name.
    pub strip: &'a str,
    /// Model name.
    pub model: &'a str,
    /// Branch name.
    pub branch: &'a str,
    /// Folded image index (0 = the branch itself).
    pub image: u32,
    /// Wave number ξ, rad/m.
    pub xi: f64,
    /// Normalised wave number ξa.
    pub xia: f64,
    /// The peak's ω, rad/s.
    pub omega: f64,
    /// The model's ω, rad/s.
    pub omega_model: f64,
    /// Relative deviation (ω − ω_model)/ω_model.
    pub deviation: f64,
    /// Resolution allowance, relative.
    pub allowance: f64,
    /// Deviation beyond the resolution cell, relative.
    pub counted: f64,
    /// 1 when the peak is the branch's ridge point in its column.
    pub ridge_point: u8,
    /// The peak's polarisation label.
    pub peak_label: &'a str,
    /// The model branch's label in the peak's column.
    pub model_label: &'a str,
}

/// One line of `ridges-NAME.csv`: one spectral peak with its polarisation shares.
#[derive(Debug, Default, Serialize)]
pub struct RidgeRow<'a> {
    /// Strip name.
    pub strip: &'a str,
    /// Strip direction.
    pub direction: &'a str,
    /// Wave number ξ, rad/m.
    pub xi: f64,
    /// Normalised wave number ξa.
    pub xia: f64,
    /// ω, rad/s.
    pub omega: f64,
    /// Spectral amplitude, √kg·m.
    pub amplitude: f64,
    /// The peak threshold of its column.
    pub floor: f64,
    /// Polarisation label.
    pub label: &'a str,
    /// Share of the p component.
    pub share_p: f64,
    /// Share of the s component.
    pub share_s: f64,
    /// Share of the rotation.
    pub share_r: f64,
    /// Share of the remaining components.
    pub share_other: f64,
}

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

/// An empty cell for a missing or non-finite value.
fn opt(v: Option<f64>) -> Option<f64> {
    v.filter(|x| x.is_finite())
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
    let t = CsvRows::from_rows(a.peaks.iter().map(|p| RidgeRow {
        strip: &a.spectrum.name,
        direction: a.spectrum.direction.name(),
        xi: p.xi,
        xia: p.xia,
        omega: p.omega,
        amplitude: p.amplitude,
        floor: p.floor,
        label: p.label.name(),
        share_p: p.shares[0],
        share_s: p.shares[1],
        share_r: p.shares[3],
        share_other: p.shares[2] + p.shares[4],
    }))?;
    let path = dir.join(format!("ridges-{}.csv", a.spectrum.name));
    t.write(&path)?;
    Ok(path)
}

/// The table of deviations of every strip, model and branch.
pub fn deviations_csv(all: &[StripAnalysis]) -> Result<CsvRows<DeviationRow<'_>>, ReportError> {
    let mut t = CsvRows::new();
    for a in all {
        let res = a.spectrum.resolution;
        for m in &a.models {
            let c = &m.comparison;
            for b in &c.branches {
                t.push(&DeviationRow {
                    strip: &a.spectrum.name,
                    direction: a.spectrum.direction.name(),
                    a_name: &a.spectrum.a_name,
                    model: &c.model,
                    branch: &b.branch,
                    image: b.image,
                    columns: b.columns,
                    points: b.points,
                    resolved_from_xia: opt(b.resolved_from),
                    max_dev_low: opt(b.max_dev_low),
                    max_dev_all: opt(b.max_dev_all),
                    max_counted_low: opt(b.max_counted_low),
                    max_counted_all: opt(b.max_counted_all),
                    first_xia: opt(b.first_xia),
                    last_xia: opt(b.last_xia),
                    agree_to_xia: opt(b.agree_to),
                    first_disagree_xia: opt(b.first_disagree),
                    disagreeing_points: b.disagreeing,
                    isolated_points: b.isolated,
                    agrees_whole_range: if b.points > 0 && b.first_disagree.is_none() {
                        "yes"
                    } else {
                        "no"
                    },
                    label_mismatches: b.label_mismatches,
                    d_omega: res.d_omega,
                    d_xia: res.d_xia,
                    xia_max: a.xia_max,
                    low_range: c.low_range,
                    tolerance: c.tolerance,
                })?;
            }
        }
    }
    Ok(t)
}

/// The table of every assigned peak of every strip and model.
pub fn points_csv(all: &[StripAnalysis]) -> Result<CsvRows<PointRow<'_>>, ReportError> {
    let mut t = CsvRows::new();
    for a in all {
        for m in &a.models {
            for s in &m.comparison.assignments {
                let p = &a.peaks[s.peak];
                let b = &m.curves.branches[s.branch];
                t.push(&PointRow {
                    strip: &a.spectrum.name,
                    model: &m.comparison.model,
                    branch: &b.name,
                    image: b.image,
                    xi: p.xi,
                    xia: p.xia,
                    omega: p.omega,
                    omega_model: s.model_omega,
                    deviation: s.deviation,
                    allowance: s.allowance,
                    counted: s.counted,
                    ridge_point: u8::from(s.ridge_point),
                    peak_label: p.label.name(),
                    model_label: b.labels[p.column].name(),
                })?;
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
            if a.cell.is_none() && (a.fold > 1 || a.across > 1) {
                format!(
                    "; the lattice repeats every {}·2π/d along the strip and the strip's blocks every {} across it, \
                     so other wave numbers fold onto each column (images: dashed, ′ rows)",
                    a.fold, a.across
                )
            } else {
                String::new()
            }
        );
        if let Some(c) = &a.cell {
            md += &format!(
                "Several blocks per cell ({}): the strip records {}. Folding: {}.\n\n",
                c.blocks.join(", "),
                c.sampling,
                c.folding
            );
        }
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
            let o = &m.oblique;
            if o.disagreeing > 0 {
                md += &format!(
                    "- {}: {} of {} disagreeing ridge points lie within {:.0} % of an oblique stationary ray (a wave vector with a component across the strip whose group velocity runs along it, which a source on the strip's line sends along it too); by chance (ω moved by ±3 %, ±5 %): {:.1}.\n",
                    c.model,
                    o.on_rays,
                    o.disagreeing,
                    100.0 * o.within,
                    o.by_chance
                );
            }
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
        "strips": all.iter().map(|a| { let mut v = serde_json::json!({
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
                "oblique": m.oblique,
                "branches": m.comparison.branches,
            })).collect::<Vec<_>>(),
        });
        // Several blocks per cell: what the strip samples and how the bands are folded.
        if let (Some(c), Some(o)) = (&a.cell, v.as_object_mut()) {
            o.insert("cell".into(), serde_json::json!({
                "blocks": c.blocks,
                "pattern": c.pattern,
                "sampling": c.sampling,
                "lattice_period": c.lattice_period,
                "bands": c.bands,
                "folds": c.folds,
                "folding": c.folding,
            }));
        }
        v }).collect::<Vec<_>>(),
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The columns are a stable interface: a renamed or reordered field must fail here.
    #[test]
    fn csv_headers_are_the_documented_columns() {
        assert_eq!(
            CsvRows::<DeviationRow>::new().as_str(),
            "strip,direction,a_name,model,branch,image,columns,points,resolved_from_xia,\
             max_dev_low,max_dev_all,max_counted_low,max_counted_all,first_xia,last_xia,\
             agree_to_xia,first_disagree_xia,disagreeing_points,isolated_points,\
             agrees_whole_range,label_mismatches,d_omega,d_xia,xia_max,low_range,tolerance\n"
        );
        assert_eq!(
            CsvRows::<PointRow>::new().as_str(),
            "strip,model,branch,image,xi,xia,omega,omega_model,deviation,allowance,counted,\
             ridge_point,peak_label,model_label\n"
        );
        assert_eq!(
            CsvRows::<RidgeRow>::new().as_str(),
            "strip,direction,xi,xia,omega,amplitude,floor,label,share_p,share_s,share_r,\
             share_other\n"
        );
    }
}
