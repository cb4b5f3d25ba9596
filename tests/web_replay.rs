//! The HTML replay (`pivot export --format html`) in a real browser: Debian's Chromium driven by
//! playwright-core (tests/web/replay.mjs), every request leaving the page aborted and failing
//! the test. The positions the page shows after `seek(t)` are the timeline's at t to float32
//! precision, for a JGCD plan and its closed-loop flight, an ACC dynamic point and a campaign.
//!
//! Skipped with a notice where `PIVOT_CHROMIUM` (the browser) or `PIVOT_PLAYWRIGHT` (npm's
//! playwright-core folder) is not set: `.ci/tools` installs both and `.ci/run` sets them. The
//! screenshot golden was made with Chromium 156.0.8078.159 (Debian 12) and SwiftShader's WebGL:
//! another version may draw text or lines a pixel apart, within the tolerance below or not.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::snapshot::{Tolerance, check_snapshot};
use common::{pivot, root, scene_path, temp_dir, tool_path};
use pivot::sim::snapshot::Timeline;
use serde_json::Value;

/// The browser's tools, or None (the test is skipped with a notice).
fn browser() -> Option<(PathBuf, PathBuf)> {
    let chromium = tool_path("PIVOT_CHROMIUM", "Chromium")?;
    let playwright = tool_path("PIVOT_PLAYWRIGHT", "npm's playwright-core folder")?;
    Some((chromium, playwright))
}

