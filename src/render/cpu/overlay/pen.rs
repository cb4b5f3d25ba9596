//! What every part of the overlay paints with: the [`Pen`] (egui painter, layout and font
//! scale) and the overlay's colours.

use egui::{Color32, FontId};

use crate::render::cpu::layout::OverlayLayout;
use crate::render::cpu::palette::FUEL_STOPS;

pub(super) const PANEL_BG: Color32 = Color32::from_rgba_premultiplied(8, 11, 20, 200);
pub(super) const TEXT: Color32 = Color32::from_rgb(0xe8, 0xec, 0xf4);
pub(super) const TEXT_DIM: Color32 = Color32::from_rgb(0x9a, 0xa6, 0xbd);
pub(super) const DRY_RED: Color32 = Color32::from_rgb(0xff, 0x4d, 0x4d);

pub(super) fn c32(c: [f32; 3], a: f32) -> Color32 {
    let u = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    Color32::from_rgba_unmultiplied(u(c[0]), u(c[1]), u(c[2]), u(a))
}

/// Fuel colour from full (green) through yellow and orange to empty (red).
pub(super) fn fuel_color(frac: f32) -> Color32 {
    let stops = FUEL_STOPS;
    let f = frac.clamp(0.0, 1.0);
    for w in stops.windows(2) {
        let (a, ca) = w[0];
        let (b, cb) = w[1];
        if f <= b {
            let u = (f - a) / (b - a);
            return c32(
                [
                    ca[0] + (cb[0] - ca[0]) * u,
                    ca[1] + (cb[1] - ca[1]) * u,
                    ca[2] + (cb[2] - ca[2]) * u,
                ],
                1.0,
            );
        }
    }
    c32(stops[3].1, 1.0)
}

/// The painter of one overlay, with its layout and the fonts' scale.
pub(super) struct Pen<'a> {
    pub(super) painter: &'a egui::Painter,
    pub(super) lay: &'a OverlayLayout,
    /// Font scale: smaller in a compact layout.
    pub(super) k: f32,
}

impl Pen<'_> {
    pub(super) fn sans(&self, s: f32) -> FontId {
        FontId::proportional(s * self.k)
    }

    pub(super) fn mono(&self, s: f32) -> FontId {
        FontId::monospace(s * self.k)
    }
}
