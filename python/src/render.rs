//! `Scene.render` and `Scene.render_sequence`: the headless path of `pivot render`, with the
//! keyword arguments standing for its flags.

use std::path::PathBuf;

use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray3};
use pivot::cli::CliError;
use pivot::render::{Backend, Renderer};
use pivot::render_job::{RenderArgs, campaign_timeline, check_at, run_render};
use pivot::scene::Scene;
use pivot::sim::snapshot::Timeline;
use pyo3::prelude::*;

use crate::errors::{argument_error, cli_error};

/// The flags of one render call.
pub struct Job {
    args: RenderArgs,
}

impl Job {
    /// `size` is `--size WxH`, `backend` `--backend`, `closed_loop` `--closed-loop`.
    pub fn new(size: Option<(u32, u32)>, backend: &str, closed_loop: bool) -> PyResult<Self> {
        let backend: Backend = backend
            .parse()
            .map_err(|e| argument_error("backend", format!("{backend:?}"), &format!("{e}")))?;
        let args = RenderArgs {
            size: size.map(|(w, h)| format!("{w}x{h}")),
            backend,
            closed_loop,
            ..RenderArgs::default()
        };
        Ok(Job { args })
    }
}

/// What `pivot render SCENE` draws: a campaign scene's strategy, else the plan or its flight.
fn timeline(scene: &Scene, closed_loop: bool) -> Result<Box<dyn Timeline>, CliError> {
    if scene.campaign.is_some() {
        return Ok(Box::new(campaign_timeline(scene, None, closed_loop)?));
    }
    let plan = scene.plan(&mut |_| {})?;
    Ok(scene.timeline(plan, closed_loop))
}

/// `pivot render --at T`, into memory instead of still.png; rendered without the GIL.
pub fn still<'py>(
    py: Python<'py>,
    scene: &Scene,
    job: Job,
    t: f64,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let (w, h, rgba) = py
        .detach(|| -> Result<_, CliError> {
            let options = job.args.overrides()?.options(scene)?;
            let timeline = timeline(scene, job.args.closed_loop)?;
            check_at(Some(t), timeline.as_ref())?;
            let mut renderer = Renderer::new(&options)?;
            let image = renderer.render(timeline.as_ref(), t)?;
            Ok((
                image.width() as usize,
                image.height() as usize,
                image.into_raw(),
            ))
        })
        .map_err(cli_error)?;
    let image = Array3::from_shape_vec((h, w, 4), rgba).map_err(|e| {
        pyo3::exceptions::PyRuntimeError::new_err(format!("rendered image shape: {e}"))
    })?;
    Ok(image.into_pyarray(py))
}

/// `pivot render --out OUT [--frames N]`: returns the line it prints.
pub fn sequence(
    py: Python<'_>,
    scene: &Scene,
    job: Job,
    out: PathBuf,
    frames: Option<usize>,
) -> PyResult<String> {
    let args = RenderArgs {
        out,
        frames,
        ..job.args
    };
    py.detach(|| {
        let timeline = timeline(scene, args.closed_loop)?;
        Ok(run_render(scene, timeline.as_ref(), &args)?.text)
    })
    .map_err(cli_error)
}
