//! The least-fuel allocation of a force among body-fixed thrusters (`sim::thrusters`), against
//! an independent exact solver (every vertex of the feasible set enumerated), against the
//! 1-norm of the papers' axial, radial and transverse thrust, and on infeasible forces; the
//! faces of the thrusters' set against the programme; the planner's exact quadrature, pulse
//! fraction and t_f,min with thrusters against brute force.

// Index loops over the parallel per-thruster vectors read clearer than zips.
#![allow(clippy::needless_range_loop)]

mod common;

use common::{Lcg, sunshield};
use std::f64::consts::FRAC_PI_2;

use nalgebra::{Matrix3, Rotation3, Unit, UnitQuaternion, Vector3};
use pivot::sim::engine::{FuelNorm, thrust_norm};
use pivot::sim::profile::Profile;
use pivot::sim::thrust_plan::{self, Demand, ThrustError, impulse, timing};
use pivot::sim::thruster_set::ThrusterSet;
use pivot::sim::thrusters::{LpError, Thruster, allocate, capability_used};

fn thruster(d: Vector3<f64>, max_thrust: f64) -> Thruster {
    Thruster {
        direction: Unit::new_normalize(d),
        max_thrust,
        minimum_impulse_bit: None,
    }
}

/// Six thrusters along +-e1, +-e2, +-e3 of an orthonormal frame, each up to `max`.
fn six(frame: [Vector3<f64>; 3], max: f64) -> Vec<Thruster> {
    frame
        .iter()
        .flat_map(|e| [thruster(*e, max), thruster(-e, max)])
        .collect()
}

/// The least sum of thrusts by brute force: an optimal solution of an LP lies at a vertex,
/// where every thruster but at most three (a basis) sits at 0 or at its maximum; every basis and
/// every assignment of the others' bounds is tried, the 3x3 system solved, bounds checked.
fn least_by_vertices(thrusters: &[Thruster], force: &Vector3<f64>) -> Option<f64> {
    let n = thrusters.len();
    let mut best: Option<f64> = None;
    let tol = 1e-12 * force.norm().max(1e-300);
    for a in 0..n {
        for b in a + 1..n {
            for c in b + 1..n {
                let basis = [a, b, c];
                let m = Matrix3::from_columns(&basis.map(|j| thrusters[j].direction.into_inner()));
                let Some(inv) = m.try_inverse() else {
                    continue;
                };
                let others: Vec<usize> = (0..n).filter(|j| !basis.contains(j)).collect();
                for mask in 0..(1u32 << others.len()) {
                    let mut rest = *force;
                    let mut total = 0.0;
                    for (k, &j) in others.iter().enumerate() {
                        if mask & (1 << k) != 0 {
                            let t = &thrusters[j];
                            rest -= t.direction.into_inner() * t.max_thrust;
                            total += t.max_thrust;
                        }
                    }
                    let u = inv * rest;
                    let ok = (0..3)
                        .all(|k| u[k] >= -tol && u[k] <= thrusters[basis[k]].max_thrust + tol);
                    if ok {
                        let total = total + u.iter().sum::<f64>();
                        best = Some(best.map_or(total, |b: f64| b.min(total)));
                    }
                }
            }
        }
    }
    best
}

fn random_unit(rng: &mut Lcg) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        );
        if (0.1..=1.0).contains(&v.norm()) {
            return v.normalize();
        }
    }
}

#[test]
fn six_thrusters_along_axial_radial_and_transverse_give_the_papers_1_norm() {
    let mut rng = Lcg(0x5eed_0001);
    for _ in 0..200 {
        // A rotation axis z and a spacecraft off it at r: the JGCD frame of eq. 16.
        let z = random_unit(&mut rng);
        let r = random_unit(&mut rng) * rng.range(10.0, 1000.0);
        let radial = (r - z * r.dot(&z)).normalize();
        let transverse = z.cross(&radial);
        let thrusters = six([z, radial, transverse], 700e-6);
        let u = random_unit(&mut rng) * rng.range(1e-7, 1.2e-3);
        let want = thrust_norm(FuelNorm::AxialRadialTransverse, &u, &r, &z);
        match allocate(&thrusters, &u) {
            Ok(a) => {
                assert!((a.total - want).abs() <= 1e-12 * want, "{} {want}", a.total);
                let given: Vector3<f64> = (0..6)
                    .map(|j| thrusters[j].direction.into_inner() * a.thrusts[j])
                    .sum();
                assert!((given - u).norm() <= 1e-12 * u.norm());
            }
            // The box of half-side 700 uN does not hold every force of up to 1.2 mN.
            Err(LpError::Infeasible) => {
                let frame = [z, radial, transverse];
                assert!(
                    frame
                        .iter()
                        .any(|e| u.dot(e).abs() > 700e-6 * (1.0 - 1e-12))
                );
            }
            Err(e) => panic!("{e}"),
        }
    }
}

