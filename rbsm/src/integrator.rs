//! Velocity Verlet over a lattice: the state, the prescribed sources, and the bookkeeping that
//! makes the energy balance exact.
//!
//! # Energy
//! For a linear lattice the leapfrog form of velocity Verlet conserves exactly the modified
//! energy Ẽ_n = ½ v^{n+½}·M v^{n−½} + U(u^n) = T(v^n) + U(u^n) − (Δt²/8) a^n·M a^n, and with
//! external forces F^n (sources, loads, dampers) it satisfies exactly
//! Ẽ_n − Ẽ_0 = Σ_k ½ (F^k + F^{k+1})·(u^{k+1} − u^k): the trapezoidal work. That is what is
//! accumulated here, so "modified total + dissipated − work" is constant to round-off, while the
//! ordinary total T(v^n) + U(u^n), with v^n = (v^{n−½} + v^{n+½})/2, fluctuates by O((ωΔt)²).
//!
//! # Prescribed DOFs
//! A source DOF is set after each step to u^{n+1} = f(t_{n+1}), v^{n+½} = (f(t_{n+1}) − f(t_n))/Δt,
//! i.e. the kick is driven by the constraint force F_s = m (v^{n+½} − v^{n−½})/Δt − F(u^n) − … .
//! Once the pulse has ended (t_n ≥ 4π/ω) the DOF is released (or held at 0 with `hold`).

use super::active::ActiveRegion;
use super::effects::{KernelFx, RunFx};
use super::fields::Dofs;
use super::kernel::{StepCoef, StepIn, Sums, block_force, forces, step};
use super::lattice::Lattice;
use super::source::Prescribed;

/// One row of the energy record.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct EnergyRow {
    /// Time, s.
    pub t: f64,
    /// T(v^n), J, with v^n the mean of the half-step velocities.
    pub kinetic: f64,
    /// U(u^n), J.
    pub potential: f64,
    /// T + U, J.
    pub total: f64,
    /// Work done by sources and held loads up to t, J (trapezoidal, as the integrator).
    pub work: f64,
    /// ½ v^{n+½}·M v^{n−½} + U(u^n), J: conserved exactly by velocity Verlet without forcing.
    pub modified_total: f64,
    /// Energy removed by the dampers up to t, J.
    pub dissipated: f64,
    /// Linear momentum Σ m v1, N·s.
    pub px: f64,
    /// Linear momentum Σ m v2, N·s.
    pub py: f64,
    /// Angular momentum about the origin Σ m (x v2 − y v1) + I ω3, kg·m²/s.
    pub lz: f64,
}

/// Bookkeeping of one prescribed DOF.
#[derive(Clone, Copy, Debug)]
struct SourceDof {
    block: usize,
    comp: usize,
    /// Its mass or moment of inertia, kg or kg·m².
    mass: f64,
    source: usize,
    /// Constraint force of the previous kick, N or N·m.
    f_prev: f64,
    /// The DOF's value at the previous step.
    u_prev: f64,
}

/// The state of a run and the means to advance it.
pub struct Simulation<'a> {
    /// The lattice.
    pub lat: &'a Lattice,
    /// Step constants.
    pub coef: StepCoef,
    u: [Dofs; 2],
    cur: usize,
    /// Velocities: v^{n−½} between steps.
    pub v: Dofs,
    /// A held load per block (N, N·m).
    pub load: Option<Dofs>,
    /// The active region.
    pub active: ActiveRegion,
    /// The prescribed sources.
    pub sources: Vec<Prescribed>,
    /// Step index n of the current state u^n.
    pub n: usize,
    dofs: Vec<SourceDof>,
    v_old: Vec<f64>,
    f_lat: Vec<f64>,
    work_src: f64,
    diss_sum: f64,
    load_u0: f64,
    /// Block-updates done so far.
    pub updated: u64,
}

