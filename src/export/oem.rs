//! CCSDS 502.0-B-2 Orbit Ephemeris Message, version 2.0, KVN: one segment per spacecraft.

use std::io::Write;

use nalgebra::Vector3;

use super::header::{Header, kvn_value};
use super::track::Track;

/// Positions in km and velocities in km/s (the standard's units), in the `[export]` frame: the
/// scene's position plus `origin`.
pub(super) fn write(track: &Track, h: &Header, w: &mut dyn Write) -> std::io::Result<()> {
    let s = h.settings;
    let epoch = |t: f64| s.epoch.after(t).iso();
    let (start, stop) = (epoch(0.0), epoch(*track.times.last().unwrap_or(&0.0)));
    writeln!(w, "CCSDS_OEM_VERS = 2.0")?;
    writeln!(w, "COMMENT pivot: {}", kvn_value(&track.scene_name))?;
    writeln!(w, "CREATION_DATE = {}", h.created.iso())?;
    writeln!(w, "ORIGINATOR = pivot")?;
    for (i, name) in track.names.iter().enumerate() {
        let name = kvn_value(name);
        writeln!(w)?;
        writeln!(w, "META_START")?;
        writeln!(w, "OBJECT_NAME = {name}")?;
        writeln!(w, "OBJECT_ID = {name}")?;
        writeln!(w, "CENTER_NAME = {}", s.center_name)?;
        writeln!(w, "REF_FRAME = {}", s.ref_frame)?;
        writeln!(w, "TIME_SYSTEM = UTC")?;
        writeln!(w, "START_TIME = {start}")?;
        writeln!(w, "STOP_TIME = {stop}")?;
        writeln!(w, "META_STOP")?;
        writeln!(w)?;
        for (k, &t) in track.times.iter().enumerate() {
            // Adding 0 turns -0 into 0.
            let p = (track.positions[k][i] + s.origin) / 1000.0 + Vector3::zeros();
            let v = track.velocities[k][i] / 1000.0 + Vector3::zeros();
            writeln!(
                w,
                "{} {:.12} {:.12} {:.12} {:.15} {:.15} {:.15}",
                epoch(t),
                p.x,
                p.y,
                p.z,
                v.x,
                v.y,
                v.z
            )?;
        }
    }
    Ok(())
}