#[test]
fn the_allocation_is_the_least_sum_of_every_vertex() {
    let mut rng = Lcg(0x5eed_0002);
    let (mut feasible, mut infeasible) = (0, 0);
    for case in 0..300 {
        let n = 4 + case % 6;
        let thrusters: Vec<Thruster> = (0..n)
            .map(|_| thruster(random_unit(&mut rng), rng.range(1e-4, 1e-3)))
            .collect();
        let force = random_unit(&mut rng) * rng.range(1e-5, 2e-3);
        let brute = least_by_vertices(&thrusters, &force);
        match (allocate(&thrusters, &force), brute) {
            (Ok(a), Some(best)) => {
                feasible += 1;
                assert!(
                    (a.total - best).abs() <= 1e-10 * best,
                    "case {case}: {} {best}",
                    a.total
                );
                for j in 0..n {
                    assert!((0.0..=thrusters[j].max_thrust).contains(&a.thrusts[j]));
                }
                let given: Vector3<f64> = (0..n)
                    .map(|j| thrusters[j].direction.into_inner() * a.thrusts[j])
                    .sum();
                assert!(
                    (given - force).norm() <= 1e-11 * force.norm(),
                    "case {case}"
                );
            }
            (Err(LpError::Infeasible), None) => infeasible += 1,
            (got, brute) => panic!("case {case}: {got:?} against the vertices' {brute:?}"),
        }
    }
    // Both kinds of case were met.
    assert!(
        feasible > 50 && infeasible > 50,
        "{feasible} feasible, {infeasible} infeasible"
    );
}

#[test]
fn a_force_towards_a_blocked_side_is_infeasible_and_its_capability_infinite() {
    // Five faces of a cube: nothing pushes towards -z (a sunshield there).
    let mut thrusters = six([Vector3::x(), Vector3::y(), Vector3::z()], 1e-3);
    thrusters.retain(|t| t.direction.z > -0.5);
    assert_eq!(thrusters.len(), 5);
    let down = Vector3::new(1e-5, 0.0, -1e-5);
    assert_eq!(allocate(&thrusters, &down), Err(LpError::Infeasible));
    assert_eq!(capability_used(&thrusters, &down), f64::INFINITY);
    let up = Vector3::new(1e-5, -2e-5, 3e-5);
    assert!(allocate(&thrusters, &up).is_ok());
}

#[test]
fn the_capability_used_of_a_box_is_its_largest_component_over_the_side() {
    let mut rng = Lcg(0x5eed_0003);
    let thrusters = six([Vector3::x(), Vector3::y(), Vector3::z()], 5e-4);
    for _ in 0..100 {
        let f = random_unit(&mut rng) * rng.range(1e-6, 2e-3);
        let want = f.amax() / 5e-4;
        let got = capability_used(&thrusters, &f);
        assert!((got - want).abs() <= 1e-12 * want, "{got} {want}");
        // Within capability exactly where it can be allocated.
        assert_eq!(allocate(&thrusters, &f).is_ok(), got <= 1.0 + 1e-12);
    }
    assert_eq!(capability_used(&thrusters, &Vector3::zeros()), 0.0);
}

