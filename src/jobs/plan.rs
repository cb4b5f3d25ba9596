//! Planning a scene: every rotation's point, profile, t_f,min, J and fuel.

use super::error::JobError;
use super::progress::{Progress, Stage};
use crate::scene::Scene;
use crate::sim::plan::ManeuverPlan;

/// `pivot plan`: the scene's plan.
///
/// ```
/// use pivot::jobs::{PlanJob, Quiet};
/// use pivot::scene::Scene;
///
/// let scene = Scene::default_scene();
/// let plan = PlanJob.run(&scene, &Quiet).unwrap();
/// // JGCD Table 1, a quarter turn: SC3, the lightest and farthest out, limits the profile.
/// assert_eq!(plan.rotations.len(), 1);
/// assert_eq!(plan.spacecraft[plan.rotations[0].limiting_spacecraft].name, "SC3");
/// ```
#[derive(Clone, Copy, Debug, Default)]
pub struct PlanJob;

impl PlanJob {
    pub fn run(&self, scene: &Scene, progress: &dyn Progress) -> Result<ManeuverPlan, JobError> {
        progress.begin(Stage::Planning, Some(scene.rotations.len() as u64));
        let plan = scene.plan(&mut |_| progress.advance(1));
        progress.end();
        Ok(plan?)
    }
}
