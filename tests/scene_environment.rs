//! `[environment]`: the reference orbit at the scene's origin and what the formation holds. Bad
//! tables through the real binary (`pivot plan FILE`: status 2, nothing on stdout, one line on
//! stderr naming the file, the field and what is allowed); good ones load, plan and carry their
//! numbers into the plan's settings; `pivot montecarlo` refuses what it does not fly.

mod common;

use std::path::PathBuf;
use std::process::Output;

use common::{check_failure, pivot};
use pivot::scene::Scene;
use pivot::sim::orbit::{Environment, Hold, Orbit, mean_motion_of_radius};

/// A valid scene in free space; every case adds an `[environment]` table.
const BASE: &str = common::SMALL_SCENE;

/// `BASE` with an `[environment]` table of `lines`.
fn environment(lines: &str) -> String {
    format!("{BASE}\n[environment]\n{lines}\n")
}

/// [`environment`] with thrusters strong enough to hold the formation against the relative
/// gravity of every good orbit below (700 micro-newtons cannot at a GEO mean motion).
fn strong(lines: &str) -> String {
    let text = environment(lines);
    assert_eq!(text.matches("max_thrust = 700e-6").count(), 1);
    text.replace("max_thrust = 700e-6", "max_thrust = 0.05")
}

const HILL: &str = "dynamics = \"hill\"\nmean_motion = 7.2921e-5";
const ELLIPTIC: &str = "dynamics = \"elliptic\"\nsemi_major_axis = 6.78e7\neccentricity = 0.81\ntrue_anomaly_deg = 180.0";

/// Writes `text` as `label.toml` in a fresh folder and runs `pivot COMMAND` on it.
fn run_scene(command: &str, label: &str, text: &str) -> (PathBuf, Output) {
    let path = common::temp_dir("scene-environment").join(format!("{label}.toml"));
    std::fs::write(&path, text).expect("write scene");
    let out = pivot(&[command, path.to_str().expect("utf-8 path")]);
    (path, out)
}

