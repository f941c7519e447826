//! The in-plane stiffness of one directed contact, taken from the same blocks K, K̂, K̄, K̿ as the
//! dispersion engine, and the contact energy and forces derived from it (DERIVATION.md §1–3).
//!
//! For block μ and its neighbour ν at x + 2s·r (s = ±1), with d = u_ν − u_μ, S = θ_ν + θ_μ,
//! D = θ_ν − θ_μ, the contact energy V = ½ΔuKΔu − ΔuK̂Σθ + ½ΣθK̄Σθ + ½ΔθK̿Δθ (written for the
//! γ+ side, Δu = s·d, Δθ = s·D) gives on μ
//!
//! ```text
//! f_μ = −∂V/∂u_μ = K d − K̂_s S          τ_μ = −∂V/∂θ_μ = K̂_sᵀ d − K̄ S + K̿ D,    K̂_s = s K̂
//! ```
//!
//! so one formula serves both directions of a contact, and the two blocks of a contact receive
//! exactly opposite forces (the same floating-point products with opposite signs).

use continuumnize_runtime::packing::ContactBlocks;

/// The 2D (u1, u2, θ3) stiffness of one directed contact: 7 numbers.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coeffs2 {
    /// K11, N/m.
    pub k11: f64,
    /// K12 = K21, N/m.
    pub k12: f64,
    /// K22, N/m.
    pub k22: f64,
    /// s·K̂13, N.
    pub h1: f64,
    /// s·K̂23, N.
    pub h2: f64,
    /// K̄33, N·m.
    pub kb: f64,
    /// K̿33, N·m.
    pub kbb: f64,
}

impl Coeffs2 {
    /// The in-plane blocks of a contact, for the direction s = +1 (γ+) or −1 (γ−).
    pub fn from_blocks(c: &ContactBlocks, sign: f64) -> Self {
        Coeffs2 {
            k11: c.k[(0, 0)],
            // K is symmetric by construction; average to keep the force exactly symmetric.
            k12: 0.5 * (c.k[(0, 1)] + c.k[(1, 0)]),
            k22: c.k[(1, 1)],
            h1: sign * c.k_hat[(0, 2)],
            h2: sign * c.k_hat[(1, 2)],
            kb: c.k_bar[(2, 2)],
            kbb: c.k_bbar[(2, 2)],
        }
    }

    /// Force and torque on μ (N, N, N·m) from d = u_ν − u_μ, S = θ_ν + θ_μ, D = θ_ν − θ_μ.
    #[inline(always)]
    pub fn force(&self, d1: f64, d2: f64, s: f64, dd: f64) -> (f64, f64, f64) {
        (
            self.k11 * d1 + self.k12 * d2 - self.h1 * s,
            self.k12 * d1 + self.k22 * d2 - self.h2 * s,
            self.h1 * d1 + self.h2 * d2 - self.kb * s + self.kbb * dd,
        )
    }

    /// Contact energy V, J, from d, S, D (the same for either direction of the contact).
    pub fn energy(&self, d1: f64, d2: f64, s: f64, dd: f64) -> f64 {
        0.5 * (self.k11 * d1 * d1 + 2.0 * self.k12 * d1 * d2 + self.k22 * d2 * d2)
            - (self.h1 * d1 + self.h2 * d2) * s
            + 0.5 * self.kb * s * s
            + 0.5 * self.kbb * dd * dd
    }

    /// The diagonal of the contact's Hessian on μ's own DOFs: (K11, K22, K̄33 + K̿33).
    pub fn self_diagonal(&self) -> [f64; 3] {
        [self.k11, self.k22, self.kb + self.kbb]
    }

    /// The 6×6 Hessian of V over (u_μ, θ_μ, u_ν, θ_ν), row-major (DERIVATION.md §2).
    pub fn hessian(&self) -> [[f64; 6]; 6] {
        // V as a quadratic form in x = (u1μ, u2μ, θμ, u1ν, u2ν, θν): d = (x3 − x0, x4 − x1),
        // S = x5 + x2, D = x5 − x2. Build from the linear maps.
        let dmap = [
            [-1.0, 0.0, 0.0, 1.0, 0.0, 0.0],
            [0.0, -1.0, 0.0, 0.0, 1.0, 0.0],
        ];
        let smap = [0.0, 0.0, 1.0, 0.0, 0.0, 1.0];
        let tmap = [0.0, 0.0, -1.0, 0.0, 0.0, 1.0];
        let k = [[self.k11, self.k12], [self.k12, self.k22]];
        let h = [self.h1, self.h2];
        let mut out = [[0.0; 6]; 6];
        for (a, row) in out.iter_mut().enumerate() {
            for (b, cell) in row.iter_mut().enumerate() {
                let mut v = 0.0;
                for p in 0..2 {
                    for q in 0..2 {
                        v += dmap[p][a] * k[p][q] * dmap[q][b];
                    }
                    v -= dmap[p][a] * h[p] * smap[b] + smap[a] * h[p] * dmap[p][b];
                }
                v += smap[a] * self.kb * smap[b] + tmap[a] * self.kbb * tmap[b];
                *cell = v;
            }
        }
        out
    }
}
