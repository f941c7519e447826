//! Exact symbolic algebra: Laurent polynomials with rational coefficients over named symbols,
//! with opaque `sqrt(p)` and `1/p` atoms for what does not reduce.
//!
//! This is just enough of a computer algebra system to expand contact energies into exact
//! component formulas. Canonical form: a sum of terms, each a rational coefficient times a
//! monomial; a monomial maps atoms to non-zero integer exponents (negative only for symbols).
//! `sqrt(p)²` reduces to `p`; everything else that does not reduce stays an atom.

use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};
use std::collections::BTreeMap;
use std::fmt;

/// A factor of a monomial.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Atom {
    /// A named symbol: a geometric parameter, or the material constants `k`, `h`.
    Sym(String),
    /// The square root of a polynomial that is not a perfect square.
    Sqrt(Poly),
    /// The reciprocal of a polynomial with more than one term.
    Inv(Poly),
}

/// A product of atoms with integer exponents.
pub type Monomial = BTreeMap<Atom, i32>;

/// An exact Laurent polynomial: rational coefficient per monomial, zero terms removed.
#[derive(Clone, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Poly {
    terms: BTreeMap<Monomial, BigRational>,
}

/// Why an algebraic operation has no exact result.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum AlgebraError {
    /// The divisor is identically zero.
    #[error("division by zero")]
    DivisionByZero,
    /// The square root of a negative constant.
    #[error("square root of the negative number {0}")]
    SqrtOfNegative(String),
}

impl Poly {
    /// The zero polynomial.
    pub fn zero() -> Self {
        Self::default()
    }

    /// A rational constant.
    pub fn constant(c: BigRational) -> Self {
        let mut p = Self::zero();
        if !c.is_zero() {
            p.terms.insert(Monomial::new(), c);
        }
        p
    }

    /// An integer constant.
    pub fn int(i: i64) -> Self {
        Self::constant(BigRational::from_integer(BigInt::from(i)))
    }

    /// The ratio `num/den` of two integers (`den` ≠ 0).
    pub fn ratio(num: i64, den: i64) -> Self {
        Self::constant(BigRational::new(BigInt::from(num), BigInt::from(den)))
    }

    /// A named symbol.
    pub fn sym(name: &str) -> Self {
        Self::atom(Atom::Sym(name.to_string()))
    }

    fn atom(a: Atom) -> Self {
        let mut m = Monomial::new();
        m.insert(a, 1);
        let mut p = Self::zero();
        p.terms.insert(m, BigRational::one());
        p
    }

    /// Whether this is identically zero.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// The value if this is a constant.
    pub fn as_constant(&self) -> Option<BigRational> {
        match self.terms.len() {
            0 => Some(BigRational::zero()),
            1 => {
                let (m, c) = self.terms.iter().next()?;
                m.is_empty().then(|| c.clone())
            }
            _ => None,
        }
    }

    /// The terms: monomial and coefficient.
    pub fn terms(&self) -> impl Iterator<Item = (&Monomial, &BigRational)> {
        self.terms.iter()
    }

    fn add_term(&mut self, m: Monomial, c: BigRational) {
        if c.is_zero() {
            return;
        }
        let entry = self.terms.entry(m);
        match entry {
            std::collections::btree_map::Entry::Vacant(v) => {
                v.insert(c);
            }
            std::collections::btree_map::Entry::Occupied(mut o) => {
                *o.get_mut() += c;
                if o.get().is_zero() {
                    o.remove();
                }
            }
        }
    }

    /// `self + other`.
    pub fn add(&self, other: &Poly) -> Poly {
        let mut out = self.clone();
        for (m, c) in &other.terms {
            out.add_term(m.clone(), c.clone());
        }
        out
    }

    /// `self − other`.
    pub fn sub(&self, other: &Poly) -> Poly {
        self.add(&other.neg())
    }

    /// `−self`.
    pub fn neg(&self) -> Poly {
        Poly {
            terms: self
                .terms
                .iter()
                .map(|(m, c)| (m.clone(), -c.clone()))
                .collect(),
        }
    }

    /// `c · self` for a rational `c`.
    pub fn scale(&self, c: &BigRational) -> Poly {
        if c.is_zero() {
            return Poly::zero();
        }
        Poly {
            terms: self.terms.iter().map(|(m, v)| (m.clone(), v * c)).collect(),
        }
    }

