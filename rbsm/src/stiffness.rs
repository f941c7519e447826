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
//!
//! # Several blocks per cell: the lever-arm law
//! A contact of a cell (DERIVATION.md §8) joins block i to block j with lever arms ℓ_i = p,
//! ℓ_j = p − d. Seen from block μ with its own lever arm a and its neighbour ν's lever arm b
//! (γ+: a = ℓ_i, b = ℓ_j; γ−: a = ℓ_j, b = ℓ_i), the face displacement jump is
//!
//! ```text
//! δ = (u_ν + θ_ν ẑ × b) − (u_μ + θ_μ ẑ × a),   ẑ × a = (−a_y, a_x)
//! f_μ = K δ        τ_μ = a × f_μ + K̿ (θ_ν − θ_μ)
//! ```
//!
//! from V = ½ δ·Kδ + ½ K̿ (θ_ν − θ_μ)², the same for both directions (δ changes sign). For one
//! block (p = r, d = 2r: a = r, b = −r) this is the law above with K̂ and K̄ written out; the
//! one-block lattice keeps [`Coeffs2`] (the packing's own K̂, K̄), a cell lattice uses
//! [`Lever2`]. [`Law`] holds either; the kernel dispatches once per run of blocks.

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

/// The lever-arm law of one directed contact of a cell: K (in-plane), K̿33 and the two lever
/// arms — 9 numbers.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Lever2 {
    /// K11, N/m.
    pub k11: f64,
    /// K12 = K21, N/m.
    pub k12: f64,
    /// K22, N/m.
    pub k22: f64,
    /// K̿33, N·m.
    pub kbb: f64,
    /// The own lever arm a (face centre − own centroid), m.
    pub a: [f64; 2],
    /// The neighbour's lever arm b (face centre − the neighbour's centroid), m.
    pub b: [f64; 2],
}

impl Lever2 {
    /// The law seen from the block with lever arm `a`, its neighbour's being `b`.
    pub fn new(k: &nalgebra::Matrix3<f64>, k_bbar33: f64, a: [f64; 2], b: [f64; 2]) -> Self {
        Lever2 {
            k11: k[(0, 0)],
            k12: 0.5 * (k[(0, 1)] + k[(1, 0)]),
            k22: k[(1, 1)],
            kbb: k_bbar33,
            a,
            b,
        }
    }

    /// The jump δ at the face from the own DOFs `me` and the neighbour's `nb` (u1, u2, θ3).
    #[inline(always)]
    fn jump(&self, me: [f64; 3], nb: [f64; 3]) -> (f64, f64) {
        (
            nb[0] - me[0] - nb[2] * self.b[1] + me[2] * self.a[1],
            nb[1] - me[1] + nb[2] * self.b[0] - me[2] * self.a[0],
        )
    }

    /// Force and torque on the own block (N, N, N·m).
    #[inline(always)]
    pub fn force(&self, me: [f64; 3], nb: [f64; 3]) -> (f64, f64, f64) {
        let (d1, d2) = self.jump(me, nb);
        let f1 = self.k11 * d1 + self.k12 * d2;
        let f2 = self.k12 * d1 + self.k22 * d2;
        (
            f1,
            f2,
            self.a[0] * f2 - self.a[1] * f1 + self.kbb * (nb[2] - me[2]),
        )
    }

    /// Force and torque on the own block from fixed ground (neighbour u = θ = 0).
    #[inline(always)]
    pub fn ground(&self, me: [f64; 3]) -> (f64, f64, f64) {
        let d1 = me[2] * self.a[1] - me[0];
        let d2 = -me[1] - me[2] * self.a[0];
        let f1 = self.k11 * d1 + self.k12 * d2;
        let f2 = self.k12 * d1 + self.k22 * d2;
        (f1, f2, self.a[0] * f2 - self.a[1] * f1 - self.kbb * me[2])
    }

