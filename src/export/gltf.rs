//! Binary glTF 2.0 (.glb): a low-poly sphere node per spacecraft and for the rotation point, the
//! axis of each rotation as a line, one LINEAR animation of translations. Metres, y-up: glTF
//! (x, y, z) = scene (x, z, -y), a proper rotation (right-handed stays right-handed).

use std::io::Write;

use nalgebra::Vector3;
use serde_json::{Value, json};

use super::header::Header;
use super::track::Track;

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_SHORT: u32 = 5123;
/// Bands and segments of the unit sphere: 80 triangles (a fan of 8 at each pole, 16 in each of
/// the 4 bands between), round enough at a body's size.
const RINGS: usize = 6;
const SEGMENTS: usize = 8;

/// The scene's z-up vector in glTF's y-up axes.
fn y_up(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.z as f32, -v.y as f32]
}

/// sRGB to linear (glTF's baseColorFactor is linear).
fn linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The binary chunk and the JSON that describes it, built together.
#[derive(Default)]
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Builder {
    /// Appends `bytes` as a 4-byte-aligned buffer view; returns its index.
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut v = json!({ "buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len() });
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    /// Floats as an accessor of `kind` ("SCALAR", "VEC3") with min and max per component.
    fn floats(&mut self, data: &[f32], kind: &str, width: usize, target: Option<u32>) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes, target);
        let mut min = vec![f32::INFINITY; width];
        let mut max = vec![f32::NEG_INFINITY; width];
        for c in data.chunks(width) {
            for j in 0..width {
                min[j] = min[j].min(c[j]);
                max[j] = max[j].max(c[j]);
            }
        }
        self.accessors.push(json!({
            "bufferView": view, "componentType": FLOAT, "count": data.len() / width,
            "type": kind, "min": min, "max": max,
        }));
        self.accessors.len() - 1
    }

    fn indices(&mut self, data: &[u16]) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|x| x.to_le_bytes()).collect();
        let view = self.view(&bytes, Some(ELEMENT_ARRAY_BUFFER));
        let (min, max) = (data.iter().min(), data.iter().max());
        self.accessors.push(json!({
            "bufferView": view, "componentType": UNSIGNED_SHORT, "count": data.len(),
            "type": "SCALAR", "min": [min], "max": [max],
        }));
        self.accessors.len() - 1
    }
}

/// A unit UV sphere: positions (= normals) and triangle indices, counter-clockwise from outside.
fn sphere() -> (Vec<f32>, Vec<u16>) {
    let mut p = Vec::new();
    for r in 0..=RINGS {
        let th = std::f32::consts::PI * r as f32 / RINGS as f32;
        for s in 0..=SEGMENTS {
            let ph = std::f32::consts::TAU * s as f32 / SEGMENTS as f32;
            let v = [th.sin() * ph.cos(), th.cos(), -th.sin() * ph.sin()];
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            p.extend(v.map(|c| c / n));
        }
    }
    let mut idx = Vec::new();
    let row = (SEGMENTS + 1) as u16;
    for r in 0..RINGS as u16 {
        for s in 0..SEGMENTS as u16 {
            let (a, b) = (r * row + s, (r + 1) * row + s);
            if r != 0 {
                idx.extend([a, b, a + 1]);
            }
            if r + 1 != RINGS as u16 {
                idx.extend([a + 1, b, b + 1]);
            }
        }
    }
    (p, idx)
}

/// Sample indices whose times, as f32, strictly increase (the spec requires it of an input).
fn keyframes(times: &[f64]) -> Vec<usize> {
    let mut out: Vec<usize> = Vec::with_capacity(times.len());
    for (k, &t) in times.iter().enumerate() {
        if out.last().is_none_or(|&j| (t as f32) > (times[j] as f32)) {
            out.push(k);
        }
    }
    out
}

fn material(name: &str, c: [f32; 3]) -> Value {
    json!({
        "name": name,
        "pbrMetallicRoughness": {
            "baseColorFactor": [linear(c[0]), linear(c[1]), linear(c[2]), 1.0],
            "metallicFactor": 0.0,
            "roughnessFactor": 0.8,
        },
    })
}

/// A mesh of the shared sphere's accessors (positions, normals, indices) in material `m`.
fn sphere_mesh(name: &str, (pos, nor, tri): (usize, usize, usize), m: usize) -> Value {
    json!({ "name": name, "primitives": [{
        "attributes": { "POSITION": pos, "NORMAL": nor }, "indices": tri, "material": m,
    }]})
}

