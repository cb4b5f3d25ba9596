//! The state of a maneuver at one instant: the only thing a renderer or viewer reads.
//!
//! Everything is in the inertial frame C_O, SI units (m, m/s, N, kg, rad, s).

use nalgebra::{Rotation3, Unit, UnitQuaternion, Vector3};
use serde::Serialize;

use super::model::Model;
use super::model::Strategy;
use super::orbit::Environment;
use super::thruster_set::ThrusterSet;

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

impl SpacecraftState {
    /// Drawn as dry: the tank ran empty, or its (finite) fuel is gone.
    pub fn empty(&self) -> bool {
        self.dry || (self.fuel.is_finite() && self.fuel <= 0.0)
    }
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
    /// Each spacecraft's thrusters fixed in the body (None: thrust in any direction).
    #[serde(skip)]
    pub thrusters: Vec<Option<std::sync::Arc<ThrusterSet>>>,
    /// The body frames at each rotation's start, turned from the scene's (empty: the scene's).
    #[serde(skip)]
    pub attitudes: Vec<UnitQuaternion<f64>>,
    /// Where the formation flies (the caption names an orbit).
    #[serde(skip)]
    pub environment: Environment,
}

impl TimelineInfo {
    pub fn duration(&self) -> f64 {
        self.rotation_boundaries.last().copied().unwrap_or(0.0)
    }

    /// The body frames of `snap`'s instant: its rotation's start turned by the angle turned so
    /// far about its axis.
    pub fn attitude_at(&self, snap: &Snapshot) -> UnitQuaternion<f64> {
        let start = self
            .attitudes
            .get(snap.rotation_index)
            .copied()
            .unwrap_or_else(UnitQuaternion::identity);
        let axis = Unit::try_new(snap.axis, 1e-12).unwrap_or(Vector3::z_axis());
        UnitQuaternion::from_axis_angle(&axis, snap.angle_turned) * start
    }
}

/// A rigid motion of the whole formation, p -> rotation p + translation: every spacecraft turns
/// about one axis through one point (JGCD eq. 7), so one motion places them all.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidPose {
    pub rotation: Rotation3<f64>,
    pub translation: Vector3<f64>,
}

impl RigidPose {
    pub fn identity() -> Self {
        RigidPose {
            rotation: Rotation3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// The turn by `angle` (rad) about `axis` through `point`.
    pub fn turn(point: &Vector3<f64>, axis: &Unit<Vector3<f64>>, angle: f64) -> Self {
        let rotation = Rotation3::from_axis_angle(axis, angle);
        RigidPose {
            rotation,
            translation: point - rotation * point,
        }
    }

    /// `self` done after `first`.
    pub fn after(&self, first: &RigidPose) -> RigidPose {
        RigidPose {
            rotation: self.rotation * first.rotation,
            translation: self.rotation * first.translation + self.translation,
        }
    }

    pub fn apply(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }
}

/// Where every spacecraft of a [`SparseSnapshot`] is.
#[derive(Clone, Debug, PartialEq)]
pub enum Positions {
    /// The formation moves as one body: position_l(t) = pose(position_l(0)).
    Rigid(RigidPose),
    /// Each spacecraft's own position, in the scene's order.
    Each(Vec<Vector3<f64>>),
}

/// A snapshot for a swarm: the states of a few spacecraft, the fuel of all, and where all are
/// (one rigid motion where the formation is rigid). A swarm's frame reads this, not 10^6 states.
#[derive(Clone, Debug, PartialEq)]
pub struct SparseSnapshot {
    /// Everything of the snapshot, but `spacecraft` holds the states of `which` only, in order.
    pub snapshot: Snapshot,
    /// Indices of the spacecraft in `snapshot.spacecraft`.
    pub which: Vec<usize>,
    pub positions: Positions,
    /// f_l(t) of every spacecraft (kg).
    pub fuel: Vec<f64>,
    /// Every spacecraft's tank ran empty at or before t.
    pub dry: Vec<bool>,
}

impl SparseSnapshot {
    /// Cut from a whole snapshot (`which` entries past its spacecraft are dropped).
    pub fn from_full(mut full: Snapshot, which: &[usize]) -> Self {
        let all = std::mem::take(&mut full.spacecraft);
        let which: Vec<usize> = which.iter().copied().filter(|&i| i < all.len()).collect();
        full.spacecraft = which.iter().map(|&i| all[i].clone()).collect();
        SparseSnapshot {
            snapshot: full,
            which,
            positions: Positions::Each(all.iter().map(|s| s.position).collect()),
            fuel: all.iter().map(|s| s.fuel).collect(),
            dry: all.iter().map(|s| s.dry).collect(),
        }
    }
}

/// Anything that can be asked for a snapshot at any t: the plan (analytic) or a simulation (sampled).
pub trait Timeline: Send + Sync {
    fn info(&self) -> &TimelineInfo;
    /// The state at t, clamped to [0, duration].
    fn snapshot(&self, t: f64) -> Snapshot;
    /// Phase switching times of every rotation (s), for shading a time line.
    fn phase_spans(&self) -> Vec<(f64, f64, Phase)>;
    /// The formation's motion from t = 0 to t (clamped), where it moves as one rigid body (a
    /// fixed point's plan, eq. 7); `None` where each spacecraft flies on its own.
    fn pose(&self, _t: f64) -> Option<RigidPose> {
        None
    }
    /// The snapshot at t with the states of `which` only and every spacecraft's fuel and place:
    /// what a swarm's frame reads. Cut from [`Self::snapshot`] unless a time line knows better.
    fn sparse_snapshot(&self, t: f64, which: &[usize]) -> SparseSnapshot {
        SparseSnapshot::from_full(self.snapshot(t), which)
    }
}