/// Every bad table: (label, its lines, what the message must contain besides the path).
fn bad_cases() -> Vec<(&'static str, String, Vec<&'static str>)> {
    let elliptic = |extra: &str| format!("{ELLIPTIC}\n{extra}");
    vec![
        (
            "eccentricity-one",
            ELLIPTIC.replace("0.81", "1.0"),
            vec!["environment.eccentricity", "allowed: [0, 1)"],
        ),
        (
            "eccentricity-negative",
            ELLIPTIC.replace("0.81", "-0.1"),
            vec!["environment.eccentricity", "allowed: [0, 1)"],
        ),
        (
            "eccentricity-nan",
            ELLIPTIC.replace("0.81", "nan"),
            vec!["environment.eccentricity", "allowed: [0, 1)"],
        ),
        (
            "eccentricity-text",
            ELLIPTIC.replace("0.81", "\"round\""),
            vec!["environment.eccentricity", "allowed: a number in [0, 1)"],
        ),
        (
            "semi-major-axis-inside-earth",
            ELLIPTIC.replace("6.78e7", "6.0e6"),
            vec![
                "environment.semi_major_axis",
                "allowed: 6378137 to 10000000000 m",
            ],
        ),
        (
            "perigee-inside-earth",
            ELLIPTIC.replace("0.81", "0.95"),
            vec![
                "environment.semi_major_axis",
                "perigee",
                "inside the Earth",
                "allowed: a semi_major_axis >= 127562740 m",
            ],
        ),
        (
            "perigee-inside-earth-at-any-axis",
            ELLIPTIC.replace("6.78e7", "1e10").replace("0.81", "0.9999"),
            vec![
                "environment.semi_major_axis",
                "perigee",
                "allowed: a lower eccentricity",
            ],
        ),
        (
            "true-anomaly-inf",
            ELLIPTIC.replace("180.0", "inf"),
            vec![
                "environment.true_anomaly_deg",
                "allowed: -360 to 360 degrees",
            ],
        ),
        (
            "true-anomaly-nan",
            ELLIPTIC.replace("180.0", "nan"),
            vec![
                "environment.true_anomaly_deg",
                "allowed: -360 to 360 degrees",
            ],
        ),
        (
            "hold-misspelt",
            elliptic("hold = \"lvhl\""),
            vec!["environment.hold", "\"lvlh\", \"inertial\""],
        ),
        (
            "hold-not-a-word",
            elliptic("hold = 1"),
            vec!["environment.hold", "\"lvlh\" or \"inertial\""],
        ),
        (
            "hill-with-eccentricity",
            format!("{HILL}\neccentricity = 0.1"),
            vec!["environment.eccentricity", "needs dynamics = \"elliptic\""],
        ),
        (
            "hill-with-semi-major-axis",
            format!("{HILL}\nsemi_major_axis = 7e6"),
            vec![
                "environment.semi_major_axis",
                "needs dynamics = \"elliptic\"",
            ],
        ),
        (
            "hill-with-true-anomaly",
            format!("{HILL}\ntrue_anomaly_deg = 10.0"),
            vec![
                "environment.true_anomaly_deg",
                "needs dynamics = \"elliptic\"",
            ],
        ),
        (
            "elliptic-with-mean-motion",
            elliptic("mean_motion = 1e-4"),
            vec!["environment.mean_motion", "needs dynamics = \"hill\""],
        ),
        (
            "elliptic-with-orbit-radius",
            elliptic("orbit_radius = 7e6"),
            vec!["environment.orbit_radius", "needs dynamics = \"hill\""],
        ),
        (
            "elliptic-without-semi-major-axis",
            "dynamics = \"elliptic\"\neccentricity = 0.1".to_string(),
            vec![
                "environment.semi_major_axis",
                "needs semi_major_axis",
                "allowed: 6378137 to 10000000000 m",
            ],
        ),
        (
            "elliptic-without-eccentricity",
            "dynamics = \"elliptic\"\nsemi_major_axis = 7e6".to_string(),
            vec![
                "environment.eccentricity",
                "needs eccentricity",
                "allowed: [0, 1)",
            ],
        ),
        (
            "free-with-eccentricity",
            "eccentricity = 0.1".to_string(),
            vec![
                "environment.eccentricity",
                "needs dynamics = \"elliptic\"",
                "free space",
            ],
        ),
        (
            "free-with-semi-major-axis",
            "dynamics = \"free\"\nsemi_major_axis = 7e6".to_string(),
            vec![
                "environment.semi_major_axis",
                "needs dynamics = \"elliptic\"",
            ],
        ),
        (
            "free-with-true-anomaly",
            "dynamics = \"free\"\ntrue_anomaly_deg = 0.0".to_string(),
            vec![
                "environment.true_anomaly_deg",
                "needs dynamics = \"elliptic\"",
            ],
        ),
        (
            "free-with-mean-motion",
            "dynamics = \"free\"\nmean_motion = 1e-3".to_string(),
            vec!["environment.mean_motion", "needs dynamics = \"hill\""],
        ),
        (
            "free-with-orbit-radius",
            "orbit_radius = 7e6".to_string(),
            vec!["environment.orbit_radius", "needs dynamics = \"hill\""],
        ),
        (
            "free-held-inertially",
            "dynamics = \"free\"\nhold = \"inertial\"".to_string(),
            vec!["environment.hold", "allowed: \"lvlh\""],
        ),
        (
            "dynamics-misspelt",
            "dynamics = \"kepler\"".to_string(),
            vec!["environment.dynamics", "\"free\", \"hill\", \"elliptic\""],
        ),
        (
            "unknown-field",
            format!("{HILL}\nperigee = 7e6"),
            vec!["environment.perigee", "unknown field", "`hold`"],
        ),
    ]
}

