//! The overlay's egui context: the project's fonts and dark visuals, for the overlay and the
//! viewer's widgets.

use std::sync::Arc;

use egui::FontFamily;

static FONT_SANS: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");
static FONT_MONO: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSansMono.ttf");

/// An egui context with the project's fonts and dark visuals: the overlay's and the viewer's.
pub(crate) fn egui_context() -> egui::Context {
    let ctx = egui::Context::default();
    ctx.set_fonts(font_definitions());
    ctx.set_visuals(egui::Visuals::dark());
    ctx
}

/// Fonts shipped in `assets/` (DejaVu, free licence in `assets/DejaVu-LICENSE.txt`).
fn font_definitions() -> egui::FontDefinitions {
    let mut fonts = egui::FontDefinitions::empty();
    fonts.font_data.insert(
        "sans".into(),
        Arc::new(egui::FontData::from_static(FONT_SANS)),
    );
    fonts.font_data.insert(
        "mono".into(),
        Arc::new(egui::FontData::from_static(FONT_MONO)),
    );
    fonts
        .families
        .insert(FontFamily::Proportional, vec!["sans".into(), "mono".into()]);
    fonts
        .families
        .insert(FontFamily::Monospace, vec!["mono".into(), "sans".into()]);
    fonts
}
