//! What a campaign is asked to do (the scene's `[campaign]` table, validated) and what it gives
//! back: each strategy's retargets and the tank that ended it.

use nalgebra::{Unit, Vector3};

use crate::sim::model::{Spacecraft, Strategy, UnknownName, named_choice};
use crate::sim::plan::RotationPlan;

/// At most this many retargets in one strategy's campaign (a `repeat` campaign whose legs cost
/// almost nothing would otherwise run for ever).
pub const MAX_CAMPAIGN_RETARGETS: usize = 100_000;

/// Which member of the family R b = t a retarget takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Roll {
    /// The minimal rotation about b x t.
    Minimal,
    /// The roll psi about t of least J, searched jointly with the rotation point.
    Optimal,
}

named_choice!(Roll {
    Minimal => "minimal",
    Optimal => "optimal",
});

/// The order the targets are visited in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    Given,
    /// Greedy (least fuel per leg), kept where it scores better than the given order.
    Optimised,
}

named_choice!(Order {
    Given => "given",
    Optimised => "optimised",
});

/// A campaign as the scene's `[campaign]` table gives it.
#[derive(Clone, Debug, PartialEq)]
pub struct CampaignSpec {
    /// The line of sight at t0, fixed in the formation.
    pub boresight: Unit<Vector3<f64>>,
    pub targets: Vec<Unit<Vector3<f64>>>,
    /// t_f of every retarget (s).
    pub slew_duration: f64,
    /// Fuel every tank must keep (kg).
    pub reserve: f64,
    pub repeat: bool,
    pub order: Order,
    pub roll: Roll,
    pub strategies: Vec<Strategy>,
    /// The observation after each retarget (s): in orbit the formation is held still for it,
    /// and the holding's fuel counts in the lifetime.
    pub dwell: f64,
}

/// Why a campaign cannot be run (an exhausted tank is an outcome, not one of these).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CampaignError {
    #[error(
        "strategy \"dynamic\" is not available in a campaign (the ACC moving point is planar); use centroid, min-fuel or equalised"
    )]
    DynamicNotAvailable,
    #[error(
        "plan.model \"acc-dynamic\" is not available in a campaign; use \"jgcd\" or \"acc-fixed\""
    )]
    DynamicModel,
    #[error("no targets: give targets or random_targets")]
    NoTargets,
    #[error(
        "retarget {retarget} ({strategy}): slew_duration {duration} s is below t_f,min = {tf_min:.6} s{where_}",
        where_ = if *at_best_point { " (the least over every rotation point)" } else { " at the centroid" }
    )]
    SlewTooShort {
        strategy: Strategy,
        /// 1-based.
        retarget: usize,
        duration: f64,
        tf_min: f64,
        at_best_point: bool,
    },
    #[error("retarget {retarget} ({strategy}): every spacecraft lies on the rotation axis")]
    AllOnAxis { strategy: Strategy, retarget: usize },
    #[error(
        "retarget {retarget} ({strategy}): spacecraft {name} would have to push towards body direction ({x:.6}, {y:.6}, {z:.6}), where none of its thrusters pushes, from every rotation point tried",
        x = crate::sim::plan::tidy(direction.x), y = crate::sim::plan::tidy(direction.y), z = crate::sim::plan::tidy(direction.z)
    )]
    Blocked {
        strategy: Strategy,
        /// 1-based.
        retarget: usize,
        name: String,
        /// Unit, in the spacecraft's body frame.
        direction: Vector3<f64>,
    },
    #[error("retarget {retarget} ({strategy}): {reason}")]
    InOrbit {
        strategy: Strategy,
        /// 1-based.
        retarget: usize,
        /// What the orbit rules out (the planner's words).
        reason: String,
    },
}

/// One retarget as flown.
#[derive(Clone, Debug)]
pub struct Retarget {
    /// Index into the spec's targets.
    pub target_index: usize,
    pub target: Unit<Vector3<f64>>,
    pub boresight_before: Unit<Vector3<f64>>,
    pub boresight_after: Unit<Vector3<f64>>,
    /// None for an empty retarget (t = b).
    pub axis: Option<Unit<Vector3<f64>>>,
    /// rad (0 for an empty retarget).
    pub angle: f64,
    /// psi about t (rad): 0 with `roll = "minimal"`.
    pub roll: f64,
    /// None for an empty retarget.
    pub rotation_point: Option<Vector3<f64>>,
    pub fuel_before: Vec<f64>,
    pub fuel_used: Vec<f64>,
    pub fuel_after: Vec<f64>,
    /// Of `fuel_used`, what holding the formation through the dwell after the slew burnt
    /// (zero in free space).
    pub dwell_fuel_used: Vec<f64>,
    /// The retarget's start in the campaign (s): every retarget takes slew_duration + dwell.
    pub start_time: f64,
    /// The rotation's plan (None for an empty retarget), planned on the usable fuel f - reserve.
    pub plan: Option<RotationPlan>,
    /// The optimiser's point was infeasible and the best of the fallback points was taken.
    pub fallback: bool,
}

/// The first tank that could not keep its reserve.
#[derive(Clone, Debug, PartialEq)]
pub struct Exhaustion {
    pub spacecraft: usize,
    pub name: String,
    /// 1-based: the retarget no feasible point could do.
    pub at_retarget: usize,
}

/// One strategy's campaign.
#[derive(Clone, Debug)]
pub struct StrategyRun {
    pub strategy: Strategy,
    pub retargets: Vec<Retarget>,
    /// None if the schedule ended first.
    pub exhausted: Option<Exhaustion>,
    pub fuel_initial: Vec<f64>,
    pub fuel_final: Vec<f64>,
}

impl StrategyRun {
    pub fn completed(&self) -> usize {
        self.retargets.len()
    }

    pub fn fuel_used_total(&self) -> f64 {
        self.retargets.iter().flat_map(|r| r.fuel_used.iter()).sum()
    }
}

/// Every strategy's campaign over the same schedule.
#[derive(Clone, Debug)]
pub struct CampaignResult {
    pub spacecraft: Vec<Spacecraft>,
    pub reserve: f64,
    /// Target indices as visited in one pass of the schedule.
    pub order: Vec<usize>,
    pub runs: Vec<StrategyRun>,
}

impl CampaignResult {
    /// The campaign `strategy` flew; None where it was not run.
    pub fn run(&self, strategy: Strategy) -> Option<&StrategyRun> {
        self.runs.iter().find(|r| r.strategy == strategy)
    }

    /// Lifetime gain over `centroid` in percent (retargets completed), for every other strategy;
    /// None where there is no centroid run or it completed none.
    pub fn lifetime_gain_percent(&self, run: &StrategyRun) -> Option<f64> {
        let base = self.run(Strategy::Centroid)?.completed();
        (base > 0).then(|| 100.0 * (run.completed() as f64 - base as f64) / base as f64)
    }
}
