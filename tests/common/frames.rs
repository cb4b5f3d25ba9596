//! Where a frame's bodies land in the image, from the renderer's public CPU [`Frame`] API: what
//! [`super::snapshot::check_not_blank`] looks for.

use pivot::render::{Frame, Renderer};
use pivot::sim::snapshot::Timeline;

use super::snapshot::ExpectedBody;

/// The spacecraft bodies (not dry) of `frame`, in spacecraft order, as they land in the image.
pub fn frame_bodies(frame: &Frame, colors: &[[f32; 3]], sphere_radius: f32) -> Vec<ExpectedBody> {
    let cam = &frame.view.camera;
    // A body is drawn at least 3 points wide.
    let min_px = 3.0 * frame.view.pixels_per_point;
    frame
        .bodies
        .iter()
        .filter(|b| !b.dry)
        .filter_map(|b| {
            let (x, y, depth) = cam.project(b.center)?;
            Some(ExpectedBody {
                x,
                y,
                r_px: (sphere_radius / cam.world_per_pixel(depth)).max(min_px),
                rgb: colors[b.spacecraft],
            })
        })
        .collect()
}

/// The bodies (not dry) of `timeline`'s frame at `t` as `renderer` draws it.
pub fn expected_bodies(
    renderer: &mut Renderer,
    timeline: &dyn Timeline,
    t: f64,
) -> Vec<ExpectedBody> {
    let st = renderer.statics(timeline);
    let frame = renderer.frame(timeline, t);
    frame_bodies(&frame, &st.colors, st.sphere_radius)
}
