//! The viewer's state and its egui widgets: the timeline at the bottom, the plan and its controls on
//! the right, the 3-D view (drawn by the renderer's `FramePainter`) in the middle.

use std::cell::RefCell;
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use egui::{Color32, PointerButton, Rect, RichText, Sense, Ui, pos2, vec2};
use glam::Vec3;
use serde_json::json;

use super::command::{COSTS, Command, Field, KEY_COMMANDS, MODELS, cost_name};
use super::error::ViewerError;
use super::planner::{Planned, Planner};
use crate::limits::IMAGE_SIZE;
use crate::render::{
    Camera, CameraMove, CameraOptions, FramePainter, Layers, RenderOptions, Renderer, SceneStatics,
    SequenceOptions, render_sequence,
};
use crate::scene::{Scene, SceneError};
use crate::sim::model::Model;
use crate::sim::snapshot::{Phase, Snapshot, Timeline};

/// Width of the side panel and height of the timeline (points): fixed, so the 3-D view's size
/// follows from the window's.
pub(crate) const SIDE_WIDTH: f32 = 300.0;
pub(crate) const TIMELINE_HEIGHT: f32 = 62.0;

/// Orbit camera on top of the renderer's automatic framing: the direction (azimuth, elevation or
/// the top view, as `pivot render --azimuth/--elevation/--top-view`), a dolly towards the target
/// and a pan of the target. With `dolly` 1 and no pan it is the headless renderer's camera.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Orbit {
    pub base: CameraOptions,
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
    pub top_view: bool,
    /// Distance to the target over the automatic framing's (< 1: closer); in the top view the
    /// half height of the view over the framed one. Within [`DOLLY_RANGE`].
    pub dolly: f32,
    /// The target moved off the framed centre (m, the scene's local axes).
    pub pan: Vec3,
}

/// How far the wheel dollies: from 1/50 of the framed distance to 20 times it.
pub(crate) const DOLLY_RANGE: (f32, f32) = (0.02, 20.0);
/// Degrees of azimuth or elevation per pixel dragged.
pub(crate) const ORBIT_DEG_PER_PX: f64 = 0.3;
/// Dolly per point of scroll: exp(-k), so that a wheel notch (egui: 40 points) is about 15 %.
const DOLLY_PER_SCROLL_POINT: f32 = 0.004;

impl Orbit {
    pub fn new(base: CameraOptions) -> Self {
        Self {
            azimuth_deg: base.azimuth_deg,
            elevation_deg: base.elevation_deg,
            top_view: base.top_view,
            base,
            dolly: 1.0,
            pan: Vec3::ZERO,
        }
    }

    pub fn options(&self) -> CameraOptions {
        CameraOptions {
            azimuth_deg: self.azimuth_deg,
            elevation_deg: self.elevation_deg,
            top_view: self.top_view,
            ..self.base.clone()
        }
    }

    /// Back to the automatic framing of everything (keeps the direction).
    pub fn frame_all(&mut self) {
        self.dolly = 1.0;
        self.pan = Vec3::ZERO;
    }

    /// Scroll of `points` (up: > 0) dollies in, down dollies out.
    pub fn scroll(&mut self, points: f32) {
        let d = self.dolly * (-points * DOLLY_PER_SCROLL_POINT).exp();
        if d.is_finite() {
            self.dolly = d.clamp(DOLLY_RANGE.0, DOLLY_RANGE.1);
        }
    }

    /// The camera of a `w` x `h` view: the renderer's, dollied and panned.
    pub fn camera(&self, statics: &SceneStatics, layers: &Layers, w: u32, h: u32) -> Camera {
        FramePainter::camera_moved(statics, &self.options(), layers, w, h, self.camera_move())
    }

    /// The dolly and pan, as the renderer takes them.
    pub fn camera_move(&self) -> CameraMove {
        CameraMove {
            dolly: self.dolly,
            shift: self.pan,
        }
    }
}

/// What a drag on the 3-D view does, from where it was pressed.
#[derive(Clone, Debug)]
enum DragKind {
    Orbit,
    Pan,
    /// Moves spacecraft `index` (top view), whose initial position was `start`. `undo_turn`
    /// takes a displacement of the drawn position at the press's time back to one of the initial
    /// position (the inverse of the attitude turned by then), so that the spacecraft follows the
    /// pointer at any time, not only at t = 0.
    Move {
        index: usize,
        start: nalgebra::Vector3<f64>,
        undo_turn: nalgebra::Rotation3<f64>,
    },
}

