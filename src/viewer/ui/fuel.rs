//! The spacecraft in the side panel: the fuel table (a click on a name selects) and the selected
//! spacecraft's state and numbers to edit.

use egui::{RichText, Ui};

use super::shown::Shown;
use crate::scene::Scene;
use crate::viewer::command::{Command, Field};

/// The selection and its panels.
#[derive(Default)]
pub(crate) struct SpacecraftPanel {
    pub selected: Option<usize>,
}

fn fmt_v(v: &nalgebra::Vector3<f64>) -> String {
    crate::format::fmt_vec3(*v, 3)
}

impl SpacecraftPanel {
    /// The fuel table, and the selected spacecraft of the edited `scene` if there is one; `t`
    /// is the time shown.
    pub fn ui(
        &self,
        ui: &mut Ui,
        (shown, t): (&Shown, f64),
        scene: &Scene,
        out: &mut Vec<Command>,
    ) {
        self.fuel_table(ui, shown, t, out);
        if let Some(i) = self.selected.filter(|&i| i < scene.spacecraft.len()) {
            ui.separator();
            self.selected_panel(ui, (shown, t), (scene, i), out);
        }
    }

    /// Fuel now and at the end, a row a spacecraft (of a long list, the 12 least at the end).
    fn fuel_table(&self, ui: &mut Ui, shown: &Shown, t: f64, out: &mut Vec<Command>) {
        let rows = &shown.planned.table_rows;
        let n = shown.planned.plan.spacecraft.len();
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
                for &i in rows {
                    let u = shown.planned.fuel_used[i];
                    let sel = self.selected == Some(i);
                    if ui.selectable_label(sel, shown.name_of(i)).clicked() {
                        out.push(Command::Select(if sel { None } else { Some(i) }));
                    }
                    let f0 = shown.planned.plan.spacecraft[i].fuel;
                    let now = shown.fuel_now(t, self.selected, i);
                    ui.label(RichText::new(format!("{now:.4}")).monospace());
                    ui.label(RichText::new(format!("{:.4}", f0 - u)).monospace());
                    ui.end_row();
                }
            });
        // Under the table, not in its first column (which it would widen).
        if n > rows.len() {
            ui.label(format!("... {} more", n - rows.len()));
        }
    }

    /// The selected spacecraft `i`: its state now, and its numbers to edit.
    fn selected_panel(
        &self,
        ui: &mut Ui,
        (shown, t): (&Shown, f64),
        (scene, i): (&Scene, usize),
        out: &mut Vec<Command>,
    ) {
        let Some(s) = shown.state(t, self.selected, i) else {
            return;
        };
        ui.label(RichText::new(format!("selected: {}", shown.name_of(i))).strong());
        ui.label(RichText::new(format!("r  {}", fmt_v(&s.position))).monospace());
        ui.label(RichText::new(format!("v  {}", fmt_v(&s.velocity))).monospace());
        ui.label(RichText::new(format!("T  {} N", fmt_v(&s.thrust))).monospace());
        let rotation = shown.rotation_now(t, self.selected);
        let r = &shown.planned.plan.rotations[rotation];
        let d = r.distances.get(i).copied().unwrap_or(0.0);
        let dry = if s.dry { ", dry" } else { "" };
        ui.label(format!("distance to axis {d:.3} m{dry}"));
        let sc = &scene.spacecraft[i];
        egui::Grid::new("edit")
            .num_columns(2)
            .spacing([8.0, 2.0])
            .show(ui, |ui| {
                for (label, field, value, lo) in [
                    ("fuel (kg)", Field::Fuel, sc.fuel, 0.0),
                    ("mass (kg)", Field::Mass, sc.mass, 1e-6),
                    ("thrust limit (N)", Field::MaxThrust, sc.max_thrust, 1e-9),
                ] {
                    if let Some(value) = field_row(ui, label, value, lo) {
                        out.push(Command::SpacecraftValue {
                            index: i,
                            field,
                            value,
                        });
                    }
                }
            });
        let mut to = sc.position;
        let moved = ui
            .horizontal_wrapped(|ui| {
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
            out.push(Command::MoveSpacecraft { index: i, to });
        }
    }
}

/// A row of the selected spacecraft's numbers: `value`, at least `lo`; the new value when
/// edited.
fn field_row(ui: &mut Ui, label: &str, mut value: f64, lo: f64) -> Option<f64> {
    ui.label(label);
    let speed = value.abs().max(0.1) * 0.01;
    let drag = egui::DragValue::new(&mut value)
        .speed(speed)
        .range(lo..=1e12);
    let changed = ui.add(drag).changed();
    ui.end_row();
    changed.then_some(value)
}
