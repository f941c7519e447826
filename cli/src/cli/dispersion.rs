//! `continuumnize dispersion`: ω(ξ) of one or more models along rays, as CSV or JSON, with an
//! optional figure (ω against ξa; p red, s green, r yellow; unstable parts dotted) and an
//! optional polar figure of the long-wave velocities.

use super::common::{Format, InputError, PackingArgs, Resolved, parse_degrees};
use continuumnize::formats::output::{Csv, CsvValue};
use continuumnize::report::figures::{self, DispersionRay};
use continuumnize::report::plot;
use continuumnize::velocities::long_waves;
use continuumnize::{Dispersion, Model, Point};
use std::path::{Path, PathBuf};

/// Options of `dispersion`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub packing: PackingArgs,
    /// Models, comma-separated: isc, soc, oc, order:N.
    #[arg(long, default_value = "isc")]
    pub model: String,
    /// Directions of propagation, degrees from x (comma-separated).
    #[arg(long, default_value = "0")]
    pub theta: String,
    /// Wave numbers ξ, rad/m: comma-separated values or START:STOP:COUNT.
    #[arg(long, conflicts_with = "xia")]
    pub xi: Option<String>,
    /// Normalised wave numbers ξa (comma-separated or START:STOP:COUNT); a = --length.
    #[arg(long)]
    pub xia: Option<String>,
    /// The length parameter of ξa (default: a1 at 0°, a2 at 90°, a1 otherwise).
    #[arg(long)]
    pub length: Option<String>,
    /// Output format on stdout.
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    pub format: Format,
    /// Also draw ω against ξa into this PNG or SVG file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Also draw the long-wave velocities against direction (polar) into this PNG or SVG file.
    #[arg(long)]
    pub polar: Option<PathBuf>,
}

/// Parses a LIST: comma-separated values or START:STOP:COUNT.
pub fn parse_list(s: &str, what: &str) -> Result<Vec<f64>, InputError> {
    let bad = |m: String| InputError::one(format!("{what}: {m}"));
    if s.contains(':') {
        let parts: Vec<&str> = s.split(':').collect();
        if parts.len() != 3 {
            return Err(bad(format!("`{s}` is not START:STOP:COUNT")));
        }
        let start: f64 = parts[0]
            .trim()
            .parse()
            .map_err(|_| bad(format!("`{}` is not a number", parts[0])))?;
        let stop: f64 = parts[1]
            .trim()
            .parse()
            .map_err(|_| bad(format!("`{}` is not a number", parts[1])))?;
        let count: usize = parts[2]
            .trim()
            .parse()
            .map_err(|_| bad(format!("`{}` is not a count", parts[2])))?;
        if !(start.is_finite() && stop.is_finite()) || count == 0 || count > 1_000_000 {
            return Err(bad(format!(
                "`{s}`: need finite START, STOP and 1 ≤ COUNT ≤ 1e6"
            )));
        }
        return Ok((0..count)
            .map(|i| {
                if count == 1 {
                    start
                } else {
                    start + (stop - start) * i as f64 / (count - 1) as f64
                }
            })
            .collect());
    }
    s.split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("`{v}` is not a number")))
        })
        .collect()
}

/// Parses a comma-separated model list.
pub fn parse_models(s: &str) -> Result<Vec<Model>, InputError> {
    s.split(',')
        .map(|m| {
            m.parse::<Model>()
                .map_err(|e| InputError::one(format!("--model: {e}")))
        })
        .collect()
}

/// The length parameter used for ξa in direction θ (degrees), and its value, m.
pub fn length_for(
    r: &Resolved,
    theta_deg: f64,
    explicit: Option<&str>,
) -> Result<(String, f64), InputError> {
    let name = match explicit {
        Some(n) => n.to_string(),
        None => {
            let t = theta_deg.rem_euclid(180.0);
            if (t - 90.0).abs() < 1e-9 && r.params.get("a2").is_some() {
                "a2".to_string()
            } else if r.params.get("a1").is_some() {
                "a1".to_string()
            } else {
                r.params.names()[0].clone()
            }
        }
    };
    let v = r.params.get(&name).ok_or_else(|| {
        InputError::one(format!(
            "--length: packing has no parameter `{name}` (it has: {})",
            r.params.names().join(", ")
        ))
    })?;
    Ok((name, v))
}

