//! `continuumnize dispersion`: ω(ξ) of one or more models along rays, as CSV or JSON, with an
//! optional figure (ω against ξa; p red, s green, r yellow; unstable parts dotted) and an
//! optional polar figure of the long-wave velocities.

use super::common::{self, InputError, PackingArgs, TableFormat, Target};
use continuumnize::any_dispersion::AnyDispersion;
use continuumnize::bond::{self, BondPoint};
use continuumnize::dispersion::PARALLEL_SWEEP;
use continuumnize::formats::output::CsvRows;
use continuumnize::report::figures::{self, DispersionRay};
use continuumnize::report::plot;
use continuumnize::validity;
use continuumnize::velocities::long_waves;
use continuumnize::{Direction, Model, Params, Point};
use std::path::{Path, PathBuf};

/// Options of `dispersion`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub packing: PackingArgs,
    /// Models, comma-separated: isc, soc, oc, order:N (N even, 0…400; order:2 is soc and is
    /// printed as `soc`).
    #[arg(long, default_value = "isc", value_delimiter = ',', value_parser = common::model)]
    pub model: Vec<Model>,
    /// Directions of propagation, degrees from x (comma-separated).
    #[arg(long, default_value = "0", value_delimiter = ',', value_parser = common::degrees,
          allow_hyphen_values = true)]
    pub theta: Vec<f64>,
    /// Wave numbers ξ, rad/m: comma-separated values or START:STOP:COUNT (needed unless only
    /// --polar is drawn).
    #[arg(long, conflicts_with = "xia", value_delimiter = ',', value_parser = list_item,
          allow_hyphen_values = true)]
    pub xi: Option<Vec<ListItem>>,
    /// Normalised wave numbers ξa (comma-separated or START:STOP:COUNT); a = --length.
    #[arg(long, value_delimiter = ',', value_parser = list_item, allow_hyphen_values = true)]
    pub xia: Option<Vec<ListItem>>,
    /// The length parameter of ξa (default: a1 at 0°, a2 at 90°, a1 otherwise).
    #[arg(long)]
    pub length: Option<String>,
    /// Output format on stdout.
    #[arg(long, value_enum, default_value_t = TableFormat::Csv)]
    pub format: TableFormat,
    /// Also draw ω against ξa into this PNG or SVG file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Also draw the long-wave velocities against direction (polar) into this PNG or SVG file.
    #[arg(long)]
    pub polar: Option<PathBuf>,
}

/// One item of a LIST (clap splits it at commas): a value, or the whole list as START:STOP:COUNT.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ListItem {
    /// One value.
    Value(f64),
    /// COUNT evenly spaced values from START to STOP (inclusive).
    Range {
        /// First value.
        start: f64,
        /// Last value.
        stop: f64,
        /// Number of values, 1 … 1e6.
        count: usize,
    },
}

/// Parses one item of a LIST: a finite number or START:STOP:COUNT.
pub fn list_item(s: &str) -> Result<ListItem, String> {
    if !s.contains(':') {
        return common::number(s).map(ListItem::Value);
    }
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 3 {
        return Err(format!("`{s}` is not START:STOP:COUNT"));
    }
    let start: f64 = parts[0]
        .trim()
        .parse()
        .map_err(|_| format!("`{}` is not a number", parts[0]))?;
    let stop: f64 = parts[1]
        .trim()
        .parse()
        .map_err(|_| format!("`{}` is not a number", parts[1]))?;
    let count: usize = parts[2]
        .trim()
        .parse()
        .map_err(|_| format!("`{}` is not a count", parts[2]))?;
    if !(start.is_finite() && stop.is_finite()) || count == 0 || count > 1_000_000 {
        return Err(format!(
            "`{s}`: need finite START, STOP and 1 ≤ COUNT ≤ 1e6"
        ));
    }
    Ok(ListItem::Range { start, stop, count })
}

/// The values of a LIST: its values, or the points of its one START:STOP:COUNT.
pub fn expand(items: &[ListItem], what: &str) -> Result<Vec<f64>, InputError> {
    match items {
        [ListItem::Range { start, stop, count }] => {
            let (start, stop, count) = (*start, *stop, *count);
            Ok((0..count)
                .map(|i| {
                    if count == 1 {
                        start
                    } else {
                        start + (stop - start) * i as f64 / (count - 1) as f64
                    }
                })
                .collect())
        }
        _ => items
            .iter()
            .map(|item| match item {
                ListItem::Value(v) => Ok(*v),
                // As before the split: a range is the whole list, never one item of several.
                ListItem::Range { .. } => Err(InputError::one(format!(
                    "{what}: START:STOP:COUNT is a whole list, not one of several values"
                ))),
            })
            .collect(),
    }
}

