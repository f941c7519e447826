//! ISC is the exact Bloch dispersion of the discrete lattice: a periodic lattice's stiffness,
//! assembled here directly from the contact Hessian (DERIVATION.md §2), has exactly the ISC
//! eigenfrequencies at the lattice's allowed wave vectors.

use continuumnize::nalgebra::{DMatrix, Matrix3, Vector3};
use continuumnize::packings::{MultiLeafWall, RunningBond, StackBond};
use continuumnize::{Direction, Discrete, Dispersion, Material, Model, Packing, dof_map};

/// Integer lattice coordinates of each contact's neighbour (2r) in a basis of 2r vectors.
fn lattice(d: &Discrete) -> (Vec<Vector3<f64>>, Vec<Vec<i64>>) {
    let dim = d.dof_map().len() / 3 + 1; // 3 DOFs → 2 axes, 6 → 3
    let steps: Vec<Vector3<f64>> = d.contacts.iter().map(|c| 2.0 * c.r).collect();
    // Greedy basis of linearly independent steps.
    let mut basis: Vec<Vector3<f64>> = Vec::new();
    for s in &steps {
        let mut m = DMatrix::<f64>::zeros(3, basis.len() + 1);
        for (j, b) in basis.iter().chain([s]).enumerate() {
            m.set_column(j, b);
        }
        if m.rank(1e-12 * s.norm()) == basis.len() + 1 {
            basis.push(*s);
        }
    }
    assert_eq!(basis.len(), dim, "steps must span the lattice");
    let mut b = DMatrix::<f64>::zeros(3, dim);
    for (j, v) in basis.iter().enumerate() {
        b.set_column(j, v);
    }
    let pinv = b.clone().pseudo_inverse(1e-14).unwrap();
    let coords = steps
        .iter()
        .map(|s| {
            let c = &pinv * DMatrix::from_column_slice(3, 1, s.as_slice());
            let ints: Vec<i64> = c.iter().map(|v| v.round() as i64).collect();
            for (v, i) in c.iter().zip(&ints) {
                assert!((v - *i as f64).abs() < 1e-9, "step is not a lattice vector");
            }
            ints
        })
        .collect();
    (basis, coords)
}

/// The 12-DOF Hessian of one contact (u, θ, u⁺, θ⁺), DERIVATION.md §2.
fn contact_hessian(
    k: &Matrix3<f64>,
    kh: &Matrix3<f64>,
    kb: &Matrix3<f64>,
    kbb: &Matrix3<f64>,
) -> DMatrix<f64> {
    let blocks = [
        [*k, *kh, -k, *kh],
        [kh.transpose(), kb + kbb, -kh.transpose(), kb - kbb],
        [-k, -kh, *k, -kh],
        [kh.transpose(), kb - kbb, -kh.transpose(), kb + kbb],
    ];
    let mut h = DMatrix::zeros(12, 12);
    for (i, row) in blocks.iter().enumerate() {
        for (j, m) in row.iter().enumerate() {
            h.view_mut((3 * i, 3 * j), (3, 3)).copy_from(m);
        }
    }
    h
}

/// Sorted ω² of the periodic lattice with `n` cells per axis, and of ISC at its wave vectors.
fn compare(p: &dyn Packing, n: usize) -> f64 {
    compare_model(p, n, Model::Isc)
}

