//! Packings from TOML files: parsed with serde, validated by the same rules as `packing!`,
//! interpreted by the generic path.

use crate::cell_packing::AnyPacking;
use crate::message::one_line;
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

impl PackingFileError {
    /// The problems of `file`, each on one line ([`one_line`]).
    fn new(file: &Path, problems: impl IntoIterator<Item = String>) -> Self {
        PackingFileError {
            file: file.to_path_buf(),
            problems: problems.into_iter().map(one_line).collect(),
        }
    }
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

/// One block of `[[blocks]]`: a cuboid (with its centre `at`) or a polygon (with `half_z`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileCellBlock {
    name: String,
    #[serde(default)]
    cuboid: Option<Vec<ExprText>>,
    #[serde(default)]
    polygon: Option<Vec<Vec<ExprText>>>,
    #[serde(default)]
    half_z: Option<ExprText>,
    #[serde(default)]
    at: Option<Vec<ExprText>>,
    #[serde(default)]
    rho: Option<ExprText>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileContact {
    name: String,
    #[serde(default)]
    r: Vec<ExprText>,
    #[serde(default)]
    from: Option<String>,
    #[serde(default)]
    to: Option<String>,
    #[serde(default)]
    cell: Option<Vec<i64>>,
    #[serde(default)]
    d: Option<Vec<ExprText>>,
    #[serde(default)]
    at: Option<Vec<ExprText>>,
    n: Vec<ExprText>,
    t: Vec<ExprText>,
    half: Vec<ExprText>,
    #[serde(default)]
    stiffness: Option<Vec<ExprText>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    name: String,
    dim: i64,
    #[serde(default)]
    open: bool,
    params: toml::Table,
    #[serde(default)]
    block: Option<FileBlock>,
    #[serde(default)]
    blocks: Vec<FileCellBlock>,
    #[serde(default)]
    lattice: Option<Vec<Vec<ExprText>>>,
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
    let err = |m: String| PackingFileError::new(source, [m]);
    let root = toml::de::DeTable::parse(text).map_err(|e| err(toml_message(text, &e)))?;
    // serde stops at the first unknown key; the schema walk finds them all, each at its place.
    let unknown = toml_schema::unknown_keys(&toml_schema::fields_of::<File>(), root.get_ref());
    if !unknown.is_empty() {
        return Err(PackingFileError::new(
            source,
            unknown.iter().map(|u| {
                format!(
                    "invalid TOML at {}: {}",
                    place(text, u.span.start),
                    u.message()
                )
            }),
        ));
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
    let block = match &file.block {
        Some(b) => texts(&b.cuboid, "field `block`", &mut problems),
        None => Vec::new(),
    };
    if file.block.is_none() && file.blocks.is_empty() {
        problems.push(
            "field `block`: declare the block (`[block] cuboid = [...]`) or the cell's `[[blocks]]`"
                .into(),
        );
    }
    let mut blocks = Vec::new();
    for b in &file.blocks {
        let at = |f: &str| format!("block `{}`, field `{f}`", b.name);
        let shape = match (&b.cuboid, &b.polygon) {
            (Some(c), None) => {
                if b.half_z.is_some() {
                    problems.push(format!("{}: `half_z` is for polygons; a cuboid's third half-size is its half-thickness", at("half_z")));
                }
                spec::RawShape::Cuboid(texts(c, &at("cuboid"), &mut problems))
            }
            (None, Some(p)) => spec::RawShape::Polygon {
                vertices: p
                    .iter()
                    .enumerate()
                    .map(|(i, v)| {
                        texts(
                            v,
                            &format!("{} vertex {}", at("polygon"), i + 1),
                            &mut problems,
                        )
                    })
                    .collect(),
                half_z: match &b.half_z {
                    Some(h) => texts(std::slice::from_ref(h), &at("half_z"), &mut problems)
                        .pop()
                        .unwrap_or_default(),
                    None => {
                        problems.push(format!(
                            "{}: a polygon needs its half-thickness `half_z`",
                            at("polygon")
                        ));
                        String::new()
                    }
                },
            },
            _ => {
                problems.push(format!(
                    "block `{}`: give exactly one shape, `cuboid = [hx, hy, hz]` or `polygon = [[x, y], …]`",
                    b.name
                ));
                spec::RawShape::Cuboid(Vec::new())
            }
        };
        blocks.push(spec::RawBlock {
            name: b.name.clone(),
            shape,
            at: b.at.as_ref().map(|v| texts(v, &at("at"), &mut problems)),
            rho: b.rho.as_ref().map(|r| {
                texts(std::slice::from_ref(r), &at("rho"), &mut problems)
                    .pop()
                    .unwrap_or_default()
            }),
        });
    }
    let lattice = file.lattice.as_ref().map(|vs| {
        vs.iter()
            .enumerate()
            .map(|(i, v)| {
                texts(
                    v,
                    &format!("field `lattice` vector {}", i + 1),
                    &mut problems,
                )
            })
            .collect()
    });
    let contacts = file
        .contact
        .iter()
        .map(|c| {
            let at = |f: &str| format!("contact `{}`, field `{f}`", c.name);
            spec::RawContact {
                name: c.name.clone(),
                r: texts(&c.r, &at("r"), &mut problems),
                from: c.from.clone(),
                to: c.to.clone(),
                cell: c
                    .cell
                    .as_ref()
                    .map(|v| v.iter().map(|i| i.to_string()).collect()),
                d: c.d.as_ref().map(|v| texts(v, &at("d"), &mut problems)),
                at: c.at.as_ref().map(|v| texts(v, &at("at"), &mut problems)),
                n: texts(&c.n, &at("n"), &mut problems),
                t: texts(&c.t, &at("t"), &mut problems),
                half: texts(&c.half, &at("half"), &mut problems),
                stiffness: c
                    .stiffness
                    .as_ref()
                    .map(|v| texts(v, &at("stiffness"), &mut problems)),
            }
        })
        .collect();
    if !problems.is_empty() {
        return Err(PackingFileError::new(source, problems));
    }
    Ok(spec::RawDescription {
        name: file.name,
        dim: file.dim,
        open: file.open,
        params,
        block,
        blocks,
        lattice,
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

/// Parses and validates TOML text of a one-block packing.
pub fn from_str(text: &str, source: &Path) -> Result<Interpreted, PackingFileError> {
    let raw = parse_raw(text, source)?;
    match spec::validate_any(&raw).map_err(|v| problems_of(v, source))? {
        spec::Validated::Block(d) => Ok(Interpreted::new(d)),
        spec::Validated::Cell(_) => Err(PackingFileError::new(
            source,
            ["this packing has several blocks per cell (or faces away from the midpoint); the one-block engine cannot take it".into()],
        )),
    }
}

/// Parses and validates TOML text of a packing of either kind.
pub fn from_str_any(text: &str, source: &Path) -> Result<AnyPacking, PackingFileError> {
    let raw = parse_raw(text, source)?;
    spec::validate_any(&raw)
        .map(AnyPacking::from_validated)
        .map_err(|v| problems_of(v, source))
}

fn problems_of(v: spec::Violations, source: &Path) -> PackingFileError {
    PackingFileError::new(source, v.0.iter().map(|p| p.to_string()))
}

fn read(path: &Path) -> Result<String, PackingFileError> {
    std::fs::read_to_string(path)
        .map_err(|e| PackingFileError::new(path, [format!("cannot read: {e}")]))
}

/// Reads, parses and validates a one-block packing file.
pub fn load(path: &Path) -> Result<Interpreted, PackingFileError> {
    from_str(&read(path)?, path)
}

/// Reads, parses and validates a packing file of either kind.
pub fn load_any(path: &Path) -> Result<AnyPacking, PackingFileError> {
    from_str_any(&read(path)?, path)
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
              expected one of `name`, `r`, `from`, `to`, `cell`, `d`, `at`, `n`, `t`, `half`, `stiffness`"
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
                 of `name`, `dim`, `open`, `params`, `block`, `blocks`, `lattice`, `contact`, `orders`",
                "bond.toml: invalid TOML at line 10, column 3: unknown field `sphere`, expected \
                 `cuboid`",
                "bond.toml: invalid TOML at line 26, column 1: unknown field `colour`, expected \
                 one of `name`, `r`, `from`, `to`, `cell`, `d`, `at`, `n`, `t`, `half`, `stiffness`",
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
