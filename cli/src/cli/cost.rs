//! `continuumnize cost`: what accuracy costs in time. For each model, through the compile-time
//! specialised path and the generic path: the time per dispersion point (median over repeated
//! runs, with the spread) and the error against ISC; also the closed-form long-wave velocities.
//! Writes a Markdown table, CSV and a Pareto figure (error against time, log–log).

use super::common::{self, CellResolved, InputError, PackingArgs, Resolved, Target};
use continuumnize::bond::{self, BondDispersion};
use continuumnize::formats::output::{CsvRows, write_atomic};
use continuumnize::report::figures::{self, CostPoint};
use continuumnize::validity;
use continuumnize::velocities::long_waves;
use continuumnize::{AssemblyPath, Direction, Dispersion, EigenPath, EigenSolver, Model};
use std::path::PathBuf;
use std::time::Instant;

/// Options of `cost`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub packing: PackingArgs,
    /// Directions, degrees (comma-separated).
    #[arg(long, default_value = "0,90", value_delimiter = ',', value_parser = common::degrees)]
    pub theta: Vec<f64>,
    /// Timing rounds per model and path (the median and spread are over rounds).
    #[arg(long, default_value_t = 15)]
    pub rounds: usize,
    /// Skip the simulator + double FFT row.
    #[arg(long = "no-simulator", action = clap::ArgAction::SetFalse)]
    pub simulator: bool,
    /// Directory for cost.md, cost.csv and cost-pareto.png.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

/// The models of the report, cheapest first.
pub const MODELS: [Model; 11] = [
    Model::Oc,
    Model::SOC,
    Model::order_const(4),
    Model::order_const(6),
    Model::order_const(8),
    Model::order_const(12),
    Model::order_const(16),
    Model::order_const(24),
    Model::order_const(32),
    Model::order_const(64),
    Model::Isc,
];

/// One row of the report.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Row {
    /// Model name.
    pub model: String,
    /// `specialised`, `generic` or `closed form`.
    pub path: String,
    /// Median time per point, ns.
    pub median_ns: f64,
    /// 10th and 90th percentile over rounds, ns.
    pub spread_ns: (f64, f64),
    /// Max relative error against ISC over every branch and direction, ξa ∈ (0, 0.5].
    pub error_05: f64,
    /// The same over ξa ∈ (0, 1.5]; infinite where the model turns unstable.
    pub error_15: f64,
}

/// One line of `cost.csv` (an infinite error, where a model turns unstable, is an empty cell).
#[derive(Debug, Default, serde::Serialize)]
pub struct CsvRow<'a> {
    /// Model name.
    pub model: &'a str,
    /// `specialised`, `generic`, `closed form` or the scene.
    pub path: &'a str,
    /// Median time per point, ns.
    pub median_ns: f64,
    /// 10th percentile over rounds, ns.
    pub p10_ns: f64,
    /// 90th percentile over rounds, ns.
    pub p90_ns: f64,
    /// Max relative error against ISC, ξa ∈ (0, 0.5].
    #[serde(rename = "error_0.5")]
    pub error_05: Option<f64>,
    /// Max relative error against ISC, ξa ∈ (0, 1.5].
    #[serde(rename = "error_1.5")]
    pub error_15: Option<f64>,
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

/// Times `f` (which computes `points` points) over rounds: (median, p10, p90) ns per point.
fn time_per_point(rounds: usize, points: usize, mut f: impl FnMut()) -> (f64, f64, f64) {
    f(); // warm up
    let mut t: Vec<f64> = (0..rounds.max(3))
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed().as_nanos() as f64 / points as f64
        })
        .collect();
    t.sort_by(f64::total_cmp);
    (
        percentile(&t, 0.5),
        percentile(&t, 0.1),
        percentile(&t, 0.9),
    )
}

fn fmt_err(e: f64) -> String {
    if e.is_finite() {
        format!("{e:.2e}")
    } else {
        "unstable".into()
    }
}

