//! Dispersion of a cell of several blocks: every branch with ω², mode, kinetic-energy shares,
//! label, group velocity and stability, and branch tracking along a ray.

use super::BondError;
use super::bloch::{Bloch, Graded};
use super::cell::Cell;
use super::hermitian::{C64, HermitianEigen, hermitian_eigen, hermitian_forms};
use super::long_wave::long_waves_with_slopes;
use super::plate;
use crate::characteristic::Model;
use crate::direction::Direction;
use crate::dispersion::Status;
use crate::label::{Label, dominant};
use nalgebra::{DMatrix, Vector3};

/// One branch at one wave vector.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BondBranch {
    /// Tracked branch index (ascending ω² at the first point of a sweep).
    pub index: usize,
    /// ω², rad²/s²; negative = unstable.
    pub omega2: f64,
    /// The label of the largest share.
    pub label: Label,
    /// Kinetic-energy shares p, s, f, r, t, o (summing to one).
    pub shares: [f64; 6],
    /// Mode (re, im) per DOF, block after block, mass-normalised XᴴMX = 1, kg^-1/2 (the
    /// largest mass-weighted component real and positive).
    pub mode: Vec<(f64, f64)>,
    /// Group velocity ∇_ξ ω, m/s; `None` when ω² ≤ 0 away from ξ = 0, or when ω² is zero to
    /// rounding there (a branch through ω² = 0 with a slope, whose group velocity is infinite).
    pub group_velocity: Option<[f64; 3]>,
    /// Stable or unstable.
    pub status: Status,
}

impl BondPoint {
    /// The point in the one-block form that tables, figures and validity ranges read (index,
    /// ω², label, the shares p…t, group velocity, status); the modes and the o share stay here.
    pub fn to_point(&self) -> crate::dispersion::Point {
        use crate::dispersion::{Branch, DofVec};
        crate::dispersion::Point {
            xi: self.xi,
            theta: self.theta,
            branches: self
                .branches
                .iter()
                .map(|b| Branch {
                    index: b.index,
                    omega2: b.omega2,
                    label: b.label,
                    shares: std::array::from_fn(|i| b.shares[i]),
                    mode: DofVec::from_fn(0, |_| (0.0, 0.0)),
                    group_velocity: b.group_velocity,
                    status: b.status,
                    y: DofVec::from_fn(0, |_| 0.0),
                })
                .collect(),
        }
    }
}

impl BondBranch {
    /// ω, rad/s, if stable.
    pub fn omega(&self) -> Option<f64> {
        (self.status == Status::Stable).then(|| self.omega2.max(0.0).sqrt())
    }
}

/// All branches at one wave vector ξ (cos θ, sin θ).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BondPoint {
    /// Wave number ξ, rad/m.
    pub xi: f64,
    /// Direction θ, radians from x.
    pub theta: f64,
    /// Branches, ascending ω² (by tracked index after a sweep).
    pub branches: Vec<BondBranch>,
}

/// ω² and in-plane group speed of every branch at one wave vector: what a search for the
/// fastest wave needs of [`BondDispersion::solve_at`], without modes, shares or labels.
#[derive(Clone, Debug, PartialEq)]
pub struct BranchSpeeds {
    /// ω² of every branch, ascending, rad²/s² (as [`BondBranch::omega2`]).
    pub omega2: Vec<f64>,
    /// |(∂ω/∂ξ_x, ∂ω/∂ξ_y)| of every branch in the order of `omega2`, m/s; `None` where
    /// [`BondBranch::group_velocity`] is.
    pub in_plane: Vec<Option<f64>>,
}

/// A dispersion solver for one cell.
///
/// # Accuracy
/// Every ω² to high relative accuracy, including the acoustic ones at ξa = 1e-8 (see
/// [`super::bloch`]); the flexural branch (ω² ∝ ξ⁴) of a wall open in z too, under every
/// model, its bending column condensed (`plate`).
///
/// # Performance
/// Dense, allocating, O(n_dof³) per point. Measured (`cargo bench --bench dispersion --
/// cell_point`, ISC, 2-core VM, 2026-12-25 07:34, the fastest of six medians):
/// [`BondDispersion::solve`] 7.95 µs on the Flemish bond (n_dof 6, compiled) and 112.5 µs on
/// the Flemish wall (n_dof 18, its flexural column condensed); the specialised one-block engine
/// is far faster for one block.
#[derive(Clone, Debug, PartialEq)]
pub struct BondDispersion {
    cell: Cell,
    bloch: Bloch,
}