#[test]
fn the_faces_give_the_programmes_capability_used_and_feasibility() {
    let mut rng = Lcg(0x5eed_0003);
    for case in 0..300 {
        let n = 2 + case % 9;
        let mut dirs: Vec<Vector3<f64>> = (0..n).map(|_| random_unit(&mut rng)).collect();
        // Some sets within a plane or along a line, whose set of forces is flat.
        if case % 5 == 1 {
            dirs.iter_mut()
                .for_each(|d| *d = Vector3::new(d.x, d.y, 0.0).normalize());
        } else if case % 7 == 2 {
            dirs.iter_mut()
                .enumerate()
                .for_each(|(k, d)| *d = Vector3::x() * if k % 2 == 0 { 1.0 } else { -1.0 });
        }
        let thrusters: Vec<Thruster> = dirs
            .iter()
            .map(|d| thruster(*d, rng.range(1e-4, 1e-3)))
            .collect();
        let set = ThrusterSet::new(thrusters.clone());
        let force = if case % 3 == 0 {
            // A force the set can give: a combination of its thrusters.
            (0..n)
                .map(|j| dirs[j] * rng.range(0.0, thrusters[j].max_thrust))
                .sum()
        } else {
            random_unit(&mut rng) * rng.range(1e-5, 2e-3)
        };
        let by_lp = capability_used(&thrusters, &force);
        let by_faces = set.capability_used(&force);
        // A force along a flat set's normal: the programme's s is round-off (a gauge of ~1e15).
        if by_lp < 1e6 {
            assert!(
                (by_faces - by_lp).abs() <= 1e-9 * by_lp.max(1e-3),
                "case {case}: {by_faces} {by_lp}"
            );
            assert_eq!(allocate(&thrusters, &force).is_ok(), by_lp <= 1.0 + 1e-9);
        } else {
            assert!(by_faces > 1e6, "case {case}: {by_faces}");
        }
    }
}

#[test]
fn the_dual_is_a_subgradient_of_the_least_thrust() {
    let set = ThrusterSet::new(sunshield());
    let mut rng = Lcg(0x5eed_0004);
    let mut checked = 0;
    for _ in 0..300 {
        let f = random_unit(&mut rng) * rng.range(1e-5, 4e-4);
        let Ok((g, y)) = set.least_thrust(&f) else {
            continue;
        };
        for _ in 0..10 {
            let f2 = f + random_unit(&mut rng) * rng.range(1e-7, 1e-4);
            if let Ok((g2, _)) = set.least_thrust(&f2) {
                assert!(g2 >= g + y.dot(&(f2 - f)) - 1e-15, "{g2} {g} {y}");
                checked += 1;
            }
        }
        // Along the dual's own direction of no change, the least thrust is what the plane says
        // on one side at least (a subgradient touches).
        let h = 1e-9 * f.norm();
        let (gp, _) = set
            .least_thrust(&(f + f.normalize() * h))
            .unwrap_or((f64::NAN, y));
        if gp.is_finite() {
            assert!(gp >= g + y.dot(&f.normalize()) * h - 1e-18);
        }
    }
    assert!(checked > 1000, "{checked}");
}

/// JGCD Table 1's spacecraft `i`'s offset from the axis z through `point`.
fn table1_offset(i: usize, point: Vector3<f64>) -> Vector3<f64> {
    let positions = [
        Vector3::new(110.0, 0.0, 0.0),
        Vector3::new(0.0, 200.0, 0.0),
        Vector3::new(500.0, -500.0, 0.0),
        Vector3::new(-100.0, -100.0, 0.0),
    ];
    let rel = positions[i] - point;
    Vector3::new(rel.x, rel.y, 0.0)
}

#[test]
fn six_thrusters_along_each_spacecrafts_own_frame_give_the_papers_fuel_for_the_same_profile() {
    let gamma = 0.000088673;
    let profile = Profile::new(FRAC_PI_2, 40000.0, 0.046 * 40000.0);
    let point = Vector3::new(28.9, -91.9, 0.0);
    let z = Vector3::z();
    for (i, mass) in [200.0, 100.0, 50.0, 200.0].into_iter().enumerate() {
        let d = table1_offset(i, point);
        let (radial, transverse) = (d.normalize(), z.cross(&d.normalize()));
        let set = ThrusterSet::new(six([z, radial, transverse], 1.0));
        let demand = Demand::new(&set, mass, &z, &d, &UnitQuaternion::identity());
        let fuel = gamma * impulse(&demand, &profile).unwrap().total();
        let paper = gamma * mass * d.norm() * profile.jgcd_fuel_per_unit();
        assert!(
            (fuel - paper).abs() <= 1e-12 * paper,
            "SC{}: {fuel} {paper}",
            i + 1
        );
    }
}

