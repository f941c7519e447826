//! The multi-field tensors of a several-block cell (DERIVATION.md §8) as formulas
//! (`spec::cell_tensors`) agree with the numeric Taylor coefficients of the Bloch matrix
//! (`bond::pair_tensors`), entry by entry, for every cell of cuboids; polygon cells have none.

use continuumnize::bond::pair_tensors;
use continuumnize::packing_file::from_str_any;
use continuumnize::packings::{BasketWeave, EnglishBond, FlemishBond, Herringbone, Hexagonal};
use continuumnize::spec::cell_tensors::{PairOrder, pair_formulas};
use continuumnize::{AnyPacking, CellPacking, Material};
use std::path::Path;

fn supercell(text: &str) -> CellPacking {
    match from_str_any(text, Path::new("supercell.toml")) {
        Ok(AnyPacking::Cell(c)) => c,
        _ => panic!("not a several-block packing"),
    }
}

fn check(packing: &CellPacking) -> usize {
    let m = Material::PAPER;
    let params = packing.default_params();
    let cell = packing.cell(&params, &m).unwrap();
    let numeric = pair_tensors(&cell).unwrap();
    let formulas = pair_formulas(packing.description()).expect("a cell of cuboids");
    let value = |n: &str| match n {
        "k" => m.k,
        "h" => m.h,
        "rho" => m.rho,
        _ => params.get(n).unwrap(),
    };
    let nb = cell.blocks.len();
    let matrix = |order: PairOrder, a: usize, b: usize| {
        let p = &numeric[a * nb + b];
        assert_eq!((p.from, p.to), (a, b));
        match order {
            PairOrder::Zero => p.h0.clone(),
            PairOrder::One(k) => p.h1[k].clone(),
            PairOrder::Two(k, l) => p.h2[k][l].clone(),
        }
    };
    let orders: Vec<PairOrder> = std::iter::once(PairOrder::Zero)
        .chain((0..3).map(PairOrder::One))
        .chain((0..3).flat_map(|k| (k..3).map(move |l| PairOrder::Two(k, l))))
        .collect();
    // The size of the terms each coefficient sums (|k| |d|^order): a coefficient that cancels
    // to zero exactly is zero only to rounding of its terms.
    let bloch = continuumnize::bond::Bloch::new(&cell).unwrap();
    let k_max = bloch
        .contacts
        .iter()
        .map(|c| {
            c.k_ii
                .amax()
                .max(c.k_jj.amax())
                .max((&c.k_ij_rest + &c.k_ij_lever).amax())
        })
        .fold(0.0, f64::max);
    let d_max = cell.contacts.iter().map(|c| c.d.amax()).fold(0.0, f64::max);
    let mut compared = 0;
    for order in orders {
        let power = match order {
            PairOrder::Zero => 0,
            PairOrder::One(_) => 1,
            PairOrder::Two(..) => 2,
        };
        let scale = k_max * d_max.powi(power);
        for a in 0..nb {
            for b in 0..nb {
                let m = matrix(order, a, b);
                for i in 0..m.nrows() {
                    for j in 0..m.ncols() {
                        let f = formulas.iter().find(|f| {
                            f.order == order && f.from == a && f.to == b && f.row == i && f.col == j
                        });
                        let exact = f.map_or(0.0, |f| f.formula.eval(&value));
                        assert!(
                            (exact - m[(i, j)]).abs() <= 1e-12 * scale,
                            "{} {order:?} [{a},{b}]({i},{j}): formula {exact} vs numeric {}",
                            packing.description().name,
                            m[(i, j)]
                        );
                        compared += 1;
                    }
                }
            }
        }
    }
    compared
}

#[test]
fn formulas_equal_the_numeric_taylor_coefficients() {
    let cells = [
        FlemishBond::packing(),
        EnglishBond::packing(),
        BasketWeave::packing(),
        supercell(include_str!("../data/running-bond-2.toml")),
        supercell(include_str!("../data/running-bond-4.toml")),
    ];
    for c in &cells {
        assert!(check(c) > 0);
    }
}

#[test]
fn polygon_cells_have_numbers_only() {
    for c in [Hexagonal::packing(), Herringbone::packing()] {
        assert!(pair_formulas(c.description()).is_none());
    }
}
