//! Benchmarks of the planner against its performance targets; the numbers are in
//! docs/performance.md. Run with `cargo bench --bench planner`.

use std::f64::consts::FRAC_PI_2;
use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use rayon::prelude::*;

use pivot::sim::cost::{CostSpec, FuelModel, PlanarFormation, PulseHint};
use pivot::sim::engine::Integration;
use pivot::sim::model::{Cost, Model, PlanSettings, Rotation, Search, Spacecraft};
use pivot::sim::optimise::{local_minimum, nelder_mead_restarted, scan_box};
use pivot::sim::plan::{RotationPlan, plan_rotation};
use pivot::sim::profile::PulseEquation;

#[path = "peer/formation.rs"]
mod formation;

use formation::{DURATION, SIZES, random_formation, rotation, settings, spacecraft};

/// JGCD Table 1: positions, masses 200, 100, 50, 200 kg, 1 kg of fuel each.
fn table1() -> Vec<Spacecraft> {
    let positions = [
        [110.0, 0.0, 0.0],
        [0.0, 200.0, 0.0],
        [500.0, -500.0, 0.0],
        [-100.0, -100.0, 0.0],
    ];
    let masses = [200.0, 100.0, 50.0, 200.0];
    (0..4)
        .map(|i| spacecraft(i, positions[i], masses[i], 1.0))
        .collect()
}

fn jgcd_spec() -> CostSpec {
    CostSpec {
        model: FuelModel::Jgcd {
            equation: PulseEquation::new(FRAC_PI_2),
            duration: DURATION,
        },
        cost: Cost::Entropy,
        mu: 100.0,
    }
}

fn small(c: &mut Criterion) {
    let sc = table1();
    let rot = rotation();
    let formation = PlanarFormation::new(&sc, &rot.axis);
    let spec = jgcd_spec();
    let x = formation.centre_of_inverse_fuel_mass();
    let mut g = c.benchmark_group("n4");
    g.sample_size(50)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    g.bench_function("cost_eval", |b| {
        b.iter(|| black_box(&formation).cost(black_box(x), black_box(&spec)))
    });
    for (name, search) in [
        ("plan_local", Search::Local),
        ("plan_global", Search::Global),
    ] {
        let s = settings(search);
        g.bench_function(name, |b| b.iter(|| plan(black_box(&sc), &rot, &s)));
    }
    g.finish();
}

/// One rotation planned as the CLI plans it (first in its sequence, no dynamic point).
fn plan(sc: &[Spacecraft], rot: &Rotation, s: &PlanSettings) -> RotationPlan {
    plan_rotation(
        sc,
        rot,
        s,
        0,
        pivot::sim::plan::RotationStart::first(),
        Integration::default(),
    )
    .unwrap()
}

/// The local plan (`plan_rotation`, `Search::Local`) of seeded random formations of N = 10^3 to
/// 10^6 spacecraft (`n1k/plan_local` ... `n1m/plan_local`), and the optimiser alone as the plan
/// calls it (`optimise_cusp_newton`) and, up to N = 10^5, as it was
/// (`optimise_restarted_nelder_mead`: `nelder_mead_restarted` on the same J).
fn scaling(c: &mut Criterion) {
    for (n, seed, name) in SIZES {
        let sc = random_formation(n, seed);
        let rot = rotation();
        let s = settings(Search::Local);
        let mut g = c.benchmark_group(name);
        g.sample_size(10)
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(3));
        g.bench_function("plan_local", |b| b.iter(|| plan(black_box(&sc), &rot, &s)));
        optimiser_alone(&mut g, &PlanarFormation::new(&sc, &rot.axis), n <= 100_000);
        g.finish();
    }
}

/// The local search of `plan_rotation` by itself: from eq. 17, a first simplex of a tenth of
/// the formation, tolerance 1e-10 of it (as `sim::plan` sets them).
fn optimiser_alone(
    g: &mut criterion::BenchmarkGroup<criterion::measurement::WallTime>,
    f: &PlanarFormation,
    with_old: bool,
) {
    let spec = jgcd_spec();
    let (lo, hi) = scan_box(&f.a, &f.b);
    let scale = (hi[0] - lo[0]).max(hi[1] - lo[1]) / 1.5;
    let start = f.centre_of_inverse_fuel_mass();
    g.bench_function("optimise_cusp_newton", |b| {
        b.iter(|| local_minimum(black_box(f), &spec, start, 0.1 * scale, 1e-10 * scale))
    });
    if !with_old {
        return;
    }
    g.bench_function("optimise_restarted_nelder_mead", |b| {
        b.iter(|| {
            let mut hint = PulseHint::default();
            let mut j = |uv| black_box(f).shifted_cost_with_hint(uv, &spec, &mut hint);
            nelder_mead_restarted(&mut j, start, 0.1 * scale, 1e-10 * scale)
        })
    });
}

