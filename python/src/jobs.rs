//! The commands whose output is JSON (`plan`, `campaign`, `montecarlo`): the same JSON the
//! command line prints, read back with Python's `json` module, so that the keys and values are
//! that JSON's and nothing else.

use std::sync::atomic::AtomicBool;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pivot::limits::MC_RUNS;
use pivot::montecarlo_report::{Job, JobHeader, job_json};
use pivot::scene::Scene;
use pivot::sim::engine::Dynamics;
use pivot::sim::montecarlo::{RunRecord, fly_nominal, fly_runs};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{argument_error, scene_error};

/// JSON text as Python values (dict, list, float, int, str, bool, None).
fn from_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

fn to_text(v: &serde_json::Value) -> String {
    serde_json::to_string(v).unwrap_or_default()
}

/// `pivot plan --json`, planned without the GIL.
pub fn plan<'py>(py: Python<'py>, scene: &Scene) -> PyResult<Bound<'py, PyAny>> {
    let text = py
        .detach(|| {
            let plan = scene.plan(&mut |_| {})?;
            // The CLI's own writer; into memory it cannot fail (the plan's numbers are finite).
            let mut bytes = Vec::new();
            let _ = pivot::report::write_plan_json(scene, &plan, &mut bytes);
            Ok(String::from_utf8(bytes).unwrap_or_default())
        })
        .map_err(scene_error)?;
    from_json(py, &text)
}

/// `pivot campaign --json` with the scene's strategies.
pub fn campaign<'py>(py: Python<'py>, scene: &Scene) -> PyResult<Bound<'py, PyAny>> {
    let text = py
        .detach(|| {
            let result = scene.run_campaign(None, &|| {})?;
            Ok(to_text(&pivot::campaign_report::campaign_json(&result)))
        })
        .map_err(scene_error)?;
    from_json(py, &text)
}

/// `pivot montecarlo --json` (a whole job, no shard, no comparison), plus its records.
pub fn montecarlo<'py>(
    py: Python<'py>,
    scene: &Scene,
    runs: Option<u64>,
    seed: Option<u64>,
) -> PyResult<Bound<'py, PyAny>> {
    if let Some(r) = runs {
        MC_RUNS
            .check(r)
            .map_err(|a| argument_error("runs", r, &format!("allowed: {a}")))?;
    }
    let (text, job) = py
        .detach(|| {
            let job = fly_job(scene, runs, seed)?;
            Ok((to_text(&job_json(&job)), job))
        })
        .map_err(scene_error)?;
    let out = from_json(py, &text)?;
    out.set_item(
        "records",
        records(py, &job.records, job.header.spacecraft.len())?,
    )?;
    Ok(out)
}

/// The job `pivot montecarlo` flies: the nominal runs and the dispersed ones, on rayon's threads.
fn fly_job(
    scene: &Scene,
    runs: Option<u64>,
    seed: Option<u64>,
) -> Result<Job, pivot::scene::SceneError> {
    let plan = scene.plan(&mut |_| {})?;
    let mut spec = scene.montecarlo;
    spec.runs = runs.unwrap_or(spec.runs);
    spec.seed = seed.unwrap_or(spec.seed);
    let options = scene.simulation_options();
    let nominal = fly_nominal(&plan, &options, spec.dynamics);
    let nominal_free_space = match spec.dynamics {
        Dynamics::Free => nominal.clone(),
        Dynamics::Hill { .. } => fly_nominal(&plan, &options, Dynamics::Free),
    };
    let never = AtomicBool::new(false);
    let records = fly_runs(&plan, &options, &spec, 0..spec.runs, &never, &|| {});
    Ok(Job {
        header: JobHeader::new(scene, spec.seed, spec.runs),
        records,
        nominal,
        nominal_free_space,
        shard: None,
        compare: Vec::new(),
    })
}

/// The per-run values of `pivot montecarlo --csv` as arrays: (R,) per run, (R, N) per run and
/// spacecraft; `dry` (R, N) says which tanks ran dry.
fn records<'py>(py: Python<'py>, records: &[RunRecord], n: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let per_run = |f: fn(&RunRecord) -> f64| records.iter().map(f).collect::<Vec<f64>>();
    let run: Vec<u64> = records.iter().map(|r| r.run).collect();
    d.set_item("run", PyArray1::from_vec(py, run))?;
    d.set_item(
        "fuel_used_total",
        per_run(|r| r.fuel_used_total).into_pyarray(py),
    )?;
    let attitude = per_run(|r| r.final_attitude_error_deg);
    d.set_item("final_attitude_error_deg", attitude.into_pyarray(py))?;
    let table = |f: fn(&RunRecord) -> &[f64]| {
        let flat = records.iter().flat_map(|r| f(r).iter().copied()).collect();
        Array2::from_shape_vec((records.len(), n), flat).map(|a| a.into_pyarray(py))
    };
    let shape = |e| pyo3::exceptions::PyRuntimeError::new_err(format!("record shape: {e}"));
    d.set_item("fuel_initial", table(|r| &r.fuel_initial).map_err(shape)?)?;
    d.set_item("fuel_used", table(|r| &r.fuel_used).map_err(shape)?)?;
    let position = table(|r| &r.final_position_error).map_err(shape)?;
    d.set_item("final_position_error", position)?;
    let tracking = table(|r| &r.max_tracking_error).map_err(shape)?;
    d.set_item("max_tracking_error", tracking)?;
    let dry: Vec<bool> = records
        .iter()
        .flat_map(|r| r.dry_at.iter().map(Option::is_some))
        .collect();
    let dry = Array2::from_shape_vec((records.len(), n), dry).map_err(shape)?;
    d.set_item("dry", dry.into_pyarray(py))?;
    Ok(d)
}
