//! The renderer of a maneuver: the one draw path of the project, in two layers, the GPU one
//! built on the CPU one and never the other way round.
//!
//! * The CPU layer (`cpu/`) turns (snapshot, [`SceneStatics`], [`ViewTarget`]) into a [`Frame`]:
//!   sphere instances, [`LineBatch`]es, labels and the overlay's [`OverlayLayout`], as plain
//!   data that needs no device ([`Frame::build`]). The overlay's egui work (text layout, shapes,
//!   tessellation into meshes) is CPU work too and lives there.
//! * The GPU layer (`gpu/`): one [`GpuContext`] (instance, adapter, device; the [`Backend`] is
//!   chosen in one place) shared by the headless path and the window, the one [`Readback`], and
//!   the painters. [`FramePainter`] uploads a frame and records it (3-D scene and egui overlay)
//!   into any [`wgpu::TextureView`], so a window draws exactly the image [`Renderer`] reads back.
//!   [`render_sequence`] streams a whole maneuver to `frame_0000.png` ... (PNG encoding on its
//!   own thread), with an optional animated GIF and MP4; the files are [`crate::output`]'s.
//!
//! * The web layer (`web/`) writes the same statics and samples into one HTML page that draws
//!   them in a browser with three.js ([`replay`], [`html_page`]); it builds on the CPU layer only.
//!
//! The renderer reads only the types of [`crate::sim::snapshot`].

mod cpu;
mod error;
mod gpu;
mod web;

pub use cpu::camera::{Camera, CameraMove, Framing};
pub use cpu::frame::{
    Body, Cloud, Frame, FrameSnapshot, FuelRow, FuelSummary, Label, followed_camera,
};
pub use cpu::layout::{OverlayLayout, pixels_per_point};
pub use cpu::lines::{LineBatch, SegmentBuilder};
pub use cpu::options::{CameraOptions, Layers};
/// egui with the project's fonts and look, for the overlay and the viewer's widgets.
pub(crate) use cpu::overlay::egui_context;
pub use cpu::palette::phase_color;
/// The axis's and the rotation point's colours (sRGB), for files that draw them like the renderer.
pub use cpu::palette::{AXIS_COLOR, POINT_COLOR};
/// A campaign's trail sample times, which its HTML replay samples too.
pub(crate) use cpu::scene::campaign_sample_times;
pub use cpu::scene::{CloudStatics, SceneStatics};
pub use cpu::style::{FrameFlags, LineFlags, LineInstance, SphereFlags, SphereInstance};
pub use cpu::view::{Projection, ViewTarget};
pub use error::RenderError;
pub use gpu::backend::{Backend, UnknownBackend};
pub use gpu::context::{GpuContext, GpuInfo, Readback, copyable_target};
/// egui's meshes through the project's own pipeline, for the viewer's panels.
pub(crate) use gpu::egui_paint::EguiPainter;
pub use gpu::formats::{DEPTH_FORMAT, TARGET_FORMAT};
pub use gpu::headless::{PendingFrame, Renderer};
pub use gpu::options::{AntiAliasing, RenderOptions};
pub use gpu::painter::{FramePainter, PreparedFrame, background, begin_frame_pass};
pub use gpu::sequence::{
    Progress, SequenceOptions, SequenceReport, frame_time, frame_times, render_sequence,
};
pub use web::{Replay, html_page, html_text, replay};
