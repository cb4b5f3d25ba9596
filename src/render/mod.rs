//! Headless renderer of a maneuver (issue 3): the one draw path of the project.
//!
//! * [`Renderer`] owns a wgpu device and an offscreen target and turns `(timeline, t)` into an
//!   [`image::RgbaImage`].
//! * [`FramePainter`] is the device-independent part: it records a whole frame (3-D scene and
//!   egui overlay) into any [`wgpu::TextureView`], so a window can draw exactly the same image
//!   into its surface.
//! * [`render_sequence`] streams a whole maneuver to `frame_0000.png` ... (PNG encoding on its
//!   own thread), with an optional animated GIF and MP4 (through `ffmpeg`).
//!
//! The renderer reads only the types of [`crate::sim::snapshot`].

mod camera;
mod egui_paint;
mod error;
mod gpu;
mod headless;
mod overlay;
mod painter;
mod scene;
mod sequence;
pub mod testing;

pub use camera::{Camera, CameraMove, Framing};
/// egui's meshes through the project's own pipeline, for the viewer's panels.
pub(crate) use egui_paint::EguiPainter;
pub use error::RenderError;
pub use gpu::{GpuContext, GpuInfo, instance_flags as gpu_instance_flags};
pub use headless::{PendingFrame, Renderer};
/// The fonts shipped in `assets/fonts`, for the viewer's widgets.
pub(crate) use overlay::font_definitions;
pub use painter::{
    DEPTH_FORMAT, FramePainter, PreparedFrame, TARGET_FORMAT, background, begin_frame_pass,
};
pub use scene::SceneStatics;
pub use sequence::{
    Progress, SequenceOptions, SequenceReport, check_dir_writable, frame_time, frame_times,
    render_sequence, write_png_atomic,
};

/// Which wgpu backend to render with.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BackendChoice {
    /// OpenGL ES through EGL (Mesa llvmpipe on a machine without GPU).
    Gl,
    /// Vulkan (Mesa lavapipe on a machine without GPU).
    Vulkan,
    /// Vulkan if an adapter is found, else GL.
    #[default]
    Auto,
}

impl BackendChoice {
    /// Parses `gl`, `vulkan` (or `vk`) and `auto`.
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "gl" | "gles" | "opengl" => Some(Self::Gl),
            "vulkan" | "vk" => Some(Self::Vulkan),
            "auto" => Some(Self::Auto),
            _ => None,
        }
    }
}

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
    pub backend: BackendChoice,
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
            backend: BackendChoice::Auto,
            aa: AntiAliasing::Analytic,
            layers: Layers::default(),
        }
    }
}

/// Largest image side accepted (the software rasterisers allow 8192 or more).
pub const MAX_SIDE: u32 = 8192;

impl RenderOptions {
    /// Checks the options that do not depend on the device.
    pub fn validate(&self) -> Result<(), RenderError> {
        if self.width < 16 || self.height < 16 || self.width > MAX_SIDE || self.height > MAX_SIDE {
            return Err(RenderError::InvalidOptions(format!(
                "image size {}x{} is out of range (16..={MAX_SIDE} on each side)",
                self.width, self.height
            )));
        }
        let c = &self.camera;
        if !c.azimuth_deg.is_finite() || !c.elevation_deg.is_finite() {
            return Err(RenderError::InvalidOptions(
                "camera azimuth and elevation must be finite".into(),
            ));
        }
        if !(c.fov_deg.is_finite() && c.fov_deg >= 1.0 && c.fov_deg <= 150.0) {
            return Err(RenderError::InvalidOptions(format!(
                "field of view {} deg is out of range (1..=150)",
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
