//! The orbit camera on top of the renderer's automatic framing.

use glam::Vec3;

use crate::render::{Camera, CameraMove, CameraOptions, Layers, SceneStatics, ViewTarget};

/// Orbit camera on top of the renderer's automatic framing: the direction (azimuth, elevation or
/// the top view, as `pivot render --azimuth/--elevation/--top-view`), a dolly towards the target
/// and a pan of the target. With `dolly` 1 and no pan it is the headless renderer's camera.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Orbit {
    pub base: CameraOptions,
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
    pub top_view: bool,
    /// Distance to the target over the automatic framing's (< 1: closer); in the top view the
    /// half height of the view over the framed one. Within [`DOLLY_RANGE`].
    pub dolly: f32,
    /// The target moved off the framed centre (m, the scene's local axes).
    pub pan: Vec3,
}

/// How far the wheel dollies: from 1/50 of the framed distance to 20 times it.
pub(crate) const DOLLY_RANGE: (f32, f32) = (0.02, 20.0);
/// Degrees of azimuth or elevation per pixel dragged.
pub(crate) const ORBIT_DEG_PER_PX: f64 = 0.3;
/// Dolly per point of scroll: exp(-k), so that a wheel notch (egui: 40 points) is about 15 %.
const DOLLY_PER_SCROLL_POINT: f32 = 0.004;

impl Orbit {
    pub fn new(base: CameraOptions) -> Self {
        Self {
            azimuth_deg: base.azimuth_deg,
            elevation_deg: base.elevation_deg,
            top_view: base.top_view,
            base,
            dolly: 1.0,
            pan: Vec3::ZERO,
        }
    }

    pub fn options(&self) -> CameraOptions {
        CameraOptions {
            azimuth_deg: self.azimuth_deg,
            elevation_deg: self.elevation_deg,
            top_view: self.top_view,
            ..self.base.clone()
        }
    }

    /// Back to the automatic framing of everything (keeps the direction).
    pub fn frame_all(&mut self) {
        self.dolly = 1.0;
        self.pan = Vec3::ZERO;
    }

    /// Scroll of `points` (up: > 0) dollies in, down dollies out.
    pub fn scroll(&mut self, points: f32) {
        let d = self.dolly * (-points * DOLLY_PER_SCROLL_POINT).exp();
        if d.is_finite() {
            self.dolly = d.clamp(DOLLY_RANGE.0, DOLLY_RANGE.1);
        }
    }

    /// The camera of a `w` x `h` view: the renderer's, dollied and panned.
    pub fn camera(&self, statics: &SceneStatics, layers: &Layers, w: u32, h: u32) -> Camera {
        let mv = self.camera_move();
        ViewTarget::framed(statics, &self.options(), layers, (w, h), mv).camera
    }

    /// The dolly and pan, as the renderer takes them.
    pub fn camera_move(&self) -> CameraMove {
        CameraMove {
            dolly: self.dolly,
            shift: self.pan,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wheel_dollies_within_its_range_and_back() {
        let mut o = Orbit::new(CameraOptions::default());
        o.scroll(40.0);
        assert!((o.dolly - (-0.16f32).exp()).abs() < 1e-6, "{}", o.dolly);
        o.scroll(-40.0);
        assert!((o.dolly - 1.0).abs() < 1e-6);
        o.scroll(1e6);
        assert_eq!(o.dolly, DOLLY_RANGE.0);
        o.scroll(-5000.0);
        assert_eq!(o.dolly, DOLLY_RANGE.1);
        o.scroll(f32::NAN);
        assert_eq!(o.dolly, DOLLY_RANGE.1);
        o.pan = Vec3::ONE;
        o.azimuth_deg = 12.0;
        o.frame_all();
        assert_eq!((o.dolly, o.pan, o.azimuth_deg), (1.0, Vec3::ZERO, 12.0));
        assert_eq!(o.options().azimuth_deg, 12.0);
    }
}
