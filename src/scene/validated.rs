//! [`Scene`]: a scene file validated into the core's types, and what it plans, flies and runs.
//! A failure of the core is reported against the scene field that would fix it.

use std::path::Path;

use super::error::{SceneError, toml_error};
use super::raw::{RawPoint, RawScene};
use super::settings::{ExportSettings, RenderSettings, SimulationSettings};
use super::validate::Validator;
use crate::limits::SIMULATION_SAMPLE_ROWS_MAX;
use crate::sim::campaign::{CampaignError, CampaignResult, CampaignSpec, Strategy};
use crate::sim::engine::{Integration, SampleSpacecraft};
use crate::sim::model::{Fleet, Model, PlanSettings, Rotation};
use crate::sim::montecarlo::MonteCarloSpec;
use crate::sim::orbit::Environment;

/// The built-in default scene: `cargo run --release` plans and renders it.
pub const DEFAULT_SCENE: &str = include_str!("../../scenes/default.toml");
/// How messages name the built-in scene.
pub const DEFAULT_SCENE_NAME: &str = "scenes/default.toml (built in)";

/// A value set from code (the Python package's `Scene.with_*`) in place of the file's.
#[derive(Clone, Debug, PartialEq)]
pub enum SceneEdit {
    /// `plan.mu`.
    Mu(f64),
    /// `plan.rotation_point` as a point (m).
    RotationPoint([f64; 3]),
    /// Every spacecraft's `position` (m), listed ones first, then the drawn ones.
    Positions(Vec<[f64; 3]>),
}

/// A validated scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Where it came from (for messages).
    pub file: String,
    pub name: String,
    pub description: String,
    /// Shared with the plans made from this scene (see [`Fleet`]).
    pub spacecraft: Fleet,
    pub rotations: Vec<Rotation>,
    /// How many of `rotations` came from `[[rotation]]` (the rest from `[random_rotations]`).
    pub explicit_rotations: usize,
    /// Carries [`Scene::environment`] (so does every plan made from the scene).
    pub plan: PlanSettings,
    /// `[environment]`: free space, or the reference orbit at the origin of the scene's frame
    /// (x radial, y along-track, z orbit normal) and what the formation holds in it.
    pub environment: Environment,
    pub simulation: SimulationSettings,
    pub render: RenderSettings,
    /// `[campaign]`; its first pass in the given order is `rotations` (for plan, render, view).
    pub campaign: Option<CampaignSpec>,
    /// `[dispersions]` and the dynamics of `[environment]` (`pivot montecarlo`,
    /// docs/montecarlo.md).
    pub montecarlo: MonteCarloSpec,
    /// `[export]`: where `pivot export` places the scene in time and space (docs/exports.md).
    pub export: ExportSettings,
}

