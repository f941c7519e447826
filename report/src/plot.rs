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
        }
    }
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

/// A drawing failure, carried as text out of the backend-generic code.
struct RenderErr(String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for RenderErr {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        RenderErr(e.to_string())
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

/// The colour of a label: p red, s green, r yellow (gold), f blue, t purple.
pub fn label_color(l: Label) -> (u8, u8, u8) {
    match l {
        Label::P => P_COLOR,
        Label::S => S_COLOR,
        Label::R => R_COLOR,
        Label::F => BLUE,
        Label::T => PURPLE,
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
    fn stroke(&self) -> u32 {
        self.px(2.2) as u32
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
            Axis::Log(..) => TickFormat::Significant,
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
                if max_abs >= 1e5 || (max_abs < 1e-3 && max_abs > 0.0) {
                    let e = max_abs.log10().floor() as i32;
                    let m = step / 10f64.powi(e);
                    TickFormat::Scientific {
                        exp: e,
                        decimals: decimals_for(m),
                    }
                } else {
                    TickFormat::Fixed {
                        decimals: decimals_for(step),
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

/// How tick labels are printed.
#[derive(Clone, Copy, Debug)]
enum TickFormat {
    Fixed { decimals: usize },
    Scientific { exp: i32, decimals: usize },
    Significant,
}

impl TickFormat {
    fn format(&self, v: f64) -> String {
        let s = match *self {
            TickFormat::Fixed { decimals } => format!("{v:.decimals$}"),
            TickFormat::Scientific { exp, decimals } => {
                let m = v / 10f64.powi(exp);
                if m.abs() < 0.5 * 10f64.powi(-(decimals as i32)) {
                    "0".to_string()
                } else {
                    format!("{m:.decimals$}e{exp}")
                }
            }
            TickFormat::Significant => format_significant(v, 3),
        };
        // "-0", "-0.00" → "0…"
        if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
            s[1..].to_string()
        } else {
            s
        }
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

/// The legend corner least covered by data (samples normalised to the unit square).
fn legend_corner(samples: &[(f64, f64)], legend_w: f64, legend_h: f64) -> SeriesLabelPosition {
    let (w, h) = (
        legend_w.clamp(0.1, 0.9) + 0.02,
        legend_h.clamp(0.05, 0.9) + 0.02,
    );
    let corners = [
        (SeriesLabelPosition::UpperRight, 1.0 - w, 1.0, 1.0 - h, 1.0),
        (SeriesLabelPosition::UpperLeft, 0.0, w, 1.0 - h, 1.0),
        (SeriesLabelPosition::LowerRight, 1.0 - w, 1.0, 0.0, h),
        (SeriesLabelPosition::LowerLeft, 0.0, w, 0.0, h),
    ];
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for (pos, x0, x1, y0, y1) in corners {
        let n = samples
            .iter()
            .filter(|p| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1)
            .count();
        if n < best.0 {
            best = (n, pos);
        }
    }
    best.1
}

/// Draws prepared series (and their legend entries) onto a chart.
fn draw_series<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    series: &[Series],
    prepared: &[Prepared],
    m: Metrics,
) -> Result<bool, RenderErr>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let mut any_label = false;
    for (s, p) in series.iter().zip(prepared) {
        let color = RGBColor(s.color.0, s.color.1, s.color.2);
        let line = color.stroke_width(m.stroke());
        let dot_r = m.px(2.0);
        let marker_r = m.px(3.5);
        let dash = (m.px(9.0), m.px(6.0));
        let dot_spacing = m.px(7.0);

        let anno = match s.style {
            LineStyle::Solid => chart.draw_series(
                p.lines
                    .iter()
                    .map(|seg| PathElement::new(seg.clone(), line)),
            )?,
            LineStyle::Dashed => chart.draw_series(
                p.lines
                    .iter()
                    .map(|seg| DashedPathElement::new(seg.clone(), dash.0, dash.1, line)),
            )?,
            LineStyle::Dotted => chart.draw_series(p.lines.iter().map(|seg| {
                DottedPathElement::new(seg.clone(), 0, dot_spacing, move |c| {
                    Circle::new(c, dot_r, color.filled())
                })
            }))?,
            LineStyle::Points => chart.draw_series(
                p.points
                    .iter()
                    .map(|&q| Circle::new(q, marker_r, color.filled())),
            )?,
        };
        if !s.label.is_empty() {
            any_label = true;
            let len = m.px(28.0);
            let style = s.style;
            anno.label(s.label.clone())
                .legend(move |(x, y)| match style {
                    LineStyle::Solid => {
                        PathElement::new(vec![(x, y), (x + len, y)], line).into_dyn()
                    }
                    LineStyle::Dashed => {
                        DashedPathElement::new(vec![(x, y), (x + len, y)], dash.0, dash.1, line)
                            .into_dyn()
                    }
                    LineStyle::Dotted => {
                        DottedPathElement::new(vec![(x, y), (x + len, y)], 0, len / 3, move |c| {
                            Circle::new(c, dot_r, color.filled())
                        })
                        .into_dyn()
                    }
                    LineStyle::Points => {
                        Circle::new((x + len / 2, y), marker_r, color.filled()).into_dyn()
                    }
                });
        }
        // Isolated points of a line series (neighbours missing) as small dots.
        if s.style != LineStyle::Points && !p.points.is_empty() {
            chart.draw_series(
                p.points
                    .iter()
                    .map(|&q| Circle::new(q, dot_r + 1, color.filled())),
            )?;
        }
    }
    Ok(any_label)
}

/// Draws the legend of a chart at `pos`.
fn draw_legend<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    pos: SeriesLabelPosition,
    m: Metrics,
    dark: bool,
) -> Result<(), RenderErr>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    chart
        .configure_series_labels()
        .position(pos)
        .margin(m.px(12.0))
        .legend_area_size(m.px(36.0))
        .label_font(if dark {
            m.legend().color(&WHITE)
        } else {
            m.legend()
        })
        .background_style(if dark {
            RGBColor(80, 80, 80).mix(0.82)
        } else {
            WHITE.mix(0.88)
        })
        .border_style(if dark {
            RGBColor(30, 30, 30)
        } else {
            RGBColor(90, 90, 90)
        })
        .draw()?;
    Ok(())
}

/// Rough legend box size as fractions of the plot area (for corner selection).
fn legend_fraction<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    series: &[Series],
    m: Metrics,
    plot_px: (f64, f64),
) -> Result<(f64, f64), RenderErr> {
    let labelled: Vec<&Series> = series.iter().filter(|s| !s.label.is_empty()).collect();
    let mut w = 0u32;
    for s in &labelled {
        w = w.max(root.estimate_text_size(&s.label, &m.legend())?.0);
    }
    let width = f64::from(w) + f64::from(m.px(36.0 + 12.0 + 10.0));
    let height = labelled.len() as f64 * 1.25 * 16.0 * m.scale + f64::from(m.px(12.0));
    Ok((width / plot_px.0.max(1.0), height / plot_px.1.max(1.0)))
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
    render_to(path, format, plot.size, &LinePainter { plot, xa, ya })
}

/// Paints a [`LinePlot`].
struct LinePainter<'p> {
    plot: &'p LinePlot,
    xa: Axis,
    ya: Axis,
}

impl Painter for LinePainter<'_> {
    fn paint<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        _svg: bool,
    ) -> Result<(), RenderErr> {
        let (xa, ya) = (self.xa, self.ya);
        let (x0, x1) = xa.bounds();
        let (y0, y1) = ya.bounds();
        match (xa, ya) {
            (Axis::Lin(..), Axis::Lin(..)) => self.paint_with(root, x0..x1, y0..y1),
            (Axis::Log(..), Axis::Lin(..)) => self.paint_with(root, log_coord(x0, x1), y0..y1),
            (Axis::Lin(..), Axis::Log(..)) => self.paint_with(root, x0..x1, log_coord(y0, y1)),
            (Axis::Log(..), Axis::Log(..)) => {
                self.paint_with(root, log_coord(x0, x1), log_coord(y0, y1))
            }
        }
    }
}

