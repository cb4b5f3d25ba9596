//! The fuel panel: a row (dot, name, fuel left, bar) per spacecraft, the emptiest first when
//! they do not all fit, or a swarm's summary.

use egui::{Align2, Color32, CornerRadius, Rect, Stroke, StrokeKind, pos2};

use super::pen::{DRY_RED, PANEL_BG, Pen, TEXT, TEXT_DIM, c32, fuel_color};
use super::text::{fuel_text, group_thousands};
use crate::render::cpu::frame::{FuelRow, FuelSummary, fuel_fraction as fraction_of};
use crate::render::cpu::layout::row_height;
use crate::render::cpu::scene::SceneStatics;
use crate::sim::snapshot::Snapshot;

/// Fraction of spacecraft `i`'s tank left (0 where unknown).
fn fuel_fraction(st: &SceneStatics, snap: &Snapshot, i: usize) -> f32 {
    fraction_of(st, i, snap.spacecraft[i].fuel)
}

pub(super) fn paint_fuel(pen: &Pen, panel: Rect, st: &SceneStatics, snap: &Snapshot) {
    let lay = pen.lay;
    let (x0, x1, mut y) = fuel_panel_head(pen, panel);
    let n = st.n.min(snap.spacecraft.len());
    // Too many for the panel: show the emptiest, as they matter most.
    let mut order: Vec<usize> = (0..n).collect();
    if n > lay.rows {
        order.sort_by(|&a, &b| fuel_fraction(st, snap, a).total_cmp(&fuel_fraction(st, snap, b)));
    }
    for &i in order.iter().take(lay.rows) {
        let sc = &snap.spacecraft[i];
        let row = FuelRow {
            spacecraft: i,
            fuel: sc.fuel,
            dry: sc.empty(),
        };
        paint_fuel_row(pen, (x0, x1, y, n), st, snap, row);
        y += row_height(lay.compact);
    }
    if n > lay.rows {
        let median = order
            .get(n / 2)
            .map(|&i| fuel_fraction(st, snap, i))
            .unwrap_or(0.0);
        let dry_count = (0..n)
            .filter(|&i| snap.spacecraft[i].dry || snap.spacecraft[i].fuel <= 0.0)
            .count();
        let dry = (dry_count > 0).then(|| dry_count.to_string());
        paint_fuel_more(pen, (x0, y), n - lay.rows, median, dry);
    }
}

/// A swarm's fuel panel: its emptiest tanks (from the frame's summary) and the rest in a line.
pub(super) fn paint_fuel_summary(
    pen: &Pen,
    panel: Rect,
    st: &SceneStatics,
    snap: &Snapshot,
    sum: &FuelSummary,
) {
    let lay = pen.lay;
    let (x0, x1, mut y) = fuel_panel_head(pen, panel);
    for row in &sum.rows {
        paint_fuel_row(pen, (x0, x1, y, sum.n), st, snap, *row);
        y += row_height(lay.compact);
    }
    if sum.n > sum.rows.len() {
        let dry = (sum.dry > 0).then(|| group_thousands(sum.dry as f64));
        paint_fuel_more(pen, (x0, y), sum.n - sum.rows.len(), sum.median, dry);
    }
}

/// The fuel panel's background and title; the left and right ends of its rows and the first
/// row's top.
fn fuel_panel_head(pen: &Pen, panel: Rect) -> (f32, f32, f32) {
    pen.painter
        .rect_filled(panel, CornerRadius::same(6), PANEL_BG);
    let (x0, x1) = (panel.min.x + 10.0, panel.max.x - 10.0);
    let y = panel.min.y + 6.0;
    let font = pen.sans(15.0);
    pen.painter
        .text(pos2(x0, y), Align2::LEFT_TOP, "Fuel", font, TEXT);
    (x0, x1, y + if pen.lay.compact { 20.0 } else { 28.0 })
}

/// The line under the rows: how many more, their median fuel and how many are dry.
fn paint_fuel_more(pen: &Pen, (x0, y): (f32, f32), more: usize, median: f32, dry: Option<String>) {
    // The same decimals as the rows: what was burnt must show.
    let median_text = fuel_text(median as f64, 1.0, true);
    let mut s = format!(
        "+{} more · median {median_text}",
        group_thousands(more as f64)
    );
    if let Some(dry) = dry {
        s.push_str(&format!(" · {dry} dry"));
    }
    let font = pen.sans(11.0);
    pen.painter
        .text(pos2(x0, y), Align2::LEFT_TOP, s, font, TEXT_DIM);
}

