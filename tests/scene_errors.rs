//! Bad scenes through the real binary: `pivot plan FILE` must exit with status 2, print nothing on
//! stdout and exactly one line on stderr that names the file, the field (and the spacecraft) and
//! what is allowed, and never panic.

mod common;

use std::collections::HashSet;
use std::path::PathBuf;
use std::process::Output;

use common::{check_failure, pivot};

/// A fresh folder for this file's scenes.
fn temp_dir() -> PathBuf {
    common::temp_dir("scene-errors")
}

/// A valid scene; every case below breaks it in one place.
const BASE: &str = common::SMALL_SCENE;

/// `BASE` with `old` (which must occur exactly once) replaced by `new`.
fn edit(old: &str, new: &str) -> String {
    edit_of(BASE, old, new)
}

fn edit_of(text: &str, old: &str, new: &str) -> String {
    assert_eq!(text.matches(old).count(), 1, "{old:?} must occur once");
    text.replacen(old, new, 1)
}

/// `BASE` with a spacecraft field set (added after its `position` line).
fn spacecraft_field(name: &str, line: &str) -> String {
    let (pos, _) = BASE
        .split_once(&format!("name = \"{name}\"\n"))
        .expect("spacecraft");
    let rest = &BASE[pos.len()..];
    let end = rest.find("]\n").expect("position line") + 2;
    format!("{}{}{line}\n{}", pos, &rest[..end], &rest[end..])
}

/// `BASE` with a rotation field replaced.
fn rotation(body: &str) -> String {
    edit(
        "axis = [0.0, 0.0, 1.0]\nangle_deg = 90.0\nduration = 40000.0\n",
        body,
    )
}

fn plan_line(line: &str) -> String {
    format!("{BASE}{line}\n")
}

fn table(header: &str, lines: &str) -> String {
    format!("{BASE}\n[{header}]\n{lines}\n")
}

/// Writes `text` as `label.toml` in a fresh folder and plans it.
fn run_scene(label: &str, text: &str) -> (PathBuf, Output) {
    let path = temp_dir().join(format!("{label}.toml"));
    std::fs::write(&path, text).expect("write scene");
    let out = pivot(&["plan", path.to_str().expect("utf-8 path")]);
    (path, out)
}

fn bad(label: &str, text: &str, contains: &[&str]) -> (String, String, Vec<String>) {
    (
        label.to_string(),
        text.to_string(),
        contains.iter().map(|s| s.to_string()).collect(),
    )
}

