//! A job's summary as the table `pivot montecarlo` prints.

use std::fmt::Write as _;

use super::job::{CampaignMonteCarlo, MonteCarloResult};
use crate::sim::closed_loop::PulseCost;
use crate::sim::montecarlo::{RunRecord, Stats, Summary, paired_difference};
use crate::sim::orbit::DynamicsKind;

/// The nominal run's fuel under the chosen dynamics less that in free space (kg).
pub(super) fn extra_fuel(job: &MonteCarloResult) -> f64 {
    job.nominal.fuel_used_total - job.nominal_free_space.fuel_used_total
}

/// With on/off thrusters, the nominal run's pulses against the same run throttled: its fuel,
/// and its largest tracking error over the spacecraft.
pub(super) fn pulse_cost(job: &MonteCarloResult) -> Option<PulseCost> {
    let throttled = job.nominal_throttled.as_ref()?;
    let worst = |r: &RunRecord| r.max_tracking_error.iter().fold(0.0_f64, |a, &b| a.max(b));
    Some(PulseCost {
        fuel_used_total: job.nominal.fuel_used_total,
        throttled_fuel_used_total: throttled.fuel_used_total,
        max_tracking_error: worst(&job.nominal),
        throttled_max_tracking_error: worst(throttled),
    })
}

