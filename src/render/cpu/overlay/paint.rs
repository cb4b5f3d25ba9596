//! The whole overlay of a frame, painted into egui shapes and tessellated into meshes: CPU work
//! (text layout, shapes, tessellation) whose output the GPU layer uploads and draws.

use egui::epaint::ClippedPrimitive;

use super::caption::paint_caption;
use super::fuel::{paint_fuel, paint_fuel_summary};
use super::labels::paint_labels;
use super::legend::paint_legend;
use super::pen::Pen;
use crate::render::cpu::frame::Frame;
use crate::render::cpu::scene::SceneStatics;
use crate::sim::snapshot::Snapshot;

/// Draws the whole overlay of `frame` (of `snap`, a snapshot of `st`'s timeline).
fn paint(painter: &egui::Painter, frame: &Frame, st: &SceneStatics, snap: &Snapshot) {
    let lay = &frame.layout;
    let pen = Pen {
        painter,
        lay,
        k: if lay.compact { 0.82 } else { 1.0 },
    };
    let layers = &frame.layers;
    if layers.labels {
        paint_labels(&pen, frame, st);
    }
    if let Some(cap) = lay.caption {
        paint_caption(&pen, cap, st, snap);
    }
    if let Some(panel) = lay.panel {
        match &frame.fuel {
            Some(sum) => paint_fuel_summary(&pen, panel, st, snap, sum),
            None => paint_fuel(&pen, panel, st, snap),
        }
    }
    if !lay.compact && layers.caption {
        paint_legend(&pen, st, layers);
    }
}

/// The overlay of a frame as egui makes it: the changes to its textures (the font atlas) and the
/// tessellated meshes, at `pixels_per_point`.
pub(crate) struct OverlayMeshes {
    pub textures: egui::TexturesDelta,
    pub primitives: Vec<ClippedPrimitive>,
    pub pixels_per_point: f32,
}

/// Runs egui (`ctx`, made by [`super::fonts::egui_context`]) over the overlay of `frame` (of
/// `snap`, a snapshot of `statics`' timeline), with textures at most `max_texture_side` wide.
pub(crate) fn overlay_meshes(
    ctx: &egui::Context,
    max_texture_side: usize,
    (statics, snap): (&SceneStatics, &Snapshot),
    frame: &Frame,
) -> OverlayMeshes {
    let lay = &frame.layout;
    let mut raw = egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, lay.size)),
        max_texture_side: Some(max_texture_side),
        ..Default::default()
    };
    raw.viewports
        .entry(egui::ViewportId::ROOT)
        .or_default()
        .native_pixels_per_point = Some(lay.ppp);
    let full = ctx.run_pass(raw, |ctx| {
        let painter = ctx.layer_painter(egui::LayerId::background());
        paint(&painter, frame, statics, snap);
    });
    let pixels_per_point = full.pixels_per_point;
    OverlayMeshes {
        textures: full.textures_delta,
        primitives: ctx.tessellate(full.shapes, pixels_per_point),
        pixels_per_point,
    }
}
