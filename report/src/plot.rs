//! Pictures without system libraries: line plots and colour maps as PNG or SVG.
//!
//! Text is rendered with a bundled DejaVu Sans (registered once with plotters' `ab_glyph`
//! font backend), so no fontconfig/freetype is needed. The output format follows the file
//! extension (`.png` or `.svg`); files are always written atomically (see [`continuumnize_formats::output`]).
//!
//! * [`line_plot`]: dispersion curves ω(ξa), energy vs time, log–log Pareto fronts. Non-finite
//!   points (and non-positive ones on log axes) break a line; segments leaving the axis range
//!   are clipped exactly at the frame.
//! * [`color_map`]: a field snapshot or a spectrum on a regular grid, viridis colours, a colour
//!   bar, and overlay curves (predicted wave fronts, model dispersion curves).
//! * [`line_panels`]: several line plots side by side in one figure.
//!
//! On PNG, curves and markers are rasterised anti-aliased by `plot/raster.rs` (plotters' bitmap backend
//! draws thick lines as runs of dots); a series denser than the pixel columns it spans is drawn
//! as its per-column min–max envelope. Legends go in an empty spot of the frame found from the
//! curves' pixels, or outside it (colour maps: always outside). With `equal_aspect` both axes
//! get the same pixels per unit.

mod raster;
#[cfg(test)]
mod tests;

pub use raster::Marker;

use std::path::{Path, PathBuf};
use std::sync::Once;
use std::sync::atomic::{AtomicBool, Ordering};

use plotters::backend::DrawingBackend;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::element::{DashedPathElement, DottedPathElement};
use plotters::prelude::*;
use plotters::style::FontStyle;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use thiserror::Error;

use continuumnize_formats::output::{self, OutputError};
use continuumnize_runtime::label::Label;

/// The bundled font (DejaVu Sans 2.37; licence in `runtime/assets/DejaVuSans-LICENSE.txt`).
const FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
/// The family name the bundled font is registered under.
const FONT: &str = "sans-serif";

/// Colour of the p (pressure/longitudinal) branch.
pub const P_COLOR: (u8, u8, u8) = (214, 39, 40);
/// Colour of the s (shear) branch.
pub const S_COLOR: (u8, u8, u8) = (44, 160, 44);
/// Colour of the r (rotational) branch: a gold that stays readable on white.
pub const R_COLOR: (u8, u8, u8) = (214, 160, 0);
/// Blue, for an extra branch or a second model.
pub const BLUE: (u8, u8, u8) = (31, 119, 180);
/// Purple, for an extra branch or model.
pub const PURPLE: (u8, u8, u8) = (148, 103, 189);
/// Brown, for an extra branch or model.
pub const BROWN: (u8, u8, u8) = (140, 86, 75);
/// Cyan, for an extra branch or model.
pub const CYAN: (u8, u8, u8) = (23, 190, 207);
/// Pink, for an extra branch or model.
pub const PINK: (u8, u8, u8) = (227, 119, 194);
/// Grey, for reference curves.
pub const GREY: (u8, u8, u8) = (110, 110, 110);
/// Black, for reference curves.
pub const BLACK_COLOR: (u8, u8, u8) = (0, 0, 0);
/// White, for overlays on a dark colour map.
pub const WHITE_COLOR: (u8, u8, u8) = (255, 255, 255);
/// Colours for series beyond p/s/r, in order of use.
pub const PALETTE: [(u8, u8, u8); 8] = [
    BLUE,
    PURPLE,
    BROWN,
    CYAN,
    PINK,
    GREY,
    (255, 127, 14),
    BLACK_COLOR,
];
/// Colour of colour-map cells whose value is NaN or infinite.
pub const NAN_COLOR: (u8, u8, u8) = (150, 150, 150);

/// Errors from plotting, each naming the output file and the cause.
#[derive(Debug, Error)]
pub enum PlotError {
    /// The file extension is neither `.png` nor `.svg`.
    #[error("cannot plot to {}: unsupported file extension (use .png or .svg)", path.display())]
    UnsupportedFormat {
        /// The requested output file.
        path: PathBuf,
    },
    /// The plot description is inconsistent (sizes, ranges, value count).
    #[error("cannot plot to {}: {message}", path.display())]
    InvalidInput {
        /// The requested output file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The bundled font could not be parsed (should never happen).
    #[error("cannot plot to {}: the bundled font could not be loaded", path.display())]
    Font {
        /// The requested output file.
        path: PathBuf,
    },
    /// plotters failed while drawing or encoding.
    #[error("cannot plot to {}: drawing failed: {message}", path.display())]
    Render {
        /// The requested output file.
        path: PathBuf,
        /// The drawing backend's message.
        message: String,
    },
    /// Writing the file failed.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LineStyle {
    /// A continuous line.
    #[default]
    Solid,
    /// A dashed line.
    Dashed,
    /// A dotted line.
    Dotted,
    /// Markers only, no line.
    Points,
    /// Long dashes and dots alternating.
    DashDot,
    /// Long dashes with short gaps.
    LongDash,
}

/// One curve (or point set) of a plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text; empty = not in the legend.
    pub label: String,
    /// RGB colour.
    pub color: (u8, u8, u8),
    /// Line or marker style.
    pub style: LineStyle,
    /// Data points `(x, y)`; non-finite points break the line.
    pub points: Vec<(f64, f64)>,
    /// Line width relative to the default stroke (1 = default; ISC reference lines are thinner).
    pub width: f64,
    /// Marker shape: at every point for [`LineStyle::Points`], else at `marker_points`.
    pub marker: Option<Marker>,
    /// Where markers go on a line series (data coordinates); also drawn in the legend sample.
    pub marker_points: Vec<(f64, f64)>,
}

impl Series {
    /// A series from its parts.
    pub fn new(
        label: impl Into<String>,
        color: (u8, u8, u8),
        style: LineStyle,
        points: Vec<(f64, f64)>,
    ) -> Self {
        Series {
            label: label.into(),
            color,
            style,
            points,
            width: 1.0,
            marker: None,
            marker_points: Vec::new(),
        }
    }

    /// The same series with a line width relative to the default.
    pub fn with_width(mut self, width: f64) -> Self {
        self.width = width;
        self
    }

    /// The same series with markers of `shape` at `at` (for [`LineStyle::Points`]: the shape of
    /// its point markers; `at` may then be empty).
    pub fn with_markers(mut self, shape: Marker, at: Vec<(f64, f64)>) -> Self {
        self.marker = Some(shape);
        self.marker_points = at;
        self
    }

    /// A legend-only entry: a sample of this style, no data.
    pub fn legend_only(label: impl Into<String>, color: (u8, u8, u8), style: LineStyle) -> Self {
        Series::new(label, color, style, Vec::new())
    }
}

/// A text label at a data point, placed beside it where it overlaps no other label.
#[derive(Debug, Clone, PartialEq)]
pub struct Annotation {
    /// The point labelled (data coordinates).
    pub at: (f64, f64),
    /// The text.
    pub text: String,
}

/// A 2-D line plot (several series, optional log axes).
#[derive(Debug, Clone, PartialEq)]
pub struct LinePlot {
    /// Title above the plot (empty = none).
    pub title: String,
    /// Horizontal axis label.
    pub x_label: String,
    /// Vertical axis label.
    pub y_label: String,
    /// The curves, drawn in order.
    pub series: Vec<Series>,
    /// Horizontal range; `None` = fit the finite data.
    pub x_range: Option<(f64, f64)>,
    /// Vertical range; `None` = fit the finite data (with a small margin).
    pub y_range: Option<(f64, f64)>,
    /// Logarithmic horizontal axis.
    pub log_x: bool,
    /// Logarithmic vertical axis.
    pub log_y: bool,
    /// Same pixels per unit on both axes (both axes lengths, or both velocities).
    pub equal_aspect: bool,
    /// Text labels beside data points.
    pub annotations: Vec<Annotation>,
    /// Image size in pixels (width, height).
    pub size: (u32, u32),
}

impl Default for LinePlot {
    /// An empty 1000×650 linear plot.
    fn default() -> Self {
        LinePlot {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            series: Vec::new(),
            x_range: None,
            y_range: None,
            log_x: false,
            log_y: false,
            equal_aspect: false,
            annotations: Vec::new(),
            size: (1000, 650),
        }
    }
}

/// A colour map of values on a regular grid, with a colour bar and overlay curves.
#[derive(Debug, Clone, PartialEq)]
pub struct ColorMap {
    /// Title above the plot (empty = none).
    pub title: String,
    /// Horizontal axis label.
    pub x_label: String,
    /// Vertical axis label.
    pub y_label: String,
    /// Number of cells along x.
    pub nx: usize,
    /// Number of cells along y.
    pub ny: usize,
    /// Row-major values: `ny` rows of `nx`, row 0 at the bottom (y min); NaN = grey cell.
    pub values: Vec<f64>,
    /// x extent covered by the cells (cell `i` spans `[x0 + i·dx, x0 + (i+1)·dx]`).
    pub x_range: (f64, f64),
    /// y extent covered by the cells.
    pub y_range: (f64, f64),
    /// Colour-scale range; `None` = finite data range (log: positive, at most 6 decades). Outside = clamped.
    pub value_range: Option<(f64, f64)>,
    /// Logarithmic colour scale (non-positive values count as below range).
    pub log_scale: bool,
    /// Label of the colour bar.
    pub colorbar_label: String,
    /// Curves drawn over the map (clipped to the axes).
    pub overlays: Vec<Series>,
    /// Same pixels per unit on both axes (a field over a domain: not stretched).
    pub equal_aspect: bool,
    /// Image size in pixels (width, height).
    pub size: (u32, u32),
}

