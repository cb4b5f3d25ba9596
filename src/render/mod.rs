//! The renderer of a maneuver: the one draw path of the project, in two layers.
//!
//! * The CPU layer turns (snapshot, [`SceneStatics`], [`ViewTarget`]) into a [`Frame`]: sphere
//!   instances, [`LineBatch`]es, labels and the overlay's [`OverlayLayout`], as plain data that
//!   needs no device ([`Frame::build`]).
//! * The GPU layer: one [`GpuContext`] (instance, adapter, device; the [`Backend`] is chosen in
//!   one place) shared by the headless path and the window, the one [`Readback`], and the
//!   painters. [`FramePainter`] uploads a frame and records it (3-D scene and egui overlay) into
//!   any [`wgpu::TextureView`], so a window draws exactly the image [`Renderer`] reads back.
//! * [`render_sequence`] streams a whole maneuver to `frame_0000.png` ... (PNG encoding on its
//!   own thread), with an optional animated GIF and MP4; the files are [`crate::output`]'s.
//!
//! The renderer reads only the types of [`crate::sim::snapshot`].

mod backend;
mod camera;
mod egui_paint;
mod error;
mod frame;
mod gpu;
mod headless;
mod layout;
mod lines;
mod overlay;
mod painter;
mod palette;
mod scene;
mod sequence;
mod splat;
mod style;
mod view;

pub use backend::{Backend, UnknownBackend};
pub use camera::{Camera, CameraMove, Framing};
/// egui's meshes through the project's own pipeline, for the viewer's panels.
pub(crate) use egui_paint::EguiPainter;
pub use error::RenderError;
pub use frame::{Body, Cloud, Frame, FrameSnapshot, FuelRow, FuelSummary, Label, followed_camera};
pub use gpu::{GpuContext, GpuInfo, Readback, copyable_target};
pub use headless::{PendingFrame, Renderer};
pub use layout::{OverlayLayout, pixels_per_point};
pub use lines::{LineBatch, SegmentBuilder};
/// egui with the project's fonts and look, for the overlay and the viewer's widgets.
pub(crate) use overlay::egui_context;
pub use painter::{
    DEPTH_FORMAT, FramePainter, PreparedFrame, TARGET_FORMAT, background, begin_frame_pass,
};
pub use palette::phase_color;
/// The axis's and the rotation point's colours (sRGB), for files that draw them like the renderer.
pub use palette::{AXIS_COLOR, POINT_COLOR};
pub use scene::{CloudStatics, SceneStatics};
pub use sequence::{
    Progress, SequenceOptions, SequenceReport, frame_time, frame_times, render_sequence,
};
pub use style::{FrameFlags, LineFlags, LineInstance, SphereFlags, SphereInstance};
pub use view::{Projection, ViewTarget};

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

/// Camera overrides. `None` fields are chosen automatically from the whole maneuver.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraOptions {
    /// Azimuth about the rotation axis, degrees (0 looks along +y of the axis frame).
    pub azimuth_deg: f64,
    /// Elevation above the plane perpendicular to the axis, degrees.
    pub elevation_deg: f64,
    /// Distance from the framed centre (m); `None`: fit the whole maneuver.
    pub distance: Option<f64>,
    /// Vertical field of view, degrees (perspective only).
    pub fov_deg: f64,
    /// Orthographic view looking down the rotation axis.
    pub top_view: bool,
}

impl Default for CameraOptions {
    fn default() -> Self {
        Self {
            azimuth_deg: -35.0,
            elevation_deg: 32.0,
            distance: None,
            fov_deg: 35.0,
            top_view: false,
        }
    }
}

/// What a frame shows; everything on by default.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layers {
    pub grid: bool,
    pub axis: bool,
    pub rotation_point: bool,
    pub trails: bool,
    pub ghosts: bool,
    pub thrust: bool,
    pub labels: bool,
    pub fuel_bars: bool,
    pub caption: bool,
    /// A campaign's target direction and boresight.
    pub target: bool,
}

impl Default for Layers {
    fn default() -> Self {
        Self {
            grid: true,
            axis: true,
            rotation_point: true,
            trails: true,
            ghosts: true,
            thrust: true,
            labels: true,
            fuel_bars: true,
            caption: true,
            target: true,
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
