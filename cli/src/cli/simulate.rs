//! `continuumnize simulate SCENE.toml [--out DIR] [--zeta LIST]`: runs an RBSM scene and writes
//! summary.json, energy.csv, probes, strips, snapshots and fronts into DIR (default
//! `out/simulate/<scene name>`). A damping study — a scene with a `[damping]` table, or
//! `--zeta` with one value or several — runs once per ζ into `DIR/zeta-<ζ>/` and writes the
//! sweep's energy-vs-zeta, acceleration-A and damping files beside them (see
//! [`continuumnize::report::studies::zeta_sweep`]); a scene without dampers writes no damping
//! files.
//!
//! DIR keeps a list of the files the run wrote ([`Manifest`]); the next run into DIR removes
//! exactly those first, and says so, so two runs never mix.
//!
//! A scene on a 3D packing runs the six-DOF simulator ([`continuumnize::rbsm::three`]) and
//! writes summary.json, energy.csv, the probes and the snapshots of the front face.
//!
//! The simulator writes nothing itself: each run is observed by the report's recorders
//! ([`RunFiles`]) for the files, a [`Collector`] for the sweep's energy and probes, and a
//! progress bar.

use super::common::InputError;
use continuumnize::packings;
use continuumnize::rbsm::check::{AnyPlan, zeta_label};
use continuumnize::rbsm::estimate::duration;
use continuumnize::rbsm::observe::OnProgress;
use continuumnize::rbsm::run::{Progress, RunOptions, RunResult, run_observed};
use continuumnize::rbsm::three::check::Plan3;
use continuumnize::rbsm::three::run as three_run;
use continuumnize::rbsm::{Collector, Plan, check};
use continuumnize::report::recorders::RunFiles;
use continuumnize::report::recorders::manifest::{MANIFEST, Manifest};
use continuumnize::report::recorders::three as three_files;
use continuumnize::report::studies::zeta_sweep as sweep;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Options of `simulate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The scene file (TOML).
    pub scene: PathBuf,
    /// Output directory (default: `out/simulate/<scene name>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Damping ratios ζ to run, comma-separated (overrides `damping.zeta`; one subfolder each).
    #[arg(long, value_name = "LIST", value_delimiter = ',', value_parser = zeta, allow_hyphen_values = true)]
    pub zeta: Option<Vec<f64>>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// One damping ratio of a comma-separated list.
fn zeta(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| format!("`{s}` is not a number"))
}

/// Seconds left: from the measured mean rate once a quarter second has passed and a step is done,
/// from the up-front estimate (`estimate` seconds for the whole run) before. The bar, the
/// progress lines and the printed forecast all use this one formula.
fn eta(elapsed: f64, step: usize, steps: usize, estimate: f64) -> f64 {
    if step == 0 || elapsed < 0.25 {
        (estimate - elapsed).max(0.0)
    } else {
        elapsed * steps.saturating_sub(step) as f64 / step as f64
    }
}

fn bar(steps: usize, estimate: f64) -> ProgressBar {
    let pb = ProgressBar::new(steps as u64);
    pb.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} steps, {per_sec}, eta {left}",
        )
        .expect("a valid template")
        .with_key(
            "left",
            move |st: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                let left = eta(
                    st.elapsed().as_secs_f64(),
                    st.pos() as usize,
                    st.len().unwrap_or(0) as usize,
                    estimate,
                );
                let _ = write!(w, "{}", duration(left));
            },
        ),
    );
    pb.enable_steady_tick(Duration::from_millis(250));
    pb
}

/// How a run shows its progress on stderr: a bar on a terminal; else a line every 10 % of the
/// steps or every minute, whichever is first; and, once the measured rate is fair, the forecast
/// of a long run. 2D and 3D runs alike.
struct Ticker {
    blocks: usize,
    steps: usize,
    estimate: f64,
    quiet: bool,
    bar: Option<ProgressBar>,
    forecast: bool,
    next_step: usize,
    next_time: f64,
}

impl Ticker {
    /// The progress of a run of `blocks` blocks over `steps` steps, estimated at `estimate` s.
    fn new(blocks: usize, steps: usize, estimate: f64, quiet: bool) -> Self {
        let terminal = std::io::stderr().is_terminal();
        Ticker {
            blocks,
            steps,
            estimate,
            quiet,
            bar: (!quiet && terminal).then(|| bar(steps, estimate)),
            forecast: false,
            next_step: steps / 10,
            next_time: 60.0,
        }
    }

