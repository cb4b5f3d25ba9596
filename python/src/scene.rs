//! `pivot.Scene`: a validated scene file, its edits, and the commands that read it.

use std::path::PathBuf;

use numpy::{AllowTypeChange, PyArrayLike1, PyArrayLike2, PyUntypedArrayMethods};
use pivot::scene::{Scene, SceneEdit};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::errors::{argument_error, scene_error};

/// Reads and validates a scene file (TOML, docs/scenes.md); raises SceneError naming the file,
/// the field and what is allowed.
#[pyfunction]
pub fn load_scene(path: PathBuf) -> PyResult<PyScene> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|e| {
        scene_error(pivot::scene::SceneError::new(
            &file,
            "(file)",
            format!("cannot be read: {e}; a scene is a UTF-8 TOML file (docs/scenes.md)"),
        ))
    })?;
    PyScene::new(text, file, Vec::new())
}

/// A validated scene: spacecraft, rotations and the plan, simulation and render settings.
///
/// Immutable: `with_mu`, `with_rotation_point` and `with_positions` return a new scene, checked
/// as if the value had been written in the file.
#[pyclass(frozen, name = "Scene", module = "pivot")]
pub struct PyScene {
    text: String,
    edits: Vec<SceneEdit>,
    pub scene: Scene,
}

impl PyScene {
    fn new(text: String, file: String, edits: Vec<SceneEdit>) -> PyResult<Self> {
        let scene = Scene::parse_edited(&text, &file, &edits).map_err(scene_error)?;
        Ok(PyScene { text, edits, scene })
    }

    /// This scene with `edit` added to its edits (a later one of a kind wins).
    fn edited(&self, edit: SceneEdit) -> PyResult<Self> {
        let mut edits = self.edits.clone();
        edits.push(edit);
        PyScene::new(self.text.clone(), self.scene.file.clone(), edits)
    }
}

#[pymethods]
impl PyScene {
    /// Parses and validates scene text; `name` stands for the file in messages.
    #[staticmethod]
    #[pyo3(signature = (text, name = "x.toml"))]
    fn from_toml(text: String, name: &str) -> PyResult<Self> {
        PyScene::new(text, name.to_string(), Vec::new())
    }

    /// The scene's name (`name =` in the file).
    #[getter]
    fn name(&self) -> &str {
        &self.scene.name
    }

    /// The file it was read from (or the name given to `from_toml`).
    #[getter]
    fn file(&self) -> &str {
        &self.scene.file
    }

