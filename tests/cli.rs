//! The command line, as a user runs it.

mod common;

use common::{pivot, temp_dir};

#[test]
fn no_arguments_plans_the_default_scene() {
    let out = pivot(&[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "rotation point",
        "limiting spacecraft",
        "pulse fraction",
        "t_f,min",
        "cost J",
        "SC3",
        "total",
    ] {
        assert!(text.contains(needle), "missing {needle}: {text}");
    }
}

#[test]
fn every_command_has_help() {
    for args in [
        vec!["--help"],
        vec!["plan", "--help"],
        vec!["simulate", "--help"],
    ] {
        let out = pivot(&args);
        assert!(out.status.success());
        assert!(String::from_utf8_lossy(&out.stdout).contains("Usage"));
    }
}

/// The parser's own refusals are one line with status 2, naming the flag and what it takes, like
/// every other bad input; help still prints whole.
#[test]
fn a_bad_flag_is_one_line_naming_it() {
    let scene = "scenes/default.toml";
    for (args, needles) in [
        (vec!["plan", scene, "--jsn"], vec!["'--jsn'", "--json"]),
        (
            vec!["simulate", scene],
            vec!["--csv <FILE>", "--json <FILE>"],
        ),
        (
            vec!["montecarlo", scene, "--runs", "-3"],
            vec!["'-3'", "--runs <N>"],
        ),
        (
            vec!["montecarlo", scene, "--runs", "x"],
            vec!["'x'", "--runs <N>"],
        ),
        (
            vec!["render", scene, "--backend", "metal"],
            vec!["'metal'", "--backend", "allowed: gl, vulkan, auto"],
        ),
        (
            vec![
                "figure",
                "montecarlo",
                scene,
                "--out",
                "f.png",
                "--runs",
                "-3",
            ],
            vec!["'-3'", "--runs <N>"],
        ),
        (vec!["frobnicate"], vec!["'frobnicate'"]),
    ] {
        let out = pivot(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error: "), "{args:?}: {err}");
        for n in needles {
            assert!(err.contains(n), "{args:?}: no {n} in {err}");
        }
        assert!(out.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn plan_json_has_the_promised_keys() {
    let out = pivot(&["plan", "scenes/jgcd-simulation-90deg-mu100.toml", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "rotation_point",
        "limiting_spacecraft",
        "pulse_fraction",
        "root_case",
        "pulse_width",
        "angular_acceleration",
        "tf_min",
        "cost",
        "spacecraft",
        "rotations",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["rotation_point"].as_array().unwrap().len(), 3);
    assert_eq!(v["limiting_spacecraft"], "SC3");
    assert_eq!(v["root_case"], 4);
    let sc = v["spacecraft"].as_array().unwrap();
    assert_eq!(sc.len(), 4);
    for s in sc {
        let (a, b, c) = (
            s["fuel_initial"].as_f64().unwrap(),
            s["fuel_used"].as_f64().unwrap(),
            s["fuel_final"].as_f64().unwrap(),
        );
        assert!((a - b - c).abs() < 1e-15);
    }
    // A sequence: one object per rotation.
    let out = pivot(&["plan", "scenes/jgcd-random-15-mu0.toml", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rotations = v["rotations"].as_array().unwrap();
    assert_eq!(rotations.len(), 15);
    for r in rotations {
        assert!(r.get("rotation_point").is_some() && r.get("spacecraft").is_some());
    }
}

#[test]
fn simulate_writes_csv_and_json() {
    let dir = temp_dir("cli-simulate");
    let csv = dir.join("run.csv");
    let json = dir.join("run.json");
    let out = pivot(&[
        "simulate",
        "scenes/acc-dynamic-c.toml",
        "--csv",
        csv.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("t,rotation,phase"));
    assert!(header.contains("SC3_fuel"));
    let columns = header.split(',').count();
    let rows: Vec<&str> = lines.collect();
    assert!(rows.len() > 100);
    assert!(rows.iter().all(|r| r.split(',').count() == columns));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["samples"].as_array().unwrap().len(), rows.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn render_writes_a_still_and_frames_and_refuses_an_unwritable_folder() {
    // A folder that does not exist yet: `render` creates it.
    let dir = temp_dir("cli-render").join("out");
    let d = dir.to_str().unwrap();
    let out = pivot(&[
        "render",
        "scenes/acc-dynamic-d.toml",
        "--out",
        d,
        "--backend",
        "gl",
        "--size",
        "320x180",
        "--at",
        "400",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let still = image::open(dir.join("still.png")).unwrap();
    assert_eq!((still.width(), still.height()), (320, 180));
    let out = pivot(&[
        "render",
        "scenes/jgcd-random-15-mu0.toml",
        "--out",
        d,
        "--backend",
        "gl",
        "--size",
        "320x180",
        "--frames",
        "5",
        "--gif",
        &format!("{d}/a.gif"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for i in 0..5 {
        assert!(dir.join(format!("frame_{i:04}.png")).is_file());
    }
    assert!(dir.join("a.gif").is_file());
    assert!(String::from_utf8_lossy(&out.stdout).contains("rendered 5 frames"));
    std::fs::remove_dir_all(&dir).unwrap();
    // A file where the folder should be: an error before any rendering, no frame written.
    let file = temp_dir("cli-file").join("file");
    std::fs::write(&file, b"x").unwrap();
    let target = file.join("frames");
    let out = pivot(&[
        "render",
        "scenes/default.toml",
        "--out",
        target.to_str().unwrap(),
        "--backend",
        "gl",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(target.to_str().unwrap()) && !err.contains("panicked"),
        "{err}"
    );
    std::fs::remove_file(&file).unwrap();
    // Bad options name what is allowed.
    let out = pivot(&[
        "render",
        "scenes/default.toml",
        "--size",
        "big",
        "--backend",
        "gl",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("WxH"));
    let out = pivot(&["render", "scenes/default.toml", "--backend", "metal"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("gl, vulkan, auto"));
}

#[test]
fn render_closed_loop_shows_the_tank_that_ran_dry() {
    let dir = temp_dir("cli-dry").join("out");
    let out = pivot(&[
        "render",
        "scenes/fault-sc3-runs-dry.toml",
        "--closed-loop",
        "--out",
        dir.to_str().unwrap(),
        "--backend",
        "gl",
        "--size",
        "640x360",
        "--at",
        "30000",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = image::open(dir.join("still.png")).unwrap().to_rgba8();
    // The DRY red (#ff4d4d) of the fuel panel is there.
    let red = img
        .pixels()
        .filter(|p| p[0] > 230 && p[1] < 110 && p[1] > 50 && p[2] < 110)
        .count();
    assert!(red > 30, "{red} red pixels");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--at` outside the maneuver's clock: one line naming the flag, the value and the range taken
/// from the plan (scenes/default.toml lasts 40000 s), status 2, nothing rendered.
#[test]
fn render_at_outside_the_maneuver_is_refused_before_rendering() {
    let dir = temp_dir("cli-at");
    let out_dir = dir.join("out");
    let out_arg = out_dir.to_str().unwrap();
    for at in [
        "--at=-5",
        "--at=40000.5",
        "--at=1e300",
        "--at=-0.001",
        "--at=inf",
        "--at=NaN",
    ] {
        let out = pivot(&["render", "scenes/default.toml", at, "--out", out_arg]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{at}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{at}: {err}");
        let value = at.trim_start_matches("--at=");
        assert!(
            err.contains(&format!("--at {value}"))
                || err.contains(&format!("--at {}", value.parse::<f64>().unwrap())),
            "{at}: {err}"
        );
        assert!(
            err.contains("allowed: 0 to 40000 seconds (the maneuver's duration)"),
            "{at}: {err}"
        );
        assert!(!out_dir.join("still.png").exists(), "{at}");
    }
    // Without `=`, a negative time is the same error, not a parse error of clap's.
    let out = pivot(&[
        "render",
        "scenes/default.toml",
        "--at",
        "-5",
        "--out",
        out_arg,
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--at -5: allowed: 0 to 40000"), "{err}");
}

/// `--duration` (seconds of video) must give 1 to FRAMES.max frames at the chosen fps.
#[test]
fn render_duration_outside_its_range_names_the_range() {
    let dir = temp_dir("cli-duration");
    let out_arg = dir.join("out");
    let out_arg = out_arg.to_str().unwrap();
    for d in [
        "--duration=-5",
        "--duration=0",
        "--duration=40000.1",
        "--duration=inf",
    ] {
        let out = pivot(&[
            "render",
            "scenes/default.toml",
            d,
            "--fps",
            "25",
            "--out",
            out_arg,
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{d}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{d}: {err}");
        // 1 000 000 frames at 25 frames per second.
        assert!(
            err.contains("allowed: (0, 40000] seconds of video at 25 frames per second"),
            "{d}: {err}"
        );
    }
}

/// A full disk (`/dev/full`) as the target of simulate's CSV and JSON and of plan's standard
/// output: one line naming the file (or standard output) and the cause, status 1, nothing left
/// next to the target.
#[test]
fn a_full_disk_is_one_line_naming_the_target() {
    if !std::path::Path::new("/dev/full").exists() {
        eprintln!("no /dev/full here: skipped");
        return;
    }
    let scene = "scenes/jgcd-simulation-90deg-mu100.toml";
    for flag in ["--csv", "--json"] {
        let out = pivot(&["simulate", scene, flag, "/dev/full"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{flag}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{flag}: {err}");
        assert!(
            err.starts_with("error: /dev/full: cannot write: No space left on device"),
            "{flag}: {err}"
        );
    }
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = std::process::Command::new(common::PIVOT)
        .args(["plan", scene, "--json"])
        .current_dir(common::root())
        .stdout(full)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.starts_with("error: cannot write to standard output: No space left on device"),
        "{err}"
    );
    let dev: Vec<String> = std::fs::read_dir("/dev")
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp") || n.starts_with(".pivot") || n.starts_with(".full"))
        .collect();
    assert_eq!(dev, Vec::<String>::new());
}
