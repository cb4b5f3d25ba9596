//! How much of each spacecraft's thrust capability a plan uses, at its peak: the model's own
//! bound (JGCD: the thrust's 2-norm against tau, eq. 12; ACC: the transverse thrust, eq. 5).

use serde::Serialize;

use super::model::{Model, Spacecraft};
use super::plan::{ManeuverPlan, RotationPlan};
use super::thrust_plan::{Demand, capability_used};

/// How the spacecraft's mass behaves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MassModel {
    /// The papers' constant mass (JGCD assumption 3).
    Constant,
    /// `dry_mass + fuel`, falling as fuel burns (the rocket equation), for at least one
    /// spacecraft.
    Rocket,
}

/// How the spacecraft push.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ThrustModel {
    /// The papers' thrust in any direction, up to `max_thrust`, continuously throttled (JGCD
    /// assumptions 2 and 6).
    AnyDirection,
    /// Thrusters fixed in each spacecraft's body, the force split among them by the least-fuel
    /// allocation, each throttled between 0 and its `max_thrust`.
    BodyThrusters,
}

/// The hardware a plan assumes: what `pivot plan` states when it departs from the papers'.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct HardwareModel {
    pub mass: MassModel,
    pub thrust: ThrustModel,
}

impl HardwareModel {
    /// The hardware of the formation `spacecraft`.
    pub fn of(spacecraft: &[Spacecraft]) -> Self {
        HardwareModel {
            mass: if spacecraft.iter().any(|s| s.dry_mass.is_some()) {
                MassModel::Rocket
            } else {
                MassModel::Constant
            },
            thrust: if spacecraft.iter().any(|s| s.thrusters.is_some()) {
                ThrustModel::BodyThrusters
            } else {
                ThrustModel::AnyDirection
            },
        }
    }

    /// The papers' own hardware.
    pub fn is_papers(&self) -> bool {
        self.mass == MassModel::Constant && self.thrust == ThrustModel::AnyDirection
    }

    /// One line for a text report.
    pub fn describe(&self) -> String {
        let thrust = match self.thrust {
            ThrustModel::AnyDirection => "thrust in any direction up to max_thrust, throttled",
            ThrustModel::BodyThrusters => {
                "thrusters fixed in the body, least-fuel allocation, each throttled up to its max_thrust"
            }
        };
        let mass = match self.mass {
            MassModel::Constant => "constant mass",
            MassModel::Rocket => {
                "mass dry_mass + fuel, falling as fuel burns (rocket equation; the profile is planned with the initial mass)"
            }
        };
        format!("{thrust}; {mass}")
    }
}

/// Whether a spacecraft of the plan departs from the papers' hardware: the reports then state
/// the hardware model, the masses and the thrust capability used.
pub fn relaxes_hardware(plan: &ManeuverPlan) -> bool {
    !HardwareModel::of(&plan.spacecraft).is_papers()
}

/// Per spacecraft, the largest fraction of its thrust capability the rotation `r` asks for
/// (1 for the limiting spacecraft of a fixed point at full thrust, less with a dry mass as the
/// spacecraft lightens). `spacecraft`: the formation the plan was made for.
///
/// * JGCD fixed point: the acceleration peaks at the end of the first pulse, where
///   |a| = ||d|| sqrt(alpha^2 + omega_max^4) (the left side of eq. 10 is t_f^4 of it); the thrust
///   is that times the mass then (`dry_mass + fuel` with a dry mass).
/// * ACC fixed point: the transverse acceleration A ||d|| is constant over the pulses; it peaks
///   at the start with the heaviest mass.
/// * The dynamic point: the largest sampled thrust of the flight.
pub fn thrust_capability_used(
    plan: &ManeuverPlan,
    r: &RotationPlan,
    spacecraft: &[Spacecraft],
) -> Vec<f64> {
    let profile = &r.profile;
    let alpha = profile.angular_acceleration;
    if spacecraft.iter().all(|s| s.thrusters.is_some()) {
        return body_thrusters_used(r, spacecraft);
    }
    match plan.settings.model {
        Model::Jgcd => {
            let t_peak = profile.pulse_width;
            let omega = alpha * t_peak;
            let per_metre = (alpha * alpha + omega.powi(4)).sqrt();
            let integral = profile.jgcd_fuel_integral(t_peak);
            (0..spacecraft.len())
                .map(|i| {
                    let sc = &spacecraft[i];
                    let (f0, u) = (
                        r.fuel_initial[i],
                        sc.gamma * sc.mass * r.distances[i] * integral,
                    );
                    let mass = sc.mass_with(f0 - sc.burnt(u, f0));
                    mass * r.distances[i] * per_metre / sc.max_thrust
                })
                .collect()
        }
        Model::AccFixed => (0..spacecraft.len())
            .map(|i| {
                let sc = &spacecraft[i];
                sc.mass_with(r.fuel_initial[i]) * r.distances[i] * alpha / sc.max_thrust
            })
            .collect(),
        Model::AccDynamic => (0..spacecraft.len())
            .map(|i| {
                let peak = r
                    .samples
                    .iter()
                    .map(|s| s.spacecraft[i].thrust.norm())
                    .fold(0.0, f64::max);
                peak / spacecraft[i].max_thrust
            })
            .collect(),
    }
}

/// [`thrust_capability_used`] over a whole sequence: each spacecraft's largest fraction.
pub fn sequence_thrust_capability_used(plan: &ManeuverPlan) -> Vec<f64> {
    let mut peak = vec![0.0_f64; plan.spacecraft.len()];
    for r in &plan.rotations {
        for (p, u) in peak
            .iter_mut()
            .zip(thrust_capability_used(plan, r, &plan.spacecraft))
        {
            *p = p.max(u);
        }
    }
    peak
}

/// With thrusters fixed in the body: each spacecraft's largest gauge of its thrusters' set over
/// the ends of the two pulses, at the mass it starts the rotation with (an upper bound of the
/// later points' with a dry mass, which lighten).
fn body_thrusters_used(r: &RotationPlan, spacecraft: &[Spacecraft]) -> Vec<f64> {
    let axis = r.rotation.axis.into_inner();
    (0..spacecraft.len())
        .map(|i| {
            let sc = &spacecraft[i];
            let rel = r.start_positions[i] - r.rotation_point;
            let offset = rel - axis * axis.dot(&rel);
            let set = sc.thrusters.as_deref().expect("checked");
            let mass = sc.mass_with(r.fuel_initial[i]);
            let demand = Demand::new(set, mass, &axis, &offset, &r.attitude);
            // The limiting spacecraft is at its boundary: 1 up to the gauge's round-off.
            let used = capability_used(&demand, &r.profile);
            if used > 1.0 && used < 1.0 + 1e-9 {
                1.0
            } else {
                used
            }
        })
        .collect()
}
