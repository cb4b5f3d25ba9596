//! From the timeline to what is drawn: per-timeline statics (sampled once) and per-frame
//! instance lists. Everything is converted to f32 relative to a scene origin here.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use nalgebra::Vector3;

use super::Layers;
use super::camera::{Camera, axis_basis};
use crate::sim::snapshot::{Phase, Snapshot, Timeline, TimelineInfo};

/// One sphere impostor.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct SphereInstance {
    pub center: [f32; 3],
    pub radius: f32,
    /// sRGB colour and opacity.
    pub color: [f32; 4],
    /// x: style (0 body, 1 ghost, 2 marker, 3 dry); y: outline strength.
    pub style: [f32; 4],
}

/// One line segment (screen-space quad).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct LineInstance {
    pub p0: [f32; 3],
    pub width_px: f32,
    pub p1: [f32; 3],
    pub head_px: f32,
    pub c0: [f32; 4],
    pub c1: [f32; 4],
    /// x: round caps; y: dash length (px).
    pub style: [f32; 4],
}

pub(crate) const STYLE_BODY: f32 = 0.0;
pub(crate) const STYLE_GHOST: f32 = 1.0;
pub(crate) const STYLE_MARKER: f32 = 2.0;
pub(crate) const STYLE_DRY: f32 = 3.0;

/// Spacecraft colours (sRGB), distinct on the dark background; red is kept for "dry".
pub(crate) const PALETTE: [[u8; 3]; 10] = [
    [0x4d, 0xa3, 0xff], // blue
    [0xff, 0x9f, 0x43], // orange
    [0x3d, 0xdc, 0x97], // green
    [0xd9, 0x7c, 0xff], // violet
    [0xff, 0xe0, 0x66], // yellow
    [0x2e, 0xd8, 0xe6], // cyan
    [0xff, 0x7a, 0xb8], // pink
    [0xb8, 0xe0, 0x5a], // lime
    [0xa0, 0xa8, 0xff], // periwinkle
    [0xf0, 0xc0, 0x90], // sand
];

pub(crate) fn spacecraft_color(i: usize, n: usize) -> [f32; 3] {
    if n <= PALETTE.len() {
        let c = PALETTE[i % PALETTE.len()];
        [
            c[0] as f32 / 255.0,
            c[1] as f32 / 255.0,
            c[2] as f32 / 255.0,
        ]
    } else {
        // A swarm: spread hues evenly (golden angle) at a fixed lightness.
        let h = (i as f32 * 0.618_034).fract();
        hsv(h, 0.55, 0.95)
    }
}

fn hsv(h: f32, s: f32, v: f32) -> [f32; 3] {
    let h6 = h * 6.0;
    let c = v * s;
    let x = c * (1.0 - ((h6 % 2.0) - 1.0).abs());
    let (r, g, b) = match h6 as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    [r + m, g + m, b + m]
}

pub(crate) const THRUST_COLOR: [f32; 4] = [1.0, 0.85, 0.35, 0.95];
pub(crate) const AXIS_COLOR: [f32; 3] = [0.62, 0.80, 1.0];
pub(crate) const POINT_COLOR: [f32; 3] = [1.0, 1.0, 1.0];
pub(crate) const PATH_COLOR: [f32; 3] = [1.0, 0.55, 0.75];
pub(crate) const GRID_COLOR: [f32; 3] = [0.45, 0.56, 0.78];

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

