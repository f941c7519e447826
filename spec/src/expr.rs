//! Expressions in the geometric parameters: numbers (integers, decimals, rationals by division),
//! `+ − * /`, integer powers `^`, parentheses and `sqrt(…)`; parsed from text, lowered exactly.

use crate::algebra::{AlgebraError, Poly};
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::One;
use std::fmt;

/// A parsed expression.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    /// An exact number.
    Number(BigRational),
    /// A parameter by name.
    Name(String),
    /// `−e`.
    Neg(Box<Expr>),
    /// A binary operation.
    Binary(Op, Box<Expr>, Box<Expr>),
    /// `e^n` with an integer exponent.
    Pow(Box<Expr>, i32),
    /// `sqrt(e)`.
    Sqrt(Box<Expr>),
}

/// A binary operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// `+`
    Add,
    /// `−`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

/// The text of an expression as a message quotes it: the first 60 characters of a long one.
fn shown(text: &str) -> String {
    const SHOWN: usize = 60;
    match text.char_indices().nth(SHOWN) {
        Some((end, _)) => format!("{}… ({} characters)", &text[..end], text.chars().count()),
        None => text.to_string(),
    }
}

/// Why an expression is not valid.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ExprError {
    /// The text is not an expression.
    #[error("cannot parse expression `{}`: {reason}", shown(text))]
    Syntax {
        /// The whole expression text.
        text: String,
        /// What went wrong, and where.
        reason: String,
    },
    /// A name that is not a declared parameter.
    #[error("unknown parameter `{0}`")]
    UnknownParameter(String),
    /// Exact algebra failed (division by zero, square root of a negative number).
    #[error("{0}")]
    Algebra(#[from] AlgebraError),
}

impl Expr {
    /// Parses expression text.
    pub fn parse(text: &str) -> Result<Expr, ExprError> {
        let tokens = lex(text)?;
        let mut p = Parser {
            tokens,
            pos: 0,
            text,
            depth: 0,
        };
        // Parsing, lowering, evaluating and dropping recurse over the tree: its size is bounded
        // so that no input can overflow the stack.
        if p.tokens.len() > MAX_TOKENS {
            return Err(p.error(format!(
                "too long: {} tokens (at most {MAX_TOKENS})",
                p.tokens.len()
            )));
        }
        let e = p.expr()?;
        if p.pos != p.tokens.len() {
            return Err(p.error(format!("unexpected `{}`", p.tokens[p.pos])));
        }
        Ok(e)
    }

    /// Every parameter name used, in order of first use.
    pub fn names(&self) -> Vec<String> {
        let mut out = Vec::new();
        self.collect_names(&mut out);
        out
    }

    fn collect_names(&self, out: &mut Vec<String>) {
        match self {
            Expr::Number(_) => {}
            Expr::Name(n) => {
                if !out.contains(n) {
                    out.push(n.clone())
                }
            }
            Expr::Neg(e) | Expr::Pow(e, _) | Expr::Sqrt(e) => e.collect_names(out),
            Expr::Binary(_, a, b) => {
                a.collect_names(out);
                b.collect_names(out);
            }
        }
    }

    /// The exact polynomial, given which names are parameters.
    pub fn lower(&self, is_param: &dyn Fn(&str) -> bool) -> Result<Poly, ExprError> {
        Ok(match self {
            Expr::Number(c) => Poly::constant(c.clone()),
            Expr::Name(n) => {
                if !is_param(n) {
                    return Err(ExprError::UnknownParameter(n.clone()));
                }
                Poly::sym(n)
            }
            Expr::Neg(e) => e.lower(is_param)?.neg(),
            Expr::Binary(op, a, b) => {
                let (a, b) = (a.lower(is_param)?, b.lower(is_param)?);
                match op {
                    Op::Add => a.add(&b),
                    Op::Sub => a.sub(&b),
                    Op::Mul => a.mul(&b),
                    Op::Div => a.div(&b)?,
                }
            }
            Expr::Pow(e, n) => e.lower(is_param)?.powi(*n)?,
            Expr::Sqrt(e) => e.lower(is_param)?.sqrt()?,
        })
    }

