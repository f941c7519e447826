//! How far a truncated model follows ISC (the exact lattice dispersion): the relative deviation
//! of a branch's ω, where it first exceeds a tolerance, and its largest value over a range.
//! Branches are compared by tracked index at the same points of the same ray.

use crate::dispersion::{Branch, Point};

/// |ω − ω_ISC| / ω_ISC of one branch at one point: infinite where either is unstable (no ω),
/// zero where ω_ISC = 0 (ξ = 0, where every model is exact).
pub fn relative_deviation(model: &Branch, isc: &Branch) -> f64 {
    match (model.omega(), isc.omega()) {
        (Some(w), Some(wi)) if wi > 0.0 => ((w - wi) / wi).abs(),
        (Some(_), Some(_)) => 0.0,
        _ => f64::INFINITY,
    }
}

/// Branch `index` of a point, if the point has it.
fn branch(p: &Point, index: usize) -> Option<&Branch> {
    p.branches.iter().find(|b| b.index == index)
}

/// The first ξ (rad/m) of `model` where branch `index` leaves `isc` by more than `tolerance`
/// (relative; 0.01 = 1 %) or turns unstable; `None` if it stays within it over the whole ray.
///
/// `model` and `isc` are sweeps over the same wave numbers in the same direction.
pub fn first_departure(
    model: &[Point],
    isc: &[Point],
    index: usize,
    tolerance: f64,
) -> Option<f64> {
    model.iter().zip(isc).find_map(|(p, q)| {
        let (b, c) = (branch(p, index)?, branch(q, index)?);
        (relative_deviation(b, c) > tolerance).then_some(p.xi)
    })
}

/// The largest relative deviation of any branch of `model` from `isc` over the points with
/// 0 < ξ·`length` ≤ `xia_max` (ξa normalised by `length`, m); infinite if a branch turns
/// unstable there.
pub fn max_deviation(model: &[Point], isc: &[Point], length: f64, xia_max: f64) -> f64 {
    let mut worst: f64 = 0.0;
    for (p, q) in model.iter().zip(isc) {
        // The tolerance keeps the grid point at exactly xia_max despite rounding of ξ = ξa/a.
        if p.xi == 0.0 || p.xi * length > xia_max + 1e-12 {
            continue;
        }
        for b in &p.branches {
            if let Some(c) = branch(q, b.index) {
                worst = worst.max(relative_deviation(b, c));
            }
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Direction, Dispersion, Label, Material, Model, Packing, packing_file};
    use std::path::Path;

    /// The README's validity table (ξa to 3 decimals; ξa on a 0.005 grid up to 1.5).
    #[test]
    fn readme_validity_table_of_the_running_bond() {
        let text = include_str!("../../packings/toml/running-bond.toml");
        let p = packing_file::from_str(text, Path::new("running-bond.toml")).unwrap();
        let params = p.default_params();
        let d = Dispersion::new(&p, &params, &Material::PAPER).unwrap();
        let xia: Vec<f64> = (0..=300).map(|i| 1.5 * i as f64 / 300.0).collect();
        // (model, θ°, length, label, 1 %, 5 %)
        let cases = [
            (Model::Oc, 0.0, "a1", Label::P, Some(0.265), Some(0.580)),
            (Model::Oc, 0.0, "a1", Label::S, Some(0.530), None),
            (Model::Oc, 0.0, "a1", Label::R, Some(0.195), Some(0.440)),
            (Model::SOC, 0.0, "a1", Label::S, Some(0.095), Some(0.205)),
            (Model::order_const(8), 0.0, "a1", Label::P, None, None),
            (Model::Oc, 90.0, "a2", Label::P, Some(0.245), Some(0.540)),
            (
                Model::order_const(4),
                90.0,
                "a2",
                Label::S,
                Some(1.105),
                Some(1.235),
            ),
        ];
        for (model, theta, length, label, one, five) in cases {
            let a = params.get(length).unwrap();
            let xis: Vec<f64> = xia.iter().map(|x| x / a).collect();
            let t = Direction::degrees(theta);
            let isc = d.sweep(Model::Isc, t, &xis).unwrap();
            let pts = d.sweep(model, t, &xis).unwrap();
            let index = isc[1]
                .branches
                .iter()
                .find(|b| b.label == label)
                .unwrap()
                .index;
            let at = |tol| first_departure(&pts, &isc, index, tol).map(|xi| xi * a);
            let round = |v: Option<f64>| v.map(|x| (x * 1000.0).round() / 1000.0);
            assert_eq!(round(at(0.01)), one, "{model} {theta}° {label} 1 %");
            assert_eq!(round(at(0.05)), five, "{model} {theta}° {label} 5 %");
        }
        // ISC against itself: exact everywhere.
        let xis: Vec<f64> = xia.iter().map(|x| x / 0.03).collect();
        let isc = d.sweep(Model::Isc, Direction::X, &xis).unwrap();
        assert_eq!(max_deviation(&isc, &isc, 0.03, 1.5), 0.0);
        assert_eq!(first_departure(&isc, &isc, 0, 0.0), None);
        // The largest deviation grows with the range and includes the first departure.
        let oc = d.sweep(Model::Oc, Direction::X, &xis).unwrap();
        let (low, all) = (
            max_deviation(&oc, &isc, 0.03, 0.5),
            max_deviation(&oc, &isc, 0.03, 1.5),
        );
        assert!(low > 0.05 && low < all, "{low} {all}");
        assert!(max_deviation(&oc, &isc, 0.03, 0.19) <= 0.01);
    }

    #[test]
    fn unstable_is_infinitely_far_and_zero_frequency_is_exact() {
        use crate::Status;
        let text = include_str!("../../packings/toml/running-bond.toml");
        let p = packing_file::from_str(text, Path::new("running-bond.toml")).unwrap();
        let d = Dispersion::new(&p, &p.default_params(), &Material::PAPER).unwrap();
        let template = d.sweep(Model::Isc, Direction::X, &[10.0]).unwrap()[0].branches[0].clone();
        let b = |omega2: f64, status| Branch {
            omega2,
            status,
            ..template.clone()
        };
        assert_eq!(
            relative_deviation(&b(4.0, Status::Stable), &b(1.0, Status::Stable)),
            1.0
        );
        assert_eq!(
            relative_deviation(&b(-1.0, Status::Unstable), &b(1.0, Status::Stable)),
            f64::INFINITY
        );
        assert_eq!(
            relative_deviation(&b(1.0, Status::Stable), &b(-1.0, Status::Unstable)),
            f64::INFINITY
        );
        assert_eq!(
            relative_deviation(&b(0.0, Status::Stable), &b(0.0, Status::Stable)),
            0.0
        );
    }
}
