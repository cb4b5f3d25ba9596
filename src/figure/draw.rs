//! Drawing helpers shared by the figures: the font, text with a halo, markers, dashed lines, a
//! legend that wraps, and the layout of a plot with equal scales on both axes.

use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::error::{FigureError, draw_error};
use crate::format::fmt_round;

pub type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// The font family every figure uses: DejaVu Sans, shipped in `assets/fonts/` (see its license
/// there), registered with plotters' ab_glyph text so no system font library is needed.
pub const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

pub fn register_font() -> Result<(), FigureError> {
    static ONCE: Once = Once::new();
    let mut ok = true;
    ONCE.call_once(|| {
        ok = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok();
    });
    if ok {
        Ok(())
    } else {
        Err(FigureError::Draw(
            "the shipped font could not be read".into(),
        ))
    }
}

/// Font size in pixels for an image `width` pixels wide: 13 px at 720 px, never below 11.
pub fn font_px(width: u32, at_720: f64) -> f64 {
    (at_720 * (width as f64 / 720.0).sqrt()).max(11.0)
}

/// How a piece of text is drawn: size in pixels, colour, anchor, and whether it reads upwards
/// (rotated a quarter turn counter-clockwise).
///
/// Text is laid out and rasterised here with ab_glyph directly (kerning, side bearings), because
/// plotters 0.3.7's ab_glyph text drops each glyph's left side bearing and spaces letters unevenly.
#[derive(Clone, Copy)]
pub struct Txt {
    pub size: f64,
    pub colour: RGBColor,
    pub h: HPos,
    pub v: VPos,
    pub up: bool,
}

impl Txt {
    /// The same text reading bottom to top.
    pub fn up(self) -> Self {
        Txt { up: true, ..self }
    }
}

pub fn style(size: f64, colour: &RGBColor, h: HPos, v: VPos) -> Txt {
    Txt {
        size,
        colour: *colour,
        h,
        v,
        up: false,
    }
}

fn font() -> &'static ab_glyph::FontRef<'static> {
    static F: std::sync::OnceLock<ab_glyph::FontRef<'static>> = std::sync::OnceLock::new();
    F.get_or_init(|| ab_glyph::FontRef::try_from_slice(FONT_BYTES).expect("shipped font"))
}

/// Coverage of the laid-out text: (x, y, coverage) relative to the left end of the baseline,
/// and the advance width, ascent and descent (descent negative).
fn layout(s: &str, size: f64) -> (Vec<(i32, i32, f32)>, f32, f32, f32) {
    use ab_glyph::{Font, ScaleFont, point};
    let f = font().as_scaled(size as f32);
    let mut out = Vec::new();
    let mut caret = 0.0f32;
    let mut prev = None;
    for c in s.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            caret += f.kern(p, id);
        }
        let glyph = id.with_scale_and_position(size as f32, point(caret, 0.0));
        if let Some(o) = f.outline_glyph(glyph) {
            let b = o.px_bounds();
            o.draw(|x, y, cov| {
                if cov > 0.0 {
                    out.push((b.min.x as i32 + x as i32, b.min.y as i32 + y as i32, cov));
                }
            });
        }
        caret += f.h_advance(id);
        prev = Some(id);
    }
    (out, caret, f.ascent(), f.descent())
}

pub fn text(area: &Area, s: &str, at: (i32, i32), st: &Txt) -> Result<(), FigureError> {
    let (cov, width, ascent, descent) = layout(s, st.size);
    let dx = match st.h {
        HPos::Left => 0.0,
        HPos::Center => -width / 2.0,
        HPos::Right => -width,
    };
    // Baseline offset from the anchor, with the text box from ascent to descent.
    let dy = match st.v {
        VPos::Top => ascent,
        VPos::Center => (ascent + descent) / 2.0,
        VPos::Bottom => descent,
    };
    for (x, y, c) in cov {
        let (lx, ly) = (x as f32 + dx, y as f32 + dy);
        let p = if st.up {
            (at.0 + ly.round() as i32, at.1 - lx.round() as i32)
        } else {
            (at.0 + lx.round() as i32, at.1 + ly.round() as i32)
        };
        area.draw_pixel(p, &st.colour.mix(c.min(1.0) as f64))
            .map_err(draw_error)?;
    }
    Ok(())
}

