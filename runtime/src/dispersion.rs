//! Dispersion ω(ξ) of a packing for any continuum model: every branch with ω², mode shape,
//! label, group velocity and stability, and branch tracking along a path of ξ.
//!
//! The generalised problem R(ξ) Y = ω² M Y is mass-normalised to A = M^{-1/2} R M^{-1/2} and
//! solved with the graded Jacobi solver of [`crate::eigen`], which keeps every eigenvalue to
//! high relative accuracy: at ξa = 1e-8 the acoustic ω² is ~1e-16 of the spin ω² and still has
//! full digits, because each entry of R is computed to full relative accuracy (sin², Taylor sums
//! by recurrence) and Jacobi does not mix the scales.

use crate::characteristic::{Assembly, Model, assemble_into};
use crate::cubic_eigen::{CubicLanes, EigenPath, sym_eigen3};
use crate::direction::Direction;
use crate::eigen::{EigenError, SymEigen, sym_eigen};
use crate::label::{Label, dominant, shares};
use crate::lanes::{F4, Lane};
use crate::packing::{Dim, Discrete, Material, Packing, PackingError, Params, dof_map};
use crate::plate::{self, OUT, Plate};
use crate::velocities::{VelocityError, direction, long_waves_with_slopes};
use nalgebra::{Matrix3, SMatrix, Vector3};

/// Which code assembles the characteristic matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum AssemblyPath {
    /// Specialised code where the packing has it for the model, otherwise generic.
    #[default]
    Auto,
    /// Always the generic interpreter.
    Generic,
    /// Only specialised code (an error where there is none).
    Specialised,
}

/// Which eigen-solver the one-block engine uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum EigenSolver {
    /// The certified cubic ([`crate::cubic_eigen`]) on the 3×3 matrix (2D) or on the two
    /// decoupled 3×3 blocks (3D, in-plane ξ on a symmetric wall), Jacobi where a DOF decouples
    /// exactly, where the certificate does not hold, or where the 6×6 blocks are coupled.
    #[default]
    Auto,
    /// Always the Jacobi solver ([`crate::eigen::sym_eigen`]).
    Jacobi,
}

/// Whether a branch is physically admissible.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// ω² ≥ 0.
    Stable,
    /// ω² < 0: the truncated model is not positive definite here.
    Unstable,
}

impl Status {
    /// Lower-case name as in CSV.
    pub fn name(self) -> &'static str {
        match self {
            Status::Stable => "stable",
            Status::Unstable => "unstable",
        }
    }
}

/// Up to six values, one per kept DOF, stored inline (no allocation on the hot path).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DofVec<T: Copy + Default> {
    values: [T; 6],
    len: usize,
}

impl DofVec<f64> {
    /// The dot product over the kept DOFs, summed in order (three for 2D, else all six slots:
    /// those past `len` are zero).
    #[inline(always)]
    pub fn dot(&self, other: &Self) -> f64 {
        let (a, b) = (&self.values, &other.values);
        if self.len == 3 {
            a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
        } else {
            (0..6).fold(0.0, |s, k| s + a[k] * b[k])
        }
    }
}

impl<T: Copy + Default> DofVec<T> {
    /// From the first `len` values produced by `f`.
    pub fn from_fn(len: usize, mut f: impl FnMut(usize) -> T) -> Self {
        let mut values = [T::default(); 6];
        for (i, v) in values.iter_mut().enumerate().take(len) {
            *v = f(i);
        }
        DofVec { values, len }
    }
}

impl<T: Copy + Default> std::ops::Deref for DofVec<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.values[..self.len]
    }
}

impl<T: Copy + Default> std::ops::DerefMut for DofVec<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.values[..self.len]
    }
}

impl<T: Copy + Default + serde::Serialize> serde::Serialize for DofVec<T> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.iter())
    }
}

/// One branch at one wave vector.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Branch {
    /// Tracked branch index (ascending ω² at the first point of a path).
    pub index: usize,
    /// ω², rad²/s²; negative when unstable.
    pub omega2: f64,
    /// p, s, r (2D); also f, t in 3D.
    pub label: Label,
    /// Kinetic-energy shares (p, s, f, r, t).
    pub shares: [f64; 5],
    /// Mode over the kept DOFs as (re, im): translations real, rotations imaginary
    /// (convention e^{+iξ·x}); mass-normalised (X^H M X = 1), kg^{-1/2}.
    pub mode: DofVec<(f64, f64)>,
    /// Group velocity ∇_ξ ω, m/s; `None` when ω² ≤ 0 away from ξ = 0.
    pub group_velocity: Option<[f64; 3]>,
    /// Stable or unstable.
    pub status: Status,
    /// Mass-weighted real eigenvector (for tracking).
    #[serde(skip)]
    pub y: DofVec<f64>,
}

impl Branch {
    /// ω, rad/s, if stable.
    pub fn omega(&self) -> Option<f64> {
        (self.status == Status::Stable).then(|| self.omega2.max(0.0).sqrt())
    }
}

/// All branches at one wave vector ξ = ξ (cos θ, sin θ).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Point {
    /// Wave number ξ, rad/m.
    pub xi: f64,
    /// Direction θ, radians from x.
    pub theta: f64,
    /// Branches, by tracked index.
    pub branches: Vec<Branch>,
}

/// Why a dispersion point cannot be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DispersionError {
    /// The packing or material is invalid.
    #[error(transparent)]
    Packing(#[from] PackingError),
    /// The model's matrix overflows (a high Taylor order far beyond the zone).
    #[error(
        "the characteristic matrix of {model} is not finite at ξ = {xi} rad/m (the Taylor polynomial overflows)"
    )]
    Overflow {
        /// The model.
        model: Model,
        /// The wave number.
        xi: f64,
    },
    /// The eigen-solver did not converge.
    #[error("eigen-solver: {0}")]
    Eigen(#[from] EigenError),
    /// Long-wave limit unavailable.
    #[error(transparent)]
    Velocity(#[from] VelocityError),
    /// No specialised code for this model.
    #[error("packing `{packing}` has no specialised code for {model}")]
    NotSpecialised {
        /// The packing.
        packing: String,
        /// The model.
        model: Model,
    },
    /// A wave number or direction that is not finite.
    #[error("wave number and direction must be finite, got ξ = {xi}, θ = {theta}")]
    NotFinite {
        /// ξ.
        xi: f64,
        /// θ.
        theta: f64,
    },
}

/// A dispersion solver for one packing at fixed parameters and material.
pub struct Dispersion<'a> {
    packing: &'a dyn Packing,
    discrete: Discrete,
    /// 1/√m per kept DOF (inline: the hot path reads it per entry).
    inv_sqrt_mass: [f64; 6],
    /// Axes k with some contact r_k ≠ 0: ∂R/∂ξ_k is identically zero on the others.
    grad_axes: [bool; 3],
    /// A single-leaf wall: its flexural block is condensed ([`crate::plate`]).
    plate: bool,
    path: AssemblyPath,
    solver: EigenSolver,
}

