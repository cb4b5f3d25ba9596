//! The viewer: its panels, [`Viewer::apply`] (every [`Command`] is carried out there), the
//! window's layout (the timeline at the bottom, the side panel on the right, the 3-D view in the
//! middle) and the JSON the script writes.

use std::path::PathBuf;
use std::rc::Rc;

use egui::{Rect, Sense, Ui};
use glam::Vec3;
use serde_json::json;

use super::camera::{CameraPanel, Seen};
use super::fuel::SpacecraftPanel;
use super::output::OutputPanel;
use super::plan::{PlanEditor, tf_is_output};
use super::playback::Playback;
use super::pointer::ScreenAxes;
use super::shown::Shown;
use crate::jobs::ExportJob;
use crate::limits::IMAGE_SIZE;
use crate::render::{Backend, Camera, CameraOptions, RenderOptions};
use crate::scene::Scene;
use crate::sim::campaign::Strategy;
use crate::sim::snapshot::{Snapshot, SparseSnapshot};
use crate::viewer::command::{Command, KEY_COMMANDS};
use crate::viewer::layout::{SIDE_WIDTH, SidePanel, TIMELINE_HEIGHT};
use crate::viewer::planner::{Answer, Planned};

/// The viewer's panels, each with its own state.
pub(crate) struct Viewer {
    pub plan: PlanEditor,
    pub shown: Shown,
    pub playback: Playback,
    pub camera: CameraPanel,
    pub spacecraft: SpacecraftPanel,
    pub output: OutputPanel,
    /// Where the side panel's contents went in the last UI pass.
    pub side: SidePanel,
}

impl Viewer {
    pub fn new(
        scene: Scene,
        closed_loop: bool,
        shown: Planned,
        (camera, backend): (CameraOptions, Backend),
    ) -> Self {
        let strategy = shown.strategy;
        Self {
            shown: Shown::new(shown, scene.clone()),
            plan: PlanEditor::new(scene, closed_loop, strategy),
            playback: Playback::default(),
            camera: CameraPanel::new(camera),
            spacecraft: SpacecraftPanel::default(),
            output: OutputPanel::new(backend),
            side: SidePanel::default(),
        }
    }

    /// The selected spacecraft.
    pub fn selected(&self) -> Option<usize> {
        self.spacecraft.selected
    }

    /// A swarm's sparse snapshot now (see [`Shown::sparse`]).
    pub fn sparse(&self) -> Option<Rc<SparseSnapshot>> {
        self.shown.sparse(self.playback.t, self.selected())
    }

    /// The snapshot's time, rotation, phase and campaign now (see [`Shown::now`]).
    pub fn now(&self) -> Rc<Snapshot> {
        self.shown.now(self.playback.t, self.selected())
    }

    /// The whole snapshot now.
    pub fn snapshot(&self) -> Rc<Snapshot> {
        self.shown.snapshot(self.playback.t)
    }

    /// The view's camera at its size in pixels.
    pub fn camera(&self, w: u32, h: u32) -> Camera {
        self.camera.camera(&self.shown, w, h)
    }

    /// The rotation under way now.
    fn rotation_now(&self) -> usize {
        self.shown.rotation_now(self.playback.t, self.selected())
    }

    /// Re-plan the edited scene (on the worker).
    pub fn replan(&mut self) {
        self.plan.replan();
    }

    /// Takes a finished plan, if one arrived.
    pub fn receive(&mut self, answer: Option<Answer>) {
        if self.plan.receive(answer, &mut self.shown) {
            self.playback.t = self.playback.t.min(self.shown.duration());
        }
    }

    /// Advances playback by `dt` seconds of wall time.
    pub fn advance(&mut self, dt: f64) {
        self.playback.advance(dt, self.shown.duration());
    }