/// The glTF JSON and its binary chunk.
pub(super) fn document(track: &Track, h: &Header) -> (Value, Vec<u8>) {
    let mut b = Builder::default();
    let (sp, si) = sphere();
    let pos = b.floats(&sp, "VEC3", 3, Some(ARRAY_BUFFER));
    let nor = b.floats(&sp, "VEC3", 3, Some(ARRAY_BUFFER));
    let tri = b.indices(&si);
    let keys = keyframes(&track.times);
    let times: Vec<f32> = keys.iter().map(|&k| track.times[k] as f32).collect();
    let input = b.floats(&times, "SCALAR", 1, None);
    let r = h.style.sphere_radius as f32;
    let (mut nodes, mut meshes, mut materials) = (Vec::new(), Vec::new(), Vec::new());
    let (mut channels, mut samplers) = (Vec::new(), Vec::new());
    let mut animate = |b: &mut Builder, node: usize, at: &dyn Fn(usize) -> Vector3<f64>| {
        let out: Vec<f32> = keys.iter().flat_map(|&k| y_up(&at(k))).collect();
        let output = b.floats(&out, "VEC3", 3, None);
        samplers.push(json!({ "input": input, "output": output, "interpolation": "LINEAR" }));
        channels.push(json!({ "sampler": samplers.len() - 1, "target": { "node": node, "path": "translation" } }));
    };
    let bodies = track
        .names
        .iter()
        .map(String::as_str)
        .chain(["rotation point"]);
    for (i, name) in bodies.enumerate() {
        let body = i < track.names.len();
        let c = h
            .style
            .colors
            .get(i)
            .copied()
            .filter(|_| body)
            .unwrap_or(h.style.point_color);
        materials.push(material(name, c));
        meshes.push(sphere_mesh(name, (pos, nor, tri), i));
        let start = if body {
            track.positions[0][i]
        } else {
            track.rotation_point[0]
        };
        let scale = if body { r } else { r * 0.5 };
        nodes.push(json!({ "name": name, "mesh": i, "translation": y_up(&start), "scale": [scale, scale, scale] }));
        if body {
            animate(&mut b, i, &|k| track.positions[k][i]);
        } else if track.point_moves {
            animate(&mut b, i, &|k| track.rotation_point[k]);
        }
    }
    axes(track, h, &mut b, (&mut nodes, &mut meshes, &mut materials));
    let n_nodes = nodes.len();
    let json = json!({
        "asset": { "version": "2.0", "generator": "pivot" },
        "scene": 0,
        "scenes": [{ "name": track.scene_name, "nodes": (0..n_nodes).collect::<Vec<_>>() }],
        "nodes": nodes, "meshes": meshes, "materials": materials,
        "animations": [{ "name": "maneuver", "channels": channels, "samplers": samplers }],
        "accessors": b.accessors, "bufferViews": b.views,
        "buffers": [{ "byteLength": b.bin.len() }],
    });
    (json, b.bin)
}

/// One line node per rotation: its axis through its rotation point at the rotation's start, the
/// maneuver's radius to either side.
fn axes(
    track: &Track,
    h: &Header,
    b: &mut Builder,
    (nodes, meshes, materials): (&mut Vec<Value>, &mut Vec<Value>, &mut Vec<Value>),
) {
    materials.push(material("axis", h.style.axis_color));
    let m = materials.len() - 1;
    let mut starts: Vec<usize> = vec![0];
    for (k, w) in track.axis.windows(2).enumerate() {
        if (w[1] - w[0]).norm() > 1e-12 {
            starts.push(k + 1);
        }
    }
    for (j, &k) in starts.iter().enumerate() {
        let (p, a) = (track.rotation_point[k], track.axis[k] * h.style.radius);
        let line: Vec<f32> = [p - a, p + a].iter().flat_map(y_up).collect();
        let acc = b.floats(&line, "VEC3", 3, Some(ARRAY_BUFFER));
        let name = format!("axis {}", j + 1);
        meshes.push(json!({ "name": name, "primitives": [{ "attributes": { "POSITION": acc }, "mode": 1, "material": m }] }));
        nodes.push(json!({ "name": name, "mesh": meshes.len() - 1 }));
    }
}

/// The .glb: a 12-byte header, the JSON chunk padded with spaces and the binary chunk padded with
/// zeros, each to 4 bytes.
pub(super) fn write(track: &Track, h: &Header, w: &mut dyn Write) -> std::io::Result<()> {
    let (json, mut bin) = document(track, h);
    let mut text = serde_json::to_vec(&json).map_err(std::io::Error::other)?;
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let total =
        u32::try_from(total).map_err(|_| std::io::Error::other("a .glb is at most 4 GiB"))?;
    w.write_all(b"glTF")?;
    w.write_all(&2u32.to_le_bytes())?;
    w.write_all(&total.to_le_bytes())?;
    w.write_all(&(text.len() as u32).to_le_bytes())?;
    w.write_all(b"JSON")?;
    w.write_all(&text)?;
    w.write_all(&(bin.len() as u32).to_le_bytes())?;
    w.write_all(b"BIN\0")?;
    w.write_all(&bin)
}