impl BondDispersion {
    /// Checks the cell and precomputes its Bloch operator.
    pub fn new(cell: Cell) -> Result<Self, BondError> {
        let bloch = Bloch::new(&cell)?;
        Ok(BondDispersion { cell, bloch })
    }

    /// The cell.
    pub fn cell(&self) -> &Cell {
        &self.cell
    }

    /// The Bloch operator.
    pub fn bloch(&self) -> &Bloch {
        &self.bloch
    }

    /// Every branch at ξ (rad/m) in direction θ, ascending ω².
    pub fn solve(
        &self,
        model: Model,
        direction: Direction,
        xi: f64,
    ) -> Result<BondPoint, BondError> {
        let theta = direction.as_radians();
        check_wave(xi, theta)?;
        self.point(model, direction.unit(), theta, xi)
    }

    /// Every branch at the wave vector ξ (rad/m, any direction; shares are taken along
    /// ξ/|ξ|, along x at ξ = 0), ascending ω²; `xi` and `theta` of the point are |ξ| and the
    /// in-plane angle of ξ.
    pub fn solve_at(&self, model: Model, xi_vec: Vector3<f64>) -> Result<BondPoint, BondError> {
        let (xi, e) = wave_vector(xi_vec)?;
        self.point(model, e, xi_vec.y.atan2(xi_vec.x), xi)
    }

    /// ω² and the in-plane group speed of every branch at the wave vector ξ (rad/m): the
    /// branches of [`Self::solve_at`] reduced to `omega2` and |(g_x, g_y)| of their group
    /// velocity g, from the same eigen-solve and the same Hellmann–Feynman gradient
    /// ∂ω/∂ξ_k = yᴴ (∂A/∂ξ_k) y / 2ω (the condensed bending column's own where it applies;
    /// at ξ = 0 the same long-wave velocities), equal to them to rounding (the modes' phase is
    /// not fixed here).
    ///
    /// # Performance
    /// One graded matrix with its gradient and one eigen-solve with vectors, as `solve_at`,
    /// without the per-branch modes, shares and labels.
    pub fn speeds_at(&self, model: Model, xi_vec: Vector3<f64>) -> Result<BranchSpeeds, BondError> {
        // The wave vector exactly as `solve_at` forms it, so that both solve the same matrix.
        let (xi, e) = wave_vector(xi_vec)?;
        // Only the in-plane gradients, unless the ray leaves the plane (a degenerate
        // eigenvalue's basis is chosen by ∂A/∂ξ along the ray, as in `solve_at`).
        let axes = if e.z == 0.0 { 2 } else { 3 };
        let g = self.bloch.graded_axes(model, &(e * xi), axes)?;
        let (eig, d_lambda, condensed) = self.decompose(model, &(e * xi), &g, &e)?;
        let largest = eig.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let n = eig.values.len();
        let mut omega2 = Vec::with_capacity(n);
        let mut in_plane = Vec::with_capacity(n);
        let mut acoustic_at_zero = Vec::new();
        for (col, &value) in eig.values.iter().enumerate() {
            let lambda = clamped(model, value, largest);
            if xi == 0.0 && lambda == 0.0 {
                acoustic_at_zero.push(col);
            }
            omega2.push(lambda);
            let y = &eig.vectors.as_slice()[col * n..(col + 1) * n];
            let v = velocity(condensed, lambda, xi, largest, &g.a, y, &d_lambda[col]);
            in_plane.push(v.map(|v| v[0].hypot(v[1])));
        }
        if !acoustic_at_zero.is_empty() {
            let (_, velocities) = self.long_wave_velocities(xi_vec.y.atan2(xi_vec.x))?;
            for (slot, v) in acoustic_at_zero.iter().zip(&velocities) {
                in_plane[*slot] = Some(v.x.hypot(v.y));
            }
        }
        Ok(BranchSpeeds { omega2, in_plane })
    }

