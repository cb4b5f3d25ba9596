//! One strategy's campaign as a time line: its retargets end to end, each rotation evaluated in
//! closed form about its own point from the fuel the retargets before it left.

use nalgebra::{Rotation3, Unit, Vector3};

use super::plan::{Segment, info_for, rigid_states, segment_index, segments_for, spans};
use crate::sim::campaign::geometry::centroid;
use crate::sim::campaign::spec::{CampaignSpec, StrategyRun};
use crate::sim::model::Strategy;
use crate::sim::model::{Model, PlanSettings, Spacecraft};
use crate::sim::plan::{ManeuverPlan, RotationPlan};
use crate::sim::snapshot::{CampaignState, Phase, Snapshot, Timeline, TimelineInfo};

/// A strategy the scene's `[campaign]` does not run.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("allowed: a strategy the scene's [campaign] lists ({listed})")]
pub struct StrategyNotListed {
    pub asked: Strategy,
    pub listed: String,
}

/// The strategy to fly: `asked`, or `equalised` where the campaign lists it, else its first.
pub fn campaign_strategy(
    spec: &CampaignSpec,
    asked: Option<Strategy>,
) -> Result<Strategy, StrategyNotListed> {
    let listed = &spec.strategies;
    match asked {
        Some(s) if listed.contains(&s) => Ok(s),
        Some(s) => Err(StrategyNotListed {
            asked: s,
            listed: listed
                .iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        }),
        None if listed.contains(&Strategy::Equalised) => Ok(Strategy::Equalised),
        None => Ok(listed.first().copied().unwrap_or(Strategy::Equalised)),
    }
}

/// A retarget that turns (empty retargets take no time and are left out).
struct Leg {
    /// 1-based number of the retarget in the campaign.
    number: usize,
    fuel_before: Vec<f64>,
    target: Unit<Vector3<f64>>,
    boresight_before: Unit<Vector3<f64>>,
}

/// A strategy's campaign, from t = 0 to the end of its last completed retarget.
pub struct CampaignTimeline {
    info: TimelineInfo,
    strategy: Strategy,
    /// The turning retargets as one sequence: start times end to end, indices in flight order.
    plan: ManeuverPlan,
    jgcd: bool,
    legs: Vec<Leg>,
    segments: Vec<Segment>,
    completed: usize,
    reserve: f64,
    /// Before any retarget: the formation at rest, its fuel and the first target.
    rest: (Vec<f64>, Unit<Vector3<f64>>, Unit<Vector3<f64>>),
}

impl CampaignTimeline {
    /// The time line of `run`, flown from `spacecraft` by the campaign `spec` with `settings`.
    pub fn new(
        scene_name: &str,
        spacecraft: &[Spacecraft],
        spec: &CampaignSpec,
        settings: &PlanSettings,
        run: StrategyRun,
    ) -> Self {
        let completed = run.completed();
        let first_target = run
            .retargets
            .first()
            .map(|r| r.target)
            .or_else(|| spec.targets.first().copied())
            .unwrap_or(spec.boresight);
        let rest = (run.fuel_final.clone(), first_target, spec.boresight);
        let mut legs = Vec::new();
        let mut rotations: Vec<RotationPlan> = Vec::new();
        let mut start = 0.0;
        for (k, r) in run.retargets.into_iter().enumerate() {
            let Some(mut plan) = r.plan else { continue };
            (plan.index, plan.start_time) = (rotations.len(), start);
            start += plan.profile.duration;
            rotations.push(plan);
            legs.push(Leg {
                number: k + 1,
                fuel_before: r.fuel_before,
                target: r.target,
                boresight_before: r.boresight_before,
            });
        }
        let plan = ManeuverPlan {
            scene_name: scene_name.to_string(),
            spacecraft: spacecraft.into(),
            settings: PlanSettings {
                mu: strategy_mu(run.strategy, settings.mu),
                ..settings.clone()
            },
            rotations,
        };
        let segments = segments_for(&plan);
        CampaignTimeline {
            info: TimelineInfo {
                initial_fuel: run.fuel_initial,
                ..info_for(&plan)
            },
            strategy: run.strategy,
            plan,
            jgcd: settings.model == Model::Jgcd,
            legs,
            segments,
            completed,
            reserve: spec.reserve,
            rest,
        }
    }

