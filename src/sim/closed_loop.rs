//! Closed-loop simulation: every spacecraft tracks its planned trajectory with a PD law plus the
//! planned acceleration as feedforward, thrust saturated at tau_l, fuel by eq. 1 of the model's
//! paper, thrust stopping when the tank is empty. Faults: initial fuel and a burn-rate factor.

use nalgebra::Vector3;
use serde::Serialize;

use super::engine::pulses::flies_pulses;
use super::engine::{
    DryEvent, Dynamics, Hooks, Integration, NoNoise, NoiseSource, PdGains, PointMotion, PulseTally,
    RotationOutcome, RotationRun, Sample,
};
use super::model::Model;
use super::plan::{ManeuverPlan, RotationPlan, fuel_norm, point_gains};
use super::snapshot::TimelineInfo;
use super::timeline::plan::{SampledTimeline, info_for, segments_for};

/// Knobs of a closed-loop run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationOptions {
    pub integration: Integration,
    /// Gains per rotation duration (None: `PdGains::tracking`).
    pub tracking_kp: Option<f64>,
    pub tracking_kd: Option<f64>,
    /// The on/off thrusters' control period (s); None: every thruster throttles, as if none
    /// had a minimum impulse bit.
    pub control_period: Option<f64>,
}

/// The outcome of a closed-loop run.
pub struct SimulationResult {
    pub timeline: SampledTimeline,
    pub dry: Vec<DryEvent>,
    pub fuel_initial: Vec<f64>,
    pub fuel_final: Vec<f64>,
    /// Largest distance of a spacecraft from its reference over the run (m).
    pub max_tracking_error: f64,
    /// The pulses the on/off thrusters fired.
    pub pulses: PulseTally,
    /// With on/off thrusters, what their pulses cost against the same flight throttled.
    pub pulse_cost: Option<PulseCost>,
}

/// What on/off thrusters cost: a flight with their pulses against the same flight with every
/// thruster throttled (as the plan assumes).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PulseCost {
    pub fuel_used_total: f64,
    pub throttled_fuel_used_total: f64,
    /// Largest distance of a spacecraft from its reference (m), as each flight's report gives it.
    pub max_tracking_error: f64,
    pub throttled_max_tracking_error: f64,
}

impl PulseCost {
    /// The pulses' extra fuel (kg).
    pub fn fuel_penalty(&self) -> f64 {
        self.fuel_used_total - self.throttled_fuel_used_total
    }

    /// The extra fuel as a percentage of the throttled flight's (0 where that used none).
    pub fn fuel_penalty_percent(&self) -> f64 {
        match self.throttled_fuel_used_total > 0.0 {
            true => 100.0 * self.fuel_penalty() / self.throttled_fuel_used_total,
            false => 0.0,
        }
    }
}

/// The same options with every thruster throttled.
impl SimulationOptions {
    pub fn throttled(&self) -> Self {
        SimulationOptions {
            control_period: None,
            ..*self
        }
    }
}

/// What the pulses of a flight with the totals `summary` that strayed `max_tracking_error` m
/// cost: the plan flown again throttled, its samples measured and dropped. None where no
/// thruster is on or off, or the options throttle them all.
pub fn pulse_cost(
    plan: &ManeuverPlan,
    options: &SimulationOptions,
    (summary, max_tracking_error): (&[SimulatedSpacecraft], f64),
) -> Option<PulseCost> {
    if options.control_period.is_none() || !flies_pulses(&plan.spacecraft) {
        return None;
    }
    let throttled = options.throttled();
    let (end, error) = fly_sampled(plan, &throttled, &mut |_| {}, &mut |_| {});
    let burnt = plan
        .spacecraft
        .iter()
        .zip(&end.fuel)
        .map(|(s, f)| s.fuel - f);
    Some(PulseCost {
        fuel_used_total: summary.iter().map(|s| s.fuel_used).sum(),
        throttled_fuel_used_total: burnt.sum(),
        max_tracking_error,
        throttled_max_tracking_error: error,
    })
}

