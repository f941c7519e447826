//! Jacobi-preconditioned conjugate gradients with residual replacement: the one static solver of
//! both simulators ([`crate::static_solve`] in 2D, [`crate::three::static_solve`] in 3D).
//!
//! The load is first scaled by a power of two near its norm (exact, so a load of 1e300 N solves
//! like one of 1 N). Recursively updated CG residuals drift from the true ones: on a flexural
//! problem (a cantilevered wall pushed out of its plane) they fall below the tolerance while
//! ‖F − K u‖ is still 100 times above it. So every 50 iterations, and whenever the recursion
//! says "converged", the true residual is computed from scratch; where the two have parted, CG
//! restarts from the true one. It stops when the true residual meets the tolerance, when the
//! backward error reaches ε, when it stagnates within 50 ε, or when the iterations run out.
//!
//! Where it stops falling, it has met the limit of floating point: a flexural state's spring
//! forces are differences of large rigid-body terms, so ‖F − K u‖ cannot be computed below
//! about ε ‖K‖ ‖u‖, which may be 1e-11 ‖F‖. The measure that stays meaningful there is the
//! normwise backward error (Rigal and Gaches), reported beside the relative residual.

/// A field of per-block DOF components, as CG sees it: `N` slices of one value per block.
pub trait Components<const N: usize>: Clone {
    /// The components, read.
    fn parts(&self) -> [&[f64]; N];
    /// The components, written.
    fn parts_mut(&mut self) -> [&mut [f64]; N];
}

/// What a solve reached.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// CG iterations, over all restarts.
    pub iterations: usize,
    /// ‖F − K u‖_w / ‖F‖_w of the returned u, computed from scratch (NaN if the load or the
    /// iteration was not finite).
    pub relative_residual: f64,
    /// ‖F − K u‖_w / (‖K‖ ‖u‖ + ‖F‖_w): u solves exactly a problem whose K and F are this
    /// close to the given ones, relatively. ‖K‖ is taken as its largest scaled diagonal entry, a
    /// lower bound of the norm, so the figure errs on the high side.
    pub backward_error: f64,
}

/// Iterations between two computations of the true residual.
const CHECK_EVERY: usize = 50;

/// The recursive residual below this share of the true one has drifted from it.
const DRIFT: f64 = 0.1;

/// A backward error this small is rounding (a few ε): iterating further changes nothing.
const FLOOR: f64 = f64::EPSILON;

/// A backward error from which a solve that stops falling is called stagnant (50 ε): the
/// residual of CG may rise for thousands of iterations before it falls, far from the floor.
const NEAR_FLOOR: f64 = 50.0 * f64::EPSILON;

/// Iterations before a solve may be called stagnant.
const MIN_STAGNANT: usize = 2000;

fn dot<V: Components<N>, const N: usize>(a: &V, b: &V, w: &[f64; N]) -> f64 {
    a.parts()
        .iter()
        .zip(b.parts())
        .zip(w)
        .map(|((x, y), wc)| wc * x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>())
        .sum()
}

/// y += a x.
fn axpy<V: Components<N>, const N: usize>(y: &mut V, a: f64, x: &V) {
    for (yc, xc) in y.parts_mut().into_iter().zip(x.parts()) {
        yc.iter_mut().zip(xc).for_each(|(v, u)| *v += a * u);
    }
}

/// out = x / d, component by component: the Jacobi preconditioner of diagonal d.
fn divide<V: Components<N>, const N: usize>(x: &V, d: &V, out: &mut V) {
    for ((oc, xc), dc) in out.parts_mut().into_iter().zip(x.parts()).zip(d.parts()) {
        for ((o, v), dv) in oc.iter_mut().zip(xc).zip(dc) {
            *o = v / dv;
        }
    }
}

/// r = b − A x, from scratch.
fn true_residual<V: Components<N>, const N: usize>(
    apply: &impl Fn(&V, &mut V),
    b: &V,
    x: &V,
    r: &mut V,
) {
    apply(x, r);
    for (rc, bc) in r.parts_mut().into_iter().zip(b.parts()) {
        rc.iter_mut().zip(bc).for_each(|(v, bv)| *v = bv - *v);
    }
}

