//! Tests of the plotting module: file handling, helpers, and the figure acceptance checks
//! made from rendered pixels.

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
        equal_aspect: false,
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
    std::fs::remove_dir_all(&dir).unwrap();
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
    std::fs::remove_dir_all(&dir).unwrap();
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
    std::fs::remove_dir_all(&dir).unwrap();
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
    std::fs::remove_dir_all(&dir).unwrap();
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
    std::fs::remove_dir_all(&dir).unwrap();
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
        TickFormat::Fixed {
            decimals: 1,
            group: false
        }
        .format(0.30000000000000004),
        "0.3"
    );
    assert_eq!(
        TickFormat::Fixed {
            decimals: 1,
            group: false
        }
        .format(-0.0),
        "0.0"
    );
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

// ---------------------------------------------------------------------------------------------
// Acceptance checks from rendered pixels (issue 11): (a) a dense series leaves no empty pixel
// column between its first and last sample; (b) the legend box covers no curve pixel; (c)
// equal-scale figures have the same pixels per unit on both axes within 1 %.

/// An RGB image in memory and where its frame and legend landed.
struct Image {
    rgb: Vec<u8>,
    w: usize,
    placed: Vec<Placed>,
}

impl Image {
    fn px(&self, x: i64, y: i64) -> [u8; 3] {
        let i = (y as usize * self.w + x as usize) * 3;
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }
}

/// Paints into an in-memory RGB buffer.
fn render(size: (u32, u32), painter: &impl Painter) -> Vec<u8> {
    ensure_font(Path::new("test.png")).unwrap();
    let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        painter.paint(&root, false).map_err(|e| e.0).unwrap();
        root.present().unwrap();
    }
    rgb
}

fn line_image(plot: &LinePlot, layers: Layers) -> Image {
    let p = LinePainter::new(Path::new("t.png"), plot, Metrics::new(plot.size), layers).unwrap();
    let rgb = render(plot.size, &p);
    Image {
        rgb,
        w: plot.size.0 as usize,
        placed: p.placed.into_inner(),
    }
}

fn panels_image(size: (u32, u32), plots: &[LinePlot], widths: &[f64], layers: Layers) -> Image {
    let m = Metrics::new(size);
    let painters: Vec<LinePainter> = plots
        .iter()
        .map(|p| LinePainter::new(Path::new("t.png"), p, m, layers).unwrap())
        .collect();
    let pp = PanelPainter {
        painters,
        widths: widths.to_vec(),
    };
    let rgb = render(size, &pp);
    Image {
        rgb,
        w: size.0 as usize,
        placed: pp
            .painters
            .into_iter()
            .flat_map(|p| p.placed.into_inner())
            .collect(),
    }
}

fn map_image(map: &ColorMap, layers: Layers) -> Image {
    let p = MapPainter::new(Path::new("t.png"), map, layers).unwrap();
    let rgb = render(map.size, &p);
    Image {
        rgb,
        w: map.size.0 as usize,
        placed: p.placed.into_inner(),
    }
}

const NO_LEGEND: Layers = Layers {
    curves: true,
    legend: false,
};
const NOTHING: Layers = Layers {
    curves: false,
    legend: false,
};

/// Pixels where the curves are: the difference of a render with curves and one without (same
/// layout, neither with a legend).
fn curve_pixels(with: &Image, without: &Image) -> Vec<(i64, i64)> {
    let h = with.rgb.len() / 3 / with.w;
    let mut out = Vec::new();
    for y in 0..h as i64 {
        for x in 0..with.w as i64 {
            if with.px(x, y) != without.px(x, y) {
                out.push((x, y));
            }
        }
    }
    out
}

/// (b) for one figure: the legend exists, is drawn, and no curve pixel lies under it.
fn assert_legend_clear(full: &Image, curves: &Image, bare: &Image, what: &str) {
    let on = curve_pixels(curves, bare);
    assert!(!on.is_empty(), "{what}: no curve pixels at all");
    let mut legends = 0;
    for pl in &full.placed {
        let Some((x0, y0, x1, y1)) = pl.legend else {
            continue;
        };
        legends += 1;
        let under: Vec<_> = on
            .iter()
            .filter(|&&(x, y)| x >= x0 && x < x1 && y >= y0 && y < y1)
            .collect();
        assert!(
            under.is_empty(),
            "{what}: {} curve pixels under the legend {:?}, e.g. {:?}",
            under.len(),
            pl.legend,
            &under[..under.len().min(5)]
        );
        let drawn = (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| full.px(x, y) != curves.px(x, y))
            .count();
        assert!(drawn > 50, "{what}: the legend was not drawn");
    }
    assert!(legends > 0, "{what}: no legend");
}

