//! `pivot figure cost`: J over the plane perpendicular to the rotation axis (JGCD Figure 4), with
//! the regions D_j of the limiting spacecraft (JGCD Figure 5) and the infeasible region.
//!
//! J is evaluated with [`PlanarFormation::cost`] at the centre of every pixel of the plot. J spans
//! orders of magnitude and is negative with the entropy term (its least value is near
//! `-mu ln N`), so a linear colour scale shows nothing but the far field. The map is coloured in
//! bands of equal area instead: the band edges are the quantiles of J over the feasible pixels
//! (1/12, 2/12, ...), each band one colour of viridis (dark: low J), and the band edges are drawn
//! as contour lines. The colour bar is labelled with J - J_min at the band edges, so the spacing
//! of the labels shows how steep J is.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};
use rayon::prelude::*;

use super::colour::{blend, rgb, viridis};
use super::draw::{self, Area, EqualFrame, LegendItem, Swatch, font_px, style};
use super::error::{FigureError, draw_error, load_scene};
use super::image::Image;
use crate::format::{fmt_mu, fmt_num, fmt_tuple};
use crate::scene::Scene;
use crate::sim::cost::{CostSpec, FuelModel, PlanarFormation};
use crate::sim::model::{RotationPointChoice, Spacecraft};
use crate::sim::optimise::scan_box;

/// Number of colour bands (equal areas of the feasible part of the plot).
pub const BANDS: usize = 12;

/// Default image size.
pub const DEFAULT_SIZE: (u32, u32) = (720, 680);

/// Why a point is infeasible.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Infeasible {
    /// t_f < t_f,min at this rotation point (eq. 12 has no root in (0, 1/2]).
    TooShort,
    /// Some spacecraft would need more fuel than it has.
    TankDry,
}

/// What the cost figure of one rotation of a scene shows, in plot coordinates: the coordinates
/// along (e1, e2) of the plane perpendicular to the axis (x and y for an axis along z), in metres.
pub struct CostCase {
    pub scene_name: String,
    pub formation: PlanarFormation,
    pub spec: CostSpec,
    /// Plot coordinates of the plane origin (the formation's centroid): plot = uv + offset.
    pub offset: [f64; 2],
    pub names: Vec<String>,
    /// Spacecraft at the start of the rotation.
    pub spacecraft: Vec<[f64; 2]>,
    /// Centre of inverse fuel mass (eq. 17).
    pub centre: [f64; 2],
    /// The planner's rotation point and J there (None when the scene cannot be planned).
    pub rotation_point: Option<([f64; 2], f64)>,
    /// Whether the rotation point is the planner's optimum (false: given in the scene).
    pub optimised: bool,
    /// Why the scene could not be planned, if it could not.
    pub plan_error: Option<String>,
    pub rotation: usize,
    pub rotations: usize,
    pub angle_deg: f64,
    pub duration: f64,
    pub axis: [f64; 3],
    pub axis_labels: (String, String),
    /// The window to show (before it is widened to equal scales).
    pub lo: [f64; 2],
    pub hi: [f64; 2],
}

impl CostCase {
    pub fn uv(&self, p: [f64; 2]) -> [f64; 2] {
        [p[0] - self.offset[0], p[1] - self.offset[1]]
    }

    /// J, the limiting spacecraft beta (eq. 5) and why J is infinite, at plot coordinates p.
    pub fn evaluate(&self, p: [f64; 2]) -> (f64, usize, Option<Infeasible>) {
        let uv = self.uv(p);
        let f = &self.formation;
        let (mut rho, mut beta, mut burn_sum) = (0.0, 0, 0.0);
        for i in 0..f.len() {
            let d = (f.a[i] - uv[0]).hypot(f.b[i] - uv[1]);
            let r = f.weight[i] * d;
            if r > rho {
                rho = r;
                beta = i;
            }
            burn_sum += f.burn[i] * d;
        }
        let j = f.cost(uv, &self.spec);
        let why = if j.is_finite() {
            None
        } else if self.spec.model.scale(rho, burn_sum).is_none() {
            Some(Infeasible::TooShort)
        } else {
            Some(Infeasible::TankDry)
        };
        (j, beta, why)
    }
}