impl Scene {
    /// Reads and validates a scene file.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| {
            SceneError::new(
                &file,
                "(file)",
                format!("cannot be read: {e}; a scene is a UTF-8 TOML file (docs/scenes.md)"),
            )
        })?;
        Scene::parse(&text, &file)
    }

    /// The built-in default scene.
    pub fn default_scene() -> Scene {
        Scene::parse(DEFAULT_SCENE, DEFAULT_SCENE_NAME).expect("the built-in scene is valid")
    }

    /// Parses and validates scene text; `file` names it in messages.
    ///
    /// ```
    /// use pivot::scene::Scene;
    ///
    /// let text = r#"
    /// [defaults]
    /// mass = 150.0
    /// max_thrust = 1e-3
    /// fuel = 2.0
    /// gamma = 1e-4
    ///
    /// [[spacecraft]]
    /// position = [100.0, 0.0, 0.0]
    ///
    /// [[spacecraft]]
    /// name = "heavy"
    /// position = [-100.0, 50.0, 0.0]
    /// mass = 300.0
    ///
    /// [[rotation]]
    /// axis = [0.0, 0.0, 1.0]
    /// angle_deg = 45.0
    /// duration = 50000.0
    /// "#;
    /// let scene = Scene::parse(text, "pair.toml")?;
    /// assert_eq!(scene.name, "pair"); // the file's stem
    /// assert_eq!(scene.spacecraft[0].mass, 150.0); // from [defaults]
    /// assert_eq!(scene.spacecraft[1].mass, 300.0);
    ///
    /// // A value of the wrong type: the field, what it allows, and where it is in the text.
    /// let e = Scene::parse(&text.replace("300.0", "\"300 kg\""), "pair.toml").unwrap_err();
    /// assert_eq!(
    ///     e.to_string(),
    ///     "pair.toml: spacecraft[2] (heavy).mass: invalid type: string \"300 kg\", expected a \
    ///      number; allowed: a finite number > 0 (kg) (line 14, column 8)"
    /// );
    /// // A value out of range.
    /// let e = Scene::parse(&text.replace("300.0", "-300.0"), "pair.toml").unwrap_err();
    /// assert_eq!(e.field, "spacecraft[2] (heavy).mass");
    /// assert_eq!(e.message, "is -300.0; it must be a finite number > 0 (kg)");
    /// # Ok::<(), pivot::scene::SceneError>(())
    /// ```
    pub fn parse(text: &str, file: &str) -> Result<Scene, SceneError> {
        let raw: RawScene = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
        Scene::from_raw(&Validator { file }, raw, None)
    }

    /// Parses scene text with `edits` applied before validation, so that an edited value is
    /// checked (and named in an error) exactly as the same value written in the file.
    pub fn parse_edited(text: &str, file: &str, edits: &[SceneEdit]) -> Result<Scene, SceneError> {
        let mut raw: RawScene = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
        let mut positions = None;
        for edit in edits {
            let plan = raw.plan.get_or_insert_default();
            match edit {
                SceneEdit::Mu(mu) => plan.mu = Some(*mu),
                SceneEdit::RotationPoint(p) => plan.rotation_point = Some(RawPoint::Point(*p)),
                SceneEdit::Positions(p) => positions = Some(&p[..]),
            }
        }
        Scene::from_raw(&Validator { file }, raw, positions)
    }

    /// The scene of `raw`, its tables checked by `v` one after another (the first error is
    /// reported); `positions` (from [`Scene::parse_edited`]) replace those of the listed and drawn
    /// spacecraft.
    fn from_raw(
        v: &Validator,
        raw: RawScene,
        positions: Option<&[[f64; 3]]>,
    ) -> Result<Scene, SceneError> {
        let defaults = v.defaults(raw.defaults)?;
        let mut listed = raw.spacecraft;
        let mut drawn = match &raw.random_spacecraft {
            Some(swarm) => v.random_positions(swarm, listed.len())?,
            None => Vec::new(),
        };
        if let Some(p) = positions {
            v.replace_positions(&mut listed, &mut drawn, p)?;
        }
        // The control period first: an on/off thruster's minimum impulse bit is checked against it.
        let simulation = v.simulation(raw.simulation.unwrap_or_default())?;
        let spacecraft = v.spacecraft(&listed, &drawn, &defaults, simulation.control_period)?;
        let mut plan = v.plan(raw.plan.unwrap_or_default())?;
        let environment = v.environment(raw.environment)?;
        plan.environment = environment;
        v.thrusters_model(&spacecraft, &plan)?;
        let given = (&raw.rotation[..], raw.random_rotations.as_ref());
        let (rotations, campaign) = v.schedule(given, raw.campaign.as_ref(), &spacecraft, &plan)?;
        v.geometry(&spacecraft, &rotations, &plan)?;
        let render = raw.render.unwrap_or_default();
        v.render(&render)?;
        let montecarlo = v.montecarlo(raw.dispersions, &environment)?;
        let export = v.export(raw.export.as_ref())?;
        let name = raw.name.unwrap_or_else(|| {
            Path::new(v.file)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scene".into())
        });
        Ok(Scene {
            file: v.file.to_string(),
            name,
            description: raw.description.unwrap_or_default(),
            spacecraft: spacecraft.into(),
            rotations,
            explicit_rotations: raw.rotation.len(),
            plan,
            environment,
            simulation,
            render,
            campaign,
            montecarlo,
            export,
        })
    }

    /// Plans the scene's sequence; a rotation that cannot be planned is reported against the field
    /// that would fix it.
    ///
    /// ```
    /// use pivot::scene::{DEFAULT_SCENE, Scene};
    ///
    /// // ACC's fixed point for mu = 0 lies on the formation's symmetry axis, at x = 859.2 m.
    /// let scene = Scene::load(std::path::Path::new("scenes/acc-fixed-mu0.toml"))?;
    /// let point = scene.plan(&mut |_| {})?.rotations[0].rotation_point;
    /// assert!((point.x - 859.2).abs() < 0.01 && point.y.abs() < 1e-3, "{point}");
    ///
    /// // JGCD Table 1 with 200 kg each cannot make a half turn in 40000 s at any rotation point
    /// // (docs/errata.md, item 9): the error is against the duration and gives t_f,min.
    /// let half = DEFAULT_SCENE
    ///     .replace("0.7071067811865476, 0.7071067811865476]", "1.0, 0.0]")
    ///     .replace("mass = 100.0", "mass = 200.0")
    ///     .replace("mass = 50.0", "mass = 200.0");
    /// let e = Scene::parse(&half, "half.toml")?.plan(&mut |_| {}).unwrap_err();
    /// assert_eq!(e.field, "rotation[1].duration");
    /// let tf_min: f64 = e.message["is 40000.0 s, below t_f,min = ".len()..]
    ///     .split(' ')
    ///     .next()
    ///     .unwrap()
    ///     .parse()
    ///     .unwrap();
    /// assert!((tf_min - 54594.29).abs() < 0.01, "{}", e.message);
    /// # Ok::<(), pivot::scene::SceneError>(())
    /// ```
    pub fn plan(
        &self,
        on_rotation_done: &mut dyn FnMut(usize),
    ) -> Result<crate::sim::plan::ManeuverPlan, SceneError> {
        use crate::sim::plan::plan_fleet;
        plan_fleet(
            &self.name,
            &self.spacecraft,
            &self.rotations,
            &self.plan,
            self.simulation.integration,
            on_rotation_done,
        )
        .map_err(|e| self.plan_error(e))
    }

    /// The time line to draw: the plan, or (`closed_loop`) its flight with `[simulation]`'s options.
    pub fn timeline(
        &self,
        plan: crate::sim::plan::ManeuverPlan,
        closed_loop: bool,
    ) -> Box<dyn crate::sim::snapshot::Timeline> {
        let options = self.simulation_options();
        crate::sim::timeline::maneuver_timeline(plan, closed_loop.then_some(&options))
    }

    /// The campaign's time line for `strategy` (one the scene lists), flown as `pivot campaign`
    /// flies it: in the given order the strategies are independent and only `strategy` is run;
    /// an optimised order is scored by the scene's strategies, so all of them are.
    pub fn campaign_timeline(
        &self,
        strategy: crate::sim::campaign::Strategy,
        on_retarget: &(dyn Fn() + Sync),
    ) -> Result<crate::sim::timeline::CampaignTimeline, SceneError> {
        use crate::sim::campaign::Order;
        let only = [strategy];
        let given = self
            .campaign
            .as_ref()
            .is_some_and(|c| c.order == Order::Given);
        let result = self.run_campaign(given.then_some(&only[..]), on_retarget)?;
        let (Some(spec), Some(run)) = (
            &self.campaign,
            result.runs.into_iter().find(|r| r.strategy == strategy),
        ) else {
            return Err(SceneError::new(
                &self.file,
                "campaign.strategies",
                format!("does not list \"{strategy}\"; allowed: the strategies to draw"),
            ));
        };
        Ok(crate::sim::timeline::CampaignTimeline::new(
            &self.name,
            &self.spacecraft,
            spec,
            &self.plan,
            run,
        ))
    }

    /// Runs the scene's campaign (`strategies`: the scene's when None); a slew too short for every
    /// rotation point is an error against `campaign.slew_duration`.
    pub fn run_campaign(
        &self,
        strategies: Option<&[Strategy]>,
        on_retarget: &(dyn Fn() + Sync),
    ) -> Result<CampaignResult, SceneError> {
        let Some(spec) = &self.campaign else {
            return Err(SceneError::new(
                &self.file,
                "campaign",
                "the scene has no [campaign] table; add one (docs/campaigns.md)",
            ));
        };
        let mut spec = spec.clone();
        if let Some(s) = strategies {
            spec.strategies = s.to_vec();
        }
        crate::sim::campaign::run_campaign(
            &self.spacecraft,
            &spec,
            &self.plan,
            self.simulation.integration,
            on_retarget,
        )
        .map_err(|e| self.campaign_error(e))
    }

    /// Refuses a closed-loop flight that keeps its samples (`--json`, the renderer, the viewer,
    /// an export, Python) when they would not fit in memory: every rotation keeps
    /// `steps / sample_every` samples of every spacecraft ([`SIMULATION_SAMPLE_ROWS_MAX`] in all).
    /// `simulate --csv` alone streams and needs no check.
    pub fn check_kept_samples(&self) -> Result<(), SceneError> {
        let Integration {
            steps,
            sample_every,
        } = self.simulation.integration;
        // The engine's steps (each phase rounded, at least one) and its samples: one at the
        // start, one every `sample_every` steps and one at each phase's end.
        let steps_flown = steps.max(3) as u64 + 3;
        let per_rotation = steps_flown / sample_every.max(1) as u64 + 4;
        let (n, rotations) = (
            self.spacecraft.len() as u64,
            self.rotations.len().max(1) as u64,
        );
        let rows = per_rotation.saturating_mul(n).saturating_mul(rotations);
        if rows <= SIMULATION_SAMPLE_ROWS_MAX {
            return Ok(());
        }
        let per_rotation_max = SIMULATION_SAMPLE_ROWS_MAX / (n * rotations).max(1);
        let hint = match steps_flown.checked_div(per_rotation_max.saturating_sub(4)) {
            Some(e) if e < steps as u64 => format!("raise it to at least {} or ", e + 1),
            _ => String::new(),
        };
        let gb = rows as f64 * std::mem::size_of::<SampleSpacecraft>() as f64 / 1e9;
        Err(SceneError::new(
            &self.file,
            "simulation.sample_every",
            format!(
                "a closed-loop flight would keep {per_rotation} samples of {n} spacecraft \
                 for each of {rotations} rotation(s) ({rows} in all, about {gb:.1} GB); at most \
                 {SIMULATION_SAMPLE_ROWS_MAX} are kept: {hint}fly fewer spacecraft",
            ),
        ))
    }

    /// Closed-loop options from `[simulation]`.
    pub fn simulation_options(&self) -> crate::sim::closed_loop::SimulationOptions {
        crate::sim::closed_loop::SimulationOptions {
            integration: self.simulation.integration,
            tracking_kp: self.simulation.tracking_kp,
            tracking_kd: self.simulation.tracking_kd,
            control_period: Some(self.simulation.control_period),
        }
    }
}