/// Per-spacecraft totals of a run, for reports.
#[derive(Clone, Debug, Serialize)]
pub struct SimulatedSpacecraft {
    pub name: String,
    pub fuel_initial: f64,
    pub fuel_used: f64,
    pub fuel_final: f64,
    pub ran_dry_at: Option<f64>,
}

impl SimulationResult {
    pub fn summary(&self) -> Vec<SimulatedSpacecraft> {
        use super::snapshot::Timeline;
        let names = &self.timeline.info().spacecraft_names;
        summarise(names, &self.fuel_initial, &self.fuel_final, &self.dry)
    }
}

/// Each spacecraft's fuel before and after a run, and when its tank ran dry.
fn summarise(
    names: &[String],
    fuel_initial: &[f64],
    fuel_final: &[f64],
    dry: &[DryEvent],
) -> Vec<SimulatedSpacecraft> {
    (0..fuel_final.len())
        .map(|i| SimulatedSpacecraft {
            name: names[i].clone(),
            fuel_initial: fuel_initial[i],
            fuel_used: fuel_initial[i] - fuel_final[i],
            fuel_final: fuel_final[i],
            ran_dry_at: dry.iter().find(|d| d.spacecraft == i).map(|d| d.t),
        })
        .collect()
}

/// Flies the plan in closed loop, rotation after rotation: each starts from the actual state the
/// last one left. The dynamic point reacts to the actual fuel (so to faults); a fixed point stays
/// where the plan put it.
pub fn simulate(
    plan: &ManeuverPlan,
    options: &SimulationOptions,
    on_rotation_done: &mut dyn FnMut(usize),
) -> SimulationResult {
    let mut samples: Vec<Sample> = Vec::new();
    let (end, max_err) = fly_sampled(plan, options, on_rotation_done, &mut |s| samples.push(s));
    SimulationResult {
        timeline: SampledTimeline::new(info_for(plan), segments_for(plan), samples),
        dry: end.dry,
        fuel_initial: plan.spacecraft.iter().map(|s| s.fuel).collect(),
        fuel_final: end.fuel,
        max_tracking_error: max_err,
        pulses: end.pulses,
        pulse_cost: None,
    }
}

/// A closed-loop run whose samples were handed on as it went and not kept.
pub struct StreamedRun {
    pub info: TimelineInfo,
    /// How many samples were handed on.
    pub samples: usize,
    pub dry: Vec<DryEvent>,
    pub fuel_initial: Vec<f64>,
    pub fuel_final: Vec<f64>,
    /// Largest distance of a spacecraft from its reference over the run (m).
    pub max_tracking_error: f64,
    /// The pulses the on/off thrusters fired.
    pub pulses: PulseTally,
    /// With on/off thrusters, what their pulses cost against the same flight throttled.
    pub pulse_cost: Option<PulseCost>,
}

impl StreamedRun {
    pub fn summary(&self) -> Vec<SimulatedSpacecraft> {
        let names = &self.info.spacecraft_names;
        summarise(names, &self.fuel_initial, &self.fuel_final, &self.dry)
    }
}

/// [`simulate`], handing each sample to `rows` as soon as it is taken (the samples [`simulate`]
/// would keep, in order) and keeping none: a flight holds one sample at a time, however long or
/// large. After the first error of `rows` nothing more is handed on, and the error is returned
/// when the run ends.
pub fn simulate_streaming(
    plan: &ManeuverPlan,
    options: &SimulationOptions,
    on_rotation_done: &mut dyn FnMut(usize),
    rows: &mut dyn FnMut(&[Sample]) -> std::io::Result<()>,
) -> std::io::Result<StreamedRun> {
    let (mut count, mut failed) = (0, None);
    let mut hand_on = |sample: Sample| {
        if failed.is_none() {
            count += 1;
            failed = rows(std::slice::from_ref(&sample)).err();
        }
    };
    let (end, max_err) = fly_sampled(plan, options, on_rotation_done, &mut hand_on);
    if let Some(e) = failed {
        return Err(e);
    }
    Ok(StreamedRun {
        info: info_for(plan),
        samples: count,
        dry: end.dry,
        fuel_initial: plan.spacecraft.iter().map(|s| s.fuel).collect(),
        fuel_final: end.fuel,
        max_tracking_error: max_err,
        pulses: end.pulses,
        pulse_cost: None,
    })
}

