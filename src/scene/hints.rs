//! What a field accepts, named from its path, for the messages of type errors (docs/scenes.md).

use crate::limits::{
    ECCENTRICITY, ELEVATION_DEG, FOV_DEG, FPS, FRAMES, IMAGE_SIZE, MEAN_MOTION, ORBIT_RADIUS,
    ROTATIONS, SEMI_MAJOR_AXIS, TRUE_ANOMALY_DEG,
};
use crate::sim::model::{Cost, Model, Search, quoted};
use crate::sim::orbit::{DynamicsKind, Hold};

/// serde's type names in words.
pub(crate) fn serde_wording(message: &str) -> String {
    message
        .replace("expected f64", "expected a number")
        .replace("expected usize", "expected a non-negative integer")
        .replace("expected u64", "expected a non-negative integer")
        .replace("expected u32", "expected a non-negative integer")
        .replace(
            "invalid type: sequence, expected struct",
            "invalid type: an array, expected a table",
        )
}

/// What a field accepts, for type errors, from its path (see docs/scenes.md).
pub(crate) fn allowed_hint(field: &str) -> Option<String> {
    if let Some(hint) = montecarlo_hint(field) {
        return Some(hint.to_string());
    }
    if let Some(hint) = environment_hint(field) {
        return Some(hint);
    }
    let leaf = field.rsplit('.').next().unwrap_or(field);
    let leaf = leaf.split('[').next().unwrap_or(leaf);
    let ranged = match leaf {
        "count" => format!("an integer from {ROTATIONS}"),
        "model" => one_of(Model::NAMES),
        "cost" => one_of(Cost::NAMES),
        "search" => one_of(Search::NAMES),
        "elevation_deg" => format!("a number from {ELEVATION_DEG}"),
        "fov_deg" => format!("a number from {FOV_DEG}"),
        "size" => format!(
            "[width, height]: integers from {} to {} (pixels)",
            IMAGE_SIZE.min.0, IMAGE_SIZE.max.0
        ),
        "fps" => format!("a number in {FPS}"),
        "frames" => format!("an integer from {FRAMES}"),
        _ => return fixed_hint(field, leaf).map(str::to_string),
    };
    Some(ranged)
}

/// `"a", "b" or "c"`.
fn one_of(words: &[&str]) -> String {
    match words.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or \"{last}\"", quoted(rest)),
        _ => quoted(words),
    }
}

/// The hints that no limit or named choice defines.
fn fixed_hint(field: &str, leaf: &str) -> Option<&'static str> {
    let in_random = field.starts_with("random_rotations");
    Some(match leaf {
        "name" | "description" => "a string",
        "defaults" | "plan" | "simulation" | "render" | "random_rotations" => "a table",
        "spacecraft" => "one or more [[spacecraft]] tables",
        "rotation" => "one or more [[rotation]] tables",
        "position" => "[x, y, z]: three finite numbers (m)",
        "mass" => "a finite number > 0 (kg)",
        "max_thrust" => "a finite number > 0 (N)",
        "fuel" => "a finite number >= 0 (kg)",
        "gamma" => "a finite number > 0 (s/m)",
        "burn_rate" => "a finite number > 0 (a factor on gamma)",
        "quaternion" => "[x, y, z, w]: a unit quaternion, vector part first",
        "axis" => "[x, y, z]: a non-zero direction",
        "angle_deg" if in_random => "[min, max] in degrees, 0 < min <= max <= 360",
        "angle_deg" => "a number in (0, 360] (degrees)",
        "duration" => "a finite number > 0 (s)",
        "seed" => "an integer from 0 to 18446744073709551615",
        "mu" => "a finite number >= 0",
        "rotation_point" => "\"optimal\" or a point [x, y, z] (m)",
        "lambda" => "a finite number > 0 (kg/s)",
        "final_time" => "\"trade-off\" or \"duration\"",
        "point_kp" | "tracking_kp" => "a finite number >= 0 (1/s^2)",
        "point_kd" | "tracking_kd" => "a finite number >= 0 (1/s)",
        "steps" => "an integer from 30 to 10000000",
        "sample_every" => "an integer from 1 to steps",
        "azimuth_deg" => "a finite number (degrees)",
        "distance" => "a finite number > 0 (m)",
        "top_view" => "true or false",
        _ => return None,
    })
}

/// What a field of `[dispersions]` accepts, for type errors.
fn montecarlo_hint(field: &str) -> Option<&'static str> {
    let (table, leaf) = field.split_once('.')?;
    Some(match (table, leaf) {
        ("dispersions", "runs") => "an integer from 1 to 100000000",
        ("dispersions", "seed") => "an integer from 0 to 18446744073709551615",
        ("dispersions", "thrust_scale" | "mass" | "fuel" | "burn_rate") => {
            "a number from 0 to 0.2 (1-sigma, relative)"
        }
        ("dispersions", "thrust_misalignment_deg") => "a number from 0 to 10 (degrees, 1-sigma)",
        ("dispersions", "position_noise" | "initial_position") => {
            "a number from 0 to 1000 (m, 1-sigma)"
        }
        ("dispersions", "velocity_noise" | "initial_velocity") => {
            "a number from 0 to 1 (m/s, 1-sigma)"
        }
        ("dispersions", "distribution") => "\"normal\" or \"uniform\"",
        _ => return None,
    })
}

/// What a field of `[environment]` accepts, for type errors.
fn environment_hint(field: &str) -> Option<String> {
    Some(match field.strip_prefix("environment.")? {
        "dynamics" => one_of(DynamicsKind::NAMES),
        "mean_motion" => format!("a number from {MEAN_MOTION}"),
        "orbit_radius" => format!("a number from {ORBIT_RADIUS}"),
        "semi_major_axis" => format!("a number from {SEMI_MAJOR_AXIS}"),
        "eccentricity" => format!("a number in {ECCENTRICITY}"),
        "true_anomaly_deg" => format!("a number from {TRUE_ANOMALY_DEG}"),
        "hold" => one_of(Hold::NAMES),
        _ => return None,
    })
}
