//! Campaigns: a schedule of retargets, each one JGCD rotation planned by `sim::plan`, flown from
//! the positions and fuel the one before left, until a tank reaches its reserve (docs/campaigns.md).
//!
//! [`spec`] holds what a campaign is asked and gives back, [`geometry`] the rotations onto a
//! target, `flight` one strategy's campaign, `order` the optimised visiting order.

mod flight;
pub mod geometry;
mod order;
pub mod spec;

/// The strategies are the core's names (`sim::model`), listed here for a campaign's readers.
pub use crate::sim::model::Strategy;
pub use geometry::{centroid, minimal_rotation, random_targets, uniform_direction};
pub use spec::{
    CampaignError, CampaignResult, CampaignSpec, Exhaustion, MAX_CAMPAIGN_RETARGETS, Order,
    Retarget, Roll, StrategyRun,
};

use crate::sim::engine::Integration;
use crate::sim::model::{Model, PlanSettings, Spacecraft};
use flight::Flight;
use order::choose_order;

/// Refuses what a campaign cannot do before any planning.
fn check(spec: &CampaignSpec, settings: &PlanSettings) -> Result<(), CampaignError> {
    if spec.strategies.contains(&Strategy::Dynamic) {
        return Err(CampaignError::DynamicNotAvailable);
    }
    if settings.model == Model::AccDynamic {
        return Err(CampaignError::DynamicModel);
    }
    if spec.targets.is_empty() {
        return Err(CampaignError::NoTargets);
    }
    Ok(())
}

/// Runs every strategy of `spec` from the formation `spacecraft`; `on_retarget` is called after
/// each retarget flown (any strategy).
pub fn run_campaign(
    spacecraft: &[Spacecraft],
    spec: &CampaignSpec,
    settings: &PlanSettings,
    integration: Integration,
    on_retarget: &(dyn Fn() + Sync),
) -> Result<CampaignResult, CampaignError> {
    use rayon::prelude::*;
    check(spec, settings)?;
    let order = choose_order(spacecraft, spec, settings, integration)?;
    // Each strategy is sequential; the strategies run side by side (same result on any pool).
    let runs = spec
        .strategies
        .par_iter()
        .map(|&s| {
            Flight::new(spacecraft, spec, settings, integration, s)
                .with_order(order.clone())
                .run(on_retarget)
        })
        .collect::<Vec<_>>()
        // The first error in the strategies' order, whichever thread met it first.
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    Ok(CampaignResult {
        spacecraft: spacecraft.to_vec(),
        reserve: spec.reserve,
        order,
        runs,
    })
}
