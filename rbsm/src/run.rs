//! Running a checked scene: the static state (if a load starts from it), one dispatch to the run
//! loop compiled for the scene's effects, the outputs at their steps, and the summary.

use super::active::{ActiveRegion, Origin};
use super::check::{Plan, long_wave};
use super::effects::{EffectSet, RunFx, WithEffects, dispatch};
use super::error::RunError;
use super::fields::Dofs;
use super::integrator::{EnergyRow, Simulation};
use super::kernel::StepCoef;
use super::outputs::fronts::FrontTracker;
pub use super::outputs::fronts::SectionProfile;
use super::outputs::probes::{ProbeRecorder, ProbeSeries};
use super::outputs::snapshot::SnapshotWriter;
use super::outputs::{energy, strips};
use super::scene::LoadMode;
use super::static_solve::{self, StaticSolution};
use super::summary::{AxisVelocities, Summary};
use continuumnize_formats::strips::Strip;
use std::path::PathBuf;
use std::time::Instant;

/// Relative residual the static solve must reach.
pub const STATIC_TOLERANCE: f64 = 1e-12;

/// Progress of a run, reported every few steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Steps done.
    pub step: usize,
    /// Steps in all.
    pub steps: usize,
    /// Seconds since the run started.
    pub elapsed: f64,
}

/// How to run a plan.
#[derive(Default)]
pub struct RunOptions<'a> {
    /// Where to write the outputs (`None`: write nothing, e.g. in tests and benchmarks).
    pub out_dir: Option<PathBuf>,
    /// The damping ratio ζ of this run (0: no dampers; the scene's values are [`Plan::zetas`]).
    pub zeta: f64,
    /// Called every 64 steps.
    pub progress: Option<&'a mut dyn FnMut(&Progress)>,
    /// Override the scene's `time.active_region`.
    pub active_region: Option<bool>,
    /// Override the energy cadence (steps); `Some(0)` turns energy monitoring off.
    pub energy_every: Option<usize>,
    /// Keep the final displacements in the result.
    pub keep_final_state: bool,
}

/// What a run produced.
pub struct RunResult {
    /// The summary (also in summary.json).
    pub summary: Summary,
    /// The energy record.
    pub energy: Vec<EnergyRow>,
    /// The probes' time series.
    pub probes: Vec<ProbeSeries>,
    /// The strips in the shared strip format, as written to `strip-NAME.json/.f64`.
    pub strips: Vec<Strip>,
    /// The final displacements u^N, if asked.
    pub final_u: Option<Dofs>,
    /// The initial displacements (the static state, or zero).
    pub initial_u: Option<Dofs>,
    /// The P–P and S–S profiles at each snapshot with fronts.
    pub profiles: Vec<SectionProfile>,
}

/// Runs `plan` with `opts`.
pub fn run_plan(plan: &Plan, opts: RunOptions<'_>) -> Result<RunResult, RunError> {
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
            set,
            energy_every,
        },
    )
}

struct Job<'p, 'o> {
    plan: &'p Plan,
    opts: RunOptions<'o>,
    set: EffectSet,
    energy_every: Option<usize>,
}