/// The flight of [`simulate`]: each sample goes to `each` as it is taken (a later rotation's
/// first sample, which repeats the last of the one before, is left out); the flight's end and
/// its largest tracking error come back.
fn fly_sampled(
    plan: &ManeuverPlan,
    options: &SimulationOptions,
    on_rotation_done: &mut dyn FnMut(usize),
    each: &mut dyn FnMut(Sample),
) -> (FlightEnd, f64) {
    let (mut max_err, mut any, mut rotation) = (0.0_f64, false, None);
    let mut sink = |r: &RotationPlan, sample: Sample| {
        let model = plan.settings.model;
        max_err = max_err.max(tracking_error(std::slice::from_ref(&sample), r, model));
        let first = rotation != Some(r.index);
        rotation = Some(r.index);
        if !(first && any) {
            any = true;
            each(sample);
        }
    };
    let start = FlightStart::planned(plan);
    let mut done = |r: &RotationPlan, _| on_rotation_done(r.index);
    // As planned, in the plan's environment.
    let hooks = Hooks {
        dynamics: Dynamics::of(&plan.settings.environment),
        ..Hooks::NONE
    };
    let end = fly_rotations_into(
        plan,
        options,
        &start,
        (&hooks, None::<&mut NoNoise>),
        &mut done,
        Some(&mut sink),
    );
    (end, max_err)
}

/// The true state a flight starts from.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightStart {
    pub positions: Vec<Vector3<f64>>,
    pub velocities: Vec<Vector3<f64>>,
    pub fuel: Vec<f64>,
}

impl FlightStart {
    /// The plan's formation at rest with its planned fuel.
    pub fn planned(plan: &ManeuverPlan) -> Self {
        FlightStart {
            positions: plan.spacecraft.iter().map(|s| s.position).collect(),
            velocities: vec![Vector3::zeros(); plan.spacecraft.len()],
            fuel: plan.spacecraft.iter().map(|s| s.fuel).collect(),
        }
    }
}

/// Where a flight ended, without samples.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightEnd {
    pub positions: Vec<Vector3<f64>>,
    /// The true velocities, so that a later flight can start from this one's end.
    pub velocities: Vec<Vector3<f64>>,
    pub fuel: Vec<f64>,
    pub dry: Vec<DryEvent>,
    /// Per spacecraft, its largest distance from its reference at any step (m).
    pub worst_tracking: Vec<f64>,
    /// The pulses the on/off thrusters fired.
    pub pulses: PulseTally,
}

/// Flies the plan from `start` with `hooks` (truth, dynamics) and navigation noise, handing
/// each rotation's outcome to `each` before the next starts from its end.
pub fn fly_rotations<N: NoiseSource>(
    plan: &ManeuverPlan,
    options: &SimulationOptions,
    start: &FlightStart,
    hooks: &Hooks,
    noise: Option<&mut N>,
    each: &mut dyn FnMut(&RotationPlan, RotationOutcome),
) -> FlightEnd {
    fly_rotations_into(plan, options, start, (hooks, noise), each, None)
}

/// Where a streamed flight's samples go, each with its rotation.
pub type SampleSink<'a> = dyn FnMut(&RotationPlan, Sample) + 'a;