/// Measures every model and path.
pub fn measure(r: &Resolved, thetas: &[f64], rounds: usize) -> Result<Vec<Row>, InputError> {
    let e = |e: continuumnize::DispersionError| InputError::one(e.to_string());
    let fast = Dispersion::new(r.packing.as_ref(), &r.params, &r.material).map_err(e)?;
    let slow = Dispersion::new(r.packing.as_ref(), &r.params, &r.material)
        .map_err(e)?
        .with_path(AssemblyPath::Generic);
    let specialised = r.packing.specialised().map(|s| s.orders().to_vec());
    let grid: Vec<f64> = (0..=150).map(|i| 1.5 * i as f64 / 150.0).collect();
    let mut rays = Vec::new();
    for &t in thetas {
        let len = super::dispersion::length_for(&r.params, t, None)?.1;
        let xis: Vec<f64> = grid.iter().map(|x| x / len).collect();
        let isc = fast
            .sweep(Model::Isc, Direction::degrees(t), &xis)
            .map_err(e)?;
        rays.push((t, len, xis, isc));
    }
    let mut rows = Vec::new();
    for model in MODELS {
        let has_fast = match (model, &specialised) {
            (_, None) => false,
            (Model::Isc | Model::Oc, Some(_)) => true,
            (Model::Order(n), Some(o)) => o.contains(&n.get()),
        };
        let mut paths = vec![("generic", &slow)];
        if has_fast {
            paths.insert(0, ("specialised", &fast));
        }
        let (mut e05, mut e15) = (0.0f64, 0.0f64);
        for (t, len, xis, isc) in &rays {
            let pts = slow.sweep(model, Direction::degrees(*t), xis).map_err(e)?;
            e05 = e05.max(validity::max_deviation(&pts, isc, *len, 0.5));
            e15 = e15.max(validity::max_deviation(&pts, isc, *len, 1.5));
        }
        for (name, solver) in paths {
            let n: usize = rays.iter().map(|r| r.2.len()).sum();
            let (med, lo, hi) = time_per_point(rounds, n, || {
                for (t, _, xis, _) in &rays {
                    for &xi in xis {
                        std::hint::black_box(solver.solve(model, Direction::degrees(*t), xi).ok());
                    }
                }
            });
            rows.push(Row {
                model: model.to_string(),
                path: name.into(),
                median_ns: med,
                spread_ns: (lo, hi),
                error_05: e05,
                error_15: e15,
            });
        }
    }
    // The closed-form long-wave velocities: exact only as ξ → 0; their error is that of a
    // non-dispersive model ω = c ξ against ISC.
    let d = r.packing.discrete(&r.params, &r.material);
    rows.push(long_wave_row(&rays, rounds, thetas, &|t| {
        long_waves(&d, Direction::degrees(t)).map_err(|x| InputError::one(x.to_string()))
    })?);
    Ok(rows)
}

/// A general direction added to the eigen-path sweep (the 0° and 90° rays of a symmetric
/// packing decouple a DOF, where Jacobi answers without the cubic), degrees (0.6 rad).
const GENERAL_THETA: f64 = 34.377_467_707_849_39;

/// How the eigen-solve of ISC points went on a sweep of 301 log-spaced ξa from 1e-8 to 1.5
/// per direction: the points split by which solver answered, the time per point of each group
/// (and of the same points with Jacobi only), and the counts.
pub struct EigenSplit {
    /// Rows `certified fast path`, `Jacobi only (fast-path points)` (the same points with the
    /// Jacobi solver alone), `decoupled: Jacobi` and `fallback to Jacobi`, each timed on its
    /// points (a row without points is left out).
    pub rows: Vec<Row>,
    /// Points per path: fast, decoupled, fallback.
    pub counts: [usize; 3],
    /// Directions swept, degrees.
    pub thetas: Vec<f64>,
}

/// Path names of the eigen-split rows (kept out of the Pareto figure: ISC timings only).
const EIGEN_PATHS: [&str; 4] = [
    "certified fast path",
    "decoupled: Jacobi",
    "fallback to Jacobi",
    "Jacobi only (fast-path points)",
];

