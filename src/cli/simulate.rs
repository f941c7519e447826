//! `continuumnize simulate SCENE.toml [--out DIR] [--zeta LIST]`: runs an RBSM scene and writes
//! summary.json, energy.csv, probes, strips, snapshots and fronts into DIR (default
//! `out/simulate/<scene name>`; with several ζ, one subfolder `zeta-<ζ>` each).

use super::common::InputError;
use continuumnize::Packing;
use continuumnize::packing_file;
use continuumnize::packings;
use continuumnize::rbsm::run::{Progress, RunOptions, run_plan};
use continuumnize::rbsm::{Plan, check};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Options of `simulate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The scene file (TOML).
    pub scene: PathBuf,
    /// Output directory (default: out/simulate/<scene name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Damping ratios ζ to run, comma-separated (overrides `damping.zeta`; one subfolder each).
    #[arg(long, value_name = "LIST")]
    pub zeta: Option<String>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Finds a scene's packing: a built-in name, or a packing TOML file relative to the scene.
pub fn resolve(name: &str, dir: &Path) -> Result<Box<dyn Packing>, String> {
    if let Some(p) = packings::builtin(name) {
        return Ok(p);
    }
    let path = if Path::new(name).is_absolute() {
        PathBuf::from(name)
    } else {
        dir.join(name)
    };
    if name.ends_with(".toml") || path.exists() {
        return packing_file::load(&path)
            .map(|p| Box::new(p) as Box<dyn Packing>)
            .map_err(|e| e.to_string().replace('\n', "; "));
    }
    Err(format!(
        "unknown packing `{name}` (built-in: {}; or a packing .toml file relative to the scene)",
        packings::names().join(", ")
    ))
}

fn parse_zetas(list: &str) -> Result<Vec<f64>, InputError> {
    list.split(',')
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .map_err(|_| InputError::one(format!("--zeta: `{s}` is not a number")))
        })
        .collect()
}

fn bar(steps: usize) -> ProgressBar {
    let pb = ProgressBar::new(steps as u64);
    pb.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} steps, {per_sec}, eta {eta}",
        )
        .expect("a valid template"),
    );
    pb.enable_steady_tick(Duration::from_millis(250));
    pb
}

fn run_one(plan: &Plan, zeta: f64, dir: &Path, quiet: bool) -> Result<(), InputError> {
    let pb = (!quiet).then(|| bar(plan.steps));
    let mut warned = false;
    let mut progress = |p: &Progress| {
        if let Some(pb) = &pb {
            pb.set_position(p.step as u64);
            // A long run says how long it expects to take, once it has a fair estimate.
            if !warned && p.step > 0 && (p.elapsed > 2.0 || p.step * 50 > p.steps) {
                let expect = p.elapsed * p.steps as f64 / p.step as f64;
                if expect > 60.0 {
                    pb.println(format!(
                        "this run will take about {:.0} s ({:.1} min)",
                        expect,
                        expect / 60.0
                    ));
                }
                warned = true;
            }
        }
    };
    let result = run_plan(
        plan,
        RunOptions {
            out_dir: Some(dir.to_path_buf()),
            zeta,
            progress: Some(&mut progress),
            ..RunOptions::default()
        },
    );
    if let Some(pb) = &pb {
        pb.finish_and_clear();
    }
    let r = result.map_err(|e| InputError::one(e.to_string()))?;
    if plan.zetas.len() > 1 {
        println!("ζ = {zeta}:");
    }
    print!("{}", r.summary.text());
    println!("wrote {}", dir.display());
    Ok(())
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<(), InputError> {
    let zetas = args.zeta.as_deref().map(parse_zetas).transpose()?;
    let plan = check::load(&args.scene, &resolve, zetas)
        .map_err(|e| InputError(e.to_string().lines().map(String::from).collect()))?;
    let stem = args
        .scene
        .file_stem()
        .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/simulate").join(stem));
    if plan.zetas.len() == 1 {
        run_one(&plan, plan.zetas[0], &out, args.quiet)
    } else {
        for &z in &plan.zetas {
            run_one(&plan, z, &out.join(format!("zeta-{z}")), args.quiet)?;
        }
        Ok(())
    }
}
