//! What planning gives: the plan of one rotation and of a sequence, where a rotation starts, and
//! why one cannot be planned (the planner itself is `plan`).

use nalgebra::{UnitQuaternion, Vector3};

use super::engine::{DryEvent, Sample};
use super::model::{Fleet, PlanSettings, Rotation, Spacecraft};
use super::profile::{Profile, RootCase};

/// Why a rotation cannot be planned.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error(
        "rotation {rotation}: duration {duration} s is below t_f,min = {tf_min:.6} s{where_}",
        rotation = rotation + 1,
        where_ = if *at_best_point { " (the least over every rotation point)" } else { " at the given rotation point" }
    )]
    DurationTooShort {
        rotation: usize,
        duration: f64,
        tf_min: f64,
        at_best_point: bool,
    },
    #[error(
        "rotation {rotation}: spacecraft {name} would need {needed:.6} kg of fuel but has {available:.6} kg{where_}",
        rotation = rotation + 1,
        where_ = if *at_best_point { " at the best rotation point: no rotation point keeps every tank from running dry" } else { " at the given rotation point" }
    )]
    InsufficientFuel {
        rotation: usize,
        name: String,
        needed: f64,
        available: f64,
        at_best_point: bool,
    },
    #[error(
        "rotation {rotation}: spacecraft {name} needs {needed:.3e} m/s^2 to hold its place against the relative gravity, and its thrust gives {available:.3e} m/s^2: no duration flies this scene",
        rotation = rotation + 1
    )]
    HoldingBeyondThrust {
        rotation: usize,
        name: String,
        /// m/s^2.
        needed: f64,
        /// m/s^2.
        available: f64,
    },
    #[error(
        "rotation {rotation}: spacecraft {name} cannot follow the rotation at any duration: somewhere along its path the relative gravity alone needs more than its thrust gives{where_}",
        rotation = rotation + 1,
        where_ = if *at_best_point { ", from any rotation point tried" } else { ", about the given rotation point" }
    )]
    NoDurationInOrbit {
        rotation: usize,
        name: String,
        at_best_point: bool,
    },
    #[error(
        "plan.model = \"{model}\" plans in free space only; a scene with [environment] dynamics = \"{dynamics}\" is planned by model = \"jgcd\""
    )]
    FreeSpaceModel {
        model: crate::sim::model::Model,
        dynamics: crate::sim::orbit::DynamicsKind,
    },
    #[error("rotation {rotation}: every spacecraft lies on the rotation axis; nothing would move", rotation = rotation + 1)]
    AllOnAxis { rotation: usize },
    #[error(
        "rotation {rotation}: spacecraft {name} would have to push towards body direction ({x:.6}, {y:.6}, {z:.6}), where none of its thrusters pushes{where_}",
        rotation = rotation + 1,
        x = tidy(direction.x), y = tidy(direction.y), z = tidy(direction.z),
        where_ = if *at_best_point { ", from every rotation point tried" } else { ", at the given rotation point" }
    )]
    Blocked {
        rotation: usize,
        name: String,
        /// Unit, in the spacecraft's body frame.
        direction: Vector3<f64>,
        at_best_point: bool,
    },
}

/// A direction's component as printed: -0 (and round-off below the 6 decimals shown) as 0.
pub fn tidy(c: f64) -> f64 {
    if c.abs() < 5e-7 { 0.0 } else { c }
}

/// The plan of one rotation.
#[derive(Clone, Debug)]
pub struct RotationPlan {
    pub index: usize,
    pub rotation: Rotation,
    /// Start time within the sequence (s).
    pub start_time: f64,
    /// r_R: of the axis, the point nearest the formation's centroid (for the dynamic point: where it
    /// starts).
    pub rotation_point: Vector3<f64>,
    /// Where the dynamic point ends (equal to `rotation_point` for a fixed point).
    pub rotation_point_final: Vector3<f64>,
    pub centre_of_inverse_fuel_mass: Vector3<f64>,
    /// beta (eq. 5) at the start.
    pub limiting_spacecraft: usize,
    /// ||d_l|| (eq. 4) at the start.
    pub distances: Vec<f64>,
    /// K of eq. 12 (the acceleration bound of the model in use).
    pub k: f64,
    pub profile: Profile,
    pub root_case: RootCase,
    /// t_f,min at this rotation point (closed form) and by the paper's recursion (14)-(15).
    pub tf_min: f64,
    pub tf_min_recursion: f64,
    pub tf4: f64,
    /// J at the rotation point (eq. 2 or 3).
    pub cost: f64,
    pub fuel_initial: Vec<f64>,
    pub fuel_used: Vec<f64>,
    pub fuel_final: Vec<f64>,
    pub start_positions: Vec<Vector3<f64>>,
    pub end_positions: Vec<Vector3<f64>>,
    /// Evaluations of J the optimiser made (0 for a given point).
    pub evaluations: usize,
    /// For the dynamic point: the integrated trajectory (the plan is a simulation of the model).
    pub samples: Vec<Sample>,
    pub dry: Vec<DryEvent>,
    /// The spacecraft's body frames turned from the scene's at the rotation's start (identity
    /// for the first: they turn with the formation, rotation after rotation).
    pub attitude: UnitQuaternion<f64>,
    /// In orbit: the holding and the free-space point against this one (None in free space).
    pub in_orbit: Option<InOrbit>,
}

