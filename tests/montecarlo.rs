//! Monte Carlo robustness: the engine's hooks (truth, navigation noise, Hill dynamics) against
//! today's closed loop and the closed-form CW solution, the draws' statistics, and the
//! `pivot montecarlo` command (determinism over threads and shards, merge, bad input).

mod common;

use std::path::PathBuf;

use nalgebra::{Unit, Vector3};
use pivot::scene::Scene;
use pivot::sim::closed_loop::{FlightStart, simulate};
use pivot::sim::dispersion::{Dispersions, draw_run};
use pivot::sim::engine::{
    Dynamics, FuelNorm, Hooks, Integration, NoNoise, PointMotion, RotationRun, Truth,
};
use pivot::sim::model::Spacecraft;
use pivot::sim::montecarlo::{MonteCarloSpec, fly_nominal, fly_run, fly_runs};
use pivot::sim::plan::ManeuverPlan;
use pivot::sim::profile::Profile;

/// The dispersed Table 1 scene in GEO with 2000 RK4 steps (ten times fewer than the default, so
/// that the command-line tests stay fast), written to a fresh folder.
fn quick_scene(label: &str, extra: &str) -> PathBuf {
    quick_scene_of("scenes/montecarlo-table1-geo.toml", label, extra)
}

fn quick_scene_of(file: &str, label: &str, extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo(file)).unwrap();
    let path = common::temp_dir(label).join("quick.toml");
    std::fs::write(
        &path,
        format!("{text}\n[simulation]\nsteps = 2000\n{extra}"),
    )
    .unwrap();
    path
}

fn run_ok(args: &[&str], threads: &str) -> Vec<u8> {
    let out = std::process::Command::new(common::PIVOT)
        .args(args)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{args:?}: {err}");
    out.stdout
}

