//! The interactive viewer (`pivot view`) under Xvfb, driven by its scripted mode.
//!
//! * The window's own presented frame, at a scrubbed time, equals the headless render of the same
//!   scene, time, size and camera (3-D view region, snapshot tolerance).
//! * Editing mu re-plans: the plan panel's rotation point is the planner's for the new mu.
//! * The mouse, through the script's winit events: an orbit drag turns the camera by the
//!   expected angles (and the view is then `pivot render`'s at those angles), the wheel dollies
//!   in and back out, right and shift drags pan the target by the dragged distance, a double
//!   click and F frame everything again, and dragging a spacecraft in the top view moves it by
//!   the dragged distance and re-plans it as `pivot plan` does.
//! * Where t_f is an output (ACC's trade-off) the duration is read-only, in the panel and the
//!   script.
//! * Without a display it says so and names `pivot render`; a bad script line is named.
//!
//! Needs `xvfb-run` (package xvfb); without it the window tests print a notice and pass.
//! The backend is GL (llvmpipe) unless `PIVOT_TEST_BACKEND=vulkan` (lavapipe).

mod common;

use std::path::Path;
use std::process::Command;

use common::snapshot::{Tolerance, compare, test_backend as backend};
use common::{
    PIVOT, have_xvfb, is_refused, pivot, scene_path, shipped_scenes, temp_dir, timeline_of,
};
use pivot::jobs::RenderOverrides;
use pivot::render::{CameraOptions, RenderOptions, Renderer};
use pivot::scene::Scene;
use pivot::sim::snapshot::Timeline;