impl Default for ColorMap {
    /// An empty 1000×650 map over the unit square.
    fn default() -> Self {
        ColorMap {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            nx: 0,
            ny: 0,
            values: Vec::new(),
            x_range: (0.0, 1.0),
            y_range: (0.0, 1.0),
            value_range: None,
            log_scale: false,
            colorbar_label: String::new(),
            overlays: Vec::new(),
            equal_aspect: false,
            size: (1000, 650),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Colour scale

/// Viridis (matplotlib, CC0) sampled at table indices 0, 16, …, 240, 255 of its 256 entries.
const VIRIDIS: [(u8, [f32; 3]); 17] = [
    (0, [0.267004, 0.004874, 0.329415]),
    (16, [0.282327, 0.094955, 0.417331]),
    (32, [0.278826, 0.175490, 0.483397]),
    (48, [0.258965, 0.251537, 0.524736]),
    (64, [0.229739, 0.322361, 0.545706]),
    (80, [0.199430, 0.387607, 0.554642]),
    (96, [0.172719, 0.448791, 0.557885]),
    (112, [0.149039, 0.508051, 0.557250]),
    (128, [0.127568, 0.566949, 0.550556]),
    (144, [0.120638, 0.625828, 0.533488]),
    (160, [0.157851, 0.683765, 0.501686]),
    (176, [0.246070, 0.738910, 0.452024]),
    (192, [0.369214, 0.788888, 0.382914]),
    (208, [0.515992, 0.831158, 0.294279]),
    (224, [0.678489, 0.863742, 0.189503]),
    (240, [0.845561, 0.887322, 0.099702]),
    (255, [0.993248, 0.906157, 0.143936]),
];

/// The viridis colour at `t ∈ [0, 1]` (clamped; NaN gives the low end).
pub fn viridis(t: f64) -> (u8, u8, u8) {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) } * 255.0;
    let k = VIRIDIS
        .iter()
        .position(|&(i, _)| f64::from(i) >= t)
        .unwrap_or(VIRIDIS.len() - 1)
        .max(1);
    let (i0, c0) = VIRIDIS[k - 1];
    let (i1, c1) = VIRIDIS[k];
    let f = ((t - f64::from(i0)) / f64::from(i1 - i0)).clamp(0.0, 1.0) as f32;
    let ch = |j: usize| {
        ((c0[j] + (c1[j] - c0[j]) * f) * 255.0)
            .round()
            .clamp(0.0, 255.0) as u8
    };
    (ch(0), ch(1), ch(2))
}

/// Maps a value to its colour-map colour for a `(lo, hi)` scale (clamped; NaN → [`NAN_COLOR`]).
fn value_color(v: f64, lo: f64, hi: f64, log: bool) -> (u8, u8, u8) {
    if !v.is_finite() {
        return NAN_COLOR;
    }
    let t = if log {
        if v <= 0.0 {
            0.0
        } else {
            (v.ln() - lo.ln()) / (hi.ln() - lo.ln())
        }
    } else {
        (v - lo) / (hi - lo)
    };
    viridis(t)
}

// ---------------------------------------------------------------------------------------------
// Font, formats, rendering plumbing

static FONT_ONCE: Once = Once::new();
static FONT_OK: AtomicBool = AtomicBool::new(false);

/// Registers the bundled font with plotters (once per process).
fn ensure_font(path: &Path) -> Result<(), PlotError> {
    FONT_ONCE.call_once(|| {
        let ok = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok();
        FONT_OK.store(ok, Ordering::SeqCst);
    });
    if FONT_OK.load(Ordering::SeqCst) {
        Ok(())
    } else {
        Err(PlotError::Font {
            path: path.to_path_buf(),
        })
    }
}

/// Output file formats.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Format {
    Png,
    Svg,
}

/// The format named by `path`'s extension (case-insensitive).
fn format_of(path: &Path) -> Result<Format, PlotError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("png") => Ok(Format::Png),
        Some("svg") => Ok(Format::Svg),
        _ => Err(PlotError::UnsupportedFormat {
            path: path.to_path_buf(),
        }),
    }
}

/// Checks, before anything is computed, that a figure can be written to `path`: a known
/// extension (`.png` or `.svg`) and a writable place (see
/// [`continuumnize_formats::output::check_writable`]).
pub fn check_path(path: &Path) -> Result<(), PlotError> {
    format_of(path)?;
    output::check_writable(path)?;
    Ok(())
}

/// A drawing failure, carried as text out of the backend-generic code.
struct RenderErr(String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for RenderErr {
    /// Our own words for plotters' errors: their `Display` forms print Rust `Debug` text (the
    /// bitmap backend's error is shown as `ImageError(IoError(Os { … }))`), which no message
    /// of ours may show. Files are written by us, not by plotters, so these are drawing faults.
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        use plotters::drawing::DrawingAreaErrorKind as K;
        RenderErr(
            match e {
                K::BackendError(_) => "the drawing backend failed (pixels or text)",
                K::SharingError => "the drawing area was in use",
                K::LayoutError => "the figure's layout is invalid",
            }
            .to_string(),
        )
    }
}

/// Something that paints itself onto a drawing area of any backend.
trait Painter {
    /// Paints onto `root`; `svg` tells whether the backend is the SVG one.
    fn paint<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        svg: bool,
    ) -> Result<(), RenderErr>;
}

/// Renders `painter` to an SVG string.
fn render_svg(size: (u32, u32), painter: &impl Painter) -> Result<String, RenderErr> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, size).into_drawing_area();
        painter.paint(&root, true)?;
        root.present()?;
    }
    Ok(s)
}

/// Renders `painter` into an RGB buffer and encodes it as PNG bytes.
fn render_png(size: (u32, u32), painter: &impl Painter) -> Result<Vec<u8>, RenderErr> {
    let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        painter.paint(&root, false)?;
        root.present()?;
    }
    encode_png(size.0, size.1, &rgb)
}

/// Encodes an RGB buffer (rows top to bottom) as PNG bytes, as plotters' file backend would.
fn encode_png(w: u32, h: u32, rgb: &[u8]) -> Result<Vec<u8>, RenderErr> {
    use image::ImageEncoder as _;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(rgb, w, h, image::ColorType::Rgb8)
        .map_err(|e| RenderErr(e.to_string()))?;
    Ok(png)
}

/// Renders `painter` to `path` in `format`, atomically.
fn render_to(
    path: &Path,
    format: Format,
    size: (u32, u32),
    painter: &impl Painter,
) -> Result<(), PlotError> {
    let render_err = |e: RenderErr| PlotError::Render {
        path: path.to_path_buf(),
        message: e.0,
    };
    match format {
        Format::Png => {
            let png = render_png(size, painter).map_err(render_err)?;
            Ok(output::write_atomic(path, &png)?)
        }
        Format::Svg => {
            let svg = render_svg(size, painter).map_err(render_err)?;
            Ok(output::write_atomic(path, svg.as_bytes())?)
        }
    }
}

/// The colour of a label: p red, s green, r yellow (gold), f blue, t purple, o brown.
pub fn label_color(l: Label) -> (u8, u8, u8) {
    match l {
        Label::P => P_COLOR,
        Label::S => S_COLOR,
        Label::R => R_COLOR,
        Label::F => BLUE,
        Label::T => PURPLE,
        Label::O => BROWN,
    }
}

/// Checks the image size.
fn check_size(path: &Path, size: (u32, u32)) -> Result<(), PlotError> {
    let (w, h) = size;
    if !(200..=16384).contains(&w) || !(150..=16384).contains(&h) {
        return Err(invalid(
            path,
            format!("image size {w}×{h} px is outside 200…16384 × 150…16384"),
        ));
    }
    Ok(())
}

/// Shorthand for an [`PlotError::InvalidInput`].
fn invalid(path: &Path, message: String) -> PlotError {
    PlotError::InvalidInput {
        path: path.to_path_buf(),
        message,
    }
}

/// Sizes of fonts, lines and markers for a given image size.
#[derive(Clone, Copy)]
struct Metrics {
    scale: f64,
}

impl Metrics {
    fn new(size: (u32, u32)) -> Self {
        Metrics {
            scale: (f64::from(size.0.min(size.1)) / 620.0).clamp(0.6, 4.0),
        }
    }
    fn px(&self, v: f64) -> i32 {
        (v * self.scale).round().max(1.0) as i32
    }
    fn font(&self, pt: f64) -> TextStyle<'static> {
        (FONT, pt * self.scale).into_font().color(&BLACK)
    }
    fn title(&self) -> TextStyle<'static> {
        self.font(24.0)
    }
    fn desc(&self) -> TextStyle<'static> {
        self.font(19.0)
    }
    fn tick(&self) -> TextStyle<'static> {
        self.font(16.0)
    }
    fn legend(&self) -> TextStyle<'static> {
        self.font(16.0)
    }
    fn annotation(&self) -> TextStyle<'static> {
        self.font(14.0)
    }
}

// ---------------------------------------------------------------------------------------------
// Axes: ranges, ticks, transforms

/// One axis: linear or logarithmic over `(lo, hi)`, `lo < hi` (and `lo > 0` for log).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Axis {
    Lin(f64, f64),
    Log(f64, f64),
}

