//! What a run will cost before it starts: memory (bytes per block × blocks, plus the recorded
//! series) and time (block-steps ÷ an assumed rate), and the memory available on this machine.
//! The scene check refuses a domain whose blocks will not fit in memory before the lattice is
//! allocated (see [`super::build::build`]).

/// Memory of the run state per block, bytes: 89 B/block measured (peak RSS) on an 8 M-block wave
/// scene, rounded up.
pub const BYTES_PER_BLOCK: f64 = 100.0;
/// Extra memory per block when the static state is solved first (conjugate gradient on the
/// stiffness matrix): about 200 B/block in total measured on a 0.33 M-block wall.
pub const STATIC_BYTES_PER_BLOCK: f64 = 150.0;
/// Assumed speed of the time loop, block-steps per second: a conservative figure, a quarter of
/// the benchmarked whole-wall rate (208 M block-steps/s on 146 137 blocks, README "Speed") and
/// about the rate of the 165-block stone wall, where per-step overheads dominate. The run's
/// measured rate replaces it as soon as the run has stepped for a quarter second.
pub const ASSUMED_RATE: f64 = 5.0e7;
/// Assumed speed of the six-DOF (3D) time loop, block-steps per second: a quarter of the
/// benchmarked plain step of the paper-size single leaf (40 M, README "In three dimensions"),
/// half that of the flemish-wall cell (20 M). As in 2D, the measured rate replaces it.
pub const ASSUMED_RATE_3D: f64 = 1.0e7;

/// A run's estimated cost.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Blocks (exact once the lattice is built; from the domain's area before).
    pub blocks: f64,
    /// Peak memory, bytes.
    pub bytes: f64,
    /// Run time of one run (one ζ) at [`Estimate::rate`], s.
    pub seconds: f64,
    /// The assumed rate, block-steps/s ([`ASSUMED_RATE`] or [`ASSUMED_RATE_3D`]).
    pub rate: f64,
}

impl Estimate {
    /// The cost of `blocks` blocks over `steps` steps; `static_solve` when the static state is
    /// solved first; `samples` the number of recorded values (probes, energy) kept in memory.
    pub fn new(blocks: f64, steps: usize, static_solve: bool, samples: f64) -> Self {
        let per_block = BYTES_PER_BLOCK
            + if static_solve {
                STATIC_BYTES_PER_BLOCK
            } else {
                0.0
            };
        Estimate {
            blocks,
            bytes: blocks * per_block + 8.0 * samples,
            seconds: blocks * steps as f64 / ASSUMED_RATE,
            rate: ASSUMED_RATE,
        }
    }

    /// The cost of a six-DOF run of `blocks` blocks over `steps` steps, its memory `bytes`.
    pub fn three(blocks: f64, steps: usize, bytes: f64) -> Self {
        Estimate {
            blocks,
            bytes,
            seconds: blocks * steps as f64 / ASSUMED_RATE_3D,
            rate: ASSUMED_RATE_3D,
        }
    }

    /// One line for stderr: blocks, memory, time.
    pub fn text(&self) -> String {
        format!(
            "estimate: {} blocks, {}",
            self.blocks.round(),
            self.cost_text()
        )
    }

    /// Memory and time, as [`Estimate::text`] words them after the blocks.
    pub fn cost_text(&self) -> String {
        format!(
            "about {} of memory, about {} per run (at an assumed {:.0e} block-steps/s)",
            bytes(self.bytes),
            duration(self.seconds),
            self.rate
        )
    }
}

/// Memory available to a new process, bytes (`MemAvailable` of /proc/meminfo on Linux; `None`
/// where that is not known).
pub fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// Bytes as `12.3 MB`, `4.1 GB` (powers of 1000).
pub fn bytes(b: f64) -> String {
    let (v, unit) = if b >= 1e12 {
        (b / 1e12, "TB")
    } else if b >= 1e9 {
        (b / 1e9, "GB")
    } else if b >= 1e6 {
        (b / 1e6, "MB")
    } else {
        (b / 1e3, "kB")
    };
    format!("{v:.1} {unit}")
}

/// Seconds as `0.4 s`, `42 s`, `3.5 min`, `2.1 h`, `4.0 days`.
pub fn duration(s: f64) -> String {
    if s < 10.0 {
        format!("{s:.1} s")
    } else if s < 90.0 {
        format!("{s:.0} s")
    } else if s < 5400.0 {
        format!("{:.1} min", s / 60.0)
    } else if s < 172_800.0 {
        format!("{:.1} h", s / 3600.0)
    } else {
        format!("{:.1} days", s / 86_400.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units() {
        assert_eq!(bytes(4.1e9), "4.1 GB");
        assert_eq!(duration(176_930.0), "2.0 days");
        assert_eq!(duration(30.0), "30 s");
        let e = Estimate::new(1e6, 1000, false, 0.0);
        assert_eq!((e.bytes, e.seconds), (1e8, 20.0));
        assert_eq!(
            e.text(),
            "estimate: 1000000 blocks, about 100.0 MB of memory, about 20 s per run (at an assumed 5e7 block-steps/s)"
        );
        assert_eq!(Estimate::three(1e6, 1000, 1e8).seconds, 100.0);
    }
}
