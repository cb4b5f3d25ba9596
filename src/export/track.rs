//! The [`Track`] every format writes: the timeline sampled once, with its phase boundaries and
//! both ends always among the sample times.

use nalgebra::{Unit, UnitQuaternion, Vector3};

use crate::limits::{EXPORT_SAMPLES, EXPORT_STATES, EXPORT_STEP};
use crate::scene::Scene;
use crate::sim::closed_loop::simulate;
use crate::sim::model::Model;
use crate::sim::plan::ManeuverPlan;
use crate::sim::snapshot::Timeline;
use crate::sim::timeline::{CampaignTimeline, PlanTimeline, SampledTimeline};

/// Why a track cannot be sampled.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error("allowed: {range}")]
    Step { range: String },
    #[error(
        "allowed: a step that gives at most {max} sample times over the {duration:?} s maneuver"
    )]
    TooManySamples { max: u64, duration: f64 },
    #[error(
        "{times} sample times of {spacecraft} spacecraft are over {max} states; allowed: a step that gives at most {max} (sample times x spacecraft)"
    )]
    TooManyStates {
        max: u64,
        times: usize,
        spacecraft: usize,
    },
}

/// Samples closer than this are one (s): two microsecond epochs apart.
const MIN_SPACING: f64 = 2e-6;

/// The sampled maneuver, in the scene frame (m, m/s, s from t = 0).
#[derive(Clone, Debug)]
pub struct Track {
    pub scene_name: String,
    pub names: Vec<String>,
    pub times: Vec<f64>,
    /// `[k][i]`: spacecraft i at `times[k]`.
    pub positions: Vec<Vec<Vector3<f64>>>,
    pub velocities: Vec<Vec<Vector3<f64>>>,
    pub rotation_point: Vec<Vector3<f64>>,
    pub axis: Vec<Vector3<f64>>,
    /// The rigid formation's attitude relative to the scene frame: identity at t = 0, the product
    /// of the rotations' quaternions done so far (JGCD eq. 7's rotation by phi(t) about z).
    pub attitude: Vec<UnitQuaternion<f64>>,
    /// Start and end of every phase (spin-up, coast, spin-down) of every rotation.
    pub boundaries: Vec<f64>,
    pub point_moves: bool,
}

/// Samples the plan (or, with `closed_loop`, its closed-loop flight): at the timeline's own
/// samples (a fixed point's closed form at the closed loop's sample spacing), or every `step`
/// seconds; both with every phase boundary and both ends.
pub fn track(
    scene: &Scene,
    plan: ManeuverPlan,
    closed_loop: bool,
    step: Option<f64>,
) -> Result<Track, ExportError> {
    check_step(step)?;
    let prefix = attitude_prefix(&plan);
    let (timeline, own) = timeline_and_samples(scene, plan, closed_loop);
    sampled(timeline.as_ref(), step, &own, &prefix)
}

/// The plan's timeline (or its closed-loop flight's) and its own sample times, every phase
/// boundary and both ends among them: what every export samples.
pub fn timeline_samples(
    scene: &Scene,
    plan: ManeuverPlan,
    closed_loop: bool,
) -> (Box<dyn Timeline>, Vec<f64>) {
    let (timeline, own) = timeline_and_samples(scene, plan, closed_loop);
    let times = sample_times(timeline.as_ref(), None, &own).unwrap_or(own);
    (timeline, times)
}

fn timeline_and_samples(
    scene: &Scene,
    plan: ManeuverPlan,
    closed_loop: bool,
) -> (Box<dyn Timeline>, Vec<f64>) {
    let rotation_steps = rotation_steps(&plan, scene);
    if closed_loop {
        let tl = simulate(&plan, &scene.simulation_options(), &mut |_| {}).timeline;
        let own = tl.samples().iter().map(|s| s.t).collect();
        (Box::new(tl), own)
    } else if plan.settings.model == Model::AccDynamic {
        let tl = SampledTimeline::from_plan(&plan);
        let own = tl.samples().iter().map(|s| s.t).collect();
        (Box::new(tl), own)
    } else {
        let tl = PlanTimeline::new(plan);
        let own = grid(&tl, &rotation_steps);
        (Box::new(tl), own)
    }
}

/// A campaign's strategy over its whole schedule, as `pivot render` draws it: every retarget
/// after the other, sampled like a plan's rotations.
pub fn campaign_track(
    scene: &Scene,
    timeline: &CampaignTimeline,
    step: Option<f64>,
) -> Result<Track, ExportError> {
    check_step(step)?;
    let plan = timeline.plan();
    let own = grid(timeline, &rotation_steps(plan, scene));
    sampled(timeline, step, &own, &attitude_prefix(plan))
}

fn check_step(step: Option<f64>) -> Result<(), ExportError> {
    match step {
        Some(h) => EXPORT_STEP
            .check(h)
            .map(|_| ())
            .map_err(|e| ExportError::Step { range: e.0 }),
        None => Ok(()),
    }
}

/// Each rotation's start and the spacing the closed loop samples it at.
fn rotation_steps(plan: &ManeuverPlan, scene: &Scene) -> Vec<(f64, f64)> {
    let integration = scene.simulation.integration;
    let per = (integration.steps / integration.sample_every.max(1)).max(1);
    plan.rotations
        .iter()
        .map(|r| (r.start_time, r.profile.duration / per as f64))
        .collect()
}