/// A drag under way: everything is measured from the press, so no pixel is lost to egui's drag
/// threshold and the result does not depend on how the motion was split into frames.
#[derive(Clone, Debug)]
struct Drag {
    /// Where the button went down (points).
    origin: egui::Pos2,
    kind: DragKind,
    /// The orbit and camera at the press. While a spacecraft moves, the view keeps this camera
    /// (re-plans would re-frame it under the pointer otherwise).
    orbit: Orbit,
    camera: Camera,
    /// The local frame's origin of `camera` (it moves with each re-plan).
    frame_origin: nalgebra::Vector3<f64>,
}

/// The 3-D view's rectangle (points) and the pixels per point it is drawn at.
struct ViewPixels {
    rect: Rect,
    ppp: f32,
}

impl ViewPixels {
    /// Its size in pixels (at least 1 x 1).
    fn size(&self) -> (u32, u32) {
        (
            (self.rect.width() * self.ppp).round().max(1.0) as u32,
            (self.rect.height() * self.ppp).round().max(1.0) as u32,
        )
    }

    /// The pixel of the view at window point `p`.
    fn of(&self, p: egui::Pos2) -> egui::Pos2 {
        pos2(
            (p.x - self.rect.min.x) * self.ppp,
            (p.y - self.rect.min.y) * self.ppp,
        )
    }
}

/// A camera's screen axes in the scene and the size of a pixel at its target: how a move on the
/// screen maps into the target's plane.
struct ScreenAxes {
    right: Vec3,
    up: Vec3,
    metres_per_pixel: f32,
}

impl ScreenAxes {
    fn of(cam: &Camera) -> Self {
        let depth = (cam.target - cam.eye).dot(cam.forward).max(1e-6);
        Self {
            right: cam.view.row(0).truncate(),
            up: cam.view.row(1).truncate(),
            metres_per_pixel: cam.world_per_pixel(depth),
        }
    }

    /// The move in the target's plane of one of (`dx`, `dy`) pixels (y down).
    fn along(&self, dx: f32, dy: f32) -> Vec3 {
        let wpp = self.metres_per_pixel;
        self.right * (dx * wpp) - self.up * (dy * wpp)
    }
}

/// A headless export of the whole maneuver, on its own thread.
pub(crate) struct Export {
    pub done: Arc<AtomicUsize>,
    pub total: usize,
    pub finished: Arc<AtomicBool>,
    pub result: Arc<std::sync::Mutex<Option<String>>>,
}

/// The snapshot and the camera of the last frame, computed once a frame instead of once per use
/// (a swarm's snapshot and camera fit cost milliseconds each).
#[derive(Default)]
struct FrameCache {
    /// (plan generation, t) and the snapshot there.
    snap: Option<(u64, f64, Rc<Snapshot>)>,
    /// The camera and what it was made for.
    camera: Option<(CameraKey, Camera)>,
}

/// Plan generation, view size, orbit and layers.
type CameraKey = (u64, u32, u32, Orbit, Layers);

/// What the UI asks the window to do after the frame.
#[derive(Default)]
pub(crate) struct Requests {
    /// Save the 3-D view of the presented frame as PNG.
    pub save_view: Option<PathBuf>,
}

pub(crate) struct Viewer {
    /// The scene as edited in the panel.
    pub scene: Scene,
    pub closed_loop: bool,
    pub shown: Planned,
    /// The scene `shown` was planned from.
    pub shown_scene: Scene,
    /// Why the edited scene cannot be planned (the last feasible plan stays on screen).
    pub error: Option<SceneError>,
    pub planner: Planner,
    pub t: f64,
    pub playing: bool,
    pub speed: f64,
    pub looping: bool,
    pub orbit: Orbit,
    pub layers: Layers,
    pub selected: Option<usize>,
    /// The drag under way on the 3-D view.
    drag: Option<Drag>,
    /// The 3-D view's rectangle (points) of the last UI pass.
    pub view_rect: Rect,
    /// Its size in pixels as the window draws it (set by the window each frame).
    pub view_px: (u32, u32),
    pub status: String,
    pub export: Option<Export>,
    pub backend: crate::render::BackendChoice,
    pub requests: Requests,
    pub fps: f64,
    pub gpu: String,
    /// Rotation whose duration the panel edits.
    pub edit_rotation: usize,
    /// Counts the plans shown (keys `cache`).
    generation: u64,
    cache: RefCell<FrameCache>,
}

