//! The window: winit event loop, wgpu surface, egui-winit input, one render pass a frame with the
//! 3-D view drawn by the renderer's `FramePainter` straight into its rectangle and the panels by
//! the renderer's own egui pipeline (`EguiPainter`, as the headless overlay), screenshots of the
//! presented frame and the scripted mode.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use image::RgbaImage;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalPosition;
use winit::event::{
    DeviceId, ElementState, MouseButton, MouseScrollDelta, TouchPhase, WindowEvent,
};
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::keyboard::ModifiersState;
use winit::window::{Window, WindowId};

use super::script::{Action, Button, Event};
use super::ui::Viewer;
use crate::render::{
    AntiAliasing, BackendChoice, DEPTH_FORMAT, EguiPainter, FramePainter, begin_frame_pass,
};

struct Gfx {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    view_format: wgpu::TextureFormat,
    copy_src: bool,
    painter: FramePainter,
    /// The panels (egui's meshes), through the same pipeline as the headless overlay.
    egui_painter: EguiPainter,
    egui_state: egui_winit::State,
    info: String,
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

/// An input event of the script, delivered on a frame of its own.
enum Input {
    /// Through egui-winit, as the window's own events are.
    Window(WindowEvent),
    /// Straight to egui (keys: winit's key events cannot be made outside winit).
    Egui(egui::Event),
}

fn cursor(x: f32, y: f32) -> Input {
    Input::Window(WindowEvent::CursorMoved {
        device_id: DeviceId::dummy(),
        position: PhysicalPosition::new(x as f64, y as f64),
    })
}

fn mouse(button: Button, pressed: bool) -> Input {
    Input::Window(WindowEvent::MouseInput {
        device_id: DeviceId::dummy(),
        state: if pressed {
            ElementState::Pressed
        } else {
            ElementState::Released
        },
        button: match button {
            Button::Left => MouseButton::Left,
            Button::Right => MouseButton::Right,
            Button::Middle => MouseButton::Middle,
        },
    })
}

fn shift_key(down: bool) -> Input {
    let m = if down {
        ModifiersState::SHIFT
    } else {
        ModifiersState::empty()
    };
    Input::Window(WindowEvent::ModifiersChanged(m.into()))
}

fn key(key: egui::Key, pressed: bool) -> Input {
    Input::Egui(egui::Event::Key {
        key,
        physical_key: None,
        pressed,
        repeat: false,
        modifiers: Default::default(),
    })
}

/// The frames of input events that a script's pointer or key command stands for.
fn inputs(action: &Action) -> Vec<Vec<Input>> {
    match *action {
        Action::Click(x, y) => vec![
            vec![cursor(x, y), mouse(Button::Left, true)],
            vec![mouse(Button::Left, false)],
        ],
        Action::DoubleClick(x, y) => vec![
            vec![cursor(x, y), mouse(Button::Left, true)],
            vec![mouse(Button::Left, false)],
            vec![mouse(Button::Left, true)],
            vec![mouse(Button::Left, false)],
        ],
        Action::Drag {
            from,
            to,
            button,
            shift,
            steps,
        } => {
            let mut frames = Vec::with_capacity(steps as usize + 2);
            let mut first = Vec::new();
            if shift {
                first.push(shift_key(true));
            }
            first.push(cursor(from.0, from.1));
            first.push(mouse(button, true));
            frames.push(first);
            for k in 1..=steps {
                let f = k as f32 / steps as f32;
                frames.push(vec![cursor(
                    from.0 + (to.0 - from.0) * f,
                    from.1 + (to.1 - from.1) * f,
                )]);
            }
            let mut last = vec![mouse(button, false)];
            if shift {
                last.push(shift_key(false));
            }
            frames.push(last);
            frames
        }
        Action::Scroll { at, notches } => vec![vec![
            cursor(at.0, at.1),
            Input::Window(WindowEvent::MouseWheel {
                device_id: DeviceId::dummy(),
                delta: MouseScrollDelta::LineDelta(0.0, notches),
                phase: TouchPhase::Moved,
            }),
        ]],
        Action::Key(k) => vec![vec![key(k, true)], vec![key(k, false)]],
        _ => Vec::new(),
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
    backend: BackendChoice,
    size: (u32, u32),
    gfx: Option<Gfx>,
    pub error: Option<String>,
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
        backend: BackendChoice,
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

    fn init(&mut self, event_loop: &ActiveEventLoop) -> Result<(), String> {
        let attrs = Window::default_attributes()
            .with_title(format!("pivot view: {}", self.viewer.scene.name))
            .with_inner_size(winit::dpi::PhysicalSize::new(self.size.0, self.size.1))
            .with_min_inner_size(winit::dpi::LogicalSize::new(
                super::MIN_SIZE.0,
                super::MIN_SIZE.1,
            ));
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .map_err(|e| format!("cannot open a window: {e}"))?,
        );
        let backends = match self.backend {
            BackendChoice::Gl => wgpu::Backends::GL,
            BackendChoice::Vulkan => wgpu::Backends::VULKAN,
            BackendChoice::Auto => wgpu::Backends::VULKAN | wgpu::Backends::GL,
        };
        let mut desc = wgpu::InstanceDescriptor::new_with_display_handle(Box::new(
            event_loop.owned_display_handle(),
        ));
        desc.backends = backends;
        desc.flags = crate::render::gpu_instance_flags();
        let instance = wgpu::Instance::new(desc);
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| format!("cannot create a wgpu surface for the window: {e}"))?;
        // Vulkan first (as the headless renderer's auto), then GL.
        let mut adapters = pollster::block_on(instance.enumerate_adapters(backends));
        adapters.retain(|a| a.is_surface_supported(&surface));
        adapters.sort_by_key(|a| {
            let i = a.get_info();
            let b = if i.backend == wgpu::Backend::Vulkan {
                0
            } else {
                1
            };
            let d = match i.device_type {
                wgpu::DeviceType::DiscreteGpu => 0,
                wgpu::DeviceType::IntegratedGpu => 1,
                wgpu::DeviceType::VirtualGpu => 2,
                wgpu::DeviceType::Cpu => 3,
                wgpu::DeviceType::Other => 4,
            };
            (b, d)
        });
        let adapter = adapters
            .into_iter()
            .next()
            .ok_or("no wgpu adapter can draw into this window (tried the chosen backends)")?;
        let ainfo = adapter.get_info();
        let limits = wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits());
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("pivot-view"),
            required_features: wgpu::Features::empty(),
            required_limits: limits,
            memory_hints: wgpu::MemoryHints::Performance,
            ..Default::default()
        }))
        .map_err(|e| format!("{}: no device: {e}", ainfo.name))?;
        let sz = window.inner_size();
        let mut config = surface
            .get_default_config(&adapter, sz.width.max(1), sz.height.max(1))
            .ok_or("the window's surface is not supported by the adapter")?;
        let caps = surface.get_capabilities(&adapter);
        // A non-sRGB view so the window's pixels equal the headless renderer's.
        let plain = caps.formats.iter().copied().find(|f| {
            matches!(
                f,
                wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Bgra8Unorm
            )
        });
        let view_format = match plain {
            Some(f) => {
                config.format = f;
                f
            }
            None => {
                let f = config.format.remove_srgb_suffix();
                config.view_formats = vec![f];
                f
            }
        };
        let copy_src = caps.usages.contains(wgpu::TextureUsages::COPY_SRC);
        config.usage = wgpu::TextureUsages::RENDER_ATTACHMENT;
        if copy_src {
            config.usage |= wgpu::TextureUsages::COPY_SRC;
        }
        config.present_mode = if self.script.is_some() {
            wgpu::PresentMode::AutoNoVsync
        } else {
            wgpu::PresentMode::AutoVsync
        };
        config.alpha_mode = caps.alpha_modes[0];
        surface.configure(&device, &config);
        let painter = FramePainter::new(&device, view_format, AntiAliasing::Analytic);
        let egui_painter = EguiPainter::new(&device, view_format, Some(DEPTH_FORMAT), 1);
        let ctx = egui::Context::default();
        ctx.set_fonts(crate::render::font_definitions());
        ctx.set_visuals(egui::Visuals::dark());
        let max_side = device.limits().max_texture_dimension_2d as usize;
        let egui_state = egui_winit::State::new(
            ctx,
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(max_side),
        );
        let info = format!("{:?} on {}", ainfo.backend, ainfo.name);
        self.viewer.gpu = info.clone();
        self.gfx = Some(Gfx {
            window,
            surface,
            device,
            queue,
            config,
            view_format,
            copy_src,
            painter,
            egui_painter,
            egui_state,
            info,
        });
        Ok(())
    }

    /// True while the script must wait for the input of its earlier lines to be delivered.
    fn input_pending(&self) -> bool {
        !self.pending_input.is_empty() || self.scrolling
    }

    /// Runs the script's events due at this frame (before the UI). An error names the line.
    fn script_before(&mut self) -> Result<(), String> {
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
                Action::Time(t) => {
                    v.playing = false;
                    v.set_time(t);
                }
                Action::Play => v.playing = true,
                Action::Pause => v.playing = false,
                Action::Speed(s) => v.speed = s.clamp(0.1, 1000.0),
                Action::Click(..)
                | Action::DoubleClick(..)
                | Action::Drag { .. }
                | Action::Scroll { .. }
                | Action::Key(_) => self.pending_input.extend(inputs(&ev.action)),
                Action::Mu(mu) => {
                    v.scene.plan.mu = mu;
                    v.replan();
                }
                Action::Duration(d) => {
                    if super::ui::tf_is_output(&v.scene.plan) {
                        return Err(format!(
                            "script line {}: duration: under model acc-fixed with the fuel/time trade-off, t_f is an output (ACC eq. 9), not a setting; the panel shows it read-only",
                            ev.line
                        ));
                    }
                    let k = v
                        .rotation_now()
                        .min(v.scene.rotations.len().saturating_sub(1));
                    if let Some(r) = v.scene.rotations.get_mut(k) {
                        r.duration = d;
                    }
                    v.replan();
                }
                Action::Cost(c) => {
                    v.scene.plan.cost = c;
                    v.replan();
                }
                Action::Model(m) => {
                    v.scene.plan.model = m;
                    v.replan();
                }
                Action::Select(i) => v.selected = i,
                Action::Export => v.start_export(),
                Action::Screenshot(_)
                | Action::PlanJson(_)
                | Action::CameraJson(_)
                | Action::Quit => {}
            }
        }
        Ok(())
    }

    fn finish(&mut self) {
        if let Some(s) = self.started {
            let secs = s.elapsed().as_secs_f64();
            let fps = if secs > 0.0 {
                self.frames_timed as f64 / secs
            } else {
                0.0
            };
            let (w, h) = self
                .gfx
                .as_ref()
                .map(|g| (g.config.width, g.config.height))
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
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        let t_start = Instant::now();
        // Hold the script while a re-plan is under way, so its next events see the new plan.
        if self.script.is_some() && self.viewer.planner.busy() {
            let a = self.viewer.planner.wait(Duration::from_secs(60));
            self.viewer.receive(a);
        } else {
            let a = self.viewer.planner.poll();
            self.viewer.receive(a);
        }
        if let Err(e) = self.script_before() {
            self.error = Some(e);
            event_loop.exit();
            return;
        }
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
        self.viewer.fps = self.fps_window.len() as f64;

        let Some(g) = &mut self.gfx else { return };
        // The script's input of this frame: window events through egui-winit, as a user's.
        let mut direct = Vec::new();
        for input in self.pending_input.pop_front().unwrap_or_default() {
            match input {
                Input::Window(ev) => {
                    let _ = g.egui_state.on_window_event(&g.window, &ev);
                }
                Input::Egui(ev) => direct.push(ev),
            }
        }
        let mut raw = g.egui_state.take_egui_input(&g.window);
        raw.events.extend(direct);
        let ctx = g.egui_state.egui_ctx().clone();
        let viewer = &mut self.viewer;
        let full = ctx.run_ui(raw, |ui| viewer.ui(ui));
        self.scrolling = ctx.input(|i| i.is_scrolling());
        g.egui_state
            .handle_platform_output(&g.window, full.platform_output);
        let ppp = full.pixels_per_point;

        // The 3-D view's rectangle in pixels.
        let (sw, sh) = (g.config.width, g.config.height);
        let r = self.viewer.view_rect;
        let x0 = ((r.min.x * ppp).round().max(0.0) as u32).min(sw.saturating_sub(1));
        let y0 = ((r.min.y * ppp).round().max(0.0) as u32).min(sh.saturating_sub(1));
        let x1 = ((r.max.x * ppp).round().max(0.0) as u32).min(sw);
        let y1 = ((r.max.y * ppp).round().max(0.0) as u32).min(sh);
        let (vw, vh) = (x1.saturating_sub(x0).max(1), y1.saturating_sub(y0).max(1));
        self.viewer.view_px = (vw, vh);

        let t_ui = Instant::now();
        let frame = match g.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) => f,
            wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                g.surface.configure(&g.device, &g.config);
                g.window.request_redraw();
                return;
            }
            _ => {
                g.window.request_redraw();
                return;
            }
        };
        let t_acquired = Instant::now();
        let surface_view = frame.texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(g.view_format),
            ..Default::default()
        });
        let mut enc = g
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("pivot view frame"),
            });
        // The 3-D view: prepared for its rectangle, drawn straight into the window's pass (no
        // offscreen image to copy: on a software rasteriser that copy cost ~3 ms a frame).
        let snap = self.viewer.snapshot();
        let cam = self.viewer.camera(vw, vh);
        let prepared = match g.painter.prepare(
            &g.device,
            &g.queue,
            vw,
            vh,
            &self.viewer.shown.statics,
            &snap,
            &cam,
            &self.viewer.layers,
        ) {
            Ok(p) => Some(p),
            Err(e) => {
                self.viewer.status = format!("draw failed: {e}");
                None
            }
        };
        // The panels: egui's texture changes before painting, its meshes.
        let mut textures = full.textures_delta;
        let set: Vec<_> = std::mem::take(&mut textures.set)
            .into_iter()
            .flat_map(|(id, deltas)| deltas.into_iter().map(move |d| (id, d)))
            .collect();
        g.egui_painter.set_textures(&g.device, &g.queue, set);
        let prims = ctx.tessellate(full.shapes, ppp);
        g.egui_painter
            .upload(&g.device, &g.queue, &prims, sw, sh, ppp);
        // Screenshots: of the script, or the panel's "save frame PNG".
        let mut shot = None;
        if let Some(p) = self.viewer.requests.save_view.take() {
            shot = Some(Shot {
                path: p,
                view_only: true,
            });
        }
        let after = match &mut self.script {
            Some(_) if !self.pending_input.is_empty() || self.scrolling => After::default(),
            Some(script) => script_after(script, self.frame, &self.viewer, [x0, y0, vw, vh]),
            None => After::default(),
        };
        if after.shot.is_some() {
            shot = after.shot;
        }
        // Where a screenshot is copied from: the surface texture itself, or (a surface without
        // COPY_SRC, as on GL) an offscreen texture the very same commands are recorded into.
        let offscreen = (shot.is_some() && !g.copy_src).then(|| {
            g.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("pivot view screenshot"),
                size: wgpu::Extent3d {
                    width: sw,
                    height: sh,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: g.view_format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        });
        let offscreen_view = offscreen
            .as_ref()
            .map(|t| t.create_view(&Default::default()));
        let depth = match g.painter.depth_view(&g.device, sw, sh) {
            Ok(d) => d,
            Err(e) => {
                self.error = Some(e.to_string());
                event_loop.exit();
                return;
            }
        };
        for view in std::iter::once(&surface_view).chain(offscreen_view.as_ref()) {
            // Cleared to the 3-D view's background; the panels paint their own.
            let mut pass = begin_frame_pass(&mut enc, "pivot view window", view, None, &depth);
            if let Some(p) = &prepared {
                g.painter.record(&mut pass, p, [x0, y0]);
            }
            g.egui_painter.paint(&mut pass, [0, 0], sw, sh);
        }
        // Textures egui no longer needs, after painting.
        g.egui_painter
            .free_textures(std::mem::take(&mut textures.free));
        let source = offscreen.as_ref().unwrap_or(&frame.texture);
        let readback = if shot.is_some() {
            let padded = (sw * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
                * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
            let buf = g.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("pivot view screenshot"),
                size: padded as u64 * sh as u64,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            enc.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture: source,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &buf,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(padded),
                        rows_per_image: Some(sh),
                    },
                },
                wgpu::Extent3d {
                    width: sw,
                    height: sh,
                    depth_or_array_layers: 1,
                },
            );
            Some((buf, padded))
        } else {
            None
        };
        let cmds = enc.finish();
        let t_recorded = Instant::now();
        let index = g.queue.submit([cmds]);
        let t_submitted = Instant::now();
        if self.profile.is_some() {
            let _ = g.device.poll(wgpu::PollType::Wait {
                submission_index: Some(index.clone()),
                timeout: None,
            });
        }
        let t_drawn = Instant::now();
        g.window.pre_present_notify();
        g.queue.present(frame);
        if let Some(p) = self.profile.as_mut().filter(|_| self.started.is_some()) {
            let t_presented = Instant::now();
            p.ui += (t_ui - t_start).as_secs_f64();
            p.acquire += (t_acquired - t_ui).as_secs_f64();
            p.record += (t_recorded - t_acquired).as_secs_f64();
            p.submit += (t_submitted - t_recorded).as_secs_f64();
            p.gpu += (t_drawn - t_submitted).as_secs_f64();
            p.present += (t_presented - t_drawn).as_secs_f64();
        }
        let image = readback.and_then(|(buf, padded)| {
            read_buffer(&g.device, &buf, index, padded, sw, sh, g.view_format)
        });

        if self.started.is_none() {
            self.started = Some(Instant::now());
        } else {
            self.frames_timed += 1;
        }
        if let Some(s) = shot {
            let result = match &image {
                Some(img) => save_shot(img, &s, [x0, y0, vw, vh], &self.viewer),
                None => Err(format!(
                    "{}: the frame could not be read back from the GPU",
                    s.path.display()
                )),
            };
            match result {
                Ok(msg) => self.viewer.status = msg,
                Err(e) => {
                    self.viewer.status = e.clone();
                    if self.script.is_some() {
                        self.error = Some(e);
                        event_loop.exit();
                    }
                }
            }
        }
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
        let repaint = full
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .map(|v| v.repaint_delay)
            .unwrap_or(Duration::MAX);
        if let Some(g) = &self.gfx {
            if self.script.is_some()
                || self.viewer.playing
                || self.viewer.export.is_some()
                || self.viewer.planner.busy()
                || repaint.is_zero()
            {
                g.window.request_redraw();
            } else if repaint < Duration::from_secs(3600) {
                event_loop.set_control_flow(ControlFlow::WaitUntil(Instant::now() + repaint));
            }
        }
    }
}

