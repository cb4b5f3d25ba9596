//! Reports of swarms: `plan --json` streamed equals the JSON tree built from the same report, and
//! the capped text report names the spacecraft that truly have the least fuel left.

mod common;

use common::{is_refused, pivot, scene_path, shipped_scenes, temp_dir};
use pivot::limits::{TEXT_REPORT_LIMITING_LISTED, TEXT_REPORT_SPACECRAFT_MAX};
use pivot::report::{
    RotationReport, plan_text, simulation_text, stream_simulation_csv, streamed_simulation_text,
    write_plan_json, write_simulation_csv, write_simulation_json,
};
use pivot::scene::Scene;
use pivot::sim::capability::{HardwareModel, relaxes_hardware, sequence_thrust_capability_used};
use pivot::sim::closed_loop::{SimulationResult, simulate};
use pivot::sim::engine::DryEvent;
use pivot::sim::plan::ManeuverPlan;
use pivot::sim::snapshot::Timeline;
use serde_json::{Value, json};

/// `scenes/swarm-10000.toml` with `count` spacecraft and, if `second`, a second rotation.
fn swarm(count: usize, second: bool) -> (Scene, ManeuverPlan) {
    let text = std::fs::read_to_string(scene_path("swarm-10000.toml")).unwrap();
    let mut text = text.replace("count = 10000", &format!("count = {count}"));
    if second {
        let extra =
            "[[rotation]]\naxis = [1.0, 0.0, 0.0]\nangle_deg = 30.0\nduration = 80000.0\n\n";
        text = text.replace("[plan]", &format!("{extra}[plan]"));
    }
    let scene = Scene::parse(&text, &format!("swarm-{count}.toml")).unwrap();
    let plan = scene.plan(&mut |_| ()).unwrap();
    assert_eq!(plan.spacecraft.len(), count);
    (scene, plan)
}

/// The JSON as it was built before it streamed: a `serde_json::Value` tree of the report.
fn tree_json(scene: &Scene, plan: &ManeuverPlan) -> String {
    let names: Vec<String> = plan.spacecraft.iter().map(|s| s.name.clone()).collect();
    let rotations: Vec<Value> = plan
        .rotations
        .iter()
        .map(|r| serde_json::to_value(RotationReport::of(plan, r)).unwrap())
        .collect();
    let hardware = relaxes_hardware(plan).then(|| sequence_thrust_capability_used(plan));
    let used = plan.cumulative_fuel_used();
    let totals: Vec<Value> = (0..names.len())
        .map(|i| {
            let (c, f0) = (&plan.spacecraft[i], plan.spacecraft[i].fuel);
            let mut row = json!({"name": names[i], "fuel_initial": f0, "fuel_used": used[i], "fuel_final": f0 - used[i]});
            if let Some(capability) = &hardware {
                let m = row.as_object_mut().unwrap();
                m.insert("mass_initial".into(), json!(c.mass_with(f0)));
                m.insert("mass_final".into(), json!(c.mass_with(f0 - used[i])));
                m.insert("thrust_capability_used".into(), json!(capability[i]));
            }
            row
        })
        .collect();
    let mut top = if rotations.len() == 1 {
        rotations[0].clone()
    } else {
        json!({ "spacecraft": totals, "fuel_used_total": used.iter().sum::<f64>() })
    };
    let m = top.as_object_mut().unwrap();
    m.insert("scene".into(), json!(scene.name));
    m.insert("file".into(), json!(scene.file));
    m.insert("model".into(), json!(plan.settings.model.as_str()));
    m.insert("mu".into(), json!(plan.settings.mu));
    m.insert("duration_total".into(), json!(plan.duration()));
    m.insert("rotations".into(), Value::Array(rotations));
    if hardware.is_some() {
        m.insert(
            "hardware".into(),
            json!(HardwareModel::of(&plan.spacecraft)),
        );
    }
    if let Some(e) = pivot::report::orbit::EnvironmentReport::of(&plan.settings.environment) {
        m.insert("environment".into(), json!(e));
    }
    serde_json::to_string_pretty(&top).unwrap() + "\n"
}