/// A failing run: status 2, one line on stderr that contains each of `contains`.
fn run_bad(args: &[&str], contains: &[&str]) {
    let out = common::pivot(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(out.stdout.is_empty(), "{args:?}");
    assert_eq!(err.matches('\n').count(), 1, "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for c in contains {
        assert!(err.contains(c), "{args:?}: {err:?} lacks {c:?}");
    }
}

fn repo(path: &str) -> PathBuf {
    common::root().join(path)
}

fn table1_scene() -> (Scene, ManeuverPlan) {
    let scene = Scene::load(&repo("scenes/jgcd-simulation-90deg-mu100.toml")).unwrap();
    let plan = scene.plan(&mut |_| {}).unwrap();
    (scene, plan)
}

fn spec(dispersions: Dispersions, dynamics: Dynamics) -> MonteCarloSpec {
    MonteCarloSpec {
        dispersions,
        runs: 1,
        seed: 1,
        dynamics,
    }
}

#[test]
fn with_every_error_zero_each_run_uses_the_fuel_of_pivot_simulate_to_the_last_digit() {
    for file in [
        "scenes/jgcd-simulation-90deg-mu100.toml",
        "scenes/acc-dynamic-d.toml",
        "scenes/fault-sc3-runs-dry.toml",
    ] {
        let scene = Scene::load(&repo(file)).unwrap();
        let plan = scene.plan(&mut |_| {}).unwrap();
        let options = scene.simulation_options();
        let simulated = simulate(&plan, &options, &mut |_| {});
        let zero = spec(Dispersions::NONE, Dynamics::Free);
        for run in [0, 7] {
            let r = fly_run(&plan, &options, &zero, run);
            for (i, s) in simulated.summary().iter().enumerate() {
                assert_eq!(
                    r.fuel_used[i], s.fuel_used,
                    "{file} run {run} spacecraft {i}"
                );
                assert_eq!(r.dry_at[i], s.ran_dry_at, "{file} run {run} spacecraft {i}");
            }
        }
        let nominal = fly_nominal(&plan, &options, Dynamics::Free);
        assert_eq!(
            nominal.fuel_used,
            fly_run(&plan, &options, &zero, 3).fuel_used
        );
    }
}

#[test]
fn hill_dynamics_with_zero_mean_motion_equal_free_space() {
    let (scene, plan) = table1_scene();
    let options = scene.simulation_options();
    let mut d = Dispersions::NONE;
    d.thrust_scale = 0.02;
    d.position_noise = 0.01;
    d.initial_velocity = 1e-5;
    let free = fly_run(&plan, &options, &spec(d, Dynamics::Free), 4);
    let hill = fly_run(
        &plan,
        &options,
        &spec(d, Dynamics::Hill { mean_motion: 0.0 }),
        4,
    );
    assert_eq!(free, hill);
    assert!(free.fuel_used_total > 0.0);
}

/// The closed-form CW solution of an unforced drift from (r0, v0) after time t.
fn cw_closed_form(n: f64, r0: Vector3<f64>, v0: Vector3<f64>, t: f64) -> Vector3<f64> {
    let (s, c) = (n * t).sin_cos();
    let x = (4.0 - 3.0 * c) * r0.x + s / n * v0.x + 2.0 / n * (1.0 - c) * v0.y;
    let y = 6.0 * (s - n * t) * r0.x + r0.y - 2.0 / n * (1.0 - c) * v0.x
        + (4.0 * s - 3.0 * n * t) / n * v0.y;
    let z = c * r0.z + s / n * v0.z;
    Vector3::new(x, y, z)
}

#[test]
fn an_unforced_hill_drift_follows_the_closed_form_cw_solution_over_one_orbit() {
    // An empty tank: the engine integrates the dynamics alone, through its RK4 steps.
    let n = 1.1e-3;
    let period = std::f64::consts::TAU / n;
    let sc = vec![Spacecraft {
        name: "SC1".into(),
        position: Vector3::new(100.0, -50.0, 20.0),
        mass: 100.0,
        max_thrust: 1e-3,
        fuel: 0.0,
        gamma: 1e-4,
        burn_rate: 1.0,
        dry_mass: None,
        thrusters: None,
    }];
    let r0 = sc[0].position;
    let v0 = Vector3::new(0.01, -0.02, 0.005);
    let run = RotationRun {
        spacecraft: &sc,
        template: &[r0],
        positions: &[r0],
        velocities: &[v0],
        fuel: &[0.0],
        axis: Unit::new_normalize(Vector3::z()),
        profile: Profile::new(1.0, period, 0.25 * period),
        point: Vector3::zeros(),
        point_velocity: Vector3::zeros(),
        motion: PointMotion::Fixed,
        norm: FuelNorm::Euclidean,
        tracking: Some(pivot::sim::engine::PdGains::tracking(period)),
        integration: Integration {
            steps: 20_000,
            sample_every: 1,
        },
        t0: 0.0,
        rotation_index: 0,
        attitude: nalgebra::UnitQuaternion::identity(),
        control_period: None,
        feedforward: pivot::sim::orbit::Environment::FREE,
    };
    let hooks = Hooks {
        truth: None,
        thrusters: None,
        dynamics: Dynamics::Hill { mean_motion: n },
        record_samples: true,
    };
    let out = run.run_with::<NoNoise>(&hooks, None);
    let mut worst = 0.0_f64;
    for s in &out.samples {
        let exact = cw_closed_form(n, r0, v0, s.t);
        worst = worst.max((s.spacecraft[0].position - exact).norm() / exact.norm());
    }
    assert!(out.samples.len() > 20_000);
    assert!(worst < 1e-9, "largest relative error {worst:e}");
    let exact = cw_closed_form(n, r0, v0, period);
    assert!(((out.positions[0] - exact).norm() / exact.norm()) < 1e-9);
}

#[test]
fn truth_hooks_change_the_flight_as_the_physics_says() {
    let (scene, plan) = table1_scene();
    let options = scene.simulation_options();
    let start = FlightStart::planned(&plan);
    let fly = |truth: &[Truth]| {
        let hooks = Hooks {
            truth: Some(truth),
            thrusters: None,
            dynamics: Dynamics::Free,
            record_samples: false,
        };
        pivot::sim::closed_loop::fly_rotations::<NoNoise>(
            &plan,
            &options,
            &start,
            &hooks,
            None,
            &mut |_, _| {},
        )
    };
    let exact: Vec<Truth> = plan.spacecraft.iter().map(Truth::exact).collect();
    let base = fly(&exact);
    // Twice the burn rate: the same thrust, twice the fuel.
    let doubled: Vec<Truth> = exact
        .iter()
        .map(|t| Truth {
            burn_rate: 2.0,
            ..*t
        })
        .collect();
    let twice = fly(&doubled);
    for i in 0..plan.spacecraft.len() {
        let (u0, u1) = (1.0 - base.fuel[i], 1.0 - twice.fuel[i]);
        // Rounding of 20 000 RK4 sums on tanks of 1 kg: 1e-7 relative to a few 1e-4 kg.
        assert!((u1 / u0 - 2.0).abs() < 1e-7, "spacecraft {i}: {u0} {u1}");
        assert_eq!(base.positions[i], twice.positions[i]);
    }
    // Heavier than planned: the formation lags its reference more.
    let heavy: Vec<Truth> = exact
        .iter()
        .map(|t| Truth {
            mass: t.mass * 1.1,
            ..*t
        })
        .collect();
    let lag = fly(&heavy);
    for i in 0..plan.spacecraft.len() {
        assert!(
            lag.worst_tracking[i] > base.worst_tracking[i],
            "spacecraft {i}"
        );
    }
}

#[test]
fn with_only_fuel_dispersed_the_mean_initial_fuel_lies_within_4_sigma_of_nominal() {
    let (_, plan) = table1_scene();
    let d = Dispersions {
        fuel: 0.01,
        ..Dispersions::NONE
    };
    let n = 20_000;
    for i in 0..plan.spacecraft.len() {
        let nominal = plan.spacecraft[i].fuel;
        let draws: Vec<f64> = (0..n)
            .map(|run| draw_run(&d, &plan.spacecraft, 11, run).start.fuel[i])
            .collect();
        let mean = draws.iter().sum::<f64>() / n as f64;
        let sigma = 0.01 * nominal;
        assert!(
            (mean - nominal).abs() < 4.0 * sigma / (n as f64).sqrt(),
            "{i}: {mean}"
        );
        let worst = draws
            .iter()
            .map(|f| (f - nominal).abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= 4.0 * sigma * (1.0 + 1e-12),
            "truncated at 4 sigma: {worst}"
        );
        assert!(
            worst > 3.0 * sigma,
            "20 000 draws reach beyond 3 sigma: {worst}"
        );
    }
}

#[test]
fn the_same_seed_gives_the_same_bytes_on_one_and_two_threads() {
    let scene = quick_scene("mc-threads", "");
    let dir = scene.parent().unwrap();
    let (a, b) = (dir.join("a.csv"), dir.join("b.csv"));
    let args = |csv: &PathBuf| {
        let v = [
            "montecarlo",
            scene.to_str().unwrap(),
            "--runs",
            "16",
            "--json",
            "--csv",
        ];
        let mut v: Vec<String> = v.iter().map(|s| s.to_string()).collect();
        v.push(csv.to_str().unwrap().to_string());
        v
    };
    let (aa, ba) = (args(&a), args(&b));
    let one = run_ok(&aa.iter().map(String::as_str).collect::<Vec<_>>(), "1");
    let two = run_ok(&ba.iter().map(String::as_str).collect::<Vec<_>>(), "2");
    assert_eq!(one, two);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let csv = std::fs::read_to_string(&a).unwrap();
    assert_eq!(csv.lines().count(), 17);
    let v: serde_json::Value = serde_json::from_slice(&one).unwrap();
    assert_eq!(v["runs"], 16);
    assert_eq!(v["seed"], 1);
    for key in ["fuel_used_total", "final_attitude_error_deg"] {
        for s in ["mean", "std", "p5", "p50", "p95", "p99", "max"] {
            assert!(v[key][s].as_f64().unwrap().is_finite(), "{key}.{s}");
        }
    }
    assert_eq!(v["fuel_used"].as_array().unwrap().len(), 4);
    assert!(v["p_any_dry_ci95"][1].as_f64().unwrap() > 0.0);
    // GEO: the gravity gradient costs fuel that free space does not.
    assert!(v["extra_fuel_vs_free_space"].as_f64().unwrap() > 0.0);
    assert!(v["nominal"]["fuel_used_total"].as_f64().unwrap() > 0.0);
}

fn shard_files(scene: &std::path::Path, runs: &str, seed: &str, count: u64) -> Vec<PathBuf> {
    (1..=count)
        .map(|k| {
            let shard = format!("{k}/{count}");
            let s = scene.to_str().unwrap();
            let args = [
                "montecarlo",
                s,
                "--runs",
                runs,
                "--seed",
                seed,
                "--json",
                "--shard",
                &shard,
            ];
            let out = run_ok(&args, "2");
            let name = format!("shard-{runs}-{seed}-{k}-of-{count}.json");
            let path = scene.with_file_name(name);
            std::fs::write(&path, out).unwrap();
            path
        })
        .collect()
}

#[test]
fn four_shards_merged_equal_one_run_and_bad_merges_are_refused() {
    let scene = quick_scene("mc-shards", "");
    let s = scene.to_str().unwrap();
    let whole = run_ok(
        &["montecarlo", s, "--runs", "10", "--seed", "5", "--json"],
        "2",
    );
    let files = shard_files(&scene, "10", "5", 4);
    let f: Vec<&str> = files.iter().map(|p| p.to_str().unwrap()).collect();
    let merged = run_ok(
        &["montecarlo", "merge", f[0], f[1], f[2], f[3], "--json"],
        "1",
    );
    assert_eq!(
        String::from_utf8_lossy(&merged),
        String::from_utf8_lossy(&whole)
    );
    let text = run_ok(&["montecarlo", "merge", f[3], f[1], f[0], f[2]], "1");
    assert!(String::from_utf8_lossy(&text).contains("10 of 10 runs (seed 5)"));
    run_bad(
        &["montecarlo", "merge", f[0], f[1], f[2]],
        &["shard 4/4 is missing"],
    );
    // Every missing shard is named, so that one resubmission flies them all.
    run_bad(
        &["montecarlo", "merge", f[0], f[3]],
        &["2 of the 4 shards are missing or incomplete: 2/4 to 3/4; fly those and merge again"],
    );
    run_bad(
        &["montecarlo", "merge", f[1]],
        &["3 of the 4 shards are missing or incomplete: 1/4, 3/4 to 4/4;"],
    );
    run_bad(
        &["montecarlo", "merge", f[0], f[1], f[1], f[2], f[3]],
        &["shard 2/4 is given twice"],
    );
    let other_seed = shard_files(&scene, "10", "6", 4);
    let o = other_seed[0].to_str().unwrap();
    run_bad(
        &["montecarlo", "merge", o, f[1], f[2], f[3]],
        &["the seed differs"],
    );
    let other_scene = quick_scene("mc-shards-other", "tracking_kp = 1e-6\n");
    let other = shard_files(&other_scene, "10", "5", 4);
    let o = other[0].to_str().unwrap();
    run_bad(
        &["montecarlo", "merge", o, f[1], f[2], f[3]],
        &["the scene differs"],
    );
    let runs = shard_files(&scene, "12", "5", 4);
    let o = runs[0].to_str().unwrap();
    run_bad(
        &["montecarlo", "merge", o, f[1], f[2], f[3]],
        &["the number of runs differs"],
    );
    let halves = shard_files(&scene, "10", "5", 2);
    let o = halves[0].to_str().unwrap();
    run_bad(
        &["montecarlo", "merge", o, f[1], f[2], f[3]],
        &["the number of shards differs"],
    );
    // A shard count beyond the limits (a file edited by hand) is refused, not allocated.
    let huge = scene.with_file_name("huge.json");
    let text = std::fs::read_to_string(&files[0]).unwrap();
    std::fs::write(
        &huge,
        text.replacen("\"count\": 4", "\"count\": 1000000000000000000", 1),
    )
    .unwrap();
    run_bad(
        &["montecarlo", "merge", huge.to_str().unwrap()],
        &["huge.json", "beyond what pivot flies"],
    );
    let not_json = scene.with_file_name("plain.json");
    std::fs::write(&not_json, "{}").unwrap();
    run_bad(
        &["montecarlo", "merge", not_json.to_str().unwrap()],
        &["plain.json", "not the JSON"],
    );
}

#[test]
fn bad_flags_exit_2_naming_the_flag_and_what_is_allowed() {
    let s = repo("scenes/montecarlo-table1.toml");
    let s = s.to_str().unwrap();
    run_bad(
        &["montecarlo", s, "--shard", "0/4"],
        &["--shard 0/4", "1 to N (4)"],
    );
    run_bad(
        &["montecarlo", s, "--shard", "5/4"],
        &["--shard 5/4", "1 to N (4)"],
    );
    run_bad(
        &["montecarlo", s, "--shard", "1/0"],
        &["--shard 1/0", "1 to 1000000"],
    );
    run_bad(
        &["montecarlo", s, "--shard", "2-4"],
        &["--shard 2-4", "K/N"],
    );
    run_bad(
        &["montecarlo", s, "--runs", "0"],
        &["--runs 0", "1 to 100000000"],
    );
    run_bad(
        &["montecarlo", s, "--runs", "1000000000"],
        &["--runs 1000000000", "1 to 100000000"],
    );
    // clap's own messages (with its usage lines) for what is no number at all.
    for args in [["--runs", "-1"], ["--seed", "x"]] {
        let out = common::pivot(&["montecarlo", s, args[0], args[1]]);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains(args[1]));
    }
    for (args, says) in [
        (&["montecarlo", "merge"][..], "FILES"),
        (&["montecarlo"][..], "SCENE"),
    ] {
        let out = common::pivot(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains(says),
            "{args:?}"
        );
    }
}

