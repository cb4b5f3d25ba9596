//! `[dispersions]`, each value checked against `limits`, and the dynamics of `[environment]` the
//! Monte Carlo flies (docs/montecarlo.md).

use super::checks::Validator;
use crate::limits::{
    DISPERSION_MISALIGNMENT_DEG, DISPERSION_POSITION, DISPERSION_RELATIVE, DISPERSION_VELOCITY,
    MC_RUNS, Span,
};
use crate::scene::error::SceneError;
use crate::scene::raw::RawDispersions;
use crate::sim::dispersion::Dispersions;
use crate::sim::engine::Dynamics;
use crate::sim::montecarlo::MonteCarloSpec;
use crate::sim::orbit::Environment;

impl Validator<'_> {
    /// `[dispersions]`, flown in `environment`.
    pub(crate) fn montecarlo(
        &self,
        d: Option<RawDispersions>,
        environment: &Environment,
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
        spec.dynamics = Dynamics::of(environment);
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
}