    /// `self · other`, with `sqrt(p)²` reduced to `p`.
    pub fn mul(&self, other: &Poly) -> Poly {
        let mut out = Poly::zero();
        for (m1, c1) in &self.terms {
            for (m2, c2) in &other.terms {
                let mut m = m1.clone();
                for (a, e) in m2 {
                    let slot = m.entry(a.clone()).or_insert(0);
                    *slot += e;
                    if *slot == 0 {
                        m.remove(a);
                    }
                }
                let c = c1 * c2;
                for (mm, cc) in reduce_monomial(m).terms {
                    out.add_term(mm, cc * &c);
                }
            }
        }
        out
    }

    /// `self^n` for any integer `n` (negative powers divide).
    pub fn powi(&self, n: i32) -> Result<Poly, AlgebraError> {
        let mut base = if n < 0 {
            Poly::int(1).div(self)?
        } else {
            self.clone()
        };
        let mut e = n.unsigned_abs();
        let mut acc = Poly::int(1);
        while e > 0 {
            if e & 1 == 1 {
                acc = acc.mul(&base);
            }
            e >>= 1;
            if e > 0 {
                base = base.mul(&base);
            }
        }
        Ok(acc)
    }

    /// `self / other`; exact for single-term divisors, an `Inv` atom otherwise.
    pub fn div(&self, other: &Poly) -> Result<Poly, AlgebraError> {
        Ok(self.mul(&other.reciprocal()?))
    }

    /// `1 / self`.
    pub fn reciprocal(&self) -> Result<Poly, AlgebraError> {
        if self.is_zero() {
            return Err(AlgebraError::DivisionByZero);
        }
        if self.terms.len() > 1 {
            // Normalise the leading coefficient to one so equal denominators share an atom.
            let (_, lead) = self.terms.iter().next().expect("non-empty");
            let lead = lead.clone();
            let normal = self.scale(&lead.recip());
            return Ok(Poly::atom(Atom::Inv(normal)).scale(&lead.recip()));
        }
        let (m, c) = self.terms.iter().next().expect("one term");
        let mut out = Poly::constant(c.recip());
        for (a, e) in m {
            let factor = match a {
                Atom::Sym(_) => {
                    let mut mm = Monomial::new();
                    mm.insert(a.clone(), -e);
                    Poly {
                        terms: [(mm, BigRational::one())].into_iter().collect(),
                    }
                }
                // 1/sqrt(p)^e = sqrt(p)^e / p^e
                Atom::Sqrt(p) => Poly::atom(a.clone())
                    .powi(*e)?
                    .mul(&p.reciprocal()?.powi(*e)?),
                // 1/(1/p)^e = p^e
                Atom::Inv(p) => p.powi(*e)?,
            };
            out = out.mul(&factor);
        }
        Ok(out)
    }

    /// `sqrt(self)`: exact for perfect squares, an atom otherwise.
    pub fn sqrt(&self) -> Result<Poly, AlgebraError> {
        if let Some(c) = self.as_constant() {
            if c.is_negative() {
                return Err(AlgebraError::SqrtOfNegative(c.to_string()));
            }
            if c.is_zero() {
                return Ok(Poly::zero());
            }
            if let (Some(n), Some(d)) = (exact_isqrt(c.numer()), exact_isqrt(c.denom())) {
                return Ok(Poly::constant(BigRational::new(n, d)));
            }
            return Ok(Poly::atom(Atom::Sqrt(self.clone())));
        }
        if self.terms.len() == 1 {
            let (m, c) = self.terms.iter().next().expect("one term");
            let all_even_syms = m
                .iter()
                .all(|(a, e)| matches!(a, Atom::Sym(_)) && e % 2 == 0);
            if all_even_syms && c.is_positive() {
                let half: Monomial = m.iter().map(|(a, e)| (a.clone(), e / 2)).collect();
                let root_c = Poly::constant(c.clone()).sqrt()?;
                return Ok(root_c.mul(&Poly {
                    terms: [(half, BigRational::one())].into_iter().collect(),
                }));
            }
        }
        Ok(Poly::atom(Atom::Sqrt(self.clone())))
    }

    /// The value with every symbol replaced by `value(name)`.
    pub fn eval(&self, value: &dyn Fn(&str) -> f64) -> f64 {
        self.terms
            .iter()
            .map(|(m, c)| rational_to_f64(c) * eval_monomial(m, value))
            // A fold from +0: an empty sum is 0, not the −0 of `Sum for f64`.
            .fold(0.0, |a, x| a + x)
    }

    /// The names of every symbol that occurs.
    pub fn symbols(&self) -> Vec<String> {
        let mut out = Vec::new();
        collect_symbols(self, &mut out);
        out.sort();
        out.dedup();
        out
    }
}