#[test]
fn compare_flies_the_same_errors_under_each_rotation_point_choice() {
    let scene = quick_scene_of("scenes/montecarlo-table1.toml", "mc-compare", "");
    let s = scene.to_str().unwrap();
    let out = run_ok(
        &["montecarlo", s, "--runs", "12", "--compare", "--json"],
        "2",
    );
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    let rows = v["compare"].as_array().unwrap();
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["strategy"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["scene", "centroid", "min-fuel", "equalised"]);
    let diff = |i: usize| &rows[i]["fuel_used_total_minus_scene"];
    // The scene's point is the equalised optimum: the same plan over the same draws.
    assert_eq!(diff(0)["mean"], 0.0);
    assert_eq!(diff(3)["mean"], 0.0);
    assert_eq!(rows[3]["fuel_used_total"], v["fuel_used_total"]);
    // Paired, the difference of the centroid's fuel is far from noise: its whole interval > 0.
    assert!(diff(1)["ci95"][0].as_f64().unwrap() > 0.0, "{}", diff(1));
    // mu = 0 minimises the total fuel.
    assert!(diff(2)["ci95"][1].as_f64().unwrap() < 0.0, "{}", diff(2));
    run_bad(
        &["montecarlo", s, "--compare", "--shard", "1/2"],
        &["--shard 1/2", "--compare"],
    );
    let dynamic = repo("scenes/acc-dynamic-a.toml");
    let d = dynamic.to_str().unwrap();
    run_bad(
        &["montecarlo", d, "--runs", "2", "--compare"],
        &["--compare", "acc-dynamic-a.toml"],
    );
}

