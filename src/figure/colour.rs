//! Colours: the viridis map (perceptually uniform, readable in grey and by most colour-blind
//! readers) and a categorical palette for spacecraft and cases.

use plotters::style::RGBColor;

/// Viridis sampled at nine points, linearly interpolated between them.
const VIRIDIS: [[u8; 3]; 9] = [
    [68, 1, 84],
    [71, 44, 122],
    [59, 81, 139],
    [44, 113, 142],
    [33, 144, 141],
    [39, 173, 129],
    [92, 200, 99],
    [170, 220, 50],
    [253, 231, 37],
];

/// The colour of t in [0, 1] (clamped): dark purple (low) to yellow (high).
pub fn viridis(t: f64) -> [u8; 3] {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    std::array::from_fn(|k| (a[k] as f64 + f * (b[k] as f64 - a[k] as f64)).round() as u8)
}

/// Tableau-10-like categorical colours, distinct and colour-blind tolerant.
const CATEGORICAL: [(u8, u8, u8); 8] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (23, 190, 207),
];

pub fn categorical(i: usize) -> RGBColor {
    let (r, g, b) = CATEGORICAL[i % CATEGORICAL.len()];
    RGBColor(r, g, b)
}

pub fn rgb(c: [u8; 3]) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// `a` over `b` with opacity `alpha`.
pub fn blend(a: [u8; 3], b: [u8; 3], alpha: f64) -> [u8; 3] {
    std::array::from_fn(|k| (alpha * a[k] as f64 + (1.0 - alpha) * b[k] as f64).round() as u8)
}
