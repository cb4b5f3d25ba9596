//! What does not change over a timeline, sampled once and shared by every frame. Everything is
//! converted to f32 relative to a scene origin here.

use glam::Vec3;
use nalgebra::{Unit, Vector3};

use super::palette::spacecraft_color;
use crate::limits::SWARM_POINT_CLOUD;
use crate::sim::snapshot::{Phase, Positions, RigidPose, Snapshot, Timeline, TimelineInfo};

/// What does not change over a timeline: sampled once, shared by every frame.
#[derive(Clone, Debug)]
pub struct SceneStatics {
    pub info: TimelineInfo,
    /// World position subtracted from everything (m), for f32 precision.
    pub origin: Vector3<f64>,
    pub duration: f64,
    pub n: usize,
    /// Times of the trail samples (s), increasing, from 0 to the duration.
    pub sample_t: Vec<f64>,
    /// Positions at the sample times, `[k * n + i]`, local frame.
    pub sample_pos: Vec<Vec3>,
    /// Rotation point at the sample times, local frame.
    pub point_path: Vec<Vec3>,
    pub point_moves: bool,
    pub start_pos: Vec<Vec3>,
    pub end_pos: Vec<Vec3>,
    /// Largest thrust magnitude seen over the maneuver (N); the longest arrow.
    pub thrust_max: f64,
    /// Axis of the first rotation (camera frame).
    pub axis0: Vec3,
    /// Radius of the maneuver about the origin (m).
    pub radius: f32,
    /// Drawn radius of a spacecraft body (m).
    pub sphere_radius: f32,
    pub grid_spacing: f32,
    pub colors: Vec<[f32; 3]>,
    pub names: Vec<String>,
    pub phase_spans: Vec<(f64, f64, Phase)>,
    /// Points the camera frames (local).
    pub frame_points: Vec<Vec3>,
    /// A campaign: the formation wanders from retarget to retarget, so the framing is about its
    /// centre (local origin) and every frame's camera follows the centre (`Frame::build`).
    pub follow: bool,
    /// A swarm drawn as a point cloud (more than [`crate::limits::SWARM_POINT_CLOUD`]): then
    /// `sample_pos` holds the positions of `detail` only (`[k * detail.len() + j]`), `start_pos`
    /// every position at t = 0 (the cloud's base) and `end_pos` is empty (no ghosts).
    pub cloud: Option<CloudStatics>,
}

/// What a point cloud's frames share.
#[derive(Clone, Debug, PartialEq)]
pub struct CloudStatics {
    /// The spacecraft drawn in detail (sphere, trail, arrow): every `stride`-th and each
    /// rotation's limiting one, increasing.
    pub detail: Vec<usize>,
    pub stride: usize,
    /// Box of the finite positions at t = 0 (local, min and max): where the cloud can be.
    pub bounds: [Vec3; 2],
    /// Tells one cloud's base positions from another's, so a painter uploads them once.
    pub id: u64,
}

impl CloudStatics {
    /// Where spacecraft `i` is in `detail`.
    pub fn slot(&self, i: usize) -> Option<usize> {
        self.detail.binary_search(&i).ok()
    }
}

/// Drawn radius of a body in a maneuver of `radius` (m) with `n` spacecraft: a few large ones,
/// many shrinking with 1/sqrt(n) so that they do not merge.
fn sphere_radius(radius: f32, n: usize) -> f32 {
    if n <= 16 {
        radius * 0.045
    } else {
        (radius * 0.6 / (n as f32).sqrt()).min(radius * 0.03)
    }
}

fn finite_vec(v: &Vector3<f64>) -> bool {
    v.x.is_finite() && v.y.is_finite() && v.z.is_finite()
}

fn local(v: &Vector3<f64>, origin: &Vector3<f64>) -> Vec3 {
    if finite_vec(v) {
        let d = v - origin;
        Vec3::new(d.x as f32, d.y as f32, d.z as f32)
    } else {
        Vec3::splat(f32::NAN)
    }
}

