//! `continuumnize report` (the main job, also run with no arguments): for the default case,
//! tensors, long-wave velocities beside the closed forms of Tables 1–2 and Eq. 8, and the
//! dispersion of OC, SOC, order 4, order 8 and ISC; printed and written under `out/`.

use super::common::{CellResolved, InputError, PackingArgs, Resolved, Target};
use super::{dispersion, tensors, velocities};
use continuumnize::Label;
use continuumnize::formats::output::write_atomic;
use std::path::PathBuf;

/// Options of `report`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub packing: PackingArgs,
    /// Directory for report.md, report.json and the dispersion CSV and figures.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

/// One computed-versus-closed-form line.
#[derive(serde::Serialize)]
struct Check {
    quantity: String,
    source: &'static str,
    closed_form: f64,
    computed: f64,
    relative_difference: f64,
}

/// What the report says of one packing before its dispersion: Markdown and report.json fields.
struct Body {
    markdown: String,
    json: serde_json::Map<String, serde_json::Value>,
    checks: Vec<Check>,
}

/// Runs the main job.
pub fn run(args: &Args) -> Result<(), InputError> {
    super::common::check_out_dir("--out", &args.out)?;
    let target = args.packing.resolve_any()?;
    let name = target.name().to_string();
    let body = match &target {
        Target::One(r) => one_block(r)?,
        Target::Cell(c) => several_blocks(c)?,
    };
    let (params, material) = (target.params(), target.material());
    let mut md = format!("# continuumnize report: `{name}`\n\n");
    md += &format!(
        "Parameters: {}; ρ = {} kg/m³, k = {:e} N/m³, h = {:e} N/m³.\n\n",
        params
            .pairs()
            .iter()
            .map(|(n, v)| format!("{n} = {v} m"))
            .collect::<Vec<_>>()
            .join(", "),
        material.rho,
        material.k,
        material.h
    );
    md += &body.markdown;
    let checks = body.checks;
    let disp = dispersion::report_section(&target, &args.out)?;
    md += &disp.markdown;

    print!("{md}");
    let worst = checks
        .iter()
        .map(|c| c.relative_difference)
        .fold(0.0, f64::max);
    let mut json = body.json;
    for (k, v) in [
        ("packing", serde_json::json!(name)),
        (
            "params",
            serde_json::json!(
                params
                    .pairs()
                    .into_iter()
                    .collect::<std::collections::BTreeMap<_, _>>()
            ),
        ),
        ("material", serde_json::json!(material)),
        ("closed_form_checks", serde_json::json!(checks)),
        ("max_relative_difference", serde_json::json!(worst)),
        ("closed_forms_checked", serde_json::json!(checks.len())),
        ("dispersion", disp.json),
    ] {
        json.insert(k.to_string(), v);
    }
    let json = serde_json::Value::Object(json);
    let io = |e: continuumnize::formats::output::OutputError| InputError::one(e.to_string());
    write_atomic(&args.out.join("report.md"), md.as_bytes()).map_err(io)?;
    write_atomic(
        &args.out.join("report.json"),
        serde_json::to_string_pretty(&json)
            .expect("serialisable")
            .as_bytes(),
    )
    .map_err(io)?;
    if checks.is_empty() {
        eprintln!(
            "wrote {}/report.md and report.json (no closed forms exist for `{name}`: nothing was compared)",
            args.out.display()
        );
    } else {
        eprintln!(
            "wrote {}/report.md and report.json ({} closed forms checked, max relative difference {worst:.2e})",
            args.out.display(),
            checks.len()
        );
    }
    Ok(())
}

