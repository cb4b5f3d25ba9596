//! A flight's samples as numpy arrays: the rows `pivot simulate --csv` writes, one per sample.

use nalgebra::Vector3;
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray2};
use pivot::scene::Scene;
use pivot::sim::closed_loop::simulate as fly;
use pivot::sim::engine::Sample;
use pivot::sim::model::Model;
use pivot::sim::plan::ManeuverPlan;
use pivot::sim::snapshot::Snapshot;
use pivot::sim::timeline::{SampledTimeline, plan_timeline};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::scene_error;
use crate::threads::DetachInPool;

/// The arrays of [`simulate`], filled row by row.
struct Series {
    n: usize,
    t: Vec<f64>,
    position: Vec<f64>,
    velocity: Vec<f64>,
    thrust: Vec<f64>,
    fuel: Vec<f64>,
    rotation_point: Vec<f64>,
}

impl Series {
    fn new(n: usize) -> Self {
        Series {
            n,
            t: Vec::new(),
            position: Vec::new(),
            velocity: Vec::new(),
            thrust: Vec::new(),
            fuel: Vec::new(),
            rotation_point: Vec::new(),
        }
    }

    fn push_sample(&mut self, s: &Sample) {
        let rows = s.spacecraft.iter();
        self.push(
            s.t,
            &s.rotation_point,
            rows.map(|c| (&c.position, &c.velocity, &c.thrust, c.fuel)),
        );
    }

    fn push_snapshot(&mut self, s: &Snapshot) {
        let rows = s.spacecraft.iter();
        self.push(
            s.t,
            &s.rotation_point,
            rows.map(|c| (&c.position, &c.velocity, &c.thrust, c.fuel)),
        );
    }

    /// One row: the time, the point, and each spacecraft's position, velocity, thrust and fuel.
    fn push<'a>(
        &mut self,
        t: f64,
        rotation_point: &Vector3<f64>,
        spacecraft: impl Iterator<Item = (&'a Vector3<f64>, &'a Vector3<f64>, &'a Vector3<f64>, f64)>,
    ) {
        self.t.push(t);
        self.rotation_point.extend(rotation_point.iter());
        for (position, velocity, thrust, fuel) in spacecraft {
            self.position.extend(position.iter());
            self.velocity.extend(velocity.iter());
            self.thrust.extend(thrust.iter());
            self.fuel.push(fuel);
        }
    }

    fn into_dict<'py>(self, py: Python<'py>, names: Vec<String>) -> PyResult<Bound<'py, PyDict>> {
        let (t, n) = (self.t.len(), self.n);
        let shape = |e| pyo3::exceptions::PyRuntimeError::new_err(format!("sample shape: {e}"));
        let d = PyDict::new(py);
        d.set_item("t", Array1::from_vec(self.t).into_pyarray(py))?;
        for (key, v) in [
            ("position", self.position),
            ("velocity", self.velocity),
            ("thrust", self.thrust),
        ] {
            let a = Array3::from_shape_vec((t, n, 3), v).map_err(shape)?;
            d.set_item(key, a.into_pyarray(py))?;
        }
        let fuel = Array2::from_shape_vec((t, n), self.fuel).map_err(shape)?;
        d.set_item("fuel", fuel.into_pyarray(py))?;
        let point = Array2::from_shape_vec((t, 3), self.rotation_point).map_err(shape)?;
        d.set_item("rotation_point", point.into_pyarray(py))?;
        d.set_item("names", names)?;
        Ok(d)
    }
}

/// Vectors as an (N, 3) array.
pub fn rows3<'py>(
    py: Python<'py>,
    v: impl ExactSizeIterator<Item = Vector3<f64>>,
) -> Bound<'py, PyArray2<f64>> {
    let n = v.len();
    let flat: Vec<f64> = v.flat_map(|p| [p.x, p.y, p.z]).collect();
    Array2::from_shape_vec((n, 3), flat)
        .unwrap_or_else(|_| Array2::zeros((0, 3)))
        .into_pyarray(py)
}

/// The scene's flight (`closed_loop`) or its plan, sampled; planned and flown without the GIL.
pub fn simulate<'py>(
    py: Python<'py>,
    scene: &Scene,
    closed_loop: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let (series, names) = py
        .detach_in_pool(|| {
            if closed_loop {
                scene.check_kept_samples()?;
            }
            let plan = scene.plan(&mut |_| {})?;
            let names: Vec<String> = plan.spacecraft.iter().map(|s| s.name.clone()).collect();
            let mut series = Series::new(names.len());
            if closed_loop {
                let result = fly(&plan, &scene.simulation_options(), &mut |_| {});
                result
                    .timeline
                    .samples()
                    .iter()
                    .for_each(|s| series.push_sample(s));
            } else {
                sample_plan(plan, scene, &mut series);
            }
            Ok((series, names))
        })
        .map_err(scene_error)?;
    series.into_dict(py, names)
}

/// The plan's own time line: the dynamic point's integrated samples, or a fixed point's closed
/// form at the instants the closed loop would sample (`[simulation]`'s steps / sample_every per
/// rotation, evenly in time).
fn sample_plan(plan: ManeuverPlan, scene: &Scene, series: &mut Series) {
    if plan.settings.model == Model::AccDynamic {
        let timeline = SampledTimeline::from_plan(&plan);
        timeline
            .samples()
            .iter()
            .for_each(|s| series.push_sample(s));
        return;
    }
    let integration = scene.simulation.integration;
    let per_rotation = (integration.steps / integration.sample_every.max(1)).max(1);
    let timeline = plan_timeline(plan);
    let bounds = timeline.info().rotation_boundaries.clone();
    for (k, w) in bounds.windows(2).enumerate() {
        // Later rotations start where the one before ended: that instant is sampled once.
        let first = usize::from(k > 0);
        for i in first..=per_rotation {
            let t = w[0] + (w[1] - w[0]) * i as f64 / per_rotation as f64;
            series.push_snapshot(&timeline.snapshot(t));
        }
    }
}
