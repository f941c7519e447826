//! `continuumnize tensors`: the non-zero components of c, q, d, v as formulas and values.

use super::common::{CellResolved, Format, InputError, PackingArgs, Target};
use continuumnize::bond;
use continuumnize::spec;
use continuumnize::spec::cell_tensors::{PairOrder, pair_formulas};

/// Options of `tensors`.
#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub packing: PackingArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// One component as printed.
#[derive(serde::Serialize)]
pub struct Row {
    /// `c_1111` style label.
    pub component: String,
    /// Formula in the parameters and k, h.
    pub formula: String,
    /// Value (c, q, d in N/m², v in N).
    pub value: f64,
}

/// The components of a resolved packing.
pub fn rows(r: &super::common::Resolved) -> Vec<Row> {
    let formulas = spec::expand::tensors(r.packing.description());
    let values = r.packing.tensor_values(&r.params, &r.material);
    formulas
        .iter()
        .zip(values)
        .map(|(f, v)| Row {
            component: f.label(),
            formula: f.formula.to_string(),
            value: v.value,
        })
        .collect()
}

/// Prints the tensor table.
pub fn text(rows: &[Row]) -> String {
    let w = rows.iter().map(|r| r.formula.len()).max().unwrap_or(0);
    rows.iter()
        .map(|r| {
            format!(
                "  {:<7} = {:<w$} = {:>14.6e}\n",
                r.component, r.formula, r.value
            )
        })
        .collect()
}

/// One coefficient of a several-block cell's Bloch matrix H_ab(ξ) = h0 + i Σ ξ_k h1_k +
/// Σ ξ_k ξ_l h2_kl + …: the multi-field tensors of DERIVATION.md §8 (for one block: V d, V q,
/// V c and V v).
#[derive(serde::Serialize)]
pub struct PairRow {
    /// `h1x[stretcher,header](u1,θ3)` style label.
    pub component: String,
    /// Its formula in the parameters and k, h (cells of cuboids; a polygon's centroid is not a
    /// polynomial, so polygon cells have numbers only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub formula: Option<String>,
    /// Its value (N/m, N or N·m; times m for h1 and m² for h2).
    pub value: f64,
}

/// One order's coefficient matrix of one block pair (a, b).
type PairCoefficient<'a> = (usize, usize, &'a continuumnize::nalgebra::DMatrix<f64>);

/// The non-zero pair-tensor coefficients of a cell: its formulas with their values where every
/// block is a cuboid, else the numbers (entries below 1e-13 of the largest of their order are
/// rounding of an exact zero and are left out).
pub fn cell_rows(c: &CellResolved) -> Result<Vec<PairRow>, InputError> {
    let dofs: &[&str] = match c.cell.dim {
        continuumnize::Dim::Two => &["u1", "u2", "θ3"],
        continuumnize::Dim::Three => &["u1", "u2", "u3", "θ1", "θ2", "θ3"],
    };
    let axes = ["x", "y", "z"];
    let name = |i: usize| &c.cell.blocks[i].name;
    let label = |order: PairOrder, a: usize, b: usize, i: usize, j: usize| {
        let o = match order {
            PairOrder::Zero => "h0".to_string(),
            PairOrder::One(k) => format!("h1{}", axes[k]),
            PairOrder::Two(k, l) => format!("h2{}{}", axes[k], axes[l]),
        };
        format!("{o}[{},{}]({},{})", name(a), name(b), dofs[i], dofs[j])
    };
    if let Some(formulas) = pair_formulas(c.packing.description()) {
        let value = |n: &str| match n {
            "k" => c.material.k,
            "h" => c.material.h,
            "rho" => c.material.rho,
            _ => c.params.get(n).unwrap_or(f64::NAN),
        };
        return Ok(formulas
            .iter()
            .map(|f| PairRow {
                component: label(f.order, f.from, f.to, f.row, f.col),
                formula: Some(f.formula.to_string()),
                value: f.formula.eval(&value),
            })
            .collect());
    }
    let pairs = bond::pair_tensors(&c.cell).map_err(|e| InputError::one(e.to_string()))?;
    let mut orders: Vec<(PairOrder, Vec<PairCoefficient<'_>>)> = vec![(
        PairOrder::Zero,
        pairs.iter().map(|p| (p.from, p.to, &p.h0)).collect(),
    )];
    for k in 0..3 {
        orders.push((
            PairOrder::One(k),
            pairs.iter().map(|p| (p.from, p.to, &p.h1[k])).collect(),
        ));
    }
    for k in 0..3 {
        for l in k..3 {
            orders.push((
                PairOrder::Two(k, l),
                pairs.iter().map(|p| (p.from, p.to, &p.h2[k][l])).collect(),
            ));
        }
    }
    let mut rows = Vec::new();
    for (order, mats) in &orders {
        let big = mats.iter().map(|(_, _, m)| m.amax()).fold(0.0, f64::max);
        for (a, b, m) in mats {
            for i in 0..m.nrows() {
                for j in 0..m.ncols() {
                    let v = m[(i, j)];
                    if v.abs() > 1e-13 * big {
                        rows.push(PairRow {
                            component: label(*order, *a, *b, i, j),
                            formula: None,
                            value: v,
                        });
                    }
                }
            }
        }
    }
    Ok(rows)
}