/// Text with a one-pixel halo of `halo` so it stays readable on any background.
pub fn text_halo(
    area: &Area,
    s: &str,
    at: (i32, i32),
    st: &Txt,
    halo: RGBColor,
) -> Result<(), FigureError> {
    let back = Txt {
        colour: halo,
        ..*st
    };
    for (dx, dy) in [
        (-1, -1),
        (0, -1),
        (1, -1),
        (-1, 0),
        (1, 0),
        (-1, 1),
        (0, 1),
        (1, 1),
    ] {
        text(area, s, (at.0 + dx, at.1 + dy), &back)?;
    }
    text(area, s, at, st)
}

/// The advance width of the text in pixels.
pub fn text_width(s: &str, size: f64) -> u32 {
    layout(s, size).1.ceil() as u32
}

/// `s`, cut with an ellipsis so that it fits in `width` pixels.
pub fn fit(s: &str, size: f64, width: u32) -> String {
    if text_width(s, size) <= width {
        return s.to_string();
    }
    let chars: Vec<char> = s.chars().collect();
    let (mut lo, mut hi) = (0, chars.len());
    while lo < hi {
        let mid = (lo + hi).div_ceil(2);
        let t: String = chars[..mid].iter().collect::<String>() + "…";
        if text_width(&t, size) <= width {
            lo = mid;
        } else {
            hi = mid - 1;
        }
    }
    chars[..lo].iter().collect::<String>() + "…"
}

/// An X of half-size r: dark outline under a light stroke.
pub fn cross(
    area: &Area,
    at: (i32, i32),
    r: i32,
    fg: RGBColor,
    bg: RGBColor,
) -> Result<(), FigureError> {
    let (x, y) = at;
    for (colour, w) in [(bg, 5), (fg, 2)] {
        for seg in [
            [(x - r, y - r), (x + r, y + r)],
            [(x - r, y + r), (x + r, y - r)],
        ] {
            area.draw(&PathElement::new(seg.to_vec(), colour.stroke_width(w)))
                .map_err(draw_error)?;
        }
    }
    Ok(())
}

/// An O of radius r: a light ring between two dark ones, drawn pixel by pixel (plotters' thick
/// circles leave gaps).
pub fn ring(
    area: &Area,
    at: (i32, i32),
    r: i32,
    fg: RGBColor,
    bg: RGBColor,
) -> Result<(), FigureError> {
    let r = r.max(5) as f64;
    let reach = (r + 3.0).ceil() as i32;
    for dy in -reach..=reach {
        for dx in -reach..=reach {
            let off = ((dx * dx + dy * dy) as f64).sqrt() - r;
            let c = if off.abs() <= 1.0 {
                fg
            } else if off.abs() <= 2.2 {
                bg
            } else {
                continue;
            };
            area.draw_pixel((at.0 + dx, at.1 + dy), &c)
                .map_err(draw_error)?;
        }
    }
    Ok(())
}

/// A filled five-pointed star of outer radius r with an outline.
pub fn star(
    area: &Area,
    at: (i32, i32),
    r: f64,
    fill: RGBColor,
    outline: RGBColor,
) -> Result<(), FigureError> {
    let pts: Vec<(i32, i32)> = (0..10)
        .map(|k| {
            let a = std::f64::consts::PI * (k as f64 / 5.0 - 0.5);
            let rr = if k % 2 == 0 { r } else { 0.45 * r };
            (
                at.0 + (rr * a.cos()).round() as i32,
                at.1 + (rr * a.sin()).round() as i32,
            )
        })
        .collect();
    area.draw(&Polygon::new(pts.clone(), fill.filled()))
        .map_err(draw_error)?;
    let mut closed = pts;
    closed.push(closed[0]);
    area.draw(&PathElement::new(closed, outline.stroke_width(1)))
        .map_err(draw_error)
}