/// Times ISC points by eigen-path (see [`EigenSplit`]).
pub fn eigen_rows(r: &Resolved, thetas: &[f64], rounds: usize) -> Result<EigenSplit, InputError> {
    let e = |e: continuumnize::DispersionError| InputError::one(e.to_string());
    let auto = Dispersion::new(r.packing.as_ref(), &r.params, &r.material).map_err(e)?;
    let jacobi = Dispersion::new(r.packing.as_ref(), &r.params, &r.material)
        .map_err(e)?
        .with_solver(EigenSolver::Jacobi);
    let mut dirs = thetas.to_vec();
    if !dirs.contains(&GENERAL_THETA) {
        dirs.push(GENERAL_THETA);
    }
    let mut groups: [Vec<(f64, f64)>; 3] = Default::default();
    for &t in &dirs {
        let len = super::dispersion::length_for(&r.params, t, None)?.1;
        for i in 0..=300 {
            let xia = 10f64.powf(-8.0 + (1.5f64.log10() + 8.0) * i as f64 / 300.0);
            let pt = (t, xia / len);
            let k = match auto
                .eigen_path(Model::Isc, Direction::degrees(t), pt.1)
                .map_err(e)?
            {
                EigenPath::Fast => 0,
                EigenPath::Decoupled => 1,
                EigenPath::Jacobi => 2,
            };
            groups[k].push(pt);
        }
    }
    let time = |solver: &Dispersion, pts: &[(f64, f64)]| {
        time_per_point(rounds, pts.len(), || {
            for &(t, xi) in pts {
                std::hint::black_box(solver.solve(Model::Isc, Direction::degrees(t), xi).ok());
            }
        })
    };
    let mut rows = Vec::new();
    for (name, pts) in EIGEN_PATHS.iter().zip(&groups) {
        if pts.is_empty() {
            continue;
        }
        let (med, lo, hi) = time(&auto, pts);
        rows.push(eigen_row(name, med, lo, hi));
    }
    if !groups[0].is_empty() {
        let (med, lo, hi) = time(&jacobi, &groups[0]);
        rows.insert(1, eigen_row(EIGEN_PATHS[3], med, lo, hi));
    }
    Ok(EigenSplit {
        rows,
        counts: [groups[0].len(), groups[1].len(), groups[2].len()],
        thetas: dirs,
    })
}

/// An ISC timing row of the eigen-path split (its error is ISC's own: zero).
fn eigen_row(path: &str, median_ns: f64, lo: f64, hi: f64) -> Row {
    Row {
        model: Model::Isc.to_string(),
        path: path.into(),
        median_ns,
        spread_ns: (lo, hi),
        error_05: 0.0,
        error_15: 0.0,
    }
}

