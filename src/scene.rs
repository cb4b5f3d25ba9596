//! Scene files (`scenes/*.toml`): parsing with serde (unknown fields rejected), validation with
//! messages that name the file, the field and what is allowed, and conversion to the core's types.
//! The format is documented field by field in `docs/scenes.md`.

use std::path::Path;

use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use serde::Deserialize;

use crate::limits::{
    BURN_RATE, CAMPAIGN_TARGETS, COINCIDENT_RELATIVE, COORDINATE_M, DISPERSION_MISALIGNMENT_DEG,
    DISPERSION_POSITION, DISPERSION_RELATIVE, DISPERSION_VELOCITY, DURATION_S,
    FORMATION_SIZE_MIN_M, FORMATION_SIZE_RELATIVE, FUEL_KG, GAIN_KD, GAIN_KP, GAMMA_S_PER_M,
    LAMBDA, MASS_KG, MC_RUNS, MEAN_MOTION, MU, ORBIT_RADIUS, Span, THRUST_N,
};
use crate::limits::{ELEVATION_DEG, FOV_DEG, FPS, FRAMES, IMAGE_SIZE, ROTATIONS, SPACECRAFT};
use crate::limits::{EXPORT_NAME_LEN, EXPORT_ORIGIN, SIMULATION_SAMPLE_ROWS_MAX};
use crate::sim::campaign::{
    CampaignError, CampaignResult, CampaignSpec, Strategy, minimal_rotation, random_targets,
};
use crate::sim::dispersion::Dispersions;
use crate::sim::engine::{Dynamics, Integration, PdGains, SampleSpacecraft};
use crate::sim::model::{
    Cost, FinalTime, Fleet, Model, PlanSettings, Rotation, RotationError, RotationPointChoice,
    Search, Spacecraft, UnknownName, quoted,
};
use crate::sim::montecarlo::{DynamicsKind, MonteCarloSpec, mean_motion_of_radius};

/// The built-in default scene: `cargo run --release` plans and renders it.
pub const DEFAULT_SCENE: &str = include_str!("../scenes/default.toml");
pub const DEFAULT_SCENE_NAME: &str = "scenes/default.toml (built in)";

/// At most this many spacecraft and rotations in a scene ([`SPACECRAFT`], [`ROTATIONS`]).
pub const MAX_SPACECRAFT: usize = SPACECRAFT.max as usize;
pub const MAX_ROTATIONS: usize = ROTATIONS.max as usize;

/// A scene that cannot be used: which file, which field, and what is allowed.
///
/// Displayed as one line, `FILE: FIELD: MESSAGE`; [`SceneError::new`] replaces control characters
/// (a newline in a spacecraft name, say) by escapes so that it stays one line.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{file}: {field}: {message}")]
pub struct SceneError {
    pub file: String,
    /// The field's path in the file, e.g. `spacecraft[2] (SC3).mass` or `rotation[1].duration`.
    pub field: String,
    pub message: String,
}

impl SceneError {
    /// An error whose three parts are each made one line.
    pub fn new(
        file: impl AsRef<str>,
        field: impl AsRef<str>,
        message: impl AsRef<str>,
    ) -> SceneError {
        SceneError {
            file: one_line(file.as_ref()),
            field: one_line(field.as_ref()),
            message: one_line(message.as_ref()),
        }
    }
}

/// `s` with every control character written as an escape (`\n`, `\u{1b}`).
fn one_line(s: &str) -> String {
    if !s.chars().any(char::is_control) {
        return s.to_string();
    }
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

#[derive(Deserialize, Debug, Default, Clone)]
#[serde(deny_unknown_fields)]
struct RawSpacecraftFields {
    name: Option<String>,
    position: Option<[f64; 3]>,
    mass: Option<f64>,
    max_thrust: Option<f64>,
    fuel: Option<f64>,
    gamma: Option<f64>,
    burn_rate: Option<f64>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawRotation {
    quaternion: Option<[f64; 4]>,
    axis: Option<[f64; 3]>,
    angle_deg: Option<f64>,
    duration: Option<f64>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawRandomRotations {
    count: usize,
    seed: u64,
    angle_deg: Option<[f64; 2]>,
    duration: f64,
}

/// `[random_spacecraft]`: a seeded swarm added to the `[[spacecraft]]` list.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawRandomSpacecraft {
    count: usize,
    seed: u64,
    /// Half-sizes of the box the positions are drawn in (m).
    extent: [f64; 3],
    /// Centre of the box (m).
    centre: Option<[f64; 3]>,
}

/// `rotation_point`: the word `"optimal"` (or another word, rejected by the validator) or a point.
#[derive(Debug)]
enum RawPoint {
    Word(String),
    Point([f64; 3]),
}

impl<'de> Deserialize<'de> for RawPoint {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::{Error, IgnoredAny, SeqAccess, Visitor};
        struct PointVisitor;
        impl<'de> Visitor<'de> for PointVisitor {
            type Value = RawPoint;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("\"optimal\" or a point [x, y, z] in metres")
            }
            fn visit_str<E: Error>(self, v: &str) -> Result<RawPoint, E> {
                Ok(RawPoint::Word(v.to_string()))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawPoint, A::Error> {
                let mut p = [0.0; 3];
                for (i, c) in p.iter_mut().enumerate() {
                    *c = seq
                        .next_element::<f64>()?
                        .ok_or_else(|| A::Error::invalid_length(i, &self))?;
                }
                let mut n = 3;
                while seq.next_element::<IgnoredAny>()?.is_some() {
                    n += 1;
                }
                if n != 3 {
                    return Err(A::Error::invalid_length(n, &self));
                }
                Ok(RawPoint::Point(p))
            }
        }
        d.deserialize_any(PointVisitor)
    }
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct RawPlan {
    model: Option<String>,
    mu: Option<f64>,
    cost: Option<String>,
    rotation_point: Option<RawPoint>,
    search: Option<String>,
    lambda: Option<f64>,
    final_time: Option<String>,
    point_kp: Option<f64>,
    point_kd: Option<f64>,
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct RawSimulation {
    steps: Option<usize>,
    sample_every: Option<usize>,
    tracking_kp: Option<f64>,
    tracking_kd: Option<f64>,
}

/// The optional `[render]` table: camera and output overrides for the renderer.
#[derive(Deserialize, Debug, Default, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RenderSettings {
    pub azimuth_deg: Option<f64>,
    pub elevation_deg: Option<f64>,
    pub distance: Option<f64>,
    pub fov_deg: Option<f64>,
    pub top_view: Option<bool>,
    pub size: Option<[u32; 2]>,
    pub fps: Option<f64>,
    pub frames: Option<usize>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawScene {
    name: Option<String>,
    description: Option<String>,
    defaults: Option<RawSpacecraftFields>,
    #[serde(default)]
    spacecraft: Vec<RawSpacecraftFields>,
    #[serde(default)]
    rotation: Vec<RawRotation>,
    random_rotations: Option<RawRandomRotations>,
    random_spacecraft: Option<RawRandomSpacecraft>,
    plan: Option<RawPlan>,
    simulation: Option<RawSimulation>,
    render: Option<RenderSettings>,
    campaign: Option<RawCampaign>,
    dispersions: Option<RawDispersions>,
    environment: Option<RawEnvironment>,
    export: Option<RawExport>,
}

/// `[campaign]`: a retargeting schedule (docs/campaigns.md).
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawCampaign {
    boresight: [f64; 3],
    targets: Option<Vec<[f64; 3]>>,
    random_targets: Option<RawRandomTargets>,
    slew_duration: f64,
    reserve: Option<f64>,
    repeat: Option<bool>,
    order: Option<String>,
    roll: Option<String>,
    strategies: Option<Vec<String>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawRandomTargets {
    count: usize,
    seed: u64,
}

/// Closed-loop simulation settings (`[simulation]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationSettings {
    pub integration: Integration,
    /// None: `PdGains::tracking` of each rotation.
    pub tracking_kp: Option<f64>,
    pub tracking_kd: Option<f64>,
}

impl SimulationSettings {
    pub fn tracking_for(&self, duration: f64) -> PdGains {
        PdGains::tracking(duration).with(self.tracking_kp, self.tracking_kd)
    }
}

/// A value set from code (the Python package's `Scene.with_*`) in place of the file's.
#[derive(Clone, Debug, PartialEq)]
pub enum SceneEdit {
    /// `plan.mu`.
    Mu(f64),
    /// `plan.rotation_point` as a point (m).
    RotationPoint([f64; 3]),
    /// Every spacecraft's `position` (m), listed ones first, then the drawn ones.
    Positions(Vec<[f64; 3]>),
}

/// A validated scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Where it came from (for messages).
    pub file: String,
    pub name: String,
    pub description: String,
    /// Shared with the plans made from this scene (see [`Fleet`]).
    pub spacecraft: Fleet,
    pub rotations: Vec<Rotation>,
    /// How many of `rotations` came from `[[rotation]]` (the rest from `[random_rotations]`).
    pub explicit_rotations: usize,
    pub plan: PlanSettings,
    pub simulation: SimulationSettings,
    pub render: RenderSettings,
    /// `[campaign]`; its first pass in the given order is `rotations` (for plan, render, view).
    pub campaign: Option<CampaignSpec>,
    /// `[dispersions]` and `[environment]` (`pivot montecarlo`, docs/montecarlo.md).
    pub montecarlo: MonteCarloSpec,
    /// `[export]`: where `pivot export` places the scene in time and space (docs/exports.md).
    pub export: ExportSettings,
}

impl Scene {
    /// Reads and validates a scene file.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| {
            SceneError::new(
                &file,
                "(file)",
                format!("cannot be read: {e}; a scene is a UTF-8 TOML file (docs/scenes.md)"),
            )
        })?;
        Scene::parse(&text, &file)
    }

    /// The built-in default scene.
    pub fn default_scene() -> Scene {
        Scene::parse(DEFAULT_SCENE, DEFAULT_SCENE_NAME).expect("the built-in scene is valid")
    }

    /// Parses and validates scene text; `file` names it in messages.
    pub fn parse(text: &str, file: &str) -> Result<Scene, SceneError> {
        let raw: RawScene = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
        Validator { file }.scene(raw, None)
    }

    /// Parses scene text with `edits` applied before validation, so that an edited value is
    /// checked (and named in an error) exactly as the same value written in the file.
    pub fn parse_edited(text: &str, file: &str, edits: &[SceneEdit]) -> Result<Scene, SceneError> {
        let mut raw: RawScene = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
        let mut positions = None;
        for edit in edits {
            let plan = raw.plan.get_or_insert_default();
            match edit {
                SceneEdit::Mu(mu) => plan.mu = Some(*mu),
                SceneEdit::RotationPoint(p) => plan.rotation_point = Some(RawPoint::Point(*p)),
                SceneEdit::Positions(p) => positions = Some(&p[..]),
            }
        }
        Validator { file }.scene(raw, positions)
    }
}