    /// ω² only, ascending (no modes, labels or group velocities).
    pub fn omega2(
        &self,
        model: Model,
        direction: Direction,
        xi: f64,
    ) -> Result<Vec<f64>, BondError> {
        check_wave(xi, direction.as_radians())?;
        let k = direction.unit() * xi;
        let g = self.bloch.graded(model, &k, false)?;
        if plate::applies(&self.cell, &k)
            && let Some(p) = plate::solve(&self.cell, &self.bloch, model, &k, &g)?
        {
            return Ok(p.eig.values);
        }
        Ok(hermitian_eigen(&g.a, false)?.values)
    }

    /// Tracked dispersion along a ray over the wave numbers `xis` (rad/m): indices follow the
    /// mode by continuity (greedy assignment on the overlap |x_aᴴ M x_b|).
    pub fn sweep(
        &self,
        model: Model,
        direction: Direction,
        xis: &[f64],
    ) -> Result<Vec<BondPoint>, BondError> {
        let mut out: Vec<BondPoint> = Vec::with_capacity(xis.len());
        for &xi in xis {
            let mut p = self.solve(model, direction, xi)?;
            if let Some(prev) = out.last() {
                track(&prev.branches, &mut p.branches, &self.bloch.masses);
                p.branches.sort_by_key(|b| b.index);
            }
            out.push(p);
        }
        Ok(out)
    }

    /// The eigen-decomposition of the point's graded matrix `g` at ξ = `k` (vectors in the
    /// coordinates of W, a degenerate eigenvalue's basis chosen along the ray `e`), every
    /// branch's dλ/dξ_k (rad²/s² per rad/m: Hellmann–Feynman on the plain matrix, zero beyond
    /// `g`'s gradients) and whether the flexural column was condensed ([`plate`]).
    fn decompose(
        &self,
        model: Model,
        k: &Vector3<f64>,
        g: &Graded,
        e: &Vector3<f64>,
    ) -> Result<(HermitianEigen, DLambda, bool), BondError> {
        if plate::applies(&self.cell, k)
            && let Some(p) = plate::solve(&self.cell, &self.bloch, model, k, g)?
        {
            return Ok((p.eig, p.d_lambda, true));
        }
        let mut eig = hermitian_eigen(&g.a, true)?;
        let largest = eig.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        along_the_ray(&mut eig, g, e, largest)?;
        // Hellmann–Feynman yᴴ ∂A y of every branch, one axis at a time over all columns.
        let forms: Vec<Vec<f64>> = g
            .grad
            .iter()
            .map(|a| hermitian_forms(a, &eig.vectors))
            .collect();
        let d_lambda = (0..eig.values.len())
            .map(|col| std::array::from_fn(|k| forms.get(k).map_or(0.0, |f| f[col])))
            .collect();
        Ok((eig, d_lambda, false))
    }

    fn point(
        &self,
        model: Model,
        e: Vector3<f64>,
        theta: f64,
        xi: f64,
    ) -> Result<BondPoint, BondError> {
        let g = self.bloch.graded(model, &(e * xi), true)?;
        let (eig, d_lambda, condensed) = self.decompose(model, &(e * xi), &g, &e)?;
        let largest = eig.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut branches = Vec::with_capacity(eig.values.len());
        let mut acoustic_at_zero = Vec::new();
        for (col, &value) in eig.values.iter().enumerate() {
            let lambda = clamped(model, value, largest);
            if xi == 0.0 && lambda == 0.0 {
                acoustic_at_zero.push(col);
            }
            let y: Vec<C64> = eig.vectors.column(col).iter().copied().collect();
            let v = velocity(condensed, lambda, xi, largest, &g.a, &y, &d_lambda[col]);
            branches.push(self.branch(col, lambda, y, v, &e));
        }
        if !acoustic_at_zero.is_empty() {
            self.long_wave_slots(&mut branches, &acoustic_at_zero, theta)?;
        }
        Ok(BondPoint {
            xi,
            theta,
            branches,
        })
    }