/// One swept ray of one model.
pub struct Ray {
    /// The model.
    pub model: Model,
    /// θ, degrees.
    pub theta_deg: f64,
    /// The length of ξa, m, and its name.
    pub length: (String, f64),
    /// Tracked points.
    pub points: Vec<Point>,
}

/// Computes every (model, θ) ray over the wave numbers.
pub fn sweep(
    r: &Resolved,
    models: &[Model],
    thetas: &[f64],
    xi: Option<&[f64]>,
    xia: Option<&[f64]>,
    length: Option<&str>,
) -> Result<Vec<Ray>, InputError> {
    let solver = Dispersion::new(r.packing.as_ref(), &r.params, &r.material)
        .map_err(|e| InputError::one(e.to_string()))?;
    let mut rays = Vec::new();
    for &theta_deg in thetas {
        let len = length_for(r, theta_deg, length)?;
        let xis: Vec<f64> = match (xi, xia) {
            (Some(x), _) => x.to_vec(),
            (None, Some(x)) => x.iter().map(|v| v / len.1).collect(),
            (None, None) => return Err(InputError::one("give --xi LIST or --xia LIST")),
        };
        for &model in models {
            let points = solver
                .sweep(model, theta_deg.to_radians(), &xis)
                .map_err(|e| InputError::one(format!("{model} at θ = {theta_deg}°: {e}")))?;
            rays.push(Ray {
                model,
                theta_deg,
                length: len.clone(),
                points,
            });
        }
    }
    Ok(rays)
}

/// CSV columns (a stable interface).
pub const COLUMNS: [&str; 10] = [
    "model",
    "theta_deg",
    "xi",
    "xia",
    "branch",
    "label",
    "omega2",
    "omega",
    "group_velocity",
    "status",
];

/// The CSV table of rays.
pub fn csv(rays: &[Ray]) -> Result<Csv, InputError> {
    let mut t = Csv::new(&COLUMNS);
    let e = |e: continuumnize::formats::output::OutputError| InputError::one(e.to_string());
    for ray in rays {
        let dir = continuumnize::velocities::direction(ray.theta_deg.to_radians());
        for p in &ray.points {
            for b in &p.branches {
                let vg = b
                    .group_velocity
                    .map(|v| v[0] * dir.x + v[1] * dir.y + v[2] * dir.z);
                t.push_row(&[
                    CsvValue::Text(ray.model.to_string()),
                    ray.theta_deg.into(),
                    p.xi.into(),
                    (p.xi * ray.length.1).into(),
                    b.index.into(),
                    CsvValue::Text(b.label.name().into()),
                    b.omega2.into(),
                    b.omega().map_or(CsvValue::Empty, CsvValue::Number),
                    vg.map_or(CsvValue::Empty, CsvValue::finite_or_empty),
                    CsvValue::Text(b.status.name().into()),
                ])
                .map_err(e)?;
            }
        }
    }
    Ok(t)
}

/// The JSON form of rays.
pub fn json(rays: &[Ray]) -> serde_json::Value {
    serde_json::Value::Array(
        rays.iter()
            .map(|ray| {
                serde_json::json!({
                    "model": ray.model.to_string(),
                    "theta_deg": ray.theta_deg,
                    "length": {"name": ray.length.0, "value": ray.length.1},
                    "points": ray.points.iter().map(|p| serde_json::json!({
                        "xi": p.xi,
                        "xia": p.xi * ray.length.1,
                        "branches": p.branches.iter().map(|b| serde_json::json!({
                            "branch": b.index,
                            "label": b.label,
                            "omega2": b.omega2,
                            "omega": b.omega(),
                            "group_velocity": b.group_velocity,
                            "status": b.status,
                            "shares": b.shares,
                            "mode": b.mode,
                        })).collect::<Vec<_>>(),
                    })).collect::<Vec<_>>(),
                })
            })
            .collect(),
    )
}

