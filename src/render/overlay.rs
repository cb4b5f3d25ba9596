//! The 2-D overlay drawn with egui: caption, phase strip, fuel bars, labels and legend, where
//! the frame's [`OverlayLayout`] puts them.

use std::sync::Arc;

use egui::{
    Align2, Color32, CornerRadius, FontFamily, FontId, Pos2, Rect, Stroke, StrokeKind, Vec2, pos2,
    vec2,
};

use super::frame::{Frame, Label};
use super::frame::{FuelRow, FuelSummary, fuel_fraction as fraction_of};
use super::layout::{MARGIN, OverlayLayout, row_height};
use super::palette::{
    AXIS_COLOR, BORESIGHT_COLOR, PATH_COLOR, TARGET_COLOR, THRUST_COLOR, phase_color,
};
use super::scene::{SWARM, SceneStatics};
use crate::format::{fmt_kg, fmt_mu};
use crate::sim::snapshot::Snapshot;

static FONT_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static FONT_MONO: &[u8] = include_bytes!("../../assets/fonts/DejaVuSansMono.ttf");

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

fn c32(c: [f32; 3], a: f32) -> Color32 {
    let u = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    Color32::from_rgba_unmultiplied(u(c[0]), u(c[1]), u(c[2]), u(a))
}

/// Fuel colour from full (green) through yellow and orange to empty (red).
pub(crate) fn fuel_color(frac: f32) -> Color32 {
    let stops: [(f32, [f32; 3]); 4] = [
        (0.0, [0.92, 0.22, 0.20]),
        (0.25, [1.0, 0.58, 0.20]),
        (0.5, [0.98, 0.85, 0.30]),
        (1.0, [0.27, 0.85, 0.52]),
    ];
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

/// `12345.6` -> "12 346" (thin-space thousands).
pub(crate) fn group_thousands(x: f64) -> String {
    if !x.is_finite() {
        return "–".into();
    }
    let neg = x < 0.0;
    let digits = format!("{:.0}", x.abs());
    let mut out = String::new();
    for (i, ch) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push('\u{2009}');
        }
        out.push(ch);
    }
    if neg && out.chars().any(|c| c != '0' && c != '\u{2009}') {
        out.insert(0, '−');
    }
    out
}

/// Fuel left and %, with as many decimals as it takes to see what was burnt (a quarter turn of
/// JGCD Table 1 burns 0.03 % of a tank), in the unit that suits the tank (kg, g or mg). A compact
/// panel has room for the percentage only.
pub(crate) fn fuel_text(fuel: f64, initial: f64, compact: bool) -> String {
    if !(fuel.is_finite() && initial.is_finite() && initial > 0.0) {
        return format!("{} kg", fmt_kg(fuel));
    }
    let used = ((initial - fuel) / initial).clamp(0.0, 1.0);
    // Decimals of the percentage that show the used part to two significant digits.
    let pct_dec = if used <= 0.0 || used >= 0.1 {
        0
    } else {
        ((-(used * 100.0).log10()).ceil() as i32 + 1).clamp(1, 3) as usize
    };
    let pct = format!("{:.pct_dec$} %", 100.0 * fuel / initial);
    if compact {
        return pct;
    }
    let (scale, unit) = if initial >= 1.0 {
        (1.0, "kg")
    } else if initial >= 1e-3 {
        (1e3, "g")
    } else {
        (1e6, "mg")
    };
    let shown = fuel * scale;
    let whole_digits = (initial * scale).abs().log10().floor().max(0.0) as usize + 1;
    // Three significant digits of the tank, more when the percentage needs them.
    let dec = (pct_dec + 2)
        .max(3usize.saturating_sub(whole_digits))
        .min(6);
    format!("{shown:.dec$} {unit} {pct}")
}

fn fmt_newton(x: f64) -> String {
    if !x.is_finite() || x <= 0.0 {
        "0 N".into()
    } else if x >= 1.0 {
        format!("{x:.2} N")
    } else if x >= 1e-3 {
        format!("{:.2} mN", x * 1e3)
    } else {
        format!("{:.2} µN", x * 1e6)
    }
}

