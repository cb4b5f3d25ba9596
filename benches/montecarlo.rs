//! Benchmarks of `pivot montecarlo` (docs/performance.md, "Monte Carlo"): one closed-loop run of
//! the Table 1 maneuver (N = 4, 20 000 RK4 steps) by the scalar engine, without and with
//! dispersions; one batch of eight dispersed runs in SIMD lanes on one thread (what `fly_runs`
//! flies); and 100 dispersed runs on rayon's threads. The same batch and 100 runs of the scene
//! with on/off thrusters (`hardware-onoff.toml`: six valves per spacecraft, pulses each 10 s
//! control period). One batch of eight runs of the campaign Monte Carlo scene, scalar and in
//! lanes. Run with `cargo bench --bench montecarlo`.

use std::hint::black_box;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, criterion_group, criterion_main};

use pivot::scene::Scene;
use pivot::sim::closed_loop::{SimulationOptions, simulate};
use pivot::sim::dispersion::Dispersions;
use pivot::sim::montecarlo::{MonteCarloSpec, fly_run, fly_runs};
use pivot::sim::plan::ManeuverPlan;

fn montecarlo(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/montecarlo-table1.toml");
    let scene = Scene::load(&path).expect("the shipped scene");
    let plan = scene.plan(&mut |_| {}).expect("it plans");
    let options = scene.simulation_options();
    let spec = scene.montecarlo;
    let zero = MonteCarloSpec {
        dispersions: Dispersions::NONE,
        ..spec
    };
    let mut g = c.benchmark_group("montecarlo");
    g.sample_size(20).measurement_time(Duration::from_secs(5));
    g.bench_function("simulate_with_samples", |b| {
        b.iter(|| simulate(black_box(&plan), &options, &mut |_| {}))
    });
    g.bench_function("one_run_no_dispersion", |b| {
        b.iter(|| fly_run(black_box(&plan), &options, &zero, 0))
    });
    let mut run = 0;
    g.bench_function("one_run_dispersed", |b| {
        b.iter(|| {
            run += 1;
            fly_run(black_box(&plan), &options, &spec, run)
        })
    });
    batched(&mut g, "", &plan, &options, &spec);
    g.finish();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/hardware-onoff.toml");
    let scene = Scene::load(&path).expect("the shipped scene");
    let plan = scene.plan(&mut |_| {}).expect("it plans");
    let mut g = c.benchmark_group("montecarlo");
    g.sample_size(20).measurement_time(Duration::from_secs(5));
    batched(
        &mut g,
        "onoff_",
        &plan,
        &scene.simulation_options(),
        &scene.montecarlo,
    );
    g.finish();
}

/// Eight dispersed runs in SIMD lanes on one thread, then 100 on rayon's threads.
fn batched(
    g: &mut BenchmarkGroup<WallTime>,
    prefix: &str,
    plan: &ManeuverPlan,
    options: &SimulationOptions,
    spec: &MonteCarloSpec,
) {
    let stop = AtomicBool::new(false);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut first = 0;
    g.bench_function(
        format!("{prefix}8_dispersed_runs_batched_one_thread"),
        |b| {
            b.iter(|| {
                first += 8;
                one.install(|| {
                    fly_runs(
                        black_box(plan),
                        options,
                        spec,
                        first..first + 8,
                        &stop,
                        &|| {},
                    )
                })
            })
        },
    );
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function(format!("{prefix}100_dispersed_runs"), |b| {
        b.iter(|| fly_runs(black_box(plan), options, spec, 0..100, &stop, &|| {}))
    });
}

/// One batch of eight dispersed runs of the campaign Monte Carlo scene (every strategy's
/// retargets until a tank reaches its reserve): each run alone on the scalar engine, and the
/// eight side by side in lanes (what `pivot montecarlo` flies).
fn campaign(c: &mut Criterion) {
    use pivot::sim::montecarlo::campaign::{CampaignFlights, fly_campaign_batch, fly_campaign_run};
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/montecarlo-campaign-acc-planar.toml");
    let scene = Scene::load(&path).expect("the shipped scene");
    let result = scene.run_campaign(None, &|| {}).expect("it plans");
    let flights = CampaignFlights::new(&result, &scene.plan);
    let options = scene.simulation_options();
    let spec = scene.montecarlo;
    let go = AtomicBool::new(false);
    let runs: Vec<u64> = (0..8).collect();
    let mut g = c.benchmark_group("montecarlo");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("campaign_8_runs_scalar", |b| {
        b.iter(|| {
            runs.iter()
                .map(|&r| fly_campaign_run(black_box(&flights), &options, &spec, (r, &go)))
                .collect::<Vec<_>>()
        })
    });
    g.bench_function("campaign_8_runs_lanes", |b| {
        b.iter(|| fly_campaign_batch(black_box(&flights), &options, &spec, &runs, &go))
    });
    g.finish();
}

criterion_group!(benches, montecarlo, campaign);
criterion_main!(benches);