    /// `step` steps are done, `elapsed` s after the start.
    fn update(&mut self, step: usize, elapsed: f64) {
        if self.quiet {
            return;
        }
        let left = eta(elapsed, step, self.steps, self.estimate);
        if let Some(pb) = &self.bar {
            pb.set_position(step as u64);
        } else if step > 0
            && (step >= self.next_step || elapsed >= self.next_time)
            && step < self.steps
        {
            eprintln!(
                "step {}/{} ({:.0} %), {} elapsed, about {} left",
                step,
                self.steps,
                100.0 * step as f64 / self.steps.max(1) as f64,
                duration(elapsed),
                duration(left)
            );
            self.next_step = step + self.steps.div_ceil(10).max(1);
            self.next_time = elapsed + 60.0;
        }
        // A long run says how long it expects to take, once the measured rate is fair.
        if !self.forecast && step > 0 && elapsed > 2.0 {
            let total = elapsed + left;
            if total > 60.0 {
                let line = format!(
                    "measured {:.2e} block-steps/s: this run will take about {} in all",
                    self.blocks as f64 * step as f64 / elapsed,
                    duration(total)
                );
                match &self.bar {
                    Some(pb) => pb.println(line),
                    None => eprintln!("{line}"),
                }
            }
            self.forecast = true;
        }
    }

    /// The run is over: the bar goes.
    fn finish(&self) {
        if let Some(pb) = &self.bar {
            pb.finish_and_clear();
        }
    }
}

fn run_one(plan: &Plan, zeta: f64, dir: &Path, quiet: bool) -> Result<RunResult, InputError> {
    if plan.damped {
        println!("ζ = {}:", zeta_label(zeta));
    }
    let mut ticker = Ticker::new(
        plan.lattice.len(),
        plan.steps,
        plan.estimate().seconds,
        quiet,
    );
    let mut progress = |p: &Progress| ticker.update(p.step, p.elapsed);
    // The sweep needs the energy and probes only; the strips go straight to their files.
    let mut collector = Collector::new().without_strips();
    let mut files = RunFiles::new(plan, dir);
    let result = run_observed(
        plan,
        RunOptions {
            zeta,
            ..RunOptions::default()
        },
        &mut (&mut files, &mut collector, OnProgress(&mut progress)),
    );
    ticker.finish();
    let r = collector.into_result(result.map_err(|e| InputError::one(e.to_string()))?);
    print!("{}", r.summary.text());
    println!("wrote {}", dir.display());
    Ok(r)
}

/// The damping table and the sweep's figures in `dir`.
fn write_sweep(plan: &Plan, runs: &[(f64, &RunResult)], dir: &Path) -> Result<(), InputError> {
    let skip = sweep::SKIP_FRACTION * plan.steps as f64 * plan.dt;
    let fail = |e: String| InputError::one(e);
    let mode = sweep::fundamental_mode(plan);
    let read: Vec<sweep::SweepRun> = runs
        .iter()
        .map(|(_, r)| sweep::SweepRun::from(*r))
        .collect();
    let views: Vec<(f64, &sweep::SweepRun)> = runs.iter().map(|(z, _)| *z).zip(&read).collect();
    let rows =
        sweep::write_sweep(dir, &views, skip, mode.as_ref()).map_err(|e| fail(e.to_string()))?;
    if let Some(m) = &mode {
        println!(
            "lowest mode of the lattice: f₁ = {:.3} Hz, modal damping ζ₁ = {:.5} ζ",
            m.frequency_hz, m.damping_per_zeta
        );
    }
    print_sweep(&rows);
    println!("wrote {}", dir.join("damping.md").display());
    Ok(())
}

