//! Closed-loop simulation: PD tracking of the plan, saturation, fuel running out, faults.

// Index loops over the parallel per-spacecraft vectors of a plan read clearer than zips.
#![allow(clippy::needless_range_loop)]

mod common;

use std::path::Path;

use common::*;
use nalgebra::Vector3;
use pivot::scene::Scene;
use pivot::sim::closed_loop::{SimulationOptions, simulate};
use pivot::sim::engine::Integration;
use pivot::sim::model::*;
use pivot::sim::snapshot::Timeline;

fn options() -> SimulationOptions {
    SimulationOptions {
        integration: Integration {
            steps: 20_000,
            sample_every: 20,
        },
        tracking_kp: None,
        tracking_kd: None,
        control_period: None,
    }
}

#[test]
fn perfect_tracking_burns_what_eq16_predicts() {
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    let p = plan(
        &sc,
        &[quarter_turn_z(40000.0)],
        &PlanSettings {
            mu: 100.0,
            ..Default::default()
        },
    )
    .unwrap();
    let result = simulate(&p, &options(), &mut |_| {});
    assert!(result.dry.is_empty());
    assert!(
        result.max_tracking_error < 1e-6,
        "{}",
        result.max_tracking_error
    );
    for i in 0..4 {
        let planned = p.rotations[0].fuel_used[i];
        let flown = result.fuel_initial[i] - result.fuel_final[i];
        assert!(
            (flown / planned - 1.0).abs() < 1e-6,
            "SC{}: {flown} vs {planned}",
            i + 1
        );
    }
}

#[test]
fn an_unmodelled_fault_runs_a_tank_dry_and_stops_its_thrust() {
    // SC3 burns 3x what the planner assumes and has little more fuel than the plan needs.
    let mut sc = table1(TABLE1_MASSES, [1.0; 4]);
    let nominal = plan(&sc, &[quarter_turn_z(40000.0)], &PlanSettings::default()).unwrap();
    sc[2].fuel = 1.5 * nominal.rotations[0].fuel_used[2];
    sc[2].burn_rate = 3.0;
    let fixed = PlanSettings {
        rotation_point: RotationPointChoice::Fixed(nominal.rotations[0].rotation_point),
        ..Default::default()
    };
    let p = plan(&sc, &[quarter_turn_z(40000.0)], &fixed).unwrap();
    let result = simulate(&p, &options(), &mut |_| {});
    assert_eq!(result.dry.len(), 1);
    let event = &result.dry[0];
    assert_eq!(event.name, "SC3");
    assert!(event.t > 0.0 && event.t < 40000.0);
    // Fuel 3x as fast: runs out at half of what the plan would use... after the spin-up.
    assert!(
        event.t > p.rotations[0].profile.pulse_width * 0.4,
        "{}",
        event.t
    );
    let tl = &result.timeline;
    let after = tl.snapshot(event.t + 100.0);
    assert!(after.spacecraft[2].dry && after.spacecraft[2].fuel == 0.0);
    assert_eq!(after.spacecraft[2].thrust, Vector3::zeros());
    let end = tl.snapshot(40000.0);
    assert_eq!(end.spacecraft[2].fuel, 0.0);
    // It drifts off: far from where the formation puts it.
    let (reference, _, _) = pivot::sim::engine::rigid_reference(
        &p.rotations[0].rotation_point,
        &p.rotations[0].rotation.axis,
        &p.rotations[0].profile,
        &p.rotations[0].start_positions[2],
        40000.0,
    );
    assert!((end.spacecraft[2].position - reference).norm() > 10.0);
    // The others are fine.
    for i in [0, 1, 3] {
        assert!(!end.spacecraft[i].dry);
    }
    assert!(result.summary()[2].ran_dry_at.is_some());
}

#[test]
fn thrust_never_exceeds_its_limit() {
    // A thruster fault after planning: half the thrust the plan counted on, so the PD law asks for
    // more than tau and saturates.
    let s = Scene::load(Path::new("scenes/acc-dynamic-d.toml")).unwrap();
    let mut p = s.plan(&mut |_| {}).unwrap();
    for sc in &mut p.spacecraft {
        sc.max_thrust *= 0.3;
    }
    let result = simulate(&p, &s.simulation_options(), &mut |_| {});
    let mut saturated = 0;
    for sample in result.timeline.samples() {
        for (i, sc) in sample.spacecraft.iter().enumerate() {
            let limit = p.spacecraft[i].max_thrust;
            assert!(sc.thrust.norm() <= limit * (1.0 + 1e-12));
            if sc.thrust.norm() > limit * (1.0 - 1e-9) {
                saturated += 1;
            }
        }
    }
    assert!(saturated > 0);
    assert!(result.max_tracking_error > 0.0 || p.settings.model == Model::AccDynamic);
}

