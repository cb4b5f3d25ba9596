//! The application: winit's event loop, egui-winit input, one render pass a frame into the
//! window's surface with the 3-D view drawn by the renderer's `FramePainter` straight into its
//! rectangle and the panels by the renderer's own egui pipeline (`EguiPainter`, as the headless
//! overlay), screenshots of the presented frame and the scripted mode.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use image::RgbaImage;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::window::{Window, WindowId};

use super::command::Command;
use super::error::ViewerError;
use super::input::{Input, inputs};
use super::layout::layout_json;
use super::script::{Action, Event};
use super::surface::WindowSurface;
use super::ui::{Viewer, tf_is_output};
use crate::limits::WINDOW_SIZE;
use crate::render::{
    AntiAliasing, Backend, DEPTH_FORMAT, EguiPainter, Frame, FramePainter, PreparedFrame, Readback,
    RenderError, ViewTarget, begin_frame_pass,
};

/// The window's surface and what draws into it.
struct Gfx {
    surface: WindowSurface,
    painter: FramePainter,
    /// The panels (egui's meshes), through the same pipeline as the headless overlay.
    egui_painter: EguiPainter,
    egui_state: egui_winit::State,
    info: String,
    /// The fuel panel drawn on the last frame's 3-D view (window pixels, `[x0, y0, x1, y1]`).
    fuel_panel: Option<[f32; 4]>,
}

/// Where a frame's time goes (`PIVOT_VIEW_PROFILE=1`): seconds summed over the timed frames.
/// The GPU is waited for after each submit, so that its work is not counted in `present`; this
/// serialises CPU and GPU, and the frames/s of a profiled run are lower than a plain one's.
#[derive(Default)]
struct Profile {
    /// Events, planner, egui's pass (input, layout, the widgets' shapes).
    ui: f64,
    /// Acquiring the surface texture.
    acquire: f64,
    /// Tessellation and uploads, the 3-D frame's geometry and overlay, command encoding.
    record: f64,
    /// `queue.submit`.
    submit: f64,
    /// Waiting for the submitted work (the software rasteriser's drawing).
    gpu: f64,
    /// `present` (the copy to the X server).
    present: f64,
}

impl Profile {
    fn enabled() -> bool {
        std::env::var_os("PIVOT_VIEW_PROFILE").is_some_and(|v| !v.is_empty() && v != "0")
    }

    /// Adds a frame's times: its start, then the ends of the UI, acquire, record, submit, gpu
    /// and present.
    fn add(&mut self, marks: [Instant; 7]) {
        let secs = |k: usize| (marks[k + 1] - marks[k]).as_secs_f64();
        self.ui += secs(0);
        self.acquire += secs(1);
        self.record += secs(2);
        self.submit += secs(3);
        self.gpu += secs(4);
        self.present += secs(5);
    }

    fn report(&self, frames: u64) -> String {
        let n = frames.max(1) as f64 / 1e3;
        format!(
            "per frame: ui {:.2} ms, acquire {:.2} ms, record {:.2} ms, submit {:.2} ms, gpu {:.2} ms, present {:.2} ms\n",
            self.ui / n,
            self.acquire / n,
            self.record / n,
            self.submit / n,
            self.gpu / n,
            self.present / n
        )
    }
}

/// A screenshot to take of the next presented frame.
struct Shot {
    path: PathBuf,
    /// Only the 3-D view (the panel's "save frame PNG").
    view_only: bool,
}

pub(crate) struct App {
    pub viewer: Viewer,
    backend: Backend,
    size: (u32, u32),
    gfx: Option<Gfx>,
    pub error: Option<ViewerError>,
    script: Option<VecDeque<Event>>,
    /// Pointer and key events of the script, one frame's worth each, to feed on the next frames.
    pending_input: VecDeque<Vec<Input>>,
    /// egui is still applying a scroll (its smoothing): the script waits for it to end.
    scrolling: bool,
    frame: u64,
    last: Instant,
    started: Option<Instant>,
    frames_timed: u64,
    fps_window: VecDeque<Instant>,
    /// Time per phase, with `PIVOT_VIEW_PROFILE=1`.
    profile: Option<Profile>,
    pub summary: String,
}

