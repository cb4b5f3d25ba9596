//! `pivot figure montecarlo`: the distributions of a Monte Carlo job (docs/montecarlo.md) as
//! histograms of the total fuel and of the final attitude error, the nominal value and the p95
//! marked, and box plots of each spacecraft's fuel; with `--compare`, one colour per
//! rotation-point choice.

/// A `[campaign]` scene's figure: its lifetimes and fuel per strategy.
pub mod campaign;
mod chart;
mod maneuver;

use std::path::Path;

pub use maneuver::{McFigure, Series, flights, render};

use crate::figure::error::{FigureError, load_scene};
use crate::figure::image::Image;

pub const DEFAULT_SIZE: (u32, u32) = (960, 720);

/// `pivot figure montecarlo`: loads, flies and renders.
pub fn figure(
    scene: &Path,
    runs: Option<u64>,
    compare: bool,
    size: (u32, u32),
) -> Result<Image, FigureError> {
    let scene = load_scene(scene)?;
    if scene.campaign.is_some() {
        if compare {
            return Err(FigureError::Input(format!(
                "--compare with {}: a campaign flies each of its strategies already; drop --compare",
                scene.file
            )));
        }
        return campaign::render(&campaign::flights(&scene, runs)?, size);
    }
    render(&flights(&scene, runs, compare)?, size)
}
