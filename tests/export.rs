//! `pivot export`: the files hold the timeline's values (read back here by small parsers of our
//! own), and independent, well-kept parsers accept them (ccsds-ndm, czml3, gltf-validator) where
//! `.ci/run` installed them.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{pivot, scene_path, temp_dir};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use pivot::scene::{Epoch, Scene, civil_from_days, days_from_civil};
use pivot::sim::campaign::Strategy;
use pivot::sim::plan::ManeuverPlan;
use pivot::sim::snapshot::Timeline;

fn load(file: &str) -> (Scene, ManeuverPlan) {
    let scene = Scene::load(&scene_path(file)).unwrap();
    let plan = scene.plan(&mut |_| {}).unwrap();
    (scene, plan)
}

/// Runs `pivot export` of the shipped scene `scene` into `dir`; the file's path and the
/// command's output.
fn export(
    dir: &Path,
    scene: &str,
    format: &str,
    extra: &[&str],
) -> (PathBuf, std::process::Output) {
    export_file(dir, &scene_path(scene), format, extra)
}

/// [`export`] of the scene file at `scene`.
fn export_file(
    dir: &Path,
    scene: &Path,
    format: &str,
    extra: &[&str],
) -> (PathBuf, std::process::Output) {
    let out = dir.join(format!("out.{format}"));
    let mut args = vec!["export", scene.to_str().unwrap(), "--format", format];
    args.extend(["--out", out.to_str().unwrap()]);
    args.extend(extra);
    let o = pivot(&args);
    (out, o)
}

fn exported(scene: &str, format: &str, extra: &[&str]) -> PathBuf {
    let dir = temp_dir(&format!("export-{format}"));
    let (out, o) = export(&dir, scene, format, extra);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

/// An OEM segment as read back: the object's name and (epoch, position m, velocity m/s).
struct Segment {
    name: String,
    keys: Vec<(String, String)>,
    states: Vec<(String, Vector3<f64>, Vector3<f64>)>,
}

/// A minimal KVN reader of the OEM this program writes: segments of metadata and state lines.
fn read_oem(text: &str) -> (Vec<(String, String)>, Vec<Segment>) {
    let mut header = Vec::new();
    let mut segs: Vec<Segment> = Vec::new();
    let mut in_meta = false;
    for line in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
        if line == "META_START" {
            in_meta = true;
            segs.push(Segment {
                name: String::new(),
                keys: Vec::new(),
                states: Vec::new(),
            });
        } else if line == "META_STOP" {
            in_meta = false;
        } else if let Some((k, v)) = line.split_once(" = ") {
            let kv = (k.to_string(), v.to_string());
            match segs.last_mut() {
                Some(s) if in_meta => {
                    if k == "OBJECT_NAME" {
                        s.name = v.to_string();
                    }
                    s.keys.push(kv);
                }
                _ => header.push(kv),
            }
        } else if !line.starts_with("COMMENT") {
            let f: Vec<&str> = line.split_whitespace().collect();
            let n: Vec<f64> = f[1..].iter().map(|x| x.parse().unwrap()).collect();
            let s = segs.last_mut().unwrap();
            let km = |a: &[f64]| Vector3::new(a[0], a[1], a[2]) * 1000.0;
            s.states
                .push((f[0].to_string(), km(&n[0..3]), km(&n[3..6])));
        }
    }
    (header, segs)
}

/// The distance of `p` from the line through `r` along unit `z`.
fn from_axis(p: &Vector3<f64>, r: &Vector3<f64>, z: &Vector3<f64>) -> f64 {
    let d = p - r;
    (d - z * d.dot(z)).norm()
}

