//! Where the overlay puts its panels (plain data, egui points) and the region it leaves to the
//! 3-D scene. Painting them is [`super::overlay`]'s work.

use egui::{Rect, Vec2, pos2, vec2};

use super::camera::Framing;
use super::options::Layers;
use super::scene::SWARM;

/// Space between the panels and the image's edges (points).
pub(crate) const MARGIN: f32 = 10.0;

/// Pixels per point of the overlay of a `width` x `height` image: text stays legible on small
/// images, never below 0.75 px per point.
pub fn pixels_per_point(width: u32, height: u32) -> f32 {
    let w = width.max(1) as f32;
    let h = height.max(1) as f32;
    (h / 720.0).min(w / 1280.0).max(0.75)
}

/// Where the overlay puts things, in egui points, and the region left to the 3-D scene.
#[derive(Clone, Debug, PartialEq)]
pub struct OverlayLayout {
    pub ppp: f32,
    /// The image's size in points.
    pub size: Vec2,
    /// Small image: smaller panels, no legend.
    pub compact: bool,
    /// The fuel panel.
    pub panel: Option<Rect>,
    /// Rows of the fuel panel.
    pub rows: usize,
    pub caption: Option<Rect>,
    /// Where the 3-D scene is framed (pixels).
    pub scene: Framing,
}

/// Height of a row of the fuel panel (points).
pub(crate) fn row_height(compact: bool) -> f32 {
    if compact { 27.0 } else { 38.0 }
}

/// The fuel panel (and its number of rows) for `n` spacecraft.
fn fuel_panel(size: Vec2, compact: bool, n: usize) -> (Rect, usize) {
    let panel_w = if compact { 168.0 } else { 236.0 };
    let row_h = row_height(compact);
    let head_h = if compact { 20.0 } else { 28.0 };
    let max_rows = (((size.y - 2.0 * MARGIN - head_h - 20.0) / row_h).floor() as usize).max(1);
    // A swarm gets its emptiest tanks and a summary, not a wall of bars.
    let max_rows = if n > SWARM { max_rows.min(6) } else { max_rows };
    let rows = n.min(max_rows);
    let more = if n > rows { 18.0 } else { 0.0 };
    let ph = head_h + rows as f32 * row_h + more + 8.0;
    let panel = Rect::from_min_size(pos2(size.x - MARGIN - panel_w, MARGIN), vec2(panel_w, ph));
    (panel, rows)
}

impl OverlayLayout {
    /// The layout of a `width` x `height` image showing `layers` for `n` spacecraft.
    pub fn new(width: u32, height: u32, layers: &Layers, n: usize) -> Self {
        let w = width.max(1) as f32;
        let h = height.max(1) as f32;
        let ppp = pixels_per_point(width, height);
        let size = vec2(w / ppp, h / ppp);
        let compact = size.y < 500.0 || size.x < 900.0;
        let (panel, rows) = if layers.fuel_bars && n > 0 {
            let (p, r) = fuel_panel(size, compact, n);
            (Some(p), r)
        } else {
            (None, 0)
        };
        let caption = layers.caption.then(|| {
            let cw = if compact { 250.0 } else { 330.0 };
            let ch = if compact { 80.0 } else { 118.0 };
            Rect::from_min_size(pos2(MARGIN, MARGIN), vec2(cw, ch))
        });
        let right = panel.map(|p| p.min.x - MARGIN).unwrap_or(size.x);
        let top = caption.map(|c| c.max.y * 0.75).unwrap_or(0.0);
        let bottom = if compact { size.y } else { size.y - 26.0 };
        let scene = Framing {
            x0: 0.0,
            y0: top * ppp,
            x1: right * ppp,
            y1: bottom * ppp,
        };
        Self {
            ppp,
            size,
            compact,
            panel,
            rows,
            caption,
            scene,
        }
    }
}
