//! What the renderer is asked for: the image's size, camera, layers, backend and
//! anti-aliasing, checked against [`crate::limits`].

use crate::render::cpu::camera::CameraMove;
use crate::render::cpu::options::{CameraOptions, Layers};
use crate::render::error::RenderError;
use crate::render::gpu::backend::Backend;

/// Anti-aliasing of the 3-D scene. Text and bars are always anti-aliased by egui's feathering.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AntiAliasing {
    /// No anti-aliasing at all (hard edges); mostly for comparisons.
    Off,
    /// Analytic coverage in the shaders (sphere silhouettes, lines, grid): fast on a software
    /// rasteriser and as smooth as 4x MSAA for this kind of scene.
    #[default]
    Analytic,
    /// Analytic coverage plus 4x MSAA (about 3x slower on lavapipe).
    AnalyticMsaa4,
}

impl AntiAliasing {
    pub(crate) fn sample_count(self) -> u32 {
        match self {
            Self::AnalyticMsaa4 => 4,
            _ => 1,
        }
    }
}

/// Everything the renderer needs to know besides the timeline.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    pub width: u32,
    pub height: u32,
    pub camera: CameraOptions,
    /// The viewer's zoom and pan on top of `camera` (none by default; no CLI flag sets it).
    pub camera_move: CameraMove,
    pub backend: Backend,
    pub aa: AntiAliasing,
    pub layers: Layers,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            width: 1280,
            height: 720,
            camera: CameraOptions::default(),
            camera_move: CameraMove::default(),
            backend: Backend::Auto,
            aa: AntiAliasing::Analytic,
            layers: Layers::default(),
        }
    }
}

impl RenderOptions {
    /// Checks the options that do not depend on the device, against [`crate::limits`].
    pub fn validate(&self) -> Result<(), RenderError> {
        use crate::limits::{FOV_DEG, IMAGE_SIZE};
        if !IMAGE_SIZE.contains((self.width, self.height)) {
            return Err(RenderError::InvalidOptions(format!(
                "image size {}x{} is out of range (allowed: {IMAGE_SIZE})",
                self.width, self.height
            )));
        }
        let c = &self.camera;
        if !c.azimuth_deg.is_finite() || !c.elevation_deg.is_finite() {
            return Err(RenderError::InvalidOptions(
                "camera azimuth and elevation must be finite".into(),
            ));
        }
        if !FOV_DEG.contains(c.fov_deg) {
            return Err(RenderError::InvalidOptions(format!(
                "field of view {} deg is out of range (allowed: {FOV_DEG})",
                c.fov_deg
            )));
        }
        if let Some(d) = c.distance
            && !(d.is_finite() && d > 0.0)
        {
            return Err(RenderError::InvalidOptions(format!(
                "camera distance {d} must be a positive number of metres"
            )));
        }
        let m = &self.camera_move;
        if !(m.dolly.is_finite() && m.dolly > 0.0 && m.shift.is_finite()) {
            return Err(RenderError::InvalidOptions(format!(
                "camera move (dolly {}, shift {}) must be finite, with a positive dolly",
                m.dolly, m.shift
            )));
        }
        Ok(())
    }
}