impl<'a> Dispersion<'a> {
    /// Checks parameters and material, and evaluates the discrete model once.
    pub fn new(
        packing: &'a dyn Packing,
        params: &Params,
        material: &Material,
    ) -> Result<Self, DispersionError> {
        let discrete = packing.checked_discrete(params, material)?;
        let masses = discrete.dof_masses();
        let mut inv_sqrt_mass = [0.0; 6];
        for (s, m) in inv_sqrt_mass.iter_mut().zip(&masses) {
            *s = 1.0 / m.sqrt();
        }
        let dofs = dof_map(discrete.dim);
        debug_assert!(dofs.iter().enumerate().all(|(i, &g)| g
            == if dofs.len() == 3 {
                axis_of::<3>(i)
            } else {
                axis_of::<6>(i)
            }));
        let grad_axes = std::array::from_fn(|k| discrete.contacts.iter().any(|c| c.r[k] != 0.0));
        let plate = plate::applies(&discrete);
        Ok(Dispersion {
            packing,
            discrete,
            inv_sqrt_mass,
            grad_axes,
            plate,
            path: AssemblyPath::Auto,
            solver: EigenSolver::Auto,
        })
    }

    /// Chooses the assembly path.
    pub fn with_path(mut self, path: AssemblyPath) -> Self {
        self.path = path;
        self
    }

    /// Chooses the eigen-solver (the default tries the certified fast path first).
    pub fn with_solver(mut self, solver: EigenSolver) -> Self {
        self.solver = solver;
        self
    }

    /// The discrete model.
    pub fn discrete(&self) -> &Discrete {
        &self.discrete
    }

    /// The characteristic matrix R(ξ) (2D packings).
    pub fn assemble2(
        &self,
        model: Model,
        xi: &Vector3<f64>,
        grad: bool,
    ) -> Result<Assembly<3>, DispersionError> {
        let mut out = Assembly::zeros();
        self.assemble2_into(model, xi, grad, &mut out)?;
        Ok(out)
    }

    /// The characteristic matrix R(ξ) (3D packings).
    pub fn assemble3(
        &self,
        model: Model,
        xi: &Vector3<f64>,
        grad: bool,
    ) -> Result<Assembly<6>, DispersionError> {
        let mut out = Assembly::zeros();
        self.assemble3_into(model, xi, grad, &mut out)?;
        Ok(out)
    }

    fn assemble2_into(
        &self,
        model: Model,
        xi: &Vector3<f64>,
        grad: bool,
        out: &mut Assembly<3>,
    ) -> Result<(), DispersionError> {
        if self.path != AssemblyPath::Generic
            && let Some(s) = self.packing.specialised()
            && s.assemble2(&self.discrete, model, xi, grad, out)
        {
            return Ok(());
        }
        self.fallback(model)?;
        assemble_into::<3>(&self.discrete, model, xi, grad, out);
        Ok(())
    }

    fn assemble3_into(
        &self,
        model: Model,
        xi: &Vector3<f64>,
        grad: bool,
        out: &mut Assembly<6>,
    ) -> Result<(), DispersionError> {
        if self.path != AssemblyPath::Generic
            && let Some(s) = self.packing.specialised()
            && s.assemble3(&self.discrete, model, xi, grad, out)
        {
            return Ok(());
        }
        self.fallback(model)?;
        assemble_into::<6>(&self.discrete, model, xi, grad, out);
        Ok(())
    }

    fn fallback(&self, model: Model) -> Result<(), DispersionError> {
        if self.path == AssemblyPath::Specialised {
            return Err(DispersionError::NotSpecialised {
                packing: self.packing.description().name.clone(),
                model,
            });
        }
        Ok(())
    }

    /// Every branch at ξ (rad/m) in direction θ, ascending ω². An error if ξ or θ is not
    /// finite.
    pub fn solve(
        &self,
        model: Model,
        direction: Direction,
        xi: f64,
    ) -> Result<Point, DispersionError> {
        let theta = direction.as_radians();
        finite(xi, theta)?;
        self.solve_along(model, theta, &direction.unit(), xi)
    }

    /// [`Dispersion::solve`] with the unit vector `e` of θ given (a sweep computes it once);
    /// ξ and θ finite.
    #[inline(always)]
    fn solve_along(
        &self,
        model: Model,
        theta: f64,
        e: &Vector3<f64>,
        xi: f64,
    ) -> Result<Point, DispersionError> {
        let mut branches = Vec::with_capacity(self.discrete.dof_map().len());
        self.fill_along(model, theta, e, xi, &mut branches)?;
        Ok(Point {
            xi,
            theta,
            branches,
        })
    }

    /// [`Dispersion::solve`] into `out`, reusing its branch buffer: no allocation once it has
    /// room for every branch (a caller that solves many points one by one). On an error `out`
    /// holds no branches.
    pub fn solve_into(
        &self,
        model: Model,
        direction: Direction,
        xi: f64,
        out: &mut Point,
    ) -> Result<(), DispersionError> {
        let theta = direction.as_radians();
        out.xi = xi;
        out.theta = theta;
        out.branches.clear();
        finite(xi, theta)?;
        let filled = self.fill_along(model, theta, &direction.unit(), xi, &mut out.branches);
        if filled.is_err() {
            out.branches.clear();
        }
        filled
    }

    /// The branches at ξ along the unit vector `e` of θ appended to `out`.
    #[inline(always)]
    fn fill_along(
        &self,
        model: Model,
        theta: f64,
        e: &Vector3<f64>,
        xi: f64,
        out: &mut Vec<Branch>,
    ) -> Result<(), DispersionError> {
        let e = *e;
        let k = e * xi;
        match self.discrete.dim {
            Dim::Two => {
                let mut a = Assembly::<3>::zeros();
                self.assemble2_into(model, &k, true, &mut a)?;
                self.branches::<3>(model, &a, &e, theta, xi, None, out)
            }
            Dim::Three => {
                let mut a = Assembly::<6>::zeros();
                self.assemble3_into(model, &k, true, &mut a)?;
                let plate = self.plate_at(model, &k, &a, true);
                self.branches::<6>(model, &a, &e, theta, xi, plate.as_ref(), out)
            }
        }
    }

