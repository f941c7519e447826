//! Velocity Verlet over a 3D lattice: the state, the prescribed sources on any of the six DOFs,
//! and the energy bookkeeping, as the 2D [`crate::integrator`] does it.
//!
//! Leapfrog conserves exactly the modified energy Ẽ_n = ½ v^{n+½}·M v^{n−½} + U(u^n) of a
//! linear lattice; with prescribed DOFs, Ẽ_n − Ẽ_0 equals the trapezoidal work
//! Σ_k ½ (F_s^k + F_s^{k+1})(u^{k+1} − u^k) of their constraint forces
//! F_s = m (v^{n+½} − v^{n−½})/Δt − F(u^n) + C̄ (v^{n−½} + v^{n+½})/2, which is accumulated
//! here; with rotational dampers, Ẽ_n + dissipated − work is the constant, as in 2D.

use super::active::ActiveRegion3;
use super::fields::{DOFS, Dofs6};
use super::kernel::{StepCoef3, StepIn3, Sums3, block_force, forces, step};
use super::lattice::Lattice3;
use crate::source::Prescribed;

/// One row of the energy record of a 3D run.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct EnergyRow3 {
    /// Time, s.
    pub t: f64,
    /// T(v^n), J, with v^n the mean of the half-step velocities.
    pub kinetic: f64,
    /// U(u^n), J.
    pub potential: f64,
    /// T + U, J.
    pub total: f64,
    /// Work done by the sources up to t, J (trapezoidal, as the integrator).
    pub work: f64,
    /// ½ v^{n+½}·M v^{n−½} + U(u^n), J: conserved exactly by velocity Verlet without forcing.
    pub modified_total: f64,
    /// Energy removed by the rotational dampers up to t, J.
    pub dissipated: f64,
    /// Linear momentum Σ m v1, N·s.
    pub px: f64,
    /// Linear momentum Σ m v2, N·s.
    pub py: f64,
    /// Linear momentum Σ m v3, N·s.
    pub pz: f64,
    /// Angular momentum about the origin, x component (Σ m x × v + J ω), kg·m²/s.
    pub lx: f64,
    /// Angular momentum about the origin, y component, kg·m²/s.
    pub ly: f64,
    /// Angular momentum about the origin, z component, kg·m²/s.
    pub lz: f64,
}

/// Bookkeeping of one prescribed DOF.
#[derive(Clone, Copy, Debug)]
struct SourceDof {
    block: usize,
    comp: usize,
    source: usize,
    /// Constraint force of the previous kick, N or N·m.
    f_prev: f64,
    /// The DOF's value at the previous step.
    u_prev: f64,
}

/// The state of a 3D run and the means to advance it.
pub struct Simulation3<'a> {
    /// The lattice.
    pub lat: &'a Lattice3,
    /// Step constants.
    pub coef: StepCoef3,
    u: [Dofs6; 2],
    cur: usize,
    /// Velocities: v^{n−½} between steps.
    pub v: Dofs6,
    /// The prescribed sources (their components as in [`crate::source::Component::dof`]).
    pub sources: Vec<Prescribed>,
    /// Step index n of the current state u^n.
    pub n: usize,
    dofs: Vec<SourceDof>,
    v_old: Vec<f64>,
    f_lat: Vec<f64>,
    work: f64,
    diss_sum: f64,
    /// The active region (every block unless [`Simulation3::with_active`]).
    pub active: ActiveRegion3,
    /// Block updates done so far.
    pub updated: u64,
    /// A held load per block (N, N·m), from [`Simulation3::with_load`].
    pub load: Option<Dofs6>,
    load_u0: f64,
}

