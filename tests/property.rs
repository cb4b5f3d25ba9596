//! Plans of random formations over many orders of magnitude (masses, thrusts, gamma, fuel,
//! distances and durations log-uniform, within and slightly beyond the scene's ranges; random
//! axes and angles; both costs; mu from 0 to 1e6). Each scene goes through the scene's validation
//! (a TOML text, as a user writes it) and then the planner. Every case either fails with a clean
//! one-line error, or its plan is finite, conserves fuel, has t_f >= t_f,min and its analytic fuel
//! (eq. 16 corrected) agrees with a Gauss-Legendre quadrature of the thrust law to 1e-9.

use pivot::scene::Scene;
use pivot::sim::engine::Integration;
use pivot::sim::plan::{ManeuverPlan, PlanError, plan_sequence};
use pivot::sim::profile::Profile;
use proptest::prelude::*;
use proptest::strategy::ValueTree;

/// 10^e for e uniform in [lo, hi].
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..hi).prop_map(|e: f64| 10f64.powf(e))
}

#[derive(Clone, Debug)]
struct Case {
    /// [mass, thrust, gamma, fuel] and a position in [-1, 1]^3 (times `scale`) per spacecraft.
    spacecraft: Vec<([f64; 4], [f64; 3])>,
    /// m.
    scale: f64,
    axis: [f64; 3],
    angle_deg: f64,
    duration: f64,
    entropy: bool,
    mu: f64,
}

/// Exponents (base 10) of each drawn number's range: mass, thrust, gamma, fuel, the formation's
/// scale and the duration, as src/limits.rs allows them.
const RANGES: [(f64, f64); 6] = [
    (-3.0, 9.0),
    (-9.0, 6.0),
    (-9.0, 3.0),
    (-3.0, 9.0),
    (-2.5, 9.0),
    (-3.0, 9.0),
];

fn case() -> impl Strategy<Value = Case> {
    let e = |k: usize| RANGES[k].0..RANGES[k].1;
    let one = (
        prop::array::uniform4(0.0..1.0f64),
        prop::array::uniform3(-1.0..1.0f64),
    );
    // One case in four takes one number of its first spacecraft (or its scale or duration) up
    // to a factor of 10 past an end of its range.
    let beyond = prop_oneof![
        3 => Just(None),
        1 => (0..6usize, any::<bool>(), 0.001..1.0f64).prop_map(Some),
    ];
    (
        prop::collection::vec(one, 2..=64),
        (e(4), e(5), beyond),
        prop::array::uniform3(-1.0..1.0f64),
        0.5..360.0f64,
        any::<bool>(),
        prop_oneof![Just(0.0), log_uniform(-3.0, 6.0)],
    )
        .prop_map(
            |(sc, (scale, duration, beyond), axis, angle_deg, entropy, mu)| {
                // Each of the four numbers log-uniform over its whole range.
                let mut sc: Vec<([f64; 4], [f64; 3])> = sc
                    .into_iter()
                    .map(|(u, p)| {
                        let x = std::array::from_fn(|k| {
                            RANGES[k].0 + u[k] * (RANGES[k].1 - RANGES[k].0)
                        });
                        (x, p)
                    })
                    .collect();
                let mut exponents = [scale, duration];
                if let Some((k, high, past)) = beyond {
                    let v = if high {
                        RANGES[k].1 + past
                    } else {
                        RANGES[k].0 - past
                    };
                    match k {
                        0..=3 => sc[0].0[k] = v,
                        _ => exponents[k - 4] = v,
                    }
                }
                Case {
                    spacecraft: sc
                        .into_iter()
                        .map(|(x, p)| (x.map(|v| 10f64.powf(v)), p))
                        .collect(),
                    scale: 10f64.powf(exponents[0]),
                    axis,
                    angle_deg,
                    duration: 10f64.powf(exponents[1]),
                    entropy,
                    mu,
                }
            },
        )
}

/// The scene a user would write for `case`, with rotation duration `duration`.
fn scene_text(case: &Case, duration: f64) -> String {
    let mut t = String::from("name = \"property\"\n");
    for (i, ([m, tau, g, f], p)) in case.spacecraft.iter().enumerate() {
        let p = p.map(|c| c * case.scale);
        t += &format!(
            "[[spacecraft]]\nname = \"S{i}\"\nposition = [{:e}, {:e}, {:e}]\nmass = {m:e}\nmax_thrust = {tau:e}\ngamma = {g:e}\nfuel = {f:e}\n",
            p[0], p[1], p[2]
        );
    }
    let [x, y, z] = case.axis;
    t += &format!(
        "[[rotation]]\naxis = [{x:e}, {y:e}, {z:e}]\nangle_deg = {}\nduration = {duration:e}\n",
        case.angle_deg
    );
    let cost = if case.entropy { "entropy" } else { "pairwise" };
    t += &format!(
        "[plan]\nmodel = \"jgcd\"\nmu = {:e}\ncost = \"{cost}\"\n",
        case.mu
    );
    t
}

/// A clean error: one line, no inf or NaN in it.
fn clean(message: &str) -> Result<(), TestCaseError> {
    prop_assert!(!message.contains('\n'), "two lines: {message}");
    for bad in ["inf", "NaN"] {
        let words = message.split(|c: char| !c.is_alphanumeric());
        prop_assert!(words.clone().all(|w| w != bad), "{bad} in: {message}");
    }
    prop_assert!(!message.is_empty());
    Ok(())
}

