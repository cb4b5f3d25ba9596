//! The mouse on the 3-D view: selecting, orbiting, panning, zooming towards the pointer and
//! moving a spacecraft in the top view; the ring around the selected one.

use super::*;

/// What a drag on the 3-D view does, from where it was pressed.
#[derive(Clone, Debug)]
pub(super) enum DragKind {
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
pub(super) struct Drag {
    /// Where the button went down (points).
    pub origin: egui::Pos2,
    pub kind: DragKind,
    /// The orbit and camera at the press. While a spacecraft moves, the view keeps this camera
    /// (re-plans would re-frame it under the pointer otherwise).
    pub orbit: Orbit,
    pub camera: Camera,
    /// The local frame's origin of `camera` (it moves with each re-plan).
    pub frame_origin: nalgebra::Vector3<f64>,
}

/// The 3-D view's rectangle (points) and the pixels per point it is drawn at.
pub(super) struct ViewPixels {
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
pub(super) struct ScreenAxes {
    pub right: Vec3,
    pub up: Vec3,
    pub metres_per_pixel: f32,
}

impl ScreenAxes {
    pub fn of(cam: &Camera) -> Self {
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

impl Viewer {
    /// A ring around the selected spacecraft (window only; the 3-D view itself stays the
    /// renderer's image).
    pub(super) fn paint_selection(&self, ui: &Ui, rect: Rect) {
        let Some(i) = self.selected else { return };
        let ppp = ui.ctx().pixels_per_point();
        let (w, h) = ViewPixels { rect, ppp }.size();
        let st = &self.shown.statics;
        let cam = crate::render::followed_camera(st, &self.now(), &self.camera(w, h));
        let Some(s) = self.state(i) else {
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
        let snap = self.now();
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
    pub(super) fn view_input(&mut self, ui: &Ui, resp: &egui::Response, rect: Rect) -> bool {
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
            let cam = self.camera(w, h);
            let cam = crate::render::followed_camera(&self.shown.statics, &self.snapshot(), &cam);
            let picked = self.pick(&cam, view.of(p));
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
}
