//! `pivot figure campaign`: the fuel of every spacecraft against the retarget number, one panel
//! per strategy, with the reserve and where the first tank reached it, and the lifetime
//! (retargets completed) of each strategy as bars (docs/campaigns.md).

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::colour::categorical;
use super::draw::{self, LegendItem, Swatch, font_px, style};
use super::error::{FigureError, draw_error, load_scene};
use super::image::Image;
use crate::format::{fmt_num, fmt_whole};
use crate::sim::campaign::{CampaignResult, Strategy};

pub const DEFAULT_SIZE: (u32, u32) = (1200, 760);

/// One strategy's campaign as the figure draws it.
#[derive(Clone, Debug, PartialEq)]
pub struct StrategyFuel {
    pub strategy: Strategy,
    /// Fuel of spacecraft i after retarget k (k = 0: before the first), `fuel[i][k]` (kg).
    pub fuel: Vec<Vec<f64>>,
    /// Retargets completed.
    pub completed: usize,
    /// The tank that could not keep its reserve: its index and the (1-based) retarget.
    pub exhausted: Option<(usize, usize)>,
}

/// What `pivot figure campaign` draws, straight from the campaign's result.
#[derive(Clone, Debug, PartialEq)]
pub struct CampaignFigure {
    pub title: String,
    pub names: Vec<String>,
    pub reserve: f64,
    pub runs: Vec<StrategyFuel>,
}

impl CampaignFigure {
    pub fn new(title: &str, result: &CampaignResult) -> Self {
        let runs = result
            .runs
            .iter()
            .map(|run| StrategyFuel {
                strategy: run.strategy,
                fuel: (0..result.spacecraft.len())
                    .map(|i| {
                        std::iter::once(run.fuel_initial[i])
                            .chain(run.retargets.iter().map(|r| r.fuel_after[i]))
                            .collect()
                    })
                    .collect(),
                completed: run.completed(),
                exhausted: run
                    .exhausted
                    .as_ref()
                    .map(|e| (e.spacecraft, e.at_retarget)),
            })
            .collect();
        CampaignFigure {
            title: title.to_string(),
            names: result.spacecraft.iter().map(|s| s.name.clone()).collect(),
            reserve: result.reserve,
            runs,
        }
    }

    /// "SC3 at retarget 38" for a run whose tank reached its reserve.
    pub fn exhaustion_label(&self, run: &StrategyFuel) -> Option<String> {
        let (i, k) = run.exhausted?;
        Some(format!("{} at retarget {k}", self.names.get(i)?))
    }

    /// The run's tanks stay within 1 % of the fuel axis of one another all along (the lines lie
    /// on top of each other).
    pub fn tanks_coincide(&self, run: &StrategyFuel) -> bool {
        let len = run.fuel.first().map_or(0, Vec::len);
        (0..len).all(|k| {
            let at = run.fuel.iter().filter_map(|s| s.get(k).copied());
            let (lo, hi) = at.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), f| {
                (a.min(f), b.max(f))
            });
            hi - lo <= 0.01 * self.fuel_max()
        })
    }

    /// The top of the fuel axis: the fullest tank, 8 % above.
    fn fuel_max(&self) -> f64 {
        let top = self
            .runs
            .iter()
            .flat_map(|r| r.fuel.iter().flatten())
            .copied()
            .filter(|f| f.is_finite())
            .fold(self.reserve, f64::max);
        if top > 0.0 { top * 1.08 } else { 1.0 }
    }
}

