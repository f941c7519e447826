//! Packings from TOML files: parsed with serde, validated by the same rules as `packing!`,
//! interpreted by the generic path.

use crate::packing::Interpreted;
use crate::toml_schema;
use continuumnize_spec as spec;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Why a packing file cannot be used: every problem, each naming its place.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}", .problems.iter().map(|p| format!("{}: {p}", .file.display())).collect::<Vec<_>>().join("\n"))]
pub struct PackingFileError {
    /// The file (or `<string>`).
    pub file: PathBuf,
    /// One line per problem.
    pub problems: Vec<String>,
}

/// An expression: a string, or a TOML number.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged, expecting = "a number or an expression string")]
enum ExprText {
    Text(String),
    Int(i64),
    Float(f64),
}

impl ExprText {
    fn text(&self) -> Result<String, String> {
        match self {
            ExprText::Text(s) => Ok(s.clone()),
            ExprText::Int(i) => Ok(i.to_string()),
            // Rust prints the shortest decimal that round-trips, which is the literal written.
            ExprText::Float(f) if f.is_finite() => Ok(format!("{f:?}")),
            ExprText::Float(f) => Err(format!("must be a finite number, not {f}")),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileBlock {
    cuboid: Vec<ExprText>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileContact {
    name: String,
    r: Vec<ExprText>,
    n: Vec<ExprText>,
    t: Vec<ExprText>,
    half: Vec<ExprText>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: String,
    dim: i64,
    #[serde(default)]
    open: bool,
    params: toml::Table,
    block: FileBlock,
    contact: Vec<FileContact>,
    #[serde(default)]
    orders: Option<Vec<i64>>,
}

/// The expression texts of one field; non-finite numbers are reported with the field's place.
fn texts(v: &[ExprText], place: &str, problems: &mut Vec<String>) -> Vec<String> {
    v.iter()
        .enumerate()
        .map(|(i, e)| {
            e.text().unwrap_or_else(|m| {
                problems.push(format!("{place} component {}: {m}", i + 1));
                String::new()
            })
        })
        .collect()
}

/// Parses TOML text into the raw description (no validation yet).
pub fn parse_raw(text: &str, source: &Path) -> Result<spec::RawDescription, PackingFileError> {
    let err = |m: String| PackingFileError {
        file: source.to_path_buf(),
        problems: vec![m],
    };
    let root = toml::de::DeTable::parse(text).map_err(|e| err(toml_message(text, &e)))?;
    // serde stops at the first unknown key; the schema walk finds them all, each at its place.
    let unknown = toml_schema::unknown_keys(&toml_schema::fields_of::<File>(), root.get_ref());
    if !unknown.is_empty() {
        return Err(PackingFileError {
            file: source.to_path_buf(),
            problems: unknown
                .iter()
                .map(|u| {
                    format!(
                        "invalid TOML at {}: {}",
                        place(text, u.span.start),
                        u.message()
                    )
                })
                .collect(),
        });
    }
    let file: File = toml::from_str(text).map_err(|e| err(toml_message(text, &e)))?;
    let mut params = Vec::new();
    let mut problems = Vec::new();
    for (name, value) in &file.params {
        let text = match value {
            toml::Value::Integer(i) => i.to_string(),
            toml::Value::Float(f) if f.is_finite() => format!("{f:?}"),
            toml::Value::Float(f) => {
                problems.push(format!(
                    "field `params.{name}`: the default must be a finite number, not {f}"
                ));
                continue;
            }
            toml::Value::String(s) => s.clone(),
            other => {
                problems.push(format!(
                    "field `params.{name}`: the default must be a number, not a {}",
                    other.type_str()
                ));
                continue;
            }
        };
        params.push((name.clone(), text));
    }
    let block = texts(&file.block.cuboid, "field `block`", &mut problems);
    let contacts = file
        .contact
        .iter()
        .map(|c| {
            let at = |f: &str| format!("contact `{}`, field `{f}`", c.name);
            spec::RawContact {
                name: c.name.clone(),
                r: texts(&c.r, &at("r"), &mut problems),
                n: texts(&c.n, &at("n"), &mut problems),
                t: texts(&c.t, &at("t"), &mut problems),
                half: texts(&c.half, &at("half"), &mut problems),
            }
        })
        .collect();
    if !problems.is_empty() {
        return Err(PackingFileError {
            file: source.to_path_buf(),
            problems,
        });
    }
    Ok(spec::RawDescription {
        name: file.name,
        dim: file.dim,
        open: file.open,
        params,
        block,
        contacts,
        orders: file.orders,
    })
}

/// `line L, column C` of byte offset `at`.
fn place(text: &str, at: usize) -> String {
    let (line, col) = toml_schema::line_col(text, at);
    format!("line {line}, column {col}")
}

fn toml_message(text: &str, e: &toml::de::Error) -> String {
    // One line per problem: toml's message may span several.
    let msg = e.message().replace('\n', " ");
    match e.span() {
        Some(span) => format!("invalid TOML at {}: {msg}", place(text, span.start)),
        None => format!("invalid TOML: {msg}"),
    }
}

/// Parses and validates TOML text.
pub fn from_str(text: &str, source: &Path) -> Result<Interpreted, PackingFileError> {
    let raw = parse_raw(text, source)?;
    let desc = spec::validate(&raw).map_err(|spec::Violations(ps)| PackingFileError {
        file: source.to_path_buf(),
        problems: ps.iter().map(|p| p.to_string()).collect(),
    })?;
    Ok(Interpreted::new(desc))
}

/// Reads, parses and validates a packing file.
pub fn load(path: &Path) -> Result<Interpreted, PackingFileError> {
    let text = std::fs::read_to_string(path).map_err(|e| PackingFileError {
        file: path.to_path_buf(),
        problems: vec![format!("cannot read: {e}")],
    })?;
    from_str(&text, path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::packing::Packing;

    const RUNNING: &str = r#"
name = "running-bond"
dim = 2
[params]
a1 = 0.03
a2 = 0.015
b = "1/50"
[block]
cuboid = ["a1", "a2", "b"]
[[contact]]
name = "head"
r = ["a1", 0]
n = [1, 0]
t = [0, 1]
half = ["a2", "b"]
[[contact]]
name = "bed_right"
r = ["a1/2", "a2"]
n = ["0", "1"]
t = ["-1", "0"]
half = ["a1/2", "b"]
[[contact]]
name = "bed_left"
r = ["-a1/2", "a2"]
n = ["0", "1"]
t = ["-1", "0"]
half = ["a1/2", "b"]
"#;

    fn problems(text: &str) -> Vec<String> {
        match from_str(text, Path::new("bond.toml")) {
            Ok(_) => vec![],
            Err(e) => e.to_string().lines().map(String::from).collect(),
        }
    }

    #[test]
    fn loads_the_running_bond() {
        let p = from_str(RUNNING, Path::new("x.toml")).unwrap();
        assert_eq!(p.description().contacts.len(), 3);
        assert_eq!(p.default_params().get("b"), Some(0.02));
    }

    #[test]
    fn rejections_name_file_contact_and_field() {
        assert_eq!(
            problems(&RUNNING.replacen("r = [\"a1\", 0]", "r = [\"a9\", 0]", 1)),
            vec!["bond.toml: contact `head`, field `r` component 1: unknown parameter `a9`"]
        );
        let p = problems(&RUNNING.replacen("name = \"head\"", "name = \"head\"\ncolour = 1", 1));
        assert_eq!(
            p,
            [
                "bond.toml: invalid TOML at line 12, column 1: unknown field `colour`, \
              expected one of `name`, `r`, `n`, `t`, `half`"
            ]
        );
        let p = problems(&RUNNING.replacen("n = [1, 0]", "n = [2, 0]", 1));
        assert!(
            p[0].contains("contact `head`, field `n`: n must be a unit vector"),
            "{p:?}"
        );
        let p = problems("name = 3");
        assert!(p[0].contains("invalid TOML"), "{p:?}");
        let p = problems(&RUNNING.replacen("b = \"1/50\"", "b = [1]", 1));
        assert!(p[0].contains("field `params.b`"), "{p:?}");
    }

    #[test]
    fn every_unknown_key_at_once_with_line_and_column() {
        let text = RUNNING
            .replacen("dim = 2", "dim = 2\nshape = 1", 1)
            .replacen("[block]", "[block]\n  sphere = 1", 1)
            .replacen("name = \"bed_left\"", "name = \"bed_left\"\ncolour = 1", 1);
        assert_eq!(
            problems(&text),
            [
                "bond.toml: invalid TOML at line 4, column 1: unknown field `shape`, expected one \
                 of `name`, `dim`, `open`, `params`, `block`, `contact`, `orders`",
                "bond.toml: invalid TOML at line 10, column 3: unknown field `sphere`, expected \
                 `cuboid`",
                "bond.toml: invalid TOML at line 26, column 1: unknown field `colour`, expected \
                 one of `name`, `r`, `n`, `t`, `half`",
            ]
        );
    }

    #[test]
    fn type_errors_name_line_and_column() {
        let p = problems(&RUNNING.replacen("dim = 2", "dim = \"2\"", 1));
        assert_eq!(
            p,
            [
                "bond.toml: invalid TOML at line 3, column 7: invalid type: string \"2\", expected i64"
            ]
        );
    }
}
