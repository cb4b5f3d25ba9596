//! What a frame is drawn for: the size of the target, its pixels per point, the projection and
//! the camera, in one value instead of long argument lists.

use super::camera::{Camera, CameraMove};
use super::layout::{self, OverlayLayout};
use super::options::{CameraOptions, Layers};
use super::scene::SceneStatics;

/// How the camera projects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Projection {
    Perspective,
    /// The top view, looking down the rotation axis.
    Orthographic,
}

/// A view of a maneuver: target size (px), the overlay's pixels per point, the projection and
/// the camera.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewTarget {
    pub width: u32,
    pub height: u32,
    /// Pixels per egui point of the overlay, also the scale of line widths.
    pub pixels_per_point: f32,
    pub projection: Projection,
    pub camera: Camera,
}

impl ViewTarget {
    /// The view of `camera` (whose size is the target's).
    pub fn new(camera: Camera) -> Self {
        let (width, height) = (camera.width, camera.height);
        Self {
            width,
            height,
            pixels_per_point: layout::pixels_per_point(width, height),
            projection: if camera.ortho {
                Projection::Orthographic
            } else {
                Projection::Perspective
            },
            camera,
        }
    }

    /// The automatic camera of `statics` for a `size` (width, height) target, framed in the
    /// region the overlay of `layers` leaves, then moved by `mv`.
    pub fn framed(
        statics: &SceneStatics,
        opts: &CameraOptions,
        layers: &Layers,
        size: (u32, u32),
        mv: CameraMove,
    ) -> Self {
        let (w, h) = size;
        let region = OverlayLayout::new(w, h, layers, statics.n).scene;
        Self::new(Camera::frame_moved(statics, opts, w, h, region, mv))
    }
}
