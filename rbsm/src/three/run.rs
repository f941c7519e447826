//! Running a checked 3D scene: the time loop over [`Simulation3`], the probes and energy rows
//! at their cadences, and the summary, all kept in memory ([`RunResult3`]); the files are
//! written by the report crate.

use super::active::ActiveRegion3;
use super::check::{Plan3, PlannedLoad3};
use super::fields::{DOFS, Dofs6};
use super::integrator::{EnergyRow3, Simulation3};
use super::kernel::StepCoef3;
use super::static_solve;
use super::strips;
use crate::check::PlannedSnapshot;
use crate::error::RunError;
use crate::observe::ObserverError;
use crate::scene::LoadMode;
use crate::static_solve::StaticSolution;
use crate::summary::{energy_drift, energy_text};
use continuumnize_formats::strips::Strip;
use std::time::Instant;

/// A probe's time series: six DOFs of one block (m, rad), their velocities v^n (m/s, rad/s) and
/// accelerations (v^{n+½} − v^{n−½})/Δt (m/s², rad/s²), exactly the integrator's.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ProbeSeries3 {
    /// Name.
    pub name: String,
    /// Block centroid, m.
    pub at: [f64; 3],
    /// Times, s.
    pub t: Vec<f64>,
    /// (u1, u2, u3, θ1, θ2, θ3) per sample.
    pub u: Vec<[f64; DOFS]>,
    /// Velocities per sample.
    pub v: Vec<[f64; DOFS]>,
    /// Accelerations per sample.
    pub a: Vec<[f64; DOFS]>,
}

/// The summary of one 3D run (`summary.json`; the keys shared with 2D mean the same).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Summary3 {
    /// The scene file.
    pub scene: String,
    /// Its title.
    pub title: Option<String>,
    /// The packing's name.
    pub packing: String,
    /// Degrees of freedom per block (6).
    pub dofs_per_block: usize,
    /// Leaves through the thickness.
    pub leaves: usize,
    /// Number of blocks.
    pub blocks: usize,
    /// Number of rows of blocks (all leaves).
    pub rows: usize,
    /// Number of time steps.
    pub steps: usize,
    /// Time step, s.
    pub dt: f64,
    /// Simulated time, s.
    pub duration: f64,
    /// Wall time of the whole run, s.
    pub wall_seconds: f64,
    /// Wall time of the time stepping alone, s.
    pub stepping_seconds: f64,
    /// blocks × steps / wall_seconds.
    pub block_steps_per_second: f64,
    /// blocks × steps / stepping_seconds.
    pub stepping_block_steps_per_second: f64,
    /// Threads used.
    pub threads: usize,
    /// [`energy_drift`] of E = T + U, E_s at the end of the sources (t = 0 without any).
    pub energy_drift: f64,
    /// The same for the modified energy (conserved exactly by Verlet).
    pub modified_energy_drift: f64,
    /// Work of the held loads and the body force from the end of the sources to the end, J
    /// (with either).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub held_load_work: Option<f64>,
    /// Time the sources end, s.
    pub sources_end: f64,
    /// T + U when the sources end, J.
    pub energy_at_sources_end: f64,
    /// T + U at the end, J.
    pub energy_at_end: f64,
    /// Work of the sources up to the end, J.
    pub work: f64,
    /// Highest lattice frequency (ISC maximum over the 3D Brillouin zone), rad/s.
    pub omega_max: f64,
    /// Stability limit 2/ω_max, s.
    pub dt_limit: f64,
    /// Whether the active region was used.
    pub active_region: bool,
    /// The static solve, when the run starts from a static state.
    pub static_solve: Option<StaticSolution>,
    /// Block updates actually done (less than blocks × steps with the active region).
    pub updated_block_steps: u64,
    /// Largest in-plane ISC group velocity, m/s.
    pub max_group_velocity: f64,
    /// Damping ratio ζ.
    pub zeta: f64,
    /// The optical cut-off of each rotation axis ω_1, ω_2, ω_3, rad/s.
    pub omega_rotation: [f64; 3],
    /// The dampers C̄11, C̄22, C̄33 = 2ζ J_ii ω_i, N·m·s.
    pub damping_coefficients: [f64; 3],
    /// Energy removed by the dampers up to the end, J.
    pub dissipated: f64,
}

