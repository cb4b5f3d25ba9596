//! `pivot figure montecarlo` of a `[campaign]` scene: the runs fly the whole campaign
//! (docs/montecarlo.md, "Campaigns under dispersions"), so the figure draws what that computes,
//! each strategy's lifetime in retargets as a histogram and each spacecraft's fuel over the
//! campaign as box plots, one colour per strategy.

use std::sync::atomic::AtomicBool;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::chart::{Chart, chart, draw_box, page, sorted, span};
use crate::figure::colour::{blend, categorical, rgb};
use crate::figure::draw::{self, LegendItem, Swatch, style};
use crate::figure::error::{FigureError, draw_error};
use crate::figure::image::Image;
use crate::format::fmt_num;
use crate::scene::Scene;
use crate::sim::campaign::Strategy;
use crate::sim::montecarlo::campaign::{
    CampaignFlights, Lifetime, LifetimeSummary, fly_campaign_nominal, fly_campaign_runs,
};

/// One strategy's runs: its lifetimes and the campaign flown with no error.
pub struct StrategyLives {
    pub strategy: Strategy,
    /// Index of the categorical palette, the one `--compare` gives this choice.
    pub colour: usize,
    /// The planner's (open-loop) lifetime: the length of the list, where runs are censored.
    pub nominal_lifetime: usize,
    /// The nominal campaign flown in closed loop with no error.
    pub nominal: Lifetime,
    /// One per run, in run order.
    pub runs: Vec<Lifetime>,
}

impl StrategyLives {
    /// The statistics `pivot montecarlo` prints for this strategy.
    pub fn summary(&self) -> LifetimeSummary {
        let records: Vec<_> = self
            .runs
            .iter()
            .enumerate()
            .map(|(k, l)| crate::sim::montecarlo::campaign::CampaignRun {
                run: k as u64,
                strategies: vec![l.clone()],
            })
            .collect();
        let n = self.nominal.fuel_used.len();
        LifetimeSummary::of(&records, (0, self.nominal_lifetime, None), n)
    }

    /// Lifetimes of the runs, in run order.
    pub fn lifetimes(&self) -> Vec<usize> {
        self.runs.iter().map(|l| l.completed).collect()
    }
}

pub struct CampaignMcFigure {
    pub title: String,
    pub names: Vec<String>,
    pub strategies: Vec<StrategyLives>,
}

/// The colour `--compare` gives the rotation-point choice of the same name.
fn colour_of(s: Strategy) -> usize {
    match s {
        Strategy::Centroid => 1,
        Strategy::MinFuel => 2,
        Strategy::Equalised => 3,
        Strategy::Dynamic => 4,
    }
}

/// Plans the campaign once and flies `runs` runs of it (default: the scene's), as
/// `pivot montecarlo` does.
pub fn flights(scene: &Scene, runs: Option<u64>) -> Result<CampaignMcFigure, FigureError> {
    let mut spec = scene.montecarlo;
    spec.runs = runs.unwrap_or(spec.runs);
    let result = scene.run_campaign(None, &|| {})?;
    let flights = CampaignFlights::new(&result, &scene.plan);
    let options = scene.simulation_options();
    let never = AtomicBool::new(false);
    let records = fly_campaign_runs(&flights, &options, &spec, 0..spec.runs, &never, &|| {});
    let nominal = fly_campaign_nominal(&flights, &options, spec.dynamics);
    let strategies = flights
        .flights
        .iter()
        .enumerate()
        .map(|(k, f)| StrategyLives {
            strategy: f.strategy,
            colour: colour_of(f.strategy),
            nominal_lifetime: f.nominal_lifetime,
            nominal: nominal.strategies[k].clone(),
            runs: records.iter().map(|r| r.strategies[k].clone()).collect(),
        })
        .collect();
    Ok(CampaignMcFigure {
        title: format!(
            "{}: campaign Monte Carlo, {} runs, seed {}",
            scene.name, spec.runs, spec.seed
        ),
        names: scene.spacecraft.iter().map(|s| s.name.clone()).collect(),
        strategies,
    })
}

/// Runs of each lifetime from 0 to `cap`; the last counts the censored runs (those that flew the
/// whole list).
fn lifetime_counts(s: &StrategyLives) -> Vec<usize> {
    let mut counts = vec![0; s.nominal_lifetime + 1];
    for l in &s.runs {
        counts[l.completed.min(s.nominal_lifetime)] += 1;
    }
    counts
}

