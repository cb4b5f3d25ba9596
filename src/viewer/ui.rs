//! The viewer's state and its egui widgets: the timeline at the bottom, the plan and its controls on
//! the right, the 3-D view (drawn by the renderer's `FramePainter`) in the middle.
//!
//! Here: the state, [`Viewer::apply`] (every [`Command`] is carried out there), the camera and
//! the JSON the script writes; [`panels`]: the widgets; [`pointer`]: the mouse on the 3-D view.

use std::cell::RefCell;
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use egui::{Color32, PointerButton, Rect, RichText, Sense, Ui, pos2, vec2};
use glam::Vec3;
use serde_json::json;

use super::command::{Command, Field, KEY_COMMANDS};
use super::error::ViewerError;
use super::planner::{Planned, Planner};
use crate::limits::IMAGE_SIZE;
use crate::render::{
    Camera, CameraMove, CameraOptions, Layers, RenderOptions, Renderer, SceneStatics,
    SequenceOptions, ViewTarget, render_sequence,
};
use crate::scene::{Scene, SceneError};
use crate::sim::model::{Cost, Model};
use crate::sim::snapshot::{Snapshot, SpacecraftState, SparseSnapshot, Timeline};
use pointer::{Drag, DragKind, ScreenAxes};

mod panels;
mod pointer;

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
        let mv = self.camera_move();
        ViewTarget::framed(statics, &self.options(), layers, (w, h), mv).camera
    }

    /// The dolly and pan, as the renderer takes them.
    pub fn camera_move(&self) -> CameraMove {
        CameraMove {
            dolly: self.dolly,
            shift: self.pan,
        }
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
    /// A swarm's sparse snapshot: (plan generation, t, selected) and the snapshot there.
    sparse: Option<(u64, f64, Option<usize>, Rc<SparseSnapshot>)>,
    /// Its snapshot part (the detailed spacecraft's states) on its own.
    light: Option<(u64, f64, Rc<Snapshot>)>,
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
    pub backend: crate::render::Backend,
    pub requests: Requests,
    pub fps: f64,
    pub gpu: String,
    /// Rotation whose duration the panel edits.
    pub edit_rotation: usize,
    /// A campaign scene: the strategy asked for (the shown one is `shown.strategy`).
    pub strategy: Option<crate::sim::campaign::Strategy>,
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

impl Viewer {
    pub fn new(scene: Scene, closed_loop: bool, shown: Planned, camera: CameraOptions) -> Self {
        let strategy = shown.strategy;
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
            backend: crate::render::Backend::Auto,
            requests: Requests::default(),
            fps: 0.0,
            gpu: String::new(),
            edit_rotation: 0,
            strategy,
            generation: 0,
            cache: RefCell::new(FrameCache::default()),
        }
    }

    pub fn duration(&self) -> f64 {
        self.shown.statics.duration
    }

    /// A swarm's sparse snapshot at the current time (statics of a point cloud only): its
    /// detailed spacecraft, the fuel table's rows and the selected one, in index order.
    pub fn sparse(&self) -> Option<Rc<SparseSnapshot>> {
        let cs = self.shown.statics.cloud.as_ref()?;
        let mut c = self.cache.borrow_mut();
        if let Some((g, t, sel, s)) = &c.sparse
            && *g == self.generation
            && t.to_bits() == self.t.to_bits()
            && *sel == self.selected
        {
            return Some(s.clone());
        }
        let mut which = cs.detail.clone();
        which.extend(self.shown.table_rows.iter().copied().chain(self.selected));
        which.sort_unstable();
        which.dedup();
        let s = Rc::new(self.shown.timeline.sparse_snapshot(self.t, &which));
        c.sparse = Some((self.generation, self.t, self.selected, s.clone()));
        Some(s)
    }

    /// The state of spacecraft `i` now (of a swarm: if it is one the sparse snapshot holds).
    pub fn state(&self, i: usize) -> Option<SpacecraftState> {
        match self.sparse() {
            Some(sp) => sp
                .which
                .binary_search(&i)
                .ok()
                .and_then(|k| sp.snapshot.spacecraft.get(k).cloned()),
            None => self.snapshot().spacecraft.get(i).cloned(),
        }
    }

    /// Fuel left in spacecraft `i`'s tank now (kg).
    pub fn fuel_now(&self, i: usize) -> f64 {
        match self.sparse() {
            Some(sp) => sp.fuel.get(i).copied().unwrap_or(f64::NAN),
            None => self
                .snapshot()
                .spacecraft
                .get(i)
                .map_or(f64::NAN, |s| s.fuel),
        }
    }

    /// The snapshot's time, rotation, phase and campaign now, without a swarm's 10^6 states.
    pub fn now(&self) -> Rc<Snapshot> {
        match self.sparse() {
            Some(sp) => {
                let mut c = self.cache.borrow_mut();
                if let Some((g, t, s)) = &c.light
                    && *g == self.generation
                    && t.to_bits() == self.t.to_bits()
                {
                    return s.clone();
                }
                let s = Rc::new(sp.snapshot.clone());
                c.light = Some((self.generation, self.t, s.clone()));
                s
            }
            None => self.snapshot(),
        }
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
        self.planner.request(self.scene.clone(), self.strategy);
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

    /// The strategies the scene's campaign lists (none without a campaign).
    pub fn strategies(&self) -> Vec<crate::sim::campaign::Strategy> {
        self.scene
            .campaign
            .as_ref()
            .map_or_else(Vec::new, |c| c.strategies.clone())
    }

    /// The rotation under way at the current time.
    pub fn rotation_now(&self) -> usize {
        let n = self.shown.plan.rotations.len();
        self.now().rotation_index.min(n.saturating_sub(1))
    }

    /// The plan panel's numbers (what `plan-json` writes).
    pub fn panel_json(&self) -> serde_json::Value {
        let k = self.rotation_now();
        let r = &self.shown.plan.rotations[k];
        let snap = self.now();
        let names: Vec<&str> = self
            .shown
            .plan
            .spacecraft
            .iter()
            .map(|s| s.name.as_str())
            .collect();
        let final_fuel: Vec<f64> = {
            let used = &self.shown.fuel_used;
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
            "model": self.shown.plan.settings.model.as_str(),
            "rotation": k,
            "rotation_point": [r.rotation_point.x, r.rotation_point.y, r.rotation_point.z],
            "limiting_spacecraft": names.get(r.limiting_spacecraft),
            "pulse_fraction": r.profile.pulse_fraction(),
            "case": r.root_case.number(),
            "tf_min": r.tf_min,
            "cost": r.cost,
            "fuel_now": (0..names.len()).map(|i| self.fuel_now(i)).collect::<Vec<_>>(),
            "fuel_end": final_fuel,
            "error": self.error.as_ref().map(|e| e.to_string()),
            "edited_mu": self.scene.plan.mu,
            "selected": self.selected,
            "top_view": self.orbit.top_view,
            "playing": self.playing,
            "t_f": r.profile.duration,
            "strategy": self.shown.strategy.map(|s| s.as_str()),
            "retarget": snap.campaign.as_ref().map(|c| c.retarget),
            "retargets": snap.campaign.as_ref().map(|c| c.retargets),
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