/// The integral of |phi''| + phi'^2 over the rotation by 5-point Gauss-Legendre on each phase of
/// the profile (the integrand is a polynomial of degree 2 on each, so the rule is exact up to
/// rounding): the fuel per unit gamma M ||d|| of the thrust law itself.
fn quadrature(p: &Profile) -> f64 {
    const X: [f64; 5] = [
        0.0,
        -0.538_469_310_105_683_1,
        0.538_469_310_105_683_1,
        -0.906_179_845_938_664,
        0.906_179_845_938_664,
    ];
    const W: [f64; 5] = [
        0.568_888_888_888_888_9,
        0.478_628_670_499_366_5,
        0.478_628_670_499_366_5,
        0.236_926_885_056_189_1,
        0.236_926_885_056_189_1,
    ];
    let (tw, tf) = (p.pulse_width, p.duration);
    let f = |t: f64| p.acceleration_at(t).abs() + p.rate_at(t).powi(2);
    let rule = |a: f64, b: f64| {
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        // Interior nodes only: the phase's own polynomial, never the jump at its ends.
        half * X
            .iter()
            .zip(W)
            .map(|(x, w)| w * f(mid + half * x))
            .sum::<f64>()
    };
    // The spin-down mirrors the spin-up (eq. 7: phi'(t_f - s) = phi'(s)); its nodes, written as
    // t_f - s, would lose s to the rounding of t_f when the pulse is a tiny part of t_f.
    let coast = if tf - tw > tw { rule(tw, tf - tw) } else { 0.0 };
    2.0 * rule(0.0, tw) + coast
}

/// What a successful plan must satisfy.
fn check_plan(plan: &ManeuverPlan) -> Result<(), TestCaseError> {
    for r in &plan.rotations {
        let p = &r.profile;
        let numbers = [r.tf_min, r.k, r.cost, p.angular_acceleration, p.pulse_width];
        prop_assert!(numbers.iter().all(|v| v.is_finite()), "{numbers:?}");
        prop_assert!(p.angular_acceleration > 0.0);
        prop_assert!(
            p.duration >= r.tf_min * (1.0 - 1e-9),
            "t_f {} < t_f,min {}",
            p.duration,
            r.tf_min
        );
        let per_unit = quadrature(p);
        for (i, sc) in plan.spacecraft.iter().enumerate() {
            let (u, f0, f1) = (r.fuel_used[i], r.fuel_initial[i], r.fuel_final[i]);
            prop_assert!(u.is_finite() && f1.is_finite() && u >= 0.0 && f1 >= 0.0);
            prop_assert!(
                (f0 - u - f1).abs() <= 4.0 * f64::EPSILON * f0,
                "{f0} - {u} != {f1}"
            );
            let numerical = per_unit * sc.gamma * sc.mass * r.distances[i];
            let scale = u.abs().max(numerical.abs());
            prop_assert!(
                (u - numerical).abs() <= 1e-9 * scale,
                "spacecraft {i}: analytic {u} against numerical {numerical}"
            );
            let end = r.end_positions[i];
            prop_assert!(end.iter().all(|c| c.is_finite()));
        }
    }
    Ok(())
}

/// Plans `case`; a duration below t_f,min is retried once at 1.5 t_f,min (as a user would),
/// so that most cases reach the planner's numbers. Returns whether a plan came out.
fn run(case: &Case) -> Result<bool, TestCaseError> {
    let mut duration = case.duration;
    for _ in 0..2 {
        let scene = match Scene::parse(&scene_text(case, duration), "property.toml") {
            Ok(s) => s,
            Err(e) => {
                clean(&e.to_string())?;
                return Ok(false);
            }
        };
        let planned = plan_sequence(
            &scene.name,
            &scene.spacecraft,
            &scene.rotations,
            &scene.plan,
            Integration::default(),
            &mut |_| {},
        );
        match planned {
            Ok(plan) => {
                check_plan(&plan)?;
                return Ok(true);
            }
            Err(PlanError::DurationTooShort { tf_min, .. }) if duration == case.duration => {
                prop_assert!(tf_min.is_finite() && tf_min > 0.0, "t_f,min {tf_min}");
                duration = 1.5 * tf_min;
            }
            Err(e) => {
                clean(&e.to_string())?;
                clean(&scene.plan(&mut |_| {}).unwrap_err().to_string())?;
                return Ok(false);
            }
        }
    }
    Ok(false)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn every_plan_is_a_clean_error_or_finite_conserving_and_its_fuel_integrates(c in case()) {
        run(&c)?;
    }
}

/// The cases above are not all refused: of a fixed seed's cases, at least one in ten reaches the
/// planner's numbers (the others are refused cleanly, mostly as t_f,min beyond the longest
/// duration or a tank too small: extreme formations are extreme).
#[test]
fn most_random_cases_are_planned() {
    use proptest::test_runner::{Config, TestRng, TestRunner};
    let mut runner = TestRunner::new_with_rng(
        Config::default(),
        TestRng::deterministic_rng(proptest::test_runner::RngAlgorithm::ChaCha),
    );
    let (mut planned, total) = (0, 100);
    for _ in 0..total {
        let c = case().new_tree(&mut runner).unwrap().current();
        planned += usize::from(run(&c).unwrap());
    }
    assert!(planned * 10 >= total, "only {planned} of {total} planned");
}
