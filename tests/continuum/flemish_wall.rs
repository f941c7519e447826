//! The Flemish bond through a one-brick wall (`flemish-wall`, 3D, three blocks per cell)
//! against the wall face (`flemish-bond`, 2D, two blocks): in-plane motion that keeps the
//! front and back stretchers together leaves the collar joint unstrained, and the faces, masses
//! and moments of inertia add up to the 2D cell's, so every in-plane band of the 2D cell is a
//! band of the 3D wall and the in-plane long waves are the same.

use continuumnize::bond::{self, BondDispersion};
use continuumnize::packings::{FlemishBond, FlemishWall};
use continuumnize::{Direction, Label, Material, Model};

fn solvers() -> (BondDispersion, BondDispersion) {
    let m = Material::PAPER;
    let (two, three) = (FlemishBond::packing(), FlemishWall::packing());
    (
        BondDispersion::new(two.cell(&two.default_params(), &m).unwrap()).unwrap(),
        BondDispersion::new(three.cell(&three.default_params(), &m).unwrap()).unwrap(),
    )
}

#[test]
fn every_band_of_the_wall_face_is_a_band_of_the_wall() {
    let (two, three) = solvers();
    assert_eq!(
        (two.bloch().masses.len(), three.bloch().masses.len()),
        (6, 18)
    );
    let mut worst = 0.0f64;
    for model in [Model::Isc, Model::SOC, Model::order_const(8)] {
        for deg in [0.0, 30.0, 63.0, 90.0, 135.0] {
            for xi in [1e-6, 0.3, 4.0, 12.0, 25.0] {
                let dir = Direction::degrees(deg);
                let w2 = two.omega2(model, dir, xi).unwrap();
                let w3 = three.omega2(model, dir, xi).unwrap();
                assert_eq!(w3.len(), 18);
                let top = w2.iter().fold(0.0f64, |m, w| m.max(w.abs()));
                for w in &w2 {
                    let d = w3
                        .iter()
                        .map(|v| (v - w).abs() / w.abs().max(1e-12 * top))
                        .fold(f64::INFINITY, f64::min);
                    worst = worst.max(d);
                    assert!(
                        d <= 1e-10,
                        "{model} {deg}° ξ = {xi}: 2D ω² = {w} not among the wall's ({d:.1e})"
                    );
                }
            }
        }
    }
    eprintln!("worst relative distance of a 2D band from the wall's: {worst:.1e}");
}

#[test]
fn the_in_plane_long_waves_are_the_wall_faces() {
    let (two, three) = solvers();
    for deg in [0.0, 20.0, 45.0, 90.0] {
        let dir = Direction::degrees(deg);
        let w2 = bond::long_waves(two.cell(), dir).unwrap();
        let w3 = bond::long_waves(three.cell(), dir).unwrap();
        for label in [Label::P, Label::S] {
            let c2 = w2.iter().find(|w| w.label == label).unwrap().velocity;
            let c3 = w3.iter().find(|w| w.label == label).unwrap().velocity;
            assert!(
                (c2 - c3).abs() <= 1e-12 * c2,
                "{deg}° {label}: {c2} vs {c3}"
            );
        }
        // And the third long wave of the wall is the flexural one, ω ∝ ξ² (no speed).
        let f = w3.iter().find(|w| w.label == Label::F).unwrap();
        let fastest = w3.iter().map(|w| w.velocity).fold(0.0, f64::max);
        assert!(f.velocity <= 1e-6 * fastest, "{deg}°: f {}", f.velocity);
    }
    // The optical frequencies of the face at ξ = 0 are among the wall's.
    let o2 = bond::optical_frequencies(two.cell()).unwrap();
    let o3 = bond::optical_frequencies(three.cell()).unwrap();
    for (w, _) in &o2 {
        assert!(
            o3.iter().any(|(v, _)| (v - w).abs() <= 1e-10 * w),
            "{w} not among {o3:?}"
        );
    }
}