impl SceneStatics {
    /// Samples the timeline over its whole duration.
    pub fn new(timeline: &dyn Timeline) -> SceneStatics {
        let info = timeline.info().clone();
        let duration = {
            let d = info.duration();
            if d.is_finite() && d > 0.0 { d } else { 0.0 }
        };
        let first = timeline.snapshot(0.0);
        let n = first.spacecraft.len();
        // Trail segments cost ~1 us each on llvmpipe: keep ~20 000 of them at most a frame.
        let drawn = if n > SWARM { n.min(SWARM_DETAIL) } else { n };
        let samples = (TRAIL_BUDGET / drawn.max(1)).clamp(12, 240);
        let sample_t: Vec<f64> = (0..=samples)
            .map(|k| duration * k as f64 / samples as f64)
            .collect();
        let snaps: Vec<Snapshot> = sample_t
            .iter()
            .map(|&t| {
                if t == 0.0 {
                    first.clone()
                } else {
                    timeline.snapshot(t)
                }
            })
            .collect();

        // Origin: centre of the bounding box of everything that moves.
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        let mut grow = |p: &Vector3<f64>| {
            if finite_vec(p) {
                lo = lo.inf(p);
                hi = hi.sup(p);
            }
        };
        for s in &snaps {
            for sc in &s.spacecraft {
                grow(&sc.position);
            }
            grow(&s.rotation_point);
        }
        let origin = if lo.x.is_finite() {
            (lo + hi) * 0.5
        } else {
            Vector3::zeros()
        };

        let mut sample_pos = Vec::with_capacity(snaps.len() * n);
        let mut point_path = Vec::with_capacity(snaps.len());
        let mut thrust_max: f64 = 0.0;
        for s in &snaps {
            for i in 0..n {
                match s.spacecraft.get(i) {
                    Some(sc) => {
                        sample_pos.push(local(&sc.position, &origin));
                        let m = sc.thrust.norm();
                        if m.is_finite() {
                            thrust_max = thrust_max.max(m);
                        }
                    }
                    None => sample_pos.push(Vec3::splat(f32::NAN)),
                }
            }
            point_path.push(local(&s.rotation_point, &origin));
        }
        if thrust_max <= 0.0 {
            thrust_max = info
                .max_thrust
                .iter()
                .copied()
                .filter(|x| x.is_finite() && *x > 0.0)
                .fold(0.0, f64::max);
        }
        let start_pos: Vec<Vec3> = sample_pos[..n].to_vec();
        let end_pos: Vec<Vec3> = sample_pos[sample_pos.len() - n..].to_vec();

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
        let axis0 = {
            let a = &first.axis;
            let v = Vec3::new(a.x as f32, a.y as f32, a.z as f32);
            if v.is_finite() && v.length_squared() > 1e-12 {
                v.normalize()
            } else {
                Vec3::Z
            }
        };
        let point_moves = point_path
            .iter()
            .filter(|p| p.is_finite())
            .any(|p| (*p - point_path[0]).length() > 1e-3 * radius);

        let sphere_radius = if n <= 16 {
            radius * 0.045
        } else {
            (radius * 0.6 / (n as f32).sqrt()).min(radius * 0.03)
        };
        let colors = (0..n).map(|i| spacecraft_color(i, n)).collect();
        let names = (0..n)
            .map(|i| {
                info.spacecraft_names
                    .get(i)
                    .cloned()
                    .filter(|s| !s.trim().is_empty())
                    .unwrap_or_else(|| format!("SC{}", i + 1))
            })
            .collect();
        SceneStatics {
            origin,
            duration,
            n,
            sample_t,
            sample_pos,
            point_path,
            point_moves,
            start_pos,
            end_pos,
            thrust_max,
            axis0,
            radius,
            sphere_radius,
            grid_spacing: nice_spacing(radius * 2.4, 12.0),
            colors,
            names,
            phase_spans: timeline.phase_spans(),
            frame_points,
            info,
        }
    }

    /// A world position in the local frame of the scene (f32, relative to the origin).
    pub fn local(&self, v: &Vector3<f64>) -> Vec3 {
        local(v, &self.origin)
    }
}

/// A name drawn next to a spacecraft by the overlay.
#[derive(Clone, Debug)]
pub(crate) struct Label {
    pub x: f32,
    pub y: f32,
    /// Projected radius of the body (px).
    pub r_px: f32,
    pub text: String,
    pub color: [f32; 3],
    pub limiting: bool,
    pub dry: bool,
}

/// Everything drawn in one frame.
#[derive(Default)]
pub(crate) struct FrameGeometry {
    pub spheres: Vec<SphereInstance>,
    pub ghosts: Vec<SphereInstance>,
    pub lines: Vec<LineInstance>,
    /// Reference grid lines (drawn first, under everything).
    pub grid: Vec<LineInstance>,
    pub labels: Vec<Label>,
    /// Rotation point on screen (px) and the radius of its ring (px), for its label.
    pub point_px: Option<(f32, f32, f32)>,
    /// Thrust arrows on screen (px, start and end): labels are kept off them.
    pub arrows_px: Vec<[(f32, f32); 2]>,
    /// Normal of the current grid plane: the rotation axis.
    pub grid_normal: Vec3,
}