#[test]
fn oem_starts_at_the_scene_keeps_the_radius_and_ends_where_the_plan_does() {
    let (scene, plan) = load("default.toml");
    let text = std::fs::read_to_string(exported("default.toml", "oem", &[])).unwrap();
    let (header, segs) = read_oem(&text);
    assert!(header.contains(&("CCSDS_OEM_VERS".into(), "2.0".into())));
    assert!(header.contains(&("ORIGINATOR".into(), "pivot".into())));
    assert_eq!(segs.len(), scene.spacecraft.len());
    let r = &plan.rotations[0];
    let z = r.rotation.axis.into_inner();
    for (i, s) in segs.iter().enumerate() {
        let sc = &scene.spacecraft[i];
        assert_eq!(s.name, sc.name);
        for key in [
            "OBJECT_ID",
            "CENTER_NAME",
            "REF_FRAME",
            "TIME_SYSTEM",
            "START_TIME",
            "STOP_TIME",
        ] {
            assert!(s.keys.iter().any(|(k, _)| k == key), "{key} missing");
        }
        assert!(s.keys.contains(&("TIME_SYSTEM".into(), "UTC".into())));
        let (e0, p0, v0) = &s.states[0];
        assert_eq!(e0, "2000-01-01T12:00:00.000000");
        assert!((p0 - sc.position).norm() <= 1e-9 * sc.position.norm().max(1.0));
        assert!(v0.norm() < 1e-12);
        let d0 = from_axis(&sc.position, &r.rotation_point, &z);
        for (_, p, _) in &s.states {
            let d = from_axis(p, &r.rotation_point, &z);
            assert!((d - d0).abs() <= 1e-9 * d0, "{}: {d} vs {d0}", s.name);
        }
        let (_, last, _) = s.states.last().unwrap();
        assert!(
            (last - r.end_positions[i]).norm() < 1e-3,
            "{}: {last} vs {}",
            s.name,
            r.end_positions[i]
        );
    }
}

#[test]
fn the_samples_hold_every_phase_boundary_and_both_ends_with_and_without_step() {
    let (scene, plan) = load("jgcd-random-15-mu0.toml");
    let duration = plan.duration();
    for step in [None, Some(37.0)] {
        let track = pivot::export::track(&scene, plan.clone(), false, step).unwrap();
        let t = &track.times;
        assert_eq!((t[0], *t.last().unwrap()), (0.0, duration));
        assert!(t.windows(2).all(|w| w[1] - w[0] >= 2e-6), "increasing");
        for b in &track.boundaries {
            assert!(t.iter().any(|x| x == b), "boundary {b} missing ({step:?})");
        }
        if let Some(h) = step {
            // Every multiple of the step is there, or a boundary within two microseconds of it.
            let n = (duration / h).floor() as usize;
            for k in 0..=n {
                let want = k as f64 * h;
                assert!(t.iter().any(|x| (x - want).abs() < 2e-6), "{want} missing");
            }
            assert!(t.len() <= n + 1 + track.boundaries.len());
        }
    }
}

#[test]
fn aem_is_the_identity_at_the_start_and_the_sequence_product_at_the_end() {
    let (scene, _) = load("jgcd-random-15-mu0.toml");
    let text = std::fs::read_to_string(exported("jgcd-random-15-mu0.toml", "aem", &[])).unwrap();
    for key in [
        "QUATERNION_TYPE = LAST",
        "ATTITUDE_DIR = A2B",
        "ATTITUDE_TYPE = QUATERNION",
    ] {
        assert!(text.contains(key), "{key}");
    }
    let data = text
        .split("DATA_START")
        .nth(1)
        .unwrap()
        .split("DATA_STOP")
        .next()
        .unwrap();
    let quats: Vec<[f64; 4]> = data
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let n: Vec<f64> = l
                .split_whitespace()
                .skip(1)
                .map(|x| x.parse().unwrap())
                .collect();
            [n[0], n[1], n[2], n[3]]
        })
        .collect();
    assert_eq!(quats[0], [0.0, 0.0, 0.0, 1.0]);
    let mut want = UnitQuaternion::identity();
    for r in &scene.rotations {
        let [x, y, z, w] = r.quaternion();
        want = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)) * want;
    }
    let last = quats.last().unwrap();
    let got = Quaternion::new(last[3], last[0], last[1], last[2]);
    let err = (got - *want.quaternion())
        .norm()
        .min((got + *want.quaternion()).norm());
    assert!(err < 1e-9, "{got:?} vs {want:?}");
    assert!(
        quats
            .iter()
            .all(|q| (q.iter().map(|c| c * c).sum::<f64>() - 1.0).abs() < 1e-12)
    );
}