    /// ω² only, ascending, without modes, labels or group velocities (the cheapest solve). An
    /// error if ξ or θ is not finite, as for [`Dispersion::solve`].
    pub fn omega2(
        &self,
        model: Model,
        direction: Direction,
        xi: f64,
    ) -> Result<Vec<f64>, DispersionError> {
        self.values_at(model, direction, xi).map(|(w, _)| w)
    }

    /// Which eigen-solver answers at ξ (rad/m) along `direction`: the certified fast path or
    /// the Jacobi fallback (for statistics such as `continuumnize cost`).
    pub fn eigen_path(
        &self,
        model: Model,
        direction: Direction,
        xi: f64,
    ) -> Result<EigenPath, DispersionError> {
        self.values_at(model, direction, xi).map(|(_, path)| path)
    }

    /// ω² ascending at ξ (rad/m) along `direction`, from the matrix without gradients, and
    /// which eigen-solver answered.
    fn values_at(
        &self,
        model: Model,
        direction: Direction,
        xi: f64,
    ) -> Result<(Vec<f64>, EigenPath), DispersionError> {
        let theta = direction.as_radians();
        finite(xi, theta)?;
        let k = direction.unit() * xi;
        Ok(match self.discrete.dim {
            Dim::Two => {
                let mut a = Assembly::<3>::zeros();
                self.assemble2_into(model, &k, false, &mut a)?;
                let (e, path, _) = self.eigen::<3>(&self.scaled::<3>(model, &a.r, xi)?, None)?;
                (e.values.to_vec(), path)
            }
            Dim::Three => {
                let mut a = Assembly::<6>::zeros();
                self.assemble3_into(model, &k, false, &mut a)?;
                let plate = self.plate_at(model, &k, &a, false);
                let (e, path, _) =
                    self.eigen::<6>(&self.scaled::<6>(model, &a.r, xi)?, plate.as_ref())?;
                (e.values.to_vec(), path)
            }
        })
    }

    /// The eigen-decomposition of the scaled matrix (unless [`EigenSolver::Jacobi`] is
    /// chosen): 3×3 by [`sym_eigen3`]; 6×6 as two 3×3 blocks where the in-plane DOFs
    /// (x, y, θz) decouple exactly from the out-of-plane ones (in-plane ξ on a wall symmetric
    /// about its mid-plane), else Jacobi. With `plate`, the out-of-plane block is its condensed
    /// form, whose own decomposition is returned beside (for the group velocities).
    #[inline(always)]
    fn eigen<const N: usize>(
        &self,
        a: &SMatrix<f64, N, N>,
        plate: Option<&Plate>,
    ) -> Result<(SymEigen<N>, EigenPath, Option<SymEigen<3>>), EigenError> {
        if self.solver == EigenSolver::Auto {
            if N == 3 {
                let (e, path) = sym_eigen3(&Matrix3::from_fn(|i, j| a[(i, j)]))?;
                let e = SymEigen {
                    values: std::array::from_fn(|i| e.values[i]),
                    vectors: SMatrix::from_fn(|i, j| e.vectors[(i, j)]),
                    sweeps: e.sweeps,
                };
                return Ok((e, path, None));
            }
            if N == 6 {
                // Lower triangle, as the solvers read it.
                let coupled = IN
                    .iter()
                    .any(|&i| OUT.iter().any(|&j| a[(i.max(j), i.min(j))] != 0.0));
                if !coupled {
                    let block = |d: [usize; 3]| Matrix3::from_fn(|i, j| a[(d[i], d[j])]);
                    // Both blocks' cubics in two vector lanes: one chain of divisions for two.
                    let blocks = [block(IN), plate.map_or_else(|| block(OUT), |p| p.a)];
                    let lanes = CubicLanes::of(&blocks);
                    let (ein, pin) = lanes.solve(0, &blocks[0])?;
                    let (raw, pout) = lanes.solve(1, &blocks[1])?;
                    // The condensed block's eigenvectors back to modes of the scaled matrix.
                    let (eout, raw) = match plate {
                        Some(p) => (
                            SymEigen {
                                values: raw.values,
                                vectors: Matrix3::from_columns(&std::array::from_fn::<_, 3, _>(
                                    |c| p.z(&p.w(&raw.vectors.column(c).into_owned())),
                                )),
                                sweeps: raw.sweeps,
                            },
                            Some(raw),
                        ),
                        None => (raw, None),
                    };
                    let path = if pin == EigenPath::Jacobi || pout == EigenPath::Jacobi {
                        EigenPath::Jacobi
                    } else if pin == EigenPath::Fast && pout == EigenPath::Fast {
                        EigenPath::Fast
                    } else {
                        EigenPath::Decoupled
                    };
                    let merged = merge_blocks::<N>(&ein, IN, &eout, OUT);
                    return Ok((merged, path, raw));
                }
            }
        }
        Ok((sym_eigen(a)?, EigenPath::Jacobi, None))
    }

    #[inline(always)]
    fn scaled<const N: usize>(
        &self,
        model: Model,
        r: &SMatrix<f64, N, N>,
        xi: f64,
    ) -> Result<SMatrix<f64, N, N>, DispersionError> {
        let s = &self.inv_sqrt_mass;
        let a = SMatrix::<f64, N, N>::from_fn(|i, j| r[(i, j)] * s[i] * s[j]);
        // Branch-free scan (`fold` with `&`).
        if !a.as_slice().iter().fold(true, |ok, v| ok & v.is_finite()) {
            return Err(DispersionError::Overflow { model, xi });
        }
        Ok(a)
    }

    /// The condensed flexural block at ξ = `k` ([`crate::plate`]): for a single-leaf wall, at
    /// in-plane ξ ≠ 0, under the default solver.
    #[inline(always)]
    fn plate_at(
        &self,
        model: Model,
        k: &Vector3<f64>,
        a: &Assembly<6>,
        grad: bool,
    ) -> Option<Plate> {
        let applies = self.plate
            && self.solver == EigenSolver::Auto
            && k.z == 0.0
            && (k.x, k.y) != (0.0, 0.0);
        if !applies {
            return None;
        }
        Plate::new(&self.discrete, model, k, a, &self.inv_sqrt_mass, grad)
    }

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn branches<const N: usize>(
        &self,
        model: Model,
        a: &Assembly<N>,
        e: &Vector3<f64>,
        theta: f64,
        xi: f64,
        plate: Option<&Plate>,
        out: &mut Vec<Branch>,
    ) -> Result<(), DispersionError> {
        let scaled = self.scaled::<N>(model, &a.r, xi)?;
        let (eig, _, raw) = self.eigen::<N>(&scaled, plate)?;
        let start = out.len();
        // The condensed block's branches (their in-plane entries exactly zero) take their group
        // velocities from it, not from the full matrix's Hellmann–Feynman form.
        let condensed: [bool; N] = std::array::from_fn(|col| {
            raw.is_some() && IN.iter().all(|&i| eig.vectors[(i, col)] == 0.0)
        });
        self.branches_of(model, a, &eig, e, theta, xi, &condensed, out)?;
        if let (Some(p), Some(raw)) = (plate, raw) {
            self.plate_group_velocities(p, &raw, &condensed, &mut out[start..]);
        }
        Ok(())
    }