/// Tensors, long-wave velocities against the closed forms, and the long-wave branches of a
/// one-block packing.
fn one_block(r: &Resolved) -> Result<Body, InputError> {
    let tensor_rows = tensors::rows(r);
    let (spin, _, dirs) = velocities::compute(r, &[0.0, 90.0])?;
    let find = |theta: f64, label: Label| {
        dirs.iter()
            .find(|d| d.theta_deg == theta)
            .and_then(|d| d.waves.iter().find(|w| w.label == label))
    };
    let mut checks = Vec::new();
    if let Some(forms) = r
        .packing
        .closed_forms()
        .and_then(|c| c.evaluate(&r.params, &r.material))
    {
        for f in forms {
            let computed = match f.name.as_str() {
                "c_p(0°)" => find(0.0, Label::P).map(|w| w.velocity),
                "c_s(0°)" => find(0.0, Label::S).map(|w| w.velocity),
                "c_p(90°)" => find(90.0, Label::P).map(|w| w.velocity),
                "c_s(90°)" => find(90.0, Label::S).map(|w| w.velocity),
                "s-mode θ3/(iξ u2) at 0°" => find(0.0, Label::S).map(|w| w.mode[2] / w.mode[1]),
                "s-mode θ3/(iξ u1) at 90°" => {
                    find(90.0, Label::S).map(|w| w.mode[2] / w.mode[0])
                }
                "ω_spin" => Some(spin),
                _ => None,
            };
            if let Some(c) = computed {
                checks.push(Check {
                    relative_difference: ((c - f.value) / f.value).abs(),
                    quantity: f.name,
                    source: f.source,
                    closed_form: f.value,
                    computed: c,
                });
            }
        }
    }
    let mut md = String::from(
        "## Continuum tensors (non-zero components)\n\n| component | formula | value |\n|---|---|---|\n",
    );
    for t in &tensor_rows {
        md += &format!("| {} | `{}` | {:.10e} |\n", t.component, t.formula, t.value);
    }
    md += "\n## Long-wave velocities against the closed forms\n\n";
    if checks.is_empty() {
        md += "No closed forms are known for this packing.\n";
    } else {
        md += "| quantity | source | closed form | computed | relative difference |\n|---|---|---|---|---|\n";
        for c in &checks {
            md += &format!(
                "| {} | {} | {:.12e} | {:.12e} | {:.2e} |\n",
                c.quantity, c.source, c.closed_form, c.computed, c.relative_difference
            );
        }
    }
    let names = velocities::mode_names(r);
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    md += "\n## Long-wave branches\n\n```text\n";
    md += &format!("spin frequency ω_spin = {spin:.10e} rad/s\n");
    for d in &dirs {
        md += &velocities::text(d, &names);
    }
    md += "```\n";
    let mut json = serde_json::Map::new();
    json.insert("tensors".into(), serde_json::json!(tensor_rows));
    json.insert("spin_frequency".into(), serde_json::json!(spin));
    json.insert("directions".into(), serde_json::json!(dirs));
    Ok(Body {
        markdown: md,
        json,
        checks,
    })
}

/// The multi-field tensors, effective continuum, optical frequencies and long-wave branches of
/// a several-block packing (no closed forms are known for them).
fn several_blocks(c: &CellResolved) -> Result<Body, InputError> {
    let rows = tensors::cell_rows(c)?;
    let eff = tensors::effective(c)?;
    let (optical, dirs) = velocities::compute_cell(c, &[0.0, 90.0])?;
    let blocks: Vec<&str> = c.cell.blocks.iter().map(|b| b.name.as_str()).collect();
    let mut md = format!(
        "## Effective continuum and multi-field tensors\n\n{} blocks per cell ({}); the coefficients of H_ab(ξ) = h0 + i Σ ξ_k h1_k + Σ ξ_k ξ_l h2_kl (DERIVATION.md §8), numeric.\n\n```text\n{}```\n",
        blocks.len(),
        blocks.join(", "),
        tensors::cell_text(&rows, &eff)
    );
    md += "\n## Long-wave branches\n\nNo closed forms are known for this packing.\n\n```text\n";
    md += &velocities::optical_text(&optical);
    let names = velocities::cell_mode_names(c);
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    for d in &dirs {
        md += &velocities::text(d, &names);
    }
    md += "```\n";
    let mut json = serde_json::Map::new();
    json.insert("blocks".into(), serde_json::json!(blocks));
    json.insert("effective".into(), eff);
    json.insert("pair_tensors".into(), serde_json::json!(rows));
    json.insert(
        "optical_frequencies".into(),
        serde_json::json!(
            optical
                .iter()
                .map(|(w, l)| serde_json::json!({"omega": w, "label": l}))
                .collect::<Vec<_>>()
        ),
    );
    json.insert("directions".into(), serde_json::json!(dirs));
    Ok(Body {
        markdown: md,
        json,
        checks: Vec::new(),
    })
}
