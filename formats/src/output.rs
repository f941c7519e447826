//! Output files that are never half-written, and CSV tables.
//!
//! Every file is first written to a temporary file in the target's directory (`tempfile`),
//! flushed to disk (`fsync`) and then renamed over the target, so a reader sees either the old or
//! the new file, never a partial one. On any error the temporary file is removed.
//!
//! CSV tables are rows of serde structs ([`CsvRows`]): the header is the struct's field names, the
//! `csv` crate does the quoting. Numbers are written with Rust's `Display` for `f64`, which is the
//! shortest string that parses back to the identical value (never exponent notation; the `csv`
//! crate's own float format would differ). Non-finite numbers are rejected: callers must map
//! unstable or undefined values to `None` (an empty cell).

use std::fmt;
use std::fs;
use std::io::{self, BufWriter, Write};
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use thiserror::Error;

mod row;

/// Errors from writing output files, each naming the file (or CSV cell) and the cause.
#[derive(Debug, Error)]
pub enum OutputError {
    /// An I/O operation on `path` failed.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The target file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
    /// The path has no file-name component (e.g. `/` or `..`).
    #[error("cannot write {}: the path does not name a file", path.display())]
    NotAFile {
        /// The offending path.
        path: PathBuf,
    },
    /// A CSV row held a NaN or infinite number.
    #[error(transparent)]
    NonFinite(#[from] NonFiniteCell),
    /// A CSV row had a different number of cells than the header has columns.
    #[error("CSV data row {row} has {got} cells but the header has {expected} columns")]
    RowLength {
        /// Zero-based data row index (the header is not counted).
        row: usize,
        /// Number of cells in the row.
        got: usize,
        /// Number of header columns.
        expected: usize,
    },
    /// A CSV row type is not a struct of plain cells (numbers, text, options of them).
    #[error("CSV row type cannot be written: {0}")]
    RowType(String),
}

impl OutputError {
    /// Wraps an I/O error with the path it happened on.
    pub fn io(path: &Path, source: io::Error) -> Self {
        OutputError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// A NaN or infinite number offered for a CSV cell (we promise no NaN in output files).
#[derive(Debug, Clone, PartialEq, Error)]
#[error(
    "non-finite value {value} in CSV column `{column}`, data row {row} \
     (write unstable/undefined values as empty cells)"
)]
pub struct NonFiniteCell {
    /// Header name of the column.
    pub column: String,
    /// Zero-based data row index (the header is not counted).
    pub row: usize,
    /// The rejected value.
    pub value: f64,
}

/// Creates the parent directory of `path` (if it has a non-empty one); returns that directory.
fn create_parent(path: &Path) -> Result<&Path, OutputError> {
    if path.file_name().is_none() {
        return Err(OutputError::NotAFile {
            path: path.to_path_buf(),
        });
    }
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => {
            fs::create_dir_all(dir).map_err(|e| OutputError::io(path, e))?;
            Ok(dir)
        }
        _ => Ok(Path::new(".")),
    }
}

/// Checks, without writing anything, that [`write_atomic`] could write `path`: it names a file
/// that is not a directory, and its nearest existing ancestor is a directory in which a file can
/// be created (the missing directories in between would be created). Meant for checking every
/// output of a command before computing it.
pub fn check_writable(path: &Path) -> Result<(), OutputError> {
    if path.file_name().is_none() || path.is_dir() {
        return Err(OutputError::NotAFile {
            path: path.to_path_buf(),
        });
    }
    let mut dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    while !dir.exists() {
        match dir.parent() {
            Some(d) if !d.as_os_str().is_empty() => dir = d,
            _ => {
                dir = Path::new(".");
                break;
            }
        }
    }
    if !dir.is_dir() {
        return Err(OutputError::io(
            path,
            io::Error::other(format!("{} is not a directory", dir.display())),
        ));
    }
    // A probe file, removed when dropped: the one reliable test of write permission.
    tempfile::Builder::new()
        .prefix(".continuumnize-probe-")
        .tempfile_in(dir)
        .map(drop)
        .map_err(|e| {
            OutputError::io(
                path,
                io::Error::new(
                    e.kind(),
                    format!("cannot create a file in {}", dir.display()),
                ),
            )
        })
}

