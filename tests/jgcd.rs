//! The journal paper's planner (JGCD): its reported numbers, eq. 16 against integration of
//! eq. 18, t_f,min, the root cases and the optimiser.

// Index loops over the parallel per-spacecraft vectors of a plan read clearer than zips.
#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use nalgebra::{Unit, Vector3};
use pivot::sim::cost::{CostSpec, FuelModel, PlanarFormation, equalising_term_of};
use pivot::sim::engine::{FuelNorm, Integration, PointMotion, RotationRun};
use pivot::sim::model::*;
use pivot::sim::plan::{PlanError, plan_rotation};
use pivot::sim::polynomial::real_roots_in;
use pivot::sim::profile::{Profile, PulseEquation, RootCase, tf_min_by_recursion};
use proptest::prelude::*;

fn settings(mu: f64) -> PlanSettings {
    PlanSettings {
        mu,
        ..Default::default()
    }
}

#[test]
fn journal_fuel_totals_for_one_quarter_turn() {
    // JGCD simulation section with Table 1's masses (docs/errata.md, item 9): 0.0014, 0.0015, 0.0016 kg.
    let reported = [(0.0, 0.0014), (100.0, 0.0015), (1e5, 0.0016)];
    let mut totals = Vec::new();
    let mut spreads = Vec::new();
    for (mu, paper) in reported {
        let p = plan(
            &table1(TABLE1_MASSES, [1.0; 4]),
            &[quarter_turn_z(40000.0)],
            &settings(mu),
        )
        .unwrap();
        let r = &p.rotations[0];
        let total: f64 = r.fuel_used.iter().sum();
        assert!(
            (total - paper).abs() <= 0.05 * paper,
            "mu = {mu}: total {total} vs {paper}"
        );
        let max = r.fuel_final.iter().cloned().fold(f64::MIN, f64::max);
        let min = r.fuel_final.iter().cloned().fold(f64::MAX, f64::min);
        totals.push(total);
        spreads.push(max - min);
    }
    assert!(totals[0] < totals[1] && totals[1] < totals[2], "{totals:?}");
    assert!(
        spreads[0] > spreads[1] && spreads[1] > spreads[2],
        "{spreads:?}"
    );
}

#[test]
fn stated_masses_of_200_kg_burn_three_times_the_reported_fuel() {
    // Why docs/errata.md (item 9) reads the masses from Table 1: with M = 200 kg each the totals are 2.7-3x.
    let p = plan(
        &table1([200.0; 4], [1.0; 4]),
        &[quarter_turn_z(40000.0)],
        &settings(0.0),
    )
    .unwrap();
    let total: f64 = p.rotations[0].fuel_used.iter().sum();
    assert!(total / 0.0014 > 2.5 && total / 0.0014 < 3.1, "{total}");
}

#[test]
fn with_mu_zero_the_initial_fuel_does_not_matter() {
    let a = plan(
        &table1(TABLE1_MASSES, [1.0; 4]),
        &[quarter_turn_z(40000.0)],
        &settings(0.0),
    )
    .unwrap();
    let b = plan(
        &table1(TABLE1_MASSES, [0.5, 2.0, 0.05, 1.0]),
        &[quarter_turn_z(40000.0)],
        &settings(0.0),
    )
    .unwrap();
    let d = (a.rotations[0].rotation_point - b.rotations[0].rotation_point).norm();
    assert!(d < 1e-4, "{d}");
}

#[test]
fn the_optimum_moves_towards_a_spacecraft_low_on_fuel() {
    // JGCD Figure 4 (c): the optimum lies close to the spacecraft that is nearly empty.
    let full = plan(
        &table1(TABLE1_MASSES, [1.0; 4]),
        &[quarter_turn_z(40000.0)],
        &settings(100.0),
    )
    .unwrap();
    for low in 0..4 {
        let mut fuel = [1.0; 4];
        fuel[low] = 0.01;
        let p = plan(
            &table1(TABLE1_MASSES, fuel),
            &[quarter_turn_z(40000.0)],
            &settings(100.0),
        )
        .unwrap();
        let target = p.spacecraft[low].position;
        let before = (full.rotations[0].rotation_point - target).norm();
        let after = (p.rotations[0].rotation_point - target).norm();
        assert!(after < before, "SC{}: {after} !< {before}", low + 1);
        assert!(p.rotations[0].fuel_final[low] >= 0.0);
    }
}