/// The core's failures, each against the field that would fix it.
impl Scene {
    /// A planning failure as an error against the field that would fix it.
    fn plan_error(&self, e: crate::sim::plan::PlanError) -> SceneError {
        use crate::sim::plan::PlanError;
        match e {
            PlanError::DurationTooShort {
                rotation,
                duration,
                tf_min,
                at_best_point,
            } => self.duration_error(rotation, duration, tf_min, at_best_point),
            PlanError::InsufficientFuel {
                rotation,
                name,
                needed,
                available,
                at_best_point,
            } => self.fuel_error(rotation, &name, needed, available, at_best_point),
            PlanError::AllOnAxis { rotation } => SceneError::new(
                &self.file,
                self.rotation_field(rotation, "axis"),
                format!(
                    "every spacecraft lies on the axis of {}: nothing would move; allowed: an axis that moves at least one spacecraft",
                    self.rotation_of(rotation)
                ),
            ),
            PlanError::Blocked { ref name, .. } => self.blocked_error(name, &e.to_string()),
            PlanError::HoldingBeyondThrust { .. } | PlanError::NoDurationInOrbit { .. } => {
                SceneError::new(&self.file, "environment", e.to_string())
            }
            PlanError::FreeSpaceModel { .. } => {
                SceneError::new(&self.file, "plan.model", e.to_string())
            }
        }
    }

