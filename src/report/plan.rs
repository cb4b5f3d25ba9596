//! The plan as text: one block per rotation (rotation point, limiting spacecraft, pulse fraction,
//! t_f,min, J and each tank's fuel), then the sequence's totals; and the rotation's summary
//! that JSON writers share ([`RotationReport`]).

use std::fmt::Write as _;

use serde::Serialize;

use super::hardware::{hardware_line, hardware_table};
use super::orbit::{RotationOrbitKeys, environment_line, holding_of, orbit_table};
use crate::format::fmt_vec3;
use crate::limits;
use crate::scene::Scene;
use crate::sim::capability::{relaxes_hardware, thrust_capability_used};
use crate::sim::engine::DryEvent;
use crate::sim::model::{Cost, Model};
use crate::sim::plan::{ManeuverPlan, RotationPlan};

/// The plan as text: one block per rotation, then totals.
pub fn plan_text(scene: &Scene, plan: &ManeuverPlan) -> String {
    let mut s = String::new();
    let names: Vec<&str> = plan.spacecraft.iter().map(|s| s.name.as_str()).collect();
    plan_header(&mut s, scene, plan);
    hardware_line(&mut s, plan);
    environment_line(&mut s, plan);
    for r in &plan.rotations {
        rotation_block(&mut s, plan, r, &names);
    }
    if plan.rotations.len() > 1 {
        sequence_totals(&mut s, plan, &names);
    }
    s
}

/// The scene, the model and its settings.
fn plan_header(s: &mut String, scene: &Scene, plan: &ManeuverPlan) {
    let settings = &plan.settings;
    let _ = writeln!(s, "{}  ({})", scene.name, scene.file);
    let _ = writeln!(
        s,
        "model {}, cost {}, mu = {}, {} spacecraft, {} rotation{}{}",
        settings.model,
        match settings.cost {
            Cost::Entropy => "entropy (eq. 2)",
            Cost::Pairwise => "pairwise (eq. 3)",
        },
        settings.mu,
        plan.spacecraft.len(),
        plan.rotations.len(),
        if plan.rotations.len() == 1 { "" } else { "s" },
        // The dynamic point is not searched for.
        match settings.model {
            Model::AccDynamic => String::new(),
            _ => format!(", search {}", settings.search),
        }
    );
}

