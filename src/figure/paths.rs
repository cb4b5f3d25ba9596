//! `pivot figure paths`: the top view (along the first rotation's axis) of each spacecraft's
//! trajectory with its start (x) and end (o), and of the rotation point's path, start (x) and
//! end (*) (ACC Figure 3). The paths come from the plan's time line: closed form for a fixed point,
//! the integrated samples for the dynamic point.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::colour::categorical;
use super::draw::{self, EqualFrame, LegendItem, Swatch, font_px, style};
use super::error::{FigureError, draw_error, load_scene};
use super::image::Image;
use crate::format::{fmt_kg_sig, fmt_num, fmt_tuple};
use crate::scene::Scene;
use crate::sim::cost::plane_basis;
use crate::sim::model::Model;
use crate::sim::plan::ManeuverPlan;
use crate::sim::timeline::plan_timeline;

pub const DEFAULT_SIZE: (u32, u32) = (680, 640);

/// Samples of the time line along the maneuver.
const SAMPLES: usize = 720;

/// Projected paths of a plan, in the plane coordinates (x, y for an axis along z).
pub struct Paths {
    pub spacecraft: Vec<Vec<[f64; 2]>>,
    pub point: Vec<[f64; 2]>,
    pub labels: (String, String),
    pub fixed_point: bool,
}

/// Samples the plan's time line.
pub fn paths(plan: &ManeuverPlan) -> Paths {
    let axis = plan
        .rotations
        .first()
        .map(|r| r.rotation.axis)
        .unwrap_or_else(nalgebra::Vector3::z_axis);
    let (e1, e2) = plane_basis(&axis);
    let project = |p: &nalgebra::Vector3<f64>| [p.dot(&e1), p.dot(&e2)];
    let labels = if (e1 - nalgebra::Vector3::x()).norm() < 1e-9
        && (e2 - nalgebra::Vector3::y()).norm() < 1e-9
    {
        ("x (m)".to_string(), "y (m)".to_string())
    } else {
        let v = |e: &nalgebra::Vector3<f64>| fmt_tuple(e.as_slice(), 2);
        (
            format!("along e1 = {} (m)", v(&e1)),
            format!("along e2 = {} (m)", v(&e2)),
        )
    };
    let fixed_point = plan.settings.model != Model::AccDynamic;
    let duration = plan.duration();
    let timeline = plan_timeline(plan.clone());
    let mut times: Vec<f64> = (0..=SAMPLES)
        .map(|k| duration * k as f64 / SAMPLES as f64)
        .collect();
    times.extend(plan.rotations.iter().map(|r| r.start_time));
    times.sort_by(f64::total_cmp);
    times.dedup();
    let n = plan.spacecraft.len();
    let mut sc = vec![Vec::with_capacity(times.len()); n];
    let mut point = Vec::with_capacity(times.len());
    for &t in &times {
        let s = timeline.snapshot(t);
        for (i, st) in s.spacecraft.iter().enumerate().take(n) {
            sc[i].push(project(&st.position));
        }
        point.push(project(&s.rotation_point));
    }
    Paths {
        spacecraft: sc,
        point,
        labels,
        fixed_point,
    }
}