impl Axis {
    fn bounds(&self) -> (f64, f64) {
        match *self {
            Axis::Lin(a, b) | Axis::Log(a, b) => (a, b),
        }
    }
    /// Into the space where the axis is linear; `None` for values the axis cannot show.
    fn fwd(&self, v: f64) -> Option<f64> {
        match self {
            Axis::Lin(..) => v.is_finite().then_some(v),
            Axis::Log(..) => (v.is_finite() && v > 0.0).then(|| v.ln()),
        }
    }
    fn inv(&self, t: f64) -> f64 {
        match self {
            Axis::Lin(..) => t,
            Axis::Log(..) => t.exp(),
        }
    }
    /// The axis bounds in linear space.
    fn t_bounds(&self) -> (f64, f64) {
        match *self {
            Axis::Lin(a, b) => (a, b),
            Axis::Log(a, b) => (a.ln(), b.ln()),
        }
    }
    /// Tick positions plotters will use for at most `n` labels.
    fn key_points(&self, n: usize) -> Vec<f64> {
        match *self {
            Axis::Lin(a, b) => RangedCoordf64::from(a..b).key_points(n),
            Axis::Log(a, b) => log_coord(a, b).key_points(n),
        }
    }
    /// A tick-label formatter suited to this axis with at most `n` labels.
    fn formatter(&self, n: usize) -> TickFormat {
        match *self {
            Axis::Log(..) => TickFormat::Log,
            Axis::Lin(a, b) => {
                let kp = self.key_points(n);
                let step = kp
                    .windows(2)
                    .map(|w| (w[1] - w[0]).abs())
                    .fold(f64::INFINITY, f64::min);
                let step = if step.is_finite() && step > 0.0 {
                    step
                } else {
                    (b - a).abs().max(f64::MIN_POSITIVE)
                };
                let max_abs = a.abs().max(b.abs());
                if max_abs >= 1e7 || (max_abs < 1e-3 && max_abs > 0.0) {
                    // Each label m×10ⁿ with 1 ≤ m < 10, as many digits as the step needs.
                    let e = max_abs.log10().floor();
                    let digits = (e - step.log10().floor()).clamp(0.0, 12.0) as usize;
                    TickFormat::Power {
                        digits,
                        zero: 1e-6 * step,
                    }
                } else {
                    TickFormat::Fixed {
                        decimals: decimals_for(step),
                        group: max_abs >= 1e4,
                    }
                }
            }
        }
    }
}

/// A log coordinate over `[a, b]`, widened by 1e-9 relative so that decade ends get their ticks
/// (plotters computes the first tick as `10^ceil(ln a / ln 10)`, which rounding can push a decade up).
fn log_coord(a: f64, b: f64) -> LogCoord<f64> {
    LogCoord::from((a * (1.0 - 1e-9)..b * (1.0 + 1e-9)).log_scale())
}

/// Decimal places needed to show multiples of `step` exactly (nice steps 1/2/5·10^k; capped).
fn decimals_for(step: f64) -> usize {
    let d = (-step.log10() - 1e-9).ceil();
    if d.is_finite() {
        d.clamp(0.0, 12.0) as usize
    } else {
        0
    }
}

/// How tick labels are printed: plain decimals (digits grouped in threes by a narrow space
/// when the axis reaches 10 000), m×10ⁿ for very large or small magnitudes, and on log axes
/// plain numbers between 0.001 and 10 000 and 10ⁿ / m×10ⁿ beyond — never "0.5e5".
#[derive(Clone, Copy, Debug)]
enum TickFormat {
    Fixed {
        decimals: usize,
        group: bool,
    },
    /// `zero`: magnitudes below it are round-off on a tick at 0.
    Power {
        digits: usize,
        zero: f64,
    },
    Log,
}

/// The minus sign of tick labels (U+2212, not a hyphen).
const MINUS: char = '\u{2212}';

impl TickFormat {
    fn format(&self, v: f64) -> String {
        let s = match *self {
            TickFormat::Fixed { decimals, group } => {
                let s = format!("{v:.decimals$}");
                if group { group_digits(&s) } else { s }
            }
            // On a linear axis "1×10ⁿ" keeps the column of labels aligned.
            TickFormat::Power { zero, .. } if v.abs() < zero => "0".to_string(),
            TickFormat::Power { digits, .. } => power_of_ten(v, digits, false),
            TickFormat::Log => {
                let a = v.abs();
                if (1e-3..1e4).contains(&a) {
                    format_significant(v, 3)
                } else if (1e4..1e5).contains(&a) {
                    group_digits(&format_significant(v, 3))
                } else {
                    power_of_ten(v, 2, true)
                }
            }
        };
        // "-0", "-0.00" → "0…"
        let s = if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
            s[1..].to_string()
        } else {
            s
        };
        s.replace('-', &MINUS.to_string())
    }
}

/// Groups the integer digits of a plain decimal in threes with a narrow no-break space.
fn group_digits(s: &str) -> String {
    let (sign, rest) = s.strip_prefix('-').map_or(("", s), |r| ("-", r));
    let (int, frac) = rest
        .split_once('.')
        .map_or((rest, None), |(i, f)| (i, Some(f)));
    if int.len() <= 3 || !int.bytes().all(|b| b.is_ascii_digit()) {
        return s.to_string();
    }
    let mut out = String::from(sign);
    for (i, c) in int.chars().enumerate() {
        if i > 0 && (int.len() - i) % 3 == 0 {
            out.push('\u{202F}');
        }
        out.push(c);
    }
    if let Some(f) = frac {
        out.push('.');
        out.push_str(f);
    }
    out
}

/// Superscript digits and minus for exponents.
fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '\u{207B}',
            '0' => '\u{2070}',
            '1' => '\u{00B9}',
            '2' => '\u{00B2}',
            '3' => '\u{00B3}',
            d => char::from_u32(0x2070 + d.to_digit(10).unwrap_or(0)).unwrap_or(d),
        })
        .collect()
}

/// `v` as m×10ⁿ with 1 ≤ |m| < 10 and at most `digits` decimals (trailing zeros dropped);
/// 10ⁿ alone when m = 1 and `bare_one`.
fn power_of_ten(v: f64, digits: usize, bare_one: bool) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 { "0".into() } else { format!("{v}") };
    }
    let mut e = v.abs().log10().floor() as i32;
    let mut m = v / 10f64.powi(e);
    let mut ms = format!("{m:.digits$}");
    if ms.trim_start_matches('-').starts_with("10") {
        e += 1;
        m = v / 10f64.powi(e);
        ms = format!("{m:.digits$}");
    }
    if ms.contains('.') {
        ms = ms.trim_end_matches('0').trim_end_matches('.').to_string();
    }
    match ms.as_str() {
        "1" if bare_one => format!("10{}", superscript(e)),
        "-1" if bare_one => format!("-10{}", superscript(e)),
        _ => format!("{ms}×10{}", superscript(e)),
    }
}

/// `v` with at most `sig` significant digits, trailing zeros removed; exponent form for very
/// small or large magnitudes (e.g. `0.02`, `150`, `1e-6`, `2.5e8`).
pub fn format_significant(v: f64, sig: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v == 0.0 {
            "0".to_string()
        } else {
            format!("{v}")
        };
    }
    let sig = sig.max(1);
    let e = v.abs().log10().floor() as i32;
    let trim = |s: String| -> String {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if (-3..5).contains(&e) {
        let decimals = (sig as i32 - 1 - e).max(0) as usize;
        trim(format!("{v:.decimals$}"))
    } else {
        let s = format!("{:.*e}", sig - 1, v);
        match s.split_once('e') {
            Some((m, x)) => format!("{}e{}", trim(m.to_string()), x),
            None => s,
        }
    }
}

/// The finite range of `vals` (positive only when `positive`), or `None`.
fn data_range(vals: impl Iterator<Item = f64>, positive: bool) -> Option<(f64, f64)> {
    let mut r: Option<(f64, f64)> = None;
    for v in vals {
        if !v.is_finite() || (positive && v <= 0.0) {
            continue;
        }
        r = Some(match r {
            None => (v, v),
            Some((a, b)) => (a.min(v), b.max(v)),
        });
    }
    r
}

/// Builds an axis from a requested range (validated) or from the data (padded / decade-snapped).
fn make_axis(
    path: &Path,
    which: &str,
    requested: Option<(f64, f64)>,
    data: Option<(f64, f64)>,
    log: bool,
    pad: bool,
) -> Result<Axis, PlotError> {
    if let Some((a, b)) = requested {
        if !(a.is_finite() && b.is_finite() && a < b) {
            return Err(invalid(
                path,
                format!("{which} range ({a}, {b}) must be finite and increasing"),
            ));
        }
        if log && a <= 0.0 {
            return Err(invalid(
                path,
                format!("{which} range ({a}, {b}) must be positive on a log axis"),
            ));
        }
        return Ok(if log {
            Axis::Log(a, b)
        } else {
            Axis::Lin(a, b)
        });
    }
    if log {
        let (a, b) = data.unwrap_or((1.0, 10.0));
        let (mut la, mut lb) = (a.log10().floor(), b.log10().ceil());
        if la == lb {
            la -= 1.0;
            lb += 1.0;
        }
        let (a, b) = (10f64.powf(la), 10f64.powf(lb));
        // Extreme data can overflow the decade snap; fall back to the raw range.
        if a > 0.0 && b.is_finite() {
            Ok(Axis::Log(a, b))
        } else {
            Ok(Axis::Log(f64::MIN_POSITIVE, f64::MAX))
        }
    } else {
        let (mut a, mut b) = data.unwrap_or((0.0, 1.0));
        if a == b {
            let d = if a == 0.0 { 1.0 } else { a.abs() * 0.1 };
            a -= d;
            b += d;
        } else if pad {
            let p = 0.05 * (b - a);
            let (a0, b0) = (a, b);
            a -= p;
            b += p;
            if a0 >= 0.0 && a < 0.0 {
                a = 0.0;
            }
            if b0 <= 0.0 && b > 0.0 {
                b = 0.0;
            }
        }
        if !(a.is_finite() && b.is_finite()) {
            return Err(invalid(
                path,
                format!("{which} data range is too large to plot"),
            ));
        }
        Ok(Axis::Lin(a, b))
    }
}

// ---------------------------------------------------------------------------------------------
// Series geometry: clipping and segmentation

/// A series prepared for drawing: polylines and isolated points, clipped, in data coordinates.
struct Prepared {
    lines: Vec<Vec<(f64, f64)>>,
    points: Vec<(f64, f64)>,
}