#[test]
fn the_figure_draws_histograms_and_box_plots_into_a_png() {
    let scene = quick_scene_of("scenes/montecarlo-table1.toml", "mc-figure", "");
    let s = scene.to_str().unwrap();
    let png = scene.with_file_name("mc.png");
    let p = png.to_str().unwrap();
    let args = [
        "figure",
        "montecarlo",
        s,
        "--runs",
        "6",
        "--compare",
        "--out",
        p,
    ];
    let out = run_ok(&args, "2");
    assert!(String::from_utf8_lossy(&out).contains("mc.png"));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    // The IHDR chunk: width and height, big-endian, after the 8-byte signature and 8 bytes.
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    assert_eq!((be(16), be(20)), (960, 720));
    let bad = common::pivot(&["figure", "montecarlo", s, "--runs", "0", "--out", p]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--runs 0: allowed: 1 to 100000000"));
}

/// CPU time of this thread (s): steadier than the wall clock on a shared machine.
fn thread_cpu() -> f64 {
    cpu_clock(libc::CLOCK_THREAD_CPUTIME_ID)
}

/// CPU time of `clock` (s).
fn cpu_clock(clock: libc::clockid_t) -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // Sound: a plain system call writing into a local.
    unsafe { libc::clock_gettime(clock, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

#[test]
#[ignore]
fn time_one_run() {
    let (scene, plan) = table1_scene();
    let options = scene.simulation_options();
    let k = 40;
    let t = thread_cpu();
    for _ in 0..k {
        simulate(&plan, &options, &mut |_| {});
    }
    eprintln!("simulate: {:.3} ms", (thread_cpu() - t) * 1e3 / k as f64);
    let full = Dispersions {
        thrust_scale: 0.02,
        thrust_misalignment_deg: 0.5,
        mass: 0.01,
        fuel: 0.01,
        burn_rate: 0.02,
        position_noise: 0.01,
        velocity_noise: 1e-5,
        initial_position: 0.1,
        initial_velocity: 1e-5,
        ..Dispersions::NONE
    };
    let quiet = Dispersions {
        position_noise: 0.0,
        velocity_noise: 0.0,
        ..full
    };
    for (what, d) in [
        ("zero", Dispersions::NONE),
        ("no noise", quiet),
        ("dispersed", full),
    ] {
        let t = thread_cpu();
        for run in 0..k {
            fly_run(&plan, &options, &spec(d, Dynamics::Free), run);
        }
        eprintln!(
            "fly_run {what}: {:.3} ms",
            (thread_cpu() - t) * 1e3 / k as f64
        );
        // The same runs batched (eight in SIMD lanes) on one pool thread: the process's CPU time.
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let never = std::sync::atomic::AtomicBool::new(false);
        let t = cpu_clock(libc::CLOCK_PROCESS_CPUTIME_ID);
        one.install(|| {
            fly_runs(
                &plan,
                &options,
                &spec(d, Dynamics::Free),
                0..k,
                &never,
                &|| {},
            )
        });
        eprintln!(
            "fly_runs {what}: {:.3} ms per run",
            (cpu_clock(libc::CLOCK_PROCESS_CPUTIME_ID) - t) * 1e3 / k as f64
        );
    }
}

/// Starts a long job, signals it once the runs are under way and returns (status, stdout,
/// stderr, CSV).
fn interrupted(
    signal: libc::c_int,
    json: bool,
) -> (std::process::ExitStatus, String, String, String) {
    use std::process::{Command, Stdio};
    let scene = quick_scene("mc-interrupt", "");
    let csv = scene.with_file_name("runs.csv");
    let mut args = vec![
        "montecarlo".to_string(),
        scene.display().to_string(),
        "--runs".into(),
        "100000".into(),
        "--csv".into(),
        csv.display().to_string(),
    ];
    if json {
        args.push("--json".into());
    }
    let child = Command::new(common::PIVOT)
        .args(&args)
        .env("RAYON_NUM_THREADS", "2")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Planning takes some 0.05 s; a run some 2 ms.
    std::thread::sleep(std::time::Duration::from_millis(1500));
    // Sound: a plain system call on our own child, not yet reaped.
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, signal) }, 0);
    let out = child.wait_with_output().unwrap();
    let leftovers: Vec<_> = std::fs::read_dir(scene.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporaries left: {leftovers:?}");
    (
        out.status,
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        std::fs::read_to_string(&csv).unwrap_or_default(),
    )
}

/// Every row of the CSV complete, the runs distinct and in order; returns how many.
fn complete_rows(csv: &str) -> usize {
    let mut lines = csv.lines();
    let fields = lines.next().expect("a header").split(',').count();
    assert_eq!(fields, 3 + 4 * 5);
    let mut last = None;
    let mut n = 0;
    for row in lines {
        assert_eq!(row.split(',').count(), fields, "row {row:?}");
        let run: u64 = row.split(',').next().unwrap().parse().unwrap();
        assert!(last.is_none_or(|l| run > l), "runs out of order");
        last = Some(run);
        n += 1;
    }
    assert!(csv.ends_with('\n'));
    n
}

#[test]
fn sigint_stops_after_the_runs_in_progress_and_keeps_every_finished_one() {
    let (status, stdout, stderr, csv) = interrupted(libc::SIGINT, false);
    assert_eq!(status.code(), Some(130), "{stderr}");
    let n = complete_rows(&csv);
    assert!(n > 0 && n < 100_000, "{n} runs");
    assert!(stdout.contains(&format!("{n} of 100000 runs")), "{stdout}");
    let said = format!("interrupted by SIGINT: stopped after {n} of 100000 runs");
    assert!(stderr.contains(&said), "{stderr}");
}

#[test]
fn sigterm_stops_too_and_the_json_counts_the_runs_it_covers() {
    let (status, stdout, stderr, csv) = interrupted(libc::SIGTERM, true);
    assert_eq!(status.code(), Some(143), "{stderr}");
    let n = complete_rows(&csv);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["runs"].as_u64(), Some(n as u64));
    assert_eq!(v["runs_requested"], 100_000);
}

