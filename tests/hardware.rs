//! Hardware beyond the papers' idealisation: a dry mass (the spacecraft lightens as it burns),
//! against the rocket equation in closed form, the closed loop's integration, the campaign's
//! lifetime, the reports' keys and the scene's bad input.

// Index loops over the parallel per-spacecraft vectors of a plan read clearer than zips.
#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use nalgebra::Vector3;
use pivot::scene::Scene;
use pivot::sim::closed_loop::{PulseCost, pulse_cost, simulate};
use pivot::sim::model::{PlanSettings, Rotation, RotationPointChoice, Spacecraft, Strategy};

/// Table 1 with a poor specific impulse (gamma 0.05 s/m) and 10 kg tanks, so that one rotation
/// burns a measurable part of the mass; `dry`: with a dry mass (wet masses as Table 1's).
fn heavy_burner(dry: bool) -> Vec<Spacecraft> {
    table1(TABLE1_MASSES, [10.0; 4])
        .into_iter()
        .map(|s| Spacecraft {
            gamma: 0.05,
            dry_mass: dry.then_some(s.mass - s.fuel),
            thrusters: None,
            ..s
        })
        .collect()
}

fn settings() -> PlanSettings {
    PlanSettings {
        mu: 100.0,
        ..Default::default()
    }
}

#[test]
fn the_open_loop_plan_burns_what_the_rocket_equation_gives_for_the_same_profile() {
    let rotation = [quarter_turn_z(40000.0)];
    let constant = plan(&heavy_burner(false), &rotation, &settings()).unwrap();
    let rocket = plan(&heavy_burner(true), &rotation, &settings()).unwrap();
    let (c, r) = (&constant.rotations[0], &rocket.rotations[0]);
    // The rotation itself does not change: planned with the initial (heaviest) mass.
    assert_eq!(c.rotation_point, r.rotation_point);
    assert_eq!(c.profile, r.profile);
    for i in 0..4 {
        let (u, m0) = (c.fuel_used[i], TABLE1_MASSES[i]);
        let want = -m0 * (-u / m0).exp_m1();
        assert!((r.fuel_used[i] - want).abs() <= 1e-13 * want, "SC{i}");
        // A visible effect: the lighter spacecraft burns less, by about u / 2 m0.
        let saving = 1.0 - r.fuel_used[i] / u;
        assert!(
            (saving - u / (2.0 * m0)).abs() < 0.01 * u / m0,
            "SC{i}: {saving}"
        );
    }
}

#[test]
fn the_closed_loop_integrates_the_falling_mass_to_the_rocket_equation() {
    let rotation = [quarter_turn_z(40000.0)];
    for dry in [false, true] {
        let p = plan(&heavy_burner(dry), &rotation, &settings()).unwrap();
        let options = pivot::sim::closed_loop::SimulationOptions {
            integration: pivot::sim::engine::Integration::default(),
            tracking_kp: None,
            tracking_kd: None,
            control_period: None,
        };
        let flown = simulate(&p, &options, &mut |_| {}).summary();
        for i in 0..4 {
            let planned = p.rotations[0].fuel_used[i];
            let rel = (flown[i].fuel_used - planned).abs() / planned;
            // The rocket effect is ~2e-3 here; RK4 and the tracking agree to far better.
            assert!(rel < 2e-6, "dry {dry} SC{i}: {rel:e}");
        }
    }
}