fn compare_model(p: &dyn Packing, n: usize, model: Model) -> f64 {
    let m = Material::PAPER;
    let params = p.default_params();
    let d = p.discrete(&params, &m);
    let (basis, coords) = lattice(&d);
    let dims = basis.len();
    let map = dof_map(d.dim);
    let nd = map.len();
    let cells = n.pow(dims as u32);
    let index = |c: &[i64]| -> usize {
        c.iter()
            .fold(0usize, |acc, &x| acc * n + x.rem_euclid(n as i64) as usize)
    };
    let mut kmat = DMatrix::<f64>::zeros(cells * nd, cells * nd);
    for cell in 0..cells {
        let mut c = vec![0i64; dims];
        let mut rest = cell;
        for a in (0..dims).rev() {
            c[a] = (rest % n) as i64;
            rest /= n;
        }
        for (contact, off) in d.contacts.iter().zip(&coords) {
            let nb: Vec<i64> = c.iter().zip(off).map(|(a, b)| a + b).collect();
            let (i0, i1) = (index(&c), index(&nb));
            let h = contact_hessian(&contact.k, &contact.k_hat, &contact.k_bar, &contact.k_bbar);
            // Keep the dimension's DOFs: global (block-local) 0..6 → kept index.
            for (a, &ga) in map.iter().enumerate() {
                for (b, &gb) in map.iter().enumerate() {
                    for (sa, ia) in [(0usize, i0), (6, i1)] {
                        for (sb, ib) in [(0usize, i0), (6, i1)] {
                            kmat[(ia * nd + a, ib * nd + b)] += h[(sa + ga, sb + gb)];
                        }
                    }
                }
            }
        }
    }
    let masses = d.dof_masses();
    let scale: Vec<f64> = (0..cells * nd)
        .map(|i| 1.0 / masses[i % nd].sqrt())
        .collect();
    let a = DMatrix::from_fn(cells * nd, cells * nd, |i, j| {
        kmat[(i, j)] * scale[i] * scale[j]
    });
    let mut lattice_w2: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().copied().collect();
    lattice_w2.sort_by(f64::total_cmp);

    // Allowed wave vectors: ξ·A_j = 2π m_j / n.
    let mut bmat = DMatrix::<f64>::zeros(dims, 3);
    for (j, v) in basis.iter().enumerate() {
        bmat.set_row(j, &v.transpose());
    }
    let recip = bmat.pseudo_inverse(1e-14).unwrap(); // 3 × dims: ξ = recip · (2π m / n)
    let solver = Dispersion::new(p, &params, &m).unwrap();
    let mut isc = Vec::new();
    for cell in 0..cells {
        let mut phase = DMatrix::<f64>::zeros(dims, 1);
        let mut rest = cell;
        for a in (0..dims).rev() {
            phase[(a, 0)] = 2.0 * std::f64::consts::PI * (rest % n) as f64 / n as f64;
            rest /= n;
        }
        let xi = &recip * phase;
        let v = Vector3::new(xi[0], xi[1], xi[2]);
        let (norm, theta) = (v.norm(), v.y.atan2(v.x));
        assert!(v.z.abs() <= 1e-9 * norm.max(1.0) || dims == 3);
        let w2 = if dims == 3 && v.z != 0.0 {
            // Rays in the plane only: solve the general vector through the assembly directly.
            let r = solver.assemble3(model, &v, false).unwrap().r;
            let s: Vec<f64> = masses.iter().map(|m| 1.0 / m.sqrt()).collect();
            let mm = DMatrix::from_fn(nd, nd, |i, j| r[(i, j)] * s[i] * s[j]);
            mm.symmetric_eigen().eigenvalues.iter().copied().collect()
        } else {
            solver
                .omega2(model, Direction::radians(theta), norm)
                .unwrap()
        };
        isc.extend(w2);
    }
    isc.sort_by(f64::total_cmp);
    let top = lattice_w2.last().copied().unwrap();
    lattice_w2
        .iter()
        .zip(&isc)
        .map(|(a, b)| {
            // Exact zeros (rigid motions) compare absolutely against the largest ω².
            if b.abs() < 1e-9 * top {
                (a - b).abs() / top
            } else {
                ((a - b) / b).abs()
            }
        })
        .fold(0.0, f64::max)
}

#[test]
fn running_bond_12_by_12_periodic_lattice_equals_isc() {
    let err = compare(&RunningBond, 12);
    assert!(err <= 1e-10, "max relative difference {err:e}");
}

#[test]
fn stack_bond_periodic_lattice_equals_isc() {
    let err = compare(&StackBond, 10);
    assert!(err <= 1e-10, "max relative difference {err:e}");
}

#[test]
fn multi_leaf_wall_3d_periodic_lattice_equals_isc() {
    let err = compare(&MultiLeafWall, 4);
    assert!(err <= 1e-10, "max relative difference {err:e}");
}

#[test]
fn the_comparison_detects_a_wrong_model() {
    // SOC is not the lattice's Bloch symbol: the same comparison must fail clearly.
    let err = compare_model(&RunningBond, 12, Model::SOC);
    assert!(
        err > 1e-2,
        "SOC should differ from the lattice, got {err:e}"
    );
}