/// Every bad scene: (label, text, what the message must contain besides the path).
fn cases() -> Vec<(String, String, Vec<String>)> {
    let sc2 = "name = \"SC2\"\nposition = [0.0, 200.0, 0.0]\nmass = 100.0\n";
    let sc3 = "name = \"SC3\"\nposition = [500.0, -500.0, 0.0]\nmass = 50.0\n";
    let on_z = edit(
        "position = [110.0, 0.0, 0.0]",
        "position = [10.0, 10.0, 0.0]",
    );
    let on_z = edit_of(
        &on_z,
        "position = [0.0, 200.0, 0.0]",
        "position = [10.0, 10.0, 50.0]",
    );
    let on_z = edit_of(
        &on_z,
        "position = [500.0, -500.0, 0.0]",
        "position = [10.0, 10.0, -80.0]",
    );
    let quaternion = |q: &str| rotation(&format!("quaternion = [{q}]\nduration = 40000.0\n"));
    let axis_angle = |a: &str, deg: &str| {
        rotation(&format!(
            "axis = [{a}]\nangle_deg = {deg}\nduration = 40000.0\n"
        ))
    };
    let random = |lines: &str| {
        let no_rot = rotation("");
        let no_rot = edit_of(&no_rot, "[[rotation]]\n", "");
        format!("{no_rot}\n[random_rotations]\n{lines}\n")
    };
    vec![
        // Unknown fields, table by table.
        bad(
            "unknown-top",
            &format!("colour = \"red\"\n{BASE}"),
            &["colour", "unknown field", "`spacecraft`"],
        ),
        bad(
            "unknown-defaults",
            &edit("[defaults]\n", "[defaults]\nwidth = 1.0\n"),
            &["defaults.width", "unknown field", "`max_thrust`"],
        ),
        bad(
            "unknown-spacecraft",
            &spacecraft_field("SC2", "colour = 1"),
            &["spacecraft[2] (SC2).colour", "unknown field", "`burn_rate`"],
        ),
        bad(
            "typo-masss",
            &spacecraft_field("SC3", "masss = 50.0"),
            &["spacecraft[3] (SC3).masss", "`mass`"],
        ),
        bad(
            "unknown-rotation",
            &edit("angle_deg = 90.0\n", "angle_deg = 90.0\nspin = 1\n"),
            &["rotation[1].spin", "unknown field", "`angle_deg`"],
        ),
        bad(
            "unknown-plan",
            &plan_line("solver = \"fast\""),
            &["plan.solver", "unknown field", "`rotation_point`"],
        ),
        bad(
            "unknown-simulation",
            &table("simulation", "dt = 1.0"),
            &["simulation.dt", "unknown field", "`steps`"],
        ),
        bad(
            "unknown-render",
            &table("render", "colour = \"red\""),
            &["render.colour", "unknown field", "`size`"],
        ),
        bad(
            "unknown-random",
            &random("count = 3\nseed = 1\nduration = 40000.0\nspread = 2"),
            &["random_rotations.spread", "unknown field", "`seed`"],
        ),
        // Wrong types.
        bad(
            "mass-string",
            &spacecraft_field("SC1", "mass = \"heavy\""),
            &["spacecraft[1] (SC1).mass", "string", "> 0 (kg)"],
        ),
        bad(
            "mass-bool",
            &spacecraft_field("SC1", "mass = true"),
            &["spacecraft[1] (SC1).mass", "boolean", "> 0 (kg)"],
        ),
        bad(
            "defaults-mass-string",
            &edit("mass = 200.0", "mass = \"200\""),
            &["defaults.mass", "string", "> 0 (kg)"],
        ),
        bad(
            "position-length",
            &edit("position = [110.0, 0.0, 0.0]", "position = [1, 2]"),
            &["spacecraft[1] (SC1).position", "length 2", "[x, y, z]"],
        ),
        bad(
            "position-string",
            &edit("position = [110.0, 0.0, 0.0]", "position = \"origin\""),
            &["spacecraft[1] (SC1).position", "[x, y, z]"],
        ),
        bad(
            "mu-table",
            &edit("mu = 100.0", "mu = { value = 100.0 }"),
            &["plan.mu", "expected a number", ">= 0"],
        ),
        bad(
            "name-integer",
            &edit("name = \"SC2\"", "name = 2"),
            &["spacecraft[2]", "name", "a string"],
        ),
        bad(
            "defaults-array",
            &edit(
                "[defaults]\nmass = 200.0\nmax_thrust = 700e-6\nfuel = 1.0\ngamma = 0.000088673\n",
                "defaults = [1, 2]\n",
            ),
            &["defaults", "a table"],
        ),
        bad(
            "steps-float",
            &table("simulation", "steps = 1.5"),
            &["simulation.steps", "integer"],
        ),
        bad(
            "steps-negative",
            &table("simulation", "steps = -1"),
            &["simulation.steps", "30 to 10000000"],
        ),
        bad(
            "top-view-string",
            &table("render", "top_view = \"yes\""),
            &["render.top_view", "true or false"],
        ),
        // Zero, negative, non-finite.
        bad(
            "mass-negative",
            &edit("mass = 200.0", "mass = -200.0"),
            &["defaults.mass", "-200", "> 0 (kg)"],
        ),
        bad(
            "mass-zero",
            &edit("mass = 100.0", "mass = 0.0"),
            &["spacecraft[2] (SC2).mass", "> 0 (kg)"],
        ),
        bad(
            "max-thrust-negative",
            &spacecraft_field("SC3", "max_thrust = -1e-3"),
            &["spacecraft[3] (SC3).max_thrust", "> 0 (N)"],
        ),
        bad(
            "max-thrust-zero",
            &edit("max_thrust = 700e-6", "max_thrust = 0.0"),
            &["defaults.max_thrust", "> 0 (N)"],
        ),
        bad(
            "duration-negative",
            &edit("duration = 40000.0", "duration = -40000.0"),
            &["rotation[1].duration", "> 0 (s)"],
        ),
        bad(
            "duration-zero",
            &edit("duration = 40000.0", "duration = 0.0"),
            &["rotation[1].duration", "> 0 (s)"],
        ),
        bad(
            "gamma-negative",
            &spacecraft_field("SC2", "gamma = -1e-4"),
            &["spacecraft[2] (SC2).gamma", "> 0 (s/m)"],
        ),
        bad(
            "gamma-zero",
            &edit("gamma = 0.000088673", "gamma = 0.0"),
            &["defaults.gamma", "> 0 (s/m)"],
        ),
        bad(
            "burn-rate-negative",
            &spacecraft_field("SC3", "burn_rate = -2.0"),
            &["spacecraft[3] (SC3).burn_rate", "> 0"],
        ),
        bad(
            "burn-rate-zero",
            &edit("[defaults]\n", "[defaults]\nburn_rate = 0.0\n"),
            &["defaults.burn_rate", "> 0"],
        ),
        bad(
            "fuel-negative",
            &spacecraft_field("SC2", "fuel = -0.5"),
            &["spacecraft[2] (SC2).fuel", ">= 0 (kg)"],
        ),
        bad(
            "position-nan",
            &edit(
                "position = [0.0, 200.0, 0.0]",
                "position = [nan, 200.0, 0.0]",
            ),
            &["spacecraft[2] (SC2).position", "finite"],
        ),
        bad(
            "position-inf",
            &edit("position = [0.0, 200.0, 0.0]", "position = [0.0, inf, 0.0]"),
            &["spacecraft[2] (SC2).position", "finite"],
        ),
        bad(
            "mass-nan",
            &edit("mass = 50.0", "mass = nan"),
            &["spacecraft[3] (SC3).mass", "finite number > 0"],
        ),
        bad(
            "mass-inf",
            &edit("mass = 50.0", "mass = inf"),
            &["spacecraft[3] (SC3).mass", "finite number > 0"],
        ),
        bad(
            "mass-minus-inf",
            &edit("mass = 200.0", "mass = -inf"),
            &["defaults.mass", "finite number > 0"],
        ),
        bad(
            "quaternion-nan",
            &quaternion("0.0, 0.0, nan, 0.7071067811865476"),
            &["rotation[1].quaternion", "finite", "unit quaternion"],
        ),
        bad(
            "quaternion-inf",
            &quaternion("0.0, 0.0, inf, 0.0"),
            &["rotation[1].quaternion", "finite", "unit quaternion"],
        ),
        bad(
            "axis-nan",
            &axis_angle("0.0, nan, 1.0", "90.0"),
            &["rotation[1].axis", "finite"],
        ),
        bad(
            "axis-minus-inf",
            &axis_angle("0.0, 0.0, -inf", "90.0"),
            &["rotation[1].axis", "finite"],
        ),
        bad(
            "mu-nan",
            &edit("mu = 100.0", "mu = nan"),
            &["plan.mu", "finite number >= 0"],
        ),
        bad(
            "mu-inf",
            &edit("mu = 100.0", "mu = +inf"),
            &["plan.mu", "finite number >= 0"],
        ),
        bad(
            "mu-negative",
            &edit("mu = 100.0", "mu = -1.0"),
            &["plan.mu", ">= 0"],
        ),
        // Rotations.
        bad(
            "quaternion-not-unit",
            &quaternion("0.0, 0.0, 0.7, 0.7"),
            &["rotation[1].quaternion", "norm", "unit quaternion"],
        ),
        bad(
            "quaternion-identity",
            &quaternion("0.0, 0.0, 0.0, 1.0"),
            &["rotation[1].quaternion", "identity"],
        ),
        bad(
            "quaternion-minus-identity",
            &quaternion("0.0, 0.0, 0.0, -1.0"),
            &["rotation[1].quaternion", "identity"],
        ),
        bad(
            "quaternion-length",
            &quaternion("0.0, 0.0, 1.0"),
            &["rotation[1].quaternion", "length 3", "[x, y, z, w]"],
        ),
        bad(
            "axis-zero",
            &axis_angle("0.0, 0.0, 0.0", "90.0"),
            &["rotation[1].axis", "zero length"],
        ),
        bad(
            "angle-zero",
            &axis_angle("0.0, 0.0, 1.0", "0.0"),
            &["rotation[1].angle_deg", "(0, 360]"],
        ),
        bad(
            "angle-negative",
            &axis_angle("0.0, 0.0, 1.0", "-90.0"),
            &["rotation[1].angle_deg", "(0, 360]"],
        ),
        bad(
            "angle-over-360",
            &axis_angle("0.0, 0.0, 1.0", "361.0"),
            &["rotation[1].angle_deg", "(0, 360]"],
        ),
        bad(
            "angle-nan",
            &axis_angle("0.0, 0.0, 1.0", "nan"),
            &["rotation[1].angle_deg", "(0, 360]"],
        ),
        bad(
            "quaternion-and-axis",
            &edit(
                "angle_deg = 90.0\n",
                "angle_deg = 90.0\nquaternion = [0.0, 0.0, 0.7071067811865476, 0.7071067811865476]\n",
            ),
            &["rotation[1].quaternion", "axis", "one or the other"],
        ),
        bad(
            "axis-without-angle",
            &rotation("axis = [0.0, 0.0, 1.0]\nduration = 40000.0\n"),
            &["rotation[1].angle_deg", "missing", "(0, 360]"],
        ),
        bad(
            "angle-without-axis",
            &rotation("angle_deg = 90.0\nduration = 40000.0\n"),
            &["rotation[1].axis", "missing", "[x, y, z]"],
        ),
        bad(
            "rotation-empty",
            &rotation("duration = 40000.0\n"),
            &["rotation[1]", "quaternion = [x, y, z, w]", "angle_deg"],
        ),
        bad(
            "duration-missing",
            &rotation("axis = [0.0, 0.0, 1.0]\nangle_deg = 90.0\n"),
            &["rotation[1].duration", "missing", "> 0"],
        ),
        bad(
            "no-rotation",
            &edit_of(&rotation(""), "[[rotation]]\n", ""),
            &["rotation", "at least one [[rotation]]"],
        ),
        // The formation.
        bad(
            "no-spacecraft",
            &edit(
                &format!(
                    "[[spacecraft]]\nname = \"SC1\"\nposition = [110.0, 0.0, 0.0]\n\n[[spacecraft]]\n{sc2}\n[[spacecraft]]\n{sc3}"
                ),
                "",
            ),
            &["spacecraft", "0 given", "at least two"],
        ),
        bad(
            "one-spacecraft",
            &edit(&format!("[[spacecraft]]\n{sc2}\n[[spacecraft]]\n{sc3}"), ""),
            &["spacecraft", "1 given", "at least two"],
        ),
        bad(
            "same-position",
            &edit(
                "position = [500.0, -500.0, 0.0]",
                "position = [110.0, 0.0, 0.0]",
            ),
            &[
                "spacecraft[3] (SC3).position",
                "spacecraft[1] (SC1)",
                "one position",
            ],
        ),
        bad(
            "duplicate-name",
            &edit("name = \"SC2\"", "name = \"SC1\""),
            &["spacecraft[2] (SC1).name", "spacecraft[1]", "unique"],
        ),
        bad(
            "name-empty",
            &edit("name = \"SC2\"", "name = \"  \""),
            &["spacecraft[2].name", "empty"],
        ),
        bad(
            "name-newline",
            &edit("name = \"SC2\"", "name = \"S\\nC2\""),
            &["spacecraft[2] (S\\nC2).name", "control character"],
        ),
        bad(
            "position-missing",
            &edit("position = [0.0, 200.0, 0.0]\n", ""),
            &["spacecraft[2] (SC2).position", "missing", "[x, y, z]"],
        ),
        bad(
            "mass-missing",
            &edit("mass = 200.0\n", ""),
            &["spacecraft[1] (SC1).mass", "missing", "[defaults]"],
        ),
        bad(
            "defaults-position",
            &edit("[defaults]\n", "[defaults]\nposition = [1.0, 2.0, 3.0]\n"),
            &["defaults.position", "[[spacecraft]]"],
        ),
        bad(
            "all-on-axis",
            &on_z,
            &[
                "rotation[1].axis",
                "one line along this axis",
                "not parallel",
            ],
        ),
        bad(
            "fixed-point-on-axis",
            &format!("{}rotation_point = [10.0, 10.0, 3.0]\n", on_z),
            &[
                "plan.rotation_point",
                "axis of rotation[1]",
                "off the spacecraft's line",
            ],
        ),
        bad(
            "line-after-first-rotation",
            &{
                let line = edit(
                    "position = [0.0, 200.0, 0.0]",
                    "position = [200.0, 0.0, 0.0]",
                );
                let line = edit_of(
                    &line,
                    "position = [500.0, -500.0, 0.0]",
                    "position = [500.0, 0.0, 0.0]",
                );
                let line = edit_of(&line, "axis = [0.0, 0.0, 1.0]", "axis = [0.0, 1.0, 0.0]");
                edit_of(
                    &line,
                    "[plan]",
                    "[[rotation]]\naxis = [0.0, 0.0, 1.0]\nangle_deg = 45.0\nduration = 40000.0\n\n[plan]",
                )
            },
            &[
                "rotation[2].axis",
                "one line along this axis",
                "rotations before it",
            ],
        ),
        // [plan].
        bad(
            "model-bad",
            &edit("model = \"jgcd\"", "model = \"jgdc\""),
            &["plan.model", "\"jgdc\"", "\"acc-fixed\""],
        ),
        bad(
            "model-integer",
            &edit("model = \"jgcd\"", "model = 3"),
            &["plan.model", "integer", "\"acc-dynamic\""],
        ),
        bad(
            "model-newline",
            &edit("model = \"jgcd\"", "model = \"jg\\ncd\""),
            &["plan.model", "\"jg\\ncd\"", "\"jgcd\""],
        ),
        bad(
            "cost-bad",
            &plan_line("cost = \"entropyy\""),
            &["plan.cost", "\"entropy\"", "\"pairwise\""],
        ),
        bad(
            "search-bad",
            &plan_line("search = \"everywhere\""),
            &["plan.search", "\"auto\"", "\"global\""],
        ),
        bad(
            "rotation-point-word",
            &plan_line("rotation_point = \"best\""),
            &["plan.rotation_point", "\"optimal\"", "[x, y, z]"],
        ),
        bad(
            "rotation-point-number",
            &plan_line("rotation_point = 5"),
            &["plan.rotation_point", "\"optimal\"", "[x, y, z]"],
        ),
        bad(
            "rotation-point-length",
            &plan_line("rotation_point = [1.0, 2.0]"),
            &["plan.rotation_point", "length 2", "[x, y, z]"],
        ),
        bad(
            "rotation-point-nan",
            &plan_line("rotation_point = [nan, 0.0, 0.0]"),
            &["plan.rotation_point", "finite"],
        ),
        bad(
            "lambda-with-jgcd",
            &plan_line("lambda = 1.0"),
            &["plan.lambda", "only by model = \"acc-fixed\"", "remove it"],
        ),
        bad(
            "point-kp-with-jgcd",
            &plan_line("point_kp = 1e-6"),
            &["plan.point_kp", "only by model = \"acc-dynamic\""],
        ),
        bad(
            "lambda-negative",
            &format!(
                "{}lambda = -1.0\n",
                edit("model = \"jgcd\"", "model = \"acc-fixed\"")
            ),
            &["plan.lambda", "> 0 (kg/s)"],
        ),
        bad(
            "final-time-unknown-word",
            &format!(
                "{}final_time = \"free\"\n",
                edit("model = \"jgcd\"", "model = \"acc-fixed\"")
            ),
            &["plan.final_time", "\"trade-off\"", "\"duration\""],
        ),
        bad(
            "final-time-with-jgcd",
            &plan_line("final_time = \"duration\""),
            &["plan.final_time", "only by model = \"acc-fixed\""],
        ),
        bad(
            "final-time-duration-with-lambda",
            &format!(
                "{}final_time = \"duration\"\nlambda = 2.0\n",
                edit("model = \"jgcd\"", "model = \"acc-fixed\"")
            ),
            &["plan.lambda", "final_time = \"duration\""],
        ),
        bad(
            "random-spacecraft-count-zero",
            &table(
                "random_spacecraft",
                "count = 0\nseed = 1\nextent = [10.0, 10.0, 0.0]",
            ),
            &["random_spacecraft.count", "allowed: 1 to"],
        ),
        bad(
            "random-spacecraft-negative-extent",
            &table(
                "random_spacecraft",
                "count = 5\nseed = 1\nextent = [10.0, -1.0, 0.0]",
            ),
            &["random_spacecraft.extent", ">= 0 m"],
        ),
        bad(
            "random-spacecraft-name-taken",
            &edit_of(
                &table("random_spacecraft", "count = 5\nseed = 1\nextent = [10.0, 10.0, 0.0]"),
                "name = \"SC2\"",
                "name = \"S00002\"",
            ),
            &["spacecraft[5] (S00002).name", "spacecraft[2]", "unique"],
        ),
        bad(
            "random-spacecraft-outside-coordinates",
            &table(
                "random_spacecraft",
                "count = 5\nseed = 1\nextent = [10.0, 10.0, 1e3]\ncentre = [0.0, 0.0, 1e9]",
            ),
            &[").position", "(S0000", "every coordinate"],
        ),
        bad(
            "point-kd-negative",
            &format!(
                "{}point_kd = -1.0\n",
                edit("model = \"jgcd\"", "model = \"acc-dynamic\"")
            ),
            &["plan.point_kd", ">= 0"],
        ),
        // Planning failures.
        bad(
            "duration-below-tf-min",
            &edit("duration = 40000.0", "duration = 1000.0"),
            &["rotation[1].duration", "below t_f,min = ", " s"],
        ),
        bad(
            "fuel-too-little-fixed-point",
            &format!(
                "{}rotation_point = [200.0, -100.0, 0.0]\n",
                spacecraft_field("SC3", "fuel = 1e-9")
            ),
            &[
                "spacecraft[3] (SC3).fuel",
                "needs",
                "at the given rotation point",
            ],
        ),
        bad(
            "fuel-zero-everywhere",
            &edit("fuel = 1.0", "fuel = 0.0"),
            &["fuel", "needs", "best rotation point"],
        ),
        // Random rotations.
        bad(
            "random-count-zero",
            &random("count = 0\nseed = 1\nduration = 40000.0"),
            &["random_rotations.count", "1..=10000"],
        ),
        bad(
            "random-angles-reversed",
            &random("count = 3\nseed = 1\nduration = 40000.0\nangle_deg = [100.0, 10.0]"),
            &["random_rotations.angle_deg", "0 < min <= max <= 360"],
        ),
        bad(
            "random-angle-zero",
            &random("count = 3\nseed = 1\nduration = 40000.0\nangle_deg = [0.0, 10.0]"),
            &["random_rotations.angle_deg", "0 < min <= max <= 360"],
        ),
        bad(
            "random-angle-over-360",
            &random("count = 3\nseed = 1\nduration = 40000.0\nangle_deg = [10.0, 400.0]"),
            &["random_rotations.angle_deg", "0 < min <= max <= 360"],
        ),
        bad(
            "random-angle-length",
            &random("count = 3\nseed = 1\nduration = 40000.0\nangle_deg = [10.0]"),
            &["random_rotations.angle_deg", "length 1", "[min, max]"],
        ),
        bad(
            "random-seed-negative",
            &random("count = 3\nseed = -1\nduration = 40000.0"),
            &["random_rotations.seed", "non-negative integer"],
        ),
        bad(
            "random-seed-missing",
            &random("count = 3\nduration = 40000.0"),
            &["random_rotations.seed", "missing"],
        ),
        bad(
            "random-duration-zero",
            &random("count = 3\nseed = 1\nduration = 0.0"),
            &["random_rotations.duration", "> 0"],
        ),
        // [simulation] and [render].
        bad(
            "steps-too-few",
            &table("simulation", "steps = 10"),
            &["simulation.steps", "30 to 10000000"],
        ),
        bad(
            "steps-too-many",
            &table("simulation", "steps = 100000000"),
            &["simulation.steps", "30 to 10000000"],
        ),
        bad(
            "sample-every-zero",
            &table("simulation", "sample_every = 0"),
            &["simulation.sample_every", "1 to steps"],
        ),
        bad(
            "sample-every-over-steps",
            &table("simulation", "steps = 100\nsample_every = 101"),
            &["simulation.sample_every", "1 to steps (100)"],
        ),
        bad(
            "tracking-kp-negative",
            &table("simulation", "tracking_kp = -1.0"),
            &["simulation.tracking_kp", ">= 0"],
        ),
        bad(
            "render-size-small",
            &table("render", "size = [1, 100]"),
            &["render.size", "16 to 8192"],
        ),
        bad(
            "render-size-large",
            &table("render", "size = [100, 100000]"),
            &["render.size", "16 to 8192"],
        ),
        bad(
            "render-size-length",
            &table("render", "size = [100]"),
            &["render.size", "length 1", "[width, height]"],
        ),
        bad(
            "render-size-negative",
            &table("render", "size = [-1, 100]"),
            &["render.size", "16 to 8192"],
        ),
        bad(
            "render-fov",
            &table("render", "fov_deg = 0.5"),
            &["render.fov_deg", "is 0.5; allowed: 1 to 150 degrees"],
        ),
        bad(
            "render-fov-too-wide",
            &table("render", "fov_deg = 160.0"),
            &["render.fov_deg", "is 160.0; allowed: 1 to 150 degrees"],
        ),
        bad(
            "render-elevation",
            &table("render", "elevation_deg = 100.0"),
            &["render.elevation_deg", "-90 to 90"],
        ),
        // Not a scene at all.
        bad(
            "not-toml",
            "this is not toml\n",
            &["not valid TOML", "line 1"],
        ),
        bad(
            "unclosed-table",
            &format!("{BASE}\n[[[plan\n"),
            &["not valid TOML", "line "],
        ),
        bad(
            "duplicate-key",
            &edit(
                "position = [0.0, 200.0, 0.0]",
                "position = [0.0, 200.0, 0.0]\nposition = [1.0, 2.0, 3.0]",
            ),
            &["spacecraft[2].position", "duplicate key", "line 16"],
        ),
        bad(
            "key-with-newline",
            &format!("{BASE}\"a\\nb\" = 1\n"),
            &["plan.a\\nb", "unknown field"],
        ),
        bad("empty-file", "", &["spacecraft", "0 given"]),
    ]
    .into_iter()
    .chain(montecarlo_cases())
    .collect()
}

