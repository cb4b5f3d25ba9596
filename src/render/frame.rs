//! The CPU layer: (snapshot, scene statics, view) to a [`Frame`], the plain data of everything
//! drawn (sphere instances, line batches, labels and the overlay's layout). No device is needed:
//! the GPU layer ([`super::FramePainter`]) only uploads and draws it.

use glam::Vec3;

use super::Layers;
use super::camera::Camera;
use super::layout::OverlayLayout;
use super::lines::LineBatch;
use super::palette::{
    AXIS_COLOR, BORESIGHT_COLOR, GRID_COLOR, PATH_COLOR, POINT_COLOR, TARGET_COLOR, THRUST_COLOR,
    rgba,
};
use super::scene::{
    SWARM, SWARM_DETAIL, SceneStatics, TARGET_REACH, axis_basis, centre_of, unit_axis,
};
use super::style::{SphereFlags, SphereInstance};
use super::view::ViewTarget;
use crate::sim::snapshot::{Snapshot, SparseSnapshot, Timeline};

mod cloud;

pub(crate) use cloud::fuel_fraction;
pub use cloud::{Cloud, FuelRow, FuelSummary};

/// A name drawn next to a spacecraft by the overlay.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// Position of the body on screen (px, y down).
    pub x: f32,
    pub y: f32,
    /// Projected radius of the body (px).
    pub r_px: f32,
    pub text: String,
    pub color: [f32; 3],
    pub limiting: bool,
    pub dry: bool,
}

/// A spacecraft's body as drawn, in spacecraft order (the sphere list is sorted by depth).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body {
    /// Index of the spacecraft.
    pub spacecraft: usize,
    /// Centre (local frame).
    pub center: Vec3,
    pub dry: bool,
}

/// Everything drawn in one frame, as plain data.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub view: ViewTarget,
    pub layers: Layers,
    pub layout: OverlayLayout,
    /// Opaque spheres (bodies, the rotation point's marker), back to front.
    pub spheres: Vec<SphereInstance>,
    /// Start and end ghosts, back to front, drawn last.
    pub ghosts: Vec<SphereInstance>,
    /// The reference grid (drawn first, under everything).
    pub grid: LineBatch,
    /// Axis, rotation point, trails and thrust arrows.
    pub lines: LineBatch,
    pub labels: Vec<Label>,
    pub bodies: Vec<Body>,
    /// Rotation point on screen (px) and the radius of its ring (px), for its label.
    pub point_px: Option<(f32, f32, f32)>,
    /// Thrust arrows on screen (px, start and end): labels are kept off them.
    pub arrows_px: Vec<[(f32, f32); 2]>,
    /// Normal of the current grid plane: the rotation axis.
    pub grid_normal: Vec3,
    /// A swarm's bodies as points (statics of a point cloud only).
    pub cloud: Option<Cloud>,
    /// A swarm's fuel panel, summarised here (statics of a point cloud only).
    pub fuel: Option<FuelSummary>,
}

/// What a frame is built from: a whole snapshot, or a swarm's sparse one (statics of a cloud).
#[derive(Clone, Debug)]
pub enum FrameSnapshot {
    Full(Snapshot),
    Sparse(SparseSnapshot),
}

impl FrameSnapshot {
    /// The snapshot of `timeline` at `t` that a frame of `statics` needs: a swarm's sparse one,
    /// with the states of its detailed spacecraft only.
    pub fn at(statics: &SceneStatics, timeline: &dyn Timeline, t: f64) -> Self {
        match &statics.cloud {
            Some(cs) => FrameSnapshot::Sparse(timeline.sparse_snapshot(t, &cs.detail)),
            None => FrameSnapshot::Full(timeline.snapshot(t)),
        }
    }

    /// What the overlay reads (for a swarm, its detailed spacecraft's states only).
    pub fn snapshot(&self) -> &Snapshot {
        match self {
            FrameSnapshot::Full(s) => s,
            FrameSnapshot::Sparse(s) => &s.snapshot,
        }
    }

    /// The frame of this snapshot of `statics`' timeline seen by `view`.
    pub fn frame(&self, statics: &SceneStatics, view: &ViewTarget, layers: &Layers) -> Frame {
        match self {
            FrameSnapshot::Full(s) => Frame::build(statics, s, view, layers),
            FrameSnapshot::Sparse(s) => Frame::build_sparse(statics, s, view, layers),
        }
    }
}

/// What every part of the frame reads.
#[derive(Clone, Copy)]
struct Ctx<'a> {
    st: &'a SceneStatics,
    snap: &'a Snapshot,
    cam: &'a Camera,
    /// Pixel scale of line widths.
    px: f32,
    n: usize,
    swarm: bool,
    /// In a swarm, every `stride`-th spacecraft gets a trail and an arrow.
    stride: usize,
    point: Vec3,
    axis: Vec3,
    r_body: f32,
    /// Where the camera's framing is centred (local): the origin, or a campaign's formation.
    follow: Vec3,
}

