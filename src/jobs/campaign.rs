//! Running a scene's campaign: retargets until a tank reaches its reserve, strategy against
//! strategy.

use std::path::PathBuf;

use super::error::{JobError, Opt};
use super::files::{check_writable, write_atomic};
use super::progress::{Progress, Stage};
use crate::report;
use crate::scene::Scene;
use crate::sim::campaign::{CampaignError, CampaignResult};
use crate::sim::model::Strategy;

/// `pivot campaign`: the strategies to run (empty: the scene's) and the CSV to write.
#[derive(Clone, Debug, Default)]
pub struct CampaignJob {
    pub strategies: Vec<Strategy>,
    pub csv: Option<PathBuf>,
}

impl CampaignJob {
    /// The strategies in order, each once.
    fn strategies(&self) -> Vec<Strategy> {
        let mut strategies = Vec::new();
        for s in &self.strategies {
            if !strategies.contains(s) {
                strategies.push(*s);
            }
        }
        strategies
    }

    /// The options, checked before any work: no dynamic point, a CSV that can be written.
    pub fn check(&self) -> Result<(), JobError> {
        if self.strategies.contains(&Strategy::Dynamic) {
            let why = CampaignError::DynamicNotAvailable;
            return Err(JobError::option(Opt::Strategy, Strategy::Dynamic, why));
        }
        if let Some(p) = &self.csv {
            check_writable(p)?;
        }
        Ok(())
    }

    /// The campaign's result; the CSV, if asked for, is written atomically.
    pub fn run(&self, scene: &Scene, progress: &dyn Progress) -> Result<CampaignResult, JobError> {
        self.check()?;
        let strategies = self.strategies();
        progress.begin(Stage::Campaign(String::new()), None);
        let chosen = (!strategies.is_empty()).then_some(&strategies[..]);
        let result = scene.run_campaign(chosen, &|| progress.advance(1));
        progress.end();
        let result = result?;
        if let Some(p) = &self.csv {
            write_atomic(p, |w| report::campaign::write_campaign_csv(&result, w))?;
        }
        Ok(result)
    }
}
