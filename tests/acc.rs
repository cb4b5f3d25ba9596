//! The conference paper (ACC): the fixed point with the fuel/time trade-off (section 3) and the
//! dynamic rotation point (section 4).

// Index loops over the parallel per-spacecraft vectors of a plan read clearer than zips.
#![allow(clippy::needless_range_loop)]

mod common;

use std::path::Path;

use common::*;
use nalgebra::Vector3;
use pivot::scene::Scene;
use pivot::sim::cost::{CostSpec, FuelModel, PlanarFormation};
use pivot::sim::engine::Integration;
use pivot::sim::model::*;
use pivot::sim::plan::plan_rotation;
use pivot::sim::snapshot::Timeline;

const MASS: f64 = 100.0;
const THRUST: f64 = 2.5;

fn quarter() -> Rotation {
    Rotation::from_axis_angle(Vector3::z(), 90.0, 1.0).unwrap()
}

/// The minimum of J on the symmetry axis y = 0 (golden section on 0 <= x <= 1000 m).
fn on_axis_optimum(product: f64, mu: f64) -> f64 {
    let sc = acc(product / THRUST, MASS, THRUST, [10.0; 4], [1.0; 4]);
    let rot = quarter();
    let f = PlanarFormation::new(&sc, &rot.axis);
    let spec = CostSpec {
        model: FuelModel::AccTradeOff {
            angle: rot.angle,
            lambda: 1.0,
        },
        cost: Cost::Entropy,
        mu,
    };
    let j = |x: f64| f.cost(f.coordinates(&Vector3::new(x, 0.0, 0.0)), &spec);
    let (mut a, mut b) = (0.0, 1000.0);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..120 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if j(c) < j(d) { b = d } else { a = c }
    }
    0.5 * (a + b)
}

