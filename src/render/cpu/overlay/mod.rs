//! The 2-D overlay drawn with egui: caption, phase strip, fuel bars, labels and legend, where
//! the frame's [`OverlayLayout`](crate::render::OverlayLayout) puts them.
//!
//! All of it is CPU work: egui lays out the text, paints the shapes and tessellates them into
//! meshes ([`overlay_meshes`]). Uploading the meshes and textures and recording their draw is
//! the GPU layer's (`gpu::egui_paint`, called by `gpu::painter`).

mod caption;
mod fonts;
mod fuel;
mod labels;
mod legend;
mod paint;
mod pen;
mod text;

pub(crate) use caption::caption_settings;
pub(crate) use fonts::egui_context;
pub(crate) use legend::legend_texts;
pub(crate) use paint::overlay_meshes;
