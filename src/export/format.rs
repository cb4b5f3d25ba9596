//! Which file format a track is written in, and the writer of each.

use std::io::Write;

use super::header::Header;
use super::track::Track;
use super::{aem, czml, gltf, oem};
use crate::sim::model::UnknownName;

/// The file formats of `pivot export --format`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportFormat {
    Oem,
    Aem,
    Czml,
    Gltf,
    /// A self-contained HTML page that plays the maneuver (the renderer's web page).
    Html,
}

crate::sim::model::named_choice!(ExportFormat {
    Oem => "oem",
    Aem => "aem",
    Czml => "czml",
    Gltf => "gltf",
    Html => "html",
});

/// Writes the track in `format`; an HTML replay is the renderer's page, written from its
/// timeline instead (`crate::render::web`).
pub fn write(
    format: ExportFormat,
    track: &Track,
    header: &Header,
    w: &mut dyn Write,
) -> std::io::Result<()> {
    match format {
        ExportFormat::Oem => oem::write(track, header, w),
        ExportFormat::Aem => aem::write(track, header, w),
        ExportFormat::Czml => czml::write(track, header, w),
        ExportFormat::Gltf => gltf::write(track, header, w),
        ExportFormat::Html => Err(std::io::Error::other(
            "an HTML replay is written from its timeline, not a track",
        )),
    }
}
