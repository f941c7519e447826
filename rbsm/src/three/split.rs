//! The kernel's form of a contact law that does not couple the in-plane DOFs (u1, u2, θ3) with
//! the out-of-plane ones (u3, θ1, θ2): every contact of a single-leaf wall whose faces have
//! n and t in the wall plane or n along z (K, K̿ diagonal in the face frame, r in the plane,
//! so r × n, r × t lie along z and r × s in the plane). Its 15 coefficients give the forces of
//! [`Coeffs3`] with 23 products instead of 45, exactly: the entries it drops are exact zeros.
//!
//! ```text
//! in plane:      f1 = K11 d1 + K12 d2 − K̂13 S3      τ3 = K̂13 d1 + K̂23 d2 − K̄33 S3 + K̿33 D3
//!                f2 = K12 d1 + K22 d2 − K̂23 S3
//! out of plane:  f3 = K33 d3 − K̂31 S1 − K̂32 S2
//!                τa = K̂3a d3 − Σ_b K̄ab S_b + Σ_b K̿ab D_b     (a, b ∈ {1, 2})
//! ```
//!
//! (K̂ here is s·K̂ of the directed contact.) [`Kernel3`] is the law the kernel runs: this one
//! when the contact allows it, else the full [`Coeffs3`], or for a cell with several blocks the
//! lever-arm law [`Lever3`]; the kernel matches once per segment.

use super::law::Coeffs3;
use super::lever::Lever3;

/// A decoupled contact law: 7 in-plane and 8 out-of-plane coefficients (N/m, N, N·m).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Split3 {
    /// K11, K12, K22, N/m.
    pub k: [f64; 3],
    /// s·K̂13, s·K̂23, N.
    pub h: [f64; 2],
    /// K̄33, K̿33, N·m.
    pub b3: [f64; 2],
    /// K33, N/m.
    pub k33: f64,
    /// s·K̂31, s·K̂32, N.
    pub g: [f64; 2],
    /// K̄11, K̄12, K̄22, N·m.
    pub b: [f64; 3],
    /// K̿11, K̿12, K̿22, N·m.
    pub c: [f64; 3],
}

impl Split3 {
    /// The decoupled form of `law`, if every coupling entry is exactly zero.
    pub fn of(law: &Coeffs3) -> Option<Self> {
        let (k, h, b, c) = (&law.k, &law.kh, &law.kb, &law.kbb);
        let couplings = [
            k[0][2], k[1][2], k[2][0], k[2][1], h[0][0], h[0][1], h[1][0], h[1][1], h[2][2],
            b[0][2], b[1][2], b[2][0], b[2][1], c[0][2], c[1][2], c[2][0], c[2][1],
        ];
        couplings.iter().all(|&v| v == 0.0).then(|| Split3 {
            k: [k[0][0], k[0][1], k[1][1]],
            h: [h[0][2], h[1][2]],
            b3: [b[2][2], c[2][2]],
            k33: k[2][2],
            g: [h[2][0], h[2][1]],
            b: [b[0][0], b[0][1], b[1][1]],
            c: [c[0][0], c[0][1], c[1][1]],
        })
    }

    /// Force and torque on μ from d = u_ν − u_μ, S = θ_ν + θ_μ, D = θ_ν − θ_μ.
    #[inline(always)]
    pub fn force(&self, d: [f64; 3], s: [f64; 3], dd: [f64; 3]) -> [f64; 6] {
        let (k, h, g, b, c) = (self.k, self.h, self.g, self.b, self.c);
        [
            k[0] * d[0] + k[1] * d[1] - h[0] * s[2],
            k[1] * d[0] + k[2] * d[1] - h[1] * s[2],
            self.k33 * d[2] - (g[0] * s[0] + g[1] * s[1]),
            g[0] * d[2] - (b[0] * s[0] + b[1] * s[1]) + (c[0] * dd[0] + c[1] * dd[1]),
            g[1] * d[2] - (b[1] * s[0] + b[2] * s[1]) + (c[1] * dd[0] + c[2] * dd[1]),
            h[0] * d[0] + h[1] * d[1] - self.b3[0] * s[2] + self.b3[1] * dd[2],
        ]
    }
}

/// The law the kernel runs for one directed contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kernel3 {
    /// In-plane and out-of-plane DOFs decoupled ([`Split3`]).
    Split(Split3),
    /// Any contact ([`Coeffs3`]).
    Full(Coeffs3),
    /// A contact of a cell with several blocks ([`Lever3`]).
    Lever(Lever3),
}

impl Kernel3 {
    /// The fastest exact form of `law`.
    pub fn of(law: &Coeffs3) -> Self {
        Split3::of(law).map_or(Kernel3::Full(*law), Kernel3::Split)
    }
}

/// A force law the kernel's inner loops are compiled for.
pub trait Pair {
    /// Force and torque on μ from its DOFs `me` and the neighbour's `nb`.
    fn pair(&self, me: &[f64; 6], nb: &[f64; 6]) -> [f64; 6];

