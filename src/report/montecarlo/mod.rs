//! `pivot montecarlo`: the job (its header, the runs it flew, the nominal runs), its summary as a
//! table and as JSON, its runs as CSV (docs/montecarlo.md); the shards' merge is
//! [`crate::report::merge`].

mod csv;
pub mod job;
mod json;
mod text;

pub use csv::{write_campaign_csv, write_runs_csv};
pub use job::{
    CampaignMonteCarlo, CampaignSetup, CampaignShardPart, CompareEntry, ComparedPoint, JobHeader,
    MonteCarloOutcome, MonteCarloResult, ShardPart, campaign_header, fingerprint,
};
pub use json::{campaign_json, job_json, outcome_json};
pub use text::{campaign_text, compare_text, job_text};
