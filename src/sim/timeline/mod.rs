//! The time-sampled result every front end reads: a snapshot at any t, cheap enough to query every
//! frame while scrubbing (a binary search and a few multiplications per spacecraft).

mod campaign;
pub(crate) mod plan;

pub use super::closed_loop::maneuver_timeline;
pub use campaign::{CampaignTimeline, StrategyNotListed, campaign_strategy};
pub(crate) use plan::info_for;
pub use plan::{PlanTimeline, SampledTimeline, Segment, plan_timeline};
