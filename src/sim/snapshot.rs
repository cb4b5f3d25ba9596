//! The state of a maneuver at one instant: the only thing a renderer or viewer reads.
//!
//! Everything is in the inertial frame C_O, SI units (m, m/s, N, kg, rad, s).

use nalgebra::Vector3;
use serde::Serialize;

use super::campaign::Strategy;
use super::model::Model;

/// Phase of the bang-off-bang profile (JGCD eq. 7, ACC eq. 6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Phase {
    /// phi'' = +alpha: the formation spins up.
    SpinUp,
    /// phi'' = 0: constant rate, only centripetal thrust.
    Coast,
    /// phi'' = -alpha: the formation spins down.
    SpinDown,
    /// After the last rotation: the formation is at rest.
    Done,
}

impl Phase {
    pub fn label(self) -> &'static str {
        match self {
            Phase::SpinUp => "spin-up",
            Phase::Coast => "coast",
            Phase::SpinDown => "spin-down",
            Phase::Done => "done",
        }
    }
}

/// One spacecraft at time t.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpacecraftState {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    /// Thrust vector T_l (N) applied at t; zero once the tank is empty (eq. 1).
    pub thrust: Vector3<f64>,
    /// Fuel left f_l(t) (kg).
    pub fuel: f64,
    /// The tank ran empty at or before t.
    pub dry: bool,
}

/// The maneuver at time t (measured from the start of the first rotation).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Snapshot {
    pub t: f64,
    /// Index of the rotation of the sequence that is under way (the last one once done).
    pub rotation_index: usize,
    /// Same order as the scene's spacecraft.
    pub spacecraft: Vec<SpacecraftState>,
    /// r_R(t): a point of the rotation axis.
    pub rotation_point: Vector3<f64>,
    /// dr_R/dt: zero for a fixed point, non-zero for the dynamic point (ACC section 4).
    pub rotation_point_velocity: Vector3<f64>,
    /// Unit vector z of the current rotation.
    pub axis: Vector3<f64>,
    /// phi(t): angle turned so far in the current rotation (rad).
    pub angle_turned: f64,
    /// phi-hat: the whole angle of the current rotation (rad).
    pub angle_total: f64,
    pub phase: Phase,
    /// Index of the limiting spacecraft beta (JGCD eq. 5) of the current rotation.
    pub limiting_spacecraft: usize,
    /// Where the snapshot is one of a campaign's (None for a scene's plan or its flight).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub campaign: Option<CampaignState>,
}

/// A campaign's state at t: which retarget is under way, where it points, where it must point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CampaignState {
    #[serde(serialize_with = "spelled")]
    pub strategy: Strategy,
    /// 1-based number of the retarget under way (0 where the campaign flew none).
    pub retarget: usize,
    /// Retargets the strategy completed: the last one is the timeline's end.
    pub retargets: usize,
    /// Unit target direction t of the retarget under way.
    pub target: Vector3<f64>,
    /// Unit boresight b(t): R(z, phi(t)) b_0, on t once the retarget is done.
    pub boresight: Vector3<f64>,
    /// Fuel every tank must keep (kg): the campaign ends before a tank goes below it.
    pub reserve: f64,
}

fn spelled<S: serde::Serializer>(s: &Strategy, out: S) -> Result<S::Ok, S::Error> {
    out.serialize_str(s.as_str())
}

/// What does not change with t: names, capacities, the time line's extent.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimelineInfo {
    pub scene_name: String,
    pub spacecraft_names: Vec<String>,
    /// f_l(t_0) at the start of the whole maneuver (kg): 100 % of a fuel bar.
    pub initial_fuel: Vec<f64>,
    /// Thrust limit tau_l (N) of each spacecraft.
    pub max_thrust: Vec<f64>,
    /// Weight mu of the cost (JGCD eq. 2).
    pub mu: f64,
    /// The planner; `Display` gives its one spelling.
    pub model: Model,
    /// Start time of each rotation and the end of the last one (s): len = rotations + 1.
    pub rotation_boundaries: Vec<f64>,
}

impl TimelineInfo {
    pub fn duration(&self) -> f64 {
        self.rotation_boundaries.last().copied().unwrap_or(0.0)
    }
}

/// Anything that can be asked for a snapshot at any t: the plan (analytic) or a simulation (sampled).
pub trait Timeline: Send + Sync {
    fn info(&self) -> &TimelineInfo;
    /// The state at t, clamped to [0, duration].
    fn snapshot(&self, t: f64) -> Snapshot;
    /// Phase switching times of every rotation (s), for shading a time line.
    fn phase_spans(&self) -> Vec<(f64, f64, Phase)>;
}
