//! `pivot figure montecarlo` of a scene without a `[campaign]`: histograms of the total fuel and
//! of the final attitude error, the nominal value and the p95 marked, and box plots of each
//! spacecraft's fuel; with `--compare`, one colour per rotation-point choice.

use std::sync::atomic::AtomicBool;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::chart::{chart, draw_box, marker, page, sorted, span};
use crate::figure::colour::{blend, categorical, rgb};
use crate::figure::draw::{self, LegendItem, Swatch, style};
use crate::figure::error::{FigureError, draw_error};
use crate::figure::image::Image;
use crate::scene::Scene;
use crate::sim::montecarlo::{RunRecord, choice_settings, fly_nominal, fly_runs, nearest_rank};
use crate::sim::plan::ManeuverPlan;

/// Bins of each histogram.
const BINS: usize = 30;

/// One set of runs to draw: its label, its colour (index of the categorical palette: the scene
/// 0, then the choices in `choice_settings`' order) and the runs.
pub struct Series {
    pub label: String,
    pub colour: usize,
    pub records: Vec<RunRecord>,
}

/// What the figure shows: the series (the scene's first), the nominal run and the names.
pub struct McFigure {
    pub title: String,
    pub names: Vec<String>,
    pub series: Vec<Series>,
    pub nominal: RunRecord,
}

/// Flies `runs` runs of the scene (and, with `compare`, the same runs under each rotation-point
/// choice).
pub fn flights(scene: &Scene, runs: Option<u64>, compare: bool) -> Result<McFigure, FigureError> {
    let mut spec = scene.montecarlo;
    spec.runs = runs.unwrap_or(spec.runs);
    let options = scene.simulation_options();
    let never = AtomicBool::new(false);
    let plan = scene.plan(&mut |_| {})?;
    let fly = |p: &ManeuverPlan| fly_runs(p, &options, &spec, 0..spec.runs, &never, &|| {});
    let mut series = vec![Series {
        label: "scene".into(),
        colour: 0,
        records: fly(&plan),
    }];
    if compare && scene.plan.model == crate::sim::model::Model::AccDynamic {
        return Err(FigureError::Input(format!(
            "--compare with {}: needs plan.model \"jgcd\" or \"acc-fixed\": the dynamic point is no choice",
            scene.file
        )));
    }
    if compare {
        for (k, (strategy, settings)) in choice_settings(&scene.plan, &scene.spacecraft)
            .into_iter()
            .enumerate()
        {
            let mut s = scene.clone();
            s.plan = settings;
            let records = fly(&s.plan(&mut |_| {})?);
            // Two choices that fly the same runs are one plan: drawn once, both named, so that
            // neither's bars hide under the other's.
            match series.iter_mut().find(|e| e.records == records) {
                Some(same) => same.label = format!("{} = {strategy}", same.label),
                None => series.push(Series {
                    label: strategy.as_str().into(),
                    colour: k + 1,
                    records,
                }),
            }
        }
    }
    Ok(McFigure {
        title: format!("{}: {} runs, seed {}", scene.name, spec.runs, spec.seed),
        names: scene.spacecraft.iter().map(|s| s.name.clone()).collect(),
        series,
        nominal: fly_nominal(&plan, &options, spec.dynamics),
    })
}

/// Counts of `x` in `BINS` equal bins over [lo, hi].
fn histogram(x: &[f64], (lo, hi): (f64, f64)) -> Vec<usize> {
    let mut counts = vec![0; BINS];
    for &v in x {
        let k = ((v - lo) / (hi - lo) * BINS as f64).floor();
        counts[(k.max(0.0) as usize).min(BINS - 1)] += 1;
    }
    counts
}

