//! Monte Carlo of a campaign: each strategy's campaign is planned once, nominally; each run draws
//! its errors and flies that strategy's retargets in closed loop one after the other, from the
//! state the last one left, until a tank falls below its reserve or runs dry, or the nominal list
//! ends (docs/montecarlo.md).

use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::super::campaign::spec::CampaignResult;
use super::super::closed_loop::{FlightEnd, FlightStart, SimulationOptions, fly_rotations};
use super::super::dispersion::{NavNoise, draw_run};
use super::super::engine::{Dynamics, Hooks, NoNoise, NoiseSource, Truth};
use super::super::model::Strategy;
use super::super::model::{PlanSettings, Spacecraft};
use super::super::plan::ManeuverPlan;
use super::lanes::{LaneFlight, Simd, flies_in_lanes};
use super::spec::MonteCarloSpec;
use super::stats::{Stats, mean_ci95, wilson95};
use super::wide::LANES;

/// One strategy's nominal campaign, ready to fly: its retargets as one-rotation plans (None for an
/// empty retarget, which is done without burning).
#[derive(Clone, Debug)]
pub struct CampaignFlight {
    pub strategy: Strategy,
    pub legs: Vec<Option<ManeuverPlan>>,
    /// Retargets the planner completed (the open-loop lifetime).
    pub nominal_lifetime: usize,
}

/// The campaign's formation, reserve and every strategy's flight.
#[derive(Clone, Debug)]
pub struct CampaignFlights {
    pub spacecraft: Vec<Spacecraft>,
    pub reserve: f64,
    pub flights: Vec<CampaignFlight>,
}

impl CampaignFlights {
    /// The retargets of `result` as closed-loop plans; `settings` gives the model (its fuel law).
    pub fn new(result: &CampaignResult, settings: &PlanSettings) -> Self {
        let leg = |p: &super::super::plan::RotationPlan| ManeuverPlan {
            scene_name: String::new(),
            spacecraft: result.spacecraft.clone().into(),
            settings: settings.clone(),
            // The planner's samples are not flown; dropping them keeps each leg small.
            rotations: vec![super::super::plan::RotationPlan {
                samples: Vec::new(),
                ..p.clone()
            }],
        };
        let flights = result
            .runs
            .iter()
            .map(|r| CampaignFlight {
                strategy: r.strategy,
                legs: r
                    .retargets
                    .iter()
                    .map(|t| t.plan.as_ref().map(leg))
                    .collect(),
                nominal_lifetime: r.completed(),
            })
            .collect();
        CampaignFlights {
            spacecraft: result.spacecraft.clone(),
            reserve: result.reserve,
            flights,
        }
    }
}

/// How one strategy's campaign went in one run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Lifetime {
    /// Retargets flown with every tank at or above its reserve at their end.
    pub completed: usize,
    /// The spacecraft whose tank ended the campaign (the first to run dry, else the one furthest
    /// below its reserve); None where the nominal list ran out first.
    pub exhausted_by: Option<usize>,
    /// Fuel used per spacecraft over the retargets flown, the last (failed) one included (kg).
    pub fuel_used: Vec<f64>,
}

impl Lifetime {
    /// The nominal list ended before any tank: the lifetime is only a lower bound.
    pub fn censored(&self) -> bool {
        self.exhausted_by.is_none()
    }

    pub fn fuel_used_total(&self) -> f64 {
        self.fuel_used.iter().sum()
    }
}

/// One run: its lifetime under each strategy, in the flights' order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignRun {
    pub run: u64,
    pub strategies: Vec<Lifetime>,
}

/// A tank within this part of its initial fuel below the reserve is on it. The closed loop's
/// burn differs from the plan's closed forms by round-off (about 1e-12 kg a retarget); a
/// planner that keeps a tank exactly on its reserve (a min-fuel point on that spacecraft,
/// which then burns nothing) would otherwise lose every later retarget to it.
const RESERVE_ROUND_OFF: f64 = 1e-9;

/// The tank that ends the campaign after a retarget ended at `end`, if any (`initial`: each
/// tank's fuel at the campaign's start).
fn exhausted(end: &FlightEnd, reserve: f64, initial: &[f64]) -> Option<usize> {
    if let Some(d) = end.dry.first() {
        return Some(d.spacecraft);
    }
    let margin = |i: usize| end.fuel[i] - reserve + RESERVE_ROUND_OFF * initial[i];
    (0..end.fuel.len())
        .filter(|&i| margin(i) < 0.0)
        .fold(None, |best: Option<usize>, i| match best {
            Some(b) if margin(b) <= margin(i) => Some(b),
            _ => Some(i),
        })
}

