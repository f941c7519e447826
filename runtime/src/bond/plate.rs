//! The flexural branch of a wall open in z (a 3D cell whose lattice lies in its plane) to full
//! relative accuracy at small ξ, under every model.
//!
//! In the graded matrix A = Wᴴ H W the flexural ω² ∝ ξ⁴ is what is left once the rotations and
//! the in-plane motions that follow the slope of u3 cancel entries ∝ ξ²: solved as it is, it
//! carries an error ε/(ξa)². Here the rigid u3 column of W is replaced by the bending field
//! of the whole cell (Kirchhoff: per block u = (−i ξ_x z_b, −i ξ_y z_b, 1), θ = (i ξ_y, −i ξ_x, 0)),
//! whose relative motion at every face is second order in ξ and is computed as such:
//!
//! ```text
//! δ_x,y = −i ξ_x,y P_z ψ(y_d)      Δθ = (i ξ_y, −i ξ_x, 0) ψ(y_d)
//! δ_z   = e^{i y_i} (E(y_j) − E(y_i)),   E(y) = e^{−iy}(1 + iy) − 1 = Σ_{n≥2} (1−n)/n! (−iy)^n
//! ```
//!
//! with y_i = ξ·ℓ_i, y_j = ξ·ℓ_j, y_d = ξ·d, P_z the face centre's height and ψ = e^{iy} − 1;
//! y_jⁿ − y_iⁿ = −y_d h_n, h_n even in n carrying the factor y_i + y_j = ξ·(2p − d) taken from
//! the geometry. The bending column's entries bᴴHb = Σ δᴴKδ + Δθᴴ K̿ Δθ and bᴴHw are then
//! exact to rounding of their own size; the non-orthogonal mass is reduced by a factor that
//! keeps the bending column as it is and orthogonalises the others against it (a rank-one
//! correction of the identity, so the reduced matrix costs O(n²)). Derivatives (group
//! velocities) are carried along as dual numbers in ξ_x, ξ_y.
//!
//! A truncated model (order N, SOC, OC) differs from ISC only in the phase of each contact's
//! k^{ij}: φ_N = φ − r_N with the tail r_N = Σ_{m>N} (iy)^m/m! (the lever–lever part with its
//! own truncation, order 0 under OC). So H_N = H − Σ_c (k^{ij} r_N at (i, j), its adjoint at
//! (j, i)), and the bending row is ISC's less the tails' terms, each O(ξ^{N+1}) and computed as
//! such (the tail summed from its leading term). The rest of the matrix is the model's own
//! graded matrix.

use super::bloch::{Bloch, BlochPhase, Graded, taylor_psi};
use super::cell::Cell;
use super::hermitian::{C64, HermitianEigen, hermitian_eigen, hermitian_forms};
use crate::characteristic::Model;
use crate::discrete::Dim;
use crate::eigen::EigenError;
use continuumnize_spec::ir::{Truncation, Weight};
use nalgebra::{DMatrix, Vector3};

/// A complex number with its derivatives by ξ_x and ξ_y.
#[derive(Clone, Copy, Debug, PartialEq)]
struct D {
    v: C64,
    d: [C64; 2],
}

const ZERO: C64 = C64::new(0.0, 0.0);
const I: C64 = C64::new(0.0, 1.0);

impl D {
    fn constant(v: C64) -> D {
        D { v, d: [ZERO; 2] }
    }
    fn real(v: f64, d: [f64; 2]) -> D {
        D {
            v: C64::new(v, 0.0),
            d: [C64::new(d[0], 0.0), C64::new(d[1], 0.0)],
        }
    }
    fn conj(self) -> D {
        D {
            v: self.v.conj(),
            d: [self.d[0].conj(), self.d[1].conj()],
        }
    }
    fn times(self, s: f64) -> D {
        D {
            v: self.v * s,
            d: [self.d[0] * s, self.d[1] * s],
        }
    }
    fn scale(self, s: C64) -> D {
        D {
            v: self.v * s,
            d: [self.d[0] * s, self.d[1] * s],
        }
    }
}