    fn campaign_error(&self, e: CampaignError) -> SceneError {
        let field = match e {
            CampaignError::SlewTooShort {
                duration, tf_min, ..
            } => {
                return SceneError::new(
                    &self.file,
                    "campaign.slew_duration",
                    format!(
                        "is {duration:?} s: {e}; allowed: a slew_duration >= t_f,min = {tf_min:?} s"
                    ),
                );
            }
            CampaignError::DynamicNotAvailable => "campaign.strategies",
            CampaignError::DynamicModel => "plan.model",
            CampaignError::NoTargets => "campaign.targets",
            CampaignError::AllOnAxis { .. } => "campaign.targets",
            CampaignError::Blocked { ref name, .. } => {
                return self.blocked_error(name, &e.to_string());
            }
            CampaignError::InOrbit { .. } => "environment",
        };
        SceneError::new(&self.file, field, e.to_string())
    }

    /// "the rotation" of a one-rotation scene, else "rotation k of n".
    fn rotation_of(&self, rotation: usize) -> String {
        if self.rotations.len() == 1 {
            "the rotation".to_string()
        } else {
            format!("rotation {} of {}", rotation + 1, self.rotations.len())
        }
    }

    /// A duration below t_f,min (below it eq. 12 has no root; ACC section 4 for the dynamic
    /// point), against the rotation's duration, naming the rotation point t_f,min was taken at.
    fn duration_error(
        &self,
        rotation: usize,
        duration: f64,
        tf_min: f64,
        at_best_point: bool,
    ) -> SceneError {
        let basis = if self.plan.model == Model::AccDynamic {
            "for the dynamic point (ACC section 4: the widest spread and the least tau/M)"
        } else if at_best_point {
            "at the best rotation point (the least t_f,min over every rotation point)"
        } else {
            "at the given rotation point"
        };
        let overflow = if tf_min.is_finite() {
            ""
        } else {
            " (t_f,min overflows: the formation's size, masses or thrusts are out of range)"
        };
        SceneError::new(
            &self.file,
            self.rotation_field(rotation, "duration"),
            format!(
                "is {duration:?} s, below t_f,min = {tf_min:?} s of {} {basis}; allowed: a duration >= t_f,min = {tf_min:?} s{overflow}",
                self.rotation_of(rotation)
            ),
        )
    }