/// Draws ω against ξa (styles in [`continuumnize::report::figures`]: colour by tracked branch,
/// line style by model, markers and shade by θ, unstable parts dotted at √|ω²|).
pub fn draw(path: &Path, rays: &[Ray], title: &str) -> Result<(), InputError> {
    let drawn: Vec<DispersionRay<'_>> = rays
        .iter()
        .map(|r| DispersionRay {
            model: r.model,
            theta_deg: r.theta_deg,
            length_name: &r.length.0,
            length: r.length.1,
            points: &r.points,
        })
        .collect();
    plot::line_plot(path, &figures::dispersion_plot(&drawn, title))
        .map_err(|e| InputError::one(e.to_string()))
}

/// Draws the long-wave p and s velocities against direction as a polar figure.
pub fn draw_polar(path: &Path, r: &Resolved) -> Result<(), InputError> {
    let d = r.packing.discrete(&r.params, &r.material);
    let mut waves = Vec::with_capacity(361);
    for i in 0..=360 {
        let t = (i as f64).to_radians();
        let ws = long_waves(&d, t).map_err(|e| InputError::one(e.to_string()))?;
        waves.push(ws.iter().map(|w| (w.label, w.velocity)).collect::<Vec<_>>());
    }
    let fig = figures::polar_plot(&waves, &r.packing.description().name);
    plot::line_plot(path, &fig).map_err(|e| InputError::one(e.to_string()))
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<(), InputError> {
    let models = parse_models(&args.model)?;
    let thetas = parse_degrees(&args.theta, "--theta")?;
    let xi = args
        .xi
        .as_deref()
        .map(|s| parse_list(s, "--xi"))
        .transpose()?;
    let xia = args
        .xia
        .as_deref()
        .map(|s| parse_list(s, "--xia"))
        .transpose()?;
    if args.format == Format::Text {
        return Err(InputError::one("--format: dispersion prints csv or json"));
    }
    let r = args.packing.resolve()?;
    if xi.is_none() && xia.is_none() {
        return Err(InputError::one(
            "give --xi LIST (rad/m) or --xia LIST (normalised)",
        ));
    }
    if xia.is_some() && args.length.is_none() {
        for &t in &thetas {
            let t180 = t.rem_euclid(180.0);
            if t180.abs() > 1e-9 && (t180 - 90.0).abs() > 1e-9 {
                let (name, _) = length_for(&r, t, None)?;
                eprintln!("note: at θ = {t}°, ξa uses a = {name} (set --length to choose)");
            }
        }
    }
    let rays = sweep(
        &r,
        &models,
        &thetas,
        xi.as_deref(),
        xia.as_deref(),
        args.length.as_deref(),
    )?;
    match args.format {
        Format::Json => println!(
            "{}",
            serde_json::to_string_pretty(&json(&rays)).expect("serialisable")
        ),
        _ => print!("{}", csv(&rays)?.as_str()),
    }
    if let Some(p) = &args.plot {
        draw(
            p,
            &rays,
            &format!("Dispersion of {}", r.packing.description().name),
        )?;
    }
    if let Some(p) = &args.polar {
        draw_polar(p, &r)?;
    }
    Ok(())
}

/// What the main job adds: dispersion files and a Markdown section.
pub struct Section {
    /// Markdown text.
    pub markdown: String,
    /// Summary for report.json.
    pub json: serde_json::Value,
}

/// The main job's dispersion: OC, SOC, order 4, order 8 and ISC at 0° and 90° for ξa up to 1.5,
/// as CSV and figures under `out`, and the validity ranges of each model against ISC.
pub fn report_section(r: &Resolved, out: &Path) -> Result<Section, InputError> {
    let models = [
        Model::Oc,
        Model::SOC,
        Model::Order(4),
        Model::Order(8),
        Model::Isc,
    ];
    let xia: Vec<f64> = (0..=300).map(|i| 1.5 * i as f64 / 300.0).collect();
    let mut md = String::from("\n## Dispersion (ξa from 0 to 1.5)\n\n");
    let mut files = Vec::new();
    let mut ranges = Vec::new();
    for theta in [0.0, 90.0] {
        let rays = sweep(r, &models, &[theta], None, Some(&xia), None)?;
        let csv_path = out.join(format!("dispersion-{theta}.csv"));
        csv(&rays)?
            .write(&csv_path)
            .map_err(|e| InputError::one(e.to_string()))?;
        files.push(csv_path.display().to_string());
        for m in &models {
            let subset: Vec<Ray> = rays
                .iter()
                .filter(|x| x.model == *m || (x.model == Model::Isc && *m != Model::Isc))
                .map(|x| Ray {
                    model: x.model,
                    theta_deg: x.theta_deg,
                    length: x.length.clone(),
                    points: x.points.clone(),
                })
                .collect();
            let png = out.join(format!(
                "dispersion-{}-{theta}.png",
                m.to_string().replace(':', "")
            ));
            draw(
                &png,
                &subset,
                &if *m == Model::Isc {
                    format!("ISC at θ = {theta}°")
                } else {
                    format!("{m} against ISC at θ = {theta}°")
                },
            )?;
            files.push(png.display().to_string());
        }
        let isc = rays
            .iter()
            .find(|x| x.model == Model::Isc)
            .expect("isc swept");
        for ray in rays.iter().filter(|x| x.model != Model::Isc) {
            ranges.extend(validity_rows(ray, isc));
        }
    }
    md += "Validity of each model against ISC: the ξa where each branch's ω first departs from ISC by more than 1 % and 5 % (— = not within ξa ≤ 1.5; branches by ISC label at ξa → 0).\n\n";
    md += "| model | θ | branch | 1 % | 5 % |\n|---|---|---|---|---|\n";
    for v in &ranges {
        md += &format!(
            "| {} | {}° | {} | {} | {} |\n",
            v.model,
            v.theta_deg,
            v.label,
            v.one_percent.map_or("—".into(), |x| format!("{x:.3}")),
            v.five_percent.map_or("—".into(), |x| format!("{x:.3}"))
        );
    }
    md += "\nFiles:\n\n";
    for f in &files {
        md += &format!("- `{f}`\n");
    }
    Ok(Section {
        markdown: md,
        json: serde_json::json!({ "files": files, "validity": ranges }),
    })
}

/// Where a model's branch first leaves ISC by 1 % and 5 %.
#[derive(serde::Serialize)]
pub struct Validity {
    /// The model.
    pub model: String,
    /// θ, degrees.
    pub theta_deg: f64,
    /// The branch's label at the first point.
    pub label: String,
    /// First ξa with a relative deviation above 1 % (or unstable).
    pub one_percent: Option<f64>,
    /// First ξa with a relative deviation above 5 % (or unstable).
    pub five_percent: Option<f64>,
}

/// Compares branches by sorted ω² order at each ξ (the truncated models keep the ISC order at
/// long waves; a branch that turns unstable has left).
pub fn validity_rows(ray: &Ray, isc: &Ray) -> Vec<Validity> {
    let nb = isc.points[0].branches.len();
    (0..nb)
        .map(|bi| {
            let mut first = [None, None];
            for (p, q) in ray.points.iter().zip(&isc.points) {
                let (Some(b), Some(c)) = (
                    p.branches.iter().find(|b| b.index == bi),
                    q.branches.iter().find(|b| b.index == bi),
                ) else {
                    continue;
                };
                let dev = match (b.omega(), c.omega()) {
                    (Some(w), Some(wi)) if wi > 0.0 => ((w - wi) / wi).abs(),
                    (Some(_), Some(_)) => 0.0,
                    _ => f64::INFINITY,
                };
                for (k, tol) in [0.01, 0.05].iter().enumerate() {
                    if first[k].is_none() && dev > *tol {
                        first[k] = Some(p.xi * ray.length.1);
                    }
                }
            }
            let label = isc
                .points
                .get(1)
                .or(isc.points.first())
                .and_then(|p| p.branches.iter().find(|b| b.index == bi))
                .map_or("?".into(), |b| b.label.name().to_string());
            Validity {
                model: ray.model.to_string(),
                theta_deg: ray.theta_deg,
                label,
                one_percent: first[0],
                five_percent: first[1],
            }
        })
        .collect()
}