/// The length parameter used for ξa in direction θ (degrees), and its value, m.
pub fn length_for(
    params: &Params,
    theta_deg: f64,
    explicit: Option<&str>,
) -> Result<(String, f64), InputError> {
    let name = match explicit {
        Some(n) => n.to_string(),
        None => {
            let t = theta_deg.rem_euclid(180.0);
            if (t - 90.0).abs() < 1e-9 && params.get("a2").is_some() {
                "a2".to_string()
            } else if params.get("a1").is_some() {
                "a1".to_string()
            } else {
                params.names()[0].clone()
            }
        }
    };
    let v = params.get(&name).ok_or_else(|| {
        InputError::one(format!(
            "--length: packing has no parameter `{name}` (it has: {})",
            params.names().join(", ")
        ))
    })?;
    Ok((name, v))
}

/// Largest |ξa| accepted (about 300 Brillouin zones).
pub const MAX_XIA: f64 = 1000.0;

/// Smallest non-zero |ξa| accepted: ω² ≈ (c ξ)² stays a normal double far below it, and the
/// several-block solvers converge (their Jacobi sweeps did not below ξa ≈ 1e-90 at oblique θ).
pub const MIN_XIA: f64 = 1e-50;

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
    /// For a several-block packing, the same points with every block's mode and the o share.
    pub cell_points: Option<Vec<BondPoint>>,
}

/// A tracked sweep along a ray: the points in the one-block form, and for a cell also its own
/// points (every block's mode and the o share, for the JSON).
#[allow(clippy::type_complexity)]
fn sweep_ray(
    solver: &AnyDispersion<'_>,
    model: Model,
    direction: Direction,
    xis: &[f64],
) -> Result<(Vec<Point>, Option<Vec<BondPoint>>), String> {
    match solver {
        AnyDispersion::Block(d) => d
            .sweep(model, direction, xis)
            .map(|p| (p, None))
            .map_err(|e| e.to_string()),
        AnyDispersion::Cell(d) => {
            let points = d.sweep(model, direction, xis).map_err(|e| e.to_string())?;
            Ok((
                points.iter().map(BondPoint::to_point).collect(),
                Some(points),
            ))
        }
    }
}

/// One direction of a request: θ (degrees), the length of ξa (name, m) and the wave numbers
/// (rad/m).
struct Along {
    theta_deg: f64,
    length: (String, f64),
    xis: Vec<f64>,
}

/// Computes every (model, θ) ray over the wave numbers: every ray's wave numbers checked
/// first (the first bad θ named), then the rays solved, in parallel (rayon, one ray a task)
/// when the request holds [`PARALLEL_SWEEP`] points or more; the rays and the error reported
/// (the first in θ, then model order) are those of the sequential loop.
pub fn sweep(
    r: &Target,
    models: &[Model],
    thetas: &[f64],
    xi: Option<&[f64]>,
    xia: Option<&[f64]>,
    length: Option<&str>,
) -> Result<Vec<Ray>, InputError> {
    let solver = r.solver()?;
    let mut directions = Vec::with_capacity(thetas.len());
    for &theta_deg in thetas {
        let len = length_for(r.params(), theta_deg, length)?;
        let xis: Vec<f64> = match (xi, xia) {
            (Some(x), _) => x.to_vec(),
            (None, Some(x)) => x.iter().map(|v| v / len.1).collect(),
            (None, None) => return Err(InputError::one("give --xi LIST or --xia LIST")),
        };
        // ξa beyond a few Brillouin zones (ξa ≈ π at the zone edge) describes nothing the
        // models resolve, and overflows their polynomials long before f64 does.
        // A non-zero ξa far below MIN_XIA gives ω² ∝ ξ² below the smallest normal double: ω
        // would print as 0 (or lose digits in subnormals) and the group velocity would be
        // missing; and the several-block solvers stop converging before that.
        let n = continuumnize::formats::output::number;
        let outside = |xia: f64| xia.abs() > MAX_XIA || (xia != 0.0 && xia.abs() < MIN_XIA);
        let bad = match (xi, xia) {
            (Some(x), _) => x.iter().find(|&&v| outside(v * len.1)).map(|&v| {
                format!(
                    "--xi: ξ = {} rad/m gives ξa = {} (a = {} = {} m)",
                    n(v),
                    n(v * len.1),
                    len.0,
                    n(len.1)
                )
            }),
            (None, Some(x)) => x
                .iter()
                .find(|&&v| outside(v))
                .map(|&v| format!("--xia: ξa = {}", n(v))),
            _ => None,
        };
        if let Some(given) = bad {
            return Err(InputError::one(format!(
                "{given}, out of range: |ξa| must be at most {MAX_XIA} (the Brillouin zone ends near ξa = π), and 0 or at least {MIN_XIA:e} (below, ω² ∝ ξ² nears the bottom of the double range)"
            )));
        }
        directions.push(Along {
            theta_deg,
            length: len,
            xis,
        });
    }
    let jobs: Vec<(&Along, Model)> = directions
        .iter()
        .flat_map(|d| models.iter().map(move |&m| (d, m)))
        .collect();
    let ray = |&(along, model): &(&Along, Model)| {
        let (theta_deg, len, xis) = (along.theta_deg, &along.length, &along.xis);
        let (points, cell_points) =
            sweep_ray(&solver, model, Direction::degrees(theta_deg), xis)
                .map_err(|e| InputError::one(format!("{model} at θ = {theta_deg}°: {e}")))?;
        Ok(Ray {
            model,
            theta_deg,
            length: len.clone(),
            points,
            cell_points,
        })
    };
    let total: usize = jobs.iter().map(|(d, _)| d.xis.len()).sum();
    let solved: Vec<Result<Ray, InputError>> = if total >= PARALLEL_SWEEP {
        use rayon::prelude::*;
        jobs.par_iter().map(ray).collect()
    } else {
        jobs.iter().map(ray).collect()
    };
    solved.into_iter().collect()
}

