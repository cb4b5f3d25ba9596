//! The GPU layer of the renderer: it uploads the CPU layer's frames and records them.
//!
//! * [`context`]: the one device context and readback; [`backend`]: which wgpu backend;
//!   [`formats`]: the texture formats every pass shares; [`options`]: what a renderer is asked.
//! * [`painter`]: the 3-D scene's pipelines and the frame's pass, with [`splat`] (a swarm's
//!   cloud of points) and [`egui_paint`] (the overlay's meshes, which the CPU layer made).
//! * [`headless`]: the offscreen renderer; [`sequence`]: whole maneuvers to image files.

pub(super) mod backend;
pub(super) mod context;
pub(super) mod egui_paint;
pub(super) mod formats;
pub(super) mod headless;
pub(super) mod options;
pub(super) mod painter;
pub(super) mod sequence;
pub(super) mod splat;
