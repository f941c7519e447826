//! The intermediate representation of a packing's physics: the one place where the contact
//! terms, the phase factors and truncation rule of every model, the structure of the
//! characteristic matrix and the DOF map are written. `packing!` prints it as Rust; the runtime
//! interprets it numerically; neither derives a formula of its own.
//!
//! The pieces (DERIVATION.md §2–4, §8):
//!
//! - the DOF map: which of the six block DOFs (0..3 translations, 3..6 rotations) a dimension
//!   keeps ([`dof_map`]);
//! - per contact, [`ContactTerms`]: the face geometry, its spring stiffnesses and the symbolic
//!   blocks K, K̂, K̄, K̿ as exact polynomials in the parameters and the material symbols k, h;
//!   per block, [`BlockTerms`]: volume and inertia per density;
//! - the contact terms of the characteristic matrix ([`MATRIX_TERMS`]): which block, weighted by
//!   which phase factor, with which sign, lands in which (translation/rotation) quadrant;
//! - the phase factors ([`Weight`], [`Phase`]) and each model's truncation of them
//!   ([`Model::truncation`]), with the Taylor series of the phases generated exactly, once
//!   ([`taylor_term`], [`taylor_coefficients`]);
//! - the structurally non-zero entries of R(ξ) and ∂R/∂ξ_k for one description ([`Ir::matrix`],
//!   [`Ir::gradient`]) and its non-zero continuum tensor components ([`Ir::tensors`]).
//!
//! Several blocks per cell (issue 12) extend this rather than replace it: [`Ir::blocks`] gets
//! one entry per block, each [`ContactTerms`] names its two blocks and the cell offset of the
//! second, [`ContactTerms::stiffness`] carries the joint's own k_n, k_t, and the matrix terms
//! gain a pair of blocks and the phase e^{±iξ·d} as a further [`Phase`].

use crate::algebra::Poly;
use crate::expand::{self, TensorFormula};
pub use crate::expand::{BlockKind, ContactTerms};
pub use crate::model::dof_map;
use crate::model::{Description, Dim};
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::One;
use std::fmt;
use std::str::FromStr;

/// Whether a global DOF index is a rotation.
pub fn is_rotation(global: usize) -> bool {
    global >= 3
}

/// The spatial axis (0..3) of a global DOF index.
pub fn axis(global: usize) -> usize {
    global % 3
}

// ------------------------------------------------------------------------------------------
// Models, phase factors and their truncation.

/// A continuum model (DERIVATION.md §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Model {
    /// Original continuumnization (Hori et al.): SOC with θ⁺ + 2θ + θ⁻ taken as 4θ.
    Oc,
    /// Taylor order N (even, ≤ [`MAX_ORDER`]); SOC is order 2 (and is displayed as `soc`).
    /// Built with [`Model::order`] (checked) or [`Model::order_const`] (checked at compile time
    /// in a `const`); match it as `Model::Order(n)` and read `n.get()`.
    Order(EvenOrder),
    /// Infinite series: the exact Bloch symbol of the lattice.
    Isc,
}

/// The highest Taylor order accepted.
pub const MAX_ORDER: u32 = 400;

/// A Taylor order N that is even and at most [`MAX_ORDER`]; only the checked constructors
/// make one, so every [`Model::Order`] is valid. Its field is private:
///
/// ```compile_fail
/// use continuumnize_spec::ir::{EvenOrder, Model};
/// let bad = Model::Order(EvenOrder(3));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct EvenOrder(u32);

impl EvenOrder {
    /// `n` if it is even and ≤ [`MAX_ORDER`].
    pub fn new(n: u32) -> Result<EvenOrder, ModelError> {
        if n.is_multiple_of(2) && n <= MAX_ORDER {
            Ok(EvenOrder(n))
        } else {
            Err(ModelError(format!("order:{n}")))
        }
    }

    /// `n`, panicking unless it is even and ≤ [`MAX_ORDER`]; in a `const` the check runs at
    /// compile time.
    pub const fn new_const(n: u32) -> EvenOrder {
        assert!(
            n.is_multiple_of(2) && n <= MAX_ORDER,
            "a Taylor order must be even and at most 400"
        );
        EvenOrder(n)
    }

