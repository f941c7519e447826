//! One numeric kernel for one value or several at once: the [`Lane`] trait over `f64` and
//! [`Wide`] (`W` `f64` lanes: [`F4`], two or eight). A kernel written once against [`Lane`]
//! gives, lane by lane, the same bits as its scalar instance: every operation is the same IEEE
//! operation in the same order (Rust never fuses a multiply and an add), branches become masks
//! and selects.
//!
//! [`Wide`]'s operations are loops over the lanes that the compiler turns into vector
//! instructions: 256-bit ones where the caller is compiled for AVX2 (see
//! [`crate::cubic_eigen`]'s dispatch), 128-bit ones otherwise.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Not, Sub};

/// A value (or several) with the operations of a branch-free numeric kernel.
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

/// `W` `f64` lanes (four or eight: one or two 256-bit vectors).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(align(32))]
pub struct Wide<const W: usize>(pub [f64; W]);

/// Four `f64` lanes.
pub type F4 = Wide<4>;

impl<const W: usize> From<[f64; W]> for Wide<W> {
    #[inline(always)]
    fn from(v: [f64; W]) -> Self {
        Wide(v)
    }
}

/// `W` truth values as bit masks (all ones or zero), the form vector compares produce.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(align(32))]
pub struct WideMask<const W: usize>(pub [u64; W]);

impl<const W: usize> WideMask<W> {
    /// Lane `l` as a bool.
    #[inline(always)]
    pub fn get(self, l: usize) -> bool {
        self.0[l] != 0
    }
}

macro_rules! lanewise {
    ($trait:ident, $f:ident, $t:ident, $op:tt) => {
        impl<const W: usize> $trait for $t<W> {
            type Output = $t<W>;
            #[inline(always)]
            fn $f(self, o: $t<W>) -> $t<W> {
                let (a, b) = (self.0, o.0);
                Self(std::array::from_fn(|l| a[l] $op b[l]))
            }
        }
    };
}
lanewise!(Add, add, Wide, +);
lanewise!(Sub, sub, Wide, -);
lanewise!(Mul, mul, Wide, *);
lanewise!(Div, div, Wide, /);
lanewise!(BitAnd, bitand, WideMask, &);
lanewise!(BitOr, bitor, WideMask, |);

impl<const W: usize> Not for WideMask<W> {
    type Output = WideMask<W>;
    #[inline(always)]
    fn not(self) -> WideMask<W> {
        WideMask(self.0.map(|m| !m))
    }
}

impl<const W: usize> Wide<W> {
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let a = self.0;
        Wide(std::array::from_fn(|l| f(a[l])))
    }
    #[inline(always)]
    fn test(self, o: Self, f: impl Fn(f64, f64) -> bool) -> WideMask<W> {
        let (a, b) = (self.0, o.0);
        WideMask(std::array::from_fn(|l| {
            (f(a[l], b[l]) as u64).wrapping_neg()
        }))
    }
}

impl<const W: usize> Lane for Wide<W> {
    type Mask = WideMask<W>;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Wide([v; W])
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f64::abs)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        let (a, b) = (self.0, o.0);
        Wide(std::array::from_fn(|l| a[l].max(b[l])))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> WideMask<W> {
        self.test(o, |a, b| a > b)
    }
    #[inline(always)]
    fn ge(self, o: Self) -> WideMask<W> {
        self.test(o, |a, b| a >= b)
    }
    #[inline(always)]
    fn is_finite(self) -> WideMask<W> {
        // |x| < ∞ is false for ±∞ and NaN.
        self.abs().test(Wide::splat(f64::INFINITY), |a, b| a < b)
    }
    #[inline(always)]
    fn select(m: WideMask<W>, a: Self, b: Self) -> Self {
        let (m, a, b) = (m.0, a.0, b.0);
        Wide(std::array::from_fn(|l| {
            f64::from_bits((a[l].to_bits() & m[l]) | (b[l].to_bits() & !m[l]))
        }))
    }
    #[inline(always)]
    fn all(m: WideMask<W>) -> bool {
        m.0.iter().fold(u64::MAX, |acc, &x| acc & x) != 0
    }
    #[inline(always)]
    fn none() -> WideMask<W> {
        WideMask([0; W])
    }
}
