//! Running a checked scene: the static state (if a load starts from it), one dispatch to the run
//! loop compiled for the scene's effects, the events of the run told to an observer at its
//! output steps, and the summary.

use super::active::{ActiveRegion, Origin};
use super::check::{Plan, long_wave};
use super::collect::Collector;
pub use super::collect::RunResult;
use super::effects::{EffectSet, RunFx, WithEffects, dispatch};
use super::error::RunError;
use super::fields::Dofs;
use super::fronts::FrontTracker;
pub use super::fronts::SectionProfile;
use super::integrator::{EnergyRow, Simulation};
use super::kernel::StepCoef;
pub use super::observe::Progress;
use super::observe::{
    FrontsMeasured, Observer, PROGRESS_EVERY, RunEnd, RunStart, SnapshotDue, StepView, StripSample,
};
use super::probes::ProbeSampler;
use super::scene::LoadMode;
use super::static_solve::{self, StaticSolution};
use super::summary::{AxisVelocities, Summary, energy_drift};
use std::time::Instant;

/// The static solve's tolerance, as a relative residual or a backward error
/// ([`StaticSolution::converged`]).
pub const STATIC_TOLERANCE: f64 = 1e-12;

/// How to run a plan.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// The damping ratio ζ of this run (0: no dampers; the scene's values are [`Plan::zetas`]).
    pub zeta: f64,
    /// Override the scene's `time.active_region`.
    pub active_region: Option<bool>,
    /// Override the energy cadence (steps); `Some(0)` turns energy monitoring off.
    pub energy_every: Option<usize>,
    /// Keep the initial and final displacements in [`run_plan`]'s result.
    pub keep_final_state: bool,
}

/// Runs `plan` with `opts` and collects its outputs in memory (see [`Collector`]).
pub fn run_plan(plan: &Plan, opts: RunOptions) -> Result<RunResult, RunError> {
    let mut collector = Collector::new().keep_state(opts.keep_final_state);
    let summary = run_observed(plan, opts, &mut collector)?;
    Ok(collector.into_result(summary))
}

/// Runs `plan` with `opts`, telling `observer` what happens; returns the summary.
pub fn run_observed(
    plan: &Plan,
    opts: RunOptions,
    observer: &mut dyn Observer,
) -> Result<Summary, RunError> {
    let starts_static = plan.loads.iter().any(|l| l.start_static);
    let held = plan.loads.iter().any(|l| l.mode == LoadMode::Held);
    let energy_every = match opts.energy_every {
        Some(0) => None,
        Some(e) => Some(e),
        None => plan.energy_every,
    };
    let set = EffectSet {
        damping: opts.zeta > 0.0,
        load: held,
        sources: !plan.sources.is_empty(),
        active: opts.active_region.unwrap_or(plan.active_region) && !starts_static,
        monitor: energy_every.is_some(),
    };
    dispatch(
        set,
        Job {
            plan,
            opts,
            observer,
            set,
            energy_every,
        },
    )
}

struct Job<'p, 'o> {
    plan: &'p Plan,
    opts: RunOptions,
    observer: &'o mut dyn Observer,
    set: EffectSet,
    energy_every: Option<usize>,
}

impl WithEffects for Job<'_, '_> {
    type Output = Result<Summary, RunError>;
    fn run<F: RunFx>(self) -> Self::Output {
        run_loop::<F>(self)
    }
}

/// The static state under the loads that start from it (zero without any), and its solve.
fn initial_state(plan: &Plan) -> Result<(Dofs, Option<StaticSolution>), RunError> {
    let n = plan.lattice.len();
    if !plan.loads.iter().any(|l| l.start_static) {
        return Ok((Dofs::zeros(n), None));
    }
    let mut f = Dofs::zeros(n);
    for l in plan.loads.iter().filter(|l| l.start_static) {
        for &b in &l.blocks {
            f.u1[b] += l.per_block[0];
            f.u2[b] += l.per_block[1];
        }
    }
    let sol = static_solve::solve(&plan.lattice, &f, STATIC_TOLERANCE, 200 * n + 1000);
    sol.check(STATIC_TOLERANCE)?;
    let u = sol.u.clone();
    Ok((
        u,
        Some(StaticSolution {
            u: Dofs::default(),
            ..sol
        }),
    ))
}