/// A polyline drawn as dashes of `on` pixels separated by `off` pixels.
pub fn dashed(
    area: &Area,
    pts: &[(f64, f64)],
    on: f64,
    off: f64,
    st: ShapeStyle,
) -> Result<(), FigureError> {
    let mut phase = 0.0; // distance into the current on+off period
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        if len == 0.0 {
            continue;
        }
        let mut s = 0.0;
        while s < len {
            let in_on = phase < on;
            let step = if in_on { on - phase } else { on + off - phase }.min(len - s);
            if in_on {
                let p = |t: f64| {
                    (
                        (a.0 + (b.0 - a.0) * t / len).round() as i32,
                        (a.1 + (b.1 - a.1) * t / len).round() as i32,
                    )
                };
                area.draw(&PathElement::new(vec![p(s), p(s + step)], st))
                    .map_err(draw_error)?;
            }
            s += step;
            phase = (phase + step) % (on + off);
        }
    }
    Ok(())
}

/// What a legend entry shows before its text.
#[derive(Clone, Debug)]
pub enum Swatch {
    Cross(RGBColor, RGBColor),
    Ring(RGBColor, RGBColor),
    Star(RGBColor, RGBColor),
    Line(RGBColor),
    Dashed(RGBColor, RGBColor),
    Filled(RGBColor),
    /// Background, hatch colour, hatch direction (+1 "/", -1 "\").
    Hatch(RGBColor, RGBColor, i32),
}

pub struct LegendItem {
    pub swatch: Swatch,
    pub label: String,
}

/// Lays the items out in rows that fit `width`; returns the row each item goes on and the
/// number of rows.
fn legend_rows(items: &[LegendItem], width: u32, size: f64) -> (Vec<usize>, usize) {
    let gap = (1.2 * size) as u32;
    let sw = (2.0 * size) as u32;
    let mut rows = Vec::with_capacity(items.len());
    let (mut row, mut x) = (0, 0u32);
    for it in items {
        let w = sw + text_width(&it.label, size);
        if x > 0 && x + w > width {
            row += 1;
            x = 0;
        }
        rows.push(row);
        x += w + gap;
    }
    (rows, if items.is_empty() { 0 } else { row + 1 })
}

/// The height a legend of these items takes in `width` pixels.
pub fn legend_height(items: &[LegendItem], width: u32, size: f64) -> u32 {
    let (_, n) = legend_rows(items, width, size);
    (n as f64 * 1.6 * size).ceil() as u32
}

