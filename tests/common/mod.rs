#![allow(dead_code)]
//! Shared helpers of the integration tests: the binary, temp folders, the backend under test,
//! and builders of the papers' formations.

pub mod frames;
pub mod snapshot;

use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::Vector3;
use pivot::sim::engine::Integration;
use pivot::sim::model::{PlanSettings, Rotation, Spacecraft};
use pivot::sim::plan::{ManeuverPlan, PlanError, plan_sequence};

/// JGCD Table 1 with the given masses, tau = 700e-6 N, gamma = 0.000088673 s/m.
pub fn table1(masses: [f64; 4], fuel: [f64; 4]) -> Vec<Spacecraft> {
    let pos = [
        [110.0, 0.0, 0.0],
        [0.0, 200.0, 0.0],
        [500.0, -500.0, 0.0],
        [-100.0, -100.0, 0.0],
    ];
    (0..4)
        .map(|i| Spacecraft {
            name: format!("SC{}", i + 1),
            position: Vector3::from(pos[i]),
            mass: masses[i],
            max_thrust: 700e-6,
            fuel: fuel[i],
            gamma: 0.000088673,
            burn_rate: 1.0,
            dry_mass: None,
            thrusters: None,
        })
        .collect()
}

pub const TABLE1_MASSES: [f64; 4] = [200.0, 100.0, 50.0, 200.0];

/// The ACC constellation with mass M, thrust tau, gamma, fuel and burn-rate factors.
pub fn acc(gamma: f64, mass: f64, tau: f64, fuel: [f64; 4], burn: [f64; 4]) -> Vec<Spacecraft> {
    let pos = [
        [0.0, 0.0, 0.0],
        [1000.0, 0.0, 0.0],
        [940.0, 342.0, 0.0],
        [940.0, -342.0, 0.0],
    ];
    (0..4)
        .map(|i| Spacecraft {
            name: format!("SC{}", i + 1),
            position: Vector3::from(pos[i]),
            mass,
            max_thrust: tau,
            fuel: fuel[i],
            gamma,
            burn_rate: burn[i],
            dry_mass: None,
            thrusters: None,
        })
        .collect()
}

pub fn quarter_turn_z(duration: f64) -> Rotation {
    Rotation::from_quaternion(
        [
            0.0,
            0.0,
            std::f64::consts::FRAC_1_SQRT_2,
            std::f64::consts::FRAC_1_SQRT_2,
        ],
        duration,
    )
    .unwrap()
}

pub fn plan(
    sc: &[Spacecraft],
    rotations: &[Rotation],
    settings: &PlanSettings,
) -> Result<ManeuverPlan, PlanError> {
    plan_sequence(
        "test",
        sc,
        rotations,
        settings,
        Integration::default(),
        &mut |_| {},
    )
}

/// A small deterministic generator for test inputs (xorshift64*).
pub struct Lcg(pub u64);

impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// A shipped scene's time line (its plan, or its closed-loop flight), as the CLI builds it.
pub struct SceneTimeline(pub Box<dyn pivot::sim::snapshot::Timeline>);

impl pivot::sim::snapshot::Timeline for SceneTimeline {
    fn info(&self) -> &pivot::sim::snapshot::TimelineInfo {
        self.0.info()
    }
    fn snapshot(&self, t: f64) -> pivot::sim::snapshot::Snapshot {
        self.0.snapshot(t)
    }
    fn phase_spans(&self) -> Vec<(f64, f64, pivot::sim::snapshot::Phase)> {
        self.0.phase_spans()
    }
}

pub fn scene_timeline(file: &str, closed_loop: bool) -> SceneTimeline {
    timeline_of(
        &pivot::scene::Scene::load(&scene_path(file)).unwrap(),
        closed_loop,
    )
}

/// A scene's time line (its plan, or its closed-loop flight), as the CLI builds it.
pub fn timeline_of(scene: &pivot::scene::Scene, closed_loop: bool) -> SceneTimeline {
    let plan = scene.plan(&mut |_| {}).unwrap();
    SceneTimeline(scene.timeline(plan, closed_loop))
}

/// The repository's root (where `scenes/` and `tests/snapshots/` are).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A shipped scene file, by its file name (`"default.toml"`).
pub fn scene_path(file: &str) -> PathBuf {
    root().join("scenes").join(file)
}

/// The `pivot` binary under test.
pub const PIVOT: &str = env!("CARGO_BIN_EXE_pivot");

/// Runs the `pivot` binary in the repository's root.
pub fn pivot(args: &[&str]) -> Output {
    Command::new(PIVOT)
        .args(args)
        .current_dir(root())
        .output()
        .expect("run pivot")
}

