//! The six-DOF lever-arm law of one directed contact of a 3D cell with several blocks
//! (DERIVATION.md §8), the 3D form of [`crate::stiffness::Lever2`].
//!
//! # Derivation
//! A contact of the cell joins block i (cell 0) to block j (cell R) through a face whose centre
//! is at x_i + p, so the lever arms are ℓ_i = p and ℓ_j = p − d (d = x_j + R − x_i). A rigid
//! block moves its face centre by u + θ × ℓ. Seen from block μ with its own lever arm a and its
//! neighbour ν's b (γ+: a = ℓ_i, b = ℓ_j; γ−: a = ℓ_j, b = ℓ_i), the face jump and the relative
//! rotation are
//!
//! ```text
//! δ = (u_ν + θ_ν × b) − (u_μ + θ_μ × a),     Δθ = θ_ν − θ_μ
//! V = ½ δ·K δ + ½ Δθ·K̿ Δθ
//! ```
//!
//! with K, K̿ the full symmetric 3×3 face blocks. With \[a\]× the cross-product matrix
//! (a × x = \[a\]× x), δ depends on θ_μ through −θ_μ × a = \[a\]× θ_μ, so ∂δ/∂u_μ = −I,
//! ∂δ/∂θ_μ = \[a\]×, ∂Δθ/∂θ_μ = −I and, with \[a\]×ᵀ = −\[a\]×,
//!
//! ```text
//! f_μ = −∂V/∂u_μ = K δ
//! τ_μ = −∂V/∂θ_μ = −\[a\]×ᵀ K δ + K̿ Δθ = a × f_μ + K̿ Δθ
//! ```
//!
//! V is the same from either side (δ and Δθ change sign together), so the two directions of a
//! contact give exactly opposite forces, and the torques balance about any point: on ν the
//! torque is b × (−f_μ) − K̿ Δθ, and (x_μ + a) = (x_ν + b) is the face centre, so the total
//! moment x_μ × f_μ + τ_μ + x_ν × f_ν + τ_ν = (x_μ + a − x_ν − b) × f_μ = 0: the law conserves
//! angular momentum. A rigid motion u = ω × x, θ = ω gives δ = ω × (x_ν + b − x_μ − a) = 0 and
//! Δθ = 0, hence no force.
//!
//! For one block (p = r, d = 2r: a = r, b = −r) δ = d + r × (θ_ν + θ_μ), which is the law of
//! [`super::law::Coeffs3`] with K̂ and K̄ written out in K and r; the one-block lattice keeps
//! that form, a cell's lattice runs this one (as in 2D).
//!
//! A fixed face (ground: u_ν = θ_ν = 0) is the same law with the neighbour's DOFs zero.
//!
//! [`Lever3::hessian`] builds the 12×12 Hessian over (u_μ, θ_μ, u_ν, θ_ν) from the linear maps
//! δ = L x, Δθ = T x as Lᵀ K L + Tᵀ K̿ T, independently of [`Lever3::force`].

use super::law::M3;

/// The lever-arm law of one directed contact of a 3D cell: K, K̿ and the two lever arms.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Lever3 {
    /// Face stiffness K, N/m (symmetric).
    pub k: M3,
    /// Face-rotation stiffness K̿, N·m (symmetric).
    pub kbb: M3,
    /// The own lever arm a (face centre − own centroid), m.
    pub a: [f64; 3],
    /// The neighbour's lever arm b (face centre − the neighbour's centroid), m.
    pub b: [f64; 3],
}

/// x × y.
#[inline(always)]
fn cross(x: [f64; 3], y: [f64; 3]) -> [f64; 3] {
    [
        x[1] * y[2] - x[2] * y[1],
        x[2] * y[0] - x[0] * y[2],
        x[0] * y[1] - x[1] * y[0],
    ]
}

/// m x.
#[inline(always)]
fn mul(m: &M3, x: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|r| m[r][0] * x[0] + m[r][1] * x[1] + m[r][2] * x[2])
}

/// The symmetric part of a 3×3 block (K, K̿ are symmetric by construction; averaging keeps the
/// two directions of a contact exactly opposite).
fn sym(m: &nalgebra::Matrix3<f64>) -> M3 {
    std::array::from_fn(|r| std::array::from_fn(|c| 0.5 * (m[(r, c)] + m[(c, r)])))
}

impl Lever3 {
    /// The law seen from the block with lever arm `a` (m), its neighbour's being `b` (m).
    pub fn new(
        k: &nalgebra::Matrix3<f64>,
        k_bbar: &nalgebra::Matrix3<f64>,
        a: [f64; 3],
        b: [f64; 3],
    ) -> Self {
        Lever3 {
            k: sym(k),
            kbb: sym(k_bbar),
            a,
            b,
        }
    }

    /// δ (m) and Δθ (rad) from the own DOFs `me` and the neighbour's `nb` (u1..θ3).
    #[inline(always)]
    fn jumps(&self, me: &[f64; 6], nb: &[f64; 6]) -> ([f64; 3], [f64; 3]) {
        let tn = cross([nb[3], nb[4], nb[5]], self.b);
        let tm = cross([me[3], me[4], me[5]], self.a);
        (
            std::array::from_fn(|c| (nb[c] + tn[c]) - (me[c] + tm[c])),
            std::array::from_fn(|c| nb[3 + c] - me[3 + c]),
        )
    }