/// A number for the table: 4 significant digits, or a dash where there is none.
fn num(v: f64) -> String {
    if !v.is_finite() {
        return "-".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    format!("{v:.4e}")
}

fn table_row(out: &mut String, label: &str, s: &Option<Stats>, nominal: f64) {
    let cells = match s {
        Some(s) => [s.mean, s.std, s.p5, s.p50, s.p95, s.p99, s.max].map(num),
        None => std::array::from_fn(|_| "-".to_string()),
    };
    let _ = write!(out, "{label:<34}");
    for c in cells.iter().chain(std::iter::once(&num(nominal))) {
        let _ = write!(out, " {c:>11}");
    }
    out.push('\n');
}

/// The human-readable summary.
pub fn job_text(job: &MonteCarloResult) -> String {
    let h = &job.header;
    let s = Summary::of(&job.records, h.spacecraft.len());
    let mut out = String::new();
    let dynamics = match h.dynamics {
        DynamicsKind::Hill => format!("hill (Clohessy-Wiltshire, n = {:e} rad/s)", h.mean_motion),
        d => d.to_string(),
    };
    let _ = writeln!(out, "Monte Carlo of {}", h.scene);
    let of = match job.shard {
        Some((k, n)) => {
            let r = crate::sim::montecarlo::shard_range(h.runs_requested, k, n);
            let whole = h.runs_requested;
            match r.is_empty() {
                true => format!("0 runs, shard {k}/{n}: none of the {whole}"),
                false => format!(
                    "{} runs, shard {k}/{n}: runs {} to {} of {whole}",
                    r.end - r.start,
                    r.start,
                    r.end - 1
                ),
            }
        }
        None => format!("{} runs", h.runs_requested),
    };
    let _ = writeln!(
        out,
        "{} of {of} (seed {}), dynamics: {dynamics}",
        s.runs, h.seed
    );
    let _ = write!(out, "{:<34}", "quantity");
    for c in ["mean", "std", "p5", "p50", "p95", "p99", "max", "nominal"] {
        let _ = write!(out, " {c:>11}");
    }
    out.push('\n');
    let nom = &job.nominal;
    table_row(
        &mut out,
        "fuel used, total (kg)",
        &s.fuel_used_total,
        nom.fuel_used_total,
    );
    let att = nom.final_attitude_error_deg;
    table_row(
        &mut out,
        "final attitude error (deg)",
        &s.final_attitude_error_deg,
        att,
    );
    for (i, name) in h.spacecraft.iter().enumerate() {
        table_row(
            &mut out,
            &format!("{name} fuel used (kg)"),
            &s.fuel_used[i],
            nom.fuel_used[i],
        );
        let (pe, te) = (&s.final_position_error[i], &s.max_tracking_error[i]);
        let label = format!("{name} final position error (m)");
        table_row(&mut out, &label, pe, nom.final_position_error[i]);
        let label = format!("{name} largest tracking error (m)");
        table_row(&mut out, &label, te, nom.max_tracking_error[i]);
    }
    dry_lines(&mut out, job, &s);
    if let Some(c) = pulse_cost(job) {
        let _ = writeln!(
            out,
            "on/off thrusters, the nominal run against the same throttled: fuel {:+.4e} kg ({:+.3} %), largest tracking error {:.3e} m against {:.3e} m",
            c.fuel_penalty(),
            c.fuel_penalty_percent(),
            c.max_tracking_error,
            c.throttled_max_tracking_error
        );
    }
    out
}

fn dry_lines(out: &mut String, job: &MonteCarloResult, s: &Summary) {
    let h = &job.header;
    let (p, (lo, hi)) = s.p_any_dry();
    let _ = writeln!(
        out,
        "P(any tank dry) = {p:.4} (95 % Wilson interval {lo:.4} to {hi:.4}); dry runs: {}",
        h.spacecraft
            .iter()
            .zip(&s.dry_count)
            .map(|(n, c)| format!("{n} {c}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let l = s.most_often_limiting();
    if s.runs > 0 {
        let _ = writeln!(
            out,
            "most often limiting (least fuel left): {} ({} of {} runs)",
            h.spacecraft[l], s.limiting_count[l], s.runs
        );
    }
    // In free space the nominal run is its own free-space run: the line would always say +0.
    if h.dynamics == DynamicsKind::Free {
        return;
    }
    let free = job.nominal_free_space.fuel_used_total;
    let extra = extra_fuel(job);
    let pct = if free > 0.0 {
        100.0 * extra / free
    } else {
        0.0
    };
    let _ = writeln!(
        out,
        "nominal fuel in {} dynamics against free space: {} kg ({pct:+.3} %)",
        h.dynamics,
        format_args!("{extra:+.4e}")
    );
    if let Some(naive) = &job.free_space_plan {
        let n = &job.nominal;
        let _ = writeln!(
            out,
            "the free-space plan flown in the same dynamics: fuel {:.6e} kg, final attitude error {:.3e} deg (this plan: {:.6e} kg, {:.3e} deg)",
            naive.fuel_used_total,
            naive.final_attitude_error_deg,
            n.fuel_used_total,
            n.final_attitude_error_deg
        );
    }
}

/// The `--compare` table: one row per choice, paired against the scene's.
pub fn compare_text(job: &MonteCarloResult) -> String {
    let n = job.header.spacecraft.len();
    let mut out = String::from(
        "\nrotation-point choices over the same drawn errors (paired against the scene's):\n",
    );
    let _ = writeln!(
        out,
        "{:<10} {:>11} {:>11} {:>11} {:>9} {:>12}  95 % interval",
        "choice", "fuel mean", "fuel p95", "att. p95", "P(dry)", "fuel - scene"
    );
    for e in &job.compare {
        let s = Summary::of(&e.records, n);
        let pick = |st: &Option<Stats>, f: fn(&Stats) -> f64| st.as_ref().map_or(f64::NAN, f);
        let d = paired_difference(&job.records, &e.records, |r| r.fuel_used_total);
        let (dm, ci) = match d {
            Some((m, (a, b))) => (num(m), format!("{} to {}", num(a), num(b))),
            None => ("-".into(), "-".into()),
        };
        let _ = writeln!(
            out,
            "{:<10} {:>11} {:>11} {:>11} {:>9.4} {:>12}  {ci}",
            e.strategy,
            num(pick(&s.fuel_used_total, |s| s.mean)),
            num(pick(&s.fuel_used_total, |s| s.p95)),
            num(pick(&s.final_attitude_error_deg, |s| s.p95)),
            s.p_any_dry().0,
            dm,
        );
    }
    out
}

/// A lifetime for the table: whole retargets as integers, a mean or spread to 2 decimals.
fn life(v: f64) -> String {
    match v.fract() == 0.0 {
        true => format!("{v:.0}"),
        false => format!("{v:.2}"),
    }
}

/// The human-readable campaign summary: one row per strategy, then who ended the runs.
pub fn campaign_text(job: &CampaignMonteCarlo) -> String {
    let (h, setup) = (&job.header, &job.setup);
    let mut out = format!("Monte Carlo of campaign {}\n", h.scene);
    let _ = writeln!(
        out,
        "{} of {} runs (seed {}), dynamics: {}, reserve {} kg; lifetimes in retargets, each run \
         flying every strategy's nominal retargets in closed loop",
        job.records.len(),
        h.runs_requested,
        h.seed,
        h.dynamics,
        setup.reserve
    );
    let _ = writeln!(
        out,
        "{:<10} {:>7} {:>7} {:>8} {:>7} {:>5} {:>5} {:>5} {:>5} {:>5} {:>5} {:>11} {:>8}  lifetime - centroid, 95 % interval",
        "strategy",
        "planned",
        "closed",
        "mean",
        "std",
        "p5",
        "p50",
        "p95",
        "p99",
        "min",
        "max",
        "P(<planned)",
        "censored",
    );
    for (k, name) in setup.strategies.iter().enumerate() {
        campaign_row(&mut out, job, k, name.as_str());
    }
    for (k, name) in setup.strategies.iter().enumerate() {
        let s = job.summary(k);
        let by: Vec<String> = h
            .spacecraft
            .iter()
            .zip(&s.exhausted_by)
            .map(|(n, c)| format!("{n} {c}"))
            .collect();
        let _ = writeln!(out, "{name}: runs ended by {}", by.join(", "));
    }
    out
}

fn campaign_row(out: &mut String, job: &CampaignMonteCarlo, k: usize, name: &str) {
    let s = job.summary(k);
    let cells = match &s.lifetime {
        Some(l) => [
            l.mean,
            l.std,
            l.p5,
            l.p50,
            l.p95,
            l.p99,
            s.min.unwrap_or(l.p5),
            l.max,
        ]
        .map(life),
        None => std::array::from_fn(|_| "-".to_string()),
    };
    let d = match s.minus_centroid {
        Some((m, (a, b))) => format!("{m:+.2} ({a:+.2} to {b:+.2})"),
        None => "-".into(),
    };
    let _ = write!(
        out,
        "{name:<10} {:>7} {:>7}",
        job.setup.nominal_lifetime[k], job.setup.nominal.strategies[k].completed
    );
    for (c, w) in cells.iter().zip([8, 7, 5, 5, 5, 5, 5, 5]) {
        let _ = write!(out, " {c:>w$}");
    }
    let _ = writeln!(
        out,
        " {:>11.4} {:>8}  {d}",
        s.p_below_nominal().0,
        s.censored
    );
}