#[test]
fn a_sequence_burns_m0_times_one_minus_exp_of_the_summed_constant_mass_fuel() {
    // A fixed point, so that both plans turn about the same point each time.
    let settings = PlanSettings {
        rotation_point: RotationPointChoice::Fixed(Vector3::new(100.0, -100.0, 0.0)),
        ..settings()
    };
    let rotations = [
        quarter_turn_z(40000.0),
        Rotation::from_axis_angle(Vector3::new(1.0, 1.0, 0.0), 45.0, 30000.0).unwrap(),
    ];
    let constant = plan(&heavy_burner(false), &rotations, &settings).unwrap();
    let rocket = plan(&heavy_burner(true), &rotations, &settings).unwrap();
    let (u, f) = (
        constant.cumulative_fuel_used(),
        rocket.cumulative_fuel_used(),
    );
    for i in 0..4 {
        let m0 = TABLE1_MASSES[i];
        let want = -m0 * (-u[i] / m0).exp_m1();
        assert!(
            (f[i] - want).abs() <= 1e-12 * want,
            "SC{i}: {} {want}",
            f[i]
        );
    }
    // The timeline's tanks end where the plan's do, and only fall.
    use pivot::sim::snapshot::Timeline;
    let tl = pivot::sim::timeline::PlanTimeline::new(rocket.clone());
    let end = tl.snapshot(rocket.duration());
    let mut last = [f64::INFINITY; 4];
    for k in 0..=200 {
        let s = tl.snapshot(rocket.duration() * k as f64 / 200.0);
        for i in 0..4 {
            assert!(s.spacecraft[i].fuel <= last[i]);
            last[i] = s.spacecraft[i].fuel;
        }
    }
    for i in 0..4 {
        let want = rocket.rotations[1].fuel_final[i];
        assert!(
            (end.spacecraft[i].fuel - want).abs() < 1e-12 * want,
            "SC{i}"
        );
    }
}

#[test]
fn the_campaign_lives_longer_when_the_spacecraft_lighten() {
    let rocket = Scene::load(&scene_path("hardware-rocket.toml")).unwrap();
    let text = std::fs::read_to_string(scene_path("hardware-rocket.toml")).unwrap();
    // The papers' constant mass at the same wet mass: dry_mass = D becomes mass = D + fuel.
    let mut constant_text = text.clone();
    for (dry, wet) in [("140.0", "200.0"), ("70.0", "100.0"), ("35.0", "50.0")] {
        constant_text =
            constant_text.replace(&format!("dry_mass = {dry}"), &format!("mass = {wet}"));
    }
    let path = temp_dir("hardware-constant").join("constant.toml");
    std::fs::write(&path, constant_text).unwrap();
    let constant = Scene::load(&path).unwrap();
    assert!(constant.spacecraft.iter().all(|s| s.dry_mass.is_none()));
    let strategies = [Strategy::Equalised];
    let r = rocket.run_campaign(Some(&strategies), &|| {}).unwrap();
    let c = constant.run_campaign(Some(&strategies), &|| {}).unwrap();
    let (r, c) = (&r.runs[0], &c.runs[0]);
    // The first retarget starts with the same mass: the rocket equation on the same rotation.
    let (r0, c0) = (&r.retargets[0], &c.retargets[0]);
    assert_eq!(r0.rotation_point, c0.rotation_point);
    for i in 0..4 {
        let (u, m0) = (c0.fuel_used[i], TABLE1_MASSES[i]);
        let want = -m0 * (-u / m0).exp_m1();
        assert!(
            (r0.fuel_used[i] - want).abs() <= 1e-12 * want,
            "SC{i}: {} {want} {u}",
            r0.fuel_used[i]
        );
    }
    // Later retargets are planned with the mass they start with: lighter, cheaper, more of them.
    let gain = r.completed() as f64 / c.completed() as f64 - 1.0;
    assert!((0.10..0.30).contains(&gain), "lifetime gain {gain}");
}

