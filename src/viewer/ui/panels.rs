//! The panels: the timeline at the bottom, the plan, its controls, the fuel, the selected
//! spacecraft, the layers and the output on the right. Each widget gives a [`Command`].

use super::*;
use crate::sim::campaign::Strategy;

fn fmt_v(v: &nalgebra::Vector3<f64>) -> String {
    crate::format::fmt_vec3(*v, 3)
}

/// Retargets between ticks on a bar `px` wide: 1, 2 or 5 times a power of ten, so that ticks
/// stand at least 4 pixels apart.
pub(crate) fn tick_stride(retargets: usize, px: f32) -> usize {
    let mut stride = 1;
    for k in 0.. {
        for m in [1, 2, 5] {
            stride = m * 10usize.pow(k);
            if retargets as f32 / stride as f32 * 4.0 <= px.max(1.0) || stride >= retargets {
                return stride.max(1);
            }
        }
    }
    stride
}

/// A campaign's retargets on the bar: a thin tick at every `tick_stride`-th retarget's start, a
/// taller one every fifth of those.
fn retarget_ticks(painter: &egui::Painter, bar: Rect, bounds: &[f64]) {
    let d = bounds.last().copied().filter(|d| *d > 0.0);
    let Some(d) = d else { return };
    let n = bounds.len().saturating_sub(1);
    let stride = tick_stride(n, bar.width());
    for (k, &b) in bounds.iter().enumerate().step_by(stride) {
        let x = bar.min.x + (b / d) as f32 * bar.width();
        let major = (k / stride).is_multiple_of(5);
        let top = if major { bar.min.y } else { bar.min.y + 8.0 };
        painter.line_segment(
            [pos2(x, top), pos2(x, bar.max.y)],
            egui::Stroke::new(1.0, Color32::from_rgba_unmultiplied(230, 230, 240, 170)),
        );
    }
}

impl Viewer {
    pub(super) fn timeline(&mut self, ui: &mut Ui) {
        ui.add_space(4.0);
        self.timeline_bar(ui);
        ui.add_space(3.0);
        // Wraps onto a second row in a narrow window (the panel grows to fit).
        ui.horizontal_wrapped(|ui| self.playback_row(ui));
    }

    /// The bar: phases shaded, rotation boundaries marked, the cursor; a click or drag scrubs.
    fn timeline_bar(&mut self, ui: &mut Ui) {
        let d = self.duration();
        let (bar, resp) =
            ui.allocate_exact_size(vec2(ui.available_width(), 20.0), Sense::click_and_drag());
        let painter = ui.painter_at(bar);
        painter.rect_filled(bar, 3.0, Color32::from_rgb(30, 34, 44));
        let x_of = |t: f64| bar.min.x + (t / d.max(1e-12)) as f32 * bar.width();
        for (t0, t1, p) in self.shown.timeline.phase_spans() {
            let r = Rect::from_min_max(
                pos2(x_of(t0), bar.min.y + 3.0),
                pos2(x_of(t1), bar.max.y - 3.0),
            );
            painter.rect_filled(r, 0.0, crate::render::phase_color(p));
        }
        if self.shown.strategy.is_some() {
            retarget_ticks(&painter, bar, &self.shown.statics.info.rotation_boundaries);
        } else {
            for &b in &self.shown.statics.info.rotation_boundaries {
                let x = x_of(b);
                painter.line_segment(
                    [pos2(x, bar.min.y), pos2(x, bar.max.y)],
                    egui::Stroke::new(2.0, Color32::from_rgb(230, 230, 240)),
                );
            }
        }
        let x = x_of(self.t);
        painter.line_segment(
            [pos2(x, bar.min.y - 1.0), pos2(x, bar.max.y + 1.0)],
            egui::Stroke::new(3.0, Color32::from_rgb(255, 210, 80)),
        );
        if (resp.dragged() || resp.clicked())
            && let Some(p) = resp.interact_pointer_pos()
        {
            let f = ((p.x - bar.min.x) / bar.width().max(1.0)).clamp(0.0, 1.0) as f64;
            self.apply(Command::Scrub(f * d));
        }
    }