/// Whether t_f is an output of the planner rather than a setting: the ACC fixed point with the
/// fuel/time trade-off (`final_time = "trade-off"`, lambda > 0; ACC eqs. 9-10).
pub(crate) fn tf_is_output(settings: &crate::sim::model::PlanSettings) -> bool {
    settings.model == Model::AccFixed && settings.lambda > 0.0
}

/// Frames of an export of the whole maneuver.
const EXPORT_FRAMES: usize = 120;

/// Playback speeds (times real time) of the slider and the script.
const SPEED_RANGE: (f64, f64) = (0.1, 1000.0);

/// Renders the maneuver headless into out/view-export/, counting the frames done in `done`;
/// returns what the status line says.
fn export_frames(
    opts: &RenderOptions,
    timeline: &dyn Timeline,
    done: &AtomicUsize,
) -> Result<String, ViewerError> {
    let out = PathBuf::from("out").join("view-export");
    std::fs::create_dir_all(&out).map_err(ViewerError::io(&out))?;
    let mut r = Renderer::new(opts)?;
    let seq = SequenceOptions {
        out_dir: Some(out.clone()),
        frames: EXPORT_FRAMES,
        ..Default::default()
    };
    let rep = render_sequence(&mut r, timeline, &seq, &mut |p| {
        done.store(p.done, Ordering::Relaxed)
    })?;
    Ok(format!(
        "exported {} frames to {}/ ({:.1} frames/s)",
        rep.frames,
        out.display(),
        rep.fps
    ))
}

fn fmt_v(v: &nalgebra::Vector3<f64>) -> String {
    format!("({:.3}, {:.3}, {:.3})", v.x, v.y, v.z)
}

fn phase_fill(p: Phase) -> Color32 {
    match p {
        Phase::SpinUp => Color32::from_rgb(70, 120, 190),
        Phase::Coast => Color32::from_rgb(60, 70, 90),
        Phase::SpinDown => Color32::from_rgb(190, 110, 60),
        Phase::Done => Color32::from_rgb(40, 45, 55),
    }
}

impl Viewer {
    pub fn new(scene: Scene, closed_loop: bool, shown: Planned, camera: CameraOptions) -> Self {
        Self {
            shown_scene: scene.clone(),
            scene,
            closed_loop,
            shown,
            error: None,
            planner: Planner::new(closed_loop),
            t: 0.0,
            playing: false,
            speed: 1.0,
            looping: true,
            orbit: Orbit::new(camera),
            layers: Layers::default(),
            selected: None,
            drag: None,
            view_rect: Rect::NOTHING,
            view_px: (0, 0),
            status: String::new(),
            export: None,
            backend: crate::render::BackendChoice::Auto,
            requests: Requests::default(),
            fps: 0.0,
            gpu: String::new(),
            edit_rotation: 0,
            generation: 0,
            cache: RefCell::new(FrameCache::default()),
        }
    }

    pub fn duration(&self) -> f64 {
        self.shown.statics.duration
    }

    /// The shown plan's snapshot at the current time.
    pub fn snapshot(&self) -> Rc<Snapshot> {
        let mut c = self.cache.borrow_mut();
        if let Some((g, t, s)) = &c.snap
            && *g == self.generation
            && t.to_bits() == self.t.to_bits()
        {
            return s.clone();
        }
        let s = Rc::new(self.shown.timeline.snapshot(self.t));
        c.snap = Some((self.generation, self.t, s.clone()));
        s
    }

    pub fn set_time(&mut self, t: f64) {
        let d = self.duration();
        self.t = if t.is_finite() { t.clamp(0.0, d) } else { 0.0 };
    }

    /// One step of the arrow keys: a frame at 60 frames/s of the current speed, at least 1/1000 of
    /// the maneuver.
    fn step(&self) -> f64 {
        (self.speed / 60.0).max(self.duration() / 1000.0)
    }

