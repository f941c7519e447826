//! Regenerates `docs/figures/`: one figure of each kind, from small but real runs of the
//! command line (dispersion, polar velocities, a snapshot and its profile, the ζ sweep's time
//! series and energies, a double-FFT spectrum, the cost study), re-encoded with the best PNG
//! compression so they stay small. Run from the repository root:
//!
//! ```sh
//! cargo run --release --example gallery
//! ```

use std::path::{Path, PathBuf};
use std::process::Command;

/// The figures kept: (file in the scratch directory, name in the gallery).
const KEEP: &[(&str, &str)] = &[
    ("dispersion.png", "dispersion-multi.png"),
    ("report/dispersion-soc-0.png", "dispersion-soc-0.png"),
    ("polar.png", "polar.png"),
    ("vertical/snapshot-1.6000ms-translation.png", "snapshot.png"),
    ("vertical/profile-P-P-1.6000ms.png", "profile.png"),
    ("stone-wall/acceleration-A.png", "acceleration-A.png"),
    ("stone-wall/energy-vs-zeta.png", "energy-vs-zeta.png"),
    ("fft/fft-horizontal-isc.png", "fft-horizontal-isc.png"),
    ("fft/spectrum-vertical.png", "spectrum-vertical.png"),
    ("cost/cost-pareto.png", "cost-pareto.png"),
];

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(&cargo)
        .current_dir(root)
        .args(["build", "--release", "--quiet", "--bin", "continuumnize"])
        .status()
        .expect("cargo runs");
    assert!(status.success(), "building the command line failed");
    let exe = root.join("target/release/continuumnize");
    let scratch =
        std::env::temp_dir().join(format!("continuumnize-gallery-{}", std::process::id()));
    let s = |p: &str| scratch.join(p).display().to_string();
    let runs: Vec<Vec<String>> = vec![
        vec![
            "dispersion".into(),
            "--model".into(),
            "isc,soc,oc,order:4".into(),
            "--theta".into(),
            "0,45,90".into(),
            "--xia".into(),
            "0:1.5:301".into(),
            "--plot".into(),
            s("dispersion.png"),
        ],
        vec![
            "dispersion".into(),
            "--xia".into(),
            "0:1:2".into(),
            "--polar".into(),
            s("polar.png"),
        ],
        vec!["report".into(), "--out".into(), s("report")],
        vec![
            "simulate".into(),
            "scenes/vertical-small.toml".into(),
            "--quiet".into(),
            "--out".into(),
            s("vertical"),
        ],
        vec![
            "simulate".into(),
            "scenes/stone-wall-small.toml".into(),
            "--zeta".into(),
            "0,0.01,0.05,0.1".into(),
            "--quiet".into(),
            "--out".into(),
            s("stone-wall"),
        ],
        vec![
            "fft".into(),
            "scenes/rotation-small.toml".into(),
            "--out".into(),
            s("fft"),
        ],
        vec![
            "cost".into(),
            "--rounds".into(),
            "3".into(),
            "--out".into(),
            s("cost"),
        ],
    ];
    for args in &runs {
        eprintln!("continuumnize {}", args.join(" "));
        let out = Command::new(&exe)
            .current_dir(root)
            .args(args)
            .output()
            .expect("the command line runs");
        assert!(
            out.status.success(),
            "continuumnize {} failed:\n{}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let dest = root.join("docs/figures");
    std::fs::create_dir_all(&dest).expect("docs/figures can be made");
    for (from, to) in KEEP {
        let bytes = recompress(&scratch.join(from));
        std::fs::write(dest.join(to), &bytes).expect("the gallery is writable");
        eprintln!("docs/figures/{to}: {} kB", bytes.len() / 1000);
    }
    let _ = std::fs::remove_dir_all(&scratch);
}

/// The PNG at `path` re-encoded with the best compression and adaptive filtering, each channel
/// rounded to 32 levels (invisible on anti-aliased edges and colour maps; halves the size).
fn recompress(path: &PathBuf) -> Vec<u8> {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("a frame");
    for v in buf.iter_mut() {
        *v = ((u16::from(*v) + 4) & !7).min(255) as u8;
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, info.width, info.height);
        enc.set_color(info.color_type);
        enc.set_depth(info.bit_depth);
        enc.set_compression(png::Compression::Best);
        enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
        let mut w = enc.write_header().expect("header");
        w.write_image_data(&buf[..info.buffer_size()])
            .expect("data");
    }
    out
}