/// Flushes the directory entry of `path` to disk (best effort; not all platforms allow it).
fn sync_dir(dir: &Path) {
    #[cfg(unix)]
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
    #[cfg(not(unix))]
    let _ = dir;
}

/// Atomically replaces `path` with `bytes` (temp file in the same directory, fsync, rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Atomically replaces `path` with whatever the streaming writer `f` produces.
///
/// The writer is buffered; if `f` (or flushing, syncing or renaming) fails, the temporary file is
/// removed and the target is left untouched.
pub fn write_atomic_with(
    path: &Path,
    f: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), OutputError> {
    let dir = create_parent(path)?;
    // The temporary file is deleted when dropped, so every early return below cleans up.
    let mut builder = tempfile::Builder::new();
    builder.prefix(".continuumnize-");
    // tempfile creates files owner-only (0600); an output file gets the usual 0666 & umask.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let tmp = builder
        .tempfile_in(dir)
        .map_err(|e| OutputError::io(path, e))?;
    let tmp = (|| -> io::Result<tempfile::NamedTempFile> {
        let mut w = BufWriter::new(tmp);
        f(&mut w)?;
        let tmp = w.into_inner().map_err(|e| e.into_error())?;
        tmp.as_file().sync_all()?;
        Ok(tmp)
    })()
    .map_err(|e| OutputError::io(path, e))?;
    tmp.persist(path)
        .map_err(|e| OutputError::io(path, e.error))?;
    sync_dir(dir);
    Ok(())
}

/// One CSV cell: a number, a piece of text, or nothing.
#[derive(Debug, Clone, PartialEq)]
pub enum CsvValue {
    /// A finite number, printed with shortest round-trip precision.
    Number(f64),
    /// Text, quoted when it contains a comma, quote, or line break.
    Text(String),
    /// An empty cell (e.g. an unstable or undefined value).
    Empty,
}

impl CsvValue {
    /// A number cell, or an empty cell when `v` is not finite (for values that may be unstable).
    pub fn finite_or_empty(v: f64) -> Self {
        if v.is_finite() {
            CsvValue::Number(v)
        } else {
            CsvValue::Empty
        }
    }
}

impl From<f64> for CsvValue {
    fn from(v: f64) -> Self {
        CsvValue::Number(v)
    }
}
impl From<f32> for CsvValue {
    fn from(v: f32) -> Self {
        CsvValue::Number(f64::from(v))
    }
}
impl From<i32> for CsvValue {
    fn from(v: i32) -> Self {
        CsvValue::Number(f64::from(v))
    }
}
impl From<u32> for CsvValue {
    fn from(v: u32) -> Self {
        CsvValue::Number(f64::from(v))
    }
}
impl From<usize> for CsvValue {
    /// Exact for counts below 2^53.
    fn from(v: usize) -> Self {
        CsvValue::Number(v as f64)
    }
}
impl From<&str> for CsvValue {
    fn from(v: &str) -> Self {
        CsvValue::Text(v.to_string())
    }
}
impl From<String> for CsvValue {
    fn from(v: String) -> Self {
        CsvValue::Text(v)
    }
}
impl<T: Into<CsvValue>> From<Option<T>> for CsvValue {
    fn from(v: Option<T>) -> Self {
        v.map_or(CsvValue::Empty, Into::into)
    }
}

/// Formats one CSV record (with trailing `\n`); the `csv` crate quotes (RFC 4180) as needed.
fn csv_line<S: AsRef<[u8]>>(fields: impl IntoIterator<Item = S>) -> String {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .terminator(csv::Terminator::Any(b'\n'))
        .buffer_capacity(256)
        .from_writer(Vec::new());
    w.write_record(fields)
        .expect("writing CSV to memory cannot fail");
    let bytes = w.into_inner().expect("flushing CSV to memory cannot fail");
    String::from_utf8(bytes).expect("CSV of UTF-8 fields is UTF-8")
}