    /// Carries out `cmd`; true when it edited the scene (the caller re-plans).
    pub fn apply(&mut self, cmd: Command) -> bool {
        let d = self.shown.duration();
        let p = &mut self.playback;
        match cmd {
            Command::Seek(t) => {
                p.playing = false;
                p.set_time(t, d);
            }
            Command::Scrub(t) => p.set_time(t, d),
            Command::Play => p.playing = true,
            Command::Pause => p.playing = false,
            Command::TogglePlay => p.toggle(d),
            Command::StepBack => p.set_time(p.t - p.step(d), d),
            Command::StepForward => p.set_time(p.t + p.step(d), d),
            Command::ToStart => p.set_time(0.0, d),
            Command::ToEnd => p.set_time(d, d),
            Command::Speed(s) => p.set_speed(s),
            Command::Looping(on) => p.looping = on,
            Command::FrameAll => self.camera.orbit.frame_all(),
            Command::ToggleTopView => self.camera.orbit.top_view ^= true,
            Command::Layers(l) => self.camera.layers = l,
            Command::Select(i) => self.spacecraft.selected = i,
            Command::SaveView => self.output.save_view(p.t),
            Command::Export => {
                let opts = self.export_options();
                let timeline = self.shown.planned.timeline.clone();
                self.output.start_export(opts, timeline);
            }
            Command::ExportHtml => {
                let job = ExportJob::html(
                    PathBuf::from("out").join("view-replay.html"),
                    self.plan.closed_loop,
                    self.shown.planned.strategy,
                );
                self.output.start_replay(job, self.shown.scene.clone());
            }
            edit => {
                let k = self.rotation_now();
                return self.plan.edit(edit, k);
            }
        }
        false
    }

    /// Carries out `cmds`, in order; re-plans once if one edited the scene.
    fn apply_all(&mut self, cmds: Vec<Command>) {
        let mut dirty = false;
        for c in cmds {
            dirty |= self.apply(c);
        }
        if dirty {
            self.replan();
        }
    }

    /// The strategies the scene's campaign lists (none without a campaign).
    pub fn strategies(&self) -> Vec<Strategy> {
        self.plan.strategies()
    }

    /// Builds the whole UI; the 3-D view's rectangle goes to `camera.view_rect`, the side
    /// panel's place to `side`.
    pub fn ui(&mut self, ui: &mut Ui) {
        let mut out = Vec::new();
        // The window pass clears to the 3-D view's background; the panels paint their own.
        let frame = egui::Frame::side_top_panel(ui.style());
        let now = (&self.shown, self.selected());
        egui::Panel::bottom("timeline")
            .frame(frame)
            .min_size(TIMELINE_HEIGHT)
            .resizable(false)
            .show(ui, |ui| self.playback.ui(ui, now, &mut out));
        egui::Panel::right("side")
            .frame(frame)
            .exact_size(SIDE_WIDTH)
            .resizable(false)
            .show(ui, |ui| {
                self.side = SidePanel::of(ui, &frame);
                egui::ScrollArea::vertical().show(ui, |ui| self.side_panel(ui, &mut out));
            });
        egui::CentralPanel::no_frame().show(ui, |ui| {
            let rect = ui.available_rect_before_wrap();
            self.camera.view_rect = rect;
            let resp = ui.allocate_rect(rect, Sense::click_and_drag());
            let seen = Seen {
                shown: &self.shown,
                t: self.playback.t,
                selected: self.spacecraft.selected,
                scene: &self.plan.scene,
            };
            self.camera.input(ui, &resp, rect, &seen, &mut out);
            self.camera.paint_selection(ui, rect, &seen);
        });
        if !ui.ctx().egui_wants_keyboard_input() {
            for (k, cmd) in KEY_COMMANDS {
                if ui.input(|i| i.key_pressed(k)) {
                    out.push(cmd);
                }
            }
        }
        self.apply_all(out);
    }

    /// The side panel: the plan and its controls, the spacecraft, the layers, the output.
    fn side_panel(&mut self, ui: &mut Ui, out: &mut Vec<Command>) {
        let now = (self.playback.t, self.selected());
        self.plan.ui(ui, &self.shown, now, out);
        ui.separator();
        let shown = (&self.shown, self.playback.t);
        self.spacecraft.ui(ui, shown, &self.plan.scene, out);
        ui.separator();
        let campaign = self.shown.planned.strategy.is_some();
        let thrusters = self
            .plan
            .scene
            .spacecraft
            .iter()
            .any(|s| s.thrusters.is_some());
        self.camera.ui(ui, (campaign, thrusters), out);
        ui.separator();
        self.output.ui(ui, out);
    }

