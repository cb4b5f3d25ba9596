//! Campaigns: each retarget is the planner's rotation, maps the boresight onto its target, and the
//! fuel, the exhaustion and the strategies' lifetimes are what the planner says.

mod common;

use common::{TABLE1_MASSES, plan, table1};
use nalgebra::{Rotation3, Unit, Vector3};
use pivot::sim::campaign::{
    CampaignError, CampaignResult, CampaignSpec, Order, Roll, Strategy, centroid, minimal_rotation,
    random_targets, run_campaign,
};
use pivot::sim::engine::Integration;
use pivot::sim::model::{Cost, PlanSettings, Rotation, RotationPointChoice, Spacecraft};
use pivot::sim::plan::{PlanError, plan_rotation};

fn unit(x: f64, y: f64, z: f64) -> Unit<Vector3<f64>> {
    Unit::new_normalize(Vector3::new(x, y, z))
}

/// The angle between two vectors, accurate near 0 (acos is not).
fn between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

fn equalising() -> PlanSettings {
    PlanSettings {
        mu: 100.0,
        cost: Cost::Entropy,
        ..PlanSettings::default()
    }
}

/// The plan settings a strategy means for formation `sc`, written out here on their own so the
/// tests compare the campaign against the planner, not against the campaign's own mapping.
fn strategy_settings(strategy: Strategy, sc: &[Spacecraft]) -> PlanSettings {
    let mut settings = equalising();
    match strategy {
        Strategy::MinFuel => settings.mu = 0.0,
        Strategy::Centroid => settings.rotation_point = RotationPointChoice::Fixed(centroid(sc)),
        _ => {}
    }
    settings
}

fn spec(targets: Vec<Unit<Vector3<f64>>>, reserve: f64, repeat: bool) -> CampaignSpec {
    CampaignSpec {
        boresight: unit(0.0, 0.0, 1.0),
        targets,
        slew_duration: 40000.0,
        reserve,
        repeat,
        order: Order::Given,
        roll: Roll::Minimal,
        strategies: vec![Strategy::Centroid, Strategy::MinFuel, Strategy::Equalised],
        dwell: 0.0,
    }
}

fn run(sc: &[Spacecraft], spec: &CampaignSpec) -> CampaignResult {
    run_campaign(sc, spec, &equalising(), Integration::default(), &|| {}).unwrap()
}

/// Table 1 with SC3 (the light, far one) short of fuel.
fn low_fuel() -> Vec<Spacecraft> {
    table1(TABLE1_MASSES, [0.02, 0.02, 0.004, 0.02])
}