    fn branch(
        &self,
        index: usize,
        lambda: f64,
        y: Vec<C64>,
        group_velocity: Option<[f64; 3]>,
        e: &Vector3<f64>,
    ) -> BondBranch {
        let m = &self.bloch.masses;
        let w = &self.bloch.w;
        let mut x: Vec<C64> = (0..w.nrows())
            .map(|i| (0..w.ncols()).map(|j| y[j] * w[(i, j)]).sum())
            .collect();
        // Phase: the largest mass-weighted component real and positive.
        let big = (0..x.len())
            .max_by(|&a, &b| (x[a].norm_sqr() * m[a]).total_cmp(&(x[b].norm_sqr() * m[b])))
            .map_or(C64::new(1.0, 0.0), |i| x[i]);
        if big.norm() > 0.0 {
            let ph = big.conj() / big.norm();
            x.iter_mut().for_each(|v| *v *= ph);
        }
        let shares = shares(&self.cell, &x, e);
        let status = if lambda < 0.0 {
            Status::Unstable
        } else {
            Status::Stable
        };
        BondBranch {
            index,
            omega2: lambda,
            label: dominant(&shares),
            shares,
            mode: x.iter().map(|z| (z.re + 0.0, z.im + 0.0)).collect(),
            group_velocity,
            status,
        }
    }

    /// At ξ = 0 the acoustic modes are any basis of the translations: use the long-wave modes
    /// of the direction, with group velocity c ê + (dc/dθ) ê⊥.
    fn long_wave_slots(
        &self,
        out: &mut [BondBranch],
        slots: &[usize],
        theta: f64,
    ) -> Result<(), BondError> {
        let (waves, velocities) = self.long_wave_velocities(theta)?;
        let e = Direction::radians(theta).unit();
        let nt = self.bloch.nt;
        let dofs = self.bloch.dofs;
        let scale = 1.0 / self.bloch.total_mass.sqrt();
        for (slot, (w, v)) in slots.iter().zip(waves.iter().zip(&velocities)) {
            let b = &mut out[*slot];
            let x: Vec<C64> = (0..self.bloch.masses.len())
                .map(|i| {
                    let l = i % dofs;
                    C64::new(if l < nt { w.mode[l] * scale } else { 0.0 }, 0.0)
                })
                .collect();
            b.shares = shares(&self.cell, &x, &e);
            b.label = w.label;
            b.mode = x.iter().map(|z| (z.re, z.im)).collect();
            b.group_velocity = Some([v.x, v.y, v.z]);
        }
        Ok(())
    }

    /// The long waves in direction θ (radians from x) and their group velocities
    /// c ê + (dc/dθ) ê⊥, m/s, dc/dθ exact (from d(Γ/ξ²)/dθ on the solver's own Bloch).
    fn long_wave_velocities(
        &self,
        theta: f64,
    ) -> Result<(Vec<crate::velocities::Wave>, Vec<Vector3<f64>>), BondError> {
        let waves = long_waves_with_slopes(&self.bloch, self.cell.dim, Direction::radians(theta))?;
        let e = Direction::radians(theta).unit();
        let across = Vector3::new(-e.y, e.x, 0.0);
        Ok(waves
            .into_iter()
            .map(|(w, dc)| {
                let v = w.velocity * e + dc * across;
                (w, v)
            })
            .unzip())
    }
}

/// |ξ| (rad/m) and the unit vector of a finite wave vector ξ (along x at ξ = 0).
fn wave_vector(xi_vec: Vector3<f64>) -> Result<(f64, Vector3<f64>), BondError> {
    if !xi_vec.iter().all(|v| v.is_finite()) {
        return Err(BondError::NotFiniteWave {
            xi: xi_vec.norm(),
            theta: f64::NAN,
        });
    }
    let xi = xi_vec.norm();
    Ok((xi, if xi > 0.0 { xi_vec / xi } else { Vector3::x() }))
}

fn check_wave(xi: f64, theta: f64) -> Result<(), BondError> {
    if xi.is_finite() && theta.is_finite() {
        Ok(())
    } else {
        Err(BondError::NotFiniteWave { xi, theta })
    }
}

/// An eigenvalue λ of `model`'s graded matrix (rad²/s²) with a PSD model's rounding of an exact
/// zero (negative by at most 64 ε of the `largest` |λ|) set to zero.
fn clamped(model: Model, lambda: f64, largest: f64) -> f64 {
    if model.is_psd() && lambda < 0.0 && -lambda <= 64.0 * f64::EPSILON * largest {
        0.0
    } else {
        lambda
    }
}