impl Ctx<'_> {
    /// In a swarm, trails and thrust arrows of every spacecraft would be noise: draw them for an
    /// evenly spread subset (always with the limiting spacecraft).
    fn detailed(&self, i: usize) -> bool {
        i.is_multiple_of(self.stride) || i == self.snap.limiting_spacecraft
    }
}

/// Reference grid in the plane through the rotation point perpendicular to the axis. Its lines
/// are fixed in the inertial frame (a moving rotation point slides over them) and fade out
/// radially about the centre of the maneuver.
fn grid(c: &Ctx, out: &mut LineBatch) {
    let (axis, px) = (c.axis, c.px);
    let plane_o = if c.point.is_finite() {
        c.point
    } else {
        Vec3::ZERO
    };
    let (u, v, _) = axis_basis(axis);
    // The framed centre projected onto the plane.
    let centre = c.follow + axis * axis.dot(plane_o - c.follow);
    let spacing = c.st.grid_spacing;
    let rg = c.st.radius * 1.45;
    let m = (rg / spacing).ceil() as i32;
    let seg = 10;
    let fade = |p: Vec3| -> f32 {
        let r = (p - centre).length() / rg;
        let x = ((r - 0.45) / 0.55).clamp(0.0, 1.0);
        1.0 - x * x * (3.0 - 2.0 * x)
    };
    for (dir, other) in [(u, v), (v, u)] {
        for k in -m..=m {
            let (alpha, width) = if k.rem_euclid(5) == 0 {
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
                out.add_segment(a, b)
                    .width_px(width)
                    .colors(rgba(GRID_COLOR, alpha * fa), rgba(GRID_COLOR, alpha * fb));
            }
        }
    }
}

/// Rotation axis: through the point, past the formation on both sides of the plane.
fn axis(c: &Ctx, out: &mut LineBatch) {
    let (point, px) = (c.point, c.px);
    let up = point + c.axis * c.st.radius * 0.85;
    let down = point - c.axis * c.st.radius * 0.55;
    out.add_segment(down, point)
        .width_px(2.0 * px)
        .colors(rgba(AXIS_COLOR, 0.0), rgba(AXIS_COLOR, 0.55));
    out.add_segment(point, up)
        .width_px(2.4 * px)
        .color(rgba(AXIS_COLOR, 0.9))
        .arrow_head(14.0 * px);
}

/// The rotation point's path: travelled solid, to come dashed.
fn point_path(c: &Ctx, out: &mut LineBatch) {
    let (st, px) = (c.st, c.px);
    let k_now = st.sample_t.partition_point(|&s| s <= c.snap.t);
    let solid = |out: &mut LineBatch, a: Vec3, b: Vec3| {
        out.add_segment(a, b)
            .width_px(2.0 * px)
            .color(rgba(PATH_COLOR, 0.75))
            .round_caps();
    };
    for k in 1..st.point_path.len() {
        let (a, b) = (st.point_path[k - 1], st.point_path[k]);
        if k < k_now {
            solid(out, a, b);
        } else {
            out.add_segment(a, b)
                .width_px(1.5 * px)
                .color(rgba(PATH_COLOR, 0.35))
                .dashed(5.0 * px);
        }
    }
    if k_now > 0 && k_now <= st.point_path.len() {
        solid(out, st.point_path[k_now - 1], c.point);
    }
}

/// The rotation point's marker: a white ball inside a ring lying in the plane.
fn point_marker(c: &Ctx, f: &mut Frame) {
    let (e1, e2, _) = axis_basis(c.axis);
    let ring = c.r_body * 1.5;
    let color = rgba(POINT_COLOR, 0.95);
    let k = 40;
    for j in 0..k {
        let a0 = j as f32 / k as f32 * std::f32::consts::TAU;
        let a1 = (j + 1) as f32 / k as f32 * std::f32::consts::TAU;
        let p0 = c.point + (e1 * a0.cos() + e2 * a0.sin()) * ring;
        let p1 = c.point + (e1 * a1.cos() + e2 * a1.sin()) * ring;
        f.lines
            .add_segment(p0, p1)
            .width_px(2.0 * c.px)
            .color(color)
            .round_caps();
    }
    f.spheres.push(SphereInstance {
        center: c.point.to_array(),
        radius: c.r_body * 0.45,
        color: [1.0, 1.0, 1.0, 1.0],
        flags: SphereFlags::MARKER,
        ..Default::default()
    });
    f.point_px = c
        .cam
        .project(c.point)
        .map(|(x, y, depth)| (x, y, ring / c.cam.world_per_pixel(depth)));
}

