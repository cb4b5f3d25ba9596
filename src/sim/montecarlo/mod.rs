//! Monte Carlo robustness of the closed loop: each run draws its errors (`dispersion`), flies the
//! nominal plan without re-planning and records fuel, pointing and tracking; the summary gives
//! each quantity's distribution and the probability that a tank runs dry (docs/montecarlo.md).

pub mod campaign;
mod lanes;
mod record;
mod runs;
mod spec;
mod stats;
pub mod wide;

pub use lanes::{LaneFlight, Simd, flies_in_lanes, fly_batch};
pub use record::{RunRecord, attitude_error_deg};
pub use runs::{choice_settings, fly_nominal, fly_run, fly_runs, shard_range};
pub use spec::{DEFAULT_RUNS, MonteCarloSpec};
pub use stats::{Stats, Summary, mean_ci95, nearest_rank, paired_difference, wilson95};

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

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
}
