//! `Scene::parse_edited` (the Python package's `with_*`): an edit is the same value written in the
//! file, checked and named as the file's field.

use pivot::scene::{DEFAULT_SCENE, Scene, SceneEdit};

fn written(mu: &str, point: &str) -> String {
    DEFAULT_SCENE
        .replace("mu = 100.0", &format!("mu = {mu}"))
        .replace(
            "rotation_point = \"optimal\"",
            &format!("rotation_point = {point}"),
        )
}

#[test]
fn an_edit_plans_as_the_edited_file() {
    let edits = [
        SceneEdit::Mu(1e5),
        SceneEdit::RotationPoint([10.0, -20.0, 0.0]),
    ];
    let edited = Scene::parse_edited(DEFAULT_SCENE, "x.toml", &edits).unwrap();
    let file = Scene::parse(&written("1e5", "[10.0, -20.0, 0.0]"), "x.toml").unwrap();
    let (a, b) = (
        edited.plan(&mut |_| {}).unwrap(),
        file.plan(&mut |_| {}).unwrap(),
    );
    assert_eq!(a.settings.mu, 1e5);
    assert_eq!(a.rotations[0].fuel_used, b.rotations[0].fuel_used);
    assert_eq!(a.rotations[0].rotation_point, b.rotations[0].rotation_point);
}

#[test]
fn the_same_positions_are_the_same_scene() {
    let scene = Scene::default_scene();
    let p: Vec<[f64; 3]> = scene.spacecraft.iter().map(|s| s.position.into()).collect();
    let moved = Scene::parse_edited(DEFAULT_SCENE, &scene.file, &[SceneEdit::Positions(p)]);
    assert_eq!(format!("{:?}", moved.unwrap()), format!("{scene:?}"));
}

#[test]
fn a_bad_edit_names_the_field() {
    let bad = |edit: SceneEdit| {
        Scene::parse_edited(DEFAULT_SCENE, "x.toml", &[edit])
            .unwrap_err()
            .field
    };
    assert_eq!(bad(SceneEdit::Mu(-1.0)), "plan.mu");
    assert_eq!(bad(SceneEdit::Mu(f64::NAN)), "plan.mu");
    let inf = SceneEdit::RotationPoint([f64::INFINITY, 0.0, 0.0]);
    assert_eq!(bad(inf), "plan.rotation_point");
    assert_eq!(
        bad(SceneEdit::Positions(vec![[0.0; 3]; 3])),
        "spacecraft.position"
    );
    let same = SceneEdit::Positions(vec![[1.0, 0.0, 0.0]; 4]);
    assert_eq!(bad(same), "spacecraft[2] (SC2).position");
}
