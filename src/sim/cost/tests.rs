use super::evaluation::{OnePass, PARALLEL_MIN_SPACECRAFT};
use super::formation::PlanarFormation;
use super::fuel::{CostSpec, FuelModel, Limit, PulseHint};
use super::moments::{MOMENTS, Moments};
use super::phi::{PHI_SERIES_MAX, PHI_SHORT_SERIES_MAX, phi, phi_series};
use crate::sim::model::{Cost, Spacecraft};
use crate::sim::profile::PulseEquation;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};

#[test]
fn phi_is_accurate() {
    // The series against the closed form where the latter is accurate enough, and against
    // t^2/2 - t^3/6 + t^4/12 where the rest is below an ulp.
    for t in [
        -0.125,
        -0.1,
        -1.0 / 64.0,
        -0.01,
        0.01,
        1.0 / 64.0,
        0.1,
        0.125,
    ] {
        let closed = (1.0 + t) * f64::ln_1p(t) - t;
        assert!((phi(t) - closed).abs() <= 1e-13 * closed, "{t}");
        assert!((phi_series(t, 16) - closed).abs() <= 1e-13 * closed, "{t}");
        assert!((phi_series(t, 8) - closed).abs() <= 1e-13 * closed || t.abs() > 1.0 / 64.0);
    }
    for t in [1e-7, -3e-6, 2e-5, -1e-9] {
        let series = t * t / 2.0 - t * t * t / 6.0 + t * t * t * t / 12.0;
        assert!((phi(t) - series).abs() <= 1e-15 * series, "{t}");
    }
    // Continuity where phi changes form.
    for t in [
        PHI_SHORT_SERIES_MAX,
        PHI_SERIES_MAX,
        -PHI_SHORT_SERIES_MAX,
        -PHI_SERIES_MAX,
    ] {
        let (below, above) = (phi(t), phi(t * (1.0 + 1e-15)));
        assert!(
            (below - above).abs() <= 1e-14 * below,
            "{t}: {below} vs {above}"
        );
    }
    assert_eq!(phi(-1.0), 1.0);
    assert!((phi(-1.0 + 1e-12) - 1.0).abs() < 1e-10);
    assert_eq!(phi(0.0), 0.0);
}

#[test]
fn the_parallel_cost_agrees_with_the_sequential_one() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let n = PARALLEL_MIN_SPACECRAFT + 1234;
    let sc: Vec<Spacecraft> = (0..n)
        .map(|i| Spacecraft {
            name: format!("{i}"),
            position: Vector3::new(
                500.0 * rng.random::<f64>() - 250.0,
                500.0 * rng.random::<f64>() - 250.0,
                0.0,
            ),
            mass: 50.0 + 150.0 * rng.random::<f64>(),
            max_thrust: 700e-6,
            fuel: if i == 0 {
                0.0
            } else {
                0.5 + rng.random::<f64>()
            },
            gamma: 0.000088673,
            burn_rate: 1.0,
            dry_mass: None,
            thrusters: None,
        })
        .collect();
    let f = PlanarFormation::new(&sc, &Vector3::z_axis());
    for (model, cost, mu) in [
        (
            FuelModel::Jgcd {
                equation: PulseEquation::new(1.3),
                duration: 60_000.0,
            },
            Cost::Entropy,
            100.0,
        ),
        (
            FuelModel::AccTradeOff {
                angle: 1.3,
                lambda: 1.0,
            },
            Cost::Pairwise,
            1e3,
        ),
    ] {
        let spec = CostSpec { model, cost, mu };
        for uv in [[0.0, 0.0], [30.0, -20.0], [-100.0, 80.0]] {
            let (rho2, p) = f.limits(uv, 0..n);
            let (rho2_l, p_l) = f.limits_lanes(uv, 0..n);
            assert_eq!(rho2, rho2_l);
            assert!((p - p_l).abs() <= 1e-12 * p, "{p} vs {p_l}");
            let k = spec.model.scale(rho2.sqrt(), p).unwrap();
            let totals = f.totals(k, p);
            // Spacecraft 0 starts empty: the point is infeasible unless it is left out.
            let seq = f.fuel_sums(uv, k, totals, 0..n);
            let lanes = f.fuel_sums_lanes(uv, k, totals, 0..n);
            assert_eq!(seq.is_some(), lanes.is_some());
            let (seq, lanes) = (
                f.fuel_sums(uv, k, totals, 1..n).unwrap(),
                f.fuel_sums_lanes(uv, k, totals, 1..n).unwrap(),
            );
            for q in 0..5 {
                assert!(
                    (seq[q] - lanes[q]).abs() <= 1e-11 * seq[q].abs().max(1e-300),
                    "sum {q}: {} vs {}",
                    seq[q],
                    lanes[q]
                );
            }
        }
    }
}

