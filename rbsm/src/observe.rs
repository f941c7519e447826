//! What a run tells the outside: the events of a run (start, output steps, probe and strip
//! samples, energy rows, snapshots due, fronts measured, progress, end), delivered to an
//! [`Observer`]. The simulator writes nothing itself; file recorders (in `continuumnize-report`),
//! the in-memory [`Collector`](crate::collect::Collector) and user code are observers.
//!
//! Observers are called only at output steps (a probe, strip, snapshot or energy sample due,
//! a step the observer asked for with [`Observer::step_every`], or progress every
//! [`PROGRESS_EVERY`] steps), through one `dyn` call each, never from the kernel: a step
//! without output costs nothing more than before.
//!
//! Every method returns `Result<(), ObserverError>`: an error (a file that cannot be written)
//! stops the run, which returns [`RunError::Observer`](crate::RunError::Observer).

use crate::check::{Plan, PlannedProbe, PlannedSnapshot, PlannedStrip};
use crate::effects::EffectSet;
use crate::fields::Dofs;
use crate::fronts::{Front, SectionProfile};
use crate::integrator::EnergyRow;
use crate::lattice::Lattice;
use crate::summary::Summary;

/// Why an observer stopped a run: any error, boxed (a recorder's file error, a user's own).
pub type ObserverError = Box<dyn std::error::Error + Send + Sync>;

/// Steps between two progress reports.
pub const PROGRESS_EVERY: usize = 64;

/// Progress of a run, reported every [`PROGRESS_EVERY`] steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Steps done.
    pub step: usize,
    /// Steps in all.
    pub steps: usize,
    /// Seconds since the run started.
    pub elapsed: f64,
}

/// The run is about to step: its plan and initial state.
pub struct RunStart<'a> {
    /// The checked scene.
    pub plan: &'a Plan,
    /// The damping ratio ζ of this run.
    pub zeta: f64,
    /// The effects the run loop is compiled for.
    pub effects: EffectSet,
    /// Cadence of the energy rows, steps (`None`: no energy record).
    pub energy_every: Option<usize>,
    /// The initial displacements u^0 (the static state, or zero), m and rad.
    pub initial_u: &'a Dofs,
}

/// The state at an output step n, before the step is finished.
pub struct StepView<'a> {
    /// Step index n.
    pub step: usize,
    /// Time t_n, s.
    pub t: f64,
    /// The lattice (block positions, sizes, rows).
    pub lattice: &'a Lattice,
    /// Displacements u^n, m and rad.
    pub u: &'a Dofs,
    /// Half-step velocities v^{n+½}, m/s and rad/s.
    pub v: &'a Dofs,
}

/// One probe sample at t_n.
pub struct ProbeSample<'a> {
    /// The probe's index in [`Plan::probes`].
    pub index: usize,
    /// The probe.
    pub probe: &'a PlannedProbe,
    /// Time t_n, s.
    pub t: f64,
    /// (u1, u2, θ3) of the probe's block, m and rad.
    pub u: [f64; 3],
    /// (v1, v2, ω3) = (v^{n−½} + v^{n+½})/2, m/s and rad/s.
    pub v: [f64; 3],
    /// (a1, a2, α3) = (v^{n+½} − v^{n−½})/Δt, m/s² and rad/s².
    pub a: [f64; 3],
}

/// A strip is due at t_n.
pub struct StripSample<'a> {
    /// The strip's index in [`Plan::strips`].
    pub index: usize,
    /// The strip (its blocks, in order).
    pub strip: &'a PlannedStrip,
    /// Step index n.
    pub step: usize,
    /// Time t_n, s.
    pub t: f64,
    /// Displacements u^n of every block, m and rad.
    pub u: &'a Dofs,
}

/// A snapshot is due at t_n (the field is finite).
pub struct SnapshotDue<'a> {
    /// The snapshot's index in [`Plan::snapshots`].
    pub index: usize,
    /// The snapshot (field, raster, fronts).
    pub snapshot: &'a PlannedSnapshot,
    /// Time t_n, s.
    pub t: f64,
    /// Displacements u^n, m and rad.
    pub u: &'a Dofs,
}

/// Fronts were measured at a snapshot.
pub struct FrontsMeasured<'a> {
    /// The snapshot's index in [`Plan::snapshots`].
    pub index: usize,
    /// Time, s.
    pub t: f64,
    /// The P–P and S–S profiles at `t`.
    pub profiles: &'a [SectionProfile],
    /// The fronts measured at `t`.
    pub fronts: &'a [Front],
}

/// The run is over.
pub struct RunEnd<'a> {
    /// Its summary.
    pub summary: &'a Summary,
    /// The final displacements u^N, m and rad.
    pub u: &'a Dofs,
}

