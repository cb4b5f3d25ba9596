//! `pivot figure fuel`: fuel left (or used) per spacecraft after the maneuver, several cases side
//! by side (JGCD Figure 6, ACC Figures 2 and 4), with the totals in the legend.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

use super::colour::categorical;
use super::draw::{self, LegendItem, Swatch, font_px, style};
use super::error::{FigureError, draw_error, load_scene};
use super::image::Image;
use crate::format::{fmt_kg_sig, fmt_mu, fmt_num};
use crate::scene::Scene;
use crate::sim::model::UnknownName;

pub const DEFAULT_SIZE: (u32, u32) = (720, 500);

/// What the bars show.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// f(t_f): the fuel left after the maneuver (ACC Figures 2 and 4).
    Left,
    /// f(t_0) - f(t_f): the fuel used (JGCD Figure 6, whose amounts are tiny beside 1 kg).
    Used,
}

crate::sim::model::named_choice!(Quantity {
    Left => "left",
    Used => "used",
});

/// One case: the fuel of each spacecraft before and after a planned scene.
#[derive(Clone, Debug)]
pub struct FuelCase {
    pub label: String,
    pub scene_name: String,
    pub mu: f64,
    pub names: Vec<String>,
    pub initial: Vec<f64>,
    pub fin: Vec<f64>,
}

impl FuelCase {
    pub fn used(&self) -> Vec<f64> {
        self.initial
            .iter()
            .zip(&self.fin)
            .map(|(a, b)| a - b)
            .collect()
    }
}

/// Plans each scene (for each mu of `mus`, or with its own mu when `mus` is empty).
pub fn cases(scenes: &[Scene], mus: &[f64]) -> Result<Vec<FuelCase>, FigureError> {
    let mut out = Vec::new();
    for scene in scenes {
        let variants: Vec<Scene> = if mus.is_empty() {
            vec![scene.clone()]
        } else {
            mus.iter()
                .map(|&mu| {
                    let mut s = scene.clone();
                    s.plan.mu = mu;
                    s
                })
                .collect()
        };
        for s in variants {
            let plan = s.plan(&mut |_| {})?;
            let (Some(first), Some(last)) = (plan.rotations.first(), plan.rotations.last()) else {
                return Err(FigureError::Input(format!("{}: no rotation", s.file)));
            };
            out.push(FuelCase {
                label: String::new(),
                scene_name: s.name.clone(),
                mu: s.plan.mu,
                names: s.spacecraft.iter().map(|x| x.name.clone()).collect(),
                initial: first.fuel_initial.clone(),
                fin: last.fuel_final.clone(),
            });
        }
    }
    label_cases(&mut out);
    Ok(out)
}

/// The longest common prefix of the names, cut back to a word and stripped of ",:(= ".
fn common_prefix(names: &[&str]) -> String {
    let Some(first) = names.first() else {
        return String::new();
    };
    let mut n = first.len();
    for s in &names[1..] {
        n = n.min(
            first
                .char_indices()
                .zip(s.chars())
                .take_while(|((_, a), b)| a == b)
                .map(|((i, a), _)| i + a.len_utf8())
                .last()
                .unwrap_or(0),
        );
    }
    let mut p = &first[..n];
    if names.len() > 1 && n < first.len() {
        // Cut back to the last word boundary.
        p = p.rfind(' ').map(|i| &p[..i]).unwrap_or("");
    }
    let p = p.trim_end_matches([',', ':', '(', '=', ' ']);
    // "..., mu" when the names differ only in mu.
    p.strip_suffix(", mu")
        .or_else(|| p.strip_suffix(" mu"))
        .unwrap_or(p)
        .trim_end_matches([',', ':', ' '])
        .to_string()
}

fn label_cases(cases: &mut [FuelCase]) {
    let mut mus: Vec<f64> = cases.iter().map(|c| c.mu).collect();
    mus.sort_by(f64::total_cmp);
    mus.dedup();
    let names: Vec<&str> = cases.iter().map(|c| c.scene_name.as_str()).collect();
    let mut distinct = names.clone();
    distinct.sort();
    distinct.dedup();
    let prefix = common_prefix(&names);
    let same_scene_but_mu = mus.len() == cases.len();
    let labels: Vec<String> = cases
        .iter()
        .map(|c| {
            let rest = c.scene_name[prefix.len().min(c.scene_name.len())..]
                .trim_start_matches([',', ':', ' ']);
            if same_scene_but_mu {
                format!("μ = {}", fmt_mu(c.mu))
            } else if distinct.len() == cases.len() && !rest.is_empty() {
                rest.to_string()
            } else {
                format!("{}, μ = {}", c.scene_name, fmt_mu(c.mu))
            }
        })
        .collect();
    for (c, l) in cases.iter_mut().zip(labels) {
        c.label = l;
    }
}