/// Histograms of `value` per series, one colour each, side by side in each bin, the nominal value
/// as a black line and each series' p95 as a line of its colour.
fn hist_panel(
    area: &draw::Area,
    fig: &McFigure,
    value: fn(&RunRecord) -> f64,
    xdesc: &str,
    fs: f64,
) -> Result<(), FigureError> {
    let all = fig.series.iter().flat_map(|s| s.records.iter().map(value));
    let x = span(all.chain(std::iter::once(value(&fig.nominal))));
    let counts: Vec<Vec<usize>> = fig
        .series
        .iter()
        .map(|s| histogram(&s.records.iter().map(value).collect::<Vec<_>>(), x))
        .collect();
    let top = counts.iter().flatten().copied().max().unwrap_or(1).max(1) as f64 * 1.1;
    let mut c = chart(area, x, (0.0, top), (xdesc, "runs"), fs)?;
    let width = (x.1 - x.0) / BINS as f64;
    // Each series takes its own slice of every bin, side by side: overlapping bars of several
    // series hid one another where their distributions overlap.
    let slice = width / fig.series.len().max(1) as f64;
    for (k, (h, s)) in counts.iter().zip(&fig.series).enumerate() {
        let colour = categorical(s.colour);
        let fill = rgb(blend([colour.0, colour.1, colour.2], [255, 255, 255], 0.6));
        let bars = h
            .iter()
            .enumerate()
            .filter(|(_, n)| **n > 0)
            .map(|(b, &n)| {
                let x0 = x.0 + b as f64 * width + k as f64 * slice;
                Rectangle::new([(x0, 0.0), (x0 + slice, n as f64)], fill.filled())
            });
        c.draw_series(bars).map_err(draw_error)?;
    }
    for s in &fig.series {
        let v = sorted(s.records.iter().map(value).collect());
        if !v.is_empty() {
            marker(
                &mut c,
                nearest_rank(&v, 95.0),
                top,
                categorical(s.colour),
                2,
            )?;
        }
    }
    marker(&mut c, value(&fig.nominal), top, BLACK, 2)
}

/// Per spacecraft, one box per series: p25 to p75, the median, whiskers from p5 to p95.
fn box_panel(area: &draw::Area, fig: &McFigure, fs: f64) -> Result<(), FigureError> {
    let n = fig.names.len();
    let all = fig
        .series
        .iter()
        .flat_map(|s| s.records.iter().flat_map(|r| r.fuel_used.iter().copied()));
    let y = span(all.chain(fig.nominal.fuel_used.iter().copied()));
    let mut c = chart(area, (0.0, n as f64), y, ("", "fuel used (kg)"), fs)?;
    let m = fig.series.len() as f64;
    let slot = 0.8 / m;
    for (k, s) in fig.series.iter().enumerate() {
        let colour = categorical(s.colour);
        for i in 0..n {
            let v = sorted(s.records.iter().map(|r| r.fuel_used[i]).collect());
            let x0 = i as f64 + 0.1 + k as f64 * slot;
            draw_box(&mut c, &v, (x0, 0.8 * slot), colour)?;
        }
    }
    for (i, name) in fig.names.iter().enumerate() {
        let f = fig.nominal.fuel_used[i];
        let line = vec![(i as f64 + 0.05, f), (i as f64 + 0.95, f)];
        c.draw_series(std::iter::once(PathElement::new(
            line,
            BLACK.stroke_width(1),
        )))
        .map_err(draw_error)?;
        // backend_coord is in the image's pixels, the text in the panel's.
        let (px, py) = c.backend_coord(&(i as f64 + 0.5, y.0));
        let (bx, by) = area.get_base_pixel();
        let st = style(fs * 0.9, &BLACK, HPos::Center, VPos::Top);
        draw::text(area, name, (px - bx, py - by + (0.4 * fs) as i32), &st)?;
    }
    Ok(())
}

/// The legend: each series' colour, the nominal line and what the p95 lines are.
fn legend_items(fig: &McFigure) -> Vec<LegendItem> {
    let mut items: Vec<LegendItem> = fig
        .series
        .iter()
        .map(|s| LegendItem {
            swatch: Swatch::Filled(categorical(s.colour)),
            label: format!("{} ({} runs; its p95 as a line)", s.label, s.records.len()),
        })
        .collect();
    items.push(LegendItem {
        swatch: Swatch::Line(BLACK),
        label: "nominal: the scene's plan with no dispersion".into(),
    });
    items.push(LegendItem {
        swatch: Swatch::Filled(RGBColor(160, 160, 160)),
        label: "boxes: p25 to p75, median; whiskers p5 to p95".into(),
    });
    items
}

pub fn render(fig: &McFigure, size: (u32, u32)) -> Result<Image, FigureError> {
    page(&fig.title, &legend_items(fig), size, |body, fs| {
        let (top, bottom) = body.split_vertically(body.dim_in_pixel().1 / 2);
        let (left, right) = top.split_horizontally(body.dim_in_pixel().0 / 2);
        let total = |r: &RunRecord| r.fuel_used_total;
        hist_panel(&left, fig, total, "total fuel used (kg)", fs)?;
        let att = |r: &RunRecord| r.final_attitude_error_deg;
        hist_panel(&right, fig, att, "final attitude error (deg)", fs)?;
        box_panel(&bottom, fig, fs)
    })
}
