//! Why a job failed: the error of the layer below, or one of the job's options, named by an
//! [`Opt`] that the command line spells as its flag and the Python module as its argument.

use std::path::PathBuf;

use crate::output::OutputError;
use crate::render::RenderError;
use crate::report::merge::MergeError;
use crate::scene::SceneError;

/// An option of a job. Each front end has its own spelling: `--runs` on the command line,
/// `runs=` in Python.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Opt {
    /// `pivot render --at`, Python's `render(t=...)`.
    At,
    Backend,
    ClosedLoop,
    Compare,
    Duration,
    Fps,
    Frames,
    Gif,
    Mp4,
    Out,
    Runs,
    Seed,
    Shard,
    /// `pivot montecarlo merge FILE...`: one of the shards' files.
    ShardFile,
    Size,
    Step,
    Strategy,
}

/// Why a job did not finish.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// The scene is wrong, or it cannot be planned.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// An option's value that cannot be used.
    #[error("{value}: {reason}")]
    Option {
        opt: Opt,
        value: String,
        reason: String,
    },
    #[error(transparent)]
    Render(RenderError),
    /// A file that cannot be read or written (or its folder).
    #[error("{}: cannot {what}: {source}", path.display())]
    Io {
        path: PathBuf,
        what: &'static str,
        source: std::io::Error,
    },
    #[error("{}: cannot write: folder {} does not exist", path.display(), folder.display())]
    NoFolder { path: PathBuf, folder: PathBuf },
    /// An output file whose folder cannot be written to.
    #[error("{}: {source}", path.display())]
    Output { path: PathBuf, source: OutputError },
    /// Shards that do not make one job.
    #[error(transparent)]
    Merge(#[from] MergeError),
    /// A Monte Carlo job stopped by SIGINT or SIGTERM after finishing `done` runs of `of`.
    #[error(
        "interrupted by {}: stopped after {done} of {of} runs; the summary and the CSV cover those {done}",
        if *signal == 2 { "SIGINT" } else { "SIGTERM" }
    )]
    Interrupted { signal: i32, done: usize, of: u64 },
}

impl JobError {
    /// An option's value that cannot be used.
    pub fn option(opt: Opt, value: impl ToString, reason: impl ToString) -> Self {
        JobError::Option {
            opt,
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }

    /// A file that cannot be read or written.
    pub fn io(path: &std::path::Path, what: &'static str, source: std::io::Error) -> Self {
        JobError::Io {
            path: path.to_path_buf(),
            what,
            source,
        }
    }

    /// Bad input (the scene, an option, shards that do not merge) rather than a failure of the
    /// machine (a device, a disk, a signal).
    pub fn is_bad_input(&self) -> bool {
        match self {
            JobError::Scene(_) | JobError::Option { .. } | JobError::Merge(_) => true,
            JobError::Render(e) => matches!(e, RenderError::InvalidOptions(_)),
            _ => false,
        }
    }
}

impl From<RenderError> for JobError {
    fn from(e: RenderError) -> Self {
        JobError::Render(e)
    }
}

impl From<OutputError> for JobError {
    fn from(e: OutputError) -> Self {
        JobError::Render(RenderError::from(e))
    }
}