/// Liang–Barsky clip of segment `a`–`b` to `[x0,x1]×[y0,y1]`; endpoints kept bit-exact when inside.
fn clip(a: (f64, f64), b: (f64, f64), r: [f64; 4]) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - r[0]),
        (dx, r[1] - a.0),
        (-dy, a.1 - r[2]),
        (dy, r[3] - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                if t > t1 {
                    return None;
                }
                t0 = t0.max(t);
            } else {
                if t < t0 {
                    return None;
                }
                t1 = t1.min(t);
            }
        }
    }
    let at = |t: f64| {
        if t <= 0.0 {
            a
        } else if t >= 1.0 {
            b
        } else {
            (a.0 + t * dx, a.1 + t * dy)
        }
    };
    Some((at(t0), at(t1)))
}

/// [`prepare`] for every series, collecting all their sample positions into `samples`.
fn prepare_all(
    series: &[Series],
    xa: Axis,
    ya: Axis,
    samples: &mut Vec<(f64, f64)>,
) -> Vec<Prepared> {
    series
        .iter()
        .map(|s| prepare(&s.points, xa, ya, s.style == LineStyle::Points, samples))
        .collect()
}

/// Splits `points` at invalid values and clips to the axes; output in data coordinates.
/// Also returns normalised (0…1) sample positions for legend placement.
fn prepare(
    points: &[(f64, f64)],
    xa: Axis,
    ya: Axis,
    as_points: bool,
    samples: &mut Vec<(f64, f64)>,
) -> Prepared {
    let (tx0, tx1) = xa.t_bounds();
    let (ty0, ty1) = ya.t_bounds();
    let rect = [tx0, tx1, ty0, ty1];
    let inside = |p: (f64, f64)| p.0 >= tx0 && p.0 <= tx1 && p.1 >= ty0 && p.1 <= ty1;
    let t: Vec<Option<(f64, f64)>> = points
        .iter()
        .map(|&(x, y)| Some((xa.fwd(x)?, ya.fwd(y)?)))
        .collect();
    let to_data = |p: (f64, f64)| (xa.inv(p.0), ya.inv(p.1));
    let norm = |p: (f64, f64)| ((p.0 - tx0) / (tx1 - tx0), (p.1 - ty0) / (ty1 - ty0));
    let mut out = Prepared {
        lines: Vec::new(),
        points: Vec::new(),
    };

    if as_points {
        for p in t.iter().flatten().copied().filter(|&p| inside(p)) {
            samples.push(norm(p));
            out.points.push(to_data(p));
        }
        return out;
    }

    let mut cur: Vec<(f64, f64)> = Vec::new();
    let flush = |cur: &mut Vec<(f64, f64)>, out: &mut Prepared| {
        if cur.len() >= 2 {
            out.lines.push(cur.iter().copied().map(to_data).collect());
        }
        cur.clear();
    };
    for i in 0..t.len() {
        let Some(p) = t[i] else {
            flush(&mut cur, &mut out);
            continue;
        };
        let prev_ok = i > 0 && t[i - 1].is_some();
        let next_ok = i + 1 < t.len() && t[i + 1].is_some();
        if !prev_ok && !next_ok && inside(p) {
            samples.push(norm(p));
            out.points.push(to_data(p));
        }
        if !prev_ok {
            continue;
        }
        let a = t[i - 1].unwrap();
        match clip(a, p, rect) {
            Some((c, d)) => {
                if cur.last() != Some(&c) {
                    flush(&mut cur, &mut out);
                    cur.push(c);
                }
                cur.push(d);
                let (nc, nd) = (norm(c), norm(d));
                for k in 0..=4 {
                    let f = f64::from(k) / 4.0;
                    samples.push((nc.0 + f * (nd.0 - nc.0), nc.1 + f * (nd.1 - nc.1)));
                }
                if d != p {
                    flush(&mut cur, &mut out);
                }
            }
            None => flush(&mut cur, &mut out),
        }
    }
    flush(&mut cur, &mut out);
    out
}

/// Where a chart's axes land, in pixels of the area being painted.
#[derive(Clone, Copy, Debug)]
struct PxMap {
    xa: Axis,
    ya: Axis,
    /// Pixel x of the x axis's ends, pixel y of the y axis's bottom and top.
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    /// The plotting area `(x0, y0, x1, y1)`, exclusive ends.
    rect: (i64, i64, i64, i64),
}

impl PxMap {
    fn of<DB: DrawingBackend, X, Y>(
        chart: &ChartContext<'_, DB, Cartesian2d<X, Y>>,
        base: (i32, i32),
        xa: Axis,
        ya: Axis,
    ) -> Self
    where
        X: Ranged<ValueType = f64>,
        Y: Ranged<ValueType = f64>,
    {
        let (bx0, bx1) = xa.bounds();
        let (by0, by1) = ya.bounds();
        let lo = chart.backend_coord(&(bx0, by0));
        let hi = chart.backend_coord(&(bx1, by1));
        let (px, py) = chart.plotting_area().get_pixel_range();
        PxMap {
            xa,
            ya,
            x0: f64::from(lo.0 - base.0),
            x1: f64::from(hi.0 - base.0),
            y0: f64::from(lo.1 - base.1),
            y1: f64::from(hi.1 - base.1),
            rect: (
                i64::from(px.start - base.0),
                i64::from(py.start - base.1),
                i64::from(px.end - base.0),
                i64::from(py.end - base.1),
            ),
        }
    }

    /// A data point in continuous pixels (pixel centres at +0.5), `None` if the axis cannot show it.
    fn px(&self, p: (f64, f64)) -> Option<(f64, f64)> {
        let (tx0, tx1) = self.xa.t_bounds();
        let (ty0, ty1) = self.ya.t_bounds();
        let (tx, ty) = (self.xa.fwd(p.0)?, self.ya.fwd(p.1)?);
        Some((
            self.x0 + (tx - tx0) / (tx1 - tx0) * (self.x1 - self.x0) + 0.5,
            self.y0 + (ty - ty0) / (ty1 - ty0) * (self.y1 - self.y0) + 0.5,
        ))
    }

    /// Pixels per unit along x and y (in each axis's linear space).
    fn px_per_unit(&self) -> (f64, f64) {
        let (tx0, tx1) = self.xa.t_bounds();
        let (ty0, ty1) = self.ya.t_bounds();
        (
            (self.x1 - self.x0).abs() / (tx1 - tx0),
            (self.y1 - self.y0).abs() / (ty1 - ty0),
        )
    }

    /// Extra margins (left, right, top, bottom) that give both axes the same pixels per unit.
    fn equalising_margins(&self) -> (i32, i32, i32, i32) {
        let (sx, sy) = self.px_per_unit();
        let (w, h) = ((self.x1 - self.x0).abs(), (self.y1 - self.y0).abs());
        if !(sx > 0.0 && sy > 0.0) {
            return (0, 0, 0, 0);
        }
        if sx > sy {
            let cut = (w - w * sy / sx).round() as i32;
            (cut / 2, cut - cut / 2, 0, 0)
        } else {
            let cut = (h - h * sx / sy).round() as i32;
            (0, 0, cut / 2, cut - cut / 2)
        }
    }
}

/// Width and dash pattern (px) of a line style; `None` for markers only.
fn pen(s: &Series, m: Metrics) -> Option<(f64, Vec<f64>)> {
    let k = m.scale;
    let w = 2.2 * k * s.width;
    Some(match s.style {
        LineStyle::Solid => (w, Vec::new()),
        LineStyle::Dashed => (w, vec![9.0 * k, 6.0 * k]),
        LineStyle::LongDash => (w, vec![20.0 * k, 5.0 * k]),
        LineStyle::DashDot => (w, vec![11.0 * k, 4.5 * k, 0.0, 4.5 * k]),
        LineStyle::Dotted => (1.35 * w, vec![0.0, 6.5 * k]),
        LineStyle::Points => return None,
    })
}

/// Radius (px) of a point marker and of a line's marker.
fn marker_radius(s: &Series, m: Metrics) -> f64 {
    if s.style == LineStyle::Points {
        3.5 * m.scale * s.width.max(0.5)
    } else {
        4.2 * m.scale
    }
}

/// Rasterises one prepared series into `canvas` (coverage of this series only).
fn rasterise(canvas: &mut raster::Canvas, s: &Series, p: &Prepared, map: &PxMap, m: Metrics) {
    let r = marker_radius(s, m);
    match pen(s, m) {
        Some((width, dash)) => {
            for line in &p.lines {
                let px: Vec<(f64, f64)> = line.iter().filter_map(|&q| map.px(q)).collect();
                canvas.polyline(&raster::column_envelope(&px), width, &dash);
            }
            for q in p.points.iter().filter_map(|&q| map.px(q)) {
                canvas.marker(q, Marker::Circle, 0.6 * width + 0.6);
            }
            if let Some(shape) = s.marker {
                for q in s.marker_points.iter().filter_map(|&q| map.px(q)) {
                    canvas.marker(q, shape, r);
                }
            }
        }
        None => {
            let shape = s.marker.unwrap_or(Marker::Circle);
            for q in p.points.iter().filter_map(|&q| map.px(q)) {
                canvas.marker(q, shape, r);
            }
        }
    }
}

/// Paints the canvas's current shape onto `area` in `color`.
fn paint_coverage<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    canvas: &mut raster::Canvas,
    color: (u8, u8, u8),
) -> Result<(), RenderErr> {
    let c = RGBColor(color.0, color.1, color.2);
    let mut err = None;
    canvas.drain(|x, y, cov| {
        if err.is_none()
            && let Err(e) = area.draw_pixel((x, y), &c.mix(f64::from(cov)))
        {
            err = Some(RenderErr::from(e));
        }
    });
    err.map_or(Ok(()), Err)
}