/// The effective continuum of a cell: ρ_eff and the acoustic tensor Γ(θ)/(ξ² V) (N/m²) at
/// θ = 0° and 90°, row-major over the translations.
pub fn effective(c: &CellResolved) -> Result<serde_json::Value, InputError> {
    let gamma = |deg: f64| {
        bond::acoustic_tensor(&c.cell, continuumnize::Direction::degrees(deg))
            .map(|g| {
                let g = g / c.cell.volume;
                // Entries below 1e-13 of the largest are the rounding of an exact zero.
                let g = g.map(|x| if x.abs() < 1e-13 * g.amax() { 0.0 } else { x });
                (0..g.nrows())
                    .map(|i| (0..g.ncols()).map(|j| g[(i, j)]).collect::<Vec<_>>())
                    .collect::<Vec<_>>()
            })
            .map_err(|e| InputError::one(e.to_string()))
    };
    Ok(serde_json::json!({
        "rho_eff": bond::rho_eff(&c.cell),
        "acoustic_tensor_0deg": gamma(0.0)?,
        "acoustic_tensor_90deg": gamma(90.0)?,
    }))
}

/// Text of a cell's tensors.
pub fn cell_text(rows: &[PairRow], eff: &serde_json::Value) -> String {
    let mut s = format!(
        "  ρ_eff = {:.10e} kg/m³\n",
        eff["rho_eff"].as_f64().unwrap_or(f64::NAN)
    );
    for (theta, key) in [
        ("0°", "acoustic_tensor_0deg"),
        ("90°", "acoustic_tensor_90deg"),
    ] {
        s += &format!("  Γ/(ξ²V) at θ = {theta}, N/m²: {}\n", eff[key]);
    }
    let w = rows
        .iter()
        .map(|r| r.component.chars().count())
        .max()
        .unwrap_or(0);
    for r in rows {
        match &r.formula {
            Some(f) => s += &format!("  {:<w$} = {f} = {:>14.6e}\n", r.component, r.value),
            None => s += &format!("  {:<w$} = {:>14.6e}\n", r.component, r.value),
        }
    }
    s
}

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<(), InputError> {
    let r = match args.packing.resolve_any()? {
        Target::One(r) => r,
        Target::Cell(c) => {
            let rows = cell_rows(&c)?;
            let eff = effective(&c)?;
            let name = &c.packing.description().name;
            match args.format {
                Format::Json => println!(
                    "{}",
                    serde_json::to_string_pretty(&serde_json::json!({
                        "packing": name,
                        "blocks": c.cell.blocks.iter().map(|b| &b.name).collect::<Vec<_>>(),
                        "effective": eff,
                        "pair_tensors": rows,
                    }))
                    .expect("serialisable")
                ),
                _ => {
                    println!(
                        "Multi-field tensors of `{name}` ({} blocks per cell): the coefficients of H_ab(ξ) = h0 + i Σ ξ_k h1_k + Σ ξ_k ξ_l h2_kl (h0 in N/m, N, N·m; h1 × m; h2 × m²; formulas where every block is a cuboid), and the effective continuum:",
                        c.cell.blocks.len()
                    );
                    print!("{}", cell_text(&rows, &eff));
                }
            }
            return Ok(());
        }
    };
    let rows = rows(&r);
    match args.format {
        Format::Json => println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "packing": r.packing.description().name,
                "components": rows,
            }))
            .expect("serialisable")
        ),
        _ => {
            println!(
                "Continuum tensors of `{}` (c, q, d in N/m², v in N):",
                r.packing.description().name
            );
            print!("{}", text(&rows));
        }
    }
    Ok(())
}
