//! Output files that are never half-written, and a small CSV writer.
//!
//! Every file is first written to a temporary file in the target's directory, flushed to disk
//! (`fsync`) and then renamed over the target, so a reader sees either the old or the new file,
//! never a partial one. On any error the temporary file is removed.
//!
//! CSV numbers are written with Rust's `Display` for `f64`, which is the shortest string that
//! parses back to the identical value (never exponent notation). Non-finite numbers are
//! rejected: callers must map unstable or undefined values to [`CsvValue::Empty`].

use std::fmt;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use thiserror::Error;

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

static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// A fresh temporary path next to `path`; keeps `path`'s extension so format-sniffing encoders work.
pub fn temp_path_for(path: &Path) -> Result<PathBuf, OutputError> {
    let name = path.file_name().ok_or_else(|| OutputError::NotAFile {
        path: path.to_path_buf(),
    })?;
    let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}-{}", std::process::id(), n));
    if let Some(ext) = path.extension() {
        tmp_name.push(".");
        tmp_name.push(ext);
    }
    Ok(path.with_file_name(tmp_name))
}

/// Creates the parent directory of `path` (if it has a non-empty one).
fn create_parent(path: &Path) -> Result<(), OutputError> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => {
            fs::create_dir_all(dir).map_err(|e| OutputError::io(path, e))
        }
        _ => Ok(()),
    }
}

/// Flushes the directory entry of `path` to disk (best effort; not all platforms allow it).
fn sync_parent_dir(path: &Path) {
    #[cfg(unix)]
    {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
    }
    #[cfg(not(unix))]
    let _ = path;
}