impl<'a> Simulation<'a> {
    /// A run from displacements `u0` at rest (velocities zero at t = 0).
    pub fn new(
        lat: &'a Lattice,
        coef: StepCoef,
        u0: Dofs,
        load: Option<Dofs>,
        sources: Vec<Prescribed>,
        active: ActiveRegion,
    ) -> Self {
        let n = lat.len();
        let mut f = Dofs::zeros(n);
        forces(lat, &u0, &mut f);
        if let Some(l) = &load {
            for k in 0..n {
                f.u1[k] += l.u1[k];
                f.u2[k] += l.u2[k];
                f.th[k] += l.th[k];
            }
        }
        // v^{−½} such that v^0 = (v^{−½} + v^{½})/2 = 0, with or without dampers.
        let mut v = Dofs::zeros(n);
        for row in &lat.rows {
            let kc = coef.kinds[usize::from(row.kind)];
            for k in row.start..row.start + row.len {
                v.u1[k] = -0.5 * kc.dt_m * f.u1[k];
                v.u2[k] = -0.5 * kc.dt_m * f.u2[k];
                v.th[k] = -0.5 * coef.dt / kc.inertia * f.th[k];
            }
        }
        let mut dofs = Vec::new();
        for (si, s) in sources.iter().enumerate() {
            for &b in &s.blocks {
                let c = s.component.index();
                v.set(b, c, 0.0);
                let kc = coef.of_block(lat, b);
                dofs.push(SourceDof {
                    block: b,
                    comp: c,
                    mass: if c == 2 { kc.inertia } else { kc.mass },
                    source: si,
                    f_prev: 0.0,
                    u_prev: u0.get(b, c),
                });
            }
        }
        let load_u0 = load.as_ref().map_or(0.0, |l| {
            (0..n)
                .map(|k| l.u1[k] * u0.u1[k] + l.u2[k] * u0.u2[k] + l.th[k] * u0.th[k])
                .sum()
        });
        Simulation {
            lat,
            coef,
            u: [u0.clone(), u0],
            cur: 0,
            v,
            load,
            active,
            sources,
            n: 0,
            v_old: vec![0.0; dofs.len()],
            f_lat: vec![0.0; dofs.len()],
            dofs,
            work_src: 0.0,
            diss_sum: 0.0,
            load_u0,
            updated: 0,
        }
    }

    /// u^n, the current displacements.
    pub fn u(&self) -> &Dofs {
        &self.u[self.cur]
    }

    /// Time of the current state, s.
    pub fn t(&self) -> f64 {
        self.n as f64 * self.coef.dt
    }

    /// Advances one step: kick n (forces at u^n), drift to u^{n+1}. Returns the kernel's sums at
    /// t_n (meaningful with `MEASURE`), corrected for the prescribed DOFs.
    pub fn advance<F: RunFx, const MEASURE: bool>(&mut self) -> Sums {
        let dt = self.coef.dt;
        let t = self.t();
        // Constraint-force bookkeeping needs the lattice force on each prescribed DOF at u^n.
        let track = F::SOURCES && F::MONITOR;
        if F::SOURCES {
            for i in 0..self.dofs.len() {
                let d = self.dofs[i];
                self.v_old[i] = self.v.get(d.block, d.comp);
                if track {
                    self.f_lat[i] = block_force(self.lat, &self.u[self.cur], d.block)[d.comp];
                }
            }
        }
        let mut sums = {
            let (a, b) = self.u.split_at_mut(1);
            let (u_now, u_next) = if self.cur == 0 {
                (&a[0], &mut b[0])
            } else {
                (&b[0], &mut a[0])
            };
            let inp = StepIn {
                lat: self.lat,
                coef: &self.coef,
                u: u_now.view(),
                load: self.load.as_ref().map(|l| l.view()),
                active: &self.active.ranges,
            };
            step::<F, MEASURE>(&inp, u_next, &mut self.v)
        };
        if F::SOURCES {
            let next = 1 - self.cur;
            for i in 0..self.dofs.len() {
                let d = self.dofs[i];
                let (pulse, on) = (
                    self.sources[d.source].pulse,
                    self.sources[d.source].active_at(t),
                );
                let vo = self.v_old[i];
                let u_n = self.u[self.cur].get(d.block, d.comp);
                let mut f_s = 0.0;
                if on {
                    let (f0, f1) = (pulse.value(t), pulse.value(t + dt));
                    let w_kernel = self.v.get(d.block, d.comp);
                    let w = (f1 - f0) / dt;
                    self.u[next].set(d.block, d.comp, f1);
                    self.v.set(d.block, d.comp, w);
                    if MEASURE || F::DISS {
                        let fix = dof_terms::<F, MEASURE>(self.lat, &self.coef, &d, vo, w);
                        let old = dof_terms::<F, MEASURE>(self.lat, &self.coef, &d, vo, w_kernel);
                        sums = sub_terms(sums, fix, old);
                    }
                    if track {
                        let m = d.mass;
                        let load = self.load.as_ref().map_or(0.0, |l| l.get(d.block, d.comp));
                        let damp = if d.comp == 2 && F::DAMP {
                            -self.coef.damping
                                * self.coef.of_block(self.lat, d.block).damping_weight
                                * 0.5
                                * (vo + w)
                        } else {
                            0.0
                        };
                        f_s = m * (w - vo) / dt - self.f_lat[i] - load - damp;
                    }
                }
                if track {
                    self.work_src += 0.5 * (d.f_prev + f_s) * (u_n - d.u_prev);
                    self.dofs[i].f_prev = f_s;
                    self.dofs[i].u_prev = u_n;
                }
            }
        }
        if F::DISS {
            self.diss_sum += sums.diss;
        }
        self.updated += sums.updated as u64;
        sums
    }