/// A record of `n` samples like the stone-wall acceleration: noise on a decaying oscillation.
fn dense_record(n: usize) -> Vec<(f64, f64)> {
    let mut state = 12345u64;
    (0..n)
        .map(|i| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let noise = ((state >> 33) as f64 / (1u64 << 31) as f64) - 0.5;
            let t = i as f64 / n as f64;
            (
                t,
                40.0 * (-2.0 * t).exp() * (noise + 0.4 * (60.0 * t).sin()),
            )
        })
        .collect()
}

#[test]
fn dense_series_leaves_no_empty_column() {
    for n in [30_000usize, 1_200, 4_000] {
        let plot = LinePlot {
            title: "Horizontal acceleration at point A, ζ = 0.05".into(),
            x_label: "t (s)".into(),
            y_label: "a1 (m/s²)".into(),
            series: vec![Series::new("", BROWN, LineStyle::Solid, dense_record(n))],
            ..LinePlot::default()
        };
        let with = line_image(&plot, NO_LEGEND);
        let bare = line_image(&plot, NOTHING);
        let pl = with.placed[0];
        let on = curve_pixels(&with, &bare);
        let first = pl.plot.0;
        let last = pl.plot.0 + (pl.px_per_unit.0 * 1.0).floor() as i64 - 1;
        let mut cols = vec![false; with.w];
        for (x, _) in on {
            cols[x as usize] = true;
        }
        let empty: Vec<i64> = (first + 1..last).filter(|&x| !cols[x as usize]).collect();
        assert!(
            empty.is_empty(),
            "{n} samples: {} empty columns between {first} and {last}, e.g. {:?}",
            empty.len(),
            &empty[..empty.len().min(8)]
        );
    }
}

/// A dispersion-like figure with many curves, several models and a long legend.
fn busy_plot() -> LinePlot {
    let mut series = Vec::new();
    for (k, style) in [LineStyle::Solid, LineStyle::Dashed, LineStyle::DashDot]
        .into_iter()
        .enumerate()
    {
        for (c, color) in [(1.8, P_COLOR), (1.0, S_COLOR), (0.3, R_COLOR)] {
            let pts = (0..=300)
                .map(|i| {
                    let x = 1.5 * i as f64 / 300.0;
                    let y = c * x * (1.0 - 0.1 * k as f64 * x) + if c < 0.5 { 2.2 } else { 0.0 };
                    (x, y)
                })
                .collect();
            series.push(Series::new("", color, style, pts));
        }
    }
    for (name, style) in [
        ("ISC (exact, thin)", LineStyle::Solid),
        ("OC", LineStyle::Solid),
        ("SOC", LineStyle::Dashed),
        ("order 4", LineStyle::DashDot),
        ("unstable: √|ω²|", LineStyle::Dotted),
    ] {
        series.push(Series::legend_only(name, GREY, style));
    }
    series.push(
        Series::legend_only("θ = 45°, darker", GREY, LineStyle::Solid)
            .with_markers(Marker::Square, Vec::new()),
    );
    LinePlot {
        title: "Dispersion of running-bond".into(),
        x_label: "ξa".into(),
        y_label: "ω (rad/s)".into(),
        series,
        ..LinePlot::default()
    }
}

