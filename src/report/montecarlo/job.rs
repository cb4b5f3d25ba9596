//! A Monte Carlo job as flown and as its shards are read back: what identifies it, its runs, the
//! nominal runs, the `--compare` choices and a campaign job's setup.

use serde::{Deserialize, Serialize};

use crate::scene::Scene;
use crate::sim::engine::Dynamics;
use crate::sim::model::Strategy;
use crate::sim::montecarlo::RunRecord;
use crate::sim::montecarlo::campaign::{CampaignRun, LifetimeSummary};
use crate::sim::orbit::DynamicsKind;

/// The rotation point a `--compare` row flew: the scene's own, or one of the choices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ComparedPoint {
    Scene,
    Choice(Strategy),
}

impl std::fmt::Display for ComparedPoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ComparedPoint::Scene => f.pad("scene"),
            ComparedPoint::Choice(s) => f.pad(s.as_str()),
        }
    }
}

impl Serialize for ComparedPoint {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for ComparedPoint {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let word = String::deserialize(d)?;
        match word.as_str() {
            "scene" => Ok(ComparedPoint::Scene),
            w => w
                .parse()
                .map(ComparedPoint::Choice)
                .map_err(serde::de::Error::custom),
        }
    }
}

/// What identifies a job: the scene (its name, a fingerprint of its parsed values, its
/// spacecraft), the seed, the runs asked for and the dynamics. Shards merge only if these agree.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JobHeader {
    pub scene: String,
    pub fingerprint: String,
    pub spacecraft: Vec<String>,
    pub seed: u64,
    pub runs_requested: u64,
    pub dynamics: DynamicsKind,
    pub mean_motion: f64,
}

impl JobHeader {
    pub fn new(scene: &Scene, seed: u64, runs: u64) -> Self {
        let (dynamics, mean_motion) = match scene.montecarlo.dynamics {
            Dynamics::Free => (DynamicsKind::Free, 0.0),
            Dynamics::Hill { mean_motion } => (DynamicsKind::Hill, mean_motion),
            Dynamics::Orbit(e) => (e.kind(), e.orbit.map_or(0.0, |o| o.mean_motion())),
        };
        JobHeader {
            scene: scene.name.clone(),
            fingerprint: fingerprint(scene),
            spacecraft: scene.spacecraft.iter().map(|s| s.name.clone()).collect(),
            seed,
            runs_requested: runs,
            dynamics,
            mean_motion,
        }
    }
}

/// FNV-1a (64 bits) of the scene's parsed values as `Debug` writes them (every f64 exactly):
/// the same for the same scene however its file is spelled or commented.
pub fn fingerprint(scene: &Scene) -> String {
    // A spacecraft of the papers' hardware, and the default control period, are written as they
    // were before dry masses, thrusters and pulses existed, so that their shards keep their
    // fingerprint.
    let spacecraft = format!("{:?}", scene.spacecraft)
        .replace(", dry_mass: None", "")
        .replace(", thrusters: None", "");
    let simulation = format!("{:?}", scene.simulation).replace(
        &format!(
            ", control_period: {:?}",
            crate::limits::DEFAULT_CONTROL_PERIOD_S
        ),
        "",
    );
    let text = format!(
        "{}|{:?}|{:?}|{}|{:?}|{:?}",
        spacecraft,
        scene.rotations,
        scene.plan,
        simulation,
        scene.montecarlo.dispersions,
        scene.montecarlo.dynamics
    );
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The part of shard K of N that merge needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardPart {
    pub index: u64,
    pub count: u64,
    pub records: Vec<RunRecord>,
}

/// A job's outcome: its header, the runs flown (in run order), the nominal run under the chosen
/// dynamics, the free-space plan in free space (and, in orbit, in the same dynamics), and the
/// shard it was, if any.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MonteCarloResult {
    pub header: JobHeader,
    pub records: Vec<RunRecord>,
    pub nominal: RunRecord,
    /// The scene planned as if in free space, flown in free space (the papers' numbers).
    pub nominal_free_space: RunRecord,
    /// In orbit: the free-space plan flown, without error, in the scene's dynamics (what the
    /// orbit-aware plan is measured against).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_space_plan: Option<RunRecord>,
    /// With on/off thrusters, the nominal run flown with every thruster throttled (what the
    /// pulses cost).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nominal_throttled: Option<RunRecord>,
    pub shard: Option<(u64, u64)>,
    /// `--compare`: the same runs under each rotation-point choice (empty without it).
    #[serde(default)]
    pub compare: Vec<CompareEntry>,
}

/// One rotation-point choice of `--compare`, flown over the same drawn errors as the scene's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CompareEntry {
    /// `scene`, `centroid`, `min-fuel` or `equalised`.
    pub strategy: ComparedPoint,
    /// The first rotation's planned point.
    pub rotation_point: [f64; 3],
    pub records: Vec<RunRecord>,
}

/// What a campaign job flew besides its header: the strategies in order, the planner's lifetime
/// of each, the reserve, and every strategy's closed-loop flight without errors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignSetup {
    pub strategies: Vec<Strategy>,
    pub nominal_lifetime: Vec<usize>,
    pub reserve: f64,
    pub nominal: CampaignRun,
}

/// A campaign job's outcome (`pivot montecarlo` of a scene with `[campaign]`).
#[derive(Clone, Debug, PartialEq)]
pub struct CampaignMonteCarlo {
    pub header: JobHeader,
    pub setup: CampaignSetup,
    pub records: Vec<CampaignRun>,
    pub shard: Option<(u64, u64)>,
}

/// The part of a campaign shard that merge needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignShardPart {
    pub index: u64,
    pub count: u64,
    pub records: Vec<CampaignRun>,
}

/// The header of a campaign job: its fingerprint also covers the `[campaign]` table, so shards of
/// campaigns that differ only there do not merge.
pub fn campaign_header(scene: &Scene, seed: u64, runs: u64) -> JobHeader {
    let mut h = JobHeader::new(scene, seed, runs);
    let text = format!("{}|{:?}", h.fingerprint, scene.campaign);
    let mut f: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        f ^= u64::from(b);
        f = f.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h.fingerprint = format!("{f:016x}");
    h
}

impl CampaignMonteCarlo {
    /// The summary of strategy `k`.
    pub fn summary(&self, k: usize) -> LifetimeSummary {
        let centroid = self
            .setup
            .strategies
            .iter()
            .position(|s| *s == Strategy::Centroid);
        let nominal = self.setup.nominal_lifetime[k];
        let n = self.header.spacecraft.len();
        LifetimeSummary::of(&self.records, (k, nominal, centroid), n)
    }
}

/// A Monte Carlo job's result: a plain scene's runs or a campaign scene's (what a shard file
/// holds, too).
pub enum MonteCarloOutcome {
    Plain(Box<MonteCarloResult>),
    Campaign(Box<CampaignMonteCarlo>),
}
