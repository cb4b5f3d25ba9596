//! On/off thrusters in the lanes: which plans fly there, and what every lane's valves need.

use nalgebra::{Unit, UnitQuaternion, Vector3};

use super::super::super::closed_loop::SimulationOptions;
use super::super::super::engine::Dynamics;
use super::super::super::engine::pulses::pulsed;
use super::super::super::model::Spacecraft;
use super::super::super::plan::ManeuverPlan;
use super::super::wide::LANES;

/// Whether the runs of `plan` fly in lanes: without thrusters fixed in the body, or with every
/// spacecraft's on or off (their allocation is made once per control period, lane by lane;
/// throttled thrusters, allocated at every stage, fly on the scalar engine, as do plans in orbit
/// and time-varying dynamics).
pub fn flies_in_lanes(
    plan: &ManeuverPlan,
    options: &SimulationOptions,
    dynamics: Dynamics,
) -> bool {
    // The lanes fly free space and Hill's equations, with a feedforward for either.
    let hill_or_free = |d: Dynamics| !matches!(d, Dynamics::Orbit(_));
    if !hill_or_free(Dynamics::of(&plan.settings.environment)) || !hill_or_free(dynamics) {
        return false;
    }
    let each = |s: &Spacecraft| s.thrusters.as_ref().map(|t| pulsed(t.thrusters()));
    match plan
        .spacecraft
        .iter()
        .map(each)
        .collect::<Option<Vec<bool>>>()
    {
        None => plan.spacecraft.iter().all(|s| s.thrusters.is_none()),
        Some(valves) => options.control_period.is_some() && valves.iter().all(|&v| v),
    }
}

/// On/off thrusters in every lane: the body frames they turn with, the control period, and
/// each lane's true thruster directions (None: as built).
pub(super) struct LaneValves<'a> {
    pub axis: Unit<Vector3<f64>>,
    pub attitude: UnitQuaternion<f64>,
    pub period: f64,
    pub truly: [Option<&'a [Vec<Vector3<f64>>]>; LANES],
}