#[test]
fn the_exact_quadrature_agrees_with_a_fine_numerical_integral_of_the_allocated_thrust() {
    let set = ThrusterSet::new(sunshield());
    let z = Vector3::z();
    // A slow profile, so that every point of the plane is feasible.
    let profile = Profile::new(FRAC_PI_2, 80000.0, 0.2 * 80000.0);
    let (alpha, tw) = (profile.angular_acceleration, profile.pulse_width);
    let point = Vector3::new(240.0, -100.0, 0.0);
    for (i, mass) in [200.0, 100.0, 50.0, 200.0].into_iter().enumerate() {
        let d = table1_offset(i, point);
        // A body frame turned off the scene's, so the thrusters meet the force at odd angles.
        let attitude = UnitQuaternion::from_euler_angles(0.0, 0.0, 0.3 + i as f64);
        let demand = Demand::new(&set, mass, &z, &d, &attitude);
        let exact = impulse(&demand, &profile).unwrap();
        // The trapezoidal rule on 200 000 intervals of each pulse; the least thrust is smooth
        // but at a few kinks, so the rule's error is far below 1e-9 of the integral.
        let trapezoid = |sign: f64| {
            let n = 200_000;
            let h = tw / n as f64;
            let g = |t: f64| {
                set.least_thrust(&demand.force(sign * alpha, alpha * t))
                    .unwrap()
                    .0
            };
            let inner: f64 = (1..n).map(|k| g(k as f64 * h)).sum();
            h * (0.5 * (g(0.0) + g(tw)) + inner)
        };
        for (got, sign) in [(exact.accelerating, 1.0), (exact.braking, -1.0)] {
            let want = trapezoid(sign);
            assert!(
                (got - want).abs() <= 1e-9 * want,
                "SC{}: {got} {want}",
                i + 1
            );
        }
        let coast = (profile.duration - 2.0 * tw)
            * set.least_thrust(&demand.force(0.0, alpha * tw)).unwrap().0;
        assert!((exact.coasting - coast).abs() <= 1e-12 * coast);
    }
}

#[test]
fn the_pulse_fraction_is_the_least_feasible_and_t_f_min_the_least_duration() {
    let set = ThrusterSet::new(sunshield());
    let z = Vector3::z();
    let point = Vector3::new(240.0, -100.0, 0.0);
    let masses = [200.0, 100.0, 50.0, 200.0];
    let demands: Vec<Demand> = (0..4)
        .map(|i| {
            let d = table1_offset(i, point);
            Demand::new(&set, masses[i], &z, &d, &UnitQuaternion::identity())
        })
        .collect();
    let duration = 40000.0;
    let t = timing(&demands, FRAC_PI_2, duration).unwrap();
    let used = |c: f64| {
        let profile = Profile::new(FRAC_PI_2, duration, c * duration);
        demands
            .iter()
            .map(|d| thrust_plan::capability_used(d, &profile))
            .fold(0.0, f64::max)
    };
    assert!((used(t.c) - 1.0).abs() < 1e-9, "{}", used(t.c));
    assert!(used(t.c * (1.0 - 1e-6)) > 1.0);
    let limiting = Profile::new(FRAC_PI_2, duration, t.c * duration);
    assert!((thrust_plan::capability_used(&demands[t.limiting], &limiting) - 1.0).abs() < 1e-9);
    // t_f,min: feasible just above, not just below.
    assert!(timing(&demands, FRAC_PI_2, t.tf_min * (1.0 + 1e-9)).is_ok());
    match timing(&demands, FRAC_PI_2, t.tf_min * (1.0 - 1e-6)) {
        Err(ThrustError::TooShort { tf_min }) => assert!((tf_min - t.tf_min).abs() < 1e-9 * tf_min),
        other => panic!("{other:?}"),
    }
    // And no pulse fraction at all at t_f,min (1 - 1e-6) is feasible: the scan finds none.
    let short = t.tf_min * (1.0 - 1e-6);
    let feasible = (1..2000).any(|k| {
        let c = 0.5 * k as f64 / 2000.0;
        let profile = Profile::new(FRAC_PI_2, short, c * short);
        demands
            .iter()
            .all(|d| thrust_plan::capability_used(d, &profile) <= 1.0)
    });
    assert!(!feasible);
}

