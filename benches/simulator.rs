//! Throughput of the RBSM simulator (divan): `cargo bench --bench simulator`.
//!
//! - `full_scene`: the paper's full scene (20.3 m × 13.0 m wall, ≈146 000 bricks of 60 × 30 mm,
//!   vertical input, 2 ms at Δt = 1 µs = 2000 steps), as `continuumnize simulate` runs it
//!   without writing files, with and without the active region; the throughput is in
//!   block-steps (blocks × steps) per second.
//! - `step`: one kernel step on the full wall, whole domain, for each effect set (the cost of
//!   each effect), and the straightforward CSR sparse-matrix step it is compared with.
//! - `supercell`: one kernel step on the same wall (the paper's full scene), whole domain, for
//!   the one-block running bond (the packing's own law) and the running bond declared as a
//!   2-block supercell (`tests/data/running-bond-2.toml`: two kinds of block, the lever-arm
//!   law); the same blocks in the same order, so the ratio is the cost of the general path.
//! - `three_d`: the same wall as a single 3D leaf (`running-bond-wall`, the same bricks, six
//!   DOFs per block) with an out-of-plane (u3) input: the whole scene (2000 steps at Δt = 1 µs,
//!   as `simulate` runs a 3D scene, whole domain) and `STEPS` kernel steps — the 6-DOF
//!   block-step rate, to read beside `full_scene` (active region off) and `step::plain`.
//! - `three_d_cell`: the same wall as a `flemish-wall` (three blocks per cell one brick thick,
//!   the six-DOF lever-arm law, ≈31 000 blocks), `STEPS` kernel steps from the same bump: the
//!   block-step rate of a several-block 3D cell beside `three_d::plain`.
//! - `precursor`: steps of the real scene at t = 0.25 ms, when the numerical precursor ahead of
//!   the front holds thousands of subnormal numbers, with flush-to-zero (the default) and
//!   without; compare with `step::plain` (a smooth bump, no subnormals).
//! - `limits`: the stability limit and fastest in-plane group speed of a cell repeating through
//!   the thickness (the stacked flemish wall, `tests/data/flemish-stack.toml`, 18 DOFs): the
//!   search over its 3D Brillouin zone that planning such a scene runs (`Limits3::of_cell`),
//!   beside its reference route (`Limits3::of_cell_reference`: the whole grid, two solves per
//!   point); each prints the `Limits3` it found.

use continuumnize::packings;
use continuumnize::rbsm::active::ActiveRegion;
use continuumnize::rbsm::effects::{Fx, RunFx};
use continuumnize::rbsm::kernel::StepCoef;
use continuumnize::rbsm::reference::{CsrState, stiffness_csr};
use continuumnize::rbsm::run::{RunOptions, run_plan};
use continuumnize::rbsm::{Dofs, Plan, Simulation, check};
use divan::Bencher;
use divan::counter::ItemsCount;
use std::path::PathBuf;
use std::sync::OnceLock;

fn main() {
    divan::main();
}

fn plan() -> &'static Plan {
    static PLAN: OnceLock<Plan> = OnceLock::new();
    PLAN.get_or_init(|| {
        let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/vertical.toml");
        check::load(&file, &packings::resolve_for_scene, None).unwrap_or_else(|e| panic!("{e}"))
    })
}

/// The paper's scene on the running bond declared as a 2-block supercell.
fn plan_supercell() -> &'static Plan {
    static PLAN: OnceLock<Plan> = OnceLock::new();
    PLAN.get_or_init(|| {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let file = root.join("scenes/vertical.toml");
        let two = root.join("tests/data/running-bond-2.toml");
        let text = std::fs::read_to_string(&file).unwrap().replace(
            "\"running-bond\"",
            &format!("{:?}", two.display().to_string()),
        );
        check::from_str(&text, &file, &packings::resolve_for_scene, None)
            .unwrap_or_else(|e| panic!("{e}"))
    })
}

/// The whole scene (2000 steps): active region on and off.
#[divan::bench(args = [true, false], sample_count = 3, sample_size = 1)]
fn full_scene(bencher: Bencher, active: bool) {
    let p = plan();
    bencher
        .counter(ItemsCount::new(p.lattice.len() * p.steps))
        .bench(|| {
            let r = run_plan(
                p,
                RunOptions {
                    active_region: Some(active),
                    energy_every: Some(0),
                    ..RunOptions::default()
                },
            )
            .unwrap();
            divan::black_box(r.summary.energy_at_end)
        });
}

const STEPS: usize = 20;