impl Summary3 {
    /// A few lines for the terminal.
    pub fn text(&self) -> String {
        let solve = self
            .static_solve
            .as_ref()
            .map_or(String::new(), StaticSolution::text);
        solve
            + &format!(
                "{} blocks ({} {}, 6 DOFs each), {} steps of {:e} s ({:.6} ms simulated)\nwall time {:.3} s (stepping {:.3} s): {:.3e} block-steps/s ({:.3e} while stepping), {} thread(s)\n",
                self.blocks,
                self.leaves,
                if self.leaves == 1 { "leaf" } else { "leaves" },
                self.steps,
                self.dt,
                self.duration * 1e3,
                self.wall_seconds,
                self.stepping_seconds,
                self.block_steps_per_second,
                self.stepping_block_steps_per_second,
                self.threads,
            )
            + &energy_text(
                self.energy_drift,
                self.modified_energy_drift,
                self.zeta,
                self.held_load_work,
                Some(self.dissipated),
            )
    }
}

/// What a 3D run produced.
#[derive(Clone, Debug)]
pub struct RunResult3 {
    /// The summary.
    pub summary: Summary3,
    /// The energy rows at the scene's cadence (empty without `output.energy_every`).
    pub energy: Vec<EnergyRow3>,
    /// Every probe's series, in the order of the scene.
    pub probes: Vec<ProbeSeries3>,
    /// Every strip, in the shared strip format, in the order of the scene.
    pub strips: Vec<Strip>,
    /// The displacements at the end.
    pub final_u: Dofs6,
}

pub use crate::run::STATIC_TOLERANCE;

/// The force of `loads` that pass `keep` and, with `body`, of the body force (N, N·m per block).
fn load_field(plan: &Plan3, keep: impl Fn(&PlannedLoad3) -> bool, body: bool) -> Option<Dofs6> {
    let lat = &plan.lattice;
    let mut f = Dofs6::zeros(lat.len());
    let mut any = false;
    for l in plan.loads.iter().filter(|l| keep(l)) {
        any = true;
        for (k, &b) in l.blocks.iter().enumerate() {
            for (fc, pc) in f.c.iter_mut().zip(l.on(k)) {
                fc[b] += pc;
            }
        }
    }
    if let (true, Some((a, _))) = (body, plan.body) {
        any = true;
        // Each block's own mass: the kinds of a cell differ.
        for row in &lat.rows {
            let m = lat.kinds[usize::from(row.kind)].mass;
            for (fc, ac) in f.c.iter_mut().zip(a) {
                fc[row.start..row.start + row.len]
                    .iter_mut()
                    .for_each(|v| *v += m * ac);
            }
        }
    }
    any.then_some(f)
}

/// The static state under the loads (and body force) that start from it, and its solve.
fn initial_state(plan: &Plan3) -> Result<(Dofs6, Option<StaticSolution>), RunError> {
    let n = plan.lattice.len();
    let body_static = plan.body.is_some_and(|(_, s)| s);
    let Some(f) = load_field(plan, |l| l.start_static, body_static) else {
        return Ok((Dofs6::zeros(n), None));
    };
    let (sol, u) = static_solve::solve(&plan.lattice, &f, STATIC_TOLERANCE, 200 * n + 1000);
    sol.check(STATIC_TOLERANCE)?;
    Ok((u, Some(sol)))
}

/// The load held during the run: held edge loads and the body force.
fn held_load(plan: &Plan3) -> Option<Dofs6> {
    load_field(plan, |l| l.mode == LoadMode::Held, true)
}

/// What a 3D run tells its caller as it goes (both do nothing by default).
pub trait Hooks3 {
    /// Every 64 steps: the step, the number of steps, the seconds since the start.
    fn progress(&mut self, _step: usize, _steps: usize, _elapsed: f64) {}

    /// A snapshot is due: `u` is the state at its time. An error stops the run.
    fn snapshot(&mut self, _snap: &PlannedSnapshot, _u: &Dofs6) -> Result<(), ObserverError> {
        Ok(())
    }
}

/// A run nobody watches.
impl Hooks3 for () {}