/// Writes the replay of `scene` (with `flags`) and returns its path.
fn export(scene: &Path, flags: &[&str], dir: &Path) -> PathBuf {
    let out = dir.join("replay.html");
    let mut args = vec![
        "export",
        scene.to_str().unwrap(),
        "--format",
        "html",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(flags);
    let o = pivot(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

/// Opens `page` in the browser, seeks each of `times` and keeps a screenshot at `shot_t`.
fn drive(tools: &(PathBuf, PathBuf), page: &Path, shot_t: f64, times: &[f64]) -> Value {
    let shot = page.with_extension("png");
    let mut cmd = Command::new("node");
    cmd.arg(root().join("tests/web/replay.mjs"))
        .arg(&tools.1)
        .arg(&tools.0)
        .arg(page)
        .arg(&shot)
        .arg(format!("{shot_t:?}"));
    cmd.args(times.iter().map(|t| format!("{t:?}")));
    let o = cmd.output().expect("run node");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).expect("the driver's JSON");
    assert_eq!(v["errors"], Value::Array(vec![]), "console errors: {v}");
    assert_eq!(
        v["requests"],
        Value::Array(vec![]),
        "requests left the page"
    );
    assert!(
        v["canvas_colors"].as_u64().unwrap() > 50,
        "blank canvas: {v}"
    );
    assert_eq!(
        v["injected"],
        Value::Bool(false),
        "markup from the scene ran"
    );
    assert_eq!(
        v["scripts"], 3,
        "the page has exactly its own three scripts"
    );
    assert_eq!(v["played"], Value::Bool(true), "play() moved time on");
    v
}

/// The largest difference between the page's positions and rotation point and the timeline's
/// at each time, and the float32 bound each is held to.
fn check_states(v: &Value, timeline: &dyn Timeline, times: &[f64]) {
    let states = v["states"].as_array().unwrap();
    assert_eq!(states.len(), times.len());
    let mut worst: f64 = 0.0;
    for (state, &t) in states.iter().zip(times) {
        let snap = timeline.snapshot(t);
        assert_eq!(state["t"].as_f64().unwrap(), t);
        let xyz = |p: &Value| -> [f64; 3] {
            let a = p.as_array().unwrap();
            [0, 1, 2].map(|c| a[c].as_f64().unwrap())
        };
        let got: Vec<[f64; 3]> = state["positions"]
            .as_array()
            .unwrap()
            .iter()
            .map(xyz)
            .collect();
        assert_eq!(got.len(), snap.spacecraft.len());
        // The page keeps positions as float32 about the maneuver's centre: two ulps of its
        // extent (measured: a third of one).
        let extent = snap
            .spacecraft
            .iter()
            .map(|s| s.position.amax())
            .fold(snap.rotation_point.amax(), f64::max);
        let bound = 2.0 * f64::from(f32::EPSILON) * extent.max(1.0);
        let off = |a: &[f64; 3], b: &nalgebra::Vector3<f64>| {
            a.iter()
                .zip(b.iter())
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
        };
        for (g, s) in got.iter().zip(&snap.spacecraft) {
            let d = off(g, &s.position);
            worst = worst.max(d / bound);
            assert!(
                d <= bound,
                "t = {t}: position off by {d:e} m (bound {bound:e})"
            );
        }
        let d = off(&xyz(&state["rotation_point"]), &snap.rotation_point);
        assert!(d <= bound, "t = {t}: rotation point off by {d:e} m");
        let names: Vec<&str> = state["names"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_str().unwrap())
            .collect();
        assert_eq!(names, timeline.info().spacecraft_names);
        for (f, s) in state["fuel"]
            .as_array()
            .unwrap()
            .iter()
            .zip(&snap.spacecraft)
        {
            assert!((f.as_f64().unwrap() - s.fuel).abs() <= 1e-12 * s.fuel.abs().max(1.0));
        }
        if let Some(c) = &snap.campaign {
            assert_eq!(state["retarget"].as_u64().unwrap() as usize, c.retarget);
        }
    }
    eprintln!("largest position error: {worst:.3} of the float32 bound");
}

/// Software WebGL in one Chromium version draws the same image; text and lines may move a
/// pixel on another. The 1280x720 screenshot is compared at half size (a small golden): a
/// channel differs by more than 24 on at most 0.5 % of its pixels.
const SCREENSHOT: Tolerance = Tolerance {
    channel_threshold: 24,
    max_differing_pixels: 640 * 360 / 200,
};

#[test]
fn a_jgcd_plan_plays_at_the_plans_positions_and_matches_its_golden() {
    let Some(tools) = browser() else { return };
    let dir = temp_dir("web-jgcd");
    let page = export(&scene_path("default.toml"), &[], &dir);
    let size = std::fs::metadata(&page).unwrap().len();
    assert!(size <= 2_000_000, "the Table 1 replay is {size} bytes");
    let timeline = common::scene_timeline("default.toml", false);
    let d = timeline.info().duration();
    // 0.37 d lies between two samples: the page's Hermite step is within the bound there too.
    let times = [0.0, 0.5 * d, 0.37 * d, d];
    let v = drive(&tools, &page, 0.5 * d, &times);
    check_states(&v, &timeline, &times);
    let shot = image::open(page.with_extension("png")).unwrap().to_rgba8();
    let shot = image::imageops::resize(&shot, 640, 360, image::imageops::FilterType::Triangle);
    let goldens = root().join("tests/snapshots/web");
    check_snapshot(&goldens, "table1-mid", &shot, SCREENSHOT).unwrap();
}

#[test]
fn the_closed_loop_flight_plays_at_its_positions() {
    let Some(tools) = browser() else { return };
    let dir = temp_dir("web-closed");
    let page = export(&scene_path("default.toml"), &["--closed-loop"], &dir);
    let timeline = common::scene_timeline("default.toml", true);
    let d = timeline.info().duration();
    let times = [0.0, 0.5 * d, d];
    check_states(&drive(&tools, &page, d, &times), &timeline, &times);
}

#[test]
fn an_acc_dynamic_point_plays_at_its_moving_point() {
    let Some(tools) = browser() else { return };
    let dir = temp_dir("web-acc");
    let page = export(&scene_path("acc-dynamic-a.toml"), &[], &dir);
    let timeline = common::scene_timeline("acc-dynamic-a.toml", false);
    let d = timeline.info().duration();
    let times = [0.0, 0.5 * d, d];
    check_states(&drive(&tools, &page, 0.5 * d, &times), &timeline, &times);
}

#[test]
fn a_campaign_plays_its_retargets_at_their_positions() {
    let Some(tools) = browser() else { return };
    let dir = temp_dir("web-campaign");
    let file = scene_path("campaign-acc-planar.toml");
    let page = export(&file, &[], &dir);
    let scene = pivot::scene::Scene::load(&file).unwrap();
    let spec = scene.campaign.as_ref().unwrap();
    let strategy = pivot::sim::timeline::campaign_strategy(spec, None).unwrap();
    let timeline = scene.campaign_timeline(strategy, &|| {}).unwrap();
    let bounds = &timeline.info().rotation_boundaries;
    // The page samples a campaign as the renderer's trails do; a retarget's start is a sample.
    let times = [0.0, bounds[bounds.len() / 2], *bounds.last().unwrap()];
    check_states(&drive(&tools, &page, times[1], &times), &timeline, &times);
}

#[test]
fn hostile_names_show_as_text_and_run_nothing() {
    let Some(tools) = browser() else { return };
    let dir = temp_dir("web-hostile");
    let hostile = r#"</script><script>window.__pwned=1</script>"#;
    let text = std::fs::read_to_string(scene_path("default.toml")).unwrap();
    let text = text
        .replacen(
            "name = \"Table 1, 90 degree rotation, mu = 100\"",
            &format!("name = '{hostile}'"),
            1,
        )
        .replacen("name = \"SC1\"", "name = '<b onmouseover=x>\"&amp;'", 1);
    assert!(
        text.contains("__pwned") && text.contains("<b "),
        "the scene's names moved"
    );
    let file = dir.join("hostile.toml");
    std::fs::write(&file, text).unwrap();
    let page = export(&file, &[], &dir);
    let v = drive(&tools, &page, 100.0, &[0.0]);
    assert_eq!(v["caption"], hostile);
    assert_eq!(v["title"], format!("{hostile} · pivot replay"));
    assert_eq!(v["states"][0]["names"][0], "<b onmouseover=x>\"&amp;");
}