/// Draws the legend with its top-left corner at `at`, rows of height 1.6 size.
pub fn legend(
    area: &Area,
    items: &[LegendItem],
    at: (i32, i32),
    width: u32,
    size: f64,
) -> Result<(), FigureError> {
    let (rows, _) = legend_rows(items, width, size);
    let gap = (1.2 * size) as i32;
    let sw = (2.0 * size) as i32;
    let st = style(size, &BLACK, HPos::Left, VPos::Center);
    let (mut x, mut last_row) = (at.0, 0);
    for (it, &row) in items.iter().zip(&rows) {
        if row != last_row {
            x = at.0;
            last_row = row;
        }
        let yc = at.1 + (row as f64 * 1.6 * size + 0.8 * size) as i32;
        let c = (x + sw / 2 - 2, yc);
        let h = (0.45 * size) as i32;
        match &it.swatch {
            Swatch::Cross(fg, bg) => cross(area, c, h, *fg, *bg)?,
            Swatch::Ring(fg, bg) => ring(area, c, h, *fg, *bg)?,
            Swatch::Star(f, o) => star(area, c, 1.3 * h as f64, *f, *o)?,
            Swatch::Line(col) => area
                .draw(&PathElement::new(
                    vec![(x, yc), (x + sw - 4, yc)],
                    col.stroke_width(2),
                ))
                .map_err(draw_error)?,
            Swatch::Dashed(fg, bg) => {
                area.draw(&Rectangle::new(
                    [(x - 1, yc - h), (x + sw - 3, yc + h)],
                    bg.filled(),
                ))
                .map_err(draw_error)?;
                dashed(
                    area,
                    &[(x as f64, yc as f64), ((x + sw - 4) as f64, yc as f64)],
                    4.0,
                    3.0,
                    fg.stroke_width(2),
                )?
            }
            Swatch::Filled(col) => area
                .draw(&Rectangle::new(
                    [(x, yc - h), (x + sw - 4, yc + h)],
                    col.filled(),
                ))
                .map_err(draw_error)?,
            Swatch::Hatch(bg, fg, dir) => {
                let (x0, y0, x1, y1) = (x, yc - h, x + sw - 4, yc + h);
                for py in y0..=y1 {
                    for px in x0..=x1 {
                        let on = hatch_on(px, py, *dir, 6);
                        area.draw_pixel((px, py), if on { fg } else { bg })
                            .map_err(draw_error)?;
                    }
                }
                area.draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(1)))
                    .map_err(draw_error)?;
            }
        }
        text(area, &it.label, (x + sw, yc), &st)?;
        x += sw + text_width(&it.label, size) as i32 + gap;
    }
    Ok(())
}

/// Whether pixel (x, y) lies on a hatch line of period `period` ("/" for dir 1, "\" for -1).
pub fn hatch_on(x: i32, y: i32, dir: i32, period: i32) -> bool {
    (x + dir * y).rem_euclid(period) < 2
}

/// A plot rectangle in pixels and the data window it shows with the same metres per pixel on
/// both axes.
#[derive(Clone, Copy, Debug)]
pub struct EqualFrame {
    /// Pixel rectangle of the plot: left, top, width, height.
    pub left: i32,
    pub top: i32,
    pub width: i32,
    pub height: i32,
    /// Data window.
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
    /// Metres per pixel.
    pub scale: f64,
}

impl EqualFrame {
    /// The smallest window with equal scales that holds [lo, hi] and fills the rectangle.
    pub fn new(rect: (i32, i32, i32, i32), lo: [f64; 2], hi: [f64; 2]) -> Self {
        let (left, top, width, height) = rect;
        let (w, h) = (width.max(1) as f64, height.max(1) as f64);
        let dx = (hi[0] - lo[0]).max(1e-9);
        let dy = (hi[1] - lo[1]).max(1e-9);
        let scale = (dx / w).max(dy / h);
        let (cx, cy) = (0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]));
        EqualFrame {
            left,
            top,
            width,
            height,
            x0: cx - 0.5 * scale * w,
            x1: cx + 0.5 * scale * w,
            y0: cy - 0.5 * scale * h,
            y1: cy + 0.5 * scale * h,
            scale,
        }
    }

    /// Data coordinates to pixels (y up in data, down in pixels).
    pub fn to_px(self, p: [f64; 2]) -> (f64, f64) {
        (
            self.left as f64 + (p[0] - self.x0) / self.scale,
            self.top as f64 + (self.y1 - p[1]) / self.scale,
        )
    }

    pub fn to_pxi(self, p: [f64; 2]) -> (i32, i32) {
        let (x, y) = self.to_px(p);
        (x.round() as i32, y.round() as i32)
    }

    /// The data point at the centre of pixel (i, j) of the plot (0-based within the plot).
    pub fn centre(&self, i: usize, j: usize) -> [f64; 2] {
        [
            self.x0 + (i as f64 + 0.5) * self.scale,
            self.y1 - (j as f64 + 0.5) * self.scale,
        ]
    }

    pub fn contains_px(&self, p: (i32, i32)) -> bool {
        p.0 >= self.left
            && p.0 < self.left + self.width
            && p.1 >= self.top
            && p.1 < self.top + self.height
    }
}