    /// The order N.
    pub const fn get(self) -> u32 {
        self.0
    }
}

impl fmt::Display for EvenOrder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

impl PartialEq<u32> for EvenOrder {
    fn eq(&self, other: &u32) -> bool {
        self.0 == *other
    }
}

impl Model {
    /// Second-order continuumnization (order 2).
    pub const SOC: Model = Model::Order(EvenOrder(2));

    /// Taylor order `n`: an error unless `n` is even and ≤ [`MAX_ORDER`]. Order 2 is
    /// [`Model::SOC`].
    ///
    /// ```
    /// use continuumnize_spec::ir::Model;
    /// assert_eq!(Model::order(8).unwrap().to_string(), "order:8");
    /// assert_eq!(Model::order(2).unwrap(), Model::SOC);
    /// assert!(Model::order(3).is_err());
    /// assert!(Model::order(402).is_err());
    /// ```
    pub fn order(n: u32) -> Result<Model, ModelError> {
        EvenOrder::new(n).map(Model::Order)
    }

    /// Taylor order `n` for constants: panics unless `n` is even and ≤ [`MAX_ORDER`] (in a
    /// `const` that is a compile error).
    ///
    /// ```
    /// use continuumnize_spec::ir::Model;
    /// const MODELS: [Model; 2] = [Model::order_const(4), Model::order_const(8)];
    /// assert_eq!(MODELS[1], Model::order(8).unwrap());
    /// ```
    pub const fn order_const(n: u32) -> Model {
        Model::Order(EvenOrder::new_const(n))
    }

    /// The Taylor order of an order-N model (SOC: 2), `None` for OC and ISC.
    pub fn taylor_order(self) -> Option<u32> {
        match self {
            Model::Order(n) => Some(n.get()),
            _ => None,
        }
    }

    /// Whether the model is positive semi-definite by construction (ISC and OC: sums of
    /// squares per contact).
    pub fn is_psd(self) -> bool {
        matches!(self, Model::Isc | Model::Oc)
    }

    /// How this model truncates the phase factor of one weight: ISC keeps every term, order N
    /// keeps degrees ≤ N, OC is order 2 except that the lever–lever rotation term keeps its
    /// phase at order 0 (DERIVATION.md §8).
    pub fn truncation(self, weight: Weight) -> Truncation {
        match (self, weight) {
            (Model::Isc, _) => Truncation::Exact,
            (Model::Order(n), _) => Truncation::Degree(n.get()),
            (Model::Oc, Weight::Bar) => Truncation::Degree(0),
            (Model::Oc, _) => Truncation::Degree(2),
        }
    }
}

impl fmt::Display for Model {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Model::Oc => write!(f, "oc"),
            Model::Order(n) if n.get() == 2 => write!(f, "soc"),
            Model::Order(n) => write!(f, "order:{n}"),
            Model::Isc => write!(f, "isc"),
        }
    }
}

/// Why a model name is not understood.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown model `{0}`: use isc, soc, oc or order:N with N even, 0 ≤ N ≤ {MAX_ORDER}")]
pub struct ModelError(pub String);

impl FromStr for Model {
    type Err = ModelError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim().to_ascii_lowercase();
        match t.as_str() {
            "isc" => Ok(Model::Isc),
            "soc" => Ok(Model::SOC),
            "oc" => Ok(Model::Oc),
            _ => t
                .strip_prefix("order:")
                .and_then(|n| n.parse::<u32>().ok())
                .and_then(|n| Model::order(n).ok())
                .ok_or_else(|| ModelError(s.to_string())),
        }
    }
}

/// How a phase function is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Truncation {
    /// Every Taylor term: the trigonometric function itself.
    Exact,
    /// The Taylor polynomial of degree ≤ N in ξ.
    Degree(u32),
}

/// A phase function of y = 2ξ·r (the neighbour sits at 2r), as C(y), S(y) or their Taylor
/// polynomials C_N, S_N.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Phase {
    /// 1 − C(y): from u⁺ − 2u + u⁻ and θ⁺ − 2θ + θ⁻.
    OneMinusCos,
    /// 1 + C(y): from θ⁺ + 2θ + θ⁻.
    OnePlusCos,
    /// S(y): from u⁺ − u⁻.
    Sin,
    /// dS/dy: C_{N−1}(y) for a polynomial (0 for N = 0), C(y) exactly.
    Cos,
}