fn streamed_json(scene: &Scene, plan: &ManeuverPlan) -> String {
    let mut out = Vec::new();
    write_plan_json(scene, plan, &mut out).unwrap();
    String::from_utf8(out).unwrap()
}

/// Marks `k` spacecraft of rotation `r` as run dry, so that the JSON's `ran_dry` is not empty.
fn add_dry(plan: &mut ManeuverPlan, r: usize, k: usize) {
    for i in 0..k {
        let s = (i * 7919) % plan.spacecraft.len();
        plan.rotations[r].dry.push(DryEvent {
            spacecraft: s,
            name: plan.spacecraft[s].name.clone(),
            t: 100.0 + i as f64,
            rotation: r,
        });
    }
}

#[test]
fn streamed_json_equals_the_tree_for_every_shipped_scene() {
    let files = shipped_scenes();
    assert!(files.len() > 20);
    for f in files.into_iter().filter(|f| !is_refused(f)) {
        let scene = Scene::load(&f).unwrap();
        let plan = scene.plan(&mut |_| ()).unwrap();
        let streamed = streamed_json(&scene, &plan);
        assert!(streamed == tree_json(&scene, &plan), "{}", f.display());
    }
}

#[test]
fn streamed_json_equals_the_tree_for_swarms_sequences_and_dry_tanks() {
    let (scene, mut plan) = swarm(100_000, false);
    assert!(streamed_json(&scene, &plan) == tree_json(&scene, &plan));
    add_dry(&mut plan, 0, 3);
    let streamed = streamed_json(&scene, &plan);
    assert!(streamed == tree_json(&scene, &plan));
    assert!(!streamed.contains("null") && !streamed.contains("NaN"));
    let v: Value = serde_json::from_str(&streamed).unwrap();
    assert_eq!(v["spacecraft"].as_array().unwrap().len(), 100_000);
    assert_eq!(v["ran_dry"].as_array().unwrap().len(), 3);

    let (scene, mut plan) = swarm(2_000, true);
    add_dry(&mut plan, 1, 2);
    let streamed = streamed_json(&scene, &plan);
    assert!(streamed == tree_json(&scene, &plan));
    let v: Value = serde_json::from_str(&streamed).unwrap();
    assert_eq!(v["rotations"].as_array().unwrap().len(), 2);
    assert_eq!(v["rotations"][1]["ran_dry"][0]["rotation"], 1);
}

/// The names of `rows` (objects with `name` and the fuel left under `left`), least fuel left
/// first, ties by position: what the text report must list.
fn least_left(rows: &[Value], left: &str) -> Vec<String> {
    let mut order: Vec<usize> = (0..rows.len()).collect();
    let fuel = |i: usize| rows[i][left].as_f64().unwrap();
    order.sort_by(|&a, &b| fuel(a).total_cmp(&fuel(b)).then(a.cmp(&b)));
    order[..TEXT_REPORT_LIMITING_LISTED]
        .iter()
        .map(|&i| rows[i]["name"].as_str().unwrap().to_string())
        .collect()
}

/// The first word of each line after `marker`, up to the line starting with `end`.
fn listed_after(text: &str, marker: &str, end: &str) -> Vec<String> {
    let from = text.find(marker).unwrap_or_else(|| panic!("{marker}"));
    text[from..]
        .lines()
        .skip(1)
        .map(str::trim)
        .filter(|l| !l.starts_with("spacecraft "))
        .take_while(|l| !l.starts_with(end))
        .map(|l| l.split_whitespace().next().unwrap().to_string())
        .collect()
}

