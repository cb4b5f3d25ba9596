//! `Scene.render` and `Scene.render_sequence`: the library's render job, headless, with the
//! keyword arguments standing for its options.

use std::path::PathBuf;

use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray3};
use pivot::jobs::{JobError, Quiet, RenderJob, check_at};
use pivot::render::{Backend, Renderer};
use pivot::scene::Scene;
use pyo3::prelude::*;

use crate::errors::{argument_error, job_error};
use crate::threads::DetachInPool;

/// The render job of the keyword arguments `size`, `backend` and `closed_loop`.
pub fn job(size: Option<(u32, u32)>, backend: &str, closed_loop: bool) -> PyResult<RenderJob> {
    let backend: Backend = backend
        .parse()
        .map_err(|e| argument_error("backend", format!("{backend:?}"), &format!("{e}")))?;
    Ok(RenderJob {
        size,
        backend,
        closed_loop,
        ..RenderJob::default()
    })
}

/// One still at maneuver time `t`, into memory; rendered without the GIL.
pub fn still<'py>(
    py: Python<'py>,
    scene: &Scene,
    job: RenderJob,
    t: f64,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let (w, h, rgba) = py
        .detach_in_pool(|| -> Result<_, JobError> {
            let options = job.overrides()?.options(scene)?;
            let timeline = job.timeline(scene, &Quiet)?;
            check_at(Some(t), timeline.as_ref())?;
            let mut renderer = Renderer::new(&options)?;
            let image = renderer.render(timeline.as_ref(), t)?;
            Ok((
                image.width() as usize,
                image.height() as usize,
                image.into_raw(),
            ))
        })
        .map_err(job_error)?;
    let image = Array3::from_shape_vec((h, w, 4), rgba).map_err(|e| {
        pyo3::exceptions::PyRuntimeError::new_err(format!("rendered image shape: {e}"))
    })?;
    Ok(image.into_pyarray(py))
}

/// `out`/frame_0000.png ...: returns the line `pivot render` prints.
pub fn sequence(
    py: Python<'_>,
    scene: &Scene,
    job: RenderJob,
    out: PathBuf,
    frames: Option<usize>,
) -> PyResult<String> {
    let job = RenderJob { out, frames, ..job };
    py.detach_in_pool(|| Ok(job.run(scene, &Quiet)?.text))
        .map_err(job_error)
}
