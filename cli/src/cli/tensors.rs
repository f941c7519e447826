//! `continuumnize tensors`: the non-zero components of c, q, d, v as formulas and values.

use super::common::{Format, InputError, PackingArgs};
use continuumnize::spec;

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

/// Runs the subcommand.
pub fn run(args: &Args) -> Result<(), InputError> {
    let r = args.packing.resolve()?;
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
