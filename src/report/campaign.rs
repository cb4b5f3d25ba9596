//! A campaign as text (one row per strategy), JSON and CSV (one row per strategy, retarget and
//! spacecraft).

use std::io::Write;

use nalgebra::Vector3;
use serde_json::{Value, json};

use super::csv::csv_field;
use crate::scene::Scene;
use crate::sim::campaign::{CampaignResult, StrategyRun};
use crate::sim::model::Strategy;

/// Least and greatest remaining fuel and their spread (kg).
fn remaining(run: &StrategyRun) -> (f64, f64, f64) {
    let lo = run.fuel_final.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = run
        .fuel_final
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    if lo.is_finite() && hi.is_finite() {
        (lo, hi, hi - lo)
    } else {
        (0.0, 0.0, 0.0)
    }
}

/// "SC3 at 38", or "none" when the schedule ended first.
fn exhausted_text(run: &StrategyRun) -> String {
    match &run.exhausted {
        Some(e) => format!("{} at {}", e.name, e.at_retarget),
        None => "none".to_string(),
    }
}

/// The gain column: "-" for the baseline or where it is not defined.
fn gain_text(result: &CampaignResult, run: &StrategyRun) -> String {
    match result.lifetime_gain_percent(run) {
        Some(g) if run.strategy != Strategy::Centroid => format!("{g:+.1} %"),
        _ => "-".to_string(),
    }
}

/// The table of a campaign: one row per strategy.
pub fn campaign_text(scene: &Scene, result: &CampaignResult) -> String {
    let mut s = String::new();
    let spec = scene.campaign.as_ref();
    let targets = spec.map(|c| c.targets.len()).unwrap_or(0);
    let repeat = spec.is_some_and(|c| c.repeat);
    s += &format!(
        "Campaign: {} ({targets} targets{}, reserve {} kg, {} spacecraft)\n",
        scene.name,
        if repeat { ", repeated" } else { "" },
        result.reserve,
        result.spacecraft.len()
    );
    s += &format!(
        "{:<10} {:>9} {:>16} {:>14} {:>12} {:>12} {:>12} {:>10}\n",
        "strategy",
        "retargets",
        "first reserve",
        "fuel used kg",
        "least kg",
        "greatest kg",
        "spread kg",
        "gain"
    );
    for run in &result.runs {
        let (lo, hi, spread) = remaining(run);
        s += &format!(
            "{:<10} {:>9} {:>16} {:>14.6} {:>12.6} {:>12.6} {:>12.6} {:>10}\n",
            run.strategy.as_str(),
            run.completed(),
            exhausted_text(run),
            run.fuel_used_total(),
            lo,
            hi,
            spread,
            gain_text(result, run)
        );
    }
    for run in &result.runs {
        let n = run.retargets.iter().filter(|r| r.fallback).count();
        if n > 0 {
            s += &format!(
                "{}: {n} of {} retargets at a fallback point (the optimiser's point was infeasible)\n",
                run.strategy,
                run.completed()
            );
        }
    }
    s
}

fn vec3(v: &Vector3<f64>) -> Value {
    json!([v.x, v.y, v.z])
}

/// One strategy's campaign as JSON (docs/campaigns.md).
fn run_json(result: &CampaignResult, run: &StrategyRun) -> Value {
    let retargets: Vec<Value> = run
        .retargets
        .iter()
        .map(|r| {
            json!({
                "target": vec3(&r.target),
                "axis": r.axis.map(|a| vec3(&a)),
                "angle_deg": r.angle.to_degrees(),
                "roll_deg": r.roll.to_degrees(),
                "rotation_point": r.rotation_point.as_ref().map(vec3),
                "fuel_used": r.fuel_used,
                "dwell_fuel_used": r.dwell_fuel_used,
                "start_time": r.start_time,
                "boresight_after": vec3(&r.boresight_after),
            })
        })
        .collect();
    let fuel_remaining: Vec<Value> = result
        .spacecraft
        .iter()
        .zip(&run.fuel_final)
        .map(|(s, f)| json!({ "name": s.name, "fuel": f }))
        .collect();
    json!({
        "strategy": run.strategy.as_str(),
        "retargets_completed": run.completed(),
        "exhausted": run.exhausted.as_ref().map(|e| json!({
            "spacecraft": e.name,
            "at_retarget": e.at_retarget,
        })),
        "fuel_used_total": run.fuel_used_total(),
        "fuel_remaining": fuel_remaining,
        "retargets": retargets,
    })
}

/// The campaign as one JSON object: every strategy, the visiting order and the lifetime gains.
pub fn campaign_json(result: &CampaignResult) -> Value {
    let strategies: Vec<Value> = result.runs.iter().map(|r| run_json(result, r)).collect();
    let mut gains = serde_json::Map::new();
    for run in result
        .runs
        .iter()
        .filter(|r| r.strategy != Strategy::Centroid)
    {
        let g = result.lifetime_gain_percent(run);
        gains.insert(run.strategy.as_str().to_string(), json!(g));
    }
    json!({
        "strategies": strategies,
        "order": result.order,
        "lifetime_gain_percent": Value::Object(gains),
    })
}

/// One row per (strategy, retarget, spacecraft); retargets are numbered from 1.
pub fn write_campaign_csv(result: &CampaignResult, w: &mut dyn Write) -> std::io::Result<()> {
    writeln!(
        w,
        "strategy,retarget,target_index,spacecraft,fuel_before_kg,fuel_used_kg,fuel_after_kg"
    )?;
    for run in &result.runs {
        for (k, r) in run.retargets.iter().enumerate() {
            for (i, s) in result.spacecraft.iter().enumerate() {
                writeln!(
                    w,
                    "{},{},{},{},{:?},{:?},{:?}",
                    run.strategy.as_str(),
                    k + 1,
                    r.target_index,
                    csv_field(&s.name),
                    r.fuel_before[i],
                    r.fuel_used[i],
                    r.fuel_after[i]
                )?;
            }
        }
    }
    Ok(())
}