    /// Contact energy V, J (the same for either direction).
    pub fn energy(&self, me: [f64; 3], nb: [f64; 3]) -> f64 {
        let (d1, d2) = self.jump(me, nb);
        let dd = nb[2] - me[2];
        0.5 * (self.k11 * d1 * d1 + 2.0 * self.k12 * d1 * d2 + self.k22 * d2 * d2)
            + 0.5 * self.kbb * dd * dd
    }

    /// The linear map x = (u_μ, θ_μ, u_ν, θ_ν) ↦ δ, two rows.
    fn jump_map(&self) -> [[f64; 6]; 2] {
        [
            [-1.0, 0.0, self.a[1], 1.0, 0.0, -self.b[1]],
            [0.0, -1.0, -self.a[0], 0.0, 1.0, self.b[0]],
        ]
    }

    /// The diagonal of the contact's Hessian on μ's own DOFs.
    pub fn self_diagonal(&self) -> [f64; 3] {
        let h = self.hessian();
        [h[0][0], h[1][1], h[2][2]]
    }

    /// The 6×6 Hessian of V over (u_μ, θ_μ, u_ν, θ_ν), row-major.
    pub fn hessian(&self) -> [[f64; 6]; 6] {
        let m = self.jump_map();
        let k = [[self.k11, self.k12], [self.k12, self.k22]];
        let t = [0.0, 0.0, -1.0, 0.0, 0.0, 1.0];
        let mut out = [[0.0; 6]; 6];
        for (r, row) in out.iter_mut().enumerate() {
            for (c, cell) in row.iter_mut().enumerate() {
                let mut v = 0.0;
                for p in 0..2 {
                    for q in 0..2 {
                        v += m[p][r] * k[p][q] * m[q][c];
                    }
                }
                *cell = v + t[r] * self.kbb * t[c];
            }
        }
        out
    }
}

/// The force law of one directed contact: the one-block law with the packing's own K̂, K̄, or
/// the lever-arm law of a cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Law {
    /// One block per cell, faces midway ([`Coeffs2`]).
    Sym(Coeffs2),
    /// Any cell contact ([`Lever2`]).
    Lever(Lever2),
}

impl Law {
    /// Force and torque on the own block from its DOFs `me` and the neighbour's `nb`.
    #[inline(always)]
    pub fn force(&self, me: [f64; 3], nb: [f64; 3]) -> (f64, f64, f64) {
        match self {
            Law::Sym(c) => c.force(nb[0] - me[0], nb[1] - me[1], nb[2] + me[2], nb[2] - me[2]),
            Law::Lever(l) => l.force(me, nb),
        }
    }

    /// Force and torque on the own block from fixed ground.
    #[inline(always)]
    pub fn ground(&self, me: [f64; 3]) -> (f64, f64, f64) {
        match self {
            Law::Sym(c) => c.force(-me[0], -me[1], me[2], -me[2]),
            Law::Lever(l) => l.ground(me),
        }
    }

    /// Contact energy V, J.
    pub fn energy(&self, me: [f64; 3], nb: [f64; 3]) -> f64 {
        match self {
            Law::Sym(c) => c.energy(nb[0] - me[0], nb[1] - me[1], nb[2] + me[2], nb[2] - me[2]),
            Law::Lever(l) => l.energy(me, nb),
        }
    }

    /// Contact energy V with fixed ground, J.
    pub fn ground_energy(&self, me: [f64; 3]) -> f64 {
        match self {
            Law::Sym(c) => c.energy(-me[0], -me[1], me[2], -me[2]),
            Law::Lever(l) => l.energy(me, [0.0; 3]),
        }
    }

    /// The diagonal of the contact's Hessian on the own DOFs.
    pub fn self_diagonal(&self) -> [f64; 3] {
        match self {
            Law::Sym(c) => c.self_diagonal(),
            Law::Lever(l) => l.self_diagonal(),
        }
    }

    /// The 6×6 Hessian over (own, neighbour) DOFs.
    pub fn hessian(&self) -> [[f64; 6]; 6] {
        match self {
            Law::Sym(c) => c.hessian(),
            Law::Lever(l) => l.hessian(),
        }
    }
}
