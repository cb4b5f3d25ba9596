//! The renderer's colours (sRGB), one definition each: the 3-D scene's, the overlay's and the
//! phase colours that the viewer's timeline shares.

use egui::Color32;

use crate::sim::snapshot::Phase;

/// Spacecraft colours (sRGB), distinct on the dark background; red is kept for "dry".
pub(crate) const PALETTE: [[u8; 3]; 10] = [
    [0x4d, 0xa3, 0xff], // blue
    [0xff, 0x9f, 0x43], // orange
    [0x3d, 0xdc, 0x97], // green
    [0xd9, 0x7c, 0xff], // violet
    [0xff, 0xe0, 0x66], // yellow
    [0x2e, 0xd8, 0xe6], // cyan
    [0xff, 0x7a, 0xb8], // pink
    [0xb8, 0xe0, 0x5a], // lime
    [0xa0, 0xa8, 0xff], // periwinkle
    [0xf0, 0xc0, 0x90], // sand
];

pub(crate) const THRUST_COLOR: [f32; 4] = [1.0, 0.85, 0.35, 0.95];

/// A firing thruster's plume: hotter than the thrust arrow, so the two read apart.
pub(crate) const PLUME_COLOR: [f32; 4] = [1.0, 0.45, 0.2, 0.9];
/// The clear colour of every frame (sRGB, gamma-encoded): a deep navy.
pub(crate) const BACKGROUND: [f64; 3] = [0.063, 0.082, 0.137];
pub const AXIS_COLOR: [f32; 3] = [0.62, 0.80, 1.0];
pub const POINT_COLOR: [f32; 3] = [1.0, 1.0, 1.0];
pub(crate) const PATH_COLOR: [f32; 3] = [1.0, 0.55, 0.75];
pub(crate) const GRID_COLOR: [f32; 3] = [0.45, 0.56, 0.78];
/// A campaign's target marker and the boresight, apart from the axis's blue and the bodies.
pub(crate) const TARGET_COLOR: [f32; 3] = [0.45, 1.0, 0.55];
pub(crate) const BORESIGHT_COLOR: [f32; 3] = [1.0, 0.96, 0.86];
/// A fuel bar's colour from empty (red) through orange and yellow to full (green): fraction
/// left and colour at each stop, blended linearly between.
pub(crate) const FUEL_STOPS: [(f32, [f32; 3]); 4] = [
    (0.0, [0.92, 0.22, 0.20]),
    (0.25, [1.0, 0.58, 0.20]),
    (0.5, [0.98, 0.85, 0.30]),
    (1.0, [0.27, 0.85, 0.52]),
];

/// Colour of spacecraft `i` of `n`: the palette, or evenly spread hues for a swarm.
pub(crate) fn spacecraft_color(i: usize, n: usize) -> [f32; 3] {
    if n <= PALETTE.len() {
        let c = PALETTE[i % PALETTE.len()];
        [
            c[0] as f32 / 255.0,
            c[1] as f32 / 255.0,
            c[2] as f32 / 255.0,
        ]
    } else {
        // A swarm: spread hues evenly (golden angle) at a fixed lightness.
        let h = (i as f32 * 0.618_034).fract();
        hsv(h, 0.55, 0.95)
    }
}

fn hsv(h: f32, s: f32, v: f32) -> [f32; 3] {
    let h6 = h * 6.0;
    let c = v * s;
    let x = c * (1.0 - ((h6 % 2.0) - 1.0).abs());
    let (r, g, b) = match h6 as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    [r + m, g + m, b + m]
}

/// `c` with opacity `a`.
pub(crate) fn rgba(c: [f32; 3], a: f32) -> [f32; 4] {
    [c[0], c[1], c[2], a]
}

/// The colour of a phase, in the overlay's phase strip and chip and the viewer's timeline.
/// [`phase_color`] as sRGB in 0..1, for files that colour phases like the renderer.
pub(crate) fn phase_rgb(p: Phase) -> [f32; 3] {
    let c = phase_color(p);
    [c.r(), c.g(), c.b()].map(|x| f32::from(x) / 255.0)
}

pub fn phase_color(p: Phase) -> Color32 {
    match p {
        Phase::SpinUp => Color32::from_rgb(0xf7, 0xb9, 0x55),
        Phase::Coast => Color32::from_rgb(0x5d, 0xad, 0xe2),
        Phase::SpinDown => Color32::from_rgb(0xc3, 0x9b, 0xf3),
        Phase::Done => Color32::from_rgb(0x9a, 0xa5, 0xb1),
    }
}