/// The phase weights of the characteristic matrix, one per kind of contact term.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Weight {
    /// Multiplies K in R_uu.
    Uu,
    /// Multiplies −K̂ in R_uθ (and −K̂ᵀ in R_θu).
    Ut,
    /// Multiplies K̄ in R_θθ (the lever–lever term).
    Bar,
    /// Multiplies K̿ in R_θθ (the face-rotation term).
    Bbar,
}

/// A weight as a multiple of one phase, and its derivative with respect to x = ξ·r.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WeightRule {
    /// The weight is `scale · phase(y)`.
    pub scale: f64,
    /// Its phase.
    pub phase: Phase,
    /// d phase(2x)/dx = `derivative_scale · derivative_phase(y)`.
    pub derivative_scale: f64,
    /// The phase of the derivative.
    pub derivative_phase: Phase,
}

impl Weight {
    /// Every weight, in the order of [`MATRIX_TERMS`].
    pub const ALL: [Weight; 4] = [Weight::Uu, Weight::Ut, Weight::Bar, Weight::Bbar];

    /// The weight as a phase (DERIVATION.md §4): u⁺ − 2u + u⁻ → −2(1 − C), u⁺ − u⁻ → 2iS,
    /// θ⁺ + 2θ + θ⁻ → 2(1 + C), θ⁺ − 2θ + θ⁻ → −2(1 − C); with y = 2x, d/dx = 2 d/dy.
    pub fn rule(self) -> WeightRule {
        let (phase, derivative_scale, derivative_phase) = match self {
            Weight::Uu | Weight::Bbar => (Phase::OneMinusCos, 2.0, Phase::Sin),
            Weight::Ut => (Phase::Sin, 2.0, Phase::Cos),
            Weight::Bar => (Phase::OnePlusCos, -2.0, Phase::Sin),
        };
        WeightRule {
            scale: 2.0,
            phase,
            derivative_scale,
            derivative_phase,
        }
    }
}

/// Which Taylor sum a term belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TaylorSum {
    /// 1 − C(y): the even degrees ≥ 2.
    OneMinusCos,
    /// S(y): the odd degrees.
    Sin,
}

/// One term of the Taylor series of the phases in y: ± y^m/m!, generated by the recurrence
/// term_m = term_{m−1} · y · step (no factorials, so no overflow before the sum overflows).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TaylorTerm {
    /// The degree m ≥ 1.
    pub degree: u32,
    /// The sum it belongs to.
    pub sum: TaylorSum,
    /// Whether it is subtracted.
    pub negative: bool,
    /// term_m / (y · term_{m−1}) = numerator / denominator.
    pub step: (u32, u32),
}

/// The Taylor term of degree m ≥ 1 of the phases: 1 − C(y) = y²/2! − y⁴/4! + …,
/// S(y) = y − y³/3! + ….
#[inline]
pub fn taylor_term(m: u32) -> TaylorTerm {
    TaylorTerm {
        degree: m,
        sum: if m.is_multiple_of(2) {
            TaylorSum::OneMinusCos
        } else {
            TaylorSum::Sin
        },
        negative: matches!(m % 4, 0 | 3),
        step: (1, m),
    }
}

/// Every Taylor term of degree ≤ n with its exact signed coefficient of x^m, x = ξ·r
/// (y = 2x: 2^m/m! in magnitude), for code that evaluates the phases as polynomials in x.
pub fn taylor_coefficients(n: u32) -> Vec<(TaylorTerm, BigRational)> {
    let mut magnitude = BigRational::one(); // of y^m, then times 2^m for x^m
    (1..=n)
        .map(|m| {
            let t = taylor_term(m);
            magnitude *= BigRational::new(
                BigInt::from(t.step.0) * BigInt::from(2),
                BigInt::from(t.step.1),
            );
            let c = if t.negative {
                -magnitude.clone()
            } else {
                magnitude.clone()
            };
            (t, c)
        })
        .collect()
}

// ------------------------------------------------------------------------------------------
// Contact terms of the characteristic matrix.