/// One CSV line: one branch at one wave number of one ray (the columns are a stable interface).
#[derive(Debug, Default, serde::Serialize)]
pub struct CsvRow {
    /// Model name.
    pub model: String,
    /// Direction θ, degrees from x.
    pub theta_deg: f64,
    /// Wave number ξ, rad/m.
    pub xi: f64,
    /// Normalised wave number ξa (a = the ray's length parameter).
    pub xia: f64,
    /// Tracked branch index.
    pub branch: usize,
    /// p, s, r (also f, t in 3D).
    pub label: &'static str,
    /// ω², rad²/s² (negative when unstable).
    pub omega2: f64,
    /// ω, rad/s; empty when unstable.
    pub omega: Option<f64>,
    /// Group velocity along the ray, m/s; empty where undefined, and for unstable rows (ω² < 0:
    /// no real frequency, so no group velocity).
    pub group_velocity: Option<f64>,
    /// `stable` or `unstable`.
    pub status: &'static str,
}

/// The CSV table of rays.
pub fn csv(rays: &[Ray]) -> Result<CsvRows<CsvRow>, InputError> {
    let mut t = CsvRows::new();
    let e = |e: continuumnize::formats::output::OutputError| InputError::one(e.to_string());
    for ray in rays {
        let dir = continuumnize::velocities::direction(ray.theta_deg.to_radians());
        let model = ray.model.to_string();
        for p in &ray.points {
            for b in &p.branches {
                let vg = b
                    .group_velocity
                    .map(|v| v[0] * dir.x + v[1] * dir.y + v[2] * dir.z);
                t.push(&CsvRow {
                    model: model.clone(),
                    theta_deg: ray.theta_deg,
                    xi: p.xi,
                    xia: p.xi * ray.length.1,
                    branch: b.index,
                    label: b.label.name(),
                    omega2: b.omega2,
                    omega: b.omega(),
                    group_velocity: vg.filter(|v| v.is_finite()),
                    status: b.status.name(),
                })
                .map_err(e)?;
            }
        }
    }
    Ok(t)
}

/// The JSON form of rays (a several-block packing's modes have every block's DOFs, and its
/// shares include o, the relative translation of the blocks).
pub fn json(rays: &[Ray]) -> serde_json::Value {
    serde_json::Value::Array(
        rays.iter()
            .map(|ray| {
                let point = |xi: f64, branches: Vec<serde_json::Value>| {
                    serde_json::json!({"xi": xi, "xia": xi * ray.length.1, "branches": branches})
                };
                let points: Vec<serde_json::Value> = match &ray.cell_points {
                    None => ray
                        .points
                        .iter()
                        .map(|p| point(p.xi, p.branches.iter().map(|b| branch_json(b, b.omega())).collect()))
                        .collect(),
                    Some(cell) => cell
                        .iter()
                        .map(|p| point(p.xi, p.branches.iter().map(|b| branch_json(b, b.omega())).collect()))
                        .collect(),
                };
                serde_json::json!({
                    "model": ray.model.to_string(),
                    "theta_deg": ray.theta_deg,
                    "length": {"name": ray.length.0, "value": ray.length.1},
                    "points": points,
                })
            })
            .collect(),
    )
}