/// The one number format of every output file: the shortest text that reads back as exactly
/// `v`, positional for 1e-5 ≤ |v| < 1e16 (and 0), with an exponent otherwise (`8.338e-16`,
/// `1.5e20`): the rule of the JSON files (serde_json's shortest round-trip), so a number reads
/// alike in both. Non-finite values are written as Rust spells them.
pub fn number(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-5..1e16).contains(&a) || !v.is_finite() {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

/// The text of one cell, or the error naming `column` and `row` for a non-finite number.
fn cell_text(cell: &CsvValue, column: &str, row: usize) -> Result<String, OutputError> {
    match cell {
        CsvValue::Number(v) if v.is_finite() => Ok(number(*v)),
        CsvValue::Number(v) => Err(NonFiniteCell {
            column: column.to_string(),
            row,
            value: *v,
        }
        .into()),
        CsvValue::Text(s) => Ok(s.clone()),
        CsvValue::Empty => Ok(String::new()),
    }
}

/// Formats one CSV line (with trailing `\n`) from a header, checking length and finiteness.
fn format_row<H: AsRef<str>>(
    header: &[H],
    row_index: usize,
    cells: &[CsvValue],
) -> Result<String, OutputError> {
    if cells.len() != header.len() {
        return Err(OutputError::RowLength {
            row: row_index,
            got: cells.len(),
            expected: header.len(),
        });
    }
    let fields = cells
        .iter()
        .zip(header)
        .map(|(cell, column)| cell_text(cell, column.as_ref(), row_index))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(csv_line(&fields))
}

/// A CSV table of serde rows: the header is the field names of `R`, one line per pushed row,
/// written atomically with [`CsvRows::write`].
///
/// `R` must serialize as a struct whose fields are numbers, text, booleans or options of them
/// (`None` is an empty cell). Rename a field with `#[serde(rename = "...")]` for a column name
/// that is not an identifier.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvRows<R> {
    header: Vec<&'static str>,
    text: String,
    rows: usize,
    _row: PhantomData<fn(&R)>,
}

impl<R: serde::Serialize + Default> Default for CsvRows<R> {
    fn default() -> Self {
        Self::new()
    }
}

impl<R: serde::Serialize> CsvRows<R> {
    /// Starts a table whose header is the field names of `R` (read from `R::default()`, so an
    /// empty table still has its header).
    pub fn new() -> Self
    where
        R: Default,
    {
        let header = row::flatten(&R::default())
            .expect("a CSV row type serializes as a struct of plain cells")
            .into_iter()
            .map(|(name, _)| name)
            .collect::<Vec<_>>();
        CsvRows {
            text: csv_line(&header),
            header,
            rows: 0,
            _row: PhantomData,
        }
    }

    /// A table of every row of `rows`.
    pub fn from_rows(rows: impl IntoIterator<Item = R>) -> Result<Self, OutputError>
    where
        R: Default,
    {
        let mut t = Self::new();
        for r in rows {
            t.push(&r)?;
        }
        Ok(t)
    }

    /// Appends a row; errors (naming column and row) on a NaN/infinite number.
    pub fn push(&mut self, row: &R) -> Result<(), OutputError> {
        let cells = row::flatten(row)?;
        if cells.len() != self.header.len()
            || cells.iter().zip(&self.header).any(|((n, _), h)| n != h)
        {
            return Err(OutputError::RowLength {
                row: self.rows,
                got: cells.len(),
                expected: self.header.len(),
            });
        }
        let fields = cells
            .iter()
            .map(|(column, cell)| cell_text(cell, column, self.rows))
            .collect::<Result<Vec<_>, _>>()?;
        self.text.push_str(&csv_line(&fields));
        self.rows += 1;
        Ok(())
    }

    /// The column names (the field names of `R`).
    pub fn header(&self) -> &[&'static str] {
        &self.header
    }