/// One contact term of the real symmetric characteristic matrix R = Pᴴ H P (P = diag(1, i·1)):
/// `sign · weight(ξ·r) · block` (or its transpose) in one quadrant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MatrixTerm {
    /// Rows are rotations (else translations).
    pub rows_rotation: bool,
    /// Columns are rotations (else translations).
    pub cols_rotation: bool,
    /// The block.
    pub block: BlockKind,
    /// Whether the block enters transposed.
    pub transpose: bool,
    /// Its phase weight.
    pub weight: Weight,
    /// +1 or −1.
    pub sign: f64,
}

impl MatrixTerm {
    /// The block entry (row, column) this term takes at global DOFs (gi, gj).
    pub fn block_index(&self, gi: usize, gj: usize) -> (usize, usize) {
        if self.transpose {
            (axis(gj), axis(gi))
        } else {
            (axis(gi), axis(gj))
        }
    }

    /// Whether this term lands at global DOFs (gi, gj).
    pub fn applies(&self, gi: usize, gj: usize) -> bool {
        is_rotation(gi) == self.rows_rotation && is_rotation(gj) == self.cols_rotation
    }
}

/// The contact terms of R (DERIVATION.md §4): R_uu = Σ f_uu K, R_uθ = −Σ f_uθ K̂,
/// R_θu = −Σ f_uθ K̂ᵀ, R_θθ = Σ f_bar K̄ + f_bbar K̿; ∂R/∂ξ_k has the same terms with the
/// weights' derivatives times r_k.
pub const MATRIX_TERMS: [MatrixTerm; 5] = [
    MatrixTerm {
        rows_rotation: false,
        cols_rotation: false,
        block: BlockKind::K,
        transpose: false,
        weight: Weight::Uu,
        sign: 1.0,
    },
    MatrixTerm {
        rows_rotation: false,
        cols_rotation: true,
        block: BlockKind::KHat,
        transpose: false,
        weight: Weight::Ut,
        sign: -1.0,
    },
    MatrixTerm {
        rows_rotation: true,
        cols_rotation: false,
        block: BlockKind::KHat,
        transpose: true,
        weight: Weight::Ut,
        sign: -1.0,
    },
    MatrixTerm {
        rows_rotation: true,
        cols_rotation: true,
        block: BlockKind::KBar,
        transpose: false,
        weight: Weight::Bar,
        sign: 1.0,
    },
    MatrixTerm {
        rows_rotation: true,
        cols_rotation: true,
        block: BlockKind::KBbar,
        transpose: false,
        weight: Weight::Bbar,
        sign: 1.0,
    },
];

// ------------------------------------------------------------------------------------------
// The IR of one description.

/// The mass terms of one block.
#[derive(Clone, Debug, PartialEq)]
pub struct BlockTerms {
    /// Volume V_b, m³.
    pub volume: Poly,
    /// Principal moments of inertia per density about x, y, z through the centroid, m⁵.
    pub inertia_per_density: [Poly; 3],
}

/// One structurally non-zero contribution to an entry of R(ξ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EntryTerm {
    /// The contact.
    pub contact: usize,
    /// Index into [`MATRIX_TERMS`].
    pub term: usize,
    /// The block entry (row, column).
    pub at: (usize, usize),
}

/// A structurally non-zero entry (row ≤ col; R is symmetric) with its contributions, by
/// contact then by term.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// Row over the kept DOFs.
    pub row: usize,
    /// Column over the kept DOFs.
    pub col: usize,
    /// The contributions.
    pub terms: Vec<EntryTerm>,
}

/// The IR of a validated description.
#[derive(Clone, Debug, PartialEq)]
pub struct Ir {
    /// 2D in-plane or 3D.
    pub dim: Dim,
    /// The kept global DOFs.
    pub dofs: &'static [usize],
    /// The blocks of the cell (one today).
    pub blocks: Vec<BlockTerms>,
    /// The contacts γ.
    pub contacts: Vec<ContactTerms>,
    /// The structurally non-zero continuum tensor components.
    pub tensors: Vec<TensorFormula>,
    /// The structurally non-zero entries of R(ξ), upper triangle.
    pub matrix: Vec<Entry>,
    /// The structurally non-zero entries of ∂R/∂ξ_k, k = x, y, z, upper triangle.
    pub gradient: [Vec<Entry>; 3],
    /// The models with specialised code: ISC, OC and each listed Taylor order.
    pub models: Vec<Model>,
}

