//! CZML (Cesium): a document packet with the clock over the maneuver, one packet per spacecraft,
//! the rotation point, and the axis as a polyline between two moving ends.

use std::io::Write;

use nalgebra::Vector3;
use serde_json::{Value, json};

use super::header::Header;
use super::track::Track;

fn rgba(c: [f32; 3]) -> Value {
    let b = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    json!({ "rgba": [b(c[0]), b(c[1]), b(c[2]), 255] })
}

/// Sampled positions in metres, INERTIAL (Cesium's ICRF axes about the Earth's centre): the
/// scene's position plus `[export].origin`, seconds from the epoch.
fn sampled(track: &Track, h: &Header, at: impl Fn(usize) -> Vector3<f64>) -> Value {
    let mut c = Vec::with_capacity(track.times.len() * 4);
    for (k, &t) in track.times.iter().enumerate() {
        let p = at(k) + h.settings.origin;
        c.extend([t, p.x, p.y, p.z]);
    }
    json!({
        "epoch": format!("{}Z", h.settings.epoch.iso()),
        "referenceFrame": "INERTIAL",
        "interpolationAlgorithm": "LAGRANGE",
        "interpolationDegree": 1,
        "cartesian": c,
    })
}

/// Pixel size of a spacecraft's point (the rotation point's is 0.6 of it, as its ball is smaller).
const POINT_PX: f64 = 10.0;

/// Spacecraft `i`: its sampled position, point, label and path in its renderer colour.
fn spacecraft(track: &Track, h: &Header, i: usize, interval: &str) -> Value {
    let name = &track.names[i];
    let color = rgba(
        h.style
            .colors
            .get(i)
            .copied()
            .unwrap_or(h.style.point_color),
    );
    json!({
        "id": format!("spacecraft/{i}"),
        "name": name,
        "availability": interval,
        "position": sampled(track, h, |k| track.positions[k][i]),
        "point": { "color": color, "pixelSize": POINT_PX },
        "label": { "text": name, "fillColor": color, "pixelOffset": { "cartesian2": [12.0, 0.0] } },
        "path": {
            "material": { "solidColor": { "color": color } },
            "width": 1.5,
            "leadTime": 0.0,
            "trailTime": track.times.last().copied().unwrap_or(0.0),
        },
    })
}

/// The CZML document as JSON values, in packet order.
pub(super) fn packets(track: &Track, h: &Header) -> Vec<Value> {
    let start = format!("{}Z", h.settings.epoch.iso());
    let duration = *track.times.last().unwrap_or(&0.0);
    let stop = format!("{}Z", h.settings.epoch.after(duration).iso());
    let interval = format!("{start}/{stop}");
    let mut out = vec![json!({
        "id": "document",
        "name": track.scene_name,
        "version": "1.0",
        "clock": {
            "interval": interval,
            "currentTime": start,
            "multiplier": 1.0,
            "range": "LOOP_STOP",
            "step": "SYSTEM_CLOCK_MULTIPLIER",
        },
    })];
    for i in 0..track.names.len() {
        out.push(spacecraft(track, h, i, &interval));
    }
    let (point, axis) = (rgba(h.style.point_color), rgba(h.style.axis_color));
    out.push(json!({
        "id": "rotation-point",
        "name": "rotation point",
        "availability": interval,
        "position": sampled(track, h, |k| track.rotation_point[k]),
        "point": { "color": point, "pixelSize": POINT_PX * 0.6 },
    }));
    let l = h.style.radius;
    for (id, sign) in [("axis/-", -1.0), ("axis/+", 1.0)] {
        out.push(json!({
            "id": id,
            "availability": interval,
            "position": sampled(track, h, |k| track.rotation_point[k] + track.axis[k] * (sign * l)),
        }));
    }
    out.push(json!({
        "id": "axis",
        "name": "rotation axis",
        "availability": interval,
        "polyline": {
            "positions": { "references": ["axis/-#position", "axis/+#position"] },
            "width": 2.0,
            "arcType": "NONE",
            "material": { "solidColor": { "color": axis } },
        },
    }));
    out
}

pub(super) fn write(track: &Track, h: &Header, w: &mut dyn Write) -> std::io::Result<()> {
    serde_json::to_writer(&mut *w, &packets(track, h)).map_err(std::io::Error::other)?;
    writeln!(w)
}
