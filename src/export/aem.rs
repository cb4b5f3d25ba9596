//! CCSDS 504.0-B-1 Attitude Ephemeris Message, version 1.0, KVN: the rigid formation's attitude
//! as one QUATERNION segment.

use std::io::Write;

use super::header::{Header, kvn_value};
use super::track::Track;

/// Frame A is the `[export]` frame (the scene's axes), frame B the formation's body frame
/// (`SC_BODY_1`, equal to A at t = 0); ATTITUDE_DIR = A2B: the quaternion turns A's axes onto B's,
/// the same quaternion as the active rotation of the scene's `[[rotation]]` (x, y, z, w), written
/// scalar last (QUATERNION_TYPE = LAST).
pub(super) fn write(track: &Track, h: &Header, w: &mut dyn Write) -> std::io::Result<()> {
    let s = h.settings;
    let epoch = |t: f64| s.epoch.after(t).iso();
    let name = kvn_value(&track.scene_name);
    writeln!(w, "CCSDS_AEM_VERS = 1.0")?;
    writeln!(w, "CREATION_DATE = {}", h.created.iso())?;
    writeln!(w, "ORIGINATOR = pivot")?;
    writeln!(w)?;
    writeln!(w, "META_START")?;
    writeln!(
        w,
        "COMMENT the formation as one rigid body, relative to the scene frame"
    )?;
    writeln!(w, "OBJECT_NAME = {name}")?;
    writeln!(w, "OBJECT_ID = {name}")?;
    writeln!(w, "CENTER_NAME = {}", s.center_name)?;
    writeln!(w, "REF_FRAME_A = {}", s.ref_frame)?;
    writeln!(w, "REF_FRAME_B = SC_BODY_1")?;
    writeln!(w, "ATTITUDE_DIR = A2B")?;
    writeln!(w, "TIME_SYSTEM = UTC")?;
    writeln!(w, "START_TIME = {}", epoch(0.0))?;
    writeln!(
        w,
        "STOP_TIME = {}",
        epoch(*track.times.last().unwrap_or(&0.0))
    )?;
    writeln!(w, "ATTITUDE_TYPE = QUATERNION")?;
    writeln!(w, "QUATERNION_TYPE = LAST")?;
    writeln!(w, "META_STOP")?;
    writeln!(w)?;
    writeln!(w, "DATA_START")?;
    for (k, &t) in track.times.iter().enumerate() {
        let q = track.attitude[k].quaternion();
        let z = |x: f64| x + 0.0;
        writeln!(
            w,
            "{} {:.15} {:.15} {:.15} {:.15}",
            epoch(t),
            z(q.i),
            z(q.j),
            z(q.k),
            z(q.w)
        )?;
    }
    writeln!(w, "DATA_STOP")
}
