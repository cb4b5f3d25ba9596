//! What an HTML replay plays: a timeline sampled once, with the renderer's statics (colours,
//! names, sizes, ghosts, a swarm's detailed spacecraft), as plain data for the page's script.
//!
//! Between two samples the page does what [`crate::sim::timeline::SampledTimeline`] does:
//! cubic Hermite in position (from the sampled velocities), linear in fuel, the earlier sample's
//! thrust. Sample arrays travel as base64 of little-endian floats: half the size of decimals.

use base64::Engine as _;
use nalgebra::Vector3;
use serde::Serialize;

use crate::render::cpu::frame::THRUST_ARROW;
use crate::render::cpu::overlay::{caption_settings, legend_texts};
use crate::render::cpu::palette::{
    AXIS_COLOR, BACKGROUND, BORESIGHT_COLOR, FUEL_STOPS, GRID_COLOR, PATH_COLOR, POINT_COLOR,
    TARGET_COLOR, THRUST_COLOR, phase_rgb,
};
use crate::render::cpu::scene::{SWARM, SWARM_DETAIL, SceneStatics, TARGET_REACH, detail_of};
use crate::sim::snapshot::{CampaignState, Phase, Positions, Snapshot, SpacecraftState, Timeline};

/// Sample times x detailed spacecraft at most: a Table 1 plan is 8 000, a long campaign's 16
/// samples per retarget stay below it; above, the samples are thinned evenly.
const REPLAY_STATES: usize = 250_000;
/// Sample times of a swarm at most: its trails are the renderer's longest (240 samples).
const REPLAY_SWARM_SAMPLES: usize = 240;
/// Positions of every spacecraft of a swarm that flies on its own (no rigid motion), at most.
const REPLAY_ALL_STATES: usize = 500_000;