impl WithEffects for Job<'_, '_> {
    type Output = Result<RunResult, RunError>;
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
    if sol.relative_residual.is_nan() || sol.relative_residual > 10.0 * STATIC_TOLERANCE {
        return Err(RunError::StaticSolve {
            iterations: sol.iterations,
            residual: sol.relative_residual,
            tolerance: STATIC_TOLERANCE,
        });
    }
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

fn run_loop<F: RunFx>(job: Job<'_, '_>) -> Result<RunResult, RunError> {
    let Job {
        plan,
        mut opts,
        set,
        energy_every,
    } = job;
    let started = Instant::now();
    let lat = &plan.lattice;
    let (n, dt, steps) = (lat.len(), plan.dt, plan.steps);
    let c_damp = 2.0 * opts.zeta * lat.inertia * plan.omega_spin;
    let dir = opts.out_dir.clone();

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
    let initial_u = opts.keep_final_state.then(|| u0.clone());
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

    let mut energy_rows: Vec<EnergyRow> = Vec::new();
    let mut probes = ProbeRecorder::new(lat, &plan.probes);
    let mut strips: Vec<Strip> = plan.strips.iter().map(|s| strips::start(plan, s)).collect();
    let mut snapshots = SnapshotWriter::new();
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
        if measure {
            let row = sim.energy_row(&sums);
            if !(row.total.is_finite() && row.modified_total.is_finite()) {
                return Err(RunError::NotFinite { t, step });
            }
            if cadence && F::MONITOR {
                energy_rows.push(row);
            }
            if step == src_end {
                e_src = row;
            }
            if step == steps {
                e_end = row;
            }
        }
        // Outputs at t_n: u^n is still the current state until `finish_step`.
        let o_start = Instant::now();
        if probe_now {
            probes.after(step, t, dt, sim.u(), &sim.v);
        }
        for (s, strip) in plan.strips.iter().zip(strips.iter_mut()) {
            if step >= s.start_step && (step - s.start_step) % s.every == 0 {
                strips::record(strip, s, sim.u());
            }
        }
        if let Some(fr) = fronts.as_mut() {
            fr.observe(lat, step, sim.u());
        }
        for (si, snap) in plan
            .snapshots
            .iter()
            .enumerate()
            .filter(|(_, s)| s.step == step)
        {
            if !sim.u().all_finite() {
                return Err(RunError::NotFinite { t, step });
            }
            if let Some(d) = &dir {
                snapshots.write(plan, snap, t, sim.u(), d)?;
            }
            if let Some(fr) = fronts.as_mut()
                && snap.fronts
            {
                fr.at_snapshot(plan, si, t, sim.u(), dir.as_deref())?;
            }
        }
        output_seconds += o_start.elapsed().as_secs_f64();
        sim.finish_step::<F>();
        if step % 64 == 0
            && let Some(p) = opts.progress.as_mut()
        {
            p(&Progress {
                step,
                steps,
                elapsed: started.elapsed().as_secs_f64(),
            });
        }
    }
    let stepping_seconds = (step_started.elapsed().as_secs_f64() - output_seconds).max(1e-9);
    if !sim.is_finite() {
        return Err(RunError::NotFinite {
            t: sim.t(),
            step: steps,
        });
    }

    // Files at the end.
    if let Some(d) = &dir {
        if F::MONITOR {
            energy::write(&d.join("energy.csv"), &energy_rows)?;
        }
        for p in &probes.series {
            p.write(d)?;
        }
        for s in &strips {
            continuumnize_formats::strips::write(d, &s.header.name, s)?;
        }
    }
    let rel = |a: f64, b: f64| if a == 0.0 { 0.0 } else { (b - a) / a.abs() };
    let (p0, s0) = long_wave(&plan.discrete, 0.0);
    let (p90, s90) = long_wave(&plan.discrete, 0.5 * std::f64::consts::PI);
    let wall = started.elapsed().as_secs_f64();
    let (front_list, profiles) =
        fronts.map_or((Vec::new(), Vec::new()), |f| (f.fronts, f.profiles));
    let summary = Summary {
        scene: plan.file.display().to_string(),
        title: plan.scene.title.clone(),
        packing: plan.packing.description().name.clone(),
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
        energy_drift: rel(e_src.total, e_end.total),
        modified_energy_drift: rel(e_src.modified_total, e_end.modified_total),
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
    if let Some(d) = &dir {
        let json = serde_json::to_string_pretty(&summary).expect("the summary serialises");
        continuumnize_formats::output::write_atomic(&d.join("summary.json"), json.as_bytes())?;
    }
    let final_u = opts.keep_final_state.then(|| sim.u().clone());
    Ok(RunResult {
        summary,
        energy: energy_rows,
        probes: probes.series,
        strips,
        final_u,
        initial_u,
        profiles,
    })
}