fn large(c: &mut Criterion) {
    let sc = random_formation(1_000_000, 11);
    let rot = rotation();
    let formation = PlanarFormation::new(&sc, &rot.axis);
    drop(sc);
    let spec = jgcd_spec();
    let x = formation.centre_of_inverse_fuel_mass();
    assert!(formation.cost(x, &spec).is_finite());
    let mut g = c.benchmark_group("n1m");
    g.sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    g.bench_function("cost_eval", |b| {
        b.iter(|| black_box(&formation).cost(black_box(x), black_box(&spec)))
    });
    // The same J by the two passes over memory that long formations used before the one-pass
    // evaluation (and that it falls back to).
    g.bench_function("cost_eval_two_pass", |b| {
        b.iter(|| black_box(&formation).shifted_cost_two_pass(black_box(x), black_box(&spec)))
    });
    // The floor: read every array one evaluation of J reads (a, b, weight, burn per fuel, fuel
    // and the entropy's slope) once and sum it, with 32 independent accumulators so that the adds
    // keep up with memory; on all cores and on one.
    let f = &formation;
    let arrays = f.arrays_read(spec.cost);
    g.bench_function("read_inputs", |b| {
        b.iter(|| {
            let n = black_box(f).len();
            let chunk = n.div_ceil(rayon::current_num_threads() * 4).max(4096);
            (0..n.div_ceil(chunk))
                .into_par_iter()
                .map(|k| {
                    let r = k * chunk..((k + 1) * chunk).min(n);
                    arrays.iter().map(|a| sum(&a[r.clone()])).sum::<f64>()
                })
                .sum::<f64>()
        })
    });
    g.bench_function("read_inputs_1thread", |b| {
        b.iter(|| arrays.iter().map(|a| sum(black_box(a))).sum::<f64>())
    });
    g.finish();
}

/// A sum with 32 lanes (vectorises, and enough independent adds to hide their latency even in
/// 512-bit registers; a plain fold is bound by the latency of one add).
fn sum(x: &[f64]) -> f64 {
    let mut lanes = [0.0_f64; 32];
    let chunks = x.chunks_exact(32);
    let rest: f64 = chunks.remainder().iter().sum();
    for c in chunks {
        for i in 0..32 {
            lanes[i] += c[i];
        }
    }
    lanes.iter().sum::<f64>() + rest
}

/// ACC conference geometry, dynamic rotation point, one 90 degree rotation in 20 000 RK4 steps
/// (case c: spacecraft 3 low on fuel, so the point moves).
fn dynamic(c: &mut Criterion) {
    let positions = [
        [0.0, 0.0, 0.0],
        [1000.0, 0.0, 0.0],
        [940.0, 342.0, 0.0],
        [940.0, -342.0, 0.0],
    ];
    let fuel = [1.0, 1.0, 0.5, 1.0];
    let sc: Vec<Spacecraft> = (0..4)
        .map(|i| spacecraft(i, positions[i], 100.0, fuel[i]))
        .collect();
    let rot = rotation();
    let s = PlanSettings {
        model: Model::AccDynamic,
        mu: 1e5,
        ..Default::default()
    };
    let integration = Integration {
        steps: 20_000,
        sample_every: 10,
    };
    let mut g = c.benchmark_group("dynamic");
    g.sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    g.bench_function("n4_20k_steps", |b| {
        b.iter(|| {
            plan_rotation(
                black_box(&sc),
                &rot,
                &s,
                0,
                pivot::sim::plan::RotationStart::first(),
                integration,
            )
            .unwrap()
        })
    });
    // The same flight from the point the first found: the integration alone.
    let start = plan_rotation(
        &sc,
        &rot,
        &s,
        0,
        pivot::sim::plan::RotationStart::first(),
        integration,
    )
    .unwrap()
    .rotation_point;
    let fixed = PlanSettings {
        rotation_point: pivot::sim::model::RotationPointChoice::Fixed(start),
        ..s.clone()
    };
    g.bench_function("n4_20k_steps_flight", |b| {
        b.iter(|| {
            plan_rotation(
                black_box(&sc),
                &rot,
                &fixed,
                0,
                pivot::sim::plan::RotationStart::first(),
                integration,
            )
            .unwrap()
        })
    });
    g.finish();
}

