//! The 3-D view's panel: the orbit camera, the layers it draws, and the mouse on the view
//! (selecting, orbiting, panning, zooming towards the pointer, moving a spacecraft in the top
//! view); the ring around the selected spacecraft.

use std::cell::RefCell;

use egui::{Color32, PointerButton, Rect, RichText, Ui, vec2};
use glam::Vec3;

use super::orbit::{ORBIT_DEG_PER_PX, Orbit};
use super::pointer::{Drag, DragKind, ScreenAxes, ViewPixels};
use super::shown::Shown;
use crate::render::{Camera, CameraOptions, Layers};
use crate::scene::Scene;
use crate::viewer::command::Command;

/// Plan generation, view size, orbit and layers.
type CameraKey = (u64, u32, u32, Orbit, Layers);

/// What the mouse on the view works on: the plan shown at time `t`, the selection and the
/// edited scene (whose spacecraft a drag moves).
pub(crate) struct Seen<'a> {
    pub shown: &'a Shown,
    pub t: f64,
    pub selected: Option<usize>,
    pub scene: &'a Scene,
}

/// The camera, the layers and the view's place in the window.
pub(crate) struct CameraPanel {
    pub orbit: Orbit,
    pub layers: Layers,
    /// The drag under way on the 3-D view.
    drag: Option<Drag>,
    /// The 3-D view's rectangle (points) of the last UI pass.
    pub view_rect: Rect,
    /// Its size in pixels as the window draws it (set by the window each frame).
    pub view_px: (u32, u32),
    /// The camera of the last frame and what it was made for (a swarm's fit costs milliseconds).
    cache: RefCell<Option<(CameraKey, Camera)>>,
}

impl CameraPanel {
    pub fn new(camera: CameraOptions) -> Self {
        Self {
            orbit: Orbit::new(camera),
            layers: Layers::default(),
            drag: None,
            view_rect: Rect::NOTHING,
            view_px: (0, 0),
            cache: RefCell::new(None),
        }
    }

    /// The view's camera at its size in pixels.
    pub fn camera(&self, shown: &Shown, w: u32, h: u32) -> Camera {
        let statics = &shown.planned.statics;
        if let Some(d) = &self.drag
            && matches!(d.kind, DragKind::Move { .. })
            && d.camera.width == w
            && d.camera.height == h
        {
            let delta = statics.origin - d.frame_origin;
            return d
                .camera
                .rebased(Vec3::new(delta.x as f32, delta.y as f32, delta.z as f32));
        }
        let key = (shown.generation, w, h, self.orbit.clone(), self.layers);
        let mut c = self.cache.borrow_mut();
        if let Some((k, cam)) = c.as_ref()
            && *k == key
        {
            return cam.clone();
        }
        let cam = self.orbit.camera(statics, &self.layers, w, h);
        *c = Some((key, cam.clone()));
        cam
    }

