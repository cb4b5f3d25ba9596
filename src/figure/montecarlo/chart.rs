//! What the Monte Carlo figures share: the axes of a panel, a marker line, a box plot and the page
//! (title, body, legend).

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use crate::figure::colour::{blend, rgb};
use crate::figure::draw::{self, LegendItem, font_px, style};
use crate::figure::error::{FigureError, draw_error};
use crate::figure::image::Image;
use crate::format::fmt_num;
use crate::sim::montecarlo::nearest_rank;

/// The smallest and largest of `values`, widened where they are equal.
pub(super) fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.04 * (hi - lo)
    } else {
        lo.abs().max(1e-12) * 0.05
    };
    (lo - pad, hi + pad)
}

pub(super) fn sorted(mut x: Vec<f64>) -> Vec<f64> {
    x.sort_by(f64::total_cmp);
    x
}

pub(super) type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

pub(super) fn chart<'a, 'b>(
    area: &'a draw::Area<'b>,
    x: (f64, f64),
    y: (f64, f64),
    (xdesc, ydesc): (&str, &str),
    fs: f64,
) -> Result<Chart<'a, 'b>, FigureError> {
    // The box plots' x axis is the spacecraft, named under it instead of numbered.
    let x_labels = if xdesc.is_empty() { 0 } else { 6 };
    let label = TextStyle::from((draw::FONT, fs * 0.85).into_font()).color(&BLACK);
    let mut c = ChartBuilder::on(area)
        .margin((0.8 * fs) as i32)
        .x_label_area_size((2.6 * fs) as i32)
        .y_label_area_size((4.6 * fs) as i32)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(draw_error)?;
    c.configure_mesh()
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(230, 230, 230))
        .x_labels(x_labels)
        .y_labels(5)
        .x_desc(xdesc)
        .y_desc(ydesc)
        .label_style(label.clone())
        .axis_desc_style(label)
        .x_label_formatter(&|v| fmt_num(*v))
        .y_label_formatter(&|v| fmt_num(*v))
        .draw()
        .map_err(draw_error)?;
    Ok(c)
}

/// A vertical line from the bottom to the top of the chart at x.
pub(super) fn marker(
    c: &mut Chart,
    x: f64,
    top: f64,
    colour: RGBColor,
    width: u32,
) -> Result<(), FigureError> {
    c.draw_series(std::iter::once(PathElement::new(
        vec![(x, 0.0), (x, top)],
        colour.stroke_width(width),
    )))
    .map_err(draw_error)?;
    Ok(())
}

/// One box of the sorted `v` from x0, `width` wide: p25 to p75, the median, whiskers from p5 to p95;
/// nothing where `v` is empty.
pub(super) fn draw_box(
    c: &mut Chart,
    v: &[f64],
    (x0, width): (f64, f64),
    colour: RGBColor,
) -> Result<(), FigureError> {
    if v.is_empty() {
        return Ok(());
    }
    let q = |p: f64| nearest_rank(v, p);
    let (x1, xm) = (x0 + width, x0 + 0.5 * width);
    let fill = rgb(blend([colour.0, colour.1, colour.2], [255, 255, 255], 0.45));
    c.draw_series([
        Rectangle::new([(x0, q(25.0)), (x1, q(75.0))], fill.filled()),
        Rectangle::new([(x0, q(25.0)), (x1, q(75.0))], colour.stroke_width(1)),
    ])
    .map_err(draw_error)?;
    let lines = [
        vec![(x0, q(50.0)), (x1, q(50.0))],
        vec![(xm, q(5.0)), (xm, q(25.0))],
        vec![(xm, q(75.0)), (xm, q(95.0))],
    ];
    c.draw_series(
        lines
            .into_iter()
            .map(|l| PathElement::new(l, colour.stroke_width(2))),
    )
    .map_err(draw_error)?;
    Ok(())
}

/// A Monte Carlo figure's page: the title on top, the legend along the bottom, and `panels`
/// drawing the body between them (given the font size).
pub(super) fn page(
    title: &str,
    items: &[LegendItem],
    (w, h): (u32, u32),
    panels: impl FnOnce(&draw::Area, f64) -> Result<(), FigureError>,
) -> Result<Image, FigureError> {
    draw::register_font()?;
    let fs = font_px(w, 12.0);
    let mut img = Image::new(w, h);
    {
        let root = BitMapBackend::with_buffer(&mut img.rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        let legend_w = w.saturating_sub((1.6 * fs) as u32);
        let legend_h = draw::legend_height(items, legend_w, fs * 0.9) as i32;
        let st = style(fs * 1.1, &BLACK, HPos::Center, VPos::Center);
        let title = draw::fit(title, fs * 1.1, w.saturating_sub(8));
        draw::text(&root, &title, (w as i32 / 2, (1.1 * fs) as i32), &st)?;
        let body = root.margin((2.2 * fs) as i32, legend_h + (0.8 * fs) as i32, 0, 0);
        panels(&body, fs)?;
        let at = ((0.8 * fs) as i32, h as i32 - legend_h - (0.4 * fs) as i32);
        draw::legend(&root, items, at, legend_w, fs * 0.9)?;
        root.present().map_err(draw_error)?;
    }
    Ok(img)
}
