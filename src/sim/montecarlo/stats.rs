//! The statistics of a job: mean, percentiles, Wilson intervals of a rate, paired differences.

use serde::Serialize;

use super::record::RunRecord;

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