/// A seeded random formation of n spacecraft, fuel in [fuel_min, fuel_min + 1) kg.
fn random_formation(n: usize, seed: u64, gamma: f64, fuel_min: f64) -> Vec<Spacecraft> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|i| Spacecraft {
            name: format!("{i}"),
            position: Vector3::new(
                500.0 * rng.random::<f64>() - 250.0,
                500.0 * rng.random::<f64>() - 250.0,
                0.0,
            ),
            mass: 50.0 + 150.0 * rng.random::<f64>(),
            max_thrust: 700e-6,
            fuel: fuel_min + rng.random::<f64>(),
            gamma,
            burn_rate: 1.0,
            dry_mass: None,
            thrusters: None,
        })
        .collect()
}

/// The cases of `the_one_pass_sums_agree_with_the_sequential_ones`.
fn one_pass_cases() -> [(usize, f64, f64, Cost, &'static str); 7] {
    // (n, gamma, least fuel, cost, the path expected): gamma sets how much of its tank a
    // spacecraft burns, hence |t| (the moment series up to 1/64, a second pass beyond);
    // the last case burns more than the emptiest tank holds somewhere in the plane.
    [
        (1500, 0.000088673, 0.5, Cost::Entropy, "moments"),
        (
            PARALLEL_MIN_SPACECRAFT + 777,
            0.000088673,
            0.5,
            Cost::Entropy,
            "moments",
        ),
        (3000, 0.004, 0.5, Cost::Entropy, "relative entropy"),
        (
            PARALLEL_MIN_SPACECRAFT + 5,
            0.004,
            0.5,
            Cost::Entropy,
            "relative entropy",
        ),
        (2000, 0.000088673, 0.5, Cost::Pairwise, "moments"),
        (
            PARALLEL_MIN_SPACECRAFT + 1,
            0.004,
            0.5,
            Cost::Pairwise,
            "moments",
        ),
        (1100, 0.2, 0.001, Cost::Entropy, "fallback"),
    ]
}

#[test]
fn the_one_pass_sums_agree_with_the_sequential_ones() {
    let jgcd = FuelModel::Jgcd {
        equation: PulseEquation::new(1.3),
        duration: 60_000.0,
    };
    let cases = one_pass_cases();
    let mut fallbacks = 0;
    for (n, gamma, fuel_min, cost, expected) in cases {
        let sc = random_formation(n, n as u64, gamma, fuel_min);
        let f = PlanarFormation::new(&sc, &Vector3::z_axis());
        let spec = CostSpec {
            model: jgcd,
            cost,
            mu: 100.0,
        };
        for uv in [[0.0, 0.0], [30.0, -20.0], [-200.0, 180.0]] {
            let (rho2, p) = f.limits(uv, 0..n);
            let k = spec.model.scale(rho2.sqrt(), p).unwrap();
            let totals = f.totals(k, p);
            let exact = f.fuel_sums(uv, k, totals, 0..n);
            let one = f.one_pass_sums(uv, &spec, Limit::Max, &mut PulseHint::default());
            let (sums, path) = match one {
                OnePass::Sums(s, t) => {
                    assert!((t.used - totals.used).abs() <= 1e-12 * totals.used);
                    (s, "moments")
                }
                OnePass::RelativeEntropy {
                    mut sums,
                    beta,
                    xbar,
                    ..
                } => {
                    sums[2] = f.relative_entropy(uv, beta, xbar, 0..n);
                    (sums, "relative entropy")
                }
                OnePass::Fallback => {
                    // The two passes decide; J is theirs.
                    assert_eq!(expected, "fallback", "{n} {uv:?}");
                    fallbacks += 1;
                    assert_eq!(
                        f.shifted_cost(uv, &spec).to_bits(),
                        f.shifted_cost_two_pass(uv, &spec).to_bits()
                    );
                    continue;
                }
                OnePass::Infeasible => panic!("{n} {uv:?}: feasible"),
            };
            assert_eq!(path, expected, "{n} {uv:?}");
            let exact = exact.unwrap();
            let used: [usize; 3] = match cost {
                Cost::Entropy => [0, 1, 2],
                Cost::Pairwise => [0, 3, 4],
            };
            for q in used {
                let scale = if q == 4 {
                    totals.initial
                } else {
                    exact[q].abs()
                };
                assert!(
                    (sums[q] - exact[q]).abs() <= 1e-11 * scale,
                    "{n} {uv:?} sum {q}: {} vs {}",
                    sums[q],
                    exact[q]
                );
            }
            // And J itself, through whichever path `parts` takes.
            let j = f.shifted_cost(uv, &spec);
            let j_two = f.shifted_cost_two_pass(uv, &spec);
            assert!((j - j_two).abs() <= 1e-11 * j.abs(), "{j} vs {j_two}");
        }
    }
    assert!(fallbacks > 0);
}

#[test]
fn j_at_its_own_rho_is_j_and_grows_with_rho() {
    // N = 600 takes the sequential path, 3000 the one pass (gamma = 0.004: with the relative
    // entropy's second pass) and, asked to, the two passes.
    let spec = CostSpec {
        model: FuelModel::Jgcd {
            equation: PulseEquation::new(1.3),
            duration: 60_000.0,
        },
        cost: Cost::Entropy,
        mu: 100.0,
    };
    let mut finite = 0;
    for (n, gamma, fuel_min) in [
        (600, 0.000088673, 0.5),
        (3000, 0.000088673, 0.5),
        (3000, 0.004, 0.5),
    ] {
        let sc = random_formation(n, 77, gamma, fuel_min);
        let f = PlanarFormation::new(&sc, &Vector3::z_axis());
        for uv in [[0.0, 0.0], [30.0, -20.0], [-70.0, 45.0]] {
            let rho = (0..n)
                .map(|i| {
                    f.weight[i]
                        * f.weight[i]
                        * ((f.a[i] - uv[0]).powi(2) + (f.b[i] - uv[1]).powi(2))
                })
                .fold(0.0_f64, f64::max)
                .sqrt();
            let j = f.shifted_cost(uv, &spec);
            let mut hint = PulseHint::default();
            let at = |r: f64, hint: &mut PulseHint| f.shifted_cost_at_rho(uv, r, &spec, hint);
            assert_eq!(at(rho, &mut hint).to_bits(), j.to_bits(), "{n} {uv:?}");
            let two_pass = f.parts_by(uv, &spec, Limit::Given(rho), &mut hint, false);
            let two_pass = two_pass.map(|p| p.squares + spec.mu * p.equalising_change);
            let expected = f.shifted_cost_two_pass(uv, &spec);
            assert_eq!(
                two_pass.unwrap_or(f64::INFINITY).to_bits(),
                expected.to_bits()
            );
            if !j.is_finite() {
                continue;
            }
            finite += 1;
            // A larger rho asks for a longer pulse: more fuel, a larger J.
            let (below, above) = (
                at(rho * (1.0 - 1e-6), &mut hint),
                at(rho * (1.0 + 1e-6), &mut hint),
            );
            assert!(below < j && j < above, "{n} {uv:?}: {below} {j} {above}");
        }
    }
    assert_eq!(finite, 9);
}

#[test]
fn moving_moments_to_another_centre_is_exact() {
    // Moments of {1, 2, 4} (weights 1, 2, 1) about their mean, merged from two parts.
    let xs = [(1.0, 1.0), (2.0, 2.0), (4.0, 1.0)];
    let part = |pts: &[(f64, f64)]| {
        let w: f64 = pts.iter().map(|p| p.1).sum();
        let p: f64 = pts.iter().map(|p| p.0 * p.1).sum();
        let mean = p / w;
        Moments {
            burn_sum: p,
            central: std::array::from_fn(|n| {
                pts.iter()
                    .map(|&(x, w)| w * (x - mean).powi(n as i32))
                    .sum()
            }),
            ..Moments::EMPTY
        }
    };
    let merged = part(&xs[..1]).merge(part(&xs[1..]));
    let whole = part(&xs);
    for n in 0..MOMENTS {
        assert!(
            (merged.central[n] - whole.central[n]).abs()
                <= 1e-12 * whole.central[2].powf(n as f64 / 2.0).max(1.0),
            "{n}: {} vs {}",
            merged.central[n],
            whole.central[n]
        );
    }
}