#[test]
fn capped_text_lists_the_spacecraft_with_the_least_fuel_left() {
    let (scene, mut plan) = swarm(100_000, false);
    add_dry(&mut plan, 0, 25);
    let text = plan_text(&scene, &plan);
    let v: Value = serde_json::from_str(&streamed_json(&scene, &plan)).unwrap();
    let rows = v["spacecraft"].as_array().unwrap();
    let marker = format!("the {TEXT_REPORT_LIMITING_LISTED} with the least fuel left:");
    let listed = listed_after(&text, &marker, "total");
    assert_eq!(listed, least_left(rows, "fuel_final"));
    assert!(text.contains("  ... 99 990 more spacecraft not listed; use --json for all\n"));
    assert!(text.contains("  ... 15 more ran dry; use --json for all\n"));
    assert_eq!(
        text.matches("ran dry: ").count(),
        TEXT_REPORT_LIMITING_LISTED
    );
    assert!(text.contains(", 100000 spacecraft, 1 rotation,"));
    // The most burnt is the first listed, and the total is over all the spacecraft.
    let most = &rows
        .iter()
        .max_by(|a, b| {
            a["fuel_used"]
                .as_f64()
                .unwrap()
                .total_cmp(&b["fuel_used"].as_f64().unwrap())
        })
        .unwrap();
    let burnt = text
        .lines()
        .find(|l| l.contains("burnt per spacecraft"))
        .unwrap();
    let max = format!(
        "max {:.9} kg ({})",
        most["fuel_used"].as_f64().unwrap(),
        most["name"].as_str().unwrap()
    );
    assert!(burnt.ends_with(&max), "{burnt} / {max}");
    let total = format!("{:.9}", v["fuel_used_total"].as_f64().unwrap());
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("total "))
        .unwrap();
    assert!(line.contains(&total), "{line} / {total}");
    assert!(!text.contains("inf") && !text.contains("NaN"));
}

#[test]
fn capped_sequence_totals_list_the_least_fuel_left_after_the_sequence() {
    let (scene, plan) = swarm(2_000, true);
    let text = plan_text(&scene, &plan);
    let v: Value = serde_json::from_str(&streamed_json(&scene, &plan)).unwrap();
    let rows = v["spacecraft"].as_array().unwrap();
    assert_eq!(rows.len(), 2_000);
    let seq = &text[text.find("\nsequence: 2 rotations").unwrap()..];
    let marker = format!("the {TEXT_REPORT_LIMITING_LISTED} with the least fuel left:");
    assert_eq!(
        listed_after(seq, &marker, "total burnt"),
        least_left(rows, "fuel_final")
    );
    // Each rotation and the sequence say what they left out.
    assert_eq!(
        text.matches("  ... 1 990 more spacecraft not listed; use --json for all\n")
            .count(),
        3
    );
    assert!(!text.contains("inf") && !text.contains("NaN"));
}

#[test]
fn the_text_lists_every_spacecraft_up_to_the_cap_and_summarises_beyond() {
    for (n, summarised) in [
        (TEXT_REPORT_SPACECRAFT_MAX, false),
        (TEXT_REPORT_SPACECRAFT_MAX + 1, true),
    ] {
        let (scene, plan) = swarm(n, false);
        let text = plan_text(&scene, &plan);
        let row = |l: &&str| l.starts_with("  S") && l.as_bytes()[3].is_ascii_digit();
        let rows = text.lines().filter(row).count();
        let expected = if summarised {
            TEXT_REPORT_LIMITING_LISTED
        } else {
            n
        };
        assert_eq!(rows, expected, "{n} spacecraft");
        assert_eq!(text.contains("not listed"), summarised);
        assert_eq!(text.contains("burnt per spacecraft"), summarised);
    }
}

