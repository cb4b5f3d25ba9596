//! pivot's errors as Python exceptions: bad input is `pivot.SceneError` (a `ValueError`) whose
//! text names the file and field, or the keyword argument (`t=`, `size=`, `runs=`), and what is
//! allowed; a missing graphics adapter or a failed write is a `RuntimeError` or `OSError` with
//! the renderer's own message.

use pivot::jobs::{JobError, Opt};
use pivot::render::RenderError;
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

create_exception!(
    pivot,
    SceneError,
    PyValueError,
    "A scene or an argument that cannot be used. str(e) is one line: the file (or the \
     argument), the field and what is allowed."
);

/// A scene that cannot be read, validated or planned.
pub fn scene_error(e: pivot::scene::SceneError) -> PyErr {
    SceneError::new_err(e.to_string())
}

/// The keyword argument that stands for a job's option.
fn argument_of(opt: Opt) -> &'static str {
    match opt {
        Opt::At => "t",
        Opt::Backend => "backend",
        Opt::ClosedLoop => "closed_loop",
        Opt::Compare => "compare",
        Opt::Duration => "duration",
        Opt::Fps => "fps",
        Opt::Frames => "frames",
        Opt::Gif => "gif",
        Opt::Mp4 => "mp4",
        Opt::Out => "out",
        Opt::Runs => "runs",
        Opt::Seed => "seed",
        Opt::Shard => "shard",
        Opt::ShardFile => "parts",
        Opt::Size => "size",
        Opt::Step => "step",
        Opt::Strategy => "strategy",
    }
}

/// A job's failure: bad input (the scene, an argument) is a `SceneError`, a file that cannot be
/// written an `OSError`, the rest (no graphics adapter, a device error) a `RuntimeError`.
pub fn job_error(e: JobError) -> PyErr {
    match e {
        // A part of a merge is named as merge names it (`parts[2]: ...`), not as an argument.
        JobError::Option {
            opt: Opt::ShardFile,
            value,
            reason,
        } => SceneError::new_err(format!("{value}: {reason}")),
        JobError::Option { opt, value, reason } => argument_error(argument_of(opt), value, &reason),
        JobError::Render(RenderError::NoAdapter { .. }) => PyRuntimeError::new_err(format!(
            "{e}; choose another with backend=\"gl\" or backend=\"vulkan\""
        )),
        e if e.is_bad_input() => SceneError::new_err(e.to_string()),
        e @ (JobError::Io { .. } | JobError::NoFolder { .. } | JobError::Output { .. }) => {
            PyOSError::new_err(e.to_string())
        }
        e => PyRuntimeError::new_err(e.to_string()),
    }
}

/// A keyword argument outside what pivot allows: `name=value: reason` (`name: reason` where the
/// argument is a switch that cannot be on).
pub fn argument_error(name: &str, value: impl std::fmt::Display, reason: &str) -> PyErr {
    let value = value.to_string();
    let eq = if value.is_empty() { "" } else { "=" };
    SceneError::new_err(format!("{name}{eq}{value}: {reason}"))
}