/// The replay's data, serialised into the page.
#[derive(Debug, Serialize)]
pub struct Replay {
    pub scene: String,
    /// The caption's settings line (mu, model, orbit).
    pub settings: String,
    pub duration: f64,
    pub names: Vec<String>,
    pub colors: Vec<[f32; 3]>,
    pub initial_fuel: Vec<f64>,
    pub style: ReplayStyle,
    /// Start, end and phase of every phase of every rotation.
    pub phases: Vec<(f64, f64, &'static str)>,
    pub rotation_boundaries: Vec<f64>,
    /// Subtracted from every stored position (m), so that f32 keeps the scene's precision.
    pub origin: [f64; 3],
    /// The spacecraft whose states are sampled (all of a formation; every k-th of a swarm).
    pub detail: Vec<usize>,
    pub times: Vec<f64>,
    /// `[k][j][xyz]` of `detail[j]` at `times[k]`, f32, relative to `origin`.
    pub positions: String,
    pub velocities: String,
    pub thrust: String,
    /// `[k][j]` kg, f64.
    pub fuel: String,
    /// `[k][xyz]`, f64, relative to `origin`.
    pub rotation_point: String,
    pub rotation_point_velocity: String,
    /// `[k][xyz]`, f32 unit vectors.
    pub axis: String,
    /// `[k]` rad, f64.
    pub angle_turned: String,
    pub angle_total: String,
    /// `[k]`, f32 (small integers).
    pub rotation_index: String,
    pub limiting: String,
    pub phase: String,
    pub campaign: Option<ReplayCampaign>,
    /// Every spacecraft of a swarm (more than the renderer's label limit), else None.
    pub swarm: Option<ReplaySwarm>,
}

/// The renderer's sizes and colours (sRGB 0..1), one definition each.
#[derive(Debug, Serialize)]
pub struct ReplayStyle {
    pub sphere_radius: f32,
    pub radius: f32,
    pub background: [f64; 3],
    /// The longest thrust arrow in maneuver radii (lengths go as the thrust's square root).
    pub arrow_scale: f32,
    pub grid_spacing: f32,
    pub thrust_max: f64,
    pub axis: [f32; 3],
    pub point: [f32; 3],
    pub path: [f32; 3],
    pub grid: [f32; 3],
    pub thrust: [f32; 4],
    pub target: [f32; 3],
    pub boresight: [f32; 3],
    pub target_reach: f32,
    /// spin-up, coast, spin-down, done.
    pub phase_colors: [[f32; 3]; 4],
    pub fuel_stops: Vec<(f32, [f32; 3])>,
    /// Labels and ghosts are drawn up to this many spacecraft (the renderer's limit).
    pub label_limit: usize,
    /// The legend's texts with numbers: thrust arrows, grid, point cloud.
    pub thrust_label: Option<String>,
    pub grid_label: Option<String>,
    pub cloud_label: Option<String>,
}

/// A campaign's state at each sample.
#[derive(Debug, Serialize)]
pub struct ReplayCampaign {
    pub strategy: &'static str,
    pub retargets: usize,
    pub reserve: f64,
    /// `[k]`, f32: the retarget under way.
    pub retarget: String,
    /// `[k][xyz]`, f32 unit vectors.
    pub target: String,
    pub boresight: String,
}

/// Where every spacecraft of a swarm is: the positions at t = 0 and the formation's rigid
/// motion at each sample, or (a swarm that flies on its own) every position at every `stride`-th
/// sample.
#[derive(Debug, Serialize)]
pub struct ReplaySwarm {
    /// `[i][xyz]`, f32, relative to `origin`.
    pub base: String,
    /// `[k][qx qy qz qw tx ty tz]`, f64: p(t) = q p(0) + t in world coordinates; empty where the
    /// formation is not rigid.
    pub pose: String,
    pub stride: usize,
    /// `[m][i][xyz]`, f32, at `times[m * stride]`; empty where `pose` is given.
    pub each: String,
    /// Drawn as points rather than spheres (above the renderer's point-cloud limit).
    pub cloud: bool,
}

fn b64_f32(v: impl IntoIterator<Item = f32>) -> String {
    let bytes: Vec<u8> = v.into_iter().flat_map(f32::to_le_bytes).collect();
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

fn b64_f64(v: impl IntoIterator<Item = f64>) -> String {
    let bytes: Vec<u8> = v.into_iter().flat_map(f64::to_le_bytes).collect();
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

fn xyz32(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

fn phase_index(p: Phase) -> f32 {
    match p {
        Phase::SpinUp => 0.0,
        Phase::Coast => 1.0,
        Phase::SpinDown => 2.0,
        Phase::Done => 3.0,
    }
}

/// `times` thinned evenly to at most `max`, keeping the first and the last.
fn thinned(times: Vec<f64>, max: usize) -> Vec<f64> {
    if times.len() <= max.max(2) {
        return times;
    }
    let last = times.len() - 1;
    let keep = max.max(2) - 1;
    (0..=keep).map(|j| times[j * last / keep]).collect()
}

/// The replay of `timeline` sampled at `times` (sorted, within its duration).
pub fn replay(timeline: &dyn Timeline, times: Vec<f64>) -> Replay {
    let statics = SceneStatics::new(timeline);
    let n = statics.n;
    let detail = if n > SWARM {
        detail_of(timeline, n, SWARM_DETAIL)
    } else {
        (0..n).collect()
    };
    let most = REPLAY_STATES / detail.len().max(1);
    let times = thinned(
        times,
        if n > SWARM {
            most.min(REPLAY_SWARM_SAMPLES)
        } else {
            most
        },
    );
    let snaps: Vec<Snapshot> = times
        .iter()
        .map(|&t| timeline.sparse_snapshot(t, &detail).snapshot)
        .collect();
    let o = statics.origin;
    let local = |p: &Vector3<f64>| xyz32(&(p - o));
    let states = |f: &dyn Fn(&SpacecraftState) -> [f32; 3]| {
        b64_f32(snaps.iter().flat_map(|s| s.spacecraft.iter().flat_map(f)))
    };
    let per = |f: &dyn Fn(&Snapshot) -> f64| b64_f64(snaps.iter().map(f));
    let per32 = |f: &dyn Fn(&Snapshot) -> f32| b64_f32(snaps.iter().map(f));
    let info = &statics.info;
    Replay {
        scene: info.scene_name.clone(),
        settings: caption_settings(&statics),
        duration: statics.duration,
        names: statics.names.clone(),
        colors: statics.colors.clone(),
        initial_fuel: info.initial_fuel.clone(),
        style: style(&statics),
        phases: statics
            .phase_spans
            .iter()
            .map(|&(a, b, p)| (a, b, p.label()))
            .collect(),
        rotation_boundaries: info.rotation_boundaries.clone(),
        origin: [o.x, o.y, o.z],
        positions: states(&|c| local(&c.position)),
        velocities: states(&|c| xyz32(&c.velocity)),
        thrust: states(&|c| xyz32(&c.thrust)),
        fuel: b64_f64(
            snaps
                .iter()
                .flat_map(|s| s.spacecraft.iter().map(|c| c.fuel)),
        ),
        rotation_point: b64_f64(snaps.iter().flat_map(|s| (s.rotation_point - o).data.0[0])),
        rotation_point_velocity: b64_f64(
            snaps
                .iter()
                .flat_map(|s| s.rotation_point_velocity.data.0[0]),
        ),
        axis: b64_f32(snaps.iter().flat_map(|s| xyz32(&s.axis))),
        angle_turned: per(&|s| s.angle_turned),
        angle_total: per(&|s| s.angle_total),
        rotation_index: per32(&|s| s.rotation_index as f32),
        limiting: per32(&|s| s.limiting_spacecraft as f32),
        phase: per32(&|s| phase_index(s.phase)),
        campaign: campaign(&snaps),
        swarm: (n > SWARM).then(|| swarm(timeline, &statics, &times)),
        detail,
        times,
    }
}

fn style(st: &SceneStatics) -> ReplayStyle {
    let [thrust_label, grid_label, cloud_label] = legend_texts(st);
    ReplayStyle {
        thrust_label,
        grid_label,
        cloud_label,
        sphere_radius: st.sphere_radius,
        radius: st.radius,
        background: BACKGROUND,
        arrow_scale: THRUST_ARROW,
        grid_spacing: st.grid_spacing,
        thrust_max: st.thrust_max,
        axis: AXIS_COLOR,
        point: POINT_COLOR,
        path: PATH_COLOR,
        grid: GRID_COLOR,
        thrust: THRUST_COLOR,
        target: TARGET_COLOR,
        boresight: BORESIGHT_COLOR,
        target_reach: TARGET_REACH,
        phase_colors: [Phase::SpinUp, Phase::Coast, Phase::SpinDown, Phase::Done].map(phase_rgb),
        fuel_stops: FUEL_STOPS.to_vec(),
        label_limit: SWARM,
    }
}

fn campaign(snaps: &[Snapshot]) -> Option<ReplayCampaign> {
    let first = snaps.first()?.campaign.as_ref()?;
    let last = snaps.last()?.campaign.as_ref()?;
    let of = |f: &dyn Fn(&CampaignState) -> [f32; 3]| {
        b64_f32(
            snaps
                .iter()
                .flat_map(|s| s.campaign.as_ref().map_or([0.0; 3], f)),
        )
    };
    Some(ReplayCampaign {
        strategy: first.strategy.as_str(),
        retargets: last.retargets,
        reserve: first.reserve,
        retarget: b64_f32(
            snaps
                .iter()
                .map(|s| s.campaign.as_ref().map_or(0.0, |c| c.retarget as f32)),
        ),
        target: of(&|c| xyz32(&c.target)),
        boresight: of(&|c| xyz32(&c.boresight)),
    })
}

/// Every spacecraft of a swarm: its rigid motion where it has one, else its positions at a
/// stride of the samples that keeps them within [`REPLAY_ALL_STATES`].
fn swarm(timeline: &dyn Timeline, st: &SceneStatics, times: &[f64]) -> ReplaySwarm {
    let o = st.origin;
    let base_world: Vec<Vector3<f64>> = timeline
        .snapshot(0.0)
        .spacecraft
        .iter()
        .map(|c| c.position)
        .collect();
    let base = b64_f32(base_world.iter().flat_map(|p| xyz32(&(p - o))));
    let cloud = st.cloud.is_some();
    let poses: Option<Vec<_>> = times.iter().map(|&t| timeline.pose(t)).collect();
    if let Some(poses) = poses {
        let pose = b64_f64(poses.iter().flat_map(|p| {
            let q = nalgebra::UnitQuaternion::from_rotation_matrix(&p.rotation);
            [
                q.i,
                q.j,
                q.k,
                q.w,
                p.translation.x,
                p.translation.y,
                p.translation.z,
            ]
        }));
        return ReplaySwarm {
            base,
            pose,
            stride: 1,
            each: String::new(),
            cloud,
        };
    }
    let n = st.n.max(1);
    let stride = (times.len() * n).div_ceil(REPLAY_ALL_STATES).max(1);
    let each = b64_f32(times.iter().step_by(stride).flat_map(|&t| {
        match timeline.sparse_snapshot(t, &[]).positions {
            Positions::Each(ps) => ps.iter().map(|p| xyz32(&(p - o))).collect::<Vec<_>>(),
            Positions::Rigid(pose) => base_world
                .iter()
                .map(|p| xyz32(&(pose.apply(p) - o)))
                .collect(),
        }
        .into_iter()
        .flatten()
    }));
    ReplaySwarm {
        base,
        pose: String::new(),
        stride,
        each,
        cloud,
    }
}
