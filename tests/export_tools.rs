//! The recipes of docs/exports.md ("Opening the files") run with the real tools, offline: Orekit
//! reads the OEM and the AEM, Blender imports the .glb, CesiumJS in Chromium loads the CZML, and
//! what each tool holds at both ends of the maneuver is what pivot planned. The drivers are
//! tests/tools/; each test skips with a notice where its tool is absent (`.ci/tools` installs
//! them, `.ci/run` says where through PIVOT_OREKIT_PYTHON, PIVOT_BLENDER, PIVOT_CHROMIUM,
//! PIVOT_PLAYWRIGHT and PIVOT_CESIUM).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{pivot, root, scene_path, temp_dir, tool_path, tool_paths};
use nalgebra::{Quaternion, Vector3};
use pivot::export::Track;
use pivot::scene::Scene;
use pivot::sim::campaign::Strategy;
use serde_json::Value;

/// The shipped scene `file` copied into `dir` with `export` as its `[export]` table.
fn placed(dir: &Path, file: &str, export: &str) -> PathBuf {
    let text = std::fs::read_to_string(scene_path(file)).unwrap();
    let out = dir.join(file);
    std::fs::write(&out, format!("{text}\n[export]\n{export}")).unwrap();
    out
}

/// `pivot export` of the scene file `scene` as `format` (with `extra` flags) into `dir`.
fn export(dir: &Path, scene: &Path, format: &str, extra: &[&str]) -> PathBuf {
    let stem = scene.file_stem().unwrap().to_string_lossy();
    let out = dir.join(format!("{stem}.{format}"));
    let mut args = vec!["export", scene.to_str().unwrap(), "--format", format];
    args.extend(["--out", out.to_str().unwrap()]);
    args.extend(extra);
    let o = pivot(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

/// What pivot samples for `pivot export` of the scene: a campaign's equalised campaign, else the
/// plan, every `step` seconds or at the timeline's own samples.
fn track_of(scene: &Scene, step: Option<f64>) -> Track {
    if scene.campaign.is_some() {
        let timeline = scene
            .campaign_timeline(Strategy::Equalised, &|| {})
            .unwrap();
        pivot::export::campaign_track(scene, &timeline, step).unwrap()
    } else {
        let plan = scene.plan(&mut |_| {}).unwrap();
        pivot::export::track(scene, plan, false, step).unwrap()
    }
}

/// The largest distance of any sample from the scene's origin (m): the scale of the formation.
fn scale(track: &Track) -> f64 {
    let all = track.positions.iter().flatten();
    all.chain(&track.rotation_point)
        .map(|p| p.norm())
        .fold(1.0, f64::max)
}

/// Runs a driver; its stderr and stdout on failure.
fn run(cmd: &mut Command) {
    let o = cmd.output().expect("run the tool");
    assert!(
        o.status.success(),
        "{:?}: {}\n{}{}",
        cmd,
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn vec3(v: &Value) -> Vector3<f64> {
    let a = v.as_array().unwrap_or_else(|| panic!("not a vector: {v}"));
    assert_eq!(a.len(), 3, "{v}");
    Vector3::new(
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    )
}

/// `got` (a JSON vector) is `want` within `tol`.
fn near(what: &str, got: &Value, want: Vector3<f64>, tol: f64) {
    let d = (vec3(got) - want).norm();
    assert!(d <= tol, "{what}: {got} vs {want:?} ({d} > {tol})");
}

/// The docs' fenced code that is a driver's recipe: the lines between `recipe: begin` and
/// `recipe: end`, less their common indentation.
fn recipe(driver: &str) -> String {
    let text = std::fs::read_to_string(root().join("tests/tools").join(driver)).unwrap();
    let lines: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.contains("recipe: begin"))
        .skip(1)
        .take_while(|l| !l.contains("recipe: end"))
        .collect();
    assert!(!lines.is_empty(), "{driver}: no recipe");
    let indent = lines
        .iter()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.len() - l.trim_start().len())
        .min()
        .unwrap_or(0);
    let body: Vec<&str> = lines
        .iter()
        .map(|l| l.get(indent..).unwrap_or("").trim_end())
        .collect();
    body.join("\n") + "\n"
}

/// The fenced code blocks of a Markdown text, each less its fence's indentation.
fn fenced_blocks(text: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut open: Option<(usize, Vec<&str>)> = None;
    for line in text.lines() {
        let fence = line.trim_start().starts_with("```");
        match (&mut open, fence) {
            (None, true) => open = Some((line.len() - line.trim_start().len(), Vec::new())),
            (Some((_, lines)), true) => {
                blocks.push(lines.join("\n") + "\n");
                open = None;
            }
            (Some((indent, lines)), false) => {
                lines.push(line.get(*indent..).unwrap_or("").trim_end());
            }
            (None, false) => {}
        }
    }
    blocks
}

#[test]
fn the_docs_show_each_recipe_as_its_test_runs_it() {
    let docs = std::fs::read_to_string(root().join("docs/exports.md")).unwrap();
    let blocks = fenced_blocks(&docs);
    for driver in ["orekit_read.py", "blender_import.py", "cesium_load.mjs"] {
        let code = recipe(driver);
        assert!(
            blocks.contains(&code),
            "docs/exports.md shows no code block that is the recipe of tests/tools/{driver}:\n{code}"
        );
    }
}

#[test]
fn orekit_reads_the_states_and_the_attitude_pivot_planned() {
    let Some(python) = tool_path("PIVOT_OREKIT_PYTHON", "a Python with orekit-jpype") else {
        return;
    };
    let dir = temp_dir("tools-orekit");
    let cases: [(&str, &str, Option<f64>, &[&str]); 2] = [
        ("default.toml", "ref_frame = \"GCRF\"\n", None, &[]),
        (
            "campaign-acc-planar.toml",
            "ref_frame = \"GCRF\"\nepoch = \"2030-06-01T00:00:00\"\n",
            Some(50.0),
            &["--step", "50", "--strategy", "equalised"],
        ),
    ];
    for (file, table, step, extra) in cases {
        let scene_file = placed(&dir, file, table);
        let scene = Scene::load(&scene_file).unwrap();
        let track = track_of(&scene, step);
        let (oem, aem) = (
            export(&dir, &scene_file, "oem", extra),
            export(&dir, &scene_file, "aem", extra),
        );
        let out = dir.join("orekit.json");
        run(Command::new(&python)
            .arg(root().join("tests/tools/orekit_read.py"))
            .args([&oem, &aem, &out]));
        let r = json(&out);
        let n = track.times.len();
        let ends = [(0, "first"), (n - 1, "last")];
        let epoch = |k: usize| scene.export.epoch.after(track.times[k]).iso();
        let segments = r["oem"].as_array().unwrap();
        assert_eq!(segments.len(), track.names.len(), "{file}");
        for (i, s) in segments.iter().enumerate() {
            assert_eq!(s["name"], track.names[i].as_str(), "{file}");
            assert_eq!(s["count"], n, "{file}");
            for (k, end) in ends {
                let what = format!("{file}: {} {end}", track.names[i]);
                assert_eq!(s[end]["epoch"], epoch(k).as_str(), "{what}");
                let p = track.positions[k][i] + scene.export.origin;
                near(&what, &s[end]["position"], p, 1e-8 + 1e-12 * p.norm());
                let v = track.velocities[k][i];
                near(&what, &s[end]["velocity"], v, 1e-11);
            }
        }
        let a = &r["aem"];
        assert_eq!(a["count"], n, "{file}");
        for (k, end) in ends {
            assert_eq!(a[end]["epoch"], epoch(k).as_str(), "{file} {end}");
            let q: Vec<f64> = a[end]["q"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            let got = Quaternion::new(q[0], q[1], q[2], q[3]);
            let want = *track.attitude[k].quaternion();
            let err = (got - want).norm().min((got + want).norm());
            assert!(err < 1e-12, "{file} {end}: {got:?} vs {want:?}");
        }
        // Orekit's own reading: its last attitude turns the formation's start into its end.
        for (j, pair) in r["rigid"].as_array().unwrap().iter().enumerate() {
            near(
                &format!("{file}: offset {}", j + 1),
                &pair["predicted"],
                vec3(&pair["actual"]),
                1e-6 * scale(&track),
            );
        }
    }
}

/// The triangles of a sphere as docs/exports.md states them ("low-poly sphere (N triangles)").
fn documented_triangles() -> u64 {
    let docs = std::fs::read_to_string(root().join("docs/exports.md")).unwrap();
    let (_, after) = docs
        .split_once("low-poly sphere (")
        .expect("docs/exports.md states the sphere's triangles");
    after.split(' ').next().unwrap().parse().unwrap()
}

#[test]
fn blender_imports_the_glb_with_the_frames_and_the_positions_pivot_planned() {
    let Some(blender) = tool_path("PIVOT_BLENDER", "the blender binary") else {
        return;
    };
    let dir = temp_dir("tools-blender");
    let faces = documented_triangles();
    // The campaign's 216000 s at 24 fps would pass Blender's last frame: 4 fps.
    for (file, fps) in [("default.toml", 24u32), ("campaign-acc-planar.toml", 4)] {
        let scene_file = scene_path(file);
        let scene = Scene::load(&scene_file).unwrap();
        let track = track_of(&scene, None);
        let extra: &[&str] = if scene.campaign.is_some() {
            &["--strategy", "equalised"]
        } else {
            &[]
        };
        let glb = export(&dir, &scene_file, "gltf", extra);
        let out = dir.join("blender.json");
        run(Command::new(&blender)
            .args([
                "-b",
                "--factory-startup",
                "--python-exit-code",
                "1",
                "--python",
            ])
            .arg(root().join("tests/tools/blender_import.py"))
            .arg("--")
            .arg(&glb)
            .arg(fps.to_string())
            .arg(&out));
        let r = json(&out);
        let duration = *track.times.last().unwrap();
        let last_key = duration * f64::from(fps);
        assert_eq!(r["fps"], fps, "{file}");
        assert_eq!(r["frames"][0], 0, "{file}: the first frame");
        assert_eq!(r["frames"][1], last_key.ceil(), "{file}: the last frame");
        for (name, range) in r["actions"].as_object().unwrap() {
            let end = range[1].as_f64().unwrap();
            assert!(
                (end - last_key).abs() <= 1e-6 * last_key,
                "{file} {name}: {end}"
            );
        }
        let objects = &r["objects"];
        let tol = 1e-6 * scale(&track);
        let n = track.times.len();
        for (i, name) in track.names.iter().enumerate() {
            let o = &objects[name.as_str()];
            assert_eq!(o["faces"], faces, "{file} {name}: faces");
            assert_eq!(o["animated"], true, "{file} {name}");
            near(
                &format!("{file} {name} first"),
                &o["first"],
                track.positions[0][i],
                tol,
            );
            near(
                &format!("{file} {name} last"),
                &o["last"],
                track.positions[n - 1][i],
                tol,
            );
        }
        let point = &objects["rotation point"];
        assert_eq!(point["faces"], faces, "{file}: the rotation point's faces");
        assert_eq!(point["animated"], track.point_moves, "{file}");
        let (p0, p1) = (track.rotation_point[0], track.rotation_point[n - 1]);
        near(&format!("{file}: point first"), &point["first"], p0, tol);
        let at_end = if track.point_moves { p1 } else { p0 };
        near(&format!("{file}: point last"), &point["last"], at_end, tol);
        let axes: Vec<&Value> = objects
            .as_object()
            .unwrap()
            .iter()
            .filter(|(k, _)| k.starts_with("axis "))
            .map(|(_, v)| v)
            .collect();
        assert!(!axes.is_empty(), "{file}: no axis");
        assert!(axes.iter().all(|a| a["edges"] == 1 && a["faces"] == 0));
        assert_eq!(
            objects.as_object().unwrap().len(),
            track.names.len() + 1 + axes.len(),
            "{file}: {}",
            objects
        );
    }
}

/// Each sampled position of pivot's CZML at its first and last sample, by packet id.
fn written_ends(czml: &Path) -> std::collections::HashMap<String, [Vector3<f64>; 2]> {
    let doc = json(czml);
    let mut out = std::collections::HashMap::new();
    for packet in doc.as_array().unwrap() {
        let Some(c) = packet["position"]["cartesian"].as_array() else {
            continue;
        };
        let c: Vec<f64> = c.iter().map(|x| x.as_f64().unwrap()).collect();
        let at = |j: usize| Vector3::new(c[j + 1], c[j + 2], c[j + 3]);
        let id = packet["id"].as_str().unwrap().to_string();
        out.insert(id, [at(0), at(c.len() - 4)]);
    }
    out
}

#[test]
fn cesium_places_every_entity_where_pivot_planned_it() {
    let tools = [
        ("PIVOT_CHROMIUM", "the chromium binary"),
        ("PIVOT_PLAYWRIGHT", "node_modules/playwright-core"),
        ("PIVOT_CESIUM", "node_modules/cesium"),
    ];
    let Some(found) = tool_paths(&tools) else {
        return;
    };
    let dir = temp_dir("tools-cesium");
    let cases = [
        ("default.toml", ""),
        ("acc-dynamic-a.toml", "origin = [7000e3, 0.0, 1000.0]\n"),
    ];
    let mut czmls = Vec::new();
    let mut scenes = Vec::new();
    for (file, table) in cases {
        let scene_file = placed(&dir, file, table);
        czmls.push(export(&dir, &scene_file, "czml", &[]));
        scenes.push(Scene::load(&scene_file).unwrap());
    }
    let out = dir.join("cesium.json");
    let mut cmd = Command::new("node");
    cmd.arg(root().join("tests/tools/cesium_load.mjs"))
        .arg(&out)
        .args(&czmls);
    for ((var, _), path) in tools.iter().zip(&found) {
        cmd.env(var, path);
    }
    run(&mut cmd);
    let r = json(&out);
    assert_eq!(r["left"], serde_json::json!([]), "requests left the page");
    let results = r["results"].as_array().unwrap();
    assert_eq!(results.len(), cases.len());
    for (c, (file, _)) in cases.iter().enumerate() {
        let (scene, result) = (&scenes[c], &results[c]);
        let track = track_of(scene, None);
        let written = written_ends(&czmls[c]);
        let n = track.times.len();
        let ends = [(0, "start"), (n - 1, "stop")];
        let origin = scene.export.origin;
        let epoch = |k: usize| format!("{}Z", scene.export.epoch.after(track.times[k]).iso());
        let clock = serde_json::json!([epoch(0), epoch(n - 1)]);
        assert_eq!(result["clock"], clock, "{file}: the viewer's clock");
        assert_eq!(result["data_clock"], clock, "{file}: the file's clock");
        let tol = 1e-6 * scale(&track) + 1e-12 * origin.norm();
        let entities = result["entities"].as_object().unwrap();
        assert_eq!(
            entities.len(),
            track.names.len() + 4,
            "{file}: {entities:?}"
        );
        let at = |id: &str| {
            entities
                .get(id)
                .unwrap_or_else(|| panic!("{file}: no entity {id}"))
        };
        for (i, name) in track.names.iter().enumerate() {
            let e = at(&format!("spacecraft/{i}"));
            assert_eq!(e["name"], name.as_str(), "{file}");
            for (k, end) in ends {
                let what = format!("{file} {name} {end}");
                near(&what, &e[end], track.positions[k][i] + origin, tol);
            }
        }
        for (k, end) in ends {
            let point = track.rotation_point[k] + origin;
            near(
                &format!("{file}: point {end}"),
                &at("rotation-point")[end],
                point,
                tol,
            );
            // The axis's ends: either side of the rotation point along the axis.
            let (minus, plus) = (vec3(&at("axis/-")[end]), vec3(&at("axis/+")[end]));
            let mid = (minus + plus) / 2.0;
            assert!((mid - point).norm() <= tol, "{file} {end}: {mid:?}");
            let along = (plus - minus).normalize();
            assert!(
                (along - track.axis[k]).norm() < 1e-6,
                "{file} {end}: {along:?}"
            );
            // ... where pivot wrote them (the half-length is the renderer's radius).
            for (id, got) in [("axis/-", minus), ("axis/+", plus)] {
                let want = written[id][if k == 0 { 0 } else { 1 }];
                assert!(
                    (got - want).norm() <= tol,
                    "{file} {id} {end}: {got:?} vs {want:?}"
                );
            }
            // The polyline joins the two ends as the viewer draws them (Earth-fixed).
            let line = at("axis")[format!("{end}_polyline")].as_array().unwrap();
            assert_eq!(line.len(), 2, "{file}");
            for (got, id) in line.iter().zip(["axis/-", "axis/+"]) {
                near(
                    &format!("{file} {end}"),
                    got,
                    vec3(&at(id)[format!("{end}_fixed")]),
                    tol,
                );
            }
        }
        // Drawn through the IAU 2006 ICRF-to-fixed tables the recipe loads.
        for (id, e) in entities.iter().filter(|(id, _)| *id != "axis") {
            for (_, end) in ends {
                let fixed = &e[format!("{end}_fixed")];
                let want = &e[format!("{end}_icrf_to_fixed")];
                assert!(want.is_array(), "{file} {id}: no ICRF data at the {end}");
                near(&format!("{file} {id} {end} fixed"), fixed, vec3(want), tol);
            }
        }
    }
}
