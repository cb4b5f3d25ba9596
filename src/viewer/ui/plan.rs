//! The plan editor: the edited scene, its re-planning and the side panel's top, the shown plan's
//! numbers and the controls that re-plan at once (mu, the duration, the cost, the model, a
//! campaign's strategy).

use egui::{Align, Color32, Layout, RichText, Ui, vec2};

use super::shown::Shown;
use crate::scene::{Scene, SceneError};
use crate::sim::campaign::Strategy;
use crate::sim::model::{Cost, Model, PlanSettings};
use crate::viewer::command::{Command, Field};
use crate::viewer::planner::{Answer, Planner};

/// Width of the labels before the controls (points), so that the rows line up.
const LABEL_WIDTH: f32 = 58.0;

/// Whether t_f is an output of the planner rather than a setting: the ACC fixed point with the
/// fuel/time trade-off (`final_time = "trade-off"`, lambda > 0; ACC eqs. 9-10).
pub(crate) fn tf_is_output(settings: &PlanSettings) -> bool {
    settings.model == Model::AccFixed && settings.lambda > 0.0
}

/// The scene as edited and its planner.
pub(crate) struct PlanEditor {
    pub scene: Scene,
    pub closed_loop: bool,
    /// Why the edited scene cannot be planned (the last feasible plan stays on screen).
    pub error: Option<SceneError>,
    pub planner: Planner,
    /// Rotation whose duration the panel edits.
    pub edit_rotation: usize,
    /// A campaign scene: the strategy asked for (the shown one is `Planned::strategy`).
    pub strategy: Option<Strategy>,
}

impl PlanEditor {
    pub fn new(scene: Scene, closed_loop: bool, strategy: Option<Strategy>) -> Self {
        Self {
            scene,
            closed_loop,
            error: None,
            planner: Planner::new(closed_loop),
            edit_rotation: 0,
            strategy,
        }
    }

    /// Re-plan the edited scene (on the worker).
    pub fn replan(&mut self) {
        self.planner.request(self.scene.clone(), self.strategy);
    }

    /// Takes a finished plan, if one arrived, into `shown`; false when there was none or it
    /// failed (the error is kept).
    pub fn receive(&mut self, answer: Option<Answer>, shown: &mut Shown) -> bool {
        let Some(a) = answer else { return false };
        if a.generation < self.planner.requested {
            return false;
        }
        match a.result {
            Ok(p) => {
                shown.replace(p, self.scene.clone());
                self.error = None;
                true
            }
            Err(e) => {
                self.error = Some(e);
                false
            }
        }
    }

    /// Whether the scene's spacecraft have thrusters fixed in the body.
    pub fn has_thrusters(&self) -> bool {
        self.scene.spacecraft.iter().any(|s| s.thrusters.is_some())
    }

    /// The strategies the scene's campaign lists (none without a campaign).
    pub fn strategies(&self) -> Vec<Strategy> {
        self.scene
            .campaign
            .as_ref()
            .map_or_else(Vec::new, |c| c.strategies.clone())
    }

    /// The rotation whose duration an edit sets: the one under way, `rotation_now`.
    fn edited_rotation(&self, rotation_now: usize) -> usize {
        rotation_now.min(self.scene.rotations.len().saturating_sub(1))
    }

    /// Carries out an edit of the scene with the rotation `rotation_now` under way; true when
    /// it changed what is planned.
    pub fn edit(&mut self, cmd: Command, rotation_now: usize) -> bool {
        match cmd {
            Command::Mu(mu) => self.scene.plan.mu = mu,
            Command::Duration(d) => {
                let k = self.edited_rotation(rotation_now);
                if let Some(c) = self.scene.campaign.as_mut() {
                    c.slew_duration = d;
                } else if let Some(r) = self.scene.rotations.get_mut(k) {
                    r.duration = d;
                }
            }
            Command::Strategy(s) => {
                let listed = self.strategies().contains(&s);
                if !listed || self.strategy == Some(s) {
                    return false;
                }
                self.strategy = Some(s);
            }
            Command::Cost(c) => self.scene.plan.cost = c,
            // Thrusters fixed in the body are planned with the JGCD model only (as a scene file
            // is checked).
            Command::Model(m) if m != Model::Jgcd && self.has_thrusters() => return false,
            Command::Model(m) => self.scene.plan.model = m,
            Command::SpacecraftValue {
                index,
                field,
                value,
            } => {
                let Some(sc) = self.scene.spacecraft.get_mut(index) else {
                    return false;
                };
                *match field {
                    Field::Fuel => &mut sc.fuel,
                    Field::Mass => &mut sc.mass,
                    Field::MaxThrust => &mut sc.max_thrust,
                } = value;
            }
            Command::MoveSpacecraft { index, to } => match self.scene.spacecraft.get_mut(index) {
                Some(sc) => sc.position = to,
                None => return false,
            },
            _ => return false,
        }
        true
    }

