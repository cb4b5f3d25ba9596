//! The scene file as serde reads it: one type for each table, every field as written (unknown
//! fields rejected). The validator (`validate/`) turns them into the core's types.

use serde::Deserialize;

use super::settings::RenderSettings;

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawScene {
    pub name: Option<String>,
    pub description: Option<String>,
    pub defaults: Option<RawSpacecraftFields>,
    #[serde(default)]
    pub spacecraft: Vec<RawSpacecraftFields>,
    #[serde(default)]
    pub rotation: Vec<RawRotation>,
    pub random_rotations: Option<RawRandomRotations>,
    pub random_spacecraft: Option<RawRandomSpacecraft>,
    pub plan: Option<RawPlan>,
    pub simulation: Option<RawSimulation>,
    pub render: Option<RenderSettings>,
    pub campaign: Option<RawCampaign>,
    pub dispersions: Option<RawDispersions>,
    pub environment: Option<RawEnvironment>,
    pub export: Option<RawExport>,
}

#[derive(Deserialize, Debug, Default, Clone)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSpacecraftFields {
    pub name: Option<String>,
    pub position: Option<[f64; 3]>,
    pub mass: Option<f64>,
    /// The mass without fuel: the mass is `dry_mass + fuel` and falls as fuel burns.
    pub dry_mass: Option<f64>,
    pub max_thrust: Option<f64>,
    pub fuel: Option<f64>,
    pub gamma: Option<f64>,
    pub burn_rate: Option<f64>,
    /// Thrusters fixed in the body; a spacecraft's own list replaces the defaults'.
    pub thrusters: Option<Vec<RawThruster>>,
}

/// `[[defaults.thrusters]]`, `[[spacecraft.thrusters]]`: one thruster fixed in the body.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawThruster {
    /// The direction it pushes the spacecraft, in the body frame (normalised).
    pub direction: [f64; 3],
    pub max_thrust: f64,
    /// With it the thruster is on or off.
    pub minimum_impulse_bit: Option<f64>,
}

/// `[random_spacecraft]`: a seeded swarm added to the `[[spacecraft]]` list.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRandomSpacecraft {
    pub count: usize,
    pub seed: u64,
    /// Half-sizes of the box the positions are drawn in (m).
    pub extent: [f64; 3],
    /// Centre of the box (m).
    pub centre: Option<[f64; 3]>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRotation {
    pub quaternion: Option<[f64; 4]>,
    pub axis: Option<[f64; 3]>,
    pub angle_deg: Option<f64>,
    pub duration: Option<f64>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRandomRotations {
    pub count: usize,
    pub seed: u64,
    pub angle_deg: Option<[f64; 2]>,
    pub duration: f64,
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPlan {
    pub model: Option<String>,
    pub mu: Option<f64>,
    pub cost: Option<String>,
    pub rotation_point: Option<RawPoint>,
    pub search: Option<String>,
    pub lambda: Option<f64>,
    pub final_time: Option<String>,
    pub point_kp: Option<f64>,
    pub point_kd: Option<f64>,
}

/// `rotation_point`: the word `"optimal"` (or another word, rejected by the validator) or a point.
#[derive(Debug)]
pub(crate) enum RawPoint {
    Word(String),
    Point([f64; 3]),
}

impl<'de> Deserialize<'de> for RawPoint {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{Error, IgnoredAny, SeqAccess, Visitor};
        struct PointVisitor;
        impl<'de> Visitor<'de> for PointVisitor {
            type Value = RawPoint;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("\"optimal\" or a point [x, y, z] in metres")
            }
            fn visit_str<E: Error>(self, v: &str) -> Result<RawPoint, E> {
                Ok(RawPoint::Word(v.to_string()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawPoint, A::Error> {
                let mut p = [0.0; 3];
                for (i, c) in p.iter_mut().enumerate() {
                    *c = seq
                        .next_element::<f64>()?
                        .ok_or_else(|| A::Error::invalid_length(i, &self))?;
                }
                let mut n = 3;
                while seq.next_element::<IgnoredAny>()?.is_some() {
                    n += 1;
                }
                if n != 3 {
                    return Err(A::Error::invalid_length(n, &self));
                }
                Ok(RawPoint::Point(p))
            }
        }
        d.deserialize_any(PointVisitor)
    }
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSimulation {
    pub steps: Option<usize>,
    pub sample_every: Option<usize>,
    pub tracking_kp: Option<f64>,
    pub tracking_kd: Option<f64>,
    /// The on/off thrusters' control period (s).
    pub control_period: Option<f64>,
}

/// `[campaign]`: a retargeting schedule (docs/campaigns.md).
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCampaign {
    pub boresight: [f64; 3],
    pub targets: Option<Vec<[f64; 3]>>,
    pub random_targets: Option<RawRandomTargets>,
    pub slew_duration: f64,
    pub reserve: Option<f64>,
    pub repeat: Option<bool>,
    pub order: Option<String>,
    pub roll: Option<String>,
    pub strategies: Option<Vec<String>>,
    pub dwell: Option<f64>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRandomTargets {
    pub count: usize,
    pub seed: u64,
}

/// `[dispersions]`: the 1-sigma errors of `pivot montecarlo` (docs/montecarlo.md).
#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDispersions {
    pub runs: Option<u64>,
    pub seed: Option<u64>,
    pub thrust_scale: Option<f64>,
    pub thrust_misalignment_deg: Option<f64>,
    pub mass: Option<f64>,
    pub fuel: Option<f64>,
    pub burn_rate: Option<f64>,
    pub position_noise: Option<f64>,
    pub velocity_noise: Option<f64>,
    pub initial_position: Option<f64>,
    pub initial_velocity: Option<f64>,
    pub distribution: Option<String>,
}

/// `[environment]`: free space, or the reference orbit at the origin and what the formation
/// holds in it.
#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawEnvironment {
    pub dynamics: Option<String>,
    /// `"hill"`: n (rad/s), or the circular orbit's radius (m).
    pub mean_motion: Option<f64>,
    pub orbit_radius: Option<f64>,
    /// `"elliptic"`: a (m), e, and the true anomaly at t = 0 (degrees).
    pub semi_major_axis: Option<f64>,
    pub eccentricity: Option<f64>,
    pub true_anomaly_deg: Option<f64>,
    pub hold: Option<String>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawExport {
    pub epoch: Option<String>,
    pub center_name: Option<String>,
    pub ref_frame: Option<String>,
    pub origin: Option<[f64; 3]>,
}
