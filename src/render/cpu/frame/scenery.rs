//! The scenery of a frame: the reference grid, the rotation axis, the rotation point (its path
//! and marker) and a campaign's target and boresight.

use glam::Vec3;

use super::ctx::Ctx;
use super::data::Frame;
use crate::render::cpu::lines::LineBatch;
use crate::render::cpu::palette::{
    AXIS_COLOR, BORESIGHT_COLOR, GRID_COLOR, PATH_COLOR, POINT_COLOR, TARGET_COLOR, rgba,
};
use crate::render::cpu::scene::{TARGET_REACH, axis_basis, unit_axis};
use crate::render::cpu::style::{SphereFlags, SphereInstance};

/// The grid, the axis and the rotation point: what every frame draws first.
pub(super) fn scenery(c: &Ctx, f: &mut Frame) {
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

/// A campaign's target: a ring with a cross, across t at `TARGET_REACH` radii from the centre,
/// a faint dashed sight line to it, and the boresight b(t) as an arrow that meets it when the
/// retarget is done.
pub(super) fn target(c: &Ctx, f: &mut Frame) {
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