/// Axes, ticks and tick labels around an equal-scale frame, drawn by plotters' mesh (no grid).
pub fn axes(
    root: &Area,
    frame: &EqualFrame,
    image: (u32, u32),
    xdesc: &str,
    ydesc: &str,
    size: f64,
) -> Result<(), FigureError> {
    // Put the chart's plotting area exactly on the frame: margins + label areas.
    let y_label = (3.6 * size) as i32 + (1.4 * size) as i32;
    let x_label = (2.8 * size) as i32;
    let left_margin = (frame.left - y_label).max(0);
    let right_margin = image.0 as i32 - frame.left - frame.width;
    let bottom_margin = image.1 as i32 - frame.top - frame.height - x_label;
    let mut chart = ChartBuilder::on(root)
        .margin_left(left_margin)
        .margin_top(frame.top)
        .margin_right(right_margin.max(0))
        .margin_bottom(bottom_margin.max(0))
        .x_label_area_size(x_label)
        .y_label_area_size(y_label)
        .build_cartesian_2d(frame.x0..frame.x1, frame.y0..frame.y1)
        .map_err(draw_error)?;
    let label = TextStyle::from((FONT, size).into_font()).color(&BLACK);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(7)
        .y_labels(7)
        .x_desc(xdesc)
        .y_desc(ydesc)
        .label_style(label.clone())
        .axis_desc_style(label)
        .x_label_formatter(&|v| fmt_round(*v))
        .y_label_formatter(&|v| fmt_round(*v))
        .draw()
        .map_err(draw_error)?;
    root.draw(&Rectangle::new(
        [
            (frame.left, frame.top),
            (frame.left + frame.width, frame.top + frame.height),
        ],
        BLACK.stroke_width(1),
    ))
    .map_err(draw_error)
}

/// The pixel of a mask farthest from its edge (chamfer distance) and that distance, for placing
/// a label inside a region; None for an empty mask.
pub fn deepest(mask: &[bool], w: usize, h: usize) -> Option<((usize, usize), f64)> {
    const BIG: f64 = 1e9;
    let mut d: Vec<f64> = mask.iter().map(|&m| if m { BIG } else { 0.0 }).collect();
    let s2 = std::f64::consts::SQRT_2;
    let idx = |i: usize, j: usize| j * w + i;
    for j in 0..h {
        for i in 0..w {
            if d[idx(i, j)] == 0.0 {
                continue;
            }
            let mut v = d[idx(i, j)];
            // The image edge counts as an edge of the region.
            if i == 0 || j == 0 || i + 1 == w || j + 1 == h {
                v = v.min(1.0);
            }
            if i > 0 {
                v = v.min(d[idx(i - 1, j)] + 1.0);
            }
            if j > 0 {
                v = v.min(d[idx(i, j - 1)] + 1.0);
                if i > 0 {
                    v = v.min(d[idx(i - 1, j - 1)] + s2);
                }
                if i + 1 < w {
                    v = v.min(d[idx(i + 1, j - 1)] + s2);
                }
            }
            d[idx(i, j)] = v;
        }
    }
    for j in (0..h).rev() {
        for i in (0..w).rev() {
            if d[idx(i, j)] == 0.0 {
                continue;
            }
            let mut v = d[idx(i, j)];
            if i + 1 < w {
                v = v.min(d[idx(i + 1, j)] + 1.0);
            }
            if j + 1 < h {
                v = v.min(d[idx(i, j + 1)] + 1.0);
                if i + 1 < w {
                    v = v.min(d[idx(i + 1, j + 1)] + s2);
                }
                if i > 0 {
                    v = v.min(d[idx(i - 1, j + 1)] + s2);
                }
            }
            d[idx(i, j)] = v;
        }
    }
    let (k, &best) = d.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1))?;
    (best > 0.0).then_some(((k % w, k / w), best))
}