    /// Force and torque on μ from a fixed face (neighbour u = θ = 0).
    fn ground(&self, me: &[f64; 6]) -> [f64; 6];
}

/// A law of d = u_ν − u_μ, S = θ_ν + θ_μ, D = θ_ν − θ_μ applied to two blocks.
#[inline(always)]
fn dsd_pair(
    force: impl Fn([f64; 3], [f64; 3], [f64; 3]) -> [f64; 6],
    me: &[f64; 6],
    nb: &[f64; 6],
) -> [f64; 6] {
    force(
        [nb[0] - me[0], nb[1] - me[1], nb[2] - me[2]],
        [nb[3] + me[3], nb[4] + me[4], nb[5] + me[5]],
        [nb[3] - me[3], nb[4] - me[4], nb[5] - me[5]],
    )
}

/// The same law against a fixed face, with the signs folded in rather than subtracting zeros
/// (the one-block kernel's arithmetic, kept as it was).
#[inline(always)]
fn dsd_ground(force: impl Fn([f64; 3], [f64; 3], [f64; 3]) -> [f64; 6], me: &[f64; 6]) -> [f64; 6] {
    force(
        [-me[0], -me[1], -me[2]],
        [me[3], me[4], me[5]],
        [-me[3], -me[4], -me[5]],
    )
}

impl Pair for Split3 {
    #[inline(always)]
    fn pair(&self, me: &[f64; 6], nb: &[f64; 6]) -> [f64; 6] {
        dsd_pair(|d, s, dd| self.force(d, s, dd), me, nb)
    }

    #[inline(always)]
    fn ground(&self, me: &[f64; 6]) -> [f64; 6] {
        dsd_ground(|d, s, dd| self.force(d, s, dd), me)
    }
}

impl Pair for Coeffs3 {
    #[inline(always)]
    fn pair(&self, me: &[f64; 6], nb: &[f64; 6]) -> [f64; 6] {
        dsd_pair(|d, s, dd| self.force(d, s, dd), me, nb)
    }

    #[inline(always)]
    fn ground(&self, me: &[f64; 6]) -> [f64; 6] {
        dsd_ground(|d, s, dd| self.force(d, s, dd), me)
    }
}

impl Pair for Lever3 {
    #[inline(always)]
    fn pair(&self, me: &[f64; 6], nb: &[f64; 6]) -> [f64; 6] {
        self.force(me, nb)
    }

    #[inline(always)]
    fn ground(&self, me: &[f64; 6]) -> [f64; 6] {
        self.force(me, &[0.0; 6])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use continuumnize_runtime::nalgebra::{Matrix3, Vector3};
    use continuumnize_runtime::packing::ContactBlocks;

    /// A bed joint of the paper's bricks in a single leaf (n = y, t = −x, s = z, r in the
    /// plane): the blocks of DERIVATION.md §2 written out.
    fn bed(sign: f64) -> Coeffs3 {
        let (k, h, bt, bs): (f64, f64, f64, f64) = (5.12e11, 2.22e11, 0.015, 0.02);
        let r = Vector3::new(0.015, 0.015, 0.0);
        let frame = [Vector3::y(), -Vector3::x(), Vector3::z()];
        let a = 4.0 * bt * bs;
        let springs = [k, h, h];
        let mut kk = Matrix3::zeros();
        let mut kh = Matrix3::zeros();
        let mut kb = Matrix3::zeros();
        for (e, c) in frame.iter().zip(springs) {
            let re = r.cross(e);
            kk += a * c * e * e.transpose();
            kh += a * c * e * re.transpose();
            kb += a * c * re * re.transpose();
        }
        let kbb = Matrix3::from_diagonal(&Vector3::new(
            4.0 / 3.0 * h * (bt * bs.powi(3) + bt.powi(3) * bs),
            4.0 / 3.0 * k * bt * bs.powi(3),
            4.0 / 3.0 * k * bt.powi(3) * bs,
        ));
        let c = ContactBlocks {
            name: "bed".into(),
            r,
            k: kk,
            k_hat: kh,
            k_bar: kb,
            k_bbar: kbb,
            frame,
            springs: [a * k, a * h, a * h],
        };
        Coeffs3::from_blocks(&c, sign)
    }

    #[test]
    fn the_decoupled_law_is_the_full_law_bit_for_bit() {
        let mut rng = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for sign in [1.0, -1.0] {
            let full = bed(sign);
            let split = Split3::of(&full).expect("a single-leaf joint decouples");
            for _ in 0..1000 {
                let me: [f64; 6] = std::array::from_fn(|_| next());
                let nb: [f64; 6] = std::array::from_fn(|_| next());
                assert_eq!(Pair::pair(&split, &me, &nb), Pair::pair(&full, &me, &nb));
                assert_eq!(Pair::ground(&split, &me), Pair::ground(&full, &me));
            }
        }
    }

    #[test]
    fn a_coupling_keeps_the_full_law() {
        let mut law = bed(1.0);
        law.kh[0][1] = 1.0;
        assert!(Split3::of(&law).is_none());
        assert!(matches!(Kernel3::of(&law), Kernel3::Full(_)));
    }
}