/// The track at the sample times (`own`, or every `step` s), refused where it would be too big.
fn sampled(
    timeline: &dyn Timeline,
    step: Option<f64>,
    own: &[f64],
    prefix: &[UnitQuaternion<f64>],
) -> Result<Track, ExportError> {
    let times = sample_times(timeline, step, own)?;
    let spacecraft = timeline.info().spacecraft_names.len();
    if (times.len() as u64).saturating_mul(spacecraft as u64) > EXPORT_STATES {
        return Err(ExportError::TooManyStates {
            max: EXPORT_STATES,
            times: times.len(),
            spacecraft,
        });
    }
    Ok(fill(timeline, times, prefix))
}

/// The closed form's samples: each phase cut at the spacing the closed loop samples its rotation
/// at (`[simulation]` steps / sample_every per rotation).
fn grid(tl: &dyn Timeline, rotation_steps: &[(f64, f64)]) -> Vec<f64> {
    let mut out = Vec::new();
    for (a, b, _) in tl.phase_spans() {
        let k = rotation_steps
            .partition_point(|r| r.0 <= a)
            .saturating_sub(1);
        let h = rotation_steps.get(k).map_or(b - a, |r| r.1);
        let n = ((b - a) / h).round().max(1.0) as usize;
        out.extend((0..n).map(|j| a + (b - a) * j as f64 / n as f64));
    }
    out
}

/// The sorted, de-duplicated sample times: `own` (or every `step` s), every phase boundary and
/// both ends.
fn sample_times(
    tl: &dyn Timeline,
    step: Option<f64>,
    own: &[f64],
) -> Result<Vec<f64>, ExportError> {
    let duration = tl.info().duration();
    let t: Vec<f64> = match step {
        Some(h) => {
            let n = (duration / h).floor();
            if n + 2.0 > EXPORT_SAMPLES.max as f64 {
                return Err(ExportError::TooManySamples {
                    max: EXPORT_SAMPLES.max,
                    duration,
                });
            }
            (0..=n as u64).map(|k| k as f64 * h).collect()
        }
        None => own.to_vec(),
    };
    let mut fixed: Vec<f64> = tl.phase_spans().iter().flat_map(|s| [s.0, s.1]).collect();
    fixed.extend([0.0, duration]);
    let mut all: Vec<(f64, bool)> = t.into_iter().map(|x| (x, false)).collect();
    all.extend(fixed.into_iter().map(|x| (x, true)));
    all.retain(|x| x.0.is_finite() && (0.0..=duration).contains(&x.0));
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Epochs are written to the microsecond: closer samples would share one, so they are one
    // sample, and a phase boundary wins over a sample beside it.
    let mut t: Vec<(f64, bool)> = Vec::with_capacity(all.len());
    for x in all {
        match t.last_mut() {
            Some(last) if x.0 - last.0 < MIN_SPACING => {
                if x.1 && !last.1 {
                    *last = x;
                }
            }
            _ => t.push(x),
        }
    }
    let t: Vec<f64> = t.into_iter().map(|x| x.0).collect();
    Ok(t)
}

/// The attitude at the start of each rotation: the product of the rotations before it.
fn attitude_prefix(plan: &ManeuverPlan) -> Vec<UnitQuaternion<f64>> {
    let mut q = UnitQuaternion::identity();
    let mut out = vec![q];
    for r in &plan.rotations {
        q = UnitQuaternion::from_axis_angle(&r.rotation.axis, r.rotation.angle) * q;
        out.push(q);
    }
    out
}

fn fill(tl: &dyn Timeline, times: Vec<f64>, prefix: &[UnitQuaternion<f64>]) -> Track {
    let info = tl.info();
    let mut track = Track {
        scene_name: info.scene_name.clone(),
        names: info.spacecraft_names.clone(),
        times: Vec::with_capacity(times.len()),
        positions: Vec::with_capacity(times.len()),
        velocities: Vec::with_capacity(times.len()),
        rotation_point: Vec::with_capacity(times.len()),
        axis: Vec::with_capacity(times.len()),
        attitude: Vec::with_capacity(times.len()),
        boundaries: tl.phase_spans().iter().flat_map(|s| [s.0, s.1]).collect(),
        point_moves: false,
    };
    track.boundaries.dedup();
    for t in times {
        let s = tl.snapshot(t);
        let axis = Unit::new_normalize(s.axis);
        let turn = UnitQuaternion::from_axis_angle(&axis, s.angle_turned);
        track
            .attitude
            .push(turn * prefix[s.rotation_index.min(prefix.len() - 1)]);
        track
            .positions
            .push(s.spacecraft.iter().map(|c| c.position).collect());
        track
            .velocities
            .push(s.spacecraft.iter().map(|c| c.velocity).collect());
        track.rotation_point.push(s.rotation_point);
        track.axis.push(s.axis);
        track.times.push(t);
    }
    let p0 = track.rotation_point.first().copied().unwrap_or_default();
    let scale = track.positions[0]
        .iter()
        .map(|p| (p - p0).norm())
        .fold(1.0, f64::max);
    track.point_moves = track
        .rotation_point
        .iter()
        .any(|p| (p - p0).norm() > 1e-9 * scale);
    track
}