/// One-line message from a TOML syntax error or a serde error: the field is found from the error's
/// span in the parsed document (`spacecraft[3] (SC3).mass`), and the message says what is allowed.
fn toml_error(file: &str, text: &str, e: &toml::de::Error) -> SceneError {
    let message = e.message().trim().to_string();
    let Some(span) = e.span() else {
        return SceneError::new(file, "(document)", message);
    };
    let at = floor_char_boundary(text, span.start);
    let location = line_column(text, at);
    match toml::de::DeTable::parse(text) {
        // The document is TOML: the error is about a value or key; find its path.
        Ok(doc) => {
            let mut path = Vec::new();
            locate(doc.get_ref(), at, &mut path);
            // `missing field `seed``: report it against the field that is missing.
            let missing = message
                .strip_prefix("missing field `")
                .and_then(|m| m.strip_suffix('`'))
                .map(str::to_string);
            if let Some(m) = &missing {
                path.push(m.clone());
            }
            let field = if path.is_empty() {
                "(document)".to_string()
            } else {
                path.join(".")
            };
            let mut message = serde_wording(&message);
            if missing.is_some() {
                message = "is missing".to_string();
            }
            let lists_allowed =
                message.starts_with("unknown field") || message.contains("expected \"optimal\"");
            if let (false, Some(hint)) = (lists_allowed, allowed_hint(&field)) {
                message = format!("{message}; allowed: {hint}");
            }
            SceneError::new(file, field, format!("{message} ({location})"))
        }
        // Not TOML at all.
        Err(_) => {
            let field = syntax_field(text, at);
            SceneError::new(
                file,
                field,
                format!(
                    "not valid TOML: {message} ({location}); see https://toml.io for the syntax"
                ),
            )
        }
    }
}

fn floor_char_boundary(text: &str, mut i: usize) -> usize {
    i = i.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// `line L, column C` (1-based, columns in characters) of byte offset `at`.
fn line_column(text: &str, at: usize) -> String {
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    let column = before[line_start..].chars().count() + 1;
    format!("line {line}, column {column}")
}

fn span_has(span: std::ops::Range<usize>, at: usize) -> bool {
    span.contains(&at) || (span.is_empty() && span.start == at)
}

/// Whether `at` lies in `v` or in any key or value inside it.
fn covers(v: &toml::Spanned<toml::de::DeValue>, at: usize) -> bool {
    use toml::de::DeValue;
    span_has(v.span(), at)
        || match v.get_ref() {
            DeValue::Table(t) => t
                .iter()
                .any(|(k, v)| span_has(k.span(), at) || covers(v, at)),
            DeValue::Array(a) => a.iter().any(|e| covers(e, at)),
            _ => false,
        }
}

/// Appends to `path` the keys (and indices of arrays of tables) that lead to offset `at`.
fn locate(table: &toml::de::DeTable, at: usize, path: &mut Vec<String>) {
    use toml::de::DeValue;
    for (k, v) in table.iter() {
        let key = k.get_ref().to_string();
        if span_has(k.span(), at) {
            path.push(key);
            return;
        }
        if !covers(v, at) {
            continue;
        }
        match v.get_ref() {
            DeValue::Table(t) => {
                path.push(key);
                locate(t, at, path);
            }
            DeValue::Array(a) => {
                for (i, e) in a.iter().enumerate() {
                    if let (DeValue::Table(t), true) = (e.get_ref(), covers(e, at)) {
                        let name = match t.get("name").map(|n| n.get_ref()) {
                            Some(DeValue::String(n)) => n.to_string(),
                            _ => format!("SC{}", i + 1),
                        };
                        if key == "spacecraft" {
                            path.push(format!("{key}[{}] ({name})", i + 1));
                        } else {
                            path.push(format!("{key}[{}]", i + 1));
                        }
                        locate(t, at, path);
                        return;
                    }
                }
                path.push(key);
            }
            _ => path.push(key),
        }
        return;
    }
}

/// serde's type names in words.
fn serde_wording(message: &str) -> String {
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
fn allowed_hint(field: &str) -> Option<String> {
    if let Some(hint) = montecarlo_hint(field) {
        return Some(hint.to_string());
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

/// For a syntax error: the key on the error's line, under the table header above it
/// (`spacecraft[2].position` for a duplicate key), or the line itself.
fn syntax_field(text: &str, at: usize) -> String {
    let line_start = text[..at].rfind('\n').map(|i| i + 1).unwrap_or(0);
    let line_end = text[at..].find('\n').map(|i| at + i).unwrap_or(text.len());
    let line = text[line_start..line_end].trim();
    // The last table header above, and for an array of tables which one it is.
    let mut counts = std::collections::HashMap::<&str, usize>::new();
    let mut table: Option<String> = None;
    for l in text[..line_start].lines() {
        let l = l.trim();
        if let Some(h) = l.strip_prefix("[[").and_then(|h| h.split("]]").next()) {
            let h = h.trim();
            let n = counts.entry(h).or_insert(0);
            *n += 1;
            table = Some(format!("{h}[{n}]"));
        } else if let Some(h) = l.strip_prefix('[').and_then(|h| h.split(']').next()) {
            table = Some(h.trim().to_string());
        }
    }
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim())
        .filter(|k| !k.is_empty() && k.len() <= 64 && !k.starts_with('['));
    let prefix = table.unwrap_or_default();
    match (key, prefix.is_empty()) {
        (Some(k), true) => k.to_string(),
        (Some(k), false) => format!("{prefix}.{k}"),
        (None, _) => {
            let shown: String = line.chars().take(40).collect();
            if shown.is_empty() {
                "(document)".into()
            } else {
                format!("`{shown}`")
            }
        }
    }
}

/// Two spacecraft (i < j) closer than `COINCIDENT_RELATIVE` of the larger of their distances
/// from the origin (real distances, so the answer does not depend on where the others are): a
/// sweep along the coordinate of largest spread, O(n log n) unless the formation is degenerate.
fn coincident(sc: &[Spacecraft]) -> Option<(usize, usize)> {
    let (lo, hi) = sc.iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), s| (lo.inf(&s.position), hi.sup(&s.position)),
    );
    let spread = hi - lo;
    let k = (0..3)
        .max_by(|&a, &b| spread[a].total_cmp(&spread[b]))
        .unwrap_or(0);
    // The coordinate and the reach beside each index: the sweep reads contiguous entries, and
    // a spacecraft only for a pair within reach. A pair that coincides is within
    // tol (1 + tol) |p_a| of p_a along k.
    let mut order: Vec<(f64, f64, usize)> = sc
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let reach = 2.0 * COINCIDENT_RELATIVE * s.position.norm();
            (s.position[k], reach, i)
        })
        .collect();
    order.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
    let mut found: Option<(usize, usize)> = None;
    for (n, &(at, reach, a)) in order.iter().enumerate() {
        for &(along, _, b) in &order[n + 1..] {
            if along - at > reach {
                break;
            }
            if at_one_position(&sc[a].position, &sc[b].position) {
                let pair = (a.min(b), a.max(b));
                // Report the first pair in file order.
                if found.is_none_or(|f| (pair.1, pair.0) < (f.1, f.0)) {
                    found = Some(pair);
                }
            }
        }
    }
    found
}

/// Whether two positions are one as far as their coordinates can tell (`COINCIDENT_RELATIVE`).
fn at_one_position(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    (a - b).norm() <= COINCIDENT_RELATIVE * a.norm().max(b.norm())
}

/// The name of the `number`-th drawn spacecraft (from 1): S00001, ..., S99999, S100000, ...
/// written without the formatting machinery (a million of them are named).
fn drawn_name(number: usize) -> String {
    let mut digits = [b'0'; 20];
    let (mut n, mut at) = (number, digits.len());
    while n > 0 || at > digits.len() - 5 {
        at -= 1;
        digits[at] = b'0' + (n % 10) as u8;
        n /= 10;
    }
    let mut name = String::with_capacity(1 + digits.len() - at);
    name.push('S');
    name.extend(digits[at..].iter().map(|&d| char::from(d)));
    name
}

/// Which of `count` drawn spacecraft is called `name`, if one is (from 1).
fn drawn_number(name: &str, count: usize) -> Option<usize> {
    let digits = name.strip_prefix('S')?;
    if digits.len() < 5 || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let number: usize = digits.parse().ok()?;
    (1..=count)
        .contains(&number)
        .then_some(number)
        .filter(|&n| drawn_name(n) == name)
}

struct Validator<'a> {
    file: &'a str,
}

