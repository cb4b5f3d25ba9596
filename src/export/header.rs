//! What every file writer is handed besides the track: the `[export]` settings, the renderer's
//! style and the creation date, and the CCSDS form of a name.

use crate::scene::ExportSettings;

/// How the renderer draws the bodies, handed in by the caller (this layer does not read the
/// renderer): one sRGB colour per spacecraft, the body radius (m) and the maneuver's radius about
/// its centre (m), the half-length of the axis drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct Style {
    pub colors: Vec<[f32; 3]>,
    /// The rotation point's and the axis's colours (sRGB), as the renderer draws them.
    pub point_color: [f32; 3],
    pub axis_color: [f32; 3],
    pub sphere_radius: f64,
    pub radius: f64,
}

/// What a file needs besides the track.
pub struct Header<'a> {
    pub settings: &'a ExportSettings,
    pub style: &'a Style,
    /// UTC of writing (CCSDS CREATION_DATE), in microseconds since 1970.
    pub created: crate::scene::Epoch,
}

/// The name of a spacecraft as a CCSDS value: one line, no leading or trailing blanks.
pub(super) fn kvn_value(s: &str) -> String {
    let v: String = s
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    let v = v.trim();
    if v.is_empty() {
        "UNNAMED".into()
    } else {
        v.to_string()
    }
}