const CAMPAIGN_SCENE: &str = "scenes/montecarlo-campaign-acc-planar.toml";

/// The shipped campaign scene, its nominal campaign and its flights.
fn campaign_flights() -> (
    Scene,
    pivot::sim::campaign::CampaignResult,
    pivot::sim::montecarlo::campaign::CampaignFlights,
) {
    use pivot::sim::montecarlo::campaign::CampaignFlights;
    let scene = Scene::load(&repo(CAMPAIGN_SCENE)).unwrap();
    let result = scene.run_campaign(None, &|| {}).unwrap();
    let flights = CampaignFlights::new(&result, &scene.plan);
    (scene, result, flights)
}

#[test]
fn a_campaign_without_dispersions_flies_its_nominal_closed_loop_flight_in_every_run() {
    use pivot::sim::montecarlo::campaign::{fly_campaign_nominal, fly_campaign_run};
    let (scene, result, flights) = campaign_flights();
    let options = scene.simulation_options();
    let nominal = fly_campaign_nominal(&flights, &options, Dynamics::Free);
    let mut zero = spec(Dispersions::NONE, Dynamics::Free);
    zero.seed = 9;
    let go = std::sync::atomic::AtomicBool::new(false);
    for run in 0..3 {
        let r = fly_campaign_run(&flights, &options, &zero, (run, &go)).unwrap();
        assert_eq!(r.strategies, nominal.strategies, "run {run}");
    }
    // A stop set before a run drops it, and the nominal flight with it.
    let stopped = std::sync::atomic::AtomicBool::new(true);
    assert!(fly_campaign_run(&flights, &options, &zero, (0, &stopped)).is_none());
    let until = pivot::sim::montecarlo::campaign::fly_campaign_nominal_until;
    assert!(until(&flights, &options, Dynamics::Free, &stopped).is_none());
    assert_eq!(
        until(&flights, &options, Dynamics::Free, &go).unwrap(),
        nominal
    );
    for (k, (planned, flown)) in result.runs.iter().zip(&nominal.strategies).enumerate() {
        let reserve = result.reserve;
        // The planner ends a tank at its reserve where the optimum is on that boundary; the PD loop
        // tracks the same trajectory from a state that drifts a little and burns a little more, so
        // closed loop may fall short of the planner's lifetime by the one retarget that ends at the
        // boundary, never more and never beyond it (the plan is not re-planned).
        let (n_plan, n_flown) = (planned.completed(), flown.completed);
        assert!(
            n_flown <= n_plan && n_flown + 1 >= n_plan,
            "{k}: {n_flown} of {n_plan}"
        );
        let planned_fuel: f64 = planned.retargets[..n_flown]
            .iter()
            .flat_map(|r| r.fuel_used.iter())
            .sum();
        if flown.censored() {
            assert_eq!(n_flown, n_plan);
            assert!(flown.fuel_used_total() >= planned_fuel * (1.0 - 1e-9));
            assert!((flown.fuel_used_total() - planned_fuel).abs() < 0.02 * planned_fuel);
        } else {
            // The retarget that ended it left a tank below the reserve.
            let i = flown.exhausted_by.unwrap();
            assert!(
                flights.spacecraft[i].fuel - flown.fuel_used[i] < reserve,
                "{k}"
            );
        }
    }
    // On this scene the min-fuel plan's last retarget ends SC1 on its reserve: closed loop loses it.
    let lives: Vec<(usize, usize)> = result
        .runs
        .iter()
        .zip(&nominal.strategies)
        .map(|(p, f)| (p.completed(), f.completed))
        .collect();
    assert_eq!(lives, [(7, 7), (8, 7), (8, 8)]);
}

