//! The time-sampled result every front end reads: a snapshot at any t, cheap enough to query every
//! frame while scrubbing (a binary search and a few multiplications per spacecraft).

mod campaign;

pub use campaign::{CampaignTimeline, StrategyNotListed, campaign_strategy};

use nalgebra::{Unit, Vector3};

use super::engine::{Sample, rigid_reference};
use super::model::{Model, Spacecraft};
use super::plan::{ManeuverPlan, RotationPlan};
use super::profile::Profile;
use super::snapshot::{Phase, Snapshot, SpacecraftState, Timeline, TimelineInfo};

/// What a time line knows of one rotation of the sequence.
#[derive(Clone, Debug)]
pub struct Segment {
    pub start: f64,
    pub profile: Profile,
    pub axis: Unit<Vector3<f64>>,
    pub limiting_spacecraft: usize,
}

fn segment_index(segments: &[Segment], t: f64) -> usize {
    segments
        .partition_point(|s| s.start <= t)
        .saturating_sub(1)
        .min(segments.len().saturating_sub(1))
}

fn spans(segments: &[Segment]) -> Vec<(f64, f64, Phase)> {
    let mut out = Vec::new();
    for s in segments {
        let (t0, tw, tf) = (s.start, s.profile.pulse_width, s.profile.duration);
        out.push((t0, t0 + tw, Phase::SpinUp));
        if tf - 2.0 * tw > 0.0 {
            out.push((t0 + tw, t0 + tf - tw, Phase::Coast));
        }
        out.push((t0 + tf - tw, t0 + tf, Phase::SpinDown));
    }
    out
}

/// The static part of a plan's time line (also that of its closed-loop runs).
pub(crate) fn info_for(plan: &ManeuverPlan) -> TimelineInfo {
    let mut bounds: Vec<f64> = plan.rotations.iter().map(|r| r.start_time).collect();
    bounds.push(plan.duration());
    TimelineInfo {
        scene_name: plan.scene_name.clone(),
        spacecraft_names: plan.spacecraft.iter().map(|s| s.name.clone()).collect(),
        initial_fuel: plan.spacecraft.iter().map(|s| s.fuel).collect(),
        max_thrust: plan.spacecraft.iter().map(|s| s.max_thrust).collect(),
        mu: plan.settings.mu,
        model: plan.settings.model,
        rotation_boundaries: bounds,
    }
}

/// One segment per rotation of the plan.
pub(crate) fn segments_for(plan: &ManeuverPlan) -> Vec<Segment> {
    plan.rotations
        .iter()
        .map(|r| Segment {
            start: r.start_time,
            profile: r.profile,
            axis: r.rotation.axis,
            limiting_spacecraft: r.limiting_spacecraft,
        })
        .collect()
}

/// The spacecraft `local` seconds into rotation `r` of a fixed point, with `fuel_before` in the
/// tanks when it starts: positions by rigid rotation (eq. 7), thrust by eq. 18, fuel by the partial
/// integrals of eq. 16 (JGCD) or eq. 8 (ACC).
pub(crate) fn rigid_states(
    r: &RotationPlan,
    spacecraft: &[Spacecraft],
    jgcd: bool,
    fuel_before: &[f64],
    local: f64,
) -> Vec<SpacecraftState> {
    let profile = &r.profile;
    (0..r.start_positions.len())
        .map(|i| {
            let sc = &spacecraft[i];
            let (position, velocity, acceleration) = rigid_reference(
                &r.rotation_point,
                &r.rotation.axis,
                profile,
                &r.start_positions[i],
                local,
            );
            let used = if jgcd {
                sc.gamma * sc.mass * r.distances[i] * profile.jgcd_fuel_integral(local)
            } else if r.fuel_used[i] > 0.0 {
                r.fuel_used[i] * profile.pulse_time(local) / (2.0 * profile.pulse_width)
            } else {
                0.0
            };
            let fuel = (fuel_before[i] - used).max(0.0);
            let done = local >= profile.duration;
            SpacecraftState {
                position,
                velocity,
                thrust: if done {
                    Vector3::zeros()
                } else {
                    acceleration * sc.mass
                },
                fuel,
                dry: fuel <= 0.0,
            }
        })
        .collect()
}

/// The plan of a fixed rotation point, evaluated in closed form: positions by rigid rotation
/// (eq. 7), thrust by eq. 18, fuel by the partial integrals of eq. 16 (JGCD) or eq. 8 (ACC).
pub struct PlanTimeline {
    plan: ManeuverPlan,
    info: TimelineInfo,
    segments: Vec<Segment>,
}

impl PlanTimeline {
    /// For JGCD and ACC fixed-point plans; a dynamic-point plan is sampled (`SampledTimeline`).
    pub fn new(plan: ManeuverPlan) -> Self {
        let info = info_for(&plan);
        let segments = segments_for(&plan);
        PlanTimeline {
            plan,
            info,
            segments,
        }
    }

    pub fn plan(&self) -> &ManeuverPlan {
        &self.plan
    }
}

impl Timeline for PlanTimeline {
    fn info(&self) -> &TimelineInfo {
        &self.info
    }

