//! Plans in orbit: the free-space closed forms where the orbit vanishes, the circle as an
//! ellipse of zero eccentricity, the quadrature against the closed forms, the holding against
//! the Clohessy-Wiltshire force, the feedforward flown open loop in CW dynamics, and the
//! refusal of a formation that its thrust cannot hold.

#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use pivot::sim::cost::PlanarFormation;
use pivot::sim::engine::FuelNorm;
use pivot::sim::model::{PlanSettings, RotationPointChoice};
use pivot::sim::orbit::{Environment, Hold, MU_EARTH, Orbit, mean_motion_of_radius};
use pivot::sim::orbit_plan::OrbitRotation;
use pivot::sim::plan::ManeuverPlan;

const GEO: f64 = 42_164_000.0;

fn settings(environment: Environment, mu: f64) -> PlanSettings {
    PlanSettings {
        mu,
        environment,
        ..Default::default()
    }
}

fn hill(n: f64) -> Environment {
    Environment {
        orbit: Some(Orbit::Circular { mean_motion: n }),
        hold: Hold::Lvlh,
    }
}

fn table1_plan(environment: Environment, mu: f64, duration: f64) -> ManeuverPlan {
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    plan(&sc, &[quarter_turn_z(duration)], &settings(environment, mu)).unwrap()
}

/// `rotation` of `sc` in `environment` from t = 0, the body frames the scene's.
fn orbit_of<'a>(
    sc: &'a [pivot::sim::model::Spacecraft],
    formation: &'a PlanarFormation,
    environment: Environment,
    rotation: &pivot::sim::model::Rotation,
) -> OrbitRotation<'a> {
    OrbitRotation::of(
        sc,
        formation,
        environment,
        UnitQuaternion::identity(),
        rotation,
        0.0,
        FuelNorm::AxialRadialTransverse,
    )
    .unwrap()
}

/// Every number two plans of the same formation report.
fn same_plans(a: &ManeuverPlan, b: &ManeuverPlan) {
    for (x, y) in a.rotations.iter().zip(&b.rotations) {
        assert_eq!(x.rotation_point, y.rotation_point);
        assert_eq!(x.profile, y.profile);
        assert_eq!(x.fuel_used, y.fuel_used);
        assert_eq!((x.tf_min, x.tf4, x.cost), (y.tf_min, y.tf4, y.cost));
        assert_eq!(x.in_orbit, y.in_orbit);
    }
}

#[test]
fn a_circular_orbit_of_zero_mean_motion_plans_as_free_space() {
    let free = table1_plan(Environment::FREE, 100.0, 40000.0);
    let still = table1_plan(hill(0.0), 100.0, 40000.0);
    same_plans(&free, &still);
    assert!(still.rotations[0].in_orbit.is_none());
}

#[test]
fn an_ellipse_of_zero_eccentricity_plans_as_the_circle() {
    let circle = table1_plan(hill(mean_motion_of_radius(GEO)), 100.0, 60000.0);
    let ellipse = Environment {
        orbit: Some(Orbit::Elliptic {
            semi_major_axis: GEO,
            eccentricity: 0.0,
            true_anomaly: 0.0,
        }),
        hold: Hold::Lvlh,
    };
    same_plans(&circle, &table1_plan(ellipse, 100.0, 60000.0));
}

/// The orbit rotation of Table 1 about a given point, its plan-plane coordinates and profile.
fn table1_in(environment: Environment, point: Vector3<f64>, c: f64) -> (Vec<f64>, f64) {
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    let rotation = quarter_turn_z(40000.0);
    let formation = PlanarFormation::new(&sc, &rotation.axis);
    let o = orbit_of(&sc, &formation, environment, &rotation);
    let uv = formation.coordinates(&point);
    let fuel = o.constant_mass_fuel(uv, &o.profile_of(c));
    (fuel, o.pulse_fraction(uv, &mut Default::default()).unwrap())
}

#[test]
fn a_faint_orbit_gives_the_closed_forms_fuel_by_quadrature() {
    // n = 1e-17 rad/s: the orbit's largest term (Coriolis, 2 n v) is ~1e-13 of the maneuver's
    // force, far below the 1e-9 asked of the quadrature, so eq. 16's closed form is the answer.
    let free = table1_plan(Environment::FREE, 100.0, 40000.0);
    let r = &free.rotations[0];
    let c = r.profile.pulse_fraction();
    let (fuel, c_orbit) = table1_in(hill(1e-17), r.rotation_point, c);
    for i in 0..4 {
        let rel = (fuel[i] - r.fuel_used[i]).abs() / r.fuel_used[i];
        assert!(
            rel < 1e-9,
            "SC{}: {:e} against {:e} ({rel:e})",
            i + 1,
            fuel[i],
            r.fuel_used[i]
        );
    }
    // The pulse fraction from the sampled peak of the force against the root of eq. 12.
    assert!((c_orbit - c).abs() < 1e-9 * c, "{c_orbit} against {c}");
}