#[test]
fn legends_cover_no_curve_pixel() {
    // Inside the frame where there is room, outside where there is none.
    let mut sparse = dispersion_plot();
    sparse.y_range = Some((0.0, 8.0));
    for (what, plot) in [("sparse", sparse), ("busy", busy_plot())] {
        let full = line_image(&plot, Layers::default());
        let curves = line_image(&plot, NO_LEGEND);
        let bare = line_image(&plot, NOTHING);
        assert_legend_clear(&full, &curves, &bare, what);
    }
    // The polar figure.
    let polar = polar_circle_plot();
    assert_legend_clear(
        &line_image(&polar, Layers::default()),
        &line_image(&polar, NO_LEGEND),
        &line_image(&polar, NOTHING),
        "polar",
    );
    // Panels (the cost figure).
    let panels = [pareto_panel(), pareto_panel()];
    let size = (1400, 600);
    assert_legend_clear(
        &panels_image(size, &panels, &[1.0, 0.6], Layers::default()),
        &panels_image(size, &panels, &[1.0, 0.6], NO_LEGEND),
        &panels_image(size, &panels, &[1.0, 0.6], NOTHING),
        "panels",
    );
    // A colour map with overlays (spectrum, snapshot): the legend goes outside the map.
    let map = field_map();
    let full = map_image(&map, Layers::default());
    assert_legend_clear(
        &full,
        &map_image(&map, NO_LEGEND),
        &map_image(&map, NOTHING),
        "colour map",
    );
    let pl = full.placed[0];
    let l = pl.legend.unwrap();
    assert!(
        l.0 >= pl.plot.2,
        "colour-map legend {l:?} overlaps the map {:?}",
        pl.plot
    );
}

fn pareto_panel() -> LinePlot {
    LinePlot {
        title: "error against time".into(),
        x_label: "time per point (ns)".into(),
        y_label: "max relative error".into(),
        series: vec![
            Series::new(
                "specialised",
                BLUE,
                LineStyle::Points,
                vec![(300.0, 0.3), (310.0, 1e-3), (320.0, 1e-9), (330.0, 1e-15)],
            ),
            Series::new(
                "generic",
                P_COLOR,
                LineStyle::Points,
                vec![(360.0, 0.3), (370.0, 1e-3), (390.0, 1e-9), (400.0, 1e-15)],
            )
            .with_markers(Marker::Square, Vec::new()),
        ],
        annotations: vec![
            Annotation {
                at: (300.0, 0.3),
                text: "oc".into(),
            },
            Annotation {
                at: (310.0, 1e-3),
                text: "order 4".into(),
            },
        ],
        log_x: true,
        log_y: true,
        ..LinePlot::default()
    }
}

/// Two circles of radius 1 and 0.6 on a plot whose frame is not square.
fn polar_circle_plot() -> LinePlot {
    let circle = |r: f64| -> Vec<(f64, f64)> {
        (0..=360)
            .map(|k| (k as f64).to_radians())
            .map(|t| (r * t.cos(), r * t.sin()))
            .collect()
    };
    LinePlot {
        title: "Long-wave velocities".into(),
        x_label: "v cos θ (m/s)".into(),
        y_label: "v sin θ (m/s)".into(),
        series: vec![
            Series::new("p wave", P_COLOR, LineStyle::Solid, circle(1.0)),
            Series::new("s wave", S_COLOR, LineStyle::Solid, circle(0.6)),
        ],
        x_range: Some((-1.12, 1.12)),
        y_range: Some((-1.12, 1.12)),
        equal_aspect: true,
        size: (1000, 700),
        ..LinePlot::default()
    }
}

/// Bounding box of `pixels` (inclusive).
fn bbox(pixels: &[(i64, i64)]) -> (i64, i64, i64, i64) {
    pixels.iter().fold(
        (i64::MAX, i64::MAX, i64::MIN, i64::MIN),
        |(a, b, c, d), &(x, y)| (a.min(x), b.min(y), c.max(x), d.max(y)),
    )
}