/// Draws prepared series as vectors (SVG), where anti-aliasing is the viewer's job.
fn draw_series_vector<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    series: &[Series],
    prepared: &[Prepared],
    m: Metrics,
) -> Result<(), RenderErr>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    for (s, p) in series.iter().zip(prepared) {
        let color = RGBColor(s.color.0, s.color.1, s.color.2);
        let line = color.stroke_width(((2.2 * m.scale * s.width).round() as u32).max(1));
        let r = marker_radius(s, m).round() as i32;
        match pen(s, m) {
            None => {
                chart.draw_series(p.points.iter().map(|&q| Circle::new(q, r, color.filled())))?;
            }
            Some((_, dash)) if dash.is_empty() => {
                chart.draw_series(p.lines.iter().map(|l| PathElement::new(l.clone(), line)))?;
            }
            Some((_, dash)) if dash[0] == 0.0 => {
                let gap = dash[1].round() as i32;
                chart.draw_series(p.lines.iter().map(|l| {
                    DottedPathElement::new(l.clone(), 0, gap, move |c| {
                        Circle::new(c, m.px(2.0), color.filled())
                    })
                }))?;
            }
            Some((_, dash)) => {
                let (on, off) = (dash[0].round() as u32, dash[1].round() as u32);
                chart.draw_series(
                    p.lines
                        .iter()
                        .map(|l| DashedPathElement::new(l.clone(), on, off, line)),
                )?;
            }
        }
        if s.style != LineStyle::Points {
            chart.draw_series(
                s.marker_points
                    .iter()
                    .filter(|_| s.marker.is_some())
                    .map(|&q| Circle::new(q, r, color.filled())),
            )?;
        }
    }
    Ok(())
}

/// The legend's size and rows: one row per labelled series, in order, in as many columns of
/// `per_col` rows as the room's height needs.
struct LegendBox {
    w: i64,
    h: i64,
    row_h: i64,
    pad: i64,
    sample: i64,
    rows: Vec<usize>,
    per_col: usize,
    col_w: i64,
}

/// The legend of `series` (`None` when nothing is labelled), at most `max_h` pixels tall: a
/// legend of more rows than fit is laid out in several columns.
fn legend_box<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: &[Series],
    m: Metrics,
    max_h: i64,
) -> Result<Option<LegendBox>, RenderErr> {
    let rows: Vec<usize> = (0..series.len())
        .filter(|&i| !series[i].label.is_empty())
        .collect();
    if rows.is_empty() {
        return Ok(None);
    }
    let mut tw = 0;
    for &i in &rows {
        tw = tw.max(area.estimate_text_size(&series[i].label, &m.legend())?.0);
    }
    let (pad, sample) = (i64::from(m.px(8.0)), i64::from(m.px(34.0)));
    let row_h = (16.0 * m.scale * 1.35).round() as i64;
    let fit = usize::try_from(((max_h - 2 * pad) / row_h).max(1)).unwrap_or(1);
    let cols = rows.len().div_ceil(fit);
    let per_col = rows.len().div_ceil(cols);
    let col_w = pad + sample + pad + i64::from(tw);
    Ok(Some(LegendBox {
        w: pad + col_w * cols as i64,
        h: 2 * pad + row_h * per_col as i64,
        row_h,
        pad,
        sample,
        rows,
        per_col,
        col_w,
    }))
}

/// The first spot inside `rect` where the legend covers no curve pixel: the corners first,
/// then the middles of the edges; `None` if there is none.
fn legend_spot(
    canvas: &raster::Canvas,
    rect: (i64, i64, i64, i64),
    lb: &LegendBox,
    gap: i64,
) -> Option<(i64, i64)> {
    let (x0, y0, x1, y1) = rect;
    let (left, right) = (x0 + gap, x1 - gap - lb.w);
    let (top, bottom) = (y0 + gap, y1 - gap - lb.h);
    if right < left || bottom < top {
        return None;
    }
    let (cx, cy) = ((left + right) / 2, (top + bottom) / 2);
    [
        (right, top),
        (left, top),
        (right, bottom),
        (left, bottom),
        (cx, top),
        (cx, bottom),
        (right, cy),
        (left, cy),
    ]
    .into_iter()
    .find(|&(x, y)| !canvas.any_occupied((x - 3, y - 3, x + lb.w + 3, y + lb.h + 3)))
}

/// Draws the legend with its top-left corner at `pos` (pixels of `area`).
#[allow(clippy::too_many_arguments)]
fn draw_legend_box<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: &[Series],
    lb: &LegendBox,
    pos: (i64, i64),
    m: Metrics,
    dark: bool,
    svg: bool,
) -> Result<(), RenderErr> {
    let (x, y) = (pos.0 as i32, pos.1 as i32);
    let (bg, border, text) = if dark {
        (
            RGBColor(70, 70, 70),
            RGBColor(30, 30, 30),
            m.legend().color(&WHITE),
        )
    } else {
        (WHITE, RGBColor(110, 110, 110), m.legend())
    };
    area.draw(&Rectangle::new(
        [(x, y), (x + lb.w as i32 - 1, y + lb.h as i32 - 1)],
        bg.filled(),
    ))?;
    area.draw(&Rectangle::new(
        [(x, y), (x + lb.w as i32 - 1, y + lb.h as i32 - 1)],
        border.stroke_width(1),
    ))?;
    let (w, h) = area.dim_in_pixel();
    let mut canvas = raster::Canvas::new(
        w as usize,
        h as usize,
        (pos.0, pos.1, pos.0 + lb.w, pos.1 + lb.h),
    );
    for (k, &i) in lb.rows.iter().enumerate() {
        let s = &series[i];
        let (col, row) = (k / lb.per_col, k % lb.per_col);
        let x0 = pos.0 + lb.col_w * col as i64;
        let cy = pos.1 + lb.pad + lb.row_h * row as i64 + lb.row_h / 2;
        let (sx0, sx1) = ((x0 + lb.pad) as f64, (x0 + lb.pad + lb.sample) as f64);
        let yc = cy as f64 + 0.5;
        let mid = (0.5 * (sx0 + sx1), yc);
        if svg {
            let color = RGBColor(s.color.0, s.color.1, s.color.2);
            let style = color.stroke_width(((2.2 * m.scale * s.width).round() as u32).max(1));
            let (a, b) = ((sx0 as i32, cy as i32), (sx1 as i32, cy as i32));
            match s.style {
                LineStyle::Points => area.draw(&Circle::new(
                    (mid.0 as i32, cy as i32),
                    m.px(3.5),
                    color.filled(),
                ))?,
                LineStyle::Solid => area.draw(&PathElement::new(vec![a, b], style))?,
                _ => area.draw(&DashedPathElement::new(
                    vec![a, b],
                    m.px(7.0) as u32,
                    m.px(4.0) as u32,
                    style,
                ))?,
            }
        } else {
            match pen(s, m) {
                Some((width, dash)) => canvas.polyline(&[(sx0, yc), (sx1, yc)], width, &dash),
                None => canvas.marker(mid, s.marker.unwrap_or(Marker::Circle), marker_radius(s, m)),
            }
            if let (Some(shape), true) = (s.marker, s.style != LineStyle::Points) {
                canvas.marker(mid, shape, marker_radius(s, m));
            }
            paint_coverage(area, &mut canvas, s.color)?;
        }
        area.draw(&Text::new(
            s.label.clone(),
            ((x0 + 2 * lb.pad + lb.sample) as i32, cy as i32),
            text.clone().pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
    }
    Ok(())
}

/// Places annotations beside their points (right, left, above, below, …), avoiding each other
/// and, where possible, curve pixels; marks their boxes occupied. Returns top-left corners.
fn place_annotations<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    annotations: &[Annotation],
    map: &PxMap,
    canvas: &mut raster::Canvas,
    m: Metrics,
) -> Result<Vec<Option<(i32, i32)>>, RenderErr> {
    let mut placed: Vec<(i64, i64, i64, i64)> = Vec::new();
    let mut out = Vec::new();
    let off = f64::from(m.px(7.0));
    for a in annotations {
        let Some((px, py)) = map.px(a.at) else {
            out.push(None);
            continue;
        };
        let (tw, th) = area.estimate_text_size(&a.text, &m.annotation())?;
        let (tw, th) = (f64::from(tw), f64::from(th));
        let cands = [
            (px + off, py - th / 2.0),
            (px - off - tw, py - th / 2.0),
            (px - tw / 2.0, py - off - th),
            (px - tw / 2.0, py + off),
            (px + off, py - off - th),
            (px + off, py + off),
            (px - off - tw, py - off - th),
            (px - off - tw, py + off),
        ];
        let r = map.rect;
        let boxes: Vec<(i64, i64, i64, i64)> = cands
            .iter()
            .map(|&(x, y)| {
                let (x, y) = (x.round() as i64, y.round() as i64);
                (x, y, x + tw as i64, y + th as i64)
            })
            .collect();
        let inside =
            |b: &(i64, i64, i64, i64)| b.0 >= r.0 && b.1 >= r.1 && b.2 <= r.2 && b.3 <= r.3;
        let clear = |b: &(i64, i64, i64, i64)| {
            !placed
                .iter()
                .any(|p| b.0 < p.2 && p.0 < b.2 && b.1 < p.3 && p.1 < b.3)
        };
        let pick = boxes
            .iter()
            .find(|b| inside(b) && clear(b) && !canvas.any_occupied(**b))
            .or_else(|| boxes.iter().find(|b| inside(b) && clear(b)))
            .or_else(|| boxes.iter().find(|b| inside(b)))
            .unwrap_or(&boxes[0]);
        placed.push(*pick);
        canvas.occupy(*pick);
        out.push(Some((pick.0 as i32, pick.1 as i32)));
    }
    Ok(out)
}

/// What a test wants to switch off: curves (with their markers) or the legend.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Layers {
    curves: bool,
    legend: bool,
}