/// What a rotation in orbit adds to its plan.
#[derive(Clone, Debug, PartialEq)]
pub struct InOrbit {
    /// Each spacecraft's fuel (kg, constant mass) to hold the formation still for a day before
    /// the rotation (the day ending at its start) and after it (the day from its end).
    pub holding_fuel_per_day_before: Vec<f64>,
    pub holding_fuel_per_day_after: Vec<f64>,
    /// Where the free-space planner puts the point (None for a given point).
    pub free_space_point: Option<Vector3<f64>>,
    /// Each spacecraft's fuel flying the free-space point in this environment (None where no
    /// duration's profile flies it there, or for a given point).
    pub free_space_point_fuel_used: Option<Vec<f64>>,
    /// J (eq. 2 or 3) of the free-space point flown in this environment.
    pub free_space_point_cost: Option<f64>,
}

impl InOrbit {
    /// How far the point moved from the free-space optimum (m).
    pub fn point_shift(&self, point: &Vector3<f64>) -> Option<f64> {
        self.free_space_point.map(|p| (p - point).norm())
    }

    /// The total fuel saved against flying the free-space point in orbit (kg).
    pub fn fuel_saved(&self, fuel_used: &[f64]) -> Option<f64> {
        let free = self.free_space_point_fuel_used.as_ref()?;
        Some(free.iter().sum::<f64>() - fuel_used.iter().sum::<f64>())
    }
}

/// The plan of a whole sequence.
#[derive(Clone, Debug)]
pub struct ManeuverPlan {
    pub scene_name: String,
    /// The formation at the start, shared with the scene it was planned from.
    pub spacecraft: Fleet,
    pub settings: PlanSettings,
    pub rotations: Vec<RotationPlan>,
}

impl RotationPlan {
    /// The body frames when this rotation ends: its start's, turned by the rotation.
    pub fn attitude_after(&self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_axis_angle(&self.rotation.axis, self.rotation.angle) * self.attitude
    }
}

impl ManeuverPlan {
    /// The formation as rotation `r` of this plan starts it: the plan's spacecraft at its start
    /// positions with its initial fuel.
    pub fn formation_at(&self, r: &RotationPlan) -> Vec<Spacecraft> {
        self.spacecraft
            .iter()
            .enumerate()
            .map(|(i, s)| Spacecraft {
                position: r.start_positions[i],
                fuel: r.fuel_initial[i],
                ..s.clone()
            })
            .collect()
    }

    pub fn duration(&self) -> f64 {
        self.rotations
            .last()
            .map(|r| r.start_time + r.profile.duration)
            .unwrap_or(0.0)
    }

    /// Total fuel used per spacecraft over the sequence.
    pub fn cumulative_fuel_used(&self) -> Vec<f64> {
        let n = self.spacecraft.len();
        (0..n)
            .map(|i| self.rotations.iter().map(|r| r.fuel_used[i]).sum())
            .collect()
    }
}

/// Where a rotation starts besides the formation's positions and fuel: its time in the
/// sequence, the dynamic point's position and velocity (None: the planner places it), and the
/// spacecraft's attitude (body frames turned from the scene's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotationStart {
    pub time: f64,
    pub point: Option<(Vector3<f64>, Vector3<f64>)>,
    pub attitude: UnitQuaternion<f64>,
}

impl RotationStart {
    /// The first rotation of a sequence: at t = 0, the body frames the scene's.
    pub fn first() -> Self {
        RotationStart {
            time: 0.0,
            point: None,
            attitude: UnitQuaternion::identity(),
        }
    }
}
