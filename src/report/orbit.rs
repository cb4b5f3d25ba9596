//! What a plan in orbit adds to its reports: the environment, each spacecraft's holding fuel
//! per day before and after the rotation, and the rotation point against the free-space one.

use std::fmt::Write as _;

use serde::Serialize;

use crate::format::fmt_vec3;
use crate::sim::orbit::{Environment, Hold, Orbit};
use crate::sim::plan::{ManeuverPlan, RotationPlan};

/// The environment as the header's line says it (nothing in free space).
pub fn describe(environment: &Environment) -> Option<String> {
    if environment.is_free() {
        return None;
    }
    let orbit = match environment.orbit? {
        Orbit::Circular { mean_motion } => format!(
            "hill (Clohessy-Wiltshire), n = {mean_motion:.6e} rad/s, period {:.3} h",
            std::f64::consts::TAU / mean_motion / 3600.0
        ),
        Orbit::Elliptic {
            semi_major_axis,
            eccentricity,
            true_anomaly,
        } => format!(
            "elliptic (Tschauner-Hempel), a = {semi_major_axis:.1} m, e = {eccentricity}, true anomaly {:.3} deg at t = 0",
            true_anomaly.to_degrees()
        ),
    };
    let hold = match environment.hold {
        Hold::Lvlh => "the formation held in the orbit frame (lvlh)",
        Hold::Inertial => "the formation held in inertial axes (inertial)",
    };
    Some(format!("{orbit}; {hold}"))
}

/// The environment's line under the plan's header.
pub(super) fn environment_line(s: &mut String, plan: &ManeuverPlan) {
    if let Some(line) = describe(&plan.settings.environment) {
        let _ = writeln!(s, "environment: {line}");
    }
}

/// One rotation's holding per spacecraft `listed` (names in a column `width` wide) and its point
/// against the free-space one (nothing in free space).
pub(super) fn orbit_table(
    s: &mut String,
    r: &RotationPlan,
    (names, listed): (&[&str], &[usize]),
    width: usize,
) {
    let Some(o) = &r.in_orbit else {
        return;
    };
    let _ = writeln!(
        s,
        "  {:<width$}  {:>22}  {:>22}",
        "spacecraft", "hold before (kg/day)", "hold after (kg/day)"
    );
    for &i in listed {
        let _ = writeln!(
            s,
            "  {:<width$}  {:>22.9}  {:>22.9}",
            names[i], o.holding_fuel_per_day_before[i], o.holding_fuel_per_day_after[i]
        );
    }
    if let (Some(free), Some(shift)) = (o.free_space_point, o.point_shift(&r.rotation_point)) {
        let _ = writeln!(
            s,
            "  free-space point        {} m ({shift:.3} m from this one)",
            fmt_vec3(free, 3)
        );
        match o.fuel_saved(&r.fuel_used) {
            Some(saved) => {
                let flown: f64 = r.fuel_used.iter().sum::<f64>() + saved;
                let _ = writeln!(
                    s,
                    "  flown here instead      {flown:.9} kg in all, J = {}: this point saves {saved:.9} kg ({:.3} %)",
                    o.free_space_point_cost
                        .map_or("-".to_string(), |j| format!("{j:.9e}")),
                    100.0 * saved / flown
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "  flown here instead      no profile of t_f = {:.1} s flies it in this orbit",
                    r.profile.duration
                );
            }
        }
    }
}

/// The environment as `pivot plan --json` gives it (None in free space), its keys in sorted
/// order as every key of that report.
#[derive(Clone, Debug, Serialize)]
pub struct EnvironmentReport {
    pub dynamics: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eccentricity: Option<f64>,
    pub hold: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_motion: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub semi_major_axis: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub true_anomaly_deg: Option<f64>,
}

impl EnvironmentReport {
    pub fn of(environment: &Environment) -> Option<Self> {
        let orbit = environment.orbit.filter(|_| !environment.is_free())?;
        let (semi_major_axis, eccentricity, true_anomaly_deg) = match orbit {
            Orbit::Circular { .. } => (None, None, None),
            Orbit::Elliptic {
                semi_major_axis: a,
                eccentricity: e,
                true_anomaly: f,
            } => (Some(a), Some(e), Some(f.to_degrees())),
        };
        let mean_motion = Some(orbit.mean_motion());
        Some(EnvironmentReport {
            dynamics: environment.kind().as_str(),
            hold: environment.hold.as_str(),
            mean_motion,
            semi_major_axis,
            eccentricity,
            true_anomaly_deg,
        })
    }
}

/// A rotation's keys in orbit: the free-space point, how far this one is from it, and the fuel
/// this one saves against flying it in orbit.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RotationOrbitKeys {
    pub rotation_point_free_space: Option<[f64; 3]>,
    pub rotation_point_shift: Option<f64>,
    pub fuel_used_total_free_space_point: Option<f64>,
    pub fuel_saved: Option<f64>,
    pub cost_free_space_point: Option<f64>,
}

impl RotationOrbitKeys {
    pub fn of(r: &RotationPlan) -> Self {
        let Some(o) = &r.in_orbit else {
            return RotationOrbitKeys::default();
        };
        let saved = o.fuel_saved(&r.fuel_used);
        RotationOrbitKeys {
            rotation_point_free_space: o.free_space_point.map(|p| [p.x, p.y, p.z]),
            rotation_point_shift: o.point_shift(&r.rotation_point),
            fuel_used_total_free_space_point: saved.map(|s| s + r.fuel_used.iter().sum::<f64>()),
            fuel_saved: saved,
            cost_free_space_point: o.free_space_point_cost,
        }
    }
}

/// Spacecraft `i`'s holding fuel per day after and before rotation `r` (None in free space).
pub fn holding_of(r: &RotationPlan, i: usize) -> (Option<f64>, Option<f64>) {
    r.in_orbit.as_ref().map_or((None, None), |o| {
        (
            Some(o.holding_fuel_per_day_after[i]),
            Some(o.holding_fuel_per_day_before[i]),
        )
    })
}