    /// The group velocities of the out-of-plane branches from the condensed block: the
    /// Hellmann–Feynman form of the full matrix cancels as its entries do.
    fn plate_group_velocities<const N: usize>(
        &self,
        p: &Plate,
        raw: &SymEigen<3>,
        condensed: &[bool; N],
        out: &mut [Branch],
    ) {
        // The out-of-plane columns, in merged order, are the block's own in its order; their
        // branches were built without a group velocity, given here where ω² > 0 (ξ ≠ 0 here).
        let columns = out.iter_mut().zip(condensed).filter(|(_, c)| **c);
        for (k, (b, _)) in columns.take(3).enumerate() {
            let lambda = raw.values[k];
            let w = p.w(&raw.vectors.column(k).into_owned());
            if b.omega2 <= 0.0 || lambda <= 0.0 {
                continue;
            }
            let d = p.d_lambda(lambda, &w);
            let half_inv_omega = 0.5 / lambda.sqrt();
            b.group_velocity = Some(std::array::from_fn(|a| {
                if self.grad_axes[a] {
                    d[a] * half_inv_omega
                } else {
                    0.0
                }
            }));
        }
    }

    /// The branches of the eigen-decomposition `eig` of the scaled matrix of `a` appended to
    /// `out`.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn branches_of<const N: usize>(
        &self,
        model: Model,
        a: &Assembly<N>,
        eig: &SymEigen<N>,
        e: &Vector3<f64>,
        theta: f64,
        xi: f64,
        condensed: &[bool; N],
        out: &mut Vec<Branch>,
    ) -> Result<(), DispersionError> {
        let largest = eig.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let start = out.len();
        out.reserve(N);
        // ∂R/∂ξ_k interleaved by axis once for all branches (lane k: axis k).
        let grads: [[F4; N]; N] = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                F4::from([a.grad[0][(i, j)], a.grad[1][(i, j)], a.grad[2][(i, j)], 0.0])
            })
        });
        let mut any_acoustic_at_zero = false;
        for (col, &condensed) in condensed.iter().enumerate() {
            let mut lambda = eig.values[col];
            // A PSD model can only be negative by rounding of an exact zero.
            if model.is_psd() && lambda < 0.0 && -lambda <= 64.0 * f64::EPSILON * largest {
                lambda = 0.0;
            }
            any_acoustic_at_zero |= xi == 0.0 && lambda == 0.0;
            let y: [f64; N] = std::array::from_fn(|i| eig.vectors[(i, col)]);
            out.push(self.make_branch(&grads, y, lambda, e, xi, !condensed));
        }
        if any_acoustic_at_zero {
            let out = &mut out[start..];
            let slots: Vec<usize> = (0..N).filter(|&i| out[i].omega2 == 0.0).collect();
            self.replace_with_long_waves(out, &slots, theta)?;
        }
        Ok(())
    }

    #[inline(always)]
    fn make_branch<const N: usize>(
        &self,
        grads: &[[F4; N]; N],
        mut y: [f64; N],
        lambda: f64,
        e: &Vector3<f64>,
        xi: f64,
        hellmann_feynman: bool,
    ) -> Branch {
        let s = &self.inv_sqrt_mass;
        // Sign: the largest mass-weighted component positive.
        let big = y
            .iter()
            .copied()
            .fold(0.0f64, |m, v| if v.abs() > m.abs() { v } else { m });
        if big < 0.0 {
            y.iter_mut().for_each(|v| *v = -*v);
        }
        // The layout of `dof_map` known at compile time (no scatter through memory, which
        // stalled the vector loads of `shares`).
        let (u, w) = if N == 3 {
            (
                Vector3::new(y[0], y[1], 0.0),
                Vector3::new(0.0, 0.0, y[N - 1]),
            )
        } else {
            let at = |i: usize| y[i % N];
            (
                Vector3::new(at(0), at(1), at(2)),
                Vector3::new(at(3), at(4), at(5)),
            )
        };
        let sh = shares(&u, &w, e);
        let label = dominant(&sh);
        let yy: [f64; N] = std::array::from_fn(|i| y[i] * s[i]);
        let mode = DofVec::from_fn(N, |i| {
            if axis_of::<N>(i) < 3 {
                (yy[i], 0.0)
            } else {
                (0.0, yy[i])
            }
        });
        let status = if lambda < 0.0 {
            Status::Unstable
        } else {
            Status::Stable
        };
        let wanted = hellmann_feynman && (lambda > 0.0 || (xi == 0.0 && lambda == 0.0));
        let group_velocity = wanted.then(|| {
            // Hellmann–Feynman: ∂ω/∂ξ_k = yᵀ ∂R/∂ξ_k y / 2ω (0 at ω = 0), one division for
            // every axis, and the symmetric quadratic form over one triangle.
            let half_inv_omega = if lambda > 0.0 {
                0.5 / lambda.sqrt()
            } else {
                0.0
            };
            // The three axes in vector lanes (lane k: axis k; the same operations in the same
            // order as one axis at a time).
            let mut q = F4::splat(0.0);
            for i in 0..N {
                let y_i = F4::splat(yy[i]);
                let mut row = F4::splat(0.5) * grads[i][i] * y_i;
                for (&g_ij, &y_j) in grads[i][i + 1..].iter().zip(&yy[i + 1..]) {
                    row = row + g_ij * F4::splat(y_j);
                }
                q = q + row * y_i;
            }
            let v = F4::splat(2.0) * q * F4::splat(half_inv_omega);
            // ∂R/∂ξ_k is identically zero: +0, whatever the signs of the zero terms.
            std::array::from_fn(|k| if self.grad_axes[k] { v.0[k] } else { 0.0 })
        });
        Branch {
            index: 0,
            omega2: lambda,
            label,
            shares: sh,
            mode,
            group_velocity,
            status,
            y: DofVec::from_fn(N, |i| y[i]),
        }
    }

    /// At ξ = 0 the acoustic eigenvectors are any basis of the translations; use the long-wave
    /// modes of the direction instead, with their group velocities.
    fn replace_with_long_waves(
        &self,
        out: &mut [Branch],
        slots: &[usize],
        theta: f64,
    ) -> Result<(), DispersionError> {
        let waves = long_waves_with_slopes(&self.discrete, Direction::radians(theta))?;
        let map = dof_map(self.discrete.dim);
        let e = direction(theta);
        let across = Vector3::new(-e.y, e.x, 0.0);
        let m = self.discrete.mass;
        for (slot, (w, dc)) in slots.iter().zip(&waves) {
            let b = &mut out[*slot];
            let ntr = map.iter().filter(|g| **g < 3).count();
            let y = DofVec::from_fn(map.len(), |i| if i < ntr { w.mode[i] } else { 0.0 });
            let mut u = Vector3::zeros();
            for i in 0..ntr {
                u[i] = w.mode[i];
            }
            b.shares = shares(&u, &Vector3::zeros(), &e);
            b.label = w.label;
            b.mode = DofVec::from_fn(map.len(), |i| (y[i] / m.sqrt(), 0.0));
            let v = w.velocity * e + *dc * across;
            b.group_velocity = Some([v.x, v.y, v.z]);
            b.y = y;
        }
        Ok(())
    }

    /// Tracked dispersion along a ray θ over the wave numbers `xis` (rad/m): branch indices
    /// follow the mode shape by continuity, not by sorting.
    ///
    /// A 2D ray is solved four points at a time, their 3×3 cubics in vector lanes
    /// ([`CubicLanes`]; the same bits as point by point). From [`PARALLEL_SWEEP`] points on,
    /// chunks of points are solved in parallel (rayon) and tracked afterwards in one sequential
    /// pass; the result is the same (each point is solved independently, tracking runs in
    /// order), and so is the error: the first in `xis` order. A caller that sweeps repeatedly
    /// saves the allocations with [`Dispersion::sweep_into`].
    pub fn sweep(
        &self,
        model: Model,
        direction: Direction,
        xis: &[f64],
    ) -> Result<Vec<Point>, DispersionError> {
        let mut out = Vec::new();
        self.sweep_into(model, direction, xis, &mut out)?;
        Ok(out)
    }

    /// [`Dispersion::sweep`] into `out`, reusing its points and their branch buffers: no
    /// allocation when `out` already holds as many points as `xis` (a caller that sweeps again
    /// and again, such as a parameter study). On an error `out` is empty.
    pub fn sweep_into(
        &self,
        model: Model,
        direction: Direction,
        xis: &[f64],
        out: &mut Vec<Point>,
    ) -> Result<(), DispersionError> {
        // The direction's unit vector once for the whole ray (one `sin_cos`).
        let theta = direction.as_radians();
        let e = direction.unit();
        let n = self.discrete.dof_map().len();
        out.resize_with(xis.len(), || Point {
            xi: 0.0,
            theta,
            branches: Vec::with_capacity(n),
        });
        let ray = Ray { model, theta, e };
        let solved = if xis.len() >= PARALLEL_SWEEP {
            use rayon::prelude::*;
            // Chunks of 256 points (a multiple of `SWEEP_LANES`); the first error in `xis` order.
            let parts: Vec<Result<(), DispersionError>> = xis
                .par_chunks(256)
                .zip(out.par_chunks_mut(256))
                .map(|(xis, out)| self.points_into(&ray, xis, out))
                .collect();
            parts.into_iter().collect()
        } else {
            self.points_into(&ray, xis, out)
        };
        if let Err(err) = solved {
            out.clear();
            return Err(err);
        }
        track_in_order(out);
        Ok(())
    }

    /// The points of `ray` at `xis` written into `out` (as many points), untracked: for a 2D
    /// packing with the default solver four at a time, their 3×3 eigen-solves in vector lanes
    /// ([`CubicLanes`]); the same points, bit for bit, and the same first error as solving them
    /// one by one.
    fn points_into(
        &self,
        ray: &Ray,
        xis: &[f64],
        out: &mut [Point],
    ) -> Result<(), DispersionError> {
        let mut start = 0;
        if self.discrete.dim == Dim::Two && self.solver == EigenSolver::Auto {
            // Four at a time: eight lanes solve eight cubics faster than two fours, but a sweep
            // in eights was no faster (faster in one binary, slower in another).
            start = xis.len() - xis.len() % SWEEP_LANES;
            self.lanes_into(ray, &xis[..start], &mut out[..start])?;
        }
        self.one_by_one_into(ray, &xis[start..], &mut out[start..])
    }

    /// [`Dispersion::points_into`] of a 2D ray, `xis.len()` a multiple of [`SWEEP_LANES`]:
    /// that many points at a time, their cubics in vector lanes ([`CubicLanes`]); a group with a
    /// bad point is solved point by point (the same first error, in order).
    fn lanes_into(&self, ray: &Ray, xis: &[f64], out: &mut [Point]) -> Result<(), DispersionError> {
        let Ray { model, theta, e } = *ray;
        const W: usize = SWEEP_LANES;
        let mut assembled: [Assembly<3>; W] = std::array::from_fn(|_| Assembly::zeros());
        let mut matrices = [Matrix3::zeros(); W];
        for (group, points) in xis.chunks_exact(W).zip(out.chunks_exact_mut(W)) {
            let mut assembled_all = true;
            for l in 0..W {
                let xi = group[l];
                let scaled = finite(xi, theta)
                    .and_then(|()| self.assemble2_into(model, &(e * xi), true, &mut assembled[l]))
                    .and_then(|()| self.scaled::<3>(model, &assembled[l].r, xi));
                match scaled {
                    Ok(m) => matrices[l] = m,
                    Err(_) => {
                        assembled_all = false;
                        break;
                    }
                }
            }
            if !assembled_all {
                self.one_by_one_into(ray, group, points)?;
                continue;
            }
            let lanes = CubicLanes::of(&matrices);
            for (l, p) in points.iter_mut().enumerate() {
                let (eig, _) = lanes.solve(l, &matrices[l])?;
                (p.xi, p.theta) = (group[l], theta);
                p.branches.clear();
                self.branches_of(
                    model,
                    &assembled[l],
                    &eig,
                    &e,
                    theta,
                    group[l],
                    &[false; 3],
                    &mut p.branches,
                )?;
            }
        }
        Ok(())
    }

    /// The points of `ray` at `xis` into `out` one by one, stopping at the first error.
    fn one_by_one_into(
        &self,
        ray: &Ray,
        xis: &[f64],
        out: &mut [Point],
    ) -> Result<(), DispersionError> {
        for (&xi, p) in xis.iter().zip(out) {
            finite(xi, ray.theta)?;
            (p.xi, p.theta) = (xi, ray.theta);
            p.branches.clear();
            self.fill_along(ray.model, ray.theta, &ray.e, xi, &mut p.branches)?;
        }
        Ok(())
    }
}

