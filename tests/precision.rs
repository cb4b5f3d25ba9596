//! The conditioning of J: the optimiser minimises J - mu H0 (`PlanarFormation::shifted_cost`),
//! whose point-dependent part is computed without cancelling the constant H0 ~ -ln N, so that
//! the optimum is pinned down to far better than the 1e-5 of the formation size the paper's form
//! allows; the reported J is still the paper's.

mod common;

use std::path::Path;

use common::{Lcg, TABLE1_MASSES, table1};
use nalgebra::{Unit, Vector3};
use pivot::scene::Scene;
use pivot::sim::cost::{CostSpec, FuelModel, PlanarFormation, equalising_term_of};
use pivot::sim::model::{Cost, Search, Spacecraft};
use pivot::sim::profile::PulseEquation;

/// The largest side of the formation's bounding box in the plane of the rotation.
fn formation_size(f: &PlanarFormation) -> f64 {
    let span = |x: &[f64]| {
        x.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - x.iter().cloned().fold(f64::INFINITY, f64::min)
    };
    span(&f.a).max(span(&f.b))
}

fn default_scene() -> Scene {
    Scene::load(Path::new("scenes/default.toml")).unwrap()
}

fn jgcd_spec(scene: &Scene) -> CostSpec {
    CostSpec {
        model: FuelModel::Jgcd {
            equation: PulseEquation::new(scene.rotations[0].angle),
            duration: scene.rotations[0].duration,
        },
        cost: scene.plan.cost,
        mu: scene.plan.mu,
    }
}

#[test]
fn local_and_global_search_agree_on_the_default_scene() {
    let mut scene = default_scene();
    let f = PlanarFormation::new(&scene.spacecraft, &scene.rotations[0].axis);
    let size = formation_size(&f);
    let mut points = Vec::new();
    for search in [Search::Local, Search::Global] {
        scene.plan.search = search;
        let p = scene.plan(&mut |_| {}).unwrap();
        points.push(p.rotations[0].rotation_point);
    }
    let gap = (points[0] - points[1]).norm();
    assert!(
        gap <= 1e-9 * size,
        "local {} vs global {}: {gap:e} m apart ({:e} of {size} m)",
        points[0],
        points[1],
        gap / size
    );
}

/// Eq. 2 written out from the fuel used, as the planner computed it before: sum u^2 + mu sum
/// p ln p.
fn paper_cost(f: &PlanarFormation, uv: [f64; 2], spec: &CostSpec) -> Option<(f64, f64)> {
    let d: Vec<f64> = (0..f.len())
        .map(|i| (f.a[i] - uv[0]).hypot(f.b[i] - uv[1]))
        .collect();
    let rho = (0..f.len()).map(|i| f.weight[i] * d[i]).fold(0.0, f64::max);
    let burn_sum: f64 = (0..f.len()).map(|i| f.burn[i] * d[i]).sum();
    let k = spec.model.scale(rho, burn_sum)?;
    let used: Vec<f64> = (0..f.len()).map(|i| k * f.burn[i] * d[i]).collect();
    let fin: Vec<f64> = (0..f.len()).map(|i| f.fuel[i] - used[i]).collect();
    if fin.iter().any(|&x| x < 0.0) {
        return None;
    }
    let squares: f64 = used.iter().map(|u| u * u).sum();
    let term = equalising_term_of(spec.cost, &fin);
    // The scale of the sum, for a relative comparison that J's own cancellation cannot spoil.
    Some((squares + spec.mu * term, squares + spec.mu * term.abs()))
}

fn random_formation(rng: &mut Lcg, n: usize) -> Vec<Spacecraft> {
    (0..n)
        .map(|i| Spacecraft {
            name: format!("S{i}"),
            position: Vector3::new(
                rng.range(-500.0, 500.0),
                rng.range(-500.0, 500.0),
                rng.range(-50.0, 50.0),
            ),
            mass: rng.range(30.0, 300.0),
            max_thrust: 700e-6,
            fuel: if i == 1 && n > 5 {
                0.0
            } else {
                rng.range(0.05, 2.0)
            },
            gamma: rng.range(0.5e-4, 2e-4),
            burn_rate: 1.0,
            dry_mass: None,
            thrusters: None,
        })
        .collect()
}

