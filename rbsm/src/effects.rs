//! The effects a scene calls for, as types: the step kernel and the run loop are generic over
//! them, so each scene runs code compiled for exactly its set of effects, chosen once per run
//! ([`dispatch`]), and pays nothing for what it does not ask for.
//!
//! - `DAMP`: rotational dampers −C̄33 θ̇3 (Eqs. 11–12), integrated implicitly (midpoint) in the
//!   kick: ω⁺ = [(1 − β) ω⁻ + Δt τ/I] / (1 + β), β = C̄33 Δt / (2 I33).
//! - `LOAD`: a held external load added to every block's force.
//! - `SOURCES`: prescribed DOFs (Eq. 10 pulses) fixed up after each step.
//! - `ACTIVE`: the active region — only blocks the fastest wave can have reached are updated.
//! - `MONITOR`: energy bookkeeping; with `DAMP` it adds the damper's dissipation every step.
//!
//! The kernel itself sees [`KernelFx`] (damping, load, dissipation); measuring steps (energy,
//! momentum) are a second const parameter of the kernel, chosen per step, never per block.

/// What the step kernel is compiled for.
pub trait KernelFx: Send + Sync + 'static {
    /// Rotational dampers.
    const DAMP: bool;
    /// A held external load.
    const LOAD: bool;
    /// Sum the dampers' dissipation every step.
    const DISS: bool;
}

/// What the whole run loop is compiled for.
pub trait RunFx: KernelFx {
    /// Prescribed sources.
    const SOURCES: bool;
    /// Active region.
    const ACTIVE: bool;
    /// Energy and work bookkeeping.
    const MONITOR: bool;
}

/// An effect set: damping, load, sources, active region, monitoring.
#[derive(Clone, Copy, Debug, Default)]
pub struct Fx<
    const DAMP: bool,
    const LOAD: bool,
    const SOURCES: bool,
    const ACTIVE: bool,
    const MONITOR: bool,
>;

impl<const D: bool, const L: bool, const S: bool, const A: bool, const M: bool> KernelFx
    for Fx<D, L, S, A, M>
{
    const DAMP: bool = D;
    const LOAD: bool = L;
    const DISS: bool = D && M;
}

impl<const D: bool, const L: bool, const S: bool, const A: bool, const M: bool> RunFx
    for Fx<D, L, S, A, M>
{
    const SOURCES: bool = S;
    const ACTIVE: bool = A;
    const MONITOR: bool = M;
}

/// The effects a run asks for, as run-time values (turned into a type by [`dispatch`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct EffectSet {
    /// Rotational dampers (ζ > 0).
    pub damping: bool,
    /// A held load.
    pub load: bool,
    /// Prescribed sources.
    pub sources: bool,
    /// Active region.
    pub active: bool,
    /// Energy monitoring.
    pub monitor: bool,
}

impl EffectSet {
    /// Names of the effects that are on, for the summary.
    pub fn names(&self) -> Vec<&'static str> {
        [
            (self.damping, "damping"),
            (self.load, "load"),
            (self.sources, "sources"),
            (self.active, "active-region"),
            (self.monitor, "energy"),
        ]
        .iter()
        .filter(|(on, _)| *on)
        .map(|(_, n)| *n)
        .collect()
    }
}

/// Something to run with an effect type chosen at compile time.
pub trait WithEffects {
    /// The result.
    type Output;
    /// Runs with the effect set `F`.
    fn run<F: RunFx>(self) -> Self::Output;
}

macro_rules! dispatch_bools {
    ($job:expr, [$($done:tt),*]) => {
        $job.run::<Fx<$($done),*>>()
    };
    ($job:expr, [$($done:tt),*], $b:expr $(, $rest:expr)*) => {
        if $b {
            dispatch_bools!($job, [$($done,)* true] $(, $rest)*)
        } else {
            dispatch_bools!($job, [$($done,)* false] $(, $rest)*)
        }
    };
}

/// Runs `job` with the effect type matching `set` (one branch per run, 32 instantiations).
pub fn dispatch<J: WithEffects>(set: EffectSet, job: J) -> J::Output {
    dispatch_bools!(
        job,
        [],
        set.damping,
        set.load,
        set.sources,
        set.active,
        set.monitor
    )
}
