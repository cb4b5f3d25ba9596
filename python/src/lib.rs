//! pivot from Python: the `pivot` extension module (pyo3, abi3). Every number comes from the
//! pivot crate itself: a plan is the JSON `pivot plan --json` prints, a flight the samples
//! `pivot simulate --csv` writes, an image the still `pivot render --at` writes; nothing here
//! computes any of them a second time.

mod arrays;
mod errors;
mod jobs;
mod render;
mod scene;
mod shards;
mod threads;

use pyo3::ffi::c_str;
use pyo3::prelude::*;

/// The `pivot` module: `load_scene`, `Scene`, `SceneError`, `merge_montecarlo`, `distributed`.
#[pymodule]
#[pyo3(name = "pivot")]
fn pivot_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    threads::loaded();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("SceneError", m.py().get_type::<errors::SceneError>())?;
    m.add_class::<scene::PyScene>()?;
    m.add_function(wrap_pyfunction!(scene::load_scene, m)?)?;
    m.add_function(wrap_pyfunction!(shards::merge_montecarlo, m)?)?;
    m.add_function(wrap_pyfunction!(shards::check_montecarlo, m)?)?;
    add_distributed(m)
}

/// `pivot.distributed`, pure Python (src/distributed.py), registered in `sys.modules` so that
/// `import pivot.distributed` finds it and pickle sends its functions by name.
fn add_distributed(m: &Bound<'_, PyModule>) -> PyResult<()> {
    const SOURCE: &str = include_str!("distributed.py");
    let py = m.py();
    let code = c_str!(include_str!("distributed.py"));
    let d = PyModule::from_code(py, code, c"<pivot.distributed>", c"pivot.distributed")?;
    // The source where tracebacks look for it: the module has no file of its own.
    let lines: Vec<&str> = SOURCE.split_inclusive('\n').collect();
    let entry = (SOURCE.len(), py.None(), lines, "<pivot.distributed>");
    let cache = py.import("linecache")?.getattr("cache")?;
    cache.set_item("<pivot.distributed>", entry)?;
    m.add("distributed", d)
}