fn axis_labels(f: &PlanarFormation) -> (String, String) {
    let near = |v: &nalgebra::Vector3<f64>, w: nalgebra::Vector3<f64>| (v - w).norm() < 1e-9;
    if near(&f.e1, nalgebra::Vector3::x()) && near(&f.e2, nalgebra::Vector3::y()) {
        ("x (m)".into(), "y (m)".into())
    } else {
        let v = |e: &nalgebra::Vector3<f64>| fmt_tuple(e.as_slice(), 2);
        (
            format!("along e1 = {} (m)", v(&f.e1)),
            format!("along e2 = {} (m)", v(&f.e2)),
        )
    }
}

/// The cost case of rotation `rotation` (1-based) of a scene: the formation as it is when that
/// rotation starts (planned through the ones before).
pub fn cost_case(scene: &Scene, rotation: usize) -> Result<CostCase, FigureError> {
    let n = scene.rotations.len();
    if rotation == 0 || rotation > n {
        return Err(FigureError::NoSuchRotation {
            rotation,
            file: scene.file.clone(),
            count: n,
        });
    }
    let plan = scene.plan(&mut |_| {});
    let (spacecraft, planned, plan_error): (Vec<Spacecraft>, _, _) = match &plan {
        Ok(p) => {
            let r = &p.rotations[rotation - 1];
            (p.formation_at(r), Some((r.rotation_point, r.cost)), None)
        }
        // Rotation 1 starts from the scene as written: show why nothing can be planned.
        Err(e) if rotation == 1 => (scene.spacecraft.to_vec(), None, Some(e.to_string())),
        Err(e) => return Err(FigureError::Scene(e.clone())),
    };
    let rot = &scene.rotations[rotation - 1];
    let formation = PlanarFormation::new(&spacecraft, &rot.axis);
    let spec = CostSpec {
        model: crate::sim::plan::fuel_model(&scene.plan, rot),
        cost: scene.plan.cost,
        mu: scene.plan.mu,
    };
    let offset = [
        formation.origin.dot(&formation.e1),
        formation.origin.dot(&formation.e2),
    ];
    let plot = |uv: [f64; 2]| [uv[0] + offset[0], uv[1] + offset[1]];
    let sc: Vec<[f64; 2]> = (0..formation.len())
        .map(|i| plot([formation.a[i], formation.b[i]]))
        .collect();
    let rotation_point = planned.map(|(p, j)| (plot(formation.coordinates(&p)), j));
    // The spacecraft with a margin of 15 % of the formation's extent (the optimiser's scan box
    // has 25 %: the feasible region rarely reaches that far).
    let (lo, hi) = scan_box(&formation.a, &formation.b);
    let shrink = (0.25 - 0.15) / 1.5 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let mut lo = plot([lo[0] + shrink, lo[1] + shrink]);
    let mut hi = plot([hi[0] - shrink, hi[1] - shrink]);
    // Keep the rotation point in view (a given point may lie outside the formation).
    if let Some((p, _)) = rotation_point {
        let m = 0.05 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
        lo = [lo[0].min(p[0] - m), lo[1].min(p[1] - m)];
        hi = [hi[0].max(p[0] + m), hi[1].max(p[1] + m)];
    }
    let axis_labels = axis_labels(&formation);
    Ok(CostCase {
        scene_name: scene.name.clone(),
        centre: plot(formation.centre_of_inverse_fuel_mass()),
        names: scene.spacecraft.iter().map(|s| s.name.clone()).collect(),
        spacecraft: sc,
        rotation_point,
        optimised: matches!(scene.plan.rotation_point, RotationPointChoice::Optimal),
        plan_error,
        rotation,
        rotations: n,
        angle_deg: rot.angle.to_degrees(),
        duration: rot.duration,
        axis: [rot.axis.x, rot.axis.y, rot.axis.z],
        axis_labels,
        formation,
        spec,
        offset,
        lo,
        hi,
    })
}

/// J on the pixels of a frame.
pub struct CostMap {
    pub frame: EqualFrame,
    pub width: usize,
    pub height: usize,
    /// Row-major, row 0 at the top; +infinity where infeasible.
    pub values: Vec<f64>,
    pub limiting: Vec<usize>,
    pub infeasible: Vec<Option<Infeasible>>,
}