/// The title of the figure for these cases.
pub fn default_title(cases: &[FuelCase]) -> String {
    let names: Vec<&str> = cases.iter().map(|c| c.scene_name.as_str()).collect();
    let p = common_prefix(&names);
    if p.len() >= 6 {
        p
    } else {
        format!("{} cases", cases.len())
    }
}

pub fn render(
    cases: &[FuelCase],
    quantity: Quantity,
    title: &str,
    size: (u32, u32),
) -> Result<Image, FigureError> {
    draw::register_font()?;
    let (w, h) = size;
    let fs = font_px(w, 13.0);
    let mut img = Image::new(w, h);
    let (values, ymax) = bar_values(cases, quantity)?;
    {
        let root = BitMapBackend::with_buffer(&mut img.rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        let items = legend_items(cases, quantity);
        let lfs = fs * 0.9;
        let legend_w = w.saturating_sub((1.2 * fs) as u32);
        let legend_h = draw::legend_height(&items, legend_w, lfs) as i32;
        titles(&root, title, quantity, w, fs)?;
        let top = (3.6 * fs) as i32;
        let bottom = legend_h + (0.8 * fs) as i32;
        let n = cases[0].names.len();
        let label = TextStyle::from((draw::FONT, fs * 0.92).into_font()).color(&BLACK);
        let mut chart = ChartBuilder::on(&root)
            .margin_top(top)
            .margin_bottom(bottom)
            .margin_left((0.6 * fs) as i32)
            .margin_right((1.2 * fs) as i32)
            .x_label_area_size((2.6 * fs) as i32)
            .y_label_area_size((5.6 * fs) as i32)
            .build_cartesian_2d(0.0..n as f64, 0.0..ymax)
            .map_err(draw_error)?;
        let ydesc = match quantity {
            Quantity::Left => "fuel left (kg)",
            Quantity::Used => "fuel used (kg)",
        };
        chart
            .configure_mesh()
            .disable_x_mesh()
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(225, 225, 225))
            .x_labels(0)
            .y_labels(6)
            .y_desc(ydesc)
            .label_style(label.clone())
            .axis_desc_style(label)
            .y_label_formatter(&|v| fmt_num(*v))
            .draw()
            .map_err(draw_error)?;
        bars(&root, &mut chart, cases, &values, quantity, fs)?;
        let nst = style(fs * 0.95, &BLACK, HPos::Center, VPos::Top);
        for (i, name) in cases[0].names.iter().enumerate() {
            let (x, y) = chart.backend_coord(&(i as f64 + 0.5, 0.0));
            draw::text(&root, name, (x, y + (0.5 * fs) as i32), &nst)?;
        }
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

/// Each case's bar heights and the top of the value axis (15 % above the highest bar or f(t_0)).
fn bar_values(cases: &[FuelCase], quantity: Quantity) -> Result<(Vec<Vec<f64>>, f64), FigureError> {
    let n = cases.first().map(|c| c.names.len()).unwrap_or(0);
    if cases.is_empty() || n == 0 || cases.iter().any(|c| c.names.len() != n) {
        return Err(FigureError::Input(
            "the cases to compare must all have the same, non-zero number of spacecraft".into(),
        ));
    }
    let values: Vec<Vec<f64>> = cases
        .iter()
        .map(|c| match quantity {
            Quantity::Left => c.fin.clone(),
            Quantity::Used => c.used(),
        })
        .collect();
    let mut ymax = values.iter().flatten().copied().fold(0.0_f64, f64::max);
    if quantity == Quantity::Left {
        ymax = cases
            .iter()
            .flat_map(|c| c.initial.iter())
            .copied()
            .fold(ymax, f64::max);
    }
    if ymax <= 0.0 {
        ymax = 1.0;
    }
    Ok((values, ymax * 1.15))
}

/// One legend line per case (its totals), and f(t_0)'s tick when the bars show fuel left.
fn legend_items(cases: &[FuelCase], quantity: Quantity) -> Vec<LegendItem> {
    cases
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let used: f64 = c.used().iter().sum();
            let left: f64 = c.fin.iter().sum();
            LegendItem {
                swatch: Swatch::Filled(categorical(k)),
                label: format!(
                    "{}: used {} kg in all, {} kg left",
                    c.label,
                    fmt_kg_sig(used, 3),
                    fmt_kg_sig(left, 4)
                ),
            }
        })
        .chain((quantity == Quantity::Left).then(|| LegendItem {
            swatch: Swatch::Line(BLACK),
            label: "f(t_0), before the maneuver".into(),
        }))
        .collect()
}