/// Runs `plan` with damping ratio `zeta` (0: no dampers), telling `hooks` about its progress
/// and snapshots.
pub fn run(plan: &Plan3, zeta: f64, hooks: &mut dyn Hooks3) -> Result<RunResult3, RunError> {
    let started = Instant::now();
    let lat = &plan.lattice;
    let (n, dt, steps) = (lat.len(), plan.dt, plan.steps);
    let (u0, static_info) = initial_state(plan)?;
    let held = held_load(plan);
    let holds = held.is_some();
    let loaded = holds || static_info.is_some();
    let mut sim = Simulation3::new(
        lat,
        StepCoef3::damped(lat, dt, plan.dampers(zeta)),
        u0,
        plan.sources.clone(),
    );
    if let Some(l) = held {
        sim = sim.with_load(l);
    }
    // A load or a static state moves the whole wall from the start: no active region.
    if plan.active_region && !loaded {
        let origins: Vec<&[usize]> = plan.sources.iter().map(|s| s.blocks.as_slice()).collect();
        let speed = (1.0 + plan.margin) * plan.limits.max_group_velocity;
        sim = sim.with_active(ActiveRegion3::growing(lat, &origins, speed));
    }
    let src_end_time = plan
        .sources
        .iter()
        .map(|s| s.pulse.duration())
        .fold(0.0, f64::max);
    let src_end = ((src_end_time / dt).ceil() as usize).min(steps);
    let mut probes: Vec<ProbeSeries3> = plan
        .probes
        .iter()
        .map(|p| ProbeSeries3 {
            name: p.name.clone(),
            at: [lat.x[p.block], lat.y[p.block], lat.z[p.block]],
            ..Default::default()
        })
        .collect();
    let mut v_old = vec![[0.0; DOFS]; plan.probes.len()];
    let mut strips: Vec<Strip> = plan.strips.iter().map(|s| strips::start(plan, s)).collect();
    let mut energy = Vec::new();
    let (mut e_src, mut e_end) = (EnergyRow3::default(), EnergyRow3::default());
    let mut output_seconds = 0.0;
    let step_started = Instant::now();
    for step in 0..=steps {
        let cadence = plan.energy_every.is_some_and(|e| step % e == 0);
        let measure = step == 0 || step == steps || step == src_end || cadence;
        for (k, p) in plan.probes.iter().enumerate() {
            if step.is_multiple_of(p.every) {
                v_old[k] = sim.v.block(p.block);
            }
        }
        let sums = if measure {
            sim.advance::<true>()
        } else {
            sim.advance::<false>()
        };
        let o_start = Instant::now();
        let t = sim.t();
        if measure {
            let row = sim.energy_row(&sums);
            if !(row.total.is_finite() && row.modified_total.is_finite()) {
                return Err(RunError::NotFinite { t, step });
            }
            if cadence {
                energy.push(row);
            }
            if step == src_end {
                e_src = row;
            }
            if step == steps {
                e_end = row;
            }
        }
        for (k, p) in plan.probes.iter().enumerate() {
            if step.is_multiple_of(p.every) {
                let (vo, vn) = (v_old[k], sim.v.block(p.block));
                let s = &mut probes[k];
                s.t.push(t);
                s.u.push(sim.u().block(p.block));
                s.v.push(std::array::from_fn(|c| 0.5 * (vo[c] + vn[c])));
                s.a.push(std::array::from_fn(|c| (vn[c] - vo[c]) / dt));
            }
        }
        for (s, strip) in plan.strips.iter().zip(&mut strips) {
            if step >= s.start_step && (step - s.start_step) % s.every == 0 {
                strips::record(strip, s, sim.u());
            }
        }
        for snap in plan.snapshots.iter().filter(|s| s.step == step) {
            hooks.snapshot(snap, sim.u()).map_err(RunError::Observer)?;
        }
        if step % 64 == 0 {
            hooks.progress(step, steps, started.elapsed().as_secs_f64());
        }
        output_seconds += o_start.elapsed().as_secs_f64();
        sim.finish_step();
    }
    let stepping_seconds = (step_started.elapsed().as_secs_f64() - output_seconds).max(1e-9);
    if !sim.is_finite() {
        return Err(RunError::NotFinite {
            t: sim.t(),
            step: steps,
        });
    }
    let held_work = e_end.work - e_src.work;
    let wall = started.elapsed().as_secs_f64();
    let summary = Summary3 {
        scene: plan.file.display().to_string(),
        title: plan.scene.title.clone(),
        packing: plan.packing.clone(),
        dofs_per_block: DOFS,
        leaves: lat.leaves,
        blocks: n,
        rows: lat.rows.len(),
        steps,
        dt,
        duration: steps as f64 * dt,
        wall_seconds: wall,
        stepping_seconds,
        block_steps_per_second: (n * steps) as f64 / wall,
        stepping_block_steps_per_second: (n * steps) as f64 / stepping_seconds,
        threads: rayon::current_num_threads(),
        energy_drift: energy_drift(e_src.total, e_end.total, held_work),
        modified_energy_drift: energy_drift(e_src.modified_total, e_end.modified_total, held_work),
        held_load_work: holds.then_some(held_work),
        sources_end: src_end as f64 * dt,
        energy_at_sources_end: e_src.total,
        energy_at_end: e_end.total,
        work: e_end.work,
        omega_max: plan.limits.omega_max,
        dt_limit: plan.limits.dt_limit,
        active_region: plan.active_region && !loaded,
        static_solve: static_info,
        updated_block_steps: sim.updated,
        max_group_velocity: plan.limits.max_group_velocity,
        zeta,
        omega_rotation: plan.omega_rotation,
        damping_coefficients: plan.dampers(zeta),
        dissipated: e_end.dissipated,
    };
    Ok(RunResult3 {
        summary,
        energy,
        probes,
        strips,
        final_u: sim.into_u(),
    })
}