/// The ray of a sweep: the model, the direction θ (radians) and its unit vector.
#[derive(Clone, Copy)]
struct Ray {
    model: Model,
    theta: f64,
    e: Vector3<f64>,
}

/// Ok if ξ and θ are finite, else the error [`Dispersion::solve`] gives.
#[inline(always)]
fn finite(xi: f64, theta: f64) -> Result<(), DispersionError> {
    if xi.is_finite() && theta.is_finite() {
        Ok(())
    } else {
        Err(DispersionError::NotFinite { xi, theta })
    }
}

/// The kept-DOF indices of u1, u2, θ3 in a 3D point (the in-plane block); the out-of-plane
/// one is [`plate::OUT`].
const IN: [usize; 3] = [0, 1, 5];

/// The decomposition of a block-diagonal `N × N` matrix (N = 6) from those of its two 3×3
/// blocks on the DOFs `da` and `db`: eigenvalues merged ascending (ties: block `a` first),
/// eigenvectors embedded.
fn merge_blocks<const N: usize>(
    a: &SymEigen<3>,
    da: [usize; 3],
    b: &SymEigen<3>,
    db: [usize; 3],
) -> SymEigen<N> {
    let mut values = [0.0; N];
    let mut vectors = SMatrix::<f64, N, N>::zeros();
    let (mut i, mut j) = (0, 0);
    for col in 0..N.min(6) {
        let take_a = j == 3 || (i < 3 && a.values[i] <= b.values[j]);
        let (e, d, k) = if take_a { (a, da, i) } else { (b, db, j) };
        values[col] = e.values[k];
        for r in 0..3 {
            vectors[(d[r], col)] = e.vectors[(r, k)];
        }
        if take_a {
            i += 1;
        } else {
            j += 1;
        }
    }
    SymEigen {
        values,
        vectors,
        sweeps: a.sweeps + b.sweeps,
    }
}