#[test]
fn a_side_no_thruster_pushes_towards_is_named_with_the_spacecraft() {
    let mut thrusters = six([Vector3::x(), Vector3::y(), Vector3::z()], 1e-3);
    thrusters.retain(|t| t.direction.y > -0.5);
    let set = ThrusterSet::new(thrusters);
    let z = Vector3::z();
    let demands: Vec<Demand> = (0..4)
        .map(|i| {
            let d = table1_offset(i, Vector3::zeros());
            Demand::new(&set, 100.0, &z, &d, &UnitQuaternion::identity())
        })
        .collect();
    match timing(&demands, FRAC_PI_2, 40000.0) {
        Err(ThrustError::Blocked {
            spacecraft,
            direction,
        }) => {
            assert_eq!(spacecraft, 0);
            assert!((direction + Vector3::y()).norm() < 1e-12, "{direction}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_duals_vertices_give_the_simplexs_least_thrust() {
    let mut rng = Lcg(0x5eed_0005);
    let mut compared = 0;
    for case in 0..300 {
        let n = 3 + case % 12;
        let thrusters: Vec<Thruster> = (0..n)
            .map(|_| thruster(random_unit(&mut rng), rng.range(1e-4, 1e-3)))
            .collect();
        let set = ThrusterSet::new(thrusters.clone());
        for _ in 0..20 {
            // A force the set can give.
            let force: Vector3<f64> = thrusters
                .iter()
                .map(|t| t.direction.into_inner() * rng.range(0.0, t.max_thrust))
                .sum();
            let (fast, y) = set.least_thrust(&force).unwrap();
            let (slow, _) = set.least_thrust_by_simplex(&force).unwrap();
            assert!(
                (fast - slow).abs() <= 1e-11 * slow.max(1e-9),
                "case {case}: {fast} {slow}"
            );
            // Its vertex is a subgradient too.
            let f2 = force * 0.9;
            let (g2, _) = set.least_thrust_by_simplex(&f2).unwrap();
            assert!(g2 >= fast + y.dot(&(f2 - force)) - 1e-15);
            compared += 1;
        }
    }
    assert_eq!(compared, 6000);
}

#[test]
fn the_split_from_the_duals_vertex_is_the_simplexs_least_sum() {
    let mut rng = Lcg(0x5eed_0006);
    let (mut by_dual, mut all) = (0, 0);
    for case in 0..300 {
        let n = 3 + case % 12;
        let mut thrusters: Vec<Thruster> = (0..n)
            .map(|_| thruster(random_unit(&mut rng), rng.range(1e-4, 1e-3)))
            .collect();
        // Every fourth set the box of six along the axes: its forces on an axis are degenerate.
        if case % 4 == 0 {
            thrusters = six([Vector3::x(), Vector3::y(), Vector3::z()], 5e-4);
        }
        let set = ThrusterSet::new(thrusters.clone());
        for k in 0..20 {
            let mut force: Vector3<f64> = thrusters
                .iter()
                .map(|t| t.direction.into_inner() * rng.range(0.0, t.max_thrust))
                .sum();
            if k % 5 == 0 {
                force.y = 0.0;
            }
            let Ok(simplex) = allocate(&thrusters, &force) else {
                continue;
            };
            all += 1;
            let Some(a) = set.allocate_by_dual(&force) else {
                continue;
            };
            by_dual += 1;
            assert!(
                (a.total - simplex.total).abs() <= 1e-11 * simplex.total.max(1e-9),
                "case {case}: {} {}",
                a.total,
                simplex.total
            );
            let given: Vector3<f64> = (0..thrusters.len())
                .map(|j| thrusters[j].direction.into_inner() * a.thrusts[j])
                .sum();
            assert!(
                (given - force).norm() <= 1e-11 * force.norm().max(1e-9),
                "case {case}"
            );
            for (u, t) in a.thrusts.iter().zip(&thrusters) {
                assert!((0.0..=t.max_thrust).contains(u));
            }
            assert_eq!(set.allocate(&force).unwrap(), a);
        }
    }
    // The vertex decides nearly every split; the simplex the degenerate rest.
    assert!(all > 5000 && by_dual * 10 > all * 9, "{by_dual} of {all}");
}

/// Within the plane perpendicular to a rotation's axis a set's section gives the whole set's
/// numbers: the same t_f,min and pulse fraction (its faces) and the same fuel to 1e-12 (its
/// pieces walked along each pulse, against the tangents' search over every vertex), and the
/// same error where a blocked side is pushed; for the bench's twelve, the sunshield's ten, the
/// twelve's upward seven and random sets of 8 to 14 thrusters, at random axes, attitudes and
/// offsets.
#[test]
fn a_sets_section_by_the_rotation_plane_gives_the_sets_timing_and_fuel() {
    let mut rng = Lcg(0x5ec7_10e5);
    let twelve = Thruster::canted_pairs(20f64.to_radians(), 350e-6);
    // The twelve without those that push towards -z: a blocked side.
    let upward = twelve
        .iter()
        .filter(|t| t.direction.z >= 0.0)
        .cloned()
        .collect();
    let mut sets = vec![
        ThrusterSet::new(twelve),
        ThrusterSet::new(sunshield()),
        ThrusterSet::new(upward),
    ];
    for n in [8, 10, 12, 14] {
        let random = (0..n)
            .map(|_| thruster(random_unit(&mut rng), 1e-4 * rng.range(1.0, 5.0)))
            .collect();
        sets.push(ThrusterSet::new(random));
    }
    let (mut flown, mut blocked) = (0, 0);
    for set in &sets {
        for _ in 0..8 {
            let axis = random_unit(&mut rng);
            let (r, p, y) = (
                rng.range(-3.0, 3.0),
                rng.range(-1.5, 1.5),
                rng.range(-3.0, 3.0),
            );
            let attitude = UnitQuaternion::from_euler_angles(r, p, y);
            let section = set
                .section(&(attitude.inverse() * axis))
                .expect("sets of many vertices have sections");
            let side = axis.cross(&random_unit(&mut rng)).normalize();
            let pairs: Vec<(Demand, Demand)> = (0..4)
                .map(|_| {
                    let d =
                        Rotation3::from_axis_angle(&Unit::new_normalize(axis), rng.range(0.0, 6.3))
                            * side
                            * rng.range(50.0, 600.0);
                    let plain = Demand::new(set, rng.range(50.0, 200.0), &axis, &d, &attitude);
                    let cut = Demand {
                        section: Some(&section),
                        ..plain
                    };
                    (plain, cut)
                })
                .collect();
            let (plain, cut): (Vec<Demand>, Vec<Demand>) = pairs.into_iter().unzip();
            let angle = rng.range(0.3, 3.0);
            let (whole, within) = (
                thrust_plan::tf_min(&plain, angle),
                thrust_plan::tf_min(&cut, angle),
            );
            let Ok(least) = whole else {
                assert_eq!(whole, within);
                blocked += 1;
                continue;
            };
            let within = within.unwrap();
            assert!((within - least).abs() <= 1e-12 * least, "{within} {least}");
            let duration = least * rng.range(1.05, 3.0);
            let (a, b) = (
                timing(&plain, angle, duration).unwrap(),
                timing(&cut, angle, duration).unwrap(),
            );
            assert!((a.c - b.c).abs() <= 1e-12 * a.c, "{a:?} {b:?}");
            let fraction = thrust_plan::pulse_fraction(&cut, angle, duration).unwrap();
            assert!((fraction - a.c).abs() <= 1e-12 * a.c, "{fraction} {a:?}");
            let profile = Profile::new(angle, duration, a.c * duration);
            for (p, c) in plain.iter().zip(&cut) {
                let (x, y) = (impulse(p, &profile).unwrap(), impulse(c, &profile).unwrap());
                let scale = 1e-12 * x.total();
                assert!(
                    (x.accelerating - y.accelerating).abs() <= scale,
                    "{x:?} {y:?}"
                );
                assert!((x.coasting - y.coasting).abs() <= scale, "{x:?} {y:?}");
                assert!((x.braking - y.braking).abs() <= scale, "{x:?} {y:?}");
            }
            flown += 1;
        }
    }
    assert!(
        flown >= 30 && blocked >= 1,
        "{flown} flown, {blocked} blocked"
    );
    // The bench's plane (Table 1 turns about z): the counts docs/model.md gives.
    let twelve = &sets[0];
    let plane = twelve.section(&Vector3::z()).unwrap();
    assert_eq!((plane.faces().len(), twelve.faces().len()), (18, 30));
    assert_eq!(plane.vertex_count(), 60);
}