#[test]
fn every_bad_environment_exits_2_with_one_line_naming_file_field_and_what_is_allowed() {
    let mut failures = Vec::new();
    for (label, lines, contains) in bad_cases() {
        let (path, out) = run_scene("plan", label, &environment(&lines));
        match check_failure(label, &path, &out, &contains) {
            Ok(line) => eprintln!("{label}: {line}"),
            Err(e) => failures.push(e),
        }
    }
    assert!(
        failures.is_empty(),
        "{} bad environments were not reported as required:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn good_environments_load_and_plan() {
    for (label, lines) in [
        ("free", "dynamics = \"free\""),
        ("free-lvlh", "dynamics = \"free\"\nhold = \"lvlh\""),
        ("hill-mean-motion", HILL),
        (
            "hill-orbit-radius",
            "dynamics = \"hill\"\norbit_radius = 42164000.0",
        ),
        (
            "hill-inertial",
            "dynamics = \"hill\"\nmean_motion = 7.2921e-5\nhold = \"inertial\"",
        ),
        ("elliptic", ELLIPTIC),
        (
            "elliptic-inertial",
            &format!("{ELLIPTIC}\nhold = \"inertial\""),
        ),
        (
            "elliptic-circle",
            "dynamics = \"elliptic\"\nsemi_major_axis = 4.2164e7\neccentricity = 0",
        ),
    ] {
        let (path, out) = run_scene("plan", label, &strong(lines));
        if let Err(e) = Scene::load(&path) {
            panic!("{label}: does not load: {e}");
        }
        assert_eq!(
            out.status.code(),
            Some(0),
            "{label}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

fn parsed(lines: &str) -> Scene {
    Scene::parse(&strong(lines), "env.toml").expect("a valid scene")
}

#[test]
fn the_scene_and_its_plan_carry_the_environment_s_numbers() {
    let hill = parsed(HILL);
    let circular = Environment {
        orbit: Some(Orbit::Circular {
            mean_motion: 7.2921e-5,
        }),
        hold: Hold::Lvlh,
    };
    assert_eq!(hill.environment, circular);
    assert_eq!(hill.plan.environment, circular);

    let radius = parsed("dynamics = \"hill\"\norbit_radius = 42164000.0\nhold = \"inertial\"");
    assert_eq!(
        radius.environment,
        Environment {
            orbit: Some(Orbit::Circular {
                mean_motion: mean_motion_of_radius(42_164_000.0)
            }),
            hold: Hold::Inertial,
        }
    );

    let elliptic = parsed(ELLIPTIC);
    let ellipse = Environment {
        orbit: Some(Orbit::Elliptic {
            semi_major_axis: 6.78e7,
            eccentricity: 0.81,
            true_anomaly: std::f64::consts::PI,
        }),
        hold: Hold::Lvlh,
    };
    assert_eq!(elliptic.environment, ellipse);
    assert_eq!(elliptic.plan.environment, ellipse);
    let plan = elliptic.plan(&mut |_| {}).expect("plans");
    assert_eq!(plan.settings.environment, ellipse);

    let no_anomaly = parsed("dynamics = \"elliptic\"\nsemi_major_axis = 7e6\neccentricity = 0.05");
    assert!(matches!(
        no_anomaly.environment.orbit,
        Some(Orbit::Elliptic { true_anomaly, .. }) if true_anomaly == 0.0
    ));

    // The least orbit: a circle at the Earth's surface (its perigee on the limit).
    let surface = parsed("dynamics = \"elliptic\"\nsemi_major_axis = 6378137.0\neccentricity = 0");
    assert!(matches!(
        surface.environment.orbit,
        Some(Orbit::Elliptic { semi_major_axis, eccentricity, .. })
            if semi_major_axis == 6_378_137.0 && eccentricity == 0.0
    ));

    let free = Scene::parse(BASE, "free.toml").unwrap();
    assert_eq!(free.environment, Environment::FREE);
    assert_eq!(free.plan.environment, Environment::FREE);
}

#[test]
fn montecarlo_flies_an_ellipse_and_an_inertial_hold_in_their_own_dynamics() {
    use pivot::sim::engine::Dynamics;
    for (label, lines) in [
        ("mc-elliptic", ELLIPTIC.to_string()),
        (
            "mc-elliptic-inertial",
            format!("{ELLIPTIC}\nhold = \"inertial\""),
        ),
        ("mc-hill-inertial", format!("{HILL}\nhold = \"inertial\"")),
    ] {
        let text = format!("{}\n[dispersions]\nruns = 2\n", strong(&lines));
        let scene = Scene::parse(&text, "mc.toml").unwrap();
        assert_eq!(
            scene.montecarlo.dynamics,
            Dynamics::Orbit(scene.environment),
            "{label}"
        );
        let (_, out) = run_scene("montecarlo", label, &text);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{label}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn montecarlo_flies_hill_in_the_orbit_frame() {
    use pivot::sim::engine::Dynamics;
    let text = format!("{}\n[dispersions]\nruns = 2\n", strong(HILL));
    let spec = Scene::parse(&text, "mc.toml").unwrap().montecarlo;
    assert_eq!(
        spec.dynamics,
        Dynamics::Hill {
            mean_motion: 7.2921e-5
        }
    );
    assert_eq!(spec.runs, 2);
    let (_, out) = run_scene("montecarlo", "mc-hill", &text);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