/// `simulate --json` as it was built before it streamed: a `serde_json::Value` tree.
fn simulation_tree(result: &SimulationResult) -> String {
    let info = result.timeline.info();
    let v3 = |v: &nalgebra::Vector3<f64>| json!([v.x, v.y, v.z]);
    let samples: Vec<Value> = result
        .timeline
        .samples()
        .iter()
        .map(|s| {
            json!({
                "t": s.t,
                "phase": s.phase.label(),
                "angle_turned": s.angle_turned,
                "rotation_point": v3(&s.rotation_point),
                "rotation_point_velocity": v3(&s.rotation_point_velocity),
                "spacecraft": s.spacecraft.iter().map(|c| json!({
                    "position": v3(&c.position),
                    "velocity": v3(&c.velocity),
                    "thrust": v3(&c.thrust),
                    "fuel": c.fuel,
                    "dry": c.dry,
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    let v = json!({
        "scene": info.scene_name,
        "model": info.model,
        "spacecraft_names": info.spacecraft_names,
        "rotation_boundaries": info.rotation_boundaries,
        "max_tracking_error": result.max_tracking_error,
        "ran_dry": result.dry,
        "spacecraft": result.summary(),
        "samples": samples,
    });
    serde_json::to_string(&v).unwrap()
}

#[test]
fn streamed_simulation_json_equals_the_tree() {
    for file in ["fault-sc3-runs-dry.toml", "acc-dynamic-a.toml"] {
        let scene = Scene::load(&scene_path(file)).unwrap();
        let plan = scene.plan(&mut |_| ()).unwrap();
        let result = simulate(&plan, &scene.simulation_options(), &mut |_| ());
        let mut out = Vec::new();
        write_simulation_json(&result, &mut out).unwrap();
        let streamed = String::from_utf8(out).unwrap();
        assert!(streamed == simulation_tree(&result), "{file}");
        if file.starts_with("fault") {
            assert!(!result.dry.is_empty() && streamed.contains("\"ran_dry_at\":1"));
        }
    }
}

#[test]
fn the_plan_shares_the_scenes_spacecraft_and_an_edit_copies_them() {
    let (mut scene, plan) = swarm(1_000, false);
    assert!(plan.spacecraft.shares(&scene.spacecraft));
    let (_, sequence) = swarm(1_000, true);
    assert_eq!(sequence.spacecraft, scene.spacecraft);
    // Writing through the scene leaves the plan's formation as it was planned.
    let before = plan.spacecraft[3].position;
    scene.spacecraft[3].position.x += 1.0;
    assert!(!plan.spacecraft.shares(&scene.spacecraft));
    assert_eq!(plan.spacecraft[3].position, before);
    assert_eq!(scene.spacecraft[3].position.x, before.x + 1.0);
    assert_eq!(plan.spacecraft[4], scene.spacecraft[4]);
}

#[test]
fn drawn_spacecraft_are_named_by_number_with_five_digits_at_least() {
    let text = std::fs::read_to_string(scene_path("swarm-10000.toml")).unwrap();
    let text = text.replace("count = 10000", "count = 100002");
    let scene = Scene::parse(&text, "swarm.toml").unwrap();
    for i in [0, 8, 9, 98, 99_998, 99_999, 100_000, 100_001] {
        assert_eq!(scene.spacecraft[i].name, format!("S{:05}", i + 1));
    }
    let names: std::collections::HashSet<&str> =
        scene.spacecraft.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names.len(), 100_002);
}

#[test]
fn streamed_json_is_the_same_on_one_thread_and_on_many() {
    // 20 000 rows: five blocks, so more than one group of blocks on one thread.
    let (scene, plan) = swarm(20_000, false);
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| streamed_json(&scene, &plan))
    };
    let one = on(1);
    assert!(one == on(5));
    assert!(one == tree_json(&scene, &plan));
}

#[test]
fn streamed_simulation_csv_and_text_equal_those_of_the_kept_samples() {
    let files = [
        "fault-sc3-runs-dry.toml",
        "acc-dynamic-a.toml",
        "jgcd-random-15-mu100.toml",
    ];
    for file in files {
        let scene = Scene::load(&scene_path(file)).unwrap();
        let plan = scene.plan(&mut |_| ()).unwrap();
        let options = scene.simulation_options();
        let result = simulate(&plan, &options, &mut |_| ());
        let mut kept = Vec::new();
        write_simulation_csv(&result, &mut kept).unwrap();
        let (mut streamed, mut rotations) = (Vec::new(), 0);
        let run =
            stream_simulation_csv(&plan, &options, &mut |_| rotations += 1, &mut streamed).unwrap();
        assert!(streamed == kept, "{file}");
        assert_eq!(rotations, plan.rotations.len());
        assert_eq!(run.samples, result.timeline.samples().len());
        let text = streamed_simulation_text(&run);
        assert_eq!(text, simulation_text(&result), "{file}");
    }
}

/// A writer that takes its first `.0` bytes, then fails.
struct FullAfter(usize);

impl std::io::Write for FullAfter {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        if b.len() > self.0 {
            return Err(std::io::Error::other("disk full"));
        }
        self.0 -= b.len();
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn a_streamed_csv_that_cannot_be_written_reports_the_error() {
    let scene = Scene::load(&scene_path("jgcd-random-15-mu100.toml")).unwrap();
    let plan = scene.plan(&mut |_| ()).unwrap();
    let options = scene.simulation_options();
    for room in [0, 10_000] {
        let run = stream_simulation_csv(&plan, &options, &mut |_| (), &mut FullAfter(room));
        assert_eq!(run.err().unwrap().to_string(), "disk full");
    }
}

/// A closed-loop flight of 10^5 spacecraft at the default sampling would keep ~2 * 10^8 samples
/// (18 GB): `simulate` (but with `--csv` alone, which streams), `export --closed-loop` and
/// `render --closed-loop` refuse it in one line naming the field, before planning, and write
/// nothing; a coarser sampling that fits passes the check.
#[test]
fn a_closed_loop_flight_whose_samples_do_not_fit_is_refused() {
    let dir = temp_dir("kept-samples");
    let text = std::fs::read_to_string(scene_path("swarm-10000.toml")).unwrap();
    let big = text.replace("count = 10000", "count = 100000");
    let path = dir.join("swarm-100000.toml");
    std::fs::write(&path, &big).unwrap();
    let scene = path.to_str().unwrap();
    let csv = dir.join("flight.csv");
    let out_file = dir.join("flight.oem");
    let png = dir.join("flight.png");
    let cases: [&[&str]; 4] = [
        &[
            "simulate",
            scene,
            "--csv",
            csv.to_str().unwrap(),
            "--json",
            png.to_str().unwrap(),
        ],
        &["simulate", scene, "--json", csv.to_str().unwrap()],
        &[
            "export",
            scene,
            "--format",
            "oem",
            "--closed-loop",
            "--out",
            out_file.to_str().unwrap(),
        ],
        &[
            "render",
            scene,
            "--closed-loop",
            "--at",
            "0.5",
            "--out",
            png.to_str().unwrap(),
        ],
    ];
    for args in cases {
        let out = pivot(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(
            err.contains("swarm-100000.toml: simulation.sample_every:"),
            "{err}"
        );
        assert!(
            err.contains("100000 spacecraft") && err.contains("raise it to at least 41"),
            "{err}"
        );
        assert!(!csv.exists() && !out_file.exists() && !png.exists());
    }
    let scene = Scene::parse(&big, "swarm-100000.toml").unwrap();
    assert!(scene.check_kept_samples().is_err());
    let coarse = big.replace("[plan]", "[simulation]\nsample_every = 41\n\n[plan]");
    let coarse = Scene::parse(&coarse, "swarm-100000.toml").unwrap();
    assert_eq!(coarse.check_kept_samples(), Ok(()));
    let (small, _) = swarm(10_000, false);
    assert_eq!(small.check_kept_samples(), Ok(()));
}
