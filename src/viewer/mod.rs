//! `pivot view SCENE`: an interactive window over a maneuver, drawn by the same
//! `FramePainter` as `pivot render`, with a timeline, an orbit camera, live re-planning and a
//! scripted mode for tests.
//!
//! * [`ui`]: the panels, their state and egui widgets; [`command`]: the viewer's actions, which
//!   the widgets, the keys and the script all produce; [`planner`]: re-planning off the UI
//!   thread; [`layout`]: the panels' sizes and where the parts of a frame went;
//! * [`app`]: winit's event loop, egui-winit, the frame (3-D view and panels in one pass,
//!   through the renderer's `FramePainter` and egui pipeline); [`surface`]: the window's wgpu
//!   surface; [`script`]: `--script FILE`, whose pointer and key commands [`input`] turns into
//!   input events; [`error`]: why the viewer stopped.

mod app;
mod command;
mod error;
mod input;
mod layout;
mod planner;
mod script;
mod surface;
mod ui;

use std::path::{Path, PathBuf};

pub use error::ViewerError;
pub(crate) use script::help as script_help;

use crate::jobs::{Opt, RenderOverrides, STRATEGY_WITHOUT_CAMPAIGN, closed_loop_with_campaign};
use crate::limits::{SizeError, WINDOW_SIZE};
use crate::render::Backend;
use crate::scene::Scene;

use layout::SIDE_WIDTH;

/// Options of `pivot view` (the command line's flags, `cli/view.rs`).
#[derive(Debug, Clone)]
pub struct ViewOptions {
    /// Run the events of this script and exit ([`script_help`] lists its commands).
    pub script: Option<PathBuf>,
    /// wgpu backend: gl, vulkan or auto.
    pub backend: Backend,
    /// Window size in pixels, WxH.
    pub size: String,
    /// Show the closed-loop flight (`pivot simulate`) instead of the plan.
    pub closed_loop: bool,
    /// A campaign scene: the strategy whose campaign to fly (default: equalised where the scene
    /// lists it, else its first); the panel switches it.
    pub strategy: Option<crate::sim::model::Strategy>,
}

/// Why there is no display to open a window on, if there is none.
fn no_display() -> Option<ViewerError> {
    let set = |v: &str| std::env::var_os(v).is_some_and(|s| !s.is_empty());
    (!set("DISPLAY")).then_some(ViewerError::NoDisplay)
}

/// The window's size in pixels, from the size option (WxH).
fn window_size(args: &ViewOptions) -> Result<(u32, u32), ViewerError> {
    WINDOW_SIZE.parse(&args.size).map_err(|e| {
        let reason = match e {
            SizeError::Form => "give the window size as WxH, e.g. 1280x800".to_string(),
            SizeError::Range(_) => format!(
                "the window must be from {}x{} (the side panel alone is {SIDE_WIDTH} pixels wide) to {}x{}",
                WINDOW_SIZE.min.0, WINDOW_SIZE.min.1, WINDOW_SIZE.max.0, WINDOW_SIZE.max.1
            ),
        };
        ViewerError::option(Opt::Size, &args.size, reason)
    })
}

/// The strategy a campaign scene is flown with (the strategy option or the default); None
/// without a campaign.
fn campaign_strategy(
    scene: &Scene,
    args: &ViewOptions,
) -> Result<Option<crate::sim::campaign::Strategy>, ViewerError> {
    let Some(spec) = &scene.campaign else {
        return match args.strategy {
            Some(s) => Err(ViewerError::option(
                Opt::Strategy,
                s,
                STRATEGY_WITHOUT_CAMPAIGN,
            )),
            None => Ok(None),
        };
    };
    if args.closed_loop {
        return Err(ViewerError::option(
            Opt::ClosedLoop,
            "",
            closed_loop_with_campaign(scene),
        ));
    }
    crate::sim::timeline::campaign_strategy(spec, args.strategy)
        .map(Some)
        .map_err(|source| ViewerError::option(Opt::Strategy, source.asked, source))
}

/// Runs the viewer on `scene_path`; returns what to print when it ends (frames/s).
pub fn open(scene_path: &Path, args: &ViewOptions) -> Result<String, ViewerError> {
    let scene = Scene::load(scene_path)?;
    let size = window_size(args)?;
    let backend = args.backend;
    let events = args.script.as_deref().map(script::load).transpose()?;
    let camera = RenderOverrides::default()
        .options(&scene)
        .map_err(ViewerError::Camera)?
        .camera;
    let strategy = campaign_strategy(&scene, args)?;
    if let Some(e) = no_display() {
        return Err(e);
    }
    // The first plan: an infeasible scene cannot be shown at all.
    let shown = planner::plan_scene(&scene, args.closed_loop, strategy)?;
    let viewer = ui::Viewer::new(scene, args.closed_loop, shown, (camera, backend));
    let event_loop = winit::event_loop::EventLoop::new().map_err(ViewerError::EventLoop)?;
    let mut app = app::App::new(viewer, backend, size, events);
    event_loop
        .run_app(&mut app)
        .map_err(ViewerError::EventLoopRun)?;
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    Ok(app.summary.clone())
}