impl App {
    pub fn new(
        viewer: Viewer,
        backend: Backend,
        size: (u32, u32),
        script: Option<Vec<Event>>,
    ) -> Self {
        Self {
            viewer,
            backend,
            size,
            gfx: None,
            error: None,
            script: script.map(VecDeque::from),
            pending_input: VecDeque::new(),
            scrolling: false,
            frame: 0,
            last: Instant::now(),
            started: None,
            frames_timed: 0,
            fps_window: VecDeque::new(),
            profile: Profile::enabled().then(Profile::default),
            summary: String::new(),
        }
    }

    fn init(&mut self, event_loop: &ActiveEventLoop) -> Result<(), ViewerError> {
        let min = WINDOW_SIZE.min;
        let attrs = Window::default_attributes()
            .with_title(format!("pivot view: {}", self.viewer.plan.scene.name))
            .with_inner_size(winit::dpi::PhysicalSize::new(self.size.0, self.size.1))
            .with_min_inner_size(winit::dpi::LogicalSize::new(min.0, min.1));
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .map_err(ViewerError::Window)?,
        );
        let present_mode = if self.script.is_some() {
            wgpu::PresentMode::AutoNoVsync
        } else {
            wgpu::PresentMode::AutoVsync
        };
        let surface = WindowSurface::new(event_loop, window, self.backend, present_mode)?;
        let device = &surface.gpu.device;
        let painter = FramePainter::new(device, surface.view_format, AntiAliasing::Analytic);
        let egui_painter = EguiPainter::new(device, surface.view_format, Some(DEPTH_FORMAT), 1);
        let egui_state = panels_state(&surface.window, device);
        let gpu = &surface.gpu.info;
        let info = format!("{} on {}", gpu.backend, gpu.adapter);
        self.viewer.output.gpu = info.clone();
        self.gfx = Some(Gfx {
            surface,
            painter,
            egui_painter,
            egui_state,
            info,
            fuel_panel: None,
        });
        Ok(())
    }

    /// True while the script must wait for the input of its earlier lines to be delivered.
    fn input_pending(&self) -> bool {
        !self.pending_input.is_empty() || self.scrolling
    }

    /// Runs the script's events due at this frame (before the UI). An error names the line.
    fn script_before(&mut self) -> Result<(), ViewerError> {
        if self.input_pending() {
            return Ok(());
        }
        let Some(script) = &mut self.script else {
            return Ok(());
        };
        while let Some(ev) = script.front() {
            if ev.frame > self.frame || ev.action.after_frame() || !self.pending_input.is_empty() {
                break;
            }
            let ev = script.pop_front().expect("front exists");
            let v = &mut self.viewer;
            match ev.action {
                Action::Apply(Command::Duration(_)) if tf_is_output(&v.plan.scene.plan) => {
                    return Err(ViewerError::DurationIsOutput(ev.line));
                }
                Action::Apply(Command::Strategy(s)) if !v.strategies().contains(&s) => {
                    let source = match &v.plan.scene.campaign {
                        Some(c) => crate::sim::timeline::campaign_strategy(c, Some(s)).err(),
                        None => None,
                    };
                    return Err(match source {
                        Some(source) => ViewerError::StrategyInScript {
                            line: ev.line,
                            asked: s,
                            source,
                        },
                        None => ViewerError::StrategyWithoutCampaign(ev.line, s),
                    });
                }
                Action::Apply(cmd) => {
                    if v.apply(cmd) {
                        v.replan();
                    }
                }
                Action::Click(..)
                | Action::DoubleClick(..)
                | Action::Drag { .. }
                | Action::Scroll { .. }
                | Action::Key(_) => self.pending_input.extend(inputs(&ev.action)),
                Action::Screenshot(_)
                | Action::PlanJson(_)
                | Action::CameraJson(_)
                | Action::LayoutJson(_)
                | Action::Quit => {}
            }
        }
        Ok(())
    }

    fn finish(&mut self) {
        let Some(s) = self.started else { return };
        let secs = s.elapsed().as_secs_f64();
        let fps = if secs > 0.0 {
            self.frames_timed as f64 / secs
        } else {
            0.0
        };
        let (w, h) = self
            .gfx
            .as_ref()
            .map(|g| g.surface.size())
            .unwrap_or((0, 0));
        let info = self
            .gfx
            .as_ref()
            .map(|g| g.info.clone())
            .unwrap_or_default();
        self.summary = format!(
            "{} frames in {secs:.2} s: {fps:.1} frames/s ({w}x{h} window, {info})\n",
            self.frames_timed
        );
        if let Some(p) = &self.profile {
            self.summary.push_str(&p.report(self.frames_timed));
        }
    }

    /// Stops the viewer with `e`.
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: ViewerError) {
        self.error = Some(e);
        event_loop.exit();
    }

    /// The newest plan, if one arrived; while the script runs it waits for a re-plan under way,
    /// so that its next events see the new plan.
    fn receive_plan(&mut self) {
        let a = if self.script.is_some() && self.viewer.plan.planner.busy() {
            self.viewer.plan.planner.wait(Duration::from_secs(60))
        } else {
            self.viewer.plan.planner.poll()
        };
        self.viewer.receive(a);
    }

    /// Playback and the frame rate over the last second.
    fn tick(&mut self) {
        let now = Instant::now();
        let dt = (now - self.last).as_secs_f64().min(0.25);
        self.last = now;
        self.viewer.advance(dt);
        self.fps_window.push_back(now);
        while self
            .fps_window
            .front()
            .is_some_and(|t| now.duration_since(*t) > Duration::from_secs(1))
        {
            self.fps_window.pop_front();
        }
        self.viewer.output.fps = self.fps_window.len() as f64;
    }

    /// The screenshot to take of this frame: the script's, else the panel's "save frame PNG";
    /// and what else the script's events after the frame ask for.
    fn shot_and_after(&mut self, view: [u32; 4]) -> (Option<Shot>, After) {
        let saved = self.viewer.output.save_view.take().map(|path| Shot {
            path,
            view_only: true,
        });
        let waiting = self.input_pending();
        let mut after = match &mut self.script {
            Some(script) if !waiting => {
                let layout = || self.gfx.as_ref().map(|g| g.layout_json(&self.viewer, view));
                script_after(script, (self.frame, view), &self.viewer, &layout)
            }
            _ => After::default(),
        };
        (after.shot.take().or(saved), after)
    }

    /// egui's pass, with the script's input of this frame (window events through egui-winit, as
    /// a user's); the 3-D view's rectangle in window pixels and when egui wants the next frame.
    fn ui_pass(&mut self) -> Option<(egui::FullOutput, [u32; 4], Duration)> {
        let g = self.gfx.as_mut()?;
        let input = self.pending_input.pop_front().unwrap_or_default();
        let full = g.run_ui(&mut self.viewer, input);
        self.scrolling = g.egui_state.egui_ctx().input(|i| i.is_scrolling());
        let view = g
            .surface
            .pixels_of(self.viewer.view_rect(), full.pixels_per_point);
        self.viewer.camera.view_px = (view[2], view[3]);
        let repaint = full
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .map(|v| v.repaint_delay)
            .unwrap_or(Duration::MAX);
        Some((full, view, repaint))
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        let t_start = Instant::now();
        self.receive_plan();
        if let Err(e) = self.script_before() {
            return self.fail(event_loop, e);
        }
        self.tick();
        let Some((full, view, repaint)) = self.ui_pass() else {
            return;
        };
        let t_ui = Instant::now();
        let Some(g) = &mut self.gfx else { return };
        let Some(frame) = g.surface.acquire() else {
            return;
        };
        let t_acquired = Instant::now();
        let prepared = g.prepare_view(&mut self.viewer, (view[2], view[3]));
        let free = g.upload_panels(full);
        let (shot, after) = self.shot_and_after(view);
        let Some(g) = &mut self.gfx else { return };
        let recorded = g.record(
            &frame,
            prepared.as_ref(),
            [view[0], view[1]],
            free,
            shot.is_some(),
        );
        let (cmds, readback) = match recorded {
            Ok(r) => r,
            Err(e) => return self.fail(event_loop, e.into()),
        };
        let t_recorded = Instant::now();
        let (index, [t_submitted, t_drawn, t_presented]) =
            g.surface
                .submit_and_present(frame, cmds, self.profile.is_some());
        if let Err(e) = g.surface.gpu.take_errors() {
            return self.fail(event_loop, e.into());
        }
        if let Some(p) = self.profile.as_mut().filter(|_| self.started.is_some()) {
            let m = [
                t_start,
                t_ui,
                t_acquired,
                t_recorded,
                t_submitted,
                t_drawn,
                t_presented,
            ];
            p.add(m);
        }
        let image = readback.and_then(|r| read_shot(&g.surface.gpu.device, r, index));
        match self.started {
            None => self.started = Some(Instant::now()),
            Some(_) => self.frames_timed += 1,
        }
        if let Some(s) = shot {
            self.save(event_loop, image.as_ref(), &s, view);
        }
        self.end_frame(event_loop, after, repaint);
    }

    /// Saves screenshot `shot` of the frame read back (none: it could not be); in the script a
    /// failure stops the viewer.
    fn save(
        &mut self,
        event_loop: &ActiveEventLoop,
        image: Option<&RgbaImage>,
        shot: &Shot,
        view: [u32; 4],
    ) {
        let result = match image {
            Some(img) => save_shot(img, shot, view, &self.viewer),
            None => Err(ViewerError::Readback(shot.path.clone())),
        };
        match result {
            Ok(msg) => self.viewer.output.status = msg,
            Err(e) => {
                self.viewer.output.status = e.to_string();
                if self.script.is_some() {
                    self.fail(event_loop, e);
                }
            }
        }
    }

    /// The script's errors and end after the frame; when to draw the next one.
    fn end_frame(&mut self, event_loop: &ActiveEventLoop, after: After, repaint: Duration) {
        if let Some(e) = after.error {
            self.error = Some(e);
        }
        if after.quit {
            self.finish();
            event_loop.exit();
        }
        self.frame += 1;
        if self.script.as_ref().is_some_and(|s| s.is_empty())
            && !self.input_pending()
            && !event_loop.exiting()
        {
            self.finish();
            event_loop.exit();
        }
        if let Some(g) = &self.gfx {
            if self.script.is_some()
                || self.viewer.playback.playing
                || self.viewer.output.export.is_some()
                || self.viewer.plan.planner.busy()
                || repaint.is_zero()
            {
                g.surface.window.request_redraw();
            } else if repaint < Duration::from_secs(3600) {
                event_loop.set_control_flow(ControlFlow::WaitUntil(Instant::now() + repaint));
            }
        }
    }
}