/// The title and the line under it that says what the bars show.
fn titles(
    root: &draw::Area,
    title: &str,
    quantity: Quantity,
    w: u32,
    fs: f64,
) -> Result<(), FigureError> {
    let st = style(fs * 1.1, &BLACK, HPos::Center, VPos::Center);
    draw::text(
        root,
        &draw::fit(title, fs * 1.1, w.saturating_sub(8)),
        (w as i32 / 2, (1.1 * fs) as i32),
        &st,
    )?;
    let sub = match quantity {
        Quantity::Left => "Fuel left per spacecraft after the maneuver, f(t_f)",
        Quantity::Used => "Fuel used per spacecraft over the maneuver, f(t_0) − f(t_f)",
    };
    let st2 = style(fs * 0.92, &BLACK, HPos::Center, VPos::Center);
    draw::text(root, sub, (w as i32 / 2, (2.5 * fs) as i32), &st2)
}

type BarChart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// The bars, grouped by spacecraft, each with its value on top where it fits, and for fuel left
/// a bar-wide black tick at f(t_0).
fn bars(
    root: &draw::Area,
    chart: &mut BarChart,
    cases: &[FuelCase],
    values: &[Vec<f64>],
    quantity: Quantity,
    fs: f64,
) -> Result<(), FigureError> {
    let m = cases.len() as f64;
    let group = 0.8;
    let bar = group / m;
    let vst = style(fs * 0.72, &BLACK, HPos::Center, VPos::Bottom);
    for (k, vals) in values.iter().enumerate() {
        for (i, &v) in vals.iter().enumerate() {
            let x0 = i as f64 + 0.5 - group / 2.0 + k as f64 * bar;
            let x1 = x0 + bar * 0.92;
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0, 0.0), (x1, v.max(0.0))],
                    categorical(k).filled(),
                )))
                .map_err(draw_error)?;
            // The value on top of the bar, where it fits.
            let text = fmt_num(v);
            let (px0, py) = chart.backend_coord(&(x0, v.max(0.0)));
            let (px1, _) = chart.backend_coord(&(x1, 0.0));
            if draw::text_width(&text, fs * 0.72) as i32 <= px1 - px0 + 2 {
                draw::text(root, &text, ((px0 + px1) / 2, py - 2), &vst)?;
            }
        }
    }
    if quantity == Quantity::Left {
        // f(t_0) of each bar, as a bar-wide black tick.
        for (k, c) in cases.iter().enumerate() {
            for (i, &f0) in c.initial.iter().enumerate() {
                let x0 = i as f64 + 0.5 - group / 2.0 + k as f64 * bar;
                let (a, y) = chart.backend_coord(&(x0, f0));
                let (b, _) = chart.backend_coord(&(x0 + bar * 0.92, f0));
                root.draw(&PathElement::new(
                    vec![(a, y), (b, y)],
                    BLACK.stroke_width(2),
                ))
                .map_err(draw_error)?;
            }
        }
    }
    Ok(())
}

/// `pivot figure fuel`: loads, plans and renders.
pub fn figure(
    scenes: &[std::path::PathBuf],
    mus: &[f64],
    quantity: Quantity,
    size: (u32, u32),
) -> Result<Image, FigureError> {
    let scenes: Vec<Scene> = scenes
        .iter()
        .map(|p| load_scene(p))
        .collect::<Result<_, _>>()?;
    let cases = cases(&scenes, mus)?;
    render(&cases, quantity, &default_title(&cases), size)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefixes() {
        assert_eq!(
            common_prefix(&[
                "JGCD simulation: 90 degrees about z, mu = 0.0",
                "JGCD simulation: 90 degrees about z, mu = 100.0"
            ]),
            "JGCD simulation: 90 degrees about z"
        );
        assert_eq!(
            common_prefix(&["ACC dynamic point (a): x", "ACC dynamic point (b): y"]),
            "ACC dynamic point"
        );
        assert_eq!(common_prefix(&["one name"]), "one name");
    }

    #[test]
    fn quantity_names() {
        for &q in Quantity::ALL {
            assert_eq!(q.as_str().parse::<Quantity>().unwrap(), q);
        }
        assert!("both".parse::<Quantity>().is_err());
    }

    #[test]
    fn masses() {
        assert_eq!(fmt_kg_sig(0.0014, 3), "0.00140");
        assert_eq!(fmt_kg_sig(9.3, 3), "9.30");
        assert_eq!(fmt_kg_sig(39.99, 4), "39.99");
    }
}