    /// The top of the side panel: the shown plan's numbers at `now` (time and selection), then
    /// the controls.
    pub fn ui(
        &mut self,
        ui: &mut Ui,
        shown: &Shown,
        now: (f64, Option<usize>),
        out: &mut Vec<Command>,
    ) {
        let rotation = shown.rotation_now(now.0, now.1);
        self.summary(ui, shown, now, rotation);
        ui.separator();
        self.controls(ui, shown, rotation, out);
    }

    /// The scene, the model and the shown rotation's numbers; why the edited scene cannot be
    /// planned.
    fn summary(&self, ui: &mut Ui, shown: &Shown, (t, selected): (f64, Option<usize>), k: usize) {
        let plan = &shown.planned.plan;
        let r = &plan.rotations[k];
        ui.heading(RichText::new(&self.scene.name).size(15.0));
        let flight = if self.closed_loop {
            "closed loop"
        } else {
            "plan"
        };
        let snap = shown.now(t, selected);
        match (&snap.campaign, shown.planned.strategy) {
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
        // On a line of its own: three coordinates do not fit beside a label.
        ui.label("rotation point (m)");
        let point = crate::format::fmt_vec3(r.rotation_point, 3);
        ui.label(RichText::new(point).monospace());
        let rows = [
            ("limiting", shown.name_of(r.limiting_spacecraft).to_string()),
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
            .min_col_width(LABEL_WIDTH)
            .spacing([8.0, 2.0])
            .show(ui, |ui| {
                for (label, value) in rows {
                    ui.label(label);
                    ui.label(value);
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

    /// The controls that re-plan at once: mu, the duration, the cost, the model and a
    /// campaign's strategy.
    fn controls(&mut self, ui: &mut Ui, shown: &Shown, rotation: usize, out: &mut Vec<Command>) {
        egui::Grid::new("controls")
            .num_columns(2)
            .min_col_width(LABEL_WIDTH)
            .spacing([8.0, 3.0])
            .show(ui, |ui| {
                ui.label("mu");
                let mut mu = self.scene.plan.mu;
                let speed = mu.abs().max(1.0) * 0.01;
                let drag = egui::DragValue::new(&mut mu).speed(speed).range(0.0..=1e12);
                if ui.add(drag).changed() {
                    out.push(Command::Mu(mu));
                }
                ui.end_row();
                self.duration_row(ui, shown, rotation, out);
                ui.end_row();
            });
        let cost = self.scene.plan.cost;
        labelled(ui, "cost", |ui| {
            choice(ui, (Cost::ALL, cost), Cost::as_str, Command::Cost, out)
        });
        let model = self.scene.plan.model;
        let models: &[Model] = if self.has_thrusters() {
            &[Model::Jgcd]
        } else {
            Model::ALL
        };
        labelled(ui, "model", |ui| {
            choice(ui, (models, model), Model::as_str, Command::Model, out)
        });
        if let (listed, Some(current)) = (self.strategies(), self.strategy) {
            // A click runs the campaign for another strategy the scene lists.
            labelled(ui, "strategy", |ui| {
                choice(
                    ui,
                    (&listed, current),
                    Strategy::as_str,
                    Command::Strategy,
                    out,
                )
            });
        }
        let planned = if self.planner.busy() {
            "planning ...".to_string()
        } else {
            format!(
                "planned in {:.2} ms",
                shown.planned.elapsed.as_secs_f64() * 1e3
            )
        };
        ui.label(RichText::new(planned).small().weak());
    }

    /// The duration of the rotation under way: edited, or shown where t_f is an output.
    fn duration_row(
        &mut self,
        ui: &mut Ui,
        shown: &Shown,
        rotation: usize,
        out: &mut Vec<Command>,
    ) {
        let nrot = self.scene.rotations.len();
        self.edit_rotation = self.edited_rotation(rotation);
        let edit = |ui: &mut Ui, mut d: f64, out: &mut Vec<Command>| {
            let speed = d.abs().max(1.0) * 0.005;
            let drag = egui::DragValue::new(&mut d)
                .speed(speed)
                .range(1e-3..=1e9)
                .suffix(" s");
            if ui.add(drag).changed() {
                out.push(Command::Duration(d));
            }
        };
        if let Some(slew) = self.scene.campaign.as_ref().map(|c| c.slew_duration) {
            // Every retarget of a campaign takes the one slew duration.
            ui.label("slew");
            return edit(ui, slew, out);
        }
        ui.label(if nrot > 1 {
            format!("duration {}", self.edit_rotation + 1)
        } else {
            "duration".to_string()
        });
        if tf_is_output(&self.scene.plan) {
            // ACC's trade-off chooses t_f itself (eq. 9): shown, not edited.
            let tf = shown.planned.plan.rotations[rotation].profile.duration;
            ui.label(RichText::new(format!("{tf:.3} s")).monospace())
                .on_hover_text(
                    "t_f is an output here: the fuel/time trade-off J2 = F + lambda t_f \
                     (ACC eqs. 9-10) chooses it. Set final_time = \"duration\" in the \
                     scene to give it.",
                );
            ui.end_row();
            ui.label("");
            ui.label(RichText::new("set by the trade-off").small().weak());
            return;
        }
        if let Some(d) = self.scene.rotations.get(self.edit_rotation) {
            edit(ui, d.duration, out);
        }
    }
}

/// A row: `label` in the labels' column, then `add`'s widgets, wrapped onto more lines where
/// they do not fit beside it.
fn labelled(ui: &mut Ui, label: &str, add: impl FnOnce(&mut Ui)) {
    ui.horizontal_top(|ui| {
        let h = ui.spacing().interact_size.y;
        ui.allocate_ui_with_layout(
            vec2(LABEL_WIDTH, h),
            Layout::left_to_right(Align::Center),
            |ui| {
                ui.set_min_size(vec2(LABEL_WIDTH, h));
                ui.label(label);
            },
        );
        ui.horizontal_wrapped(|ui| {
            // Closer and narrower than the default, so that three choices fit on one line.
            let spacing = ui.spacing_mut();
            spacing.item_spacing.x = 4.0;
            spacing.button_padding.x = 5.0;
            add(ui)
        });
    });
}

/// One selectable button per value of `all`, `current` selected; a click on another gives its
/// command.
fn choice<T: Copy + PartialEq>(
    ui: &mut Ui,
    (all, current): (&[T], T),
    name: fn(T) -> &'static str,
    command: fn(T) -> Command,
    out: &mut Vec<Command>,
) {
    for &v in all {
        if ui.selectable_label(v == current, name(v)).clicked() && v != current {
            out.push(command(v));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn editor(text: &str, file: &str) -> PlanEditor {
        PlanEditor::new(Scene::parse(text, file).unwrap(), false, None)
    }

    #[test]
    fn edits_change_the_scene_and_ask_for_a_plan() {
        let mut e = editor(crate::scene::DEFAULT_SCENE, "default.toml");
        assert!(e.edit(Command::Mu(7.0), 0));
        assert_eq!(e.scene.plan.mu, 7.0);
        assert!(e.edit(Command::Duration(123.0), 5));
        assert_eq!(e.scene.rotations[0].duration, 123.0);
        let field = Command::SpacecraftValue {
            index: 1,
            field: Field::Mass,
            value: 3.0,
        };
        assert!(e.edit(field, 0));
        assert_eq!(e.scene.spacecraft[1].mass, 3.0);
        let to = nalgebra::Vector3::new(1.0, 2.0, 3.0);
        assert!(!e.edit(Command::MoveSpacecraft { index: 99, to }, 0));
        assert!(e.edit(Command::MoveSpacecraft { index: 0, to }, 0));
        assert_eq!(e.scene.spacecraft[0].position, to);
        // Not an edit, or a strategy without a campaign: nothing to plan.
        assert!(!e.edit(Command::Play, 0));
        assert!(!e.edit(Command::Strategy(Strategy::Centroid), 0));
        assert!(e.strategies().is_empty());
    }

    #[test]
    fn tf_is_an_output_only_under_the_trade_off() {
        let mut s = Scene::parse(crate::scene::DEFAULT_SCENE, "default.toml")
            .unwrap()
            .plan;
        assert!(!tf_is_output(&s));
        s.model = Model::AccFixed;
        s.lambda = 1.0;
        assert!(tf_is_output(&s));
        s.lambda = 0.0;
        assert!(!tf_is_output(&s));
    }
}