/// The chart of the lifetimes: integers on x, each labelled.
fn lifetime_chart<'a, 'b>(
    area: &'a draw::Area<'b>,
    x: (f64, f64),
    top: f64,
    fs: f64,
) -> Result<Chart<'a, 'b>, FigureError> {
    let label = TextStyle::from((draw::FONT, fs * 0.85).into_font()).color(&BLACK);
    let mut c = ChartBuilder::on(area)
        .margin((0.8 * fs) as i32)
        .x_label_area_size((2.6 * fs) as i32)
        .y_label_area_size((4.6 * fs) as i32)
        .build_cartesian_2d(x.0..x.1, 0.0..top)
        .map_err(draw_error)?;
    let integer = |v: &f64| match (v - v.round()).abs() < 1e-6 {
        true => format!("{}", v.round() as i64),
        false => String::new(),
    };
    c.configure_mesh()
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(230, 230, 230))
        .x_labels(((x.1 - x.0).round() as usize + 1).min(16))
        .y_labels(5)
        .x_desc("lifetime (retargets completed)")
        .y_desc("runs")
        .label_style(label.clone())
        .axis_desc_style(label)
        .x_label_formatter(&integer)
        .y_label_formatter(&|v| fmt_num(*v))
        .draw()
        .map_err(draw_error)?;
    Ok(c)
}

/// Text at a data point of `c`, `dy` pixels below it (negative: above).
fn label_at(
    area: &draw::Area,
    c: &Chart,
    at: (f64, f64),
    dy: i32,
    (s, st): (&str, &draw::Txt),
) -> Result<(), FigureError> {
    // backend_coord is in the image's pixels, the text in the panel's.
    let (px, py) = c.backend_coord(&at);
    let (bx, by) = area.get_base_pixel();
    draw::text(area, s, (px - bx, py - by + dy), st)
}

/// Text to write over a point of the chart.
type Label = ((f64, f64), String);

/// Strategy `k`'s bars (the slice `k` of each lifetime's slot, `slice` wide); the censored one
/// (at the cap) solid with a black outline. Returns where its label goes and the label.
fn bars(
    c: &mut Chart,
    s: &StrategyLives,
    (k, slice): (usize, f64),
) -> Result<Option<Label>, FigureError> {
    let colour = categorical(s.colour);
    let fill = rgb(blend([colour.0, colour.1, colour.2], [255, 255, 255], 0.6));
    let mut label = None;
    let counts = lifetime_counts(s);
    for (b, &n) in counts.iter().enumerate().filter(|(_, n)| **n > 0) {
        let x0 = b as f64 - 0.4 + k as f64 * slice;
        let bar = [(x0, 0.0), (x0 + slice, n as f64)];
        let censored = b == s.nominal_lifetime;
        let f = if censored { colour } else { fill };
        c.draw_series([Rectangle::new(bar, f.filled())])
            .map_err(draw_error)?;
        if censored {
            c.draw_series([Rectangle::new(bar, BLACK.stroke_width(1))])
                .map_err(draw_error)?;
            label = Some(((x0 + 0.5 * slice, n as f64), format!("≥{b}")));
        }
    }
    Ok(label)
}

/// Per lifetime, one bar per strategy side by side, the censored ones labelled "≥ N"; each
/// strategy's nominal closed-loop lifetime a dashed black line through its slot.
fn lifetime_panel(area: &draw::Area, fig: &CampaignMcFigure, fs: f64) -> Result<(), FigureError> {
    let lows = fig.strategies.iter().flat_map(|s| {
        let nominal = std::iter::once(s.nominal.completed);
        s.runs.iter().map(|l| l.completed).chain(nominal)
    });
    let lo = lows.min().unwrap_or(0);
    let hi = fig.strategies.iter().map(|s| s.nominal_lifetime).max();
    let hi = hi.unwrap_or(0).max(lo);
    let most = fig.strategies.iter().flat_map(lifetime_counts).max();
    let top = most.unwrap_or(1).max(1) as f64 * 1.2;
    let mut c = lifetime_chart(area, (lo as f64 - 0.6, hi as f64 + 0.6), top, fs)?;
    let slice = 0.8 / fig.strategies.len().max(1) as f64;
    let mut labels = Vec::new();
    for (k, s) in fig.strategies.iter().enumerate() {
        labels.extend(bars(&mut c, s, (k, slice))?);
    }
    let (bx, by) = area.get_base_pixel();
    let px = |p: (f64, f64)| {
        let (x, y) = c.backend_coord(&p);
        ((x - bx) as f64, (y - by) as f64)
    };
    for (k, s) in fig.strategies.iter().enumerate() {
        let xn = s.nominal.completed as f64 - 0.4 + (k as f64 + 0.5) * slice;
        let line = [px((xn, 0.0)), px((xn, top))];
        draw::dashed(area, &line, 6.0, 4.0, BLACK.stroke_width(2))?;
    }
    // Drawn last, on white, so that no nominal line crosses them out.
    let st = style(fs * 0.9, &BLACK, HPos::Center, VPos::Bottom);
    for (at, text) in labels {
        let (x, y) = px(at);
        let (x, y) = (x as i32, y as i32 - 2);
        let half = draw::text_width(&text, fs * 0.9) as i32 / 2 + 2;
        let back = [(x - half, y - (1.1 * fs) as i32), (x + half, y)];
        area.draw(&Rectangle::new(back, WHITE.filled()))
            .map_err(draw_error)?;
        draw::text(area, &text, (x, y), &st)?;
    }
    Ok(())
}

