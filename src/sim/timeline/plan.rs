//! A plan as a time line: the closed form of a fixed point (JGCD eq. 7) or the samples of the
//! dynamic point, with the segments, phases and fuel that every time line shares.

use nalgebra::{Unit, Vector3};

use crate::sim::engine::{Sample, rigid_reference};
use crate::sim::model::{Model, Spacecraft};
use crate::sim::plan::{ManeuverPlan, RotationPlan};
use crate::sim::profile::Profile;
use crate::sim::snapshot::{
    Phase, Positions, RigidPose, Snapshot, SpacecraftState, SparseSnapshot, Timeline, TimelineInfo,
};

/// What a time line knows of one rotation of the sequence.
#[derive(Clone, Debug)]
pub struct Segment {
    pub start: f64,
    pub profile: Profile,
    pub axis: Unit<Vector3<f64>>,
    pub limiting_spacecraft: usize,
}

pub(super) fn segment_index(segments: &[Segment], t: f64) -> usize {
    segments
        .partition_point(|s| s.start <= t)
        .saturating_sub(1)
        .min(segments.len().saturating_sub(1))
}

pub(super) fn spans(segments: &[Segment]) -> Vec<(f64, f64, Phase)> {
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
        thrusters: plan
            .spacecraft
            .iter()
            .map(|s| s.thrusters.clone())
            .collect(),
        attitudes: plan.rotations.iter().map(|r| r.attitude).collect(),
        environment: plan.settings.environment,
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

/// Fuel used by spacecraft `i` `local` seconds into rotation `r`, which it started with `fuel`
/// in the tank: the partial integral of eq. 16 (JGCD, `integral` = its time part) or of eq. 8
/// (ACC, `pulse` = the thrusting time so far), through the rocket equation with a dry mass.
fn fuel_used(
    r: &RotationPlan,
    sc: &Spacecraft,
    (i, fuel): (usize, f64),
    jgcd: bool,
    (integral, pulse): (f64, f64),
) -> f64 {
    // The constant-mass fuel so far, through the rocket equation with a dry mass (its ratio to
    // the planning mass is the profile's alone, whichever mass `sc` holds).
    let constant_mass = if jgcd {
        sc.gamma * sc.mass * r.distances[i] * integral
    } else if r.fuel_used[i] > 0.0 {
        sc.constant_mass_fuel(r.fuel_used[i], fuel) * pulse / (2.0 * r.profile.pulse_width)
    } else {
        0.0
    };
    sc.burnt(constant_mass, fuel)
}

/// The time parts of the fuel integrals `local` seconds into a rotation (see [`fuel_used`]).
fn fuel_times(r: &RotationPlan, local: f64) -> (f64, f64) {
    (
        r.profile.jgcd_fuel_integral(local),
        r.profile.pulse_time(local),
    )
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
    let which: Vec<usize> = (0..r.start_positions.len()).collect();
    rigid_states_of(r, spacecraft, (jgcd, fuel_before), &which, local)
}

/// [`rigid_states`] of the spacecraft `which` only, in that order.
fn rigid_states_of(
    r: &RotationPlan,
    spacecraft: &[Spacecraft],
    (jgcd, fuel_before): (bool, &[f64]),
    which: &[usize],
    local: f64,
) -> Vec<SpacecraftState> {
    let profile = &r.profile;
    let times = fuel_times(r, local);
    which
        .iter()
        .map(|&i| {
            let sc = &spacecraft[i];
            let (position, velocity, acceleration) = rigid_reference(
                &r.rotation_point,
                &r.rotation.axis,
                profile,
                &r.start_positions[i],
                local,
            );
            let fuel =
                (fuel_before[i] - fuel_used(r, sc, (i, fuel_before[i]), jgcd, times)).max(0.0);
            let done = local >= profile.duration;
            SpacecraftState {
                position,
                velocity,
                thrust: if done {
                    Vector3::zeros()
                } else {
                    acceleration * sc.mass_with(fuel)
                },
                fuel,
                dry: fuel <= 0.0,
            }
        })
        .collect()
}

/// Every spacecraft's fuel `local` seconds into rotation `r` (as [`rigid_states`] has it).
fn rigid_fuel(
    r: &RotationPlan,
    spacecraft: &[Spacecraft],
    (jgcd, fuel_before): (bool, &[f64]),
    local: f64,
) -> Vec<f64> {
    use rayon::prelude::*;
    let times = fuel_times(r, local);
    // A swarm's frame asks this every frame: 10^6 tanks, on every core.
    spacecraft
        .par_iter()
        .enumerate()
        .with_min_len(16_384)
        .map(|(i, sc)| {
            (fuel_before[i] - fuel_used(r, sc, (i, fuel_before[i]), jgcd, times)).max(0.0)
        })
        .collect()
}

/// The formation's motion from the start of the plan to the start of each rotation: rotation k
/// turns its start positions (the end of rotation k - 1) by phi-hat_k about its axis (eq. 7).
fn start_poses(plan: &ManeuverPlan) -> Vec<RigidPose> {
    let mut out = Vec::with_capacity(plan.rotations.len());
    let mut pose = RigidPose::identity();
    for r in &plan.rotations {
        out.push(pose);
        let turn = RigidPose::turn(
            &r.rotation_point,
            &r.rotation.axis,
            r.profile.angle_at(r.profile.duration),
        );
        pose = turn.after(&pose);
    }
    out
}

/// The plan of a fixed rotation point, evaluated in closed form: positions by rigid rotation
/// (eq. 7), thrust by eq. 18, fuel by the partial integrals of eq. 16 (JGCD) or eq. 8 (ACC).
pub struct PlanTimeline {
    plan: ManeuverPlan,
    info: TimelineInfo,
    segments: Vec<Segment>,
    /// The formation's motion up to the start of each rotation.
    start_poses: Vec<RigidPose>,
}

impl PlanTimeline {
    /// For JGCD and ACC fixed-point plans; a dynamic-point plan is sampled (`SampledTimeline`).
    pub fn new(plan: ManeuverPlan) -> Self {
        let info = info_for(&plan);
        let segments = segments_for(&plan);
        PlanTimeline {
            start_poses: start_poses(&plan),
            plan,
            info,
            segments,
        }
    }

    /// The rotation under way at t (clamped) and the time into it.
    fn at(&self, t: f64) -> (f64, usize, f64) {
        let t = t.clamp(0.0, self.info.duration());
        let k = segment_index(&self.segments, t);
        (t, k, t - self.plan.rotations[k].start_time)
    }

    /// The snapshot at t with the spacecraft `which`.
    fn snapshot_of(&self, t: f64, which: Option<&[usize]>) -> Snapshot {
        let (t, k, local) = self.at(t);
        let r = &self.plan.rotations[k];
        let profile = &r.profile;
        let jgcd = self.plan.settings.model == Model::Jgcd;
        let sc = &self.plan.spacecraft;
        let spacecraft = match which {
            Some(w) => rigid_states_of(r, sc, (jgcd, &r.fuel_initial), w, local),
            None => rigid_states(r, sc, jgcd, &r.fuel_initial, local),
        };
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

    pub fn plan(&self) -> &ManeuverPlan {
        &self.plan
    }
}

impl Timeline for PlanTimeline {
    fn info(&self) -> &TimelineInfo {
        &self.info
    }

    fn snapshot(&self, t: f64) -> Snapshot {
        self.snapshot_of(t, None)
    }

    fn phase_spans(&self) -> Vec<(f64, f64, Phase)> {
        spans(&self.segments)
    }

    fn pose(&self, t: f64) -> Option<RigidPose> {
        let (_, k, local) = self.at(t);
        let r = &self.plan.rotations[k];
        let turn = RigidPose::turn(
            &r.rotation_point,
            &r.rotation.axis,
            r.profile.angle_at(local),
        );
        Some(turn.after(&self.start_poses[k]))
    }

    fn sparse_snapshot(&self, t: f64, which: &[usize]) -> SparseSnapshot {
        let n = self.plan.spacecraft.len();
        let which: Vec<usize> = which.iter().copied().filter(|&i| i < n).collect();
        let snapshot = self.snapshot_of(t, Some(&which));
        let (_, k, local) = self.at(t);
        let r = &self.plan.rotations[k];
        let jgcd = self.plan.settings.model == Model::Jgcd;
        let fuel = rigid_fuel(r, &self.plan.spacecraft, (jgcd, &r.fuel_initial), local);
        let dry = fuel.iter().map(|&f| f <= 0.0).collect();
        let pose = self.pose(t).unwrap_or_else(RigidPose::identity);
        SparseSnapshot {
            snapshot,
            which,
            positions: Positions::Rigid(pose),
            fuel,
            dry,
        }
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