impl Default for Layers {
    fn default() -> Self {
        Layers {
            curves: true,
            legend: true,
        }
    }
}

/// Where things landed in a rendered figure, in image pixels (exclusive ends).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(not(test), allow(dead_code))]
struct Placed {
    plot: (i64, i64, i64, i64),
    legend: Option<(i64, i64, i64, i64)>,
    px_per_unit: (f64, f64),
}

impl Placed {
    /// A plot area and its legend box drawn at `base` in the whole image.
    fn at(
        base: (i32, i32),
        plot: (i64, i64, i64, i64),
        legend: Option<(i64, i64, i64, i64)>,
        px_per_unit: (f64, f64),
    ) -> Self {
        let (bx, by) = (i64::from(base.0), i64::from(base.1));
        let shift = |(x0, y0, x1, y1): (i64, i64, i64, i64)| (x0 + bx, y0 + by, x1 + bx, y1 + by);
        Placed {
            plot: shift(plot),
            legend: legend.map(shift),
            px_per_unit,
        }
    }
}

/// Width of the widest tick label of `axis` in the tick font.
fn max_label_width<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    axis: Axis,
    n: usize,
    fmt: TickFormat,
    m: Metrics,
) -> Result<u32, RenderErr> {
    let mut w = 0;
    let (a, b) = axis.bounds();
    for v in axis.key_points(n).into_iter().chain([a, b]) {
        w = w.max(root.estimate_text_size(&fmt.format(v), &m.tick())?.0);
    }
    Ok(w)
}

/// Layout shared by line plots and colour maps.
struct Frame {
    x_labels: usize,
    y_labels: usize,
    x_fmt: TickFormat,
    y_fmt: TickFormat,
    left: i32,
    bottom: i32,
    top: i32,
    right: i32,
}

/// Computes margins and label areas for a chart of `width`×`height` px on `root`.
fn frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (width, height): (u32, u32),
    xa: Axis,
    ya: Axis,
    title: &str,
    (has_x_label, has_y_label): (bool, bool),
    m: Metrics,
) -> Result<Frame, RenderErr> {
    let x_labels = ((f64::from(width) / (110.0 * m.scale)) as usize).clamp(3, 12);
    let y_labels = ((f64::from(height) / (60.0 * m.scale)) as usize).clamp(3, 12);
    let x_fmt = xa.formatter(x_labels);
    let y_fmt = ya.formatter(y_labels);
    let y_w = max_label_width(root, ya, y_labels, y_fmt, m)?;
    let desc_h = if has_y_label {
        (19.0 * m.scale * 1.3) as i32
    } else {
        0
    };
    let left = y_w as i32 + m.px(16.0) + desc_h;
    let x_desc_h = if has_x_label {
        (19.0 * m.scale * 1.4) as i32
    } else {
        0
    };
    let bottom = (15.0 * m.scale * 1.3) as i32 + m.px(14.0) + x_desc_h;
    let top = if title.is_empty() {
        m.px(20.0)
    } else {
        m.px(12.0)
    };
    // Room for half of the last x label.
    let last_x = xa
        .key_points(x_labels)
        .last()
        .copied()
        .unwrap_or(xa.bounds().1);
    let half = root.estimate_text_size(&x_fmt.format(last_x), &m.tick())?.0 as i32 / 2;
    let right = m.px(22.0).max(half + m.px(4.0));
    Ok(Frame {
        x_labels,
        y_labels,
        x_fmt,
        y_fmt,
        left,
        bottom,
        top,
        right,
    })
}

// ---------------------------------------------------------------------------------------------
// Line plots

/// Draws a line plot ([`LinePlot`]) to `path` (`.png` or `.svg`), atomically.
pub fn line_plot(path: &Path, plot: &LinePlot) -> Result<(), PlotError> {
    let format = format_of(path)?;
    check_size(path, plot.size)?;
    ensure_font(path)?;
    let painter = LinePainter::new(path, plot, Metrics::new(plot.size), Layers::default())?;
    render_to(path, format, plot.size, &painter)
}

/// Draws several line plots side by side into one figure of `size` px at `path`, atomically;
/// panel `i` gets a share of the width proportional to `widths[i]`. Each panel keeps its own
/// axes, title, legend and annotations (their own `size` is ignored).
pub fn line_panels(
    path: &Path,
    size: (u32, u32),
    panels: &[LinePlot],
    widths: &[f64],
) -> Result<(), PlotError> {
    let format = format_of(path)?;
    check_size(path, size)?;
    ensure_font(path)?;
    if panels.is_empty()
        || widths.len() != panels.len()
        || widths.iter().any(|w| w.is_nan() || *w <= 0.0)
    {
        return Err(invalid(
            path,
            format!(
                "{} panels need as many positive widths (got {})",
                panels.len(),
                widths.len()
            ),
        ));
    }
    let m = Metrics::new(size);
    let painters = panels
        .iter()
        .map(|p| LinePainter::new(path, p, m, Layers::default()))
        .collect::<Result<Vec<_>, _>>()?;
    render_to(
        path,
        format,
        size,
        &PanelPainter {
            painters,
            widths: widths.to_vec(),
        },
    )
}

/// Paints line plots side by side.
struct PanelPainter<'p> {
    painters: Vec<LinePainter<'p>>,
    widths: Vec<f64>,
}

impl Painter for PanelPainter<'_> {
    fn paint<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        svg: bool,
    ) -> Result<(), RenderErr> {
        root.fill(&WHITE)?;
        let total: f64 = self.widths.iter().sum();
        let w = f64::from(root.dim_in_pixel().0);
        let mut rest = root.clone();
        let mut acc = 0.0;
        for (i, p) in self.painters.iter().enumerate() {
            if i + 1 == self.painters.len() {
                p.paint(&rest, svg)?;
            } else {
                acc += self.widths[i];
                let cut = (w * acc / total).round() as i32 - rest.get_base_pixel().0;
                let (left, right) = rest.split_horizontally(cut);
                p.paint(&left, svg)?;
                rest = right;
            }
        }
        Ok(())
    }
}

/// Paints a [`LinePlot`].
struct LinePainter<'p> {
    plot: &'p LinePlot,
    xa: Axis,
    ya: Axis,
    m: Metrics,
    layers: Layers,
    placed: std::cell::RefCell<Vec<Placed>>,
}

impl<'p> LinePainter<'p> {
    /// The axes of `plot` (from its ranges or its data).
    fn new(path: &Path, plot: &'p LinePlot, m: Metrics, layers: Layers) -> Result<Self, PlotError> {
        let xs = plot
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0));
        let xa = make_axis(
            path,
            "x",
            plot.x_range,
            data_range(xs, plot.log_x),
            plot.log_x,
            false,
        )?;
        // The automatic y range only looks at points inside the x range.
        let (tx0, tx1) = xa.t_bounds();
        let in_x = |x: f64| xa.fwd(x).is_some_and(|t| t >= tx0 && t <= tx1);
        let ys = plot
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter(|p| in_x(p.0)).map(|p| p.1));
        let ya = make_axis(
            path,
            "y",
            plot.y_range,
            data_range(ys, plot.log_y),
            plot.log_y,
            true,
        )?;
        Ok(LinePainter {
            plot,
            xa,
            ya,
            m,
            layers,
            placed: Default::default(),
        })
    }
}

impl Painter for LinePainter<'_> {
    fn paint<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        svg: bool,
    ) -> Result<(), RenderErr> {
        let (xa, ya) = (self.xa, self.ya);
        let (x0, x1) = xa.bounds();
        let (y0, y1) = ya.bounds();
        match (xa, ya) {
            (Axis::Lin(..), Axis::Lin(..)) => self.paint_with(root, || x0..x1, || y0..y1, svg),
            (Axis::Log(..), Axis::Lin(..)) => {
                self.paint_with(root, || log_coord(x0, x1), || y0..y1, svg)
            }
            (Axis::Lin(..), Axis::Log(..)) => {
                self.paint_with(root, || x0..x1, || log_coord(y0, y1), svg)
            }
            (Axis::Log(..), Axis::Log(..)) => {
                self.paint_with(root, || log_coord(x0, x1), || log_coord(y0, y1), svg)
            }
        }
    }
}

