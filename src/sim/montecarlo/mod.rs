//! Monte Carlo robustness of the closed loop: each run draws its errors (`dispersion`), flies the
//! nominal plan without re-planning and records fuel, pointing and tracking; the summary gives
//! each quantity's distribution and the probability that a tank runs dry (docs/montecarlo.md).

use std::ops::Range;
use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::campaign::{Strategy, centroid};
use super::closed_loop::{FlightEnd, FlightStart, SimulationOptions, fly_rotations};
use super::dispersion::{Dispersions, draw_run};
use super::engine::{Dynamics, Hooks, NoNoise, Truth};
use super::model::{PlanSettings, RotationPointChoice, Spacecraft, UnknownName, named_choice};
use super::plan::ManeuverPlan;

pub mod campaign;
mod lanes;
pub use lanes::{Simd, fly_batch};
pub mod wide;

/// mu of the Earth (m^3/s^2, EGM96/WGS 84), for `orbit_radius`: n = sqrt(mu / r^3).
pub const MU_EARTH: f64 = 3.986_004_418e14;

/// The mean motion (rad/s) of a circular Earth orbit of radius `r` (m).
pub fn mean_motion_of_radius(r: f64) -> f64 {
    (MU_EARTH / (r * r * r)).sqrt()
}

/// The words of `[environment] dynamics`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DynamicsKind {
    Free,
    Hill,
}

named_choice!(DynamicsKind {
    Free => "free",
    Hill => "hill",
});

/// `[dispersions]` and `[environment]` of a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MonteCarloSpec {
    pub dispersions: Dispersions,
    pub runs: u64,
    pub seed: u64,
    pub dynamics: Dynamics,
}

/// Runs when neither the scene nor the command line says.
pub const DEFAULT_RUNS: u64 = 1000;

impl Default for MonteCarloSpec {
    fn default() -> Self {
        MonteCarloSpec {
            dispersions: Dispersions::NONE,
            runs: DEFAULT_RUNS,
            seed: 0,
            dynamics: Dynamics::Free,
        }
    }
}

/// What one run left behind (per spacecraft in the plan's order).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub run: u64,
    pub fuel_initial: Vec<f64>,
    pub fuel_used: Vec<f64>,
    pub fuel_used_total: f64,
    pub final_attitude_error_deg: f64,
    /// Distance of each spacecraft's final position from the planned one (m).
    pub final_position_error: Vec<f64>,
    /// Largest distance of each spacecraft from its reference at any step (m).
    pub max_tracking_error: Vec<f64>,
    /// When each tank ran dry (s since the start), if it did.
    pub dry_at: Vec<Option<f64>>,
}

impl RunRecord {
    /// The spacecraft with the least fuel left as a fraction of its initial fuel (the first of
    /// equals): the one that limits this run.
    pub fn limiting(&self) -> usize {
        let left = |i: usize| {
            let f0 = self.fuel_initial[i];
            if f0 > 0.0 {
                (f0 - self.fuel_used[i]) / f0
            } else {
                0.0
            }
        };
        (0..self.fuel_used.len()).fold(0, |best, i| if left(i) < left(best) { i } else { best })
    }
}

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
        dynamics,
        record_samples: false,
    };
    let end = fly_rotations::<NoNoise>(plan, options, &start, &hooks, None, &mut |_, _| {});
    record(plan, 0, &start, &end)
}

fn record(plan: &ManeuverPlan, run: u64, start: &FlightStart, end: &FlightEnd) -> RunRecord {
    let n = plan.spacecraft.len();
    let planned_end: Vec<Vector3<f64>> = match plan.rotations.last() {
        Some(r) => r.end_positions.clone(),
        None => plan.spacecraft.iter().map(|s| s.position).collect(),
    };
    let fuel_used: Vec<f64> = (0..n).map(|i| start.fuel[i] - end.fuel[i]).collect();
    RunRecord {
        run,
        fuel_initial: start.fuel.clone(),
        fuel_used_total: fuel_used.iter().sum(),
        fuel_used,
        final_attitude_error_deg: attitude_error_deg(&planned_end, &end.positions),
        final_position_error: (0..n)
            .map(|i| (end.positions[i] - planned_end[i]).norm())
            .collect(),
        max_tracking_error: end.worst_tracking.clone(),
        dry_at: (0..n)
            .map(|i| end.dry.iter().find(|d| d.spacecraft == i).map(|d| d.t))
            .collect(),
    }
}

