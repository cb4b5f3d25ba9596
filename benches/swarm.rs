//! Benchmarks of the reports of a swarm (docs/performance.md, "Swarm scale"): `plan --json`
//! serialised through the streaming writer, and the capped text report, for N = 10^3, 10^4 and
//! 10^5 spacecraft of `scenes/swarm-10000.toml`. Planning is outside the timed part. Run with
//! `cargo bench --bench swarm`.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

use pivot::report::{plan_text, write_plan_json};
use pivot::scene::Scene;
use pivot::sim::plan::ManeuverPlan;

/// The shipped swarm with `count` spacecraft, and its plan.
fn swarm(count: usize) -> (Scene, ManeuverPlan) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/swarm-10000.toml");
    let text = std::fs::read_to_string(path).expect("the shipped scene");
    let text = text.replace("count = 10000", &format!("count = {count}"));
    let scene = Scene::parse(&text, "swarm.toml").expect("it parses");
    let plan = scene.plan(&mut |_| {}).expect("it plans");
    (scene, plan)
}

fn reports(c: &mut Criterion) {
    let mut g = c.benchmark_group("swarm");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    for n in [1_000, 10_000, 100_000] {
        let (scene, plan) = swarm(n);
        let mut out = Vec::new();
        write_plan_json(&scene, &plan, &mut out).expect("it serialises");
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::new("plan_json", n), &plan, |b, plan| {
            b.iter(|| {
                out.clear();
                write_plan_json(&scene, black_box(plan), &mut out).expect("it serialises");
                out.len()
            })
        });
        g.bench_with_input(BenchmarkId::new("plan_text", n), &plan, |b, plan| {
            b.iter(|| plan_text(&scene, black_box(plan)).len())
        });
    }
    g.finish();
}

criterion_group!(benches, reports);
criterion_main!(benches);