impl LinePainter<'_> {
    fn paint_with<DB, XS, YS>(
        &self,
        root: &DrawingArea<DB, Shift>,
        xs: XS,
        ys: YS,
    ) -> Result<(), RenderErr>
    where
        DB: DrawingBackend,
        XS: AsRangedCoord<Value = f64>,
        YS: AsRangedCoord<Value = f64>,
        XS::CoordDescType: ValueFormatter<f64>,
        YS::CoordDescType: ValueFormatter<f64>,
    {
        let plot = self.plot;
        let m = Metrics::new(plot.size);
        root.fill(&WHITE)?;
        let root = if plot.title.is_empty() {
            root.clone()
        } else {
            root.titled(&plot.title, m.title())?
        };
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
        let mut chart = ChartBuilder::on(&root)
            .margin_top(f.top)
            .margin_right(f.right)
            .margin_left(m.px(8.0))
            .margin_bottom(m.px(6.0))
            .x_label_area_size(f.bottom)
            .y_label_area_size(f.left)
            .build_cartesian_2d(xs, ys)?;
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

        let mut samples = Vec::new();
        let prepared: Vec<Prepared> = plot
            .series
            .iter()
            .map(|s| {
                prepare(
                    &s.points,
                    self.xa,
                    self.ya,
                    s.style == LineStyle::Points,
                    &mut samples,
                )
            })
            .collect();
        let any_label = draw_series(&mut chart, &plot.series, &prepared, m)?;
        // Redraw the frame on top so clipped curves do not cover it.
        let (px, py) = chart.plotting_area().get_pixel_range();
        root.draw(&Rectangle::new(
            [
                (px.start, py.start - root.get_base_pixel().1),
                (px.end - 1, py.end - 1 - root.get_base_pixel().1),
            ],
            BLACK.stroke_width(m.px(1.2) as u32),
        ))?;
        if any_label {
            let frac = legend_fraction(
                &root,
                &plot.series,
                m,
                (f64::from(px.end - px.start), f64::from(py.end - py.start)),
            )?;
            draw_legend(
                &mut chart,
                legend_corner(&samples, frac.0, frac.1),
                m,
                false,
            )?;
        }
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
    let painter = MapPainter {
        map,
        xa,
        ya,
        va,
        colors: &colors,
    };
    match format {
        Format::Png => render_to(path, format, map.size, &painter),
        Format::Svg => {
            let render_err = |e: RenderErr| PlotError::Render {
                path: path.to_path_buf(),
                message: e.0,
            };
            let svg = render_svg(map.size, &painter).map_err(render_err)?;
            let raster = encode_png(map.nx as u32, map.ny as u32, &grid_rgb(map, &colors))
                .map_err(render_err)?;
            let svg = embed_raster(path, svg, &raster)?;
            Ok(output::write_atomic(path, svg.as_bytes())?)
        }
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
    colors: &'p [(u8, u8, u8)],
}

impl Painter for MapPainter<'_> {
    fn paint<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        svg: bool,
    ) -> Result<(), RenderErr> {
        let map = self.map;
        let m = Metrics::new(map.size);
        root.fill(&WHITE)?;
        let root = if map.title.is_empty() {
            root.clone()
        } else {
            root.titled(&map.title, m.title())?
        };
        let base_y = root.get_base_pixel().1;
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
        let (x0, x1) = self.xa.bounds();
        let (y0, y1) = self.ya.bounds();
        let mut chart = ChartBuilder::on(&main)
            .margin_top(f.top)
            .margin_right(f.right)
            .margin_left(m.px(8.0))
            .margin_bottom(m.px(6.0))
            .x_label_area_size(f.bottom)
            .y_label_area_size(f.left)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        let (px, py) = chart.plotting_area().get_pixel_range();
        let (pw, ph) = (
            (px.end - px.start).max(1) as usize,
            (py.end - py.start).max(1) as usize,
        );
        // Pixel rectangle relative to `main` (whose origin is the root's after the title).
        let (rx, ry) = (px.start, py.start - base_y);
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
        let prepared: Vec<Prepared> = map
            .overlays
            .iter()
            .map(|s| {
                prepare(
                    &s.points,
                    self.xa,
                    self.ya,
                    s.style == LineStyle::Points,
                    &mut samples,
                )
            })
            .collect();
        let any_label = draw_series(&mut chart, &map.overlays, &prepared, m)?;
        main.draw(&Rectangle::new(
            [(rx, ry), (rx + pw as i32 - 1, ry + ph as i32 - 1)],
            BLACK.stroke_width(m.px(1.2) as u32),
        ))?;
        if any_label {
            let frac = legend_fraction(&main, &map.overlays, m, (pw as f64, ph as f64))?;
            draw_legend(&mut chart, legend_corner(&samples, frac.0, frac.1), m, true)?;
        }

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

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    fn dispersion_plot() -> LinePlot {
        let k: Vec<f64> = (0..=200).map(|i| PI * i as f64 / 200.0).collect();
        let branch = |c: f64, gap: f64| -> Vec<(f64, f64)> {
            k.iter()
                .map(|&x| (x, (gap * gap + (c * 2.0 * (x / 2.0).sin()).powi(2)).sqrt()))
                .collect()
        };
        let mut r = branch(0.4, 2.2);
        // An unstable stretch: NaN must break the line, not be drawn.
        for p in &mut r[60..80] {
            p.1 = f64::NAN;
        }
        LinePlot {
            title: "Dispersion of the running-bond packing".into(),
            x_label: "ξa".into(),
            y_label: "ω (rad/s)".into(),
            series: vec![
                Series::new("p (RBSM)", P_COLOR, LineStyle::Solid, branch(1.8, 0.0)),
                Series::new("s (RBSM)", S_COLOR, LineStyle::Solid, branch(1.0, 0.0)),
                Series::new("r (RBSM)", R_COLOR, LineStyle::Solid, r),
                Series::new(
                    "p (Cosserat)",
                    P_COLOR,
                    LineStyle::Dashed,
                    k.iter().map(|&x| (x, 1.8 * x)).collect(),
                ),
                Series::new(
                    "s (Cosserat)",
                    S_COLOR,
                    LineStyle::Dotted,
                    k.iter().map(|&x| (x, 1.0 * x)).collect(),
                ),
                Series::new(
                    "measured",
                    BLUE,
                    LineStyle::Points,
                    (0..12)
                        .map(|i| (0.25 * i as f64, 1.8 * 2.0 * (0.125 * i as f64).sin() + 0.05))
                        .collect(),
                ),
            ],
            y_range: Some((0.0, 4.0)),
            ..LinePlot::default()
        }
    }

    fn field_map() -> ColorMap {
        let (nx, ny) = (1000usize, 600usize);
        let (lx, ly) = (2.0, 1.2);
        let mut values = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let x = (i as f64 + 0.5) / nx as f64 * lx - 1.0;
                let y = (j as f64 + 0.5) / ny as f64 * ly - 0.6;
                let r = (x * x + y * y).sqrt();
                let v = (-(r - 0.45).powi(2) / 0.004).exp()
                    + 0.4 * (-(r - 0.25).powi(2) / 0.002).exp() * (y.atan2(x) * 2.0).cos();
                values.push(if (x + 0.8).abs() < 0.05 && (y - 0.4).abs() < 0.05 {
                    f64::NAN
                } else {
                    v
                });
            }
        }
        let circle = |rad: f64| -> Vec<(f64, f64)> {
            (0..=256)
                .map(|k| 2.0 * PI * k as f64 / 256.0)
                .map(|t| (rad * t.cos(), rad * t.sin()))
                .collect()
        };
        ColorMap {
            title: "Velocity magnitude at t = 1.2 ms".into(),
            x_label: "x (m)".into(),
            y_label: "y (m)".into(),
            nx,
            ny,
            values,
            x_range: (-1.0, 1.0),
            y_range: (-0.6, 0.6),
            value_range: None,
            log_scale: false,
            colorbar_label: "|v| (m/s)".into(),
            overlays: vec![
                Series::new("p front", P_COLOR, LineStyle::Dashed, circle(0.45)),
                Series::new("s front", WHITE_COLOR, LineStyle::Dotted, circle(0.25)),
                Series::new("", R_COLOR, LineStyle::Solid, circle(0.75)),
            ],
            size: (1100, 620),
        }
    }

    fn assert_png(path: &Path) {
        let bytes = std::fs::read(path).unwrap();
        assert!(
            bytes.len() > 5000,
            "{} is only {} bytes",
            path.display(),
            bytes.len()
        );
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    }

    fn assert_svg(path: &Path) {
        let text = std::fs::read_to_string(path).unwrap();
        assert!(
            text.len() > 3000,
            "{} is only {} bytes",
            path.display(),
            text.len()
        );
        assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
        assert!(!text.contains("NaN"), "NaN leaked into the SVG");
    }

    #[test]
    fn line_plot_png_and_svg() {
        let tmp = tempfile::TempDir::new().unwrap();
        let dir = tmp.path().to_path_buf();
        let plot = dispersion_plot();
        line_plot(&dir.join("disp.png"), &plot).unwrap();
        line_plot(&dir.join("disp.svg"), &plot).unwrap();
        assert_png(&dir.join("disp.png"));
        assert_svg(&dir.join("disp.svg"));
        let svg = std::fs::read_to_string(dir.join("disp.svg")).unwrap();
        assert!(svg.contains("p (Cosserat)") && svg.contains("ξa"));
        assert_eq!(
            entries(&dir),
            vec!["disp.png".to_string(), "disp.svg".to_string()]
        );
    }

    #[test]
    fn log_log_and_nan_series_plot() {
        let tmp = tempfile::TempDir::new().unwrap();
        let dir = tmp.path().to_path_buf();
        let plot = LinePlot {
            title: "Pareto front".into(),
            x_label: "wall time (s)".into(),
            y_label: "relative error".into(),
            series: vec![
                Series::new(
                    "RBSM",
                    BLUE,
                    LineStyle::Solid,
                    vec![
                        (0.01, 0.3),
                        (0.1, 0.05),
                        (f64::NAN, 1.0),
                        (1.0, 0.004),
                        (10.0, 0.0),
                        (100.0, 2e-5),
                        (1000.0, 1e-6),
                    ],
                ),
                Series::new(
                    "model",
                    PURPLE,
                    LineStyle::Points,
                    vec![(0.02, 0.1), (0.5, 0.01), (-1.0, 1.0), (5.0, f64::INFINITY)],
                ),
                Series::new(
                    "no valid points",
                    GREY,
                    LineStyle::Dashed,
                    vec![(f64::NAN, f64::NAN); 3],
                ),
            ],
            log_x: true,
            log_y: true,
            ..LinePlot::default()
        };
        line_plot(&dir.join("pareto.png"), &plot).unwrap();
        line_plot(&dir.join("pareto.svg"), &plot).unwrap();
        assert_png(&dir.join("pareto.png"));
        assert_svg(&dir.join("pareto.svg"));
        // Empty and all-NaN plots still render.
        line_plot(
            &dir.join("empty.png"),
            &LinePlot {
                series: vec![plot.series[2].clone()],
                ..LinePlot::default()
            },
        )
        .unwrap();
    }

    #[test]
    fn color_map_png_and_svg() {
        let tmp = tempfile::TempDir::new().unwrap();
        let dir = tmp.path().to_path_buf();
        let map = field_map();
        let t = std::time::Instant::now();
        color_map(&dir.join("field.png"), &map).unwrap();
        color_map(&dir.join("field.svg"), &map).unwrap();
        eprintln!("two 1000×600 colour maps in {:?}", t.elapsed());
        assert_png(&dir.join("field.png"));
        assert_svg(&dir.join("field.svg"));
        let svg = std::fs::read_to_string(dir.join("field.svg")).unwrap();
        assert!(
            svg.contains("data:image/png;base64,iVBORw0KGgo"),
            "raster not embedded"
        );
        assert!(
            svg.len() < 3_000_000,
            "SVG unexpectedly large: {}",
            svg.len()
        );
        let log = ColorMap {
            log_scale: true,
            value_range: Some((1e-3, 1.0)),
            ..map.clone()
        };
        color_map(&dir.join("log.png"), &log).unwrap();
        assert_png(&dir.join("log.png"));
        assert_eq!(entries(&dir), vec!["field.png", "field.svg", "log.png"]);
    }

    #[test]
    fn bad_extension_and_bad_input_error() {
        let tmp = tempfile::TempDir::new().unwrap();
        let dir = tmp.path().to_path_buf();
        let e = line_plot(&dir.join("plot.jpg"), &dispersion_plot()).unwrap_err();
        assert!(matches!(e, PlotError::UnsupportedFormat { .. }));
        assert!(e.to_string().contains("plot.jpg"), "{e}");
        assert!(matches!(
            line_plot(&dir.join("plot"), &dispersion_plot()),
            Err(PlotError::UnsupportedFormat { .. })
        ));
        let e = color_map(&dir.join("m.pdf"), &field_map()).unwrap_err();
        assert!(e.to_string().contains("m.pdf"), "{e}");
        let short = ColorMap {
            values: vec![1.0; 3],
            nx: 2,
            ny: 2,
            ..ColorMap::default()
        };
        assert!(matches!(
            color_map(&dir.join("m.png"), &short),
            Err(PlotError::InvalidInput { .. })
        ));
        let neg = LinePlot {
            x_range: Some((0.0, 1.0)),
            log_x: true,
            ..LinePlot::default()
        };
        assert!(matches!(
            line_plot(&dir.join("l.png"), &neg),
            Err(PlotError::InvalidInput { .. })
        ));
        assert!(entries(&dir).is_empty(), "{:?}", entries(&dir));
    }

    #[test]
    fn extreme_sizes_and_upper_case_extension() {
        let tmp = tempfile::TempDir::new().unwrap();
        let dir = tmp.path().to_path_buf();
        for (i, size) in [(200, 150), (3000, 150), (200, 2000)]
            .into_iter()
            .enumerate()
        {
            line_plot(
                &dir.join(format!("l{i}.PNG")),
                &LinePlot {
                    size,
                    ..dispersion_plot()
                },
            )
            .unwrap();
            assert_png(&dir.join(format!("l{i}.PNG")));
            let map = ColorMap {
                size,
                nx: 3,
                ny: 2,
                values: vec![0.0, 1.0, 2.0, f64::NAN, -1.0, 5.0],
                ..field_map()
            };
            color_map(&dir.join(format!("m{i}.Svg")), &map).unwrap();
            color_map(&dir.join(format!("m{i}.png")), &map).unwrap();
        }
        assert!(matches!(
            line_plot(
                &dir.join("tiny.png"),
                &LinePlot {
                    size: (50, 50),
                    ..LinePlot::default()
                }
            ),
            Err(PlotError::InvalidInput { .. })
        ));
    }

    #[test]
    fn colour_scale_and_helpers() {
        assert_eq!(viridis(0.0), (68, 1, 84));
        assert_eq!(viridis(1.0), (253, 231, 37));
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(7.0), viridis(1.0));
        assert_eq!(value_color(f64::NAN, 0.0, 1.0, false), NAN_COLOR);
        assert_eq!(value_color(-5.0, 1e-3, 1.0, true), viridis(0.0));
        assert_eq!(value_color(10.0, 0.0, 1.0, false), viridis(1.0));
        assert_eq!(format_significant(1e-6, 3), "1e-6");
        assert_eq!(format_significant(0.02, 3), "0.02");
        assert_eq!(format_significant(150.0, 3), "150");
        assert_eq!(format_significant(2.5e8, 3), "2.5e8");
        assert_eq!(
            TickFormat::Fixed { decimals: 1 }.format(0.30000000000000004),
            "0.3"
        );
        assert_eq!(TickFormat::Fixed { decimals: 1 }.format(-0.0), "0.0");
        assert_eq!(base64(b"Man"), "TWFu");
        assert_eq!(base64(b"Ma"), "TWE=");
        assert_eq!(base64(b"M"), "TQ==");
        let c = clip((-1.0, 0.5), (2.0, 0.5), [0.0, 1.0, 0.0, 1.0]).unwrap();
        assert_eq!(c, ((0.0, 0.5), (1.0, 0.5)));
        assert!(clip((-1.0, 2.0), (2.0, 2.0), [0.0, 1.0, 0.0, 1.0]).is_none());
    }

    /// Renders the demo pictures to /tmp for a visual check (run with `--ignored`).
    #[test]
    #[ignore]
    fn demo_pictures() {
        line_plot(Path::new("/tmp/plot-demo-line.png"), &dispersion_plot()).unwrap();
        line_plot(Path::new("/tmp/plot-demo-line.svg"), &dispersion_plot()).unwrap();
        color_map(Path::new("/tmp/plot-demo-map.png"), &field_map()).unwrap();
        color_map(Path::new("/tmp/plot-demo-map.svg"), &field_map()).unwrap();
        let spectrum = ColorMap {
            title: "Double-FFT spectrum".into(),
            x_label: "ξa".into(),
            y_label: "ω (rad/s)".into(),
            log_scale: true,
            value_range: None,
            values: field_map()
                .values
                .iter()
                .map(|v| v.abs().powi(2) * 1e-3)
                .collect(),
            colorbar_label: "power".into(),
            x_range: (0.0, PI),
            y_range: (0.0, 4.0),
            overlays: dispersion_plot().series[..3].to_vec(),
            ..field_map()
        };
        color_map(Path::new("/tmp/plot-demo-spectrum.png"), &spectrum).unwrap();
        let pareto = LinePlot {
            title: "Pareto front".into(),
            x_label: "wall time (s)".into(),
            y_label: "relative error".into(),
            series: vec![
                Series::new(
                    "RBSM",
                    BLUE,
                    LineStyle::Solid,
                    vec![
                        (0.01, 0.3),
                        (0.1, 0.05),
                        (1.0, 0.004),
                        (100.0, 2e-5),
                        (1000.0, 1e-6),
                    ],
                ),
                Series::new(
                    "Cosserat",
                    PURPLE,
                    LineStyle::Points,
                    vec![(0.02, 0.1), (0.5, 0.01), (3.0, 0.002)],
                ),
            ],
            log_x: true,
            log_y: true,
            size: (800, 600),
            ..LinePlot::default()
        };
        line_plot(Path::new("/tmp/plot-demo-pareto.png"), &pareto).unwrap();
    }
}