/// The arithmetic that formulas written once need, for exact polynomials (symbolic expansion)
/// and for f64 (numeric interpretation): the same formula, two scalar types.
pub trait Scalar: Clone {
    /// `self + other`.
    fn plus(&self, other: &Self) -> Self;
    /// `self − other`.
    fn minus(&self, other: &Self) -> Self;
    /// `self · other`.
    fn times(&self, other: &Self) -> Self;
    /// The additive identity.
    fn zero_value() -> Self;
    /// The multiplicative identity.
    fn one_value() -> Self;
    /// The rational number num/den.
    fn ratio_value(num: i64, den: i64) -> Self;
    /// Whether this is exactly zero (a structural zero for polynomials), so that products with
    /// it can be skipped.
    fn is_exact_zero(&self) -> bool;
}

impl Scalar for Poly {
    fn plus(&self, other: &Self) -> Self {
        self.add(other)
    }
    fn minus(&self, other: &Self) -> Self {
        self.sub(other)
    }
    fn times(&self, other: &Self) -> Self {
        self.mul(other)
    }
    fn zero_value() -> Self {
        Poly::zero()
    }
    fn one_value() -> Self {
        Poly::int(1)
    }
    fn ratio_value(num: i64, den: i64) -> Self {
        Poly::ratio(num, den)
    }
    fn is_exact_zero(&self) -> bool {
        self.is_zero()
    }
}

impl Scalar for f64 {
    #[inline]
    fn plus(&self, other: &Self) -> Self {
        self + other
    }
    #[inline]
    fn minus(&self, other: &Self) -> Self {
        self - other
    }
    #[inline]
    fn times(&self, other: &Self) -> Self {
        self * other
    }
    #[inline]
    fn zero_value() -> Self {
        0.0
    }
    #[inline]
    fn one_value() -> Self {
        1.0
    }
    #[inline]
    fn ratio_value(num: i64, den: i64) -> Self {
        num as f64 / den as f64
    }
    #[inline]
    fn is_exact_zero(&self) -> bool {
        *self == 0.0
    }
}

fn collect_symbols(p: &Poly, out: &mut Vec<String>) {
    for m in p.terms.keys() {
        for a in m.keys() {
            match a {
                Atom::Sym(s) => out.push(s.clone()),
                Atom::Sqrt(q) | Atom::Inv(q) => collect_symbols(q, out),
            }
        }
    }
}

/// Evaluates one monomial numerically.
pub fn eval_monomial(m: &Monomial, value: &dyn Fn(&str) -> f64) -> f64 {
    m.iter()
        .map(|(a, e)| {
            let base = match a {
                Atom::Sym(s) => value(s),
                Atom::Sqrt(p) => p.eval(value).sqrt(),
                Atom::Inv(p) => 1.0 / p.eval(value),
            };
            base.powi(*e)
        })
        .product()
}

/// The nearest f64 to an exact rational, also for huge numerators and denominators.
pub fn rational_to_f64(c: &BigRational) -> f64 {
    if let (Some(n), Some(d)) = (c.numer().to_f64(), c.denom().to_f64())
        && n.is_finite()
        && d.is_finite()
        && n.abs() < 9.0e15
        && d < 9.0e15
    {
        return n / d;
    }
    // Scale to a 64-bit quotient, then back by a power of two: within an ulp or two.
    let shift = c.numer().bits() as i64 - c.denom().bits() as i64 - 62;
    let q = if shift >= 0 {
        c.numer() / (c.denom() << (shift as usize))
    } else {
        (c.numer() << ((-shift) as usize)) / c.denom()
    };
    q.to_f64().unwrap_or(f64::NAN) * 2f64.powi(shift as i32)
}

fn reduce_monomial(m: Monomial) -> Poly {
    let mut rest = Monomial::new();
    let mut extra = Poly::int(1);
    for (a, e) in m {
        match &a {
            Atom::Sqrt(p) if e >= 2 => {
                extra = extra.mul(&p.powi(e / 2).expect("positive power"));
                if e % 2 == 1 {
                    rest.insert(a, 1);
                }
            }
            _ => {
                rest.insert(a, e);
            }
        }
    }
    let base = Poly {
        terms: [(rest, BigRational::one())].into_iter().collect(),
    };
    if extra == Poly::int(1) {
        base
    } else {
        base.mul(&extra)
    }
}

fn exact_isqrt(n: &BigInt) -> Option<BigInt> {
    if n.is_negative() {
        return None;
    }
    let r = n.sqrt();
    (&r * &r == *n).then_some(r)
}

