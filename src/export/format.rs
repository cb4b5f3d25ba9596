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
}

crate::sim::model::named_choice!(ExportFormat {
    Oem => "oem",
    Aem => "aem",
    Czml => "czml",
    Gltf => "gltf",
});

/// Writes the track in `format`.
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
    }
}