/// Runs `pivot view SCENE --script` under Xvfb and checks that it succeeded.
fn view(scene: &Path, script: &str, dir: &Path, size: &str) -> std::process::Output {
    let out = view_output(scene, script, dir, size);
    assert!(
        out.status.success(),
        "pivot view failed ({}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Runs `pivot view SCENE --script` under Xvfb (one at a time: `xvfb-run -a` picks a free
/// display number, which races when several start together).
fn view_output(scene: &Path, script: &str, dir: &Path, size: &str) -> std::process::Output {
    static ONE: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _one = ONE.lock().unwrap_or_else(|p| p.into_inner());
    let s = dir.join("script.txt");
    std::fs::write(&s, script).unwrap();
    Command::new("timeout")
        .arg("300")
        .args(["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24"])
        .arg(PIVOT)
        .arg("view")
        .arg(scene)
        .arg("--script")
        .arg(&s)
        .args(["--backend", backend().0, "--size", size])
        .current_dir(dir)
        .output()
        .expect("xvfb-run runs")
}

fn read_json(p: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap()
}

/// Runs `script` as [`view`] does, then reads the JSON files it wrote, in the order given.
fn view_json(
    scene: &Path,
    script: &str,
    dir: &Path,
    size: &str,
    written: &[&Path],
) -> Vec<serde_json::Value> {
    view(scene, script, dir, size);
    written.iter().map(|p| read_json(p)).collect()
}

/// The camera `pivot render` gives the scene.
fn render_camera(sc: &Scene) -> CameraOptions {
    RenderOverrides::default().options(sc).unwrap().camera
}

/// The headless renderer of a `w` x `h` image with `camera`, on the backend under test.
fn headless(w: u32, h: u32, camera: CameraOptions) -> Renderer {
    Renderer::new(&RenderOptions {
        width: w,
        height: h,
        backend: backend().1,
        camera,
        ..RenderOptions::default()
    })
    .unwrap()
}

/// The headless renderer of the scene's top view at `w` x `h`.
fn top_view(sc: &Scene, w: u32, h: u32) -> Renderer {
    let mut camera = render_camera(sc);
    camera.top_view = true;
    headless(w, h, camera)
}

fn f(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number in {v}"))
}

fn vec3(v: &serde_json::Value) -> [f64; 3] {
    let a = v.as_array().unwrap_or_else(|| panic!("not an array: {v}"));
    [
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    ]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// The 3-D view's rectangle `[x, y, w, h]` of a camera or screenshot JSON.
fn view_rect(v: &serde_json::Value) -> [u32; 4] {
    let a = v["view"].as_array().unwrap();
    [0, 1, 2, 3].map(|i| a[i].as_u64().unwrap() as u32)
}

/// The 3-D view cut out of a window screenshot.
fn view_crop(shot: &Path, rect: [u32; 4]) -> image::RgbaImage {
    let img = image::open(shot).unwrap().to_rgba8();
    image::imageops::crop_imm(&img, rect[0], rect[1], rect[2], rect[3]).to_image()
}

/// Pixels that differ by more than the snapshot threshold.
fn differing(a: &image::RgbaImage, b: &image::RgbaImage) -> usize {
    compare(a, b, Tolerance::default().channel_threshold)
        .unwrap()
        .differing_pixels
}

/// Two camera JSONs describe the same camera (target, eye, distance, direction).
fn same_camera(a: &serde_json::Value, b: &serde_json::Value) -> Result<(), String> {
    let d = f(a, "distance");
    let close = |x: f64, y: f64, scale: f64| (x - y).abs() <= 1e-4 * scale;
    for key in ["target", "eye"] {
        let (p, q) = (vec3(&a[key]), vec3(&b[key]));
        if norm(sub(p, q)) > 1e-4 * d {
            return Err(format!("{key}: {p:?} vs {q:?}"));
        }
    }
    for key in ["distance", "half_height", "metres_per_pixel"] {
        if !close(f(a, key), f(b, key), f(a, key).abs()) {
            return Err(format!("{key}: {} vs {}", a[key], b[key]));
        }
    }
    for key in ["azimuth_deg", "elevation_deg", "dolly"] {
        if !close(f(a, key), f(b, key), 1.0) {
            return Err(format!("{key}: {} vs {}", a[key], b[key]));
        }
    }
    Ok(())
}

#[test]
fn window_frame_matches_the_headless_render() {
    if !have_xvfb() {
        return;
    }
    let dir = temp_dir("frame");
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
    let meta = read_json(&dir.join("window.png.json"));
    let [x, y, w, h] = view_rect(&meta);
    assert!(w >= 600 && h >= 500, "3-D view too small: {w}x{h}");
    assert_eq!(meta["t"].as_f64(), Some(t));
    let crop = view_crop(&shot, [x, y, w, h]);

    // The headless render of the same scene, time, size and camera.
    let sc = Scene::load(&scene).unwrap();
    let timeline = timeline_of(&sc, false);
    let mut r = headless(w, h, render_camera(&sc));
    let headless = r.render(&timeline, t).unwrap();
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

/// A swarm past `limits::SWARM_POINT_CLOUD`: the window draws the headless renderer's point
/// cloud from the sparse snapshot, and the panel's fuel is every tank's, as the timeline has it.
#[test]
fn a_swarm_window_draws_the_point_cloud_and_reads_every_tank() {
    if !have_xvfb() {
        return;
    }
    let dir = temp_dir("swarm");
    let scene = scene_path("swarm-100000.toml");
    let t = 30_000.0;
    let (shot, plan) = (dir.join("window.png"), dir.join("plan.json"));
    let script = format!(
        "1 time {t}\n3 screenshot {}\n4 select 7\n6 plan-json {}\n7 quit\n",
        shot.display(),
        plan.display()
    );
    let meta = read_json(&{
        view(&scene, &script, &dir, "1100x700");
        dir.join("window.png.json")
    });
    let sc = Scene::load(&scene).unwrap();
    let timeline = timeline_of(&sc, false);
    let [x, y, w, h] = view_rect(&meta);
    let crop = view_crop(&shot, [x, y, w, h]);
    let headless = headless(w, h, render_camera(&sc))
        .render(&timeline, t)
        .unwrap();
    let tol = Tolerance::default();
    let c = compare(&crop, &headless, tol.channel_threshold).unwrap();
    assert!(
        c.differing_pixels <= tol.max_differing_pixels,
        "window view and headless render differ in {} pixels",
        c.differing_pixels
    );
    let panel = read_json(&plan);
    assert_eq!(panel["selected"].as_u64(), Some(7));
    let fuel: Vec<f64> = panel["fuel_now"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let snap = timeline.snapshot(t);
    assert_eq!(fuel.len(), 100_000);
    assert!(fuel.iter().zip(&snap.spacecraft).all(|(a, s)| *a == s.fuel));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn editing_mu_replans_the_panel() {
    if !have_xvfb() {
        return;
    }
    let dir = temp_dir("mu");
    let scene = scene_path("jgcd-simulation-90deg-mu100.toml");
    let before = dir.join("before.json");
    let after = dir.join("after.json");
    let [b, a] = view_json(
        &scene,
        &format!(
            "1 plan-json {}\n2 mu 1000\n3 plan-json {}\n4 quit\n",
            before.display(),
            after.display()
        ),
        &dir,
        "900x600",
        &[&before, &after],
    )
    .try_into()
    .unwrap();
    let point = |v: &serde_json::Value| -> Vec<f64> {
        v["rotation_point"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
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
fn a_scene_with_thrusters_keeps_the_jgcd_model_and_plans_with_them() {
    if !have_xvfb() {
        return;
    }
    let dir = temp_dir("thrusters");
    let scene = scene_path("hardware-sunshield.toml");
    let before = dir.join("before.json");
    let after = dir.join("after.json");
    let [b, a] = view_json(
        &scene,
        &format!(
            "1 plan-json {}\n2 model acc-fixed\n3 plan-json {}\n4 quit\n",
            before.display(),
            after.display()
        ),
        &dir,
        "1280x800",
        &[&before, &after],
    )
    .try_into()
    .unwrap();
    let planned = Scene::load(&scene).unwrap().plan(&mut |_| {}).unwrap();
    let want = planned.rotations[0].rotation_point;
    for v in [&b, &a] {
        let got = vec3(&v["rotation_point"]);
        assert!(
            (0..3).all(|i| (got[i] - want[i]).abs() <= 1e-9 * (1.0 + want[i].abs())),
            "{v}"
        );
        assert!(v["error"].is_null(), "{v}");
        assert_eq!(v["model"], "jgcd", "{v}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn infeasible_duration_is_shown_not_fatal() {
    if !have_xvfb() {
        return;
    }
    let dir = temp_dir("tfmin");
    let scene = scene_path("jgcd-simulation-90deg-mu100.toml");
    let out = dir.join("plan.json");
    let v = view_json(
        &scene,
        &format!("1 duration 1\n2 plan-json {}\n3 quit\n", out.display()),
        &dir,
        "900x600",
        &[&out],
    )
    .remove(0);
    let e = v["error"].as_str().expect("an error is shown");
    assert!(e.contains("t_f,min"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn without_a_display_it_names_pivot_render() {
    let out = Command::new(PIVOT)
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
    let dir = temp_dir("click");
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
    let meta = read_json(&dir.join("w.png.json"));
    let v = view_rect(&meta);
    assert_eq!(meta["camera"]["top_view"].as_bool(), Some(true));
    // Where spacecraft 2 is drawn in the headless top view of the same size.
    let sc = Scene::load(&scene).unwrap();
    let timeline = timeline_of(&sc, false);
    let mut r = top_view(&sc, v[2], v[3]);
    let bodies = common::frames::expected_bodies(&mut r, &timeline, t);
    let b = &bodies[2];
    let (cx, cy) = (v[0] as f32 + b.x, v[1] as f32 + b.y);
    let out = dir.join("after.json");
    let a = view_json(
        &scene,
        &format!(
            "1 time {t}\n2 key t\n4 click {cx} {cy}\n6 key end\n7 key space\n8 key space\n9 plan-json {}\n10 quit\n",
            out.display()
        ),
        &dir,
        "1000x700",
        &[&out],
    )
    .remove(0);
    assert_eq!(a["selected"].as_u64(), Some(2), "{a}");
    assert_eq!(a["top_view"].as_bool(), Some(true));
    assert_eq!(a["playing"].as_bool(), Some(false));
    // End, then space plays from the start and space pauses again.
    assert!(a["t"].as_f64().unwrap() < 1.0, "{a}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_html_replay_button_writes_the_edited_scenes_page() {
    if !have_xvfb() {
        return;
    }
    let dir = temp_dir("export-html");
    // mu edited on screen: the page is the edited scene's, as `pivot export --format html`
    // writes it for the same scene.
    view(
        &scene_path("default.toml"),
        "1 mu 0\n2 export-html\n3 quit\n",
        &dir,
        "800x600",
    );
    let page = std::fs::read_to_string(dir.join("out").join("view-replay.html")).unwrap();
    let text = std::fs::read_to_string(scene_path("default.toml")).unwrap();
    let edited = dir.join("mu0.toml");
    std::fs::write(&edited, text.replacen("\nmu = 100.0", "\nmu = 0.0", 1)).unwrap();
    assert_ne!(
        text,
        std::fs::read_to_string(&edited).unwrap(),
        "the scene's mu moved"
    );
    let cli = dir.join("cli.html");
    let o = common::pivot(&[
        "export",
        edited.to_str().unwrap(),
        "--format",
        "html",
        "--out",
        cli.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        page == std::fs::read_to_string(&cli).unwrap(),
        "the viewer's page differs"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn export_renders_the_whole_maneuver_headless() {
    if !have_xvfb() {
        return;
    }
    let dir = temp_dir("export");
    // Orbited, zoomed and panned first: the export shows what the window shows.
    let (shot, cam) = (dir.join("w.png"), dir.join("c.json"));
    let c = view_json(
        &scene_path("default.toml"),
        &format!(
            "1 drag 300 300 340 280\n2 scroll 300 300 2\n3 drag 300 300 330 320 right\n4 camera-json {}\n4 screenshot {}\n5 export\n6 quit\n",
            cam.display(),
            shot.display()
        ),
        &dir,
        "800x600",
        &[&cam],
    )
    .remove(0);
    assert!(f(&c, "dolly") < 0.9 && f(&c, "azimuth_deg") != -35.0, "{c}");
    let frames = dir.join("out").join("view-export");
    assert!(frames.join("frame_0119.png").is_file());
    // Frame 0 is t = 0, the time of the screenshot.
    let first = image::open(frames.join("frame_0000.png"))
        .unwrap()
        .to_rgba8();
    let rect = view_rect(&c);
    assert_eq!(first.dimensions(), (rect[2], rect[3]));
    let n = differing(&view_crop(&shot, rect), &first);
    assert!(
        n <= Tolerance::default().max_differing_pixels,
        "the exported frame and the window's view differ in {n} pixels"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn orbit_drag_turns_the_camera_as_pivot_render_would() {
    if !have_xvfb() {
        return;
    }
    let dir = temp_dir("orbit");
    let scene = scene_path("jgcd-simulation-90deg-mu100.toml");
    let t = 37.5;
    let (c0, c1) = (dir.join("c0.json"), dir.join("c1.json"));
    let (s0, s1) = (dir.join("s0.png"), dir.join("s1.png"));
    // 1000x700: the 3-D view is the window less the side panel (~300) and the timeline (~62);
    // checked below.
    let (x, y, dx, dy) = (300.0, 320.0, 60.0, 40.0);
    let [a, b] = view_json(
        &scene,
        &format!(
            "1 time {t}\n2 camera-json {}\n2 screenshot {}\n3 drag {x} {y} {} {}\n4 camera-json {}\n4 screenshot {}\n5 quit\n",
            c0.display(),
            s0.display(),
            x + dx,
            y + dy,
            c1.display(),
            s1.display()
        ),
        &dir,
        "1000x700",
        &[&c0, &c1],
    )
    .try_into()
    .unwrap();
    let rect = view_rect(&a);
    assert!(
        x > rect[0] as f64 && x + dx < (rect[0] + rect[2]) as f64,
        "{a}"
    );
    assert!(
        y > rect[1] as f64 && y + dy < (rect[1] + rect[3]) as f64,
        "{a}"
    );
    // Dragging right turns the azimuth down, dragging down raises the elevation: 0.3 deg a pixel,
    // measured from the press (none of egui's drag threshold is lost).
    let daz = f(&b, "azimuth_deg") - f(&a, "azimuth_deg");
    let del = f(&b, "elevation_deg") - f(&a, "elevation_deg");
    assert!((daz - (-0.3 * dx)).abs() < 1e-6, "azimuth moved by {daz}");
    assert!((del - 0.3 * dy).abs() < 1e-6, "elevation moved by {del}");
    assert_eq!(f(&b, "dolly"), 1.0);
    // The view changed ...
    let (v0, v1) = (view_crop(&s0, rect), view_crop(&s1, rect));
    let changed = differing(&v0, &v1);
    assert!(changed > 5000, "the orbit changed only {changed} pixels");
    // ... into the headless render at the new angles (--azimuth/--elevation mean the same).
    let sc = Scene::load(&scene).unwrap();
    let timeline = timeline_of(&sc, false);
    let mut cam = render_camera(&sc);
    cam.azimuth_deg = f(&b, "azimuth_deg");
    cam.elevation_deg = f(&b, "elevation_deg");
    let mut r = headless(rect[2], rect[3], cam);
    let headless = r.render(&timeline, t).unwrap();
    let n = differing(&v1, &headless);
    assert!(
        n <= Tolerance::default().max_differing_pixels,
        "the orbited view and pivot render at azimuth {daz:+} / elevation {del:+} differ in {n} pixels"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn wheel_dollies_and_right_or_shift_drag_pans() {
    if !have_xvfb() {
        return;
    }
    let dir = temp_dir("zoom");
    let scene = scene_path("default.toml");
    let c = |i: usize| dir.join(format!("c{i}.json"));
    let (s0, s1) = (dir.join("s0.png"), dir.join("s1.png"));
    let (x, y) = (350.0, 300.0);
    let paths: Vec<_> = (0..5).map(c).collect();
    let written: Vec<&Path> = paths.iter().map(|p| p.as_path()).collect();
    let cams = view_json(
        &scene,
        &format!(
            "1 time 120\n2 camera-json {}\n2 screenshot {}\n3 scroll {x} {y} 3\n4 camera-json {}\n4 screenshot {}\n5 scroll {x} {y} -3\n6 camera-json {}\n7 drag {x} {y} {} {} right\n8 camera-json {}\n9 drag {x} {y} {} {} shift steps 1\n10 camera-json {}\n11 quit\n",
            c(0).display(),
            s0.display(),
            c(1).display(),
            s1.display(),
            c(2).display(),
            x + 100.0,
            y + 50.0,
            c(3).display(),
            x - 40.0,
            y + 30.0,
            c(4).display(),
        ),
        &dir,
        "1000x700",
        &written,
    );
    // Scroll up: a dolly towards the target, not a change of the projection.
    let (d0, d1) = (f(&cams[0], "distance"), f(&cams[1], "distance"));
    assert!(d1 < 0.9 * d0, "three notches in: distance {d0} -> {d1}");
    assert!((d1 / d0 - f(&cams[1], "dolly")).abs() < 1e-4, "{}", cams[1]);
    assert_eq!(f(&cams[1], "fov_deg"), f(&cams[0], "fov_deg"));
    // Towards the pointer: the point of the target's plane under it stays under it, and the
    // target moves towards that point by the dolly's factor.
    let rect = view_rect(&cams[0]);
    let under = |c: &serde_json::Value| -> [f64; 3] {
        let (right, up, mpp) = (vec3(&c["right"]), vec3(&c["up"]), f(c, "metres_per_pixel"));
        let at = &c["target_px"];
        let (dx, dy) = (x - at[0].as_f64().unwrap(), y - at[1].as_f64().unwrap());
        let t = vec3(&c["target"]);
        [0, 1, 2].map(|i| t[i] + (right[i] * dx - up[i] * dy) * mpp)
    };
    let (p0, p1) = (under(&cams[0]), under(&cams[1]));
    let mpp0 = f(&cams[0], "metres_per_pixel");
    assert!(
        norm(sub(p1, p0)) <= mpp0,
        "the point under the pointer moved from {p0:?} to {p1:?} (a pixel is {mpp0} m)"
    );
    let (t0, t1) = (vec3(&cams[0]["target"]), vec3(&cams[1]["target"]));
    let shrink = norm(sub(t1, p0)) / norm(sub(t0, p0));
    assert!(
        (shrink - d1 / d0).abs() < 1e-3,
        "target {t0:?} -> {t1:?}: {shrink} of the way left, dolly {}",
        d1 / d0
    );
    let dir0 = sub(vec3(&cams[0]["eye"]), vec3(&cams[0]["target"]));
    let dir1 = sub(vec3(&cams[1]["eye"]), vec3(&cams[1]["target"]));
    for i in 0..3 {
        assert!(
            (dir0[i] / d0 - dir1[i] / d1).abs() < 1e-5,
            "{dir0:?} vs {dir1:?}"
        );
    }
    let zoomed = differing(&view_crop(&s0, rect), &view_crop(&s1, rect));
    assert!(zoomed > 5000, "zooming in changed only {zoomed} pixels");
    // Scroll down as much at the same place: back where it was.
    same_camera(&cams[2], &cams[0]).unwrap_or_else(|e| panic!("after zooming back out: {e}"));
    // Right drag by (100, 50) px: the scene follows the pointer, the target moves the other way
    // by the dragged distance at the target.
    let pan = |a: &serde_json::Value, b: &serde_json::Value, dx: f64, dy: f64| {
        let (right, up, mpp) = (vec3(&a["right"]), vec3(&a["up"]), f(a, "metres_per_pixel"));
        let want: Vec<f64> = (0..3)
            .map(|i| (-right[i] * dx + up[i] * dy) * mpp)
            .collect();
        let got = sub(vec3(&b["target"]), vec3(&a["target"]));
        for i in 0..3 {
            assert!(
                (got[i] - want[i]).abs() <= 1e-3 * mpp * (dx.hypot(dy)),
                "target moved by {got:?}, expected {want:?}"
            );
        }
        assert!((f(b, "distance") - f(a, "distance")).abs() < 1e-4 * f(a, "distance"));
        assert_eq!(f(b, "azimuth_deg"), f(a, "azimuth_deg"));
    };
    pan(&cams[2], &cams[3], 100.0, 50.0);
    // Shift + left drag, in one step, pans too.
    pan(&cams[3], &cams[4], -40.0, 30.0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn double_click_and_f_frame_everything_again() {
    if !have_xvfb() {
        return;
    }
    let dir = temp_dir("frameall");
    let scene = scene_path("default.toml");
    let c = |i: usize| dir.join(format!("c{i}.json"));
    let s = |i: usize| dir.join(format!("s{i}.png"));
    let (x, y) = (350.0, 300.0);
    let paths: Vec<_> = (0..5).map(c).collect();
    let written: Vec<&Path> = paths.iter().map(|p| p.as_path()).collect();
    let cams = view_json(
        &scene,
        &format!(
            "1 time 120\n2 camera-json {}\n2 screenshot {}\n3 scroll {x} {y} 4\n4 drag {x} {y} 420 250 right\n5 camera-json {}\n6 dblclick {x} {y}\n7 camera-json {}\n7 screenshot {}\n8 scroll {x} {y} -2\n9 drag {x} {y} 300 330 shift\n10 camera-json {}\n11 key f\n12 camera-json {}\n12 screenshot {}\n13 quit\n",
            c(0).display(),
            s(0).display(),
            c(1).display(),
            c(2).display(),
            s(2).display(),
            c(3).display(),
            c(4).display(),
            s(4).display(),
        ),
        &dir,
        "1000x700",
        &written,
    );
    assert!(
        same_camera(&cams[1], &cams[0]).is_err(),
        "zoom and pan did nothing"
    );
    assert!(
        same_camera(&cams[3], &cams[0]).is_err(),
        "zoom and pan did nothing"
    );
    same_camera(&cams[2], &cams[0]).unwrap_or_else(|e| panic!("after the double click: {e}"));
    same_camera(&cams[4], &cams[0]).unwrap_or_else(|e| panic!("after F: {e}"));
    // The same picture as at the start.
    let rect = view_rect(&cams[0]);
    let first = view_crop(&s(0), rect);
    assert_eq!(differing(&first, &view_crop(&s(2), rect)), 0);
    assert_eq!(differing(&first, &view_crop(&s(4), rect)), 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn dragging_a_spacecraft_in_the_top_view_moves_and_replans_it() {
    if !have_xvfb() {
        return;
    }
    let dir = temp_dir("move");
    let scene = scene_path("default.toml");
    let size = "1000x700";
    // Where the 3-D view is, from a first run.
    let c0 = dir.join("c0.json");
    let first = view_json(
        &scene,
        &format!("1 key t\n3 camera-json {}\n4 quit\n", c0.display()),
        &dir,
        size,
        &[&c0],
    );
    let rect = view_rect(&first[0]);
    let (vw, vh) = (rect[2], rect[3]);
    // Where spacecraft SC3 (index 2) is drawn at t = 0 in the top view, from the headless camera
    // of the view's size.
    let sc = Scene::load(&scene).unwrap();
    let timeline = timeline_of(&sc, false);
    let mut r = top_view(&sc, vw, vh);
    let b = common::frames::expected_bodies(&mut r, &timeline, 0.0)[2];
    let (x, y) = (
        (rect[0] as f32 + b.x).round(),
        (rect[1] as f32 + b.y).round(),
    );
    let (dx, dy) = (-80.0f32, 50.0f32);
    let (p0, p1) = (dir.join("before.json"), dir.join("after.json"));
    let [before, after, cam] = view_json(
        &scene,
        &format!(
            "1 key t\n3 plan-json {}\n3 camera-json {}\n4 drag {x} {y} {} {} steps 4\n5 plan-json {}\n6 quit\n",
            p0.display(),
            c0.display(),
            x + dx,
            y + dy,
            p1.display()
        ),
        &dir,
        size,
        &[&p0, &p1, &c0],
    )
    .try_into()
    .unwrap();
    assert_eq!(view_rect(&cam), rect);
    assert_eq!(cam["top_view"].as_bool(), Some(true));
    assert_eq!(after["selected"].as_u64(), Some(2), "{after}");
    assert!(after["error"].is_null(), "{after}");
    let pos = |v: &serde_json::Value, i: usize| vec3(&v["positions"][i]);
    // Moved by the dragged distance in the plane of the view (x right, y down in pixels).
    let (right, up, mpp) = (
        vec3(&cam["right"]),
        vec3(&cam["up"]),
        f(&cam, "metres_per_pixel"),
    );
    let want: Vec<f64> = (0..3)
        .map(|i| pos(&before, 2)[i] + (right[i] * dx as f64 - up[i] * dy as f64) * mpp)
        .collect();
    let got = pos(&after, 2);
    let miss = norm(sub(got, [want[0], want[1], want[2]]));
    assert!(
        miss <= mpp,
        "SC3 went to {got:?}, expected {want:?} (off by {miss} m, a pixel is {mpp} m)"
    );
    assert!(got[2].abs() < 1e-6 * mpp, "left the plane: {got:?}");
    assert!(norm(sub(got, pos(&before, 2))) > 50.0 * mpp);
    for i in [0, 1, 3] {
        assert_eq!(pos(&after, i), pos(&before, i), "spacecraft {i} moved");
    }
    // Re-planned: the panel's rotation point is what `pivot plan` says for the scene with SC3
    // at its new place.
    let text = std::fs::read_to_string(&scene).unwrap();
    let moved = text.replace(
        "position = [500.0, -500.0, 0.0]",
        &format!("position = [{:?}, {:?}, {:?}]", got[0], got[1], got[2]),
    );
    assert_ne!(moved, text);
    let moved_scene = dir.join("moved.toml");
    std::fs::write(&moved_scene, moved).unwrap();
    let out = pivot(&["plan", moved_scene.to_str().unwrap(), "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let plan: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let want = vec3(&plan["rotations"][0]["rotation_point"]);
    let (old, new) = (
        vec3(&before["rotation_point"]),
        vec3(&after["rotation_point"]),
    );
    for i in 0..3 {
        assert!(
            (new[i] - want[i]).abs() <= 1e-9 * (1.0 + want[i].abs()),
            "panel {new:?} vs pivot plan {want:?}"
        );
    }
    assert!(
        norm(sub(new, old)) > 1.0,
        "moving SC3 should move the point"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn dragging_a_spacecraft_after_the_turn_moves_its_start_back_through_the_turn() {
    if !have_xvfb() {
        return;
    }
    // At the end of the default scene's 90 degree turn about z, the spacecraft drawn under the
    // pointer is its initial position turned by 90 degrees: a drag of D on screen must move the
    // initial position by the turn's inverse applied to D, so that it follows the pointer.
    let dir = temp_dir("move-end");
    let scene = scene_path("default.toml");
    let size = "1000x700";
    let c0 = dir.join("c0.json");
    let cam = view_json(
        &scene,
        &format!(
            "1 key t\n2 key end\n4 camera-json {}\n5 quit\n",
            c0.display()
        ),
        &dir,
        size,
        &[&c0],
    )
    .remove(0);
    let rect = view_rect(&cam);
    let sc = Scene::load(&scene).unwrap();
    let timeline = timeline_of(&sc, false);
    let end = timeline.info().duration();
    let mut r = top_view(&sc, rect[2], rect[3]);
    let b = common::frames::expected_bodies(&mut r, &timeline, end)[2];
    let (x, y) = (
        (rect[0] as f32 + b.x).round(),
        (rect[1] as f32 + b.y).round(),
    );
    let (dx, dy) = (60.0f32, 40.0f32);
    let (p0, p1) = (dir.join("before.json"), dir.join("after.json"));
    let [before, after] = view_json(
        &scene,
        &format!(
            "1 key t\n2 key end\n4 plan-json {}\n5 drag {x} {y} {} {} steps 4\n6 plan-json {}\n7 quit\n",
            p0.display(),
            x + dx,
            y + dy,
            p1.display()
        ),
        &dir,
        size,
        &[&p0, &p1],
    )
    .try_into()
    .unwrap();
    assert_eq!(after["selected"].as_u64(), Some(2), "{after}");
    let (right, up, mpp) = (
        vec3(&cam["right"]),
        vec3(&cam["up"]),
        f(&cam, "metres_per_pixel"),
    );
    let on_screen: Vec<f64> = (0..3)
        .map(|i| (right[i] * dx as f64 - up[i] * dy as f64) * mpp)
        .collect();
    // The inverse of 90 degrees about z: (x, y) -> (y, -x).
    let rot = &sc.rotations[0];
    assert!((rot.angle - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert!((rot.axis.z - 1.0).abs() < 1e-12);
    let back = [on_screen[1], -on_screen[0], on_screen[2]];
    let start = vec3(&before["positions"][2]);
    let want = [start[0] + back[0], start[1] + back[1], start[2] + back[2]];
    let got = vec3(&after["positions"][2]);
    let miss = norm(sub(got, want));
    assert!(
        miss <= mpp,
        "SC3 started at {start:?}, went to {got:?}, expected {want:?} (off by {miss} m, a pixel is {mpp} m)"
    );
    // Not the unturned displacement (what a drag at t = 0 does).
    let unturned = [start[0] + on_screen[0], start[1] + on_screen[1], start[2]];
    assert!(norm(sub(got, unturned)) > 20.0 * mpp);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn duration_is_read_only_where_tf_is_an_output() {
    if !have_xvfb() {
        return;
    }
    let dir = temp_dir("tfout");
    let scene = scene_path("acc-fixed-mu1000.toml");
    let out = dir.join("plan.json");
    let v = view_json(
        &scene,
        &format!("1 plan-json {}\n2 quit\n", out.display()),
        &dir,
        "960x600",
        &[&out],
    )
    .remove(0);
    assert_eq!(v["duration_editable"].as_bool(), Some(false), "{v}");
    let sc = Scene::load(&scene).unwrap();
    let tf = sc.plan(&mut |_| {}).unwrap().rotations[0].profile.duration;
    assert!(
        (f(&v, "t_f") - tf).abs() <= 1e-9 * tf,
        "{} vs {tf}",
        v["t_f"]
    );
    // The script cannot set it either, and says why, naming the line.
    let o = view_output(&scene, "1 play\n2 duration 500\n3 quit\n", &dir, "960x600");
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("line 2") && err.contains("t_f is an output"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    // Where it is an input (JGCD), it is editable.
    let j = dir.join("jgcd.json");
    let jgcd = view_json(
        &scene_path("default.toml"),
        &format!("1 plan-json {}\n2 quit\n", j.display()),
        &dir,
        "960x600",
        &[&j],
    );
    assert_eq!(jgcd[0]["duration_editable"].as_bool(), Some(true));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_window_too_small_for_the_panels_is_refused() {
    let out = pivot(&["view", "scenes/default.toml", "--size", "320x240"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--size 320x240") && err.contains("from 640x400"),
        "{err}"
    );
    // Not a size at all: the form is what is wrong.
    let out = pivot(&["view", "scenes/default.toml", "--size", "big"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--size big") && err.contains("WxH"), "{err}");
}

#[test]
fn a_bad_script_line_is_named() {
    let dir = temp_dir("badscript");
    let s = dir.join("bad.txt");
    for (script, want) in [
        ("1 play\n2 drag 1 2 3\n", "line 2: drag X0 Y0 X1 Y1"),
        ("1 scroll 10 10 lots\n", "line 1: scroll X Y N"),
        ("1 drag 1 2 3 4 left twice\n", "unknown option `twice`"),
        ("\n\n1 dblclick 5\n", "line 3: dblclick X Y"),
        ("1 key hyperspace\n", "key `hyperspace`"),
    ] {
        std::fs::write(&s, script).unwrap();
        let out = pivot(&[
            "view",
            "scenes/default.toml",
            "--script",
            s.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(2), "{script}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "{script}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A campaign scene flies its default strategy's whole campaign; the script's `strategy` (the
/// panel's switch) runs the campaign again for another, and the panel then shows its retargets
/// and the fuel it leaves, as `pivot campaign` computes them.
#[test]
fn a_campaign_flies_its_strategy_and_the_switch_replans_it() {
    if !have_xvfb() {
        return;
    }
    let dir = temp_dir("view-campaign");
    let scene = scene_path("campaign-acc-planar.toml");
    let files = ["eq.json", "cen.json", "cen-end.json"].map(|f| dir.join(f));
    let script = format!(
        "1 time 27000\n2 plan-json {}\n3 strategy centroid\n4 time 27000\n5 plan-json {}\n6 time 1e12\n7 plan-json {}\n8 quit\n",
        files[0].display(),
        files[1].display(),
        files[2].display()
    );
    let written: Vec<&Path> = files.iter().map(|p| p.as_path()).collect();
    let [eq, cen, end] = view_json(&scene, &script, &dir, "1100x700", &written)
        .try_into()
        .unwrap();
    let sc = Scene::load(&scene).unwrap();
    let result = sc.run_campaign(None, &|| {}).unwrap();
    let run = |s: &str| {
        result
            .runs
            .iter()
            .find(|r| r.strategy.as_str() == s)
            .unwrap()
    };
    assert_eq!(eq["strategy"], "equalised");
    assert_eq!(eq["retarget"], 5);
    assert_eq!(eq["retargets"], run("equalised").completed());
    assert_eq!(cen["strategy"], "centroid");
    assert_eq!(cen["retargets"], run("centroid").completed());
    assert!(cen["error"].is_null());
    // At the campaign's end the tanks hold what the centroid's campaign left.
    let fuel: Vec<f64> = end["fuel_now"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    for (got, want) in fuel.iter().zip(&run("centroid").fuel_final) {
        assert!((got - want).abs() < 1e-9, "{got} vs {want}");
    }
    assert_ne!(run("centroid").completed(), run("equalised").completed());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--strategy` names one of the scene's strategies, and needs a campaign; a script's
/// `strategy` line too. Each is one line with status 2.
#[test]
fn a_strategy_the_scene_does_not_list_is_refused() {
    if !have_xvfb() {
        return;
    }
    let dir = temp_dir("view-strategy");
    let campaign = scene_path("campaign-acc-planar.toml");
    let plain = scene_path("default.toml");
    let o = pivot(&["view", plain.to_str().unwrap(), "--strategy", "centroid"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--strategy centroid: allowed: only with a scene that has a [campaign] table"),
        "{err}"
    );
    let o = pivot(&["view", campaign.to_str().unwrap(), "--closed-loop"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--closed-loop: allowed: only for a scene without a [campaign] table"),
        "{err}"
    );
    let o = view_output(&campaign, "1 strategy dynamic\n2 quit\n", &dir, "900x600");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("strategy dynamic: allowed: a strategy the scene's [campaign] lists"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A rectangle `[x0, y0, x1, y1]` of a layout JSON.
fn rect4(v: &serde_json::Value) -> [f64; 4] {
    let a = v
        .as_array()
        .unwrap_or_else(|| panic!("not a rectangle: {v}"));
    [0, 1, 2, 3].map(|i| a[i].as_f64().unwrap())
}

/// At the default 1280x800, for every shipped scene (with a spacecraft selected, so that its
/// panel shows too): every widget of the side panel lies in the panel's column, inside the
/// window; the 3-D view ends where the panel begins, and the fuel panel drawn on it is clear of
/// the side panel. Measured from the rectangles egui placed the widgets in (`layout-json`).
#[test]
fn the_side_panel_fits_the_window_for_every_shipped_scene() {
    if !have_xvfb() {
        return;
    }
    let dir = temp_dir("layout");
    let scenes: Vec<_> = shipped_scenes()
        .into_iter()
        .filter(|p| !is_refused(p))
        .collect();
    assert!(scenes.len() >= 20, "{scenes:?}");
    let mut wrong = Vec::new();
    for scene in &scenes {
        let out = dir.join("layout.json");
        let script = format!("1 select 0\n3 layout-json {}\n4 quit\n", out.display());
        let v = view_json(scene, &script, &dir, "1280x800", &[&out]).remove(0);
        let name = scene.file_name().unwrap().to_string_lossy().to_string();
        let window = v["window"][0].as_f64().unwrap();
        assert_eq!(window, 1280.0, "{name}: {v}");
        let side = rect4(&v["side_panel"]);
        let widgets = v["side_widgets"].as_array().unwrap();
        assert!(widgets.len() > 20, "{name}: only {} widgets", widgets.len());
        for w in widgets.iter().map(rect4) {
            if w[2] > window + 0.5 || w[2] > side[2] + 0.5 || w[0] < side[0] - 0.5 {
                wrong.push(format!("{name}: widget {w:?} outside the panel {side:?}"));
            }
        }
        let [vx, _, vw, _] = view_rect(&v);
        if f64::from(vx + vw) > side[0] + 1.0 {
            wrong.push(format!(
                "{name}: the 3-D view ends at {} under the panel {side:?}",
                vx + vw
            ));
        }
        if !v["fuel_panel"].is_null() {
            let fuel = rect4(&v["fuel_panel"]);
            if fuel[2] > side[0] || fuel[2] > f64::from(vx + vw) {
                wrong.push(format!(
                    "{name}: the fuel panel {fuel:?} reaches the side panel {side:?}"
                ));
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `pivot view --help` lists the script's commands, all of them: each one it lists is one the
/// parser takes (a script of it alone is not refused as unknown), and none is left out.
#[test]
fn the_help_lists_every_script_command() {
    let out = pivot(&["view", "--help"]);
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    let start = help
        .find("Commands:")
        .expect("the --script help lists the commands");
    // One command a line, its effect indented under it, down to the next option.
    let lines: Vec<&str> = help[start..].lines().skip(1).collect();
    let indent = |l: &str| l.len() - l.trim_start().len();
    let first = indent(lines[0]);
    let listed: Vec<&str> = lines
        .iter()
        .take_while(|l| !l.trim().is_empty() && indent(l) >= first)
        .filter(|l| indent(l) == first)
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    let all = [
        "time",
        "play",
        "pause",
        "speed",
        "click",
        "dblclick",
        "drag",
        "scroll",
        "key",
        "mu",
        "duration",
        "cost",
        "model",
        "strategy",
        "select",
        "screenshot",
        "plan-json",
        "camera-json",
        "layout-json",
        "export",
        "export-html",
        "quit",
    ];
    assert_eq!(listed, all, "{help}");
    let dir = temp_dir("help");
    let s = dir.join("one.txt");
    for word in listed.iter().chain(["teleport"].iter()) {
        std::fs::write(&s, format!("1 {word}\n")).unwrap();
        let o = Command::new(PIVOT)
            .arg("view")
            .arg(scene_path("default.toml"))
            .arg("--script")
            .arg(&s)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{word}: {err}");
        assert_eq!(
            err.contains("unknown command"),
            *word == "teleport",
            "{word}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