impl Validator<'_> {
    fn err(&self, field: impl AsRef<str>, message: impl AsRef<str>) -> SceneError {
        SceneError::new(self.file, field, message)
    }

    /// A named choice (`Model`, `Cost`, `Search`) from its one spelling.
    fn choice<T: std::str::FromStr<Err = UnknownName>>(
        &self,
        field: &str,
        word: &str,
    ) -> Result<T, SceneError> {
        word.parse()
            .map_err(|e: UnknownName| self.err(field, e.to_string()))
    }

    fn positive(&self, field: &str, value: f64, unit: &str) -> Result<f64, SceneError> {
        if value.is_finite() && value > 0.0 {
            Ok(value)
        } else {
            Err(self.err(
                field,
                format!("is {value:?}; it must be a finite number > 0 ({unit})"),
            ))
        }
    }

    fn non_negative(&self, field: &str, value: f64, unit: &str) -> Result<f64, SceneError> {
        if value.is_finite() && value >= 0.0 {
            Ok(value)
        } else {
            Err(self.err(
                field,
                format!("is {value:?}; it must be a finite number >= 0 ({unit})"),
            ))
        }
    }

    fn finite3(&self, field: &str, v: [f64; 3], unit: &str) -> Result<Vector3<f64>, SceneError> {
        if v.iter().all(|c| c.is_finite()) {
            Ok(Vector3::from(v))
        } else {
            Err(self.err(
                field,
                format!("is {v:?}; every coordinate must be a finite number ({unit})"),
            ))
        }
    }

    /// `value` (already finite and of the right sign) inside `span`, the range in which pivot
    /// computes correctly.
    fn within(&self, field: &str, value: f64, span: &Span) -> Result<f64, SceneError> {
        span.check(value).map_err(|range| {
            self.err(
                field,
                format!("is {value:?}; allowed: {range} (where pivot computes correctly)"),
            )
        })
    }

    /// A point whose every coordinate lies in `COORDINATE_M`.
    fn coordinates(&self, field: &str, p: Vector3<f64>) -> Result<Vector3<f64>, SceneError> {
        if p.iter().all(|c| COORDINATE_M.contains(*c)) {
            return Ok(p);
        }
        Err(self.err(
            field,
            format!(
                "is {:?}; allowed: every coordinate {COORDINATE_M} (where pivot computes correctly)",
                [p.x, p.y, p.z]
            ),
        ))
    }

    /// The formation's size against its distance from the origin (`FORMATION_SIZE_RELATIVE`).
    fn formation_size(&self, sc: &[Spacecraft]) -> Result<(), SceneError> {
        let (mut lo, mut hi) = (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        );
        for s in sc {
            lo = lo.inf(&s.position);
            hi = hi.sup(&s.position);
        }
        let size = (hi - lo).amax();
        let far = lo
            .amax()
            .max(hi.amax())
            .max(lo.abs().amax())
            .max(hi.abs().amax());
        if size >= FORMATION_SIZE_RELATIVE * far && size >= FORMATION_SIZE_MIN_M {
            return Ok(());
        }
        Err(self.err(
            "spacecraft",
            format!(
                "the formation is {size:e} m across at {far:e} m from the origin; allowed: a size of at least {FORMATION_SIZE_MIN_M} m and {FORMATION_SIZE_RELATIVE:e} of its largest coordinate (put the origin nearer the formation)"
            ),
        ))
    }

    /// `positions` (from [`Scene::parse_edited`]) replace those of the listed and drawn spacecraft.
    fn scene(&self, raw: RawScene, positions: Option<&[[f64; 3]]>) -> Result<Scene, SceneError> {
        let defaults = raw.defaults.unwrap_or_default();
        if defaults.name.is_some() || defaults.position.is_some() {
            return Err(self.err(
                if defaults.name.is_some() {
                    "defaults.name"
                } else {
                    "defaults.position"
                },
                "a name or position cannot be a default; give it in each [[spacecraft]]",
            ));
        }
        for (field, v, unit) in [
            ("defaults.mass", defaults.mass, "kg"),
            ("defaults.max_thrust", defaults.max_thrust, "N"),
            ("defaults.gamma", defaults.gamma, "s/m"),
            (
                "defaults.burn_rate",
                defaults.burn_rate,
                "a factor on gamma",
            ),
        ] {
            if let Some(v) = v {
                self.positive(field, v, unit)?;
            }
        }
        if let Some(f) = defaults.fuel {
            self.non_negative("defaults.fuel", f, "kg")?;
        }
        for (field, v, span) in [
            ("defaults.mass", defaults.mass, &MASS_KG),
            ("defaults.max_thrust", defaults.max_thrust, &THRUST_N),
            ("defaults.gamma", defaults.gamma, &GAMMA_S_PER_M),
            ("defaults.burn_rate", defaults.burn_rate, &BURN_RATE),
            ("defaults.fuel", defaults.fuel, &FUEL_KG),
        ] {
            if let Some(v) = v {
                self.within(field, v, span)?;
            }
        }
        let mut listed = raw.spacecraft;
        let mut drawn = match &raw.random_spacecraft {
            Some(swarm) => self.random_positions(swarm, listed.len())?,
            None => Vec::new(),
        };
        if let Some(p) = positions {
            self.replace_positions(&mut listed, &mut drawn, p)?;
        }
        let spacecraft = self.spacecraft(&listed, &drawn, &defaults)?;
        let plan = self.plan(raw.plan.unwrap_or_default())?;
        let given = (&raw.rotation[..], raw.random_rotations.as_ref());
        let (rotations, campaign) =
            self.schedule(given, raw.campaign.as_ref(), &spacecraft, &plan)?;
        self.geometry(&spacecraft, &rotations, &plan)?;
        let simulation = self.simulation(raw.simulation.unwrap_or_default())?;
        let render = raw.render.unwrap_or_default();
        self.render(&render)?;
        let montecarlo = self.montecarlo(raw.dispersions, raw.environment)?;
        let export = self.export(raw.export.as_ref())?;
        let name = raw.name.unwrap_or_else(|| {
            Path::new(self.file)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scene".into())
        });
        Ok(Scene {
            file: self.file.to_string(),
            name,
            description: raw.description.unwrap_or_default(),
            spacecraft: spacecraft.into(),
            rotations,
            explicit_rotations: raw.rotation.len(),
            plan,
            simulation,
            render,
            campaign,
            montecarlo,
            export,
        })
    }

    /// The listed spacecraft, then the drawn ones (at `drawn`, named [`drawn_name`], every other
    /// field from `[defaults]`), each checked; the first error in file order is reported.
    fn spacecraft(
        &self,
        listed: &[RawSpacecraftFields],
        drawn: &[[f64; 3]],
        defaults: &RawSpacecraftFields,
    ) -> Result<Vec<Spacecraft>, SceneError> {
        let total = listed.len() + drawn.len();
        if total < 2 {
            return Err(self.err(
                "spacecraft",
                format!("{total} given; a formation needs at least two [[spacecraft]]"),
            ));
        }
        if total > MAX_SPACECRAFT {
            return Err(self.err(
                "spacecraft",
                format!("{total} given; at most {MAX_SPACECRAFT}"),
            ));
        }
        let mut out = Vec::with_capacity(total);
        // Only the listed names are kept: the drawn ones are distinct by construction.
        let mut names = std::collections::HashMap::new();
        for (i, s) in listed.iter().enumerate() {
            let name = self.spacecraft_name(i, s)?;
            if let Some(j) = names.insert(name.clone(), i) {
                return Err(self.duplicate_name(i, &name, j));
            }
            out.push(self.one_spacecraft(i, name, s, defaults)?);
        }
        let clash = names
            .iter()
            .filter_map(|(name, &j)| Some((drawn_number(name, drawn.len())?, j)))
            .min();
        for (k, p) in drawn.iter().enumerate() {
            let (i, name) = (listed.len() + k, drawn_name(k + 1));
            if let Some((_, j)) = clash.filter(|&(number, _)| number == k + 1) {
                return Err(self.duplicate_name(i, &name, j));
            }
            let s = RawSpacecraftFields {
                position: Some(*p),
                ..RawSpacecraftFields::default()
            };
            out.push(self.one_spacecraft(i, name, &s, defaults)?);
        }
        self.apart(&out)?;
        self.formation_size(&out)?;
        Ok(out)
    }

    /// Spacecraft `i` is called `name` as spacecraft `j` before it is.
    fn duplicate_name(&self, i: usize, name: &str, j: usize) -> SceneError {
        self.err(
            format!("spacecraft[{}] ({name}).name", i + 1),
            format!(
                "is also the name of spacecraft[{}]; names must be unique (a spacecraft without a name is called SC<index>)",
                j + 1
            ),
        )
    }

    /// No two spacecraft at one position.
    fn apart(&self, out: &[Spacecraft]) -> Result<(), SceneError> {
        let Some((i, j)) = coincident(out) else {
            return Ok(());
        };
        let (p, q) = (out[j].position, out[i].position);
        let apart = (p - q).norm();
        let how = if apart == 0.0 {
            "the position".to_string()
        } else {
            format!("{apart:e} m from the position")
        };
        Err(self.err(
            format!("spacecraft[{}] ({}).position", j + 1, out[j].name),
            format!(
                "is {:?}, {how} of spacecraft[{}] ({}); two spacecraft cannot be at one position (allowed: more than {COINCIDENT_RELATIVE:e} of their distance from the origin apart)",
                [p.x, p.y, p.z],
                i + 1,
                out[i].name
            ),
        ))
    }

    /// Spacecraft `i`'s name (SC<i> when it has none), one printable line.
    fn spacecraft_name(&self, i: usize, s: &RawSpacecraftFields) -> Result<String, SceneError> {
        let name = s.name.clone().unwrap_or_else(|| format!("SC{}", i + 1));
        if name.trim().is_empty() {
            return Err(self.err(
                format!("spacecraft[{}].name", i + 1),
                "is empty; give a name or leave it out",
            ));
        }
        if name.chars().any(char::is_control) {
            return Err(self.err(
                format!("spacecraft[{}] ({name}).name", i + 1),
                "contains a control character (a newline, tab, ...); allowed: printable text",
            ));
        }
        Ok(name)
    }

    /// Spacecraft `i` of the list, with `[defaults]` for the fields it leaves out. A field's
    /// name is written only for an error (a million spacecraft are checked).
    fn one_spacecraft(
        &self,
        i: usize,
        name: String,
        s: &RawSpacecraftFields,
        defaults: &RawSpacecraftFields,
    ) -> Result<Spacecraft, SceneError> {
        let field = |leaf: &str| format!("spacecraft[{}] ({name}).{leaf}", i + 1);
        let Some(position) = s.position else {
            return Err(self.err(field("position"), "is missing; give [x, y, z] in metres"));
        };
        if !position.iter().all(|c| COORDINATE_M.contains(*c)) {
            let at = field("position");
            let p = self.finite3(&at, position, "m")?;
            self.coordinates(&at, p)?;
        }
        let get = |leaf: &str, own: Option<f64>, default: Option<f64>| {
            own.or(default)
                .ok_or_else(|| self.err(field(leaf), "is missing; give it here or in [defaults]"))
        };
        // `zero`: whether 0 is allowed (fuel); the messages of `positive` / `non_negative`,
        // then of `within`.
        let quantity = |leaf: &str, value: f64, unit: &str, span: &Span, zero: bool| {
            let signed = if zero { value >= 0.0 } else { value > 0.0 };
            if signed && span.contains(value) {
                return Ok(value);
            }
            let at = field(leaf);
            let value = if zero {
                self.non_negative(&at, value, unit)?
            } else {
                self.positive(&at, value, unit)?
            };
            self.within(&at, value, span)
        };
        let mass = get("mass", s.mass, defaults.mass)?;
        let mass = quantity("mass", mass, "kg", &MASS_KG, false)?;
        let max_thrust = get("max_thrust", s.max_thrust, defaults.max_thrust)?;
        let max_thrust = quantity("max_thrust", max_thrust, "N", &THRUST_N, false)?;
        let fuel = get("fuel", s.fuel, defaults.fuel)?;
        let fuel = quantity("fuel", fuel, "kg", &FUEL_KG, true)?;
        let gamma = get("gamma", s.gamma, defaults.gamma)?;
        let gamma = quantity("gamma", gamma, "s/m", &GAMMA_S_PER_M, false)?;
        let burn_rate = s.burn_rate.or(defaults.burn_rate).unwrap_or(1.0);
        let burn_rate = quantity(
            "burn_rate",
            burn_rate,
            "a factor on gamma",
            &BURN_RATE,
            false,
        )?;
        Ok(Spacecraft {
            name,
            position: Vector3::from(position),
            mass,
            max_thrust,
            fuel,
            gamma,
            burn_rate,
        })
    }

    /// The drawn spacecraft's positions, uniform in the box; they are named S00001... and every
    /// other field comes from [defaults].
    fn random_positions(
        &self,
        r: &RawRandomSpacecraft,
        listed: usize,
    ) -> Result<Vec<[f64; 3]>, SceneError> {
        let at = "random_spacecraft";
        if r.count == 0 || listed + r.count > MAX_SPACECRAFT {
            return Err(self.err(
                format!("{at}.count"),
                format!(
                    "is {}; allowed: 1 to {} (with the listed spacecraft)",
                    r.count,
                    MAX_SPACECRAFT - listed
                ),
            ));
        }
        if !r.extent.iter().all(|e| e.is_finite() && *e >= 0.0)
            || r.extent.iter().all(|e| *e == 0.0)
        {
            return Err(self.err(
                format!("{at}.extent"),
                format!(
                    "is {:?}; allowed: half-sizes [x, y, z] >= 0 m, not all zero",
                    r.extent
                ),
            ));
        }
        let centre = self.finite3(&format!("{at}.centre"), r.centre.unwrap_or([0.0; 3]), "m")?;
        let centre = self.coordinates(&format!("{at}.centre"), centre)?;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(r.seed);
        let mut coordinate = |half: f64| half * (2.0 * rng.random::<f64>() - 1.0);
        Ok((0..r.count)
            .map(|_| {
                let offset = Vector3::new(
                    coordinate(r.extent[0]),
                    coordinate(r.extent[1]),
                    coordinate(r.extent[2]),
                );
                let p = centre + offset;
                [p.x, p.y, p.z]
            })
            .collect())
    }

    /// The `[[rotation]]` list followed by the `[random_rotations]` table's rotations: at least
    /// one, at most `MAX_ROTATIONS`.
    fn rotations(
        &self,
        raw: &[RawRotation],
        random: Option<&RawRandomRotations>,
        plan: &PlanSettings,
    ) -> Result<Vec<Rotation>, SceneError> {
        let duration_free = plan.model == Model::AccFixed && plan.lambda > 0.0;
        let mut out = Vec::new();
        for (i, r) in raw.iter().enumerate() {
            let at = format!("rotation[{}]", i + 1);
            out.push(self.one_rotation(&at, r, duration_free)?);
        }
        if let Some(r) = random {
            out.extend(self.random_rotations(r)?);
        }
        if out.is_empty() {
            return Err(self.err(
                "rotation",
                "none given; add at least one [[rotation]] or a [random_rotations] table",
            ));
        }
        if out.len() > MAX_ROTATIONS {
            return Err(self.err(
                "rotation",
                format!("{} given; at most {MAX_ROTATIONS}", out.len()),
            ));
        }
        Ok(out)
    }

    /// One `[[rotation]]` table (`at` names it): its duration, then a quaternion or an axis with
    /// an angle.
    fn one_rotation(
        &self,
        at: &str,
        r: &RawRotation,
        duration_free: bool,
    ) -> Result<Rotation, SceneError> {
        let duration = self.rotation_duration(at, r.duration, duration_free)?;
        match (r.quaternion, r.axis, r.angle_deg) {
            (Some(q), None, None) => Rotation::from_quaternion(q, duration).map_err(|e| {
                self.rotation_error(
                    &format!("{at}.quaternion"),
                    e,
                    q.iter().all(|c| c.is_finite()),
                )
            }),
            (None, Some(axis), Some(angle)) => self.axis_angle_rotation(at, axis, angle, duration),
            _ => Err(self.rotation_fields_error(at, r)),
        }
    }

    /// t_f of a rotation; it may be left out only for the fixed point's trade-off J2 = F +
    /// lambda t_f (ACC eqs. 9-10, lambda > 0), where t_f is an output (the 1.0 is a placeholder).
    fn rotation_duration(
        &self,
        at: &str,
        duration: Option<f64>,
        duration_free: bool,
    ) -> Result<f64, SceneError> {
        match duration {
            Some(d) => {
                let field = format!("{at}.duration");
                self.within(&field, self.positive(&field, d, "s")?, &DURATION_S)
            }
            None if duration_free => Ok(1.0),
            None => Err(self.err(
                format!("{at}.duration"),
                "is missing; give t_f in seconds (> 0)",
            )),
        }
    }

    /// A rotation from an axis of any non-zero length and an angle in degrees.
    fn axis_angle_rotation(
        &self,
        at: &str,
        axis: [f64; 3],
        angle: f64,
        duration: f64,
    ) -> Result<Rotation, SceneError> {
        let axis = self.finite3(&format!("{at}.axis"), axis, "a direction")?;
        // Any non-zero length: scale first so that neither 1e300 nor 1e-300 over- or
        // underflows the norm.
        let largest = axis.amax();
        let axis = if largest > 0.0 { axis / largest } else { axis };
        Rotation::from_axis_angle(axis, angle, duration).map_err(|e| match e {
            RotationError::ZeroAxis => self.err(format!("{at}.axis"), e.to_string()),
            _ => self.err(format!("{at}.angle_deg"), e.to_string()),
        })
    }

    /// A `[[rotation]]` that gives neither a quaternion alone nor an axis with an angle: the
    /// field that is missing, or the quaternion that is given with axis/angle_deg.
    fn rotation_fields_error(&self, at: &str, r: &RawRotation) -> SceneError {
        match (r.quaternion, r.axis, r.angle_deg) {
            (None, Some(_), None) => self.err(
                format!("{at}.angle_deg"),
                "is missing; an axis needs an angle in degrees, in (0, 360]",
            ),
            (None, None, Some(_)) => self.err(
                format!("{at}.axis"),
                "is missing; an angle needs an axis [x, y, z]",
            ),
            (None, None, None) => self.err(
                at,
                "has no rotation; give quaternion = [x, y, z, w] or axis = [x, y, z] with angle_deg",
            ),
            _ => self.err(
                format!("{at}.quaternion"),
                "cannot be given together with axis/angle_deg; give one or the other",
            ),
        }
    }

    /// The `[random_rotations]` table's rotations.
    fn random_rotations(&self, r: &RawRandomRotations) -> Result<Vec<Rotation>, SceneError> {
        let at = "random_rotations";
        if r.count == 0 || r.count > MAX_ROTATIONS {
            return Err(self.err(
                format!("{at}.count"),
                format!("is {}; it must be in 1..={MAX_ROTATIONS}", r.count),
            ));
        }
        let duration = self.positive(&format!("{at}.duration"), r.duration, "s")?;
        let duration = self.within(&format!("{at}.duration"), duration, &DURATION_S)?;
        let [lo, hi] = r.angle_deg.unwrap_or([10.0, 180.0]);
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi && hi <= 360.0) {
            return Err(self.err(
                format!("{at}.angle_deg"),
                format!(
                    "is [{lo:?}, {hi:?}]; it must be [min, max] with 0 < min <= max <= 360 degrees"
                ),
            ));
        }
        Ok(random_rotations(r.count, r.seed, lo, hi, duration))
    }

    fn rotation_error(&self, field: &str, e: RotationError, finite: bool) -> SceneError {
        if !finite {
            return self.err(field, "every component must be a finite number; a unit quaternion (x, y, z, w) is required");
        }
        let hint = match e {
            RotationError::Identity => {
                "; allowed: a unit quaternion [x, y, z, w] with a non-zero vector part (x, y, z)"
            }
            _ => "",
        };
        self.err(field, format!("{e}{hint}"))
    }

    fn plan(&self, raw: RawPlan) -> Result<PlanSettings, SceneError> {
        let mut p = PlanSettings::default();
        if let Some(m) = raw.model.as_deref() {
            p.model = self.choice("plan.model", m)?;
        }
        if let Some(mu) = raw.mu {
            p.mu = self.non_negative("plan.mu", mu, "weight of the equalising term")?;
            p.mu = self.within("plan.mu", p.mu, &MU)?;
        }
        if let Some(c) = raw.cost.as_deref() {
            p.cost = self.choice("plan.cost", c)?;
        }
        if let Some(s) = raw.search.as_deref() {
            p.search = self.choice("plan.search", s)?;
        }
        if let Some(point) = raw.rotation_point {
            p.rotation_point = self.rotation_point(point)?;
        }
        p.lambda = self.lambda(p.model, raw.final_time.as_deref(), raw.lambda)?;
        self.point_gains(p.model, raw.point_kp, raw.point_kd)?;
        p.point_kp = raw.point_kp;
        p.point_kd = raw.point_kd;
        Ok(p)
    }

    /// `plan.rotation_point`: "optimal" or a point.
    fn rotation_point(&self, raw: RawPoint) -> Result<RotationPointChoice, SceneError> {
        match raw {
            RawPoint::Word(w) if w == "optimal" => Ok(RotationPointChoice::Optimal),
            RawPoint::Word(w) => Err(self.err(
                "plan.rotation_point",
                format!("is \"{w}\"; allowed: \"optimal\" or a point [x, y, z] in metres"),
            )),
            RawPoint::Point(x) => {
                let p = self.finite3("plan.rotation_point", x, "m")?;
                Ok(RotationPointChoice::Fixed(
                    self.coordinates("plan.rotation_point", p)?,
                ))
            }
        }
    }

    /// lambda of J2 = F + lambda t_f from `plan.final_time` and `plan.lambda` (0: t_f is the
    /// rotation's duration, and for JGCD, which has no trade-off).
    fn lambda(
        &self,
        model: Model,
        final_time: Option<&str>,
        lambda: Option<f64>,
    ) -> Result<f64, SceneError> {
        // ACC section 5: "lambda is always set equal to one"; t_f is then an output of J2.
        let mut out = if model == Model::Jgcd { 0.0 } else { 1.0 };
        let parsed = match final_time.map(str::parse::<FinalTime>) {
            None => None,
            Some(Ok(f)) => Some(f),
            Some(Err(e)) => {
                return Err(self.err(
                    "plan.final_time",
                    format!("is \"{}\"; allowed: \"trade-off\" (t_f from J2 = F + lambda t_f, ACC eqs. 9-10) or \"duration\" (t_f is the rotation's duration, ACC eq. 7)", e.given.escape_debug()),
                ));
            }
        };
        let only_acc_fixed = || {
            self.err(
                "plan.final_time",
                "is used only by model = \"acc-fixed\"; remove it",
            )
        };
        match parsed {
            None | Some(FinalTime::TradeOff) => {}
            Some(FinalTime::Duration) if model == Model::AccFixed => {
                if lambda.is_some() {
                    return Err(self.err(
                        "plan.lambda",
                        "cannot be given with final_time = \"duration\": t_f is the rotation's duration then; remove one",
                    ));
                }
                out = 0.0;
            }
            Some(FinalTime::Duration) => return Err(only_acc_fixed()),
        }
        if final_time.is_some() && model != Model::AccFixed {
            return Err(only_acc_fixed());
        }
        if let Some(l) = lambda {
            // acc-fixed: the fuel/time trade-off J2 = F + lambda t_f (ACC eqs. 9-10); acc-dynamic:
            // where an "optimal" dynamic point starts (the fixed-point algorithm, ACC section 5).
            if model == Model::Jgcd {
                return Err(self.err(
                    "plan.lambda",
                    "is used only by model = \"acc-fixed\" (the fuel/time trade-off) and \"acc-dynamic\" (where an optimal point starts); remove it for model = \"jgcd\"",
                ));
            }
            out = self.positive("plan.lambda", l, "kg/s")?;
            out = self.within("plan.lambda", out, &LAMBDA)?;
        }
        Ok(out)
    }

    /// `plan.point_kp` and `plan.point_kd`: the dynamic point's gains, >= 0.
    fn point_gains(
        &self,
        model: Model,
        kp: Option<f64>,
        kd: Option<f64>,
    ) -> Result<(), SceneError> {
        let gains = [
            ("plan.point_kp", kp, "1/s^2", &GAIN_KP),
            ("plan.point_kd", kd, "1/s", &GAIN_KD),
        ];
        for (field, v, unit, span) in gains {
            if let Some(v) = v {
                if model != Model::AccDynamic {
                    return Err(
                        self.err(field, "is used only by model = \"acc-dynamic\"; remove it")
                    );
                }
                self.within(field, self.non_negative(field, v, unit)?, span)?;
            }
        }
        Ok(())
    }

    /// Rejects a rotation that moves no spacecraft: with the rotation point optimised (or moving), a
    /// formation on one line parallel to the axis; with a fixed point, every spacecraft on the axis
    /// through it. The formation is rigid, so for a sequence the line is turned by the rotations
    /// before each one.
    fn geometry(
        &self,
        sc: &[Spacecraft],
        rotations: &[Rotation],
        plan: &PlanSettings,
    ) -> Result<(), SceneError> {
        let scale = sc.iter().map(|s| s.position.amax()).fold(1.0_f64, f64::max);
        let tol = 1e-9 * scale;
        // The direction (times the farthest distance) of the line through `origin` that holds every
        // spacecraft, if there is one; zero if they are all at `origin`.
        let line = |origin: Vector3<f64>| -> Option<Vector3<f64>> {
            let (n, far) = sc
                .iter()
                .map(|s| {
                    let d = s.position - origin;
                    (d.norm(), d)
                })
                .max_by(|a, b| a.0.total_cmp(&b.0))?;
            if n.is_nan() || n <= tol {
                return Some(Vector3::zeros());
            }
            let u = far / n;
            sc.iter()
                .all(|s| {
                    let d = s.position - origin;
                    (d - u * d.dot(&u)).norm() <= tol
                })
                .then_some(far)
        };
        let fixed = match plan.rotation_point {
            RotationPointChoice::Fixed(p) if plan.model != Model::AccDynamic => Some(p),
            _ => None,
        };
        let Some(far) = line(fixed.unwrap_or(sc[0].position)) else {
            return Ok(());
        };
        let mut turned = nalgebra::Rotation3::identity();
        for (i, r) in rotations.iter().enumerate() {
            if (turned * far).cross(&r.axis).norm() <= tol {
                let after = if i == 0 {
                    ""
                } else {
                    " (as the rotations before it leave the formation)"
                };
                return Err(match fixed {
                    Some(_) => self.err(
                        "plan.rotation_point",
                        format!(
                            "every spacecraft lies on the axis of rotation[{}] through this point{after}: the rotation moves none of them; allowed: a point off the spacecraft's line, or another axis",
                            i + 1
                        ),
                    ),
                    None => self.err(
                        format!("rotation[{}].axis", i + 1),
                        format!(
                            "every spacecraft lies on one line along this axis{after}: the rotation moves none of them; allowed: an axis not parallel to the formation's line"
                        ),
                    ),
                });
            }
            turned = nalgebra::Rotation3::from_axis_angle(&r.axis, r.angle) * turned;
        }
        Ok(())
    }

    fn simulation(&self, raw: RawSimulation) -> Result<SimulationSettings, SceneError> {
        let mut integration = Integration::default();
        if let Some(s) = raw.steps {
            if !crate::limits::RK4_STEPS.contains(s as u64) {
                return Err(self.err(
                    "simulation.steps",
                    format!(
                        "is {s}; allowed: {} RK4 steps per rotation",
                        crate::limits::RK4_STEPS
                    ),
                ));
            }
            integration.steps = s;
        }
        if let Some(s) = raw.sample_every {
            if s == 0 || s > integration.steps {
                return Err(self.err(
                    "simulation.sample_every",
                    format!("is {s}; allowed: 1 to steps ({})", integration.steps),
                ));
            }
            integration.sample_every = s;
        }
        if let Some(v) = raw.tracking_kp {
            let v = self.non_negative("simulation.tracking_kp", v, "1/s^2")?;
            self.within("simulation.tracking_kp", v, &GAIN_KP)?;
        }
        if let Some(v) = raw.tracking_kd {
            let v = self.non_negative("simulation.tracking_kd", v, "1/s")?;
            self.within("simulation.tracking_kd", v, &GAIN_KD)?;
        }
        Ok(SimulationSettings {
            integration,
            tracking_kp: raw.tracking_kp,
            tracking_kd: raw.tracking_kd,
        })
    }

    fn render(&self, r: &RenderSettings) -> Result<(), SceneError> {
        if let Some(v) = r.azimuth_deg
            && !v.is_finite()
        {
            return Err(self.err(
                "render.azimuth_deg",
                format!("is {v:?}; it must be a finite angle in degrees"),
            ));
        }
        if let Some(v) = r.elevation_deg
            && !ELEVATION_DEG.contains(v)
        {
            return Err(self.err(
                "render.elevation_deg",
                format!("is {v:?}; allowed: {ELEVATION_DEG}"),
            ));
        }
        if let Some(v) = r.distance {
            self.positive("render.distance", v, "m")?;
        }
        if let Some(v) = r.fov_deg
            && !FOV_DEG.contains(v)
        {
            return Err(self.err("render.fov_deg", format!("is {v:?}; allowed: {FOV_DEG}")));
        }
        if let Some([w, h]) = r.size
            && !IMAGE_SIZE.contains((w, h))
        {
            let (lo, hi) = (IMAGE_SIZE.min.0, IMAGE_SIZE.max.0);
            return Err(self.err(
                "render.size",
                format!("is [{w}, {h}]; each side must be {lo} to {hi} pixels"),
            ));
        }
        if let Some(v) = r.fps
            && !FPS.contains(v)
        {
            return Err(self.err("render.fps", format!("is {v:?}; allowed: {FPS}")));
        }
        if let Some(v) = r.frames
            && !FRAMES.contains(v as u64)
        {
            return Err(self.err("render.frames", format!("is {v}; allowed: {FRAMES}")));
        }
        Ok(())
    }
}