impl LinePainter<'_> {
    fn paint_with<DB, XS, YS>(
        &self,
        area: &DrawingArea<DB, Shift>,
        xs: impl Fn() -> XS,
        ys: impl Fn() -> YS,
        svg: bool,
    ) -> Result<(), RenderErr>
    where
        DB: DrawingBackend,
        XS: AsRangedCoord<Value = f64>,
        YS: AsRangedCoord<Value = f64>,
        XS::CoordDescType: ValueFormatter<f64>,
        YS::CoordDescType: ValueFormatter<f64>,
    {
        let plot = self.plot;
        let m = self.m;
        area.fill(&WHITE)?;
        let root = if plot.title.is_empty() {
            area.clone()
        } else {
            area.titled(&plot.title, m.title())?
        };
        let base = area.get_base_pixel();
        let (aw, ah) = area.dim_in_pixel();
        let (w, h) = root.dim_in_pixel();
        let f = frame(
            &root,
            (w, h),
            self.xa,
            self.ya,
            &plot.title,
            (!plot.x_label.is_empty(), !plot.y_label.is_empty()),
            m,
        )?;
        let build = |right: i32, (dl, dr, dt, db): (i32, i32, i32, i32)| {
            ChartBuilder::on(&root)
                .margin_top(f.top + dt)
                .margin_right(f.right + right + dr)
                .margin_left(m.px(8.0) + dl)
                .margin_bottom(m.px(6.0) + db)
                .x_label_area_size(f.bottom)
                .y_label_area_size(f.left)
                .build_cartesian_2d(xs(), ys())
        };
        let mut samples = Vec::new();
        let prepared = prepare_all(&plot.series, self.xa, self.ya, &mut samples);
        let lb = legend_box(area, &plot.series, m, i64::MAX)?;
        let gap = i64::from(m.px(10.0));
        // Lay out: try the legend inside the frame; if every spot covers a curve, make room
        // for it on the right and lay out again.
        let mut right = 0;
        let (mut chart, map, notes, legend_at) = loop {
            let mut chart = build(right, (0, 0, 0, 0))?;
            let mut map = PxMap::of(&chart, base, self.xa, self.ya);
            if plot.equal_aspect {
                chart = build(right, map.equalising_margins())?;
                map = PxMap::of(&chart, base, self.xa, self.ya);
            }
            let mut canvas = raster::Canvas::new(aw as usize, ah as usize, map.rect);
            for (s, p) in plot.series.iter().zip(&prepared) {
                rasterise(&mut canvas, s, p, &map, m);
                canvas.drain(|_, _, _| {});
            }
            let notes = place_annotations(area, &plot.annotations, &map, &mut canvas, m)?;
            let Some(lb) = &lb else {
                break (chart, map, notes, None);
            };
            if let Some(at) = legend_spot(&canvas, map.rect, lb, gap) {
                break (chart, map, notes, Some(at));
            }
            if right == 0 {
                right = (lb.w + gap) as i32;
                continue;
            }
            break (chart, map, notes, Some((map.rect.2 + gap, map.rect.1)));
        };
        let x_fmt = |v: &f64| f.x_fmt.format(*v);
        let y_fmt = |v: &f64| f.y_fmt.format(*v);
        chart
            .configure_mesh()
            .x_labels(f.x_labels)
            .y_labels(f.y_labels)
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .x_desc(plot.x_label.as_str())
            .y_desc(plot.y_label.as_str())
            .label_style(m.tick())
            .axis_desc_style(m.desc())
            .bold_line_style(RGBColor(200, 200, 200).stroke_width(1))
            .light_line_style(RGBColor(236, 236, 236).stroke_width(1))
            .max_light_lines(4)
            .axis_style(BLACK.stroke_width(m.px(1.2) as u32))
            .set_all_tick_mark_size(m.px(5.0))
            .draw()?;
        if self.layers.curves {
            if svg {
                draw_series_vector(&mut chart, &plot.series, &prepared, m)?;
            } else {
                let mut canvas = raster::Canvas::new(aw as usize, ah as usize, map.rect);
                for (s, p) in plot.series.iter().zip(&prepared) {
                    rasterise(&mut canvas, s, p, &map, m);
                    paint_coverage(area, &mut canvas, s.color)?;
                }
            }
        }
        // Redraw the frame on top so clipped curves do not cover it.
        let r = map.rect;
        area.draw(&Rectangle::new(
            [(r.0 as i32, r.1 as i32), (r.2 as i32 - 1, r.3 as i32 - 1)],
            BLACK.stroke_width(m.px(1.2) as u32),
        ))?;
        for (a, at) in plot.annotations.iter().zip(&notes) {
            if let Some(at) = at {
                area.draw(&Text::new(a.text.clone(), *at, m.annotation()))?;
            }
        }
        let mut legend = None;
        if let (Some(lb), Some(at)) = (&lb, legend_at) {
            if self.layers.legend {
                draw_legend_box(area, &plot.series, lb, at, m, false, svg)?;
            }
            legend = Some((at.0, at.1, at.0 + lb.w, at.1 + lb.h));
        }
        self.placed
            .borrow_mut()
            .push(Placed::at(base, map.rect, legend, map.px_per_unit()));
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Colour maps

/// Fill colour of the SVG placeholder that is replaced by the embedded raster image.
const MARKER: RGBColor = RGBColor(1, 254, 3);
/// Opacity of the placeholder (together with [`MARKER`] makes it unique in the document).
const MARKER_ALPHA: f64 = 0.123;

/// An automatic log colour scale spans at most this factor below the maximum (six decades).
pub const AUTO_LOG_DECADES_FLOOR: f64 = 1e-6;

/// Draws a colour map ([`ColorMap`]) to `path` (`.png` or `.svg`), atomically.
///
/// PNG: cells are sampled per pixel (nearest cell). SVG: the grid is embedded once as a PNG
/// image of `nx`×`ny` pixels, scaled without smoothing, so the file stays small.
pub fn color_map(path: &Path, map: &ColorMap) -> Result<(), PlotError> {
    let format = format_of(path)?;
    let painter = MapPainter::new(path, map, Layers::default())?;
    match format {
        Format::Png => render_to(path, format, map.size, &painter),
        Format::Svg => {
            let render_err = |e: RenderErr| PlotError::Render {
                path: path.to_path_buf(),
                message: e.0,
            };
            let svg = render_svg(map.size, &painter).map_err(render_err)?;
            let raster = encode_png(
                map.nx as u32,
                map.ny as u32,
                &grid_rgb(map, &painter.colors),
            )
            .map_err(render_err)?;
            let svg = embed_raster(path, svg, &raster)?;
            Ok(output::write_atomic(path, svg.as_bytes())?)
        }
    }
}

impl<'p> MapPainter<'p> {
    /// Checks `map` and computes its axes and cell colours.
    fn new(path: &Path, map: &'p ColorMap, layers: Layers) -> Result<Self, PlotError> {
        check_size(path, map.size)?;
        if map.nx == 0 || map.ny == 0 {
            return Err(invalid(path, format!("empty grid ({}×{})", map.nx, map.ny)));
        }
        if map.nx > 16384 || map.ny > 16384 {
            return Err(invalid(
                path,
                format!(
                    "grid {}×{} is too large (max 16384 per side)",
                    map.nx, map.ny
                ),
            ));
        }
        if map.values.len() != map.nx * map.ny {
            return Err(invalid(
                path,
                format!(
                    "{} values for a {}×{} grid (expected {})",
                    map.values.len(),
                    map.nx,
                    map.ny,
                    map.nx * map.ny
                ),
            ));
        }
        ensure_font(path)?;
        let xa = make_axis(path, "x", Some(map.x_range), None, false, false)?;
        let ya = make_axis(path, "y", Some(map.y_range), None, false, false)?;
        let va = match map.value_range {
            Some(r) => make_axis(path, "value", Some(r), None, map.log_scale, false)?,
            None => {
                let d = data_range(map.values.iter().copied(), map.log_scale);
                if map.log_scale {
                    match d {
                        Some((a, b)) if a < b => Axis::Log(a.max(b * AUTO_LOG_DECADES_FLOOR), b),
                        Some((a, _)) => Axis::Log(a / 10.0, a * 10.0),
                        None => Axis::Log(1.0, 10.0),
                    }
                } else {
                    make_axis(path, "value", None, d, false, false)?
                }
            }
        };
        let (lo, hi) = va.bounds();
        let colors: Vec<(u8, u8, u8)> = map
            .values
            .iter()
            .map(|&v| value_color(v, lo, hi, map.log_scale))
            .collect();
        Ok(MapPainter {
            map,
            xa,
            ya,
            va,
            colors,
            layers,
            placed: Default::default(),
        })
    }
}

/// The grid as an RGB image, top row = highest y.
fn grid_rgb(map: &ColorMap, colors: &[(u8, u8, u8)]) -> Vec<u8> {
    let mut buf = Vec::with_capacity(map.nx * map.ny * 3);
    for j in (0..map.ny).rev() {
        for &(r, g, b) in &colors[j * map.nx..(j + 1) * map.nx] {
            buf.extend_from_slice(&[r, g, b]);
        }
    }
    buf
}

/// Standard base64 (with padding).
fn base64(bytes: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        s.push(T[(n >> 18) as usize & 63] as char);
        s.push(T[(n >> 12) as usize & 63] as char);
        s.push(if c.len() > 1 {
            T[(n >> 6) as usize & 63] as char
        } else {
            '='
        });
        s.push(if c.len() > 2 {
            T[n as usize & 63] as char
        } else {
            '='
        });
    }
    s
}

/// Replaces the placeholder rectangle in `svg` by an `<image>` holding `png`.
fn embed_raster(path: &Path, svg: String, png: &[u8]) -> Result<String, PlotError> {
    let fill = format!("fill=\"#{:02X}{:02X}{:02X}\"", MARKER.0, MARKER.1, MARKER.2);
    let opacity = format!("opacity=\"{MARKER_ALPHA}\"");
    let render = |msg: &str| PlotError::Render {
        path: path.to_path_buf(),
        message: msg.to_string(),
    };
    let at = svg
        .match_indices(&fill)
        .map(|(i, _)| i)
        .find(|&i| {
            let start = svg[..i].rfind("<rect").unwrap_or(0);
            svg[start..i].contains(&opacity)
        })
        .ok_or_else(|| render("raster placeholder missing from SVG"))?;
    let start = svg[..at]
        .rfind("<rect")
        .ok_or_else(|| render("raster placeholder malformed"))?;
    let end = at
        + svg[at..]
            .find("/>")
            .ok_or_else(|| render("raster placeholder malformed"))?
        + 2;
    let attr = |name: &str| -> Result<String, PlotError> {
        let tag = &svg[start..end];
        let key = format!(" {name}=\"");
        let i = tag
            .find(&key)
            .ok_or_else(|| render("raster placeholder malformed"))?
            + key.len();
        let j = tag[i..]
            .find('"')
            .ok_or_else(|| render("raster placeholder malformed"))?;
        Ok(tag[i..i + j].to_string())
    };
    let (x, y, w, h) = (attr("x")?, attr("y")?, attr("width")?, attr("height")?);
    let data = base64(png);
    let image = format!(
        "<image x=\"{x}\" y=\"{y}\" width=\"{w}\" height=\"{h}\" preserveAspectRatio=\"none\" \
         image-rendering=\"optimizeSpeed\" style=\"image-rendering:pixelated\" \
         href=\"data:image/png;base64,{data}\" xlink:href=\"data:image/png;base64,{data}\"/>"
    );
    let mut out = String::with_capacity(svg.len() + image.len() + 64);
    out.push_str(&svg[..start]);
    out.push_str(&image);
    out.push_str(&svg[end..]);
    let ns = "xmlns=\"http://www.w3.org/2000/svg\"";
    if let Some(i) = out.find(ns) {
        out.insert_str(
            i + ns.len(),
            " xmlns:xlink=\"http://www.w3.org/1999/xlink\"",
        );
    }
    Ok(out)
}