/// [`fly_rotations`], handing each kept sample to `sink` with its rotation as it is taken
/// (`RotationRun::run_into`) instead of keeping it in the outcome.
pub fn fly_rotations_into<N: NoiseSource>(
    plan: &ManeuverPlan,
    options: &SimulationOptions,
    start: &FlightStart,
    (hooks, mut noise): (&Hooks, Option<&mut N>),
    each: &mut dyn FnMut(&RotationPlan, RotationOutcome),
    mut sink: Option<&mut SampleSink>,
) -> FlightEnd {
    let n = plan.spacecraft.len();
    let norm = fuel_norm(plan.settings.model);
    let (mut positions, mut velocities) = (start.positions.clone(), start.velocities.clone());
    let mut fuel = start.fuel.clone();
    let mut point_state: Option<(Vector3<f64>, Vector3<f64>)> = None;
    let (mut dry, mut worst) = (Vec::new(), vec![0.0_f64; n]);
    let mut pulses = PulseTally::none();
    for r in &plan.rotations {
        let tracking =
            PdGains::tracking_in(r.profile.duration, plan.settings.environment.largest_rate())
                .with(options.tracking_kp, options.tracking_kd);
        let (motion, point, point_velocity, template) =
            rotation_start(plan, r, &positions, point_state);
        let run = RotationRun {
            spacecraft: &plan.spacecraft,
            template: &template,
            positions: &positions,
            velocities: &velocities,
            fuel: &fuel,
            axis: r.rotation.axis,
            profile: r.profile,
            point,
            point_velocity,
            motion,
            norm,
            tracking: Some(tracking),
            integration: options.integration,
            t0: r.start_time,
            rotation_index: r.index,
            attitude: r.attitude,
            control_period: options.control_period,
            feedforward: plan.settings.environment,
        };
        let mut out = match sink.as_deref_mut() {
            Some(sink) => run.run_into(hooks, noise.as_deref_mut(), Some(&mut |x| sink(r, x))),
            None => run.run_with(hooks, noise.as_deref_mut()),
        };
        positions = std::mem::take(&mut out.positions);
        velocities = std::mem::take(&mut out.velocities);
        fuel = std::mem::take(&mut out.fuel);
        point_state = Some((out.point, out.point_velocity));
        dry.append(&mut out.dry);
        pulses.add(&out.pulses);
        worst
            .iter_mut()
            .zip(&out.worst_tracking)
            .for_each(|(w, &o)| *w = w.max(o));
        each(r, out);
    }
    FlightEnd {
        positions,
        velocities,
        fuel,
        dry,
        worst_tracking: worst,
        pulses,
    }
}

/// How rotation `r` moves its point, where the point starts and moves, and the template.
fn rotation_start(
    plan: &ManeuverPlan,
    r: &RotationPlan,
    positions: &[Vector3<f64>],
    point_state: Option<(Vector3<f64>, Vector3<f64>)>,
) -> (PointMotion, Vector3<f64>, Vector3<f64>, Vec<Vector3<f64>>) {
    match plan.settings.model {
        Model::AccDynamic => {
            let gains = point_gains(&plan.settings, r.profile.duration);
            let (p, v) = point_state.unwrap_or((r.rotation_point, Vector3::zeros()));
            // The template of a dynamic point starts where the spacecraft actually are.
            (PointMotion::Dynamic(gains), p, v, positions.to_vec())
        }
        _ => (
            PointMotion::Fixed,
            r.rotation_point,
            Vector3::zeros(),
            r.start_positions.clone(),
        ),
    }
}

/// Largest distance from the rigid reference of a fixed-point plan (dynamic: not defined, 0).
fn tracking_error(samples: &[Sample], r: &RotationPlan, model: Model) -> f64 {
    if model == Model::AccDynamic {
        return 0.0;
    }
    let mut worst = 0.0_f64;
    for s in samples {
        let local = s.t - r.start_time;
        for (i, sc) in s.spacecraft.iter().enumerate() {
            let (p, _, _) = super::engine::rigid_reference(
                &r.rotation_point,
                &r.rotation.axis,
                &r.profile,
                &r.start_positions[i],
                local,
            );
            worst = worst.max((sc.position - p).norm());
        }
    }
    worst
}

/// The maneuver's time line: the plan as planned, or (with options) its closed-loop flight.
pub fn maneuver_timeline(
    plan: ManeuverPlan,
    closed_loop: Option<&SimulationOptions>,
) -> Box<dyn super::snapshot::Timeline> {
    match closed_loop {
        Some(options) => Box::new(simulate(&plan, options, &mut |_| {}).timeline),
        None => super::timeline::plan::plan_timeline(plan),
    }
}