    /// The value with parameters from `value`; `None` on division by zero or a negative root.
    pub fn eval(&self, value: &dyn Fn(&str) -> Option<f64>) -> Option<f64> {
        let v = match self {
            Expr::Number(c) => crate::algebra::rational_to_f64(c),
            Expr::Name(n) => value(n)?,
            Expr::Neg(e) => -e.eval(value)?,
            Expr::Binary(op, a, b) => {
                let (a, b) = (a.eval(value)?, b.eval(value)?);
                match op {
                    Op::Add => a + b,
                    Op::Sub => a - b,
                    Op::Mul => a * b,
                    Op::Div => {
                        if b == 0.0 {
                            return None;
                        }
                        a / b
                    }
                }
            }
            Expr::Pow(e, n) => {
                let b = e.eval(value)?;
                if b == 0.0 && *n < 0 {
                    return None;
                }
                b.powi(*n)
            }
            Expr::Sqrt(e) => {
                let b = e.eval(value)?;
                if b < 0.0 {
                    return None;
                }
                b.sqrt()
            }
        };
        v.is_finite().then_some(v)
    }
}

impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Expr::Number(c) => {
                if c.denom().is_one() {
                    write!(f, "{}", c.numer())
                } else {
                    write!(f, "({}/{})", c.numer(), c.denom())
                }
            }
            Expr::Name(n) => write!(f, "{n}"),
            Expr::Neg(e) => write!(f, "-({e})"),
            Expr::Binary(op, a, b) => {
                let o = match op {
                    Op::Add => "+",
                    Op::Sub => "-",
                    Op::Mul => "*",
                    Op::Div => "/",
                };
                write!(f, "({a} {o} {b})")
            }
            Expr::Pow(e, n) => write!(f, "({e})^{n}"),
            Expr::Sqrt(e) => write!(f, "sqrt({e})"),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(BigRational),
    Ident(String),
    Sym(char),
}

impl fmt::Display for Tok {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Tok::Num(c) => write!(f, "{c}"),
            Tok::Ident(s) => write!(f, "{s}"),
            Tok::Sym(c) => write!(f, "{c}"),
        }
    }
}

fn lex(text: &str) -> Result<Vec<Tok>, ExprError> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    let err = |reason: String| ExprError::Syntax {
        text: text.to_string(),
        reason,
    };
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit()
            || (c == '.' && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
        {
            let start = i;
            while i < chars.len()
                && (chars[i].is_ascii_digit() || chars[i] == '.' || chars[i] == '_')
            {
                i += 1;
            }
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let mut j = i + 1;
                if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].is_ascii_digit() {
                    i = j;
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let lit: String = chars[start..i].iter().filter(|c| **c != '_').collect();
            let mut lit = lit;
            // Rust float literals may carry a type suffix.
            let rest: String = chars[i..].iter().take(3).collect();
            if rest == "f64" || rest == "f32" {
                i += 3;
            }
            if lit.ends_with('.') {
                lit.push('0');
            }
            out.push(Tok::Num(
                parse_decimal(&lit).ok_or_else(|| err(format!("bad number `{lit}`")))?,
            ));
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push(Tok::Ident(chars[start..i].iter().collect()));
        } else if "+-*/^()".contains(c) {
            if c == '*' && chars.get(i + 1) == Some(&'*') {
                out.push(Tok::Sym('^'));
                i += 2;
            } else {
                out.push(Tok::Sym(c));
                i += 1;
            }
        } else {
            return Err(err(format!("unexpected character `{c}`")));
        }
    }
    if out.is_empty() {
        return Err(err("empty expression".into()));
    }
    Ok(out)
}

/// An exact rational from decimal text such as `0.03`, `12`, `1.5e-3`.
pub fn parse_decimal(lit: &str) -> Option<BigRational> {
    let (mantissa, exp) = match lit.find(['e', 'E']) {
        Some(p) => (
            &lit[..p],
            lit[p + 1..]
                .parse::<i32>()
                .ok()
                .filter(|e| e.unsigned_abs() <= 400)?,
        ),
        None => (lit, 0),
    };
    let (int, frac) = match mantissa.split_once('.') {
        Some((a, b)) => (a, b),
        None => (mantissa, ""),
    };
    if int.is_empty() && frac.is_empty() {
        return None;
    }
    let digits = format!("{int}{frac}");
    let n: BigInt = digits.parse().ok()?;
    let scale = exp.checked_sub(i32::try_from(frac.len()).ok()?)?;
    if scale.unsigned_abs() > 1000 {
        return None;
    }
    let ten = BigInt::from(10);
    Some(if scale >= 0 {
        BigRational::from_integer(n * num_traits::pow(ten, scale as usize))
    } else {
        BigRational::new(n, num_traits::pow(ten, (-scale) as usize))
    })
}

