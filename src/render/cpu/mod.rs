//! The CPU layer of the renderer: everything a frame is, as plain data, built without a device.
//!
//! * [`scene`]: the statics of a timeline, sampled once; [`camera`] and [`view`]: the automatic
//!   camera and the view a frame is drawn for; [`options`]: the camera's overrides and layers.
//! * [`frame`]: (snapshot, statics, view) to a `Frame` of sphere and line instances ([`style`],
//!   [`lines`]), labels and pick targets, in the colours of [`palette`].
//! * [`layout`] and [`overlay`]: where the overlay's panels go, and the overlay itself as egui
//!   shapes and tessellated meshes (egui's text layout and tessellation run on the CPU).
//!
//! Nothing here uses the graphics device or imports the GPU layer.

pub(super) mod camera;
pub(super) mod frame;
pub(super) mod layout;
pub(super) mod lines;
pub(super) mod options;
pub(super) mod overlay;
pub(super) mod palette;
pub(super) mod scene;
pub(super) mod style;
pub(super) mod view;