    /// The spacecraft's names, in the scene's order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.scene
            .spacecraft
            .iter()
            .map(|s| s.name.clone())
            .collect()
    }

    /// The spacecraft's positions (m) as an (N, 3) float64 array.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let p = self.scene.spacecraft.iter().map(|s| s.position);
        crate::arrays::rows3(py, p)
    }

    fn __repr__(&self) -> String {
        format!(
            "<pivot.Scene {:?} from {:?}: {} spacecraft, {} rotations>",
            self.scene.name,
            self.scene.file,
            self.scene.spacecraft.len(),
            self.scene.rotations.len()
        )
    }

    /// This scene with `plan.mu` (the weight of the fuel-equalising term, ACC eq. 9) set to `mu`.
    fn with_mu(&self, mu: f64) -> PyResult<Self> {
        self.edited(SceneEdit::Mu(mu))
    }

    /// This scene with the fixed rotation point `plan.rotation_point` = `point` ([x, y, z], m).
    fn with_rotation_point(&self, point: PyArrayLike1<'_, f64, AllowTypeChange>) -> PyResult<Self> {
        let p = point
            .as_slice()
            .ok()
            .filter(|s| s.len() == 3)
            .ok_or_else(|| {
                argument_error(
                    "point",
                    format!("{:?}", point.shape()),
                    "allowed: [x, y, z]",
                )
            })?;
        self.edited(SceneEdit::RotationPoint([p[0], p[1], p[2]]))
    }

    /// This scene with every spacecraft's position replaced: an (N, 3) array (m), in the order
    /// of `names`.
    fn with_positions(&self, positions: PyArrayLike2<'_, f64, AllowTypeChange>) -> PyResult<Self> {
        let shape = positions.shape();
        if shape[1] != 3 {
            let why = "allowed: an (N, 3) array, one row [x, y, z] per spacecraft";
            return Err(argument_error("positions", format!("{shape:?}"), why));
        }
        let rows = positions.as_array();
        let p = rows.outer_iter().map(|r| [r[0], r[1], r[2]]).collect();
        self.edited(SceneEdit::Positions(p))
    }

    /// Plans the scene (`pivot plan --json`): a dict with exactly that JSON's keys and values.
    fn plan<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::jobs::plan(py, &self.scene)
    }

    /// Flies the plan in closed loop (`pivot simulate`; closed_loop=False: the plan itself) and
    /// returns its samples as numpy arrays: t (T,), position, velocity, thrust (T, N, 3),
    /// fuel (T, N), rotation_point (T, 3), and names (list of N str).
    #[pyo3(signature = (closed_loop = true))]
    fn simulate<'py>(&self, py: Python<'py>, closed_loop: bool) -> PyResult<Bound<'py, PyDict>> {
        crate::arrays::simulate(py, &self.scene, closed_loop)
    }

    /// One still at maneuver time `t` (s), as `pivot render --at T` draws it: a uint8 array
    /// (height, width, 4), RGBA. size: (width, height), default the scene's; backend: "gl",
    /// "vulkan" or "auto".
    #[pyo3(signature = (t, size = None, backend = "auto", closed_loop = false))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        size: Option<(u32, u32)>,
        backend: &str,
        closed_loop: bool,
    ) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
        let job = crate::render::job(size, backend, closed_loop)?;
        crate::render::still(py, &self.scene, job, t)
    }

    /// Renders the maneuver into `out`/frame_0000.png ... as `pivot render --out OUT` does;
    /// returns the line the command prints.
    #[pyo3(signature = (out, frames = None, size = None, backend = "auto", closed_loop = false))]
    fn render_sequence(
        &self,
        py: Python<'_>,
        out: PathBuf,
        frames: Option<usize>,
        size: Option<(u32, u32)>,
        backend: &str,
        closed_loop: bool,
    ) -> PyResult<String> {
        let job = crate::render::job(size, backend, closed_loop)?;
        crate::render::sequence(py, &self.scene, job, out, frames)
    }

    /// The maneuver as one self-contained HTML page that plays it offline in any browser
    /// (`pivot export --format html`; closed_loop=True: its closed-loop flight).
    #[pyo3(signature = (closed_loop = false))]
    fn to_html(&self, py: Python<'_>, closed_loop: bool) -> PyResult<String> {
        crate::jobs::replay(py, &self.scene, closed_loop)
    }

    /// The replay shown in a notebook's cell: the page in a sandboxed frame of its own (its
    /// script and style cannot reach the notebook's).
    fn _repr_html_(&self, py: Python<'_>) -> PyResult<String> {
        let page = crate::jobs::replay(py, &self.scene, false)?;
        Ok(crate::jobs::notebook_frame(&page))
    }

    /// Runs the scene's [campaign] (`pivot campaign --json`): that JSON as a dict.
    fn campaign<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::jobs::campaign(py, &self.scene)
    }

    /// Flies the Monte Carlo job (`pivot montecarlo --json`, runs and seed as --runs and --seed;
    /// default the scene's): that JSON as a dict, plus "records", the per-run values of
    /// `--csv` as numpy arrays. With shard=(k, n), only shard k of n (`--shard K/N`): its part,
    /// the shard's JSON as plain values, for `pivot.merge_montecarlo`.
    #[pyo3(signature = (runs = None, seed = None, shard = None))]
    fn montecarlo<'py>(
        &self,
        py: Python<'py>,
        runs: Option<i64>,
        seed: Option<i64>,
        shard: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let shard = crate::shards::shard_arg(shard)?;
        crate::jobs::montecarlo(py, &self.scene, (runs, seed), shard)
    }

    /// What rebuilds this scene elsewhere, as plain values: (text, file, edits), each edit a
    /// ("mu" | "rotation_point" | "positions", value) applied by the `with_*` method of its name.
    fn _recipe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let edits = PyList::empty(py);
        for edit in &self.edits {
            let item = match edit {
                SceneEdit::Mu(mu) => ("mu", mu.into_pyobject(py)?.into_any()),
                SceneEdit::RotationPoint(p) => ("rotation_point", p.into_pyobject(py)?),
                SceneEdit::Positions(p) => ("positions", p.into_pyobject(py)?),
            };
            edits.append(item)?;
        }
        (self.text.as_str(), self.scene.file.as_str(), edits).into_pyobject(py)
    }

    /// Pickled as its text, file name and edits (`_recipe`), so that a scene crosses process
    /// and machine boundaries to wherever pivot is installed.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let rebuild = py.import("pivot.distributed")?.getattr("_scene")?;
        Ok((rebuild, self._recipe(py)?))
    }
}