/// `count` rotations with axes uniform on the sphere and angles uniform in [lo, hi] degrees, from a
/// seeded ChaCha8 generator: the same seed gives the same sequence on every machine.
pub fn random_rotations(count: usize, seed: u64, lo: f64, hi: f64, duration: f64) -> Vec<Rotation> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let axis = crate::sim::campaign::uniform_direction(&mut rng);
            let angle = lo + (hi - lo) * rng.random::<f64>();
            Rotation::from_axis_angle(axis, angle.max(1e-9), duration)
                .expect("a unit axis and an angle in range")
        })
        .collect()
}

impl Scene {
    /// Plans the scene's sequence; a rotation that cannot be planned is reported against the field
    /// that would fix it.
    pub fn plan(
        &self,
        on_rotation_done: &mut dyn FnMut(usize),
    ) -> Result<crate::sim::plan::ManeuverPlan, SceneError> {
        use crate::sim::plan::plan_fleet;
        plan_fleet(
            &self.name,
            &self.spacecraft,
            &self.rotations,
            &self.plan,
            self.simulation.integration,
            on_rotation_done,
        )
        .map_err(|e| self.plan_error(e))
    }

    /// A planning failure as an error against the field that would fix it.
    fn plan_error(&self, e: crate::sim::plan::PlanError) -> SceneError {
        use crate::sim::plan::PlanError;
        match e {
            PlanError::DurationTooShort {
                rotation,
                duration,
                tf_min,
                at_best_point,
            } => self.duration_error(rotation, duration, tf_min, at_best_point),
            PlanError::InsufficientFuel {
                rotation,
                name,
                needed,
                available,
                at_best_point,
            } => self.fuel_error(rotation, &name, needed, available, at_best_point),
            PlanError::AllOnAxis { rotation } => SceneError::new(
                &self.file,
                self.rotation_field(rotation, "axis"),
                format!(
                    "every spacecraft lies on the axis of {}: nothing would move; allowed: an axis that moves at least one spacecraft",
                    self.rotation_of(rotation)
                ),
            ),
        }
    }

