//! The CPU layer's frame: (snapshot, scene statics, view) to a [`Frame`], the plain data of
//! everything drawn (sphere instances, line batches, labels and the overlay's layout). No device
//! is needed: the GPU layer only uploads and draws it.

mod bodies;
mod build;
mod cloud;
mod ctx;
mod data;
mod scenery;

pub(crate) use bodies::THRUST_ARROW;
pub use build::FrameSnapshot;
pub(crate) use cloud::fuel_fraction;
pub use ctx::followed_camera;
pub use data::{Body, Cloud, Frame, FuelRow, FuelSummary, Label};