    /// Number of data rows (header excluded).
    pub fn len(&self) -> usize {
        self.rows
    }

    /// True when no data rows have been added.
    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }

    /// The CSV text (header line plus rows, `\n`-terminated).
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// Atomically writes the table to `path`.
    pub fn write(&self, path: &Path) -> Result<(), OutputError> {
        write_atomic(path, self.text.as_bytes())
    }
}

impl<R> fmt::Display for CsvRows<R> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

/// An in-memory CSV table of positional cells, written atomically with [`Csv::write`].
///
/// Prefer [`CsvRows`] (the header from field names); this stays until the simulator's
/// recorders have moved to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Csv {
    header: Vec<String>,
    text: String,
    rows: usize,
}

impl Csv {
    /// Starts a table with the given column names.
    pub fn new(header: &[&str]) -> Self {
        let header: Vec<String> = header.iter().map(|s| s.to_string()).collect();
        let text = csv_line(&header);
        Csv {
            header,
            text,
            rows: 0,
        }
    }

    /// Appends a row; errors (naming column and row) on a NaN/infinite number or a wrong cell count.
    pub fn push_row(&mut self, cells: &[CsvValue]) -> Result<(), OutputError> {
        let line = format_row(&self.header, self.rows, cells)?;
        self.text.push_str(&line);
        self.rows += 1;
        Ok(())
    }

    /// Appends a row of values convertible to cells (e.g. `[1.0.into(), "a".into()]` or `f64`s).
    pub fn push<T: Into<CsvValue>>(
        &mut self,
        cells: impl IntoIterator<Item = T>,
    ) -> Result<(), OutputError> {
        let cells: Vec<CsvValue> = cells.into_iter().map(Into::into).collect();
        self.push_row(&cells)
    }

    /// The column names.
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// Number of data rows (header excluded).
    pub fn len(&self) -> usize {
        self.rows
    }

    /// True when no data rows have been added.
    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }

    /// The CSV text (header line plus rows, `\n`-terminated).
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// Atomically writes the table to `path`.
    pub fn write(&self, path: &Path) -> Result<(), OutputError> {
        write_atomic(path, self.text.as_bytes())
    }
}