/// The held loads per block.
fn held_load(plan: &Plan) -> Dofs {
    let mut f = Dofs::zeros(plan.lattice.len());
    for l in plan.loads.iter().filter(|l| l.mode == LoadMode::Held) {
        for &b in &l.blocks {
            f.u1[b] += l.per_block[0];
            f.u2[b] += l.per_block[1];
        }
    }
    f
}

fn run_loop<F: RunFx>(job: Job<'_, '_>) -> Result<Summary, RunError> {
    let Job {
        plan,
        opts,
        observer,
        set,
        energy_every,
    } = job;
    let started = Instant::now();
    let lat = &plan.lattice;
    let (n, dt, steps) = (lat.len(), plan.dt, plan.steps);
    let c_damp = 2.0 * opts.zeta * lat.kinds[0].inertia * plan.omega_spin;

    let (u0, static_info) = initial_state(plan)?;
    // The active region grows from the sources (and from loads applied from rest).
    let active = if F::ACTIVE {
        let origins = plan
            .sources
            .iter()
            .map(|s| &s.blocks)
            .chain(plan.loads.iter().map(|l| &l.blocks));
        let origins = origins.map(|b| Origin::of(lat, b)).collect();
        ActiveRegion::growing(
            lat,
            origins,
            (1.0 + plan.margin) * plan.limits.max_group_velocity,
        )
    } else {
        ActiveRegion::full(lat)
    };
    observer
        .start(&RunStart {
            plan,
            zeta: opts.zeta,
            effects: set,
            energy_every: energy_every.filter(|_| F::MONITOR),
            initial_u: &u0,
        })
        .map_err(RunError::Observer)?;
    let step_every = observer.step_every().filter(|&e| e > 0);
    let load = F::LOAD.then(|| held_load(plan));
    let mut sim = Simulation::new(
        lat,
        StepCoef::new(lat, dt, c_damp),
        u0,
        load,
        plan.sources.clone(),
        active,
    );
    if F::ACTIVE {
        sim.active.update(lat, dt);
    }
    let src_end_time = plan
        .sources
        .iter()
        .map(|s| s.pulse.duration())
        .fold(0.0, f64::max);
    let src_end = ((src_end_time / dt).ceil() as usize).min(steps);

    let mut probes = ProbeSampler::new(&plan.probes);
    let mut fronts = FrontTracker::new(plan);
    let (mut e_src, mut e_end) = (EnergyRow::default(), EnergyRow::default());
    let step_started = Instant::now();
    let mut output_seconds = 0.0;

    for step in 0..=steps {
        let cadence = energy_every.is_some_and(|e| step % e == 0);
        let measure = step == 0 || step == steps || step == src_end || cadence;
        let probe_now = probes.due(step);
        if probe_now {
            probes.before(step, &sim.v);
        }
        let sums = if measure {
            sim.advance::<F, true>()
        } else {
            sim.advance::<F, false>()
        };
        let t = sim.t();
        let o_start = Instant::now();
        let mut output = step_every.is_some_and(|e| step % e == 0);
        if measure {
            let row = sim.energy_row(&sums);
            if !(row.total.is_finite() && row.modified_total.is_finite()) {
                return Err(RunError::NotFinite { t, step });
            }
            if cadence && F::MONITOR {
                observer.energy(&row).map_err(RunError::Observer)?;
                output = true;
            }
            if step == src_end {
                e_src = row;
            }
            if step == steps {
                e_end = row;
            }
        }
        // Outputs at t_n: u^n is still the current state until `finish_step`.
        if probe_now {
            probes
                .after(step, t, dt, sim.u(), &sim.v, |s| observer.probe(s))
                .map_err(RunError::Observer)?;
            output = true;
        }
        for (index, s) in plan.strips.iter().enumerate() {
            if step >= s.start_step && (step - s.start_step) % s.every == 0 {
                observer
                    .strip(&StripSample {
                        index,
                        strip: s,
                        step,
                        t,
                        u: sim.u(),
                    })
                    .map_err(RunError::Observer)?;
                output = true;
            }
        }
        if let Some(fr) = fronts.as_mut() {
            fr.observe(lat, step, sim.u());
        }
        for (index, snap) in plan
            .snapshots
            .iter()
            .enumerate()
            .filter(|(_, s)| s.step == step)
        {
            if !sim.u().all_finite() {
                return Err(RunError::NotFinite { t, step });
            }
            output = true;
            observer
                .snapshot(&SnapshotDue {
                    index,
                    snapshot: snap,
                    t,
                    u: sim.u(),
                })
                .map_err(RunError::Observer)?;
            if let Some(fr) = fronts.as_mut()
                && snap.fronts
            {
                let (p0, f0) = (fr.profiles.len(), fr.fronts.len());
                fr.at_snapshot(plan, index, t, sim.u());
                if fr.profiles.len() > p0 {
                    observer
                        .fronts(&FrontsMeasured {
                            index,
                            t,
                            profiles: &fr.profiles[p0..],
                            fronts: &fr.fronts[f0..],
                        })
                        .map_err(RunError::Observer)?;
                }
            }
        }
        if output {
            observer
                .step(&StepView {
                    step,
                    t,
                    lattice: lat,
                    u: sim.u(),
                    v: &sim.v,
                })
                .map_err(RunError::Observer)?;
        }
        if step % PROGRESS_EVERY == 0 {
            observer
                .progress(&Progress {
                    step,
                    steps,
                    elapsed: started.elapsed().as_secs_f64(),
                })
                .map_err(RunError::Observer)?;
        }
        output_seconds += o_start.elapsed().as_secs_f64();
        sim.finish_step::<F>();
    }
    let stepping_seconds = (step_started.elapsed().as_secs_f64() - output_seconds).max(1e-9);
    if !sim.is_finite() {
        return Err(RunError::NotFinite {
            t: sim.t(),
            step: steps,
        });
    }

    let held_work = e_end.work - e_src.work;
    let (p0, s0) = long_wave(&plan.packing, 0.0);
    let (p90, s90) = long_wave(&plan.packing, 0.5 * std::f64::consts::PI);
    let wall = started.elapsed().as_secs_f64();
    let front_list = fronts.map_or(Vec::new(), |f| f.fronts);
    let summary = Summary {
        scene: plan.file.display().to_string(),
        title: plan.scene.title.clone(),
        packing: plan.packing.name().to_string(),
        blocks: n,
        rows: lat.rows.len(),
        steps,
        dt,
        duration: steps as f64 * dt,
        wall_seconds: wall,
        stepping_seconds,
        block_steps_per_second: (n * steps) as f64 / wall,
        stepping_block_steps_per_second: (n * steps) as f64 / stepping_seconds,
        updated_block_steps: sim.updated,
        threads: rayon::current_num_threads(),
        effects: set.names(),
        energy_drift: energy_drift(e_src.total, e_end.total, held_work),
        modified_energy_drift: energy_drift(e_src.modified_total, e_end.modified_total, held_work),
        held_load_work: F::LOAD.then_some(held_work),
        sources_end: src_end as f64 * dt,
        energy_at_sources_end: e_src.total,
        energy_at_end: e_end.total,
        work: F::MONITOR.then_some(e_end.work),
        omega_max: plan.limits.omega_max,
        dt_limit: plan.limits.dt_limit,
        max_group_velocity: plan.limits.max_group_velocity,
        omega_spin: plan.omega_spin,
        zeta: opts.zeta,
        damping_coefficient: c_damp,
        long_wave: AxisVelocities {
            p_0: p0,
            s_0: s0,
            p_90: p90,
            s_90: s90,
        },
        static_solve: static_info,
        fronts: (plan.snapshots.iter().any(|s| s.fronts) && plan.translational_input().is_some())
            .then_some(front_list),
    };
    observer
        .end(&RunEnd {
            summary: &summary,
            u: sim.u(),
        })
        .map_err(RunError::Observer)?;
    Ok(summary)
}
