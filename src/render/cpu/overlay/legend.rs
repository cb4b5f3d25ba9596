//! The legend along the bottom edge: a small drawing and its words for each layer shown.

use egui::{Align2, Color32, CornerRadius, FontId, Pos2, Rect, Stroke, pos2, vec2};

use super::pen::{Pen, TEXT_DIM, c32};
use super::text::{fmt_grid, fmt_newton, group_thousands, ordinal};
use crate::render::cpu::layout::MARGIN;
use crate::render::cpu::options::Layers;
use crate::render::cpu::palette::{
    AXIS_COLOR, BORESIGHT_COLOR, PATH_COLOR, PLUME_COLOR, TARGET_COLOR, THRUST_COLOR,
};
use crate::render::cpu::scene::{SWARM, SceneStatics};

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

/// A nozzle's plume: a short thick stroke from a dot.
fn legend_plume(painter: &egui::Painter, p: Pos2) {
    let c = c32([PLUME_COLOR[0], PLUME_COLOR[1], PLUME_COLOR[2]], 1.0);
    painter.circle_filled(p + vec2(15.0, 0.0), 3.5, Color32::from_gray(190));
    painter.line_segment(
        [p + vec2(2.0, 0.0), p + vec2(11.0, 0.0)],
        Stroke::new(3.5, c),
    );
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

/// The legend's texts that carry numbers: the thrust arrows', the grid's and a point cloud's
/// (None where the frame has no cloud), for files that show the renderer's legend.
pub(crate) fn legend_texts(st: &SceneStatics) -> [Option<String>; 3] {
    [
        (st.thrust_max > 0.0).then(|| {
            format!(
                "thrust (length ∝ √T, longest {})",
                fmt_newton(st.thrust_max)
            )
        }),
        Some(format!("grid {} m", fmt_grid(st.grid_spacing))),
        st.cloud.as_ref().map(|cs| {
            format!(
                "{} points · every {} in detail, ★ limiting",
                group_thousands(st.n as f64),
                ordinal(cs.stride)
            )
        }),
    ]
}

pub(super) fn paint_legend(pen: &Pen, st: &SceneStatics, layers: &Layers) {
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
    let [thrust, grid, cloud] = legend_texts(st);
    if let Some(text) = cloud {
        legend.item(legend_cloud, text);
    }
    if let (true, Some(text)) = (layers.thrust, thrust) {
        legend.item(legend_thrust, text);
    }
    if layers.thrusters && st.info.thrusters.iter().any(Option::is_some) {
        legend.item(
            legend_plume,
            "thruster plumes (length ∝ each one's thrust)".into(),
        );
    }
    if let (true, Some(text)) = (layers.grid, grid) {
        legend.item(legend_grid, text);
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