/// The formation's centre now (local): the mean of the finite positions.
fn formation_centre(st: &SceneStatics, snap: &Snapshot, n: usize) -> Vec3 {
    let ps: Vec<Vec3> = snap.spacecraft[..n]
        .iter()
        .map(|s| st.local(&s.position))
        .collect();
    centre_of(&ps)
}

/// A campaign's target: a ring with a cross, across t at `TARGET_REACH` radii from the centre,
/// a faint dashed sight line to it, and the boresight b(t) as an arrow that meets it when the
/// retarget is done.
fn target(c: &Ctx, f: &mut Frame) {
    let Some(cs) = &c.snap.campaign else { return };
    let centre = c.follow;
    let (t, b) = (
        unit_axis(&cs.target, Vec3::ZERO),
        unit_axis(&cs.boresight, Vec3::ZERO),
    );
    let reach = c.st.radius * TARGET_REACH;
    let px = c.px;
    if b != Vec3::ZERO {
        f.lines
            .add_segment(centre, centre + b * reach * 0.92)
            .width_px(2.2 * px)
            .color(rgba(BORESIGHT_COLOR, 0.9))
            .arrow_head(12.0 * px);
    }
    if t == Vec3::ZERO {
        return;
    }
    let mark = centre + t * reach;
    let ring = c.r_body * 1.8;
    let color = rgba(TARGET_COLOR, 0.95);
    f.lines
        .add_segment(centre, mark - t * ring)
        .width_px(1.2 * px)
        .color(rgba(TARGET_COLOR, 0.45))
        .dashed(6.0 * px);
    let (e1, e2, _) = axis_basis(t);
    let k = 32;
    for j in 0..k {
        let a0 = j as f32 / k as f32 * std::f32::consts::TAU;
        let a1 = (j + 1) as f32 / k as f32 * std::f32::consts::TAU;
        let p0 = mark + (e1 * a0.cos() + e2 * a0.sin()) * ring;
        let p1 = mark + (e1 * a1.cos() + e2 * a1.sin()) * ring;
        f.lines
            .add_segment(p0, p1)
            .width_px(2.2 * px)
            .color(color)
            .round_caps();
    }
    for d in [e1, -e1, e2, -e2] {
        f.lines
            .add_segment(mark + d * ring * 0.45, mark + d * ring * 1.6)
            .width_px(2.2 * px)
            .color(color);
    }
}

/// The trail window of the frame: the samples from `k_from` to `k_now`, their age's opacity and
/// the trail's width and opacity now.
struct TrailSpan {
    k_from: usize,
    k_now: usize,
    t_from: f64,
    width: f32,
    a_max: f32,
}

impl TrailSpan {
    fn new(c: &Ctx) -> Self {
        let (st, snap) = (c.st, c.snap);
        let k_now = st.sample_t.partition_point(|&s| s < snap.t);
        // In a sequence, the trail covers the rotation under way and the one before: fifteen
        // rotations of history would hide the formation.
        let t_from = snap
            .rotation_index
            .checked_sub(1)
            .and_then(|k| st.info.rotation_boundaries.get(k))
            .copied()
            .unwrap_or(0.0);
        let k_from = st.sample_t.partition_point(|&s| s < t_from).min(k_now);
        TrailSpan {
            k_from,
            k_now,
            t_from,
            width: if c.swarm { 1.0 * c.px } else { 2.4 * c.px },
            a_max: if c.swarm { 0.35 } else { 0.9 },
        }
    }

    fn age_alpha(&self, t: f64, now: f64) -> f32 {
        let u = if now > self.t_from {
            ((t - self.t_from) / (now - self.t_from)) as f32
        } else {
            1.0
        };
        self.a_max * (0.08 + 0.92 * u.clamp(0.0, 1.0))
    }

    /// The trail of one spacecraft of colour `col`: its sample `k` at `at(k)`, now at `now`.
    fn draw(
        &self,
        c: &Ctx,
        col: [f32; 3],
        at: impl Fn(usize) -> Vec3,
        now: Vec3,
        out: &mut LineBatch,
    ) {
        let st = c.st;
        let mut prev: Option<(Vec3, f32)> = None;
        for k in self.k_from..self.k_now {
            let (p, a) = (at(k), self.age_alpha(st.sample_t[k], c.snap.t));
            if let Some((q, qa)) = prev {
                out.add_segment(q, p)
                    .width_px(self.width)
                    .colors(rgba(col, qa), rgba(col, a));
            }
            prev = Some((p, a));
        }
        if let Some((q, qa)) = prev {
            out.add_segment(q, now)
                .width_px(self.width)
                .colors(rgba(col, qa), rgba(col, self.a_max));
        }
    }
}