/// Global axis (0–2 translations, 3–5 rotations) of kept DOF `i` of an `N`-DOF point: the layout
/// of [`dof_map`] (2D: x, y, θz; 3D: all six), as a constant.
#[inline(always)]
const fn axis_of<const N: usize>(i: usize) -> usize {
    if N == 3 && i == 2 { 5 } else { i }
}

/// Points of a 2D sweep solved together, their cubics in vector lanes.
const SWEEP_LANES: usize = 4;

/// Sweeps of at least this many points are solved in parallel over points.
pub const PARALLEL_SWEEP: usize = 10_000;

/// Tracks a list of points in order: the first point's branches keep their order, each next
/// one takes the indices of its predecessor by mode overlap ([`track`]); branches sorted by
/// index.
fn track_in_order(points: &mut [Point]) {
    for i in 0..points.len() {
        let (done, rest) = points.split_at_mut(i);
        let p = &mut rest[0];
        match done.last() {
            None => p
                .branches
                .iter_mut()
                .enumerate()
                .for_each(|(i, b)| b.index = i),
            Some(prev) => track(&prev.branches, &mut p.branches),
        }
        // Mostly in order already along a ray: no moves of the (large) branches then.
        if !p.branches.is_sorted_by_key(|b| b.index) {
            p.branches.sort_by_key(|b| b.index);
        }
    }
}

/// Assigns to `next` the indices of `prev` that maximise the total mode overlap.
///
/// Exhaustive over the permutations (at most 6! for six branches), in a fixed order; the first
/// permutation that beats the best so far by more than 1e-12 wins. Without allocation for up
/// to six branches (the one-block engine); longer lists take the same search on the heap.
pub fn track(prev: &[Branch], next: &mut [Branch]) {
    let n = prev.len();
    if n > 6 {
        return track_heap(prev, next);
    }
    if n == 3 && next.len() == 3 && prev.iter().chain(next.iter()).all(|b| b.y.len == 3) {
        // The six permutations in the order `permute_inline` visits them (so that ties resolve
        // the same way), without the recursion (a 2D sweep tracks every point).
        const ORDER: [[usize; 3]; 6] = [
            [0, 1, 2],
            [0, 2, 1],
            [1, 0, 2],
            [1, 2, 0],
            [2, 1, 0],
            [2, 0, 1],
        ];
        // The six modes read once (three DOFs each), each overlap summed in DOF order as
        // `DofVec::dot` sums it.
        let m = |b: &Branch| {
            let v = &b.y.values;
            [v[0], v[1], v[2]]
        };
        let (yp, yq) = (
            [m(&prev[0]), m(&prev[1]), m(&prev[2])],
            [m(&next[0]), m(&next[1]), m(&next[2])],
        );
        let o = |i: usize, j: usize| {
            (yp[i][0] * yq[j][0] + yp[i][1] * yq[j][1] + yp[i][2] * yq[j][2]).abs()
        };
        let overlap = [
            [o(0, 0), o(0, 1), o(0, 2)],
            [o(1, 0), o(1, 1), o(1, 2)],
            [o(2, 0), o(2, 1), o(2, 2)],
        ];
        let mut best = 0;
        let mut best_score = f64::NEG_INFINITY;
        for (k, p) in ORDER.iter().enumerate() {
            let score = overlap[0][p[0]] + overlap[1][p[1]] + overlap[2][p[2]];
            if score > best_score + 1e-12 {
                best_score = score;
                best = k;
            }
        }
        for (i, &j) in ORDER[best].iter().enumerate() {
            next[j].index = prev[i].index;
        }
        return;
    }
    let mut overlap = [[0.0f64; 6]; 6];
    for (i, p) in prev.iter().enumerate() {
        for (j, q) in next.iter().enumerate().take(6) {
            overlap[i][j] = p.y.dot(&q.y).abs();
        }
    }
    let mut perm = [0usize, 1, 2, 3, 4, 5];
    let mut best = perm;
    let mut best_score = f64::NEG_INFINITY;
    permute_inline(&mut perm[..n], 0, &mut |p| {
        let score: f64 = (0..n).map(|i| overlap[i][p[i]]).sum();
        if score > best_score + 1e-12 {
            best_score = score;
            best[..n].copy_from_slice(p);
        }
    });
    for (i, &j) in best[..n].iter().enumerate() {
        next[j].index = prev[i].index;
    }
}

