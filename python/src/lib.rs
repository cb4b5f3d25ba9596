//! pivot from Python: the `pivot` extension module (pyo3, abi3). Every number comes from the
//! pivot crate itself: a plan is the JSON `pivot plan --json` prints, a flight the samples
//! `pivot simulate --csv` writes, an image the still `pivot render --at` writes; nothing here
//! computes any of them a second time.

mod arrays;
mod errors;
mod jobs;
mod render;
mod scene;

use pyo3::prelude::*;

/// The `pivot` module: `load_scene`, `Scene`, `SceneError`.
#[pymodule]
#[pyo3(name = "pivot")]
fn pivot_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("SceneError", m.py().get_type::<errors::SceneError>())?;
    m.add_class::<scene::PyScene>()?;
    m.add_function(wrap_pyfunction!(scene::load_scene, m)?)?;
    Ok(())
}