/// One row of the fuel panel, from `x0` to `x1` at `y`, of `n` spacecraft: dot, name, fuel left
/// and its bar.
fn paint_fuel_row(
    pen: &Pen,
    (x0, x1, y, n): (f32, f32, f32, usize),
    st: &SceneStatics,
    snap: &Snapshot,
    row: FuelRow,
) {
    let (painter, compact) = (pen.painter, pen.lay.compact);
    let (i, fuel, dry) = (row.spacecraft, row.fuel, row.dry);
    let dot_y = y + 7.0 * if compact { 0.85 } else { 1.0 };
    painter.circle_filled(pos2(x0 + 4.0, dot_y), 4.0, c32(st.colors[i], 1.0));
    let mut name = st.names[i].clone();
    if snap.limiting_spacecraft == i && n > 1 {
        name.push_str(" ★");
    }
    let name_color = if dry { DRY_RED } else { TEXT };
    let name_rect = painter.text(
        pos2(x0 + 13.0, y),
        Align2::LEFT_TOP,
        name,
        pen.sans(13.0),
        name_color,
    );
    let right = if dry {
        "DRY".to_string()
    } else {
        let f0 = st.info.initial_fuel.get(i).copied().unwrap_or(f64::NAN);
        let full = fuel_text(fuel, f0, compact);
        // A long name leaves room for the percentage only.
        let width = painter
            .layout_no_wrap(full.clone(), pen.mono(12.0), TEXT)
            .size()
            .x;
        if name_rect.max.x + 6.0 + width > x1 {
            fuel_text(fuel, f0, true)
        } else {
            full
        }
    };
    painter.text(
        pos2(x1, y),
        Align2::RIGHT_TOP,
        right,
        if dry { pen.sans(13.0) } else { pen.mono(12.0) },
        if dry { DRY_RED } else { TEXT },
    );
    let by = y + if compact { 15.0 } else { 20.0 };
    let bar_h = if compact { 6.0 } else { 9.0 };
    let bar = Rect::from_min_max(pos2(x0, by), pos2(x1, by + bar_h));
    paint_fuel_bar(painter, (bar, bar_h), dry, fraction_of(st, i, fuel));
    paint_reserve(painter, bar, st, snap, i);
}

/// A campaign's reserve on spacecraft `i`'s bar: a light tick where the campaign must stop.
fn paint_reserve(painter: &egui::Painter, bar: Rect, st: &SceneStatics, snap: &Snapshot, i: usize) {
    let Some(reserve) = snap.campaign.as_ref().map(|c| c.reserve) else {
        return;
    };
    let f0 = st.info.initial_fuel.get(i).copied().unwrap_or(f64::NAN);
    if !(reserve.is_finite() && f0.is_finite() && reserve > 0.0 && f0 > 0.0) {
        return;
    }
    let x = bar.min.x + bar.width() * (reserve / f0).clamp(0.0, 1.0) as f32;
    painter.line_segment(
        [pos2(x, bar.min.y - 2.0), pos2(x, bar.max.y + 2.0)],
        Stroke::new(1.5, Color32::from_rgb(235, 235, 245)),
    );
}

/// A fuel bar (`bar`, `bar_h` high) filled to `frac`, or hatched red when dry.
fn paint_fuel_bar(painter: &egui::Painter, (bar, bar_h): (Rect, f32), dry: bool, frac: f32) {
    painter.rect_filled(bar, CornerRadius::same(2), Color32::from_rgb(34, 40, 56));
    if dry {
        // Hatched red frame: an empty tank cannot be mistaken for a low one.
        painter.rect_stroke(
            bar,
            CornerRadius::same(2),
            Stroke::new(1.5, DRY_RED),
            StrokeKind::Inside,
        );
        let mut hx = bar.min.x + 4.0;
        while hx < bar.max.x {
            let a = pos2(hx, bar.max.y);
            let b = pos2((hx + bar_h).min(bar.max.x), bar.min.y);
            painter.line_segment([a, b], Stroke::new(1.2, DRY_RED.gamma_multiply(0.8)));
            hx += 7.0;
        }
    } else {
        let fill = Rect::from_min_max(bar.min, pos2(bar.min.x + bar.width() * frac, bar.max.y));
        painter.rect_filled(fill, CornerRadius::same(2), fuel_color(frac));
    }
}