    /// What the 3-D view draws, the top view, framing, and what the mouse does.
    /// `(campaign, thrusters)`: the layers only such scenes have.
    pub fn ui(&self, ui: &mut Ui, (campaign, thrusters): (bool, bool), out: &mut Vec<Command>) {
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
                if thrusters {
                    ui.checkbox(&mut l.thrusters, "thrusters");
                    ui.end_row();
                }
                if campaign {
                    ui.checkbox(&mut l.target, "target");
                    ui.end_row();
                }
            });
        if l != self.layers {
            out.push(Command::Layers(l));
        }
        ui.horizontal_wrapped(|ui| {
            let mut top = self.orbit.top_view;
            if ui.checkbox(&mut top, "top view (T)").changed() {
                out.push(Command::ToggleTopView);
            }
            if ui.button("frame all (F)").clicked() {
                out.push(Command::FrameAll);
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

    /// A ring around the selected spacecraft (window only; the 3-D view itself stays the
    /// renderer's image).
    pub fn paint_selection(&self, ui: &Ui, rect: Rect, seen: &Seen) {
        let Some(i) = seen.selected else { return };
        let ppp = ui.ctx().pixels_per_point();
        let (w, h) = ViewPixels { rect, ppp }.size();
        let st = &seen.shown.planned.statics;
        let now = seen.shown.now(seen.t, seen.selected);
        let cam = crate::render::followed_camera(st, &now, &self.camera(seen.shown, w, h));
        let Some(s) = seen.shown.state(seen.t, seen.selected, i) else {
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

    /// Mouse on the 3-D view, whose rectangle is `rect`: the commands it gives go to `out`.
    ///
    /// Left drag orbits (in the top view it moves the spacecraft pressed on, or pans), right or
    /// middle drag and shift + left drag pan, the wheel dollies, a click selects, a double click
    /// frames everything.
    pub fn input(
        &mut self,
        ui: &Ui,
        resp: &egui::Response,
        rect: Rect,
        seen: &Seen,
        out: &mut Vec<Command>,
    ) {
        let view = ViewPixels {
            rect,
            ppp: ui.ctx().pixels_per_point(),
        };
        if resp.double_clicked() {
            out.push(Command::FrameAll);
        } else if resp.clicked()
            && let Some(p) = resp.interact_pointer_pos()
        {
            let (w, h) = view.size();
            let cam = self.camera(seen.shown, w, h);
            let snap = seen.shown.snapshot(seen.t);
            let cam = crate::render::followed_camera(&seen.shown.planned.statics, &snap, &cam);
            out.push(Command::Select(pick(seen, &cam, view.of(p))));
        }
        if resp.drag_started()
            && let Some(origin) = ui
                .input(|i| i.pointer.press_origin())
                .or(resp.interact_pointer_pos())
        {
            let shift = ui.input(|i| i.modifiers.shift);
            self.start_drag(resp, (origin, shift), &view, seen, out);
        }
        if resp.dragged()
            && let Some(p) = resp.interact_pointer_pos()
        {
            out.extend(self.drag_to(p, view.ppp, seen.scene));
        }
        if !resp.dragged() {
            self.drag = None;
        }
        if resp.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                let pointer = ui.input(|i| i.pointer.hover_pos());
                self.zoom(scroll, pointer, &view, seen.shown);
            }
        }
    }

    /// A drag pressed at `origin` (points), with shift held or not: what it does follows from
    /// the button, shift and what is under the pointer.
    fn start_drag(
        &mut self,
        resp: &egui::Response,
        (origin, shift): (egui::Pos2, bool),
        view: &ViewPixels,
        seen: &Seen,
        out: &mut Vec<Command>,
    ) {
        let (w, h) = view.size();
        let camera = self.camera(seen.shown, w, h);
        let primary = resp.dragged_by(PointerButton::Primary);
        let secondary =
            resp.dragged_by(PointerButton::Secondary) || resp.dragged_by(PointerButton::Middle);
        let grabbed = (primary && !shift && self.orbit.top_view)
            .then(|| pick(seen, &camera, view.of(origin)))
            .flatten()
            .filter(|&i| i < seen.scene.spacecraft.len());
        let kind = if let Some(index) = grabbed {
            out.push(Command::Select(Some(index)));
            Some(DragKind::Move {
                index,
                start: seen.scene.spacecraft[index].position,
                undo_turn: attitude(seen).inverse(),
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
            frame_origin: seen.shown.planned.statics.origin,
        });
    }

    /// The drag under way is at `p` (points): orbit or pan by what it moved since the press, or
    /// the move of a spacecraft of `scene`.
    fn drag_to(&mut self, p: egui::Pos2, ppp: f32, scene: &Scene) -> Option<Command> {
        let d = self.drag.as_ref()?;
        let dp = (p - d.origin) * ppp;
        let ax = ScreenAxes::of(&d.camera);
        let wpp = ax.metres_per_pixel;
        match &d.kind {
            DragKind::Orbit => {
                self.orbit.azimuth_deg = d.orbit.azimuth_deg - dp.x as f64 * ORBIT_DEG_PER_PX;
                self.orbit.elevation_deg =
                    (d.orbit.elevation_deg + dp.y as f64 * ORBIT_DEG_PER_PX).clamp(-89.0, 89.0);
                None
            }
            DragKind::Pan => {
                // The scene follows the pointer: the target moves the other way.
                self.orbit.pan = d.orbit.pan - ax.right * (dp.x * wpp) + ax.up * (dp.y * wpp);
                None
            }
            DragKind::Move {
                index,
                start,
                undo_turn,
            } => {
                let m = ax.along(dp.x, dp.y);
                let m = nalgebra::Vector3::new(m.x as f64, m.y as f64, m.z as f64);
                let (index, to) = (*index, start + undo_turn * m);
                let moves = scene
                    .spacecraft
                    .get(index)
                    .is_some_and(|sc| sc.position != to);
                moves.then_some(Command::MoveSpacecraft { index, to })
            }
        }
    }

    /// The wheel turned by `scroll` points with the pointer at `pointer`: dolly towards it, so
    /// that the point of the target's plane under it stays there.
    fn zoom(&mut self, scroll: f32, pointer: Option<egui::Pos2>, view: &ViewPixels, shown: &Shown) {
        let (w, h) = view.size();
        let cam = self.camera(shown, w, h);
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
}

/// Index of the spacecraft drawn under `p` (pixels of the view), if any.
fn pick(seen: &Seen, cam: &Camera, p: egui::Pos2) -> Option<usize> {
    let st = &seen.shown.planned.statics;
    let snap = seen.shown.snapshot(seen.t);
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
/// sequence done so far, then the current one's angle turned. A rigid turn about a fixed point
/// moves a displacement of the initial position by this rotation.
fn attitude(seen: &Seen) -> nalgebra::Rotation3<f64> {
    let snap = seen.shown.now(seen.t, seen.selected);
    let rotations = &seen.scene.rotations;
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