    /// The headless renderer's options for what the window's 3-D view shows, at its size.
    fn export_options(&self) -> RenderOptions {
        let c = &self.camera;
        let (w, h) = match c.view_px {
            (0, _) | (_, 0) => (
                c.view_rect.width().round() as u32,
                c.view_rect.height().round() as u32,
            ),
            px => px,
        };
        RenderOptions {
            width: w.clamp(IMAGE_SIZE.min.0, IMAGE_SIZE.max.0),
            height: h.clamp(IMAGE_SIZE.min.1, IMAGE_SIZE.max.1),
            camera: c.orbit.options(),
            // What the window shows: its zoom and pan too.
            camera_move: c.orbit.camera_move(),
            backend: self.output.backend,
            layers: c.layers,
            ..Default::default()
        }
    }

    /// The plan panel's numbers (what `plan-json` writes).
    pub fn panel_json(&self) -> serde_json::Value {
        let k = self.rotation_now();
        let planned = &self.shown.planned;
        let r = &planned.plan.rotations[k];
        let snap = self.now();
        let names: Vec<&str> = planned
            .plan
            .spacecraft
            .iter()
            .map(|s| s.name.as_str())
            .collect();
        let final_fuel: Vec<f64> = (planned.plan.spacecraft.iter())
            .zip(&planned.fuel_used)
            .map(|(s, u)| s.fuel - u)
            .collect();
        let (t, selected) = (self.playback.t, self.selected());
        let fuel_now: Vec<f64> = (0..names.len())
            .map(|i| self.shown.fuel_now(t, selected, i))
            .collect();
        json!({
            "t": t,
            "mu": planned.plan.settings.mu,
            "model": planned.plan.settings.model.as_str(),
            "rotation": k,
            "rotation_point": [r.rotation_point.x, r.rotation_point.y, r.rotation_point.z],
            "limiting_spacecraft": names.get(r.limiting_spacecraft),
            "pulse_fraction": r.profile.pulse_fraction(),
            "case": r.root_case.number(),
            "tf_min": r.tf_min,
            "cost": r.cost,
            "fuel_now": fuel_now,
            "fuel_end": final_fuel,
            "error": self.plan.error.as_ref().map(|e| e.to_string()),
            "edited_mu": self.plan.scene.plan.mu,
            "selected": selected,
            "top_view": self.camera.orbit.top_view,
            "playing": self.playback.playing,
            "t_f": r.profile.duration,
            "strategy": planned.strategy.map(|s| s.as_str()),
            "retarget": snap.campaign.as_ref().map(|c| c.retarget),
            "retargets": snap.campaign.as_ref().map(|c| c.retargets),
            "duration_editable": !tf_is_output(&self.plan.scene.plan),
            // Initial positions of the scene the shown plan was made from (m).
            "positions": self
                .shown
                .scene
                .spacecraft
                .iter()
                .map(|s| [s.position.x, s.position.y, s.position.z])
                .collect::<Vec<_>>(),
        })
    }

    /// The 3-D view's camera (what `camera-json` writes): `view` is its rectangle in window
    /// pixels. Positions are world coordinates (m).
    pub fn camera_json(&self, view: [u32; 4]) -> serde_json::Value {
        let [_, _, w, h] = view;
        let cam = self.camera(w.max(1), h.max(1));
        let o = &self.shown.planned.statics.origin;
        let world = |v: Vec3| [o.x + v.x as f64, o.y + v.y as f64, o.z + v.z as f64];
        let ax = ScreenAxes::of(&cam);
        let wpp = ax.metres_per_pixel;
        let orbit = &self.camera.orbit;
        json!({
            "view": view,
            "azimuth_deg": orbit.azimuth_deg,
            "elevation_deg": orbit.elevation_deg,
            "top_view": orbit.top_view,
            "fov_deg": orbit.base.fov_deg,
            "dolly": orbit.dolly,
            "pan": orbit.pan.to_array(),
            "distance": cam.distance(),
            "half_height": wpp * h as f32 * 0.5,
            "target": world(cam.target),
            "eye": world(cam.eye),
            "right": ax.right.to_array(),
            "up": ax.up.to_array(),
            "metres_per_pixel": wpp,
            // Where the target is drawn, in window pixels (the framing may put it off the
            // view's centre).
            "target_px": cam
                .project(cam.target)
                .map(|(x, y, _)| [view[0] as f32 + x, view[1] as f32 + y]),
        })
    }

    /// The 3-D view's rectangle (points) of the last UI pass.
    pub fn view_rect(&self) -> Rect {
        self.camera.view_rect
    }
}
