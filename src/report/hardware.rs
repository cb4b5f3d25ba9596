//! The plan's hardware, where it departs from the papers': the model in force, and per
//! spacecraft the masses and the peak thrust capability used.

use std::fmt::Write as _;

use crate::sim::capability::{HardwareModel, relaxes_hardware, thrust_capability_used};
use crate::sim::engine::pulses::flies_pulses;
use crate::sim::plan::{ManeuverPlan, RotationPlan};

/// The hardware model's line, under the plan's header (nothing for the papers' hardware).
pub(super) fn hardware_line(s: &mut String, plan: &ManeuverPlan) {
    let model = HardwareModel::of(&plan.spacecraft);
    if !model.is_papers() {
        let note = if flies_pulses(&plan.spacecraft) {
            " (those with a minimum impulse bit planned throttled; the closed loop and the Monte Carlo fire their pulses)"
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