/// Receives the events of a run; every method does nothing by default.
pub trait Observer {
    /// Cadence (steps) at which [`Observer::step`] must at least be called; `None` (the
    /// default): only at the steps other outputs are due. A combination of observers is called
    /// at the greatest common divisor of their cadences, so check [`StepView::step`].
    fn step_every(&self) -> Option<usize> {
        None
    }
    /// Before the first step.
    fn start(&mut self, _run: &RunStart<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
    /// At each output step, after its samples and snapshots.
    fn step(&mut self, _step: &StepView<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
    /// A probe sample, at the probe's cadence.
    fn probe(&mut self, _sample: &ProbeSample<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
    /// A strip sample, at the strip's cadence.
    fn strip(&mut self, _sample: &StripSample<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
    /// An energy row, at the energy cadence (when energy is monitored).
    fn energy(&mut self, _row: &EnergyRow) -> Result<(), ObserverError> {
        Ok(())
    }
    /// A snapshot is due.
    fn snapshot(&mut self, _snapshot: &SnapshotDue<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
    /// Fronts were measured at a snapshot (right after its [`Observer::snapshot`]).
    fn fronts(&mut self, _fronts: &FrontsMeasured<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
    /// Every [`PROGRESS_EVERY`] steps.
    fn progress(&mut self, _progress: &Progress) -> Result<(), ObserverError> {
        Ok(())
    }
    /// After the last step, with the summary (not called when the run fails).
    fn end(&mut self, _end: &RunEnd<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
}

/// Observes nothing.
impl Observer for () {}

/// A progress callback as an observer.
pub struct OnProgress<F>(pub F);

impl<F: FnMut(&Progress)> Observer for OnProgress<F> {
    fn progress(&mut self, p: &Progress) -> Result<(), ObserverError> {
        (self.0)(p);
        Ok(())
    }
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// The cadence at which every one of `cadences` is served.
pub fn combined_cadence(cadences: impl IntoIterator<Item = Option<usize>>) -> Option<usize> {
    cadences
        .into_iter()
        .flatten()
        .filter(|&e| e > 0)
        .reduce(gcd)
}

macro_rules! forward {
    ($($method:ident: $arg:ty),* $(,)?) => {
        $(fn $method(&mut self, e: $arg) -> Result<(), ObserverError> {
            (**self).$method(e)
        })*
    };
}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn step_every(&self) -> Option<usize> {
        (**self).step_every()
    }
    forward!(start: &RunStart<'_>, step: &StepView<'_>, probe: &ProbeSample<'_>,
        strip: &StripSample<'_>, energy: &EnergyRow, snapshot: &SnapshotDue<'_>,
        fronts: &FrontsMeasured<'_>, progress: &Progress, end: &RunEnd<'_>);
}

impl<O: Observer + ?Sized> Observer for Box<O> {
    fn step_every(&self) -> Option<usize> {
        (**self).step_every()
    }
    forward!(start: &RunStart<'_>, step: &StepView<'_>, probe: &ProbeSample<'_>,
        strip: &StripSample<'_>, energy: &EnergyRow, snapshot: &SnapshotDue<'_>,
        fronts: &FrontsMeasured<'_>, progress: &Progress, end: &RunEnd<'_>);
}

macro_rules! fan_out {
    ($($method:ident: $arg:ty),* $(,)?) => {
        $(fn $method(&mut self, e: $arg) -> Result<(), ObserverError> {
            self.iter_mut().try_for_each(|o| o.$method(e))
        })*
    };
}

/// Every observer in turn, in order; the first error stops the run.
impl<O: Observer> Observer for Vec<O> {
    fn step_every(&self) -> Option<usize> {
        combined_cadence(self.iter().map(|o| o.step_every()))
    }
    fan_out!(start: &RunStart<'_>, step: &StepView<'_>, probe: &ProbeSample<'_>,
        strip: &StripSample<'_>, energy: &EnergyRow, snapshot: &SnapshotDue<'_>,
        fronts: &FrontsMeasured<'_>, progress: &Progress, end: &RunEnd<'_>);
}

macro_rules! tuple {
    ($($name:ident $idx:tt),+) => {
        /// Every observer in turn, in order; the first error stops the run.
        impl<$($name: Observer),+> Observer for ($($name,)+) {
            fn step_every(&self) -> Option<usize> {
                combined_cadence([$(self.$idx.step_every()),+])
            }
            tuple!(@methods [$($idx),+] start: &RunStart<'_>, step: &StepView<'_>,
                probe: &ProbeSample<'_>, strip: &StripSample<'_>, energy: &EnergyRow,
                snapshot: &SnapshotDue<'_>, fronts: &FrontsMeasured<'_>, progress: &Progress,
                end: &RunEnd<'_>);
        }
    };
    (@methods $idx:tt $($method:ident: $arg:ty),*) => {
        $(tuple!(@one $idx $method $arg);)*
    };
    (@one [$($idx:tt),+] $method:ident $arg:ty) => {
        fn $method(&mut self, e: $arg) -> Result<(), ObserverError> {
            $(self.$idx.$method(e)?;)+
            Ok(())
        }
    };
}

tuple!(A 0, B 1);
tuple!(A 0, B 1, C 2);
tuple!(A 0, B 1, C 2, D 3);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cadences_combine_by_gcd() {
        assert_eq!(combined_cadence([None, None]), None);
        assert_eq!(combined_cadence([Some(10), None]), Some(10));
        assert_eq!(combined_cadence([Some(10), Some(15)]), Some(5));
        assert_eq!(combined_cadence([Some(0), Some(4)]), Some(4));
    }
}