impl Gfx {
    /// egui's pass over the viewer, with `script_input` delivered first: window events through
    /// egui-winit as a user's, keys straight to egui.
    fn run_ui(&mut self, viewer: &mut Viewer, script_input: Vec<Input>) -> egui::FullOutput {
        let mut direct = Vec::new();
        for input in script_input {
            match input {
                Input::Window(ev) => {
                    let _ = self.egui_state.on_window_event(&self.surface.window, &ev);
                }
                Input::Egui(ev) => direct.push(ev),
            }
        }
        let mut raw = self.egui_state.take_egui_input(&self.surface.window);
        raw.events.extend(direct);
        let ctx = self.egui_state.egui_ctx().clone();
        let mut full = ctx.run_ui(raw, |ui| viewer.ui(ui));
        let platform = std::mem::take(&mut full.platform_output);
        self.egui_state
            .handle_platform_output(&self.surface.window, platform);
        full
    }

    /// Where the last frame's parts went (`layout-json`); `view`: the 3-D view in window pixels.
    fn layout_json(&self, viewer: &Viewer, view: [u32; 4]) -> serde_json::Value {
        let ctx = self.egui_state.egui_ctx();
        let widgets = viewer.side.widgets(ctx);
        let (x, y) = (view[0] as f32, view[1] as f32);
        let fuel = self
            .fuel_panel
            .map(|[x0, y0, x1, y1]| [x + x0, y + y0, x + x1, y + y1]);
        let window = (self.surface.size(), ctx.pixels_per_point());
        layout_json(window, (&viewer.side, &widgets), view, fuel)
    }

