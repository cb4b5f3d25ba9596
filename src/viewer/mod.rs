//! `pivot view SCENE` (issue 4): an interactive window over a maneuver, drawn by the same
//! `FramePainter` as `pivot render`, with a timeline, an orbit camera, live re-planning and a
//! scripted mode for tests.
//!
//! * [`ui`]: the state and the egui widgets; [`planner`]: re-planning off the UI thread;
//! * [`app`]: winit, the wgpu surface, egui-winit, the frame (3-D view and panels in one pass,
//!   through the renderer's `FramePainter` and egui pipeline); [`script`]: `--script FILE`.

mod app;
mod planner;
mod script;
mod ui;

use std::path::{Path, PathBuf};

use clap::Args;

use crate::render::BackendChoice;
use crate::render_job::{RenderArgs, RenderJobError, parse_size, render_options};
use crate::scene::Scene;

/// Options of `pivot view`.
#[derive(Args, Debug, Clone)]
pub struct ViewArgs {
    /// Run the events of this script (frame-numbered: time, play, click, dblclick, drag, scroll,
    /// key, mu, duration, select, screenshot, plan-json, camera-json, export, quit; see
    /// src/viewer/script.rs) and exit.
    #[arg(long, value_name = "FILE")]
    pub script: Option<PathBuf>,
    /// wgpu backend: gl, vulkan or auto.
    #[arg(long, default_value = "auto")]
    pub backend: String,
    /// Window size in pixels, WxH.
    #[arg(long, value_name = "WxH", default_value = "1280x800")]
    pub size: String,
    /// Show the closed-loop flight (`pivot simulate`) instead of the plan.
    #[arg(long)]
    pub closed_loop: bool,
}

/// The smallest window (pixels) that leaves the 3-D view room beside the side panel and above
/// the timeline; the window cannot be resized below it either.
pub(crate) const MIN_SIZE: (u32, u32) = (640, 400);

fn failure(message: String, status: u8) -> RenderJobError {
    RenderJobError { message, status }
}

const NO_DISPLAY: &str = "`pivot view` needs a display to open its window, and there is none";

/// Why there is no display to open a window on, if there is none.
fn no_display() -> Option<String> {
    let set = |v: &str| std::env::var_os(v).is_some_and(|s| !s.is_empty());
    if set("DISPLAY") {
        None
    } else {
        Some(format!(
            "{NO_DISPLAY} (DISPLAY is not set; this build opens X11 windows). Without a display, \
             render images headless with `pivot render SCENE --at T` (a still) or `pivot render \
             SCENE` (PNG frames, --gif, --mp4), or run the viewer under `xvfb-run -a pivot view ...`"
        ))
    }
}

/// Runs the viewer on `scene_path`; returns what to print when it ends (frames/s).
pub fn run(scene_path: &Path, args: &ViewArgs) -> Result<String, RenderJobError> {
    let scene = Scene::load(scene_path).map_err(|e| failure(e.to_string(), 2))?;
    let (w, h) = parse_size(&args.size).ok_or_else(|| {
        failure(
            format!(
                "--size {}: give the window size as WxH, e.g. 1280x800",
                args.size
            ),
            2,
        )
    })?;
    let fits = |v: u32, least: u32| (least..=8192).contains(&v);
    if !fits(w, MIN_SIZE.0) || !fits(h, MIN_SIZE.1) {
        return Err(failure(
            format!(
                "--size {}: the window must be from {}x{} (the side panel alone is {} pixels wide) to 8192x8192",
                args.size,
                MIN_SIZE.0,
                MIN_SIZE.1,
                ui::SIDE_WIDTH
            ),
            2,
        ));
    }
    let backend = BackendChoice::parse(&args.backend).ok_or_else(|| {
        failure(
            format!("--backend {}: allowed: gl, vulkan, auto", args.backend),
            2,
        )
    })?;
    let events = match &args.script {
        Some(p) => Some(script::load(p).map_err(|e| failure(e, 2))?),
        None => None,
    };
    let camera = render_options(
        &scene,
        &RenderArgs {
            backend: "auto".into(),
            ..RenderArgs::default()
        },
    )?
    .camera;
    if let Some(msg) = no_display() {
        return Err(failure(msg, 1));
    }
    // The first plan: an infeasible scene cannot be shown at all.
    let shown = planner::plan_scene(&scene, args.closed_loop).map_err(|e| failure(e, 2))?;
    let mut viewer = ui::Viewer::new(scene, args.closed_loop, shown, camera);
    viewer.backend = backend;
    let event_loop = winit::event_loop::EventLoop::new().map_err(|e| {
        failure(
            format!(
                "{NO_DISPLAY}: {e}. Without a display, render images headless with `pivot render SCENE --at T` or `pivot render SCENE`"
            ),
            1,
        )
    })?;
    let mut app = app::App::new(viewer, backend, (w, h), events);
    event_loop
        .run_app(&mut app)
        .map_err(|e| failure(format!("the window's event loop failed: {e}"), 1))?;
    if let Some(e) = app.error.take() {
        return Err(failure(e, 1));
    }
    Ok(app.summary.clone())
}
