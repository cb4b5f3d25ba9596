//! Scene files that are right: every shipped scene loads and plans, defaults apply, the two
//! rotation forms agree, random rotations are reproducible, and `Scene::parse` never panics.

mod common;

use std::path::PathBuf;

use nalgebra::Vector3;
use pivot::scene::{DEFAULT_SCENE, Scene, random_rotations};
use pivot::sim::engine::Integration;
use pivot::sim::model::{Cost, Model, Rotation, RotationPointChoice, Search};
use proptest::prelude::*;

fn scenes_dir() -> PathBuf {
    common::root().join("scenes")
}

/// Other people add scenes while this is written: whatever is in scenes/ must work.
#[test]
fn every_shipped_scene_loads_and_plans() {
    let paths = common::shipped_scenes();
    assert!(
        paths.iter().any(|p| p.ends_with("default.toml")),
        "scenes/default.toml is missing"
    );
    let mut failures = Vec::new();
    for path in &paths {
        match Scene::load(path) {
            Err(e) => failures.push(format!("load: {e}")),
            Ok(scene) if common::is_refused(path) => {
                if scene.plan(&mut |_| {}).is_ok() {
                    failures.push(format!("{path:?} is named -refused but plans"));
                }
            }
            Ok(scene) => {
                let mut done = 0;
                match scene.plan(&mut |_| done += 1) {
                    Err(e) => failures.push(format!("plan: {e}")),
                    Ok(plan) => {
                        assert_eq!(plan.rotations.len(), scene.rotations.len(), "{path:?}");
                        assert_eq!(done, scene.rotations.len(), "{path:?}: progress callback");
                        for r in &plan.rotations {
                            for (i, f) in r.fuel_final.iter().enumerate() {
                                assert!(
                                    f.is_finite() && *f >= -1e-12,
                                    "{path:?}: rotation {} leaves spacecraft {i} with {f} kg",
                                    r.index + 1
                                );
                            }
                        }
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_built_in_scene_is_scenes_default_toml() {
    let from_file = Scene::load(&scenes_dir().join("default.toml")).unwrap();
    let built_in = Scene::default_scene();
    assert_eq!(from_file.spacecraft, built_in.spacecraft);
    assert_eq!(from_file.rotations, built_in.rotations);
    assert_eq!(from_file.plan, built_in.plan);
    assert_eq!(
        std::fs::read_to_string(scenes_dir().join("default.toml")).unwrap(),
        DEFAULT_SCENE
    );
}

const MINIMAL: &str = r#"
[defaults]
mass = 150.0
max_thrust = 1e-3
fuel = 2.0
gamma = 1e-4

[[spacecraft]]
position = [100.0, 0.0, 0.0]

[[spacecraft]]
name = "heavy"
position = [-100.0, 50.0, 0.0]
mass = 300.0
fuel = 0.5
burn_rate = 2.0

[[rotation]]
axis = [0.0, 0.0, 2.0]
angle_deg = 45.0
duration = 50000.0
"#;

#[test]
fn defaults_apply_where_a_field_is_left_out() {
    let s = Scene::parse(MINIMAL, "dir/minimal-scene.toml").unwrap();
    assert_eq!(
        s.name, "minimal-scene",
        "the name defaults to the file stem"
    );
    assert_eq!(s.description, "");
    assert_eq!(s.file, "dir/minimal-scene.toml");
    let [a, b] = &s.spacecraft[..] else {
        panic!("two spacecraft")
    };
    assert_eq!(a.name, "SC1", "an unnamed spacecraft is SC<index>");
    assert_eq!(a.position, Vector3::new(100.0, 0.0, 0.0));
    assert_eq!(
        (a.mass, a.max_thrust, a.fuel, a.gamma, a.burn_rate),
        (150.0, 1e-3, 2.0, 1e-4, 1.0)
    );
    assert_eq!(b.name, "heavy");
    assert_eq!(
        (b.mass, b.max_thrust, b.fuel, b.gamma, b.burn_rate),
        (300.0, 1e-3, 0.5, 1e-4, 2.0)
    );
    // [plan] left out.
    assert_eq!(s.plan.model, Model::Jgcd);
    assert_eq!(s.plan.mu, 0.0);
    assert_eq!(s.plan.cost, Cost::Entropy);
    assert_eq!(s.plan.rotation_point, RotationPointChoice::Optimal);
    assert_eq!(s.plan.search, Search::Auto);
    assert_eq!(
        s.plan.lambda, 0.0,
        "no lambda: acc-fixed plans the given t_f"
    );
    assert_eq!((s.plan.point_kp, s.plan.point_kd), (None, None));
    // [simulation] and [render] left out.
    assert_eq!(s.simulation.integration, Integration::default());
    assert_eq!(
        (s.simulation.tracking_kp, s.simulation.tracking_kd),
        (None, None)
    );
    assert_eq!(s.render, Default::default());
    assert_eq!(s.explicit_rotations, 1);
    // The axis is normalised; the angle is in radians.
    assert_eq!(s.rotations[0].axis.into_inner(), Vector3::z());
    assert!((s.rotations[0].angle - 45f64.to_radians()).abs() < 1e-15);
    assert_eq!(s.rotations[0].duration, 50000.0);
    s.plan(&mut |_| {}).unwrap();
}

#[test]
fn plan_simulation_and_render_tables_are_read() {
    let text = format!(
        "{MINIMAL}\n[plan]\nmodel = \"acc-fixed\"\nmu = 3.5\ncost = \"pairwise\"\nsearch = \"global\"\nlambda = 0.25\nrotation_point = [1.0, 2.0, 0.0]\n\
         [simulation]\nsteps = 600\nsample_every = 3\ntracking_kp = 1e-4\ntracking_kd = 2e-2\n\
         [render]\nazimuth_deg = 30.0\nelevation_deg = 20.0\nsize = [640, 480]\nfps = 30.0\nframes = 90\ntop_view = true\n"
    );
    let s = Scene::parse(&text, "t.toml").unwrap();
    assert_eq!(s.plan.model, Model::AccFixed);
    assert_eq!(s.plan.mu, 3.5);
    assert_eq!(s.plan.cost, Cost::Pairwise);
    assert_eq!(s.plan.search, Search::Global);
    assert_eq!(s.plan.lambda, 0.25);
    assert_eq!(
        s.plan.rotation_point,
        RotationPointChoice::Fixed(Vector3::new(1.0, 2.0, 0.0))
    );
    assert_eq!(
        s.simulation.integration,
        Integration {
            steps: 600,
            sample_every: 3
        }
    );
    let o = s.simulation_options();
    assert_eq!((o.tracking_kp, o.tracking_kd), (Some(1e-4), Some(2e-2)));
    assert_eq!(s.render.size, Some([640, 480]));
    assert_eq!(s.render.top_view, Some(true));
    assert_eq!(s.render.frames, Some(90));
    // With lambda, acc-fixed may leave out the duration (t_f comes from the trade-off).
    let no_duration = text.replace("duration = 50000.0\n", "");
    Scene::parse(&no_duration, "t.toml").unwrap();
}

fn one_rotation(rotation: &str) -> Rotation {
    let text = MINIMAL.replace(
        "axis = [0.0, 0.0, 2.0]\nangle_deg = 45.0\n",
        &format!("{rotation}\n"),
    );
    assert_ne!(text, MINIMAL);
    let s = Scene::parse(&text, "r.toml").unwrap_or_else(|e| panic!("{rotation}: {e}"));
    s.rotations[0].clone()
}

fn assert_same_rotation(a: &Rotation, b: &Rotation) {
    assert!(
        (a.axis.into_inner() - b.axis.into_inner()).norm() < 1e-12,
        "{a:?} vs {b:?}"
    );
    assert!((a.angle - b.angle).abs() < 1e-12, "{a:?} vs {b:?}");
    assert_eq!(a.duration, b.duration);
}

#[test]
fn axis_angle_and_quaternion_give_the_same_rotation() {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let q = one_rotation(&format!("quaternion = [0.0, 0.0, {h}, {h}]"));
    let aa = one_rotation("axis = [0.0, 0.0, 1.0]\nangle_deg = 90.0");
    assert_same_rotation(&q, &aa);
    // A scaled axis is the same axis.
    assert_same_rotation(
        &aa,
        &one_rotation("axis = [0.0, 0.0, 7.5]\nangle_deg = 90.0"),
    );
    // Integers are accepted where floats are.
    assert_same_rotation(&aa, &one_rotation("axis = [0, 0, 1]\nangle_deg = 90"));
    // An oblique axis, and angles past 180 degrees (w < 0: the long way round, as written).
    for deg in [1.0, 30.0, 135.0, 180.0, 250.0, 359.0, 360.0] {
        let axis = Vector3::new(1.0, -2.0, 0.5).normalize();
        let half = f64::to_radians(deg) / 2.0;
        let (s, c) = half.sin_cos();
        let q = format!(
            "quaternion = [{:?}, {:?}, {:?}, {:?}]",
            axis.x * s,
            axis.y * s,
            axis.z * s,
            c
        );
        let from_aa = one_rotation(&format!("axis = [1.0, -2.0, 0.5]\nangle_deg = {deg:?}"));
        if deg == 360.0 {
            // A full turn by axis and angle is a rotation of 2 pi; its quaternion is (0, 0, 0, -1)
            // up to rounding, which the quaternion form rejects as the identity.
            assert!((from_aa.angle - std::f64::consts::TAU).abs() < 1e-12);
            continue;
        }
        let from_q = one_rotation(&q);
        assert_same_rotation(&from_q, &from_aa);
        // And back: the rotation's own quaternion.
        let back = from_aa.quaternion();
        let again = one_rotation(&format!(
            "quaternion = [{:?}, {:?}, {:?}, {:?}]",
            back[0], back[1], back[2], back[3]
        ));
        assert_same_rotation(&again, &from_aa);
    }
}

const RANDOM: &str = r#"
[defaults]
mass = 100.0
max_thrust = 700e-6
fuel = 1.0
gamma = 0.000088673

[[spacecraft]]
position = [100.0, 0.0, 0.0]
[[spacecraft]]
position = [0.0, 100.0, 30.0]
[[spacecraft]]
position = [-80.0, -60.0, -20.0]

[random_rotations]
count = 6
seed = SEED
angle_deg = [20.0, 120.0]
duration = 90000.0
"#;

fn random_scene(seed: u64) -> Scene {
    Scene::parse(&RANDOM.replace("SEED", &seed.to_string()), "random.toml").unwrap()
}

#[test]
fn random_rotations_are_deterministic_for_a_seed_and_differ_across_seeds() {
    let a = random_scene(7);
    let b = random_scene(7);
    assert_eq!(a.rotations, b.rotations, "same seed, same rotations");
    assert_eq!(a.rotations.len(), 6);
    assert_eq!(a.explicit_rotations, 0);
    assert_eq!(a.rotations, random_rotations(6, 7, 20.0, 120.0, 90000.0));
    for r in &a.rotations {
        assert!((r.axis.norm() - 1.0).abs() < 1e-12);
        let deg = r.angle.to_degrees();
        assert!((20.0..=120.0).contains(&deg), "{deg}");
        assert_eq!(r.duration, 90000.0);
    }
    for seed in [0, 1, 8, u64::MAX] {
        let other = random_scene(seed);
        assert_ne!(a.rotations, other.rotations, "seed {seed}");
        assert!(
            a.rotations
                .iter()
                .zip(&other.rotations)
                .all(|(x, y)| x != y),
            "seed {seed}: no rotation should repeat"
        );
    }
    // A prefix of a longer sequence is the shorter one.
    assert_eq!(
        random_rotations(3, 7, 20.0, 120.0, 90000.0)[..],
        random_rotations(6, 7, 20.0, 120.0, 90000.0)[..3]
    );
    // Explicit rotations come first, the random ones after them.
    let mixed = RANDOM.replace("SEED", "7").replace(
        "[random_rotations]",
        "[[rotation]]\naxis = [0.0, 0.0, 1.0]\nangle_deg = 90.0\nduration = 90000.0\n\n[random_rotations]",
    );
    let m = Scene::parse(&mixed, "mixed.toml").unwrap();
    assert_eq!(m.explicit_rotations, 1);
    assert_eq!(m.rotations.len(), 7);
    assert_eq!(m.rotations[1..], a.rotations[..]);
    m.plan(&mut |_| {}).unwrap();
}

#[test]
fn errors_are_one_line_and_name_the_file() {
    let e = Scene::parse("[[spacecraft]]\nname = \"a\\nb\"\n", "some/file.toml").unwrap_err();
    let shown = e.to_string();
    assert!(shown.starts_with("some/file.toml: "), "{shown}");
    assert!(!shown.contains('\n'), "{shown:?}");
}

/// A small valid scene with every table, the mutation tests' starting point.
const RICH: &str = r#"name = "rich"
description = "every table"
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
position = [500.0, -500.0, 10.0]
burn_rate = 1.5
[[rotation]]
quaternion = [0.0, 0.0, 0.7071067811865476, 0.7071067811865476]
duration = 40000.0
[[rotation]]
axis = [1.0, 0.0, 1.0]
angle_deg = 30.0
duration = 60000.0
[plan]
model = "jgcd"
mu = 100.0
cost = "entropy"
rotation_point = "optimal"
search = "auto"
[simulation]
steps = 300
sample_every = 5
[render]
size = [320, 240]
fps = 24.0
"#;

#[test]
fn the_rich_scene_is_valid() {
    let s = Scene::parse(RICH, "rich.toml").unwrap();
    s.plan(&mut |_| {}).unwrap();
}

#[derive(Clone, Debug)]
enum Mutation {
    Delete(usize),
    Duplicate(usize),
    Replace(usize, char),
    Insert(usize, char),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let ch = prop_oneof![
        proptest::char::range(' ', '~'),
        Just('\n'),
        Just('"'),
        Just('['),
        Just(']'),
        Just('='),
        Just('-'),
        Just('.'),
        Just('e'),
        Just('0'),
        Just('9'),
        any::<char>(),
    ];
    prop_oneof![
        any::<usize>().prop_map(Mutation::Delete),
        any::<usize>().prop_map(Mutation::Duplicate),
        (any::<usize>(), ch.clone()).prop_map(|(i, c)| Mutation::Replace(i, c)),
        (any::<usize>(), ch).prop_map(|(i, c)| Mutation::Insert(i, c)),
    ]
}

fn mutate(text: &str, mutations: &[Mutation]) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for m in mutations {
        if chars.is_empty() {
            break;
        }
        let at = |i: usize| i % chars.len();
        match *m {
            Mutation::Delete(i) => {
                let i = at(i);
                chars.remove(i);
            }
            Mutation::Duplicate(i) => {
                let i = at(i);
                let c = chars[i];
                chars.insert(i, c);
            }
            Mutation::Replace(i, c) => {
                let i = at(i);
                chars[i] = c;
            }
            Mutation::Insert(i, c) => {
                let i = at(i);
                chars.insert(i, c);
            }
        }
    }
    chars.into_iter().collect()
}

/// Parses and, when the scene is small, plans: either may fail, neither may panic, and an error
/// is one line naming the file.
fn parse_and_maybe_plan(text: &str) {
    match Scene::parse(text, "prop.toml") {
        Ok(scene) => {
            let small = scene.spacecraft.len() <= 16
                && scene.rotations.len() <= 8
                && scene.simulation.integration.steps <= 5_000;
            if small && let Err(e) = scene.plan(&mut |_| {}) {
                let shown = e.to_string();
                assert!(shown.starts_with("prop.toml: ") && !shown.contains('\n'));
            }
        }
        Err(e) => {
            let shown = e.to_string();
            assert!(shown.starts_with("prop.toml: "), "{shown:?}");
            assert!(!shown.contains('\n'), "{shown:?}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn parse_never_panics_on_arbitrary_strings(text in any::<String>()) {
        let _ = Scene::parse(&text, "prop.toml");
    }

    #[test]
    fn parse_never_panics_on_toml_like_strings(text in "[a-z_\\[\\]=\"., 0-9\n-]{0,200}") {
        let _ = Scene::parse(&text, "prop.toml");
    }

    #[test]
    fn parse_and_plan_never_panic_on_mutations_of_a_valid_scene(
        mutations in proptest::collection::vec(mutation(), 1..8)
    ) {
        parse_and_maybe_plan(&mutate(RICH, &mutations));
    }

    #[test]
    fn parse_and_plan_never_panic_on_mutations_of_the_default_scene(
        mutations in proptest::collection::vec(mutation(), 1..4)
    ) {
        parse_and_maybe_plan(&mutate(DEFAULT_SCENE, &mutations));
    }
}

/// The complete example of docs/scenes.md is a valid scene.
#[test]
fn the_documented_example_plans() {
    let doc = std::fs::read_to_string(common::root().join("docs/scenes.md")).unwrap();
    let start = doc.rfind("```toml\n").expect("a toml block") + "```toml\n".len();
    let end = start + doc[start..].find("```").unwrap();
    let scene = Scene::parse(&doc[start..end], "docs/scenes.md").unwrap();
    assert_eq!(scene.spacecraft.len(), 4);
    assert_eq!(scene.rotations.len(), 5);
    assert_eq!(scene.explicit_rotations, 2);
    scene.plan(&mut |_| {}).unwrap();
}