    /// "the rotation" of a one-rotation scene, else "rotation k of n".
    fn rotation_of(&self, rotation: usize) -> String {
        if self.rotations.len() == 1 {
            "the rotation".to_string()
        } else {
            format!("rotation {} of {}", rotation + 1, self.rotations.len())
        }
    }

    /// A duration below t_f,min (below it eq. 12 has no root; ACC section 4 for the dynamic
    /// point), against the rotation's duration, naming the rotation point t_f,min was taken at.
    fn duration_error(
        &self,
        rotation: usize,
        duration: f64,
        tf_min: f64,
        at_best_point: bool,
    ) -> SceneError {
        let basis = if self.plan.model == Model::AccDynamic {
            "for the dynamic point (ACC section 4: the widest spread and the least tau/M)"
        } else if at_best_point {
            "at the best rotation point (the least t_f,min over every rotation point)"
        } else {
            "at the given rotation point"
        };
        let overflow = if tf_min.is_finite() {
            ""
        } else {
            " (t_f,min overflows: the formation's size, masses or thrusts are out of range)"
        };
        SceneError::new(
            &self.file,
            self.rotation_field(rotation, "duration"),
            format!(
                "is {duration:?} s, below t_f,min = {tf_min:?} s of {} {basis}; allowed: a duration >= t_f,min = {tf_min:?} s{overflow}",
                self.rotation_of(rotation)
            ),
        )
    }

