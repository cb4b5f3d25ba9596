//! The closed-loop flight (`pivot simulate`) as a summary, a CSV time series (kept or streamed)
//! and JSON.

use std::fmt::Write as _;
use std::io::Write;

use serde::Serialize;

use super::csv::csv_field;
use super::plan_json::DryRows;
use crate::sim::closed_loop::{
    PulseCost, SimulatedSpacecraft, SimulationOptions, SimulationResult, StreamedRun,
    simulate_streaming,
};
use crate::sim::engine::{PulseTally, Sample, SampleSpacecraft};
use crate::sim::model::Model;
use crate::sim::plan::ManeuverPlan;
use crate::sim::snapshot::{Timeline, TimelineInfo};

/// A short text summary of a closed-loop run.
pub fn simulation_text(result: &SimulationResult) -> String {
    let samples = result.timeline.samples().len();
    let duration = result.timeline.info().duration();
    let mut s = run_text(
        samples,
        duration,
        result.max_tracking_error,
        &result.summary(),
    );
    pulse_lines(&mut s, &result.pulses, result.pulse_cost.as_ref());
    s
}

/// [`simulation_text`] of a run whose samples were streamed (the same text).
pub fn streamed_simulation_text(run: &StreamedRun) -> String {
    let duration = run.info.duration();
    let mut s = run_text(
        run.samples,
        duration,
        run.max_tracking_error,
        &run.summary(),
    );
    pulse_lines(&mut s, &run.pulses, run.pulse_cost.as_ref());
    s
}

/// The on/off thrusters' pulses and what they cost (nothing without them).
fn pulse_lines(s: &mut String, tally: &PulseTally, cost: Option<&PulseCost>) {
    let Some(c) = cost else {
        return;
    };
    let shortest = match tally.fired {
        0 => String::new(),
        _ => format!(" (shortest {:.3} s)", tally.shortest),
    };
    let _ = writeln!(
        s,
        "  on/off thrusters: {} pulses fired{shortest}; {} times an impulse below the minimum bit waited for the next period",
        tally.fired, tally.carried
    );
    let _ = writeln!(
        s,
        "  against the same flight throttled: fuel {:+.4e} kg ({:+.3} %: {:.9} against {:.9} kg), largest tracking error {:.3e} m against {:.3e} m",
        c.fuel_penalty(),
        c.fuel_penalty_percent(),
        c.fuel_used_total,
        c.throttled_fuel_used_total,
        c.max_tracking_error,
        c.throttled_max_tracking_error
    );
}

fn run_text(samples: usize, duration: f64, error: f64, summary: &[SimulatedSpacecraft]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "closed loop: {samples} samples over {duration:.1} s, largest tracking error {error:.3e} m",
    );
    for sc in summary {
        let _ = writeln!(
            s,
            "  {:<10}  before {:>14.9}  burnt {:>14.9}  after {:>14.9} kg{}",
            sc.name,
            sc.fuel_initial,
            sc.fuel_used,
            sc.fuel_final,
            sc.ran_dry_at
                .map(|t| format!("  RAN DRY at t = {t:.1} s"))
                .unwrap_or_default()
        );
    }
    let total: f64 = summary.iter().map(|s| s.fuel_used).sum();
    let _ = writeln!(s, "  total burnt {total:.9} kg");
    s
}

/// The closed-loop time series as CSV: one row per sample.
pub fn write_simulation_csv(
    result: &SimulationResult,
    out: &mut impl Write,
) -> std::io::Result<()> {
    let info = result.timeline.info();
    write_csv_header(info, out)?;
    write_csv_rows(&info.rotation_boundaries, result.timeline.samples(), out)
}

/// `pivot simulate --csv`: the plan flown in closed loop ([`simulate_streaming`]) with the CSV
/// of [`write_simulation_csv`] written as it goes, each rotation's rows as soon as it is flown;
/// no sample is kept after its rows are written.
pub fn stream_simulation_csv(
    plan: &ManeuverPlan,
    options: &SimulationOptions,
    on_rotation_done: &mut dyn FnMut(usize),
    out: &mut dyn Write,
) -> std::io::Result<StreamedRun> {
    let info = crate::sim::timeline::info_for(plan);
    write_csv_header(&info, out)?;
    let bounds = &info.rotation_boundaries;
    let mut rows = |samples: &[Sample]| write_csv_rows(bounds, samples, out);
    simulate_streaming(plan, options, on_rotation_done, &mut rows)
}

/// The CSV's first line: the columns of the point, then each spacecraft's.
fn write_csv_header(info: &TimelineInfo, out: &mut (impl Write + ?Sized)) -> std::io::Result<()> {
    let mut header = String::from(
        "t,rotation,phase,angle_turned_deg,rotation_point_x,rotation_point_y,rotation_point_z,rotation_point_vx,rotation_point_vy,rotation_point_vz",
    );
    for n in &info.spacecraft_names {
        for f in [
            "x", "y", "z", "vx", "vy", "vz", "thrust_x", "thrust_y", "thrust_z", "fuel", "dry",
        ] {
            let _ = write!(header, ",{}", csv_field(&format!("{n}_{f}")));
        }
    }
    writeln!(out, "{header}")
}