impl CostMap {
    pub fn new(case: &CostCase, frame: EqualFrame) -> Self {
        let (w, h) = (frame.width.max(1) as usize, frame.height.max(1) as usize);
        let cells: Vec<(f64, usize, Option<Infeasible>)> = (0..h)
            .into_par_iter()
            .flat_map_iter(|j| (0..w).map(move |i| case.evaluate(frame.centre(i, j))))
            .collect();
        CostMap {
            frame,
            width: w,
            height: h,
            values: cells.iter().map(|c| c.0).collect(),
            limiting: cells.iter().map(|c| c.1).collect(),
            infeasible: cells.iter().map(|c| c.2).collect(),
        }
    }

    /// The pixel (column, row) of least J, if any is feasible.
    pub fn argmin(&self) -> Option<(usize, usize)> {
        let (k, v) = self
            .values
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))?;
        v.is_finite().then_some((k % self.width, k / self.width))
    }

    /// The band edges: J at the quantiles 0, 1/BANDS, ..., 1 of the feasible pixels.
    pub fn levels(&self) -> Vec<f64> {
        let mut v: Vec<f64> = self
            .values
            .iter()
            .copied()
            .filter(|x| x.is_finite())
            .collect();
        if v.is_empty() {
            return Vec::new();
        }
        v.sort_by(f64::total_cmp);
        (0..=BANDS)
            .map(|k| v[((k as f64 / BANDS as f64) * (v.len() - 1) as f64).round() as usize])
            .collect()
    }
}

fn band(levels: &[f64], v: f64) -> usize {
    // Interior edges only: 0..BANDS-1.
    let interior = &levels[1..levels.len() - 1];
    interior.partition_point(|&l| l <= v).min(BANDS - 1)
}

const TOO_SHORT_BG: [u8; 3] = [200, 200, 200];
const TOO_SHORT_FG: [u8; 3] = [140, 140, 140];
const DRY_BG: [u8; 3] = [236, 214, 210];
const DRY_FG: [u8; 3] = [170, 70, 60];
const OPTIMUM: RGBColor = RGBColor(235, 35, 35);

/// Renders the cost figure of `case` at `size`; also returns the map it drew.
pub fn render(case: &CostCase, size: (u32, u32)) -> Result<(Image, CostMap), FigureError> {
    draw::register_font()?;
    let (w, h) = size;
    let fs = font_px(w, 13.0);
    let mut img = Image::new(w, h);
    let map;
    {
        let root = BitMapBackend::with_buffer(&mut img.rgb, (w, h)).into_drawing_area();
        let legend_items = legend_items(case);
        let top = (4.3 * fs) as i32;
        let left = (5.6 * fs) as i32;
        let cfs = fs * 0.85;
        let right = (1.0 * fs + 1.3 * fs + 8.0 + 3.6 * cfs) as i32
            + draw::text_width("-9.99e-99", cfs) as i32;
        let legend_w = w.saturating_sub((1.0 * fs) as u32);
        let legend_h = draw::legend_height(&legend_items, legend_w, fs * 0.92) as i32;
        let bottom = (3.0 * fs) as i32 + legend_h + (0.6 * fs) as i32;
        let rect = (
            left,
            top,
            (w as i32 - left - right).max(16),
            (h as i32 - top - bottom).max(16),
        );
        let frame = EqualFrame::new(rect, case.lo, case.hi);
        map = CostMap::new(case, frame);
        let levels = map.levels();
        heat_map(&root, &map, &levels)?;
        draw::axes(
            &root,
            &frame,
            (w, h),
            &case.axis_labels.0,
            &case.axis_labels.1,
            fs * 0.92,
        )?;
        region_labels(&root, &map, case, fs * 0.85)?;
        markers(&root, &frame, case, fs)?;
        colour_bar(&root, &frame, &levels, fs * 0.85)?;
        title(&root, case, w, fs)?;
        draw::legend(
            &root,
            &legend_items,
            ((0.6 * fs) as i32, h as i32 - legend_h - (0.5 * fs) as i32),
            legend_w,
            fs * 0.92,
        )?;
        root.present().map_err(draw_error)?;
    }
    Ok((img, map))
}

