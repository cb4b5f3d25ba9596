//! Renderer frames: one 1280x720 frame of the default scene (render + readback), the same with
//! PNG encoding, and a frame of the 10 000-spacecraft swarm. GL backend (Mesa llvmpipe), as the
//! README's test command; `PIVOT_BENCH_BACKEND=vulkan` for lavapipe. Also the CPU layer alone:
//! building the swarm's `Frame` (no device). `swarm_frames/N` renders a frame of the swarm scene
//! with N = 10^3 ... 10^6 spacecraft (spheres up to `limits::SWARM_POINT_CLOUD`, a point cloud
//! past it), the scene planned and the statics sampled outside the timing.

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use image::ImageEncoder;
use pivot::render::{
    Backend, CameraMove, CameraOptions, Frame, Layers, RenderOptions, Renderer, SceneStatics,
    ViewTarget,
};
use pivot::scene::Scene;
use pivot::sim::snapshot::Timeline;

fn timeline(file: &str) -> Box<dyn Timeline> {
    let scene = Scene::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenes")
            .join(file),
    )
    .unwrap();
    let plan = scene.plan(&mut |_| {}).unwrap();
    scene.timeline(plan, false)
}

/// `scenes/swarm-10000.toml` with `count` spacecraft.
fn swarm_of(count: usize) -> Box<dyn Timeline> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/swarm-10000.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let text = text.replace("count = 10000", &format!("count = {count}"));
    let scene = Scene::parse(&text, &format!("swarm-{count}.toml")).unwrap();
    let plan = scene.plan(&mut |_| {}).unwrap();
    scene.timeline(plan, false)
}

/// A 1280x720 frame of the swarm of 10^3 ... 10^6 (render and readback, no PNG).
fn swarm_frames(c: &mut Criterion) {
    let Some(mut r) = renderer() else { return };
    let mut image = image::RgbaImage::new(1280, 720);
    let mut g = c.benchmark_group("swarm_frames");
    g.sample_size(10);
    for n in [1_000, 10_000, 100_000, 1_000_000] {
        let tl = swarm_of(n);
        let d = tl.info().duration();
        r.statics(tl.as_ref());
        let mut k = 0usize;
        g.bench_function(format!("{n}"), |b| {
            b.iter(|| {
                k += 1;
                r.render_into(tl.as_ref(), d * (k % 31) as f64 / 30.0, &mut image)
                    .unwrap();
            })
        });
        r.clear_cache();
    }
    g.finish();
}

fn renderer() -> Option<Renderer> {
    let backend = match std::env::var("PIVOT_BENCH_BACKEND").as_deref() {
        Ok("vulkan") => Backend::Vulkan,
        _ => Backend::Gl,
    };
    match Renderer::new(&RenderOptions {
        backend,
        ..RenderOptions::default()
    }) {
        Ok(r) => Some(r),
        Err(e) => {
            eprintln!("no renderer, skipping the render benches: {e}");
            None
        }
    }
}

fn frames(c: &mut Criterion) {
    let Some(mut r) = renderer() else { return };
    let tl = timeline("default.toml");
    let d = tl.info().duration();
    let mut g = c.benchmark_group("render_1280x720");
    g.sample_size(30);
    let mut k = 0usize;
    let mut image = image::RgbaImage::new(1280, 720);
    g.bench_function("frame_default_scene", |b| {
        b.iter(|| {
            k += 1;
            r.render_into(tl.as_ref(), d * (k % 97) as f64 / 96.0, &mut image)
                .unwrap();
        })
    });
    let mut png = Vec::with_capacity(1 << 20);
    g.bench_function("frame_and_png_default_scene", |b| {
        b.iter(|| {
            k += 1;
            r.render_into(tl.as_ref(), d * (k % 97) as f64 / 96.0, &mut image)
                .unwrap();
            png.clear();
            image::codecs::png::PngEncoder::new_with_quality(
                &mut png,
                image::codecs::png::CompressionType::Fast,
                image::codecs::png::FilterType::Sub,
            )
            .write_image(image.as_raw(), 1280, 720, image::ExtendedColorType::Rgba8)
            .unwrap();
        })
    });
    let swarm = timeline("swarm-10000.toml");
    let ds = swarm.info().duration();
    g.sample_size(10);
    g.bench_function("frame_swarm_10000", |b| {
        b.iter(|| {
            k += 1;
            r.render_into(swarm.as_ref(), ds * (k % 31) as f64 / 30.0, &mut image)
                .unwrap();
        })
    });
    g.finish();
}

/// The CPU layer alone: the swarm's frame as plain data (instances, lines, labels, layout).
fn frame_build(c: &mut Criterion) {
    let swarm = timeline("swarm-10000.toml");
    let ds = swarm.info().duration();
    let st = SceneStatics::new(swarm.as_ref());
    let layers = Layers::default();
    let opts = CameraOptions::default();
    let view = ViewTarget::framed(&st, &opts, &layers, (1280, 720), CameraMove::default());
    let snap = swarm.snapshot(0.5 * ds);
    c.bench_function("frame_build_swarm_10000", |b| {
        b.iter(|| Frame::build(&st, &snap, &view, &layers))
    });
}

criterion_group!(benches, frames, frame_build, swarm_frames);
criterion_main!(benches);