/// Bad `[dispersions]` and `[environment]` tables.
fn montecarlo_cases() -> Vec<(String, String, Vec<String>)> {
    let d = |line: &str| table("dispersions", line);
    let e = |lines: &str| table("environment", lines);
    let mut cases = vec![
        bad(
            "mc-runs-0",
            &d("runs = 0"),
            &["dispersions.runs", "1 to 100000000"],
        ),
        bad(
            "mc-runs-huge",
            &d("runs = 1000000000"),
            &["dispersions.runs", "1 to 100000000"],
        ),
        bad("mc-runs-negative", &d("runs = -3"), &["dispersions.runs"]),
        bad(
            "mc-seed-text",
            &d("seed = \"one\""),
            &["dispersions.seed", "integer"],
        ),
        bad(
            "mc-distribution",
            &d("distribution = \"cauchy\""),
            &["dispersions.distribution", "\"normal\", \"uniform\""],
        ),
        bad(
            "mc-unknown-field",
            &d("thrust_bias = 0.1"),
            &["dispersions", "thrust_bias"],
        ),
        bad(
            "mc-dynamics",
            &e("dynamics = \"kepler\""),
            &["environment.dynamics", "\"free\", \"hill\""],
        ),
        bad(
            "mc-hill-without-orbit",
            &e("dynamics = \"hill\""),
            &["environment.mean_motion", "orbit_radius"],
        ),
        bad(
            "mc-mean-motion-negative",
            &e("dynamics = \"hill\"\nmean_motion = -1e-3"),
            &["environment.mean_motion", "0 to 0.01 rad/s"],
        ),
        bad(
            "mc-mean-motion-huge",
            &e("dynamics = \"hill\"\nmean_motion = 1.0"),
            &["environment.mean_motion", "0 to 0.01 rad/s"],
        ),
        bad(
            "mc-orbit-inside-earth",
            &e("dynamics = \"hill\"\norbit_radius = 1000.0"),
            &["environment.orbit_radius", "6378137 to 10000000000"],
        ),
        bad(
            "mc-both-orbit-fields",
            &e("dynamics = \"hill\"\nmean_motion = 1e-3\norbit_radius = 7e6"),
            &["environment.orbit_radius", "not both"],
        ),
        bad(
            "mc-free-with-mean-motion",
            &e("mean_motion = 1e-3"),
            &["environment.mean_motion", "hill"],
        ),
        bad(
            "mc-mean-motion-text",
            &e("dynamics = \"hill\"\nmean_motion = \"fast\""),
            &["environment.mean_motion", "rad/s"],
        ),
    ];
    for (field, bad_value, allowed) in [
        ("thrust_scale", "0.5", "0 to 0.2"),
        ("mass", "-0.01", "0 to 0.2"),
        ("fuel", "nan", "0 to 0.2"),
        ("burn_rate", "inf", "0 to 0.2"),
        ("thrust_misalignment_deg", "45.0", "0 to 10 degrees"),
        ("position_noise", "-1.0", "0 to 1000 m"),
        ("initial_position", "1e9", "0 to 1000 m"),
        ("velocity_noise", "2.0", "0 to 1 m/s"),
        ("initial_velocity", "-1e-5", "0 to 1 m/s"),
        ("fuel", "\"lots\"", "0 to 0.2"),
    ] {
        let label = format!("mc-{field}-{}", cases.len());
        let at = format!("dispersions.{field}");
        cases.push(bad(
            &label,
            &d(&format!("{field} = {bad_value}")),
            &[&at, allowed],
        ));
    }
    cases
}