/// Measures every model through the general Bloch engine of a several-block cell: with the
/// code `packing!` compiled for it (`compiled`, a built-in) and interpreted (`interpreted`, as
/// a TOML packing runs), time per point and error against ISC; and the long-wave row.
pub fn measure_cell(
    c: &CellResolved,
    thetas: &[f64],
    rounds: usize,
) -> Result<Vec<Row>, InputError> {
    let e = |e: bond::BondError| InputError::one(e.to_string());
    let mut paths = Vec::new();
    if c.cell.code.is_some() {
        paths.push(("compiled", BondDispersion::new(c.cell.clone()).map_err(e)?));
    }
    let mut plain = c.cell.clone();
    plain.code = None;
    paths.push(("interpreted", BondDispersion::new(plain).map_err(e)?));
    let solver = &paths[0].1;
    let grid: Vec<f64> = (0..=150).map(|i| 1.5 * i as f64 / 150.0).collect();
    let sweep = |solver: &BondDispersion,
                 model: Model,
                 t: f64,
                 xis: &[f64]|
     -> Result<Vec<continuumnize::Point>, InputError> {
        Ok(solver
            .sweep(model, Direction::degrees(t), xis)
            .map_err(e)?
            .iter()
            .map(|p| p.to_point())
            .collect())
    };
    let mut rays = Vec::new();
    for &t in thetas {
        let len = super::dispersion::length_for(&c.params, t, None)?.1;
        let xis: Vec<f64> = grid.iter().map(|x| x / len).collect();
        let isc = sweep(solver, Model::Isc, t, &xis)?;
        rays.push((t, len, xis, isc));
    }
    let mut rows = Vec::new();
    for model in MODELS {
        for (name, solver) in &paths {
            let (mut e05, mut e15) = (0.0f64, 0.0f64);
            for (t, len, xis, isc) in &rays {
                let pts = sweep(solver, model, *t, xis)?;
                e05 = e05.max(validity::max_deviation(&pts, isc, *len, 0.5));
                e15 = e15.max(validity::max_deviation(&pts, isc, *len, 1.5));
            }
            let n: usize = rays.iter().map(|r| r.2.len()).sum();
            let (med, lo, hi) = time_per_point(rounds, n, || {
                for (t, _, xis, _) in &rays {
                    for &xi in xis {
                        std::hint::black_box(solver.solve(model, Direction::degrees(*t), xi).ok());
                    }
                }
            });
            rows.push(Row {
                model: model.to_string(),
                path: (*name).into(),
                median_ns: med,
                spread_ns: (lo, hi),
                error_05: e05,
                error_15: e15,
            });
        }
    }
    let along = |t: f64| bond::long_waves(&c.cell, Direction::degrees(t));
    let mut long = long_wave_row(&rays, rounds, thetas, &|t| {
        along(t).map_err(|x| InputError::one(x.to_string()))
    })?;
    // A cell's long-wave velocities are the condensation of its Bloch matrix, not a closed form.
    long.path = "condensed".into();
    rows.push(long);
    Ok(rows)
}

/// The long-wave velocities as a model ω = c ξ (exact only as ξ → 0): their error against ISC
/// over the rays, and the time to compute them per direction.
#[allow(clippy::type_complexity)]
fn long_wave_row(
    rays: &[(f64, f64, Vec<f64>, Vec<continuumnize::Point>)],
    rounds: usize,
    thetas: &[f64],
    waves_at: &dyn Fn(f64) -> Result<Vec<continuumnize::velocities::Wave>, InputError>,
) -> Result<Row, InputError> {
    let (mut e05, mut e15) = (0.0f64, 0.0f64);
    for (t, len, xis, isc) in rays {
        let waves = waves_at(*t)?;
        let fastest = waves.iter().map(|w| w.velocity).fold(0.0, f64::max);
        for (p, &xi) in isc.iter().zip(xis) {
            if xi == 0.0 {
                continue;
            }
            let mut acoustic: Vec<f64> = p.branches.iter().filter_map(|b| b.omega()).collect();
            acoustic.sort_by(f64::total_cmp);
            for (w, wi) in waves.iter().zip(&acoustic) {
                // A wall's flexural wave has no long-wave speed (ω ∝ ξ²): nothing to compare
                // (a cell's condensation gives it c ≈ √ε·c_max, which is no prediction; a
                // one-block wall's is exactly 0).
                if w.velocity > 0.0 && !super::velocities::flexural_without_speed(w, fastest) {
                    let err = ((w.velocity * xi - wi) / wi).abs();
                    e15 = e15.max(err);
                    if xi * len <= 0.5 + 1e-12 {
                        e05 = e05.max(err);
                    }
                }
            }
        }
    }
    let (med, lo, hi) = time_per_point(rounds, thetas.len(), || {
        for &t in thetas {
            std::hint::black_box(waves_at(t).ok());
        }
    });
    Ok(Row {
        model: "long-wave".into(),
        path: "closed form".into(),
        median_ns: med,
        spread_ns: (lo, hi),
        error_05: e05,
        error_15: e15,
    })
}

/// The small rotational-input scene the simulator row runs (running bond, 4 m × 3 m, 1 ms).
const FFT_SCENE: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../scenes/rotation-small.toml"
));