/// What the script's events due after a frame ask for.
#[derive(Default)]
struct After {
    shot: Option<Shot>,
    quit: bool,
    error: Option<String>,
}

/// Runs the script's events due after frame `frame`: `plan-json` at once, at most one
/// `screenshot` (the rest wait for the next frame), `quit`.
fn script_after(
    script: &mut VecDeque<Event>,
    frame: u64,
    viewer: &Viewer,
    view: [u32; 4],
) -> After {
    let mut out = After::default();
    if viewer.planner.busy() || viewer.export.is_some() {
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
            Action::PlanJson(ref p) | Action::CameraJson(ref p) => {
                let json = if matches!(ev.action, Action::PlanJson(_)) {
                    viewer.panel_json()
                } else {
                    viewer.camera_json(view)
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

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), String> {
    if let Some(d) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(d).map_err(|e| format!("{}: {e}", d.display()))?;
    }
    std::fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))
}

fn read_buffer(
    device: &wgpu::Device,
    buf: &wgpu::Buffer,
    index: wgpu::SubmissionIndex,
    padded: u32,
    w: u32,
    h: u32,
    format: wgpu::TextureFormat,
) -> Option<RgbaImage> {
    let (tx, rx) = std::sync::mpsc::channel();
    buf.map_async(wgpu::MapMode::Read, .., move |r| {
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::Wait {
            submission_index: Some(index),
            timeout: None,
        })
        .ok()?;
    rx.recv().ok()?.ok()?;
    let data = buf.get_mapped_range(..).ok()?;
    let bgra = matches!(
        format,
        wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
    );
    let mut img = RgbaImage::new(w, h);
    let row = (w * 4) as usize;
    let out: &mut [u8] = &mut img;
    for (y, dst) in out.chunks_exact_mut(row).enumerate() {
        let s = y * padded as usize;
        dst.copy_from_slice(&data[s..s + row]);
        for px in dst.chunks_exact_mut(4) {
            if bgra {
                px.swap(0, 2);
            }
            px[3] = 255;
        }
    }
    drop(data);
    buf.unmap();
    Some(img)
}

fn save_shot(img: &RgbaImage, shot: &Shot, view: [u32; 4], v: &Viewer) -> Result<String, String> {
    let [x, y, w, h] = view;
    let out = if shot.view_only {
        image::imageops::crop_imm(img, x, y, w, h).to_image()
    } else {
        img.clone()
    };
    if let Some(d) = shot.path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(d).map_err(|e| format!("{}: {e}", d.display()))?;
    }
    crate::render::write_png_atomic(&out, &shot.path, true).map_err(|e| e.to_string())?;
    if !shot.view_only {
        let meta = serde_json::json!({
            "window": [img.width(), img.height()],
            "view": [x, y, w, h],
            "t": v.t,
            "camera": v.camera_json(view),
            "gpu": v.gpu,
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
            g.window.request_redraw();
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(g) = &mut self.gfx else { return };
        let resp = g.egui_state.on_window_event(&g.window, &event);
        match event {
            WindowEvent::CloseRequested => {
                self.finish();
                event_loop.exit();
            }
            WindowEvent::Resized(size) => {
                if size.width > 0 && size.height > 0 {
                    g.config.width = size.width;
                    g.config.height = size.height;
                    g.surface.configure(&g.device, &g.config);
                }
                g.window.request_redraw();
            }
            WindowEvent::RedrawRequested => self.redraw(event_loop),
            _ => {
                if resp.repaint {
                    g.window.request_redraw();
                }
            }
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(g) = &self.gfx
            && (self.script.is_some() || self.viewer.playing || self.viewer.planner.busy())
        {
            g.window.request_redraw();
        }
    }
}