/// One CSV row per sample; `bounds` are the rotations' boundaries (a row's rotation).
fn write_csv_rows(
    bounds: &[f64],
    samples: &[Sample],
    out: &mut (impl Write + ?Sized),
) -> std::io::Result<()> {
    for s in samples {
        let k = bounds
            .partition_point(|b| *b <= s.t)
            .saturating_sub(1)
            .min(bounds.len().saturating_sub(2));
        let mut row = format!(
            "{},{},{},{},{},{},{},{},{},{}",
            s.t,
            k + 1,
            s.phase.label(),
            s.angle_turned.to_degrees(),
            s.rotation_point.x,
            s.rotation_point.y,
            s.rotation_point.z,
            s.rotation_point_velocity.x,
            s.rotation_point_velocity.y,
            s.rotation_point_velocity.z
        );
        for sc in &s.spacecraft {
            let _ = write!(
                row,
                ",{},{},{},{},{},{},{},{},{},{},{}",
                sc.position.x,
                sc.position.y,
                sc.position.z,
                sc.velocity.x,
                sc.velocity.y,
                sc.velocity.z,
                sc.thrust.x,
                sc.thrust.y,
                sc.thrust.z,
                sc.fuel,
                u8::from(sc.dry)
            );
        }
        writeln!(out, "{row}")?;
    }
    Ok(())
}

/// The closed-loop time series as one compact JSON object, written through `out` as it is
/// serialised (no JSON tree of the samples is built); keys in sorted order, as
/// `serde_json::Value`'s map printed them before.
pub fn write_simulation_json(
    result: &SimulationResult,
    out: &mut impl Write,
) -> serde_json::Result<()> {
    let info = result.timeline.info();
    let summary = result.summary();
    let report = SimulationJson {
        max_tracking_error: result.max_tracking_error,
        model: info.model,
        pulsed_thrust: result
            .pulse_cost
            .as_ref()
            .map(|c| pulsed_json(c, Some(&result.pulses))),
        ran_dry: DryRows(&result.dry),
        rotation_boundaries: &info.rotation_boundaries,
        samples: Samples(result.timeline.samples()),
        scene: &info.scene_name,
        spacecraft: summary
            .iter()
            .map(|c| SimulatedRow {
                fuel_final: c.fuel_final,
                fuel_initial: c.fuel_initial,
                fuel_used: c.fuel_used,
                name: &c.name,
                ran_dry_at: c.ran_dry_at,
            })
            .collect(),
        spacecraft_names: &info.spacecraft_names,
    };
    serde_json::to_writer(out, &report)
}

/// `pivot simulate --json`, its keys sorted.
#[derive(Serialize)]
struct SimulationJson<'a> {
    max_tracking_error: f64,
    model: Model,
    /// With on/off thrusters only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pulsed_thrust: Option<serde_json::Value>,
    ran_dry: DryRows<'a>,
    rotation_boundaries: &'a [f64],
    samples: Samples<'a>,
    scene: &'a str,
    spacecraft: Vec<SimulatedRow<'a>>,
    spacecraft_names: &'a [String],
}

/// What the pulses cost against the same flight throttled (JSON `pulsed_thrust`, its keys
/// sorted), with the pulses themselves where they were counted (`pivot simulate`; the Monte
/// Carlo gives the cost alone).
pub(crate) fn pulsed_json(c: &PulseCost, tally: Option<&PulseTally>) -> serde_json::Value {
    let mut v = serde_json::json!({
        "fuel_penalty": c.fuel_penalty(),
        "fuel_penalty_percent": c.fuel_penalty_percent(),
        "fuel_used_total": c.fuel_used_total,
        "max_tracking_error": c.max_tracking_error,
        "throttled_fuel_used_total": c.throttled_fuel_used_total,
        "throttled_max_tracking_error": c.throttled_max_tracking_error,
    });
    if let (Some(t), Some(o)) = (tally, v.as_object_mut()) {
        o.insert("impulses_carried".into(), t.carried.into());
        o.insert("pulses_fired".into(), t.fired.into());
        // Null before the first pulse.
        let shortest = (t.fired > 0).then_some(t.shortest);
        o.insert("shortest_pulse".into(), serde_json::json!(shortest));
    }
    v
}

/// A spacecraft's totals of a run, its keys sorted.
#[derive(Serialize)]
struct SimulatedRow<'a> {
    fuel_final: f64,
    fuel_initial: f64,
    fuel_used: f64,
    name: &'a str,
    ran_dry_at: Option<f64>,
}

/// The samples of a run, each serialised when it is written.
struct Samples<'a>(&'a [Sample]);

/// One sample, its keys sorted.
#[derive(Serialize)]
struct SampleRow<'a> {
    angle_turned: f64,
    phase: &'static str,
    rotation_point: [f64; 3],
    rotation_point_velocity: [f64; 3],
    spacecraft: Craft<'a>,
    t: f64,
}

/// The spacecraft of one sample.
struct Craft<'a>(&'a [SampleSpacecraft]);

/// One spacecraft of one sample, its keys sorted.
#[derive(Serialize)]
struct CraftRow {
    dry: bool,
    fuel: f64,
    position: [f64; 3],
    thrust: [f64; 3],
    velocity: [f64; 3],
}

fn arr(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl Serialize for Samples<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|x| SampleRow {
            angle_turned: x.angle_turned,
            phase: x.phase.label(),
            rotation_point: arr(&x.rotation_point),
            rotation_point_velocity: arr(&x.rotation_point_velocity),
            spacecraft: Craft(&x.spacecraft),
            t: x.t,
        }))
    }
}

impl Serialize for Craft<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|c| CraftRow {
            dry: c.dry,
            fuel: c.fuel,
            position: arr(&c.position),
            thrust: arr(&c.thrust),
            velocity: arr(&c.velocity),
        }))
    }
}