/// Table 1's formation over 40 random targets, repeated, with SC3's small tank: the min-fuel
/// planner parks SC3 on its reserve (the rotation point on SC3, which then burns nothing) and
/// goes on retargeting with the others.
const PARKED: &str = r#"
name = "SC3 parked on its reserve"
[defaults]
max_thrust = 700e-6
gamma = 1.569e-3
[[spacecraft]]
name = "SC1"
position = [110.0, 0.0, 0.0]
mass = 200.0
fuel = 0.3
[[spacecraft]]
name = "SC2"
position = [0.0, 200.0, 0.0]
mass = 100.0
fuel = 0.2
[[spacecraft]]
name = "SC3"
position = [500.0, -500.0, 0.0]
mass = 50.0
fuel = 0.06
[[spacecraft]]
name = "SC4"
position = [-100.0, -100.0, 0.0]
mass = 200.0
fuel = 0.3
[campaign]
boresight = [0.0, 0.0, 1.0]
random_targets = { count = 40, seed = 7 }
slew_duration = 80000.0
reserve = 0.05
repeat = true
strategies = ["min-fuel"]
[plan]
mu = 100.0
"#;

#[test]
fn a_tank_the_planner_parks_on_its_reserve_does_not_end_the_closed_loop_campaign() {
    use pivot::sim::montecarlo::campaign::{CampaignFlights, fly_campaign_nominal};
    let scene = Scene::parse(PARKED, "parked.toml").unwrap();
    let result = scene.run_campaign(None, &|| {}).unwrap();
    let flights = CampaignFlights::new(&result, &scene.plan);
    let planned = result.runs[0].completed();
    // The plan reaches SC3's reserve (its usable fuel 0 to round-off) retargets before its end.
    let parked = flights.flights[0].legs[..planned]
        .iter()
        .position(|l| {
            l.as_ref()
                .is_some_and(|p| p.rotations[0].fuel_final[2] < 1e-12)
        })
        .expect("SC3 reaches its reserve");
    assert!(parked + 5 < planned, "parked at {parked} of {planned}");
    // The closed loop ends SC3 round-off below the reserve; that is on it, not below.
    let nominal = fly_campaign_nominal(&flights, &scene.simulation_options(), Dynamics::Free);
    assert_eq!(nominal.strategies[0].completed, planned);
}