impl std::ops::Add for D {
    type Output = D;
    fn add(self, o: D) -> D {
        D {
            v: self.v + o.v,
            d: [self.d[0] + o.d[0], self.d[1] + o.d[1]],
        }
    }
}

impl std::ops::Sub for D {
    type Output = D;
    fn sub(self, o: D) -> D {
        D {
            v: self.v - o.v,
            d: [self.d[0] - o.d[0], self.d[1] - o.d[1]],
        }
    }
}

impl std::ops::Mul for D {
    type Output = D;
    fn mul(self, o: D) -> D {
        D {
            v: self.v * o.v,
            d: [
                self.d[0] * o.v + self.v * o.d[0],
                self.d[1] * o.v + self.v * o.d[1],
            ],
        }
    }
}

/// e^{iy} and ψ = e^{iy} − 1 of a real dual y, ψ without cancellation ([`BlochPhase`]'s ISC
/// phase; dφ/dy = i e^{iy}).
fn phase(y: D) -> (D, D) {
    let p = BlochPhase::at(y.v.re, Truncation::Exact);
    let d = [p.dphi * y.d[0], p.dphi * y.d[1]];
    (D { v: -I * p.dphi, d }, D { v: p.psi, d })
}

/// E(y_j) − E(y_i) with E(y) = e^{−iy}(1 + iy) − 1, from a = y_j, b = y_i, y_d = b − a and
/// s = a + b, the last two given apart (from the geometry) so that neither cancels.
fn e_difference(a: D, b: D, yd: D, s: D) -> D {
    if a.v.re.abs().max(b.v.re.abs()) >= 0.5 {
        let e = |y: D| {
            let (ph, _) = phase(y);
            ph.conj() * (D::constant(C64::new(1.0, 0.0)) + y.scale(I))
        };
        return e(a) - e(b);
    }
    // Powers a^k, b^k, k = 0 … n, grown with n.
    const TOP: usize = 24;
    let one = D::constant(C64::new(1.0, 0.0));
    let mut pa = [one; TOP + 1];
    let mut pb = [one; TOP + 1];
    (pa[1], pb[1]) = (a, b);
    let mut sum = D::constant(ZERO);
    let mut fact = 1.0; // n!
    for n in 2..=TOP {
        (pa[n], pb[n]) = (pa[n - 1] * a, pb[n - 1] * b);
        fact *= n as f64;
        // h_n = (aⁿ − bⁿ)/(a − b): for even n, s Σ_k a^{2k} b^{n−2−2k}.
        let h = if n % 2 == 0 {
            let mut t = D::constant(ZERO);
            for k in 0..n / 2 {
                t = t + pa[2 * k] * pb[n - 2 - 2 * k];
            }
            s * t
        } else {
            let mut t = D::constant(ZERO);
            for k in 0..n {
                t = t + pa[k] * pb[n - 1 - k];
            }
            t
        };
        // (1 − n)/n! (−i)ⁿ.
        let minus_i_n = match n % 4 {
            0 => C64::new(1.0, 0.0),
            1 => C64::new(0.0, -1.0),
            2 => C64::new(-1.0, 0.0),
            _ => C64::new(0.0, 1.0),
        };
        let term = h.scale(minus_i_n * ((1.0 - n as f64) / fact));
        sum = sum + term;
        // Even n add to the real part, odd n to the imaginary one: each part to its own
        // relative precision.
        let big = pa[n].v.norm().max(pb[n].v.norm()) * n as f64 / fact;
        if n >= 3 && big <= 1e-18 * smaller_part(sum.v.re, sum.v.im) {
            break;
        }
    }
    // aⁿ − bⁿ = (a − b) h_n = −y_d h_n.
    sum * yd.scale(C64::new(-1.0, 0.0))
}

/// The smaller magnitude of a series' real and imaginary parts, a part that is exactly zero
/// (all its terms vanish, as the real part of E(y_j) − E(y_i) where y_i + y_j = 0) left out.
fn smaller_part(re: f64, im: f64) -> f64 {
    match (re == 0.0, im == 0.0) {
        (false, false) => re.abs().min(im.abs()),
        _ => re.abs().max(im.abs()),
    }
}

