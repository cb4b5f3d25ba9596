//! Flying a job's runs: the nominal run, one dispersed run, a shard's runs on rayon's threads
//! (eight at a time in SIMD lanes), and the rotation-point choices compared.

use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use super::lanes::{self, Simd};
use super::record::{RunRecord, record};
use super::spec::MonteCarloSpec;
use super::wide;
use crate::sim::campaign::geometry::centroid;
use crate::sim::closed_loop::{FlightStart, SimulationOptions, fly_rotations};
use crate::sim::dispersion::draw_run;
use crate::sim::engine::{Dynamics, Hooks, NoNoise, Truth};
use crate::sim::model::{PlanSettings, RotationPointChoice, Spacecraft, Strategy};
use crate::sim::plan::ManeuverPlan;

/// Flies run `run`: its errors drawn from (seed, run), the plan flown once in closed loop.
pub fn fly_run(
    plan: &ManeuverPlan,
    options: &SimulationOptions,
    spec: &MonteCarloSpec,
    run: u64,
) -> RunRecord {
    let mut errors = draw_run(&spec.dispersions, &plan.spacecraft, spec.seed, run);
    let hooks = Hooks {
        truth: Some(&errors.truth),
        thrusters: (!errors.thrusters.is_empty()).then_some(&errors.thrusters[..]),
        dynamics: spec.dynamics,
        record_samples: false,
    };
    let end = fly_rotations(
        plan,
        options,
        &errors.start,
        &hooks,
        errors.noise.as_mut(),
        &mut |_, _| {},
    );
    record(plan, run, &errors.start, &end)
}

/// The run with every error zero, under `dynamics`.
pub fn fly_nominal(
    plan: &ManeuverPlan,
    options: &SimulationOptions,
    dynamics: Dynamics,
) -> RunRecord {
    let truth: Vec<Truth> = plan.spacecraft.iter().map(Truth::exact).collect();
    let start = FlightStart::planned(plan);
    let hooks = Hooks {
        truth: Some(&truth),
        thrusters: None,
        dynamics,
        record_samples: false,
    };
    let end = fly_rotations::<NoNoise>(plan, options, &start, &hooks, None, &mut |_, _| {});
    record(plan, 0, &start, &end)
}

/// The run indices of shard `k` of `count` (1-based): the contiguous block
/// [floor((k - 1) runs / count), floor(k runs / count)).
pub fn shard_range(runs: u64, k: u64, count: u64) -> Range<u64> {
    let at = |j: u64| ((j as u128 * runs as u128) / count as u128) as u64;
    at(k - 1)..at(k)
}

/// Flies the runs of `indices` on rayon's threads, [`wide::LANES`] side by side on each (every
/// run gives the bits of `fly_run`, whichever runs share its batch), calling `tick` after each.
/// A batch that has not started when `stop` is set is skipped; the records come back in run
/// order.
pub fn fly_runs(
    plan: &ManeuverPlan,
    options: &SimulationOptions,
    spec: &MonteCarloSpec,
    indices: Range<u64>,
    stop: &AtomicBool,
    tick: &(dyn Fn() + Sync),
) -> Vec<RunRecord> {
    // Throttled thrusters fixed in the body are allocated by the scalar engine only.
    if !lanes::flies_in_lanes(plan, options, spec.dynamics) {
        let records: Vec<Option<RunRecord>> = indices
            .into_par_iter()
            .map(|run| {
                if stop.load(Ordering::Relaxed) {
                    return None;
                }
                let r = fly_run(plan, options, spec, run);
                tick();
                Some(r)
            })
            .collect();
        return records.into_iter().flatten().collect();
    }
    let lanes = wide::LANES as u64;
    let batches = (indices.end.saturating_sub(indices.start)).div_ceil(lanes);
    let done: Vec<Vec<RunRecord>> = (0..batches)
        .into_par_iter()
        .map(|b| {
            if stop.load(Ordering::Relaxed) {
                return Vec::new();
            }
            let first = indices.start + b * lanes;
            let runs: Vec<u64> = (first..(first + lanes).min(indices.end)).collect();
            let records = lanes::fly_batch(plan, options, spec, &runs, Simd::widest());
            records.iter().for_each(|_| tick());
            records
        })
        .collect();
    done.into_iter().flatten().collect()
}

/// The plan settings of `--compare`'s three rotation-point choices (docs/campaigns.md): the
/// centroid of `spacecraft` as a fixed point, the optimum with mu = 0, and the optimum with the
/// scene's mu and cost.
pub fn choice_settings(
    settings: &PlanSettings,
    spacecraft: &[Spacecraft],
) -> [(Strategy, PlanSettings); 3] {
    let with = |point: RotationPointChoice, mu: f64| PlanSettings {
        rotation_point: point,
        mu,
        ..settings.clone()
    };
    [
        (
            Strategy::Centroid,
            with(
                RotationPointChoice::Fixed(centroid(spacecraft)),
                settings.mu,
            ),
        ),
        (Strategy::MinFuel, with(RotationPointChoice::Optimal, 0.0)),
        (
            Strategy::Equalised,
            with(RotationPointChoice::Optimal, settings.mu),
        ),
    ]
}
