//! The six-DOF stiffness of one directed contact of a one-block 3D packing, taken from the same
//! 3×3 blocks K, K̂, K̄, K̿ as the dispersion engine (`ContactBlocks`), and the contact energy
//! and forces derived from it (DERIVATION.md §1–3).
//!
//! # Derivation
//! Block μ and its neighbour ν at x + 2s·r (s = +1: γ+, ν is μ's "+" block; s = −1: γ−, μ is
//! the "+" block of ν's contact). With d = u_ν − u_μ, S = θ_ν + θ_μ, D = θ_ν − θ_μ (3-vectors),
//! the contact's Δu = s·d, Σθ = S, Δθ = s·D, so
//!
//! ```text
//! V = ½ Δu·K Δu − Δu·K̂ Σθ + ½ Σθ·K̄ Σθ + ½ Δθ·K̿ Δθ
//!   = ½ d·K d − d·K̂_s S + ½ S·K̄ S + ½ D·K̿ D,          K̂_s = s K̂
//! ```
//!
//! (s² = 1). K, K̄, K̿ are symmetric; ∂d/∂u_μ = −1, ∂S/∂θ_μ = +1, ∂D/∂θ_μ = −1 give
//!
//! ```text
//! f_μ = −∂V/∂u_μ = K d − K̂_s S
//! τ_μ = −∂V/∂θ_μ = K̂_sᵀ d − K̄ S + K̿ D
//! ```
//!
//! which is the 2D law of [`crate::stiffness::Coeffs2`] with the full 3×3 blocks. Summed over
//! s = ±1 it is DERIVATION.md §3: m ü = Σ_γ K(u⁺ − 2u + u⁻) − K̂(θ⁺ − θ⁻) and
//! I θ̈ = Σ_γ K̂ᵀ(u⁺ − u⁻) − K̄(θ⁺ + 2θ + θ⁻) + K̿(θ⁺ − 2θ + θ⁻). One formula serves both
//! directions, so the two blocks of a contact get exactly opposite forces, and a rigid motion
//! (u = ω × x, θ = ω) gives d = 2s ω × r, S = 2ω, D = 0 and f = 2s(K(ω × r) − K̂ω) = 0, since
//! K̂ω = Σ k_i e_i (r × e_i)·ω = K(ω × r) face by face: the law conserves angular momentum.
//!
//! A fixed face (ground: u_ν = θ_ν = 0) is the same law with d = −u_μ, S = θ_μ, D = −θ_μ
//! ([`super::split::Pair`] forms d, S, D from the two blocks' DOFs for the kernel).
//!
//! The Hessian of V over (u_μ, θ_μ, u_ν, θ_ν) is, for s = +1, DERIVATION.md §2's
//! `[[K, K̂, −K, K̂], [K̂ᵀ, K̄+K̿, −K̂ᵀ, K̄−K̿], [−K, −K̂, K, −K̂], [K̂ᵀ, K̄−K̿, −K̂ᵀ, K̄+K̿]]`;
//! [`Coeffs3::hessian`] builds it from the linear maps d, S, D instead, independently of
//! [`Coeffs3::force`], so the tests compare two derivations.

use super::lever::Lever3;
use continuumnize_runtime::packing::ContactBlocks;

/// A 3×3 matrix, row-major.
pub type M3 = [[f64; 3]; 3];

/// The six-DOF stiffness of one directed contact: K, s·K̂, K̄, K̿ (36 numbers).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coeffs3 {
    /// K, N/m (symmetric).
    pub k: M3,
    /// s·K̂, N.
    pub kh: M3,
    /// K̄, N·m (symmetric).
    pub kb: M3,
    /// K̿, N·m (symmetric).
    pub kbb: M3,
}

/// The symmetric part of a 3×3 block: K, K̄, K̿ are symmetric by construction, and averaging
/// keeps the forces exactly symmetric (as the 2D law does for K12).
fn sym(m: &nalgebra::Matrix3<f64>) -> M3 {
    std::array::from_fn(|a| std::array::from_fn(|b| 0.5 * (m[(a, b)] + m[(b, a)])))
}

impl Coeffs3 {
    /// The blocks of a contact, for the direction s = +1 (γ+) or −1 (γ−).
    pub fn from_blocks(c: &ContactBlocks, sign: f64) -> Self {
        Coeffs3 {
            k: sym(&c.k),
            kh: std::array::from_fn(|a| std::array::from_fn(|b| sign * c.k_hat[(a, b)])),
            kb: sym(&c.k_bar),
            kbb: sym(&c.k_bbar),
        }
    }