    /// Start, step, play, step, end; loop, speed and where the time is.
    fn playback_row(&mut self, ui: &mut Ui) {
        let play = if self.playing { "Pause" } else { "Play" };
        let buttons = [
            ("|<", "start (Home)", Command::ToStart),
            ("<", "step back (Left)", Command::StepBack),
            (play, "Space", Command::TogglePlay),
            (">", "step (Right)", Command::StepForward),
            (">|", "end (End)", Command::ToEnd),
        ];
        for (label, hover, cmd) in buttons {
            if ui.button(label).on_hover_text(hover).clicked() {
                self.apply(cmd);
            }
        }
        let mut looping = self.looping;
        if ui.checkbox(&mut looping, "loop").changed() {
            self.apply(Command::Looping(looping));
        }
        ui.label("speed");
        let mut speed = self.speed;
        let slider = egui::Slider::new(&mut speed, SPEED_RANGE.0..=SPEED_RANGE.1)
            .logarithmic(true)
            .max_decimals(1)
            .suffix("x");
        if ui.add(slider).changed() {
            self.apply(Command::Speed(speed));
        }
        let snap = self.now();
        // Whole: where the row is too narrow it goes onto the next one.
        ui.add(
            egui::Label::new(
                RichText::new(format!(
                    "t = {:.2} / {:.2} s   {}   {}",
                    self.t,
                    self.duration(),
                    match &snap.campaign {
                        Some(c) => format!("retarget {}/{}", c.retarget, c.retargets),
                        None => format!(
                            "rotation {}/{}",
                            snap.rotation_index + 1,
                            self.shown.plan.rotations.len()
                        ),
                    },
                    snap.phase.label()
                ))
                .monospace(),
            )
            .wrap_mode(egui::TextWrapMode::Extend),
        );
    }

    /// The side panel; true when the scene was edited.
    pub(super) fn side(&mut self, ui: &mut Ui) -> bool {
        self.plan_summary(ui);
        ui.separator();
        let mut dirty = self.plan_controls(ui);
        ui.separator();
        self.fuel_table(ui);
        if let Some(i) = self.selected.filter(|&i| i < self.scene.spacecraft.len()) {
            ui.separator();
            dirty |= self.selected_panel(ui, i);
        }
        ui.separator();
        self.layers_panel(ui);
        ui.separator();
        self.output_panel(ui);
        dirty
    }

    /// The name of spacecraft `i` of the shown plan.
    fn name_of(&self, i: usize) -> &str {
        self.shown
            .plan
            .spacecraft
            .get(i)
            .map_or("", |s| s.name.as_str())
    }

    /// The scene, the model and the shown rotation's numbers; why the edited scene cannot be
    /// planned.
    fn plan_summary(&self, ui: &mut Ui) {
        let k = self.rotation_now();
        let plan = &self.shown.plan;
        let r = &plan.rotations[k];
        ui.heading(RichText::new(&self.scene.name).size(15.0));
        let flight = if self.closed_loop {
            "closed loop"
        } else {
            "plan"
        };
        let snap = self.now();
        match (&snap.campaign, self.shown.strategy) {
            (Some(c), Some(s)) => ui.label(format!(
                "{} · retarget {}/{} · {s}",
                plan.settings.model, c.retarget, c.retargets
            )),
            _ => ui.label(format!(
                "{} · rotation {}/{} · {flight}",
                plan.settings.model,
                k + 1,
                plan.rotations.len(),
            )),
        };
        let rows = [
            ("rotation point", fmt_v(&r.rotation_point)),
            ("limiting", self.name_of(r.limiting_spacecraft).to_string()),
            (
                "c, case",
                format!(
                    "{:.6}, case {}",
                    r.profile.pulse_fraction(),
                    r.root_case.number()
                ),
            ),
            ("t_f,min", format!("{:.3} s", r.tf_min)),
            ("t_f", format!("{:.3} s", r.profile.duration)),
            ("J", format!("{:.6}", r.cost)),
        ];
        egui::Grid::new("plan")
            .num_columns(2)
            .spacing([8.0, 2.0])
            .show(ui, |ui| {
                for (i, (label, value)) in rows.into_iter().enumerate() {
                    ui.label(label);
                    // The rotation point lines its digits up.
                    if i == 0 {
                        ui.label(RichText::new(value).monospace());
                    } else {
                        ui.label(value);
                    }
                    ui.end_row();
                }
            });
        if let Some(e) = &self.error {
            ui.colored_label(
                Color32::from_rgb(255, 120, 110),
                format!("cannot plan: {e}\n(showing the last feasible plan)"),
            );
        }
    }

