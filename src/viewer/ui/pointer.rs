//! What the mouse on the 3-D view works with: the drag under way, the view's pixels and the
//! camera's screen axes.

use egui::{Rect, pos2};
use glam::Vec3;

use super::orbit::Orbit;
use crate::render::Camera;

/// What a drag on the 3-D view does, from where it was pressed.
#[derive(Clone, Debug)]
pub(crate) enum DragKind {
    Orbit,
    Pan,
    /// Moves spacecraft `index` (top view), whose initial position was `start`. `undo_turn`
    /// takes a displacement of the drawn position at the press's time back to one of the initial
    /// position (the inverse of the attitude turned by then), so that the spacecraft follows the
    /// pointer at any time, not only at t = 0.
    Move {
        index: usize,
        start: nalgebra::Vector3<f64>,
        undo_turn: nalgebra::Rotation3<f64>,
    },
}

/// A drag under way: everything is measured from the press, so no pixel is lost to egui's drag
/// threshold and the result does not depend on how the motion was split into frames.
#[derive(Clone, Debug)]
pub(crate) struct Drag {
    /// Where the button went down (points).
    pub origin: egui::Pos2,
    pub kind: DragKind,
    /// The orbit and camera at the press. While a spacecraft moves, the view keeps this camera
    /// (re-plans would re-frame it under the pointer otherwise).
    pub orbit: Orbit,
    pub camera: Camera,
    /// The local frame's origin of `camera` (it moves with each re-plan).
    pub frame_origin: nalgebra::Vector3<f64>,
}

/// The 3-D view's rectangle (points) and the pixels per point it is drawn at.
pub(crate) struct ViewPixels {
    pub rect: Rect,
    pub ppp: f32,
}

impl ViewPixels {
    /// Its size in pixels (at least 1 x 1).
    pub fn size(&self) -> (u32, u32) {
        (
            (self.rect.width() * self.ppp).round().max(1.0) as u32,
            (self.rect.height() * self.ppp).round().max(1.0) as u32,
        )
    }

    /// The pixel of the view at window point `p`.
    pub fn of(&self, p: egui::Pos2) -> egui::Pos2 {
        pos2(
            (p.x - self.rect.min.x) * self.ppp,
            (p.y - self.rect.min.y) * self.ppp,
        )
    }
}

/// A camera's screen axes in the scene and the size of a pixel at its target: how a move on the
/// screen maps into the target's plane.
pub(crate) struct ScreenAxes {
    pub right: Vec3,
    pub up: Vec3,
    pub metres_per_pixel: f32,
}

impl ScreenAxes {
    pub fn of(cam: &Camera) -> Self {
        let depth = (cam.target - cam.eye).dot(cam.forward).max(1e-6);
        Self {
            right: cam.view.row(0).truncate(),
            up: cam.view.row(1).truncate(),
            metres_per_pixel: cam.world_per_pixel(depth),
        }
    }

    /// The move in the target's plane of one of (`dx`, `dy`) pixels (y down).
    pub fn along(&self, dx: f32, dy: f32) -> Vec3 {
        let wpp = self.metres_per_pixel;
        self.right * (dx * wpp) - self.up * (dy * wpp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn view_pixels_count_from_the_views_corner() {
        let v = ViewPixels {
            rect: Rect::from_min_max(pos2(10.0, 20.0), pos2(110.5, 70.0)),
            ppp: 2.0,
        };
        assert_eq!(v.size(), (201, 100));
        assert_eq!(v.of(pos2(15.0, 25.0)), pos2(10.0, 10.0));
        let empty = ViewPixels {
            rect: Rect::NOTHING,
            ppp: 1.0,
        };
        assert_eq!(empty.size(), (1, 1));
    }

    #[test]
    fn a_screen_move_is_along_right_and_against_up() {
        let ax = ScreenAxes {
            right: Vec3::X,
            up: Vec3::Z,
            metres_per_pixel: 0.5,
        };
        assert_eq!(ax.along(4.0, 2.0), Vec3::new(2.0, 0.0, -1.0));
    }
}