#[test]
fn holding_in_a_circular_orbit_costs_the_clohessy_wiltshire_force() {
    let n = mean_motion_of_radius(GEO);
    let p = table1_plan(hill(n), 100.0, 60000.0);
    let r = &p.rotations[0];
    let o = r.in_orbit.as_ref().unwrap();
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    for i in 0..4 {
        for (positions, held) in [
            (&r.start_positions, &o.holding_fuel_per_day_before),
            (&r.end_positions, &o.holding_fuel_per_day_after),
        ] {
            // At rest in the orbit frame: T = -M (3 n^2 x, 0, -n^2 z), in the axial, radial and
            // transverse components about the axis through the point (eq. 1's norm).
            let x = positions[i];
            let force = -sc[i].mass * Vector3::new(3.0 * n * n * x.x, 0.0, -n * n * x.z);
            let d = x - r.rotation_point;
            let (e_r, e_t) = (d.normalize(), Vector3::z().cross(&d.normalize()));
            let norm = force.z.abs() + force.dot(&e_r).abs() + force.dot(&e_t).abs();
            let want = sc[i].gamma * norm * 86_400.0;
            assert!(
                (held[i] - want).abs() <= 1e-12 * want.max(1e-30),
                "SC{}: {} against {want}",
                i + 1,
                held[i]
            );
        }
    }
    // SC2 starts on the along-track axis, a natural relative orbit: holding it there is free.
    assert_eq!(o.holding_fuel_per_day_before[1], 0.0);
}

#[test]
fn the_feedforward_flown_open_loop_in_cw_dynamics_stays_on_the_planned_path() {
    let n = mean_motion_of_radius(GEO);
    let env = hill(n);
    let p = table1_plan(env, 100.0, 60000.0);
    let r = &p.rotations[0];
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    let formation = PlanarFormation::new(&sc, &r.rotation.axis);
    let o = orbit_of(&sc, &formation, env, &r.rotation);
    let uv = formation.coordinates(&r.rotation_point);
    let profile = r.profile;
    let size = 707.0;
    // RK4 of r'' = F / M + CW(r, v), the steps meeting the profile's two switches.
    let (tw, tf) = (profile.pulse_width, profile.duration);
    let phases = [(0.0, tw), (tw, tf - tw), (tf - tw, tf)];
    let mut worst: f64 = 0.0;
    for i in 0..4 {
        let (mut x, mut v) = (sc[i].position, Vector3::zeros());
        let m = sc[i].mass;
        for &(a, b) in &phases {
            let steps = 4000;
            let h = (b - a) / steps as f64;
            // The force of the phase being integrated, also at its end.
            let f = |t: f64| o.planned_force(uv, &profile, i, t.clamp(a + 1e-9 * h, b - 1e-9 * h));
            let acc = |t: f64, x: &Vector3<f64>, v: &Vector3<f64>| {
                f(t) / m + env.natural_acceleration(t, x, v)
            };
            for k in 0..steps {
                let t = a + k as f64 * h;
                let (k1x, k1v) = (v, acc(t, &x, &v));
                let (k2x, k2v) = (
                    v + 0.5 * h * k1v,
                    acc(t + 0.5 * h, &(x + 0.5 * h * k1x), &(v + 0.5 * h * k1v)),
                );
                let (k3x, k3v) = (
                    v + 0.5 * h * k2v,
                    acc(t + 0.5 * h, &(x + 0.5 * h * k2x), &(v + 0.5 * h * k2v)),
                );
                let (k4x, k4v) = (v + h * k3v, acc(t + h, &(x + h * k3x), &(v + h * k3v)));
                x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
                v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
                let planned = r.rotation_point
                    + Rotation3::from_axis_angle(&r.rotation.axis, profile.angle_at(t + h))
                        * (sc[i].position - r.rotation_point);
                worst = worst.max((x - planned).norm());
            }
        }
        assert!((x - r.end_positions[i]).norm() < 1e-6 * size, "SC{}", i + 1);
    }
    assert!(worst < 1e-6 * size, "{worst} m off the path");
    eprintln!("largest distance from the planned path: {worst:e} m");
}

