//! The window's layout: the side panel's and the timeline's fixed sizes, and where the parts of
//! the last frame went (the script's `layout-json`), measured from egui's own record of the
//! widgets it placed.

use std::collections::HashMap;

use egui::{Id, Rect};
use serde_json::json;

/// Width of the side panel and height of the timeline (points): fixed, so the 3-D view's size
/// follows from the window's.
pub(crate) const SIDE_WIDTH: f32 = 300.0;
pub(crate) const TIMELINE_HEIGHT: f32 = 62.0;

/// Where the side panel's contents were placed in a UI pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SidePanel {
    /// The contents' `Ui`: every widget of the panel descends from it.
    pub id: Option<Id>,
    /// The panel's column, its frame's margins included (points; the point of the separator
    /// line at its left edge is not).
    pub rect: Rect,
}

impl Default for SidePanel {
    fn default() -> Self {
        Self {
            id: None,
            rect: Rect::NOTHING,
        }
    }
}

impl SidePanel {
    /// The panel whose contents go into `ui`, inside `frame`.
    pub fn of(ui: &egui::Ui, frame: &egui::Frame) -> Self {
        Self {
            id: Some(ui.unique_id()),
            rect: ui.max_rect() + frame.total_margin(),
        }
    }

    /// The full rectangles (before clipping; points) of every widget and `Ui` of the panel in
    /// `ctx`'s last finished pass.
    pub fn widgets(&self, ctx: &egui::Context) -> Vec<Rect> {
        let Some(root) = self.id else {
            return Vec::new();
        };
        ctx.viewport(|vp| {
            let all: Vec<_> = vp
                .prev_pass
                .widgets
                .layers()
                .flat_map(|(_, w)| w.iter().copied())
                .collect();
            let parent: HashMap<Id, Id> = all.iter().map(|w| (w.id, w.parent_id)).collect();
            let inside = |mut id: Id| {
                // Up the parents to the panel's `Ui`, or to a root (its own parent).
                for _ in 0..1000 {
                    if id == root {
                        return true;
                    }
                    match parent.get(&id) {
                        Some(&p) if p != id => id = p,
                        _ => return false,
                    }
                }
                false
            };
            all.iter()
                .filter(|w| w.id != root && inside(w.id))
                .map(|w| w.rect)
                .filter(|r| r.is_positive() && r.is_finite())
                .collect()
        })
    }
}

/// `r` (points) in window pixels, `[x0, y0, x1, y1]`.
fn px(r: Rect, ppp: f32) -> [f32; 4] {
    [r.min.x, r.min.y, r.max.x, r.max.y].map(|v| v * ppp)
}

/// What `layout-json` writes, in window pixels: the window's size, the side panel's column, the
/// rectangle of every widget in it (and the rightmost edge among them), the 3-D view
/// `[x, y, w, h]` and the fuel panel drawn on it (`[x0, y0, x1, y1]`, if drawn).
pub(crate) fn layout_json(
    (window, ppp): ((u32, u32), f32),
    (side, widgets): (&SidePanel, &[Rect]),
    view: [u32; 4],
    fuel_panel: Option<[f32; 4]>,
) -> serde_json::Value {
    let right = widgets
        .iter()
        .map(|r| r.max.x * ppp)
        .fold(f32::MIN, f32::max);
    json!({
        "window": [window.0, window.1],
        "pixels_per_point": ppp,
        "side_panel": px(side.rect, ppp),
        "side_widgets": widgets.iter().map(|r| px(*r, ppp)).collect::<Vec<_>>(),
        "side_right": (!widgets.is_empty()).then_some(right),
        "view": view,
        "fuel_panel": fuel_panel,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One pass of a right panel holding `add`'s widgets, in a 400 x 300 screen; the panel's
    /// place and its widgets' rectangles.
    fn side_of(add: impl Fn(&mut egui::Ui)) -> (SidePanel, Vec<Rect>) {
        let ctx = egui::Context::default();
        let input = egui::RawInput {
            screen_rect: Some(Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(400.0, 300.0),
            )),
            ..Default::default()
        };
        let mut side = SidePanel::default();
        let _ = ctx.run_ui(input, |ui| {
            egui::Panel::left("other").show(ui, |ui| ui.label("not in the side panel"));
            let frame = egui::Frame::side_top_panel(ui.style());
            egui::Panel::right("side")
                .frame(frame)
                .exact_size(150.0)
                .resizable(false)
                .show(ui, |ui| {
                    side = SidePanel::of(ui, &frame);
                    add(ui);
                });
        });
        let widgets = side.widgets(&ctx);
        (side, widgets)
    }

    #[test]
    fn the_side_panels_widgets_are_found_and_an_overflow_is_measured() {
        let (side, w) = side_of(|ui| {
            ui.label("short");
            ui.horizontal(|ui| {
                let _ = ui.button("a");
            });
        });
        // The column, less the point its separator line takes.
        let (right, width) = (side.rect.max.x, side.rect.width());
        assert!(
            right == 400.0 && (149.0..=150.0).contains(&width),
            "{side:?}"
        );
        // The label, the row's Ui and the button in it; not the other panel's label.
        assert!(w.len() >= 3, "{w:?}");
        assert!(
            w.iter()
                .all(|r| r.min.x >= side.rect.min.x && r.max.x <= 400.0),
            "{w:?}"
        );
        // A line that does not wrap runs past the window's edge, and that is seen.
        let (_, w) = side_of(|ui| {
            let long = "a line far too long for a panel of 150 points, kept on one line";
            ui.add(egui::Label::new(long).wrap_mode(egui::TextWrapMode::Extend));
        });
        assert!(w.iter().any(|r| r.max.x > 400.0), "{w:?}");
        let j = layout_json(((800, 600), 2.0), (&side, &w), [0, 0, 500, 600], None);
        assert!(j["side_right"].as_f64().unwrap() > 800.0, "{j}");
        assert_eq!(j["side_panel"][2].as_f64(), Some(800.0));
    }
}