    /// Force and torque on μ (N ×3, N·m ×3) from its DOFs `me` and the neighbour's `nb`.
    #[inline(always)]
    pub fn force(&self, me: &[f64; 6], nb: &[f64; 6]) -> [f64; 6] {
        let (delta, dt) = self.jumps(me, nb);
        let f = mul(&self.k, delta);
        let arm = cross(self.a, f);
        let tw = mul(&self.kbb, dt);
        [
            f[0],
            f[1],
            f[2],
            arm[0] + tw[0],
            arm[1] + tw[1],
            arm[2] + tw[2],
        ]
    }

    /// Contact energy V, J (the same from either direction).
    pub fn energy(&self, me: &[f64; 6], nb: &[f64; 6]) -> f64 {
        let (delta, dt) = self.jumps(me, nb);
        let (f, tw) = (mul(&self.k, delta), mul(&self.kbb, dt));
        0.5 * (0..3).map(|c| delta[c] * f[c] + dt[c] * tw[c]).sum::<f64>()
    }

    /// The 12×12 Hessian of V over (u_μ, θ_μ, u_ν, θ_ν), row-major, from the linear maps.
    pub fn hessian(&self) -> [[f64; 12]; 12] {
        // [v]× with [v]× x = v × x.
        let skew =
            |v: [f64; 3]| -> M3 { [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]] };
        let (sa, sb) = (skew(self.a), skew(self.b));
        // δ = −u_μ + [a]× θ_μ + u_ν − [b]× θ_ν;  Δθ = −θ_μ + θ_ν.
        let l: [[f64; 12]; 3] = std::array::from_fn(|p| {
            let mut r = [0.0; 12];
            r[p] = -1.0;
            r[6 + p] = 1.0;
            for q in 0..3 {
                r[3 + q] = sa[p][q];
                r[9 + q] = -sb[p][q];
            }
            r
        });
        let t: [[f64; 12]; 3] = std::array::from_fn(|p| {
            let mut r = [0.0; 12];
            r[3 + p] = -1.0;
            r[9 + p] = 1.0;
            r
        });
        let mut out = [[0.0; 12]; 12];
        for (i, row) in out.iter_mut().enumerate() {
            for (j, cell) in row.iter_mut().enumerate() {
                let mut v = 0.0;
                for p in 0..3 {
                    for q in 0..3 {
                        v += l[p][i] * self.k[p][q] * l[q][j] + t[p][i] * self.kbb[p][q] * t[q][j];
                    }
                }
                *cell = v;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    fn law() -> Lever3 {
        let k = Matrix3::new(3.0, 0.4, -0.2, 0.4, 2.0, 0.1, -0.2, 0.1, 5.0) * 1e9;
        let kbb = Matrix3::new(2.0, 0.3, 0.0, 0.3, 1.0, -0.1, 0.0, -0.1, 4.0) * 1e5;
        Lever3::new(&k, &kbb, [0.1, -0.03, 0.05], [-0.12, 0.02, 0.04])
    }

    #[test]
    fn a_rigid_motion_gives_no_force_and_the_moments_balance() {
        let l = law();
        // x_μ = 0, x_ν = a − b (the face centre is shared).
        let xn = [l.a[0] - l.b[0], l.a[1] - l.b[1], l.a[2] - l.b[2]];
        let (w, v) = ([0.3, -0.2, 0.7], [1e-3, 2e-3, -1e-3]);
        let at = |x: [f64; 3]| -> [f64; 6] {
            let r = cross(w, x);
            [v[0] + r[0], v[1] + r[1], v[2] + r[2], w[0], w[1], w[2]]
        };
        let f = l.force(&at([0.0; 3]), &at(xn));
        let scale = 1e9 * 1e-3;
        assert!(f.iter().all(|c| c.abs() < 1e-12 * scale), "{f:?}");
        // Arbitrary DOFs: the neighbour's force from its own view is −f, the moments cancel.
        let me = [1e-4, -2e-4, 3e-4, 1e-3, -5e-4, 2e-3];
        let nb = [-3e-4, 1e-4, 2e-4, -2e-3, 1e-3, 5e-4];
        let back = Lever3 {
            a: l.b,
            b: l.a,
            ..l
        };
        let (fm, fn_) = (l.force(&me, &nb), back.force(&nb, &me));
        for c in 0..3 {
            assert!((fm[c] + fn_[c]).abs() <= 1e-12 * fm[c].abs().max(1.0));
        }
        let mom = cross(xn, [fn_[0], fn_[1], fn_[2]]);
        for c in 0..3 {
            let total = fm[3 + c] + fn_[3 + c] + mom[c];
            assert!(
                total.abs() <= 1e-9 * fm[3 + c].abs().max(1.0),
                "{c}: {total}"
            );
        }
    }

    #[test]
    fn the_hessian_gives_the_force_and_twice_the_energy() {
        let l = law();
        let x: [f64; 12] = std::array::from_fn(|i| ((i * 7 + 3) % 11) as f64 * 1e-4 - 5e-4);
        let (me, nb): ([f64; 6], [f64; 6]) = (
            std::array::from_fn(|i| x[i]),
            std::array::from_fn(|i| x[6 + i]),
        );
        let h = l.hessian();
        let hx: Vec<f64> = (0..12)
            .map(|i| (0..12).map(|j| h[i][j] * x[j]).sum())
            .collect();
        let f = l.force(&me, &nb);
        for c in 0..6 {
            assert!((f[c] + hx[c]).abs() <= 1e-9 * f[c].abs().max(1.0), "{c}");
        }
        let xhx: f64 = (0..12).map(|i| x[i] * hx[i]).sum();
        assert!((0.5 * xhx - l.energy(&me, &nb)).abs() <= 1e-12 * xhx.abs());
    }
}
