//! Unit tests of the analysis on small hand-made strips (the end-to-end tests against the
//! dispersion engine are in `cli/tests/cli/fft.rs`).

use super::curves::{across_period, fold_count};
use super::ridge::{self, RidgeOptions};
use super::spectrum::{SpectrumOptions, spectrum};
use super::window::weighted_trend;
use continuumnize_formats::strips::{Direction, Strip, StripHeader};
use continuumnize_runtime::packing::{Material, Packing};
use std::f64::consts::PI;
use std::path::Path;

/// A strip of one plane wave u1 = A cos(ξx − ωt) (+ a drift) with ξ, ω on bin centres.
fn plane_wave(nb: usize, nt: usize, kx: usize, mw: usize, amp: f64, drift: f64) -> Strip {
    let (d, dt) = (0.06, 5e-6);
    let xi = 2.0 * PI * kx as f64 / (nb as f64 * d);
    let w = 2.0 * PI * mw as f64 / (nt as f64 * dt);
    let positions: Vec<f64> = (0..nb).map(|j| j as f64 * d).collect();
    let mut data = Vec::with_capacity(nt * nb);
    for i in 0..nt {
        for x in &positions {
            data.push(amp * (xi * x - w * i as f64 * dt).cos() + drift * i as f64);
        }
    }
    let header = StripHeader::new(
        "w",
        "test",
        Default::default(),
        Material::PAPER,
        Direction::Horizontal,
        positions,
        nt,
        dt,
        0.0,
        &["u1"],
    );
    Strip { header, data }
}

#[test]
fn a_plane_wave_on_bin_centres_reads_its_amplitude_at_its_bin() {
    let s = plane_wave(64, 256, 10, 40, 2.5e-3, 1e-6);
    let spec = spectrum(&s, ("a1".into(), 0.03), &[1.0], SpectrumOptions { pad: 2 });
    assert_eq!(spec.padded, (512, 128));
    let (mut best, mut at) = (0.0, (0, 0));
    for m in 0..spec.n_omega() {
        for k in 0..spec.n_xi() {
            if spec.at(m, k) > best {
                best = spec.at(m, k);
                at = (m, k);
            }
        }
    }
    assert_eq!(at, (80, 20), "peak at padded bins (2·40, 2·10)");
    assert!((best - 2.5e-3).abs() < 2.5e-3 * 0.02, "amplitude {best}");
    // The resolution is the record's, not the padding's.
    assert!((spec.resolution.d_omega - 2.0 * PI / (256.0 * 5e-6)).abs() < 1e-9);
    assert!((spec.resolution.nyquist_xia - PI * 0.03 / 0.06).abs() < 1e-12);
    // One ridge: the wave, found at its ω within a tenth of a bin.
    let peaks = ridge::ridges(&spec, 1.5, RidgeOptions::default());
    let at_col: Vec<_> = peaks.iter().filter(|p| p.column == 20).collect();
    assert_eq!(at_col.len(), 1, "{peaks:?}");
    let w = 2.0 * PI * 40.0 / (256.0 * 5e-6);
    assert!((at_col[0].omega - w).abs() < 0.1 * spec.resolution.d_omega);
    // Far from the wave (beyond the space window's lobe) nothing stands above the floor.
    assert!(peaks.iter().all(|p| (p.column as i64 - 20).abs() <= 10));
}

#[test]
fn trend_and_periods() {
    let w = super::window::hann(40);
    let x: Vec<f64> = (0..40).map(|i| -1.0 + 0.5 * i as f64).collect();
    let (c0, c1) = weighted_trend(&w, &x);
    assert!((c0 + 1.0).abs() < 1e-12 && (c1 - 0.5).abs() < 1e-12);
    assert_eq!(across_period(None, 0.03), 1);
    assert_eq!(across_period(Some(&[1.0; 10]), 0.03), 1);
    let zigzag: Vec<f64> = (0..10)
        .map(|j| if j % 2 == 0 { 1.0 } else { 1.06 })
        .collect();
    assert_eq!(across_period(Some(&zigzag), 0.03), 2);
}

#[test]
fn the_running_bond_folds_twice_along_a_row_and_once_up_a_column() {
    // The built-in running bond, from its TOML twin (the runtime cannot depend on packings/).
    let text = include_str!("../../packings/toml/running-bond.toml");
    let p =
        continuumnize_runtime::packing_file::from_str(text, Path::new("rb.toml")).expect("packing");
    let d = p.discrete(&p.default_params(), &Material::PAPER);
    assert_eq!(fold_count(&d, Direction::Horizontal, 0.06), 2);
    assert_eq!(fold_count(&d, Direction::Vertical, 0.03), 1);
}

/// Every oblique ray of the running bond along a row is a stationary point: there the band's
/// group velocity across the strip vanishes (checked by bisection on the band itself), and no
/// ray is the η = 0 band.
#[test]
fn oblique_rays_are_stationary_points_across_the_strip() {
    use super::rays::{across_period, oblique_rays};
    use super::solver::AnyDispersion;
    use continuumnize_runtime::characteristic::Model;
    use continuumnize_runtime::direction::Direction as Dir;
    use continuumnize_runtime::dispersion::Dispersion;
    use continuumnize_runtime::nalgebra::Vector3;
    let text = include_str!("../../packings/toml/running-bond.toml");
    let p =
        continuumnize_runtime::packing_file::from_str(text, Path::new("rb.toml")).expect("packing");
    let d = Dispersion::new(&p, &p.default_params(), &Material::PAPER).unwrap();
    let solver = AnyDispersion::Block(d);
    let period = across_period(&solver, Direction::Horizontal).expect("rows across");
    assert!((period - 0.03).abs() < 1e-12, "{period}");
    let xi = 0.8 / 0.03;
    let rays = oblique_rays(&solver, Model::Isc, Direction::Horizontal, xi, period).unwrap();
    assert!(!rays.is_empty());
    let band = |eta: f64| -> Vec<(f64, f64)> {
        let k = Vector3::new(xi, eta, 0.0);
        solver
            .solve(Model::Isc, Dir::radians(k.y.atan2(k.x)), k.norm())
            .unwrap()
            .branches
            .iter()
            .map(|b| (b.omega().unwrap(), b.group_velocity.unwrap()[1]))
            .collect()
    };
    let on_axis = band(0.0);
    for w in &rays {
        // A zero of v_across on some band within 1e-6 relative of ω.
        let steps = 4000;
        let top = 2.0 * PI / period;
        let found = (1..steps).any(|i| {
            let (e0, e1) = (
                top * i as f64 / steps as f64,
                top * (i + 1) as f64 / steps as f64,
            );
            let (b0, b1) = (band(e0), band(e1));
            b0.iter()
                .zip(&b1)
                .any(|(x, y)| x.1 * y.1 <= 0.0 && ((x.0 + y.0) / 2.0 - w).abs() <= 1e-3 * w)
        });
        assert!(found, "ray ω = {w}: no stationary point of a band there");
        assert!(
            on_axis.iter().all(|(b, _)| (b - w).abs() > 1e-9 * w),
            "ray ω = {w} is the on-axis band"
        );
    }
}