fn heat_map(root: &Area, map: &CostMap, levels: &[f64]) -> Result<(), FigureError> {
    let (w, h) = (map.width, map.height);
    let bands: Vec<Option<usize>> = map
        .values
        .iter()
        .map(|&v| (v.is_finite() && !levels.is_empty()).then(|| band(levels, v)))
        .collect();
    let at = |i: usize, j: usize| j * w + i;
    for j in 0..h {
        for i in 0..w {
            let k = at(i, j);
            let (px, py) = (map.frame.left + i as i32, map.frame.top + j as i32);
            let mut c = match (bands[k], map.infeasible[k]) {
                (Some(b), _) => viridis((b as f64 + 0.5) / BANDS as f64),
                (None, Some(Infeasible::TankDry)) => {
                    if draw::hatch_on(px, py, -1, 8) {
                        DRY_FG
                    } else {
                        DRY_BG
                    }
                }
                (None, _) => {
                    if draw::hatch_on(px, py, 1, 8) {
                        TOO_SHORT_FG
                    } else {
                        TOO_SHORT_BG
                    }
                }
            };
            let right = (i + 1 < w).then(|| at(i + 1, j));
            let below = (j + 1 < h).then(|| at(i, j + 1));
            let neighbours = [right, below];
            // Contour lines at the band edges; a solid edge around the infeasible region.
            let edge_of = |n: usize| bands[n] != bands[k];
            if neighbours.iter().flatten().any(|&n| edge_of(n)) {
                let feasible_edge = neighbours
                    .iter()
                    .flatten()
                    .any(|&n| bands[n].is_none() != bands[k].is_none());
                c = if feasible_edge {
                    [20, 20, 20]
                } else {
                    blend([15, 15, 15], c, 0.45)
                };
            }
            // Boundaries of the regions D_j: white dashes on dark gaps.
            let d_edge = |n: usize| map.limiting[n] != map.limiting[k];
            let left_n = (i > 0).then(|| at(i - 1, j));
            if [right, below, left_n].iter().flatten().any(|&n| d_edge(n)) {
                c = if (i / 5 + j / 5) % 2 == 0 {
                    [255, 255, 255]
                } else {
                    [30, 30, 30]
                };
            }
            root.draw_pixel((px, py), &rgb(c)).map_err(draw_error)?;
        }
    }
    Ok(())
}

/// "D1".."DN" inside each region D_j, and the reason inside each infeasible region, where there
/// is room.
fn region_labels(root: &Area, map: &CostMap, case: &CostCase, fs: f64) -> Result<(), FigureError> {
    let (w, h) = (map.width, map.height);
    let st = style(fs, &BLACK, HPos::Center, VPos::Center);
    // Boxes already taken (x0, y0, x1, y1): the spacecraft, their names, the rotation point.
    let mut taken: Vec<(f64, f64, f64, f64)> = case
        .spacecraft
        .iter()
        .zip(&case.names)
        .map(|(p, n)| {
            let q = map.frame.to_px(*p);
            let tw = draw::text_width(n, fs) as f64;
            (q.0 - fs, q.1 - 2.0 * fs, q.0 + fs + tw, q.1 + fs)
        })
        .chain(case.rotation_point.map(|(p, _)| {
            let q = map.frame.to_px(p);
            (q.0 - fs, q.1 - fs, q.0 + fs, q.1 + fs)
        }))
        .collect();
    let mut place = |text: &str, at: (i32, i32)| -> Option<(i32, i32)> {
        let half = (0.5 * draw::text_width(text, fs) as f64 + 2.0, 0.75 * fs);
        for dy in [0.0, 1.8, -1.8, 3.6, -3.6] {
            let c = (at.0 as f64, at.1 as f64 + dy * fs);
            let b = (c.0 - half.0, c.1 - half.1, c.0 + half.0, c.1 + half.1);
            let inside = b.0 >= map.frame.left as f64
                && b.2 <= (map.frame.left + map.frame.width) as f64
                && b.1 >= map.frame.top as f64
                && b.3 <= (map.frame.top + map.frame.height) as f64;
            let free = taken
                .iter()
                .all(|t| b.2 < t.0 || b.0 > t.2 || b.3 < t.1 || b.1 > t.3);
            if inside && free {
                taken.push(b);
                return Some((c.0 as i32, c.1 as i32));
            }
        }
        None
    };
    for (why, text) in [
        (Infeasible::TooShort, "infeasible: t_f < t_f,min"),
        (Infeasible::TankDry, "infeasible: a tank runs dry"),
    ] {
        let mask: Vec<bool> = map.infeasible.iter().map(|&x| x == Some(why)).collect();
        if let Some(((i, k), depth)) = draw::deepest(&mask, w, h) {
            let tw = draw::text_width(text, fs) as f64;
            if depth > 1.2 * fs && 2.0 * depth > 0.6 * tw {
                let at = (map.frame.left + i as i32, map.frame.top + k as i32);
                if let Some(at) = place(text, at) {
                    draw::text_halo(root, text, at, &st, WHITE)?;
                }
            }
        }
    }
    for j in 0..case.formation.len() {
        let mask: Vec<bool> = map.limiting.iter().map(|&b| b == j).collect();
        if let Some(((i, k), depth)) = draw::deepest(&mask, w, h)
            && depth > 1.6 * fs
        {
            let at = (map.frame.left + i as i32, map.frame.top + k as i32);
            let label = format!("D{}", j + 1);
            if let Some(at) = place(&label, at) {
                draw::text_halo(root, &label, at, &st, WHITE)?;
            }
        }
    }
    Ok(())
}