impl fmt::Display for Csv {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use tempfile::TempDir;

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn atomic_write_creates_dirs_and_replaces() {
        let tmp = TempDir::new().unwrap();
        let dir = tmp.path();
        let path = dir.join("sub/deeper/out.txt");
        write_atomic(&path, b"first").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"first");
        write_atomic(&path, b"second, longer").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"second, longer");
        assert_eq!(
            entries(&dir.join("sub/deeper")),
            vec!["out.txt".to_string()]
        );
    }

    #[test]
    fn failing_writer_leaves_nothing_behind() {
        let tmp = TempDir::new().unwrap();
        let dir = tmp.path();
        let path = dir.join("out.csv");
        write_atomic(&path, b"old").unwrap();
        let err = write_atomic_with(&path, |w| {
            w.write_all(b"partial")?;
            Err(io::Error::other("boom"))
        })
        .unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("out.csv") && msg.contains("boom"), "{msg}");
        assert_eq!(fs::read(&path).unwrap(), b"old");
        assert_eq!(entries(dir), vec!["out.csv".to_string()]);

        // Same for a fresh target: nothing at all is left.
        let fresh = dir.join("fresh.csv");
        assert!(write_atomic_with(&fresh, |_| Err(io::Error::other("nope"))).is_err());
        assert_eq!(entries(dir), vec!["out.csv".to_string()]);
    }

    #[test]
    fn no_file_name_is_an_error() {
        assert!(matches!(
            write_atomic(Path::new("/"), b"x"),
            Err(OutputError::NotAFile { .. })
        ));
    }

    #[test]
    fn csv_escaping_and_numbers() {
        let mut csv = Csv::new(&["name", "omega, rad/s", "note"]);
        csv.push_row(&[CsvValue::from("p"), 0.1.into(), CsvValue::Empty])
            .unwrap();
        csv.push_row(&[
            "say \"hi\", twice".into(),
            (1.0 / 3.0).into(),
            "line\nbreak".into(),
        ])
        .unwrap();
        csv.push_row(&["plain".into(), 3.0.into(), Option::<f64>::None.into()])
            .unwrap();
        csv.push([1e-7, -2.5e20, 0.0]).unwrap();
        let expected = "name,\"omega, rad/s\",note\n\
                        p,0.1,\n\
                        \"say \"\"hi\"\", twice\",0.3333333333333333,\"line\nbreak\"\n\
                        plain,3,\n\
                        1e-7,-2.5e20,0\n";
        assert_eq!(csv.as_str(), expected);
        assert_eq!(csv.len(), 4);
        // Round trip of the printed numbers.
        let third: f64 = "0.3333333333333333".parse().unwrap();
        assert_eq!(third, 1.0 / 3.0);

        let tmp = TempDir::new().unwrap();
        let dir = tmp.path();
        let path = dir.join("t.csv");
        csv.write(&path).unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), expected);
    }

    #[test]
    fn csv_rejects_nan_naming_column_and_row() {
        let mut csv = Csv::new(&["k", "omega_p"]);
        csv.push([0.0, 1.0]).unwrap();
        let err = csv.push([0.5, f64::NAN]).unwrap_err();
        match &err {
            OutputError::NonFinite(c) => {
                assert_eq!(c.column, "omega_p");
                assert_eq!(c.row, 1);
            }
            other => panic!("unexpected {other:?}"),
        }
        let msg = err.to_string();
        assert!(msg.contains("omega_p") && msg.contains("row 1"), "{msg}");
        assert!(csv.push([f64::INFINITY, 0.0]).is_err());
        assert!(matches!(
            csv.push([1.0]),
            Err(OutputError::RowLength { .. })
        ));
        // Rejected rows are not added.
        assert_eq!(csv.len(), 1);
        assert_eq!(csv.as_str(), "k,omega_p\n0,1\n");
        assert_eq!(CsvValue::finite_or_empty(f64::NAN), CsvValue::Empty);
    }

    #[derive(Default, serde::Serialize)]
    struct Row<'a> {
        name: &'a str,
        #[serde(rename = "omega, rad/s")]
        omega: f64,
        note: Option<&'a str>,
        count: usize,
        maybe: Option<f64>,
    }

    #[test]
    fn csv_rows_header_from_fields_and_same_text_as_cells() {
        let mut rows = CsvRows::<Row>::new();
        assert_eq!(rows.as_str(), "name,\"omega, rad/s\",note,count,maybe\n");
        rows.push(&Row {
            name: "say \"hi\", twice",
            omega: 1.0 / 3.0,
            note: Some("line\nbreak"),
            count: 3,
            maybe: None,
        })
        .unwrap();
        rows.push(&Row {
            name: "p",
            omega: 1e-7,
            note: None,
            count: 0,
            maybe: Some(-2.5e20),
        })
        .unwrap();
        // The positional writer gives the same bytes for the same cells.
        let mut cells = Csv::new(&["name", "omega, rad/s", "note", "count", "maybe"]);
        cells
            .push_row(&[
                "say \"hi\", twice".into(),
                (1.0 / 3.0).into(),
                "line\nbreak".into(),
                3usize.into(),
                CsvValue::Empty,
            ])
            .unwrap();
        cells
            .push_row(&[
                "p".into(),
                1e-7.into(),
                CsvValue::Empty,
                0usize.into(),
                (-2.5e20).into(),
            ])
            .unwrap();
        assert_eq!(rows.as_str(), cells.as_str());
        assert_eq!(
            rows.as_str(),
            "name,\"omega, rad/s\",note,count,maybe\n\
             \"say \"\"hi\"\", twice\",0.3333333333333333,\"line\nbreak\",3,\n\
             p,1e-7,,0,-2.5e20\n"
        );
        assert_eq!(rows.len(), 2);
        assert_eq!(
            rows.header(),
            ["name", "omega, rad/s", "note", "count", "maybe"]
        );

        let tmp = TempDir::new().unwrap();
        let path = tmp.path().join("rows.csv");
        rows.write(&path).unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), rows.as_str());
    }

    #[test]
    fn csv_rows_reject_nan_naming_column_and_row() {
        let ok = Row {
            omega: 1.0,
            ..Row::default()
        };
        let mut rows = CsvRows::from_rows([ok]).unwrap();
        for bad in [
            Row {
                omega: f64::NAN,
                ..Row::default()
            },
            Row {
                maybe: Some(f64::INFINITY),
                ..Row::default()
            },
        ] {
            let before = rows.as_str().to_string();
            let err = rows.push(&bad).unwrap_err();
            let OutputError::NonFinite(c) = &err else {
                panic!("unexpected {err:?}");
            };
            assert_eq!(c.row, 1);
            assert!(c.column == "omega, rad/s" || c.column == "maybe", "{c:?}");
            assert!(err.to_string().contains("data row 1"), "{err}");
            assert_eq!(rows.as_str(), before, "a rejected row is not added");
        }
        assert_eq!(rows.len(), 1);
    }

    #[test]
    fn csv_rows_refuse_nested_values() {
        #[derive(Default, serde::Serialize)]
        struct Nested {
            v: Vec<f64>,
        }
        let err = row::flatten(&Nested { v: vec![1.0] }).unwrap_err();
        assert!(matches!(err, OutputError::RowType(_)), "{err}");
    }

    #[test]
    fn failed_write_leaves_no_temporary_file() {
        let tmp = TempDir::new().unwrap();
        let err = write_atomic_with(&tmp.path().join("x.csv"), |w| {
            w.write_all(b"half")?;
            Err(io::Error::other("stop"))
        })
        .unwrap_err();
        assert!(matches!(err, OutputError::Io { .. }));
        assert!(entries(tmp.path()).is_empty());
    }

    #[cfg(unix)]
    #[test]
    fn output_files_are_not_owner_only() {
        use std::os::unix::fs::PermissionsExt;
        let tmp = TempDir::new().unwrap();
        let path = tmp.path().join("p.txt");
        write_atomic(&path, b"x").unwrap();
        let mode = fs::metadata(&path).unwrap().permissions().mode();
        // 0666 & umask: readable by the group unless the umask forbids it; never exactly 0600
        // unless the umask is 077.
        let umask_allows_group_read = {
            let probe = tmp.path().join("probe");
            fs::write(&probe, b"").unwrap();
            fs::metadata(&probe).unwrap().permissions().mode() & 0o040 != 0
        };
        assert_eq!(mode & 0o040 != 0, umask_allows_group_read, "{mode:o}");
    }
}

