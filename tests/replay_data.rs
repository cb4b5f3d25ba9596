//! The HTML replay's page without a browser: one file holding its three scripts, the data
//! inside it read back equals the timeline's samples, scene text cannot leave its string, and
//! bad options are refused with one line and no file. (tests/web_replay.rs plays it in Chromium.)

mod common;

use std::path::{Path, PathBuf};

use base64::Engine as _;
use common::{pivot, scene_path, temp_dir};
use pivot::sim::snapshot::Timeline;
use serde_json::Value;

fn export(scene: &Path, flags: &[&str], dir: &Path) -> (PathBuf, String) {
    let out = dir.join("replay.html");
    let mut args = vec!["export", scene.to_str().unwrap(), "--format", "html"];
    args.extend_from_slice(&["--out", out.to_str().unwrap()]);
    args.extend_from_slice(flags);
    let o = pivot(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = std::fs::read_to_string(&out).unwrap();
    (out, page)
}

/// The JSON of the page's data element.
fn data(page: &str) -> Value {
    let open = r#"<script type="application/json" id="pivot-data">"#;
    let start = page.find(open).expect("a data element") + open.len();
    let len = page[start..].find("</script>").expect("its end");
    serde_json::from_str(&page[start..start + len]).expect("its JSON")
}

fn floats32(v: &Value) -> Vec<f32> {
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(v.as_str().unwrap())
        .unwrap();
    bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect()
}

#[test]
fn the_table1_page_holds_its_scripts_and_the_plans_samples() {
    let dir = temp_dir("replay-data");
    let (_, page) = export(&scene_path("default.toml"), &[], &dir);
    assert!(page.len() <= 2_000_000, "{} bytes", page.len());
    assert_eq!(
        page.matches("<script").count(),
        3,
        "three scripts, none from outside"
    );
    assert!(!page.contains("<link") && !page.contains(" src="));
    let d = data(&page);
    let timeline = common::scene_timeline("default.toml", false);
    let info = timeline.info();
    let times: Vec<f64> = d["times"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_f64().unwrap())
        .collect();
    assert_eq!(times.first(), Some(&0.0));
    assert_eq!(times.last(), Some(&info.duration()));
    assert!(times.windows(2).all(|w| w[0] < w[1]));
    // Every phase boundary is a sample: the page never blends across a thrust switch.
    for (a, b, _) in timeline.phase_spans() {
        assert!(times.contains(&a) && times.contains(&b));
    }
    let origin: Vec<f64> = d["origin"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let pos = floats32(&d["positions"]);
    let n = info.spacecraft_names.len();
    assert_eq!(pos.len(), times.len() * n * 3);
    let k = times.len() / 3;
    let snap = timeline.snapshot(times[k]);
    for (i, s) in snap.spacecraft.iter().enumerate() {
        for c in 0..3 {
            let stored = f64::from(pos[(k * n + i) * 3 + c]) + origin[c];
            assert!(
                (stored - s.position[c]).abs() <= 1e-4,
                "{stored} vs {}",
                s.position[c]
            );
        }
    }
    assert_eq!(d["names"], serde_json::json!(info.spacecraft_names));
}

#[test]
fn scene_text_never_leaves_its_string() {
    let dir = temp_dir("replay-hostile");
    let text = std::fs::read_to_string(scene_path("default.toml")).unwrap();
    let hostile = r#"</script><!--<script>alert(1)</script>&"'"#;
    let quoted = hostile.replace('"', "\\\"");
    let text = text.replacen("name = \"SC2\"", &format!("name = \"{quoted}\""), 1);
    let file = dir.join("hostile.toml");
    std::fs::write(&file, text).unwrap();
    let (_, page) = export(&file, &[], &dir);
    assert_eq!(page.matches("<script").count(), 3);
    assert!(!page.contains("alert(1)</script>"));
    assert!(!page.contains("<!--"));
    assert_eq!(data(&page)["names"][1], hostile);
}

#[test]
fn a_swarm_keeps_every_position_once_and_its_rigid_motion() {
    let dir = temp_dir("replay-swarm");
    let (_, page) = export(&scene_path("swarm-10000.toml"), &[], &dir);
    let d = data(&page);
    let swarm = &d["swarm"];
    assert_eq!(floats32(&swarm["base"]).len(), 10_000 * 3);
    assert!(
        !swarm["pose"].as_str().unwrap().is_empty(),
        "a plan is rigid"
    );
    assert!(d["detail"].as_array().unwrap().len() <= 401);
}

#[test]
fn a_step_is_refused_for_the_replay_with_one_line_and_no_file() {
    let dir = temp_dir("replay-step");
    let out = dir.join("r.html");
    let o = pivot(&[
        "export",
        "scenes/default.toml",
        "--format",
        "html",
        "--out",
        out.to_str().unwrap(),
        "--step",
        "10",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("--step") && err.contains("html"), "{err}");
    assert!(!out.exists());
}