/// The angle (degrees) of the best-fit rotation (Kabsch: the SVD of the cross-covariance, with
/// the sign of its determinant fixed so that it is a proper rotation) that takes the planned
/// positions about their centroid onto the actual ones about theirs. Where the planned formation
/// is a line, only the line's direction is defined and the angle is that between the lines.
pub fn attitude_error_deg(planned: &[Vector3<f64>], actual: &[Vector3<f64>]) -> f64 {
    let n = planned.len().max(1) as f64;
    let cp = planned.iter().sum::<Vector3<f64>>() / n;
    let ca = actual.iter().sum::<Vector3<f64>>() / n;
    let mut h = Matrix3::zeros();
    for (p, a) in planned.iter().zip(actual) {
        h += (p - cp) * (a - ca).transpose();
    }
    let svd = h.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return 0.0;
    };
    let s = svd.singular_values;
    let (i0, _) = s.argmax();
    let rest = s.iter().enumerate().filter(|&(i, _)| i != i0);
    let second = rest.map(|(_, &x)| x).fold(0.0_f64, f64::max);
    let angle = if second <= 1e-12 * s[i0] {
        let (pu, pv) = (u.column(i0), v_t.row(i0).transpose());
        pu.dot(&pv).clamp(-1.0, 1.0).acos().to_degrees()
    } else {
        let d = (v_t.transpose() * u.transpose()).determinant().signum();
        // The sign fix goes on the smallest singular value's direction.
        let mut fix = Matrix3::identity();
        let (imin, _) = s.argmin();
        fix[(imin, imin)] = d;
        let r = v_t.transpose() * fix * u.transpose();
        // atan2 of sin (from the skew part) and cos (from the trace) keeps small angles exact,
        // where acos of a cosine near 1 would round them to 0.
        let skew = Vector3::new(
            r[(2, 1)] - r[(1, 2)],
            r[(0, 2)] - r[(2, 0)],
            r[(1, 0)] - r[(0, 1)],
        );
        (0.5 * skew.norm())
            .atan2(0.5 * (r.trace() - 1.0))
            .to_degrees()
    };
    if angle.is_finite() { angle } else { 0.0 }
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

/// mean, standard deviation (n - 1), nearest-rank percentiles and maximum of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stats {
    pub mean: f64,
    pub std: f64,
    pub p5: f64,
    pub p50: f64,
    pub p95: f64,
    pub p99: f64,
    pub max: f64,
}

impl Stats {
    /// The statistics of `x` (summed in the given order); None for no values.
    pub fn of(x: &[f64]) -> Option<Stats> {
        let n = x.len();
        if n == 0 {
            return None;
        }
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = if n > 1 {
            x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1) as f64
        } else {
            0.0
        };
        let mut sorted = x.to_vec();
        sorted.sort_by(f64::total_cmp);
        Some(Stats {
            mean,
            std: var.sqrt(),
            p5: nearest_rank(&sorted, 5.0),
            p50: nearest_rank(&sorted, 50.0),
            p95: nearest_rank(&sorted, 95.0),
            p99: nearest_rank(&sorted, 99.0),
            max: sorted[n - 1],
        })
    }
}

/// The nearest-rank percentile: the smallest value with at least p % of the sample at or below
/// it, x[ceil(p n / 100) - 1] of the sorted sample.
pub fn nearest_rank(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    let rank = ((p / 100.0) * n as f64).ceil() as usize;
    sorted[rank.clamp(1, n) - 1]
}