    pub fn strategy(&self) -> Strategy {
        self.strategy
    }

    /// The turning retargets as one plan (the viewer's panel reads it like a scene's).
    pub fn plan(&self) -> &ManeuverPlan {
        &self.plan
    }

    /// 1-based number of the retarget each rotation of the time line is (empty ones skipped).
    pub fn retarget_numbers(&self) -> Vec<usize> {
        self.legs.iter().map(|l| l.number).collect()
    }

    /// Before any retarget turned: the formation at rest where it started.
    fn at_rest(&self) -> Snapshot {
        let (fuel, target, boresight) = &self.rest;
        let spacecraft = self
            .plan
            .spacecraft
            .iter()
            .zip(fuel)
            .map(|(s, &f)| crate::sim::snapshot::SpacecraftState {
                position: s.position,
                velocity: Vector3::zeros(),
                thrust: Vector3::zeros(),
                fuel: f,
                dry: f <= 0.0,
            })
            .collect();
        Snapshot {
            t: 0.0,
            rotation_index: 0,
            spacecraft,
            rotation_point: centroid(&self.plan.spacecraft),
            rotation_point_velocity: Vector3::zeros(),
            axis: Vector3::z(),
            angle_turned: 0.0,
            angle_total: 0.0,
            phase: Phase::Done,
            limiting_spacecraft: 0,
            campaign: Some(CampaignState {
                strategy: self.strategy,
                retarget: 0,
                retargets: self.completed,
                target: target.into_inner(),
                boresight: boresight.into_inner(),
                reserve: self.reserve,
            }),
        }
    }
}

/// The mu the strategy plans with: `min-fuel` is J with mu = 0 (JGCD eq. 2).
fn strategy_mu(strategy: Strategy, mu: f64) -> f64 {
    if strategy == Strategy::MinFuel {
        0.0
    } else {
        mu
    }
}

impl Timeline for CampaignTimeline {
    fn info(&self) -> &TimelineInfo {
        &self.info
    }

    fn snapshot(&self, t: f64) -> Snapshot {
        if self.legs.is_empty() {
            return self.at_rest();
        }
        let t = t.clamp(0.0, self.info.duration());
        let k = segment_index(&self.segments, t);
        let (leg, r) = (&self.legs[k], &self.plan.rotations[k]);
        let profile = &r.profile;
        let local = t - r.start_time;
        let spacecraft = rigid_states(r, &self.plan.spacecraft, self.jgcd, &leg.fuel_before, local);
        let phase = if k + 1 == self.legs.len() || local < profile.duration {
            profile.phase(local)
        } else {
            Phase::Done
        };
        let turned = profile.angle_at(local);
        let boresight = Rotation3::from_axis_angle(&r.rotation.axis, turned)
            * leg.boresight_before.into_inner();
        Snapshot {
            t,
            rotation_index: k,
            spacecraft,
            rotation_point: r.rotation_point,
            rotation_point_velocity: Vector3::zeros(),
            axis: r.rotation.axis.into_inner(),
            angle_turned: turned,
            angle_total: profile.angle,
            phase,
            limiting_spacecraft: r.limiting_spacecraft,
            campaign: Some(CampaignState {
                strategy: self.strategy,
                retarget: leg.number,
                retargets: self.completed,
                target: leg.target.into_inner(),
                boresight,
                reserve: self.reserve,
            }),
        }
    }

    fn phase_spans(&self) -> Vec<(f64, f64, Phase)> {
        spans(&self.segments)
    }
}
