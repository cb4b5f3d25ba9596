//! The caption: the scene's name, time, angle turned, phase, settings and the phase strip.

use egui::{Align2, Color32, CornerRadius, Pos2, Rect, Stroke, pos2, vec2};

use super::pen::{PANEL_BG, Pen, TEXT, TEXT_DIM};
use super::text::group_thousands;
use crate::format::fmt_mu;
use crate::render::cpu::palette::phase_color;
use crate::render::cpu::scene::SceneStatics;
use crate::sim::snapshot::Snapshot;

/// The scene's name in the caption: a smaller font first, then an ellipsis, until it fits.
fn paint_title(pen: &Pen, cap: Rect, st: &SceneStatics, at: Pos2) -> f32 {
    let painter = pen.painter;
    let title = if st.info.scene_name.trim().is_empty() {
        "maneuver".to_string()
    } else {
        st.info.scene_name.clone()
    };
    let room = cap.width() - 20.0;
    let mut size = 17.0;
    let mut galley = painter.layout_no_wrap(title.clone(), pen.sans(size), TEXT);
    while galley.size().x > room && size > 12.0 {
        size -= 1.0;
        galley = painter.layout_no_wrap(title.clone(), pen.sans(size), TEXT);
    }
    let mut chars: Vec<char> = title.chars().collect();
    while galley.size().x > room && chars.len() > 1 {
        chars.pop();
        let cut: String = chars.iter().collect::<String>().trim_end().to_string() + "…";
        galley = painter.layout_no_wrap(cut, pen.sans(size), TEXT);
    }
    let r = Rect::from_min_size(at, galley.size());
    painter.galley(at, galley, TEXT);
    r.max.y
}

/// mu and the model, and the orbit where the formation flies in one: what every caption says.
pub(crate) fn caption_settings(st: &SceneStatics) -> String {
    let mut settings = format!("μ = {}  ·  {}", fmt_mu(st.info.mu), st.info.model);
    let environment = &st.info.environment;
    if !environment.is_free() {
        settings += &format!("  ·  {}, {}", environment.kind(), environment.hold);
    }
    settings
}

/// The caption's settings line: mu and the model, the rotation of a sequence, or a campaign's
/// retarget and strategy first (mu and the model as far as they fit in `room` points).
fn caption_info(pen: &Pen, room: f32, st: &SceneStatics, snap: &Snapshot) -> String {
    let settings = caption_settings(st);
    let Some(cs) = &snap.campaign else {
        let rotations = st.info.rotation_boundaries.len().saturating_sub(1);
        if rotations > 1 {
            let k = snap.rotation_index + 1;
            return format!("{settings}  ·  rotation {k}/{rotations}");
        }
        return settings;
    };
    let head = format!(
        "retarget {}/{} · {}",
        cs.retarget, cs.retargets, cs.strategy
    );
    let fits = |s: &String| {
        let g = pen
            .painter
            .layout_no_wrap(s.clone(), pen.sans(12.0), TEXT_DIM);
        g.size().x <= room
    };
    [
        format!("{head}  ·  {settings}"),
        format!("{head}  ·  μ = {}", fmt_mu(st.info.mu)),
    ]
    .into_iter()
    .find(fits)
    .unwrap_or(head)
}

pub(super) fn paint_caption(pen: &Pen, cap: Rect, st: &SceneStatics, snap: &Snapshot) {
    let painter = pen.painter;
    painter.rect_filled(cap, CornerRadius::same(6), PANEL_BG);
    let x = cap.min.x + 10.0;
    let mut y = paint_title(pen, cap, st, pos2(x, cap.min.y + 7.0)) + 3.0;
    let line_h = if pen.lay.compact { 14.0 } else { 19.0 };

    let t = format!(
        "t {} s / {} s",
        group_thousands(snap.t),
        group_thousands(st.duration)
    );
    painter.text(pos2(x, y), Align2::LEFT_TOP, t, pen.mono(13.0), TEXT);
    y += line_h;

    let phi = snap.angle_turned.to_degrees();
    let tot = snap.angle_total.to_degrees();
    let ang = format!("φ {phi:6.1}° / {tot:.1}°");
    let r = painter.text(pos2(x, y), Align2::LEFT_TOP, ang, pen.mono(13.0), TEXT);
    // Phase chip.
    let dark = Color32::from_rgb(10, 12, 20);
    let g = painter.layout_no_wrap(snap.phase.label().to_string(), pen.sans(12.0), dark);
    let chip = Rect::from_min_size(pos2(r.max.x + 10.0, r.min.y), g.size() + vec2(10.0, 2.0));
    painter.rect_filled(chip, CornerRadius::same(4), phase_color(snap.phase));
    painter.galley(chip.min + vec2(5.0, 1.0), g, dark);
    y += line_h;

    let info = caption_info(pen, cap.width() - 20.0, st, snap);
    painter.text(pos2(x, y), Align2::LEFT_TOP, info, pen.sans(12.0), TEXT_DIM);
    y += line_h;
    let strip = Rect::from_min_max(
        pos2(x, y + 2.0),
        pos2(cap.max.x - 10.0, (y + 8.0).min(cap.max.y - 5.0)),
    );
    paint_phase_strip(painter, strip, st, snap.t);
}

/// The phase strip with a cursor at `t`.
fn paint_phase_strip(painter: &egui::Painter, strip: Rect, st: &SceneStatics, t: f64) {
    if !(st.duration > 0.0 && strip.height() > 2.0) {
        return;
    }
    painter.rect_filled(strip, CornerRadius::same(2), Color32::from_rgb(40, 46, 62));
    let sx = |t: f64| strip.min.x + strip.width() * (t / st.duration).clamp(0.0, 1.0) as f32;
    for &(a, b, p) in &st.phase_spans {
        if a.is_finite() && b.is_finite() && b > a {
            let rr = Rect::from_min_max(pos2(sx(a), strip.min.y), pos2(sx(b), strip.max.y));
            painter.rect_filled(rr, CornerRadius::ZERO, phase_color(p).gamma_multiply(0.85));
        }
    }
    let cx = sx(t);
    painter.line_segment(
        [pos2(cx, strip.min.y - 3.0), pos2(cx, strip.max.y + 3.0)],
        Stroke::new(2.0, Color32::WHITE),
    );
}
