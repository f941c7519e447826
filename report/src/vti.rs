//! VTK XML image data (`.vti`) for ParaView, written directly: cell data on a regular 2D grid,
//! Float64 arrays in appended raw binary (UInt64 block headers), and the time as `TimeValue`.

use continuumnize_formats::output::{OutputError, write_atomic_with};
use std::path::Path;

/// A 2D grid of cells with named Float64 arrays (row-major, row 0 at y0).
pub struct Image<'a> {
    /// Cells along x and y.
    pub cells: [usize; 2],
    /// Lower-left corner, m.
    pub origin: [f64; 2],
    /// Cell size, m.
    pub spacing: [f64; 2],
    /// Time, s.
    pub time: f64,
    /// (name, values) with nx·ny finite values each.
    pub arrays: Vec<(&'a str, &'a [f64])>,
}

/// Writes `img` to `path` atomically.
pub fn write(path: &Path, img: &Image<'_>) -> Result<(), OutputError> {
    let [nx, ny] = img.cells;
    write_atomic_with(path, |w| {
        writeln!(w, "<?xml version=\"1.0\"?>")?;
        writeln!(
            w,
            "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
        )?;
        writeln!(
            w,
            "  <ImageData WholeExtent=\"0 {nx} 0 {ny} 0 0\" Origin=\"{} {} 0\" Spacing=\"{} {} 1\">",
            img.origin[0], img.origin[1], img.spacing[0], img.spacing[1]
        )?;
        writeln!(w, "    <FieldData>")?;
        writeln!(
            w,
            "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>",
            img.time
        )?;
        writeln!(w, "    </FieldData>")?;
        writeln!(w, "    <Piece Extent=\"0 {nx} 0 {ny} 0 0\">")?;
        writeln!(w, "      <PointData/>")?;
        let first = img.arrays.first().map_or("", |a| a.0);
        writeln!(w, "      <CellData Scalars=\"{first}\">")?;
        let mut offset = 0usize;
        for (name, vals) in &img.arrays {
            writeln!(
                w,
                "        <DataArray type=\"Float64\" Name=\"{name}\" format=\"appended\" offset=\"{offset}\"/>"
            )?;
            offset += 8 + 8 * vals.len();
        }
        writeln!(w, "      </CellData>")?;
        writeln!(w, "    </Piece>")?;
        writeln!(w, "  </ImageData>")?;
        write!(w, "  <AppendedData encoding=\"raw\">\n   _")?;
        for (_, vals) in &img.arrays {
            w.write_all(&((8 * vals.len()) as u64).to_le_bytes())?;
            let mut buf = Vec::with_capacity(8 * vals.len());
            for v in vals.iter() {
                buf.extend_from_slice(&v.to_le_bytes());
            }
            w.write_all(&buf)?;
        }
        writeln!(w, "\n  </AppendedData>")?;
        writeln!(w, "</VTKFile>")
    })
}