/// Per spacecraft, one box per strategy of its fuel over the whole campaign (the failed retarget
/// included), the nominal closed-loop campaign's as a black line over the strategy's box.
fn fuel_panel(area: &draw::Area, fig: &CampaignMcFigure, fs: f64) -> Result<(), FigureError> {
    let n = fig.names.len();
    let all = fig.strategies.iter().flat_map(|s| {
        let nominal = s.nominal.fuel_used.iter();
        s.runs
            .iter()
            .flat_map(|l| l.fuel_used.iter())
            .chain(nominal)
    });
    let y = span(all.copied());
    let mut c = chart(
        area,
        (0.0, n as f64),
        y,
        ("", "fuel used over the campaign (kg)"),
        fs,
    )?;
    let slot = 0.8 / fig.strategies.len().max(1) as f64;
    for (k, s) in fig.strategies.iter().enumerate() {
        let colour = categorical(s.colour);
        for i in 0..n {
            let v = sorted(s.runs.iter().map(|l| l.fuel_used[i]).collect());
            let x0 = i as f64 + 0.1 + k as f64 * slot;
            draw_box(&mut c, &v, (x0, 0.8 * slot), colour)?;
            let f = s.nominal.fuel_used[i];
            c.draw_series([PathElement::new(
                vec![(x0 - 0.05 * slot, f), (x0 + 0.85 * slot, f)],
                BLACK.stroke_width(1),
            )])
            .map_err(draw_error)?;
        }
    }
    let st = style(fs * 0.9, &BLACK, HPos::Center, VPos::Top);
    for (i, name) in fig.names.iter().enumerate() {
        label_at(
            area,
            &c,
            (i as f64 + 0.5, y.0),
            (0.4 * fs) as i32,
            (name, &st),
        )?;
    }
    Ok(())
}

/// Each strategy's colour with its runs, nominal lifetimes, p5/p50 and censored runs; then what
/// the marks mean.
fn legend_items(fig: &CampaignMcFigure) -> Vec<LegendItem> {
    let mut items: Vec<LegendItem> = fig
        .strategies
        .iter()
        .map(|s| {
            let sum = s.summary();
            let (p5, p50) = sum.lifetime.map_or((0.0, 0.0), |l| (l.p5, l.p50));
            LegendItem {
                swatch: Swatch::Filled(categorical(s.colour)),
                label: format!(
                    "{}: {} runs, p5 {} p50 {}, nominal {} (planner {}), {} censored at ≥{}",
                    s.strategy,
                    sum.runs,
                    fmt_num(p5),
                    fmt_num(p50),
                    s.nominal.completed,
                    s.nominal_lifetime,
                    sum.censored,
                    s.nominal_lifetime
                ),
            }
        })
        .collect();
    items.push(LegendItem {
        swatch: Swatch::Dashed(BLACK, WHITE),
        label: "nominal: the campaign flown in closed loop with no error".into(),
    });
    items.push(LegendItem {
        swatch: Swatch::Filled(RGBColor(90, 90, 90)),
        label: "solid outlined bar: censored (flew the whole nominal list; lifetime ≥ N)".into(),
    });
    items.push(LegendItem {
        swatch: Swatch::Filled(RGBColor(160, 160, 160)),
        label: "boxes: p25 to p75, median; whiskers p5 to p95".into(),
    });
    items
}

pub fn render(fig: &CampaignMcFigure, size: (u32, u32)) -> Result<Image, FigureError> {
    page(&fig.title, &legend_items(fig), size, |body, fs| {
        let (left, right) = body.split_horizontally(body.dim_in_pixel().0 * 11 / 20);
        lifetime_panel(&left, fig, fs)?;
        fuel_panel(&right, fig, fs)
    })
}
