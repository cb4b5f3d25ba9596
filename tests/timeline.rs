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
        control_period: None,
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

/// A shipped campaign scene, its result and the time line of `strategy`.
fn campaign(
    file: &str,
    strategy: pivot::sim::campaign::Strategy,
) -> (
    pivot::sim::campaign::StrategyRun,
    pivot::sim::timeline::CampaignTimeline,
) {
    let scene = pivot::scene::Scene::load(&scene_path(file)).unwrap();
    let result = scene.run_campaign(None, &|| {}).unwrap();
    let run = result
        .runs
        .into_iter()
        .find(|r| r.strategy == strategy)
        .unwrap();
    (run, scene.campaign_timeline(strategy, &|| {}).unwrap())
}

#[test]
fn a_campaign_time_line_flies_every_retarget_end_to_end() {
    use pivot::sim::campaign::Strategy;
    for file in ["campaign-acc-planar.toml", "campaign-low-fuel-sc3.toml"] {
        for strategy in [Strategy::Centroid, Strategy::MinFuel, Strategy::Equalised] {
            let (run, tl) = campaign(file, strategy);
            let turning: Vec<_> = run.retargets.iter().filter(|r| r.plan.is_some()).collect();
            let info = tl.info();
            assert_eq!(info.rotation_boundaries.len(), turning.len() + 1);
            assert_eq!(info.initial_fuel, run.fuel_initial);
            let slews: f64 = turning
                .iter()
                .map(|r| r.plan.as_ref().unwrap().profile.duration)
                .sum();
            assert!((info.duration() - slews).abs() <= 1e-9 * slews, "{file}");
            let numbers = tl.retarget_numbers();
            assert!(numbers.windows(2).all(|w| w[0] < w[1]));
            for (k, r) in turning.iter().enumerate() {
                let (t0, t1) = (info.rotation_boundaries[k], info.rotation_boundaries[k + 1]);
                let a = tl.snapshot(t0);
                let cs = a.campaign.as_ref().unwrap();
                assert_eq!((cs.retarget, cs.retargets), (numbers[k], run.completed()));
                assert_eq!(cs.strategy, strategy);
                assert_eq!(cs.target, r.target.into_inner());
                // The closed-form fuel at the retarget's end is the campaign's fuel after it.
                // (1 us before its end: at most 1e-8 kg burnt at the ACC tanks' 0.01 kg/s.)
                let b = tl.snapshot(t1 - 1e-6);
                let end = tl.snapshot(t1);
                for i in 0..4 {
                    let after = r.fuel_after[i];
                    let got = if k + 1 == turning.len() { &end } else { &b };
                    assert!(
                        (got.spacecraft[i].fuel - after).abs() < 1e-7 + 1e-9 * after,
                        "{file} {strategy} retarget {}: {} vs {after}",
                        numbers[k],
                        got.spacecraft[i].fuel
                    );
                    assert!((a.spacecraft[i].fuel - r.fuel_before[i]).abs() < 1e-12);
                }
                // Done, the boresight points at the target.
                let bs = end.campaign.as_ref().unwrap();
                if k + 1 == turning.len() {
                    assert!(bs.boresight.dot(&r.target) > 1.0 - 1e-9);
                }
            }
            let last = tl.snapshot(info.duration());
            for i in 0..4 {
                assert!((last.spacecraft[i].fuel - run.fuel_final[i]).abs() < 1e-9);
            }
        }
    }
}

