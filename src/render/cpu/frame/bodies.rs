//! The spacecraft of a frame: bodies, labels, thrust arrows, trails and the start and end
//! ghosts.

use glam::Vec3;

use super::ctx::Ctx;
use super::data::{Body, Frame, Label};
use crate::render::cpu::lines::LineBatch;
use crate::render::cpu::options::Layers;
use crate::render::cpu::palette::{PLUME_COLOR, THRUST_COLOR, rgba};
use crate::render::cpu::style::{SphereFlags, SphereInstance};

/// The trail window of the frame: the samples from `k_from` to `k_now`, their age's opacity and
/// the trail's width and opacity now.
pub(super) struct TrailSpan {
    k_from: usize,
    k_now: usize,
    t_from: f64,
    width: f32,
    a_max: f32,
}

impl TrailSpan {
    pub(super) fn new(c: &Ctx) -> Self {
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
    pub(super) fn draw(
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
pub(super) fn trails(c: &Ctx, out: &mut LineBatch) {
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
pub(super) fn ghosts(c: &Ctx, out: &mut Vec<SphereInstance>) {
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
/// The plumes of spacecraft `i`'s firing thrusters (fixed in its body): each thruster's share
/// of the delivered thrust by the least-fuel allocation, drawn from its nozzle on the sphere
/// away from the direction it pushes, a plume at full thrust a sixth of the formation's radius.
/// `(i, k)`: the spacecraft's index in the scene and in the snapshot's list.
pub(super) fn plumes(c: &Ctx, (i, k): (usize, usize), p: Vec3, f: &mut Frame) {
    let Some(Some(set)) = c.st.info.thrusters.get(i) else {
        return;
    };
    let sc = &c.snap.spacecraft[k];
    let attitude = c.st.info.attitude_at(c.snap);
    let force = attitude.inverse_transform_vector(&sc.thrust);
    let Ok(split) = set.allocate(&force) else {
        return;
    };
    let full = c.st.radius / 6.0;
    for (t, u) in set.thrusters().iter().zip(&split.thrusts) {
        let share = (u / t.max_thrust) as f32;
        if !(share > 1e-3 && share.is_finite()) {
            continue;
        }
        let push = attitude * t.direction.into_inner();
        let out = -Vec3::new(push.x as f32, push.y as f32, push.z as f32);
        let nozzle = p + out * c.r_body;
        f.lines
            .add_segment(nozzle, nozzle + out * (full * share.min(1.0)))
            .width_px(5.0 * c.px)
            .color(PLUME_COLOR);
    }
}

/// The longest thrust arrow in maneuver radii: lengths go as the square root of the thrust.
pub(crate) const THRUST_ARROW: f32 = 0.32;

pub(super) fn thrust_arrow(c: &Ctx, i: usize, p: Vec3, f: &mut Frame) {
    let (st, cam) = (c.st, c.cam);
    let sc = &c.snap.spacecraft[i];
    let t = Vec3::new(sc.thrust.x as f32, sc.thrust.y as f32, sc.thrust.z as f32);
    let m = sc.thrust.norm();
    if !(m.is_finite() && m > st.thrust_max * 1e-4 && t.is_finite()) {
        return;
    }
    let dir = t / t.length().max(1e-30);
    let len = st.radius * THRUST_ARROW * ((m / st.thrust_max) as f32).sqrt();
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
pub(super) fn bodies(c: &Ctx, layers: &Layers, f: &mut Frame) {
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
        if layers.thrusters && !dry && c.detailed(i) {
            plumes(c, (i, i), p, f);
        }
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
pub(super) fn push_body(c: &Ctx, f: &mut Frame, (i, p, dry): (usize, Vec3, bool), outline: f32) {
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