    /// A tank too small for a rotation, against the fuel of spacecraft `name`; after the first
    /// rotation it says how much of the tank the earlier rotations left.
    /// A spacecraft's thrusters cannot push where the rotation needs: against its thruster list.
    pub(crate) fn blocked_error(&self, name: &str, what: &str) -> SceneError {
        let i = self
            .spacecraft
            .iter()
            .position(|s| s.name == name)
            .unwrap_or(0);
        SceneError::new(
            &self.file,
            format!("spacecraft[{}].thrusters", i + 1),
            format!(
                "{what}; allowed: thrusters that push wherever the rotation needs (or another rotation point or rotation)"
            ),
        )
    }

    fn fuel_error(
        &self,
        rotation: usize,
        name: &str,
        needed: f64,
        available: f64,
        at_best_point: bool,
    ) -> SceneError {
        let i = self
            .spacecraft
            .iter()
            .position(|s| s.name == name)
            .unwrap_or(0);
        let basis = if at_best_point {
            "even at the best rotation point (no rotation point keeps every tank from running dry)"
        } else {
            "at the given rotation point"
        };
        let has = if rotation == 0 {
            format!("is {available:?} kg")
        } else {
            format!(
                "is {:?} kg, of which {available:?} kg is left when {} starts",
                self.spacecraft[i].fuel,
                self.rotation_of(rotation)
            )
        };
        SceneError::new(
            &self.file,
            format!("spacecraft[{}] ({name}).fuel", i + 1),
            format!(
                "{has}, but {} needs {needed:?} kg of spacecraft {name} {basis}; allowed: enough fuel for the plan (or another rotation point or duration)",
                self.rotation_of(rotation)
            ),
        )
    }

    /// `rotation[k].field`, or `random_rotations.field` for a generated rotation (a campaign's
    /// retarget: `campaign.slew_duration`).
    fn rotation_field(&self, index: usize, field: &str) -> String {
        let explicit = self.explicit_rotations;
        if self.campaign.is_some() {
            format!(
                "campaign.slew_duration (retarget {} of the first pass)",
                index + 1
            )
        } else if index < explicit {
            format!("rotation[{}].{field}", index + 1)
        } else {
            format!(
                "random_rotations.{field} (rotation {} of the sequence)",
                index + 1
            )
        }
    }
}
