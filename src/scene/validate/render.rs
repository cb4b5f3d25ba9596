//! `[render]`: the camera and the output of the renderer.

use super::checks::Validator;
use crate::limits::{ELEVATION_DEG, FOV_DEG, FPS, FRAMES, IMAGE_SIZE};
use crate::scene::error::SceneError;
use crate::scene::settings::RenderSettings;

impl Validator<'_> {
    pub(crate) fn render(&self, r: &RenderSettings) -> Result<(), SceneError> {
        if let Some(v) = r.azimuth_deg
            && !v.is_finite()
        {
            return Err(self.err(
                "render.azimuth_deg",
                format!("is {v:?}; it must be a finite angle in degrees"),
            ));
        }
        if let Some(v) = r.elevation_deg
            && !ELEVATION_DEG.contains(v)
        {
            return Err(self.err(
                "render.elevation_deg",
                format!("is {v:?}; allowed: {ELEVATION_DEG}"),
            ));
        }
        if let Some(v) = r.distance {
            self.positive("render.distance", v, "m")?;
        }
        if let Some(v) = r.fov_deg
            && !FOV_DEG.contains(v)
        {
            return Err(self.err("render.fov_deg", format!("is {v:?}; allowed: {FOV_DEG}")));
        }
        if let Some([w, h]) = r.size
            && !IMAGE_SIZE.contains((w, h))
        {
            let (lo, hi) = (IMAGE_SIZE.min.0, IMAGE_SIZE.max.0);
            return Err(self.err(
                "render.size",
                format!("is [{w}, {h}]; each side must be {lo} to {hi} pixels"),
            ));
        }
        if let Some(v) = r.fps
            && !FPS.contains(v)
        {
            return Err(self.err("render.fps", format!("is {v:?}; allowed: {FPS}")));
        }
        if let Some(v) = r.frames
            && !FRAMES.contains(v as u64)
        {
            return Err(self.err("render.frames", format!("is {v}; allowed: {FRAMES}")));
        }
        Ok(())
    }
}