pub fn render(scene: &Scene, plan: &ManeuverPlan, size: (u32, u32)) -> Result<Image, FigureError> {
    draw::register_font()?;
    let p = paths(plan);
    let (w, h) = size;
    let fs = font_px(w, 13.0);
    let mut img = Image::new(w, h);
    let names: Vec<String> = plan.spacecraft.iter().map(|s| s.name.clone()).collect();
    let used = plan.cumulative_fuel_used();
    {
        let root = BitMapBackend::with_buffer(&mut img.rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        let items = legend_items(&p, &names, &used);
        let lfs = fs * 0.9;
        let legend_w = w.saturating_sub((1.2 * fs) as u32);
        let legend_h = draw::legend_height(&items, legend_w, lfs) as i32;
        let frame = frame_of(&p, (w, h), fs, legend_h);
        draw::axes(&root, &frame, (w, h), &p.labels.0, &p.labels.1, fs * 0.92)?;
        draw_paths(&root, &frame, &p, &names, fs)?;
        titles(&root, scene, plan, &used, w, fs)?;
        draw::legend(
            &root,
            &items,
            ((0.8 * fs) as i32, h as i32 - legend_h - (0.5 * fs) as i32),
            legend_w,
            lfs,
        )?;
        root.present().map_err(draw_error)?;
    }
    Ok(img)
}

/// One line per spacecraft (its fuel used), the start and end marks, and the rotation point.
fn legend_items(p: &Paths, names: &[String], used: &[f64]) -> Vec<LegendItem> {
    let mut items: Vec<LegendItem> = names
        .iter()
        .enumerate()
        .map(|(i, n)| LegendItem {
            swatch: Swatch::Line(categorical(i)),
            label: format!("{n} (used {} kg)", fmt_kg_sig(used[i], 3)),
        })
        .collect();
    items.push(LegendItem {
        swatch: Swatch::Cross(BLACK, WHITE),
        label: "start".into(),
    });
    items.push(LegendItem {
        swatch: Swatch::Ring(BLACK, WHITE),
        label: "end".into(),
    });
    let (first, last) = (p.point[0], *p.point.last().unwrap_or(&p.point[0]));
    if p.fixed_point {
        items.push(LegendItem {
            swatch: Swatch::Star(POINT, BLACK),
            label: format!("fixed rotation point {} m", fmt_tuple(&first[..2], 1)),
        });
    } else {
        items.push(LegendItem {
            swatch: Swatch::Line(BLACK),
            label: format!(
                "rotation point: x {} → * {} m",
                fmt_tuple(&first[..2], 1),
                fmt_tuple(&last[..2], 1)
            ),
        });
    }
    items
}

/// The plot's frame: every path and the point, 8 % margin, equal scales, room for the legend.
fn frame_of(p: &Paths, (w, h): (u32, u32), fs: f64, legend_h: i32) -> EqualFrame {
    let top = (3.8 * fs) as i32;
    let left = (5.6 * fs) as i32;
    let right = (1.2 * fs) as i32;
    let bottom = (3.0 * fs) as i32 + legend_h + (0.6 * fs) as i32;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for q in p.spacecraft.iter().flatten().chain(&p.point) {
        lo = [lo[0].min(q[0]), lo[1].min(q[1])];
        hi = [hi[0].max(q[0]), hi[1].max(q[1])];
    }
    let m = 0.08 * (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-6);
    EqualFrame::new(
        (
            left,
            top,
            (w as i32 - left - right).max(16),
            (h as i32 - top - bottom).max(16),
        ),
        [lo[0] - m, lo[1] - m],
        [hi[0] + m, hi[1] + m],
    )
}

/// The spacecraft's paths with their start and end marks and names, and the rotation point's.
fn draw_paths(
    root: &draw::Area,
    frame: &EqualFrame,
    p: &Paths,
    names: &[String],
    fs: f64,
) -> Result<(), FigureError> {
    let (first, last) = (p.point[0], *p.point.last().unwrap_or(&p.point[0]));
    let px = |q: &[f64; 2]| frame.to_pxi(*q);
    for (i, path) in p.spacecraft.iter().enumerate() {
        let pts: Vec<(i32, i32)> = path.iter().map(px).collect();
        root.draw(&PathElement::new(pts, categorical(i).stroke_width(2)))
            .map_err(draw_error)?;
    }
    let r = (0.45 * fs).round() as i32;
    if p.fixed_point {
        draw::star(root, px(&first), 1.6 * r as f64, POINT, BLACK)?;
    } else {
        let pts: Vec<(i32, i32)> = p.point.iter().map(px).collect();
        root.draw(&PathElement::new(pts, BLACK.stroke_width(2)))
            .map_err(draw_error)?;
        draw::cross(root, px(&first), r, POINT, BLACK)?;
        draw::star(root, px(&last), 1.6 * r as f64, POINT, BLACK)?;
    }
    let st = style(fs * 0.92, &BLACK, HPos::Left, VPos::Bottom);
    for (i, path) in p.spacecraft.iter().enumerate() {
        let (s, e) = (px(&path[0]), px(path.last().unwrap_or(&path[0])));
        draw::cross(root, s, r, BLACK, WHITE)?;
        draw::ring(root, e, r, BLACK, WHITE)?;
        draw::text_halo(root, &names[i], (s.0 + r + 2, s.1 - r - 1), &st, WHITE)?;
    }
    Ok(())
}

/// The scene's name and the line under it: rotations, duration and fuel used.
fn titles(
    root: &draw::Area,
    scene: &Scene,
    plan: &ManeuverPlan,
    used: &[f64],
    w: u32,
    fs: f64,
) -> Result<(), FigureError> {
    let tst = style(fs * 1.1, &BLACK, HPos::Center, VPos::Center);
    draw::text(
        root,
        &draw::fit(&scene.name, fs * 1.1, w.saturating_sub(8)),
        (w as i32 / 2, (1.1 * fs) as i32),
        &tst,
    )?;
    let total: f64 = used.iter().sum();
    let line2 = format!(
        "Top view of the trajectories: {} rotation{}, {} s, total fuel used {} kg",
        plan.rotations.len(),
        if plan.rotations.len() == 1 { "" } else { "s" },
        fmt_num(plan.duration()),
        fmt_kg_sig(total, 3)
    );
    let st2 = style(fs * 0.92, &BLACK, HPos::Center, VPos::Center);
    draw::text(
        root,
        &draw::fit(&line2, fs * 0.92, w.saturating_sub(8)),
        (w as i32 / 2, (2.6 * fs) as i32),
        &st2,
    )
}

const POINT: RGBColor = RGBColor(235, 35, 35);

/// `pivot figure paths`: loads, plans and renders.
pub fn figure(scene: &std::path::Path, size: (u32, u32)) -> Result<Image, FigureError> {
    let scene = load_scene(scene)?;
    let plan = scene.plan(&mut |_| {})?;
    render(&scene, &plan, size)
}