/// One line per ζ of a sweep.
fn print_sweep(rows: &[sweep::ZetaRow]) {
    for r in rows {
        match &r.estimate {
            Some(e) => println!(
                "ζ = {}: f₁ = {:.3} Hz, translational damping ratio {:.5} ({} at {}), E(end)/E₀ = {:.4}",
                zeta_label(r.zeta),
                e.frequency_hz,
                e.damping_ratio,
                r.signal,
                r.probe.as_deref().unwrap_or("-"),
                r.e_end / r.e0
            ),
            None => println!(
                "ζ = {}: no damping estimate ({}), E(end)/E₀ = {:.4}",
                zeta_label(r.zeta),
                r.estimate_error.as_deref().unwrap_or("-"),
                r.e_end / r.e0
            ),
        }
    }
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<(), InputError> {
    let zetas = args.zeta.clone();
    let plan = match check::load_any(&args.scene, &packings::resolve_for_scene, zetas)
        .map_err(|e| InputError(e.to_string().lines().map(String::from).collect()))?
    {
        AnyPlan::Two(plan) => plan,
        AnyPlan::Three(plan) => return run_three(&plan, &out_dir(args), args.quiet),
    };
    let stem = args
        .scene
        .file_stem()
        .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/simulate").join(stem));
    super::common::check_out_dir("--out", &out)?;
    eprintln!(
        "{}{}",
        plan.estimate().text(),
        if plan.zetas.len() > 1 {
            format!(", {} runs (one per ζ)", plan.zetas.len())
        } else {
            String::new()
        }
    );
    let manifest =
        Manifest::begin(&out).map_err(|e| InputError::one(format!("{}: {e}", out.display())))?;
    if manifest.removed > 0 {
        println!(
            "replacing the previous run in {}: removed the {} files it wrote (listed in {MANIFEST})",
            out.display(),
            manifest.removed
        );
    }
    let result = run_all(&plan, &out, args.quiet);
    // The list of what was written, also when a run failed half-way.
    let listed = manifest
        .finish()
        .map_err(|e| InputError::one(e.to_string()));
    result?;
    listed?;
    Ok(())
}

/// The output directory: `--out`, or `out/simulate/<scene name>`.
fn out_dir(args: &Args) -> PathBuf {
    let stem = args
        .scene
        .file_stem()
        .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
    args.out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/simulate").join(stem))
}

/// A 3D scene: one run of the six-DOF simulator, its files written at the end
/// ([`continuumnize::report::recorders::three`]), listed in the manifest as in 2D.
fn run_three(plan: &Plan3, out: &Path, quiet: bool) -> Result<(), InputError> {
    super::common::check_out_dir("--out", out)?;
    eprintln!(
        "estimate: {} blocks ({} {}, 6 DOFs each), {}",
        plan.lattice.len(),
        plan.lattice.leaves,
        if plan.lattice.leaves == 1 {
            "leaf"
        } else {
            "leaves"
        },
        plan.estimate().cost_text()
    );
    let manifest =
        Manifest::begin(out).map_err(|e| InputError::one(format!("{}: {e}", out.display())))?;
    if manifest.removed > 0 {
        println!(
            "replacing the previous run in {}: removed the {} files it wrote (listed in {MANIFEST})",
            out.display(),
            manifest.removed
        );
    }
    // One run, or one per ζ into `zeta-<ζ>/` and the sweep's files when the scene asks for
    // dampers.
    let runs = (|| -> Result<(), InputError> {
        let mut results = Vec::new();
        for &zeta in &plan.zetas {
            let dir = if plan.damped {
                println!("ζ = {}:", zeta_label(zeta));
                out.join(format!("zeta-{}", zeta_label(zeta)))
            } else {
                out.to_path_buf()
            };
            results.push(run_three_one(plan, zeta, &dir, quiet)?);
        }
        if plan.damped {
            let runs: Vec<(f64, &sweep::SweepRun)> =
                plan.zetas.iter().copied().zip(&results).collect();
            let skip = sweep::SKIP_FRACTION * plan.steps as f64 * plan.dt;
            let mode = continuumnize::rbsm::three::modal::fundamental_mode(plan);
            let rows = sweep::write_sweep(out, &runs, skip, mode.as_ref())
                .map_err(|e| InputError::one(e.to_string()))?;
            if let Some(m) = &mode {
                println!(
                    "lowest mode of the wall: f₁ = {:.3} Hz, modal damping ζ₁ = {:.5} ζ",
                    m.frequency_hz, m.damping_per_zeta
                );
            }
            print_sweep(&rows);
            println!("wrote {}", out.join("damping.md").display());
        }
        Ok(())
    })();
    let listed = manifest
        .finish()
        .map_err(|e| InputError::one(e.to_string()));
    runs?;
    listed?;
    Ok(())
}

/// One 3D run of damping ratio `zeta` into `dir`; what a ζ sweep reads from it.
fn run_three_one(
    plan: &Plan3,
    zeta: f64,
    dir: &Path,
    quiet: bool,
) -> Result<sweep::SweepRun, InputError> {
    let mut ticker = Ticker::new(
        plan.lattice.len(),
        plan.steps,
        plan.estimate().seconds,
        quiet,
    );
    let mut hooks = Hooks3 {
        ticker: &mut ticker,
        snapshots: three_files::Snapshots3::new(plan, dir),
    };
    let result = three_run::run(plan, zeta, &mut hooks)
        .map_err(|e| InputError::one(e.to_string()))
        .and_then(|r| {
            three_files::write(dir, &r, plan.energy_every.is_some())
                .map_err(|e| InputError::one(e.to_string()))?;
            Ok(r)
        });
    ticker.finish();
    let r = result?;
    print!("{}", r.summary.text());
    println!("wrote {}", dir.display());
    Ok(sweep::SweepRun::from(&r))
}

/// What `simulate` does as a 3D run goes: the progress and the snapshots.
struct Hooks3<'a, 'p> {
    ticker: &'a mut Ticker,
    snapshots: three_files::Snapshots3<'p>,
}

impl three_run::Hooks3 for Hooks3<'_, '_> {
    fn progress(&mut self, step: usize, _: usize, elapsed: f64) {
        self.ticker.update(step, elapsed);
    }

    fn snapshot(
        &mut self,
        snap: &continuumnize::rbsm::check::PlannedSnapshot,
        u: &continuumnize::rbsm::three::Dofs6,
    ) -> Result<(), continuumnize::rbsm::ObserverError> {
        Ok(self.snapshots.write(snap, u)?)
    }
}

/// One run, or one per ζ of a damping study and the sweep's files.
fn run_all(plan: &Plan, out: &Path, quiet: bool) -> Result<(), InputError> {
    if !plan.damped {
        run_one(plan, plan.zetas[0], out, quiet)?;
        return Ok(());
    }
    let mut results = Vec::new();
    for &z in &plan.zetas {
        let dir = out.join(format!("zeta-{}", zeta_label(z)));
        results.push(run_one(plan, z, &dir, quiet)?);
    }
    let runs: Vec<(f64, &RunResult)> = plan.zetas.iter().copied().zip(&results).collect();
    write_sweep(plan, &runs, out)
}
