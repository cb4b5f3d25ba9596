//! A job's summary as JSON (`pivot montecarlo --json`): the statistics, the nominal runs, the
//! comparison and a campaign's lifetimes.

use serde_json::{Value, json};

use super::job::{
    CampaignMonteCarlo, CampaignShardPart, MonteCarloOutcome, MonteCarloResult, ShardPart,
};
use super::text::{extra_fuel, pulse_cost};
use crate::report::simulation::pulsed_json;
use crate::sim::montecarlo::campaign::LifetimeSummary;
use crate::sim::montecarlo::{RunRecord, Stats, Summary, paired_difference};

fn stats_json(s: &Option<Stats>) -> Value {
    serde_json::to_value(s).unwrap_or(Value::Null)
}

fn per_spacecraft(names: &[String], stats: &[Option<Stats>]) -> Value {
    let rows = names.iter().zip(stats).map(|(name, s)| {
        let mut v = stats_json(s);
        match v.as_object_mut() {
            Some(o) => {
                o.insert("spacecraft".into(), json!(name));
            }
            None => v = json!({ "spacecraft": name }),
        }
        v
    });
    Value::Array(rows.collect())
}

fn record_json(r: &RunRecord) -> Value {
    json!({
        "fuel_used_total": r.fuel_used_total,
        "final_attitude_error_deg": r.final_attitude_error_deg,
        "fuel_used": r.fuel_used,
        "final_position_error": r.final_position_error,
        "max_tracking_error": r.max_tracking_error,
        "dry_at": r.dry_at,
    })
}

/// `pivot montecarlo --json` of either kind of job (a shard's: what merge reads back).
pub fn outcome_json(outcome: &MonteCarloOutcome) -> Value {
    match outcome {
        MonteCarloOutcome::Plain(job) => job_json(job),
        MonteCarloOutcome::Campaign(job) => campaign_json(job),
    }
}

/// The summary as one JSON object; a shard's also carries its runs (`shard`) for merge.
pub fn job_json(job: &MonteCarloResult) -> Value {
    let h = &job.header;
    let s = Summary::of(&job.records, h.spacecraft.len());
    let (p, (lo, hi)) = s.p_any_dry();
    let limiting = s.most_often_limiting();
    let mut v = json!({
        "scene": h.scene,
        "runs": s.runs,
        "runs_requested": h.runs_requested,
        "seed": h.seed,
        "dynamics": h.dynamics,
        "mean_motion": h.mean_motion,
        "fuel_used_total": stats_json(&s.fuel_used_total),
        "final_attitude_error_deg": stats_json(&s.final_attitude_error_deg),
        "fuel_used": per_spacecraft(&h.spacecraft, &s.fuel_used),
        "final_position_error": per_spacecraft(&h.spacecraft, &s.final_position_error),
        "max_tracking_error": per_spacecraft(&h.spacecraft, &s.max_tracking_error),
        "p_any_dry": p,
        "p_any_dry_ci95": [lo, hi],
        "dry_runs": h.spacecraft.iter().zip(&s.dry_count)
            .map(|(n, c)| json!({"spacecraft": n, "runs": c})).collect::<Vec<_>>(),
        "most_often_limiting": json!({
            "spacecraft": h.spacecraft.get(limiting),
            "runs": s.limiting_count.get(limiting).copied().unwrap_or(0),
        }),
        "nominal": record_json(&job.nominal),
        "nominal_free_space_fuel_used_total": job.nominal_free_space.fuel_used_total,
        "extra_fuel_vs_free_space": extra_fuel(job),
        "job": h,
    });
    if let (Some(run), Some(o)) = (&job.free_space_plan, v.as_object_mut()) {
        o.insert("free_space_plan".into(), record_json(run));
    }
    if let (Some(c), Some(o)) = (pulse_cost(job), v.as_object_mut()) {
        o.insert("pulsed_thrust".into(), pulsed_json(&c, None));
    }
    if let (false, Some(o)) = (job.compare.is_empty(), v.as_object_mut()) {
        o.insert("compare".into(), compare_json(job));
    }
    if let (Some((index, count)), Some(o)) = (job.shard, v.as_object_mut()) {
        let part = ShardPart {
            index,
            count,
            records: job.records.clone(),
        };
        o.insert("shard".into(), json!(part));
        let mut nominal_runs = vec![&job.nominal, &job.nominal_free_space];
        nominal_runs.extend(&job.nominal_throttled);
        o.insert("nominal_runs".into(), json!(nominal_runs));
        if let Some(run) = &job.free_space_plan {
            o.insert("free_space_plan_run".into(), json!(run));
        }
    }
    v
}