/// r_N(y) = e^{iy} − φ_N(y) = Σ_{m>N} (iy)^m/m!, the part of the exact phase that a Taylor
/// truncation of degree N leaves out (`None` for the exact phase), with dr_N/dy = i r_{N−1}
/// (r_{−1} = e^{iy}). Below |y| = 1 as the tail series itself, whose leading term dominates
/// (no cancellation); above it as ψ − ψ_N, both O(1) there.
fn tail(y: D, truncation: Truncation) -> Option<D> {
    let Truncation::Degree(n) = truncation else {
        return None;
    };
    let x = y.v.re;
    // (iy)^m/m! of magnitude t as a complex number.
    let power = |m: u32, t: f64| match m % 4 {
        0 => C64::new(t, 0.0),
        1 => C64::new(0.0, t),
        2 => C64::new(-t, 0.0),
        _ => C64::new(0.0, -t),
    };
    let mut top = 1.0; // yⁿ/n!
    for m in 1..=n {
        top *= x / f64::from(m);
    }
    let r = if x.abs() >= 1.0 {
        BlochPhase::at(x, Truncation::Exact).psi - taylor_psi(x, n)
    } else {
        // From m = n + 1 on, real and imaginary parts apart (as `taylor_psi`).
        let mut sum = C64::new(0.0, 0.0);
        let (mut m, mut term) = (n + 1, top * x / f64::from(n + 1));
        loop {
            sum += power(m, term);
            m += 1;
            term *= x / f64::from(m);
            // Each part to its own relative precision (the leading real and imaginary terms
            // differ by a factor y); the terms fall, so once one is below both, all are.
            if term == 0.0 || (m > n + 2 && term.abs() <= 1e-18 * smaller_part(sum.re, sum.im)) {
                break;
            }
        }
        sum
    };
    // r_{N−1} = r_N + (iy)^N/N!, the added term the larger (r_{−1} = ψ + 1 = e^{iy}).
    let dr = I * (r + power(n, top));
    Some(D {
        v: r,
        d: [dr * y.d[0], dr * y.d[1]],
    })
}

/// Whether the bending column applies: a 3D cell whose lattice lies in the plane z = 0, at a
/// non-zero in-plane ξ (every model: a truncated one differs from ISC by its phases' tails,
/// which the bending row takes apart).
pub(crate) fn applies(cell: &Cell, xi: &Vector3<f64>) -> bool {
    cell.dim == Dim::Three
        && cell.lattice.len() == 2
        && cell.lattice.iter().all(|l| l.z == 0.0)
        && xi.z == 0.0
        && (xi.x, xi.y) != (0.0, 0.0)
}

/// A point solved with the bending column: eigenpairs in W-coordinates (as
/// [`hermitian_eigen`] of the graded matrix gives them) and each branch's dλ/dξ_k.
pub(crate) struct PlateEigen {
    /// Eigenvalues ascending and unit eigenvectors in the coordinates of W.
    pub eig: HermitianEigen,
    /// dλ/dξ_k, k = x, y, z, of every branch (rad²/s² per rad/m; empty without gradients).
    pub d_lambda: Vec<[f64; 3]>,
}

/// Gap, relative to the pair, below which two eigenvalues count as one (their basis is then
/// chosen along the ray).
const DEGENERATE: f64 = 1e-12;