impl Ir {
    /// Lowers a validated description.
    pub fn of(desc: &Description) -> Ir {
        let contacts: Vec<ContactTerms> = desc.contacts.iter().map(expand::contact_terms).collect();
        let dofs = dof_map(desc.dim);
        let entries = |axis_k: Option<usize>| -> Vec<Entry> {
            let mut out = Vec::new();
            for (i, &gi) in dofs.iter().enumerate() {
                for (j, &gj) in dofs.iter().enumerate().skip(i) {
                    let mut terms = Vec::new();
                    for (g, c) in contacts.iter().enumerate() {
                        if axis_k.is_some_and(|k| c.r[k].is_zero()) {
                            continue;
                        }
                        for (t, term) in MATRIX_TERMS.iter().enumerate() {
                            if !term.applies(gi, gj) {
                                continue;
                            }
                            let at = term.block_index(gi, gj);
                            if !c.block(term.block)[at.0][at.1].is_zero() {
                                terms.push(EntryTerm {
                                    contact: g,
                                    term: t,
                                    at,
                                });
                            }
                        }
                    }
                    if !terms.is_empty() {
                        out.push(Entry {
                            row: i,
                            col: j,
                            terms,
                        });
                    }
                }
            }
            out
        };
        let matrix = entries(None);
        let gradient = [entries(Some(0)), entries(Some(1)), entries(Some(2))];
        let mut models = vec![Model::Isc, Model::Oc];
        models.extend(desc.orders.iter().filter_map(|&n| Model::order(n).ok()));
        Ir {
            dim: desc.dim,
            dofs,
            blocks: vec![BlockTerms {
                volume: expand::volume(desc),
                inertia_per_density: expand::inertia_per_density(desc),
            }],
            tensors: expand::tensors_of(desc.dim, &contacts, &expand::volume(desc)),
            contacts,
            matrix,
            gradient,
            models,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algebra::rational_to_f64;

    #[test]
    fn orders_are_checked_when_built() {
        for n in [0, 2, 4, 200, MAX_ORDER] {
            let m = Model::order(n).unwrap();
            assert_eq!(m.taylor_order(), Some(n));
            assert_eq!(m.to_string().parse::<Model>().unwrap(), m);
        }
        for n in [1, 3, 401, MAX_ORDER + 2, u32::MAX] {
            let e = Model::order(n).unwrap_err();
            assert!(e.to_string().contains(&format!("order:{n}")), "{e}");
        }
        assert_eq!(Model::order(2).unwrap(), Model::SOC);
        assert_eq!(Model::order_const(8), Model::order(8).unwrap());
        assert!(std::panic::catch_unwind(|| Model::order_const(7)).is_err());
        assert_eq!("order:3".parse::<Model>().unwrap_err().0, "order:3");
        assert_eq!(Model::Isc.taylor_order(), None);
    }

    #[test]
    fn taylor_coefficients_are_those_of_the_phases() {
        // 1 − cos 2x = 2x² − (2/3)x⁴ + …, sin 2x = 2x − (4/3)x³ + ….
        let c = taylor_coefficients(4);
        let v: Vec<f64> = c.iter().map(|(_, c)| rational_to_f64(c)).collect();
        assert_eq!(v, [2.0, 2.0, -4.0 / 3.0, -2.0 / 3.0]);
        assert_eq!(c[0].0.sum, TaylorSum::Sin);
        assert_eq!(c[1].0.sum, TaylorSum::OneMinusCos);
    }

    #[test]
    fn oc_is_soc_with_the_lever_term_at_order_zero() {
        for w in Weight::ALL {
            let expect = if w == Weight::Bar {
                Truncation::Degree(0)
            } else {
                Model::SOC.truncation(w)
            };
            assert_eq!(Model::Oc.truncation(w), expect);
        }
    }

    #[test]
    fn dof_map_splits_into_translations_and_rotations() {
        assert_eq!(Dim::Two.translations().collect::<Vec<_>>(), [0, 1]);
        assert_eq!(Dim::Two.rotations().collect::<Vec<_>>(), [2]);
        assert_eq!(Dim::Three.dofs(), 6);
    }
}
