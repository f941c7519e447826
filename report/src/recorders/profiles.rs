//! `profile-P-P-<t>ms.png/.csv` and `profile-S-S-…`: the sections through the source at each
//! snapshot that measures fronts (Figs. 5–6), with the predicted front positions. The fronts
//! themselves are measured by [`continuumnize_rbsm::fronts`] and go into `summary.json`.

use super::snapshot::time_label;
use crate::plot::{BLUE, LinePlot, LineStyle, P_COLOR, PlotError, Series, line_plot};
use continuumnize_formats::output::{Csv, OutputError};
use continuumnize_rbsm::check::Plan;
use continuumnize_rbsm::fronts::{Profile, predicted_positions};
use continuumnize_rbsm::observe::{FrontsMeasured, Observer, ObserverError};
use continuumnize_runtime::label::Label;
use std::path::{Path, PathBuf};

/// Plots a section's profile near the predicted front (Figs. 5–6): the component against the
/// distance from the source, with the predicted front positions as vertical lines.
pub fn plot_profile(
    path: &Path,
    title: &str,
    p: &Profile,
    component: &str,
    predicted: &[f64],
) -> Result<(), PlotError> {
    let pts: Vec<(f64, f64)> = p.s.iter().zip(&p.value).map(|(s, v)| (*s, *v)).collect();
    let amax = p
        .value
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(1e-300);
    let mut series = vec![Series::new(component, BLUE, LineStyle::Solid, pts)];
    for (i, &x) in predicted.iter().enumerate() {
        series.push(Series::new(
            if i == 0 { "predicted front" } else { "" },
            P_COLOR,
            LineStyle::Dashed,
            vec![(x, -amax), (x, amax)],
        ));
    }
    line_plot(
        path,
        &LinePlot {
            title: title.to_string(),
            x_label: "distance from the source (m)".into(),
            y_label: format!("{component} (m)"),
            series,
            ..LinePlot::default()
        },
    )
}

/// A profile as CSV: `s,VALUE` (distance from the source, m; the component, m).
pub fn profile_csv(p: &Profile, component: &str) -> Result<Csv, OutputError> {
    let mut csv = Csv::new(&["s", component]);
    for (s, v) in p.s.iter().zip(&p.value) {
        csv.push([*s, *v])?;
    }
    Ok(csv)
}

/// Writes the section profiles of a run of `plan` into a directory as fronts are measured.
pub struct ProfileRecorder<'p> {
    plan: &'p Plan,
    dir: PathBuf,
}

impl<'p> ProfileRecorder<'p> {
    /// A recorder for runs of `plan`, writing into `dir`.
    pub fn new(plan: &'p Plan, dir: &Path) -> Self {
        ProfileRecorder {
            plan,
            dir: dir.to_path_buf(),
        }
    }
}

impl Observer for ProfileRecorder<'_> {
    fn fronts(&mut self, f: &FrontsMeasured<'_>) -> Result<(), ObserverError> {
        let t = f.t;
        for sp in f.profiles {
            let spec = &sp.spec;
            let predicted = predicted_positions(&self.plan.packing, spec, t);
            let comp = if spec.component == 0 { "u1" } else { "u2" };
            let wave = if spec.wave == Label::P { "p" } else { "s" };
            let title = format!(
                "{} section at t = {:.3} ms ({wave} wave, {comp})",
                spec.name,
                t * 1e3
            );
            let stem = format!("profile-{}-{}", spec.name, time_label(t));
            plot_profile(
                &self.dir.join(format!("{stem}.png")),
                &title,
                &sp.profile,
                comp,
                &predicted,
            )?;
            profile_csv(&sp.profile, comp)?.write(&self.dir.join(format!("{stem}.csv")))?;
        }
        Ok(())
    }
}
