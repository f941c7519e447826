//! `continuumnize fft`: the double-FFT verification of section 3.3. From a scene's recorded strips
//! (running the scene first if they are not recorded yet), or from strips in a directory written
//! earlier by this simulator or by another RBSM code (`--from DIR`), the ω–ξ spectrum of every
//! strip, its ridges, and the deviation of each model's branches from them: spectra, ridges,
//! images like Figs. 8–10, and the deviation table as Markdown and CSV.

use super::common::InputError;
use continuumnize::AnyPacking;
use continuumnize::analysis::{self, ModelSpec, Options, StripAnalysis};
use continuumnize::formats::strips;
use continuumnize::{Model, rbsm};
use std::path::{Path, PathBuf};

/// Options of `fft`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The scene (TOML) whose strips are analysed; it is run first unless its strips are
    /// already recorded in the output directory.
    #[arg(required_unless_present = "from", conflicts_with = "from")]
    pub scene: Option<PathBuf>,
    /// Analyse the strips (`strip-*.json` + `.f64`) recorded earlier in this directory.
    #[arg(long, value_name = "DIR")]
    pub from: Option<PathBuf>,
    /// Models to compare with, comma-separated: isc, soc, oc, order:N.
    #[arg(long, default_value = "oc,soc,isc", value_delimiter = ',', value_parser = super::common::model)]
    pub models: Vec<Model>,
    /// Output directory, also where a scene's run is written (default: the --from directory, or
    /// out/simulate/SCENE-STEM for a scene, as `simulate` uses).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Only these strips (comma-separated names; default: all).
    #[arg(long, value_delimiter = ',', value_parser = strip_name)]
    pub strips: Option<Vec<String>>,
    /// Upper end of the analysed range of ξa (a = a1 horizontally, a2 vertically).
    #[arg(long, default_value_t = 1.5, allow_hyphen_values = true)]
    pub xia_max: f64,
    /// Zero-padding factor of the FFT in each dimension (1 = none).
    #[arg(long, default_value_t = 2)]
    pub pad: usize,
    /// Peaks must exceed this many times their column's median.
    #[arg(long, default_value_t = 10.0, allow_hyphen_values = true)]
    pub floor_median: f64,
    /// Peaks must exceed this fraction of the spectrum's maximum.
    #[arg(long, default_value_t = 1e-4, allow_hyphen_values = true)]
    pub floor_dynamic: f64,
    /// Relative deviation (beyond resolution) above which a ridge point disagrees.
    #[arg(long, default_value_t = 0.02, allow_hyphen_values = true)]
    pub tolerance: f64,
    /// Periods of the slowest branch at ξa_max the record must hold.
    #[arg(long, default_value_t = analysis::checks::MIN_PERIODS, allow_hyphen_values = true)]
    pub min_periods: f64,
    /// Do not add the folded images of the branches.
    #[arg(long)]
    pub no_images: bool,
    /// Run the scene even if its strips are already recorded.
    #[arg(long)]
    pub rerun: bool,
}

/// One strip name of a comma-separated list.
fn strip_name(s: &str) -> Result<String, String> {
    Ok(s.trim().to_string())
}

fn err(e: impl std::fmt::Display) -> InputError {
    InputError(e.to_string().lines().map(String::from).collect())
}

/// The packing a strip header names (one block or several blocks per cell): a built-in name,
/// else a TOML file relative to the header.
fn strip_packing(header_path: &Path, name: &str) -> Result<AnyPacking, InputError> {
    let dir = header_path.parent().unwrap_or(Path::new(""));
    continuumnize::packings::resolve_any(name, dir).map_err(|e| {
        InputError(
            e.to_string()
                .lines()
                .map(|l| format!("{}: packing: {l}", header_path.display()))
                .collect(),
        )
    })
}

/// Runs the scene at `scene`, writing its outputs and its strips (`strip-NAME.json` + `.f64`)
/// into `out`.
fn run_scene(scene: &Path, out: &Path) -> Result<(), InputError> {
    let plan = match rbsm::check::load_any(scene, &continuumnize::packings::resolve_for_scene, None)
        .map_err(err)?
    {
        rbsm::check::AnyPlan::Two(plan) => plan,
        rbsm::check::AnyPlan::Three(plan) => return run_scene_3d(scene, &plan, out),
    };
    if plan.strips.is_empty() {
        return Err(InputError::one(format!(
            "{}: the scene records no strips (add [[output.strip]] sections)",
            scene.display()
        )));
    }
    eprintln!(
        "running {} ({} steps of {:e} s) into {}",
        scene.display(),
        plan.steps,
        plan.dt,
        out.display()
    );
    let mut last = 0usize;
    let mut progress = |p: &rbsm::run::Progress| {
        let pct = 100 * p.step / p.steps.max(1);
        if pct >= last + 10 {
            last = pct;
            eprintln!("  {pct:3} % ({:.1} s)", p.elapsed);
        }
    };
    rbsm::run_observed(
        &plan,
        rbsm::RunOptions {
            zeta: plan.zetas.first().copied().unwrap_or(0.0),
            ..Default::default()
        },
        &mut (
            continuumnize::report::recorders::RunFiles::new(&plan, out),
            rbsm::observe::OnProgress(&mut progress),
        ),
    )
    .map_err(err)?;
    // The recorders write the strips through the strip format's writer ([`strips::write`]).
    Ok(())
}