/// `STEPS` kernel steps on the whole wall with the effect set `F` (measuring every step if `M`).
fn steps<F: RunFx, const M: bool>(bencher: Bencher, zeta: f64, load: bool) {
    steps_of::<F, M>(plan(), bencher, zeta, load);
}

/// [`steps`] on the wall of plan `p`.
fn steps_of<F: RunFx, const M: bool>(p: &'static Plan, bencher: Bencher, zeta: f64, load: bool) {
    let lat = &p.lattice;
    let coef = StepCoef::new(lat, p.dt, 2.0 * zeta * lat.kinds[0].inertia * p.omega_spin);
    let mut u0 = Dofs::zeros(lat.len());
    // A non-trivial state: a smooth bump.
    for n in 0..lat.len() {
        let r2 = (lat.x[n] - 10.15).powi(2) + (lat.y[n] - 6.5).powi(2);
        u0.u2[n] = 1e-4 * (-r2).exp();
    }
    let load = load.then(|| {
        let mut l = Dofs::zeros(lat.len());
        l.u1.iter_mut().for_each(|v| *v = 1.0);
        l
    });
    let mut sim = Simulation::new(
        lat,
        coef,
        u0,
        load,
        p.sources.clone(),
        ActiveRegion::full(lat),
    );
    bencher
        .counter(ItemsCount::new(lat.len() * STEPS))
        .bench_local(|| {
            for _ in 0..STEPS {
                divan::black_box(sim.advance::<F, M>());
                sim.finish_step::<F>();
            }
        });
}

mod step {
    use super::*;

    /// Plain: no damping, no load, no sources, no monitoring.
    #[divan::bench(sample_count = 10)]
    fn plain(b: Bencher) {
        steps::<Fx<false, false, false, false, false>, false>(b, 0.0, false);
    }

    /// With the prescribed source fix-up (one block).
    #[divan::bench(sample_count = 10)]
    fn sources(b: Bencher) {
        steps::<Fx<false, false, true, false, false>, false>(b, 0.0, false);
    }

    /// With rotational dampers.
    #[divan::bench(sample_count = 10)]
    fn damping(b: Bencher) {
        steps::<Fx<true, false, false, false, false>, false>(b, 0.05, false);
    }

    /// With a held load on every block.
    #[divan::bench(sample_count = 10)]
    fn load(b: Bencher) {
        steps::<Fx<false, true, false, false, false>, false>(b, 0.0, true);
    }

    /// Energy monitoring with dampers: the dissipation summed every step.
    #[divan::bench(sample_count = 10)]
    fn damping_monitored(b: Bencher) {
        steps::<Fx<true, false, false, false, true>, false>(b, 0.05, false);
    }

    /// A measuring step (energy and momentum), as taken at the energy cadence.
    #[divan::bench(sample_count = 10)]
    fn measuring(b: Bencher) {
        steps::<Fx<false, false, false, false, true>, true>(b, 0.0, false);
    }

    /// The straightforward CSR sparse-matrix step (SpMV + update, rayon over rows).
    #[divan::bench(sample_count = 10)]
    fn csr_reference(b: Bencher) {
        let p = plan();
        let k = stiffness_csr(&p.lattice);
        let mut st = CsrState::new(&p.lattice, p.dt);
        for (i, v) in st.u.iter_mut().enumerate() {
            *v = 1e-6 * ((i % 17) as f64 - 8.0);
        }
        b.counter(ItemsCount::new(p.lattice.len() * STEPS))
            .bench_local(|| {
                for _ in 0..STEPS {
                    st.step(&k);
                }
                divan::black_box(st.u[0])
            });
    }
}

mod supercell {
    use super::*;

    type Plain = Fx<false, false, false, false, false>;

    /// The one-block running bond (as `step::plain`).
    #[divan::bench(sample_count = 10)]
    fn one_block(b: Bencher) {
        steps_of::<Plain, false>(plan(), b, 0.0, false);
    }

    /// The running bond as a 2-block supercell, on the same blocks.
    #[divan::bench(sample_count = 10)]
    fn two_block(b: Bencher) {
        let (one, two) = (&plan().lattice, &plan_supercell().lattice);
        assert_eq!((one.len(), one.rows.len()), (two.len(), two.rows.len()));
        steps_of::<Plain, false>(plan_supercell(), b, 0.0, false);
    }
}