/// Relative width (of the largest |eigenvalue|) within which eigenvalues count as one degenerate
/// eigenvalue: a symmetry's exact degeneracy computes to a few ε apart.
const DEGENERATE: f64 = 1e-12;

/// Within each degenerate eigenvalue, the basis that diagonalises ∂A/∂ξ along the ray `e`:
/// the solver's basis of the eigenspace is arbitrary, and the group velocities of
/// Hellmann–Feynman (`yᴴ ∂A y / 2ω`) are those of the branches only in this one (first-order
/// degenerate perturbation theory: the branches leaving the point along the ray). Outside a
/// degeneracy nothing changes.
fn along_the_ray(
    eig: &mut HermitianEigen,
    g: &Graded,
    e: &Vector3<f64>,
    largest: f64,
) -> Result<(), BondError> {
    let n = eig.values.len();
    // ∂A/∂ξ along the ray over the axes given (the ray's other components are zero), built
    // at the first degeneracy only.
    let mut along: Option<DMatrix<C64>> = None;
    let mut start = 0;
    while start < n {
        let mut end = start + 1;
        while end < n && eig.values[end] - eig.values[start] <= DEGENERATE * largest {
            end += 1;
        }
        if end - start > 1 && !g.grad.is_empty() {
            let y = eig.vectors.columns(start, end - start).into_owned();
            let d = along.get_or_insert_with(|| {
                (0..g.grad.len().min(3)).fold(DMatrix::<C64>::zeros(n, n), |d, k| {
                    d + &g.grad[k] * C64::new(e[k], 0.0)
                })
            });
            let mut proj = y.adjoint() * &*d * &y;
            // Hermitian to the last bit (the solver reads one triangle).
            proj = (&proj + proj.adjoint()) * C64::new(0.5, 0.0);
            let rot = hermitian_eigen(&proj, true)?;
            let rotated = y * rot.vectors;
            eig.vectors
                .columns_mut(start, end - start)
                .copy_from(&rotated);
        }
        start = end;
    }
    Ok(())
}

/// The group velocity ∂ω/∂ξ_k = (dλ/dξ_k)/2ω (m/s) of the branch with eigenvalue λ (rad²/s²)
/// and Hellmann–Feynman slopes `d` = yᴴ ∂A/∂ξ_k y of the graded matrix (zero beyond its
/// gradients) at |ξ| = `xi` (rad/m): `None` when λ ≤ 0 away from ξ = 0; zero for λ = 0 at
/// ξ = 0, where the caller puts the long-wave velocity.
fn group_velocity(lambda: f64, xi: f64, d: &[f64; 3]) -> Option<[f64; 3]> {
    (lambda > 0.0 || (xi == 0.0 && lambda == 0.0)).then(|| {
        let omega = lambda.sqrt();
        d.map(|d| if omega > 0.0 { d / (2.0 * omega) } else { 0.0 })
    })
}

/// A branch's group velocity (m/s) from its slopes `d` (rad²/s² per rad/m). Where the
/// flexural column was `condensed`, [`from_d_lambda`] (the plain form cancels there, and that
/// branch's λ ∝ ξ⁴ lies below the plain matrix's rounding by design). Else [`group_velocity`],
/// or `None` where λ is zero to rounding away from ξ = 0 ([`zero_to_rounding`]; only a λ below
/// 1e-6 of the point's `largest` |λ| can be): there ω is noise, and a slope over 2ω is noise
/// over noise (a branch through ω² = 0 with a slope, as a mechanism of a model that turns
/// unstable beside it, has an infinite one).
fn velocity(
    condensed: bool,
    lambda: f64,
    xi: f64,
    largest: f64,
    a: &DMatrix<C64>,
    y: &[C64],
    d: &[f64; 3],
) -> Option<[f64; 3]> {
    if condensed {
        return from_d_lambda(lambda, d);
    }
    if xi != 0.0 && lambda > 0.0 && lambda <= 1e-6 * largest && zero_to_rounding(lambda, a, y) {
        return None;
    }
    group_velocity(lambda, xi, d)
}