#[test]
fn the_base_scene_plans() {
    let (_, out) = run_scene("base", BASE);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn every_bad_scene_exits_2_with_one_line_naming_file_field_and_what_is_allowed() {
    let cases = cases();
    let distinct: HashSet<&String> = cases.iter().map(|(_, t, _)| t).collect();
    let labels: HashSet<&String> = cases.iter().map(|(l, _, _)| l).collect();
    assert_eq!(labels.len(), cases.len(), "labels must be unique");
    assert!(
        distinct.len() >= 35,
        "only {} distinct inputs",
        distinct.len()
    );
    let mut failures = Vec::new();
    for (label, text, contains) in &cases {
        let (path, out) = run_scene(label, text);
        let contains: Vec<&str> = contains.iter().map(String::as_str).collect();
        if let Err(e) = check_failure(label, &path, &out, &contains) {
            failures.push(e);
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} bad scenes were not reported as required:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

#[test]
fn a_missing_file_a_directory_and_a_binary_file_are_reported() {
    let dir = temp_dir();
    let missing = dir.join("no-such-scene.toml");
    let binary = dir.join("binary.toml");
    std::fs::write(&binary, [0xff_u8, 0xfe, 0x00, 0x80, b'\n']).unwrap();
    for (path, contains) in [
        (missing.as_path(), "cannot be read"),
        (dir.as_path(), "cannot be read"),
        (binary.as_path(), "UTF-8"),
    ] {
        let out = pivot(&["plan", path.to_str().unwrap()]);
        check_failure("file", path, &out, &[contains, "(file)", "TOML"]).unwrap();
    }
}

/// The number after `t_f,min = ` in a message.
fn tf_min_in(message: &str) -> f64 {
    let rest = message
        .split("t_f,min = ")
        .nth(1)
        .unwrap_or_else(|| panic!("no t_f,min in {message:?}"));
    rest.split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap_or_else(|_| panic!("no number after t_f,min in {message:?}"))
}

fn plan_json(label: &str, text: &str) -> serde_json::Value {
    let path = temp_dir().join(format!("{label}.toml"));
    std::fs::write(&path, text).unwrap();
    let out = pivot(&["plan", "--json", path.to_str().unwrap()]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{label}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("plan --json is JSON")
}

#[test]
fn a_duration_below_tf_min_names_duration_and_states_tf_min_at_a_fixed_point() {
    let fixed = plan_line("rotation_point = [100.0, -50.0, 0.0]");
    let valid = edit_of(&fixed, "duration = 40000.0", "duration = 1000000.0");
    let tf_min = plan_json("tf-min-valid", &valid)["tf_min"]
        .as_f64()
        .unwrap();
    assert!(tf_min > 1000.0 && tf_min < 1e6, "tf_min = {tf_min}");
    let short = edit_of(
        &fixed,
        "duration = 40000.0",
        &format!("duration = {}", 0.95 * tf_min),
    );
    let (path, out) = run_scene("tf-min-short", &short);
    let line = check_failure(
        "tf-min-short",
        &path,
        &out,
        &[
            "rotation[1].duration",
            "t_f,min",
            " s",
            "at the given rotation point",
        ],
    )
    .unwrap();
    let stated = tf_min_in(&line);
    assert!(
        ((stated - tf_min) / tf_min).abs() < 1e-9,
        "message states {stated} s, the plan's tf_min is {tf_min} s: {line}"
    );
    // Just above it plans.
    let enough = edit_of(
        &fixed,
        "duration = 40000.0",
        &format!("duration = {}", tf_min * (1.0 + 1e-9)),
    );
    let (_, out) = run_scene("tf-min-enough", &enough);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_duration_below_tf_min_with_an_optimal_point_states_the_least_tf_min() {
    let valid = edit("duration = 40000.0", "duration = 1000000.0");
    let at_optimum = plan_json("tf-min-opt-valid", &valid)["tf_min"]
        .as_f64()
        .unwrap();
    let (path, out) = run_scene(
        "tf-min-opt-short",
        &edit("duration = 40000.0", "duration = 1000.0"),
    );
    let line = check_failure(
        "tf-min-opt-short",
        &path,
        &out,
        &["rotation[1].duration", "t_f,min"],
    )
    .unwrap();
    let least = tf_min_in(&line);
    assert!(
        least > 1000.0 && least <= at_optimum * (1.0 + 1e-12),
        "least t_f,min {least} s, at the optimum of a long rotation {at_optimum} s"
    );
    // The stated least t_f,min is the boundary: just above it plans, just below it does not.
    let (_, above) = run_scene(
        "tf-min-opt-above",
        &edit(
            "duration = 40000.0",
            &format!("duration = {}", least * (1.0 + 1e-6)),
        ),
    );
    assert_eq!(
        above.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&above.stderr)
    );
    let (path, below) = run_scene(
        "tf-min-opt-below",
        &edit(
            "duration = 40000.0",
            &format!("duration = {}", least * (1.0 - 1e-6)),
        ),
    );
    let line = check_failure("tf-min-opt-below", &path, &below, &["rotation[1].duration"]).unwrap();
    assert!((tf_min_in(&line) / least - 1.0).abs() < 1e-9, "{line}");
}

#[test]
fn simulate_with_an_unwritable_output_fails_naming_the_path_and_leaves_no_file() {
    let dir = temp_dir();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, BASE).unwrap();
    let missing_folder = dir.join("no-such-folder").join("out.csv");
    let targets = [
        ("--csv", PathBuf::from("/proc/pivot-x.csv")),
        ("--json", PathBuf::from("/proc/pivot-x.json")),
        ("--csv", missing_folder.clone()),
        ("--json", dir.join("no-such-folder").join("out.json")),
    ];
    for (flag, target) in &targets {
        let out = pivot(&[
            "simulate",
            scene.to_str().unwrap(),
            flag,
            target.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success(),
            "{flag} {}: succeeded",
            target.display()
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(
            stderr.starts_with("error: ") && stderr.contains(&target.display().to_string()),
            "{flag} {}: {stderr:?}",
            target.display()
        );
        assert!(stderr.contains("cannot write"), "{stderr:?}");
        assert!(!target.exists(), "{} was created", target.display());
        assert!(
            out.stdout.is_empty(),
            "stdout: {:?}",
            String::from_utf8_lossy(&out.stdout)
        );
    }
    // Nothing was left beside the scene (no temporary or probe files).
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, vec![std::ffi::OsString::from("scene.toml")]);
}

#[test]
fn simulate_with_a_bad_scene_exits_2_and_writes_nothing() {
    let dir = temp_dir();
    let scene = dir.join("bad.toml");
    std::fs::write(&scene, edit("mass = 200.0", "mass = -1.0")).unwrap();
    let csv = dir.join("out.csv");
    let out = pivot(&[
        "simulate",
        scene.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    check_failure("simulate-bad", &scene, &out, &["defaults.mass", "> 0"]).unwrap();
    assert!(!csv.exists());
}

/// `BASE` without its rotation, with a `[campaign]` table of `lines`.
fn campaign(lines: &str) -> String {
    let without = edit(
        "[[rotation]]\naxis = [0.0, 0.0, 1.0]\nangle_deg = 90.0\nduration = 40000.0\n",
        "",
    );
    format!("{without}\n[campaign]\n{lines}\n")
}

const CAMPAIGN: &str = "boresight = [0.0, 0.0, 1.0]\ntargets = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.2]]\nslew_duration = 40000.0";

/// `CAMPAIGN` with `old` replaced by `new` (or a line added when `old` is empty).
fn campaign_edit(old: &str, new: &str) -> String {
    if old.is_empty() {
        campaign(&format!("{CAMPAIGN}\n{new}"))
    } else {
        campaign(&edit_of(CAMPAIGN, old, new))
    }
}

fn campaign_cases() -> Vec<(String, String, Vec<String>)> {
    let slew = "slew_duration = 40000.0";
    let targets = "targets = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.2]]";
    vec![
        bad(
            "campaign-and-rotation",
            &format!("{BASE}\n[campaign]\n{CAMPAIGN}\n"),
            &["campaign", "never both"],
        ),
        bad(
            "campaign-boresight-zero",
            &campaign_edit("boresight = [0.0, 0.0, 1.0]", "boresight = [0.0, 0.0, 0.0]"),
            &["campaign.boresight", "non-zero"],
        ),
        bad(
            "campaign-boresight-nan",
            &campaign_edit("boresight = [0.0, 0.0, 1.0]", "boresight = [0.0, nan, 1.0]"),
            &["campaign.boresight", "finite"],
        ),
        bad(
            "campaign-boresight-short",
            &campaign_edit("boresight = [0.0, 0.0, 1.0]", "boresight = [0.0, 1.0]"),
            &["campaign.boresight"],
        ),
        bad(
            "campaign-boresight-missing",
            &campaign_edit("boresight = [0.0, 0.0, 1.0]\n", ""),
            &["campaign", "boresight"],
        ),
        bad(
            "campaign-target-zero",
            &campaign_edit(targets, "targets = [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]"),
            &["campaign.targets[2]", "non-zero"],
        ),
        bad(
            "campaign-target-inf",
            &campaign_edit(targets, "targets = [[inf, 0.0, 0.0]]"),
            &["campaign.targets[1]", "finite"],
        ),
        bad(
            "campaign-targets-type",
            &campaign_edit(targets, "targets = \"stars\""),
            &["campaign.targets"],
        ),
        bad(
            "campaign-no-targets",
            &campaign_edit(targets, ""),
            &["campaign.targets", "none given"],
        ),
        bad(
            "campaign-random-count-0",
            &campaign_edit("", "random_targets = { count = 0, seed = 7 }"),
            &["campaign.random_targets.count", "allowed: 1 to 10000"],
        ),
        bad(
            "campaign-random-count-big",
            &campaign_edit("", "random_targets = { count = 100000000, seed = 7 }"),
            &["campaign.random_targets.count", "allowed: 1 to 10000"],
        ),
        bad(
            "campaign-random-seed",
            &campaign_edit("", "random_targets = { count = 3, seed = -1 }"),
            &["campaign.random_targets"],
        ),
        bad(
            "campaign-random-unknown",
            &campaign_edit("", "random_targets = { count = 3, seed = 1, spread = 2 }"),
            &["campaign.random_targets", "spread"],
        ),
        bad(
            "campaign-slew-zero",
            &campaign_edit(slew, "slew_duration = 0.0"),
            &["campaign.slew_duration", "> 0"],
        ),
        bad(
            "campaign-slew-missing",
            &campaign_edit("\nslew_duration = 40000.0", ""),
            &["campaign", "slew_duration"],
        ),
        bad(
            "campaign-slew-too-short",
            &campaign_edit(slew, "slew_duration = 100.0"),
            &["campaign.slew_duration", "t_f,min"],
        ),
        bad(
            "campaign-reserve-negative",
            &campaign_edit("", "reserve = -0.1"),
            &["campaign.reserve", ">= 0"],
        ),
        bad(
            "campaign-reserve-above-fuel",
            &campaign_edit("", "reserve = 1.0"),
            &["campaign.reserve", "below every spacecraft's fuel"],
        ),
        bad(
            "campaign-repeat-type",
            &campaign_edit("", "repeat = \"yes\""),
            &["campaign.repeat"],
        ),
        bad(
            "campaign-order-unknown",
            &campaign_edit("", "order = \"random\""),
            &["campaign.order", "given"],
        ),
        bad(
            "campaign-roll-unknown",
            &campaign_edit("", "roll = \"free\""),
            &["campaign.roll", "minimal"],
        ),
        bad(
            "campaign-strategy-unknown",
            &campaign_edit("", "strategies = [\"best\"]"),
            &["campaign.strategies", "equalised"],
        ),
        bad(
            "campaign-strategy-dynamic",
            &campaign_edit("", "strategies = [\"dynamic\"]"),
            &["campaign.strategies", "dynamic", "not available"],
        ),
        bad(
            "campaign-strategy-twice",
            &campaign_edit("", "strategies = [\"centroid\", \"centroid\"]"),
            &["campaign.strategies", "twice"],
        ),
        bad(
            "campaign-strategy-none",
            &campaign_edit("", "strategies = []"),
            &["campaign.strategies", "empty"],
        ),
        bad(
            "campaign-unknown-field",
            &campaign_edit("", "stars = 3"),
            &["campaign", "stars"],
        ),
        bad(
            "campaign-dynamic-model",
            &campaign(CAMPAIGN).replace("model = \"jgcd\"", "model = \"acc-dynamic\""),
            &["plan.model", "campaign"],
        ),
    ]
}

#[test]
fn every_bad_campaign_field_exits_2_with_one_line_naming_file_and_field() {
    let (_, out) = run_scene("campaign-base", &campaign(CAMPAIGN));
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut failures = Vec::new();
    for (label, text, contains) in &campaign_cases() {
        let (path, out) = run_scene(label, text);
        let contains: Vec<&str> = contains.iter().map(String::as_str).collect();
        if let Err(e) = check_failure(label, &path, &out, &contains) {
            failures.push(e);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Finite numbers outside the ranges in which pivot computes correctly (src/limits.rs,
/// docs/reliability.md): each names its field and the range, as one line with status 2.
fn extreme_cases() -> Vec<(String, String, Vec<String>)> {
    let sc1 = |line: &str| spacecraft_field("SC1", line);
    let far = edit(
        "position = [500.0, -500.0, 0.0]",
        "position = [5e9, -500.0, 0.0]",
    );
    let tiny_far = edit_of(
        &edit_of(
            &edit("position = [110.0, 0.0, 0.0]", "position = [1e8, 0.0, 0.0]"),
            "position = [0.0, 200.0, 0.0]",
            "position = [1e8, 1e-3, 0.0]",
        ),
        "position = [500.0, -500.0, 0.0]",
        "position = [1e8, 0.0, 1e-3]",
    );
    let duration = |d: &str| edit("duration = 40000.0", &format!("duration = {d}"));
    let micro = edit_of(
        &edit_of(
            &edit(
                "position = [110.0, 0.0, 0.0]",
                "position = [1e-5, 0.0, 0.0]",
            ),
            "position = [0.0, 200.0, 0.0]",
            "position = [0.0, 2e-5, 0.0]",
        ),
        "position = [500.0, -500.0, 0.0]",
        "position = [5e-5, -5e-5, 0.0]",
    );
    vec![
        bad(
            "duration-1e300",
            &duration("1e300"),
            &["rotation[1].duration", "0.001 to 1000000000 s"],
        ),
        bad(
            "duration-1e-9",
            &duration("1e-9"),
            &["rotation[1].duration", "0.001 to"],
        ),
        bad(
            "mass-huge",
            &sc1("mass = 1e200"),
            &["spacecraft[1] (SC1).mass", "0.001 to 1000000000 kg"],
        ),
        bad(
            "mass-tiny",
            &sc1("mass = 1e-200"),
            &["spacecraft[1] (SC1).mass", "allowed: 0.001 to"],
        ),
        bad(
            "defaults-mass-huge",
            &edit("mass = 200.0", "mass = 1e300"),
            &["defaults.mass", "kg"],
        ),
        bad(
            "thrust-huge",
            &sc1("max_thrust = 1e100"),
            &["spacecraft[1] (SC1).max_thrust", "0.000000001 to 1000000 N"],
        ),
        bad(
            "thrust-subnormal",
            &sc1("max_thrust = 5e-324"),
            &["spacecraft[1] (SC1).max_thrust", "allowed:"],
        ),
        bad(
            "fuel-huge",
            &sc1("fuel = 1e308"),
            &["spacecraft[1] (SC1).fuel", "0 to 1000000000 kg"],
        ),
        bad(
            "gamma-huge",
            &sc1("gamma = 1e30"),
            &["spacecraft[1] (SC1).gamma", "s/m"],
        ),
        bad(
            "gamma-tiny",
            &sc1("gamma = 1e-30"),
            &["spacecraft[1] (SC1).gamma", "allowed:"],
        ),
        bad(
            "burn-rate-huge",
            &sc1("burn_rate = 1e12"),
            &[
                "spacecraft[1] (SC1).burn_rate",
                "allowed: 0.000001 to 1000000",
            ],
        ),
        bad(
            "position-far",
            &far,
            &[
                "spacecraft[3] (SC3).position",
                "-1000000000 to 1000000000 m",
            ],
        ),
        bad(
            "formation-tiny-far",
            &tiny_far,
            &[
                "spacecraft",
                "1e-3 m across at 1e8 m",
                "allowed: a size of at least 0.001 m and 1e-6 of its largest coordinate",
            ],
        ),
        bad(
            "formation-micrometres",
            &micro,
            &["spacecraft", "across", "at least 0.001 m"],
        ),
        bad(
            "mu-huge",
            &plan_line("mu = 1e20").replace("mu = 100.0\n", ""),
            &["plan.mu", "0 to 1000000000000"],
        ),
        bad(
            "point-far",
            &plan_line("rotation_point = [1e12, 0.0, 0.0]"),
            &["plan.rotation_point", "every coordinate"],
        ),
        bad(
            "tracking-kp-huge",
            &table("simulation", "tracking_kp = 1e30"),
            &["simulation.tracking_kp", "0 to 1000000 1/s^2"],
        ),
        bad(
            "tracking-kd-huge",
            &table("simulation", "tracking_kd = 1e30"),
            &["simulation.tracking_kd", "1/s"],
        ),
    ]
}

#[test]
fn every_extreme_number_exits_2_with_one_line_naming_the_field_and_its_range() {
    let mut failures = Vec::new();
    let cases = extreme_cases();
    for (label, text, contains) in &cases {
        let (path, out) = run_scene(label, text);
        let contains: Vec<&str> = contains.iter().map(String::as_str).collect();
        if let Err(e) = check_failure(label, &path, &out, &contains) {
            failures.push(e);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// One spacecraft far away (at the edge of the coordinates' range) must not make two others 228 m
/// apart "one position": the check compares their real distance with their own scale. Two
/// spacecraft that f64 cannot tell apart are still refused, with their real distance.
#[test]
fn the_coincidence_check_is_true_at_every_scale() {
    let text = edit(
        "position = [500.0, -500.0, 0.0]",
        "position = [1e9, -500.0, 0.0]",
    );
    let text = edit_of(
        &text,
        "position = [0.0, 200.0, 0.0]",
        "position = [110.0, 228.0, 0.0]",
    );
    let (_, out) = run_scene("far-one", &text);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("one position"), "{err}");
    let same = edit(
        "position = [0.0, 200.0, 0.0]",
        "position = [110.00000000000001, 0.0, 0.0]",
    );
    let (path, out) = run_scene("indistinguishable", &same);
    let e = check_failure(
        "indistinguishable",
        &path,
        &out,
        &[
            "spacecraft[2] (SC2).position",
            "m from the position of spacecraft[1] (SC1)",
            "one position",
        ],
    );
    assert!(e.is_ok(), "{e:?}");
}
