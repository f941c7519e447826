//! The double-FFT analysis on synthetic strips built from the dispersion engine: superpositions
//! of plane waves along the strip for every ISC branch (with their mode shapes in u1, u2, θ3, at
//! a continuum of wave numbers between bins, random phases and directions, and noise). ISC must
//! agree on every branch over the resolved range; ISC with k × 1.2 and SOC's s-branch beyond
//! ξa ≈ 0.5 must be reported as disagreeing; strips too short or too coarse must be rejected;
//! and the strip file format must round-trip and reject malformed files.

use continuumnize::analysis::{self, AnalysisError, ModelSpec, Options, Rejection, StripAnalysis};
use continuumnize::formats::strips::{self, Direction, Strip, StripError, StripHeader};
use continuumnize::{Dispersion, Material, Model, Packing, packings};
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::PathBuf;

/// Seeded random numbers: uniform in [0, 1) and standard normal.
struct Rng(fastrand::Rng);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(fastrand::Rng::with_seed(seed))
    }

    fn next(&mut self) -> f64 {
        self.0.f64()
    }

    fn normal(&mut self) -> f64 {
        let (u, v) = (self.next().max(1e-300), self.next());
        (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
    }
}

fn packing() -> Box<dyn Packing> {
    packings::builtin("running-bond").expect("built-in running bond")
}

/// One plane wave: signed ξ (rad/m), ω (rad/s), complex amplitude of u1, u2, θ3.
type Wave = (f64, f64, [(f64, f64); 3]);

/// How a synthetic strip is laid out.
#[derive(Clone, Copy)]
struct Layout {
    direction: Direction,
    n_blocks: usize,
    /// Every this many blocks of the lattice along the strip.
    stride: usize,
    n_times: usize,
    dt: f64,
}

const HORIZONTAL: Layout = Layout {
    direction: Direction::Horizontal,
    n_blocks: 128,
    stride: 1,
    n_times: 1024,
    dt: 5e-6,
};

const VERTICAL: Layout = Layout {
    direction: Direction::Vertical,
    n_blocks: 128,
    stride: 1,
    n_times: 1024,
    dt: 5e-6,
};

/// Plane waves of every ISC branch at wave numbers a third of a bin apart up to the Nyquist
/// limit (capped at ξa = 1.55), each travelling either way with a random phase; amplitudes
/// (mass-weighted, √kg·m) r 1e-3, p 3e-4, s 5e-4 by label at the first point; plus white noise of
/// `noise` times each component's rms.
fn synthetic(l: Layout, noise: f64, seed: u64) -> Strip {
    let p = packing();
    let params = p.default_params();
    let m = Material::PAPER;
    let solver = Dispersion::new(p.as_ref(), &params, &m).expect("solver");
    let (a, cell) = match l.direction {
        Direction::Horizontal => (params.get("a1").unwrap(), 2.0 * params.get("a1").unwrap()),
        Direction::Vertical => (params.get("a2").unwrap(), 2.0 * params.get("a2").unwrap()),
    };
    let d = cell * l.stride as f64;
    let length = l.n_blocks as f64 * d;
    let xi_top = (PI / d).min(1.55 / a);
    let step = 2.0 * PI / length / 3.0;
    let xis: Vec<f64> = (0..)
        .map(|i| i as f64 * step)
        .take_while(|x| *x <= xi_top)
        .collect();
    let points = solver
        .sweep(
            Model::Isc,
            continuumnize::Direction::radians(l.direction.theta()),
            &xis,
        )
        .expect("sweep");
    let mut rng = Rng::new(seed);
    // waves: (ξ signed, ω, complex mode per component × amplitude with phase)
    let mut waves: Vec<Wave> = Vec::new();
    let labels: Vec<_> = points[1].branches.iter().map(|b| b.label).collect();
    for pt in points.iter().skip(1) {
        for b in &pt.branches {
            let Some(w) = b.omega() else { continue };
            let amp = match labels[b.index] {
                continuumnize::Label::R => 1e-3,
                continuumnize::Label::P => 3e-4,
                _ => 5e-4,
            };
            let phase = 2.0 * PI * rng.next();
            let sign = if rng.next() < 0.5 { -1.0 } else { 1.0 };
            let (c, s) = (phase.cos(), phase.sin());
            let mode: [(f64, f64); 3] = std::array::from_fn(|k| {
                let (re, im) = b.mode[k];
                // A wave running towards −x is the conjugate mode at −ξ.
                let im = sign * im;
                (amp * (re * c - im * s), amp * (re * s + im * c))
            });
            waves.push((sign * pt.xi, w, mode));
        }
    }
    let positions: Vec<f64> = (0..l.n_blocks).map(|j| 1.0 + j as f64 * d).collect();
    let mut data = vec![0.0; l.n_times * l.n_blocks * 3];
    // u_c(t, x) = Re Σ_w X_wc e^{i(ξx − ωt)}: per block, the spatial phase once; per time, rotate.
    for (j, x) in positions.iter().enumerate() {
        let mut acc: Vec<[(f64, f64); 3]> = waves
            .iter()
            .map(|(xi, _, mode)| {
                let (s, c) = (xi * x).sin_cos();
                std::array::from_fn(|k| {
                    let (re, im) = mode[k];
                    (re * c - im * s, re * s + im * c)
                })
            })
            .collect();
        let rot: Vec<(f64, f64)> = waves
            .iter()
            .map(|(_, w, _)| {
                let (s, c) = (w * l.dt).sin_cos();
                (c, -s)
            })
            .collect();
        for i in 0..l.n_times {
            let mut u = [0.0; 3];
            for (z, r) in acc.iter_mut().zip(&rot) {
                for k in 0..3 {
                    u[k] += z[k].0;
                    let (re, im) = z[k];
                    z[k] = (re * r.0 - im * r.1, re * r.1 + im * r.0);
                }
            }
            for k in 0..3 {
                data[(i * l.n_blocks + j) * 3 + k] = u[k];
            }
        }
    }
    for k in 0..3 {
        let n = (l.n_times * l.n_blocks) as f64;
        let rms = (data.iter().skip(k).step_by(3).map(|v| v * v).sum::<f64>() / n).sqrt();
        for v in data.iter_mut().skip(k).step_by(3) {
            *v += noise * rms * rng.normal();
        }
    }
    let name = l.direction.name();
    let header = StripHeader::new(
        name,
        "running-bond",
        BTreeMap::new(),
        m,
        l.direction,
        positions,
        l.n_times,
        l.dt,
        0.0,
        &["u1", "u2", "theta3"],
    );
    Strip { header, data }
}