#[test]
fn equal_scales_on_both_axes() {
    // The polar plot: a circle is drawn round, and the frame's scales agree.
    let polar = polar_circle_plot();
    let with = line_image(&polar, NO_LEGEND);
    let bare = line_image(&polar, NOTHING);
    let (x0, y0, x1, y1) = bbox(&curve_pixels(&with, &bare));
    let (w, h) = ((x1 - x0 + 1) as f64, (y1 - y0 + 1) as f64);
    assert!((w / h - 1.0).abs() < 0.01, "circle drawn {w}×{h} px");
    let (sx, sy) = with.placed[0].px_per_unit;
    assert!((sx / sy - 1.0).abs() < 0.01, "{sx} vs {sy} px per m/s");

    // A snapshot: a disc on a 2:1 domain in a frame of another shape stays a disc.
    let (nx, ny) = (400usize, 200usize);
    let mut values = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let x = (i as f64 + 0.5) / nx as f64 * 4.0;
            let y = (j as f64 + 0.5) / ny as f64 * 2.0;
            let r = ((x - 2.0).powi(2) + (y - 1.0).powi(2)).sqrt();
            values.push(if r < 0.8 { 1.0 } else { 0.0 });
        }
    }
    for size in [(1100, 420), (900, 800)] {
        let map = ColorMap {
            title: "Snapshot".into(),
            x_label: "x (m)".into(),
            y_label: "y (m)".into(),
            nx,
            ny,
            values: values.clone(),
            x_range: (0.0, 4.0),
            y_range: (0.0, 2.0),
            colorbar_label: "|u| (m)".into(),
            equal_aspect: true,
            size,
            ..ColorMap::default()
        };
        let img = map_image(&map, Layers::default());
        let pl = img.placed[0];
        let (r0, r1) = ((pl.plot.0, pl.plot.1), (pl.plot.2, pl.plot.3));
        let hot = viridis(1.0);
        let disc: Vec<(i64, i64)> = (r0.1..r1.1)
            .flat_map(|y| (r0.0..r1.0).map(move |x| (x, y)))
            .filter(|&(x, y)| img.px(x, y) == [hot.0, hot.1, hot.2])
            .collect();
        let (x0, y0, x1, y1) = bbox(&disc);
        let (w, h) = ((x1 - x0 + 1) as f64, (y1 - y0 + 1) as f64);
        assert!(
            (w / h - 1.0).abs() < 0.01,
            "{size:?}: disc drawn {w}×{h} px"
        );
        let (sx, sy) = pl.px_per_unit;
        assert!(
            (sx / sy - 1.0).abs() < 0.01,
            "{size:?}: {sx} vs {sy} px per m"
        );
    }
}

#[test]
fn tick_labels_are_plain_or_powers_of_ten() {
    let f = Axis::Lin(0.0, 3e5).formatter(8);
    assert_eq!(f.format(50_000.0), "50\u{202F}000");
    assert_eq!(f.format(0.0), "0");
    let f = Axis::Lin(0.0, 3e8).formatter(8);
    assert_eq!(f.format(5e7), "5×10⁷");
    assert_eq!(f.format(1e8), "1×10⁸");
    assert_eq!(f.format(1.5e8), "1.5×10⁸");
    let f = Axis::Lin(-2e-4, 2e-4).formatter(8);
    assert_eq!(f.format(-1.4e-20), "0");
    assert_eq!(f.format(-1e-4), "\u{2212}1×10⁻⁴");
    let f = Axis::Log(1e-17, 1.0).formatter(8);
    assert_eq!(f.format(1e-15), "10⁻¹⁵");
    assert_eq!(f.format(0.01), "0.01");
    assert_eq!(f.format(1000.0), "1000");
    assert_eq!(f.format(20000.0), "20\u{202F}000");
    for v in [5e4, 1.5e5, 2e5, 3e5] {
        let s = Axis::Lin(0.0, 3.2e5).formatter(8).format(v);
        assert!(!s.contains('e'), "{s}");
    }
}

/// Renders one figure of each kind into /tmp for a look (run with `--ignored`).
#[test]
#[ignore]
fn demo_acceptance_pictures() {
    line_plot(Path::new("/tmp/plot-busy.png"), &busy_plot()).unwrap();
    line_plot(Path::new("/tmp/plot-polar.png"), &polar_circle_plot()).unwrap();
    line_panels(
        Path::new("/tmp/plot-panels.png"),
        (1400, 600),
        &[pareto_panel(), pareto_panel()],
        &[1.0, 0.6],
    )
    .unwrap();
    let plot = LinePlot {
        series: vec![Series::new(
            "a1",
            BROWN,
            LineStyle::Solid,
            dense_record(30_000),
        )],
        ..LinePlot::default()
    };
    line_plot(Path::new("/tmp/plot-dense.png"), &plot).unwrap();
}
