//! The plan's hardware, where it departs from the papers': the model in force, and per
//! spacecraft the masses and the peak thrust capability used.

use std::fmt::Write as _;

use crate::sim::capability::{HardwareModel, relaxes_hardware, thrust_capability_used};
use crate::sim::plan::{ManeuverPlan, RotationPlan};

/// The hardware model's line, under the plan's header (nothing for the papers' hardware).
pub(super) fn hardware_line(s: &mut String, plan: &ManeuverPlan) {
    let model = HardwareModel::of(&plan.spacecraft);
    if !model.is_papers() {
        let pulsed = plan.spacecraft.iter().any(|c| {
            c.thrusters.as_ref().is_some_and(|t| {
                t.thrusters()
                    .iter()
                    .any(|t| t.minimum_impulse_bit.is_some())
            })
        });
        let note = if pulsed {
            " (minimum impulse bits are checked, but every flight throttles the thrusters: pulses are not flown yet)"
        } else {
            ""
        };
        let _ = writeln!(s, "hardware: {}{note}", model.describe());
    }
}

/// One rotation's masses before and after and peak thrust capability used, for the spacecraft
/// `listed` (nothing for the papers' hardware).
pub(super) fn hardware_table(
    s: &mut String,
    plan: &ManeuverPlan,
    r: &RotationPlan,
    listed: &[usize],
    width: usize,
) {
    if !relaxes_hardware(plan) {
        return;
    }
    let used = thrust_capability_used(plan, r, &plan.spacecraft);
    let _ = writeln!(
        s,
        "  {:<width$}  {:>16}  {:>16}  {:>12}",
        "spacecraft", "mass before (kg)", "mass after (kg)", "peak thrust"
    );
    for &i in listed {
        let c = &plan.spacecraft[i];
        let _ = writeln!(
            s,
            "  {:<width$}  {:>16.9}  {:>16.9}  {:>11.3} %",
            c.name,
            c.mass_with(r.fuel_initial[i]),
            c.mass_with(r.fuel_final[i]),
            100.0 * used[i]
        );
    }
}