    /// A tank too small for a rotation, against the fuel of spacecraft `name`; after the first
    /// rotation it says how much of the tank the earlier rotations left.
    fn fuel_error(
        &self,
        rotation: usize,
        name: &str,
        needed: f64,
        available: f64,
        at_best_point: bool,
    ) -> SceneError {
        let i = self
            .spacecraft
            .iter()
            .position(|s| s.name == name)
            .unwrap_or(0);
        let basis = if at_best_point {
            "even at the best rotation point (no rotation point keeps every tank from running dry)"
        } else {
            "at the given rotation point"
        };
        let has = if rotation == 0 {
            format!("is {available:?} kg")
        } else {
            format!(
                "is {:?} kg, of which {available:?} kg is left when {} starts",
                self.spacecraft[i].fuel,
                self.rotation_of(rotation)
            )
        };
        SceneError::new(
            &self.file,
            format!("spacecraft[{}] ({name}).fuel", i + 1),
            format!(
                "{has}, but {} needs {needed:?} kg of spacecraft {name} {basis}; allowed: enough fuel for the plan (or another rotation point or duration)",
                self.rotation_of(rotation)
            ),
        )
    }

    /// `rotation[k].field`, or `random_rotations.field` for a generated rotation (a campaign's
    /// retarget: `campaign.slew_duration`).
    fn rotation_field(&self, index: usize, field: &str) -> String {
        let explicit = self.explicit_rotations;
        if self.campaign.is_some() {
            format!(
                "campaign.slew_duration (retarget {} of the first pass)",
                index + 1
            )
        } else if index < explicit {
            format!("rotation[{}].{field}", index + 1)
        } else {
            format!(
                "random_rotations.{field} (rotation {} of the sequence)",
                index + 1
            )
        }
    }

    /// The time line to draw: the plan, or (`closed_loop`) its flight with `[simulation]`'s options.
    pub fn timeline(
        &self,
        plan: crate::sim::plan::ManeuverPlan,
        closed_loop: bool,
    ) -> Box<dyn crate::sim::snapshot::Timeline> {
        let options = self.simulation_options();
        crate::sim::timeline::maneuver_timeline(plan, closed_loop.then_some(&options))
    }

    /// The campaign's time line for `strategy` (one the scene lists), flown as `pivot campaign`
    /// flies it: in the given order the strategies are independent and only `strategy` is run;
    /// an optimised order is scored by the scene's strategies, so all of them are.
    pub fn campaign_timeline(
        &self,
        strategy: crate::sim::campaign::Strategy,
        on_retarget: &(dyn Fn() + Sync),
    ) -> Result<crate::sim::timeline::CampaignTimeline, SceneError> {
        use crate::sim::campaign::Order;
        let only = [strategy];
        let given = self
            .campaign
            .as_ref()
            .is_some_and(|c| c.order == Order::Given);
        let result = self.run_campaign(given.then_some(&only[..]), on_retarget)?;
        let (Some(spec), Some(run)) = (
            &self.campaign,
            result.runs.into_iter().find(|r| r.strategy == strategy),
        ) else {
            return Err(SceneError::new(
                &self.file,
                "campaign.strategies",
                format!("does not list \"{strategy}\"; allowed: the strategies to draw"),
            ));
        };
        Ok(crate::sim::timeline::CampaignTimeline::new(
            &self.name,
            &self.spacecraft,
            spec,
            &self.plan,
            run,
        ))
    }

    /// Refuses a closed-loop flight that keeps its samples (`--json`, the renderer, the viewer,
    /// an export, Python) when they would not fit in memory: every rotation keeps
    /// `steps / sample_every` samples of every spacecraft ([`SIMULATION_SAMPLE_ROWS_MAX`] in all).
    /// `simulate --csv` alone streams and needs no check.
    pub fn check_kept_samples(&self) -> Result<(), SceneError> {
        let Integration {
            steps,
            sample_every,
        } = self.simulation.integration;
        // The engine's steps (each phase rounded, at least one) and its samples: one at the
        // start, one every `sample_every` steps and one at each phase's end.
        let steps_flown = steps.max(3) as u64 + 3;
        let per_rotation = steps_flown / sample_every.max(1) as u64 + 4;
        let (n, rotations) = (
            self.spacecraft.len() as u64,
            self.rotations.len().max(1) as u64,
        );
        let rows = per_rotation.saturating_mul(n).saturating_mul(rotations);
        if rows <= SIMULATION_SAMPLE_ROWS_MAX {
            return Ok(());
        }
        let per_rotation_max = SIMULATION_SAMPLE_ROWS_MAX / (n * rotations).max(1);
        let hint = match steps_flown.checked_div(per_rotation_max.saturating_sub(4)) {
            Some(e) if e < steps as u64 => format!("raise it to at least {} or ", e + 1),
            _ => String::new(),
        };
        let gb = rows as f64 * std::mem::size_of::<SampleSpacecraft>() as f64 / 1e9;
        Err(SceneError::new(
            &self.file,
            "simulation.sample_every",
            format!(
                "a closed-loop flight would keep {per_rotation} samples of {n} spacecraft \
                 for each of {rotations} rotation(s) ({rows} in all, about {gb:.1} GB); at most \
                 {SIMULATION_SAMPLE_ROWS_MAX} are kept: {hint}fly fewer spacecraft",
            ),
        ))
    }

    /// Closed-loop options from `[simulation]`.
    pub fn simulation_options(&self) -> crate::sim::closed_loop::SimulationOptions {
        crate::sim::closed_loop::SimulationOptions {
            integration: self.simulation.integration,
            tracking_kp: self.simulation.tracking_kp,
            tracking_kd: self.simulation.tracking_kd,
        }
    }
}