    /// Re-plan the edited scene (on the worker).
    pub fn replan(&mut self) {
        self.planner.request(self.scene.clone());
    }

    /// Takes a finished plan, if one arrived.
    pub fn receive(&mut self, answer: Option<super::planner::Answer>) {
        let Some(a) = answer else { return };
        if a.generation < self.planner.requested {
            return;
        }
        match a.result {
            Ok(p) => {
                self.shown = p;
                self.generation += 1;
                self.shown_scene = self.scene.clone();
                self.error = None;
                let d = self.duration();
                self.t = self.t.min(d);
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// Advances playback by `dt` seconds of wall time.
    pub fn advance(&mut self, dt: f64) {
        if !self.playing {
            return;
        }
        let d = self.duration();
        let mut t = self.t + dt * self.speed;
        if t >= d {
            if self.looping && d > 0.0 {
                t %= d;
            } else {
                t = d;
                self.playing = false;
            }
        }
        self.t = t;
    }

    /// Carries out `cmd`; true when it edited the scene (the caller re-plans).
    pub fn apply(&mut self, cmd: Command) -> bool {
        match cmd {
            Command::Seek(t) => {
                self.playing = false;
                self.set_time(t);
            }
            Command::Scrub(t) => self.set_time(t),
            Command::Play => self.playing = true,
            Command::Pause => self.playing = false,
            Command::TogglePlay => self.toggle_play(),
            Command::StepBack => self.set_time(self.t - self.step()),
            Command::StepForward => self.set_time(self.t + self.step()),
            Command::ToStart => self.set_time(0.0),
            Command::ToEnd => self.set_time(self.duration()),
            Command::Speed(s) => self.speed = s.clamp(SPEED_RANGE.0, SPEED_RANGE.1),
            Command::Looping(on) => self.looping = on,
            Command::FrameAll => self.orbit.frame_all(),
            Command::ToggleTopView => self.orbit.top_view = !self.orbit.top_view,
            Command::Layers(l) => self.layers = l,
            Command::Select(i) => self.selected = i,
            Command::SaveView => {
                let p = PathBuf::from("out").join(format!("view-t{:.2}.png", self.t));
                self.requests.save_view = Some(p);
            }
            Command::Export => self.start_export(),
            edit => return self.edit(edit),
        }
        false
    }

    /// The commands that edit the scene; true when one did.
    fn edit(&mut self, cmd: Command) -> bool {
        match cmd {
            Command::Mu(mu) => self.scene.plan.mu = mu,
            Command::Duration(d) => {
                let k = self.edited_rotation();
                if let Some(r) = self.scene.rotations.get_mut(k) {
                    r.duration = d;
                }
            }
            Command::Cost(c) => self.scene.plan.cost = c,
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

    /// The rotation whose duration an edit sets: the one under way.
    fn edited_rotation(&self) -> usize {
        self.rotation_now()
            .min(self.scene.rotations.len().saturating_sub(1))
    }

    fn toggle_play(&mut self) {
        if !self.playing && self.t >= self.duration() {
            self.t = 0.0;
        }
        self.playing = !self.playing;
    }

    /// The rotation under way at the current time.
    pub fn rotation_now(&self) -> usize {
        let n = self.shown.plan.rotations.len();
        self.snapshot().rotation_index.min(n.saturating_sub(1))
    }

    /// The plan panel's numbers (what `plan-json` writes).
    pub fn panel_json(&self) -> serde_json::Value {
        let k = self.rotation_now();
        let r = &self.shown.plan.rotations[k];
        let snap = self.snapshot();
        let names: Vec<&str> = self
            .shown
            .plan
            .spacecraft
            .iter()
            .map(|s| s.name.as_str())
            .collect();
        let final_fuel: Vec<f64> = {
            let used = self.shown.plan.cumulative_fuel_used();
            self.shown
                .plan
                .spacecraft
                .iter()
                .zip(used)
                .map(|(s, u)| s.fuel - u)
                .collect()
        };
        json!({
            "t": self.t,
            "mu": self.shown.plan.settings.mu,
            "model": self.shown.plan.settings.model.name(),
            "rotation": k,
            "rotation_point": [r.rotation_point.x, r.rotation_point.y, r.rotation_point.z],
            "limiting_spacecraft": names.get(r.limiting_spacecraft),
            "pulse_fraction": r.profile.pulse_fraction(),
            "case": r.root_case.number(),
            "tf_min": r.tf_min,
            "cost": r.cost,
            "fuel_now": snap.spacecraft.iter().map(|s| s.fuel).collect::<Vec<_>>(),
            "fuel_end": final_fuel,
            "error": self.error.as_ref().map(|e| e.to_string()),
            "edited_mu": self.scene.plan.mu,
            "selected": self.selected,
            "top_view": self.orbit.top_view,
            "playing": self.playing,
            "t_f": r.profile.duration,
            "duration_editable": !tf_is_output(&self.scene.plan),
            // Initial positions of the scene the shown plan was made from (m).
            "positions": self
                .shown_scene
                .spacecraft
                .iter()
                .map(|s| [s.position.x, s.position.y, s.position.z])
                .collect::<Vec<_>>(),
        })
    }

    /// Builds the whole UI; returns nothing, the 3-D view's rectangle is in `view_rect`.
    pub fn ui(&mut self, ui: &mut Ui) {
        let mut dirty = false;
        // The window pass clears to the 3-D view's background; the panels paint their own.
        let frame = egui::Frame::side_top_panel(ui.style());
        egui::Panel::bottom("timeline")
            .frame(frame)
            .min_size(TIMELINE_HEIGHT)
            .resizable(false)
            .show(ui, |ui| self.timeline(ui));
        egui::Panel::right("side")
            .frame(frame)
            .exact_size(SIDE_WIDTH)
            .resizable(false)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    dirty |= self.side(ui);
                });
            });
        egui::CentralPanel::no_frame().show(ui, |ui| {
            let rect = ui.available_rect_before_wrap();
            self.view_rect = rect;
            let resp = ui.allocate_rect(rect, Sense::click_and_drag());
            dirty |= self.view_input(ui, &resp, rect);
            self.paint_selection(ui, rect);
        });
        if !ui.ctx().egui_wants_keyboard_input() {
            for (k, cmd) in KEY_COMMANDS {
                if ui.input(|i| i.key_pressed(k)) {
                    dirty |= self.apply(cmd);
                }
            }
        }
        if dirty {
            self.replan();
        }
    }

    fn timeline(&mut self, ui: &mut Ui) {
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
            painter.rect_filled(r, 0.0, phase_fill(p));
        }
        for &b in &self.shown.statics.info.rotation_boundaries {
            let x = x_of(b);
            painter.line_segment(
                [pos2(x, bar.min.y), pos2(x, bar.max.y)],
                egui::Stroke::new(2.0, Color32::from_rgb(230, 230, 240)),
            );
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
        let snap = self.snapshot();
        // Whole: where the row is too narrow it goes onto the next one.
        ui.add(
            egui::Label::new(
                RichText::new(format!(
                    "t = {:.2} / {:.2} s   rotation {}/{}   {}",
                    self.t,
                    self.duration(),
                    snap.rotation_index + 1,
                    self.shown.plan.rotations.len(),
                    snap.phase.label()
                ))
                .monospace(),
            )
            .wrap_mode(egui::TextWrapMode::Extend),
        );
    }

    /// The side panel; true when the scene was edited.
    fn side(&mut self, ui: &mut Ui) -> bool {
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
        ui.label(format!(
            "{} · rotation {}/{} · {flight}",
            plan.settings.model.name(),
            k + 1,
            plan.rotations.len(),
        ));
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
                    dirty |= self.choice(ui, (COSTS, cost), cost_name, Command::Cost)
                });
                ui.end_row();
                ui.label("model");
                let model = self.scene.plan.model;
                // Wraps where the names do not fit on one row.
                ui.horizontal_wrapped(|ui| {
                    dirty |= self.choice(ui, (MODELS, model), Model::name, Command::Model)
                });
                ui.end_row();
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