/// Paints a [`ColorMap`].
struct MapPainter<'p> {
    map: &'p ColorMap,
    xa: Axis,
    ya: Axis,
    va: Axis,
    colors: Vec<(u8, u8, u8)>,
    layers: Layers,
    placed: std::cell::RefCell<Vec<Placed>>,
}

impl Painter for MapPainter<'_> {
    fn paint<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        svg: bool,
    ) -> Result<(), RenderErr> {
        let map = self.map;
        let m = Metrics::new(map.size);
        area.fill(&WHITE)?;
        let root = if map.title.is_empty() {
            area.clone()
        } else {
            area.titled(&map.title, m.title())?
        };
        let base = area.get_base_pixel();
        let base_y = root.get_base_pixel().1;
        let (aw, ah) = area.dim_in_pixel();
        let (w, h) = root.dim_in_pixel();

        // Colour-bar column: gap + bar + ticks + labels + rotated caption.
        let v_labels = ((f64::from(h) / (60.0 * m.scale)) as usize).clamp(3, 10);
        let v_fmt = self.va.formatter(v_labels);
        let v_w = max_label_width(&root, self.va, v_labels, v_fmt, m)?;
        let cap_h = if map.colorbar_label.is_empty() {
            0
        } else {
            (19.0 * m.scale * 1.3) as i32
        };
        let bar_w = m.px(22.0);
        let bar_label_area = v_w as i32 + m.px(14.0) + cap_h;
        let bar_col = m.px(18.0) + bar_w + bar_label_area + m.px(10.0);
        let (main, bar) = root.split_horizontally(w as i32 - bar_col);

        let f = frame(
            &main,
            (w - bar_col as u32, h),
            self.xa,
            self.ya,
            &map.title,
            (!map.x_label.is_empty(), !map.y_label.is_empty()),
            m,
        )?;
        // The map is data everywhere: a legend always goes outside, right of the frame.
        // The room beside the frame: the figure's height less the title and x-label areas.
        let room = i64::from(h) - i64::from(f.top + f.bottom + m.px(6.0)) - i64::from(m.px(4.0));
        let lb = legend_box(area, &map.overlays, m, room)?;
        let gap = i64::from(m.px(10.0));
        let right = lb.as_ref().map_or(0, |lb| (lb.w + gap) as i32);
        let (x0, x1) = self.xa.bounds();
        let (y0, y1) = self.ya.bounds();
        let build = |(dl, dr, dt, db): (i32, i32, i32, i32)| {
            ChartBuilder::on(&main)
                .margin_top(f.top + dt)
                .margin_right(f.right + right + dr)
                .margin_left(m.px(8.0) + dl)
                .margin_bottom(m.px(6.0) + db)
                .x_label_area_size(f.bottom)
                .y_label_area_size(f.left)
                .build_cartesian_2d(x0..x1, y0..y1)
        };
        let mut chart = build((0, 0, 0, 0))?;
        let mut pmap = PxMap::of(&chart, base, self.xa, self.ya);
        if map.equal_aspect {
            chart = build(pmap.equalising_margins())?;
            pmap = PxMap::of(&chart, base, self.xa, self.ya);
        }
        let (px, py) = chart.plotting_area().get_pixel_range();
        let (pw, ph) = (
            (px.end - px.start).max(1) as usize,
            (py.end - py.start).max(1) as usize,
        );
        // Pixel rectangle relative to `main` (whose origin is the root's after the title).
        let (rx, ry) = (px.start - main.get_base_pixel().0, py.start - base_y);
        if svg {
            main.draw(&Rectangle::new(
                [(rx, ry), (rx + pw as i32, ry + ph as i32)],
                MARKER.mix(MARKER_ALPHA).filled(),
            ))?;
        } else {
            let (nx, ny) = (map.nx, map.ny);
            let col: Vec<usize> = (0..pw)
                .map(|i| (((i as f64 + 0.5) / pw as f64) * nx as f64) as usize)
                .map(|i| i.min(nx - 1))
                .collect();
            let mut buf = vec![0u8; pw * ph * 3];
            for (r, row) in buf.chunks_exact_mut(pw * 3).enumerate() {
                let j = ((((ph - r) as f64 - 0.5) / ph as f64) * ny as f64) as usize;
                let cells = &self.colors[j.min(ny - 1) * nx..][..nx];
                for (px_, &i) in row.chunks_exact_mut(3).zip(&col) {
                    let (cr, cg, cb) = cells[i];
                    px_.copy_from_slice(&[cr, cg, cb]);
                }
            }
            let elem = BitMapElement::with_owned_buffer((rx, ry), (pw as u32, ph as u32), buf)
                .ok_or_else(|| RenderErr("raster buffer size mismatch".into()))?;
            main.draw(&elem)?;
        }
        let x_fmt = |v: &f64| f.x_fmt.format(*v);
        let y_fmt = |v: &f64| f.y_fmt.format(*v);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(f.x_labels)
            .y_labels(f.y_labels)
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .x_desc(map.x_label.as_str())
            .y_desc(map.y_label.as_str())
            .label_style(m.tick())
            .axis_desc_style(m.desc())
            .axis_style(BLACK.stroke_width(m.px(1.2) as u32))
            .set_all_tick_mark_size(m.px(5.0))
            .draw()?;

        let mut samples = Vec::new();
        let prepared = prepare_all(&map.overlays, self.xa, self.ya, &mut samples);
        if self.layers.curves {
            if svg {
                draw_series_vector(&mut chart, &map.overlays, &prepared, m)?;
            } else {
                let mut canvas = raster::Canvas::new(aw as usize, ah as usize, pmap.rect);
                for (s, p) in map.overlays.iter().zip(&prepared) {
                    rasterise(&mut canvas, s, p, &pmap, m);
                    paint_coverage(area, &mut canvas, s.color)?;
                }
            }
        }
        main.draw(&Rectangle::new(
            [(rx, ry), (rx + pw as i32 - 1, ry + ph as i32 - 1)],
            BLACK.stroke_width(m.px(1.2) as u32),
        ))?;
        let mut legend = None;
        if let Some(lb) = &lb {
            let at = (pmap.rect.2 + gap, pmap.rect.1);
            if self.layers.legend {
                draw_legend_box(area, &map.overlays, lb, at, m, true, svg)?;
            }
            legend = Some((at.0, at.1, at.0 + lb.w, at.1 + lb.h));
        }
        self.placed
            .borrow_mut()
            .push(Placed::at(base, pmap.rect, legend, pmap.px_per_unit()));

        // Colour bar aligned with the plotting area.
        let bar_h = bar.dim_in_pixel().1 as i32;
        let (vlo, vhi) = self.va.bounds();
        let (top, bottom) = (ry, bar_h - (ry + ph as i32));
        match self.va {
            Axis::Lin(..) => self.colorbar(
                &bar,
                vlo..vhi,
                (top, bottom),
                bar_w,
                bar_label_area,
                v_labels,
                v_fmt,
                m,
            )?,
            Axis::Log(..) => self.colorbar(
                &bar,
                log_coord(vlo, vhi),
                (top, bottom),
                bar_w,
                bar_label_area,
                v_labels,
                v_fmt,
                m,
            )?,
        }
        Ok(())
    }
}

impl MapPainter<'_> {
    #[allow(clippy::too_many_arguments)]
    fn colorbar<DB, YS>(
        &self,
        area: &DrawingArea<DB, Shift>,
        ys: YS,
        (top, bottom): (i32, i32),
        bar_w: i32,
        label_area: i32,
        n_labels: usize,
        fmt: TickFormat,
        m: Metrics,
    ) -> Result<(), RenderErr>
    where
        DB: DrawingBackend,
        YS: AsRangedCoord<Value = f64>,
        YS::CoordDescType: ValueFormatter<f64>,
    {
        let (lo, hi) = self.va.bounds();
        let log = matches!(self.va, Axis::Log(..));
        let (aw, _) = area.dim_in_pixel();
        let mut cb = ChartBuilder::on(area)
            .margin_top(top)
            .margin_bottom(bottom.max(0))
            .margin_left(m.px(18.0))
            .margin_right((aw as i32 - m.px(18.0) - bar_w - label_area).max(0))
            .right_y_label_area_size(label_area)
            .build_cartesian_2d(0f64..1f64, ys)?;
        let steps = 256;
        let at = |t: f64| {
            if log {
                lo * (hi / lo).powf(t)
            } else {
                lo + (hi - lo) * t
            }
        };
        cb.draw_series((0..steps).map(|k| {
            let (t0, t1) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
            let (r, g, b) = viridis((t0 + t1) / 2.0);
            Rectangle::new([(0.0, at(t0)), (1.0, at(t1))], RGBColor(r, g, b).filled())
        }))?;
        let y_fmt = |v: &f64| fmt.format(*v);
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(n_labels)
            .y_label_formatter(&y_fmt)
            .y_desc(self.map.colorbar_label.as_str())
            .label_style(m.tick())
            .axis_desc_style(m.desc())
            .axis_style(BLACK.stroke_width(1))
            .set_all_tick_mark_size(m.px(5.0))
            .draw()?;
        cb.draw_series(std::iter::once(Rectangle::new(
            [(0.0, lo), (1.0, hi)],
            BLACK.stroke_width(1),
        )))?;
        Ok(())
    }
}