/// `[campaign]`: its fields checked one by one; its first pass as the scene's rotations.
impl Validator<'_> {
    /// The rotations and the campaign: a scene has `[campaign]` or rotations, never both.
    fn schedule(
        &self,
        (listed, random): (&[RawRotation], Option<&RawRandomRotations>),
        campaign: Option<&RawCampaign>,
        sc: &[Spacecraft],
        plan: &PlanSettings,
    ) -> Result<(Vec<Rotation>, Option<CampaignSpec>), SceneError> {
        let Some(c) = campaign else {
            return Ok((self.rotations(listed, random, plan)?, None));
        };
        if !listed.is_empty() || random.is_some() {
            return Err(self.err(
                "campaign",
                "a scene has either [campaign] or [[rotation]]/[random_rotations], never both; remove one",
            ));
        }
        let spec = self.campaign(c, sc, plan)?;
        Ok((first_pass(&spec), Some(spec)))
    }

    fn campaign(
        &self,
        c: &RawCampaign,
        sc: &[Spacecraft],
        plan: &PlanSettings,
    ) -> Result<CampaignSpec, SceneError> {
        if plan.model == Model::AccDynamic {
            return Err(self.err("plan.model", CampaignError::DynamicModel.to_string()));
        }
        let order = self.choice("campaign.order", c.order.as_deref().unwrap_or("given"))?;
        let roll = self.choice("campaign.roll", c.roll.as_deref().unwrap_or("minimal"))?;
        Ok(CampaignSpec {
            boresight: self.direction("campaign.boresight", c.boresight)?,
            targets: self.targets(c)?,
            slew_duration: self.within(
                "campaign.slew_duration",
                self.positive("campaign.slew_duration", c.slew_duration, "s")?,
                &DURATION_S,
            )?,
            reserve: self.reserve(c.reserve.unwrap_or(0.0), sc)?,
            repeat: c.repeat.unwrap_or(false),
            order,
            roll,
            strategies: self.strategies(c.strategies.as_deref())?,
        })
    }

    /// A direction: finite and not zero (normalised).
    fn direction(
        &self,
        field: &str,
        v: [f64; 3],
    ) -> Result<nalgebra::Unit<Vector3<f64>>, SceneError> {
        let v = self.finite3(field, v, "a direction")?;
        let n = v.norm();
        if !(n.is_finite() && n > 1e-12) {
            return Err(self.err(
                field,
                format!("is {:?}; it must be a non-zero direction", [v.x, v.y, v.z]),
            ));
        }
        Ok(nalgebra::Unit::new_normalize(v))
    }

    /// `targets` then `random_targets`: at least one, at most `MAX_ROTATIONS`.
    fn targets(&self, c: &RawCampaign) -> Result<Vec<nalgebra::Unit<Vector3<f64>>>, SceneError> {
        let mut out = Vec::new();
        for (i, t) in c.targets.iter().flatten().enumerate() {
            out.push(self.direction(&format!("campaign.targets[{}]", i + 1), *t)?);
        }
        if let Some(r) = &c.random_targets {
            if !CAMPAIGN_TARGETS.contains(r.count as u64) {
                return Err(self.err(
                    "campaign.random_targets.count",
                    format!("is {}; allowed: {CAMPAIGN_TARGETS}", r.count),
                ));
            }
            out.extend(random_targets(r.count, r.seed));
        }
        if out.is_empty() {
            return Err(self.err(
                "campaign.targets",
                "none given; give targets, random_targets or both",
            ));
        }
        if !CAMPAIGN_TARGETS.contains(out.len() as u64) {
            return Err(self.err(
                "campaign.targets",
                format!("{} given; allowed: {CAMPAIGN_TARGETS}", out.len()),
            ));
        }
        Ok(out)
    }

    /// The reserve: >= 0 and below every spacecraft's fuel.
    fn reserve(&self, reserve: f64, sc: &[Spacecraft]) -> Result<f64, SceneError> {
        let reserve = self.non_negative("campaign.reserve", reserve, "kg")?;
        let reserve = self.within("campaign.reserve", reserve, &FUEL_KG)?;
        let least = sc.iter().min_by(|a, b| a.fuel.total_cmp(&b.fuel));
        match least {
            Some(s) if reserve > 0.0 && reserve >= s.fuel => Err(self.err(
                "campaign.reserve",
                format!(
                    "is {reserve:?} kg; it must be below every spacecraft's fuel ({} has {:?} kg)",
                    s.name, s.fuel
                ),
            )),
            _ => Ok(reserve),
        }
    }

    /// The strategies: default every one that applies; each at most once; not "dynamic".
    fn strategies(&self, words: Option<&[String]>) -> Result<Vec<Strategy>, SceneError> {
        let field = "campaign.strategies";
        let Some(words) = words else {
            return Ok(vec![
                Strategy::Centroid,
                Strategy::MinFuel,
                Strategy::Equalised,
            ]);
        };
        if words.is_empty() {
            return Err(self.err(
                field,
                "is empty; give at least one of \"centroid\", \"min-fuel\", \"equalised\"",
            ));
        }
        let mut out = Vec::new();
        for w in words {
            let s: Strategy = self.choice(field, w)?;
            if s == Strategy::Dynamic {
                return Err(self.err(field, CampaignError::DynamicNotAvailable.to_string()));
            }
            if out.contains(&s) {
                return Err(self.err(field, format!("lists \"{s}\" twice; give each once")));
            }
            out.push(s);
        }
        Ok(out)
    }
}

/// The campaign's first pass in the given order with the minimal roll, as rotations (empty
/// retargets left out): what `pivot plan`, `render` and `view` show of a campaign scene.
fn first_pass(spec: &CampaignSpec) -> Vec<Rotation> {
    let mut b = spec.boresight;
    let mut out = Vec::new();
    for t in &spec.targets {
        if let Some((axis, angle)) = minimal_rotation(&b, t) {
            let r = nalgebra::Rotation3::from_axis_angle(&axis, angle);
            b = nalgebra::Unit::new_normalize(r * b.into_inner());
            out.push(Rotation {
                axis,
                angle,
                duration: spec.slew_duration,
            });
        }
    }
    out
}

impl Scene {
    /// Runs the scene's campaign (`strategies`: the scene's when None); a slew too short for every
    /// rotation point is an error against `campaign.slew_duration`.
    pub fn run_campaign(
        &self,
        strategies: Option<&[Strategy]>,
        on_retarget: &(dyn Fn() + Sync),
    ) -> Result<CampaignResult, SceneError> {
        let Some(spec) = &self.campaign else {
            return Err(SceneError::new(
                &self.file,
                "campaign",
                "the scene has no [campaign] table; add one (docs/campaigns.md)",
            ));
        };
        let mut spec = spec.clone();
        if let Some(s) = strategies {
            spec.strategies = s.to_vec();
        }
        crate::sim::campaign::run_campaign(
            &self.spacecraft,
            &spec,
            &self.plan,
            self.simulation.integration,
            on_retarget,
        )
        .map_err(|e| self.campaign_error(e))
    }

    fn campaign_error(&self, e: CampaignError) -> SceneError {
        let field = match e {
            CampaignError::SlewTooShort {
                duration, tf_min, ..
            } => {
                return SceneError::new(
                    &self.file,
                    "campaign.slew_duration",
                    format!(
                        "is {duration:?} s: {e}; allowed: a slew_duration >= t_f,min = {tf_min:?} s"
                    ),
                );
            }
            CampaignError::DynamicNotAvailable => "campaign.strategies",
            CampaignError::DynamicModel => "plan.model",
            CampaignError::NoTargets => "campaign.targets",
            CampaignError::AllOnAxis { .. } => "campaign.targets",
        };
        SceneError::new(&self.file, field, e.to_string())
    }
}

/// `[dispersions]`: the 1-sigma errors of `pivot montecarlo` (docs/montecarlo.md).
#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct RawDispersions {
    runs: Option<u64>,
    seed: Option<u64>,
    thrust_scale: Option<f64>,
    thrust_misalignment_deg: Option<f64>,
    mass: Option<f64>,
    fuel: Option<f64>,
    burn_rate: Option<f64>,
    position_noise: Option<f64>,
    velocity_noise: Option<f64>,
    initial_position: Option<f64>,
    initial_velocity: Option<f64>,
    distribution: Option<String>,
}

/// `[environment]`: the dynamics the closed loop flies in.
#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct RawEnvironment {
    dynamics: Option<String>,
    mean_motion: Option<f64>,
    orbit_radius: Option<f64>,
}

/// What a field of `[dispersions]` or `[environment]` accepts, for type errors.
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
        ("environment", "dynamics") => "\"free\" or \"hill\"",
        ("environment", "mean_motion") => "a number from 0 to 0.01 (rad/s)",
        ("environment", "orbit_radius") => "a number from 6378137 to 10000000000 (m)",
        _ => return None,
    })
}

