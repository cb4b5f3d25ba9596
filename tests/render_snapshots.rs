//! Image snapshot tests. The GL backend (llvmpipe here, no install needed) is the default, with
//! goldens in tests/snapshots/gl/; `PIVOT_TEST_BACKEND=vulkan` runs the lavapipe set in
//! tests/snapshots/vulkan/ (backends differ slightly, so each has its own goldens).
//! Regenerate with `UPDATE_SNAPSHOTS=1 cargo test --test snapshots`.

use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

mod common;

use common::scene_timeline;
use pivot::render::testing::{Tolerance, check_not_blank, check_snapshot};
use pivot::render::{BackendChoice, CameraOptions, RenderOptions, Renderer};
use pivot::sim::snapshot::Timeline;

const W: u32 = 480;
const H: u32 = 270;

fn renderer() -> &'static Mutex<Renderer> {
    static R: OnceLock<Mutex<Renderer>> = OnceLock::new();
    R.get_or_init(|| {
        let opts = RenderOptions {
            width: W,
            height: H,
            backend: backend().1,
            ..Default::default()
        };
        Mutex::new(
            Renderer::new(&opts)
                .unwrap_or_else(|e| panic!("snapshot tests need the {} backend: {e}", backend().0)),
        )
    })
}

fn backend() -> (&'static str, BackendChoice) {
    match std::env::var("PIVOT_TEST_BACKEND").as_deref() {
        Ok("vulkan") => ("vulkan", BackendChoice::Vulkan),
        _ => ("gl", BackendChoice::Gl),
    }
}

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/snapshots")
        .join(backend().0)
}

fn snapshot(name: &str, tl: &dyn Timeline, t: f64, camera: CameraOptions) {
    let mut r = renderer().lock().unwrap_or_else(|p| p.into_inner());
    r.set_camera(camera).unwrap();
    let img = r.render(tl, t).unwrap();
    let bodies = r.expected_bodies(tl, t);
    assert!(!bodies.is_empty() || tl.info().spacecraft_names.is_empty());
    // Never accept a blank or broken image as a golden.
    check_not_blank(&img, 300, &bodies).unwrap_or_else(|e| panic!("{name}: {e}"));
    let tol = Tolerance {
        channel_threshold: 3,
        max_differing_pixels: (W * H / 1000) as usize,
    };
    check_snapshot(&dir(), name, &img, tol).unwrap_or_else(|e| panic!("{e}"));
}

fn persp() -> CameraOptions {
    CameraOptions::default()
}

#[test]
fn table1_start() {
    snapshot(
        "table1_start",
        &scene_timeline("default.toml", false),
        0.0,
        persp(),
    );
}

#[test]
fn table1_mid_spin_up() {
    snapshot(
        "table1_mid_spin_up",
        &scene_timeline("default.toml", false),
        900.0,
        persp(),
    );
}

#[test]
fn table1_end() {
    snapshot(
        "table1_end",
        &scene_timeline("default.toml", false),
        40_000.0,
        persp(),
    );
}

#[test]
fn dynamic_point_mid() {
    snapshot(
        "dynamic_point_mid",
        &scene_timeline("acc-dynamic-c.toml", false),
        500.0,
        persp(),
    );
}

#[test]
fn near_empty_late() {
    snapshot(
        "near_empty_late",
        &scene_timeline("fault-sc3-runs-dry.toml", true),
        18_500.0,
        persp(),
    );
}

#[test]
fn runs_dry_late() {
    snapshot(
        "runs_dry_late",
        &scene_timeline("fault-sc3-runs-dry.toml", true),
        38_000.0,
        persp(),
    );
}

#[test]
fn top_view_mid() {
    let cam = CameraOptions {
        top_view: true,
        ..Default::default()
    };
    snapshot(
        "top_view_mid",
        &scene_timeline("default.toml", false),
        20_000.0,
        cam,
    );
}