/// The simulator plus double FFT as a "model": the time per scene (simulation and analysis of
/// both strips) and its agreement with ISC — the largest deviation beyond the FFT's resolution
/// over the primary branches s, p, r, and the smallest ξa up to which they all agree within 2 %.
pub fn simulator_row(rounds: usize) -> Result<(Row, f64), InputError> {
    use continuumnize::analysis::{self, ModelSpec, Options};
    use continuumnize::rbsm::{check, run};
    let resolve = continuumnize::packings::resolve_for_scene;
    let e = |x: &dyn std::fmt::Display| InputError::one(format!("cost (simulator row): {x}"));
    let plan = check::from_str(
        FFT_SCENE,
        std::path::Path::new("rotation-small.toml"),
        &resolve,
        None,
    )
    .map_err(|x| e(&x))?;
    let packing = continuumnize::packings::builtin("running-bond").expect("built in");
    let mut outcome = None;
    let mut err = None;
    let (med, lo, hi) = time_per_point(rounds.clamp(3, 5), 1, || {
        let result = run::run_plan(&plan, run::RunOptions::default())
            .map_err(|x| e(&x))
            .and_then(|res| {
                res.strips
                    .iter()
                    .map(|s| {
                        analysis::analyse(
                            s,
                            packing.as_ref(),
                            &[ModelSpec::new(Model::Isc)],
                            &Options::default(),
                        )
                        .map_err(|x| e(&x))
                    })
                    .collect::<Result<Vec<_>, _>>()
            });
        match result {
            Ok(a) => outcome = Some(a),
            Err(x) => err = Some(x),
        }
    });
    if let Some(x) = err {
        return Err(x);
    }
    let analyses = outcome.expect("ran at least once");
    let (mut worst, mut agree) = (0.0f64, f64::INFINITY);
    for a in &analyses {
        for b in a.models[0]
            .comparison
            .branches
            .iter()
            .filter(|b| b.image == 0 && b.branch != "p")
        {
            worst = worst.max(b.max_counted_all.unwrap_or(0.0));
            agree = agree.min(b.agree_to.unwrap_or(0.0));
        }
    }
    Ok((
        Row {
            model: "simulator + double FFT".into(),
            path: "rotation-small scene".into(),
            median_ns: med,
            spread_ns: (lo, hi),
            error_05: worst,
            error_15: worst,
        },
        agree,
    ))
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<(), InputError> {
    let thetas = &args.theta;
    super::common::each_once("--theta", thetas)?;
    if args.rounds == 0 {
        return Err(InputError::one("--rounds: must be at least 1"));
    }
    super::common::check_out_dir("--out", &args.out)?;
    let target = args.packing.resolve_any()?;
    let (mut rows, one) = match &target {
        Target::One(r) => (measure(r, thetas, args.rounds)?, Some(r)),
        Target::Cell(c) => (measure_cell(c, thetas, args.rounds)?, None),
    };
    let split = match one {
        Some(r) => Some(eigen_rows(r, thetas, args.rounds)?),
        None => None,
    };
    if let Some(s) = &split {
        rows.extend(s.rows.iter().cloned());
    }
    let name = target.name().to_string();
    let sim = if name == "running-bond" && one.is_some() && args.simulator {
        let (row, agree) = simulator_row(args.rounds)?;
        rows.push(row);
        Some(agree)
    } else {
        None
    };
    let io = |e: continuumnize::formats::output::OutputError| InputError::one(e.to_string());
    let mut md = format!(
        "# What accuracy costs: `{}`, θ = {}°\n\nTime per dispersion point (every branch with mode, label and group velocity; one core; median over {} rounds, 10–90 % spread) and the maximum relative error of ω against ISC over every branch, ξa ∈ (0, 0.5] and (0, 1.5] (`unstable`: the model loses positive definiteness there).\n\n| model | path | ns / point | spread | error ξa ≤ 0.5 | error ξa ≤ 1.5 |\n|---|---|---|---|---|---|\n",
        name,
        thetas
            .iter()
            .map(f64::to_string)
            .collect::<Vec<_>>()
            .join(","),
        args.rounds
    );
    let mut csv = CsvRows::<CsvRow>::new();
    for row in &rows {
        md += &format!(
            "| {} | {} | {:.0} | {:.0}–{:.0} | {} | {} |\n",
            row.model,
            row.path,
            row.median_ns,
            row.spread_ns.0,
            row.spread_ns.1,
            fmt_err(row.error_05),
            fmt_err(row.error_15)
        );
        csv.push(&CsvRow {
            model: &row.model,
            path: &row.path,
            median_ns: row.median_ns,
            p10_ns: row.spread_ns.0,
            p90_ns: row.spread_ns.1,
            error_05: Some(row.error_05).filter(|e| e.is_finite()),
            error_15: Some(row.error_15).filter(|e| e.is_finite()),
        })
        .map_err(io)?;
    }
    let speedups: Vec<String> = rows
        .windows(2)
        .filter(|w| {
            w[0].model == w[1].model
                && matches!(
                    (w[0].path.as_str(), w[1].path.as_str()),
                    ("specialised", "generic") | ("compiled", "interpreted")
                )
        })
        .map(|w| format!("{} {:.2}×", w[0].model, w[1].median_ns / w[0].median_ns))
        .collect();
    let cell = rows.iter().any(|r| r.path == "interpreted");
    if speedups.is_empty() {
        md += "\nA several-block packing from a file has one path, the interpreted Bloch engine (a `packing!` type also has its compiled code).\n";
    } else if cell {
        md += &format!(
            "\nCompiled (`packing!`) over interpreted, per point of the general Bloch engine: {}.\n",
            speedups.join(", ")
        );
    } else {
        md += &format!(
            "\nSpecialised over generic, per point: {}.\n",
            speedups.join(", ")
        );
    }
    if let Some(s) = &split {
        let total: usize = s.counts.iter().sum();
        let pct = |n: usize| 100.0 * n as f64 / total.max(1) as f64;
        md += &format!(
            "\nThe rows `certified fast path`, `decoupled: Jacobi` and `fallback to Jacobi` are ISC points on 301 log-spaced ξa from 1e-8 to 1.5 per direction (θ = {}°), split by which eigen-solver answered: the certified cubic; Jacobi where a DOF decouples to Jacobi's tolerance (one rotation, cheaper than the cubic); Jacobi because the certificate refused (the time includes the refused attempt). `Jacobi only (fast-path points)` times the fast path's points with the Jacobi solver alone. Of {total} points: fast {} ({:.1} %), decoupled {} ({:.1} %), fallback {} ({:.1} %).\n",
            s.thetas
                .iter()
                .map(|t| format!("{t:.2}"))
                .collect::<Vec<_>>()
                .join(", "),
            s.counts[0],
            pct(s.counts[0]),
            s.counts[1],
            pct(s.counts[1]),
            s.counts[2],
            pct(s.counts[2]),
        );
    }
    if let Some(agree) = sim {
        md += &format!(
            "\nThe simulator row is one whole scene (`scenes/rotation-small.toml`: 4 m × 3 m, 1 ms, simulated and both strips analysed), not a point; its error is the largest deviation of the s and r ridges from ISC beyond the FFT's resolution cell, and they agree within 2 % up to ξa = {agree:.3} on both strips.\n"
        );
    }
    print!("{md}");
    write_atomic(&args.out.join("cost.md"), md.as_bytes()).map_err(io)?;
    csv.write(&args.out.join("cost.csv")).map_err(io)?;
    // Pareto figure: per ξa range, error against time per point (exact results on a marked
    // floor); the simulator's scene in a panel of its own.
    let points: Vec<CostPoint<'_>> = rows
        .iter()
        .filter(|r| r.path != "rotation-small scene" && !EIGEN_PATHS.contains(&r.path.as_str()))
        .map(|r| CostPoint {
            model: &r.model,
            path: &r.path,
            ns: r.median_ns,
            errors: [r.error_05, r.error_15],
        })
        .collect();
    let scene = rows
        .iter()
        .find(|r| r.path == "rotation-small scene")
        .map(|r| ("rotation-small", r.median_ns * 1e-9, r.error_15));
    figures::cost_pareto(&args.out.join("cost-pareto.png"), &points, scene, &name)
        .map_err(|e| InputError::one(e.to_string()))?;
    eprintln!(
        "wrote {}/cost.md, cost.csv, cost-pareto.png",
        args.out.display()
    );
    Ok(())
}
