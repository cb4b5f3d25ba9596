//! Why the viewer stopped, or why a script line, a file or a frame failed: one type for the
//! whole viewer, with the exit status each case gives.

use std::path::PathBuf;

use crate::jobs::Opt;
use crate::render::RenderError;
use crate::scene::SceneError;
use crate::sim::campaign::Strategy;
use crate::sim::model::{Cost, Model};
use crate::sim::timeline::StrategyNotListed;

/// What `pivot view` says when there is no display to open its window on.
pub(crate) const NO_DISPLAY: &str =
    "`pivot view` needs a display to open its window, and there is none";

/// The usage of a script's `drag` line.
pub(crate) const DRAG_USAGE: &str = "drag X0 Y0 X1 Y1 [left|right|middle] [shift] [steps N]";

#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// An option's value that cannot be used; the front end names the option (`--size` on the
    /// command line).
    #[error("{value}: {reason}")]
    Option {
        opt: Opt,
        value: String,
        reason: String,
    },
    /// The camera of the scene's `[render]` table.
    #[error(transparent)]
    Camera(RenderError),
    #[error(
        "{none} (DISPLAY is not set; this build opens X11 windows). Without a display, \
         render images headless with `pivot render SCENE --at T` (a still) or `pivot render \
         SCENE` (PNG frames, --gif, --mp4), or run the viewer under `xvfb-run -a pivot view ...`",
        none = NO_DISPLAY
    )]
    NoDisplay,
    #[error(
        "{none}: {0}. Without a display, render images headless with `pivot render SCENE --at T` or `pivot render SCENE`",
        none = NO_DISPLAY
    )]
    EventLoop(winit::error::EventLoopError),
    #[error("the window's event loop failed: {0}")]
    EventLoopRun(winit::error::EventLoopError),

    // The window and its GPU.
    #[error("cannot open a window: {0}")]
    Window(winit::error::OsError),
    #[error("cannot create a wgpu surface for the window: {0}")]
    Surface(wgpu::CreateSurfaceError),
    #[error("no wgpu adapter can draw into this window (tried the chosen backends)")]
    NoAdapter,
    #[error("{adapter}: no device: {message}")]
    Device { adapter: String, message: String },
    #[error("the window's surface is not supported by the adapter")]
    SurfaceUnsupported,
    #[error(transparent)]
    Render(#[from] RenderError),
    #[error("{0}: the frame could not be read back from the GPU")]
    Readback(PathBuf),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },

    // The script.
    #[error("{path}: cannot read the script: {source}")]
    ScriptRead {
        path: PathBuf,
        source: std::io::Error,
    },
    /// A line of the script file `path` is wrong.
    #[error("{path}: {source}")]
    InScript {
        path: PathBuf,
        source: Box<ViewerError>,
    },
    #[error("line {0}: starts with a frame number, e.g. `10 time 5`")]
    NoFrame(usize),
    /// `known`: the commands there are.
    #[error("line {line}: unknown command `{command}` ({known})")]
    UnknownCommand {
        line: usize,
        command: String,
        known: String,
    },
    #[error("line {line}: {what} needs a number")]
    NeedsNumber { line: usize, what: &'static str },
    #[error("line {line}: {what}: {value} is not a window coordinate (pixels)")]
    NotACoordinate {
        line: usize,
        what: &'static str,
        value: f32,
    },
    #[error("line {line}: {command} needs a path")]
    NeedsPath { line: usize, command: &'static str },
    #[error("line {0}: {usage}", usage = DRAG_USAGE)]
    DragUsage(usize),
    #[error("line {0}: drag ... steps N needs a whole number from 1 to 1000")]
    DragSteps(usize),
    #[error("line {line}: drag: unknown option `{option}` ({usage})", usage = DRAG_USAGE)]
    DragOption { line: usize, option: String },
    #[error("line {0}: scroll X Y N: N is a number of wheel notches, -1000 to 1000")]
    Notches(usize),
    #[error("line {0}: key needs a name")]
    KeyName(usize),
    #[error(
        "line {line}: key `{name}` is not a key (space, left, right, home, end, f, t, or an egui key name)"
    )]
    NotAKey { line: usize, name: String },
    #[error(
        "line {0}: cost needs {a} or {b}",
        a = Cost::Entropy, b = Cost::Pairwise
    )]
    CostName(usize),
    #[error(
        "line {0}: model needs {a}, {b} or {c}",
        a = Model::Jgcd, b = Model::AccFixed, c = Model::AccDynamic
    )]
    ModelName(usize),
    #[error(
        "script line {0}: duration: under model {m} with the fuel/time trade-off, t_f is an output (ACC eq. 9), not a setting; the panel shows it read-only",
        m = Model::AccFixed
    )]
    DurationIsOutput(usize),
    #[error("line {0}: strategy needs centroid, min-fuel or equalised")]
    StrategyName(usize),
    #[error("script line {line}: strategy {asked}: {source}")]
    StrategyInScript {
        line: usize,
        asked: Strategy,
        source: StrategyNotListed,
    },
    #[error("script line {0}: strategy {1}: allowed only with a scene that has a [campaign] table")]
    StrategyWithoutCampaign(usize, Strategy),
}

impl ViewerError {
    /// An option's value that cannot be used.
    pub(crate) fn option(opt: Opt, value: impl ToString, reason: impl ToString) -> Self {
        Self::Option {
            opt,
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }

    /// A file that could not be written or read.
    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> Self {
        let path = path.into();
        move |source| Self::Io { path, source }
    }
}