/// Runs a 3D scene (six DOFs per block) and writes its outputs and strips into `out`.
fn run_scene_3d(
    scene: &Path,
    plan: &rbsm::three::check::Plan3,
    out: &Path,
) -> Result<(), InputError> {
    if plan.strips.is_empty() {
        return Err(InputError::one(format!(
            "{}: the scene records no strips (add [[output.strip]] sections)",
            scene.display()
        )));
    }
    eprintln!(
        "running {} (3D, {} steps of {:e} s) into {}",
        scene.display(),
        plan.steps,
        plan.dt,
        out.display()
    );
    let zeta = plan.zetas.first().copied().unwrap_or(0.0);
    let mut files = continuumnize::report::recorders::three::Snapshots3::new(plan, out);
    let r = rbsm::three::run::run(plan, zeta, &mut files).map_err(err)?;
    continuumnize::report::recorders::three::write(out, &r, plan.energy_every.is_some())
        .map_err(err)
}

/// The strip names a scene records.
fn scene_strips(scene: &Path) -> Result<Vec<String>, InputError> {
    let text = std::fs::read_to_string(scene)
        .map_err(|e| InputError::one(format!("cannot read {}: {e}", scene.display())))?;
    let parsed = rbsm::scene::parse(&text, scene).map_err(err)?;
    Ok(parsed.output.strip.iter().map(|s| s.name.clone()).collect())
}

/// Whether every strip of `names` is in `dir`, readable and newer than `scene`.
fn recorded(dir: &Path, names: &[String], scene: &Path) -> bool {
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let scene_time = modified(scene);
    !names.is_empty()
        && names.iter().all(|n| {
            let h = dir.join(strips::header_file_name(n));
            let fresh = match (modified(&h), scene_time) {
                (Some(a), Some(b)) => a >= b,
                _ => false,
            };
            fresh && strips::read(&h).is_ok()
        })
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<(), InputError> {
    let opts = Options {
        xia_max: args.xia_max,
        spectrum: analysis::SpectrumOptions { pad: args.pad },
        ridge: analysis::RidgeOptions {
            floor_median: args.floor_median,
            floor_dynamic: args.floor_dynamic,
        },
        compare: analysis::CompareOptions {
            tolerance: args.tolerance,
            ..Default::default()
        },
        images: !args.no_images,
        min_periods: args.min_periods,
    };
    // Once for all strips and before a scene is run, named as the user typed it (each strip's
    // analysis would repeat it).
    if let Err(e) = analysis::check_options(&opts) {
        return Err(InputError::one(match e {
            analysis::AnalysisError::Option { option, message } => {
                format!("--{}: {message}", option.replace('_', "-"))
            }
            other => other.to_string(),
        }));
    }
    let models = args.models.clone();
    super::common::each_once("--models", &models)?;
    let wanted: Option<Vec<String>> = args.strips.clone();
    if let Some(w) = &wanted {
        super::common::each_once("--strips", w)?;
    }
    let (dir, out) = match (&args.scene, &args.from) {
        (Some(scene), _) => {
            let stem = scene
                .file_stem()
                .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
            let out = args
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from("out/simulate").join(stem));
            super::common::check_out_dir("--out", &out)?;
            let names = scene_strips(scene)?;
            if names.is_empty() {
                return Err(InputError::one(format!(
                    "{}: the scene records no strips (add [[output.strip]] sections)",
                    scene.display()
                )));
            }
            if args.rerun || !recorded(&out, &names, scene) {
                run_scene(scene, &out)?;
            } else {
                eprintln!(
                    "strips of {} already recorded in {} (use --rerun to run again)",
                    scene.display(),
                    out.display()
                );
            }
            (out.clone(), out)
        }
        (None, Some(from)) => (
            from.clone(),
            args.out.clone().unwrap_or_else(|| from.clone()),
        ),
        (None, None) => return Err(InputError::one("give a SCENE.toml or --from DIR")),
    };
    let mut headers = strips::list(&dir).map_err(err)?;
    if let Some(w) = &wanted {
        for n in w {
            if !headers.iter().any(|h| {
                h.file_name()
                    .is_some_and(|f| f.to_string_lossy() == strips::header_file_name(n))
            }) {
                return Err(InputError::one(format!(
                    "--strips: no {} in {}",
                    strips::header_file_name(n),
                    dir.display()
                )));
            }
        }
        headers.retain(|h| {
            w.iter().any(|n| {
                h.file_name()
                    .is_some_and(|f| f.to_string_lossy() == strips::header_file_name(n))
            })
        });
    }
    if headers.is_empty() {
        return Err(InputError::one(format!(
            "no strips (strip-NAME.json + strip-NAME.f64) in {}",
            dir.display()
        )));
    }
    let specs: Vec<ModelSpec> = models.into_iter().map(ModelSpec::new).collect();
    let mut all: Vec<StripAnalysis> = Vec::new();
    let mut problems = Vec::new();
    for h in &headers {
        let strip = match strips::read(h) {
            Ok(s) => s,
            Err(e) => {
                problems.push(e.to_string());
                continue;
            }
        };
        let packing = match strip_packing(h, &strip.header.packing) {
            Ok(p) => p,
            Err(e) => {
                problems.extend(e.0);
                continue;
            }
        };
        match analysis::analyse_any(&strip, &packing, &specs, &opts) {
            Ok(a) => all.push(a),
            Err(e) => problems.extend(e.to_string().lines().map(String::from)),
        }
    }
    if !problems.is_empty() {
        return Err(InputError(problems));
    }
    let files = continuumnize::report::fft::files::write_all(&out, &all).map_err(err)?;
    print!(
        "{}",
        continuumnize::report::fft::files::deviations_markdown(&all)
    );
    eprintln!("wrote {} files into {}", files.len(), out.display());
    Ok(())
}
