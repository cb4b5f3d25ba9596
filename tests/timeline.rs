//! The time-sampled result: snapshots of the plan and of simulations at any t.

// Index loops over the parallel per-spacecraft vectors of a plan read clearer than zips.
#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use nalgebra::Vector3;
use pivot::sim::closed_loop::{SimulationOptions, simulate};
use pivot::sim::engine::Integration;
use pivot::sim::model::*;
use pivot::sim::snapshot::{Phase, Timeline};
use pivot::sim::timeline::{PlanTimeline, plan_timeline};

fn table1_plan() -> pivot::sim::plan::ManeuverPlan {
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    let rotations = [
        quarter_turn_z(40000.0),
        Rotation::from_axis_angle(Vector3::new(1.0, 1.0, 0.0), 45.0, 30000.0).unwrap(),
    ];
    plan(
        &sc,
        &rotations,
        &PlanSettings {
            mu: 100.0,
            ..Default::default()
        },
    )
    .unwrap()
}

#[test]
fn the_plan_snapshot_starts_and_ends_where_the_plan_says() {
    let p = table1_plan();
    let tl = PlanTimeline::new(p.clone());
    let s0 = tl.snapshot(0.0);
    let r0 = &p.rotations[0];
    for i in 0..4 {
        assert!((s0.spacecraft[i].position - r0.start_positions[i]).norm() < 1e-12);
        assert_eq!(s0.spacecraft[i].fuel, 1.0);
    }
    assert_eq!(s0.phase, Phase::SpinUp);
    let t1 = r0.profile.duration;
    let mid = tl.snapshot(t1 * (1.0 - 1e-12));
    for i in 0..4 {
        assert!((mid.spacecraft[i].position - r0.end_positions[i]).norm() < 1e-6);
        assert!((mid.spacecraft[i].fuel - r0.fuel_final[i]).abs() < 1e-12);
    }
    assert!((mid.angle_turned - r0.rotation.angle).abs() < 1e-9);
    let end = tl.snapshot(tl.info().duration());
    let r1 = &p.rotations[1];
    assert_eq!(end.rotation_index, 1);
    assert_eq!(end.phase, Phase::Done);
    for i in 0..4 {
        assert!((end.spacecraft[i].position - r1.end_positions[i]).norm() < 1e-9);
        assert!((end.spacecraft[i].fuel - r1.fuel_final[i]).abs() < 1e-12);
        assert_eq!(end.spacecraft[i].thrust, Vector3::zeros());
    }
    assert!((end.axis - r1.rotation.axis.into_inner()).norm() < 1e-15);
    assert_eq!(tl.info().rotation_boundaries.len(), 3);
    // Clamped outside the maneuver.
    assert_eq!(tl.snapshot(-5.0).t, 0.0);
}

#[test]
fn phases_follow_the_bang_off_bang_profile() {
    let p = table1_plan();
    let tl = PlanTimeline::new(p.clone());
    let r = &p.rotations[0];
    let (tw, tf) = (r.profile.pulse_width, r.profile.duration);
    assert_eq!(tl.snapshot(0.5 * tw).phase, Phase::SpinUp);
    assert_eq!(tl.snapshot(0.5 * tf).phase, Phase::Coast);
    assert_eq!(tl.snapshot(tf - 0.5 * tw).phase, Phase::SpinDown);
    let spans = tl.phase_spans();
    assert_eq!(spans.len(), 6);
    assert_eq!(spans[0], (0.0, tw, Phase::SpinUp));
    // Coast: only the centripetal part (the thrust points at the axis).
    let s = tl.snapshot(0.5 * tf);
    for (i, sc) in s.spacecraft.iter().enumerate() {
        let rel = sc.position - r.rotation_point;
        let d = rel - s.axis * rel.dot(&s.axis);
        let cos = sc.thrust.dot(&(-d)) / (sc.thrust.norm() * d.norm());
        assert!((cos - 1.0).abs() < 1e-9, "SC{}", i + 1);
    }
}

#[test]
fn velocity_and_fuel_are_consistent_with_position() {
    let p = table1_plan();
    let tl = PlanTimeline::new(p);
    let mut last_fuel = [f64::INFINITY; 4];
    for k in 1..200 {
        let t = tl.info().duration() * k as f64 / 200.0;
        let h = 1e-3;
        let (a, b, s) = (tl.snapshot(t - h), tl.snapshot(t + h), tl.snapshot(t));
        for i in 0..4 {
            let numeric = (b.spacecraft[i].position - a.spacecraft[i].position) / (2.0 * h);
            assert!(
                (numeric - s.spacecraft[i].velocity).norm() < 1e-9,
                "t = {t}"
            );
            assert!(s.spacecraft[i].fuel <= last_fuel[i]);
            last_fuel[i] = s.spacecraft[i].fuel;
        }
    }
}

#[test]
fn a_simulation_snapshot_agrees_with_the_plan() {
    let p = table1_plan();
    let opts = SimulationOptions {
        integration: Integration {
            steps: 20_000,
            sample_every: 25,
        },
        tracking_kp: None,
        tracking_kd: None,
    };
    let sim = simulate(&p, &opts, &mut |_| {});
    let plan_tl = plan_timeline(p);
    for k in 0..=97 {
        let t = plan_tl.info().duration() * k as f64 / 97.0;
        let (a, b) = (plan_tl.snapshot(t), sim.timeline.snapshot(t));
        assert_eq!(a.rotation_index, b.rotation_index);
        assert_eq!(a.phase, b.phase, "t = {t}");
        for i in 0..4 {
            assert!(
                (a.spacecraft[i].position - b.spacecraft[i].position).norm() < 1e-3,
                "t = {t}"
            );
            assert!(
                (a.spacecraft[i].fuel - b.spacecraft[i].fuel).abs() < 1e-8,
                "t = {t}"
            );
        }
        assert!((a.rotation_point - b.rotation_point).norm() < 1e-9);
    }
}