/// The 95 % Wilson score interval of k successes in n trials.
pub fn wilson95(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = 1.959_963_984_540_054;
    let (nf, p) = (n as f64, k as f64 / n as f64);
    let denom = 1.0 + z * z / nf;
    let centre = (p + z * z / (2.0 * nf)) / denom;
    let half = z * (p * (1.0 - p) / nf + z * z / (4.0 * nf * nf)).sqrt() / denom;
    // At k = 0 (k = n) the bound is 0 (1) exactly; keep rounding from moving it.
    let lo = if k == 0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let hi = if k == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    (lo, hi)
}

/// The summary of a set of runs (in run order).
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub runs: usize,
    pub fuel_used_total: Option<Stats>,
    pub final_attitude_error_deg: Option<Stats>,
    pub fuel_used: Vec<Option<Stats>>,
    pub final_position_error: Vec<Option<Stats>>,
    pub max_tracking_error: Vec<Option<Stats>>,
    /// Runs in which each tank ran dry, and in which any did.
    pub dry_count: Vec<usize>,
    pub any_dry: usize,
    /// Runs that each spacecraft limited ([`RunRecord::limiting`]).
    pub limiting_count: Vec<usize>,
}

impl Summary {
    pub fn of(records: &[RunRecord], n: usize) -> Summary {
        let column = |f: &dyn Fn(&RunRecord) -> f64| -> Option<Stats> {
            Stats::of(&records.iter().map(f).collect::<Vec<_>>())
        };
        let mut limiting_count = vec![0; n];
        for r in records {
            limiting_count[r.limiting()] += 1;
        }
        Summary {
            runs: records.len(),
            fuel_used_total: column(&|r| r.fuel_used_total),
            final_attitude_error_deg: column(&|r| r.final_attitude_error_deg),
            fuel_used: (0..n).map(|i| column(&|r| r.fuel_used[i])).collect(),
            final_position_error: (0..n)
                .map(|i| column(&|r| r.final_position_error[i]))
                .collect(),
            max_tracking_error: (0..n)
                .map(|i| column(&|r| r.max_tracking_error[i]))
                .collect(),
            dry_count: (0..n)
                .map(|i| records.iter().filter(|r| r.dry_at[i].is_some()).count())
                .collect(),
            any_dry: records
                .iter()
                .filter(|r| r.dry_at.iter().any(Option::is_some))
                .count(),
            limiting_count,
        }
    }

    /// P(any tank dry) and its 95 % Wilson interval.
    pub fn p_any_dry(&self) -> (f64, (f64, f64)) {
        let p = if self.runs > 0 {
            self.any_dry as f64 / self.runs as f64
        } else {
            0.0
        };
        (p, wilson95(self.any_dry, self.runs))
    }

    /// The spacecraft that limited the most runs (the first of equals).
    pub fn most_often_limiting(&self) -> usize {
        let c = &self.limiting_count;
        (0..c.len()).fold(0, |best, i| if c[i] > c[best] { i } else { best })
    }
}

/// The mean of the paired differences b_i - a_i of `value` over the runs both sets flew (matched
/// by run index), and its 95 % interval (mean +- 1.96 s / sqrt(n), the normal approximation);
/// None where fewer than two runs pair.
pub fn paired_difference(
    a: &[RunRecord],
    b: &[RunRecord],
    value: impl Fn(&RunRecord) -> f64,
) -> Option<(f64, (f64, f64))> {
    let mut d = Vec::with_capacity(a.len());
    let mut j = 0;
    for r in a {
        while j < b.len() && b[j].run < r.run {
            j += 1;
        }
        if j < b.len() && b[j].run == r.run {
            d.push(value(&b[j]) - value(r));
        }
    }
    mean_ci95(&d)
}