#[test]
fn one_target_is_the_planners_rotation_to_the_last_digit() {
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    let s = spec(vec![unit(1.0, 0.0, 0.0)], 0.0, false);
    let out = run(&sc, &s);
    for r in &out.runs {
        let leg = &r.retargets[0];
        let (axis, angle) = (leg.axis.unwrap(), leg.angle);
        assert!((angle - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((axis.into_inner() - Vector3::y()).norm() < 1e-15);
        let settings = strategy_settings(r.strategy, &sc);
        let rotation = Rotation {
            axis,
            angle,
            duration: 40000.0,
        };
        let p = plan(&sc, &[rotation], &settings).unwrap();
        let want = &p.rotations[0];
        assert_eq!(leg.fuel_used, want.fuel_used, "{}", r.strategy);
        assert_eq!(leg.fuel_after, want.fuel_final, "{}", r.strategy);
        assert_eq!(leg.rotation_point, Some(want.rotation_point));
        assert_eq!(leg.plan.as_ref().unwrap().cost, want.cost);
        assert_eq!(r.exhausted, None);
    }
}

#[test]
fn every_retarget_maps_the_boresight_onto_its_target() {
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    let out = run(&sc, &spec(random_targets(40, 3), 0.0, false));
    for r in &out.runs {
        assert_eq!(r.completed(), 40, "{}", r.strategy);
        for leg in &r.retargets {
            let rot = Rotation3::from_axis_angle(&leg.axis.unwrap(), leg.angle);
            let mapped = rot * leg.boresight_before.into_inner();
            let err = mapped
                .cross(&leg.target)
                .norm()
                .atan2(mapped.dot(&leg.target));
            assert!(err < 1e-9, "{}: {err} rad", r.strategy);
            assert!(leg.boresight_after.angle(&leg.target) < 1e-9);
            // The formation turns rigidly: the boresight and the positions by the same rotation.
            let p = leg.plan.as_ref().unwrap();
            let (a, b) = (
                p.end_positions[0] - p.end_positions[1],
                p.start_positions[0] - p.start_positions[1],
            );
            assert!((a - rot * b).norm() < 1e-9 * b.norm());
        }
    }
}

#[test]
fn remaining_fuel_is_initial_less_the_recorded_burns() {
    let sc = low_fuel();
    let out = run(&sc, &spec(random_targets(20, 11), 0.001, true));
    for r in &out.runs {
        for (i, s) in sc.iter().enumerate() {
            let burnt: f64 = r.retargets.iter().map(|l| l.fuel_used[i]).sum();
            let want = s.fuel - burnt;
            assert!((r.fuel_final[i] - want).abs() < 1e-15, "{}", r.strategy);
            assert!(r.fuel_final[i] >= 0.001 - 1e-15, "reserve kept");
        }
        for w in r.retargets.windows(2) {
            assert_eq!(w[0].fuel_after, w[1].fuel_before);
        }
        assert!(
            r.exhausted.is_some(),
            "{}: repeat ends at a tank",
            r.strategy
        );
    }
}

/// The rotation the campaign could not do, planned at every point of a grid in its plane.
fn feasible_anywhere(sc: &[Spacecraft], reserve: f64, rotation: &Rotation) -> usize {
    let usable: Vec<Spacecraft> = sc
        .iter()
        .map(|s| Spacecraft {
            fuel: s.fuel - reserve,
            ..s.clone()
        })
        .collect();
    let (u, v) = pivot::sim::cost::plane_basis(&rotation.axis);
    let c = centroid(sc);
    let mut feasible = 0;
    for i in -40..=40 {
        for j in -40..=40 {
            let p = c + u * (25.0 * i as f64) + v * (25.0 * j as f64);
            let settings = PlanSettings {
                rotation_point: RotationPointChoice::Fixed(p),
                ..equalising()
            };
            match plan_rotation(
                &usable,
                rotation,
                &settings,
                0,
                pivot::sim::plan::RotationStart::first(),
                Integration::default(),
            ) {
                Ok(_) => feasible += 1,
                Err(PlanError::InsufficientFuel { .. } | PlanError::DurationTooShort { .. }) => {}
                Err(e) => panic!("{e}"),
            }
        }
    }
    feasible
}

#[test]
fn at_exhaustion_no_point_of_a_grid_can_do_the_next_retarget() {
    let sc = low_fuel();
    let reserve = 0.001;
    let s = spec(random_targets(20, 11), reserve, true);
    let out = run(&sc, &s);
    for r in &out.runs {
        let e = r.exhausted.as_ref().unwrap();
        assert_eq!(e.at_retarget, r.completed() + 1);
        // Rebuild the formation as the last retarget left it.
        let last = r.retargets.last().unwrap();
        let p = r
            .retargets
            .iter()
            .rev()
            .find_map(|l| l.plan.as_ref())
            .unwrap();
        let now: Vec<Spacecraft> = (0..sc.len())
            .map(|i| Spacecraft {
                position: p.end_positions[i],
                fuel: last.fuel_after[i],
                ..sc[i].clone()
            })
            .collect();
        let next = s.targets[r.completed() % s.targets.len()];
        let (axis, angle) = minimal_rotation(&last.boresight_after, &next).unwrap();
        let rotation = Rotation {
            axis,
            angle,
            duration: s.slew_duration,
        };
        if r.strategy == Strategy::Centroid {
            // The strategy's own point fails for the named spacecraft.
            let settings = PlanSettings {
                rotation_point: RotationPointChoice::Fixed(centroid(&now)),
                ..equalising()
            };
            let usable: Vec<Spacecraft> = now
                .iter()
                .map(|x| Spacecraft {
                    fuel: x.fuel - reserve,
                    ..x.clone()
                })
                .collect();
            match plan_rotation(
                &usable,
                &rotation,
                &settings,
                0,
                pivot::sim::plan::RotationStart::first(),
                Integration::default(),
            ) {
                Err(PlanError::InsufficientFuel { name, .. }) => assert_eq!(name, e.name),
                other => panic!("{other:?}"),
            }
        } else {
            assert_eq!(
                feasible_anywhere(&now, reserve, &rotation),
                0,
                "{}",
                r.strategy
            );
        }
    }
}

#[test]
fn equalised_outlives_centroid_when_one_tank_is_low() {
    let sc = low_fuel();
    let out = run(&sc, &spec(random_targets(30, 5), 0.0, true));
    let life = |s: Strategy| out.run(s).unwrap().completed();
    assert!(life(Strategy::Equalised) >= life(Strategy::Centroid));
    assert!(life(Strategy::Equalised) > 0);
    let equalised = out.run(Strategy::Equalised).unwrap();
    assert!(out.lifetime_gain_percent(equalised).unwrap() >= 0.0);
}

#[test]
fn same_seed_same_campaign_on_any_thread_count() {
    let sc = low_fuel();
    let mut s = spec(random_targets(25, 9), 0.0005, true);
    let on = |s: &CampaignSpec, threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let out = run(&sc, s);
            format!("{:?} {:?}", out.order, out.runs)
        })
    };
    let one = on(&s, 1);
    assert_eq!(one, on(&s, 4));
    // The optimised order (greedy, then the surrogate's moves confirmed by flights) too.
    s.order = Order::Optimised;
    s.repeat = false;
    assert_eq!(on(&s, 1), on(&s, 3));
    assert_eq!(random_targets(25, 9), random_targets(25, 9));
}