/// The same search in the same order as [`permute`], statically dispatched.
fn permute_inline<F: FnMut(&[usize])>(p: &mut [usize], k: usize, f: &mut F) {
    if k == p.len() {
        f(p);
        return;
    }
    for i in k..p.len() {
        p.swap(k, i);
        permute_inline(p, k + 1, f);
        p.swap(k, i);
    }
}

fn track_heap(prev: &[Branch], next: &mut [Branch]) {
    let n = prev.len();
    let overlap: Vec<Vec<f64>> = prev
        .iter()
        .map(|p| {
            next.iter()
                .map(|q| {
                    p.y.iter()
                        .zip(q.y.iter())
                        .map(|(a, b)| a * b)
                        .sum::<f64>()
                        .abs()
                })
                .collect()
        })
        .collect();
    let mut perm: Vec<usize> = (0..n).collect();
    let mut best = perm.clone();
    let mut best_score = f64::NEG_INFINITY;
    permute(&mut perm, 0, &mut |p| {
        let score: f64 = (0..n).map(|i| overlap[i][p[i]]).sum();
        if score > best_score + 1e-12 {
            best_score = score;
            best.copy_from_slice(p);
        }
    });
    for (i, &j) in best.iter().enumerate() {
        next[j].index = prev[i].index;
    }
}