#[test]
fn campaign_runs_are_the_same_on_1_and_2_threads_and_2_shards_merge_to_one_run() {
    let s = repo(CAMPAIGN_SCENE);
    let s = s.to_str().unwrap();
    let dir = common::temp_dir("mc-campaign");
    let (a, b) = (dir.join("a.csv"), dir.join("b.csv"));
    let args = |csv: &PathBuf| {
        [
            "montecarlo",
            s,
            "--runs",
            "6",
            "--seed",
            "3",
            "--json",
            "--csv",
        ]
        .iter()
        .map(|x| x.to_string())
        .chain([csv.to_str().unwrap().to_string()])
        .collect::<Vec<_>>()
    };
    let (aa, ba) = (args(&a), args(&b));
    let one = run_ok(&aa.iter().map(String::as_str).collect::<Vec<_>>(), "1");
    let two = run_ok(&ba.iter().map(String::as_str).collect::<Vec<_>>(), "2");
    assert_eq!(one, two);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    // A header, then one row per (run, strategy).
    assert_eq!(
        std::fs::read_to_string(&a).unwrap().lines().count(),
        1 + 6 * 3
    );
    let v: serde_json::Value = serde_json::from_slice(&one).unwrap();
    let rows = v["campaign"].as_array().unwrap();
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["strategy"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["centroid", "min-fuel", "equalised"]);
    for r in rows {
        let life = &r["lifetime"];
        let (min, max) = (life["min"].as_f64().unwrap(), life["max"].as_f64().unwrap());
        let nominal = r["nominal_lifetime"].as_f64().unwrap();
        // The nominal list is the cap.
        assert!(min >= 1.0 && min <= max && max <= nominal, "{r}");
        let ended: u64 = r["exhausted_by"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e["runs"].as_u64().unwrap())
            .sum();
        assert_eq!(ended + r["censored"].as_u64().unwrap(), 6);
    }
    // Against itself the paired difference is exactly 0.
    assert_eq!(rows[0]["lifetime_minus_centroid"]["mean"], 0.0);
    let files: Vec<PathBuf> = (1..=2)
        .map(|k| {
            let shard = format!("{k}/2");
            let out = run_ok(
                &[
                    "montecarlo",
                    s,
                    "--runs",
                    "6",
                    "--seed",
                    "3",
                    "--json",
                    "--shard",
                    &shard,
                ],
                "2",
            );
            let path = dir.join(format!("shard-{k}.json"));
            std::fs::write(&path, out).unwrap();
            path
        })
        .collect();
    let f: Vec<&str> = files.iter().map(|p| p.to_str().unwrap()).collect();
    let merged = run_ok(&["montecarlo", "merge", f[1], f[0], "--json"], "1");
    assert_eq!(
        String::from_utf8_lossy(&merged),
        String::from_utf8_lossy(&one)
    );
    run_bad(&["montecarlo", "merge", f[0]], &["shard 2/2 is missing"]);
    // A plain job's shard does not merge with a campaign's.
    let plain = quick_scene("mc-campaign-plain", "");
    let p = shard_files(&plain, "4", "3", 2);
    run_bad(
        &["montecarlo", "merge", f[0], p[1].to_str().unwrap()],
        &["mixes campaign and plain shards"],
    );
}

