//! What `pivot figure` makes, as plain options: one [`FigureJob`] per figure, with the scenes, the
//! file to write and the figure's own options, and [`FigureJob::run`], which makes it.

use std::path::PathBuf;

use super::error::FigureError;
use super::fuel::Quantity;
use super::image::check_writable;
use super::{all, campaign, cost, fuel, montecarlo, paths};
use crate::limits::{FIGURE_SIZE, MC_RUNS, SizeError};

/// One figure (or all of them) to make; a `size` of `None` is the figure's default size.
#[derive(Clone, Debug, PartialEq)]
pub enum FigureJob {
    /// J over the plane perpendicular to the axis of rotation `rotation` (1-based).
    Cost {
        scene: PathBuf,
        out: PathBuf,
        size: Option<(u32, u32)>,
        rotation: usize,
    },
    /// Fuel per spacecraft of each scene, planned again for each `mu` when `mu` is not empty.
    Fuel {
        scenes: Vec<PathBuf>,
        out: PathBuf,
        mu: Vec<f64>,
        show: Quantity,
        size: Option<(u32, u32)>,
    },
    /// The top view of the trajectories and of the rotation point.
    Paths {
        scene: PathBuf,
        out: PathBuf,
        size: Option<(u32, u32)>,
    },
    /// A `[campaign]` scene's fuel per strategy against the retarget number.
    Campaign {
        scene: PathBuf,
        out: PathBuf,
        size: Option<(u32, u32)>,
    },
    /// The distributions of `runs` Monte Carlo runs (the scene's own number when `None`), with
    /// `compare` also under each rotation-point choice.
    Montecarlo {
        scene: PathBuf,
        out: PathBuf,
        runs: Option<u64>,
        compare: bool,
        size: Option<(u32, u32)>,
    },
    /// Every figure of the papers from the scenes in `scenes`, written into `out`.
    All { out: PathBuf, scenes: PathBuf },
}

impl FigureJob {
    /// Makes the figure, the output path checked before any planning; returns what to print
    /// (the files written).
    pub fn run(&self) -> Result<String, FigureError> {
        let (out, img) = match self {
            FigureJob::Cost {
                scene,
                out,
                size,
                rotation,
            } => {
                check_writable(out)?;
                let size = size.unwrap_or(cost::DEFAULT_SIZE);
                (out, cost::figure(scene, *rotation, size)?)
            }
            FigureJob::Fuel {
                scenes,
                out,
                mu,
                show,
                size,
            } => {
                check_writable(out)?;
                let size = size.unwrap_or(fuel::DEFAULT_SIZE);
                (out, fuel::figure(scenes, mu, *show, size)?)
            }
            FigureJob::Paths { scene, out, size } => {
                check_writable(out)?;
                (
                    out,
                    paths::figure(scene, size.unwrap_or(paths::DEFAULT_SIZE))?,
                )
            }
            FigureJob::Campaign { scene, out, size } => {
                check_writable(out)?;
                let size = size.unwrap_or(campaign::DEFAULT_SIZE);
                (out, campaign::figure(scene, size)?)
            }
            FigureJob::Montecarlo {
                scene,
                out,
                runs,
                compare,
                size,
            } => {
                if let Some(r) = runs {
                    MC_RUNS
                        .check(*r)
                        .map_err(|a| FigureError::Input(format!("--runs {r}: allowed: {a}")))?;
                }
                check_writable(out)?;
                let size = size.unwrap_or(montecarlo::DEFAULT_SIZE);
                (out, montecarlo::figure(scene, *runs, *compare, size)?)
            }
            FigureJob::All { out, scenes } => {
                let files = all::all(scenes, out)?;
                return Ok(files
                    .iter()
                    .map(|f| format!("wrote {}\n", f.display()))
                    .collect());
            }
        };
        img.write_png(out)?;
        Ok(format!("wrote {}\n", out.display()))
    }
}

/// Parses a figure's `WxH` ([`FIGURE_SIZE`]).
pub fn parse_size(s: &str) -> Result<(u32, u32), SizeError> {
    FIGURE_SIZE.parse(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("480x440"), Ok((480, 440)));
        assert!(parse_size("480").is_err());
        assert!(parse_size("10x10").is_err());
        assert!(parse_size("axb").is_err());
    }
}