#[cfg(test)]
mod number_tests {
    use super::number;

    #[test]
    fn shortest_round_trip_with_an_exponent_outside_1e_5_to_1e16() {
        for (v, text) in [
            (8.338e-16, "8.338e-16"),
            (1e-20, "1e-20"),
            (-2.5e-6, "-2.5e-6"),
            (2.5e-5, "0.000025"),
            (1e-5, "0.00001"),
            (0.0, "0"),
            (1.0, "1"),
            (4494.458186438029, "4494.458186438029"),
            (9.999e15, "9999000000000000"),
            (1e16, "1e16"),
            (1.5e308, "1.5e308"),
            (f64::MIN_POSITIVE, "2.2250738585072014e-308"),
        ] {
            assert_eq!(number(v), text);
            assert_eq!(number(v).parse::<f64>().unwrap().to_bits(), v.to_bits());
        }
        // JSON (serde_json) makes the same choice of exponent or not.
        for v in [
            8.338e-16, 1e-20, 1e-4, 1e-5, 9.9e-6, 3.5, 1e16, 9.9e15, 1.5e308, 2.5e-5,
        ] {
            let json = serde_json::to_string(&v).unwrap();
            assert_eq!(json.contains('e'), number(v).contains('e'), "{v}: {json}");
        }
    }
}