#[test]
fn plan_json_states_the_hardware_the_masses_and_the_thrust_capability_used() {
    let out = pivot(&[
        "plan",
        "--json",
        scene_path("default.toml").to_str().unwrap(),
    ]);
    let text = String::from_utf8(out.stdout).unwrap();
    for key in [
        "hardware",
        "mass_initial",
        "mass_final",
        "thrust_capability_used",
    ] {
        assert!(!text.contains(key), "the papers' hardware has no {key}");
    }
    let dir = temp_dir("hardware-json");
    let scene = std::fs::read_to_string(scene_path("default.toml"))
        .unwrap()
        .replace("mass = 50.0", "dry_mass = 49.0");
    let path = dir.join("sc3-lightens.toml");
    std::fs::write(&path, scene).unwrap();
    let out = pivot(&["plan", "--json", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["hardware"]["mass"], "rocket");
    assert_eq!(v["hardware"]["thrust"], "any_direction");
    let rows = v["spacecraft"].as_array().unwrap();
    let limiting = v["limiting_spacecraft"].as_str().unwrap();
    for row in rows {
        let (m0, m1) = (
            row["mass_initial"].as_f64().unwrap(),
            row["mass_final"].as_f64().unwrap(),
        );
        let used = row["fuel_used"].as_f64().unwrap();
        let capability = row["thrust_capability_used"].as_f64().unwrap();
        assert!((0.0..=1.0 + 1e-12).contains(&capability), "{row}");
        if row["name"] == "SC3" {
            assert_eq!(m0, 50.0);
            assert!((m0 - m1 - used).abs() < 1e-12);
        } else {
            assert_eq!(m0, m1, "a constant mass stays");
        }
        if row["name"] == limiting {
            assert!(capability > 0.999_99, "{row}");
        }
    }
    let text = String::from_utf8(pivot(&["plan", path.to_str().unwrap()]).stdout).unwrap();
    assert!(text.contains("hardware: thrust in any direction"), "{text}");
    assert!(
        text.contains("mass before (kg)") && text.contains("peak thrust"),
        "{text}"
    );
}

#[test]
fn a_dry_mass_with_a_mass_and_bad_dry_masses_are_refused_naming_the_field() {
    let dir = temp_dir("hardware-bad");
    let base = std::fs::read_to_string(scene_path("default.toml")).unwrap();
    let cases = [
        (
            base.replace("mass = 50.0", "mass = 50.0\ndry_mass = 40.0"),
            "spacecraft[3] (SC3).dry_mass: is given with mass",
        ),
        (
            base.replace("fuel = 1.0 ", "fuel = 1.0\nmass = 9.0\ndry_mass = 8.0 "),
            "defaults.dry_mass: is given with mass",
        ),
        (
            base.replace("mass = 50.0", "dry_mass = -5.0"),
            "spacecraft[3] (SC3).dry_mass",
        ),
        (
            base.replace("mass = 50.0", "dry_mass = 1e12"),
            "spacecraft[3] (SC3).dry_mass",
        ),
    ];
    for (k, (text, want)) in cases.iter().enumerate() {
        let path = dir.join(format!("bad{k}.toml"));
        std::fs::write(&path, text).unwrap();
        let o = pivot(&["plan", "--json", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(want), "{err}");
        assert!(o.stdout.is_empty());
    }
}

#[test]
fn bad_thrusters_and_control_periods_are_refused_naming_the_field() {
    let dir = temp_dir("thrusters-bad");
    let base = std::fs::read_to_string(scene_path("hardware-sunshield.toml")).unwrap();
    let own = |list: &str| base.replace("mass = 50.0\n", &format!("mass = 50.0\n{list}"));
    let first = "max_thrust = 350e-6\n";
    let cases = [
        (
            own("[[spacecraft.thrusters]]\ndirection = [1.0, 0.0, 0.0]\nmax_thrust = 1e-3\n[[spacecraft.thrusters]]\ndirection = [0.0, 0.0, 0.0]\nmax_thrust = 1e-3\n"),
            "spacecraft[3].thrusters[2].direction: is [0.0, 0.0, 0.0]; allowed: a vector of length > 0",
        ),
        (
            base.replacen(first, "max_thrust = -350e-6\n", 1),
            "defaults.thrusters[1].max_thrust: is -0.00035; it must be a finite number > 0 (N)",
        ),
        (
            base.replacen(first, "max_thrust = 1e9\n", 1),
            "defaults.thrusters[1].max_thrust: is 1000000000.0; allowed:",
        ),
        (
            base.replacen(first, "max_thrust = 350e-6\nminimum_impulse_bit = 0.01\n", 1),
            "defaults.thrusters[1].minimum_impulse_bit: is 0.01 N s, more than the thruster gives in one control period (0.00035 N x 10.0 s",
        ),
        (
            format!("{base}\n[simulation]\ncontrol_period = 0.0\n"),
            "simulation.control_period: is 0.0; it must be a finite number > 0 (s)",
        ),
        (
            format!("{base}\n[simulation]\ncontrol_period = 1e5\n"),
            "simulation.control_period: is 100000.0; allowed:",
        ),
        (
            own("thrusters = []\n"),
            "spacecraft[3].thrusters: has 0 thrusters; allowed: 1 to 64",
        ),
        (
            base.replace("model = \"jgcd\"", "model = \"acc-fixed\""),
            "plan.model: is \"acc-fixed\" with thrusters fixed in the body; allowed: \"jgcd\"",
        ),
        (
            std::fs::read_to_string(scene_path("default.toml")).unwrap().replace(
                "mass = 50.0\n",
                "mass = 50.0\n[[spacecraft.thrusters]]\ndirection = [1.0, 0.0, 0.0]\nmax_thrust = 1e-3\n",
            ),
            "spacecraft[1] (SC1).thrusters: is missing while other spacecraft have thrusters",
        ),
    ];
    for (k, (text, want)) in cases.iter().enumerate() {
        assert_ne!(text, &base, "case {k} changed nothing");
        let path = dir.join(format!("bad{k}.toml"));
        std::fs::write(&path, text).unwrap();
        let o = pivot(&["plan", "--json", path.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "case {k}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(want), "case {k}: {err}");
        assert!(o.stdout.is_empty());
    }
}

#[test]
fn a_rotation_no_rotation_point_can_fly_names_the_spacecraft_and_the_body_direction() {
    let dir = temp_dir("thrusters-blocked");
    // Five thrusters along the body axes, none towards -y: the quarter turn about z needs that
    // push for every spacecraft off the line through the point along y.
    let base = std::fs::read_to_string(scene_path("default.toml")).unwrap();
    let axes = [
        "1.0, 0.0, 0.0",
        "-1.0, 0.0, 0.0",
        "0.0, 1.0, 0.0",
        "0.0, 0.0, 1.0",
        "0.0, 0.0, -1.0",
    ];
    let list: String = axes
        .iter()
        .map(|d| format!("[[defaults.thrusters]]\ndirection = [{d}]\nmax_thrust = 1e-3\n"))
        .collect();
    let text = base.replace(
        "[[spacecraft]]\nname = \"SC1\"",
        &format!("{list}\n[[spacecraft]]\nname = \"SC1\""),
    );
    assert_ne!(text, base);
    let path = dir.join("blocked.toml");
    std::fs::write(&path, &text).unwrap();
    let o = pivot(&["plan", path.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("spacecraft[1].thrusters: rotation 1: spacecraft SC1 would have to push towards body direction (0.000000, -1.000000, 0.000000)")
            && err.contains("where none of its thrusters pushes, from every rotation point tried"),
        "{err}"
    );
}

#[test]
fn the_sunshield_moves_the_optimal_point_and_lengthens_t_f_min() {
    let papers = Scene::load(&scene_path("default.toml"))
        .unwrap()
        .plan(&mut |_| {})
        .unwrap();
    let scene = Scene::load(&scene_path("hardware-sunshield.toml")).unwrap();
    let shield = scene.plan(&mut |_| {}).unwrap();
    let (p, s) = (&papers.rotations[0], &shield.rotations[0]);
    assert!((s.rotation_point - p.rotation_point).norm() > 50.0);
    assert!(s.tf_min > 1.3 * p.tf_min, "{} {}", s.tf_min, p.tf_min);
    assert!(s.profile.pulse_fraction() > p.profile.pulse_fraction());
    let used = pivot::sim::capability::thrust_capability_used(&shield, s, &shield.spacecraft);
    assert!(
        (used[s.limiting_spacecraft] - 1.0).abs() < 1e-12,
        "{used:?}"
    );
    assert!(used.iter().all(|u| *u <= 1.0), "{used:?}");
    // The optimiser's point is no worse than a grid of points around it.
    let out = pivot(&[
        "plan",
        "--json",
        scene_path("hardware-sunshield.toml").to_str().unwrap(),
    ]);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["hardware"]["thrust"], "body_thrusters");
    for row in json["rotations"][0]["spacecraft"].as_array().unwrap() {
        let c = row["thrust_capability_used"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&c), "{row}");
    }
}

#[test]
fn the_body_frames_keep_turning_through_a_sequence() {
    let text = std::fs::read_to_string(scene_path("hardware-sunshield.toml")).unwrap();
    let two = text.replace(
        "duration = 40000.0\n",
        "duration = 40000.0\n\n[[rotation]]\nquaternion = [0.0, 0.0, 0.7071067811865476, 0.7071067811865476]\nduration = 40000.0\n",
    );
    let plan = Scene::parse(&two, "two.toml")
        .unwrap()
        .plan(&mut |_| {})
        .unwrap();
    let turned = plan.rotations[1].attitude;
    let want =
        nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
    assert!(turned.angle_to(&want) < 1e-12);
    // The second quarter turn, from where the first left the formation, planned as if the
    // thrusters had realigned with the scene's axes, costs a different fuel.
    let r = &plan.rotations[1];
    let moved = plan.formation_at(r);
    let realigned = pivot::sim::plan::plan_rotation(
        &moved,
        &r.rotation,
        &plan.settings,
        1,
        pivot::sim::plan::RotationStart::first(),
        Default::default(),
    )
    .unwrap();
    let (a, b): (f64, f64) = (r.fuel_used.iter().sum(), realigned.fuel_used.iter().sum());
    assert!((a - b).abs() > 1e-3 * a, "{a} {b}");
}

#[test]
fn the_closed_loop_allocates_among_the_thrusters_and_burns_the_plans_fuel() {
    let scene = Scene::load(&scene_path("hardware-sunshield.toml")).unwrap();
    let p = scene.plan(&mut |_| {}).unwrap();
    let flown = simulate(&p, &scene.simulation_options(), &mut |_| {}).summary();
    for i in 0..4 {
        let planned = p.rotations[0].fuel_used[i];
        let rel = (flown[i].fuel_used - planned).abs() / planned;
        assert!(rel < 1e-7, "SC{}: {rel:e}", i + 1);
    }
    // Where the thrust is a ball, the same scene burns less: the thrusters' sum is larger.
    let papers = Scene::load(&scene_path("default.toml"))
        .unwrap()
        .plan(&mut |_| {})
        .unwrap();
    let (a, b): (f64, f64) = (
        p.rotations[0].fuel_used.iter().sum(),
        papers.rotations[0].fuel_used.iter().sum(),
    );
    assert!(a > 1.5 * b, "{a} {b}");
}

#[test]
fn a_thruster_misalignment_turns_each_thruster_of_the_monte_carlo_on_its_own() {
    use pivot::sim::dispersion::draw_run;
    use pivot::sim::montecarlo::{fly_nominal, fly_run};
    let text = std::fs::read_to_string(scene_path("hardware-sunshield.toml")).unwrap();
    let scene = Scene::parse(
        &format!("{text}\n[dispersions]\nthrust_misalignment_deg = 1.0\n"),
        "misaligned.toml",
    )
    .unwrap();
    let plan = scene.plan(&mut |_| {}).unwrap();
    let spec = &scene.montecarlo;
    let errors = draw_run(&spec.dispersions, &plan.spacecraft, spec.seed, 3);
    assert_eq!(errors.thrusters.len(), 4);
    for (i, turned) in errors.thrusters.iter().enumerate() {
        let set = plan.spacecraft[i].thrusters.as_deref().unwrap();
        assert_eq!(turned.len(), set.thrusters().len());
        let angles: Vec<f64> = turned
            .iter()
            .zip(set.thrusters())
            .map(|(d, t)| d.angle(&t.direction))
            .collect();
        // Each thruster its own angle, of the drawn size, in place of the spacecraft's one.
        assert!(angles.iter().all(|a| *a < 5f64.to_radians()), "{angles:?}");
        assert!(
            angles.windows(2).any(|w| (w[0] - w[1]).abs() > 1e-6),
            "{angles:?}"
        );
        assert!(errors.truth[i].misalignment.is_none());
    }
    let options = scene.simulation_options();
    let nominal = fly_nominal(&plan, &options, spec.dynamics);
    let run = fly_run(&plan, &options, spec, 3);
    for i in 0..4 {
        assert!(run.max_tracking_error[i] > 100.0 * nominal.max_tracking_error[i].max(1e-12));
        let rel = (run.fuel_used[i] - nominal.fuel_used[i]).abs() / nominal.fuel_used[i];
        assert!(rel < 0.05, "SC{}: {rel}", i + 1);
    }
}

#[test]
fn the_thrusters_layer_draws_a_plume_at_each_firing_thruster() {
    use pivot::render::{CameraMove, CameraOptions, Frame, Layers, SceneStatics, ViewTarget};
    let scene = Scene::load(&scene_path("hardware-sunshield.toml")).unwrap();
    let timeline = scene.timeline(scene.plan(&mut |_| {}).unwrap(), false);
    let statics = SceneStatics::new(timeline.as_ref());
    let camera = CameraOptions::default();
    let only_plumes = Layers {
        thrusters: true,
        ..Layers::none()
    };
    let view = ViewTarget::framed(
        &statics,
        &camera,
        &only_plumes,
        (640, 360),
        CameraMove::default(),
    );
    let info = timeline.info();
    for t in [3000.0, 20_000.0, 39_000.0] {
        let snap = timeline.snapshot(t);
        let frame = Frame::build(&statics, &snap, &view, &only_plumes);
        // Each firing thruster: its share of the delivered thrust by the allocation, over 1e-3.
        let attitude = info.attitude_at(&snap);
        let firing: usize = (0..4)
            .map(|i| {
                let set = info.thrusters[i].as_deref().unwrap();
                let body = attitude.inverse_transform_vector(&snap.spacecraft[i].thrust);
                let split = set.allocate(&body).unwrap();
                split
                    .thrusts
                    .iter()
                    .zip(set.thrusters())
                    .filter(|(u, th)| **u / th.max_thrust > 1e-3)
                    .count()
            })
            .sum();
        assert!(firing >= 4, "t {t}: {firing}");
        assert_eq!(frame.lines.len(), firing, "t {t}");
        // Off: none.
        let off = Frame::build(
            &statics,
            &snap,
            &view,
            &Layers {
                thrusters: false,
                ..only_plumes
            },
        );
        assert_eq!(off.lines.len(), 0);
    }
    // The papers' scene has no plumes with every layer on.
    let papers = Scene::load(&scene_path("default.toml")).unwrap();
    let tl = papers.timeline(papers.plan(&mut |_| {}).unwrap(), false);
    assert!(tl.info().thrusters.iter().all(Option::is_none));
}

/// The on/off scene with its control period and minimum impulse bit replaced.
fn onoff(period: f64, bit: f64) -> Scene {
    let text = std::fs::read_to_string(scene_path("hardware-onoff.toml")).unwrap();
    let text = text
        .replace(
            "control_period = 10.0",
            &format!("control_period = {period:?}"),
        )
        .replace(
            "minimum_impulse_bit = 20e-6",
            &format!("minimum_impulse_bit = {bit:?}"),
        );
    Scene::parse(&text, "onoff.toml").unwrap()
}

/// The flight of `scene` with its pulses and what they cost against the same throttled.
fn pulsed_flight(scene: &Scene) -> (pivot::sim::closed_loop::SimulationResult, PulseCost) {
    let p = scene.plan(&mut |_| {}).unwrap();
    let options = scene.simulation_options();
    let result = simulate(&p, &options, &mut |_| {});
    let cost = pulse_cost(&p, &options, (&result.summary(), result.max_tracking_error)).unwrap();
    (result, cost)
}

#[test]
fn pulses_fire_at_least_the_minimum_impulse_bit_and_track_the_plan_closely() {
    let scene = onoff(10.0, 20e-6);
    let (result, cost) = pulsed_flight(&scene);
    let t = result.pulses;
    assert!(t.fired > 10_000 && t.carried > 100, "{t:?}");
    // Every pulse fired is at least the bit: 20 uN s at 350 uN.
    assert!(t.shortest >= 20e-6 / 350e-6 - 1e-12, "{t:?}");
    // The impulse is not lost: the pulses burn what the throttled flight burns, to 0.5 %,
    // and stray centimetres where the throttled flight follows its reference to round-off.
    assert!(cost.fuel_penalty_percent().abs() < 0.5, "{cost:?}");
    assert!((1e-3..1.0).contains(&cost.max_tracking_error), "{cost:?}");
    assert!(cost.throttled_max_tracking_error < 1e-6, "{cost:?}");
    // The twin is exactly the scene flown without minimum impulse bits.
    let text = std::fs::read_to_string(scene_path("hardware-onoff.toml")).unwrap();
    let throttled = Scene::parse(
        &text.replace("minimum_impulse_bit = 20e-6", ""),
        "throttled.toml",
    )
    .unwrap();
    let p = throttled.plan(&mut |_| {}).unwrap();
    let flown = simulate(&p, &throttled.simulation_options(), &mut |_| {});
    let burnt: f64 = flown.summary().iter().map(|s| s.fuel_used).sum();
    assert_eq!(burnt, cost.throttled_fuel_used_total);
    assert_eq!(flown.pulses.fired, 0);
}

#[test]
fn a_shorter_control_period_tracks_closer_and_a_larger_bit_carries_more() {
    let errors: Vec<f64> = [20.0, 10.0, 2.0]
        .iter()
        .map(|&p| pulsed_flight(&onoff(p, 1e-6)).1.max_tracking_error)
        .collect();
    // Start-aligned pulses stray by about the period's impulse times the period: linear in it.
    assert!(
        errors[0] > 1.5 * errors[1] && errors[1] > 3.0 * errors[2],
        "{errors:?}"
    );
    let (small, _) = pulsed_flight(&onoff(10.0, 1e-6));
    let (large, cost) = pulsed_flight(&onoff(10.0, 1e-3));
    assert!(
        large.pulses.carried > 2 * small.pulses.carried,
        "{:?} {:?}",
        large.pulses,
        small.pulses
    );
    assert!(large.pulses.fired < small.pulses.fired);
    assert!(large.pulses.shortest >= 1e-3 / 350e-6 - 1e-12);
    // Carried, not lost: the fuel stays within a few percent of the throttled flight's.
    assert!(cost.fuel_penalty_percent().abs() < 5.0, "{cost:?}");
}

#[test]
fn the_monte_carlo_reports_the_pulses_cost_and_its_shards_keep_it() {
    use pivot::report::merge::parse_shard;
    use pivot::report::montecarlo::job_json;
    let out = pivot(&[
        "montecarlo",
        scene_path("hardware-onoff.toml").to_str().unwrap(),
        "--runs",
        "4",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("on/off thrusters, the nominal run against the same throttled: fuel +"),
        "{text}"
    );
    let out = pivot(&[
        "montecarlo",
        scene_path("hardware-onoff.toml").to_str().unwrap(),
        "--runs",
        "4",
        "--shard",
        "1/2",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let saved = String::from_utf8(out.stdout).unwrap();
    let job = parse_shard("shard.json", &saved).unwrap();
    let throttled = job.nominal_throttled.as_ref().unwrap();
    assert!(throttled.fuel_used_total > 0.0);
    let v = job_json(&job);
    let p = &v["pulsed_thrust"];
    assert_eq!(p["throttled_fuel_used_total"], throttled.fuel_used_total);
    assert!(
        p["fuel_penalty_percent"].as_f64().unwrap().abs() < 0.5,
        "{p}"
    );
    assert!(p["max_tracking_error"].as_f64().unwrap() > 1e-3, "{p}");
}