/// Solves A u = `load` (A symmetric positive definite, applied by `apply`, its diagonal `diag`)
/// to ‖load − A u‖_w ≤ `tol` ‖load‖_w, the norm weighting component c by `weights[c]`, in at
/// most `max_iter` iterations; returns u with what was reached.
pub fn solve<V: Components<N>, const N: usize>(
    apply: impl Fn(&V, &mut V),
    diag: &V,
    load: &V,
    weights: [f64; N],
    tol: f64,
    max_iter: usize,
) -> (Outcome, V) {
    let mut x = load.clone();
    x.parts_mut()
        .into_iter()
        .for_each(|c| c.iter_mut().for_each(|v| *v = 0.0));
    let norm = dot(load, load, &weights).sqrt();
    if norm == 0.0 {
        let reached = Outcome {
            iterations: 0,
            relative_residual: 0.0,
            backward_error: 0.0,
        };
        return (reached, x);
    }
    if !norm.is_finite() {
        let failed = Outcome {
            iterations: 0,
            relative_residual: f64::NAN,
            backward_error: f64::NAN,
        };
        return (failed, x);
    }
    // A power of two: the scaling and its undoing are exact.
    let scale = 2f64.powi(norm.log2().round() as i32);
    let mut b = load.clone();
    b.parts_mut()
        .into_iter()
        .for_each(|c| c.iter_mut().for_each(|v| *v /= scale));
    let norm_b = norm / scale;
    // In the weighted norms: forces by w, displacements by 1/w, K by W^½ K W^½.
    let norm_k = diag
        .parts()
        .iter()
        .zip(&weights)
        .flat_map(|(dc, wc)| dc.iter().map(move |d| wc * d))
        .fold(0.0, f64::max);
    let inverse = weights.map(|wc| 1.0 / wc);
    let backward =
        |residual: f64, x: &V| residual * norm_b / (norm_k * dot(x, x, &inverse).sqrt() + norm_b);
    let unit = [1.0; N];
    let (mut r, mut z, mut p, mut q, mut t) =
        (b.clone(), b.clone(), b.clone(), b.clone(), b.clone());
    divide(&r, diag, &mut z);
    p.clone_from(&z);
    // The preconditioned inner products are plain: M⁻¹ carries the scaling.
    let mut rz = dot(&r, &z, &unit);
    let mut it = 0;
    let mut residual = 1.0;
    let mut checked = 0;
    // The best true residual at each check, to see it stop falling.
    let mut history: Vec<(usize, f64)> = vec![(0, 1.0)];
    while it < max_iter {
        apply(&p, &mut q);
        let alpha = rz / dot(&p, &q, &unit);
        if !alpha.is_finite() {
            break;
        }
        axpy(&mut x, alpha, &p);
        axpy(&mut r, -alpha, &q);
        it += 1;
        let recursive = dot(&r, &r, &weights).sqrt() / norm_b;
        if recursive <= 0.5 * tol || it % CHECK_EVERY == 0 || it == max_iter {
            true_residual(&apply, &b, &x, &mut t);
            residual = dot(&t, &t, &weights).sqrt() / norm_b;
            checked = it;
            let best = history.last().map_or(1.0, |h| h.1).min(residual);
            history.push((it, best));
            let eta = backward(residual, &x);
            if !residual.is_finite() || residual <= tol || eta <= FLOOR {
                break;
            }
            // Stagnation near the floor: no halving over the later half of the iterations.
            let half = history.partition_point(|h| h.0 < it / 2);
            if eta <= NEAR_FLOOR && it >= MIN_STAGNANT && history[half].1 <= 2.0 * best {
                break;
            }
            // Where the recursion has drifted from the truth, or claims a convergence the truth
            // denies, CG restarts from the true residual (keeping the direction instead stalls
            // at the drifted level).
            if recursive < DRIFT * residual || recursive <= 0.5 * tol {
                r.clone_from(&t);
                divide(&r, diag, &mut z);
                p.clone_from(&z);
                rz = dot(&r, &z, &unit);
                continue;
            }
        }
        divide(&r, diag, &mut z);
        let rz_new = dot(&r, &z, &unit);
        let beta = rz_new / rz;
        rz = rz_new;
        for (pc, zc) in p.parts_mut().into_iter().zip(z.parts()) {
            pc.iter_mut()
                .zip(zc)
                .for_each(|(pv, zv)| *pv = zv + beta * *pv);
        }
    }
    if checked != it {
        true_residual(&apply, &b, &x, &mut t);
        residual = dot(&t, &t, &weights).sqrt() / norm_b;
    }
    let backward_error = backward(residual, &x);
    x.parts_mut()
        .into_iter()
        .for_each(|c| c.iter_mut().for_each(|v| *v *= scale));
    let reached = Outcome {
        iterations: it,
        relative_residual: residual,
        backward_error,
    };
    (reached, x)
}
