//! A job's runs as CSV (`pivot montecarlo --csv`): one row per run, or per run and strategy.

use std::fmt::Write as _;
use std::io::Write;

use super::job::{CampaignMonteCarlo, MonteCarloResult};
use crate::report::csv::csv_field;

/// One row per run: the run index, the totals, then per spacecraft its initial fuel, fuel used,
/// final position error, largest tracking error and when its tank ran dry (empty: never).
pub fn write_runs_csv(job: &MonteCarloResult, out: &mut dyn Write) -> std::io::Result<()> {
    let mut header = String::from("run,fuel_used_total,final_attitude_error_deg");
    for n in &job.header.spacecraft {
        for f in [
            "fuel_initial",
            "fuel_used",
            "final_position_error",
            "max_tracking_error",
            "dry_at",
        ] {
            let _ = write!(header, ",{}", csv_field(&format!("{n}_{f}")));
        }
    }
    writeln!(out, "{header}")?;
    for r in &job.records {
        let mut row = format!(
            "{},{},{}",
            r.run, r.fuel_used_total, r.final_attitude_error_deg
        );
        for i in 0..r.fuel_used.len() {
            let dry = r.dry_at[i].map(|t| t.to_string()).unwrap_or_default();
            let _ = write!(
                row,
                ",{},{},{},{},{dry}",
                r.fuel_initial[i],
                r.fuel_used[i],
                r.final_position_error[i],
                r.max_tracking_error[i]
            );
        }
        writeln!(out, "{row}")?;
    }
    Ok(())
}

/// One row per (run, strategy): the retargets completed, whether the nominal list ran out first
/// (censored), the spacecraft that ended it, and the fuel used in all and per spacecraft.
pub fn write_campaign_csv(job: &CampaignMonteCarlo, out: &mut dyn Write) -> std::io::Result<()> {
    let names = &job.header.spacecraft;
    let mut header =
        String::from("run,strategy,retargets_completed,censored,exhausted_by,fuel_used_total");
    for n in names {
        let _ = write!(header, ",{}", csv_field(&format!("{n}_fuel_used")));
    }
    writeln!(out, "{header}")?;
    for r in &job.records {
        for (k, l) in r.strategies.iter().enumerate() {
            let by = l
                .exhausted_by
                .map(|i| csv_field(&names[i]))
                .unwrap_or_default();
            let mut row = format!(
                "{},{},{},{},{by},{}",
                r.run,
                job.setup.strategies[k],
                l.completed,
                l.censored(),
                l.fuel_used_total()
            );
            for u in &l.fuel_used {
                let _ = write!(row, ",{u}");
            }
            writeln!(out, "{row}")?;
        }
    }
    Ok(())
}
