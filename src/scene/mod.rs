//! Scene files (`scenes/*.toml`): parsing with serde (unknown fields rejected), validation with
//! messages that name the file, the field and what is allowed, and conversion to the core's types.
//! The format is documented field by field in `docs/scenes.md`.
//!
//! A scene is read in two steps. The text deserialises into the raw tables (`raw.rs`: every field
//! as written, most of them optional); the validator (`validate/`, one file per table) checks each
//! field against `crate::limits` and builds the core's types, and the [`Scene`]
//! (`validated.rs`) holds the result and plans, flies and runs it. The files:
//!
//! - `raw.rs`: what the TOML deserialises into;
//! - `validate/`: the checks, table by table (`spacecraft`, `formation`, `rotations`, `plan`,
//!   `environment`, `campaign`, `simulation`, `render`, `dispersions`, `export`; the shared
//!   checks in `checks`);
//! - `validated.rs`: [`Scene`], its constructors and what it runs, with the core's failures
//!   reported against the field that would fix them;
//! - `settings.rs`: the validated `[simulation]`, `[render]` and `[export]` tables;
//! - `epoch.rs`: the UTC instants of `[export]`;
//! - `error.rs`: [`SceneError`], and where in the text a TOML or serde error lies;
//! - `hints.rs`: what each field accepts, for type errors.

mod epoch;
mod error;
mod hints;
mod raw;
mod settings;
mod validate;
mod validated;

pub use epoch::{Epoch, civil_from_days, days_from_civil};
pub use error::SceneError;
pub use settings::{ExportSettings, RefFrame, RenderSettings, SimulationSettings};
pub use validate::{MAX_ROTATIONS, MAX_SPACECRAFT, random_rotations};
pub use validated::{DEFAULT_SCENE, DEFAULT_SCENE_NAME, Scene, SceneEdit};
