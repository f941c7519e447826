//! `energy.csv`: `t,kinetic,potential,total,work,modified_total,dissipated,px,py,lz`.
//!
//! - `kinetic` T(v^n) with v^n = (v^{n−½} + v^{n+½})/2, `potential` U(u^n), `total` = T + U (J);
//! - `work`: work done on the lattice by prescribed sources and held loads up to t (J), by the
//!   trapezoidal rule that velocity Verlet obeys exactly;
//! - `modified_total`: ½ v^{n+½}·M v^{n−½} + U(u^n) = T − (Δt²/8) a·M a + U (J), the energy
//!   velocity Verlet conserves exactly for this linear lattice; `modified_total + dissipated −
//!   work` is constant to round-off;
//! - `dissipated`: energy removed by the rotational dampers up to t (J);
//! - `px`, `py` linear momentum (N·s), `lz` angular momentum about the domain origin (kg·m²/s).

use continuumnize_formats::output::{CsvRows, OutputError};
use continuumnize_rbsm::EnergyRow;
use continuumnize_rbsm::observe::{Observer, ObserverError, RunEnd, RunStart};
use std::path::{Path, PathBuf};

/// The rows as a CSV table (the columns are [`EnergyRow`]'s fields).
pub fn table(rows: &[EnergyRow]) -> Result<CsvRows<EnergyRow>, OutputError> {
    CsvRows::from_rows(rows.iter().copied())
}

/// Writes `energy.csv` atomically.
pub fn write(path: &Path, rows: &[EnergyRow]) -> Result<(), OutputError> {
    table(rows)?.write(path)
}

/// Writes `energy.csv` into its directory at the end of a run that monitors energy.
pub struct EnergyRecorder {
    dir: PathBuf,
    monitored: bool,
    rows: Vec<EnergyRow>,
}

impl EnergyRecorder {
    /// A recorder writing into `dir`.
    pub fn new(dir: &Path) -> Self {
        EnergyRecorder {
            dir: dir.to_path_buf(),
            monitored: false,
            rows: Vec::new(),
        }
    }
}

impl Observer for EnergyRecorder {
    fn start(&mut self, run: &RunStart<'_>) -> Result<(), ObserverError> {
        self.monitored = run.energy_every.is_some();
        self.rows.clear();
        Ok(())
    }

    fn energy(&mut self, row: &EnergyRow) -> Result<(), ObserverError> {
        self.rows.push(*row);
        Ok(())
    }

    fn end(&mut self, _: &RunEnd<'_>) -> Result<(), ObserverError> {
        if self.monitored {
            write(&self.dir.join("energy.csv"), &self.rows)?;
        }
        Ok(())
    }
}