/// Whether λ (rad²/s²), with unit eigenvector `y` of the Hermitian `a`, lies below
/// 16 n ε |y|ᵀ|a||y|: the first-order change of λ when every entry of `a` moves by ε of itself,
/// the size of the solver's own error. A graded acoustic λ at tiny ξ lies far above it (its
/// eigenvector lives where the entries are as small as λ); a λ that is zero up to the
/// cancellation of O(‖a‖) entries does not.
fn zero_to_rounding(lambda: f64, a: &DMatrix<C64>, y: &[C64]) -> bool {
    let n = y.len();
    let mut bound = 0.0;
    for i in 0..n {
        for j in 0..n {
            bound += y[i].norm() * a[(i, j)].norm() * y[j].norm();
        }
    }
    lambda <= 16.0 * n as f64 * f64::EPSILON * bound
}

/// dλ/dξ_k (k = x, y, z) of every branch of a point, rad²/s² per rad/m.
type DLambda = Vec<[f64; 3]>;

/// The group velocity dλ/dξ_k / 2ω (m/s) of a branch with eigenvalue λ > 0 (rad²/s²) away from
/// ξ = 0; `None` for λ ≤ 0.
fn from_d_lambda(lambda: f64, d: &[f64; 3]) -> Option<[f64; 3]> {
    (lambda > 0.0).then(|| {
        let two_omega = 2.0 * lambda.sqrt();
        d.map(|v| v / two_omega)
    })
}

/// Kinetic-energy shares (p, s, f, r, t, o) of a mode x (original DOFs): the common
/// (mass-weighted mean) translation Ū gives p (along ê), s (across ê in the plane), f (z); the
/// remainder Σ m_b |u_b − Ū|² gives o; rotations about z give r, about x and y give t.
pub fn shares(cell: &Cell, x: &[C64], e: &Vector3<f64>) -> [f64; 6] {
    let map = crate::discrete::dof_map(cell.dim);
    let dofs = map.len();
    let across = Vector3::new(-e.y, e.x, 0.0);
    let total_mass = cell.total_mass();
    let mut mean = [C64::new(0.0, 0.0); 3];
    let trans = |b: usize| -> [C64; 3] {
        let mut u = [C64::new(0.0, 0.0); 3];
        for (l, &g) in map.iter().enumerate() {
            if g < 3 {
                u[g] = x[b * dofs + l];
            }
        }
        u
    };
    for (b, block) in cell.blocks.iter().enumerate() {
        let u = trans(b);
        (0..3).for_each(|a| mean[a] += u[a] * (block.mass / total_mass));
    }
    let proj = |v: &Vector3<f64>| mean[0] * v.x + mean[1] * v.y + mean[2] * v.z;
    let p = total_mass * proj(e).norm_sqr();
    let s = total_mass * proj(&across).norm_sqr();
    let f = total_mass * mean[2].norm_sqr();
    let (mut r, mut t, mut o) = (0.0, 0.0, 0.0);
    for (b, block) in cell.blocks.iter().enumerate() {
        let u = trans(b);
        o += block.mass * (0..3).map(|a| (u[a] - mean[a]).norm_sqr()).sum::<f64>();
        for (l, &g) in map.iter().enumerate() {
            if g >= 3 {
                let en = block.inertia[g - 3] * x[b * dofs + l].norm_sqr();
                if g == 5 { r += en } else { t += en }
            }
        }
    }
    let total = p + s + f + r + t + o;
    if total == 0.0 {
        return [0.0; 6];
    }
    [p, s, f, r, t, o].map(|v| v / total)
}

/// Assigns to `next` the indices of `prev` by greedy maximal overlap |x_aᴴ M x_b| (pairs
/// taken in descending overlap, each branch once).
pub fn track(prev: &[BondBranch], next: &mut [BondBranch], masses: &[f64]) {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::with_capacity(prev.len() * next.len());
    for (i, p) in prev.iter().enumerate() {
        for (j, q) in next.iter().enumerate() {
            let mut o = C64::new(0.0, 0.0);
            for ((a, b), m) in p.mode.iter().zip(&q.mode).zip(masses) {
                o += C64::new(a.0, -a.1) * C64::new(b.0, b.1) * *m;
            }
            pairs.push((o.norm(), i, j));
        }
    }
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut used_prev = vec![false; prev.len()];
    let mut used_next = vec![false; next.len()];
    for (_, i, j) in pairs {
        if !used_prev[i] && !used_next[j] {
            used_prev[i] = true;
            used_next[j] = true;
            next[j].index = prev[i].index;
        }
    }
}