impl<'a> Simulation3<'a> {
    /// A run from displacements `u0` at rest (velocities zero at t = 0).
    pub fn new(lat: &'a Lattice3, coef: StepCoef3, u0: Dofs6, sources: Vec<Prescribed>) -> Self {
        let n = lat.len();
        let mut f = Dofs6::zeros(n);
        forces(lat, &u0, &mut f);
        // v^{−½} such that v^0 = (v^{−½} + v^{½})/2 = 0.
        let mut v = Dofs6::zeros(n);
        for row in &lat.rows {
            let dt_m = coef.kinds[usize::from(row.kind)].dt_m;
            let r = row.start..row.start + row.len;
            for ((vc, fc), dm) in v.c.iter_mut().zip(&f.c).zip(dt_m) {
                for (x, y) in vc[r.clone()].iter_mut().zip(&fc[r.clone()]) {
                    *x = -0.5 * dm * y;
                }
            }
        }
        let mut dofs = Vec::new();
        for (si, s) in sources.iter().enumerate() {
            for &b in &s.blocks {
                let c = s.component.dof();
                v.set(b, c, 0.0);
                dofs.push(SourceDof {
                    block: b,
                    comp: c,
                    source: si,
                    f_prev: 0.0,
                    u_prev: u0.get(b, c),
                });
            }
        }
        Simulation3 {
            lat,
            coef,
            u: [u0.clone(), u0],
            cur: 0,
            v,
            sources,
            n: 0,
            v_old: vec![0.0; dofs.len()],
            f_lat: vec![0.0; dofs.len()],
            dofs,
            work: 0.0,
            diss_sum: 0.0,
            active: ActiveRegion3::full(lat),
            updated: 0,
            load: None,
            load_u0: 0.0,
        }
    }

    /// The same run with a held load on every block (N, N·m; a body force, edge loads): the
    /// velocities at t = 0 stay zero with the load in the first kick.
    pub fn with_load(mut self, load: Dofs6) -> Self {
        let n = self.lat.len();
        let u0 = &self.u[self.cur];
        let mut f = Dofs6::zeros(n);
        forces(self.lat, u0, &mut f);
        for row in &self.lat.rows {
            let dt_m = self.coef.kinds[usize::from(row.kind)].dt_m;
            let r = row.start..row.start + row.len;
            for (c, dm) in dt_m.iter().enumerate() {
                for k in r.clone() {
                    self.v.c[c][k] = -0.5 * dm * (f.c[c][k] + load.c[c][k]);
                }
            }
        }
        for d in &self.dofs {
            self.v.set(d.block, d.comp, 0.0);
        }
        self.load_u0 = (0..DOFS)
            .map(|c| (0..n).map(|k| load.c[c][k] * u0.c[c][k]).sum::<f64>())
            .sum();
        self.load = Some(load);
        self
    }

    /// The same run updating only the blocks of `active` (grown as the run goes).
    pub fn with_active(mut self, active: ActiveRegion3) -> Self {
        self.active = active;
        // The first kick writes u^1: cover what can be reached by then.
        self.active.update(self.lat, self.coef.dt);
        self
    }

    /// u^n, the current displacements.
    pub fn u(&self) -> &Dofs6 {
        &self.u[self.cur]
    }

    /// Time of the current state, s.
    pub fn t(&self) -> f64 {
        self.n as f64 * self.coef.dt
    }

    /// Advances one step: kick n (forces at u^n), drift to u^{n+1}, then the prescribed DOFs.
    /// Returns the kernel's sums at t_n (meaningful with `MEASURE`), corrected for them.
    pub fn advance<const MEASURE: bool>(&mut self) -> Sums3 {
        let dt = self.coef.dt;
        let t = self.t();
        for i in 0..self.dofs.len() {
            let d = self.dofs[i];
            self.v_old[i] = self.v.get(d.block, d.comp);
            self.f_lat[i] = block_force(self.lat, &self.u[self.cur], d.block)[d.comp];
        }
        let mut sums = {
            let (a, b) = self.u.split_at_mut(1);
            let (u_now, u_next) = if self.cur == 0 {
                (&a[0], &mut b[0])
            } else {
                (&b[0], &mut a[0])
            };
            let inp = StepIn3 {
                lat: self.lat,
                coef: &self.coef,
                u: u_now.view(),
                active: &self.active.ranges,
                load: self.load.as_ref().map(|l| l.view()),
            };
            if self.coef.is_damped() {
                step::<MEASURE, true>(&inp, u_next, &mut self.v)
            } else {
                step::<MEASURE, false>(&inp, u_next, &mut self.v)
            }
        };
        let next = 1 - self.cur;
        for i in 0..self.dofs.len() {
            let d = self.dofs[i];
            let src = &self.sources[d.source];
            let vo = self.v_old[i];
            let u_n = self.u[self.cur].get(d.block, d.comp);
            let mut f_s = 0.0;
            if src.active_at(t) {
                let (f0, f1) = (src.pulse.value(t), src.pulse.value(t + dt));
                let w_kernel = self.v.get(d.block, d.comp);
                let w = (f1 - f0) / dt;
                self.u[next].set(d.block, d.comp, f1);
                self.v.set(d.block, d.comp, w);
                let kc = self.coef.of_block(self.lat, d.block);
                let m = kc.masses[d.comp];
                let cd = if d.comp >= 3 {
                    kc.damping[d.comp - 3]
                } else {
                    0.0
                };
                sums = fix_sums::<MEASURE>(sums, self.lat, &d, m, cd, vo, w_kernel, w);
                // The constraint force: what the kick needed beyond the lattice and the damper.
                let load = self.load.as_ref().map_or(0.0, |l| l.get(d.block, d.comp));
                f_s = m * (w - vo) / dt - self.f_lat[i] - load + cd * 0.5 * (vo + w);
            }
            self.work += 0.5 * (d.f_prev + f_s) * (u_n - d.u_prev);
            self.dofs[i].f_prev = f_s;
            self.dofs[i].u_prev = u_n;
        }
        self.diss_sum += sums.diss;
        self.updated += sums.updated as u64;
        sums
    }