type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Draws the figure: a title, the spacecraft legend, one fuel panel per strategy side by side,
/// and the lifetimes as bars under them.
pub fn render(fig: &CampaignFigure, size: (u32, u32)) -> Result<Image, FigureError> {
    draw::register_font()?;
    let (w, h) = size;
    let fs = font_px(w, 12.0);
    if fig.runs.is_empty() || fig.names.is_empty() {
        return Err(FigureError::Input(
            "the campaign has no strategy or no spacecraft to draw".into(),
        ));
    }
    let mut img = Image::new(w, h);
    {
        let root = BitMapBackend::with_buffer(&mut img.rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        let items = legend_items(fig);
        let legend_w = w.saturating_sub((1.6 * fs) as u32);
        let legend_h = draw::legend_height(&items, legend_w, fs * 0.9) as i32;
        let st = style(fs * 1.15, &BLACK, HPos::Center, VPos::Center);
        let title = draw::fit(&fig.title, fs * 1.15, w.saturating_sub(8));
        draw::text(&root, &title, (w as i32 / 2, (1.1 * fs) as i32), &st)?;
        let top = (2.2 * fs) as i32;
        draw::legend(&root, &items, ((0.8 * fs) as i32, top), legend_w, fs * 0.9)?;
        let body = root.margin(top + legend_h + (0.4 * fs) as i32, 0, 0, 0);
        let (panels, lifetimes) =
            body.split_vertically((body.dim_in_pixel().1 as f64 * 0.66) as u32);
        let areas = panels.split_evenly((1, fig.runs.len()));
        for (k, (run, area)) in fig.runs.iter().zip(&areas).enumerate() {
            fuel_panel(fig, run, (area, &root), k == 0, fs)?;
        }
        lifetime_bars(fig, (&lifetimes, &root), fs)?;
        root.present().map_err(draw_error)?;
    }
    Ok(img)
}

/// One colour per spacecraft, the reserve and the exhaustion marker.
fn legend_items(fig: &CampaignFigure) -> Vec<LegendItem> {
    fig.names
        .iter()
        .enumerate()
        .map(|(i, n)| LegendItem {
            swatch: Swatch::Line(categorical(i)),
            label: n.clone(),
        })
        .chain([
            LegendItem {
                swatch: Swatch::Dashed(MARK, WHITE),
                label: format!("reserve {} kg", fmt_num(fig.reserve)),
            },
            LegendItem {
                swatch: Swatch::Cross(MARK, WHITE),
                label: "a tank reaches its reserve: the campaign ends".into(),
            },
        ])
        .collect()
}

/// The x range every panel shares: retarget 0 to the longest campaign.
fn retarget_max(fig: &CampaignFigure) -> f64 {
    fig.runs
        .iter()
        .map(|r| r.completed)
        .max()
        .unwrap_or(0)
        .max(1) as f64
}

/// The reserve line and the exhaustion marker.
const MARK: RGBColor = RGBColor(20, 20, 20);

/// One strategy's fuel against the retarget number, the reserve dashed, the exhaustion marked.
/// Marks go on `root`, whose pixels are the chart's backend coordinates.
fn fuel_panel(
    fig: &CampaignFigure,
    run: &StrategyFuel,
    (area, root): (&draw::Area, &draw::Area),
    first: bool,
    fs: f64,
) -> Result<(), FigureError> {
    let label = TextStyle::from((draw::FONT, fs * 0.85).into_font()).color(&BLACK);
    let caption = if fig.names.len() > 1 && fig.tanks_coincide(run) {
        format!("{} (every tank on one line)", run.strategy)
    } else {
        run.strategy.to_string()
    };
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (draw::FONT, fs * 1.05))
        .margin_left((0.6 * fs) as i32)
        .margin_right((1.0 * fs) as i32)
        .x_label_area_size((2.4 * fs) as i32)
        .y_label_area_size((4.8 * fs) as i32)
        .build_cartesian_2d(0.0..retarget_max(fig), 0.0..fig.fuel_max())
        .map_err(draw_error)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(228, 228, 228))
        .x_labels(5)
        .y_labels(6)
        .x_desc("retarget")
        .y_desc(if first { "fuel left (kg)" } else { "" })
        .label_style(label.clone())
        .axis_desc_style(label)
        .x_label_formatter(&|v| fmt_whole(*v))
        .y_label_formatter(&|v| fmt_num(*v))
        .draw()
        .map_err(draw_error)?;
    for (i, series) in run.fuel.iter().enumerate() {
        let pts = series.iter().enumerate().map(|(k, &f)| (k as f64, f));
        chart
            .draw_series(LineSeries::new(pts, categorical(i).stroke_width(2)))
            .map_err(draw_error)?;
    }
    let (a, y) = chart.backend_coord(&(0.0, fig.reserve));
    let (b, _) = chart.backend_coord(&(retarget_max(fig), fig.reserve));
    draw::dashed(
        root,
        &[(a as f64, y as f64), (b as f64, y as f64)],
        6.0,
        4.0,
        MARK.stroke_width(2),
    )?;
    exhaustion_marker(fig, run, &chart, root, fs)
}