/// A .glb read back: its JSON chunk and its binary chunk.
fn read_glb(bytes: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap()) as usize;
    assert_eq!(&bytes[0..4], b"glTF");
    assert_eq!(u32_at(4), 2);
    assert_eq!(u32_at(8), bytes.len());
    let json_len = u32_at(12);
    assert_eq!(&bytes[16..20], b"JSON");
    assert_eq!(json_len % 4, 0);
    let json = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let b = 20 + json_len;
    let bin_len = u32_at(b);
    assert_eq!(&bytes[b + 4..b + 8], b"BIN\0");
    assert_eq!(bin_len % 4, 0);
    (json, bytes[b + 8..b + 8 + bin_len].to_vec())
}

/// The floats of accessor `i`.
fn floats(json: &serde_json::Value, bin: &[u8], i: usize) -> Vec<f32> {
    let a = &json["accessors"][i];
    let v = &json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
    let off = v["byteOffset"].as_u64().unwrap() as usize;
    let len = v["byteLength"].as_u64().unwrap() as usize;
    assert_eq!(off % 4, 0);
    bin[off..off + len]
        .chunks(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

#[test]
fn gltf_keyframes_at_the_phase_boundaries_are_the_timelines_positions() {
    let (scene, plan) = load("acc-dynamic-a.toml");
    let tl = scene.timeline(plan, false);
    let bytes = std::fs::read(exported("acc-dynamic-a.toml", "gltf", &[])).unwrap();
    let (json, bin) = read_glb(&bytes);
    assert_eq!(json["asset"]["version"], "2.0");
    // Each body's sphere: 80 triangles, as docs/exports.md states (and Blender imports).
    let tri = json["meshes"][0]["primitives"][0]["indices"]
        .as_u64()
        .unwrap() as usize;
    assert_eq!(json["accessors"][tri]["count"], 3 * 80);
    let anim = &json["animations"][0];
    let n = scene.spacecraft.len();
    // The dynamic point moves: one channel per spacecraft and one for the point.
    assert_eq!(anim["channels"].as_array().unwrap().len(), n + 1);
    for (c, ch) in anim["channels"].as_array().unwrap().iter().enumerate() {
        assert_eq!(ch["target"]["node"], c);
        assert_eq!(ch["target"]["path"], "translation");
        let s = &anim["samplers"][ch["sampler"].as_u64().unwrap() as usize];
        assert_eq!(s["interpolation"], "LINEAR");
        let times = floats(&json, &bin, s["input"].as_u64().unwrap() as usize);
        let out = floats(&json, &bin, s["output"].as_u64().unwrap() as usize);
        for (a, b, _) in tl.phase_spans() {
            for t in [a, b] {
                let k = times
                    .iter()
                    .position(|&x| x == t as f32)
                    .expect("boundary keyframe");
                let snap = tl.snapshot(t);
                let p = if c < n {
                    snap.spacecraft[c].position
                } else {
                    snap.rotation_point
                };
                // y-up: glTF (x, y, z) = scene (x, z, -y).
                let want = [p.x, p.z, -p.y];
                for j in 0..3 {
                    let got = f64::from(out[3 * k + j]);
                    assert!(
                        (got - want[j]).abs() <= 1e-6 * p.norm().max(1.0),
                        "{t}: {got} vs {}",
                        want[j]
                    );
                }
            }
        }
    }
}

#[test]
fn czml_has_the_clock_the_spacecraft_the_point_and_the_axis() {
    let (scene, plan) = load("default.toml");
    let text = std::fs::read_to_string(exported("default.toml", "czml", &[])).unwrap();
    let doc: Vec<serde_json::Value> = serde_json::from_str(&text).unwrap();
    assert_eq!(doc[0]["id"], "document");
    assert_eq!(
        doc[0]["clock"]["interval"],
        "2000-01-01T12:00:00.000000Z/2000-01-01T23:06:40.000000Z"
    );
    assert_eq!(doc.len(), scene.spacecraft.len() + 5);
    let sc = &doc[1];
    assert_eq!(sc["name"], scene.spacecraft[0].name.as_str());
    assert_eq!(sc["position"]["referenceFrame"], "INERTIAL");
    let c: Vec<f64> = sc["position"]["cartesian"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(&c[0..4], &[0.0, 110.0, 0.0, 0.0]);
    let end = plan.rotations[0].end_positions[0];
    let l = c.len();
    assert_eq!(c[l - 4], plan.duration());
    assert!((Vector3::new(c[l - 3], c[l - 2], c[l - 1]) - end).norm() < 1e-3);
    assert!(
        doc.iter()
            .any(|p| p["polyline"]["positions"]["references"].is_array())
    );
}

#[test]
fn the_export_table_moves_the_epoch_and_the_origin() {
    let dir = temp_dir("export-table");
    let text = std::fs::read_to_string(scene_path("default.toml")).unwrap()
        + "\n[export]\nepoch = \"2030-02-28T23:59:59.5Z\"\ncenter_name = \"EARTH\"\nref_frame = \"EME2000\"\norigin = [7000e3, 0.0, 1000.0]\n";
    let scene = dir.join("placed.toml");
    std::fs::write(&scene, text).unwrap();
    let (out, o) = export_file(&dir, &scene, "oem", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (_, segs) = read_oem(&std::fs::read_to_string(&out).unwrap());
    assert!(
        segs[0]
            .keys
            .contains(&("CENTER_NAME".into(), "EARTH".into()))
    );
    assert!(
        segs[0]
            .keys
            .contains(&("REF_FRAME".into(), "EME2000".into()))
    );
    let (e0, p0, _) = &segs[0].states[0];
    assert_eq!(e0, "2030-02-28T23:59:59.500000");
    assert!((p0 - Vector3::new(7000e3 + 110.0, 0.0, 1000.0)).norm() < 1e-6);
    // 40000 s later: 2030 is no leap year.
    assert_eq!(
        segs[0].states.last().unwrap().0,
        "2030-03-01T11:06:39.500000"
    );
}

#[test]
fn closed_loop_and_campaign_scenes_export_their_whole_timeline() {
    let (_, plan) = load("jgcd-simulation-90deg-mu100.toml");
    let text = std::fs::read_to_string(exported(
        "jgcd-simulation-90deg-mu100.toml",
        "oem",
        &["--closed-loop"],
    ))
    .unwrap();
    let (_, segs) = read_oem(&text);
    let p0 = &plan.spacecraft[0].position;
    assert!((segs[0].states[0].1 - p0).norm() <= 1e-9 * p0.norm());
    // A campaign: the strategy's whole campaign (equalised by default), as `pivot render` draws it,
    // not its first pass.
    let scene = Scene::load(&scene_path("campaign-acc-planar.toml")).unwrap();
    for (flags, strategy) in [
        (vec![], Strategy::Equalised),
        (vec!["--strategy", "centroid"], Strategy::Centroid),
    ] {
        let timeline = scene.campaign_timeline(strategy, &|| {}).unwrap();
        let first_pass = scene.plan(&mut |_| {}).unwrap().duration();
        let whole = timeline.info().duration();
        assert!(whole > 2.0 * first_pass, "{whole} vs {first_pass}");
        let mut args = vec!["--step", "50"];
        args.extend(flags);
        let text =
            std::fs::read_to_string(exported("campaign-acc-planar.toml", "aem", &args)).unwrap();
        let last = text.lines().rev().nth(1).unwrap();
        let end = Epoch::DEFAULT.after(whole).iso();
        assert!(last.starts_with(&end), "{strategy}: {last} vs {end}");
    }
}

#[test]
fn epochs_convert_civil_dates_both_ways() {
    for z in -800_000..800_000 {
        let (y, m, d) = civil_from_days(z);
        assert_eq!(days_from_civil(y, m, d), z);
    }
    assert_eq!(days_from_civil(2000, 1, 1), 10_957);
    let e = Epoch::parse("2000-02-28T23:59:59").unwrap();
    assert_eq!(e.after(1.0).iso(), "2000-02-29T00:00:00.000000");
    assert_eq!(Epoch::parse("2000-01-01T12:00:00Z"), Some(Epoch::DEFAULT));
    assert_eq!(
        Epoch::parse("1999-12-31T23:59:59.9999995").unwrap().iso(),
        "2000-01-01T00:00:00.000000"
    );
    for bad in [
        "2001-02-29T00:00:00",
        "2000-13-01T00:00:00",
        "2000-01-01 12:00:00",
        "2000-01-01T24:00:00",
        "2000-01-01T12:00:60",
        "2000-01-01T12:00",
        "2000-01-01T12:00:00.",
        "2000-01-01T12:00:00+01:00",
        "yesterday",
    ] {
        assert_eq!(Epoch::parse(bad), None, "{bad}");
    }
}

/// One line on stderr, status 2, and no file left behind.
fn refused(dir: &Path, o: &std::process::Output, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(needle), "{err}");
    let left: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(
        left.iter().all(|n| n.to_string_lossy().ends_with(".toml")),
        "{left:?}"
    );
}

#[test]
fn bad_input_is_one_line_with_status_2_and_no_file() {
    let dir = temp_dir("export-bad");
    for step in ["0", "-1", "nan", "inf", "1e300", "1e-9"] {
        let (_, o) = export(&dir, "default.toml", "oem", &["--step", step]);
        refused(&dir, &o, "--step");
    }
    // 80 001 sample times of 10 000 spacecraft: over the states a file may hold.
    let (_, o) = export(&dir, "swarm-10000.toml", "oem", &["--step", "1"]);
    refused(&dir, &o, "states");
    let (_, o) = export(&dir, "default.toml", "kml", &[]);
    refused(&dir, &o, "possible values: oem, aem, czml, gltf");
    let o = pivot(&[
        "export",
        scene_path("default.toml").to_str().unwrap(),
        "--format",
        "oem",
        "--out",
        "/nonexistent-folder/x.oem",
    ]);
    refused(&dir, &o, "--out /nonexistent-folder/x.oem");
    let scene = dir.join("bad-epoch.toml");
    let text = std::fs::read_to_string(scene_path("default.toml")).unwrap();
    for (field, value) in [
        ("epoch", "\"2030-01-01\""),
        ("ref_frame", "\"ITRF\""),
        ("center_name", "\"earth\""),
        ("origin", "[1e13, 0.0, 0.0]"),
    ] {
        std::fs::write(&scene, format!("{text}\n[export]\n{field} = {value}\n")).unwrap();
        let (_, o) = export_file(&dir, &scene, "oem", &[]);
        refused(&dir, &o, &format!("export.{field}"));
    }
}

/// An independent checker's path from `var`, or None with a notice.
fn tool(var: &str) -> Option<PathBuf> {
    match std::env::var_os(var)
        .map(PathBuf::from)
        .filter(|p| p.exists())
    {
        Some(p) => Some(p),
        None => {
            eprintln!("{var} is not set to an installed checker (.ci/run installs it): skipping");
            None
        }
    }
}

fn run_checked(cmd: &mut Command) -> String {
    let o = cmd.output().expect("run the checker");
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// ccsds-ndm reads the OEM and AEM back: the segments, their mandatory keys and the numbers.
const NDM_CHECK: &str = r#"
import sys
from ccsds_ndm.ndm_io import NdmIo
oem = NdmIo().from_path(sys.argv[1])
n = int(sys.argv[3])
assert type(oem).__name__ == "Oem" and oem.version == "2.0", oem.version
assert oem.header.originator == "pivot" and oem.header.creation_date
assert len(oem.body.segment) == n, len(oem.body.segment)
for s in oem.body.segment:
    m = s.metadata
    for k in ("object_name", "object_id", "center_name", "ref_frame", "time_system", "start_time", "stop_time"):
        assert getattr(m, k), k
    sv = s.data.state_vector
    assert sv[0].epoch == m.start_time and sv[-1].epoch == m.stop_time
    print(m.object_name, sv[0].x.value, sv[0].y.value, sv[0].z.value, sv[-1].x.value, sv[-1].y.value, sv[-1].z.value)
aem = NdmIo().from_path(sys.argv[2])
assert type(aem).__name__ == "Aem" and aem.version == "1.0"
m = aem.body.segment[0].metadata
assert m.quaternion_type.value == "LAST" and m.attitude_dir.value == "A2B" and m.attitude_type.value == "QUATERNION"
q = aem.body.segment[0].data.attitude_state[-1].quaternion_state.quaternion
print("Q", q.q1, q.q2, q.q3, q.qc)
"#;

#[test]
fn ccsds_ndm_reads_the_oem_and_the_aem() {
    let Some(python) = tool("PIVOT_EXPORT_PYTHON") else {
        return;
    };
    let (scene, plan) = load("default.toml");
    let (oem, aem) = (
        exported("default.toml", "oem", &[]),
        exported("default.toml", "aem", &[]),
    );
    let n = scene.spacecraft.len().to_string();
    let out = run_checked(
        Command::new(python)
            .args(["-c", NDM_CHECK])
            .args([&oem, &aem])
            .arg(n),
    );
    let lines: Vec<&str> = out.lines().collect();
    for (i, sc) in scene.spacecraft.iter().enumerate() {
        let f: Vec<&str> = lines[i].split_whitespace().collect();
        assert_eq!(f[0], sc.name);
        let v: Vec<f64> = f[1..]
            .iter()
            .map(|x| x.parse::<f64>().unwrap() * 1000.0)
            .collect();
        assert!((Vector3::new(v[0], v[1], v[2]) - sc.position).norm() < 1e-6);
        assert!(
            (Vector3::new(v[3], v[4], v[5]) - plan.rotations[0].end_positions[i]).norm() < 1e-3
        );
    }
    let q: Vec<f64> = lines[scene.spacecraft.len()]
        .split_whitespace()
        .skip(1)
        .map(|x| x.parse().unwrap())
        .collect();
    let [x, y, z, w] = scene.rotations[0].quaternion();
    let d: f64 = [x, y, z, w]
        .iter()
        .zip(&q)
        .map(|(a, b)| (a - b).abs())
        .sum();
    let s: f64 = [x, y, z, w]
        .iter()
        .zip(&q)
        .map(|(a, b)| (a + b).abs())
        .sum();
    assert!(d.min(s) < 1e-12, "{q:?}");
}

/// czml3's pydantic models accept every packet.
const CZML_CHECK: &str = r#"
import json, sys
from czml3 import Packet
doc = json.load(open(sys.argv[1]))
packets = [Packet(**p) for p in doc]
assert packets[0].id == "document" and packets[0].clock is not None
print(len(packets))
"#;

#[test]
fn czml3_accepts_every_packet() {
    let Some(python) = tool("PIVOT_EXPORT_PYTHON") else {
        return;
    };
    for scene in ["default.toml", "acc-dynamic-a.toml"] {
        let n = Scene::load(&scene_path(scene)).unwrap().spacecraft.len();
        let czml = exported(scene, "czml", &[]);
        let out = run_checked(Command::new(&python).args(["-c", CZML_CHECK]).arg(&czml));
        assert_eq!(out.trim(), (n + 5).to_string());
    }
}

/// The Khronos validator's report: zero errors.
const GLTF_CHECK: &str = r#"
const v = require(process.argv[1]);
const data = new Uint8Array(require('fs').readFileSync(process.argv[2]));
v.validateBytes(data).then(r => {
  console.log(JSON.stringify(r.issues));
  process.exit(r.issues.numErrors === 0 ? 0 : 1);
}, e => { console.error(String(e)); process.exit(2); });
"#;

#[test]
fn the_khronos_validator_finds_no_error_in_the_glb() {
    let Some(validator) = tool("PIVOT_GLTF_VALIDATOR") else {
        return;
    };
    for (scene, extra) in [
        ("default.toml", &[][..]),
        ("acc-dynamic-a.toml", &[][..]),
        ("jgcd-random-15-mu0.toml", &["--step", "100"][..]),
    ] {
        let glb = exported(scene, "gltf", extra);
        let out = run_checked(
            Command::new("node")
                .args(["-e", GLTF_CHECK])
                .arg(&validator)
                .arg(&glb),
        );
        let issues: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
        assert_eq!(issues["numErrors"], 0, "{scene}: {issues}");
    }
}