/// Flies `legs` from `start` until a tank ends the campaign or the legs run out, or `stop` is
/// set (a campaign run is thousands of retargets: a stopped job does not wait for it); the
/// lifetime so far and whether it was stopped.
fn fly_legs<N: NoiseSource>(
    legs: &[Option<ManeuverPlan>],
    options: &SimulationOptions,
    (start, reserve): (&FlightStart, f64),
    (hooks, stop): (&Hooks, Option<&AtomicBool>),
    mut noise: Option<&mut N>,
) -> (Lifetime, bool) {
    let mut state = start.clone();
    let mut completed = 0;
    let mut exhausted_by = None;
    for leg in legs {
        if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            return (lifetime(completed, exhausted_by, start, &state), true);
        }
        let Some(plan) = leg else {
            completed += 1;
            continue;
        };
        let end = fly_rotations(
            plan,
            options,
            &state,
            hooks,
            noise.as_deref_mut(),
            &mut |_, _| {},
        );
        exhausted_by = exhausted(&end, reserve, &start.fuel);
        state = FlightStart {
            positions: end.positions,
            velocities: end.velocities,
            fuel: end.fuel,
        };
        if exhausted_by.is_some() {
            break;
        }
        completed += 1;
    }
    (lifetime(completed, exhausted_by, start, &state), false)
}

/// The lifetime of a campaign that started at `start` and is at `state`.
fn lifetime(
    completed: usize,
    exhausted_by: Option<usize>,
    start: &FlightStart,
    state: &FlightStart,
) -> Lifetime {
    Lifetime {
        completed,
        exhausted_by,
        fuel_used: (0..start.fuel.len())
            .map(|i| start.fuel[i] - state.fuel[i])
            .collect(),
    }
}

/// A flight's lifetime unless it was stopped.
fn unless_stopped((lifetime, stopped): (Lifetime, bool)) -> Option<Lifetime> {
    (!stopped).then_some(lifetime)
}

/// Run `run`: its errors drawn from (seed, run), the same for every strategy (common random
/// numbers), each strategy's campaign flown from them; None where `stop` was set during it.
pub fn fly_campaign_run(
    flights: &CampaignFlights,
    options: &SimulationOptions,
    spec: &MonteCarloSpec,
    (run, stop): (u64, &AtomicBool),
) -> Option<CampaignRun> {
    let strategies = flights
        .flights
        .iter()
        .map(|f| {
            // Drawn again per strategy: the navigation noise is a stream each flight consumes.
            let mut errors = draw_run(&spec.dispersions, &flights.spacecraft, spec.seed, run);
            let hooks = Hooks {
                truth: Some(&errors.truth),
                thrusters: (!errors.thrusters.is_empty()).then_some(&errors.thrusters[..]),
                dynamics: spec.dynamics,
                record_samples: false,
            };
            let noise: Option<&mut NavNoise> = errors.noise.as_mut();
            unless_stopped(fly_legs(
                &f.legs,
                options,
                (&errors.start, flights.reserve),
                (&hooks, Some(stop)),
                noise,
            ))
        })
        .collect::<Option<Vec<Lifetime>>>()?;
    Some(CampaignRun { run, strategies })
}

/// Every strategy's campaign flown in closed loop with no error, under `dynamics`, to its end.
pub fn fly_campaign_nominal(
    flights: &CampaignFlights,
    options: &SimulationOptions,
    dynamics: Dynamics,
) -> CampaignRun {
    let (run, _) = nominal(flights, options, dynamics, None);
    run
}

/// [`fly_campaign_nominal`], or None where `stop` is set before it ends.
pub fn fly_campaign_nominal_until(
    flights: &CampaignFlights,
    options: &SimulationOptions,
    dynamics: Dynamics,
    stop: &AtomicBool,
) -> Option<CampaignRun> {
    let (run, stopped) = nominal(flights, options, dynamics, Some(stop));
    (!stopped).then_some(run)
}