/// The mean of `d` and its 95 % interval (mean +- 1.96 s / sqrt(n), the normal approximation);
/// None for fewer than two values.
pub fn mean_ci95(d: &[f64]) -> Option<(f64, (f64, f64))> {
    if d.len() < 2 {
        return None;
    }
    let s = Stats::of(d)?;
    let half = 1.959_963_984_540_054 * s.std / (d.len() as f64).sqrt();
    Some((s.mean, (s.mean - half, s.mean + half)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    fn formation() -> Vec<Vector3<f64>> {
        vec![
            Vector3::new(110.0, 0.0, 0.0),
            Vector3::new(0.0, 200.0, 0.0),
            Vector3::new(500.0, -500.0, 0.0),
            Vector3::new(-100.0, -100.0, 0.0),
        ]
    }

    #[test]
    fn the_attitude_error_is_the_angle_of_the_rotation_and_ignores_a_translation() {
        let planned = formation();
        for (axis, deg) in [
            ([0.0, 0.0, 1.0], 1e-5_f64),
            ([1.0, 2.0, 3.0], 0.37),
            ([0.0, 1.0, 0.0], 170.0),
        ] {
            let r = Rotation3::from_axis_angle(
                &Unit::new_normalize(Vector3::from(axis)),
                deg.to_radians(),
            );
            let shift = Vector3::new(3.0, -7.0, 11.0);
            let actual: Vec<_> = planned.iter().map(|p| r * p + shift).collect();
            let got = attitude_error_deg(&planned, &actual);
            assert!((got - deg).abs() < 1e-9 * deg.max(1.0), "{deg}: {got}");
        }
        assert!(attitude_error_deg(&planned, &planned) < 1e-12);
    }

    #[test]
    fn a_line_formation_measures_the_angle_between_its_lines() {
        let planned = vec![Vector3::new(-1.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0)];
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.25);
        let actual: Vec<_> = planned.iter().map(|p| r * p).collect();
        assert!((attitude_error_deg(&planned, &actual) - 0.25_f64.to_degrees()).abs() < 1e-9);
    }

    #[test]
    fn nearest_rank_percentiles_and_the_wilson_interval_match_hand_values() {
        let x: Vec<f64> = (1..=20).map(f64::from).collect();
        let s = Stats::of(&x).unwrap();
        // ceil(0.05 * 20) = 1, ceil(0.5 * 20) = 10, ceil(0.95 * 20) = 19, ceil(0.99 * 20) = 20.
        assert_eq!(
            (s.p5, s.p50, s.p95, s.p99, s.max),
            (1.0, 10.0, 19.0, 20.0, 20.0)
        );
        assert_eq!(s.mean, 10.5);
        assert!((s.std - 35.0_f64.sqrt()).abs() < 1e-12);
        // 0 of 100: [0, z^2 / (n + z^2)] = [0, 0.036994].
        let (lo, hi) = wilson95(0, 100);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.036_994).abs() < 1e-6, "{hi}");
        // 10 of 100: 0.0552 to 0.1744 (Wilson's formula by hand).
        let (lo, hi) = wilson95(10, 100);
        assert!(
            (lo - 0.055_229).abs() < 1e-5 && (hi - 0.174_366).abs() < 1e-5,
            "{lo} {hi}"
        );
    }

    #[test]
    fn shards_are_contiguous_blocks_that_cover_every_run_once() {
        for (runs, count) in [(10, 4), (3, 5), (1000, 7), (1, 1)] {
            let mut next = 0;
            for k in 1..=count {
                let r = shard_range(runs, k, count);
                assert_eq!(r.start, next);
                next = r.end;
            }
            assert_eq!(next, runs);
        }
        assert_eq!(shard_range(10, 1, 4), 0..2);
        assert_eq!(shard_range(10, 4, 4), 7..10);
    }

    #[test]
    fn a_circular_earth_orbit_of_42164_km_turns_once_a_sidereal_day() {
        let n = mean_motion_of_radius(42_164_000.0);
        let day = std::f64::consts::TAU / n;
        assert!((day - 86_164.1).abs() < 5.0, "{day}");
    }
}