fn analyse(strip: &Strip, models: &[ModelSpec]) -> Result<StripAnalysis, AnalysisError> {
    analysis::analyse(strip, packing().as_ref(), models, &Options::default())
}

fn primary(a: &StripAnalysis, model: usize) -> Vec<&analysis::BranchStats> {
    a.models[model]
        .comparison
        .branches
        .iter()
        .filter(|b| b.image == 0)
        .collect()
}

fn show(a: &StripAnalysis) {
    let r = a.spectrum.resolution;
    eprintln!(
        "strip {} Δω = {:.1} rad/s, Δξa = {:.4}, peaks {}",
        a.spectrum.name,
        r.d_omega,
        r.d_xia,
        a.peaks.len()
    );
    for m in &a.models {
        for b in &m.comparison.branches {
            eprintln!(
                "  {:>10} {:>4} img {} pts {:>3}/{:>3} dev≤0.5 {:>8.4} all {:>8.4} counted≤0.5 {:>8.4} all {:>8.4} agree_to {:?} first_bad {:?}",
                m.spec.name,
                b.branch,
                b.image,
                b.points,
                b.columns,
                b.max_dev_low.unwrap_or(f64::NAN),
                b.max_dev_all.unwrap_or(f64::NAN),
                b.max_counted_low.unwrap_or(f64::NAN),
                b.max_counted_all.unwrap_or(f64::NAN),
                b.agree_to,
                b.first_disagree
            );
        }
        eprintln!(
            "  {:>10} unexplained {}/{}",
            m.spec.name, m.comparison.unexplained, m.comparison.peaks
        );
        if std::env::var("FFT_DEBUG").is_ok() && m.spec.name == "isc" {
            for s in m.comparison.assignments.iter().filter(|s| !s.explained) {
                let p = &a.peaks[s.peak];
                eprintln!(
                    "    outside ξa {:.4} ω {:.0} amp {:.2e} → {} {:.0}",
                    p.xia, p.omega, p.amplitude, m.curves.branches[s.branch].name, s.model_omega
                );
            }
        }
    }
}

/// A fresh directory, removed when the guard drops.
fn temp_dir(tag: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("fft-synthetic-{tag}-"))
        .tempdir()
        .unwrap()
}