/// One rotation: where the point is, the profile, t_f,min, J and each spacecraft's fuel.
fn rotation_block(s: &mut String, plan: &ManeuverPlan, r: &RotationPlan, names: &[&str]) {
    let settings = &plan.settings;
    let z = r.rotation.axis;
    let _ = writeln!(
        s,
        "\nrotation {} of {}: {:.3} deg about [{:.4}, {:.4}, {:.4}], t_f = {:.1} s{}",
        r.index + 1,
        plan.rotations.len(),
        r.rotation.angle.to_degrees(),
        z.x,
        z.y,
        z.z,
        r.profile.duration,
        if settings.model == Model::AccFixed && settings.lambda > 0.0 {
            format!(
                " (from the fuel/time trade-off, lambda = {})",
                settings.lambda
            )
        } else {
            String::new()
        }
    );
    let _ = writeln!(
        s,
        "  rotation point          {} m",
        fmt_vec3(r.rotation_point, 3)
    );
    if settings.model == Model::AccDynamic {
        let _ = writeln!(
            s,
            "  rotation point at end   {} m",
            fmt_vec3(r.rotation_point_final, 3)
        );
    }
    let _ = writeln!(
        s,
        "  centre of inverse fuel  {} m (eq. 17)",
        fmt_vec3(r.centre_of_inverse_fuel_mass, 3)
    );
    let _ = writeln!(
        s,
        "  limiting spacecraft     {} (||d|| = {:.3} m)",
        names[r.limiting_spacecraft], r.distances[r.limiting_spacecraft]
    );
    let _ = writeln!(
        s,
        "  pulse fraction c        {:.9} (case {}: {})",
        r.profile.pulse_fraction(),
        r.root_case.number(),
        r.root_case.describe()
    );
    let _ = writeln!(
        s,
        "  pulse width t_w         {:.3} s",
        r.profile.pulse_width
    );
    let _ = writeln!(
        s,
        "  angular acceleration    {:.6e} rad/s^2",
        r.profile.angular_acceleration
    );
    if !settings.environment.is_free() {
        // The recursion is free space's; in orbit t_f,min is found with the orbit's terms.
        let _ = writeln!(
            s,
            "  t_f,min                 {:.3} s at this rotation point (with the relative gravity), t_f,4 = {:.3} s",
            r.tf_min, r.tf4
        );
    } else if plan.spacecraft.iter().any(|c| c.thrusters.is_some()) {
        // The paper's recursion is for thrust in any direction; the thrusters' t_f,min is exact.
        let _ = writeln!(
            s,
            "  t_f,min                 {:.3} s at this rotation point (the thrusters' set), t_f,4 = {:.3} s",
            r.tf_min, r.tf4
        );
    } else {
        let _ = writeln!(
            s,
            "  t_f,min                 {:.3} s at this rotation point (recursion (14)-(15): {:.3} s), t_f,4 = {:.3} s",
            r.tf_min, r.tf_min_recursion, r.tf4
        );
    }
    let _ = writeln!(s, "  cost J                  {:.9e}", r.cost);
    fuel_table(s, plan, r, names);
    // A summarised report names as many dry tanks as it lists spacecraft.
    let shown = match names.len() {
        n if n > limits::TEXT_REPORT_SPACECRAFT_MAX => limits::TEXT_REPORT_LIMITING_LISTED,
        n => n,
    };
    for d in r.dry.iter().take(shown) {
        let _ = writeln!(s, "  ran dry: {} at t = {:.1} s", d.name, d.t);
    }
    if r.dry.len() > shown {
        let more = grouped(r.dry.len() - shown);
        let _ = writeln!(s, "  ... {more} more ran dry; use --json for all");
    }
}

/// Each spacecraft's distance and fuel before, burnt and after one rotation, and the totals;
/// beyond the cap, the statistics and only the spacecraft with the least fuel left.
fn fuel_table(s: &mut String, plan: &ManeuverPlan, r: &RotationPlan, names: &[&str]) {
    let listed = listed(&r.fuel_final);
    if listed.len() < names.len() {
        spread_line(s, "burnt per spacecraft", &r.fuel_used, names);
        spread_line(s, "left per spacecraft", &r.fuel_final, names);
        let _ = writeln!(s, "  the {} with the least fuel left:", listed.len());
    }
    let width = listed
        .iter()
        .map(|&i| names[i].len())
        .max()
        .unwrap_or(4)
        .max(10);
    let _ = writeln!(
        s,
        "  {:<width$}  {:>12}  {:>14}  {:>14}  {:>14}",
        "spacecraft", "||d|| (m)", "before (kg)", "burnt (kg)", "after (kg)"
    );
    for &i in &listed {
        let _ = writeln!(
            s,
            "  {:<width$}  {:>12.3}  {:>14.9}  {:>14.9}  {:>14.9}",
            names[i], r.distances[i], r.fuel_initial[i], r.fuel_used[i], r.fuel_final[i]
        );
    }
    let (a, b, c): (f64, f64, f64) = (
        r.fuel_initial.iter().sum(),
        r.fuel_used.iter().sum(),
        r.fuel_final.iter().sum(),
    );
    let _ = writeln!(
        s,
        "  {:<width$}  {:>12}  {:>14.9}  {:>14.9}  {:>14.9}",
        "total", "", a, b, c
    );
    hardware_table(s, plan, r, &listed, width);
    orbit_table(s, r, (names, &listed), width);
    not_listed(s, names.len() - listed.len());
}