#[test]
fn the_paper_cost_is_unchanged_and_the_shift_is_mu_h0() {
    let mut rng = Lcg(0xc057);
    let mut compared = 0;
    for case in 0..300 {
        // Below and above the vectorised threshold (1024) of J.
        let n = if case % 50 == 49 { 1500 } else { 2 + case % 9 };
        let sc = random_formation(&mut rng, n);
        let axis = Unit::new_normalize(Vector3::new(
            rng.range(-0.3, 0.3),
            rng.range(-0.3, 0.3),
            1.0,
        ));
        let angle = rng.range(0.2, 3.0);
        let model = match case % 3 {
            0 => FuelModel::Jgcd {
                equation: PulseEquation::new(angle),
                duration: rng.range(2e4, 2e5),
            },
            1 => FuelModel::AccTradeOff { angle, lambda: 1.0 },
            _ => FuelModel::AccFixedTime {
                angle,
                duration: rng.range(2e4, 2e5),
            },
        };
        let spec = CostSpec {
            model,
            cost: if case % 4 == 3 {
                Cost::Pairwise
            } else {
                Cost::Entropy
            },
            mu: [0.0, 1.0, 100.0, 1e5][case % 4],
        };
        let f = PlanarFormation::new(&sc, &axis);
        for _ in 0..4 {
            let uv = [rng.range(-600.0, 600.0), rng.range(-600.0, 600.0)];
            let j = f.cost(uv, &spec);
            let shifted = f.shifted_cost(uv, &spec);
            match paper_cost(&f, uv, &spec) {
                None => {
                    assert!(j.is_infinite() && shifted.is_infinite(), "case {case}");
                }
                Some((expected, scale)) => {
                    assert!(
                        (j - expected).abs() <= 1e-12 * scale,
                        "case {case}: J {j} vs {expected}"
                    );
                    let shift = match spec.cost {
                        Cost::Entropy => spec.mu * f.initial_entropy(),
                        Cost::Pairwise => 0.0,
                    };
                    assert!(
                        (shifted + shift - expected).abs() <= 1e-12 * scale,
                        "case {case}: shifted {shifted} + {shift} vs {expected}"
                    );
                    compared += 1;
                }
            }
        }
    }
    assert!(compared > 300, "{compared}");
}

/// H - H0 against the old form sum p ln p - sum p0 ln p0 where the usage is large enough for the
/// old form to be accurate, and against its second-order expansion where it is tiny.
#[test]
fn the_entropy_change_is_accurate_for_large_and_tiny_usage() {
    let mut rng = Lcg(0xe7);
    for case in 0..200 {
        let n = 2 + case % 7;
        let sc = random_formation(&mut rng, n);
        let f = PlanarFormation::new(&sc, &Vector3::z_axis());
        let uv = [rng.range(-300.0, 300.0), rng.range(-300.0, 300.0)];
        // AccFixedTime with a scale k ~ 1 / t_f^2: the duration sets the usage.
        let tiny = case % 2 == 0;
        let duration = if tiny { 1e9 } else { rng.range(3e3, 3e4) };
        let spec = CostSpec {
            model: FuelModel::AccFixedTime {
                angle: 1.0,
                duration,
            },
            cost: Cost::Entropy,
            mu: 1.0,
        };
        let d: Vec<f64> = (0..n)
            .map(|i| (f.a[i] - uv[0]).hypot(f.b[i] - uv[1]))
            .collect();
        let rho = (0..n).map(|i| f.weight[i] * d[i]).fold(0.0, f64::max);
        let Some(k) = spec.model.scale(rho, 0.0) else {
            continue;
        };
        let used: Vec<f64> = (0..n).map(|i| k * f.burn[i] * d[i]).collect();
        let fin: Vec<f64> = (0..n).map(|i| f.fuel[i] - used[i]).collect();
        if fin.iter().any(|&x| x < 0.0) {
            continue;
        }
        let squares: f64 = used.iter().map(|u| u * u).sum();
        let change = f.shifted_cost(uv, &spec) - squares;
        let h0 = equalising_term_of(Cost::Entropy, &f.fuel);
        if tiny {
            // Second order in u: -sum u g / S + sum f0 t^2 / (2 S0), t = (U f0 - u S0)/(f0 S).
            let (s0, u_total) = (f.fuel.iter().sum::<f64>(), used.iter().sum::<f64>());
            let s = s0 - u_total;
            let c0: f64 = f
                .fuel
                .iter()
                .map(|&x| if x > 0.0 { x * x.ln() } else { 0.0 })
                .sum();
            let (mut first, mut second) = (0.0, 0.0);
            for (&u, &f0) in used.iter().zip(&f.fuel) {
                if f0 > 0.0 {
                    first -= u * (f0.ln() - c0 / s0) / s;
                    let t = (u_total * f0 - u * s0) / (f0 * s);
                    second += f0 * t * t / 2.0 / s0;
                }
            }
            let expected = first + second;
            assert!(
                (change - expected).abs() <= 1e-7 * expected.abs() + 1e-300,
                "case {case}: {change:e} vs {expected:e}"
            );
            assert!(u_total / s0 < 1e-6, "{}", u_total / s0);
        } else {
            let expected = equalising_term_of(Cost::Entropy, &fin) - h0;
            assert!(
                (change - expected).abs() <= 1e-13 + 1e-12 * expected.abs(),
                "case {case}: {change:e} vs {expected:e}"
            );
        }
    }
}