#[test]
fn the_orbit_moves_the_optimum_and_the_plan_reports_it() {
    let p = table1_plan(hill(mean_motion_of_radius(GEO)), 0.0, 60000.0);
    let r = &p.rotations[0];
    let o = r.in_orbit.as_ref().unwrap();
    let shift = o.point_shift(&r.rotation_point).unwrap();
    assert!(shift > 1.0, "{shift} m");
    // At mu = 0, J is the sum of squared fuel: no point the optimiser was given does better.
    let j = r.cost;
    if let Some(free) = o.free_space_point_cost {
        assert!(j <= free, "{j} against the free-space point's {free}");
    }
    let given = settings(hill(mean_motion_of_radius(GEO)), 0.0);
    for offset in [Vector3::new(5.0, 0.0, 0.0), Vector3::new(0.0, -5.0, 0.0)] {
        let at = PlanSettings {
            rotation_point: RotationPointChoice::Fixed(r.rotation_point + offset),
            ..given.clone()
        };
        if let Ok(q) = plan(
            &table1(TABLE1_MASSES, [1.0; 4]),
            &[quarter_turn_z(60000.0)],
            &at,
        ) {
            assert!(q.rotations[0].cost >= j * (1.0 - 1e-9), "{offset}");
        }
    }
}

#[test]
fn a_formation_its_thrust_cannot_hold_in_leo_is_refused_with_one_line() {
    let out = pivot(&[
        "plan",
        scene_path("orbit-leo-refused.toml").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("SC3") && err.contains("1.400e-5"), "{err}");
    // 3 n^2 x at x = 500 m in a 6778 km orbit.
    let n = (MU_EARTH / 6_778_137.0_f64.powi(3)).sqrt();
    let needed = format!("{:.3e}", 3.0 * n * n * 500.0);
    assert!(err.contains(&needed), "{err} should name {needed}");
}

#[test]
fn a_campaign_s_dwell_burns_the_holding_and_shortens_the_lifetime() {
    use pivot::sim::campaign::{CampaignSpec, Order, Roll, Strategy, run_campaign};
    use pivot::sim::engine::Integration;
    let unit = |x: f64, y: f64, z: f64| nalgebra::Unit::new_normalize(Vector3::new(x, y, z));
    let sc: Vec<_> = table1(TABLE1_MASSES, [0.06; 4]);
    let spec = |dwell: f64| CampaignSpec {
        boresight: unit(0.0, 0.0, 1.0),
        targets: vec![unit(0.0, 0.6, 0.8), unit(0.0, 0.0, 1.0)],
        slew_duration: 60000.0,
        reserve: 0.01,
        repeat: true,
        order: Order::Given,
        roll: Roll::Minimal,
        strategies: vec![Strategy::MinFuel],
        dwell,
    };
    let settings = settings(hill(mean_motion_of_radius(GEO)), 100.0);
    let run = |dwell: f64| {
        run_campaign(&sc, &spec(dwell), &settings, Integration::default(), &|| {}).unwrap()
    };
    let (still, observing) = (run(0.0), run(43_200.0));
    let (a, b) = (&still.runs[0], &observing.runs[0]);
    assert!(
        b.completed() < a.completed(),
        "{} against {}",
        b.completed(),
        a.completed()
    );
    // Half a day held where the first slew left the formation: half of the plan's holding per
    // day after it (a circle held in the orbit frame holds at a constant force).
    let first = &b.retargets[0];
    let held = &first
        .plan
        .as_ref()
        .unwrap()
        .in_orbit
        .as_ref()
        .unwrap()
        .holding_fuel_per_day_after;
    for i in 0..4 {
        let want = 0.5 * held[i];
        assert!(
            (first.dwell_fuel_used[i] - want).abs() <= 1e-12 * want.max(1e-30),
            "SC{}",
            i + 1
        );
        let slew = first.plan.as_ref().unwrap().fuel_used[i];
        assert!((first.fuel_used[i] - slew - first.dwell_fuel_used[i]).abs() < 1e-15);
    }
    assert_eq!(b.retargets[1].start_time, 60000.0 + 43_200.0);
}

#[test]
fn the_closed_loop_flies_the_plan_in_its_orbit_to_round_off() {
    use pivot::scene::Scene;
    use pivot::sim::closed_loop::simulate;
    for file in ["orbit-geo.toml", "orbit-heo-apogee.toml"] {
        let scene = Scene::load(&scene_path(file)).unwrap();
        let plan = scene.plan(&mut |_| {}).unwrap();
        let flown = simulate(&plan, &scene.simulation_options(), &mut |_| {});
        // The feedforward is the plan's thrust law and the dynamics the same relative gravity:
        // the PD loop has nothing to correct.
        assert!(
            flown.max_tracking_error < 1e-9,
            "{file}: {} m",
            flown.max_tracking_error
        );
        for (i, s) in flown.summary().iter().enumerate() {
            let planned = plan.rotations[0].fuel_used[i];
            assert!(
                (s.fuel_used - planned).abs() < 1e-7 * planned,
                "{file} SC{}",
                i + 1
            );
        }
    }
}

#[test]
fn body_thrusters_in_a_faint_orbit_burn_what_their_exact_allocation_burns_in_free_space() {
    use pivot::sim::thruster_set::ThrusterSet;
    use std::sync::Arc;
    // Ten thrusters of 350 uN around a sunshield (none pushes straight along +-x or +-z).
    let set = Arc::new(ThrusterSet::new(sunshield()));
    let sc: Vec<_> = table1(TABLE1_MASSES, [1.0; 4])
        .into_iter()
        .map(|s| pivot::sim::model::Spacecraft {
            thrusters: Some(set.clone()),
            ..s
        })
        .collect();
    let rotation = [quarter_turn_z(40000.0)];
    let free = plan(&sc, &rotation, &settings(Environment::FREE, 100.0)).unwrap();
    let r = &free.rotations[0];
    let formation = PlanarFormation::new(&sc, &r.rotation.axis);
    let o = orbit_of(&sc, &formation, hill(1e-17), &r.rotation);
    let uv = formation.coordinates(&r.rotation_point);
    // The quadrature of the least summed thrust at every node against the piecewise closed form
    // of the free-space allocation (exact along each ray), for the same profile.
    let fuel = o.constant_mass_fuel(uv, &r.profile);
    for i in 0..4 {
        let rel = (fuel[i] - r.fuel_used[i]).abs() / r.fuel_used[i];
        assert!(
            rel < 1e-9,
            "SC{}: {:e} against {:e}",
            i + 1,
            fuel[i],
            r.fuel_used[i]
        );
    }
    // And the thrusters' t_f,min: the peak over the profile against the faces' closed form.
    let c = o.pulse_fraction(uv, &mut Default::default()).unwrap();
    let want = r.profile.pulse_fraction();
    assert!((c - want).abs() < 1e-9 * want, "{c} against {want}");
}

/// GEO for Table 1 and an e = 0.81 orbit near apogee held inertially, with the durations they
/// fly: the shipped scenes'.
fn geo_and_heo() -> [(&'static str, Environment, f64); 2] {
    ["orbit-geo.toml", "orbit-heo-apogee.toml"].map(|file| {
        let scene = pivot::scene::Scene::load(&scene_path(file)).unwrap();
        (file, scene.environment, scene.rotations[0].duration)
    })
}

#[test]
fn the_fuel_split_at_its_kinks_matches_a_fine_independent_quadrature() {
    // The axial-radial-transverse norm has a kink wherever a component of the force changes
    // sign, which the orbit's terms make happen inside a phase; the planner splits there. Here
    // the same fuel from the planned force alone, by two-point Gauss-Legendre on 100 000 panels
    // per phase (never at a phase's ends, where the acceleration steps; a kink costs it about
    // (h / T)^2 = 1e-10).
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    // About the orbit normal, and about a tilted axis (a campaign's retarget): 50 degrees.
    let tilted = Vector3::new(0.6247, 0.6247, -0.4685).normalize();
    let q = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(tilted), 0.8763);
    let turns = |duration| {
        [
            quarter_turn_z(duration),
            pivot::sim::model::Rotation::from_quaternion(q.coords.into(), duration).unwrap(),
        ]
    };
    for (name, environment, duration) in geo_and_heo() {
        for rotation in turns(duration) {
            let formation = PlanarFormation::new(&sc, &rotation.axis);
            let o = orbit_of(&sc, &formation, environment, &rotation);
            let uv = [-40.0, -60.0];
            let c = o.pulse_fraction(uv, &mut Default::default()).unwrap();
            let profile = o.profile_of(c);
            let fuel = o.constant_mass_fuel(uv, &profile);
            let point = formation.point(uv);
            let z = rotation.axis.into_inner();
            for i in 0..4 {
                let rate = |t: f64| {
                    let f = o.planned_force(uv, &profile, i, t);
                    let turn = Rotation3::from_axis_angle(&rotation.axis, profile.angle_at(t));
                    let d = turn * (sc[i].position - point);
                    let d = d - z * d.dot(&z);
                    let (radial, transverse) = (f.dot(&d), f.dot(&z.cross(&d)));
                    f.dot(&z).abs() + (radial.abs() + transverse.abs()) / d.norm()
                };
                let panels = 100_000;
                let gauss = |a: f64, b: f64| {
                    let h = (b - a) / panels as f64;
                    let x = 0.5 * h / 3f64.sqrt();
                    let sum: f64 = (0..panels)
                        .map(|k| {
                            let mid = a + (k as f64 + 0.5) * h;
                            rate(mid - x) + rate(mid + x)
                        })
                        .sum();
                    0.5 * h * sum
                };
                let (tw, tf) = (profile.pulse_width, profile.duration);
                let want = sc[i].gamma * (gauss(0.0, tw) + gauss(tw, tf - tw) + gauss(tf - tw, tf));
                let rel = (fuel[i] - want).abs() / want;
                assert!(
                    rel < 1e-9,
                    "{name} SC{}: {:e} against {want:e}",
                    i + 1,
                    fuel[i]
                );
            }
        }
    }
}

#[test]
fn the_pulse_fraction_started_from_a_neighbour_s_is_the_one_found_from_scratch() {
    // J's minimiser asks at points near each other and starts each pulse fraction from the
    // last point's (and the least peak over c from the last least): the start must not change
    // the answer, feasible or not, on either side of the boundary t_f = t_f,min.
    use pivot::sim::orbit_plan::Near;
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    let formation = PlanarFormation::new(&sc, &Vector3::z_axis());
    for (name, environment, duration) in geo_and_heo() {
        let rotation = quarter_turn_z(duration);
        let o = orbit_of(&sc, &formation, environment, &rotation);
        let (mut flown, mut refused, mut worst) = (0, 0, 0.0_f64);
        for k in 0..80 {
            // A spiral of points out to 320 m from the centre of inverse fuel mass.
            let (r, a) = (4.0 * k as f64, 2.399_963 * k as f64);
            let uv = [r * a.cos(), r * a.sin()];
            let mut near = Near::default();
            for step in [8.0, 1.0, 0.01] {
                o.pulse_fraction([uv[0] + step, uv[1] - 0.5 * step], &mut near);
            }
            let warm = o.pulse_fraction(uv, &mut near);
            let cold = o.pulse_fraction(uv, &mut Near::default());
            match (warm, cold) {
                (Some(w), Some(c)) => {
                    worst = worst.max((w - c).abs() / c);
                    flown += 1;
                }
                (None, None) => refused += 1,
                _ => panic!("{name} at {uv:?}: {warm:?} started near, {cold:?} from scratch"),
            }
        }
        // Roots agree to their own tolerance (measured: 6e-14), a double root's c (the least
        // peak's) to the least's, sqrt(eps) of c.
        assert!(worst < 1e-7, "{name}: {worst:e}");
        assert!(
            flown > 10 && refused > 10,
            "{name}: {flown} flown, {refused} refused"
        );
    }
}

#[test]
fn a_day_s_holding_near_perigee_matches_a_fine_independent_quadrature() {
    // Holding Table 1 still for a day in the e = 0.81 orbit, inertially, from near apogee:
    // the perigee pass and the kinks of the 1-norm, against two-point Gauss-Legendre on
    // 1 600 000 panels (a kink costs it (h / T)^2: 400 000 leave 1.4e-9) of the relative
    // gravity the environment states.
    use pivot::sim::orbit_plan::{DAY, Held};
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    let formation = PlanarFormation::new(&sc, &Vector3::z_axis());
    let (_, heo, duration) = geo_and_heo()[1];
    let o = orbit_of(&sc, &formation, heo, &quarter_turn_z(duration));
    let positions: Vec<_> = sc.iter().map(|s| s.position).collect();
    let point = formation.point([-40.0, -60.0]);
    let held = Held {
        positions: &positions,
        angle: 0.0,
        point,
    };
    let fuel = o.holding_fuel_per_day(&held, 0.0);
    // SC1 and SC3: the nearest and the farthest from the point.
    for i in [0, 2] {
        let r = positions[i];
        let mut d = r - point;
        d.z = 0.0;
        let rate = |t: f64| {
            let f = -sc[i].mass * heo.natural_acceleration(t, &r, &Vector3::zeros());
            let (radial, transverse) = (f.dot(&d), f.dot(&Vector3::z().cross(&d)));
            f.z.abs() + (radial.abs() + transverse.abs()) / d.norm()
        };
        let panels = 1_600_000;
        let h = DAY / panels as f64;
        let x = 0.5 * h / 3f64.sqrt();
        let sum: f64 = (0..panels)
            .map(|k| {
                let mid = (k as f64 + 0.5) * h;
                rate(mid - x) + rate(mid + x)
            })
            .sum();
        let want = sc[i].gamma * 0.5 * h * sum;
        let rel = (fuel[i] - want).abs() / want;
        assert!(rel < 1e-9, "SC{}: {:e} against {want:e}", i + 1, fuel[i]);
    }
}

#[test]
fn geo_s_least_on_the_boundary_is_below_every_point_around_it_that_flies() {
    // GEO's optimum lies on the boundary t_f = t_f,min: the least peak over c is 1 there (the
    // double root), and J rises from the boundary with an infinite slope, so the planner
    // searches along the boundary rather than press a simplex against it. Every point of a
    // grid over +-24 m about the answer that flies has a J no lower (to J's round-off).
    use pivot::sim::orbit_plan::Near;
    let (_, geo, duration) = geo_and_heo()[0];
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    let rotation = quarter_turn_z(duration);
    let p = plan(&sc, std::slice::from_ref(&rotation), &settings(geo, 100.0)).unwrap();
    let r = &p.rotations[0];
    assert_eq!(r.root_case, pivot::sim::profile::RootCase::Double);
    let formation = PlanarFormation::new(&sc, &Vector3::z_axis());
    let o = orbit_of(&sc, &formation, geo, &rotation);
    let best = formation.coordinates(&r.rotation_point);
    let j = |uv: [f64; 2]| {
        o.cost(
            uv,
            pivot::sim::model::Cost::Entropy,
            100.0,
            &mut Near::default(),
        )
    };
    assert!(
        (j(best) - r.cost).abs() <= 1e-13 * r.cost.abs(),
        "{} {}",
        j(best),
        r.cost
    );
    let (mut flown, mut refused) = (0, 0);
    for a in -6..=6 {
        for b in -6..=6 {
            let (du, dv) = (4.0 * a as f64, 4.0 * b as f64);
            let value = j([best[0] + du, best[1] + dv]);
            if value.is_finite() {
                assert!(
                    value >= r.cost - 1e-13 * r.cost.abs(),
                    "({du}, {dv}): {value} < {}",
                    r.cost
                );
                flown += 1;
            } else {
                refused += 1;
            }
        }
    }
    // The boundary runs through the grid: about half of it cannot fly.
    assert!(
        flown > 40 && refused > 40,
        "{flown} flown, {refused} refused"
    );
}

#[test]
fn whether_a_point_flies_does_not_depend_on_the_points_asked_before_it() {
    // A pulse fraction started from a far point's least over c (one where c = 1/2 was least,
    // say) can fall into another least of the peak; a point that cannot fly is then searched
    // again from scratch, as the plan's own timing searches it.
    use pivot::sim::orbit_plan::Near;
    let (_, geo, duration) = geo_and_heo()[0];
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    let rotation = quarter_turn_z(duration);
    let formation = PlanarFormation::new(&sc, &Vector3::z_axis());
    let o = orbit_of(&sc, &formation, geo, &rotation);
    let j =
        |uv: [f64; 2], near: &mut Near| o.cost(uv, pivot::sim::model::Cost::Entropy, 100.0, near);
    // Past the boundary, far out, then a point on it: the plan's optimum.
    let p = plan(&sc, std::slice::from_ref(&rotation), &settings(geo, 100.0)).unwrap();
    let (far, on) = (
        [-200.28, -63.14],
        formation.coordinates(&p.rotations[0].rotation_point),
    );
    let fresh = j(on, &mut Near::default());
    assert!(fresh.is_finite());
    let mut near = Near::default();
    for uv in [[0.0, 0.0], [-93.47, -29.47], far] {
        j(uv, &mut near);
    }
    assert!(j(far, &mut Near::default()).is_infinite());
    let after = j(on, &mut near);
    assert!(
        (after - fresh).abs() <= 1e-13 * fresh.abs(),
        "{after} after, {fresh} fresh"
    );
}