/// A unit axis in f32, or `fallback` where `a` is zero or not finite.
pub(crate) fn unit_axis(a: &Vector3<f64>, fallback: Vec3) -> Vec3 {
    let v = Vec3::new(a.x as f32, a.y as f32, a.z as f32);
    if v.is_finite() && v.length_squared() > 1e-12 {
        v.normalize()
    } else {
        fallback
    }
}

/// An orthonormal basis (e1, e2, axis) of the axis frame: the planner's plane basis
/// ([`crate::sim::cost::plane_basis`]), with +z for a zero or broken axis.
pub(crate) fn axis_basis(axis: Vec3) -> (Vec3, Vec3, Vec3) {
    let a = if axis.is_finite() && axis.length_squared() > 1e-12 {
        axis.normalize()
    } else {
        Vec3::Z
    };
    let unit = Unit::new_normalize(Vector3::new(a.x as f64, a.y as f64, a.z as f64));
    let (e1, e2) = crate::sim::cost::plane_basis(&unit);
    let f = |v: Vector3<f64>| Vec3::new(v.x as f32, v.y as f32, v.z as f32);
    (f(e1), f(e2), a)
}

/// A "nice" grid spacing (1, 2 or 5 times a power of ten) giving about `cells` cells over `span`.
pub(crate) fn nice_spacing(span: f32, cells: f32) -> f32 {
    let raw = (span / cells).max(1e-6);
    let p = 10f32.powf(raw.log10().floor());
    let m = raw / p;
    let k = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    k * p
}

/// Budget of trail segments drawn in one frame.
const TRAIL_BUDGET: usize = 20_000;
/// More spacecraft than this is a swarm: no labels or ghosts, trails and arrows for a subset.
pub(crate) const SWARM: usize = 64;
/// Spacecraft of a swarm that get a trail and a thrust arrow.
pub(crate) const SWARM_DETAIL: usize = 400;

/// A campaign's target marker stands this many maneuver radii from the formation's centre.
pub(crate) const TARGET_REACH: f32 = 0.75;
/// Trail samples of a campaign in all, and at most this many per retarget.
const CAMPAIGN_SAMPLES: usize = 60_000;
const CAMPAIGN_SAMPLES_PER_RETARGET: usize = 16;

/// A campaign's sample times: the same number in every retarget, starting on its start, so that
/// trails and ghosts follow each retarget however long the campaign is.
pub(crate) fn campaign_sample_times(bounds: &[f64]) -> Vec<f64> {
    let rotations = bounds.len().saturating_sub(1);
    let per = (CAMPAIGN_SAMPLES / rotations.max(1)).clamp(1, CAMPAIGN_SAMPLES_PER_RETARGET);
    let mut out = Vec::with_capacity(rotations * per + 1);
    for w in bounds.windows(2) {
        out.extend((0..per).map(|j| w[0] + (w[1] - w[0]) * j as f64 / per as f64));
    }
    out.push(bounds.last().copied().unwrap_or(0.0));
    out
}

/// The snapshots at the trail sample times (the first is `first`).
fn sample(timeline: &dyn Timeline, first: &Snapshot, duration: f64) -> (Vec<f64>, Vec<Snapshot>) {
    let n = first.spacecraft.len();
    // Trail segments cost ~1 us each on llvmpipe: keep ~20 000 of them at most a frame.
    let drawn = if n > SWARM { n.min(SWARM_DETAIL) } else { n };
    let samples = (TRAIL_BUDGET / drawn.max(1)).clamp(12, 240);
    let sample_t: Vec<f64> = if first.campaign.is_some() && duration > 0.0 {
        campaign_sample_times(&timeline.info().rotation_boundaries)
    } else {
        (0..=samples)
            .map(|k| duration * k as f64 / samples as f64)
            .collect()
    };
    let snaps = sample_t
        .iter()
        .map(|&t| {
            if t == 0.0 {
                first.clone()
            } else {
                timeline.snapshot(t)
            }
        })
        .collect();
    (sample_t, snaps)
}

