//! `summary.json`: what was run, how fast, how well energy was kept, and the fronts.
//!
//! Stable keys (an interface): `blocks`, `steps`, `dt` (s), `wall_seconds`,
//! `block_steps_per_second` (blocks × steps / wall_seconds), `energy_drift` (change of T + U from
//! the end of the sources to the end of the run, net of a held load's work, see [`energy_drift`]),
//! and `fronts` when snapshots asked for them (see [`super::fronts::Front`]). The other keys are
//! documented on the fields.

use super::fronts::Front;
use super::static_solve::StaticSolution;

/// The change of E − W from the end of the sources to the end of the run, relative to the largest
/// of |E_s|, |E_end| and |W| (1): `work` is what held loads did meanwhile (J), so a wall loaded
/// from rest, whose E_s is 0, has a finite drift; 0 when nothing moved.
pub fn energy_drift(e_start: f64, e_end: f64, work: f64) -> f64 {
    let scale = e_start.abs().max(e_end.abs()).max(work.abs());
    if scale == 0.0 {
        0.0
    } else {
        (e_end - e_start - work) / scale
    }
}

/// The terminal's energy line, shared by the 2D and 3D summaries: the drifts (with dampers, the
/// change is mostly what they took, and is named so), net of the held loads' work if any.
/// `dissipated` (J) is named where known.
pub fn energy_text(
    drift: f64,
    modified: f64,
    zeta: f64,
    held_work: Option<f64>,
    dissipated: Option<f64>,
) -> String {
    let net = held_work.map_or(String::new(), |w| {
        format!(", net of the {w:.3e} J the held loads did")
    });
    if zeta > 0.0 {
        let taken = dissipated.map_or(String::new(), |d| format!("{d:.3e} J "));
        format!(
            "energy change after the sources: {drift:.3e} (T + U), {modified:.3e} (modified energy){net}: with dampers (ζ = {zeta}) this is mostly the {taken}energy they dissipated, not integration drift\n"
        )
    } else {
        format!(
            "energy drift after the sources: {drift:.3e} (T + U), {modified:.3e} (modified energy){net}\n"
        )
    }
}

/// Long-wave velocities on the axes, m/s.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct AxisVelocities {
    /// p at 0°.
    pub p_0: f64,
    /// s at 0°.
    pub s_0: f64,
    /// p at 90°.
    pub p_90: f64,
    /// s at 90°.
    pub s_90: f64,
}

/// The summary of one run.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Summary {
    /// The scene file.
    pub scene: String,
    /// Its title.
    pub title: Option<String>,
    /// The packing's name.
    pub packing: String,
    /// Number of blocks.
    pub blocks: usize,
    /// Number of rows of blocks.
    pub rows: usize,
    /// Number of time steps.
    pub steps: usize,
    /// Time step, s.
    pub dt: f64,
    /// Simulated time, s.
    pub duration: f64,
    /// Wall time of the whole run (static solve, stepping, outputs), s.
    pub wall_seconds: f64,
    /// Wall time of the time stepping alone, s.
    pub stepping_seconds: f64,
    /// blocks × steps / wall_seconds.
    pub block_steps_per_second: f64,
    /// blocks × steps / stepping_seconds.
    pub stepping_block_steps_per_second: f64,
    /// Block updates actually done (less than blocks × steps with the active region).
    pub updated_block_steps: u64,
    /// Threads used.
    pub threads: usize,
    /// Effects the kernel was compiled for.
    pub effects: Vec<&'static str>,
    /// [`energy_drift`] of E = T + U, E_s at the end of the sources (t = 0 without any).
    pub energy_drift: f64,
    /// The same for the modified energy (conserved exactly by Verlet, see energy.csv).
    pub modified_energy_drift: f64,
    /// Work of the held loads from the end of the sources to the end, J (with a held load).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub held_load_work: Option<f64>,
    /// Time the sources end, s.
    pub sources_end: f64,
    /// T + U when the sources end, J.
    pub energy_at_sources_end: f64,
    /// T + U at the end, J.
    pub energy_at_end: f64,
    /// Work of the sources, J (when energy is monitored).
    pub work: Option<f64>,
    /// Highest lattice frequency (ISC maximum over the Brillouin zone), rad/s.
    pub omega_max: f64,
    /// Stability limit 2/ω_max, s.
    pub dt_limit: f64,
    /// Largest ISC group velocity, m/s.
    pub max_group_velocity: f64,
    /// Spin frequency (Eq. 8), rad/s.
    pub omega_spin: f64,
    /// Damping ratio ζ.
    pub zeta: f64,
    /// C̄33 = 2ζ I33 ω_spin, N·m·s.
    pub damping_coefficient: f64,
    /// Long-wave velocities on the axes, m/s.
    pub long_wave: AxisVelocities,
    /// The static solve, when a load starts from its static state.
    pub static_solve: Option<StaticSolution>,
    /// Measured and predicted fronts, per snapshot and section.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fronts: Option<Vec<Front>>,
}

impl Summary {
    /// The energy line of [`Summary::text`]: without dampers the relative change of the energy
    /// after the sources is the integrator's drift; with dampers it is mostly the energy they
    /// dissipated, and is named so (the `energy_drift` key is the same number either way).
    pub fn energy_line(&self) -> String {
        energy_text(
            self.energy_drift,
            self.modified_energy_drift,
            self.zeta,
            self.held_load_work,
            None,
        )
    }

    /// A few lines for the terminal.
    pub fn text(&self) -> String {
        let mut s = format!(
            "{} blocks, {} steps of {:e} s ({:.6} ms simulated)\nwall time {:.3} s (stepping {:.3} s): {:.3e} block-steps/s ({:.3e} while stepping), {} thread(s)\n",
            self.blocks,
            self.steps,
            self.dt,
            self.duration * 1e3,
            self.wall_seconds,
            self.stepping_seconds,
            self.block_steps_per_second,
            self.stepping_block_steps_per_second,
            self.threads,
        );
        s += &self.energy_line();
        if let Some(st) = &self.static_solve {
            s += &st.text();
        }
        if let Some(fr) = &self.fronts {
            for f in fr {
                let m = f.measured.map_or("-".to_string(), |m| format!("{m:.4} m"));
                let e = f
                    .relative_error
                    .map_or("-".to_string(), |e| format!("{:+.2} %", 100.0 * e));
                s += &format!(
                    "front t = {:.4e} s {} {:>5}° {}-wave ({}): predicted {:.4} m, measured {} ({})\n",
                    f.time, f.section, f.angle_deg, f.wave, f.component, f.predicted, m, e
                );
            }
        }
        s
    }
}