#[test]
fn table1_half_turn_is_feasible_with_table1_masses_only() {
    let half = Rotation::from_quaternion([0.0, 0.0, 1.0, 0.0], 40000.0).unwrap();
    assert!((half.angle - std::f64::consts::PI).abs() < 1e-15);
    assert!(
        plan(
            &table1(TABLE1_MASSES, [1.0; 4]),
            std::slice::from_ref(&half),
            &settings(0.0)
        )
        .is_ok()
    );
    // docs/errata.md, item 9: with M = 200 kg each it is impossible in 40000 s for every r_R.
    match plan(&table1([200.0; 4], [1.0; 4]), &[half], &settings(0.0)) {
        Err(PlanError::DurationTooShort {
            tf_min,
            at_best_point,
            ..
        }) => {
            assert!(at_best_point && tf_min > 40000.0, "{tf_min}");
        }
        other => panic!("expected DurationTooShort, got {other:?}"),
    }
}

/// Fuel of the ideal trajectory of eq. 18 integrated with the 1-norm fuel rate of eq. 1. The tanks
/// start with `fuel`: close to what is used, so that the state keeps its digits.
fn integrated_fuel(
    sc: &[Spacecraft],
    rotation: &Rotation,
    point: Vector3<f64>,
    profile: Profile,
    steps: usize,
    fuel: &[f64],
) -> Vec<f64> {
    let positions: Vec<Vector3<f64>> = sc.iter().map(|s| s.position).collect();
    let velocities = vec![Vector3::zeros(); sc.len()];
    let run = RotationRun {
        spacecraft: sc,
        template: &positions,
        positions: &positions,
        velocities: &velocities,
        fuel,
        axis: rotation.axis,
        profile,
        point,
        point_velocity: Vector3::zeros(),
        motion: PointMotion::Fixed,
        norm: FuelNorm::AxialRadialTransverse,
        tracking: None,
        integration: Integration {
            steps,
            sample_every: steps,
        },
        t0: 0.0,
        rotation_index: 0,
        attitude: nalgebra::UnitQuaternion::identity(),
        control_period: None,
        feedforward: pivot::sim::orbit::Environment::FREE,
    };
    let out = run.run();
    (0..sc.len()).map(|i| fuel[i] - out.fuel[i]).collect()
}