/// Trails: where each spacecraft has been, fading with age.
fn trails(c: &Ctx, out: &mut LineBatch) {
    let (st, snap) = (c.st, c.snap);
    let span = TrailSpan::new(c);
    for i in (0..c.n).filter(|&i| c.detailed(i)) {
        let now = st.local(&snap.spacecraft[i].position);
        span.draw(c, st.colors[i], |k| st.sample_pos[k * st.n + i], now, out);
    }
}

/// Where the ghosts stand: the maneuver's ends, or in a campaign those of the retarget under way
/// (its bounds are sample times, see `SceneStatics::new`).
fn ghost_ends<'a>(c: &Ctx<'a>) -> (&'a [Vec3], &'a [Vec3]) {
    let st = c.st;
    let bounds = &st.info.rotation_boundaries;
    let k = c.snap.rotation_index;
    if c.snap.campaign.is_none() || k + 1 >= bounds.len() {
        return (&st.start_pos, &st.end_pos);
    }
    let at = |t: f64| {
        let j = st
            .sample_t
            .partition_point(|&s| s < t)
            .min(st.sample_t.len() - 1);
        &st.sample_pos[j * st.n..(j + 1) * st.n]
    };
    (at(bounds[k]), at(bounds[k + 1]))
}

/// Ghosts of where each spacecraft starts and ends.
fn ghosts(c: &Ctx, out: &mut Vec<SphereInstance>) {
    let (start, end) = ghost_ends(c);
    for i in 0..c.n {
        let col = c.st.colors[i];
        let now = c.st.local(&c.snap.spacecraft[i].position);
        for (p, alpha, outline) in [(start[i], 0.22, 0.0), (end[i], 0.45, 0.5)] {
            if p.is_finite() && (!now.is_finite() || (p - now).length() > c.r_body * 1.2) {
                out.push(SphereInstance {
                    center: p.to_array(),
                    radius: c.r_body,
                    color: rgba(col, alpha),
                    flags: SphereFlags::GHOST,
                    outline,
                    ..Default::default()
                });
            }
        }
    }
}

/// The thrust arrow of spacecraft `i` at `p` (square-root scale: coast thrust, a few % of the
/// peak, stays readable).
fn thrust_arrow(c: &Ctx, i: usize, p: Vec3, f: &mut Frame) {
    let (st, cam) = (c.st, c.cam);
    let sc = &c.snap.spacecraft[i];
    let t = Vec3::new(sc.thrust.x as f32, sc.thrust.y as f32, sc.thrust.z as f32);
    let m = sc.thrust.norm();
    if !(m.is_finite() && m > st.thrust_max * 1e-4 && t.is_finite()) {
        return;
    }
    let dir = t / t.length().max(1e-30);
    let len = st.radius * 0.32 * ((m / st.thrust_max) as f32).sqrt();
    let start = p + dir * c.r_body * 1.05;
    let end = start + dir * len;
    let (w, head) = if c.swarm {
        (1.2 * c.px, 0.0)
    } else {
        (3.0 * c.px, 13.0 * c.px)
    };
    let ends = cam.project(start).zip(cam.project(end));
    // A very short arrow keeps a readable head.
    let len_px = ends
        .map(|(a, b)| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt())
        .unwrap_or(0.0);
    if let Some((a, b)) = ends {
        f.arrows_px.push([(a.0, a.1), (b.0, b.1)]);
    }
    f.lines
        .add_segment(start, end)
        .width_px(w)
        .color(THRUST_COLOR)
        .arrow_head(head.min(len_px * 0.8));
}

/// Bodies, thrust arrows and labels.
fn bodies(c: &Ctx, layers: &Layers, f: &mut Frame) {
    let (st, snap) = (c.st, c.snap);
    for i in 0..c.n {
        let sc = &snap.spacecraft[i];
        let p = st.local(&sc.position);
        if !p.is_finite() {
            continue;
        }
        let limiting = snap.limiting_spacecraft == i && c.n > 1;
        let dry = sc.empty();
        let col = st.colors[i];
        push_body(c, f, (i, p, dry), 0.0);
        if layers.thrust && st.thrust_max > 0.0 && !dry && c.detailed(i) {
            thrust_arrow(c, i, p, f);
        }
        if layers.labels
            && !c.swarm
            && let Some((x, y, depth)) = c.cam.project(p)
        {
            f.labels.push(Label {
                x,
                y,
                r_px: (c.r_body / c.cam.world_per_pixel(depth)).max(3.0),
                text: st.names[i].clone(),
                color: col,
                limiting,
                dry,
            });
        }
    }
}