    /// Force and torque on μ (N ×3, N·m ×3) from d = u_ν − u_μ, S = θ_ν + θ_μ, D = θ_ν − θ_μ.
    #[inline(always)]
    pub fn force(&self, d: [f64; 3], s: [f64; 3], dd: [f64; 3]) -> [f64; 6] {
        let (k, h, b, bb) = (&self.k, &self.kh, &self.kb, &self.kbb);
        let mut out = [0.0; 6];
        for a in 0..3 {
            out[a] = k[a][0] * d[0] + k[a][1] * d[1] + k[a][2] * d[2]
                - (h[a][0] * s[0] + h[a][1] * s[1] + h[a][2] * s[2]);
            out[3 + a] = h[0][a] * d[0] + h[1][a] * d[1] + h[2][a] * d[2]
                - (b[a][0] * s[0] + b[a][1] * s[1] + b[a][2] * s[2])
                + (bb[a][0] * dd[0] + bb[a][1] * dd[1] + bb[a][2] * dd[2]);
        }
        out
    }

    /// Contact energy V, J, from the own DOFs and the neighbour's (the same either direction).
    pub fn energy(&self, me: &[f64; 6], nb: &[f64; 6]) -> f64 {
        let d = [nb[0] - me[0], nb[1] - me[1], nb[2] - me[2]];
        let s = [nb[3] + me[3], nb[4] + me[4], nb[5] + me[5]];
        let dd = [nb[3] - me[3], nb[4] - me[4], nb[5] - me[5]];
        let quad = |m: &M3, x: &[f64; 3], y: &[f64; 3]| -> f64 {
            (0..3)
                .map(|a| (0..3).map(|b| x[a] * m[a][b] * y[b]).sum::<f64>())
                .sum()
        };
        0.5 * quad(&self.k, &d, &d) - quad(&self.kh, &d, &s)
            + 0.5 * quad(&self.kb, &s, &s)
            + 0.5 * quad(&self.kbb, &dd, &dd)
    }

    /// The 12×12 Hessian of V over (u_μ, θ_μ, u_ν, θ_ν), row-major, from the linear maps.
    pub fn hessian(&self) -> [[f64; 12]; 12] {
        // d = x[6..9] − x[0..3], S = x[9..12] + x[3..6], D = x[9..12] − x[3..6].
        let map = |lo: usize, hi: usize, sl: f64, sh: f64| -> [[f64; 12]; 3] {
            std::array::from_fn(|p| {
                let mut r = [0.0; 12];
                r[lo + p] = sl;
                r[hi + p] = sh;
                r
            })
        };
        let dm = map(0, 6, -1.0, 1.0);
        let sm = map(3, 9, 1.0, 1.0);
        let tm = map(3, 9, -1.0, 1.0);
        let mut out = [[0.0; 12]; 12];
        for (a, row) in out.iter_mut().enumerate() {
            for (b, cell) in row.iter_mut().enumerate() {
                let mut v = 0.0;
                for p in 0..3 {
                    for q in 0..3 {
                        v += dm[p][a] * self.k[p][q] * dm[q][b];
                        v -= dm[p][a] * self.kh[p][q] * sm[q][b]
                            + sm[q][a] * self.kh[p][q] * dm[p][b];
                        v += sm[p][a] * self.kb[p][q] * sm[q][b];
                        v += tm[p][a] * self.kbb[p][q] * tm[q][b];
                    }
                }
                *cell = v;
            }
        }
        out
    }
}

/// The law of a directed contact: a one-block packing's blocks, or a cell's lever arms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Law3 {
    /// K, s·K̂, K̄, K̿ of a one-block packing ([`Coeffs3`]).
    Blocks(Coeffs3),
    /// K, K̿ and the lever arms of a cell's contact ([`Lever3`]).
    Lever(Lever3),
}

impl Law3 {
    /// Contact energy V, J, from the own DOFs and the neighbour's.
    pub fn energy(&self, me: &[f64; 6], nb: &[f64; 6]) -> f64 {
        match self {
            Law3::Blocks(c) => c.energy(me, nb),
            Law3::Lever(l) => l.energy(me, nb),
        }
    }

    /// The 12×12 Hessian of V over (u_μ, θ_μ, u_ν, θ_ν), from the linear maps.
    pub fn hessian(&self) -> [[f64; 12]; 12] {
        match self {
            Law3::Blocks(c) => c.hessian(),
            Law3::Lever(l) => l.hessian(),
        }
    }
}
