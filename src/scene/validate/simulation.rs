//! `[simulation]`: the closed loop's integration and tracking gains.

use super::checks::Validator;
use crate::limits::{CONTROL_PERIOD_S, DEFAULT_CONTROL_PERIOD_S, GAIN_KD, GAIN_KP};
use crate::scene::error::SceneError;
use crate::scene::raw::RawSimulation;
use crate::scene::settings::SimulationSettings;
use crate::sim::engine::Integration;

impl Validator<'_> {
    pub(crate) fn simulation(&self, raw: RawSimulation) -> Result<SimulationSettings, SceneError> {
        let mut integration = Integration::default();
        if let Some(s) = raw.steps {
            if !crate::limits::RK4_STEPS.contains(s as u64) {
                return Err(self.err(
                    "simulation.steps",
                    format!(
                        "is {s}; allowed: {} RK4 steps per rotation",
                        crate::limits::RK4_STEPS
                    ),
                ));
            }
            integration.steps = s;
        }
        if let Some(s) = raw.sample_every {
            if s == 0 || s > integration.steps {
                return Err(self.err(
                    "simulation.sample_every",
                    format!("is {s}; allowed: 1 to steps ({})", integration.steps),
                ));
            }
            integration.sample_every = s;
        }
        if let Some(v) = raw.tracking_kp {
            let v = self.non_negative("simulation.tracking_kp", v, "1/s^2")?;
            self.within("simulation.tracking_kp", v, &GAIN_KP)?;
        }
        if let Some(v) = raw.tracking_kd {
            let v = self.non_negative("simulation.tracking_kd", v, "1/s")?;
            self.within("simulation.tracking_kd", v, &GAIN_KD)?;
        }
        let control_period = match raw.control_period {
            None => DEFAULT_CONTROL_PERIOD_S,
            Some(p) => {
                self.positive_within("simulation.control_period", p, "s", &CONTROL_PERIOD_S)?
            }
        };
        Ok(SimulationSettings {
            control_period,
            integration,
            tracking_kp: raw.tracking_kp,
            tracking_kd: raw.tracking_kd,
        })
    }
}