/// Centre of the bounding box of everything that moves.
fn origin_of(snaps: &[Snapshot]) -> Vector3<f64> {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    let mut grow = |p: &Vector3<f64>| {
        if finite_vec(p) {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
    };
    for s in snaps {
        for sc in &s.spacecraft {
            grow(&sc.position);
        }
        grow(&s.rotation_point);
    }
    if lo.x.is_finite() {
        (lo + hi) * 0.5
    } else {
        Vector3::zeros()
    }
}

/// Local positions `[k * n + i]`, the rotation point's path and the largest thrust seen.
fn sampled_paths(
    snaps: &[Snapshot],
    n: usize,
    origin: &Vector3<f64>,
) -> (Vec<Vec3>, Vec<Vec3>, f64) {
    let mut sample_pos = Vec::with_capacity(snaps.len() * n);
    let mut point_path = Vec::with_capacity(snaps.len());
    let mut thrust_max: f64 = 0.0;
    for s in snaps {
        for i in 0..n {
            match s.spacecraft.get(i) {
                Some(sc) => {
                    sample_pos.push(local(&sc.position, origin));
                    let m = sc.thrust.norm();
                    if m.is_finite() {
                        thrust_max = thrust_max.max(m);
                    }
                }
                None => sample_pos.push(Vec3::splat(f32::NAN)),
            }
        }
        point_path.push(local(&s.rotation_point, origin));
    }
    (sample_pos, point_path, thrust_max)
}

/// Radius of the maneuver about the origin and the (thinned) points the camera frames.
fn extent(sample_pos: &[Vec3], point_path: &[Vec3]) -> (f32, Vec<Vec3>) {
    let mut radius: f32 = 0.0;
    let mut frame_points = Vec::new();
    for p in sample_pos.iter().chain(point_path.iter()) {
        if p.is_finite() {
            radius = radius.max(p.length());
            frame_points.push(*p);
        }
    }
    // Keep the framing set small for swarms: its extremes are what matters.
    if frame_points.len() > 50_000 {
        let step = frame_points.len() / 50_000 + 1;
        frame_points = frame_points.into_iter().step_by(step).collect();
    }
    if radius <= 0.0 || !radius.is_finite() {
        radius = 1.0;
    }
    (radius, frame_points)
}

/// The mean of the finite points (zero for none).
pub(crate) fn centre_of(points: &[Vec3]) -> Vec3 {
    let finite: Vec<&Vec3> = points.iter().filter(|p| p.is_finite()).collect();
    if finite.is_empty() {
        Vec3::ZERO
    } else {
        let k = finite.len() as f32;
        finite.into_iter().sum::<Vec3>() / k
    }
}

/// A campaign's radius and framing points about the formation's centre at each sample (the
/// camera follows it), with the target marker and the boresight's reach.
fn campaign_extent(
    snaps: &[Snapshot],
    sample_pos: &[Vec3],
    point_path: &[Vec3],
    n: usize,
) -> (f32, Vec<Vec3>) {
    let centres: Vec<Vec3> = (0..snaps.len())
        .map(|k| centre_of(&sample_pos[k * n..(k + 1) * n]))
        .collect();
    let rel_pos: Vec<Vec3> = sample_pos
        .iter()
        .enumerate()
        .map(|(j, p)| *p - centres[j / n.max(1)])
        .collect();
    let rel_point: Vec<Vec3> = point_path
        .iter()
        .zip(&centres)
        .map(|(p, c)| *p - *c)
        .collect();
    let (radius, mut frame_points) = extent(&rel_pos, &rel_point);
    let reach = radius * TARGET_REACH;
    let mut marks = Vec::new();
    for cs in snaps.iter().filter_map(|s| s.campaign.as_ref()) {
        for d in [&cs.target, &cs.boresight] {
            let p = unit_axis(d, Vec3::ZERO) * reach;
            if p != Vec3::ZERO {
                marks.push(p);
            }
        }
    }
    // Extremes are what framing needs; keep the set small for long campaigns.
    let step = marks.len() / 10_000 + 1;
    frame_points.extend(marks.into_iter().step_by(step));
    (radius, frame_points)
}

/// The longest arrow where nothing thrusts over the samples: the largest thrust limit.
fn fallback_thrust(info: &TimelineInfo) -> f64 {
    info.max_thrust
        .iter()
        .copied()
        .filter(|x| x.is_finite() && *x > 0.0)
        .fold(0.0, f64::max)
}

fn names(info: &TimelineInfo, n: usize) -> Vec<String> {
    (0..n)
        .map(|i| {
            info.spacecraft_names
                .get(i)
                .cloned()
                .filter(|s| !s.trim().is_empty())
                .unwrap_or_else(|| format!("SC{}", i + 1))
        })
        .collect()
}

/// Spacecraft of a point cloud drawn in detail (sphere, trail, arrow): fewer than a smaller
/// swarm's, as a cloud's frame has its points to draw too.
pub(crate) const CLOUD_DETAIL: usize = 200;
/// Budget of a point cloud's trail segments in one frame (about 1 us each on llvmpipe).
const CLOUD_TRAIL_BUDGET: usize = 8_000;

/// The trail sample times of a cloud of `drawn` detailed spacecraft over `duration`.
fn sample_times(
    timeline: &dyn Timeline,
    first: &Snapshot,
    duration: f64,
    drawn: usize,
) -> Vec<f64> {
    let samples = (CLOUD_TRAIL_BUDGET / drawn.max(1)).clamp(12, 240);
    if first.campaign.is_some() && duration > 0.0 {
        campaign_sample_times(&timeline.info().rotation_boundaries)
    } else {
        (0..=samples)
            .map(|k| duration * k as f64 / samples as f64)
            .collect()
    }
}

/// The detailed spacecraft of a cloud of `n`: every `stride`-th and the limiting one of each
/// rotation (asked at its middle) and at t = 0.
fn cloud_detail(timeline: &dyn Timeline, first: &Snapshot, n: usize) -> (Vec<usize>, usize) {
    detail_stride(timeline, first, n, CLOUD_DETAIL)
}

/// A swarm's spacecraft drawn in detail, about `max` of them: every k-th and each rotation's
/// limiting one, as a point cloud picks them.
pub(crate) fn detail_of(timeline: &dyn Timeline, n: usize, max: usize) -> Vec<usize> {
    detail_stride(
        timeline,
        &timeline.sparse_snapshot(0.0, &[]).snapshot,
        n,
        max,
    )
    .0
}

fn detail_stride(
    timeline: &dyn Timeline,
    first: &Snapshot,
    n: usize,
    max: usize,
) -> (Vec<usize>, usize) {
    let stride = n.div_ceil(max).max(1);
    let mut detail: Vec<usize> = (0..n).step_by(stride).collect();
    detail.push(first.limiting_spacecraft);
    for w in timeline.info().rotation_boundaries.windows(2) {
        let mid = timeline.sparse_snapshot(0.5 * (w[0] + w[1]), &[]);
        detail.push(mid.snapshot.limiting_spacecraft);
    }
    detail.retain(|&i| i < n);
    detail.sort_unstable();
    detail.dedup();
    (detail, stride)
}

/// What a cloud keeps of one trail sample: where the detailed spacecraft and the rotation point
/// are (world), and the formation's rigid motion where it has one.
struct CloudSample {
    detail: Vec<Vector3<f64>>,
    point: Vector3<f64>,
    pose: Option<RigidPose>,
}

/// Grows the box `(lo, hi)` by the finite `p`.
fn grow(b: &mut (Vector3<f64>, Vector3<f64>), p: &Vector3<f64>) {
    if finite_vec(p) {
        b.0 = b.0.inf(p);
        b.1 = b.1.sup(p);
    }
}

/// Calls `f` with every spacecraft's world position at sample `t` (`base`: those at t = 0): by
/// the sample's rigid motion, else from a fresh snapshot (one at a time: memory stays flat).
fn each_position(
    timeline: &dyn Timeline,
    (t, s): (f64, &CloudSample),
    base: &[Vector3<f64>],
    mut f: impl FnMut(&Vector3<f64>),
) {
    match &s.pose {
        Some(pose) => base.iter().for_each(|p| f(&pose.apply(p))),
        None => match timeline.sparse_snapshot(t, &[]).positions {
            Positions::Rigid(pose) => base.iter().for_each(|p| f(&pose.apply(p))),
            Positions::Each(ps) => ps.iter().for_each(f),
        },
    }
}

/// The samples of a cloud and its thrust maximum (of the detailed spacecraft).
fn cloud_samples(
    timeline: &dyn Timeline,
    sample_t: &[f64],
    detail: &[usize],
) -> (Vec<CloudSample>, f64) {
    let mut thrust_max: f64 = 0.0;
    let samples = sample_t
        .iter()
        .map(|&t| {
            let sp = timeline.sparse_snapshot(t, detail);
            for sc in &sp.snapshot.spacecraft {
                let m = sc.thrust.norm();
                if m.is_finite() {
                    thrust_max = thrust_max.max(m);
                }
            }
            CloudSample {
                detail: sp.snapshot.spacecraft.iter().map(|s| s.position).collect(),
                point: sp.snapshot.rotation_point,
                pose: match sp.positions {
                    Positions::Rigid(p) => Some(p),
                    Positions::Each(_) => None,
                },
            }
        })
        .collect();
    (samples, thrust_max)
}

/// A cloud's bounding-box centre, then its radius about it and its (thinned) framing points.
fn cloud_extent(
    timeline: &dyn Timeline,
    (sample_t, samples): (&[f64], &[CloudSample]),
    base: &[Vector3<f64>],
) -> (Vector3<f64>, f32, Vec<Vec3>) {
    let mut bounds = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for (&t, s) in sample_t.iter().zip(samples) {
        each_position(timeline, (t, s), base, |p| grow(&mut bounds, p));
        grow(&mut bounds, &s.point);
    }
    let origin = if bounds.0.x.is_finite() {
        (bounds.0 + bounds.1) * 0.5
    } else {
        Vector3::zeros()
    };
    // The framing set: about 50 000 points spread over every sample.
    let step = (base.len() * sample_t.len()) / 50_000 + 1;
    let (mut radius, mut frame_points, mut j) = (0f32, Vec::new(), 0usize);
    let mut add = |p: &Vector3<f64>, keep: bool| {
        let q = local(p, &origin);
        if q.is_finite() {
            radius = radius.max(q.length());
            if keep {
                frame_points.push(q);
            }
        }
    };
    for (&t, s) in sample_t.iter().zip(samples) {
        each_position(timeline, (t, s), base, |p| {
            add(p, j.is_multiple_of(step));
            j += 1;
        });
        add(&s.point, true);
    }
    if radius <= 0.0 || !radius.is_finite() {
        radius = 1.0;
    }
    (origin, radius, frame_points)
}

/// Tells clouds apart (see [`CloudStatics::id`]).
static CLOUD_IDS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

impl SceneStatics {
    /// The statics of a swarm drawn as a point cloud: only the detailed spacecraft are sampled
    /// for trails; every position is kept once, at t = 0.
    fn cloud(timeline: &dyn Timeline, info: TimelineInfo, duration: f64, first: Snapshot) -> Self {
        let n = first.spacecraft.len();
        let (detail, stride) = cloud_detail(timeline, &first, n);
        let base: Vec<Vector3<f64>> = first.spacecraft.iter().map(|s| s.position).collect();
        let sample_t = sample_times(timeline, &first, duration, CLOUD_DETAIL.min(n));
        let (samples, mut thrust_max) = cloud_samples(timeline, &sample_t, &detail);
        let (origin, radius, frame_points) = cloud_extent(timeline, (&sample_t, &samples), &base);
        let sample_pos = samples
            .iter()
            .flat_map(|s| s.detail.iter().map(|p| local(p, &origin)))
            .collect();
        let point_path: Vec<Vec3> = samples.iter().map(|s| local(&s.point, &origin)).collect();
        if thrust_max <= 0.0 {
            thrust_max = fallback_thrust(&info);
        }
        let point_moves = first.campaign.is_none()
            && point_path
                .iter()
                .filter(|p| p.is_finite())
                .any(|p| (*p - point_path[0]).length() > 1e-3 * radius);
        let start_pos: Vec<Vec3> = base.iter().map(|p| local(p, &origin)).collect();
        let bounds = start_pos
            .iter()
            .filter(|p| p.is_finite())
            .fold([Vec3::INFINITY, Vec3::NEG_INFINITY], |[lo, hi], p| {
                [lo.min(*p), hi.max(*p)]
            });
        SceneStatics {
            follow: first.campaign.is_some(),
            origin,
            duration,
            n,
            start_pos,
            end_pos: Vec::new(),
            sample_t,
            sample_pos,
            point_path,
            point_moves,
            thrust_max,
            axis0: unit_axis(&first.axis, Vec3::Z),
            radius,
            sphere_radius: sphere_radius(radius, n),
            grid_spacing: nice_spacing(radius * 2.4, 12.0),
            colors: (0..n).map(|i| spacecraft_color(i, n)).collect(),
            names: names(&info, n),
            phase_spans: timeline.phase_spans(),
            frame_points,
            info,
            cloud: Some(CloudStatics {
                detail,
                stride,
                bounds,
                id: CLOUD_IDS.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            }),
        }
    }

    /// Samples the timeline over its whole duration.
    pub fn new(timeline: &dyn Timeline) -> SceneStatics {
        let info = timeline.info().clone();
        let duration = {
            let d = info.duration();
            if d.is_finite() && d > 0.0 { d } else { 0.0 }
        };
        let first = timeline.snapshot(0.0);
        let n = first.spacecraft.len();
        if n > SWARM_POINT_CLOUD {
            return SceneStatics::cloud(timeline, info, duration, first);
        }
        let (sample_t, snaps) = sample(timeline, &first, duration);
        let origin = origin_of(&snaps);
        let (sample_pos, point_path, mut thrust_max) = sampled_paths(&snaps, n, &origin);
        if thrust_max <= 0.0 {
            thrust_max = fallback_thrust(&info);
        }
        let follow = first.campaign.is_some();
        let (radius, frame_points) = if follow {
            campaign_extent(&snaps, &sample_pos, &point_path, n)
        } else {
            extent(&sample_pos, &point_path)
        };
        // A campaign's point jumps from retarget to retarget: no path to draw.
        let point_moves = first.campaign.is_none()
            && point_path
                .iter()
                .filter(|p| p.is_finite())
                .any(|p| (*p - point_path[0]).length() > 1e-3 * radius);
        SceneStatics {
            follow,
            origin,
            duration,
            n,
            start_pos: sample_pos[..n].to_vec(),
            end_pos: sample_pos[sample_pos.len() - n..].to_vec(),
            sample_t,
            sample_pos,
            point_path,
            point_moves,
            thrust_max,
            axis0: unit_axis(&first.axis, Vec3::Z),
            radius,
            sphere_radius: sphere_radius(radius, n),
            grid_spacing: nice_spacing(radius * 2.4, 12.0),
            colors: (0..n).map(|i| spacecraft_color(i, n)).collect(),
            names: names(&info, n),
            phase_spans: timeline.phase_spans(),
            frame_points,
            info,
            cloud: None,
        }
    }

    /// A world position in the local frame of the scene (f32, relative to the origin).
    pub fn local(&self, v: &Vector3<f64>) -> Vec3 {
        local(v, &self.origin)
    }
}
