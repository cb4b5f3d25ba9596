//! The least-fuel allocation of a force among body-fixed thrusters (`sim::thrusters`), against
//! an independent exact solver (every vertex of the feasible set enumerated), against the
//! 1-norm of the papers' axial, radial and transverse thrust, and on infeasible forces.

// Index loops over the parallel per-thruster vectors read clearer than zips.
#![allow(clippy::needless_range_loop)]

mod common;

use common::Lcg;
use nalgebra::{Matrix3, Unit, Vector3};
use pivot::sim::engine::{FuelNorm, thrust_norm};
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