    /// Moves to the next step (after [`Self::advance`] and any outputs at t_n).
    pub fn finish_step(&mut self) {
        self.cur = 1 - self.cur;
        self.n += 1;
        // The next kick writes u^{n+2}: cover what can be reached by then.
        let t = (self.n + 1) as f64 * self.coef.dt;
        self.active.update(self.lat, t);
    }

    /// The energy row at t_n from the sums of a measuring step.
    pub fn energy_row(&self, s: &Sums3) -> EnergyRow3 {
        let potential = -0.5 * s.uf;
        let kinetic = 0.5 * s.vbar2;
        EnergyRow3 {
            t: self.t(),
            kinetic,
            potential,
            total: kinetic + potential,
            work: self.work + (s.load_u - self.load_u0),
            modified_total: 0.5 * s.vv + potential,
            dissipated: self.coef.dt * self.diss_sum - 0.5 * self.coef.dt * s.pending,
            px: s.p[0],
            py: s.p[1],
            pz: s.p[2],
            lx: s.l[0],
            ly: s.l[1],
            lz: s.l[2],
        }
    }

    /// The current displacements, taking the state apart (no copy at the end of a run).
    pub fn into_u(self) -> Dofs6 {
        let [a, b] = self.u;
        if self.cur == 0 { a } else { b }
    }

    /// Whether the current displacements and velocities are all finite.
    pub fn is_finite(&self) -> bool {
        self.u[self.cur].all_finite() && self.v.all_finite()
    }
}

/// The sums with one prescribed DOF's half-step velocities changed from (vo, old) to (vo, new);
/// `cd` is its damper (N·m·s, 0 for a translation or without dampers).
#[allow(clippy::too_many_arguments)]
fn fix_sums<const MEASURE: bool>(
    s: Sums3,
    lat: &Lattice3,
    d: &SourceDof,
    m: f64,
    cd: f64,
    vo: f64,
    old: f64,
    new: f64,
) -> Sums3 {
    let (bo, bn) = (0.5 * (vo + old), 0.5 * (vo + new));
    let db = bn - bo;
    let mut out = s;
    out.diss += cd * (bn * bn - bo * bo);
    if !MEASURE {
        return out;
    }
    out.pending += cd * (bn * new - bo * old);
    out.vv += m * vo * (new - old);
    out.vbar2 += m * (bn * bn - bo * bo);
    let (x, y, z) = (lat.x[d.block], lat.y[d.block], lat.z[d.block]);
    // Momentum and angular momentum are linear in v̄: add m Δv̄ along the DOF.
    match d.comp {
        0 => {
            out.p[0] += m * db;
            out.l[1] += m * z * db;
            out.l[2] -= m * y * db;
        }
        1 => {
            out.p[1] += m * db;
            out.l[0] -= m * z * db;
            out.l[2] += m * x * db;
        }
        2 => {
            out.p[2] += m * db;
            out.l[0] += m * y * db;
            out.l[1] -= m * x * db;
        }
        c => out.l[c - 3] += m * db,
    }
    out
}
