//! The texture formats that the frame's pass, its pipelines and a window share.

/// Format of the offscreen target. Colours are gamma-encoded by the shaders, as egui expects
/// with a non-sRGB target; a window should use this format (or `Bgra8Unorm`) for its view too.
pub const TARGET_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Format of the depth attachment of a frame's pass (see
/// [`FramePainter::depth_view`](crate::render::FramePainter::depth_view)).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