#[test]
fn the_boresight_itself_is_empty_and_its_antipode_a_half_turn() {
    let b = unit(0.3, -0.2, 0.9);
    assert!(minimal_rotation(&b, &b).is_none());
    let minus = Unit::new_unchecked(-b.into_inner());
    let (axis, angle) = minimal_rotation(&b, &minus).unwrap();
    assert_eq!(angle, std::f64::consts::PI);
    assert!(axis.dot(&b).abs() < 1e-15);
    let mapped = Rotation3::from_axis_angle(&axis, angle) * b.into_inner();
    assert!((mapped + b.into_inner()).norm() < 1e-12);
    // The least-aligned coordinate axis of (0.3, -0.2, 0.9) is y: the axis is b x e_y.
    let want = b.cross(&Vector3::y()).normalize();
    assert!((axis.into_inner() - want).norm() < 1e-15);
    // An empty retarget burns nothing and leaves the boresight.
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    let mut s = spec(vec![unit(0.0, 0.0, 1.0)], 0.0, false);
    s.boresight = unit(0.0, 0.0, 2.0);
    let out = run(&sc, &s);
    assert!(
        out.runs
            .iter()
            .all(|r| r.completed() == 1 && r.fuel_used_total() == 0.0)
    );
}

#[test]
fn what_a_campaign_cannot_do_is_refused() {
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    let go = |s: &CampaignSpec| {
        run_campaign(&sc, s, &equalising(), Integration::default(), &|| {}).unwrap_err()
    };
    let mut s = spec(vec![unit(1.0, 0.0, 0.0)], 0.0, false);
    s.strategies.push(Strategy::Dynamic);
    assert_eq!(go(&s), CampaignError::DynamicNotAvailable);
    s.strategies.pop();
    s.slew_duration = 100.0;
    match go(&s) {
        CampaignError::SlewTooShort {
            tf_min, duration, ..
        } => assert!(tf_min > duration),
        e => panic!("{e}"),
    }
}

/// The Table 1 formation (f = 1 kg) with `tail` appended: a `[[rotation]]` or a `[campaign]`.
fn table1_scene(label: &str, tail: &str) -> std::path::PathBuf {
    let text =
        std::fs::read_to_string(common::scene_path("jgcd-simulation-90deg-mu100.toml")).unwrap();
    let (head, plan) = text.split_once("[[rotation]]").unwrap();
    let plan = &plan[plan.find("[plan]").unwrap()..];
    let path = common::temp_dir("campaign").join(format!("{label}.toml"));
    std::fs::write(&path, format!("{head}{tail}\n{plan}")).unwrap();
    path
}