    /// The 3-D view, prepared for its `w` x `h` rectangle and drawn straight into the window's
    /// pass (no offscreen image to copy: on a software rasteriser that copy cost ~3 ms a frame).
    fn prepare_view(&mut self, viewer: &mut Viewer, (w, h): (u32, u32)) -> Option<PreparedFrame> {
        let view = ViewTarget::new(viewer.camera(w, h));
        let statics = &viewer.shown.planned.statics;
        // A swarm's frame reads its sparse snapshot, not 10^6 states.
        let (frame, snap) = match viewer.sparse() {
            Some(sp) => (
                Frame::build_sparse(statics, &sp, &view, &viewer.camera.layers),
                viewer.now(),
            ),
            None => {
                let snap = viewer.snapshot();
                (
                    Frame::build(statics, &snap, &view, &viewer.camera.layers),
                    snap,
                )
            }
        };
        let lay = &frame.layout;
        self.fuel_panel = lay
            .panel
            .map(|p| [p.min.x, p.min.y, p.max.x, p.max.y].map(|v| v * lay.ppp));
        let gpu = (&self.surface.gpu.device, &self.surface.gpu.queue);
        let prepared = self.painter.prepare_frame(gpu, statics, &snap, &frame);
        prepared
            .map_err(|e| viewer.output.status = format!("draw failed: {e}"))
            .ok()
    }