/// The nominal flights and whether `stop` cut one short.
fn nominal(
    flights: &CampaignFlights,
    options: &SimulationOptions,
    dynamics: Dynamics,
    stop: Option<&AtomicBool>,
) -> (CampaignRun, bool) {
    let truth: Vec<Truth> = flights.spacecraft.iter().map(Truth::exact).collect();
    let start = FlightStart {
        positions: flights.spacecraft.iter().map(|s| s.position).collect(),
        velocities: vec![nalgebra::Vector3::zeros(); flights.spacecraft.len()],
        fuel: flights.spacecraft.iter().map(|s| s.fuel).collect(),
    };
    let hooks = Hooks {
        truth: Some(&truth),
        thrusters: None,
        dynamics,
        record_samples: false,
    };
    let strategies = flights
        .flights
        .iter()
        .map(|f| {
            let from = (&start, flights.reserve);
            fly_legs::<NoNoise>(&f.legs, options, from, (&hooks, stop), None)
        })
        .collect::<Vec<(Lifetime, bool)>>();
    let stopped = strategies.iter().any(|(_, s)| *s);
    let strategies = strategies.into_iter().map(|(l, _)| l).collect();
    (CampaignRun { run: 0, strategies }, stopped)
}

/// Flies the runs of `indices` on rayon's threads, [`LANES`] side by side where every leg flies
/// in lanes (each run gives the bits of [`fly_campaign_run`]), calling `tick` after each; a run
/// not finished when `stop` is set is dropped; the records come back in run order.
pub fn fly_campaign_runs(
    flights: &CampaignFlights,
    options: &SimulationOptions,
    spec: &MonteCarloSpec,
    indices: Range<u64>,
    stop: &AtomicBool,
    tick: &(dyn Fn() + Sync),
) -> Vec<CampaignRun> {
    if !campaign_flies_in_lanes(flights, options, spec.dynamics) {
        let done: Vec<Option<CampaignRun>> = indices
            .into_par_iter()
            .map(|run| {
                let r = fly_campaign_run(flights, options, spec, (run, stop))?;
                tick();
                Some(r)
            })
            .collect();
        return done.into_iter().flatten().collect();
    }
    let lanes = LANES as u64;
    let batches = (indices.end.saturating_sub(indices.start)).div_ceil(lanes);
    let done: Vec<Vec<CampaignRun>> = (0..batches)
        .into_par_iter()
        .map(|b| {
            let first = indices.start + b * lanes;
            let runs: Vec<u64> = (first..(first + lanes).min(indices.end)).collect();
            let done = fly_campaign_batch(flights, options, spec, &runs, stop);
            done.iter().for_each(|_| tick());
            done
        })
        .collect();
    done.into_iter().flatten().collect()
}

/// Whether every strategy's every leg flies in lanes under `dynamics`.
pub fn campaign_flies_in_lanes(
    flights: &CampaignFlights,
    options: &SimulationOptions,
    dynamics: Dynamics,
) -> bool {
    let legs = flights.flights.iter().flat_map(|f| f.legs.iter().flatten());
    legs.into_iter()
        .all(|plan| flies_in_lanes(plan, options, dynamics))
}

/// The runs of one batch (at most [`LANES`]), every strategy's campaign flown side by side:
/// what [`fly_campaign_run`] gives for each; none where `stop` was set during the batch.
pub fn fly_campaign_batch(
    flights: &CampaignFlights,
    options: &SimulationOptions,
    spec: &MonteCarloSpec,
    runs: &[u64],
    stop: &AtomicBool,
) -> Vec<CampaignRun> {
    let mut per_strategy = Vec::with_capacity(flights.flights.len());
    for f in &flights.flights {
        // Drawn again per strategy, as the scalar runs draw them (common random numbers).
        let mut lanes = LaneFlight::new(&flights.spacecraft, spec, runs);
        match fly_legs_in_lanes(&f.legs, options, spec, &mut lanes, (flights.reserve, stop)) {
            Some(lifetimes) => per_strategy.push(lifetimes),
            None => return Vec::new(),
        }
    }
    (0..runs.len())
        .map(|l| CampaignRun {
            run: runs[l],
            strategies: per_strategy.iter().map(|s| s[l].clone()).collect(),
        })
        .collect()
}