fn markers(root: &Area, frame: &EqualFrame, case: &CostCase, fs: f64) -> Result<(), FigureError> {
    let r = (0.45 * fs).round() as i32;
    let st = style(fs * 0.92, &BLACK, HPos::Left, VPos::Bottom);
    if frame.contains_px(frame.to_pxi(case.centre)) {
        draw::ring(root, frame.to_pxi(case.centre), r + 1, WHITE, BLACK)?;
    }
    for (p, name) in case.spacecraft.iter().zip(&case.names) {
        let at = frame.to_pxi(*p);
        draw::cross(root, at, r, WHITE, BLACK)?;
        draw::text_halo(root, name, (at.0 + r + 2, at.1 - r - 1), &st, WHITE)?;
    }
    if let Some((p, _)) = case.rotation_point {
        draw::star(root, frame.to_pxi(p), 1.5 * r as f64 + 1.0, OPTIMUM, BLACK)?;
    }
    Ok(())
}

fn colour_bar(root: &Area, frame: &EqualFrame, levels: &[f64], fs: f64) -> Result<(), FigureError> {
    if levels.is_empty() {
        return Ok(());
    }
    let x0 = frame.left + frame.width + (1.0 * fs) as i32;
    let bw = (1.3 * fs) as i32;
    let (top, hgt) = (frame.top, frame.height);
    let j_min = levels[0];
    for b in 0..BANDS {
        let y1 = top + hgt - (b as f64 * hgt as f64 / BANDS as f64).round() as i32;
        let y0 = top + hgt - ((b + 1) as f64 * hgt as f64 / BANDS as f64).round() as i32;
        root.draw(&Rectangle::new(
            [(x0, y0), (x0 + bw, y1)],
            rgb(viridis((b as f64 + 0.5) / BANDS as f64)).filled(),
        ))
        .map_err(draw_error)?;
    }
    root.draw(&Rectangle::new(
        [(x0, top), (x0 + bw, top + hgt)],
        BLACK.stroke_width(1),
    ))
    .map_err(draw_error)?;
    // Label every edge when there is room, else every other one.
    let step = if hgt as f64 / BANDS as f64 >= 1.5 * fs {
        1
    } else {
        2
    };
    let st = style(fs, &BLACK, HPos::Left, VPos::Center);
    for (k, l) in levels.iter().enumerate() {
        if k % step != 0 && k != BANDS {
            continue;
        }
        let y = top + hgt - (k as f64 * hgt as f64 / BANDS as f64).round() as i32;
        root.draw(&PathElement::new(
            vec![(x0 + bw, y), (x0 + bw + 4, y)],
            BLACK.stroke_width(1),
        ))
        .map_err(draw_error)?;
        draw::text(root, &fmt_num(l - j_min), (x0 + bw + 6, y), &st)?;
    }
    let widest = levels
        .iter()
        .map(|l| draw::text_width(&fmt_num(l - j_min), fs))
        .max()
        .unwrap_or(0) as i32;
    let title = format!("J − J_min   (J_min = {})", fmt_num(j_min));
    let tst = style(fs, &BLACK, HPos::Center, VPos::Center).up();
    let xt = x0 + bw + 8 + widest + (1.1 * fs) as i32;
    draw::text(root, &title, (xt, top + hgt / 2), &tst)?;
    let sub = "colour bands of equal area (quantiles of J)";
    draw::text(root, sub, (xt + (1.35 * fs) as i32, top + hgt / 2), &tst)?;
    Ok(())
}