/// Spacecraft `i`'s body at `p` (local): its pick target and its sphere, `outline` wide.
fn push_body(c: &Ctx, f: &mut Frame, (i, p, dry): (usize, Vec3, bool), outline: f32) {
    f.bodies.push(Body {
        spacecraft: i,
        center: p,
        dry,
    });
    f.spheres.push(SphereInstance {
        center: p.to_array(),
        radius: c.r_body,
        color: rgba(c.st.colors[i], 1.0),
        flags: if dry {
            SphereFlags::DRY
        } else {
            SphereFlags::empty()
        },
        outline,
        ..Default::default()
    });
}

/// Where the camera's framing is centred at `snap` (local): a campaign's formation centre, else
/// the origin.
fn follow_point(statics: &SceneStatics, snap: &Snapshot) -> Vec3 {
    if statics.follow {
        formation_centre(statics, snap, statics.n.min(snap.spacecraft.len()))
    } else {
        Vec3::ZERO
    }
}

/// `camera` as `Frame::build` draws `snap` with it (a campaign's camera follows the formation):
/// what picking a body on screen must project with.
pub fn followed_camera(statics: &SceneStatics, snap: &Snapshot, camera: &Camera) -> Camera {
    match follow_point(statics, snap) {
        Vec3::ZERO => camera.clone(),
        f => camera.rebased(-f),
    }
}

impl Frame {
    /// A frame of `view` showing nothing yet.
    fn empty(view: &ViewTarget, layers: &Layers, n: usize, grid_normal: Vec3) -> Frame {
        Frame {
            view: view.clone(),
            layers: *layers,
            layout: OverlayLayout::new(view.width, view.height, layers, n),
            spheres: Vec::new(),
            ghosts: Vec::new(),
            grid: LineBatch::default(),
            lines: LineBatch::default(),
            labels: Vec::new(),
            bodies: Vec::new(),
            point_px: None,
            arrows_px: Vec::new(),
            grid_normal,
            cloud: None,
            fuel: None,
        }
    }

    /// Builds the frame of `snap` (a snapshot of the timeline of `statics`) seen by `view`.
    pub fn build(
        statics: &SceneStatics,
        snap: &Snapshot,
        view: &ViewTarget,
        layers: &Layers,
    ) -> Frame {
        match &statics.cloud {
            Some(cs) => {
                let sp = SparseSnapshot::from_full(snap.clone(), &cs.detail);
                Frame::build_sparse(statics, &sp, view, layers)
            }
            None => Frame::build_full(statics, snap, view, layers),
        }
    }

    /// Builds the frame of `sp`, a sparse snapshot of the spacecraft of `statics.cloud`'s
    /// `detail` (what [`crate::sim::snapshot::Timeline::sparse_snapshot`] gives): a swarm's
    /// frame without 10^6 states. Statics of no cloud draw the states `sp` holds as a snapshot.
    pub fn build_sparse(
        statics: &SceneStatics,
        sp: &SparseSnapshot,
        view: &ViewTarget,
        layers: &Layers,
    ) -> Frame {
        let Some(cs) = &statics.cloud else {
            return Frame::build_full(statics, &sp.snapshot, view, layers);
        };
        let snap = &sp.snapshot;
        let slots = cloud::detail_slots(cs, sp);
        // A campaign's camera follows the centre of the detailed spacecraft.
        let follow = if statics.follow {
            let ps: Vec<Vec3> = slots
                .iter()
                .flatten()
                .map(|&k| statics.local(&snap.spacecraft[k].position))
                .collect();
            centre_of(&ps)
        } else {
            Vec3::ZERO
        };
        let view = moved_view(view, follow);
        let c = Ctx {
            n: statics.n.min(sp.fuel.len()),
            stride: cs.stride,
            swarm: true,
            ..Ctx::new(statics, snap, &view, follow)
        };
        let mut f = Frame::empty(&view, layers, statics.n, c.axis);
        scenery(&c, &mut f);
        if layers.trails && statics.duration > 0.0 {
            cloud::trails(&c, cs, &slots, &mut f.lines);
        }
        if layers.target {
            target(&c, &mut f);
        }
        cloud::details(&c, (cs, &slots), layers, &mut f);
        cloud::bodies(&c, cs, sp, &mut f);
        sort_by_depth(&mut f, view.camera.forward);
        f
    }

    /// [`Self::build`] of every spacecraft's state.
    fn build_full(
        statics: &SceneStatics,
        snap: &Snapshot,
        view: &ViewTarget,
        layers: &Layers,
    ) -> Frame {
        let follow = follow_point(statics, snap);
        let view = moved_view(view, follow);
        let c = Ctx::new(statics, snap, &view, follow);
        let mut f = Frame::empty(&view, layers, statics.n, c.axis);
        scenery(&c, &mut f);
        if layers.trails && statics.duration > 0.0 {
            trails(&c, &mut f.lines);
        }
        if layers.ghosts && !c.swarm {
            ghosts(&c, &mut f.ghosts);
        }
        if layers.target {
            target(&c, &mut f);
        }
        bodies(&c, layers, &mut f);
        sort_by_depth(&mut f, view.camera.forward);
        f
    }
}