/// Per choice: its summary and the paired difference of its total fuel against the scene's.
fn compare_json(job: &MonteCarloResult) -> Value {
    let n = job.header.spacecraft.len();
    let rows = job.compare.iter().map(|e| {
        let s = Summary::of(&e.records, n);
        let (p, (lo, hi)) = s.p_any_dry();
        let d = paired_difference(&job.records, &e.records, |r| r.fuel_used_total);
        json!({
            "strategy": e.strategy,
            "rotation_point": e.rotation_point,
            "runs": s.runs,
            "fuel_used_total": stats_json(&s.fuel_used_total),
            "final_attitude_error_deg": stats_json(&s.final_attitude_error_deg),
            "fuel_used": per_spacecraft(&job.header.spacecraft, &s.fuel_used),
            "p_any_dry": p,
            "p_any_dry_ci95": [lo, hi],
            "fuel_used_total_minus_scene": d.map(|(m, (a, b))| json!({"mean": m, "ci95": [a, b]})),
        })
    });
    Value::Array(rows.collect())
}

/// Lifetime statistics with the minimum (retargets).
fn lifetime_json(s: &LifetimeSummary) -> Value {
    let mut v = stats_json(&s.lifetime);
    if let (Some(o), Some(min)) = (v.as_object_mut(), s.min) {
        o.insert("min".into(), json!(min));
    }
    v
}

/// The campaign summary as one JSON object; a shard's also carries its runs for merge.
pub fn campaign_json(job: &CampaignMonteCarlo) -> Value {
    let (h, setup) = (&job.header, &job.setup);
    let rows = setup.strategies.iter().enumerate().map(|(k, name)| {
        let s = job.summary(k);
        let (p, (lo, hi)) = s.p_below_nominal();
        json!({
            "strategy": name,
            "runs": s.runs,
            "lifetime": lifetime_json(&s),
            "nominal_lifetime": setup.nominal_lifetime[k],
            "nominal_closed_loop_lifetime": setup.nominal.strategies[k].completed,
            "p_below_nominal": p,
            "p_below_nominal_ci95": [lo, hi],
            "censored": s.censored,
            "exhausted_by": h.spacecraft.iter().zip(&s.exhausted_by)
                .map(|(n, c)| json!({"spacecraft": n, "runs": c})).collect::<Vec<_>>(),
            "fuel_used_total": stats_json(&s.fuel_used_total),
            "lifetime_minus_centroid": s.minus_centroid
                .map(|(m, (a, b))| json!({"mean": m, "ci95": [a, b]})),
        })
    });
    let mut v = json!({
        "scene": h.scene,
        "runs": job.records.len(),
        "runs_requested": h.runs_requested,
        "seed": h.seed,
        "dynamics": h.dynamics,
        "mean_motion": h.mean_motion,
        "reserve": setup.reserve,
        "campaign": rows.collect::<Vec<_>>(),
        "job": h,
        "campaign_setup": setup,
    });
    if let (Some((index, count)), Some(o)) = (job.shard, v.as_object_mut()) {
        let part = CampaignShardPart {
            index,
            count,
            records: job.records.clone(),
        };
        o.insert("campaign_shard".into(), json!(part));
    }
    v
}