fn permute(p: &mut Vec<usize>, k: usize, f: &mut dyn FnMut(&[usize])) {
    if k == p.len() {
        f(p);
        return;
    }
    for i in k..p.len() {
        p.swap(k, i);
        permute(p, k + 1, f);
        p.swap(k, i);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::packing_file;
    use std::path::Path;

    fn running_bond() -> crate::Interpreted {
        let text = include_str!("../../packings/toml/running-bond.toml");
        packing_file::from_str(text, Path::new("running-bond.toml")).unwrap()
    }

    #[test]
    fn directions_in_degrees_and_radians_give_the_same_point() {
        let p = running_bond();
        let d = Dispersion::new(&p, &p.default_params(), &Material::PAPER).unwrap();
        let a = d.solve(Model::Isc, Direction::degrees(30.0), 20.0).unwrap();
        let b = d
            .solve(Model::Isc, Direction::radians(30f64.to_radians()), 20.0)
            .unwrap();
        assert_eq!(a, b);
        assert_eq!(a.theta, 30f64.to_radians());
        let w: Vec<f64> = a.branches.iter().map(|b| b.omega2).collect();
        let mut w2 = d
            .omega2(Model::Isc, Direction::degrees(30.0), 20.0)
            .unwrap();
        w2.sort_by(f64::total_cmp);
        let mut w = w;
        w.sort_by(f64::total_cmp);
        assert_eq!(w, w2);
    }

    #[test]
    fn a_parallel_sweep_is_the_sequential_one() {
        let n = PARALLEL_SWEEP + 7;
        let edge = std::f64::consts::PI / 0.03;
        let xis: Vec<f64> = (0..n).map(|i| i as f64 * 1.2 * edge / n as f64).collect();
        sweep_is_solve_by_solve(Direction::degrees(30.0), &xis);
        // The first error in order, as sequentially.
        let mut bad = xis.clone();
        bad[PARALLEL_SWEEP / 2] = f64::NAN;
        bad[PARALLEL_SWEEP - 3] = f64::INFINITY;
        let p = running_bond();
        let d = Dispersion::new(&p, &p.default_params(), &Material::PAPER).unwrap();
        let e = d
            .sweep(Model::Isc, Direction::degrees(30.0), &bad)
            .unwrap_err();
        assert!(
            matches!(e, DispersionError::NotFinite { xi, .. } if xi.is_nan()),
            "{e}"
        );
    }

    /// A sweep (four points at a time, their eigen-solves in lanes) equals solving its points one
    /// by one and tracking them, on rays where the cubic answers (0.6 rad, 30°), where a DOF
    /// decouples (0°, 90°: Jacobi) and through ξ = 0 (long waves); 303 points leave three alone;
    /// and the first error is that of the first bad point within a four (the first one, and one
    /// near the end).
    #[test]
    fn a_sweep_in_lanes_is_the_points_solved_one_by_one() {
        let edge = std::f64::consts::PI / 0.03;
        let xis: Vec<f64> = (0..=302).map(|i| i as f64 * 1.3 * edge / 302.0).collect();
        for dir in [
            Direction::radians(0.6),
            Direction::degrees(30.0),
            Direction::X,
            Direction::degrees(90.0),
        ] {
            sweep_is_solve_by_solve(dir, &xis);
        }
        let p = running_bond();
        let d = Dispersion::new(&p, &p.default_params(), &Material::PAPER).unwrap();
        let mut bad = xis.clone();
        bad[6] = f64::NAN;
        bad[5] = f64::INFINITY;
        let e = d
            .sweep(Model::Isc, Direction::radians(0.6), &bad)
            .unwrap_err();
        assert!(
            matches!(e, DispersionError::NotFinite { xi, .. } if xi == f64::INFINITY),
            "{e}"
        );
        let mut bad = xis.clone();
        bad[299] = f64::NAN;
        bad[298] = -f64::INFINITY;
        let e = d
            .sweep(Model::Isc, Direction::radians(0.6), &bad)
            .unwrap_err();
        assert!(
            matches!(e, DispersionError::NotFinite { xi, .. } if xi == -f64::INFINITY),
            "{e}"
        );
    }

    #[test]
    fn sweep_into_is_sweep_whatever_the_buffer_held() {
        let p = running_bond();
        let d = Dispersion::new(&p, &p.default_params(), &Material::PAPER).unwrap();
        let dir = Direction::radians(0.6);
        let xis: Vec<f64> = (0..=40).map(|i| i as f64 * 2.5).collect();
        let want = d.sweep(Model::Isc, dir, &xis).unwrap();
        // A buffer from a longer sweep along another ray, then from a shorter one.
        let mut out = d.sweep(Model::Isc, Direction::X, &[1.0; 57]).unwrap();
        d.sweep_into(Model::Isc, dir, &xis, &mut out).unwrap();
        assert_eq!(out, want);
        out.truncate(5);
        d.sweep_into(Model::Isc, dir, &xis, &mut out).unwrap();
        assert_eq!(out, want);
        let mut bad = xis.clone();
        bad[9] = f64::NAN;
        assert!(d.sweep_into(Model::Isc, dir, &bad, &mut out).is_err());
        assert!(out.is_empty());
    }

    /// `sweep` against the sequential loop: solve, track against the previous point, sort.
    fn sweep_is_solve_by_solve(dir: Direction, xis: &[f64]) {
        let p = running_bond();
        let d = Dispersion::new(&p, &p.default_params(), &Material::PAPER).unwrap();
        let got = d.sweep(Model::Isc, dir, xis).unwrap();
        let mut want: Vec<Point> = Vec::new();
        for &xi in xis {
            let mut p = d.solve(Model::Isc, dir, xi).unwrap();
            match want.last() {
                None => p
                    .branches
                    .iter_mut()
                    .enumerate()
                    .for_each(|(i, b)| b.index = i),
                Some(prev) => track(&prev.branches, &mut p.branches),
            }
            p.branches.sort_by_key(|b| b.index);
            want.push(p);
        }
        assert_eq!(got, want, "{dir:?}");
    }

    #[test]
    fn omega2_checks_finiteness_as_solve_does() {
        let p = running_bond();
        let d = Dispersion::new(&p, &p.default_params(), &Material::PAPER).unwrap();
        for (theta, xi) in [(0.0, f64::NAN), (0.0, f64::INFINITY), (f64::NAN, 1.0)] {
            let dir = Direction::radians(theta);
            let e = d.omega2(Model::Isc, dir, xi).unwrap_err();
            assert!(matches!(e, DispersionError::NotFinite { .. }), "{e}");
            let s = d.solve(Model::Isc, dir, xi).unwrap_err();
            assert_eq!(e.to_string(), s.to_string());
        }
    }

    #[test]
    fn the_fallback_is_taken_at_zero_and_at_a_crossing() {
        let p = running_bond();
        let params = p.default_params();
        let s = Dispersion::new(&p, &params, &Material::PAPER).unwrap();
        // ξ = 0: the translations are exactly decoupled (and the acoustic ω² a double zero).
        let path = s
            .eigen_path(Model::Isc, Direction::radians(0.4), 0.0)
            .unwrap();
        assert_eq!(path, EigenPath::Decoupled);
        // Along x the p motion decouples exactly: Jacobi answers with one rotation.
        let path = s.eigen_path(Model::Isc, Direction::X, 10.0).unwrap();
        assert_eq!(path, EigenPath::Decoupled);
        // Along y it decouples to rounding (cos 90° = 6e-17): below Jacobi's tolerance, so
        // Jacobi answers there too, with one rotation.
        let path = s
            .eigen_path(Model::Isc, Direction::degrees(90.0), 10.0)
            .unwrap();
        assert_eq!(path, EigenPath::Decoupled);
        // 1e-7 rad off the axis, beyond the zone edge (ξa₁ ≈ 2.4), the p branch meets the s
        // branch with a tiny gap: find it on a grid, then by ternary search.
        let jacobi = Dispersion::new(&p, &params, &Material::PAPER)
            .unwrap()
            .with_solver(EigenSolver::Jacobi);
        let dir = Direction::radians(1e-7);
        let gap = |xi: f64| {
            let w = jacobi.omega2(Model::Isc, dir, xi).unwrap();
            ((w[1] - w[0]) / w[1]).min((w[2] - w[1]) / w[2])
        };
        let edge = 4.0 / s.discrete().max_r();
        let n = 400;
        let grid: Vec<f64> = (1..=n).map(|i| edge * i as f64 / n as f64).collect();
        let k = (0..n)
            .min_by(|&i, &j| gap(grid[i]).total_cmp(&gap(grid[j])))
            .unwrap();
        let (mut lo, mut hi) = (grid[k - 1], grid[k + 1]);
        for _ in 0..200 {
            let (x1, x2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
            if gap(x1) < gap(x2) {
                hi = x2;
            } else {
                lo = x1;
            }
        }
        let crossing = 0.5 * (lo + hi);
        let g = gap(crossing);
        assert!(g < 1e-6, "gap {g:e} at {crossing}");
        let path = s.eigen_path(Model::Isc, dir, crossing).unwrap();
        assert_eq!(path, EigenPath::Jacobi, "crossing at ξ = {crossing}");
        // Away from it the fast path answers again.
        for f in [0.95, 1.05] {
            let path = s.eigen_path(Model::Isc, dir, f * crossing).unwrap();
            assert_eq!(path, EigenPath::Fast, "at {f} × the crossing");
        }
    }

    #[test]
    fn tracking_three_branches_is_the_permutation_search() {
        let mut rng = fastrand::Rng::with_seed(0x7EAC);
        let branch = |y: [f64; 3], index: usize| Branch {
            index,
            omega2: 1.0,
            label: Label::P,
            shares: [0.0; 5],
            mode: DofVec::from_fn(3, |_| (0.0, 0.0)),
            group_velocity: None,
            status: Status::Stable,
            y: DofVec::from_fn(3, |i| y[i]),
        };
        for trial in 0..2000 {
            let mut v = || -> [f64; 3] {
                // Some exact ties: repeated and axis vectors.
                match rng.usize(0..4) {
                    0 => [1.0, 0.0, 0.0],
                    1 => [0.0, 1.0, 0.0],
                    _ => std::array::from_fn(|_| rng.f64() - 0.5),
                }
            };
            let prev: Vec<Branch> = (0..3).map(|i| branch(v(), 10 + i)).collect();
            let next: Vec<Branch> = (0..3).map(|_| branch(v(), 0)).collect();
            let (mut fast, mut heap) = (next.clone(), next);
            track(&prev, &mut fast);
            track_heap(&prev, &mut heap);
            let idx = |b: &[Branch]| b.iter().map(|b| b.index).collect::<Vec<_>>();
            assert_eq!(idx(&fast), idx(&heap), "trial {trial}");
        }
    }

    #[test]
    fn solve_into_is_solve() {
        let p = running_bond();
        let d = Dispersion::new(&p, &p.default_params(), &Material::PAPER).unwrap();
        let mut out = Point {
            xi: 0.0,
            theta: 0.0,
            branches: Vec::new(),
        };
        for (theta, xi) in [(0.6, 25.0), (0.0, 0.0), (1.2, 1e-6), (0.3, 80.0)] {
            let dir = Direction::radians(theta);
            d.solve_into(Model::Isc, dir, xi, &mut out).unwrap();
            assert_eq!(out, d.solve(Model::Isc, dir, xi).unwrap());
        }
        let e = d
            .solve_into(Model::Isc, Direction::X, f64::NAN, &mut out)
            .unwrap_err();
        assert!(matches!(e, DispersionError::NotFinite { .. }), "{e}");
        assert!(out.branches.is_empty());
    }
}