/// `view` with its camera following `follow` (a campaign's formation centre).
fn moved_view(view: &ViewTarget, follow: Vec3) -> ViewTarget {
    if follow != Vec3::ZERO {
        ViewTarget {
            camera: view.camera.rebased(-follow),
            ..view.clone()
        }
    } else {
        view.clone()
    }
}

/// The grid, the axis and the rotation point: what every frame draws first.
fn scenery(c: &Ctx, f: &mut Frame) {
    let layers = f.layers;
    if layers.grid {
        grid(c, &mut f.grid);
    }
    if layers.axis && c.point.is_finite() {
        axis(c, &mut f.lines);
    }
    if layers.rotation_point && c.point.is_finite() {
        if c.st.point_moves && c.st.point_path.len() > 1 {
            point_path(c, &mut f.lines);
        }
        point_marker(c, f);
    }
}

/// Opaque bodies back to front, so that their anti-aliased edges blend over what is behind.
fn sort_by_depth(f: &mut Frame, fwd: Vec3) {
    let depth_of = |s: &SphereInstance| -> f32 { Vec3::from(s.center).dot(fwd) };
    f.spheres
        .sort_by(|a, b| depth_of(b).total_cmp(&depth_of(a)));
    f.ghosts.sort_by(|a, b| depth_of(b).total_cmp(&depth_of(a)));
}