fn random_formation(rng: &mut Lcg, n: usize) -> Vec<Spacecraft> {
    (0..n)
        .map(|i| Spacecraft {
            name: format!("S{i}"),
            position: Vector3::new(
                rng.range(-1000.0, 1000.0),
                rng.range(-1000.0, 1000.0),
                rng.range(-1000.0, 1000.0),
            ),
            mass: rng.range(20.0, 500.0),
            max_thrust: rng.range(1e-4, 1e-2),
            fuel: rng.range(0.5, 5.0),
            gamma: rng.range(1e-5, 1e-3),
            burn_rate: 1.0,
            dry_mass: None,
            thrusters: None,
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// Eq. 16 (corrected) against RK4 integration of eq. 18 with the 1-norm fuel rate.
    #[test]
    fn eq16_matches_integrated_thrust_law(seed in 1u64..u64::MAX, n in 2usize..7, slack in 1.0001f64..5.0) {
        let mut rng = Lcg(seed);
        let sc = random_formation(&mut rng, n);
        let axis = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
        prop_assume!(axis.norm() > 0.1);
        let angle = rng.range(1.0, 360.0);
        let point = Vector3::new(rng.range(-500.0, 500.0), rng.range(-500.0, 500.0), rng.range(-500.0, 500.0));
        // A duration that is feasible at this point.
        let probe = Rotation::from_axis_angle(axis, angle, 1.0).unwrap();
        let z = probe.axis.into_inner();
        let rho = sc.iter().map(|s| {
            let d = s.position - point;
            s.mass / s.max_thrust * (d - z * d.dot(&z)).norm()
        }).fold(0.0, f64::max);
        let eq = PulseEquation::new(probe.angle);
        let rotation = Rotation { duration: eq.tf_min(rho) * slack, ..probe };
        let settings = PlanSettings { rotation_point: RotationPointChoice::Fixed(point), ..Default::default() };
        let plan = plan_rotation(&sc, &rotation, &settings, 0, pivot::sim::plan::RotationStart::first(), Integration::default()).unwrap();
        let tanks: Vec<f64> = plan.fuel_used.iter().map(|u| 2.0 * u).collect();
        let numeric = integrated_fuel(&sc, &rotation, point, plan.profile, 2000, &tanks);
        for i in 0..n {
            let rel = (numeric[i] - plan.fuel_used[i]).abs() / plan.fuel_used[i];
            prop_assert!(rel <= 1e-9, "spacecraft {i}: eq. 16 {} vs integrated {} (rel {rel:e})", plan.fuel_used[i], numeric[i]);
        }
    }

    /// The closed form of t_f,min agrees with the paper's recursion (14)-(15), and the peak
    /// acceleration of the limiting spacecraft at t_f,min is tau/M.
    #[test]
    fn tf_min_closed_form_and_recursion_agree(angle_deg in 1.0f64..360.0, rho in 1.0f64..1e12) {
        let angle = angle_deg.to_radians();
        let eq = PulseEquation::new(angle);
        let closed = eq.tf_min(rho);
        let (recursive, iterations) = tf_min_by_recursion(angle, rho);
        prop_assert!(((closed - recursive) / closed).abs() <= 1e-9, "{closed} vs {recursive} after {iterations}");
        let k = PulseEquation::k(closed, rho);
        let (c, case) = eq.pulse_fraction(k).unwrap();
        prop_assert_eq!(case, RootCase::Double);
        let p = Profile::new(angle, closed, c * closed);
        // ||d|| sqrt(alpha^2 + (alpha t_w)^4) = tau / M, i.e. rho * that = 1 (eq. 8).
        let a = p.angular_acceleration;
        let peak = rho * (a * a + (a * p.pulse_width).powi(4)).sqrt();
        prop_assert!((peak - 1.0).abs() <= 1e-9, "peak {peak}");
        prop_assert!(eq.pulse_fraction(PulseEquation::k(closed * (1.0 - 1e-9), rho)).is_err());
    }

    /// The root case of eq. 12 matches the real roots of Psi in (0, 1/2].
    #[test]
    fn root_cases_match_the_roots_of_psi(angle_deg in 5.0f64..360.0, ratio in 0.2f64..3.0) {
        let angle = angle_deg.to_radians();
        let eq = PulseEquation::new(angle);
        let rho = 1.0e6;
        let tf = eq.tf_min(rho) * ratio;
        let k = PulseEquation::k(tf, rho);
        let (p2, p4) = (angle * angle, angle.powi(4));
        // Eq. 12, corrected: the constant term is -phi^2/K.
        let psi = [-p2 / k, 2.0 * p2 / k, -(p4 + p2 - k) / k, -4.0, 6.0, -4.0, 1.0];
        let roots = real_roots_in(&psi, 1e-12, 0.5);
        let case = eq.root_case(k);
        let margin = (ratio - 1.0).abs() > 1e-3 && (k / eq.g_half - 1.0).abs() > 1e-6;
        prop_assume!(margin);
        match case {
            RootCase::None => prop_assert!(roots.is_empty(), "{roots:?}"),
            RootCase::Two => prop_assert_eq!(roots.len(), 2, "{:?}", roots),
            RootCase::One => prop_assert_eq!(roots.len(), 1, "{:?}", roots),
            RootCase::Double => {}
        }
        if let Ok((c, _)) = eq.pulse_fraction(k) {
            prop_assert!((c - roots[0]).abs() <= 1e-7 * roots[0].max(1e-3), "c {c} vs {roots:?}");
            // Eq. 10 holds at c.
            prop_assert!((eq.g(c) / k - 1.0).abs() <= 1e-10);
        }
    }
}

#[test]
fn tf4_has_a_root_at_one_half() {
    for angle in [0.1, 1.0, std::f64::consts::FRAC_PI_2, 3.0, 6.0] {
        let eq = PulseEquation::new(angle);
        let rho = 3.7e7;
        let k = PulseEquation::k(eq.tf4(rho), rho);
        assert!((eq.g(0.5) / k - 1.0).abs() < 1e-12);
        assert_eq!(eq.root_case(k), RootCase::Two);
        assert_eq!(eq.root_case(k * 1.001), RootCase::One);
    }
}

#[test]
fn peak_thrust_of_the_limiting_spacecraft_at_tf_min() {
    // Plan at a fixed point with t_f = t_f,min: the limiting spacecraft's thrust peaks at tau.
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    let point = Vector3::new(50.0, -80.0, 0.0);
    let fixed = PlanSettings {
        rotation_point: RotationPointChoice::Fixed(point),
        ..Default::default()
    };
    let probe = plan(&sc, &[quarter_turn_z(40000.0)], &fixed).unwrap();
    let tf_min = probe.rotations[0].tf_min;
    let at_min = plan(&sc, &[quarter_turn_z(tf_min)], &fixed).unwrap();
    let r = &at_min.rotations[0];
    assert_eq!(r.root_case, RootCase::Double);
    let beta = r.limiting_spacecraft;
    let timeline = pivot::sim::timeline::PlanTimeline::new(at_min.clone());
    use pivot::sim::snapshot::Timeline;
    // Just before t_w (the thrust is continuous from the left there).
    let s = timeline.snapshot(r.profile.pulse_width * (1.0 - 1e-12));
    let peak = s.spacecraft[beta].thrust.norm();
    assert!((peak / sc[beta].max_thrust - 1.0).abs() < 1e-9, "{peak}");
    for (i, st) in s.spacecraft.iter().enumerate() {
        assert!(st.thrust.norm() <= sc[i].max_thrust * (1.0 + 1e-9));
    }
    match plan(&sc, &[quarter_turn_z(tf_min * (1.0 - 1e-9))], &fixed) {
        Err(PlanError::DurationTooShort {
            tf_min: reported,
            at_best_point: false,
            ..
        }) => {
            assert!((reported / tf_min - 1.0).abs() < 1e-12)
        }
        other => panic!("expected DurationTooShort, got {other:?}"),
    }
}

/// J at plane coordinates, the same function the planner minimises.
fn cost_at(
    sc: &[Spacecraft],
    rotation: &Rotation,
    s: &PlanSettings,
) -> (PlanarFormation, CostSpec) {
    let f = PlanarFormation::new(sc, &rotation.axis);
    let spec = CostSpec {
        model: FuelModel::Jgcd {
            equation: PulseEquation::new(rotation.angle),
            duration: rotation.duration,
        },
        cost: s.cost,
        mu: s.mu,
    };
    (f, spec)
}

#[test]
fn the_optimum_is_no_worse_than_a_dense_grid() {
    let mut rng = Lcg(0x5eed);
    let mut checked = 0;
    for case in 0..24 {
        let n = 3 + case % 4;
        let mut sc = random_formation(&mut rng, n);
        for s in &mut sc {
            s.position.z *= 0.2;
        }
        let axis = Unit::new_normalize(Vector3::new(
            rng.range(-0.3, 0.3),
            rng.range(-0.3, 0.3),
            1.0,
        ));
        let mu = [0.0, 100.0, 1e5][case % 3];
        let cost = if case % 5 == 4 {
            Cost::Pairwise
        } else {
            Cost::Entropy
        };
        let s = PlanSettings {
            mu,
            cost,
            ..Default::default()
        };
        // Long enough to be feasible anywhere near the formation.
        let rotation = Rotation {
            axis,
            angle: rng.range(0.3, 3.0),
            duration: 1.0,
        };
        let rho_bound = sc
            .iter()
            .map(|x| x.mass / x.max_thrust * 5000.0)
            .fold(0.0, f64::max);
        let rotation = Rotation {
            duration: PulseEquation::new(rotation.angle).tf_min(rho_bound),
            ..rotation
        };
        let Ok(p) = plan(&sc, std::slice::from_ref(&rotation), &s) else {
            continue;
        };
        let (f, spec) = cost_at(&sc, &rotation, &s);
        let best = f.cost(f.coordinates(&p.rotations[0].rotation_point), &spec);
        let (lo, hi) = pivot::sim::optimise::scan_box(&f.a, &f.b);
        let m = 160;
        let mut grid = f64::INFINITY;
        for i in 0..=m {
            for j in 0..=m {
                let uv = [
                    lo[0] + (hi[0] - lo[0]) * i as f64 / m as f64,
                    lo[1] + (hi[1] - lo[1]) * j as f64 / m as f64,
                ];
                grid = grid.min(f.cost(uv, &spec));
            }
        }
        assert!(
            best <= grid + 1e-12 * grid.abs(),
            "case {case}: optimum {best} > grid {grid}"
        );
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} feasible cases");
}

#[test]
fn plan_cost_equals_the_cost_function() {
    let sc = table1(TABLE1_MASSES, [1.0, 0.7, 0.4, 1.2]);
    for cost in [Cost::Entropy, Cost::Pairwise] {
        let s = PlanSettings {
            mu: 100.0,
            cost,
            ..Default::default()
        };
        let rot = quarter_turn_z(40000.0);
        let p = plan(&sc, std::slice::from_ref(&rot), &s).unwrap();
        let (f, spec) = cost_at(&sc, &rot, &s);
        let r = &p.rotations[0];
        let j = f.cost(f.coordinates(&r.rotation_point), &spec);
        assert!(
            (j - r.cost).abs() <= 1e-12 * j.abs().max(1.0),
            "{j} vs {}",
            r.cost
        );
        // Eq. 2 / eq. 3 from the final fuel, written out.
        let squares: f64 = r.fuel_used.iter().map(|u| u * u).sum();
        let total: f64 = r.fuel_final.iter().sum();
        let explicit = match cost {
            Cost::Entropy => r
                .fuel_final
                .iter()
                .map(|f| (f / total) * (f / total).ln())
                .sum::<f64>(),
            Cost::Pairwise => {
                let mut s = 0.0;
                for a in &r.fuel_final {
                    for b in &r.fuel_final {
                        s += (a - b) * (a - b);
                    }
                }
                s
            }
        };
        assert!((squares + 100.0 * explicit - r.cost).abs() <= 1e-12 * r.cost.abs().max(1.0));
    }
}

#[test]
fn empty_tanks_count_zero_in_the_entropy() {
    let with_empty = equalising_term_of(Cost::Entropy, &[0.0, 1.0, 1.0]);
    assert!(
        (with_empty - (-(2.0f64).ln())).abs() < 1e-15,
        "{with_empty}"
    );
}

#[test]
fn a_fixed_point_that_runs_a_tank_dry_is_refused() {
    let sc = table1(TABLE1_MASSES, [1.0, 1.0, 1e-6, 1.0]);
    let s = PlanSettings {
        rotation_point: RotationPointChoice::Fixed(Vector3::new(-100.0, -100.0, 0.0)),
        ..Default::default()
    };
    match plan(&sc, &[quarter_turn_z(40000.0)], &s) {
        Err(PlanError::InsufficientFuel {
            name,
            available,
            needed,
            ..
        }) => {
            assert_eq!(name, "SC3");
            assert!(needed > available);
        }
        other => panic!("{other:?}"),
    }
    // Where only a small disc around SC3 is feasible, the optimiser finds it.
    let sc = table1(TABLE1_MASSES, [1.0, 1.0, 2e-5, 1.0]);
    let p = plan(&sc, &[quarter_turn_z(60000.0)], &settings(100.0)).unwrap();
    let r = &p.rotations[0];
    assert!(r.fuel_final.iter().all(|f| *f >= 0.0));
    assert!(
        (r.rotation_point - sc[2].position).norm() < 100.0,
        "{}",
        r.rotation_point
    );
    // Where no point is feasible (the axis would have to pass near SC3, where t_f is too short),
    // the error says so.
    let sc = table1(TABLE1_MASSES, [1.0, 1.0, 1e-6, 1.0]);
    assert!(plan(&sc, &[quarter_turn_z(40000.0)], &settings(100.0)).is_err());
}

#[test]
fn quaternion_and_axis_angle_agree() {
    let q = Rotation::from_quaternion([0.0, 0.0, (0.5f64).sqrt(), (0.5f64).sqrt()], 10.0).unwrap();
    let a = Rotation::from_axis_angle(Vector3::new(0.0, 0.0, 2.0), 90.0, 10.0).unwrap();
    assert!(
        (q.angle - a.angle).abs() < 1e-15
            && (q.axis.into_inner() - a.axis.into_inner()).norm() < 1e-15
    );
    let back = a.quaternion();
    assert!((back[2] - (0.5f64).sqrt()).abs() < 1e-15 && (back[3] - (0.5f64).sqrt()).abs() < 1e-15);
    assert!(Rotation::from_quaternion([0.0, 0.0, 0.8, 0.8], 1.0).is_err());
    assert!(Rotation::from_quaternion([0.0, 0.0, 0.0, 1.0], 1.0).is_err());
    // w < 0: the long way round, as written (phi = 2 atan2(|v|, w)).
    let long =
        Rotation::from_quaternion([0.0, 0.0, (0.5f64).sqrt(), -(0.5f64).sqrt()], 1.0).unwrap();
    assert!((long.angle.to_degrees() - 270.0).abs() < 1e-12);
}

#[test]
fn a_sequence_carries_positions_and_fuel_and_reoptimises() {
    let sc = table1(TABLE1_MASSES, [1.0; 4]);
    let rotations = [
        quarter_turn_z(40000.0),
        Rotation::from_axis_angle(Vector3::new(1.0, 0.0, 0.0), 60.0, 40000.0).unwrap(),
        Rotation::from_axis_angle(Vector3::new(0.0, 1.0, 1.0), 120.0, 60000.0).unwrap(),
    ];
    let p = plan(&sc, &rotations, &settings(100.0)).unwrap();
    for k in 1..3 {
        let (prev, next) = (&p.rotations[k - 1], &p.rotations[k]);
        for i in 0..4 {
            assert!((prev.end_positions[i] - next.start_positions[i]).norm() < 1e-9);
            assert_eq!(prev.fuel_final[i], next.fuel_initial[i]);
        }
        assert!((next.start_time - prev.start_time - prev.profile.duration).abs() < 1e-9);
        // Re-optimised for the fuel that is left: the same as planning that rotation alone.
        let mut now = sc.clone();
        for i in 0..4 {
            now[i].position = next.start_positions[i];
            now[i].fuel = next.fuel_initial[i];
        }
        let alone = plan(&now, &rotations[k..=k], &settings(100.0)).unwrap();
        assert!((alone.rotations[0].rotation_point - next.rotation_point).norm() < 1e-6);
    }
    // Rigid: distances between spacecraft are kept.
    let first = &p.rotations[0].start_positions;
    let last = &p.rotations[2].end_positions;
    for i in 0..4 {
        for j in 0..4 {
            assert!(((first[i] - first[j]).norm() - (last[i] - last[j]).norm()).abs() < 1e-9);
        }
    }
    let cumulative = p.cumulative_fuel_used();
    for i in 0..4 {
        assert!((1.0 - cumulative[i] - p.rotations[2].fuel_final[i]).abs() < 1e-15);
    }
}