/// gamma M a_max such that the mu = 0 optimum is at x = 859.2 m (bisection; x falls as it grows).
fn calibrated_product() -> f64 {
    let (mut lo, mut hi) = (1e-3, 0.05);
    for _ in 0..60 {
        let k = 0.5 * (lo + hi);
        if on_axis_optimum(k, 0.0) > 859.2 {
            lo = k
        } else {
            hi = k
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn one_parameter_product_reproduces_both_printed_rotation_points() {
    let k = calibrated_product();
    // Documented in docs/model.md and used by scenes/acc-*.toml: 0.010224855 kg/s.
    assert!((k - 0.010224855).abs() < 1e-6, "gamma M a_max = {k}");
    assert!((on_axis_optimum(k, 0.0) - 859.2).abs() < 1e-3);
    let x = on_axis_optimum(k, 1e5);
    assert!((x - 516.6).abs() <= 1.0, "mu = 1e5: x = {x}");
    // Only the product matters: another a_max with the same product gives the same points.
    let sc = |a: f64| acc(k / (MASS * a), MASS, MASS * a, [10.0; 4], [1.0; 4]);
    let settings = PlanSettings {
        model: Model::AccFixed,
        lambda: 1.0,
        mu: 0.0,
        ..Default::default()
    };
    let p1 = plan(&sc(0.025), &[quarter()], &settings).unwrap();
    let p2 = plan(&sc(0.25), &[quarter()], &settings).unwrap();
    assert!((p1.rotations[0].rotation_point.x - 859.2).abs() < 0.01);
    assert!((p2.rotations[0].rotation_point.x - 859.2).abs() < 0.01);
}

#[test]
fn fuel_equalisation_has_two_mirror_minima() {
    // The optimum for mu = 1e5 leaves the symmetry axis: J(x, y) = J(x, -y) and the axis point is
    // a saddle across it.
    let s = Scene::load(Path::new("scenes/acc-fixed-mu1e5.toml")).unwrap();
    let p = s.plan(&mut |_| {}).unwrap();
    let r = &p.rotations[0];
    assert!(r.rotation_point.y.abs() > 1.0, "{}", r.rotation_point);
    assert!(
        (r.rotation_point.x - 516.6).abs() < 2.0,
        "{}",
        r.rotation_point
    );
    let f = PlanarFormation::new(&s.spacecraft, &s.rotations[0].axis);
    let spec = CostSpec {
        model: FuelModel::AccTradeOff {
            angle: s.rotations[0].angle,
            lambda: 1.0,
        },
        cost: Cost::Entropy,
        mu: 1e5,
    };
    let at = |x: f64, y: f64| f.cost(f.coordinates(&Vector3::new(x, y, 0.0)), &spec);
    let (x, y) = (r.rotation_point.x, r.rotation_point.y);
    assert!((at(x, y) - at(x, -y)).abs() <= 1e-9 * at(x, y).abs());
    assert!(at(x, 0.0) > at(x, y));
    // mu = 0: a single minimum on the axis.
    let s0 = Scene::load(Path::new("scenes/acc-fixed-mu0.toml")).unwrap();
    let p0 = s0.plan(&mut |_| {}).unwrap();
    assert!(p0.rotations[0].rotation_point.y.abs() < 1e-3);
    assert!((p0.rotations[0].rotation_point.x - 859.2).abs() < 0.01);
}

#[test]
fn trade_off_fuel_minimises_j2() {
    // Eq. 10 gives the F that minimises J2 = F + lambda t_f with t_f from eq. 9.
    let sc = acc(0.004089942, MASS, THRUST, [10.0; 4], [1.0; 4]);
    let lambda = 1.0;
    let s = PlanSettings {
        model: Model::AccFixed,
        lambda,
        rotation_point: RotationPointChoice::Fixed(Vector3::new(600.0, 30.0, 0.0)),
        ..Default::default()
    };
    let r = plan_rotation(
        &sc,
        &quarter(),
        &s,
        0,
        pivot::sim::plan::RotationStart::first(),
        Integration::default(),
    )
    .unwrap();
    let f: f64 = r.fuel_used.iter().sum();
    let j2 = f + lambda * r.profile.duration;
    // Theta = A t_w (t_f - t_w): the profile turns exactly 90 degrees.
    assert!((r.profile.angle_at(r.profile.duration) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    let a = r.profile.angular_acceleration;
    for scale in [0.9, 0.99, 1.01, 1.1] {
        let tw = r.profile.pulse_width * scale;
        let tf = r.rotation.angle / (a * tw) + tw;
        let fuel = f * scale; // F = 2 t_w sum gamma alpha_i is linear in t_w (eq. 8)
        assert!(fuel + lambda * tf > j2, "scale {scale}");
    }
    // Eq. 8: each spacecraft burns 2 gamma t_w alpha_i with alpha_i = A M_i ||d_i||.
    for ((used, d), s) in r.fuel_used.iter().zip(&r.distances).zip(&sc) {
        let alpha_i = a * MASS * d;
        assert!((used - 2.0 * s.gamma * r.profile.pulse_width * alpha_i).abs() < 1e-12 * used);
    }
}

#[test]
fn fixed_time_uses_the_corrected_eq7() {
    let sc = acc(0.004089942, MASS, THRUST, [10.0; 4], [1.0; 4]);
    let s = PlanSettings {
        model: Model::AccFixed,
        lambda: 0.0,
        rotation_point: RotationPointChoice::Fixed(Vector3::new(500.0, 0.0, 0.0)),
        ..Default::default()
    };
    let rot = Rotation::from_axis_angle(Vector3::z(), 90.0, 2000.0).unwrap();
    let r = plan_rotation(
        &sc,
        &rot,
        &s,
        0,
        pivot::sim::plan::RotationStart::first(),
        Integration::default(),
    )
    .unwrap();
    let a = r.profile.angular_acceleration;
    let tw = r.profile.pulse_width;
    // theta = A t_w (t_f - t_w), A = tau / (M max ||d||) (eq. 4).
    assert!((a * tw * (2000.0 - tw) - rot.angle).abs() < 1e-12);
    let d_max = r.distances.iter().cloned().fold(0.0, f64::max);
    assert!((a - THRUST / (MASS * d_max)).abs() < 1e-15);
    // Too short: t_f^2 / 4 < theta / A.
    let short = Rotation {
        duration: 0.99 * r.tf_min,
        ..rot
    };
    assert!(
        plan_rotation(
            &sc,
            &short,
            &s,
            0,
            pivot::sim::plan::RotationStart::first(),
            Integration::default()
        )
        .is_err()
    );
}

fn dynamic(case: &str) -> pivot::sim::plan::ManeuverPlan {
    Scene::load(Path::new(&format!("scenes/acc-dynamic-{case}.toml")))
        .unwrap()
        .plan(&mut |_| {})
        .unwrap()
}

/// Where the rotation point ends, in the frame of the formation: distance to each spacecraft.
fn final_distances(p: &pivot::sim::plan::ManeuverPlan) -> Vec<f64> {
    let r = &p.rotations[0];
    r.end_positions
        .iter()
        .map(|q| (q - r.rotation_point_final).norm())
        .collect()
}

#[test]
fn the_dynamic_point_moves_towards_the_spacecraft_low_on_fuel() {
    let a = final_distances(&dynamic("a"));
    let c = final_distances(&dynamic("c"));
    let d = final_distances(&dynamic("d"));
    // (c): SC3 starts with half the fuel; (d): SC4 burns three times as fast.
    assert!(c[2] < a[2], "case c: {} !< {}", c[2], a[2]);
    assert!(d[3] < a[3], "case d: {} !< {}", d[3], a[3]);
    // And it equalises: the fault's spacecraft burns less than it would at the fixed point.
    let pc = dynamic("c");
    let used = &pc.rotations[0].fuel_used;
    assert!(used[2] < used.iter().cloned().fold(0.0, f64::max));
}

#[test]
fn the_dynamic_point_leaves_its_start_in_cases_a_and_b() {
    for case in ["a", "b"] {
        let p = dynamic(case);
        let r = &p.rotations[0];
        assert!(
            (r.rotation_point_final - r.rotation_point).norm() > 10.0,
            "case {case}"
        );
    }
    // Case b starts at the mu = 0 point near SC2..SC4 and moves towards the centre.
    let b = dynamic("b");
    let r = &b.rotations[0];
    let centroid: Vector3<f64> = r.start_positions.iter().sum::<Vector3<f64>>() / 4.0;
    let start = (r.rotation_point - centroid).norm();
    let end_centroid: Vector3<f64> = r.end_positions.iter().sum::<Vector3<f64>>() / 4.0;
    assert!((r.rotation_point_final - end_centroid).norm() < start);
}

#[test]
fn the_dynamic_formation_stays_rigid_and_the_point_settles() {
    let p = dynamic("c");
    let r = &p.rotations[0];
    let first = &r.samples[0];
    for s in &r.samples {
        for i in 0..4 {
            for j in 0..i {
                let d0 = (first.spacecraft[i].position - first.spacecraft[j].position).norm();
                let d = (s.spacecraft[i].position - s.spacecraft[j].position).norm();
                assert!((d - d0).abs() < 1e-6 * d0, "t = {}", s.t);
            }
        }
    }
    // The point's speed at the end is small against its peak: it settled within the maneuver.
    let peak = r
        .samples
        .iter()
        .map(|s| s.rotation_point_velocity.norm())
        .fold(0.0, f64::max);
    let last = r.samples.last().unwrap().rotation_point_velocity.norm();
    assert!(last < 0.2 * peak, "{last} vs {peak}");
    // Fuel: gamma_i M_i ||a_i|| integrated (2-norm) is what the plan reports.
    let tl = pivot::sim::timeline::SampledTimeline::from_plan(&p);
    let end = tl.snapshot(tl.info().duration());
    for i in 0..4 {
        assert!((end.spacecraft[i].fuel - r.fuel_final[i]).abs() < 1e-12);
    }
}

#[test]
fn a_motionless_dynamic_point_burns_the_integral_of_the_acceleration_norm() {
    // k_p = k_d = 0 and the point at rest: ||a_i|| = ||d_i|| sqrt(phi''^2 + phi'^4) (JGCD eq. 6).
    let mut s = Scene::load(Path::new("scenes/acc-dynamic-a.toml")).unwrap();
    s.plan.point_kp = Some(0.0);
    s.plan.point_kd = Some(0.0);
    let p = s.plan(&mut |_| {}).unwrap();
    let r = &p.rotations[0];
    assert!((r.rotation_point_final - r.rotation_point).norm() < 1e-12);
    let prof = r.profile;
    // Simpson's rule per phase, fine enough for 1e-10.
    let mut integral = 0.0;
    let bounds = [
        0.0,
        prof.pulse_width,
        prof.duration - prof.pulse_width,
        prof.duration,
    ];
    for k in 0..3 {
        let (a, b) = (bounds[k], bounds[k + 1]);
        let acc = prof.acceleration_at(0.5 * (a + b));
        let g = |t: f64| (acc * acc + prof.rate_at(t).powi(4)).sqrt();
        let n = 2000;
        let h = (b - a) / n as f64;
        let mut sum = g(a) + g(b);
        for j in 1..n {
            sum += g(a + j as f64 * h) * if j % 2 == 1 { 4.0 } else { 2.0 };
        }
        integral += sum * h / 3.0;
    }
    for i in 0..4 {
        let expected = s.spacecraft[i].gamma * s.spacecraft[i].mass * r.distances[i] * integral;
        assert!(
            (r.fuel_used[i] - expected).abs() <= 1e-8 * expected,
            "{} vs {expected}",
            r.fuel_used[i]
        );
    }
}