/// The paper's scene stepped from rest to t = 0.25 ms (250 steps, sources on), whole domain.
fn precursor_state(flush: bool) -> Simulation<'static> {
    type Sources = Fx<false, false, true, false, false>;
    let p = plan();
    let lat = &p.lattice;
    let mut coef = StepCoef::new(lat, p.dt, 0.0);
    coef.flush_subnormals = flush;
    let mut sim = Simulation::new(
        lat,
        coef,
        Dofs::zeros(lat.len()),
        None,
        p.sources.clone(),
        ActiveRegion::full(lat),
    );
    for _ in 0..250 {
        sim.advance::<Sources, false>();
        sim.finish_step::<Sources>();
    }
    sim
}

mod precursor {
    use super::*;

    fn bench_steps(b: Bencher, flush: bool) {
        type Sources = Fx<false, false, true, false, false>;
        let mut sim = precursor_state(flush);
        let subnormal = sim.u().u2.iter().filter(|x| x.is_subnormal()).count();
        eprintln!("precursor (flush {flush}): {subnormal} subnormal u2 values at t = 0.25 ms");
        b.counter(ItemsCount::new(plan().lattice.len() * STEPS))
            .bench_local(|| {
                for _ in 0..STEPS {
                    divan::black_box(sim.advance::<Sources, false>());
                    sim.finish_step::<Sources>();
                }
            });
    }

    /// Flush-to-zero on (the default).
    #[divan::bench(sample_count = 10)]
    fn flushed(b: Bencher) {
        bench_steps(b, true);
    }

    /// IEEE subnormals (flush-to-zero off).
    #[divan::bench(sample_count = 10)]
    fn ieee(b: Bencher) {
        bench_steps(b, false);
    }
}

/// The paper's wall as a single 3D leaf with a u3 pulse at its centre, 2000 steps.
fn plan3() -> &'static continuumnize::rbsm::three::check::Plan3 {
    use continuumnize::rbsm::check::AnyPlan;
    static PLAN: OnceLock<continuumnize::rbsm::three::check::Plan3> = OnceLock::new();
    PLAN.get_or_init(|| {
        let text = r#"
[packing]
name = "running-bond-wall"
[domain]
width = 20.3
height = 13.0
[time]
duration = 2.0e-3
dt = 1.0e-6
[[source]]
at = [10.15, 6.5]
component = "u3"
amplitude = 0.002
omega = 1.57e4
"#;
        match check::from_str_any(
            text,
            std::path::Path::new("out-of-plane-bench.toml"),
            &packings::resolve_for_scene,
            None,
        ) {
            Ok(AnyPlan::Three(p)) => *p,
            Ok(AnyPlan::Two(_)) => panic!("a 3D packing ran the 2D check"),
            Err(e) => panic!("{e}"),
        }
    })
}

/// A 3D scene text on `packing` over the paper-size wall with a u3 pulse at its centre.
fn wall3_text(packing: &str, dt: f64) -> String {
    format!(
        r#"
[packing]
name = "{packing}"
[domain]
width = 20.3
height = 13.0
[time]
duration = 2.0e-3
dt = {dt}
[[source]]
at = [10.15, 6.5]
component = "u3"
amplitude = 0.002
omega = 1.57e4
"#
    )
}

fn plan3_cell() -> &'static continuumnize::rbsm::three::check::Plan3 {
    use continuumnize::rbsm::check::AnyPlan;
    static PLAN: OnceLock<continuumnize::rbsm::three::check::Plan3> = OnceLock::new();
    PLAN.get_or_init(|| {
        match check::from_str_any(
            &wall3_text("flemish-wall", 1.0e-5),
            std::path::Path::new("flemish-wall-bench.toml"),
            &packings::resolve_for_scene,
            None,
        ) {
            Ok(AnyPlan::Three(p)) => *p,
            Ok(AnyPlan::Two(_)) => panic!("a 3D packing ran the 2D check"),
            Err(e) => panic!("{e}"),
        }
    })
}

mod three_d_cell {
    use super::*;
    use continuumnize::rbsm::three::kernel::StepCoef3;
    use continuumnize::rbsm::three::{Dofs6, Simulation3};

    /// `STEPS` plain kernel steps of the flemish-wall from a smooth out-of-plane bump.
    #[divan::bench(sample_count = 10)]
    fn plain(b: Bencher) {
        let p = plan3_cell();
        let lat = &p.lattice;
        let mut u0 = Dofs6::zeros(lat.len());
        for n in 0..lat.len() {
            let r2 = (lat.x[n] - 10.15).powi(2) + (lat.y[n] - 6.5).powi(2);
            u0.c[2][n] = 1e-4 * (-r2).exp();
        }
        let mut sim = Simulation3::new(lat, StepCoef3::new(lat, p.dt), u0, Vec::new());
        b.counter(ItemsCount::new(lat.len() * STEPS))
            .bench_local(|| {
                for _ in 0..STEPS {
                    divan::black_box(sim.advance::<false>());
                    sim.finish_step();
                }
            });
    }
}

