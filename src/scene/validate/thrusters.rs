//! `[[defaults.thrusters]]` and `[[spacecraft.thrusters]]`: thrusters fixed in the body.

use std::sync::Arc;

use nalgebra::Unit;

use super::checks::Validator;
use crate::limits::{IMPULSE_BIT_NS, THRUST_N, THRUSTERS};
use crate::scene::error::SceneError;
use crate::scene::raw::RawThruster;
use crate::sim::model::{Model, PlanSettings, Spacecraft};
use crate::sim::thruster_set::ThrusterSet;
use crate::sim::thrusters::Thruster;

/// A direction shorter than this has no direction.
const SHORTEST_DIRECTION: f64 = 1e-9;

impl Validator<'_> {
    /// The list of thrusters at `at` (`defaults.thrusters`, `spacecraft[3].thrusters`), each
    /// field checked; an on/off thruster must give its minimum impulse bit within one
    /// `control_period` (s).
    pub(crate) fn thrusters(
        &self,
        at: &str,
        raw: &[RawThruster],
        control_period: f64,
    ) -> Result<Arc<ThrusterSet>, SceneError> {
        if raw.is_empty() || raw.len() as f64 > THRUSTERS.max {
            return Err(self.err(
                at,
                format!(
                    "has {} thrusters; allowed: {THRUSTERS}, each a [[...thrusters]] table with direction and max_thrust (leave the list out for thrust in any direction up to max_thrust)",
                    raw.len()
                ),
            ));
        }
        let mut thrusters = Vec::with_capacity(raw.len());
        for (k, t) in raw.iter().enumerate() {
            let field = |leaf: &str| format!("{at}[{}].{leaf}", k + 1);
            let direction = self.finite3(&field("direction"), t.direction, "body frame")?;
            if direction.norm() < SHORTEST_DIRECTION {
                return Err(self.err(
                    field("direction"),
                    format!(
                        "is {:?}; allowed: a vector of length > 0 in the spacecraft's body frame (it is normalised)",
                        t.direction
                    ),
                ));
            }
            let max_thrust =
                self.positive_within(&field("max_thrust"), t.max_thrust, "N", &THRUST_N)?;
            let minimum_impulse_bit = match t.minimum_impulse_bit {
                None => None,
                Some(bit) => {
                    let at = field("minimum_impulse_bit");
                    let bit = self.positive_within(&at, bit, "N s", &IMPULSE_BIT_NS)?;
                    let most = max_thrust * control_period;
                    if bit > most {
                        return Err(self.err(
                            at,
                            format!(
                                "is {bit:?} N s, more than the thruster gives in one control period ({max_thrust:?} N x {control_period:?} s = {most:?} N s); allowed: up to that (or a longer [simulation] control_period)"
                            ),
                        ));
                    }
                    Some(bit)
                }
            };
            thrusters.push(Thruster {
                direction: Unit::new_normalize(direction),
                max_thrust,
                minimum_impulse_bit,
            });
        }
        Ok(Arc::new(ThrusterSet::new(thrusters)))
    }
}

impl Validator<'_> {
    /// Thrusters fixed in the body are planned with the JGCD model (the ACC models' fuel is the
    /// transverse thrust or its 2-norm, a model of their own).
    pub(crate) fn thrusters_model(
        &self,
        spacecraft: &[Spacecraft],
        plan: &PlanSettings,
    ) -> Result<(), SceneError> {
        if plan.model == Model::Jgcd || spacecraft.iter().all(|s| s.thrusters.is_none()) {
            return Ok(());
        }
        Err(self.err(
            "plan.model",
            format!(
                "is \"{}\" with thrusters fixed in the body; allowed: \"jgcd\" (the thrusters' least-fuel allocation replaces the papers' thrust in any direction there)",
                plan.model
            ),
        ))
    }
}
