//! The command line's one error type: every failure of a `pivot` command, its one-line message
//! (naming the flag where a flag's value is wrong) and its exit status (2: bad input, 1: anything
//! else, 128 + N: signal N).

use std::path::PathBuf;

use crate::figure::FigureError;
use crate::jobs::{JobError, Opt};
use crate::output::OutputError;
use crate::render::RenderError;
use crate::scene::SceneError;
use crate::viewer::ViewerError;

/// Why a `pivot` command failed.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The scene file is missing or wrong, or it cannot be planned.
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error(transparent)]
    Figure(FigureError),
    #[error(transparent)]
    Render(RenderError),
    /// A flag's value that cannot be used: `--fps 0: allowed: (0, 1000] frames per second`
    /// (a switch's, with no value: `--closed-loop: ...`).
    #[error("{flag}{}{value}: {reason}", if value.is_empty() { "" } else { " " })]
    Flag {
        flag: &'static str,
        value: String,
        reason: String,
    },
    /// A job's failure that no flag mends: a file, a signal, shards that do not merge.
    #[error(transparent)]
    Job(JobError),
    #[error("cannot write to standard output: {0}")]
    Stdout(std::io::Error),
    /// `pivot view`: the viewer's own error, with its own exit status.
    #[error(transparent)]
    Viewer(ViewerError),
    /// `pivot figure all`: the folder of the papers' scenes is not there.
    #[error(
        "{}: no such folder of scenes (give --scenes DIR, the folder holding jgcd-figure4a.toml and the others)",
        path.display()
    )]
    NoScenes { path: PathBuf },
    /// A renderer's error that a flag can mend, told with that flag.
    #[error("{source}; {hint}")]
    Hinted {
        source: RenderError,
        hint: &'static str,
    },
}

impl From<FigureError> for CliError {
    /// The figure errors that a flag's value caused are told by the flag's name.
    fn from(e: FigureError) -> Self {
        match e {
            FigureError::NoSuchRotation {
                rotation,
                file,
                count,
            } => CliError::flag(
                "--rotation",
                rotation,
                format!(
                    "the scene {file} has {count} rotation{} (1 to {count})",
                    if count == 1 { "" } else { "s" }
                ),
            ),
            FigureError::NoScenes { path } => CliError::NoScenes { path },
            e => CliError::Figure(e),
        }
    }
}

impl From<RenderError> for CliError {
    /// The renderer's errors that a flag can mend are told with that flag.
    fn from(e: RenderError) -> Self {
        let hint = match e {
            RenderError::NoAdapter { .. } => "choose another with --backend gl or --backend vulkan",
            RenderError::Output(OutputError::FfmpegMissing) => {
                "or leave out --mp4 (PNG frames and --gif need nothing)"
            }
            e => return CliError::Render(e),
        };
        CliError::Hinted { source: e, hint }
    }
}

impl From<OutputError> for CliError {
    fn from(e: OutputError) -> Self {
        RenderError::from(e).into()
    }
}

/// The flag (or argument) that stands for a job's option on the command line.
pub fn flag_of(opt: Opt) -> &'static str {
    match opt {
        Opt::At => "--at",
        Opt::Backend => "--backend",
        Opt::ClosedLoop => "--closed-loop",
        Opt::Compare => "--compare",
        Opt::Duration => "--duration",
        Opt::Fps => "--fps",
        Opt::Frames => "--frames",
        Opt::Gif => "--gif",
        Opt::Mp4 => "--mp4",
        Opt::Out => "--out",
        Opt::Runs => "--runs",
        Opt::Seed => "--seed",
        Opt::Shard => "--shard",
        Opt::ShardFile => "FILE",
        Opt::Size => "--size",
        Opt::Step => "--step",
        Opt::Strategy => "--strategy",
    }
}

impl From<JobError> for CliError {
    /// A job's option is told by its flag; every other failure keeps its own message.
    fn from(e: JobError) -> Self {
        match e {
            JobError::Scene(e) => CliError::Scene(e),
            JobError::Option { opt, value, reason } => CliError::flag(flag_of(opt), value, reason),
            JobError::Render(e) => e.into(),
            e => CliError::Job(e),
        }
    }
}

impl From<ViewerError> for CliError {
    /// The viewer's option is told by its flag; every other failure keeps its own message.
    fn from(e: ViewerError) -> Self {
        match e {
            ViewerError::Scene(e) => CliError::Scene(e),
            ViewerError::Option { opt, value, reason } => {
                CliError::flag(flag_of(opt), value, reason)
            }
            e => CliError::Viewer(e),
        }
    }
}

impl CliError {
    /// A flag's value that cannot be used.
    pub fn flag(flag: &'static str, value: impl ToString, reason: impl ToString) -> Self {
        CliError::Flag {
            flag,
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }

    /// The exit status: 2 for bad input (scene, flags, options), 1 for anything else.
    pub fn status(&self) -> u8 {
        match self {
            CliError::Scene(_) | CliError::Flag { .. } | CliError::NoScenes { .. } => 2,
            CliError::Figure(e) => figure_status(e),
            CliError::Render(RenderError::InvalidOptions(_)) => 2,
            CliError::Render(_) | CliError::Stdout(_) | CliError::Hinted { .. } => 1,
            CliError::Viewer(e) => viewer_status(e),
            CliError::Job(JobError::Interrupted { signal, .. }) => (128 + signal) as u8,
            CliError::Job(e) if e.is_bad_input() => 2,
            CliError::Job(_) => 1,
        }
    }
}

/// A figure's exit status: 2 for bad input (scene, arguments), 1 for anything else.
fn figure_status(e: &FigureError) -> u8 {
    match e {
        FigureError::Scene(_)
        | FigureError::Input(_)
        | FigureError::NoSuchRotation { .. }
        | FigureError::NoScenes { .. } => 2,
        FigureError::Write { .. } | FigureError::Draw(_) => 1,
    }
}

/// The viewer's exit status: 1 where the machine failed (no display, no adapter, a device or a
/// file), 2 for bad input (the scene, a flag, the script).
fn viewer_status(e: &ViewerError) -> u8 {
    use ViewerError::*;
    match e {
        NoDisplay
        | EventLoop(_)
        | EventLoopRun(_)
        | Window(_)
        | Surface(_)
        | NoAdapter
        | Device { .. }
        | SurfaceUnsupported
        | Render(_)
        | Readback(_)
        | Io { .. }
        | DurationIsOutput(_) => 1,
        _ => 2,
    }
}