mod three_d {
    use super::*;
    use continuumnize::rbsm::three::kernel::StepCoef3;
    use continuumnize::rbsm::three::{Dofs6, Simulation3};

    /// The whole single-leaf scene (2000 steps, six DOFs per block).
    #[divan::bench(sample_count = 3, sample_size = 1)]
    fn full_scene(bencher: Bencher) {
        let p = plan3();
        bencher
            .counter(ItemsCount::new(p.lattice.len() * p.steps))
            .bench(|| {
                let r = continuumnize::rbsm::three::run::run(p, 0.0, &mut ()).unwrap();
                divan::black_box(r.summary.energy_at_end)
            });
    }

    /// `STEPS` plain kernel steps from a smooth out-of-plane bump (as `step::plain`).
    #[divan::bench(sample_count = 10)]
    fn plain(b: Bencher) {
        let p = plan3();
        let lat = &p.lattice;
        let mut u0 = Dofs6::zeros(lat.len());
        for n in 0..lat.len() {
            let r2 = (lat.x[n] - 10.15).powi(2) + (lat.y[n] - 6.5).powi(2);
            u0.c[2][n] = 1e-4 * (-r2).exp();
        }
        let mut sim = Simulation3::new(lat, StepCoef3::new(lat, p.dt), u0, Vec::new());
        b.counter(ItemsCount::new(lat.len() * STEPS))
            .bench_local(|| {
                for _ in 0..STEPS {
                    divan::black_box(sim.advance::<false>());
                    sim.finish_step();
                }
            });
    }
}

/// The stacked flemish wall (`tests/data/flemish-stack.toml`, interpreted, three blocks per
/// cell repeating through the thickness) on a small two-wythe wall, and its Bloch engine.
fn flemish_stack() -> &'static (
    continuumnize::rbsm::three::Lattice3,
    continuumnize::bond::BondDispersion,
) {
    use continuumnize::rbsm::packing::{half_thicknesses, outlines};
    use continuumnize::rbsm::three::{Boundary3, Extent3, Lattice3};
    use continuumnize::{AnyPacking, Material, packing_file};
    static STACK: OnceLock<(Lattice3, continuumnize::bond::BondDispersion)> = OnceLock::new();
    STACK.get_or_init(|| {
        let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/flemish-stack.toml");
        let Ok(AnyPacking::Cell(p)) = packing_file::load_any(&file) else {
            panic!("flemish-stack.toml is a cell packing file");
        };
        let (params, m) = (p.default_params(), Material::PAPER);
        let cell = p.cell(&params, &m).unwrap_or_else(|e| panic!("{e}"));
        let extent = Extent3::Rect {
            width: 0.9,
            height: 0.45,
            anchor: [0.45, 0.225],
            boundary: Boundary3::default(),
            leaves: 2,
        };
        let lat = Lattice3::from_cell(
            &cell,
            &outlines(&p, &params, &m),
            &half_thicknesses(&p, &params, &m),
            extent,
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert!(lat.through, "the stack repeats through the thickness");
        let disp = continuumnize::bond::BondDispersion::new(cell).unwrap_or_else(|e| panic!("{e}"));
        (lat, disp)
    })
}

mod limits {
    use super::*;
    use continuumnize::rbsm::three::Limits3;

    /// The stability limit and fastest in-plane group speed of the stacked flemish wall: the
    /// search over its 3D Brillouin zone that planning a layered scene runs.
    #[divan::bench(sample_count = 3, sample_size = 1)]
    fn layered_cell(b: Bencher) {
        let (lat, disp) = flemish_stack();
        b.bench(|| {
            let l = Limits3::of_cell(lat, disp).unwrap();
            eprintln!("layered_cell: {l:?}");
            divan::black_box(l)
        });
    }

    /// The same search by [`Limits3::of_cell_reference`] (two solves per point, the full
    /// `solve_at` for the speeds): what `layered_cell` took before it shared one solve.
    #[divan::bench(sample_count = 3, sample_size = 1)]
    fn layered_cell_reference(b: Bencher) {
        let (lat, disp) = flemish_stack();
        b.bench(|| {
            let l = Limits3::of_cell_reference(lat, disp).unwrap();
            eprintln!("layered_cell_reference: {l:?}");
            divan::black_box(l)
        });
    }
}