#[test]
fn a_campaign_refuses_compare_and_its_table_names_every_strategy() {
    let s = repo(CAMPAIGN_SCENE);
    let s = s.to_str().unwrap();
    run_bad(
        &["montecarlo", s, "--compare", "--runs", "2"],
        &["--compare", "drop --compare"],
    );
    let text = String::from_utf8(run_ok(&["montecarlo", s, "--runs", "3"], "2")).unwrap();
    assert!(text.contains("3 of 3 runs (seed 1)"), "{text}");
    for name in ["centroid", "min-fuel", "equalised"] {
        assert!(text.contains(&format!("{name}: runs ended by")), "{text}");
    }
    assert!(!text.contains("NaN") && !text.contains("inf"), "{text}");
}

#[test]
fn the_compare_figure_draws_a_choice_equal_to_the_scenes_once_and_names_both() {
    // Table 1's scene plans with the optimum, mu = 100 and the entropy cost: exactly "equalised".
    let scene = quick_scene_of("scenes/montecarlo-table1.toml", "mc-figure-same", "");
    let scene = Scene::load(&scene).unwrap();
    let fig = pivot::figure::montecarlo::flights(&scene, Some(3), true).unwrap();
    let labels: Vec<(&str, usize)> = fig
        .series
        .iter()
        .map(|s| (s.label.as_str(), s.colour))
        .collect();
    assert_eq!(
        labels,
        [("scene = equalised", 0), ("centroid", 1), ("min-fuel", 2)]
    );
    // Without --compare the scene alone.
    let fig = pivot::figure::montecarlo::flights(&scene, Some(2), false).unwrap();
    assert_eq!(fig.series.len(), 1);
}

#[test]
fn the_table_compares_with_free_space_only_in_hill_dynamics() {
    let free = quick_scene_of("scenes/montecarlo-table1.toml", "mc-free-line", "");
    let text = run_ok(&["montecarlo", free.to_str().unwrap(), "--runs", "2"], "2");
    let text = String::from_utf8(text).unwrap();
    assert!(!text.contains("against free space"), "{text}");
    let geo = quick_scene("mc-hill-line", "");
    let text = run_ok(&["montecarlo", geo.to_str().unwrap(), "--runs", "2"], "2");
    let text = String::from_utf8(text).unwrap();
    assert!(
        text.contains("nominal fuel in hill dynamics against free space: +"),
        "{text}"
    );
}

#[test]
fn an_interrupted_campaign_job_keeps_whole_runs_of_every_strategy() {
    use std::process::{Command, Stdio};
    let dir = common::temp_dir("mc-campaign-interrupt");
    let csv = dir.join("runs.csv");
    let child = Command::new(common::PIVOT)
        .args([
            "montecarlo",
            repo(CAMPAIGN_SCENE).to_str().unwrap(),
            "--runs",
            "100000",
            "--json",
            "--csv",
            csv.to_str().unwrap(),
        ])
        .env("RAYON_NUM_THREADS", "2")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Planning takes some 0.01 s; a run some 30 ms.
    std::thread::sleep(std::time::Duration::from_millis(1500));
    // Sound: a plain system call on our own child, not yet reaped.
    assert_eq!(
        unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) },
        0
    );
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let n = v["runs"].as_u64().unwrap();
    assert!(n > 0 && n < 100_000, "{n}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len() as u64, 3 * n);
    // Whole runs in ascending order (rayon's blocks each stop where they are), each with its
    // three strategies in the campaign's order.
    let run_of = |row: &str| -> u64 { row.split(',').next().unwrap().parse().unwrap() };
    for (k, three) in rows.chunks(3).enumerate() {
        let run = run_of(three[0]);
        assert!(three.iter().all(|r| run_of(r) == run), "{three:?}");
        let names: Vec<&str> = three.iter().map(|r| r.split(',').nth(1).unwrap()).collect();
        assert_eq!(names, ["centroid", "min-fuel", "equalised"]);
        if k > 0 {
            assert!(run > run_of(rows[3 * k - 1]), "runs out of order");
        }
    }
    assert!(
        err.contains(&format!("stopped after {n} of 100000 runs")),
        "{err}"
    );
}
