//! A Monte Carlo job in shards from Python: `Scene.montecarlo(shard=(k, n))` flies one, whose part
//! is the JSON of `pivot montecarlo --shard K/N --json` as Python values, and
//! `pivot.merge_montecarlo(parts)` merges them with the library's merge, the one
//! `pivot montecarlo merge` runs; parts of either side merge with the other's.

use pivot::jobs::{Shard, merge_parts};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::{Map, Number, Value};

use crate::errors::{SceneError, argument_error, job_error};
use crate::threads::DetachInPool;

const SHARD_ALLOWED: &str = "allowed: a tuple (K, N) of whole numbers, 1 <= K <= N: shard K of N";

/// `shard=(k, n)` (None: the whole job), checked as `--shard K/N` is.
pub fn shard_arg(shard: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Shard>> {
    let Some(s) = shard.filter(|s| !s.is_none()) else {
        return Ok(None);
    };
    let shown = s.repr().map_or_else(|_| "?".to_string(), |r| r.to_string());
    let bad = |why: &str| argument_error("shard", &shown, why);
    let tuple = s
        .cast::<PyTuple>()
        .ok()
        .filter(|t| t.len() == 2)
        .ok_or_else(|| bad(SHARD_ALLOWED))?;
    let whole = |i: usize| {
        let v = tuple.get_item(i).ok()?;
        // True and False are ints to Python, never a shard's number here.
        (!v.is_instance_of::<PyBool>()).then(|| v.extract::<u64>().ok())?
    };
    let (Some(k), Some(n)) = (whole(0), whole(1)) else {
        return Err(bad(SHARD_ALLOWED));
    };
    Shard::new(k, n).map(Some).map_err(|why| bad(&why))
}

/// `pivot.distributed.montecarlo`'s arguments checked before any shard is submitted: `runs` and
/// `seed` as `Scene.montecarlo` checks them, `shards` as the N of `--shard K/N`.
#[pyfunction]
#[pyo3(name = "_check_montecarlo", signature = (runs, seed, shards))]
pub fn check_montecarlo(
    runs: Option<i64>,
    seed: Option<i64>,
    shards: &Bound<'_, PyAny>,
) -> PyResult<()> {
    crate::jobs::job_of(runs, seed).map_err(job_error)?;
    let shown = shards
        .repr()
        .map_or_else(|_| "?".to_string(), |r| r.to_string());
    let n = (!shards.is_instance_of::<PyBool>())
        .then(|| shards.extract::<u64>().ok())
        .flatten()
        .ok_or_else(|| argument_error("shards", &shown, "allowed: a whole number N >= 1"))?;
    Shard::new(1, n)
        .map(|_| ())
        .map_err(|why| argument_error("shards", &shown, &why))
}

/// Merges the parts of one job (`Scene.montecarlo(shard=...)`'s dicts, or the parsed JSON of
/// `pivot montecarlo --shard K/N --json`, in any order) into what `Scene.montecarlo()` of the
/// whole job returns, the same floats bit for bit. Raises SceneError naming the part where they
/// are not one job (another scene, seed, run count or shard count; a shard twice), and which
/// shards are missing.
#[pyfunction]
pub fn merge_montecarlo<'py>(
    py: Python<'py>,
    parts: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let allowed = "allowed: a list of the parts of one job, shards 1/N to N/N";
    let items = parts
        .try_iter()
        .map_err(|_| SceneError::new_err(format!("parts: {allowed}")))?;
    let mut values = Vec::new();
    for (i, part) in items.enumerate() {
        let (part, name) = (part?, format!("parts[{i}]"));
        if !part.is_instance_of::<PyDict>() {
            let kind = part.get_type().name()?;
            let why = "allowed: a dict, as Scene.montecarlo(shard=...) returns it or json.load \
                       reads a shard's file";
            return Err(SceneError::new_err(format!(
                "{name}: is of type {kind}; {why}"
            )));
        }
        let value = to_json(&part).map_err(|why| SceneError::new_err(format!("{name}: {why}")))?;
        values.push((name, value));
    }
    if values.is_empty() {
        return Err(SceneError::new_err(format!("parts: empty; {allowed}")));
    }
    let outcome = py
        .detach_in_pool(|| merge_parts(values))
        .map_err(job_error)?;
    crate::jobs::outcome_to_py(py, &outcome)
}

/// Python's values of a parsed JSON (dict, list, tuple, float, int, str, bool, None) as
/// serde's: the numbers exact, a float that is not finite as null (as the JSON writes it).
fn to_json(v: &Bound<'_, PyAny>) -> Result<Value, String> {
    if let Ok(f) = v.cast::<PyFloat>() {
        return Ok(Number::from_f64(f.value()).map_or(Value::Null, Value::Number));
    }
    if v.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = v.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if v.is_instance_of::<PyInt>() {
        let n = match v.extract::<i64>() {
            Ok(i) => Number::from(i),
            Err(_) => Number::from(v.extract::<u64>().map_err(|_| format!("{v}: too large"))?),
        };
        return Ok(Value::Number(n));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(Value::String(s.to_cow().map_err(|e| e.to_string())?.into()));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut map = Map::with_capacity(d.len());
        for (k, item) in d.iter() {
            let key = k
                .cast::<PyString>()
                .map_err(|_| format!("a key {k} that is no str"))?;
            map.insert(key.to_string(), to_json(&item)?);
        }
        return Ok(Value::Object(map));
    }
    let items: Result<Vec<Value>, String> = match (v.cast::<PyList>(), v.cast::<PyTuple>()) {
        (Ok(l), _) => l.iter().map(|x| to_json(&x)).collect(),
        (_, Ok(t)) => t.iter().map(|x| to_json(&x)).collect(),
        _ => {
            let kind = v.get_type().name().map_or("?".into(), |n| n.to_string());
            return Err(format!(
                "holds a value of type {kind}; a part holds only dicts, lists, numbers, str and None"
            ));
        }
    };
    items.map(Value::Array)
}
