//! One numeric kernel for one value or four at once: the [`Lane`] trait over `f64` and [`F4`]
//! (four `f64` lanes). A kernel written once against [`Lane`] gives, lane by lane, the same
//! bits as its scalar instance: every operation is the same IEEE operation in the same order
//! (Rust never fuses a multiply and an add), branches become masks and selects.
//!
//! [`F4`]'s operations are loops over four lanes that the compiler turns into 256-bit vector
//! instructions where the caller is compiled for AVX2 (see [`crate::cubic_eigen`]'s dispatch),
//! into two 128-bit ones otherwise.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Not, Sub};

/// A value (or four) with the operations of a branch-free numeric kernel.
pub trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// One truth value per lane.
    type Mask: Copy
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + Not<Output = Self::Mask>;
    /// `v` in every lane.
    fn splat(v: f64) -> Self;
    /// |x| per lane.
    fn abs(self) -> Self;
    /// `f64::max` per lane (NaN loses).
    fn max(self, o: Self) -> Self;
    /// √x per lane.
    fn sqrt(self) -> Self;
    /// `self > o` per lane (false with NaN).
    fn gt(self, o: Self) -> Self::Mask;
    /// `self >= o` per lane (false with NaN).
    fn ge(self, o: Self) -> Self::Mask;
    /// Finite per lane.
    fn is_finite(self) -> Self::Mask;
    /// `a` where `m`, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// Whether every lane of `m` is true.
    fn all(m: Self::Mask) -> bool;
    /// `m` false in every lane.
    fn none() -> Self::Mask;
}

impl Lane for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        f64::max(self, o)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn ge(self, o: Self) -> bool {
        self >= o
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m { a } else { b }
    }
    #[inline(always)]
    fn all(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn none() -> bool {
        false
    }
}

/// Four `f64` lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(align(32))]
pub struct F4(pub [f64; 4]);

/// Four truth values as bit masks (all ones or zero), the form vector compares produce.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(align(32))]
pub struct M4(pub [u64; 4]);

impl M4 {
    /// Lane `l` as a bool.
    #[inline(always)]
    pub fn get(self, l: usize) -> bool {
        self.0[l] != 0
    }
}

macro_rules! lanewise {
    ($trait:ident, $f:ident, $t:ty, $op:tt) => {
        impl $trait for $t {
            type Output = $t;
            #[inline(always)]
            fn $f(self, o: $t) -> $t {
                let (a, b) = (self.0, o.0);
                Self([a[0] $op b[0], a[1] $op b[1], a[2] $op b[2], a[3] $op b[3]])
            }
        }
    };
}
lanewise!(Add, add, F4, +);
lanewise!(Sub, sub, F4, -);
lanewise!(Mul, mul, F4, *);
lanewise!(Div, div, F4, /);
lanewise!(BitAnd, bitand, M4, &);
lanewise!(BitOr, bitor, M4, |);

impl Not for M4 {
    type Output = M4;
    #[inline(always)]
    fn not(self) -> M4 {
        M4(self.0.map(|m| !m))
    }
}

impl F4 {
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> F4 {
        let a = self.0;
        F4([f(a[0]), f(a[1]), f(a[2]), f(a[3])])
    }
    #[inline(always)]
    fn test(self, o: F4, f: impl Fn(f64, f64) -> bool) -> M4 {
        let (a, b) = (self.0, o.0);
        let m = |t: bool| (t as u64).wrapping_neg();
        M4([
            m(f(a[0], b[0])),
            m(f(a[1], b[1])),
            m(f(a[2], b[2])),
            m(f(a[3], b[3])),
        ])
    }
}

impl Lane for F4 {
    type Mask = M4;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        F4([v; 4])
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f64::abs)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        let (a, b) = (self.0, o.0);
        F4([
            a[0].max(b[0]),
            a[1].max(b[1]),
            a[2].max(b[2]),
            a[3].max(b[3]),
        ])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> M4 {
        self.test(o, |a, b| a > b)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> M4 {
        self.test(o, |a, b| a >= b)
    }
    #[inline(always)]
    fn is_finite(self) -> M4 {
        // |x| < ∞ is false for ±∞ and NaN.
        self.abs().test(F4::splat(f64::INFINITY), |a, b| a < b)
    }
    #[inline(always)]
    fn select(m: M4, a: Self, b: Self) -> Self {
        let (m, a, b) = (m.0, a.0, b.0);
        let pick = |m: u64, a: f64, b: f64| f64::from_bits((a.to_bits() & m) | (b.to_bits() & !m));
        F4([
            pick(m[0], a[0], b[0]),
            pick(m[1], a[1], b[1]),
            pick(m[2], a[2], b[2]),
            pick(m[3], a[3], b[3]),
        ])
    }
    #[inline(always)]
    fn all(m: M4) -> bool {
        m.0[0] & m.0[1] & m.0[2] & m.0[3] != 0
    }
    #[inline(always)]
    fn none() -> M4 {
        M4([0; 4])
    }
}