fn rgba(c: [f32; 3], a: f32) -> [f32; 4] {
    [c[0], c[1], c[2], a]
}

#[allow(clippy::too_many_arguments)]
fn push_line(
    out: &mut Vec<LineInstance>,
    p0: Vec3,
    p1: Vec3,
    width_px: f32,
    c0: [f32; 4],
    c1: [f32; 4],
    round: bool,
    dash_px: f32,
    head_px: f32,
) {
    if !(p0.is_finite() && p1.is_finite()) {
        return;
    }
    out.push(LineInstance {
        p0: p0.to_array(),
        width_px,
        p1: p1.to_array(),
        head_px,
        c0,
        c1,
        style: [if round { 1.0 } else { 0.0 }, dash_px, 0.0, 0.0],
    });
}

/// Builds the instance lists of the frame at `snap`.
pub(crate) fn build_frame(
    st: &SceneStatics,
    snap: &Snapshot,
    cam: &Camera,
    layers: &Layers,
    px: f32,
) -> FrameGeometry {
    let mut f = FrameGeometry::default();
    let n = st.n.min(snap.spacecraft.len());
    let r_body = st.sphere_radius;
    let swarm = n > SWARM;
    // In a swarm, trails and thrust arrows of every spacecraft would be noise: draw them for an
    // evenly spread subset (always with the limiting spacecraft).
    let stride = if swarm { n.div_ceil(SWARM_DETAIL) } else { 1 };
    let detailed = |i: usize| i.is_multiple_of(stride) || i == snap.limiting_spacecraft;

    let point = st.local(&snap.rotation_point);
    let axis = {
        let a = &snap.axis;
        let v = Vec3::new(a.x as f32, a.y as f32, a.z as f32);
        if v.is_finite() && v.length_squared() > 1e-12 {
            v.normalize()
        } else {
            st.axis0
        }
    };
    f.grid_normal = axis;

    // Reference grid in the plane through the rotation point perpendicular to the axis. Its
    // lines are fixed in the inertial frame (a moving rotation point slides over them) and fade
    // out radially about the centre of the maneuver.
    if layers.grid {
        let plane_o = if point.is_finite() { point } else { Vec3::ZERO };
        let (u, v, _) = axis_basis(axis);
        // The maneuver centre (local origin) projected onto the plane.
        let centre = axis * axis.dot(plane_o);
        let spacing = st.grid_spacing;
        let rg = st.radius * 1.45;
        let m = (rg / spacing).ceil() as i32;
        let seg = 10;
        let c = GRID_COLOR;
        let fade = |p: Vec3| -> f32 {
            let r = (p - centre).length() / rg;
            let x = ((r - 0.45) / 0.55).clamp(0.0, 1.0);
            1.0 - x * x * (3.0 - 2.0 * x)
        };
        for (dir, other) in [(u, v), (v, u)] {
            for k in -m..=m {
                let major = k.rem_euclid(5) == 0;
                let (alpha, width) = if major {
                    (0.42, 1.4 * px)
                } else {
                    (0.2, 1.0 * px)
                };
                let off = dir * (k as f32 * spacing);
                for j in 0..seg {
                    let s0 = -rg + 2.0 * rg * j as f32 / seg as f32;
                    let s1 = -rg + 2.0 * rg * (j + 1) as f32 / seg as f32;
                    let a = centre + off + other * s0;
                    let b = centre + off + other * s1;
                    let (fa, fb) = (fade(a), fade(b));
                    if fa <= 0.0 && fb <= 0.0 {
                        continue;
                    }
                    push_line(
                        &mut f.grid,
                        a,
                        b,
                        width,
                        rgba(c, alpha * fa),
                        rgba(c, alpha * fb),
                        false,
                        0.0,
                        0.0,
                    );
                }
            }
        }
    }

    // Rotation axis: through the point, past the formation on both sides of the plane.
    if layers.axis && point.is_finite() {
        let up = point + axis * st.radius * 0.85;
        let down = point - axis * st.radius * 0.55;
        let c = AXIS_COLOR;
        push_line(
            &mut f.lines,
            down,
            point,
            2.0 * px,
            rgba(c, 0.0),
            rgba(c, 0.55),
            false,
            0.0,
            0.0,
        );
        push_line(
            &mut f.lines,
            point,
            up,
            2.4 * px,
            rgba(c, 0.9),
            rgba(c, 0.9),
            false,
            0.0,
            14.0 * px,
        );
    }

    // Rotation point: its path (travelled solid, to come dashed) and the marker.
    if layers.rotation_point && point.is_finite() {
        if st.point_moves && st.point_path.len() > 1 {
            let c = PATH_COLOR;
            let k_now = st.sample_t.partition_point(|&s| s <= snap.t);
            for k in 1..st.point_path.len() {
                let (a, b) = (st.point_path[k - 1], st.point_path[k]);
                if k < k_now {
                    push_line(
                        &mut f.lines,
                        a,
                        b,
                        2.0 * px,
                        rgba(c, 0.75),
                        rgba(c, 0.75),
                        true,
                        0.0,
                        0.0,
                    );
                } else {
                    push_line(
                        &mut f.lines,
                        a,
                        b,
                        1.5 * px,
                        rgba(c, 0.35),
                        rgba(c, 0.35),
                        false,
                        5.0 * px,
                        0.0,
                    );
                }
            }
            if k_now > 0 && k_now <= st.point_path.len() {
                let a = st.point_path[k_now - 1];
                push_line(
                    &mut f.lines,
                    a,
                    point,
                    2.0 * px,
                    rgba(c, 0.75),
                    rgba(c, 0.75),
                    true,
                    0.0,
                    0.0,
                );
            }
        }
        // Marker: a white ball inside a ring lying in the plane.
        let (e1, e2, _) = axis_basis(axis);
        let ring = r_body * 1.5;
        let c = rgba(POINT_COLOR, 0.95);
        let k = 40;
        for j in 0..k {
            let a0 = j as f32 / k as f32 * std::f32::consts::TAU;
            let a1 = (j + 1) as f32 / k as f32 * std::f32::consts::TAU;
            let p0 = point + (e1 * a0.cos() + e2 * a0.sin()) * ring;
            let p1 = point + (e1 * a1.cos() + e2 * a1.sin()) * ring;
            push_line(&mut f.lines, p0, p1, 2.0 * px, c, c, true, 0.0, 0.0);
        }
        f.spheres.push(SphereInstance {
            center: point.to_array(),
            radius: r_body * 0.45,
            color: [1.0, 1.0, 1.0, 1.0],
            style: [STYLE_MARKER, 0.0, 0.0, 0.0],
        });
        f.point_px = cam
            .project(point)
            .map(|(x, y, depth)| (x, y, ring / cam.world_per_pixel(depth)));
    }

    // Trails: where each spacecraft has been, fading with age.
    if layers.trails && st.duration > 0.0 {
        let k_now = st.sample_t.partition_point(|&s| s < snap.t);
        // In a sequence, the trail covers the rotation under way and the one before: fifteen
        // rotations of history would hide the formation.
        let bounds = &st.info.rotation_boundaries;
        let t_from = snap
            .rotation_index
            .checked_sub(1)
            .and_then(|k| bounds.get(k))
            .copied()
            .unwrap_or(0.0);
        let k_from = st.sample_t.partition_point(|&s| s < t_from).min(k_now);
        let width = if swarm { 1.0 * px } else { 2.4 * px };
        let a_max = if swarm { 0.35 } else { 0.9 };
        let age_alpha = |t: f64| -> f32 {
            let u = if snap.t > t_from {
                ((t - t_from) / (snap.t - t_from)) as f32
            } else {
                1.0
            };
            a_max * (0.08 + 0.92 * u.clamp(0.0, 1.0))
        };
        for i in (0..n).filter(|&i| detailed(i)) {
            let c = st.colors[i];
            let now = st.local(&snap.spacecraft[i].position);
            let mut prev: Option<(Vec3, f32)> = None;
            for k in k_from..k_now {
                let p = st.sample_pos[k * st.n + i];
                let a = age_alpha(st.sample_t[k]);
                if let Some((q, qa)) = prev {
                    push_line(
                        &mut f.lines,
                        q,
                        p,
                        width,
                        rgba(c, qa),
                        rgba(c, a),
                        false,
                        0.0,
                        0.0,
                    );
                }
                prev = Some((p, a));
            }
            if let Some((q, qa)) = prev {
                push_line(
                    &mut f.lines,
                    q,
                    now,
                    width,
                    rgba(c, qa),
                    rgba(c, a_max),
                    false,
                    0.0,
                    0.0,
                );
            }
        }
    }

    // Ghosts of where each spacecraft starts and ends.
    if layers.ghosts && !swarm {
        for i in 0..n {
            let c = st.colors[i];
            let now = st.local(&snap.spacecraft[i].position);
            for (p, alpha, outline) in [(st.start_pos[i], 0.22, 0.0), (st.end_pos[i], 0.45, 0.5)] {
                if p.is_finite() && (!now.is_finite() || (p - now).length() > r_body * 1.2) {
                    f.ghosts.push(SphereInstance {
                        center: p.to_array(),
                        radius: r_body,
                        color: rgba(c, alpha),
                        style: [STYLE_GHOST, outline, 0.0, 0.0],
                    });
                }
            }
        }
    }

    // Bodies, thrust arrows and labels.
    let arrow_len = st.radius * 0.32;
    for i in 0..n {
        let sc = &snap.spacecraft[i];
        let p = st.local(&sc.position);
        if !p.is_finite() {
            continue;
        }
        let limiting = snap.limiting_spacecraft == i && n > 1;
        let dry = sc.dry || (sc.fuel.is_finite() && sc.fuel <= 0.0);
        let c = st.colors[i];
        f.spheres.push(SphereInstance {
            center: p.to_array(),
            radius: r_body,
            color: rgba(c, 1.0),
            style: [if dry { STYLE_DRY } else { STYLE_BODY }, 0.0, 0.0, 0.0],
        });
        if layers.thrust && st.thrust_max > 0.0 && !dry && detailed(i) {
            let t = Vec3::new(sc.thrust.x as f32, sc.thrust.y as f32, sc.thrust.z as f32);
            let m = sc.thrust.norm();
            if m.is_finite() && m > st.thrust_max * 1e-4 && t.is_finite() {
                let dir = t / t.length().max(1e-30);
                // Square-root scale: coast thrust (a few % of the peak) stays readable.
                let len = arrow_len * ((m / st.thrust_max) as f32).sqrt();
                let start = p + dir * r_body * 1.05;
                let end = start + dir * len;
                let (w, head) = if swarm {
                    (1.2 * px, 0.0)
                } else {
                    (3.0 * px, 13.0 * px)
                };
                // A very short arrow keeps a readable head.
                let len_px = cam
                    .project(start)
                    .zip(cam.project(end))
                    .map(|(a, b)| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt())
                    .unwrap_or(0.0);
                let head = head.min(len_px * 0.8);
                if let (Some(a), Some(b)) = (cam.project(start), cam.project(end)) {
                    f.arrows_px.push([(a.0, a.1), (b.0, b.1)]);
                }
                push_line(
                    &mut f.lines,
                    start,
                    end,
                    w,
                    THRUST_COLOR,
                    THRUST_COLOR,
                    false,
                    0.0,
                    head,
                );
            }
        }
        if layers.labels
            && !swarm
            && let Some((x, y, depth)) = cam.project(p)
        {
            let wpp = cam.world_per_pixel(depth);
            f.labels.push(Label {
                x,
                y,
                r_px: (r_body / wpp).max(3.0),
                text: st.names[i].clone(),
                color: c,
                limiting,
                dry,
            });
        }
    }

    // Opaque bodies back to front, so that their anti-aliased edges blend over what is behind.
    let fwd = cam.forward;
    let depth_of = |s: &SphereInstance| -> f32 { Vec3::from(s.center).dot(fwd) };
    f.spheres
        .sort_by(|a, b| depth_of(b).total_cmp(&depth_of(a)));
    f.ghosts.sort_by(|a, b| depth_of(b).total_cmp(&depth_of(a)));
    f
}