const PANEL_BG: Color32 = Color32::from_rgba_premultiplied(8, 11, 20, 200);
const TEXT: Color32 = Color32::from_rgb(0xe8, 0xec, 0xf4);
const TEXT_DIM: Color32 = Color32::from_rgb(0x9a, 0xa6, 0xbd);
const DRY_RED: Color32 = Color32::from_rgb(0xff, 0x4d, 0x4d);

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

/// The painter of one overlay, with its layout and the fonts' scale.
struct Pen<'a> {
    painter: &'a egui::Painter,
    lay: &'a OverlayLayout,
    /// Font scale: smaller in a compact layout.
    k: f32,
}

impl Pen<'_> {
    fn sans(&self, s: f32) -> FontId {
        FontId::proportional(s * self.k)
    }

    fn mono(&self, s: f32) -> FontId {
        FontId::monospace(s * self.k)
    }
}

/// Draws the whole overlay of `frame` (of `snap`, a snapshot of `st`'s timeline).
pub(crate) fn paint(painter: &egui::Painter, frame: &Frame, st: &SceneStatics, snap: &Snapshot) {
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
fn paint_labels(pen: &Pen, frame: &Frame, st: &SceneStatics) {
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

/// The caption's settings line: mu and the model, the rotation of a sequence, or a campaign's
/// retarget and strategy first (mu and the model as far as they fit in `room` points).
fn caption_info(pen: &Pen, room: f32, st: &SceneStatics, snap: &Snapshot) -> String {
    let settings = format!("μ = {}  ·  {}", fmt_mu(st.info.mu), st.info.model);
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

fn paint_caption(pen: &Pen, cap: Rect, st: &SceneStatics, snap: &Snapshot) {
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

/// Fraction of spacecraft `i`'s tank left (0 where unknown).
fn fuel_fraction(st: &SceneStatics, snap: &Snapshot, i: usize) -> f32 {
    fraction_of(st, i, snap.spacecraft[i].fuel)
}

fn paint_fuel(pen: &Pen, panel: Rect, st: &SceneStatics, snap: &Snapshot) {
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
fn paint_fuel_summary(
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

/// A row of legend items along the bottom edge: each a small drawing and its words.
struct Legend<'a> {
    painter: &'a egui::Painter,
    font: FontId,
    x: f32,
    y: f32,
}

impl Legend<'_> {
    fn item(&mut self, draw: impl FnOnce(&egui::Painter, Pos2), text: String) {
        draw(self.painter, pos2(self.x, self.y));
        let r = self.painter.text(
            pos2(self.x + 22.0, self.y),
            Align2::LEFT_CENTER,
            text,
            self.font.clone(),
            TEXT_DIM,
        );
        self.x = r.max.x + 16.0;
    }
}

fn legend_point(painter: &egui::Painter, p: Pos2, moves: bool) {
    let c = p + vec2(8.0, 0.0);
    painter.circle_stroke(c, 6.0, Stroke::new(1.4, Color32::WHITE));
    painter.circle_filled(c, 2.5, Color32::WHITE);
    if moves {
        let pc = c32(PATH_COLOR, 1.0);
        painter.line_segment(
            [c + vec2(-9.0, 5.0), c + vec2(-6.0, 3.0)],
            Stroke::new(1.6, pc),
        );
    }
}

fn legend_thrust(painter: &egui::Painter, p: Pos2) {
    let c = c32([THRUST_COLOR[0], THRUST_COLOR[1], THRUST_COLOR[2]], 1.0);
    painter.line_segment([p, p + vec2(11.0, 0.0)], Stroke::new(2.5, c));
    painter.add(egui::Shape::convex_polygon(
        vec![
            p + vec2(17.0, 0.0),
            p + vec2(10.0, -4.0),
            p + vec2(10.0, 4.0),
        ],
        c,
        Stroke::NONE,
    ));
}

fn legend_grid(painter: &egui::Painter, p: Pos2) {
    let s = Stroke::new(1.0, Color32::from_rgb(0x6b, 0x85, 0xb8));
    for i in 0..3 {
        let o = i as f32 * 6.0;
        painter.line_segment([p + vec2(2.0 + o, -6.0), p + vec2(2.0 + o, 6.0)], s);
        painter.line_segment([p + vec2(2.0, -6.0 + o), p + vec2(14.0, -6.0 + o)], s);
    }
}

/// A campaign's target marker: a ring with a cross.
fn legend_target(painter: &egui::Painter, p: Pos2) {
    let (c, stroke) = (
        p + vec2(8.0, 0.0),
        Stroke::new(1.6, c32(TARGET_COLOR, 0.95)),
    );
    painter.circle_stroke(c, 5.0, stroke);
    for d in [
        vec2(1.0, 0.0),
        vec2(-1.0, 0.0),
        vec2(0.0, 1.0),
        vec2(0.0, -1.0),
    ] {
        painter.line_segment([c + d * 2.5, c + d * 8.0], stroke);
    }
}

/// The boresight: an arrow.
fn legend_boresight(painter: &egui::Painter, p: Pos2) {
    let color = c32(BORESIGHT_COLOR, 0.9);
    painter.line_segment([p, p + vec2(11.0, 0.0)], Stroke::new(2.0, color));
    let tip = p + vec2(17.0, 0.0);
    painter.add(egui::Shape::convex_polygon(
        vec![tip, tip + vec2(-7.0, -4.0), tip + vec2(-7.0, 4.0)],
        color,
        Stroke::NONE,
    ));
}

fn paint_legend(pen: &Pen, st: &SceneStatics, layers: &super::Layers) {
    let mut legend = Legend {
        painter: pen.painter,
        font: pen.sans(11.5),
        x: MARGIN + 4.0,
        y: pen.lay.size.y - 16.0,
    };
    if layers.axis {
        legend.item(
            |painter, p| {
                painter.line_segment(
                    [p, p + vec2(16.0, 0.0)],
                    Stroke::new(2.0, c32(AXIS_COLOR, 0.9)),
                );
            },
            "rotation axis".into(),
        );
    }
    if layers.rotation_point {
        let text = if st.point_moves {
            "rotation point and its path"
        } else {
            "rotation point"
        };
        legend.item(|pt, p| legend_point(pt, p, st.point_moves), text.into());
    }
    if layers.target && st.follow {
        legend.item(legend_target, "target".into());
        legend.item(legend_boresight, "boresight".into());
    }
    if layers.ghosts && st.n <= SWARM {
        legend.item(
            |painter, p| {
                painter.circle_filled(p + vec2(4.0, 0.0), 5.0, Color32::from_white_alpha(40));
                painter.circle_stroke(
                    p + vec2(16.0, 0.0),
                    5.0,
                    Stroke::new(1.2, Color32::from_white_alpha(150)),
                );
            },
            "   start / end".into(),
        );
    }
    if let Some(cs) = &st.cloud {
        let text = format!(
            "{} points · every {} in detail, ★ limiting",
            group_thousands(st.n as f64),
            ordinal(cs.stride)
        );
        legend.item(legend_cloud, text);
    }
    if layers.thrust && st.thrust_max > 0.0 {
        let text = format!(
            "thrust (length ∝ √T, longest {})",
            fmt_newton(st.thrust_max)
        );
        legend.item(legend_thrust, text);
    }
    if layers.grid {
        legend.item(legend_grid, format!("grid {} m", fmt_grid(st.grid_spacing)));
    }
}

/// A swarm's cloud: a few points and a detailed body.
fn legend_cloud(painter: &egui::Painter, p: Pos2) {
    for (dx, dy) in [(1.0, -4.0), (4.0, 3.0), (7.0, -1.0), (2.0, 5.0), (9.0, 4.0)] {
        painter.rect_filled(
            Rect::from_min_size(p + vec2(dx, dy), vec2(1.5, 1.5)),
            CornerRadius::ZERO,
            Color32::from_gray(190),
        );
    }
    painter.circle_filled(
        p + vec2(14.0, -1.0),
        3.5,
        Color32::from_rgb(0x6c, 0xc4, 0xf0),
    );
}

/// "every 2 500th": 1 is "every", then the English ordinal suffix.
fn ordinal(k: usize) -> String {
    if k <= 1 {
        return "one".into();
    }
    let suffix = match (k % 10, k % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{}{suffix}", group_thousands(k as f64))
}

fn fmt_grid(s: f32) -> String {
    if s >= 1.0 {
        group_thousands(s as f64)
    } else {
        format!("{s}")
    }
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
