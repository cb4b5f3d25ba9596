//! `[dispersions]` and `[environment]`, each value checked against `limits` (docs/montecarlo.md).

use super::checks::Validator;
use crate::limits::{
    DISPERSION_MISALIGNMENT_DEG, DISPERSION_POSITION, DISPERSION_RELATIVE, DISPERSION_VELOCITY,
    MC_RUNS, MEAN_MOTION, ORBIT_RADIUS, Span,
};
use crate::scene::error::SceneError;
use crate::scene::raw::{RawDispersions, RawEnvironment};
use crate::sim::dispersion::Dispersions;
use crate::sim::engine::Dynamics;
use crate::sim::montecarlo::MonteCarloSpec;
use crate::sim::orbit::{DynamicsKind, mean_motion_of_radius};

impl Validator<'_> {
    pub(crate) fn montecarlo(
        &self,
        d: Option<RawDispersions>,
        e: Option<RawEnvironment>,
    ) -> Result<MonteCarloSpec, SceneError> {
        let d = d.unwrap_or_default();
        let mut spec = MonteCarloSpec::default();
        if let Some(runs) = d.runs {
            spec.runs = MC_RUNS
                .check(runs)
                .map_err(|r| self.err("dispersions.runs", format!("is {runs}; allowed: {r}")))?;
        }
        spec.seed = d.seed.unwrap_or(0);
        spec.dispersions = self.dispersions(&d)?;
        spec.dynamics = self.dynamics(e.unwrap_or_default())?;
        Ok(spec)
    }

    fn dispersions(&self, d: &RawDispersions) -> Result<Dispersions, SceneError> {
        let check = |name: &str, v: Option<f64>, span: Span| -> Result<f64, SceneError> {
            let Some(v) = v else { return Ok(0.0) };
            span.check(v).map_err(|r| {
                self.err(
                    format!("dispersions.{name}"),
                    format!("is {v:?}; allowed: {r}"),
                )
            })
        };
        let mut out = Dispersions {
            thrust_scale: check("thrust_scale", d.thrust_scale, DISPERSION_RELATIVE)?,
            thrust_misalignment_deg: check(
                "thrust_misalignment_deg",
                d.thrust_misalignment_deg,
                DISPERSION_MISALIGNMENT_DEG,
            )?,
            mass: check("mass", d.mass, DISPERSION_RELATIVE)?,
            fuel: check("fuel", d.fuel, DISPERSION_RELATIVE)?,
            burn_rate: check("burn_rate", d.burn_rate, DISPERSION_RELATIVE)?,
            position_noise: check("position_noise", d.position_noise, DISPERSION_POSITION)?,
            velocity_noise: check("velocity_noise", d.velocity_noise, DISPERSION_VELOCITY)?,
            initial_position: check("initial_position", d.initial_position, DISPERSION_POSITION)?,
            initial_velocity: check("initial_velocity", d.initial_velocity, DISPERSION_VELOCITY)?,
            ..Dispersions::NONE
        };
        if let Some(w) = d.distribution.as_deref() {
            out.distribution = self.choice("dispersions.distribution", w)?;
        }
        Ok(out)
    }

    fn dynamics(&self, e: RawEnvironment) -> Result<Dynamics, SceneError> {
        let kind = match e.dynamics.as_deref() {
            Some(w) => self.choice("environment.dynamics", w)?,
            None => DynamicsKind::Free,
        };
        let given = |name: &str| -> SceneError {
            self.err(
                format!("environment.{name}"),
                "needs dynamics = \"hill\" (free space has no reference orbit)",
            )
        };
        let n = match (e.mean_motion, e.orbit_radius) {
            (Some(_), Some(_)) => {
                return Err(self.err(
                    "environment.orbit_radius",
                    "give mean_motion or orbit_radius, not both",
                ));
            }
            (Some(n), None) => MEAN_MOTION.check(n).map_err(|r| {
                self.err("environment.mean_motion", format!("is {n:?}; allowed: {r}"))
            })?,
            (None, Some(r)) => mean_motion_of_radius(ORBIT_RADIUS.check(r).map_err(|a| {
                self.err(
                    "environment.orbit_radius",
                    format!("is {r:?}; allowed: {a}"),
                )
            })?),
            (None, None) if kind == DynamicsKind::Hill => {
                return Err(self.err(
                    "environment.mean_motion",
                    "dynamics = \"hill\" needs mean_motion (rad/s) or orbit_radius (m)",
                ));
            }
            (None, None) => 0.0,
        };
        match kind {
            DynamicsKind::Free if e.mean_motion.is_some() => Err(given("mean_motion")),
            DynamicsKind::Free if e.orbit_radius.is_some() => Err(given("orbit_radius")),
            DynamicsKind::Free => Ok(Dynamics::Free),
            DynamicsKind::Hill => Ok(Dynamics::Hill { mean_motion: n }),
            DynamicsKind::Elliptic => Err(self.err(
                "environment.dynamics",
                "\"elliptic\" is planned but not flown by the Monte Carlo yet",
            )),
        }
    }
}