    /// One selectable button per value of `all`, `current` selected; true when another was
    /// chosen.
    fn choice<T: Copy + PartialEq, const N: usize>(
        &mut self,
        ui: &mut Ui,
        (all, current): ([T; N], T),
        name: fn(T) -> &'static str,
        command: fn(T) -> Command,
    ) -> bool {
        let mut dirty = false;
        for v in all {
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

    /// Fuel now and at the end, a row a spacecraft (the first 12); a click on a name selects it.
    fn fuel_table(&mut self, ui: &mut Ui) {
        let snap = self.snapshot();
        let used = self.shown.plan.cumulative_fuel_used();
        ui.label(RichText::new("fuel (kg): now / end").strong());
        egui::Grid::new("fuel")
            .num_columns(3)
            .spacing([10.0, 1.0])
            .show(ui, |ui| {
                let n = self.shown.plan.spacecraft.len();
                let shown = n.min(12);
                for (i, u) in used.iter().enumerate().take(shown) {
                    let sel = self.selected == Some(i);
                    if ui.selectable_label(sel, self.name_of(i)).clicked() {
                        self.apply(Command::Select(if sel { None } else { Some(i) }));
                    }
                    let f0 = self.shown.plan.spacecraft[i].fuel;
                    ui.label(RichText::new(format!("{:.4}", snap.spacecraft[i].fuel)).monospace());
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
        let snap = self.snapshot();
        let s = &snap.spacecraft[i];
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

    pub fn poll_export(&mut self) {
        if let Some(ex) = &self.export
            && ex.finished.load(Ordering::Acquire)
        {
            let msg = ex.result.lock().ok().and_then(|mut m| m.take());
            self.status = msg.unwrap_or_default();
            self.export = None;
        }
    }

    /// Renders the whole maneuver headless (`render_sequence`) into out/view-export/.
    pub fn start_export(&mut self) {
        let opts = self.export_options();
        let timeline = self.shown.timeline.clone();
        let export = Export {
            done: Arc::new(AtomicUsize::new(0)),
            total: EXPORT_FRAMES,
            finished: Arc::new(AtomicBool::new(false)),
            result: Arc::new(std::sync::Mutex::new(None)),
        };
        let (done, finished, result) = (
            export.done.clone(),
            export.finished.clone(),
            export.result.clone(),
        );
        let spawned = std::thread::Builder::new()
            .name("pivot-view-export".into())
            .spawn(move || {
                let msg = export_frames(&opts, timeline.as_ref(), &done);
                if let Ok(mut m) = result.lock() {
                    *m = Some(msg.unwrap_or_else(|e| format!("export failed: {e}")));
                }
                finished.store(true, Ordering::Release);
            });
        match spawned {
            Ok(_) => self.export = Some(export),
            Err(e) => self.status = format!("export failed: {e}"),
        }
    }

    /// The headless renderer's options for what the window's 3-D view shows, at its size.
    fn export_options(&self) -> RenderOptions {
        let (w, h) = match self.view_px {
            (0, _) | (_, 0) => (
                self.view_rect.width().round() as u32,
                self.view_rect.height().round() as u32,
            ),
            px => px,
        };
        RenderOptions {
            width: w.clamp(IMAGE_SIZE.min.0, IMAGE_SIZE.max.0),
            height: h.clamp(IMAGE_SIZE.min.1, IMAGE_SIZE.max.1),
            camera: self.orbit.options(),
            // What the window shows: its zoom and pan too.
            camera_move: self.orbit.camera_move(),
            backend: self.backend,
            layers: self.layers,
            ..Default::default()
        }
    }

    /// The view's camera at its size in pixels.
    pub fn camera(&self, w: u32, h: u32) -> Camera {
        if let Some(d) = &self.drag
            && matches!(d.kind, DragKind::Move { .. })
            && d.camera.width == w
            && d.camera.height == h
        {
            let delta = self.shown.statics.origin - d.frame_origin;
            return d
                .camera
                .rebased(Vec3::new(delta.x as f32, delta.y as f32, delta.z as f32));
        }
        let key = (self.generation, w, h, self.orbit.clone(), self.layers);
        let mut c = self.cache.borrow_mut();
        if let Some((k, cam)) = &c.camera
            && *k == key
        {
            return cam.clone();
        }
        let cam = self.orbit.camera(&self.shown.statics, &self.layers, w, h);
        c.camera = Some((key, cam.clone()));
        cam
    }

    /// A ring around the selected spacecraft (window only; the 3-D view itself stays the
    /// renderer's image).
    fn paint_selection(&self, ui: &Ui, rect: Rect) {
        let Some(i) = self.selected else { return };
        let ppp = ui.ctx().pixels_per_point();
        let (w, h) = ViewPixels { rect, ppp }.size();
        let cam = self.camera(w, h);
        let st = &self.shown.statics;
        let snap = self.snapshot();
        let Some(s) = snap.spacecraft.get(i) else {
            return;
        };
        if let Some((x, y, depth)) = cam.project(st.local(&s.position)) {
            let r = (st.sphere_radius / cam.world_per_pixel(depth)).max(6.0) / ppp + 5.0;
            let c = rect.min + vec2(x / ppp, y / ppp);
            ui.painter_at(rect).circle_stroke(
                c,
                r,
                egui::Stroke::new(2.0, Color32::from_rgb(240, 240, 255)),
            );
        }
    }

    /// Index of the spacecraft drawn under `p` (pixels of the view), if any.
    fn pick(&self, cam: &Camera, p: egui::Pos2) -> Option<usize> {
        let st = &self.shown.statics;
        let snap = self.snapshot();
        let mut best = None;
        for (i, s) in snap.spacecraft.iter().enumerate().take(st.n) {
            let Some((x, y, depth)) = cam.project(st.local(&s.position)) else {
                continue;
            };
            let r = (st.sphere_radius / cam.world_per_pixel(depth)).max(10.0);
            let d = ((x - p.x).powi(2) + (y - p.y).powi(2)).sqrt();
            if d <= r && best.is_none_or(|(_, bd)| d < bd) {
                best = Some((i, d));
            }
        }
        best.map(|(i, _)| i)
    }

    /// The attitude the formation has turned through by the current time: the rotations of the
    /// sequence done so far, then the current one's angle turned. A rigid turn about a fixed
    /// point moves a displacement of the initial position by this rotation.
    fn attitude(&self) -> nalgebra::Rotation3<f64> {
        let snap = self.snapshot();
        let rotations = &self.scene.rotations;
        let done = snap.rotation_index.min(rotations.len());
        let mut turn = nalgebra::Rotation3::identity();
        for r in &rotations[..done] {
            turn = nalgebra::Rotation3::from_axis_angle(&r.axis, r.angle) * turn;
        }
        if let Some(axis) = nalgebra::Unit::try_new(snap.axis, 1e-12) {
            turn = nalgebra::Rotation3::from_axis_angle(&axis, snap.angle_turned) * turn;
        }
        turn
    }

    /// Mouse on the 3-D view; true when a spacecraft was moved.
    ///
    /// Left drag orbits (in the top view it moves the spacecraft pressed on, or pans), right or
    /// middle drag and shift + left drag pan, the wheel dollies, a click selects, a double click
    /// frames everything.
    fn view_input(&mut self, ui: &Ui, resp: &egui::Response, rect: Rect) -> bool {
        let view = ViewPixels {
            rect,
            ppp: ui.ctx().pixels_per_point(),
        };
        if resp.double_clicked() {
            self.apply(Command::FrameAll);
        } else if resp.clicked()
            && let Some(p) = resp.interact_pointer_pos()
        {
            let (w, h) = view.size();
            let picked = self.pick(&self.camera(w, h), view.of(p));
            self.apply(Command::Select(picked));
        }
        if resp.drag_started()
            && let Some(origin) = ui
                .input(|i| i.pointer.press_origin())
                .or(resp.interact_pointer_pos())
        {
            let shift = ui.input(|i| i.modifiers.shift);
            self.start_drag(resp, origin, shift, &view);
        }
        let mut moved = false;
        if resp.dragged()
            && let Some(p) = resp.interact_pointer_pos()
        {
            moved = self.drag_to(p, view.ppp);
        }
        if !resp.dragged() {
            self.drag = None;
        }
        if resp.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.zoom(scroll, ui.input(|i| i.pointer.hover_pos()), &view);
            }
        }
        moved
    }

    /// A drag pressed at `origin` (points): what it does follows from the button, shift and
    /// what is under the pointer.
    fn start_drag(
        &mut self,
        resp: &egui::Response,
        origin: egui::Pos2,
        shift: bool,
        view: &ViewPixels,
    ) {
        let (w, h) = view.size();
        let camera = self.camera(w, h);
        let primary = resp.dragged_by(PointerButton::Primary);
        let secondary =
            resp.dragged_by(PointerButton::Secondary) || resp.dragged_by(PointerButton::Middle);
        let grabbed = (primary && !shift && self.orbit.top_view)
            .then(|| self.pick(&camera, view.of(origin)))
            .flatten()
            .filter(|&i| i < self.scene.spacecraft.len());
        let kind = if let Some(index) = grabbed {
            self.apply(Command::Select(Some(index)));
            Some(DragKind::Move {
                index,
                start: self.scene.spacecraft[index].position,
                undo_turn: self.attitude().inverse(),
            })
        } else if secondary || (primary && (shift || self.orbit.top_view)) {
            Some(DragKind::Pan)
        } else if primary {
            Some(DragKind::Orbit)
        } else {
            None
        };
        self.drag = kind.map(|kind| Drag {
            origin,
            kind,
            orbit: self.orbit.clone(),
            camera,
            frame_origin: self.shown.statics.origin,
        });
    }

    /// The drag under way is at `p` (points): orbit, pan or move by what it moved since the
    /// press; true when a spacecraft moved.
    fn drag_to(&mut self, p: egui::Pos2, ppp: f32) -> bool {
        let Some(d) = &self.drag else { return false };
        let dp = (p - d.origin) * ppp;
        let ax = ScreenAxes::of(&d.camera);
        let wpp = ax.metres_per_pixel;
        let (index, to) = match &d.kind {
            DragKind::Orbit => {
                self.orbit.azimuth_deg = d.orbit.azimuth_deg - dp.x as f64 * ORBIT_DEG_PER_PX;
                self.orbit.elevation_deg =
                    (d.orbit.elevation_deg + dp.y as f64 * ORBIT_DEG_PER_PX).clamp(-89.0, 89.0);
                return false;
            }
            DragKind::Pan => {
                // The scene follows the pointer: the target moves the other way.
                self.orbit.pan = d.orbit.pan - ax.right * (dp.x * wpp) + ax.up * (dp.y * wpp);
                return false;
            }
            DragKind::Move {
                index,
                start,
                undo_turn,
            } => {
                let m = ax.along(dp.x, dp.y);
                let m = nalgebra::Vector3::new(m.x as f64, m.y as f64, m.z as f64);
                (*index, start + undo_turn * m)
            }
        };
        let moves = (self.scene.spacecraft.get(index)).is_some_and(|sc| sc.position != to);
        moves && self.apply(Command::MoveSpacecraft { index, to })
    }

    /// The wheel turned by `scroll` points with the pointer at `pointer`: dolly towards it, so
    /// that the point of the target's plane under it stays there.
    fn zoom(&mut self, scroll: f32, pointer: Option<egui::Pos2>, view: &ViewPixels) {
        let (w, h) = view.size();
        let cam = self.camera(w, h);
        let before = self.orbit.dolly;
        self.orbit.scroll(scroll);
        // The view of that plane scales by `before / dolly` about the target's pixel, so the
        // target moves (1 - dolly / before) of the way to the point.
        if let (Some(p), Some((tx, ty, _))) = (pointer, cam.project(cam.target)) {
            let p = view.of(p);
            let to_point = ScreenAxes::of(&cam).along(p.x - tx, p.y - ty);
            let pull = 1.0 - self.orbit.dolly / before;
            if pull.is_finite() {
                self.orbit.pan += to_point * pull;
            }
        }
    }

    /// The 3-D view's camera (what `camera-json` writes): `view` is its rectangle in window
    /// pixels. Positions are world coordinates (m).
    pub fn camera_json(&self, view: [u32; 4]) -> serde_json::Value {
        let [_, _, w, h] = view;
        let cam = self.camera(w.max(1), h.max(1));
        let o = &self.shown.statics.origin;
        let world = |v: Vec3| [o.x + v.x as f64, o.y + v.y as f64, o.z + v.z as f64];
        let ax = ScreenAxes::of(&cam);
        let wpp = ax.metres_per_pixel;
        json!({
            "view": view,
            "azimuth_deg": self.orbit.azimuth_deg,
            "elevation_deg": self.orbit.elevation_deg,
            "top_view": self.orbit.top_view,
            "fov_deg": self.orbit.base.fov_deg,
            "dolly": self.orbit.dolly,
            "pan": self.orbit.pan.to_array(),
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
}
