//! The interactive viewer (`pivot view`) under Xvfb, driven by its scripted mode.
//!
//! * The window's own presented frame, at a scrubbed time, equals the headless render of the same
//!   scene, time, size and camera (3-D view region, snapshot tolerance).
//! * Editing mu re-plans: the plan panel's rotation point is the planner's for the new mu.
//! * Without a display it says so and names `pivot render`.
//!
//! Needs `xvfb-run` (package xvfb); without it the window tests print a notice and pass.
//! The backend is GL (llvmpipe) unless `PIVOT_TEST_BACKEND=vulkan` (lavapipe).

use std::path::{Path, PathBuf};
use std::process::Command;

use pivot::render::testing::{Tolerance, compare};
use pivot::render::{BackendChoice, RenderOptions, Renderer};
use pivot::render_job::{RenderArgs, render_options, timeline_for};
use pivot::scene::Scene;

const BIN: &str = env!("CARGO_BIN_EXE_pivot");

fn backend() -> (&'static str, BackendChoice) {
    match std::env::var("PIVOT_TEST_BACKEND").as_deref() {
        Ok("vulkan") => ("vulkan", BackendChoice::Vulkan),
        _ => ("gl", BackendChoice::Gl),
    }
}

fn have_xvfb() -> bool {
    let ok = Command::new("sh")
        .args(["-c", "command -v xvfb-run"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !ok {
        eprintln!(
            "NOTICE: xvfb-run is not installed (apt-get install xvfb): viewer window test skipped"
        );
    }
    ok
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pivot-viewer-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `pivot view SCENE --script` under Xvfb (one at a time: `xvfb-run -a` picks a free
/// display number, which races when several start together).
fn view(scene: &Path, script: &str, dir: &Path, size: &str) -> std::process::Output {
    static ONE: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _one = ONE.lock().unwrap_or_else(|p| p.into_inner());
    let s = dir.join("script.txt");
    std::fs::write(&s, script).unwrap();
    let out = Command::new("timeout")
        .arg("300")
        .args(["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24"])
        .arg(BIN)
        .arg("view")
        .arg(scene)
        .arg("--script")
        .arg(&s)
        .args(["--backend", backend().0, "--size", size])
        .current_dir(dir)
        .output()
        .expect("xvfb-run runs");
    assert!(
        out.status.success(),
        "pivot view failed ({}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
}

#[test]
fn window_frame_matches_the_headless_render() {
    if !have_xvfb() {
        return;
    }
    let dir = scratch("frame");
    let scene = scene_path("jgcd-simulation-90deg-mu100.toml");
    let t = 37.5;
    let shot = dir.join("window.png");
    view(
        &scene,
        &format!("1 time {t}\n3 screenshot {}\n4 quit\n", shot.display()),
        &dir,
        "1100x700",
    );
    let window = image::open(&shot).unwrap().to_rgba8();
    assert_eq!(window.dimensions(), (1100, 700));
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("window.png.json")).unwrap())
            .unwrap();
    let v: Vec<u32> = meta["view"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as u32)
        .collect();
    let (x, y, w, h) = (v[0], v[1], v[2], v[3]);
    assert!(w >= 600 && h >= 500, "3-D view too small: {w}x{h}");
    assert_eq!(meta["t"].as_f64(), Some(t));
    let crop = image::imageops::crop_imm(&window, x, y, w, h).to_image();

    // The headless render of the same scene, time, size and camera.
    let sc = Scene::load(&scene).unwrap();
    let plan = sc.plan(&mut |_| {}).unwrap();
    let timeline = timeline_for(&sc, plan, false);
    let base = render_options(
        &sc,
        &RenderArgs {
            backend: "auto".into(),
            ..RenderArgs::default()
        },
    )
    .unwrap();
    let opts = RenderOptions {
        width: w,
        height: h,
        backend: backend().1,
        camera: base.camera,
        ..RenderOptions::default()
    };
    let mut r = Renderer::new(&opts).unwrap();
    let headless = r.render(timeline.as_ref(), t).unwrap();
    let tol = Tolerance::default();
    let c = compare(&crop, &headless, tol.channel_threshold).unwrap();
    if c.differing_pixels > tol.max_differing_pixels {
        crop.save(dir.join("window-view.png")).unwrap();
        headless.save(dir.join("headless.png")).unwrap();
        c.diff.save(dir.join("diff.png")).unwrap();
    }
    assert!(
        c.differing_pixels <= tol.max_differing_pixels,
        "window view and headless render differ in {} pixels (max delta {}); see {}",
        c.differing_pixels,
        c.max_channel_delta,
        dir.display()
    );
    // The panels are there too: the window is not just the 3-D view.
    assert!(x + w < 1100 || y + h < 700);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn editing_mu_replans_the_panel() {
    if !have_xvfb() {
        return;
    }
    let dir = scratch("mu");
    let scene = scene_path("jgcd-simulation-90deg-mu100.toml");
    let before = dir.join("before.json");
    let after = dir.join("after.json");
    view(
        &scene,
        &format!(
            "1 plan-json {}\n2 mu 1000\n3 plan-json {}\n4 quit\n",
            before.display(),
            after.display()
        ),
        &dir,
        "900x600",
    );
    let read = |p: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let point = |v: &serde_json::Value| -> Vec<f64> {
        v["rotation_point"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (b, a) = (read(&before), read(&after));
    assert_eq!(b["mu"].as_f64(), Some(100.0));
    assert_eq!(a["mu"].as_f64(), Some(1000.0));
    assert!(a["error"].is_null());
    let mut sc = Scene::load(&scene).unwrap();
    let p100 = sc.plan(&mut |_| {}).unwrap().rotations[0].rotation_point;
    sc.plan.mu = 1000.0;
    let p1000 = sc.plan(&mut |_| {}).unwrap().rotations[0].rotation_point;
    let close = |got: &[f64], want: &nalgebra::Vector3<f64>| {
        (0..3).all(|i| (got[i] - want[i]).abs() <= 1e-9 * (1.0 + want[i].abs()))
    };
    assert!(
        close(&point(&b), &p100),
        "before: {:?} vs {p100:?}",
        point(&b)
    );
    assert!(
        close(&point(&a), &p1000),
        "after: {:?} vs {p1000:?}",
        point(&a)
    );
    assert!((p1000 - p100).norm() > 1.0, "mu should move the point");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn infeasible_duration_is_shown_not_fatal() {
    if !have_xvfb() {
        return;
    }
    let dir = scratch("tfmin");
    let scene = scene_path("jgcd-simulation-90deg-mu100.toml");
    let out = dir.join("plan.json");
    view(
        &scene,
        &format!("1 duration 1\n2 plan-json {}\n3 quit\n", out.display()),
        &dir,
        "900x600",
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let e = v["error"].as_str().expect("an error is shown");
    assert!(e.contains("t_f,min"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn without_a_display_it_names_pivot_render() {
    let out = Command::new(BIN)
        .arg("view")
        .arg(scene_path("default.toml"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("display"), "{err}");
    assert!(err.contains("pivot render"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn click_selects_and_keys_drive_playback() {
    if !have_xvfb() {
        return;
    }
    let dir = scratch("click");
    let scene = scene_path("default.toml");
    let t = 120.0;
    // Where the 3-D view is, from a first run.
    let shot = dir.join("w.png");
    view(
        &scene,
        &format!(
            "1 time {t}\n2 key t\n3 screenshot {}\n4 quit\n",
            shot.display()
        ),
        &dir,
        "1000x700",
    );
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("w.png.json")).unwrap()).unwrap();
    let v: Vec<u32> = meta["view"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as u32)
        .collect();
    assert_eq!(meta["camera"]["top_view"].as_bool(), Some(true));
    // Where spacecraft 2 is drawn in the headless top view of the same size.
    let sc = Scene::load(&scene).unwrap();
    let timeline = timeline_for(&sc, sc.plan(&mut |_| {}).unwrap(), false);
    let mut base = render_options(
        &sc,
        &RenderArgs {
            backend: "auto".into(),
            ..RenderArgs::default()
        },
    )
    .unwrap();
    base.camera.top_view = true;
    let mut r = Renderer::new(&RenderOptions {
        width: v[2],
        height: v[3],
        backend: backend().1,
        camera: base.camera,
        ..RenderOptions::default()
    })
    .unwrap();
    let bodies = r.expected_bodies(timeline.as_ref(), t);
    let b = &bodies[2];
    let (cx, cy) = (v[0] as f32 + b.x, v[1] as f32 + b.y);
    let out = dir.join("after.json");
    view(
        &scene,
        &format!(
            "1 time {t}\n2 key t\n4 click {cx} {cy}\n6 key end\n7 key space\n8 key space\n9 plan-json {}\n10 quit\n",
            out.display()
        ),
        &dir,
        "1000x700",
    );
    let a: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(a["selected"].as_u64(), Some(2), "{a}");
    assert_eq!(a["top_view"].as_bool(), Some(true));
    assert_eq!(a["playing"].as_bool(), Some(false));
    // End, then space plays from the start and space pauses again.
    assert!(a["t"].as_f64().unwrap() < 1.0, "{a}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn export_renders_the_whole_maneuver_headless() {
    if !have_xvfb() {
        return;
    }
    let dir = scratch("export");
    view(
        &scene_path("default.toml"),
        "1 export\n2 quit\n",
        &dir,
        "800x600",
    );
    let frames = dir.join("out").join("view-export");
    assert!(frames.join("frame_0000.png").is_file());
    assert!(frames.join("frame_0119.png").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}