/// One branch in the JSON form, the same keys for a one-block packing and a cell (whose shares
/// have o too and whose modes have every block's DOFs): its fields, `index` named `branch`, and ω.
fn branch_json<B: serde::Serialize>(b: &B, omega: Option<f64>) -> serde_json::Value {
    let mut v = serde_json::to_value(b).expect("serialisable");
    if let Some(o) = v.as_object_mut() {
        if let Some(i) = o.remove("index") {
            o.insert("branch".into(), i);
        }
        o.insert("omega".into(), serde_json::json!(omega));
    }
    v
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
pub fn draw_polar(path: &Path, r: &Target) -> Result<(), InputError> {
    type Waves = Vec<continuumnize::velocities::Wave>;
    let along: Box<dyn Fn(Direction) -> Result<Waves, String> + '_> = match r {
        Target::One(r) => {
            let d = r.packing.discrete(&r.params, &r.material);
            Box::new(move |t| long_waves(&d, t).map_err(|e| e.to_string()))
        }
        Target::Cell(c) => Box::new(|t| bond::long_waves(&c.cell, t).map_err(|e| e.to_string())),
    };
    let mut waves = Vec::with_capacity(361);
    for i in 0..=360 {
        let ws = along(Direction::radians((i as f64).to_radians())).map_err(InputError::one)?;
        waves.push(ws.iter().map(|w| (w.label, w.velocity)).collect::<Vec<_>>());
    }
    let fig = figures::polar_plot(&waves, r.name());
    plot::line_plot(path, &fig).map_err(|e| InputError::one(e.to_string()))
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<(), InputError> {
    let models = &args.model;
    let thetas = &args.theta;
    super::common::each_once("--model", models)?;
    super::common::each_once("--theta", thetas)?;
    let xi = args.xi.as_deref().map(|s| expand(s, "--xi")).transpose()?;
    let xia = args
        .xia
        .as_deref()
        .map(|s| expand(s, "--xia"))
        .transpose()?;
    // Every output is checked before anything is computed.
    for p in args.plot.iter().chain(&args.polar) {
        plot::check_path(p).map_err(|e| InputError::one(e.to_string()))?;
    }
    let r = args.packing.resolve_any()?;
    if xi.is_none() && xia.is_none() {
        // The polar figure is of the long-wave velocities: it needs no wave numbers.
        if let Some(p) = &args.polar
            && args.plot.is_none()
        {
            draw_polar(p, &r)?;
            eprintln!("wrote {}", p.display());
            return Ok(());
        }
        return Err(InputError::one(
            "give --xi LIST (rad/m) or --xia LIST (normalised) (--polar alone needs neither)",
        ));
    }
    if xia.is_some() && args.length.is_none() {
        for &t in thetas {
            let t180 = t.rem_euclid(180.0);
            if t180.abs() > 1e-9 && (t180 - 90.0).abs() > 1e-9 {
                let (name, _) = length_for(r.params(), t, None)?;
                eprintln!("note: at θ = {t}°, ξa uses a = {name} (set --length to choose)");
            }
        }
    }
    let rays = sweep(
        &r,
        models,
        thetas,
        xi.as_deref(),
        xia.as_deref(),
        args.length.as_deref(),
    )?;
    match args.format {
        TableFormat::Json => println!(
            "{}",
            serde_json::to_string_pretty(&json(&rays)).expect("serialisable")
        ),
        TableFormat::Csv => print!("{}", csv(&rays)?.as_str()),
    }
    if let Some(p) = &args.plot {
        draw(p, &rays, &format!("Dispersion of {}", r.name()))?;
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
pub fn report_section(r: &Target, out: &Path) -> Result<Section, InputError> {
    let models = [
        Model::Oc,
        Model::SOC,
        Model::order_const(4),
        Model::order_const(8),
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
                    cell_points: None,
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

/// Where each branch of `ray` first leaves ISC by 1 % and 5 % (branches by tracked index; the
/// truncated models keep the ISC order at long waves; a branch that turns unstable has left).
pub fn validity_rows(ray: &Ray, isc: &Ray) -> Vec<Validity> {
    let nb = isc.points[0].branches.len();
    let first = |bi: usize| {
        isc.points
            .get(1)
            .or(isc.points.first())
            .and_then(|p| p.branches.iter().find(|b| b.index == bi))
            .map(|b| b.label)
    };
    let labels: Vec<Option<continuumnize::Label>> = (0..nb).map(first).collect();
    (0..nb)
        .map(|bi| {
            let at = |tol| {
                validity::first_departure(&ray.points, &isc.points, bi, tol)
                    .map(|xi| xi * ray.length.1)
            };
            // Several branches of one label (several blocks per cell) are numbered in index
            // order, as in the figures' legends (o₁, o₂, …).
            let label = match labels[bi] {
                None => "?".to_string(),
                Some(l) if labels.iter().filter(|x| **x == Some(l)).count() > 1 => {
                    let k = labels[..bi].iter().filter(|x| **x == Some(l)).count() + 1;
                    format!("{l}{}", continuumnize::report::figures::subscript(k))
                }
                Some(l) => l.name().to_string(),
            };
            Validity {
                model: ray.model.to_string(),
                theta_deg: ray.theta_deg,
                label,
                one_percent: at(0.01),
                five_percent: at(0.05),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    fn parse(args: &[&str]) -> Result<Args, clap::Error> {
        #[derive(clap::Parser)]
        struct One {
            #[command(flatten)]
            args: Args,
        }
        One::try_parse_from(std::iter::once("dispersion").chain(args.iter().copied()))
            .map(|o| o.args)
    }

    #[test]
    fn a_large_request_solves_its_rays_in_parallel_as_one_by_one() {
        // 2 models × 3 directions × 1700 points ≥ PARALLEL_SWEEP: the rays in parallel; each
        // ray alone (1700 points) is solved sequentially. Both engines.
        let xia: Vec<f64> = (0..1700).map(|i| 1.5 * i as f64 / 1699.0).collect();
        assert!(2 * 3 * xia.len() >= PARALLEL_SWEEP);
        let (models, thetas) = ([Model::Isc, Model::Oc], [0.0, 30.0, 90.0]);
        for packing in ["running-bond", "flemish-bond"] {
            let target = parse(&["--packing", packing])
                .unwrap()
                .packing
                .resolve_any()
                .unwrap();
            let all = sweep(&target, &models, &thetas, None, Some(&xia), None).unwrap();
            assert_eq!(all.len(), 6);
            let mut k = 0;
            for &theta in &thetas {
                for &model in &models {
                    let one = sweep(&target, &[model], &[theta], None, Some(&xia), None).unwrap();
                    let (a, b) = (&all[k], &one[0]);
                    assert_eq!((a.model, a.theta_deg), (model, theta), "{packing}");
                    assert!(a.points == b.points, "{packing} {model} at {theta}°");
                    assert_eq!(
                        a.cell_points, b.cell_points,
                        "{packing} {model} at {theta}°"
                    );
                    k += 1;
                }
            }
        }
    }

    #[test]
    fn lists_split_at_commas_with_ranges_whole() {
        let a = parse(&[
            "--model",
            "oc,order:4",
            "--theta",
            "0, 90",
            "--xia",
            "0:1:5",
        ])
        .unwrap();
        assert_eq!(a.model, [Model::Oc, Model::order_const(4)]);
        assert_eq!(a.theta, [0.0, 90.0]);
        let xia = expand(a.xia.as_deref().unwrap(), "--xia").unwrap();
        assert_eq!(xia, [0.0, 0.25, 0.5, 0.75, 1.0]);
        let a = parse(&["--xi", " 1,2.5"]).unwrap();
        assert_eq!(
            expand(a.xi.as_deref().unwrap(), "--xi").unwrap(),
            [1.0, 2.5]
        );
        // Defaults go through the same parsers.
        let a = parse(&[]).unwrap();
        assert_eq!((a.model, a.theta), (vec![Model::Isc], vec![0.0]));
    }

    #[test]
    fn bad_items_are_usage_errors_naming_the_item() {
        for (args, says) in [
            (&["--theta", "0,x"][..], "`x` is not an angle in degrees"),
            (&["--xia", "1,,2"], "`` is not a number"),
            (&["--xia", "0:1"], "`0:1` is not START:STOP:COUNT"),
            (
                &["--xia", "0:1:0"],
                "need finite START, STOP and 1 ≤ COUNT ≤ 1e6",
            ),
            (&["--model", "oc,foo"], "unknown model `foo`"),
        ] {
            let e = parse(args).err().unwrap();
            assert_eq!(
                e.kind(),
                clap::error::ErrorKind::ValueValidation,
                "{args:?}"
            );
            // clap exits with status 2 on usage errors, as the input errors do.
            assert_eq!(e.exit_code(), 2);
            assert!(e.to_string().contains(says), "{args:?}: {e}");
        }
        let a = parse(&["--xia", "0.1,0:1:3"]).unwrap();
        let e = expand(a.xia.as_deref().unwrap(), "--xia").err().unwrap();
        assert!(e.0[0].starts_with("--xia: START:STOP:COUNT"), "{e}");
    }
}