/// The spacecraft a text report lists: all of them up to the cap, beyond it the
/// [`limits::TEXT_REPORT_LIMITING_LISTED`] with the least fuel `left`.
fn listed(left: &[f64]) -> Vec<usize> {
    if left.len() <= limits::TEXT_REPORT_SPACECRAFT_MAX {
        (0..left.len()).collect()
    } else {
        least(left, limits::TEXT_REPORT_LIMITING_LISTED)
    }
}

/// The indices of the `k` smallest `values`, smallest first; ties keep the lower index first.
fn least(values: &[f64], k: usize) -> Vec<usize> {
    let mut best: Vec<usize> = Vec::with_capacity(k + 1);
    for (i, v) in values.iter().enumerate() {
        if k == 0 || (best.len() == k && values[best[k - 1]].total_cmp(v).is_le()) {
            continue;
        }
        let at = best.partition_point(|&j| values[j].total_cmp(v).is_le());
        best.insert(at, i);
        best.truncate(k);
    }
    best
}

/// One line of statistics of `values` (kg): the least and the most and whose, and the mean.
fn spread_line(s: &mut String, label: &str, values: &[f64], names: &[&str]) {
    let (mut lo, mut hi) = (0, 0);
    for (i, v) in values.iter().enumerate() {
        if v.total_cmp(&values[lo]).is_lt() {
            lo = i;
        }
        if v.total_cmp(&values[hi]).is_gt() {
            hi = i;
        }
    }
    let mean = values.iter().sum::<f64>() / values.len().max(1) as f64;
    let (min, max) = (values.get(lo), values.get(hi));
    let _ = writeln!(
        s,
        "  {label:<22}  min {:.9} kg ({}), mean {mean:.9} kg, max {:.9} kg ({})",
        min.copied().unwrap_or(0.0),
        names.get(lo).unwrap_or(&"-"),
        max.copied().unwrap_or(0.0),
        names.get(hi).unwrap_or(&"-"),
    );
}

/// The line saying how many spacecraft a summarised report left out (none: no line).
fn not_listed(s: &mut String, more: usize) {
    if more > 0 {
        let _ = writeln!(
            s,
            "  ... {} more spacecraft not listed; use --json for all",
            grouped(more)
        );
    }
}