    /// The panels: egui's texture changes and meshes, uploaded before painting. Returns the
    /// textures to free after painting.
    fn upload_panels(&mut self, full: egui::FullOutput) -> Vec<egui::TextureId> {
        let (device, queue) = (&self.surface.gpu.device, &self.surface.gpu.queue);
        let free = self
            .egui_painter
            .set_textures_delta(device, queue, full.textures_delta);
        let ppp = full.pixels_per_point;
        let prims = self.egui_state.egui_ctx().tessellate(full.shapes, ppp);
        let (sw, sh) = self.surface.size();
        self.egui_painter.upload(device, queue, &prims, sw, sh, ppp);
        free
    }

    /// Records the frame: the 3-D view at `at` and the panels, into the surface and, for a
    /// screenshot (`shot`), the copy of the frame for its readback.
    fn record(
        &mut self,
        frame: &wgpu::SurfaceTexture,
        prepared: Option<&PreparedFrame>,
        at: [u32; 2],
        free: Vec<egui::TextureId>,
        shot: bool,
    ) -> Result<(wgpu::CommandBuffer, Option<Readback>), RenderError> {
        let (sw, sh) = self.surface.size();
        let surface_view = frame.texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(self.surface.view_format),
            ..Default::default()
        });
        let device = &self.surface.gpu.device;
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("pivot view frame"),
        });
        // Where a screenshot is copied from: the surface texture itself, or (a surface without
        // COPY_SRC, as on GL) an offscreen texture the very same commands are recorded into.
        let offscreen = (shot && !self.surface.copy_src).then(|| self.surface.offscreen_texture());
        let offscreen_view = offscreen
            .as_ref()
            .map(|t| t.create_view(&Default::default()));
        let depth = self.painter.depth_view(device, sw, sh)?;
        for view in std::iter::once(&surface_view).chain(offscreen_view.as_ref()) {
            // Cleared to the 3-D view's background; the panels paint their own.
            let mut pass = begin_frame_pass(&mut enc, "pivot view window", view, None, &depth);
            if let Some(p) = prepared {
                self.painter.record(&mut pass, p, at);
            }
            self.egui_painter.paint(&mut pass, [0, 0], sw, sh);
        }
        // Textures egui no longer needs, after painting.
        self.egui_painter.free_textures(free);
        let source = offscreen.as_ref().unwrap_or(&frame.texture);
        let readback = shot.then(|| {
            let r = Readback::new(device, sw, sh, self.surface.view_format);
            r.copy_from(&mut enc, source);
            r
        });
        Ok((enc.finish(), readback))
    }
}

/// egui-winit's state for the panels: the project's fonts, dark visuals.
fn panels_state(window: &Window, device: &wgpu::Device) -> egui_winit::State {
    let ctx = crate::render::egui_context();
    let max_side = device.limits().max_texture_dimension_2d as usize;
    egui_winit::State::new(
        ctx,
        egui::ViewportId::ROOT,
        window,
        Some(window.scale_factor() as f32),
        None,
        Some(max_side),
    )
}

/// What the script's events due after a frame ask for.
#[derive(Default)]
struct After {
    shot: Option<Shot>,
    quit: bool,
    error: Option<ViewerError>,
}