#[test]
fn the_dynamic_point_in_closed_loop_matches_its_plan() {
    for case in ["a", "c", "d"] {
        let s = Scene::load(Path::new(&format!("scenes/acc-dynamic-{case}.toml"))).unwrap();
        let p = s.plan(&mut |_| {}).unwrap();
        let result = simulate(&p, &s.simulation_options(), &mut |_| {});
        let planned: f64 = p.rotations[0].fuel_used.iter().sum();
        let flown: f64 = result.summary().iter().map(|x| x.fuel_used).sum();
        assert!(
            (flown / planned - 1.0).abs() < 1e-3,
            "case {case}: {flown} vs {planned}"
        );
        let end = result.timeline.snapshot(result.timeline.info().duration());
        assert!((end.rotation_point - p.rotations[0].rotation_point_final).norm() < 1e-3);
    }
}

#[test]
fn the_acc_fixed_model_ignores_centripetal_thrust_that_the_closed_loop_pays() {
    // docs/errata.md, item 25: eq. 8 counts the tangential pulses only; flying it costs more.
    let s = Scene::load(Path::new("scenes/acc-fixed-mu0.toml")).unwrap();
    let p = s.plan(&mut |_| {}).unwrap();
    let result = simulate(&p, &s.simulation_options(), &mut |_| {});
    let planned: f64 = p.rotations[0].fuel_used.iter().sum();
    let flown: f64 = result.summary().iter().map(|x| x.fuel_used).sum();
    assert!(flown > planned, "{flown} vs {planned}");
}

#[test]
fn a_sequence_is_flown_rotation_after_rotation() {
    let s = Scene::load(Path::new("scenes/jgcd-random-15-mu100.toml")).unwrap();
    let p = s.plan(&mut |_| {}).unwrap();
    let mut done = Vec::new();
    let opts = SimulationOptions {
        integration: Integration {
            steps: 2000,
            sample_every: 10,
        },
        ..options()
    };
    let result = simulate(&p, &opts, &mut |k| done.push(k));
    assert_eq!(done, (0..15).collect::<Vec<_>>());
    let planned: Vec<f64> = p.cumulative_fuel_used();
    for (i, sc) in result.summary().iter().enumerate() {
        assert!(
            (sc.fuel_used / planned[i] - 1.0).abs() < 1e-4,
            "{} vs {}",
            sc.fuel_used,
            planned[i]
        );
    }
    // Samples are in time order across rotations.
    let samples = result.timeline.samples();
    assert!(samples.windows(2).all(|w| w[0].t <= w[1].t));
}

/// A flight that hands its samples to a sink as they are taken keeps none in its outcomes and
/// hands on exactly the samples a kept flight holds, in order, the last of each rotation marked
/// Done: a tank that runs dry and a sequence of rotations included.
#[test]
fn a_streamed_flight_hands_on_the_samples_a_kept_flight_holds() {
    use pivot::sim::closed_loop::{FlightStart, fly_rotations, fly_rotations_into};
    use pivot::sim::engine::{Hooks, NoNoise, Sample};
    for file in ["fault-sc3-runs-dry.toml", "campaign-acc-planar.toml"] {
        let scene = Scene::load(&scene_path(file)).unwrap();
        let plan = scene.plan(&mut |_| {}).unwrap();
        let options = scene.simulation_options();
        let start = FlightStart::planned(&plan);
        let mut kept: Vec<(usize, Sample)> = Vec::new();
        let mut keep = |r: &pivot::sim::plan::RotationPlan,
                        out: pivot::sim::engine::RotationOutcome| {
            kept.extend(out.samples.into_iter().map(|s| (r.index, s)));
        };
        let end = fly_rotations::<NoNoise>(&plan, &options, &start, &Hooks::NONE, None, &mut keep);
        let mut streamed: Vec<(usize, Sample)> = Vec::new();
        let mut held = 0;
        let mut done = |_: &pivot::sim::plan::RotationPlan,
                        out: pivot::sim::engine::RotationOutcome| {
            held += out.samples.len();
        };
        let mut sink = |r: &pivot::sim::plan::RotationPlan, s: Sample| streamed.push((r.index, s));
        let hooks = (&Hooks::NONE, None::<&mut NoNoise>);
        let streamed_end =
            fly_rotations_into(&plan, &options, &start, hooks, &mut done, Some(&mut sink));
        assert_eq!(held, 0, "{file}");
        assert!(kept.len() > plan.rotations.len() * 100, "{file}");
        assert_eq!(streamed, kept, "{file}");
        assert_eq!(streamed_end, end, "{file}");
    }
}
