//! Benchmarks of a swarm's planning and reports (docs/performance.md, "Swarm scale"), for
//! N = 10^3, 10^4, 10^5 and 10^6 spacecraft of `scenes/swarm-10000.toml`:
//!
//! - `swarm/plan_json/N` and `swarm/plan_text/N`: the reports alone (`plan --json` through the
//!   streaming writer, the capped text), planning outside the timed part;
//! - `swarm_whole/plan_json/N` and `swarm_whole/plan_text/N`: what `pivot plan` does, from the
//!   scene's text to the report: parse, draw and check the spacecraft, plan, write.
//!
//! Run with `cargo bench --bench swarm` (a filter such as `swarm_whole` runs one group).

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

use pivot::report::{plan_text, write_plan_json};
use pivot::scene::Scene;
use pivot::sim::plan::ManeuverPlan;

const SIZES: [usize; 4] = [1_000, 10_000, 100_000, 1_000_000];

/// The text of the shipped swarm with `count` spacecraft.
fn swarm_text(count: usize) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/swarm-10000.toml");
    let text = std::fs::read_to_string(path).expect("the shipped scene");
    text.replace("count = 10000", &format!("count = {count}"))
}

/// The shipped swarm with `count` spacecraft, and its plan.
fn swarm(count: usize) -> (Scene, ManeuverPlan) {
    let scene = Scene::parse(&swarm_text(count), "swarm.toml").expect("it parses");
    let plan = scene.plan(&mut |_| {}).expect("it plans");
    (scene, plan)
}

/// The report of `text` as `pivot plan` makes it, JSON or text; its length in bytes.
fn whole(text: &str, json: bool, out: &mut Vec<u8>) -> usize {
    let scene = Scene::parse(text, "swarm.toml").expect("it parses");
    let plan = scene.plan(&mut |_| {}).expect("it plans");
    out.clear();
    if json {
        write_plan_json(&scene, &plan, out).expect("it serialises");
    } else {
        out.extend_from_slice(plan_text(&scene, &plan).as_bytes());
    }
    out.len()
}

fn reports(c: &mut Criterion) {
    let mut g = c.benchmark_group("swarm");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    for n in SIZES {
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

fn whole_runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("swarm_whole");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    for n in SIZES {
        let text = swarm_text(n);
        let mut out = Vec::new();
        g.throughput(Throughput::Elements(n as u64));
        for (name, json) in [("plan_text", false), ("plan_json", true)] {
            g.bench_with_input(BenchmarkId::new(name, n), &text, |b, text| {
                b.iter(|| whole(black_box(text), json, &mut out))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, reports, whole_runs);
criterion_main!(benches);