/// Runs the script's events due after frame `frame` (whose 3-D view is `view`, in window
/// pixels): `plan-json`, `camera-json` and `layout-json` at once, at most one `screenshot` (the
/// rest wait for the next frame), `quit`.
fn script_after(
    script: &mut VecDeque<Event>,
    (frame, view): (u64, [u32; 4]),
    viewer: &Viewer,
    layout: &dyn Fn() -> Option<serde_json::Value>,
) -> After {
    let mut out = After::default();
    if viewer.plan.planner.busy() || viewer.output.export.is_some() {
        // Wait for the re-plan: the events see its result.
        return out;
    }
    while let Some(ev) = script.front() {
        if ev.frame > frame || !ev.action.after_frame() {
            break;
        }
        if matches!(ev.action, Action::Screenshot(_)) && out.shot.is_some() {
            break;
        }
        let ev = script.pop_front().expect("front exists");
        match ev.action {
            Action::Screenshot(p) => {
                out.shot = Some(Shot {
                    path: p,
                    view_only: false,
                })
            }
            Action::PlanJson(ref p) | Action::CameraJson(ref p) | Action::LayoutJson(ref p) => {
                let json = match ev.action {
                    Action::PlanJson(_) => viewer.panel_json(),
                    Action::CameraJson(_) => viewer.camera_json(view),
                    _ => layout().unwrap_or_default(),
                };
                let text = serde_json::to_string_pretty(&json).unwrap_or_default();
                if let Err(e) = write_file(p, text.as_bytes()) {
                    out.error = Some(e);
                    out.quit = true;
                }
            }
            Action::Quit => {
                out.quit = true;
                break;
            }
            _ => {}
        }
    }
    out
}

/// Makes the folder of `path`, if it has one.
fn make_parent(path: &Path) -> Result<(), ViewerError> {
    match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(d) => std::fs::create_dir_all(d).map_err(ViewerError::io(d)),
        None => Ok(()),
    }
}

/// Whole or not at all (a temporary and a rename), like every other file pivot writes.
fn write_file(path: &Path, bytes: &[u8]) -> Result<(), ViewerError> {
    make_parent(path)?;
    crate::output::write_atomic(path, |w| w.write_all(bytes)).map_err(ViewerError::io(path))
}

/// Waits for the screenshot's copy (submission `index`) and reads it; opaque, as the window
/// shows it. None: it could not be read back.
fn read_shot(
    device: &wgpu::Device,
    mut readback: Readback,
    index: wgpu::SubmissionIndex,
) -> Option<RgbaImage> {
    readback.start_map(index);
    let mut img = RgbaImage::new(0, 0);
    readback.read_into(device, &mut img).ok()?;
    img.pixels_mut().for_each(|px| px[3] = 255);
    Some(img)
}

fn save_shot(
    img: &RgbaImage,
    shot: &Shot,
    view: [u32; 4],
    v: &Viewer,
) -> Result<String, ViewerError> {
    let [x, y, w, h] = view;
    let out = if shot.view_only {
        image::imageops::crop_imm(img, x, y, w, h).to_image()
    } else {
        img.clone()
    };
    make_parent(&shot.path)?;
    crate::output::write_png_atomic(&out, &shot.path, true).map_err(RenderError::from)?;
    if !shot.view_only {
        let meta = serde_json::json!({
            "window": [img.width(), img.height()],
            "view": [x, y, w, h],
            "t": v.playback.t,
            "camera": v.camera_json(view),
            "gpu": v.output.gpu,
        });
        let mut p = shot.path.clone().into_os_string();
        p.push(".json");
        write_file(
            Path::new(&p),
            serde_json::to_string_pretty(&meta)
                .unwrap_or_default()
                .as_bytes(),
        )?;
    }
    Ok(format!("saved {}", shot.path.display()))
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        if let Err(e) = self.init(event_loop) {
            self.error = Some(e);
            event_loop.exit();
            return;
        }
        if let Some(g) = &self.gfx {
            g.surface.window.request_redraw();
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(g) = &mut self.gfx else { return };
        let resp = g.egui_state.on_window_event(&g.surface.window, &event);
        match event {
            WindowEvent::CloseRequested => {
                self.finish();
                event_loop.exit();
            }
            WindowEvent::Resized(size) => {
                g.surface.resize(size.width, size.height);
                g.surface.window.request_redraw();
            }
            WindowEvent::RedrawRequested => self.redraw(event_loop),
            _ => {
                if resp.repaint {
                    g.surface.window.request_redraw();
                }
            }
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(g) = &self.gfx
            && (self.script.is_some()
                || self.viewer.playback.playing
                || self.viewer.plan.planner.busy())
        {
            g.surface.window.request_redraw();
        }
    }
}
