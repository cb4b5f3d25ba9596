//! `[campaign]`: its fields checked one by one; its first pass as the scene's rotations.

use nalgebra::Vector3;

use super::checks::Validator;
use crate::limits::{CAMPAIGN_TARGETS, DURATION_S, DWELL_S, FUEL_KG};
use crate::scene::error::SceneError;
use crate::scene::raw::{RawCampaign, RawRandomRotations, RawRotation};
use crate::sim::campaign::{
    CampaignError, CampaignSpec, Strategy, minimal_rotation, random_targets,
};
use crate::sim::model::{Model, PlanSettings, Rotation, Spacecraft};

impl Validator<'_> {
    /// The rotations and the campaign: a scene has `[campaign]` or rotations, never both.
    pub(crate) fn schedule(
        &self,
        (listed, random): (&[RawRotation], Option<&RawRandomRotations>),
        campaign: Option<&RawCampaign>,
        sc: &[Spacecraft],
        plan: &PlanSettings,
    ) -> Result<(Vec<Rotation>, Option<CampaignSpec>), SceneError> {
        let Some(c) = campaign else {
            return Ok((self.rotations(listed, random, plan)?, None));
        };
        if !listed.is_empty() || random.is_some() {
            return Err(self.err(
                "campaign",
                "a scene has either [campaign] or [[rotation]]/[random_rotations], never both; remove one",
            ));
        }
        let spec = self.campaign(c, sc, plan)?;
        Ok((first_pass(&spec), Some(spec)))
    }

    fn campaign(
        &self,
        c: &RawCampaign,
        sc: &[Spacecraft],
        plan: &PlanSettings,
    ) -> Result<CampaignSpec, SceneError> {
        if plan.model == Model::AccDynamic {
            return Err(self.err("plan.model", CampaignError::DynamicModel.to_string()));
        }
        let order = self.choice("campaign.order", c.order.as_deref().unwrap_or("given"))?;
        let roll = self.choice("campaign.roll", c.roll.as_deref().unwrap_or("minimal"))?;
        Ok(CampaignSpec {
            boresight: self.direction("campaign.boresight", c.boresight)?,
            targets: self.targets(c)?,
            slew_duration: self.within(
                "campaign.slew_duration",
                self.positive("campaign.slew_duration", c.slew_duration, "s")?,
                &DURATION_S,
            )?,
            reserve: self.reserve(c.reserve.unwrap_or(0.0), sc)?,
            repeat: c.repeat.unwrap_or(false),
            order,
            roll,
            strategies: self.strategies(c.strategies.as_deref())?,
            dwell: self.within("campaign.dwell", c.dwell.unwrap_or(0.0), &DWELL_S)?,
        })
    }

    /// A direction: finite and not zero (normalised).
    fn direction(
        &self,
        field: &str,
        v: [f64; 3],
    ) -> Result<nalgebra::Unit<Vector3<f64>>, SceneError> {
        let v = self.finite3(field, v, "a direction")?;
        let n = v.norm();
        if !(n.is_finite() && n > 1e-12) {
            return Err(self.err(
                field,
                format!("is {:?}; it must be a non-zero direction", [v.x, v.y, v.z]),
            ));
        }
        Ok(nalgebra::Unit::new_normalize(v))
    }

    /// `targets` then `random_targets`: at least one, at most `MAX_ROTATIONS`.
    fn targets(&self, c: &RawCampaign) -> Result<Vec<nalgebra::Unit<Vector3<f64>>>, SceneError> {
        let mut out = Vec::new();
        for (i, t) in c.targets.iter().flatten().enumerate() {
            out.push(self.direction(&format!("campaign.targets[{}]", i + 1), *t)?);
        }
        if let Some(r) = &c.random_targets {
            if !CAMPAIGN_TARGETS.contains(r.count as u64) {
                return Err(self.err(
                    "campaign.random_targets.count",
                    format!("is {}; allowed: {CAMPAIGN_TARGETS}", r.count),
                ));
            }
            out.extend(random_targets(r.count, r.seed));
        }
        if out.is_empty() {
            return Err(self.err(
                "campaign.targets",
                "none given; give targets, random_targets or both",
            ));
        }
        if !CAMPAIGN_TARGETS.contains(out.len() as u64) {
            return Err(self.err(
                "campaign.targets",
                format!("{} given; allowed: {CAMPAIGN_TARGETS}", out.len()),
            ));
        }
        Ok(out)
    }

    /// The reserve: >= 0 and below every spacecraft's fuel.
    fn reserve(&self, reserve: f64, sc: &[Spacecraft]) -> Result<f64, SceneError> {
        let reserve = self.non_negative("campaign.reserve", reserve, "kg")?;
        let reserve = self.within("campaign.reserve", reserve, &FUEL_KG)?;
        let least = sc.iter().min_by(|a, b| a.fuel.total_cmp(&b.fuel));
        match least {
            Some(s) if reserve > 0.0 && reserve >= s.fuel => Err(self.err(
                "campaign.reserve",
                format!(
                    "is {reserve:?} kg; it must be below every spacecraft's fuel ({} has {:?} kg)",
                    s.name, s.fuel
                ),
            )),
            _ => Ok(reserve),
        }
    }

    /// The strategies: default every one that applies; each at most once; not "dynamic".
    fn strategies(&self, words: Option<&[String]>) -> Result<Vec<Strategy>, SceneError> {
        let field = "campaign.strategies";
        let Some(words) = words else {
            return Ok(vec![
                Strategy::Centroid,
                Strategy::MinFuel,
                Strategy::Equalised,
            ]);
        };
        if words.is_empty() {
            return Err(self.err(
                field,
                "is empty; give at least one of \"centroid\", \"min-fuel\", \"equalised\"",
            ));
        }
        let mut out = Vec::new();
        for w in words {
            let s: Strategy = self.choice(field, w)?;
            if s == Strategy::Dynamic {
                return Err(self.err(field, CampaignError::DynamicNotAvailable.to_string()));
            }
            if out.contains(&s) {
                return Err(self.err(field, format!("lists \"{s}\" twice; give each once")));
            }
            out.push(s);
        }
        Ok(out)
    }
}

/// The campaign's first pass in the given order with the minimal roll, as rotations (empty
/// retargets left out): what `pivot plan`, `render` and `view` show of a campaign scene.
fn first_pass(spec: &CampaignSpec) -> Vec<Rotation> {
    let mut b = spec.boresight;
    let mut out = Vec::new();
    for t in &spec.targets {
        if let Some((axis, angle)) = minimal_rotation(&b, t) {
            let r = nalgebra::Rotation3::from_axis_angle(&axis, angle);
            b = nalgebra::Unit::new_normalize(r * b.into_inner());
            out.push(Rotation {
                axis,
                angle,
                duration: spec.slew_duration,
            });
        }
    }
    out
}