/// The cross where the campaign ended, on the tank that could not keep its reserve, labelled.
fn exhaustion_marker(
    fig: &CampaignFigure,
    run: &StrategyFuel,
    chart: &Chart,
    area: &draw::Area,
    fs: f64,
) -> Result<(), FigureError> {
    let (Some((i, _)), Some(text)) = (run.exhausted, fig.exhaustion_label(run)) else {
        return Ok(());
    };
    let Some(&f) = run.fuel.get(i).and_then(|s| s.last()) else {
        return Ok(());
    };
    let at = chart.backend_coord(&(run.completed as f64, f));
    draw::cross(area, at, (0.45 * fs) as i32, MARK, WHITE)?;
    // Above the marker, on the side of the panel with room for it.
    let (h, dx) = if (run.completed as f64) < 0.5 * retarget_max(fig) {
        (HPos::Left, 0.4 * fs)
    } else {
        (HPos::Right, -0.4 * fs)
    };
    let st = style(fs * 0.9, &MARK, h, VPos::Bottom);
    let at = (at.0 + dx as i32, at.1 - (0.6 * fs) as i32);
    draw::text_halo(area, &text, at, &st, WHITE)
}

/// Retargets completed per strategy, the number on each bar (text on `root`).
fn lifetime_bars(
    fig: &CampaignFigure,
    (area, root): (&draw::Area, &draw::Area),
    fs: f64,
) -> Result<(), FigureError> {
    let label = TextStyle::from((draw::FONT, fs * 0.85).into_font()).color(&BLACK);
    let n = fig.runs.len();
    let ymax = retarget_max(fig) * 1.18;
    let mut chart = ChartBuilder::on(area)
        .caption("lifetime: retargets completed", (draw::FONT, fs * 1.05))
        .margin_left((0.6 * fs) as i32)
        .margin_right((1.0 * fs) as i32)
        .margin_bottom((0.6 * fs) as i32)
        .x_label_area_size((1.8 * fs) as i32)
        .y_label_area_size((4.8 * fs) as i32)
        .build_cartesian_2d(0.0..n as f64, 0.0..ymax)
        .map_err(draw_error)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(228, 228, 228))
        .x_labels(0)
        .y_labels(5)
        .label_style(label)
        .y_label_formatter(&|v| fmt_whole(*v))
        .draw()
        .map_err(draw_error)?;
    let vst = style(fs * 0.9, &BLACK, HPos::Center, VPos::Bottom);
    let nst = style(fs * 0.9, &BLACK, HPos::Center, VPos::Top);
    for (k, run) in fig.runs.iter().enumerate() {
        let (x0, x1, v) = (k as f64 + 0.3, k as f64 + 0.7, run.completed as f64);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x0, 0.0), (x1, v)],
                RGBColor(90, 120, 170).filled(),
            )))
            .map_err(draw_error)?;
        let (px, py) = chart.backend_coord(&(k as f64 + 0.5, v));
        draw::text(root, &run.completed.to_string(), (px, py - 3), &vst)?;
        let (_, y0) = chart.backend_coord(&(0.0, 0.0));
        draw::text(
            root,
            run.strategy.as_str(),
            (px, y0 + (0.4 * fs) as i32),
            &nst,
        )?;
    }
    Ok(())
}

/// `pivot figure campaign`: loads the scene, runs its campaign and draws it.
pub fn figure(scene: &std::path::Path, size: (u32, u32)) -> Result<Image, FigureError> {
    let scene = load_scene(scene)?;
    let result = scene.run_campaign(None, &|| {})?;
    render(&CampaignFigure::new(&scene.name, &result), size)
}
