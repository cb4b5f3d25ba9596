//! Benchmarks of the planner against its performance targets; the numbers are in
//! docs/performance.md. Run with `cargo bench --bench planner`.

use std::f64::consts::FRAC_PI_2;
use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;

use pivot::sim::cost::{CostSpec, FuelModel, PlanarFormation};
use pivot::sim::engine::Integration;
use pivot::sim::model::{Cost, Model, PlanSettings, Rotation, Search, Spacecraft};
use pivot::sim::plan::plan_rotation;
use pivot::sim::profile::PulseEquation;

const DURATION: f64 = 40_000.0;

fn spacecraft(i: usize, position: [f64; 3], mass: f64, fuel: f64) -> Spacecraft {
    Spacecraft {
        name: format!("SC{}", i + 1),
        position: Vector3::from(position),
        mass,
        max_thrust: 700e-6,
        fuel,
        gamma: 0.000088673,
        burn_rate: 1.0,
    }
}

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

/// A seeded random formation of n spacecraft in a 500 m square of the x-y plane.
fn random_formation(n: usize, seed: u64) -> Vec<Spacecraft> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|i| {
            let x = 500.0 * rng.random::<f64>() - 250.0;
            let y = 500.0 * rng.random::<f64>() - 250.0;
            let z = 100.0 * rng.random::<f64>() - 50.0;
            let mass = 50.0 + 150.0 * rng.random::<f64>();
            let fuel = 0.5 + rng.random::<f64>();
            spacecraft(i, [x, y, z], mass, fuel)
        })
        .collect()
}

fn rotation() -> Rotation {
    Rotation::from_axis_angle(Vector3::z(), 90.0, DURATION).unwrap()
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

fn settings(search: Search) -> PlanSettings {
    PlanSettings {
        model: Model::Jgcd,
        mu: 100.0,
        cost: Cost::Entropy,
        search,
        ..Default::default()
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
        g.bench_function(name, |b| {
            b.iter(|| {
                plan_rotation(
                    black_box(&sc),
                    &rot,
                    &s,
                    0,
                    0.0,
                    None,
                    Integration::default(),
                )
                .unwrap()
            })
        });
    }
    g.finish();
}

fn medium(c: &mut Criterion) {
    let sc = random_formation(10_000, 7);
    let rot = rotation();
    let s = settings(Search::Local);
    let mut g = c.benchmark_group("n10k");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    g.bench_function("plan_local", |b| {
        b.iter(|| {
            plan_rotation(
                black_box(&sc),
                &rot,
                &s,
                0,
                0.0,
                None,
                Integration::default(),
            )
            .unwrap()
        })
    });
    g.finish();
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
        b.iter(|| plan_rotation(black_box(&sc), &rot, &s, 0, 0.0, None, integration).unwrap())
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

criterion_group!(benches, small, medium, large, dynamic, campaign);
criterion_main!(benches);
