//! Probes: the displacement (m, rad) of a block at t_n, its velocity (m/s, rad/s)
//! v^n = (v^{n−½} + v^{n+½})/2 and acceleration (m/s², rad/s²) (v^{n+½} − v^{n−½})/Δt, exactly
//! the integrator's, sampled at each probe's cadence.

use crate::check::PlannedProbe;
use crate::fields::Dofs;
use crate::observe::ProbeSample;

/// A probe's time series.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ProbeSeries {
    /// Name.
    pub name: String,
    /// Block centroid, m.
    pub at: [f64; 2],
    /// Times, s.
    pub t: Vec<f64>,
    /// (u1, u2, θ3) per sample.
    pub u: Vec<[f64; 3]>,
    /// (v1, v2, ω3) per sample.
    pub v: Vec<[f64; 3]>,
    /// (a1, a2, α3) per sample.
    pub a: Vec<[f64; 3]>,
}

impl ProbeSeries {
    /// An empty series for every probe of `plan`, named and placed at its block's centroid.
    pub fn empty_for(plan: &crate::Plan) -> Vec<ProbeSeries> {
        let lat = &plan.lattice;
        plan.probes
            .iter()
            .map(|p| ProbeSeries {
                name: p.name.clone(),
                at: [lat.x[p.block], lat.y[p.block]],
                ..Default::default()
            })
            .collect()
    }

    /// Appends one sample.
    pub fn push(&mut self, s: &ProbeSample<'_>) {
        self.t.push(s.t);
        self.u.push(s.u);
        self.v.push(s.v);
        self.a.push(s.a);
    }
}

/// Samples every probe at its cadence: the half-step velocity before the step is kept so that
/// velocity and acceleration at t_n come out exactly as the integrator has them.
pub struct ProbeSampler<'p> {
    probes: &'p [PlannedProbe],
    v_old: Vec<[f64; 3]>,
}

impl<'p> ProbeSampler<'p> {
    /// A sampler for `probes`.
    pub fn new(probes: &'p [PlannedProbe]) -> Self {
        ProbeSampler {
            probes,
            v_old: vec![[0.0; 3]; probes.len()],
        }
    }

    /// Whether any probe records at `step`.
    pub fn due(&self, step: usize) -> bool {
        self.probes.iter().any(|p| step.is_multiple_of(p.every))
    }

    /// Before step `step`: keeps v^{n−½} of the probes due.
    pub fn before(&mut self, step: usize, v: &Dofs) {
        for (k, p) in self.probes.iter().enumerate() {
            if step.is_multiple_of(p.every) {
                self.v_old[k] = [v.u1[p.block], v.u2[p.block], v.th[p.block]];
            }
        }
    }

    /// After step `step`: calls `emit` with the sample (u^n, v^n, a^n from `u` = u^n and
    /// `v` = v^{n+½}) of every probe due, in the order of the plan.
    pub fn after<E>(
        &self,
        step: usize,
        t: f64,
        dt: f64,
        u: &Dofs,
        v: &Dofs,
        mut emit: impl FnMut(&ProbeSample<'_>) -> Result<(), E>,
    ) -> Result<(), E> {
        for (k, p) in self.probes.iter().enumerate() {
            if !step.is_multiple_of(p.every) {
                continue;
            }
            let b = p.block;
            let (vo, vn) = (self.v_old[k], [v.u1[b], v.u2[b], v.th[b]]);
            emit(&ProbeSample {
                index: k,
                probe: p,
                t,
                u: [u.u1[b], u.u2[b], u.th[b]],
                v: std::array::from_fn(|c| 0.5 * (vo[c] + vn[c])),
                a: std::array::from_fn(|c| (vn[c] - vo[c]) / dt),
            })?;
        }
        Ok(())
    }
}