/// `[dispersions]` and `[environment]`, each value checked against `limits`.
impl Validator<'_> {
    fn montecarlo(
        &self,
        d: Option<RawDispersions>,
        e: Option<RawEnvironment>,
    ) -> Result<MonteCarloSpec, SceneError> {
        let d = d.unwrap_or_default();
        let mut spec = MonteCarloSpec::default();
        if let Some(runs) = d.runs {
            spec.runs = MC_RUNS
                .check(runs)
                .map_err(|r| self.err("dispersions.runs", format!("is {runs}; allowed: {r}")))?;
        }
        spec.seed = d.seed.unwrap_or(0);
        spec.dispersions = self.dispersions(&d)?;
        spec.dynamics = self.dynamics(e.unwrap_or_default())?;
        Ok(spec)
    }

    fn dispersions(&self, d: &RawDispersions) -> Result<Dispersions, SceneError> {
        let check = |name: &str, v: Option<f64>, span: Span| -> Result<f64, SceneError> {
            let Some(v) = v else { return Ok(0.0) };
            span.check(v).map_err(|r| {
                self.err(
                    format!("dispersions.{name}"),
                    format!("is {v:?}; allowed: {r}"),
                )
            })
        };
        let mut out = Dispersions {
            thrust_scale: check("thrust_scale", d.thrust_scale, DISPERSION_RELATIVE)?,
            thrust_misalignment_deg: check(
                "thrust_misalignment_deg",
                d.thrust_misalignment_deg,
                DISPERSION_MISALIGNMENT_DEG,
            )?,
            mass: check("mass", d.mass, DISPERSION_RELATIVE)?,
            fuel: check("fuel", d.fuel, DISPERSION_RELATIVE)?,
            burn_rate: check("burn_rate", d.burn_rate, DISPERSION_RELATIVE)?,
            position_noise: check("position_noise", d.position_noise, DISPERSION_POSITION)?,
            velocity_noise: check("velocity_noise", d.velocity_noise, DISPERSION_VELOCITY)?,
            initial_position: check("initial_position", d.initial_position, DISPERSION_POSITION)?,
            initial_velocity: check("initial_velocity", d.initial_velocity, DISPERSION_VELOCITY)?,
            ..Dispersions::NONE
        };
        if let Some(w) = d.distribution.as_deref() {
            out.distribution = self.choice("dispersions.distribution", w)?;
        }
        Ok(out)
    }

    fn dynamics(&self, e: RawEnvironment) -> Result<Dynamics, SceneError> {
        let kind = match e.dynamics.as_deref() {
            Some(w) => self.choice("environment.dynamics", w)?,
            None => DynamicsKind::Free,
        };
        let given = |name: &str| -> SceneError {
            self.err(
                format!("environment.{name}"),
                "needs dynamics = \"hill\" (free space has no reference orbit)",
            )
        };
        let n = match (e.mean_motion, e.orbit_radius) {
            (Some(_), Some(_)) => {
                return Err(self.err(
                    "environment.orbit_radius",
                    "give mean_motion or orbit_radius, not both",
                ));
            }
            (Some(n), None) => MEAN_MOTION.check(n).map_err(|r| {
                self.err("environment.mean_motion", format!("is {n:?}; allowed: {r}"))
            })?,
            (None, Some(r)) => mean_motion_of_radius(ORBIT_RADIUS.check(r).map_err(|a| {
                self.err(
                    "environment.orbit_radius",
                    format!("is {r:?}; allowed: {a}"),
                )
            })?),
            (None, None) if kind == DynamicsKind::Hill => {
                return Err(self.err(
                    "environment.mean_motion",
                    "dynamics = \"hill\" needs mean_motion (rad/s) or orbit_radius (m)",
                ));
            }
            (None, None) => 0.0,
        };
        match kind {
            DynamicsKind::Free if e.mean_motion.is_some() => Err(given("mean_motion")),
            DynamicsKind::Free if e.orbit_radius.is_some() => Err(given("orbit_radius")),
            DynamicsKind::Free => Ok(Dynamics::Free),
            DynamicsKind::Hill => Ok(Dynamics::Hill { mean_motion: n }),
        }
    }
}

// ---- `[export]`: the scene placed in time and space for `pivot export` (docs/exports.md) ----

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawExport {
    epoch: Option<String>,
    center_name: Option<String>,
    ref_frame: Option<String>,
    origin: Option<[f64; 3]>,
}

/// An instant in UTC, whole microseconds since 1970-01-01T00:00:00 (no leap seconds: the scene's
/// time is uniform, and CCSDS UTC epochs are written as civil date and time).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Epoch {
    pub micros: i64,
}

const MICROS_PER_DAY: i64 = 86_400_000_000;

/// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's days_from_civil).
pub fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let doy = (153 * (m + if m > 2 { -3 } else { 9 }) + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// The date (y, m, d) of a day count since 1970-01-01: the inverse of [`days_from_civil`].
pub fn civil_from_days(z: i64) -> (i64, i64, i64) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

impl Epoch {
    /// 2000-01-01T12:00:00 UTC: the default (J2000's civil noon, read as UTC).
    pub const DEFAULT: Epoch = Epoch {
        micros: 946_728_000_000_000,
    };

    /// `YYYY-MM-DDTHH:MM:SS[.fraction][Z]` (ISO 8601 extended form, UTC, years 1000 to 9999, up to
    /// 9 digits of fraction rounded to the microsecond); None for anything else.
    pub fn parse(text: &str) -> Option<Epoch> {
        let t = text.strip_suffix('Z').unwrap_or(text);
        let b = t.as_bytes();
        if b.len() < 19 || [b[4], b[7], b[10], b[13], b[16]] != *b"--T::" {
            return None;
        }
        let num = |r: std::ops::Range<usize>| -> Option<i64> {
            let s = t.get(r)?;
            s.bytes()
                .all(|c| c.is_ascii_digit())
                .then(|| s.parse().ok())?
        };
        let (y, mo, d) = (num(0..4)?, num(5..7)?, num(8..10)?);
        let (h, mi, s) = (num(11..13)?, num(14..16)?, num(17..19)?);
        let micros = Epoch::fraction(&t[19..])?;
        let month_days = days_from_civil(y + (mo / 12), mo % 12 + 1, 1) - days_from_civil(y, mo, 1);
        let valid = (1000..=9999).contains(&y)
            && (1..=12).contains(&mo)
            && d >= 1
            && d <= month_days
            && h < 24
            && mi < 60
            && s < 60;
        let secs = (days_from_civil(y, mo, d) * 86_400) + h * 3600 + mi * 60 + s;
        valid.then_some(Epoch {
            micros: secs * 1_000_000 + micros,
        })
    }

    /// `.ddd` (1 to 9 digits) as microseconds, rounded; "" as 0.
    fn fraction(f: &str) -> Option<i64> {
        if f.is_empty() {
            return Some(0);
        }
        let digits = f.strip_prefix('.')?;
        if digits.is_empty() || digits.len() > 9 || !digits.bytes().all(|c| c.is_ascii_digit()) {
            return None;
        }
        let nanos: i64 = format!("{digits:0<9}").parse().ok()?;
        Some((nanos + 500) / 1000)
    }

    /// The instant `t` seconds later, rounded to the microsecond.
    pub fn after(self, t: f64) -> Epoch {
        Epoch {
            micros: self.micros + (t * 1e6).round() as i64,
        }
    }

    /// `YYYY-MM-DDTHH:MM:SS.ffffff` (no zone letter: CCSDS declares the time system apart).
    pub fn iso(self) -> String {
        let days = self.micros.div_euclid(MICROS_PER_DAY);
        let us = self.micros.rem_euclid(MICROS_PER_DAY);
        let (y, m, d) = civil_from_days(days);
        let s = us / 1_000_000;
        format!(
            "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}.{:06}",
            s / 3600,
            s / 60 % 60,
            s % 60,
            us % 1_000_000
        )
    }
}

/// The inertial CCSDS reference frames a free-space scene may be placed in (`[export].ref_frame`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RefFrame {
    Icrf,
    Eme2000,
    Gcrf,
}

crate::sim::model::named_choice!(RefFrame {
    Icrf => "ICRF",
    Eme2000 => "EME2000",
    Gcrf => "GCRF",
});

/// `[export]`, validated, with the defaults of docs/exports.md.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportSettings {
    /// UTC of t = 0.
    pub epoch: Epoch,
    /// CCSDS CENTER_NAME: the body or virtual point at the frame's origin.
    pub center_name: String,
    pub ref_frame: RefFrame,
    /// Where the scene's origin lies in that frame (m).
    pub origin: Vector3<f64>,
}

impl Default for ExportSettings {
    fn default() -> Self {
        ExportSettings {
            epoch: Epoch::DEFAULT,
            center_name: "FORMATION".into(),
            ref_frame: RefFrame::Icrf,
            origin: Vector3::zeros(),
        }
    }
}

impl Validator<'_> {
    fn export(&self, raw: Option<&RawExport>) -> Result<ExportSettings, SceneError> {
        let mut out = ExportSettings::default();
        let Some(raw) = raw else { return Ok(out) };
        if let Some(e) = &raw.epoch {
            out.epoch = Epoch::parse(e).ok_or_else(|| {
                self.err(
                    "export.epoch",
                    format!("is {e:?}; allowed: an ISO 8601 UTC date and time YYYY-MM-DDTHH:MM:SS[.fraction][Z], years 1000 to 9999"),
                )
            })?;
        }
        if let Some(c) = &raw.center_name {
            let ok = c.len() <= EXPORT_NAME_LEN
                && c.bytes().next().is_some_and(|b| b.is_ascii_uppercase())
                && c.bytes()
                    .all(|b| b.is_ascii_uppercase() || b.is_ascii_digit() || b" _-".contains(&b));
            if !ok {
                return Err(self.err("export.center_name", format!("is {c:?}; allowed: 1 to {EXPORT_NAME_LEN} characters A-Z, 0-9, space, '_' or '-', starting with a letter (a CCSDS CENTER_NAME such as EARTH)")));
            }
            out.center_name = c.clone();
        }
        if let Some(r) = &raw.ref_frame {
            out.ref_frame = self.choice("export.ref_frame", r)?;
        }
        if let Some(o) = raw.origin {
            out.origin = self.finite3("export.origin", o, "m")?;
            if !EXPORT_ORIGIN.contains(out.origin.norm()) {
                return Err(self.err(
                    "export.origin",
                    format!(
                        "is {o:?}, {:?} m from the frame's centre; allowed: {EXPORT_ORIGIN}",
                        out.origin.norm()
                    ),
                ));
            }
        }
        Ok(out)
    }
}

impl Validator<'_> {
    /// Sets each spacecraft's position from [`SceneEdit::Positions`]: one for each spacecraft,
    /// the listed ones first, then the drawn ones.
    fn replace_positions(
        &self,
        listed: &mut [RawSpacecraftFields],
        drawn: &mut [[f64; 3]],
        positions: &[[f64; 3]],
    ) -> Result<(), SceneError> {
        if positions.len() != listed.len() + drawn.len() {
            return Err(self.err(
                "spacecraft.position",
                format!(
                    "{} positions given for {} spacecraft; allowed: one [x, y, z] for each",
                    positions.len(),
                    listed.len() + drawn.len()
                ),
            ));
        }
        let (first, rest) = positions.split_at(listed.len());
        for (s, p) in listed.iter_mut().zip(first) {
            s.position = Some(*p);
        }
        drawn.copy_from_slice(rest);
        Ok(())
    }
}