    /// The controls that re-plan at once: mu, the duration, the cost and the model; true when
    /// one changed.
    fn plan_controls(&mut self, ui: &mut Ui) -> bool {
        let mut dirty = false;
        egui::Grid::new("controls")
            .num_columns(2)
            .spacing([8.0, 3.0])
            .show(ui, |ui| {
                ui.label("mu");
                let mut mu = self.scene.plan.mu;
                let speed = mu.abs().max(1.0) * 0.01;
                let drag = egui::DragValue::new(&mut mu).speed(speed).range(0.0..=1e12);
                if ui.add(drag).changed() {
                    dirty |= self.apply(Command::Mu(mu));
                }
                ui.end_row();
                dirty |= self.duration_row(ui);
                ui.end_row();
                ui.label("cost");
                let cost = self.scene.plan.cost;
                ui.horizontal(|ui| {
                    dirty |= self.choice(ui, (Cost::ALL, cost), Cost::as_str, Command::Cost)
                });
                ui.end_row();
                ui.label("model");
                let model = self.scene.plan.model;
                // Wraps where the names do not fit on one row.
                ui.horizontal_wrapped(|ui| {
                    dirty |= self.choice(ui, (Model::ALL, model), Model::as_str, Command::Model)
                });
                ui.end_row();
                dirty |= self.strategy_row(ui);
            });
        let planned = if self.planner.busy() {
            "planning ...".to_string()
        } else {
            format!(
                "planned in {:.2} ms",
                self.shown.elapsed.as_secs_f64() * 1e3
            )
        };
        ui.label(RichText::new(planned).small().weak());
        dirty
    }

    /// A campaign scene: the strategy flown, one button per strategy the scene lists (a click
    /// runs the campaign for it); true when another was chosen.
    fn strategy_row(&mut self, ui: &mut Ui) -> bool {
        let (listed, Some(current)) = (self.strategies(), self.strategy) else {
            return false;
        };
        ui.label("strategy");
        let mut dirty = false;
        ui.horizontal_wrapped(|ui| {
            dirty = self.choice(ui, (&listed, current), Strategy::as_str, Command::Strategy)
        });
        ui.end_row();
        dirty
    }

    /// One selectable button per value of `all`, `current` selected; true when another was
    /// chosen.
    fn choice<T: Copy + PartialEq>(
        &mut self,
        ui: &mut Ui,
        (all, current): (&[T], T),
        name: fn(T) -> &'static str,
        command: fn(T) -> Command,
    ) -> bool {
        let mut dirty = false;
        for &v in all {
            if ui.selectable_label(v == current, name(v)).clicked() && v != current {
                dirty |= self.apply(command(v));
            }
        }
        dirty
    }

