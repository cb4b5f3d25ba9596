//! The library's jobs: what each `pivot` command does, as plain option types that the command
//! line and the Python module both fill in and run. A job reports its progress through
//! [`Progress`] and its failures as [`JobError`], whose options ([`Opt`]) each front end names in
//! its own words.
//!
//! ```
//! use pivot::jobs::{MonteCarloJob, Opt, JobError};
//!
//! // Options are checked before any work, and the error names the option.
//! let job = MonteCarloJob { runs: Some(0), ..MonteCarloJob::default() };
//! let Err(JobError::Option { opt, .. }) = job.check() else { panic!("0 runs accepted") };
//! assert_eq!(opt, Opt::Runs);
//! ```

mod campaign;
mod error;
mod export;
mod files;
mod montecarlo;
mod plan;
mod progress;
mod render;
mod render_setup;
mod simulate;

pub use crate::report::montecarlo::MonteCarloOutcome;
pub use campaign::CampaignJob;
pub use error::{JobError, Opt};
pub use export::{ExportJob, replay_page};
pub use files::{check_writable, write_atomic};
pub use montecarlo::{MonteCarloJob, Shard, merge_parts, merge_shards};
pub use plan::PlanJob;
pub use progress::{Progress, Quiet, Stage};
pub use render::{RenderJob, RenderSummary, campaign_timeline, check_at};
pub(crate) use render::{STRATEGY_WITHOUT_CAMPAIGN, closed_loop_with_campaign};
pub use render_setup::RenderOverrides;
pub use simulate::SimulateJob;
