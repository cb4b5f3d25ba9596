//! The one image snapshot helper of the tests (in the spirit of egui_kittest and rerun's): compare
//! a render or a figure with a golden PNG under a per-pixel colour threshold and a budget of
//! differing pixels.
//!
//! * On failure `NAME.new.png` (the render) and `NAME.diff.png` (differences in magenta) are
//!   written beside the golden.
//! * `UPDATE_SNAPSHOTS=1` rewrites the goldens (after the not-blank check passes).

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use image::{Rgba, RgbaImage};

/// The backend under test and the name of its goldens' folder: GL (llvmpipe) unless
/// `PIVOT_TEST_BACKEND=vulkan` (lavapipe). Backends differ slightly, so each has its goldens.
pub fn test_backend() -> (&'static str, pivot::render::Backend) {
    use pivot::render::Backend;
    match std::env::var("PIVOT_TEST_BACKEND").as_deref() {
        Ok("vulkan") => ("vulkan", Backend::Vulkan),
        _ => ("gl", Backend::Gl),
    }
}

/// How close a render must be to its golden.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// A pixel differs when one of its channels differs by more than this.
    pub channel_threshold: u8,
    /// How many pixels may differ.
    pub max_differing_pixels: usize,
}

impl Default for Tolerance {
    fn default() -> Self {
        Self {
            channel_threshold: 3,
            max_differing_pixels: 100,
        }
    }
}

/// Result of comparing two images of the same size.
#[derive(Clone, Debug)]
pub struct Comparison {
    pub differing_pixels: usize,
    pub max_channel_delta: u8,
    pub diff: RgbaImage,
}

/// Compares `a` and `b` pixel by pixel; `None` if their sizes differ.
pub fn compare(a: &RgbaImage, b: &RgbaImage, channel_threshold: u8) -> Option<Comparison> {
    if a.dimensions() != b.dimensions() {
        return None;
    }
    let mut diff = RgbaImage::new(a.width(), a.height());
    let mut differing = 0;
    let mut max_delta = 0u8;
    for ((pa, pb), pd) in a.pixels().zip(b.pixels()).zip(diff.pixels_mut()) {
        let d = (0..4).map(|c| pa[c].abs_diff(pb[c])).max().unwrap_or(0);
        max_delta = max_delta.max(d);
        if d > channel_threshold {
            differing += 1;
            *pd = Rgba([255, 0, 255, 255]);
        } else {
            let l = ((pa[0] as u32 + pa[1] as u32 + pa[2] as u32) / 9) as u8;
            *pd = Rgba([l, l, l, 255]);
        }
    }
    Some(Comparison {
        differing_pixels: differing,
        max_channel_delta: max_delta,
        diff,
    })
}

/// Where the golden of `name` lives in `dir`.
pub fn golden_path(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!("{name}.png"))
}

/// `UPDATE_SNAPSHOTS` is set (and not `0`): goldens are rewritten instead of compared.
pub fn update_requested() -> bool {
    std::env::var("UPDATE_SNAPSHOTS").is_ok_and(|v| !v.is_empty() && v != "0")
}

/// Compares `img` with `dir/NAME.png`. Writes `NAME.new.png` and `NAME.diff.png` on failure;
/// with `UPDATE_SNAPSHOTS=1` writes the golden instead.
pub fn check_snapshot(
    dir: &Path,
    name: &str,
    img: &RgbaImage,
    tol: Tolerance,
) -> Result<(), String> {
    let golden = golden_path(dir, name);
    let new_path = dir.join(format!("{name}.new.png"));
    let diff_path = dir.join(format!("{name}.diff.png"));
    let save = |p: &Path, im: &RgbaImage| -> Result<(), String> {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        im.save(p).map_err(|e| format!("{}: {e}", p.display()))
    };
    if update_requested() {
        save(&golden, img)?;
        let _ = std::fs::remove_file(&new_path);
        let _ = std::fs::remove_file(&diff_path);
        return Ok(());
    }
    let expected = match image::open(&golden) {
        Ok(g) => g.to_rgba8(),
        Err(e) => {
            save(&new_path, img)?;
            return Err(format!(
                "no golden {} ({e}); the render is in {}. Run with UPDATE_SNAPSHOTS=1 to accept it.",
                golden.display(),
                new_path.display()
            ));
        }
    };
    match compare(img, &expected, tol.channel_threshold) {
        None => {
            save(&new_path, img)?;
            Err(format!(
                "{name}: size {:?} differs from the golden's {:?}; render in {}",
                img.dimensions(),
                expected.dimensions(),
                new_path.display()
            ))
        }
        Some(c) if c.differing_pixels > tol.max_differing_pixels => {
            save(&new_path, img)?;
            save(&diff_path, &c.diff)?;
            Err(format!(
                "{name}: {} pixels differ by more than {} (budget {}, largest delta {}); see {} and {}",
                c.differing_pixels,
                tol.channel_threshold,
                tol.max_differing_pixels,
                c.max_channel_delta,
                new_path.display(),
                diff_path.display()
            ))
        }
        Some(_) => {
            let _ = std::fs::remove_file(&new_path);
            let _ = std::fs::remove_file(&diff_path);
            Ok(())
        }
    }
}

/// Number of distinct RGB colours in `img`.
pub fn distinct_colors(img: &RgbaImage) -> usize {
    img.pixels()
        .map(|p| u32::from_le_bytes([p[0], p[1], p[2], 0]))
        .collect::<HashSet<_>>()
        .len()
}

/// A place where the projection puts a body of colour `rgb` (sRGB 0..1) with radius `r_px`.
#[derive(Clone, Copy, Debug)]
pub struct ExpectedBody {
    pub x: f32,
    pub y: f32,
    pub r_px: f32,
    pub rgb: [f32; 3],
}

fn matches_body(p: &Rgba<u8>, rgb: [f32; 3]) -> bool {
    let v = [p[0] as f32, p[1] as f32, p[2] as f32];
    let b = [rgb[0] * 255.0, rgb[1] * 255.0, rgb[2] * 255.0];
    let dot = v[0] * b[0] + v[1] * b[1] + v[2] * b[2];
    let nv = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let nb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
    let luma = 0.3 * v[0] + 0.59 * v[1] + 0.11 * v[2];
    nv > 0.0 && nb > 0.0 && dot / (nv * nb) > 0.96 && luma > 70.0
}

/// Fails if `img` looks blank: too few colours, or a body missing where it should be.
pub fn check_not_blank(
    img: &RgbaImage,
    min_colors: usize,
    bodies: &[ExpectedBody],
) -> Result<(), String> {
    let n = distinct_colors(img);
    if n < min_colors {
        return Err(format!(
            "image has only {n} distinct colours (at least {min_colors} expected)"
        ));
    }
    for (i, b) in bodies.iter().enumerate() {
        let r = (b.r_px * 0.6).max(1.0) as i64;
        let (cx, cy) = (b.x.round() as i64, b.y.round() as i64);
        let mut found = false;
        'search: for dy in -r..=r {
            for dx in -r..=r {
                let (x, y) = (cx + dx, cy + dy);
                if x < 0 || y < 0 || x >= img.width() as i64 || y >= img.height() as i64 {
                    continue;
                }
                if matches_body(img.get_pixel(x as u32, y as u32), b.rgb) {
                    found = true;
                    break 'search;
                }
            }
        }
        if !found {
            return Err(format!(
                "body {i} of colour {:?} not found around ({:.0}, {:.0}) within {r} px",
                b.rgb, b.x, b.y
            ));
        }
    }
    Ok(())
}