    fn snapshot(&self, t: f64) -> Snapshot {
        let t = t.clamp(0.0, self.info.duration());
        let k = segment_index(&self.segments, t);
        let r = &self.plan.rotations[k];
        let local = t - r.start_time;
        let profile = &r.profile;
        let jgcd = self.plan.settings.model == Model::Jgcd;
        let spacecraft = rigid_states(r, &self.plan.spacecraft, jgcd, &r.fuel_initial, local);
        let phase = if k + 1 == self.segments.len() || local < profile.duration {
            profile.phase(local)
        } else {
            Phase::Done
        };
        Snapshot {
            t,
            rotation_index: k,
            spacecraft,
            rotation_point: r.rotation_point,
            rotation_point_velocity: Vector3::zeros(),
            axis: r.rotation.axis.into_inner(),
            angle_turned: profile.angle_at(local),
            angle_total: profile.angle,
            phase,
            limiting_spacecraft: r.limiting_spacecraft,
            campaign: None,
        }
    }

    fn phase_spans(&self) -> Vec<(f64, f64, Phase)> {
        spans(&self.segments)
    }
}

/// A time series (the dynamic point's plan or a closed-loop simulation), interpolated: cubic
/// Hermite for positions (with the sampled velocities), linear for the rest.
pub struct SampledTimeline {
    info: TimelineInfo,
    segments: Vec<Segment>,
    samples: Vec<Sample>,
}

impl SampledTimeline {
    pub fn new(info: TimelineInfo, segments: Vec<Segment>, samples: Vec<Sample>) -> Self {
        SampledTimeline {
            info,
            segments,
            samples,
        }
    }

    /// The dynamic-point plan's own integrated trajectory.
    pub fn from_plan(plan: &ManeuverPlan) -> Self {
        let samples = plan
            .rotations
            .iter()
            .flat_map(|r| r.samples.iter().cloned())
            .collect();
        SampledTimeline::new(info_for(plan), segments_for(plan), samples)
    }

    pub fn samples(&self) -> &[Sample] {
        &self.samples
    }

    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }
}

fn hermite(
    p0: &Vector3<f64>,
    v0: &Vector3<f64>,
    p1: &Vector3<f64>,
    v1: &Vector3<f64>,
    h: f64,
    s: f64,
) -> Vector3<f64> {
    let s2 = s * s;
    let s3 = s2 * s;
    p0 * (2.0 * s3 - 3.0 * s2 + 1.0)
        + v0 * (h * (s3 - 2.0 * s2 + s))
        + p1 * (-2.0 * s3 + 3.0 * s2)
        + v1 * (h * (s3 - s2))
}

impl Timeline for SampledTimeline {
    fn info(&self) -> &TimelineInfo {
        &self.info
    }

    fn snapshot(&self, t: f64) -> Snapshot {
        let t = t.clamp(0.0, self.info.duration());
        let k = segment_index(&self.segments, t);
        let seg = &self.segments[k];
        let local = t - seg.start;
        // The last sample at or before t, and the next one.
        let j = self
            .samples
            .partition_point(|s| s.t <= t)
            .saturating_sub(1)
            .min(self.samples.len().saturating_sub(1));
        let a = &self.samples[j];
        let b = self.samples.get(j + 1).unwrap_or(a);
        let h = b.t - a.t;
        let s = if h > 0.0 {
            ((t - a.t) / h).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let lerp = |x: f64, y: f64| x + (y - x) * s;
        let spacecraft = a
            .spacecraft
            .iter()
            .zip(&b.spacecraft)
            .map(|(p, q)| SpacecraftState {
                position: hermite(&p.position, &p.velocity, &q.position, &q.velocity, h, s),
                velocity: p.velocity.lerp(&q.velocity, s),
                // Thrust switches at phase boundaries: hold the sample's value rather than blend.
                thrust: if s < 1.0 { p.thrust } else { q.thrust },
                fuel: lerp(p.fuel, q.fuel),
                dry: if s < 1.0 { p.dry } else { q.dry },
            })
            .collect();
        let phase = if k + 1 == self.segments.len() && local >= seg.profile.duration {
            Phase::Done
        } else {
            seg.profile.phase(local)
        };
        Snapshot {
            t,
            rotation_index: k,
            spacecraft,
            rotation_point: hermite(
                &a.rotation_point,
                &a.rotation_point_velocity,
                &b.rotation_point,
                &b.rotation_point_velocity,
                h,
                s,
            ),
            rotation_point_velocity: a
                .rotation_point_velocity
                .lerp(&b.rotation_point_velocity, s),
            axis: seg.axis.into_inner(),
            angle_turned: seg.profile.angle_at(local),
            angle_total: seg.profile.angle,
            phase,
            limiting_spacecraft: seg.limiting_spacecraft,
            campaign: None,
        }
    }

    fn phase_spans(&self) -> Vec<(f64, f64, Phase)> {
        spans(&self.segments)
    }
}

/// The plan as a time line: closed form for a fixed point, its samples for the dynamic point.
pub fn plan_timeline(plan: ManeuverPlan) -> Box<dyn Timeline> {
    if plan.settings.model == Model::AccDynamic {
        Box::new(SampledTimeline::from_plan(&plan))
    } else {
        Box::new(PlanTimeline::new(plan))
    }
}

/// The maneuver's time line: the plan as planned, or (with options) its closed-loop flight.
pub fn maneuver_timeline(
    plan: ManeuverPlan,
    closed_loop: Option<&super::closed_loop::SimulationOptions>,
) -> Box<dyn Timeline> {
    match closed_loop {
        Some(options) => {
            Box::new(super::closed_loop::simulate(&plan, options, &mut |_| {}).timeline)
        }
        None => plan_timeline(plan),
    }
}