/// [`fly_legs`] for every lane of `lanes` at once: a lane whose tank ends its campaign keeps
/// flying with the others (its lifetime is kept as it was then); None where `stop` was set.
fn fly_legs_in_lanes(
    legs: &[Option<ManeuverPlan>],
    options: &SimulationOptions,
    spec: &MonteCarloSpec,
    lanes: &mut LaneFlight,
    (reserve, stop): (f64, &AtomicBool),
) -> Option<Vec<Lifetime>> {
    let n = lanes.runs();
    let mut done: Vec<Option<Lifetime>> = vec![None; n];
    let mut completed = vec![0; n];
    let mut state: Vec<FlightStart> = (0..n).map(|l| lanes.start(l).clone()).collect();
    for leg in legs {
        if done.iter().all(Option::is_some) {
            break;
        }
        if stop.load(Ordering::Relaxed) {
            return None;
        }
        let Some(plan) = leg else {
            (0..n)
                .filter(|&l| done[l].is_none())
                .for_each(|l| completed[l] += 1);
            continue;
        };
        lanes.restart();
        lanes.fly(plan, options, spec.dynamics, Simd::widest());
        for l in 0..n {
            if done[l].is_some() {
                continue;
            }
            let end = lanes.end(l);
            let by = exhausted(&end, reserve, &lanes.start(l).fuel);
            state[l] = FlightStart {
                positions: end.positions,
                velocities: end.velocities,
                fuel: end.fuel,
            };
            match by {
                Some(_) => done[l] = Some(lifetime(completed[l], by, lanes.start(l), &state[l])),
                None => completed[l] += 1,
            }
        }
    }
    Some(
        (0..n)
            .map(|l| {
                let open = || lifetime(completed[l], None, lanes.start(l), &state[l]);
                done[l].take().unwrap_or_else(open)
            })
            .collect(),
    )
}

/// One strategy's lifetimes over a set of runs.
#[derive(Clone, Debug, PartialEq)]
pub struct LifetimeSummary {
    pub runs: usize,
    /// Retargets completed.
    pub lifetime: Option<Stats>,
    pub min: Option<f64>,
    /// Runs whose lifetime fell short of the planner's (`nominal_lifetime`).
    pub below_nominal: usize,
    /// Runs that flew the whole nominal list with every tank above its reserve.
    pub censored: usize,
    /// Runs each spacecraft ended.
    pub exhausted_by: Vec<usize>,
    pub fuel_used_total: Option<Stats>,
    /// The paired lifetime difference against the first centroid flight (this less centroid),
    /// its mean and 95 % interval; None without centroid or with fewer than two runs.
    pub minus_centroid: Option<(f64, (f64, f64))>,
}

impl LifetimeSummary {
    /// Strategy `k` over `records` (run order), for `n` spacecraft, against the planner's
    /// `nominal` lifetime and the centroid's flight (its index), if there is one.
    pub fn of(
        records: &[CampaignRun],
        (k, nominal, centroid): (usize, usize, Option<usize>),
        n: usize,
    ) -> Self {
        let life = |r: &CampaignRun| r.strategies[k].completed as f64;
        let lifetimes: Vec<f64> = records.iter().map(life).collect();
        let mut exhausted_by = vec![0; n];
        for i in records.iter().filter_map(|r| r.strategies[k].exhausted_by) {
            exhausted_by[i] += 1;
        }
        let minus_centroid = centroid.and_then(|c| {
            let d: Vec<f64> = records
                .iter()
                .map(|r| life(r) - r.strategies[c].completed as f64)
                .collect();
            mean_ci95(&d)
        });
        let count =
            |f: &dyn Fn(&Lifetime) -> bool| records.iter().filter(|r| f(&r.strategies[k])).count();
        LifetimeSummary {
            runs: records.len(),
            lifetime: Stats::of(&lifetimes),
            min: lifetimes.iter().copied().reduce(f64::min),
            below_nominal: count(&|l| l.completed < nominal),
            censored: count(&|l| l.censored()),
            exhausted_by,
            fuel_used_total: Stats::of(
                &records
                    .iter()
                    .map(|r| r.strategies[k].fuel_used_total())
                    .collect::<Vec<_>>(),
            ),
            minus_centroid,
        }
    }

    /// P(lifetime < nominal) and its 95 % Wilson interval.
    pub fn p_below_nominal(&self) -> (f64, (f64, f64)) {
        let p = match self.runs {
            0 => 0.0,
            n => self.below_nominal as f64 / n as f64,
        };
        (p, wilson95(self.below_nominal, self.runs))
    }
}
