//! A scene's `[render]` table, with overrides, as the renderer's options: the one mapping that
//! `pivot render` (whose flags are the overrides) and `pivot view` (which keeps the scene's own
//! camera) share.

use crate::render::{AntiAliasing, Backend, CameraOptions, RenderError, RenderOptions};
use crate::scene::Scene;

/// Overrides of a scene's `[render]` table: None keeps the scene's value (or the default). The
/// viewer passes `RenderOverrides::default()` for the scene's own camera.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderOverrides {
    pub size: Option<(u32, u32)>,
    pub azimuth_deg: Option<f64>,
    pub elevation_deg: Option<f64>,
    pub distance: Option<f64>,
    pub fov_deg: Option<f64>,
    pub top_view: Option<bool>,
    pub msaa: Option<bool>,
    pub backend: Option<Backend>,
}

impl RenderOverrides {
    /// The render options of `scene` with these overrides, checked by the renderer.
    pub fn options(&self, scene: &Scene) -> Result<RenderOptions, RenderError> {
        let r = &scene.render;
        let d = CameraOptions::default();
        let (width, height) = self
            .size
            .or(r.size.map(|[w, h]| (w, h)))
            .unwrap_or((1280, 720));
        let options = RenderOptions {
            width,
            height,
            camera: CameraOptions {
                azimuth_deg: self.azimuth_deg.or(r.azimuth_deg).unwrap_or(d.azimuth_deg),
                elevation_deg: self
                    .elevation_deg
                    .or(r.elevation_deg)
                    .unwrap_or(d.elevation_deg),
                distance: self.distance.or(r.distance),
                fov_deg: self.fov_deg.or(r.fov_deg).unwrap_or(d.fov_deg),
                top_view: self.top_view.or(r.top_view).unwrap_or(false),
            },
            backend: self.backend.unwrap_or_default(),
            aa: if self.msaa.unwrap_or(false) {
                AntiAliasing::AnalyticMsaa4
            } else {
                AntiAliasing::Analytic
            },
            ..RenderOptions::default()
        };
        options.validate()?;
        Ok(options)
    }
}