/// The point at in-plane ξ (`applies`) from the graded matrix `g` of the same point (its
/// gradient, if any, gives the other entries' derivatives); `None` where an overflow or a
/// bending column without a T3 part leaves it to the plain path.
pub(crate) fn solve(
    cell: &Cell,
    bloch: &Bloch,
    model: Model,
    xi: &Vector3<f64>,
    g: &Graded,
) -> Result<Option<PlateEigen>, EigenError> {
    let n = bloch.masses.len();
    let dofs = bloch.dofs;
    let t3 = 2;
    let scale = 1.0 / bloch.total_mass.sqrt();
    let xi_x = D::real(xi.x, [1.0, 0.0]);
    let xi_y = D::real(xi.y, [0.0, 1.0]);
    // The bending field's reference height: the mass centre (any height gives the same
    // answer; this one keeps the field nearly orthogonal to the in-plane translations).
    let z0 = cell
        .blocks
        .iter()
        .map(|b| b.mass * b.centroid.z)
        .sum::<f64>()
        / bloch.total_mass;
    // b per DOF (scaled so that its T_z coordinate is 1) and ∂b/∂ξ_k.
    let mut b = vec![D::constant(ZERO); n];
    for (k, blk) in cell.blocks.iter().enumerate() {
        let zc = blk.centroid.z - z0;
        let at = k * dofs;
        b[at] = xi_x.scale(-I * zc * scale);
        b[at + 1] = xi_y.scale(-I * zc * scale);
        b[at + 2] = D::constant(C64::new(scale, 0.0));
        b[at + 3] = xi_y.scale(I * scale);
        b[at + 4] = xi_x.scale(-I * scale);
    }
    // s_b = Wᵀ M b, the bending column in W-coordinates.
    let w = &bloch.w;
    let sb: Vec<D> = (0..n)
        .map(|j| {
            (0..n).fold(D::constant(ZERO), |acc, i| {
                acc + b[i].scale(C64::new(w[(i, j)] * bloch.masses[i], 0.0))
            })
        })
        .collect();
    // The bending row: bᴴHb and bᴴH w_j, per contact.
    let mut bb = D::constant(ZERO);
    let mut bw = vec![D::constant(ZERO); n];
    let (main, lever) = (model.truncation(Weight::Uu), model.truncation(Weight::Bar));
    for (c, stiffness) in cell.contacts.iter().zip(&bloch.contacts) {
        debug_assert_eq!((c.from, c.to), (stiffness.from, stiffness.to));
        let li = c.p;
        let lj = c.p - c.d;
        let dot = |v: &Vector3<f64>| D::real(xi.x * v.x + xi.y * v.y, [v.x, v.y]);
        let (yi, yj, ydd) = (dot(&li), dot(&lj), dot(&c.d));
        let s = dot(&(2.0 * c.p - c.d));
        let (phi, psi) = phase(ydd);
        let (ei, _) = phase(yi);
        let pz = cell.blocks[c.from].centroid.z + c.p.z - z0;
        let delta = [
            (xi_x * psi).scale(-I * pz * scale),
            (xi_y * psi).scale(-I * pz * scale),
            (ei * e_difference(yj, yi, ydd, s)).scale(C64::new(scale, 0.0)),
        ];
        let dtheta = [
            (xi_y * psi).scale(I * scale),
            (xi_x * psi).scale(-I * scale),
            D::constant(ZERO),
        ];
        let form = |m: &nalgebra::Matrix3<f64>, x: &[D; 3], y: &[D; 3]| {
            let mut acc = D::constant(ZERO);
            for r in 0..3 {
                for q in 0..3 {
                    if m[(r, q)] != 0.0 {
                        acc = acc + (x[r].conj() * y[q]).scale(C64::new(m[(r, q)], 0.0));
                    }
                }
            }
            acc
        };
        bb = bb + form(&c.k, &delta, &delta) + form(&c.k_bbar, &dtheta, &dtheta);
        // B_c w and Δθ(w) of every W column: φ (u_j + θ_j × ℓ_j) − (u_i + θ_i × ℓ_i).
        let (fi, fj) = (c.from * dofs, c.to * dofs);
        for (col, out) in bw.iter_mut().enumerate() {
            let at = |base: usize, l: &Vector3<f64>| {
                let u = Vector3::new(w[(base, col)], w[(base + 1, col)], w[(base + 2, col)]);
                let t = Vector3::new(w[(base + 3, col)], w[(base + 4, col)], w[(base + 5, col)]);
                (u + t.cross(l), t)
            };
            let (ui, ti) = at(fi, &li);
            let (uj, tj) = at(fj, &lj);
            if [ui, uj, ti, tj].iter().all(|v| *v == Vector3::zeros()) {
                continue;
            }
            let rel =
                |vj: f64, vi: f64| phi.scale(C64::new(vj, 0.0)) - D::constant(C64::new(vi, 0.0));
            let bwv = [rel(uj.x, ui.x), rel(uj.y, ui.y), rel(uj.z, ui.z)];
            let bwt = [rel(tj.x, ti.x), rel(tj.y, ti.y), rel(tj.z, ti.z)];
            *out = *out + form(&c.k, &delta, &bwv) + form(&c.k_bbar, &dtheta, &bwt);
        }
        // A truncated model: H_N = H − Σ_c (M r at (i, j), Mᵀ r̄ at (j, i)), each part of k^{ij}
        // with the tail of its own truncation.
        let r_main = tail(ydd, main);
        let r_lever = if lever == main {
            r_main
        } else {
            tail(ydd, lever)
        };
        let parts = [
            (&stiffness.k_ij_rest, r_main),
            (&stiffness.k_ij_lever, r_lever),
        ];
        let (qi, qj) = (&b[fi..fi + dofs], &b[fj..fj + dofs]);
        for (m, r) in parts {
            let Some(r) = r else { continue };
            // r Mᵀ q̄_i and r M q_j, once per part (a 3D block's six DOFs, `applies`).
            let row: [D; 6] = std::array::from_fn(|q| {
                (0..dofs).fold(D::constant(ZERO), |acc, a| {
                    acc + qi[a].conj().times(m[(a, q)])
                }) * r
            });
            let column: [D; 6] = std::array::from_fn(|a| {
                (0..dofs).fold(D::constant(ZERO), |acc, q| acc + qj[q].times(m[(a, q)])) * r
            });
            // bᴴ(M r at (i, j) + Mᵀ r̄ at (j, i))b = x + x̄, x = q_iᴴ M r q_j.
            let x = (0..dofs).fold(D::constant(ZERO), |acc, q| acc + row[q] * qj[q]);
            bb = bb - x - x.conj();
            // bᴴ(…)w = q_iᴴ M r w_j + conj(w_iᵀ M r q_j), w real.
            for (col, out) in bw.iter_mut().enumerate() {
                let (wi, wj) = (|a: usize| w[(fi + a, col)], |a: usize| w[(fj + a, col)]);
                if (0..dofs).all(|a| wi(a) == 0.0 && wj(a) == 0.0) {
                    continue;
                }
                let s1 = (0..dofs).fold(D::constant(ZERO), |acc, q| acc + row[q].times(wj(q)));
                let s2 = (0..dofs).fold(D::constant(ZERO), |acc, a| acc + column[a].times(wi(a)));
                *out = *out - s1 - s2.conj();
            }
        }
    }
    // Permuted order: the bending column first.
    let perm: Vec<usize> = std::iter::once(t3)
        .chain((0..n).filter(|&j| j != t3))
        .collect();
    // The mass in the permuted basis [b, the other W columns] is N = [[s, uᴴ], [u, I]]
    // (s = |s_b|², u = s_b off T3). Factored N = F Fᴴ with b's column kept as it is (the
    // point of the condensation) and the others orthogonalised against it:
    // F = [[α, 0], [v, G]], α = √s, v = u/α, G = (I − v vᴴ)^{1/2} = I − c v vᴴ, whose
    // √(1 − |v|²) = γ = |s_b,T3|/α comes without cancellation, c = 1/(1 + γ); then
    // F⁻¹ = [[1/α, 0], [l, H]], l = −v/(αγ), H = G⁻¹ = I + e v vᴴ, e = c/γ: the reduced
    // matrix F⁻¹ A F⁻ᴴ is A's other block B plus rank-one terms, O(n²).
    let m = n - 1;
    let alpha = sb.iter().map(|z| z.v.norm_sqr()).sum::<f64>().sqrt();
    let gamma = sb[t3].v.norm() / alpha;
    if !(alpha.is_finite() && gamma > 0.0 && gamma.is_finite()) {
        return Ok(None);
    }
    let c = 1.0 / (1.0 + gamma);
    let e = c / gamma;
    let v: Vec<C64> = (1..n).map(|q| sb[perm[q]].v / alpha).collect();
    let lo: Vec<C64> = v.iter().map(|z| -z / (alpha * gamma)).collect();
    let a00 = bb.v.re;
    // a = A's bending column below its corner, B = A's other block, h = H a.
    let a: Vec<C64> = (1..n).map(|q| bw[perm[q]].v.conj()).collect();
    let big_b = |q: usize, r: usize| g.a[(perm[q + 1], perm[r + 1])];
    let dot = |x: &[C64], y: &[C64]| -> C64 { x.iter().zip(y).map(|(x, y)| x.conj() * y).sum() };
    let va = dot(&v, &a);
    let h: Vec<C64> = a.iter().zip(&v).map(|(a, v)| a + v * (e * va)).collect();
    let bv: Vec<C64> = (0..m)
        .map(|q| (0..m).map(|r| big_b(q, r) * v[r]).sum())
        .collect();
    let beta = dot(&v, &bv).re;
    let mut reduced = DMatrix::from_element(n, n, ZERO);
    reduced[(0, 0)] = C64::new(a00 / (alpha * alpha), 0.0);
    for q in 0..m {
        let col = (lo[q] * a00 + h[q]) / alpha;
        reduced[(q + 1, 0)] = col;
        reduced[(0, q + 1)] = col.conj();
        for r in 0..m {
            // B + e(v (Bv)ᴴ + Bv vᴴ) + e²β v vᴴ (= H B H) + a₀₀ l lᴴ + h lᴴ + l hᴴ.
            reduced[(q + 1, r + 1)] = big_b(q, r)
                + (v[q] * bv[r].conj() + bv[q] * v[r].conj()) * e
                + v[q] * v[r].conj() * (e * e * beta)
                + lo[q] * lo[r].conj() * a00
                + h[q] * lo[r].conj()
                + lo[q] * h[r].conj();
        }
    }
    if !reduced.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
        return Ok(None);
    }
    let reduced = (&reduced + reduced.adjoint()) * C64::new(0.5, 0.0);
    let eig = hermitian_eigen(&reduced, true)?;
    // y' = F⁻ᴴ y'' (permuted substituted coordinates): y'_0 = y''_0/α + lᴴ y''_rest,
    // y'_rest = H y''_rest.
    let mut yp = DMatrix::from_element(n, n, ZERO);
    for col in 0..n {
        let rest: Vec<C64> = (1..n).map(|q| eig.vectors[(q, col)]).collect();
        yp[(0, col)] = eig.vectors[(0, col)] / alpha + dot(&lo, &rest);
        let vr = dot(&v, &rest) * e;
        for q in 0..m {
            yp[(q + 1, col)] = rest[q] + v[q] * vr;
        }
    }
    // Per in-plane axis: ∂A' (permuted, dense) and the bending row of ∂N (its only non-zero
    // one), and y₁ᴴ (∂A' − λ ∂N) y₂ from them.
    let axes = g.grad.len().min(2);
    let da: Vec<DMatrix<C64>> = (0..axes)
        .map(|k| {
            DMatrix::from_fn(n, n, |q, r| match (q, r) {
                (0, 0) => C64::new(bb.d[k].re, 0.0),
                (0, r) => bw[perm[r]].d[k],
                (q, 0) => bw[perm[q]].d[k].conj(),
                (q, r) => g.grad[k][(perm[q], perm[r])],
            })
        })
        .collect();
    let dn: Vec<(f64, Vec<C64>)> = (0..axes)
        .map(|k| {
            let corner = 2.0 * sb.iter().map(|z| (z.v.conj() * z.d[k]).re).sum::<f64>();
            (corner, (0..n).map(|r| sb[perm[r]].d[k].conj()).collect())
        })
        .collect();
    let derivative = |k: usize, lambda: f64, y1: &[C64], y2: &[C64]| -> C64 {
        let mut wa = ZERO;
        for q in 0..n {
            let row: C64 = (0..n).map(|r| da[k][(q, r)] * y2[r]).sum();
            wa += y1[q].conj() * row;
        }
        // y₁ᴴ ∂N y₂ = ∂N₀₀ ȳ₁₀ y₂₀ + ȳ₁₀ Σ_r ∂N₀ᵣ y₂ᵣ + (Σ_r ∂N₀ᵣ y₁ᵣ)‾ y₂₀.
        let (corner, row) = &dn[k];
        let off = |y: &[C64]| -> C64 { (1..n).map(|r| row[r] * y[r]).sum() };
        let wn = y1[0].conj() * y2[0] * *corner + y1[0].conj() * off(y2) + off(y1).conj() * y2[0];
        wa - wn * lambda
    };
    // Column `col` of a column-major n × n matrix.
    let column = |yp: &DMatrix<C64>, col: usize| -> Vec<C64> {
        yp.as_slice()[col * n..(col + 1) * n].to_vec()
    };
    // A cluster of equal eigenvalues (to DEGENERATE of the pair) has an arbitrary basis: the one
    // that diagonalises the derivative along the ray gives each branch its slope there, as the
    // plain path's does.
    if axes > 0 {
        let norm = xi.x.hypot(xi.y);
        let ray = [xi.x / norm, xi.y / norm];
        let mut start = 0;
        while start < n {
            let mut end = start + 1;
            while end < n
                && eig.values[end] - eig.values[end - 1]
                    <= DEGENERATE * eig.values[end - 1].abs().max(eig.values[end].abs())
            {
                end += 1;
            }
            let size = end - start;
            if size > 1 {
                let lambda = eig.values[start..end].iter().sum::<f64>() / size as f64;
                let ys: Vec<Vec<C64>> = (start..end).map(|c| column(&yp, c)).collect();
                let along = DMatrix::from_fn(size, size, |i, j| {
                    (0..axes)
                        .map(|k| derivative(k, lambda, &ys[i], &ys[j]) * ray[k])
                        .sum::<C64>()
                });
                let along = (&along + along.adjoint()) * C64::new(0.5, 0.0);
                let rot = hermitian_eigen(&along, true)?;
                for j in 0..size {
                    for q in 0..n {
                        yp[(q, start + j)] =
                            (0..size).map(|i| ys[i][q] * rot.vectors[(i, j)]).sum();
                    }
                }
            }
            start = end;
        }
    }
    // y = S y' in W-coordinates.
    let mut vectors = DMatrix::from_element(n, n, ZERO);
    for col in 0..n {
        for q in 1..n {
            vectors[(perm[q], col)] = yp[(q, col)];
        }
        for j in 0..n {
            vectors[(j, col)] += sb[j].v * yp[(0, col)];
        }
    }
    let mut d_lambda = Vec::new();
    if !g.grad.is_empty() {
        // `derivative(k, λ, y, y)` of every branch, its ∂A' part for all columns at once; ∂N's
        // part ∂N₀₀ |y₀|² + 2 Re(ȳ₀ Σ_r ∂N₀ᵣ y_r) per column.
        let forms: Vec<Vec<f64>> = da.iter().map(|a| hermitian_forms(a, &yp)).collect();
        // Along z (a phase convention of the leaves' offsets, not a wave of the open wall):
        // Hellmann–Feynman on the plain gradient, as the plain path gives it.
        let along_z = g.grad.get(2).map(|gz| hermitian_forms(gz, &vectors));
        for (col, &lambda) in eig.values.iter().enumerate() {
            let y = &yp.as_slice()[col * n..(col + 1) * n];
            let mut dl = [0.0; 3];
            for (k, dlk) in dl.iter_mut().enumerate().take(axes) {
                let (corner, row) = &dn[k];
                let off: C64 = (1..n).map(|r| row[r] * y[r]).sum();
                let wn = corner * y[0].norm_sqr() + 2.0 * (y[0].conj() * off).re;
                *dlk = forms[k][col] - lambda * wn;
            }
            if let Some(z) = &along_z {
                dl[2] = z[col];
            }
            d_lambda.push(dl);
        }
    }
    Ok(Some(PlateEigen {
        eig: HermitianEigen {
            values: eig.values,
            vectors,
            sweeps: eig.sweeps,
        },
        d_lambda,
    }))
}
