//! Standard interchange files of a maneuver (docs/exports.md): CCSDS OEM 2.0 and AEM 1.0 (KVN),
//! CZML for Cesium and binary glTF 2.0. Every format writes the same [`Track`]: the timeline
//! sampled once, with its phase boundaries and both ends always among the sample times. The
//! HTML replay (`--format html`) is the renderer's own page (`crate::render::web`), sampled at
//! the same times ([`timeline_samples`]).

mod aem;
mod czml;
mod format;
mod gltf;
mod header;
mod oem;
mod track;

pub use format::{ExportFormat, write};
pub use header::{Header, Style};
pub use track::{ExportError, Track, campaign_track, timeline_samples, track};
