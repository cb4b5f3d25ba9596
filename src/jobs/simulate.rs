//! Flying a scene's plan in closed loop and writing its time series.

use std::path::PathBuf;

use super::error::JobError;
use super::files::{check_writable, write_atomic};
use super::plan::PlanJob;
use super::progress::{Progress, Stage};
use crate::report;
use crate::scene::Scene;
use crate::sim::closed_loop::{pulse_cost, simulate};

/// `pivot simulate`: the CSV and/or the JSON of the flight, written atomically; the summary
/// text comes back. `--csv` alone streams (one sample held at a time).
#[derive(Clone, Debug, Default)]
pub struct SimulateJob {
    pub csv: Option<PathBuf>,
    pub json: Option<PathBuf>,
}

impl SimulateJob {
    /// The files to write can be written: checked before any work.
    pub fn check(&self) -> Result<(), JobError> {
        for p in self.csv.iter().chain(self.json.iter()) {
            check_writable(p)?;
        }
        Ok(())
    }

    pub fn run(&self, scene: &Scene, progress: &dyn Progress) -> Result<String, JobError> {
        self.check()?;
        if self.json.is_some() || self.csv.is_none() {
            scene.check_kept_samples()?;
        }
        let plan = PlanJob.run(scene, progress)?;
        progress.begin(Stage::Simulating, Some(plan.rotations.len() as u64));
        let options = scene.simulation_options();
        let text = match (&self.csv, &self.json) {
            (Some(path), None) => {
                let mut run = None;
                write_atomic(path, |w| {
                    let tick = &mut |_| progress.advance(1);
                    run = Some(report::stream_simulation_csv(&plan, &options, tick, w)?);
                    Ok(())
                })?;
                run.map(|mut r| {
                    r.pulse_cost =
                        pulse_cost(&plan, &options, (&r.summary(), r.max_tracking_error));
                    report::streamed_simulation_text(&r)
                })
                .unwrap_or_default()
            }
            _ => {
                let mut result = simulate(&plan, &options, &mut |_| progress.advance(1));
                let flown = (&result.summary()[..], result.max_tracking_error);
                result.pulse_cost = pulse_cost(&plan, &options, flown);
                if let Some(p) = &self.csv {
                    write_atomic(p, |mut w| report::write_simulation_csv(&result, &mut w))?;
                }
                if let Some(p) = &self.json {
                    write_atomic(p, |mut w| {
                        report::write_simulation_json(&result, &mut w).map_err(Into::into)
                    })?;
                }
                report::simulation_text(&result)
            }
        };
        progress.end();
        Ok(text)
    }
}