/// The shifted J is smooth at the scale of 1e-6 m: central differences with steps of 1e-6 m and
/// 1e-3 m give the same gradient (the paper's form has rounding steps of 1e-14 in J, which at
/// 1e-6 m would swamp a gradient of about 1e-9 per metre).
#[test]
fn the_shifted_cost_is_smooth_at_micrometres() {
    let scene = default_scene();
    let spec = jgcd_spec(&scene);
    let mut checked = 0;
    for fuel in [[1.0; 4], [1.0, 0.7, 0.4, 1.2]] {
        let sc = table1(TABLE1_MASSES, fuel);
        let f = PlanarFormation::new(&sc, &scene.rotations[0].axis);
        let mut rng = Lcg(0x5300 + checked as u64);
        for _ in 0..40 {
            let x = [rng.range(-150.0, 150.0), rng.range(-150.0, 150.0)];
            let j = |dx: f64, dy: f64| f.shifted_cost([x[0] + dx, x[1] + dy], &spec);
            // The limiting spacecraft must stay the same over the stencil (J has a cusp where
            // it changes).
            let beta = |p: [f64; 2]| {
                (0..f.len())
                    .map(|i| (f.weight[i] * (f.a[i] - p[0]).hypot(f.b[i] - p[1]), i))
                    .fold((0.0, 0), |m, v| if v.0 > m.0 { v } else { m })
                    .1
            };
            let b0 = beta(x);
            if [[1e-2, 0.0], [-1e-2, 0.0], [0.0, 1e-2], [0.0, -1e-2]]
                .iter()
                .any(|d| beta([x[0] + d[0], x[1] + d[1]]) != b0)
            {
                continue;
            }
            for axis in 0..2 {
                let g = |h: f64| {
                    let (dx, dy) = if axis == 0 { (h, 0.0) } else { (0.0, h) };
                    (j(dx, dy) - j(-dx, -dy)) / (2.0 * h)
                };
                let (fine, coarse) = (g(1e-6), g(1e-3));
                assert!(
                    (fine - coarse).abs() <= 1e-5 * coarse.abs(),
                    "at {x:?}, axis {axis}: {fine:e} (1e-6 m) vs {coarse:e} (1e-3 m)"
                );
            }
            checked += 1;
        }
    }
    assert!(checked > 40, "{checked}");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 96, ..Default::default() })]

    /// J of a long formation from one pass over memory (moments of x = s |d| / f0) equals J from
    /// the two passes, whichever of its paths the point takes: the moment series, a second pass
    /// for the relative entropy (large burns), or the two passes near an empty tank.
    #[test]
    fn the_one_pass_cost_equals_the_two_pass_cost(
        n in 1024_usize..4000,
        seed in 0_u64..1_000_000,
        gamma_exp in -5.0_f64..-1.5,
        fuel_min in 0.01_f64..2.0,
        mu in proptest::sample::select(vec![0.0, 1.0, 100.0, 1e5]),
        pairwise in proptest::bool::ANY,
        u in -300.0_f64..300.0,
        v in -300.0_f64..300.0,
    ) {
        let mut rng = Lcg(2 * seed + 1);
        let sc: Vec<Spacecraft> = (0..n)
            .map(|i| Spacecraft {
                name: format!("SC{i}"),
                position: Vector3::new(
                    500.0 * rng.next() - 250.0,
                    500.0 * rng.next() - 250.0,
                    50.0 * rng.next(),
                ),
                mass: 50.0 + 150.0 * rng.next(),
                max_thrust: 700e-6,
                fuel: fuel_min + rng.next(),
                gamma: 10_f64.powf(gamma_exp),
                burn_rate: 1.0,
                dry_mass: None,
                thrusters: None,
            })
            .collect();
        let axis = Unit::new_normalize(Vector3::new(0.1, -0.2, 1.0));
        let f = PlanarFormation::new(&sc, &axis);
        let spec = CostSpec {
            model: FuelModel::Jgcd {
                equation: PulseEquation::new(1.2),
                duration: 50_000.0,
            },
            cost: if pairwise { Cost::Pairwise } else { Cost::Entropy },
            mu,
        };
        let (one, two) = (f.shifted_cost([u, v], &spec), f.shifted_cost_two_pass([u, v], &spec));
        proptest::prop_assert_eq!(one.is_finite(), two.is_finite());
        if one.is_finite() {
            proptest::prop_assert!(
                (one - two).abs() <= 1e-10 * one.abs().max(two.abs()),
                "one pass {} vs two passes {}", one, two
            );
        }
    }
}