impl<'a> Ctx<'a> {
    /// What every part of the frame of `snap` seen by `view` (already following `follow`) reads.
    fn new(
        statics: &'a SceneStatics,
        snap: &'a Snapshot,
        view: &'a ViewTarget,
        follow: Vec3,
    ) -> Ctx<'a> {
        let n = statics.n.min(snap.spacecraft.len());
        let stride = if n > SWARM {
            n.div_ceil(SWARM_DETAIL)
        } else {
            1
        };
        Ctx {
            follow,
            st: statics,
            snap,
            cam: &view.camera,
            px: view.pixels_per_point,
            n,
            swarm: n > SWARM,
            stride,
            point: statics.local(&snap.rotation_point),
            axis: unit_axis(&snap.axis, statics.axis0),
            r_body: statics.sphere_radius,
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::render::style::LineFlags;
    use crate::render::{CameraMove, CameraOptions};
    use crate::sim::snapshot::{Phase, SpacecraftState, Timeline, TimelineInfo};

    /// Two spacecraft turning a quarter turn about +z around a fixed point in 100 s, far from the
    /// world's origin; the second one thrusts.
    struct Turn {
        info: TimelineInfo,
    }

    const CENTRE: [f64; 3] = [7000e3, -20e3, 5e3];

    impl Turn {
        fn new() -> Self {
            Self {
                info: TimelineInfo {
                    scene_name: "turn".into(),
                    spacecraft_names: vec!["A".into(), "B".into()],
                    initial_fuel: vec![1.0, 1.0],
                    max_thrust: vec![1e-3, 1e-3],
                    mu: 0.0,
                    model: crate::sim::model::Model::Jgcd,
                    rotation_boundaries: vec![0.0, 100.0],
                },
            }
        }
    }

    impl Timeline for Turn {
        fn info(&self) -> &TimelineInfo {
            &self.info
        }
        fn snapshot(&self, t: f64) -> Snapshot {
            let a = std::f64::consts::FRAC_PI_2 * t / 100.0;
            let centre = Vector3::from(CENTRE);
            let at = |r: f64, phase: f64| {
                centre + Vector3::new(r * (a + phase).cos(), r * (a + phase).sin(), 0.0)
            };
            let state = |p: Vector3<f64>, thrust: f64| SpacecraftState {
                position: p,
                velocity: Vector3::zeros(),
                thrust: Vector3::new(0.0, thrust, 0.0),
                fuel: 0.5,
                dry: false,
            };
            Snapshot {
                t,
                rotation_index: 0,
                spacecraft: vec![state(at(100.0, 0.0), 0.0), state(at(50.0, 2.0), 1e-3)],
                rotation_point: centre,
                rotation_point_velocity: Vector3::zeros(),
                axis: Vector3::z(),
                angle_turned: a,
                angle_total: std::f64::consts::FRAC_PI_2,
                phase: Phase::Coast,
                limiting_spacecraft: 0,
                campaign: None,
            }
        }
        fn phase_spans(&self) -> Vec<(f64, f64, Phase)> {
            vec![(0.0, 100.0, Phase::Coast)]
        }
    }

    /// `Turn` as a campaign's retarget whose formation drifts along +x (1 m/s): the target is
    /// +y, the boresight turns from +x onto it.
    struct Retarget(Turn);

    impl Timeline for Retarget {
        fn info(&self) -> &TimelineInfo {
            &self.0.info
        }
        fn snapshot(&self, t: f64) -> Snapshot {
            let mut s = self.0.snapshot(t);
            for sc in &mut s.spacecraft {
                sc.position.x += t;
            }
            s.rotation_point.x += t;
            let a = s.angle_turned;
            s.campaign = Some(crate::sim::snapshot::CampaignState {
                strategy: crate::sim::campaign::Strategy::Equalised,
                retarget: 3,
                retargets: 7,
                target: Vector3::y(),
                boresight: Vector3::new(a.cos(), a.sin(), 0.0),
                reserve: 0.1,
            });
            s
        }
        fn phase_spans(&self) -> Vec<(f64, f64, Phase)> {
            self.0.phase_spans()
        }
    }

    fn retarget_frame(t: f64, layers: Layers) -> (SceneStatics, Snapshot, Frame) {
        frame_of(&Retarget(Turn::new()), t, layers)
    }

    #[test]
    fn a_campaign_frame_marks_the_target_and_the_boresight_and_follows_the_formation() {
        let off = retarget_frame(50.0, only(|_| {})).2;
        assert!(off.lines.is_empty());
        let (st, snap, f) = retarget_frame(50.0, only(|l| l.target = true));
        assert!(st.follow && !st.point_moves);
        // The boresight's arrow, the dashed sight line, the 32-segment ring and its cross.
        assert_eq!(f.lines.len(), 1 + 1 + 32 + 4);
        let centre = (0..2)
            .map(|i| st.local(&snap.spacecraft[i].position))
            .sum::<Vec3>()
            / 2.0;
        let bore = &f.lines.segments[0];
        assert!(bore.head_px > 0.0);
        assert!((Vec3::from(bore.p0) - centre).length() < 1e-3);
        let reach = st.radius * TARGET_REACH;
        let dir = (Vec3::from(bore.p1) - centre).normalize();
        let a = snap.angle_turned as f32;
        assert!((dir - Vec3::new(a.cos(), a.sin(), 0.0)).length() < 1e-4);
        // The ring lies across t = +y about centre + t reach.
        for seg in &f.lines.segments[2..34] {
            let p = Vec3::from(seg.p0) - (centre + Vec3::Y * reach);
            assert!(p.y.abs() < 1e-2, "{p}");
            assert!((p.length() - st.sphere_radius * 1.8).abs() < 1e-2);
        }
        // The camera follows the formation: its centre lands on the same pixel as it drifts.
        let px = |t: f64| {
            let (st, snap, f) = retarget_frame(t, Layers::default());
            let c = (0..2)
                .map(|i| st.local(&snap.spacecraft[i].position))
                .sum::<Vec3>()
                / 2.0;
            let (x, y, _) = f.view.camera.project(c).unwrap();
            (x, y)
        };
        let (a, b) = (px(0.0), px(100.0));
        assert!(
            (a.0 - b.0).abs() < 0.5 && (a.1 - b.1).abs() < 0.5,
            "{a:?} {b:?}"
        );
        // Picking projects with the camera the frame was drawn with.
        let view = ViewTarget::framed(
            &st,
            &CameraOptions::default(),
            &f.layers,
            (640, 360),
            CameraMove::default(),
        );
        let picked = followed_camera(&st, &snap, &view.camera);
        assert_eq!(picked.project(centre), f.view.camera.project(centre));
    }

    fn only(f: impl FnOnce(&mut Layers)) -> Layers {
        let mut l = Layers {
            grid: false,
            axis: false,
            rotation_point: false,
            trails: false,
            ghosts: false,
            thrust: false,
            labels: false,
            fuel_bars: false,
            caption: false,
            target: false,
        };
        f(&mut l);
        l
    }

    fn frame_at(t: f64, layers: Layers) -> (SceneStatics, Snapshot, Frame) {
        frame_of(&Turn::new(), t, layers)
    }

    /// The frame of `tl` at `t`, 640x360, framed with the default camera.
    fn frame_of(tl: &dyn Timeline, t: f64, layers: Layers) -> (SceneStatics, Snapshot, Frame) {
        let st = SceneStatics::new(tl);
        let snap = tl.snapshot(t);
        let view = ViewTarget::framed(
            &st,
            &CameraOptions::default(),
            &layers,
            (640, 360),
            CameraMove::default(),
        );
        let frame = Frame::build(&st, &snap, &view, &layers);
        (st, snap, frame)
    }

    #[test]
    fn bodies_sit_at_the_snapshot_positions_minus_the_origin() {
        let (st, snap, f) = frame_at(50.0, Layers::default());
        assert_eq!(f.bodies.len(), 2);
        for b in &f.bodies {
            let p = snap.spacecraft[b.spacecraft].position - st.origin;
            let want = Vec3::new(p.x as f32, p.y as f32, p.z as f32);
            assert!((b.center - want).length() < 1e-3, "{b:?} vs {want}");
            // Its sphere is there too, with the spacecraft's colour.
            let s = f
                .spheres
                .iter()
                .find(|s| Vec3::from(s.center) == b.center)
                .expect("a sphere at the body");
            assert_eq!(s.flags, SphereFlags::empty());
            assert_eq!(&s.color[..3], &st.colors[b.spacecraft]);
        }
        // Local coordinates are small although the world's are thousands of kilometres.
        assert!(
            f.spheres
                .iter()
                .all(|s| Vec3::from(s.center).length() < 1e3)
        );
        // The marker of the rotation point, the only other sphere, lies at the centre.
        let marker: Vec<_> = f
            .spheres
            .iter()
            .filter(|s| s.flags == SphereFlags::MARKER)
            .collect();
        assert_eq!(marker.len(), 1);
        let c = Vector3::from(CENTRE) - st.origin;
        assert!(
            (Vec3::from(marker[0].center) - Vec3::new(c.x as f32, c.y as f32, c.z as f32)).length()
                < 1e-3
        );
        assert_eq!(f.spheres.len(), 3);
    }

    #[test]
    fn each_layer_adds_its_own_lines_and_nothing_when_off() {
        let none = frame_at(50.0, only(|_| {})).2;
        assert!(none.grid.is_empty() && none.lines.is_empty());
        assert!(none.labels.is_empty() && none.ghosts.is_empty() && none.arrows_px.is_empty());
        // Bodies are always drawn.
        assert_eq!(none.bodies.len(), 2);

        // The axis: a fading stub below the plane and an arrow above it.
        let axis = frame_at(50.0, only(|l| l.axis = true)).2;
        assert_eq!(axis.lines.len(), 2);
        assert!(axis.lines.segments[1].head_px > 0.0);
        assert!(axis.grid.is_empty());

        // A fixed rotation point: its 40-segment ring, round-capped, and no path.
        let point = frame_at(50.0, only(|l| l.rotation_point = true)).2;
        assert_eq!(point.lines.len(), 40);
        assert!(
            point
                .lines
                .segments
                .iter()
                .all(|s| s.flags == LineFlags::ROUND_CAPS)
        );
        assert!(point.point_px.is_some());

        // One thrust arrow (the second spacecraft's), kept for the labels.
        let thrust = frame_at(50.0, only(|l| l.thrust = true)).2;
        assert_eq!((thrust.lines.len(), thrust.arrows_px.len()), (1, 1));

        // Trails: one segment per sample passed (and one to the body) for each spacecraft.
        let (st, _, trails) = frame_at(50.0, only(|l| l.trails = true));
        let passed = st.sample_t.partition_point(|&s| s < 50.0);
        assert_eq!(trails.lines.len(), 2 * passed);

        // The grid goes to its own batch, drawn under everything.
        let grid = frame_at(50.0, only(|l| l.grid = true)).2;
        assert!(grid.lines.is_empty() && grid.grid.len() > 50);

        // Labels and ghosts (the bodies have moved off their start and end).
        let labels = frame_at(50.0, only(|l| l.labels = true)).2;
        assert_eq!(labels.labels.len(), 2);
        assert_eq!(labels.labels[1].text, "B");
        let ghosts = frame_at(50.0, only(|l| l.ghosts = true)).2;
        assert_eq!(ghosts.ghosts.len(), 4);
        assert!(ghosts.ghosts.iter().all(|g| g.flags == SphereFlags::GHOST));
    }

    #[test]
    fn the_view_and_layout_travel_with_the_frame() {
        let (_, _, f) = frame_at(0.0, Layers::default());
        assert_eq!((f.view.width, f.view.height), (640, 360));
        assert_eq!(f.view.pixels_per_point, 0.75);
        assert_eq!(f.layout.ppp, f.view.pixels_per_point);
        assert!(f.layout.panel.is_some() && f.layout.caption.is_some());
        let top = frame_at(
            0.0,
            Layers {
                fuel_bars: false,
                ..Layers::default()
            },
        )
        .2;
        assert!(top.layout.panel.is_none());
        // Every body is projected inside the image.
        for l in &f.labels {
            assert!(
                (0.0..640.0).contains(&l.x) && (0.0..360.0).contains(&l.y),
                "{l:?}"
            );
        }
    }
}