    /// The duration of the rotation under way: edited, or shown where t_f is an output.
    fn duration_row(&mut self, ui: &mut Ui) -> bool {
        let nrot = self.scene.rotations.len();
        self.edit_rotation = self.edited_rotation();
        if let Some(slew) = self.scene.campaign.as_ref().map(|c| c.slew_duration) {
            // Every retarget of a campaign takes the one slew duration.
            ui.label("slew");
            let mut d = slew;
            let drag = egui::DragValue::new(&mut d)
                .speed(slew.abs().max(1.0) * 0.005)
                .range(1e-3..=1e9)
                .suffix(" s");
            return ui.add(drag).changed() && self.apply(Command::Duration(d));
        }
        ui.label(if nrot > 1 {
            format!("duration {}", self.edit_rotation + 1)
        } else {
            "duration".to_string()
        });
        if tf_is_output(&self.scene.plan) {
            // ACC's trade-off chooses t_f itself (eq. 9): shown, not edited.
            let tf = self.shown.plan.rotations[self.rotation_now()]
                .profile
                .duration;
            ui.label(RichText::new(format!("{tf:.3} s")).monospace())
                .on_hover_text(
                    "t_f is an output here: the fuel/time trade-off J2 = F + lambda t_f \
                     (ACC eqs. 9-10) chooses it. Set final_time = \"duration\" in the \
                     scene to give it.",
                );
            ui.end_row();
            ui.label("");
            ui.label(RichText::new("set by the trade-off").small().weak());
            return false;
        }
        let Some(mut d) = self
            .scene
            .rotations
            .get(self.edit_rotation)
            .map(|r| r.duration)
        else {
            return false;
        };
        let speed = d.abs().max(1.0) * 0.005;
        let drag = egui::DragValue::new(&mut d)
            .speed(speed)
            .range(1e-3..=1e9)
            .suffix(" s");
        ui.add(drag).changed() && self.apply(Command::Duration(d))
    }

    /// Fuel now and at the end, a row a spacecraft (of a long list, the 12 least at the end);
    /// a click on a name selects it.
    fn fuel_table(&mut self, ui: &mut Ui) {
        let rows = self.shown.table_rows.clone();
        let n = self.shown.plan.spacecraft.len();
        let title = if n > rows.len() {
            "fuel (kg): now / end, least at the end"
        } else {
            "fuel (kg): now / end"
        };
        ui.label(RichText::new(title).strong());
        egui::Grid::new("fuel")
            .num_columns(3)
            .spacing([10.0, 1.0])
            .show(ui, |ui| {
                let shown = rows.len();
                for i in rows {
                    let u = self.shown.fuel_used[i];
                    let sel = self.selected == Some(i);
                    if ui.selectable_label(sel, self.name_of(i)).clicked() {
                        self.apply(Command::Select(if sel { None } else { Some(i) }));
                    }
                    let f0 = self.shown.plan.spacecraft[i].fuel;
                    ui.label(RichText::new(format!("{:.4}", self.fuel_now(i))).monospace());
                    ui.label(RichText::new(format!("{:.4}", f0 - u)).monospace());
                    ui.end_row();
                }
                if n > shown {
                    ui.label(format!("... {} more", n - shown));
                    ui.end_row();
                }
            });
    }

    /// The selected spacecraft `i`: its state now, and its numbers to edit; true when edited.
    fn selected_panel(&mut self, ui: &mut Ui, i: usize) -> bool {
        let Some(s) = self.state(i) else {
            return false;
        };
        ui.label(RichText::new(format!("selected: {}", self.name_of(i))).strong());
        ui.label(RichText::new(format!("r  {}", fmt_v(&s.position))).monospace());
        ui.label(RichText::new(format!("v  {}", fmt_v(&s.velocity))).monospace());
        ui.label(RichText::new(format!("T  {} N", fmt_v(&s.thrust))).monospace());
        let r = &self.shown.plan.rotations[self.rotation_now()];
        let d = r.distances.get(i).copied().unwrap_or(0.0);
        let dry = if s.dry { ", dry" } else { "" };
        ui.label(format!("distance to axis {d:.3} m{dry}"));
        let mut dirty = false;
        egui::Grid::new("edit")
            .num_columns(2)
            .spacing([8.0, 2.0])
            .show(ui, |ui| {
                for (label, field, lo) in [
                    ("fuel (kg)", Field::Fuel, 0.0),
                    ("mass (kg)", Field::Mass, 1e-6),
                    ("thrust limit (N)", Field::MaxThrust, 1e-9),
                ] {
                    dirty |= self.field_row(ui, i, label, field, lo);
                }
            });
        let mut to = self.scene.spacecraft[i].position;
        let moved = ui
            .horizontal(|ui| {
                ui.label("r0 (m)");
                let mut changed = false;
                for c in 0..3 {
                    let drag = egui::DragValue::new(&mut to[c]).speed(0.05).max_decimals(2);
                    changed |= ui.add(drag).changed();
                }
                changed
            })
            .inner;
        if moved {
            dirty |= self.apply(Command::MoveSpacecraft { index: i, to });
        }
        dirty
    }

