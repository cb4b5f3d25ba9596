//! pivot's errors as Python exceptions: bad input is `pivot.SceneError` (a `ValueError`) whose
//! text is the command line's one line; a missing graphics adapter or a failed write is a
//! `RuntimeError` or `OSError` with the renderer's own message.

use pivot::cli::CliError;
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

create_exception!(
    pivot,
    SceneError,
    PyValueError,
    "A scene or an argument that cannot be used. str(e) is the one line the pivot command line \
     prints: the file (or the argument), the field and what is allowed."
);

/// A scene that cannot be read, validated or planned.
pub fn scene_error(e: pivot::scene::SceneError) -> PyErr {
    SceneError::new_err(e.to_string())
}

/// Any failure of a command's path: exit status 2 (bad input) is a `SceneError`, a file that
/// cannot be written an `OSError`, the rest (no graphics adapter, a device error) a
/// `RuntimeError`.
pub fn cli_error(e: CliError) -> PyErr {
    let text = e.to_string();
    match e {
        _ if e.status() == 2 => SceneError::new_err(text),
        CliError::Io { .. } | CliError::NoFolder { .. } | CliError::Output { .. } => {
            PyOSError::new_err(text)
        }
        _ => PyRuntimeError::new_err(text),
    }
}

/// A keyword argument outside what pivot allows: `name value: reason`, as a flag's error reads.
pub fn argument_error(name: &str, value: impl std::fmt::Display, reason: &str) -> PyErr {
    SceneError::new_err(format!("{name} {value}: {reason}"))
}