/// A fresh, empty folder, unique to this process and call, named after `label`.
pub fn temp_dir(label: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "pivot-test-{label}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Whether `xvfb-run` is on the PATH (the window tests need a display); says so when not.
pub fn have_xvfb() -> bool {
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

/// The path in the environment variable `var`, where it names something that exists; else None
/// after a one-line notice that the test needing `what` is skipped (`.ci/tools` installs the
/// real tools, `.ci/run` sets the variables).
pub fn tool_path(var: &str, what: &str) -> Option<PathBuf> {
    tool_paths(&[(var, what)]).map(|mut p| p.remove(0))
}

/// [`tool_path`] of each `(var, what)`: all the paths, or None after one line naming those
/// missing.
pub fn tool_paths(tools: &[(&str, &str)]) -> Option<Vec<PathBuf>> {
    let found: Vec<Option<PathBuf>> = tools
        .iter()
        .map(|(var, _)| {
            std::env::var_os(var)
                .map(PathBuf::from)
                .filter(|p| p.exists())
        })
        .collect();
    let missing: Vec<String> = tools
        .iter()
        .zip(&found)
        .filter(|(_, p)| p.is_none())
        .map(|((var, what), _)| format!("{var} is not set to {what}"))
        .collect();
    if missing.is_empty() {
        Some(found.into_iter().flatten().collect())
    } else {
        eprintln!(
            "NOTICE: {} (.ci/tools installs it): test skipped",
            missing.join(", ")
        );
        None
    }
}

/// Every scene shipped in scenes/, sorted.
pub fn shipped_scenes() -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(root().join("scenes"))
        .expect("scenes/")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    paths
}

/// A shipped scene that shows a refusal (its name ends in `-refused`): it loads, and planning it
/// fails with one line.
pub fn is_refused(path: &std::path::Path) -> bool {
    path.file_stem()
        .is_some_and(|s| s.to_string_lossy().ends_with("-refused"))
}

/// Ten thrusters on five faces of a cube, canted 10 degrees (the sunshield scene's): none
/// pushes straight towards -x.
pub fn sunshield() -> Vec<pivot::sim::thrusters::Thruster> {
    let (c, s) = (10f64.to_radians().cos(), 10f64.to_radians().sin());
    [
        [c, s, 0.0],
        [c, -s, 0.0],
        [-s, -c, 0.0],
        [s, -c, 0.0],
        [-s, c, 0.0],
        [s, c, 0.0],
        [-s, 0.0, -c],
        [s, 0.0, -c],
        [-s, 0.0, c],
        [s, 0.0, c],
    ]
    .iter()
    .map(|d| pivot::sim::thrusters::Thruster {
        direction: nalgebra::Unit::new_normalize(Vector3::from(*d)),
        max_thrust: 350e-6,
        minimum_impulse_bit: None,
    })
    .collect()
}

/// A valid three-spacecraft scene in free space (Table 1's first three, 90 degrees about z):
/// the scene-file tests break or extend it in one place.
pub const SMALL_SCENE: &str = r#"name = "small scene"

[defaults]
mass = 200.0
max_thrust = 700e-6
fuel = 1.0
gamma = 0.000088673

[[spacecraft]]
name = "SC1"
position = [110.0, 0.0, 0.0]

[[spacecraft]]
name = "SC2"
position = [0.0, 200.0, 0.0]
mass = 100.0

[[spacecraft]]
name = "SC3"
position = [500.0, -500.0, 0.0]
mass = 50.0

[[rotation]]
axis = [0.0, 0.0, 1.0]
angle_deg = 90.0
duration = 40000.0

[plan]
model = "jgcd"
mu = 100.0
"#;

/// What a run refused for bad input must look like (status 2, nothing on stdout, exactly one
/// line on stderr naming the file `path` and each of `contains`); returns the message line.
pub fn check_failure(
    label: &str,
    path: &std::path::Path,
    out: &Output,
    contains: &[&str],
) -> Result<String, String> {
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let mut problems = Vec::new();
    if out.status.code() != Some(2) {
        problems.push(format!("exit status {:?}, not 2", out.status.code()));
    }
    if !stdout.is_empty() {
        problems.push(format!("stdout not empty: {stdout:?}"));
    }
    if stderr.contains("panicked") || stdout.contains("panicked") {
        problems.push("panicked".into());
    }
    if !(stderr.ends_with('\n') && stderr.matches('\n').count() == 1) {
        problems.push("stderr is not exactly one line".into());
    }
    if !stderr.starts_with("error: ") {
        problems.push("stderr does not start with `error: `".into());
    }
    let shown = path.display().to_string();
    if !stderr.contains(&shown) {
        problems.push(format!("the message does not name the file {shown}"));
    }
    for c in contains {
        if !stderr.contains(c) {
            problems.push(format!("the message lacks {c:?}"));
        }
    }
    if problems.is_empty() {
        Ok(stderr.trim_end().to_string())
    } else {
        Err(format!(
            "{label}: {}\n    stderr: {stderr:?}",
            problems.join("; ")
        ))
    }
}