    /// Moves to the next step (after [`Self::advance`] and any outputs at t_n).
    pub fn finish_step<F: RunFx>(&mut self) {
        self.cur = 1 - self.cur;
        self.n += 1;
        if F::ACTIVE {
            // The next kick writes u^{n+2}: cover what can be reached by then.
            let t = (self.n + 1) as f64 * self.coef.dt;
            self.active.update(self.lat, t);
        }
    }

    /// u^{n+1} written by the last [`Self::advance`] (before [`Self::finish_step`]).
    pub fn u_next(&self) -> &Dofs {
        &self.u[1 - self.cur]
    }

    /// The energy row at t_n from the sums of a measuring step.
    pub fn energy_row(&self, s: &Sums) -> EnergyRow {
        let potential = -0.5 * s.uf;
        let kinetic = 0.5 * s.vbar2;
        let dt = self.coef.dt;
        EnergyRow {
            t: self.t(),
            kinetic,
            potential,
            total: kinetic + potential,
            work: self.work_src + (s.load_u - self.load_u0),
            modified_total: 0.5 * s.vv + potential,
            dissipated: dt * self.diss_sum - 0.5 * dt * s.pending,
            px: s.p1,
            py: s.p2,
            lz: s.lz,
        }
    }

    /// Whether the current displacements and velocities are all finite.
    pub fn is_finite(&self) -> bool {
        self.u[self.cur].all_finite() && self.v.all_finite()
    }
}

/// Contributions of one DOF with half-step velocities (vo, w) to the kernel's sums.
fn dof_terms<K: KernelFx, const MEASURE: bool>(
    lat: &Lattice,
    coef: &StepCoef,
    dof: &SourceDof,
    vo: f64,
    w: f64,
) -> Sums {
    let (block, comp, m) = (dof.block, dof.comp, dof.mass);
    let b = 0.5 * (vo + w);
    let mut s = Sums::default();
    let weight = coef.of_block(lat, block).damping_weight;
    if comp == 2 && K::DISS {
        s.diss = coef.damping * weight * b * b;
    }
    if MEASURE {
        s.vv = m * vo * w;
        s.vbar2 = m * b * b;
        let (x, y) = (lat.x[block], lat.y[block]);
        match comp {
            0 => {
                s.p1 = m * b;
                s.lz = -m * y * b;
            }
            1 => {
                s.p2 = m * b;
                s.lz = m * x * b;
            }
            _ => {
                s.lz = m * b;
                if K::DAMP {
                    s.pending = coef.damping * weight * b * w;
                }
            }
        }
    }
    s
}

fn sub_terms(s: Sums, fix: Sums, old: Sums) -> Sums {
    Sums {
        vv: s.vv + fix.vv - old.vv,
        vbar2: s.vbar2 + fix.vbar2 - old.vbar2,
        uf: s.uf,
        p1: s.p1 + fix.p1 - old.p1,
        p2: s.p2 + fix.p2 - old.p2,
        lz: s.lz + fix.lz - old.lz,
        load_u: s.load_u,
        pending: s.pending + fix.pending - old.pending,
        diss: s.diss + fix.diss - old.diss,
        updated: s.updated,
    }
}