fn title(root: &Area, case: &CostCase, w: u32, fs: f64) -> Result<(), FigureError> {
    let cx = w as i32 / 2;
    let st = style(fs * 1.1, &BLACK, HPos::Center, VPos::Center);
    draw::text(
        root,
        &draw::fit(&case.scene_name, fs * 1.1, w.saturating_sub(8)),
        (cx, (1.1 * fs) as i32),
        &st,
    )?;
    let axis = if case.axis == [0.0, 0.0, 1.0] {
        "z".to_string()
    } else {
        fmt_tuple(&case.axis, 2)
    };
    let tf = match case.spec.model {
        FuelModel::AccTradeOff { lambda, .. } => {
            format!("t_f free (J2 = F + λ t_f, λ = {})", fmt_num(lambda))
        }
        _ => format!("t_f = {} s", fmt_num(case.duration)),
    };
    let line2 = format!(
        "J over the plane normal to the axis: μ = {}, rotation {} of {}: {}° about {}, {tf}",
        fmt_mu(case.spec.mu),
        case.rotation,
        case.rotations,
        fmt_num(case.angle_deg),
        axis,
    );
    let st2 = style(fs * 0.92, &BLACK, HPos::Center, VPos::Center);
    draw::text(
        root,
        &draw::fit(&line2, fs * 0.92, w.saturating_sub(8)),
        (cx, (2.6 * fs) as i32),
        &st2,
    )?;
    if let Some(e) = &case.plan_error {
        let st3 = style(fs * 0.8, &RGBColor(170, 20, 20), HPos::Center, VPos::Center);
        let short = draw::fit(e, fs * 0.8, w.saturating_sub((1.0 * fs) as u32));
        draw::text(root, &short, (cx, (3.7 * fs) as i32), &st3)?;
    }
    Ok(())
}

fn legend_items(case: &CostCase) -> Vec<LegendItem> {
    let mut items = vec![
        LegendItem {
            swatch: Swatch::Cross(WHITE, BLACK),
            label: "spacecraft".into(),
        },
        LegendItem {
            swatch: Swatch::Ring(WHITE, BLACK),
            label: "O: centre of inverse fuel mass (eq. 17)".into(),
        },
    ];
    if let Some((p, j)) = case.rotation_point {
        let what = if case.optimised {
            "optimum"
        } else {
            "rotation point (given)"
        };
        items.push(LegendItem {
            swatch: Swatch::Star(OPTIMUM, BLACK),
            label: format!("{what} {} m, J = {}", fmt_tuple(&p[..2], 1), fmt_num(j)),
        });
    }
    items.push(LegendItem {
        swatch: Swatch::Dashed(WHITE, RGBColor(30, 30, 30)),
        label: "boundaries of the regions D_j (eq. 5)".into(),
    });
    items.push(LegendItem {
        swatch: Swatch::Hatch(rgb(TOO_SHORT_BG), rgb(TOO_SHORT_FG), 1),
        label: "infeasible: t_f < t_f,min".into(),
    });
    items.push(LegendItem {
        swatch: Swatch::Hatch(rgb(DRY_BG), rgb(DRY_FG), -1),
        label: "infeasible: a tank runs dry".into(),
    });
    items
}

/// `pivot figure cost`: loads, plans and renders.
pub fn figure(
    scene: &std::path::Path,
    rotation: usize,
    size: (u32, u32),
) -> Result<Image, FigureError> {
    let scene = load_scene(scene)?;
    let case = cost_case(&scene, rotation)?;
    Ok(render(&case, size)?.0)
}
