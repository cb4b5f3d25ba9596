//! The commands whose output is JSON (`plan`, `campaign`, `montecarlo`): the library's jobs,
//! their JSON read back with Python's `json` module, so that the keys and values are that JSON's
//! and nothing else.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pivot::jobs::{
    CampaignJob, JobError, MonteCarloJob, MonteCarloOutcome, Opt, PlanJob, Quiet, Shard,
};
use pivot::limits::MC_RUNS;
use pivot::report::montecarlo::outcome_json;
use pivot::scene::Scene;
use pivot::sim::montecarlo::RunRecord;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::job_error;
use crate::threads::DetachInPool;

/// JSON text as Python values (dict, list, float, int, str, bool, None).
pub fn from_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

fn to_text(v: &serde_json::Value) -> String {
    serde_json::to_string(v).unwrap_or_default()
}

/// `pivot plan --json`, planned without the GIL.
pub fn plan<'py>(py: Python<'py>, scene: &Scene) -> PyResult<Bound<'py, PyAny>> {
    let text = py
        .detach_in_pool(|| -> Result<String, JobError> {
            let plan = PlanJob.run(scene, &Quiet)?;
            // The CLI's own writer; into memory it cannot fail (the plan's numbers are finite).
            let mut bytes = Vec::new();
            let _ = pivot::report::write_plan_json(scene, &plan, &mut bytes);
            Ok(String::from_utf8(bytes).unwrap_or_default())
        })
        .map_err(job_error)?;
    from_json(py, &text)
}

/// `pivot export --format html` into a string, made without the GIL.
pub fn replay(py: Python<'_>, scene: &Scene, closed_loop: bool) -> PyResult<String> {
    py.detach_in_pool(|| pivot::jobs::replay_page(scene, closed_loop, None, &Quiet))
        .map(|(page, _)| page)
        .map_err(job_error)
}

/// `page` inside an iframe's `srcdoc` (attribute-escaped), sandboxed to run scripts only: a
/// notebook's output shows the replay without the page's script or style touching the notebook.
pub fn notebook_frame(page: &str) -> String {
    format!(
        "<iframe class=\"pivot-replay\" sandbox=\"allow-scripts\" \
         style=\"width: 100%; height: 560px; border: 0\" srcdoc=\"{}\"></iframe>",
        pivot::render::html_text(page)
    )
}

/// `pivot campaign --json` with the scene's strategies.
pub fn campaign<'py>(py: Python<'py>, scene: &Scene) -> PyResult<Bound<'py, PyAny>> {
    let text = py
        .detach_in_pool(|| -> Result<String, JobError> {
            let result = CampaignJob::default().run(scene, &Quiet)?;
            Ok(to_text(&pivot::report::campaign::campaign_json(&result)))
        })
        .map_err(job_error)?;
    from_json(py, &text)
}

/// `pivot montecarlo --json` (no comparison), plus a whole plain job's records; a shard's JSON
/// as it is (what `merge_montecarlo` reads back). `runs` and `seed` are Python ints: a negative
/// one is told as the argument it is.
pub fn montecarlo<'py>(
    py: Python<'py>,
    scene: &Scene,
    (runs, seed): (Option<i64>, Option<i64>),
    shard: Option<Shard>,
) -> PyResult<Bound<'py, PyAny>> {
    let job = MonteCarloJob {
        shard,
        ..job_of(runs, seed).map_err(job_error)?
    };
    let outcome = py
        .detach_in_pool(|| {
            // No signal stops a job run from Python: the stop is never requested.
            let stop = pivot::output::cooperative_stop();
            job.run(scene, &stop, &Quiet).map(|(outcome, _)| outcome)
        })
        .map_err(job_error)?;
    match shard {
        Some(_) => from_json(py, &to_text(&outcome_json(&outcome))),
        None => outcome_to_py(py, &outcome),
    }
}

/// The job of `runs` and `seed` as Python gives them, checked as `pivot montecarlo` checks them.
pub fn job_of(runs: Option<i64>, seed: Option<i64>) -> Result<MonteCarloJob, JobError> {
    let whole = |opt: Opt, v: Option<i64>, allowed: String| {
        v.map(|v| u64::try_from(v).map_err(|_| JobError::option(opt, v, allowed)))
            .transpose()
    };
    let job = MonteCarloJob {
        runs: whole(Opt::Runs, runs, format!("allowed: {MC_RUNS}"))?,
        seed: whole(Opt::Seed, seed, "allowed: 0 to 2^64 - 1".into())?,
        ..MonteCarloJob::default()
    };
    job.check()?;
    Ok(job)
}

/// A whole job as `Scene.montecarlo()` gives it: the JSON, plus a plain job's records.
pub fn outcome_to_py<'py>(
    py: Python<'py>,
    outcome: &MonteCarloOutcome,
) -> PyResult<Bound<'py, PyAny>> {
    let out = from_json(py, &to_text(&outcome_json(outcome)))?;
    if let MonteCarloOutcome::Plain(job) = outcome {
        let n = job.header.spacecraft.len();
        out.set_item("records", records(py, &job.records, n)?)?;
    }
    Ok(out)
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