fn stdout_json(args: &[&str]) -> serde_json::Value {
    let out = common::pivot(args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn a_one_target_campaign_prints_what_pivot_plan_prints_of_its_rotation() {
    let plan = table1_scene(
        "plan",
        "[[rotation]]\naxis = [1.0, 0.0, 0.0]\nangle_deg = 90.0\nduration = 40000.0\n",
    );
    let camp = table1_scene(
        "one-target",
        "[campaign]\nboresight = [0.0, 0.0, 1.0]\ntargets = [[0.0, -1.0, 0.0]]\nslew_duration = 40000.0\nstrategies = [\"equalised\"]\n",
    );
    let p = stdout_json(&["plan", plan.to_str().unwrap(), "--json"]);
    let c = stdout_json(&["campaign", camp.to_str().unwrap(), "--json"]);
    let leg = &c["strategies"][0]["retargets"][0];
    let rot = &p["rotations"][0];
    let used: Vec<serde_json::Value> = (0..4)
        .map(|i| rot["spacecraft"][i]["fuel_used"].clone())
        .collect();
    assert_eq!(leg["fuel_used"], serde_json::Value::from(used));
    assert_eq!(leg["rotation_point"], rot["rotation_point"]);
    assert_eq!(leg["axis"], rot["axis"]);
    assert_eq!(leg["angle_deg"], rot["angle_deg"]);
    assert_eq!(
        c["strategies"][0]["fuel_used_total"],
        rot["fuel_used_total"]
    );
    // The campaign scene's own plan is its first pass: the same rotation.
    let own = stdout_json(&["plan", camp.to_str().unwrap(), "--json"]);
    assert_eq!(own["rotations"][0]["spacecraft"], rot["spacecraft"]);
}

#[test]
fn the_json_has_the_documented_keys_and_the_csv_one_row_per_strategy_retarget_spacecraft() {
    let dir = common::temp_dir("campaign-out");
    let csv = dir.join("legs.csv");
    let scene = common::scene_path("campaign-low-fuel-sc3.toml");
    let v = stdout_json(&[
        "campaign",
        scene.to_str().unwrap(),
        "--json",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let keys = |v: &serde_json::Value| {
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    assert_eq!(keys(&v), ["lifetime_gain_percent", "order", "strategies"]);
    assert_eq!(keys(&v["lifetime_gain_percent"]), ["equalised", "min-fuel"]);
    let mut rows = 0;
    for s in v["strategies"].as_array().unwrap() {
        assert_eq!(
            keys(s),
            [
                "exhausted",
                "fuel_remaining",
                "fuel_used_total",
                "retargets",
                "retargets_completed",
                "strategy"
            ]
        );
        let legs = s["retargets"].as_array().unwrap();
        assert_eq!(
            legs.len() as u64,
            s["retargets_completed"].as_u64().unwrap()
        );
        assert_eq!(
            keys(&legs[0]),
            [
                "angle_deg",
                "axis",
                "boresight_after",
                "dwell_fuel_used",
                "fuel_used",
                "roll_deg",
                "rotation_point",
                "start_time",
                "target"
            ]
        );
        assert_eq!(
            s["exhausted"]["at_retarget"].as_u64().unwrap(),
            legs.len() as u64 + 1
        );
        rows += legs.len() * 4;
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), rows + 1);
    assert!(text.starts_with("strategy,retarget,target_index,spacecraft,"));
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(left.len(), 1, "no temporary file may remain");
    // The text table: one row per strategy, the gain of equalised over centroid.
    let out = common::pivot(&[
        "campaign",
        scene.to_str().unwrap(),
        "--strategy",
        "centroid",
        "--strategy",
        "equalised",
    ]);
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(
        table
            .lines()
            .any(|l| l.starts_with("equalised ") && l.contains('%'))
    );
    assert!(!table.contains("min-fuel"));
    let words: Vec<&str> = table.split_whitespace().collect();
    assert!(
        !words
            .iter()
            .any(|w| w.contains("NaN") || w.trim_start_matches(['+', '-']) == "inf")
    );
}

#[test]
fn a_bad_strategy_flag_and_a_scene_without_campaign_exit_2() {
    let scene = common::scene_path("campaign-low-fuel-sc3.toml");
    let out = common::pivot(&["campaign", scene.to_str().unwrap(), "--strategy", "dynamic"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--strategy dynamic"));
    let plain = common::scene_path("default.toml");
    let out = common::pivot(&["campaign", plain.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("campaign") && err.contains("default.toml") && err.lines().count() == 1);
}

#[test]
fn on_the_shipped_low_fuel_scene_equalised_outlives_centroid() {
    let scene =
        pivot::scene::Scene::load(&common::scene_path("campaign-low-fuel-sc3.toml")).unwrap();
    let out = scene.run_campaign(None, &|| {}).unwrap();
    let life = |s: Strategy| out.run(s).unwrap().completed();
    assert!(life(Strategy::Equalised) >= life(Strategy::Centroid));
    // Every run ends at a tank, SC3's for the centroid (it is the far, low one).
    let centroid = out.run(Strategy::Centroid).unwrap();
    assert_eq!(centroid.exhausted.as_ref().unwrap().name, "SC3");
    for r in &out.runs {
        for f in &r.fuel_final {
            assert!(
                *f >= 0.01 - 1e-12,
                "{}: {f} kg is below the reserve",
                r.strategy
            );
        }
    }
}

#[test]
fn the_optimal_roll_never_has_a_higher_j_per_retarget_than_the_minimal_one() {
    let sc = table1(TABLE1_MASSES, [1.0, 1.0, 0.2, 1.0]);
    let mut s = spec(random_targets(15, 21), 0.0, false);
    s.roll = Roll::Optimal;
    let out = run(&sc, &s);
    let mut rolled = 0;
    for r in &out.runs {
        assert_eq!(r.completed(), 15, "{}", r.strategy);
        let mut now = sc.clone();
        for leg in &r.retargets {
            let p = leg.plan.as_ref().unwrap();
            // The boresight lands on the target whatever the roll.
            let rot = Rotation3::from_axis_angle(&leg.axis.unwrap(), leg.angle);
            let mapped = rot * leg.boresight_before.into_inner();
            assert!(between(&mapped, &leg.target) < 1e-9);
            // psi = 0 from the same state: the minimal rotation, planned as the campaign plans it.
            let (axis, angle) = minimal_rotation(&leg.boresight_before, &leg.target).unwrap();
            let settings = strategy_settings(r.strategy, &now);
            let minimal = Rotation {
                axis,
                angle,
                duration: s.slew_duration,
            };
            let m = plan_rotation(
                &now,
                &minimal,
                &settings,
                0,
                pivot::sim::plan::RotationStart::first(),
                Integration::default(),
            )
            .unwrap();
            assert!(
                p.cost <= m.cost,
                "{}: J {} > {} of the minimal roll",
                r.strategy,
                p.cost,
                m.cost
            );
            rolled += usize::from(leg.roll != 0.0);
            for (i, x) in now.iter_mut().enumerate() {
                x.position = p.end_positions[i];
                x.fuel = leg.fuel_after[i];
            }
        }
    }
    assert!(rolled > 0, "some retarget takes a roll other than 0");
}

#[test]
fn the_optimised_order_never_scores_worse_than_the_given_one() {
    for (fuel, repeat, seed) in [
        ([0.02, 0.02, 0.004, 0.02], true, 5),
        ([1.0; 4], false, 8),
        ([1.0; 4], false, 13),
        ([0.05, 0.05, 0.01, 0.05], true, 21),
        ([0.3, 1.0, 0.1, 1.0], false, 34),
    ] {
        let sc = table1(TABLE1_MASSES, fuel);
        let mut s = spec(random_targets(12, seed), 0.0, repeat);
        let given = run(&sc, &s);
        s.order = Order::Optimised;
        let optimised = run(&sc, &s);
        let mut order = optimised.order.clone();
        order.sort();
        assert_eq!(
            order,
            (0..12).collect::<Vec<_>>(),
            "a permutation of the targets"
        );
        // Scored on the equalised campaign: more retargets, then less fuel.
        let pick = |c: &CampaignResult| {
            let r = c.run(Strategy::Equalised).unwrap();
            (r.completed(), r.fuel_used_total())
        };
        let (a, b) = (pick(&optimised), pick(&given));
        assert!(
            a.0 > b.0 || (a.0 == b.0 && a.1 <= b.1),
            "{a:?} against {b:?}"
        );
        for r in &optimised.runs {
            for (k, leg) in r.retargets.iter().enumerate() {
                assert_eq!(leg.target_index, optimised.order[k % 12]);
            }
        }
    }
}

/// The optimum of J on the shipped low-fuel scene lies on the boundary t_f,min = t_f at some
/// retargets, where J's rho and the plan's round differently: the optimiser's point must still be
/// one the plan accepts, so no retarget falls back, and at the state where one used to (the
/// equalised campaign's retarget 309) the optimal point's J is below every fallback point's.
#[test]
fn the_optimisers_point_is_feasible_where_its_optimum_is_on_the_boundary() {
    let scene =
        pivot::scene::Scene::load(&common::scene_path("campaign-low-fuel-sc3.toml")).unwrap();
    let out = scene.run_campaign(None, &|| {}).unwrap();
    let mut boundary = 0;
    for r in &out.runs {
        let fallbacks = r.retargets.iter().filter(|l| l.fallback).count();
        assert_eq!(
            fallbacks, 0,
            "{}: retargets at a fallback point",
            r.strategy
        );
        for leg in &r.retargets {
            let p = leg.plan.as_ref().unwrap();
            // t_f,min's closed form and the root case K decides by agree to ~1e-12.
            assert!(
                p.tf_min <= p.rotation.duration * (1.0 + 1e-9),
                "{}",
                r.strategy
            );
            boundary += usize::from(p.tf_min > p.rotation.duration * (1.0 - 1e-9));
            assert!(leg.fuel_after.iter().all(|&f| f >= 0.01), "{}", r.strategy);
        }
    }
    assert!(
        boundary > 0,
        "some optimum lies on the boundary t_f,min = t_f"
    );
    let equalised = out.run(Strategy::Equalised).unwrap();
    let leg = &equalised.retargets[308];
    let usable: Vec<Spacecraft> = scene
        .spacecraft
        .iter()
        .enumerate()
        .map(|(i, s)| Spacecraft {
            position: equalised.retargets[307]
                .plan
                .as_ref()
                .unwrap()
                .end_positions[i],
            fuel: leg.fuel_before[i] - 0.01,
            ..s.clone()
        })
        .collect();
    let rotation = leg.plan.as_ref().unwrap().rotation.clone();
    let at = |settings: &PlanSettings| {
        plan_rotation(
            &usable,
            &rotation,
            settings,
            0,
            pivot::sim::plan::RotationStart::first(),
            Integration::default(),
        )
    };
    let optimal = at(&scene.plan).unwrap();
    let fixed = |p: Vector3<f64>| PlanSettings {
        rotation_point: RotationPointChoice::Fixed(p),
        ..scene.plan.clone()
    };
    let mu0 = at(&PlanSettings {
        mu: 0.0,
        ..scene.plan.clone()
    })
    .unwrap();
    for p in [centroid(&usable), mu0.rotation_point] {
        assert!(optimal.cost <= at(&fixed(p)).unwrap().cost);
    }
}

/// Near a half turn every member of the roll family turns by almost pi, where reading a rotation
/// matrix back as an axis and angle lost the angle (NaN, then NaN positions and fuel): each
/// rolled retarget stays finite and lands on its target.
#[test]
fn the_optimal_roll_is_finite_next_to_a_half_turn() {
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    let tilt = 1e-7;
    let targets = vec![
        unit(tilt, 0.0, -1.0),
        unit(0.0, tilt, 1.0),
        unit(-tilt, tilt, -1.0),
        unit(tilt, -tilt, 1.0),
    ];
    let mut s = spec(targets, 0.0, false);
    s.roll = Roll::Optimal;
    let out = run(&sc, &s);
    for r in &out.runs {
        assert_eq!(r.completed(), 4, "{}", r.strategy);
        for leg in &r.retargets {
            assert!(leg.angle.is_finite() && leg.angle > 3.0, "{}", leg.angle);
            assert!(leg.fuel_after.iter().all(|f| f.is_finite()));
            assert!(between(&leg.boresight_after, &leg.target) < 1e-9);
        }
    }
}