/// `n` with its digits in groups of three: 999 990.
fn grouped(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::with_capacity(digits.len() * 4 / 3);
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

/// A sequence's fuel over all its rotations (beyond the cap: those with the least fuel left).
fn sequence_totals(s: &mut String, plan: &ManeuverPlan, names: &[&str]) {
    let used = plan.cumulative_fuel_used();
    let left: Vec<f64> = (0..names.len())
        .map(|i| plan.spacecraft[i].fuel - used[i])
        .collect();
    let _ = writeln!(
        s,
        "\nsequence: {} rotations in {:.1} s",
        plan.rotations.len(),
        plan.duration()
    );
    let listed = listed(&left);
    if listed.len() < names.len() {
        spread_line(s, "burnt per spacecraft", &used, names);
        spread_line(s, "left per spacecraft", &left, names);
        let _ = writeln!(s, "  the {} with the least fuel left:", listed.len());
    }
    for &i in &listed {
        let _ = writeln!(
            s,
            "  {:<10}  before {:>14.9}  burnt {:>14.9}  after {:>14.9} kg",
            names[i], plan.spacecraft[i].fuel, used[i], left[i]
        );
    }
    let _ = writeln!(s, "  total burnt {:.9} kg", used.iter().sum::<f64>());
    not_listed(s, names.len() - listed.len());
}

/// A JSON-ready summary of a rotation plan (the keys `pivot plan --json` promises).
#[derive(Clone, Debug, Serialize)]
pub struct RotationReport {
    pub rotation_point: [f64; 3],
    pub rotation_point_final: [f64; 3],
    pub centre_of_inverse_fuel_mass: [f64; 3],
    pub limiting_spacecraft: String,
    pub axis: [f64; 3],
    pub angle_deg: f64,
    pub duration: f64,
    pub pulse_fraction: f64,
    pub root_case: u8,
    pub pulse_width: f64,
    pub angular_acceleration: f64,
    pub tf_min: f64,
    pub tf_min_recursion: f64,
    pub tf4: f64,
    pub k: f64,
    pub cost: f64,
    pub fuel_used_total: f64,
    /// In orbit: where the free-space planner puts the point, how far this one is from it (m),
    /// the total fuel flying it in orbit and what this point saves against it (kg).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotation_point_free_space: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotation_point_shift: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fuel_used_total_free_space_point: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fuel_saved: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cost_free_space_point: Option<f64>,
    pub spacecraft: Vec<SpacecraftReport>,
    pub ran_dry: Vec<DryEvent>,
}

#[derive(Clone, Debug, Serialize)]
pub struct SpacecraftReport {
    pub name: String,
    pub distance_to_axis: f64,
    pub fuel_initial: f64,
    pub fuel_used: f64,
    pub fuel_final: f64,
    /// Where the plan departs from the papers' hardware: the masses before and after, and the
    /// peak fraction of the thrust capability used.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_initial: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_final: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thrust_capability_used: Option<f64>,
    /// In orbit: the fuel (kg, constant mass) to hold the formation still for a day after the
    /// rotation, and for the day before it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub holding_fuel_per_day: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub holding_fuel_per_day_before: Option<f64>,
}

impl RotationReport {
    /// The report of rotation `this` of `plan`.
    pub fn of(plan: &ManeuverPlan, this: &RotationPlan) -> RotationReport {
        let names: Vec<&str> = plan.spacecraft.iter().map(|s| s.name.as_str()).collect();
        let used =
            relaxes_hardware(plan).then(|| thrust_capability_used(plan, this, &plan.spacecraft));
        let arr = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
        let orbit = RotationOrbitKeys::of(this);
        RotationReport {
            rotation_point: arr(&this.rotation_point),
            rotation_point_final: arr(&this.rotation_point_final),
            centre_of_inverse_fuel_mass: arr(&this.centre_of_inverse_fuel_mass),
            limiting_spacecraft: names[this.limiting_spacecraft].to_string(),
            axis: arr(&this.rotation.axis),
            angle_deg: this.rotation.angle.to_degrees(),
            duration: this.profile.duration,
            pulse_fraction: this.profile.pulse_fraction(),
            root_case: this.root_case.number(),
            pulse_width: this.profile.pulse_width,
            angular_acceleration: this.profile.angular_acceleration,
            tf_min: this.tf_min,
            tf_min_recursion: this.tf_min_recursion,
            tf4: this.tf4,
            k: this.k,
            cost: this.cost,
            fuel_used_total: this.fuel_used.iter().sum(),
            rotation_point_free_space: orbit.rotation_point_free_space,
            rotation_point_shift: orbit.rotation_point_shift,
            fuel_used_total_free_space_point: orbit.fuel_used_total_free_space_point,
            fuel_saved: orbit.fuel_saved,
            cost_free_space_point: orbit.cost_free_space_point,
            spacecraft: (0..names.len())
                .map(|i| {
                    let sc = &plan.spacecraft[i];
                    SpacecraftReport {
                        name: names[i].to_string(),
                        distance_to_axis: this.distances[i],
                        fuel_initial: this.fuel_initial[i],
                        fuel_used: this.fuel_used[i],
                        fuel_final: this.fuel_final[i],
                        mass_initial: used.as_ref().map(|_| sc.mass_with(this.fuel_initial[i])),
                        mass_final: used.as_ref().map(|_| sc.mass_with(this.fuel_final[i])),
                        thrust_capability_used: used.as_ref().map(|u| u[i]),
                        holding_fuel_per_day: holding_of(this, i).0,
                        holding_fuel_per_day_before: holding_of(this, i).1,
                    }
                })
                .collect(),
            ran_dry: this.dry.clone(),
        }
    }
}