/// One pass over the 150 targets of `scenes/campaign-table1-150.toml` (repeat off), all three
/// strategies, with the minimal and the optimal roll, and with the order optimised.
fn campaign(c: &mut Criterion) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/campaign-table1-150.toml"
    );
    let text = std::fs::read_to_string(path).expect("the shipped campaign scene");
    let once = text.replace("repeat = true", "repeat = false");
    let minimal = pivot::scene::Scene::parse(&once, path).expect("campaign scene");
    let optimal = pivot::scene::Scene::parse(
        &once.replace("roll = \"minimal\"", "roll = \"optimal\""),
        path,
    )
    .expect("campaign scene, optimal roll");
    let ordered = pivot::scene::Scene::parse(
        &once.replace("order = \"given\"", "order = \"optimised\""),
        path,
    )
    .expect("campaign scene, optimised order");
    let mut g = c.benchmark_group("campaign150");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    g.bench_function("three_strategies_minimal_roll", |b| {
        b.iter(|| minimal.run_campaign(None, &|| {}).unwrap())
    });
    g.bench_function("three_strategies_optimal_roll", |b| {
        b.iter(|| optimal.run_campaign(None, &|| {}).unwrap())
    });
    // The order's choice (greedy, 2-opt/or-opt, the flights that confirm them), then the flights.
    g.bench_function("order_optimised_minimal_roll", |b| {
        b.iter(|| ordered.run_campaign(None, &|| {}).unwrap())
    });
    g.finish();
}

/// The least-fuel allocation of one force among twelve body thrusters (two per face of a cube,
/// canted 20 degrees), the linear programme a plan with thrusters solves at each instant.
fn thrusters(c: &mut Criterion) {
    use nalgebra::Vector3;
    use pivot::sim::thrusters::{Thruster, allocate, capability_used};
    let twelve = Thruster::canted_pairs(20f64.to_radians(), 350e-6);
    let force = Vector3::new(1.2e-4, -2.1e-4, 0.4e-4);
    let mut g = c.benchmark_group("thrusters");
    g.warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    g.bench_function("allocate_12", |b| {
        b.iter(|| allocate(black_box(&twelve), black_box(&force)).unwrap())
    });
    g.bench_function("capability_used_12", |b| {
        b.iter(|| capability_used(black_box(&twelve), black_box(&force)))
    });
    // JGCD Table 1 (90 degrees about z in 40000 s, mu = 100) with the twelve thrusters fixed in
    // every spacecraft's body: the optimal point, the profile and the exact fuel.
    let set = std::sync::Arc::new(pivot::sim::thruster_set::ThrusterSet::new(twelve.clone()));
    let sc: Vec<Spacecraft> = table1()
        .into_iter()
        .map(|s| Spacecraft {
            thrusters: Some(set.clone()),
            ..s
        })
        .collect();
    let rot = rotation();
    for (name, search) in [
        ("table1_12_plan_local", Search::Local),
        ("table1_12_plan_global", Search::Global),
    ] {
        let s = settings(search);
        g.bench_function(name, |b| b.iter(|| plan(black_box(&sc), &rot, &s)));
    }
    // 10^4 spacecraft, each with six thrusters along its body axes (Search::Auto: local).
    let six = Thruster::along_body_axes(1e-2);
    let six = std::sync::Arc::new(pivot::sim::thruster_set::ThrusterSet::new(six));
    let swarm: Vec<Spacecraft> = random_formation(10_000, 7)
        .into_iter()
        .map(|s| Spacecraft {
            thrusters: Some(six.clone()),
            ..s
        })
        .collect();
    g.sample_size(10);
    let s = settings(Search::Auto);
    g.bench_function("swarm_10000_six_plan", |b| {
        b.iter(|| plan(black_box(&swarm), &rot, &s))
    });
    g.finish();
}

/// Table 1 in orbit (the scenes orbit-geo.toml and orbit-heo-apogee.toml): the optimal point
/// with the orbit's thrust law, timing and quadrature.
fn orbits(c: &mut Criterion) {
    use pivot::sim::orbit::{Environment, Hold, Orbit, mean_motion_of_radius};
    let sc = table1();
    let geo = Environment {
        orbit: Some(Orbit::Circular {
            mean_motion: mean_motion_of_radius(42_164_000.0),
        }),
        hold: Hold::Lvlh,
    };
    let heo = Environment {
        orbit: Some(Orbit::Elliptic {
            semi_major_axis: 36_943_000.0,
            eccentricity: 0.81,
            true_anomaly: 165f64.to_radians(),
        }),
        hold: Hold::Inertial,
    };
    let mut g = c.benchmark_group("orbit");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    for (name, environment, duration) in [
        ("table1_geo_optimal", geo, 60000.0),
        ("table1_heo_apogee_optimal", heo, 30000.0),
    ] {
        let rot = Rotation {
            duration,
            ..rotation()
        };
        let s = PlanSettings {
            mu: 100.0,
            environment,
            ..Default::default()
        };
        g.bench_function(name, |b| b.iter(|| plan(black_box(&sc), &rot, &s)));
    }
    g.finish();
}

criterion_group!(
    benches, small, scaling, large, dynamic, campaign, thrusters, orbits
);
criterion_main!(benches);