/// Runs `fft SCENE --models isc` into `dir/out`, which it returns with the output (asserting
/// success).
fn fft_scene(
    dir: &std::path::Path,
    scene: &std::path::Path,
) -> (std::path::PathBuf, std::process::Output) {
    let out = dir.join("out");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_continuumnize"))
        .arg("fft")
        .arg(scene)
        .args(["--models", "isc", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    (out, run)
}

fn wrong_k() -> ModelSpec {
    ModelSpec {
        name: "isc k×1.2".into(),
        model: Model::Isc,
        material: Some(Material {
            k: 1.2 * Material::PAPER.k,
            ..Material::PAPER
        }),
    }
}

#[test]
fn isc_agrees_and_wrong_models_disagree() {
    let models = [
        ModelSpec::new(Model::Isc),
        wrong_k(),
        ModelSpec::new(Model::SOC),
        ModelSpec::new(Model::Oc),
    ];
    for (l, seed) in [(HORIZONTAL, 7), (VERTICAL, 11)] {
        let strip = synthetic(l, 1e-3, seed);
        let a = analyse(&strip, &models).expect("analysed");
        show(&a);
        // (1) ISC: every primary branch seen over the resolved range, within 2 % beyond resolution.
        for b in primary(&a, 0) {
            assert!(
                b.points * 10 >= b.columns * 8,
                "{}: ISC {} seen in only {}/{} columns",
                a.spectrum.name,
                b.branch,
                b.points,
                b.columns
            );
            assert!(
                b.first_disagree.is_none(),
                "{}: ISC {} disagrees at ξa = {:?}",
                a.spectrum.name,
                b.branch,
                b.first_disagree
            );
            assert!(b.max_counted_all.unwrap() <= 0.02);
            assert!(
                b.agree_to.unwrap() >= 1.45,
                "ISC {} agrees only to {:?}",
                b.branch,
                b.agree_to
            );
        }
        assert!(
            a.models[0].comparison.unexplained * 50 <= a.models[0].comparison.peaks,
            "ISC leaves {} of {} peaks unexplained",
            a.models[0].comparison.unexplained,
            a.models[0].comparison.peaks
        );
        // (2) ISC with k × 1.2: reported as disagreeing.
        let wrong = primary(&a, 1);
        let bad = wrong.iter().filter(|b| b.first_disagree.is_some()).count();
        assert!(
            bad >= 2,
            "{}: k × 1.2 disagrees on only {bad} branches",
            a.spectrum.name
        );
        assert!(
            wrong
                .iter()
                .any(|b| b.max_counted_all.unwrap_or(0.0) > 0.04)
        );
        let (isc, wrong) = (&a.models[0].comparison, &a.models[1].comparison);
        assert!(
            wrong.unexplained * 20 > wrong.peaks && wrong.unexplained > 10 * isc.unexplained,
            "{}: k × 1.2 leaves {} of {} peaks unexplained (ISC {})",
            a.spectrum.name,
            wrong.unexplained,
            wrong.peaks,
            isc.unexplained
        );
        // (3) SOC: the s-branch departs beyond ξa ≈ 0.5 (and is fine well below it).
        let soc_s = primary(&a, 2)
            .into_iter()
            .find(|b| b.branch == "s")
            .expect("SOC s");
        let end = soc_s.agree_to.unwrap_or(0.0);
        assert!(
            soc_s.first_disagree.is_some() && end < 1.0,
            "{}: SOC s agrees to {end}",
            a.spectrum.name
        );
        assert!(
            end >= 0.15,
            "{}: SOC s fails already at {end}",
            a.spectrum.name
        );
        assert!(
            soc_s.max_counted_all.unwrap_or(f64::INFINITY) > 0.05 || soc_s.last_xia.unwrap() < 1.2
        );
    }
}

#[test]
fn images_and_files_are_written() {
    let strip = synthetic(HORIZONTAL, 1e-3, 3);
    let a = analyse(
        &strip,
        &[ModelSpec::new(Model::Isc), ModelSpec::new(Model::SOC)],
    )
    .unwrap();
    assert_eq!(a.fold, 2, "a row of the running bond folds twice");
    assert!(a.models[0].curves.branches.iter().any(|b| b.image > 0));
    let guard = temp_dir("files");
    let dir = guard.path().to_path_buf();
    let files = continuumnize::report::fft::files::write_all(&dir, &[a]).expect("written");
    for name in [
        "deviations.csv",
        "deviations.md",
        "points.csv",
        "fft.json",
        "spectrum-horizontal.json",
        "spectrum-horizontal.f64",
        "ridges-horizontal.csv",
        "fft-horizontal-isc.png",
        "fft-horizontal-soc.png",
        "spectrum-horizontal.png",
    ] {
        let p = dir.join(name);
        assert!(files.contains(&p), "{name} not listed");
        assert!(std::fs::metadata(&p).unwrap().len() > 0, "{name} empty");
    }
    let csv = std::fs::read_to_string(dir.join("deviations.csv")).unwrap();
    let header = continuumnize::formats::output::CsvRows::<
        continuumnize::report::fft::files::DeviationRow,
    >::new();
    assert!(csv.starts_with(header.as_str()));
    assert!(csv.starts_with("strip,direction,a_name,model,branch,image,columns,points,"));
    if std::env::var_os("FFT_KEEP").is_some() {
        eprintln!("kept {}", guard.keep().display());
    }
}

#[test]
fn too_short_or_too_coarse_strips_are_rejected() {
    let isc = [ModelSpec::new(Model::Isc)];
    let reasons = |l: Layout| match analyse(&synthetic(l, 0.0, 1), &isc) {
        Err(AnalysisError::Rejected { reasons, .. }) => reasons,
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("accepted"),
    };
    // Every other block: Nyquist ξa1 = π/4 < 1.5.
    let r = reasons(Layout {
        stride: 2,
        n_blocks: 64,
        ..HORIZONTAL
    });
    assert!(matches!(r[0], Rejection::BeyondNyquist { .. }), "{r:?}");
    let msg = r[0].to_string();
    assert!(msg.contains("Nyquist") && msg.contains("0.785"), "{msg}");
    // Twelve blocks: too few, and too few wave-number bins.
    let r = reasons(Layout {
        n_blocks: 12,
        ..HORIZONTAL
    });
    assert!(
        r.iter()
            .any(|x| matches!(x, Rejection::TooFewBlocks { got: 12, .. }))
    );
    assert!(
        r.iter()
            .any(|x| matches!(x, Rejection::TooFewXiBins { .. }))
    );
    // 0.32 ms: five periods of the slowest branch at ξa = 1.5.
    let r = reasons(Layout {
        n_times: 64,
        ..HORIZONTAL
    });
    assert!(matches!(r[0], Rejection::TooShort { .. }), "{r:?}");
    assert!(r[0].to_string().contains("periods"));
    // 20 µs sampling: ω_N = 1.57e5 rad/s below the spin frequency 2.26e5 rad/s.
    let r = reasons(Layout {
        dt: 2e-5,
        n_times: 256,
        ..HORIZONTAL
    });
    assert!(matches!(r[0], Rejection::SamplingTooCoarse { .. }), "{r:?}");
    // The error as a whole names the strip and the range.
    let e = analyse(
        &synthetic(
            Layout {
                stride: 2,
                n_blocks: 64,
                ..HORIZONTAL
            },
            0.0,
            1,
        ),
        &isc,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("strip `horizontal`") && e.contains("ξa = 1.5"),
        "{e}"
    );
}

fn small() -> Strip {
    synthetic(
        Layout {
            n_blocks: 16,
            n_times: 40,
            ..HORIZONTAL
        },
        0.0,
        5,
    )
}

#[test]
fn strip_files_round_trip() {
    let guard = temp_dir("roundtrip");
    let dir = guard.path().to_path_buf();
    let mut s = small();
    s.header.source = Some(serde_json::json!({"component": "theta3", "omega": 2.11e5}));
    let path = strips::write(&dir, "h1", &s).expect("written");
    assert_eq!(path, dir.join("strip-h1.json"));
    let back = strips::read(&path).expect("read back");
    assert_eq!(back.header.name, "h1");
    assert_eq!(back.header.data.as_deref(), Some("strip-h1.f64"));
    assert_eq!(back.data, s.data);
    // JSON numbers round-trip to within an ulp or so (serde_json's fast float parser).
    let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs());
    assert_eq!(back.header.positions.len(), s.header.positions.len());
    for (x, y) in back.header.positions.iter().zip(&s.header.positions) {
        assert!(close(*x, *y), "{x} vs {y}");
    }
    let (m, n) = (back.header.material, s.header.material);
    assert!(close(m.rho, n.rho) && close(m.k, n.k) && close(m.h, n.h));
    assert_eq!(back.header.dt, s.header.dt);
    assert_eq!(back.header.source, s.header.source);
    assert_eq!(
        std::fs::metadata(dir.join("strip-h1.f64")).unwrap().len(),
        (16 * 40 * 3 * 8) as u64
    );
    assert_eq!(strips::list(&dir).unwrap(), vec![path]);
}

/// Writes `s` as `strip-NAME` in a fresh directory, lets `edit` spoil the header JSON, and reads.
fn spoiled(tag: &str, edit: impl FnOnce(&mut serde_json::Value)) -> (PathBuf, StripError) {
    let guard = temp_dir(tag);
    let dir = guard.path().to_path_buf();
    let path = strips::write(&dir, "x", &small()).unwrap();
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    edit(&mut v);
    std::fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let e = strips::read(&path).expect_err("must be rejected");
    (path, e)
}

#[test]
fn malformed_strips_are_rejected_naming_file_and_field() {
    let check = |tag: &str, edit: &dyn Fn(&mut serde_json::Value), needles: &[&str]| {
        let (path, e) = spoiled(tag, |v| edit(v));
        let msg = e.to_string();
        assert!(
            msg.contains(&path.display().to_string()),
            "{tag}: no file in `{msg}`"
        );
        for n in needles {
            assert!(msg.contains(n), "{tag}: `{n}` not in `{msg}`");
        }
    };
    check(
        "typo",
        &|v| {
            let n = v["n_times"].take();
            v.as_object_mut().unwrap().remove("n_times");
            v["n_time"] = n;
        },
        &["n_time"],
    );
    check(
        "format",
        &|v| v["format"] = "npy".into(),
        &["format", "npy"],
    );
    check("version", &|v| v["version"] = 2.into(), &["version"]);
    check(
        "spacing",
        &|v| v["positions"][5] = (v["positions"][5].as_f64().unwrap() + 0.01).into(),
        &["positions", "not uniform"],
    );
    check(
        "decreasing",
        &|v| {
            let p: Vec<f64> = v["positions"]
                .as_array()
                .unwrap()
                .iter()
                .rev()
                .map(|x| x.as_f64().unwrap())
                .collect();
            v["positions"] = p.into();
        },
        &["positions", "increase"],
    );
    check(
        "count",
        &|v| v["n_blocks"] = 15.into(),
        &["positions", "n_blocks = 15"],
    );
    check(
        "few",
        &|v| {
            v["n_times"] = 4.into();
        },
        &["n_times", "too few"],
    );
    check(
        "units",
        &|v| v["units"][2] = "deg".into(),
        &["units[2]", "rad"],
    );
    check(
        "component",
        &|v| v["components"][0] = "ux".into(),
        &["components[0]", "ux"],
    );
    check("dt", &|v| v["dt"] = (-1.0).into(), &["dt"]);
    check(
        "order",
        &|v| v["byte_order"] = "big-endian".into(),
        &["byte_order"],
    );
    check(
        "material",
        &|v| v["material"]["k"] = 0.0.into(),
        &["material.k"],
    );
    check(
        "json",
        &|v| *v = serde_json::Value::String("{".into()),
        &["format"],
    );

    // The data file: missing, truncated, non-finite.
    let guard = temp_dir("data");
    let dir = guard.path().to_path_buf();
    let path = strips::write(&dir, "x", &small()).unwrap();
    let data = dir.join("strip-x.f64");
    let bytes = std::fs::read(&data).unwrap();
    std::fs::write(&data, &bytes[..bytes.len() - 8]).unwrap();
    let msg = strips::read(&path).unwrap_err().to_string();
    assert!(
        msg.contains("strip-x.f64") && msg.contains("bytes") && msg.contains("15352"),
        "{msg}"
    );
    let mut bad = bytes.clone();
    let k = (3 * 16 + 2) * 3 + 2; // time 3, block 2, theta3
    bad[8 * k..8 * k + 8].copy_from_slice(&f64::NAN.to_le_bytes());
    std::fs::write(&data, &bad).unwrap();
    let msg = strips::read(&path).unwrap_err().to_string();
    assert!(
        msg.contains("strip-x.f64")
            && msg.contains("time index 3")
            && msg.contains("block 2")
            && msg.contains("theta3"),
        "{msg}"
    );
    // Finite but huge: squared in the power spectrum, it made every value NaN.
    bad[8 * k..8 * k + 8].copy_from_slice(&1e308f64.to_le_bytes());
    std::fs::write(&data, &bad).unwrap();
    let msg = strips::read(&path).unwrap_err().to_string();
    assert!(
        msg.contains("value 1e308 at time index 3, block 2, component `theta3` is not a finite number of at most 1e100 in magnitude"),
        "{msg}"
    );
    std::fs::remove_file(&data).unwrap();
    let e = strips::read(&path).unwrap_err();
    assert!(
        matches!(e, StripError::Io { .. }) && e.to_string().contains("strip-x.f64"),
        "{e}"
    );
    let e = strips::read(&dir.join("strip-none.json")).unwrap_err();
    assert!(e.to_string().contains("strip-none.json"), "{e}");
    // The writer refuses what the reader would refuse.
    let mut s = small();
    s.data[7] = f64::INFINITY;
    assert!(matches!(
        strips::write(&dir, "y", &s),
        Err(StripError::NonFinite { .. })
    ));
    let mut s = small();
    s.data.pop();
    assert!(matches!(
        strips::write(&dir, "y", &s),
        Err(StripError::Size { .. })
    ));
    assert!(matches!(
        strips::write(&dir, "bad name", &small()),
        Err(StripError::Field { .. })
    ));
}

#[test]
fn cli_analyses_strips_from_a_directory() {
    let guard = temp_dir("cli");
    let dir = guard.path().to_path_buf();
    strips::write(&dir, "horizontal", &synthetic(HORIZONTAL, 1e-3, 21)).unwrap();
    let out = dir.join("out");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_continuumnize"))
        .args(["fft", "--from"])
        .arg(&dir)
        .args(["--models", "isc,soc", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(stdout.contains("| isc | r |"), "{stdout}");
    assert!(out.join("fft-horizontal-isc.png").exists());
    assert!(out.join("deviations.md").exists());
    // A coarse strip: exit status 2 with the reason.
    strips::write(
        &dir,
        "horizontal",
        &synthetic(
            Layout {
                stride: 2,
                n_blocks: 64,
                ..HORIZONTAL
            },
            0.0,
            1,
        ),
    )
    .unwrap();
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_continuumnize"))
        .args(["fft", "--from"])
        .arg(&dir)
        .output()
        .expect("runs");
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("Nyquist"));
}

/// The small rotational-input scene recommended for tests (4 m × 3 m, 1 ms), run by the
/// simulator and analysed: ISC's s and r ridges agree, ISC with k × 1.2 does not.
#[test]
fn small_scene_end_to_end() {
    let guard = temp_dir("scene");
    let dir = guard.path().to_path_buf();
    let scene = dir.join("rotation-test.toml");
    std::fs::write(
        &scene,
        r#"
title = "Rotational input, small wall (fft test)"
[packing]
name = "running-bond"
[domain]
width = 4.0
height = 3.0
[time]
duration = 1.0e-3
dt = 1.0e-6
[[source]]
at = [2.0, 1.5]
component = "theta3"
amplitude = 0.035
omega = 2.11e5
[[output.strip]]
name = "horizontal"
direction = "horizontal"
every = 2
[[output.strip]]
name = "vertical"
direction = "vertical"
every = 2
"#,
    )
    .unwrap();
    let (out, _) = fft_scene(&dir, &scene);
    let models = [ModelSpec::new(Model::Isc), wrong_k()];
    for name in ["horizontal", "vertical"] {
        let strip = strips::read(&out.join(strips::header_file_name(name))).expect("recorded");
        assert_eq!(strip.header.packing, "running-bond");
        let a = analyse(&strip, &models).expect("analysed");
        show(&a);
        for label in ["s", "r"] {
            let b = primary(&a, 0)
                .into_iter()
                .find(|b| b.branch == label)
                .unwrap();
            assert!(
                b.points * 10 >= b.columns * 9 && b.agree_to.unwrap() >= 1.1,
                "{name}: ISC {label} agrees only to {:?} ({} points)",
                b.agree_to,
                b.points
            );
        }
        let r = primary(&a, 1)
            .into_iter()
            .find(|b| b.branch == "r")
            .unwrap();
        assert!(
            r.first_disagree.is_some_and(|x| x < 0.3),
            "{name}: k × 1.2 r agrees to {:?}",
            r.agree_to
        );
    }
}

/// A small Flemish-bond wall (two kinds of block per cell: stretcher and header) with a point
/// input along x and y, run and analysed by `fft SCENE` and again by `fft --from DIR`: both
/// strips sample the two kinds alternately at a constant step, every band of the cell is drawn
/// with one fold (π/d − ξ), and the p and s ridges lie on the cell's ISC p and s bands within
/// the resolution over the resolved range (as the one-block scene's s and r ridges do).
#[test]
fn flemish_strips_lie_on_the_cell_bands() {
    let guard = temp_dir("flemish");
    let dir = guard.path().to_path_buf();
    let scene = dir.join("flemish-test.toml");
    std::fs::write(
        &scene,
        r#"
title = "Point input along x and y, small Flemish-bond wall (fft test)"
[packing]
name = "flemish-bond"
[domain]
width = 10.0
height = 5.0
[time]
duration = 2.0e-3
dt = 2.0e-6
[[source]]
at = [5.0, 2.5]
component = "u1"
amplitude = 0.002
omega = 1.2e5
[[source]]
at = [5.0, 2.5]
component = "u2"
amplitude = 0.002
omega = 1.2e5
[[output.strip]]
name = "horizontal"
direction = "horizontal"
every = 4
[[output.strip]]
name = "vertical"
direction = "vertical"
every = 4
"#,
    )
    .unwrap();
    let (out, run) = fft_scene(&dir, &scene);
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        stdout.contains("Several blocks per cell (stretcher, header)")
            && stdout.contains("1 fold per band"),
        "{stdout}"
    );
    assert!(out.join("fft-horizontal-isc.png").exists());
    let packing = packings::resolve_any("flemish-bond", &dir).expect("built-in");
    for name in ["horizontal", "vertical"] {
        let strip = strips::read(&out.join(strips::header_file_name(name))).expect("recorded");
        let h = &strip.header;
        assert_eq!(h.packing, "flemish-bond");
        let kinds = h.kinds.as_ref().expect("kinds recorded");
        assert!(
            kinds.windows(2).all(|w| w[0] != w[1]),
            "{name}: the kinds alternate: {kinds:?}"
        );
        let a = analysis::analyse_any(
            &strip,
            &packing,
            &[ModelSpec::new(Model::Isc)],
            &Options::default(),
        )
        .expect("analysed");
        show(&a);
        let cell = a.cell.as_ref().expect("a cell");
        assert_eq!((cell.bands, cell.folds, a.across), (6, 1, 2), "{name}");
        assert!(
            cell.lattice_period
                .is_some_and(|p| (p - 2.0 * a.spectrum.resolution.spacing).abs() < 1e-9),
            "{name}: the kind pattern repeats at the cell's lattice period: {:?}",
            cell.lattice_period
        );
        // The ridge points that leave their band lie on oblique stationary rays of ISC
        // (rays::oblique_rays) more often than the control finds by chance; along the vertical
        // strip, most of them (this small wall: 32 of 60 against 5.3 by chance; the 16 m × 8 m
        // wall of scenes/flemish-fft.toml: 87 of 92 against 9.0).
        let o = &a.models[0].oblique;
        assert!(o.on_rays as f64 > 1.5 * o.by_chance, "{name}: {o:?}");
        if name == "vertical" {
            assert!(
                5 * o.on_rays >= 2 * o.disagreeing && o.on_rays as f64 >= 3.0 * o.by_chance,
                "{name}: {o:?}"
            );
        }
        for label in ["s", "p"] {
            let b = primary(&a, 0)
                .into_iter()
                .find(|b| b.branch == label)
                .unwrap();
            assert!(
                b.points * 2 >= b.columns
                    && b.agree_to.unwrap() >= 1.3
                    && b.max_counted_all.unwrap() <= 0.02,
                "{name}: ISC {label} band: {} of {} points, agrees to {:?}, max counted deviation {:?}",
                b.points,
                b.columns,
                b.agree_to,
                b.max_counted_all
            );
        }
    }
    // The same strips from the directory.
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_continuumnize"))
        .args(["fft", "--models", "isc", "--from"])
        .arg(&out)
        .output()
        .expect("runs");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}

/// Where the blocks of several kinds along a line are not evenly spaced (a vertical line through
/// the basket weave), the strip records only the kind nearest its point, evenly spaced, and
/// says so in its header.
#[test]
fn uneven_several_kind_strips_keep_one_kind() {
    let guard = temp_dir("basket");
    let dir = guard.path().to_path_buf();
    let scene = dir.join("basket-test.toml");
    std::fs::write(
        &scene,
        r#"
title = "basket weave strips"
[packing]
name = "basket-weave"
[domain]
width = 6.0
height = 6.0
[time]
duration = 1.0e-4
dt = 1.0e-6
[[source]]
at = [3.0, 3.0]
component = "u1"
amplitude = 0.002
omega = 1.0e5
[[output.strip]]
name = "vertical"
direction = "vertical"
"#,
    )
    .unwrap();
    let plan =
        continuumnize::rbsm::check::load(&scene, &continuumnize::packings::resolve_for_scene, None)
            .expect("plan");
    let s = &plan.strips[0];
    assert!(s.kind.is_some(), "one kind kept");
    let mut strip = continuumnize::rbsm::strips::start(&plan, s);
    strip.header.n_times = 8;
    strip.data = vec![0.0; 8 * strip.header.n_blocks * 3];
    let kinds = strip.header.kinds.clone().expect("kinds");
    assert!(kinds.iter().all(|k| *k == kinds[0]), "{kinds:?}");
    let note = strip.header.notes.as_ref().unwrap()["sampling"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(
        note.contains(&format!("only the blocks of kind `{}`", kinds[0])),
        "{note}"
    );
    // Evenly spaced: the strip format accepts it.
    strips::write(&dir, "vertical", &strip).expect("written");
    strips::read(&dir.join(strips::header_file_name("vertical"))).expect("evenly spaced");
}

/// The f ridge of strip `name` lies on ISC's f branch (the first model of `a`): a ridge point in
/// at least `share` of the columns, within 2 % beyond the resolution cell, none disagreeing.
fn flexural_ridge_on_isc(name: &str, a: &StripAnalysis, share: f64) {
    let f = primary(a, 0)
        .into_iter()
        .find(|b| b.branch == "f")
        .expect("an f branch");
    assert!(
        f.points as f64 >= share * f.columns as f64,
        "{name}: f ridge on {} of {} columns",
        f.points,
        f.columns
    );
    assert!(
        f.max_counted_all.is_some_and(|d| d <= 0.02) && f.first_disagree.is_none(),
        "{name}: ISC f departs by {:?} from ξa {:?}",
        f.max_counted_all,
        f.first_disagree
    );
}

/// The out-of-plane motion of a single-leaf wall (3D, six DOFs per block) through `fft SCENE`:
/// the flexural ridge lies on 3D ISC's f branch beyond the resolution cell (within 2 %) over the
/// range where it is resolved, on both strips; OC's f branch is reported as departing.
#[test]
fn out_of_plane_flexural_ridge_lies_on_3d_isc() {
    let guard = temp_dir("oop");
    let dir = guard.path().to_path_buf();
    let scene = dir.join("oop-test.toml");
    std::fs::write(
        &scene,
        r#"
[packing]
name = "running-bond-wall"
[domain]
width = 8.0
height = 5.0
[time]
duration = 2.4e-3
dt = 1.0e-6
[[source]]
at = [4.0, 2.5]
component = "u3"
amplitude = 0.002
omega = 1.0e5
[[output.strip]]
name = "horizontal"
direction = "horizontal"
every = 4
[[output.strip]]
name = "vertical"
direction = "vertical"
every = 4
"#,
    )
    .unwrap();
    let (out, _) = fft_scene(&dir, &scene);
    let wall = packings::builtin("running-bond-wall").unwrap();
    let models = [ModelSpec::new(Model::Isc), ModelSpec::new(Model::Oc)];
    for name in ["horizontal", "vertical"] {
        let strip = strips::read(&out.join(strips::header_file_name(name))).expect("recorded");
        assert_eq!(strip.header.components.len(), 6);
        let a = analysis::analyse(&strip, wall.as_ref(), &models, &Options::default())
            .expect("analysed");
        show(&a);
        flexural_ridge_on_isc(name, &a, 0.9);
        let oc = primary(&a, 1)
            .into_iter()
            .find(|b| b.branch == "f")
            .unwrap();
        eprintln!(
            "{name}: OC f agrees to ξa {:?}, first disagrees at {:?}, beyond resolution {:?}",
            oc.agree_to, oc.first_disagree, oc.max_counted_all
        );
    }
}

/// A strip on a 3D cell records the wall's front face (headers and front stretchers, not the
/// back stretchers behind them), and the double FFT of an out-of-plane pulse finds the flexural
/// ridge on the f band of the cell's 3D ISC.
#[test]
fn flemish_wall_flexural_ridge_lies_on_the_cell_bands() {
    let guard = temp_dir("flemish-wall");
    let dir = guard.path().to_path_buf();
    let scene = dir.join("flemish-wall-test.toml");
    std::fs::write(
        &scene,
        r#"
[packing]
name = "flemish-wall"
[domain]
width = 8.0
height = 5.0
[time]
duration = 3.0e-3
dt = 1.0e-5
[[source]]
at = [4.0, 2.5]
component = "u3"
amplitude = 0.002
omega = 6.0e4
[[output.strip]]
name = "horizontal"
direction = "horizontal"
[[output.strip]]
name = "vertical"
direction = "vertical"
"#,
    )
    .unwrap();
    let (out, _) = fft_scene(&dir, &scene);
    let packing = packings::resolve_any("flemish-wall", &dir).expect("built-in");
    for name in ["horizontal", "vertical"] {
        let strip = strips::read(&out.join(strips::header_file_name(name))).expect("recorded");
        let h = &strip.header;
        assert_eq!(h.components.len(), 6);
        let kinds = h.kinds.as_ref().expect("kinds recorded");
        assert!(
            kinds.iter().all(|k| k == "front" || k == "header")
                && kinds.windows(2).all(|w| w[0] != w[1]),
            "{name}: the front face's headers and front stretchers alternate: {kinds:?}"
        );
        let a = analysis::analyse_any(
            &strip,
            &packing,
            &[ModelSpec::new(Model::Isc)],
            &Options::default(),
        )
        .expect("analysed");
        show(&a);
        flexural_ridge_on_isc(name, &a, 0.75);
    }
}