    /// A row of the selected spacecraft's numbers: at least `lo`; true when edited.
    fn field_row(&mut self, ui: &mut Ui, index: usize, label: &str, field: Field, lo: f64) -> bool {
        let sc = &self.scene.spacecraft[index];
        let mut value = match field {
            Field::Fuel => sc.fuel,
            Field::Mass => sc.mass,
            Field::MaxThrust => sc.max_thrust,
        };
        ui.label(label);
        let speed = value.abs().max(0.1) * 0.01;
        let drag = egui::DragValue::new(&mut value)
            .speed(speed)
            .range(lo..=1e12);
        let changed = ui.add(drag).changed();
        ui.end_row();
        changed
            && self.apply(Command::SpacecraftValue {
                index,
                field,
                value,
            })
    }

    /// What the 3-D view draws, the top view, framing, and what the mouse does.
    fn layers_panel(&mut self, ui: &mut Ui) {
        ui.label(RichText::new("layers").strong());
        let mut l = self.layers;
        egui::Grid::new("layers")
            .num_columns(3)
            .spacing([6.0, 1.0])
            .show(ui, |ui| {
                ui.checkbox(&mut l.trails, "trails");
                ui.checkbox(&mut l.ghosts, "ghosts");
                ui.checkbox(&mut l.thrust, "thrust");
                ui.end_row();
                ui.checkbox(&mut l.axis, "axis");
                ui.checkbox(&mut l.grid, "grid");
                ui.checkbox(&mut l.labels, "labels");
                ui.end_row();
                ui.checkbox(&mut l.fuel_bars, "fuel bars");
                ui.checkbox(&mut l.caption, "caption");
                ui.checkbox(&mut l.rotation_point, "point");
                ui.end_row();
                if self.shown.strategy.is_some() {
                    ui.checkbox(&mut l.target, "target");
                    ui.end_row();
                }
            });
        if l != self.layers {
            self.apply(Command::Layers(l));
        }
        ui.horizontal(|ui| {
            let mut top = self.orbit.top_view;
            if ui.checkbox(&mut top, "top view (T)").changed() {
                self.apply(Command::ToggleTopView);
            }
            if ui.button("frame all (F)").clicked() {
                self.apply(Command::FrameAll);
            }
        });
        ui.label(
            RichText::new(if self.orbit.top_view {
                "drag a spacecraft: move it (re-plans) · drag: pan · wheel: zoom · double-click: frame all"
            } else {
                "drag: orbit · right or shift drag: pan · wheel: zoom · double-click: frame all"
            })
            .small()
            .weak(),
        );
    }

    /// Saving a frame, the export and its progress, the status line and the frame rate.
    fn output_panel(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            if ui.button("save frame PNG").clicked() {
                self.apply(Command::SaveView);
            }
            let running = self.export.is_some();
            if ui
                .add_enabled(!running, egui::Button::new("export maneuver"))
                .clicked()
            {
                self.apply(Command::Export);
            }
        });
        if let Some(ex) = &self.export {
            let done = ex.done.load(Ordering::Relaxed);
            ui.add(
                egui::ProgressBar::new(done as f32 / ex.total.max(1) as f32)
                    .text(format!("{done}/{} frames", ex.total)),
            );
        }
        self.poll_export();
        if !self.status.is_empty() {
            ui.label(RichText::new(&self.status).small());
        }
        ui.label(
            RichText::new(format!("{:.0} frames/s · {}", self.fps, self.gpu))
                .small()
                .weak(),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::tick_stride;

    #[test]
    fn retarget_ticks_stand_at_least_four_pixels_apart() {
        assert_eq!(tick_stride(36, 800.0), 1);
        assert_eq!(tick_stride(3230, 800.0), 20);
        assert_eq!(tick_stride(100_000, 1000.0), 500);
        assert_eq!(tick_stride(3, 0.0), 5);
        for n in [1, 7, 150, 861, 3230, 99_999] {
            let s = tick_stride(n, 900.0);
            assert!(n as f32 / s as f32 * 4.0 <= 900.0 || s >= n, "{n}: {s}");
        }
    }
}