/// Renames the finished, synced temporary file over the target.
fn commit(tmp: &Path, path: &Path) -> Result<(), OutputError> {
    fs::rename(tmp, path).map_err(|e| OutputError::io(path, e))?;
    sync_parent_dir(path);
    Ok(())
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
    create_parent(path)?;
    let tmp = temp_path_for(path)?;
    let file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .map_err(|e| OutputError::io(path, e))?;
    let result = (|| -> io::Result<()> {
        let mut w = BufWriter::new(file);
        f(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()
    })();
    match result {
        Ok(()) => commit(&tmp, path).inspect_err(|_| {
            let _ = fs::remove_file(&tmp);
        }),
        Err(e) => {
            let _ = fs::remove_file(&tmp);
            Err(OutputError::io(path, e))
        }
    }
}

/// Atomically replaces `path` with a file that `render` writes itself at the temporary path it is
/// given (for encoders that only write to paths; the temporary path keeps `path`'s extension).
///
/// On error from `render` (or a missing output) the temporary file is removed.
pub fn write_atomic_via_path<E: From<OutputError>>(
    path: &Path,
    render: impl FnOnce(&Path) -> Result<(), E>,
) -> Result<(), E> {
    create_parent(path)?;
    let tmp = temp_path_for(path)?;
    let cleanup = |tmp: &Path| {
        let _ = fs::remove_file(tmp);
    };
    if let Err(e) = render(&tmp) {
        cleanup(&tmp);
        return Err(e);
    }
    let synced = OpenOptions::new()
        .read(true)
        .write(true)
        .open(&tmp)
        .and_then(|f| f.sync_all());
    if let Err(e) = synced {
        cleanup(&tmp);
        return Err(OutputError::io(path, e).into());
    }
    commit(&tmp, path).map_err(|e| {
        cleanup(&tmp);
        E::from(e)
    })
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

/// Writes one CSV field (RFC 4180 quoting) to `out`.
fn push_text_field(out: &mut String, s: &str) {
    if s.contains([',', '"', '\n', '\r']) {
        out.push('"');
        for c in s.chars() {
            if c == '"' {
                out.push('"');
            }
            out.push(c);
        }
        out.push('"');
    } else {
        out.push_str(s);
    }
}

/// Formats one CSV line (with trailing `\n`) from a header, checking length and finiteness.
fn format_row(
    header: &[String],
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
    let mut line = String::new();
    for (i, (cell, column)) in cells.iter().zip(header).enumerate() {
        if i > 0 {
            line.push(',');
        }
        match cell {
            CsvValue::Number(v) if v.is_finite() => {
                use fmt::Write as _;
                let _ = write!(line, "{v}");
            }
            CsvValue::Number(v) => {
                return Err(NonFiniteCell {
                    column: column.clone(),
                    row: row_index,
                    value: *v,
                }
                .into());
            }
            CsvValue::Text(s) => push_text_field(&mut line, s),
            CsvValue::Empty => {}
        }
    }
    line.push('\n');
    Ok(line)
}

/// Formats the header line (with trailing `\n`).
fn format_header(header: &[String]) -> String {
    let mut line = String::new();
    for (i, h) in header.iter().enumerate() {
        if i > 0 {
            line.push(',');
        }
        push_text_field(&mut line, h);
    }
    line.push('\n');
    line
}

/// An in-memory CSV table: a header and validated rows, written atomically with [`Csv::write`].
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
        let text = format_header(&header);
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

/// A streaming CSV writer over any `Write` (use inside [`write_atomic_with`] for large tables).
///
/// A rejected row (non-finite number, wrong length) is an `io::Error` of kind `InvalidData`
/// whose inner error is the [`OutputError`] naming the column and row; nothing of that row is
/// written.
pub struct CsvStream<'w> {
    out: &'w mut dyn Write,
    header: Vec<String>,
    rows: usize,
}

impl<'w> CsvStream<'w> {
    /// Writes the header line and returns the stream.
    pub fn new(out: &'w mut dyn Write, header: &[&str]) -> io::Result<Self> {
        let header: Vec<String> = header.iter().map(|s| s.to_string()).collect();
        out.write_all(format_header(&header).as_bytes())?;
        Ok(CsvStream {
            out,
            header,
            rows: 0,
        })
    }

    /// Writes one row, rejecting non-finite numbers and wrong cell counts.
    pub fn row(&mut self, cells: &[CsvValue]) -> io::Result<()> {
        let line = format_row(&self.header, self.rows, cells)
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))?;
        self.out.write_all(line.as_bytes())?;
        self.rows += 1;
        Ok(())
    }

    /// Number of data rows written so far.
    pub fn rows_written(&self) -> usize {
        self.rows
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh empty directory under the system temp dir.
    fn temp_dir(tag: &str) -> PathBuf {
        let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!(
            "continuumnize-output-{tag}-{}-{n}",
            std::process::id()
        ));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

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
        let dir = temp_dir("replace");
        let path = dir.join("sub/deeper/out.txt");
        write_atomic(&path, b"first").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"first");
        write_atomic(&path, b"second, longer").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"second, longer");
        assert_eq!(
            entries(&dir.join("sub/deeper")),
            vec!["out.txt".to_string()]
        );
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn failing_writer_leaves_nothing_behind() {
        let dir = temp_dir("failing");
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
        assert_eq!(entries(&dir), vec!["out.csv".to_string()]);

        // Same for a fresh target: nothing at all is left.
        let fresh = dir.join("fresh.csv");
        assert!(write_atomic_with(&fresh, |_| Err(io::Error::other("nope"))).is_err());
        assert_eq!(entries(&dir), vec!["out.csv".to_string()]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn via_path_keeps_extension_and_cleans_up() {
        let dir = temp_dir("viapath");
        let path = dir.join("pic.png");
        write_atomic_via_path(&path, |tmp| {
            assert_eq!(tmp.extension().unwrap(), "png");
            assert_eq!(tmp.parent(), path.parent());
            fs::write(tmp, b"data").map_err(|e| OutputError::io(tmp, e))
        })
        .unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"data");
        let r: Result<(), OutputError> = write_atomic_via_path(&path, |tmp| {
            fs::write(tmp, b"junk").unwrap();
            Err(OutputError::NotAFile {
                path: tmp.to_path_buf(),
            })
        });
        assert!(r.is_err());
        assert_eq!(fs::read(&path).unwrap(), b"data");
        assert_eq!(entries(&dir), vec!["pic.png".to_string()]);
        fs::remove_dir_all(&dir).unwrap();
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
                        0.0000001,-250000000000000000000,0\n";
        assert_eq!(csv.as_str(), expected);
        assert_eq!(csv.len(), 4);
        // Round trip of the printed numbers.
        let third: f64 = "0.3333333333333333".parse().unwrap();
        assert_eq!(third, 1.0 / 3.0);

        let dir = temp_dir("csv");
        let path = dir.join("t.csv");
        csv.write(&path).unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), expected);
        fs::remove_dir_all(&dir).unwrap();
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

    #[test]
    fn csv_stream_rejects_nan_and_leaves_no_file() {
        let dir = temp_dir("stream");
        let path = dir.join("s.csv");
        write_atomic_with(&path, |w| {
            let mut s = CsvStream::new(w, &["t", "E"])?;
            s.row(&[0.0.into(), 1.0.into()])?;
            s.row(&[0.5.into(), CsvValue::Empty])?;
            Ok(())
        })
        .unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "t,E\n0,1\n0.5,\n");

        let bad = dir.join("bad.csv");
        let err = write_atomic_with(&bad, |w| {
            let mut s = CsvStream::new(w, &["t", "E"])?;
            s.row(&[0.0.into(), f64::NAN.into()])
        })
        .unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("bad.csv") && msg.contains("`E`") && msg.contains("row 0"),
            "{msg}"
        );
        assert_eq!(entries(&dir), vec!["s.csv".to_string()]);
        fs::remove_dir_all(&dir).unwrap();
    }
}