impl fmt::Display for Poly {
    /// Human-readable form: `a1^2*h/(2*a2) + 2*a1*k`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.terms.is_empty() {
            return write!(f, "0");
        }
        // Order terms by total positive degree, highest first, for a stable readable form.
        let mut first = true;
        for (m, c) in self.terms.iter().rev() {
            let negative = c.is_negative();
            let c_abs = c.abs();
            if first {
                if negative {
                    write!(f, "-")?;
                }
            } else {
                write!(f, "{}", if negative { " - " } else { " + " })?;
            }
            first = false;
            write_term(f, m, &c_abs)?;
        }
        Ok(())
    }
}

fn write_term(f: &mut fmt::Formatter<'_>, m: &Monomial, c: &BigRational) -> fmt::Result {
    let mut num: Vec<String> = Vec::new();
    let mut den: Vec<String> = Vec::new();
    if !c.numer().is_one() || m.iter().all(|(_, e)| *e < 0) {
        num.push(c.numer().to_string());
    }
    if !c.denom().is_one() {
        den.push(c.denom().to_string());
    }
    for (a, e) in m {
        let base = match a {
            Atom::Sym(s) => s.clone(),
            Atom::Sqrt(p) => format!("sqrt({p})"),
            Atom::Inv(p) => {
                let s = if *e == 1 {
                    format!("({p})")
                } else {
                    format!("({p})^{e}")
                };
                den.push(s);
                continue;
            }
        };
        let p = e.abs();
        let s = if p == 1 { base } else { format!("{base}^{p}") };
        if *e > 0 { num.push(s) } else { den.push(s) }
    }
    if num.is_empty() {
        num.push("1".into());
    }
    write!(f, "{}", num.join("*"))?;
    match den.len() {
        0 => Ok(()),
        1 => write!(f, "/{}", den[0]),
        _ => write!(f, "/({})", den.join("*")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(n: &str) -> Poly {
        Poly::sym(n)
    }

    #[test]
    fn laurent_terms_cancel_and_divide_exactly() {
        let a1 = s("a1");
        let a2 = s("a2");
        // a1 (a1 h + 4 a2 k) / (2 a2) = a1^2 h/(2 a2) + 2 a1 k
        let e = a1
            .mul(&a1.mul(&s("h")).add(&Poly::int(4).mul(&a2).mul(&s("k"))))
            .div(&Poly::int(2).mul(&a2))
            .unwrap();
        assert_eq!(e.terms().count(), 2);
        let back = e.mul(&Poly::int(2).mul(&a2));
        let expect = a1
            .mul(&a1)
            .mul(&s("h"))
            .add(&Poly::int(4).mul(&a1).mul(&a2).mul(&s("k")));
        assert_eq!(back, expect);
        assert!(e.sub(&e).is_zero());
        let shown = e.to_string();
        assert!(
            shown.contains("a1^2*h/(2*a2)") && shown.contains("2*a1*k"),
            "{shown}"
        );
    }

    #[test]
    fn sqrt_reduces_squares() {
        let two = Poly::int(2);
        let r = two.sqrt().unwrap();
        assert_eq!(r.mul(&r), two);
        assert_eq!(Poly::ratio(9, 4).sqrt().unwrap(), Poly::ratio(3, 2));
        let a = s("a")
            .mul(&s("a"))
            .scale(&BigRational::from_integer(4.into()));
        assert_eq!(a.sqrt().unwrap(), Poly::int(2).mul(&s("a")));
        assert!(Poly::int(-1).sqrt().is_err());
        let half = Poly::int(1).div(&two.sqrt().unwrap()).unwrap();
        assert!((half.eval(&|_| 0.0) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-16);
    }

    #[test]
    fn division_by_zero_is_an_error() {
        let z = s("a").sub(&s("a"));
        assert_eq!(Poly::int(1).div(&z), Err(AlgebraError::DivisionByZero));
    }

    #[test]
    fn non_monomial_divisor_becomes_an_atom_and_evaluates() {
        let d = s("a").add(&s("b"));
        let q = s("a").div(&d).unwrap();
        let v = q.eval(&|n| if n == "a" { 1.0 } else { 3.0 });
        assert!((v - 0.25).abs() < 1e-16);
        assert_eq!(q.symbols(), vec!["a".to_string(), "b".to_string()]);
    }

    #[test]
    fn huge_rationals_convert() {
        let mut f = BigInt::from(1);
        for i in 1..=150 {
            f *= i;
        }
        let c = BigRational::new(BigInt::from(1), f);
        let v = rational_to_f64(&c);
        let expect = (1..=150).fold(1.0f64, |acc, i| acc / i as f64);
        assert!(((v - expect) / expect).abs() < 1e-13, "{v} {expect}");
    }
}