/// Most tokens in one expression (a packing's expressions have tens).
pub const MAX_TOKENS: usize = 1000;

/// Most nested parentheses, `sqrt`s and signs in one expression.
pub const MAX_DEPTH: usize = 64;

struct Parser<'a> {
    tokens: Vec<Tok>,
    pos: usize,
    text: &'a str,
    /// Nesting of parentheses, `sqrt` and unary signs around the current position.
    depth: usize,
}

impl Parser<'_> {
    fn error(&self, reason: String) -> ExprError {
        ExprError::Syntax {
            text: self.text.to_string(),
            reason,
        }
    }

    fn peek(&self) -> Option<&Tok> {
        self.tokens.get(self.pos)
    }

    fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(&Tok::Sym(c)) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn expr(&mut self) -> Result<Expr, ExprError> {
        let mut lhs = self.term()?;
        loop {
            let op = if self.eat('+') {
                Op::Add
            } else if self.eat('-') {
                Op::Sub
            } else {
                return Ok(lhs);
            };
            let rhs = self.term()?;
            lhs = Expr::Binary(op, Box::new(lhs), Box::new(rhs));
        }
    }

    fn term(&mut self) -> Result<Expr, ExprError> {
        let mut lhs = self.unary()?;
        loop {
            let op = if self.eat('*') {
                Op::Mul
            } else if self.eat('/') {
                Op::Div
            } else {
                return Ok(lhs);
            };
            let rhs = self.unary()?;
            lhs = Expr::Binary(op, Box::new(lhs), Box::new(rhs));
        }
    }

    /// `inner` one level deeper, refused beyond [`MAX_DEPTH`].
    fn nested<T>(
        &mut self,
        inner: impl FnOnce(&mut Self) -> Result<T, ExprError>,
    ) -> Result<T, ExprError> {
        if self.depth >= MAX_DEPTH {
            return Err(self.error(format!(
                "nested more than {MAX_DEPTH} levels deep (parentheses, sqrt and signs)"
            )));
        }
        self.depth += 1;
        let r = inner(self);
        self.depth -= 1;
        r
    }

    fn unary(&mut self) -> Result<Expr, ExprError> {
        if self.eat('-') {
            return self.nested(|p| Ok(Expr::Neg(Box::new(p.unary()?))));
        }
        if self.eat('+') {
            return self.nested(Self::unary);
        }
        self.power()
    }

    fn power(&mut self) -> Result<Expr, ExprError> {
        let base = self.atom()?;
        if self.eat('^') {
            let negative = self.eat('-');
            match self.peek().cloned() {
                Some(Tok::Num(c)) if c.is_integer() => {
                    self.pos += 1;
                    let n: i32 = c
                        .to_integer()
                        .try_into()
                        .ok()
                        .filter(|n: &i32| n.abs() <= 64)
                        .ok_or_else(|| {
                            self.error(format!("exponent {c} is too large (at most 64)"))
                        })?;
                    return Ok(Expr::Pow(Box::new(base), if negative { -n } else { n }));
                }
                _ => return Err(self.error("`^` takes an integer exponent".into())),
            }
        }
        Ok(base)
    }

    fn atom(&mut self) -> Result<Expr, ExprError> {
        match self.peek().cloned() {
            Some(Tok::Num(c)) => {
                self.pos += 1;
                Ok(Expr::Number(c))
            }
            Some(Tok::Ident(name)) => {
                self.pos += 1;
                if self.peek() == Some(&Tok::Sym('(')) {
                    if name != "sqrt" {
                        return Err(self.error(format!(
                            "unknown function `{name}` (only `sqrt` is allowed)"
                        )));
                    }
                    self.pos += 1;
                    let inner = self.nested(Self::expr)?;
                    if !self.eat(')') {
                        return Err(self.error("missing `)`".into()));
                    }
                    return Ok(Expr::Sqrt(Box::new(inner)));
                }
                Ok(Expr::Name(name))
            }
            Some(Tok::Sym('(')) => {
                self.pos += 1;
                let inner = self.nested(Self::expr)?;
                if !self.eat(')') {
                    return Err(self.error("missing `)`".into()));
                }
                Ok(inner)
            }
            Some(t) => Err(self.error(format!("unexpected `{t}`"))),
            None => Err(self.error("unexpected end".into())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn val(e: &str, a1: f64) -> Option<f64> {
        Expr::parse(e).unwrap().eval(&|n| (n == "a1").then_some(a1))
    }

    #[test]
    fn precedence_powers_and_functions() {
        assert_eq!(val("1 + 2*3", 0.0), Some(7.0));
        assert_eq!(val("-a1^2", 3.0), Some(-9.0));
        assert_eq!(val("(a1 + 1)/2", 3.0), Some(2.0));
        assert_eq!(val("2 ** 3", 0.0), Some(8.0));
        assert_eq!(val("sqrt(a1)", 4.0), Some(2.0));
        assert_eq!(val("a1^-1", 4.0), Some(0.25));
        assert_eq!(val("1.5e-3", 0.0), Some(1.5e-3));
        assert_eq!(val("a1/0", 1.0), None);
    }

    #[test]
    fn decimals_are_exact() {
        let p = Expr::parse("0.1 + 0.2").unwrap().lower(&|_| false).unwrap();
        assert_eq!(p, Poly::ratio(3, 10));
    }

    #[test]
    fn errors_name_the_problem() {
        assert!(matches!(Expr::parse("a1 +"), Err(ExprError::Syntax { .. })));
        assert!(matches!(
            Expr::parse("cos(a1)"),
            Err(ExprError::Syntax { .. })
        ));
        assert!(matches!(
            Expr::parse("a1 $ 2"),
            Err(ExprError::Syntax { .. })
        ));
        let e = Expr::parse("a3 * 2").unwrap().lower(&|n| n == "a1");
        assert_eq!(e, Err(ExprError::UnknownParameter("a3".into())));
        let z = Expr::parse("1/(a1 - a1)").unwrap().lower(&|n| n == "a1");
        assert_eq!(z, Err(ExprError::Algebra(AlgebraError::DivisionByZero)));
    }

    #[test]
    fn decimal_exponents_beyond_the_range_are_refused_not_overflowed() {
        assert!(parse_decimal("1e400").is_some());
        // i32::MIN has no absolute value in i32 (an overflow where it is checked).
        for lit in ["1e401", "1e-2147483648", "1e2147483647", "1e-99999999999"] {
            assert_eq!(parse_decimal(lit), None, "{lit}");
        }
    }

    #[test]
    fn no_expression_overflows_the_stack() {
        // 20 000 parentheses overflowed the stack (an abort, not an error).
        let reason = |text: &str| match Expr::parse(text) {
            Err(ExprError::Syntax { reason, .. }) => reason,
            other => panic!("{other:?}"),
        };
        let deep = format!("{}a1{}", "(".repeat(200_000), ")".repeat(200_000));
        assert_eq!(reason(&deep), "too long: 400001 tokens (at most 1000)");
        assert_eq!(
            Expr::parse(&deep).unwrap_err().to_string(),
            format!(
                "cannot parse expression `{}… (400002 characters)`: too long: 400001 tokens (at most 1000)",
                "(".repeat(60)
            )
        );
        let nested = format!("{}a1{}", "(".repeat(65), ")".repeat(65));
        assert_eq!(
            reason(&nested),
            "nested more than 64 levels deep (parentheses, sqrt and signs)"
        );
        assert!(reason(&format!("{}a1", "-".repeat(65))).starts_with("nested more than 64"));
        assert!(reason(&format!("{}a1)", "sqrt(".repeat(70))).starts_with("nested more than 64"));
        // Within the limits: parsed and evaluated.
        let ok = format!("{}a1{}", "(".repeat(64), ")".repeat(64));
        assert_eq!(val(&ok, 0.5), Some(0.5));
        let long = vec!["a1"; 500].join("+");
        assert_eq!(val(&long, 0.5), Some(250.0));
    }
}
