//! Labels next to the bodies (and the rotation point's), placed where they cover no body, panel,
//! other label nor, unless crowded, thrust arrow.

use egui::{Color32, CornerRadius, Pos2, Rect, Stroke, Vec2, pos2, vec2};

use super::pen::{DRY_RED, Pen, TEXT_DIM, c32};
use crate::render::cpu::frame::{Frame, Label};
use crate::render::cpu::scene::{SWARM, SceneStatics};

/// Whether the segment a-b (an arrow, a few points wide) crosses the rectangle: Liang-Barsky
/// clipping against the rectangle grown by the arrow's half width and head.
fn segment_meets_rect(a: Pos2, b: Pos2, r: Rect) -> bool {
    let r = r.expand(4.0);
    let d = b - a;
    let (mut t0, mut t1) = (0.0_f32, 1.0_f32);
    for (p, q) in [
        (-d.x, a.x - r.min.x),
        (d.x, r.max.x - a.x),
        (-d.y, a.y - r.min.y),
        (d.y, r.max.y - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    t0 <= t1
}

/// Places labels where they cover no body, panel, other label nor (unless crowded) arrow.
struct Placer {
    taken: Vec<Rect>,
    arrows: Vec<[Pos2; 2]>,
    screen: Rect,
}

impl Placer {
    /// Label space of `frame`: panels, bodies and the rotation point's ring are taken.
    fn new(frame: &Frame, point: Option<(Pos2, f32)>) -> Self {
        let lay = &frame.layout;
        let px_to_pt = 1.0 / lay.ppp;
        let mut taken: Vec<Rect> = Vec::new();
        taken.extend(lay.caption);
        taken.extend(lay.panel);
        for l in &frame.labels {
            let p = pos2(l.x * px_to_pt, l.y * px_to_pt);
            let r = l.r_px * px_to_pt + 2.0;
            taken.push(Rect::from_center_size(p, vec2(2.0 * r, 2.0 * r)));
        }
        if let Some((p, r)) = point {
            taken.push(Rect::from_center_size(p, vec2(2.0 * r + 4.0, r + 4.0)));
        }
        let arrows = frame
            .arrows_px
            .iter()
            .map(|[a, b]| {
                [
                    pos2(a.0 * px_to_pt, a.1 * px_to_pt),
                    pos2(b.0 * px_to_pt, b.1 * px_to_pt),
                ]
            })
            .collect();
        Self {
            taken,
            arrows,
            screen: Rect::from_min_size(Pos2::ZERO, lay.size),
        }
    }

    /// Top-left corner of a label of `size` next to a body of radius `r` at `anchor`.
    fn place(&mut self, anchor: Pos2, r: f32, size: Vec2) -> Pos2 {
        let gap = r + 6.0;
        let cands = [
            pos2(anchor.x + gap, anchor.y - size.y * 0.5),
            pos2(anchor.x - gap - size.x, anchor.y - size.y * 0.5),
            pos2(anchor.x - size.x * 0.5, anchor.y - gap - size.y),
            pos2(anchor.x - size.x * 0.5, anchor.y + gap),
            pos2(anchor.x + gap * 0.7, anchor.y - gap * 0.7 - size.y),
            pos2(anchor.x + gap * 0.7, anchor.y + gap * 0.7),
            pos2(anchor.x - gap * 0.7 - size.x, anchor.y - gap * 0.7 - size.y),
            pos2(anchor.x - gap * 0.7 - size.x, anchor.y + gap * 0.7),
        ];
        let rect_at = |c: Pos2| Rect::from_min_size(c, size).expand(2.0);
        let free = |c: &Pos2| {
            let rr = rect_at(*c);
            self.screen.contains_rect(rr) && !self.taken.iter().any(|t| t.intersects(rr))
        };
        let off_arrows = |c: &Pos2| {
            let rr = rect_at(*c);
            !self
                .arrows
                .iter()
                .any(|&[a, b]| segment_meets_rect(a, b, rr))
        };
        let best = cands
            .iter()
            .copied()
            .find(|c| free(c) && off_arrows(c))
            // Crowded: an arrow is the least bad thing to cover.
            .or_else(|| cands.iter().copied().find(|c| free(c)))
            .unwrap_or(cands[0]);
        self.taken.push(rect_at(best));
        best
    }
}

/// Labels next to the bodies, and the rotation point's.
pub(super) fn paint_labels(pen: &Pen, frame: &Frame, st: &SceneStatics) {
    let px_to_pt = 1.0 / pen.lay.ppp;
    let point = frame
        .point_px
        .filter(|_| frame.layers.rotation_point)
        .map(|(x, y, r)| (pos2(x * px_to_pt, y * px_to_pt), r * px_to_pt));
    let mut placer = Placer::new(frame, point);
    for l in &frame.labels {
        paint_label(pen, l, &mut placer);
    }
    if let Some((p, r)) = point
        && !pen.lay.compact
        && st.n <= SWARM
    {
        let galley = pen
            .painter
            .layout_no_wrap("rotation point".into(), pen.sans(11.0), TEXT_DIM);
        let at = placer.place(p, r + 2.0, galley.size());
        pen.painter.galley(at, galley, TEXT_DIM);
    }
}

fn paint_label(pen: &Pen, l: &Label, placer: &mut Placer) {
    let painter = pen.painter;
    let px_to_pt = 1.0 / pen.lay.ppp;
    let p = pos2(l.x * px_to_pt, l.y * px_to_pt);
    let r = l.r_px * px_to_pt;
    if l.limiting {
        painter.circle_stroke(
            p,
            r + 4.0,
            Stroke::new(1.6, Color32::from_rgb(0xff, 0xd7, 0x00)),
        );
    }
    if l.dry {
        // A red cross over the body: unmistakable even without colour.
        let d = (r + 3.0) * 0.75;
        let s = Stroke::new(2.0, DRY_RED);
        painter.line_segment([p + vec2(-d, -d), p + vec2(d, d)], s);
        painter.line_segment([p + vec2(-d, d), p + vec2(d, -d)], s);
    }
    let mut text = l.text.clone();
    if l.limiting {
        text.push_str(" ★");
    }
    if l.dry {
        text.push_str("  DRY");
    }
    let color = if l.dry { DRY_RED } else { c32(l.color, 1.0) };
    let galley = painter.layout_no_wrap(text, pen.sans(13.0), color);
    let ring = if l.limiting { 4.0 } else { 0.0 };
    let at = placer.place(p, r + ring, galley.size() + vec2(6.0, 2.0)) + vec2(3.0, 1.0);
    let bg = Rect::from_min_size(at - vec2(3.0, 1.0), galley.size() + vec2(6.0, 2.0));
    painter.rect_filled(
        bg,
        CornerRadius::same(3),
        Color32::from_rgba_premultiplied(5, 8, 16, 150),
    );
    painter.galley(at, galley, color);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_arrow_meets_a_label_only_where_it_crosses_it() {
        let r = Rect::from_min_max(pos2(10.0, 10.0), pos2(50.0, 20.0));
        // Through the middle, from outside to outside.
        assert!(segment_meets_rect(pos2(0.0, 15.0), pos2(60.0, 15.0), r));
        // Ending inside.
        assert!(segment_meets_rect(pos2(30.0, 0.0), pos2(30.0, 12.0), r));
        // Passing above, beyond the 4-point margin, and a vertical one beside it.
        assert!(!segment_meets_rect(pos2(0.0, 2.0), pos2(60.0, 2.0), r));
        assert!(!segment_meets_rect(pos2(60.0, 0.0), pos2(60.0, 40.0), r));
        // Within the margin counts (the arrow has a width and a head).
        assert!(segment_meets_rect(pos2(0.0, 7.0), pos2(60.0, 7.0), r));
        // A diagonal that misses the corner.
        assert!(!segment_meets_rect(pos2(0.0, 40.0), pos2(40.0, 80.0), r));
        // A point arrow inside.
        assert!(segment_meets_rect(pos2(20.0, 15.0), pos2(20.0, 15.0), r));
    }
}