#[test]
fn a_campaign_burns_fuel_retarget_after_retarget_down_to_the_reserve() {
    use pivot::sim::campaign::Strategy;
    let (run, tl) = campaign("campaign-low-fuel-sc3.toml", Strategy::Centroid);
    assert!(run.exhausted.is_some());
    let d = tl.info().duration();
    let mut prev = run.fuel_initial.clone();
    for k in 0..=4000 {
        let s = tl.snapshot(d * k as f64 / 4000.0);
        for i in 0..4 {
            let f = s.spacecraft[i].fuel;
            assert!(f <= prev[i] + 1e-15 && f >= 0.01 - 1e-9, "{k} {i}: {f}");
            prev[i] = f;
        }
        // Positions move on between retargets without a jump: the boresight is a unit vector.
        let cs = s.campaign.unwrap();
        assert!((cs.boresight.norm() - 1.0).abs() < 1e-9);
        assert_eq!(cs.reserve, 0.01);
    }
    // Where the campaign ended, the spacecraft that ran out sits near its reserve.
    let sc3 = run.exhausted.unwrap().spacecraft;
    assert!(prev[sc3] < 0.011, "{}", prev[sc3]);
}

#[test]
fn consecutive_retargets_join_where_the_one_before_left_the_formation() {
    use pivot::sim::campaign::Strategy;
    let (_, tl) = campaign("campaign-acc-planar.toml", Strategy::Equalised);
    let b = &tl.info().rotation_boundaries;
    for k in 1..b.len() - 1 {
        let before = tl.snapshot(b[k] - 1e-7);
        let at = tl.snapshot(b[k]);
        assert_eq!(at.rotation_index, k);
        for i in 0..4 {
            let d = (before.spacecraft[i].position - at.spacecraft[i].position).norm();
            assert!(d < 1e-3, "retarget {k}, spacecraft {i}: {d} m");
        }
    }
}

#[test]
fn the_strategy_drawn_is_the_one_asked_or_equalised_or_the_first_listed() {
    use pivot::sim::campaign::Strategy;
    use pivot::sim::timeline::campaign_strategy;
    let scene = pivot::scene::Scene::load(&scene_path("campaign-table1-150.toml")).unwrap();
    let mut spec = scene.campaign.unwrap();
    assert_eq!(campaign_strategy(&spec, None), Ok(Strategy::Equalised));
    assert_eq!(
        campaign_strategy(&spec, Some(Strategy::MinFuel)),
        Ok(Strategy::MinFuel)
    );
    spec.strategies = vec![Strategy::MinFuel, Strategy::Centroid];
    assert_eq!(campaign_strategy(&spec, None), Ok(Strategy::MinFuel));
    let e = campaign_strategy(&spec, Some(Strategy::Equalised)).unwrap_err();
    assert_eq!(
        e.to_string(),
        "allowed: a strategy the scene's [campaign] lists (min-fuel, centroid)"
    );
}

/// With `order = "optimised"` the visiting order is scored by the scene's strategies: the time
/// line of each strategy is the one `pivot campaign` flies (same retargets, same fuel at the end).
#[test]
fn an_optimised_order_is_the_one_pivot_campaign_flies() {
    use pivot::sim::campaign::{Order, Strategy};
    let text = std::fs::read_to_string(scene_path("campaign-acc-planar.toml"))
        .unwrap()
        .replace("repeat = true", "repeat = true\norder = \"optimised\"");
    let scene = pivot::scene::Scene::parse(&text, "optimised.toml").unwrap();
    assert_eq!(scene.campaign.as_ref().unwrap().order, Order::Optimised);
    let result = scene.run_campaign(None, &|| {}).unwrap();
    for strategy in [Strategy::Centroid, Strategy::Equalised] {
        let run = result.run(strategy).unwrap();
        let tl = scene.campaign_timeline(strategy, &|| {}).unwrap();
        let turning = run.retargets.iter().filter(|r| r.plan.is_some()).count();
        assert_eq!(tl.info().rotation_boundaries.len(), turning + 1);
        let end = tl.snapshot(tl.info().duration());
        for i in 0..4 {
            assert!((end.spacecraft[i].fuel - run.fuel_final[i]).abs() < 1e-9);
        }
        let first = tl.snapshot(0.0).campaign.unwrap();
        let k = run.retargets.iter().position(|r| r.plan.is_some()).unwrap();
        assert_eq!(first.target, run.retargets[k].target.into_inner());
    }
}
