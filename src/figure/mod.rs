//! The papers' figures as PNG images (JGCD Figures 4 to 6, ACC Figures 2 to 4), drawn with
//! `plotters` on its pure-Rust bitmap backend with the TTF font shipped in `assets/fonts/`.
//!
//! - [`cost`]: J over the plane perpendicular to the axis (JGCD Figures 4 and 5).
//! - [`fuel`]: fuel left (or used) per spacecraft, several cases side by side (JGCD Figure 6,
//!   ACC Figures 2 and 4).
//! - [`paths`]: the top view of the trajectories and of the rotation point (ACC Figure 3).
//! - [`all`]: every figure of every case the papers show, from the shipped scenes.
//! - [`campaign`]: a campaign's fuel per strategy against the retarget number, and lifetimes.
//! - [`montecarlo`]: the distributions of a Monte Carlo job.
//!
//! Each figure is drawn into an [`Image`] (RGB, 8 bits) and written as PNG by [`Image::write_png`].
//! A [`FigureJob`] names one figure with its options, and [`FigureJob::run`] makes it; the
//! command line only turns `pivot figure`'s flags into a job.

pub mod all;
pub mod campaign;
mod colour;
pub mod cost;
mod draw;
mod error;
pub mod fuel;
mod image;
mod job;
pub mod montecarlo;
pub mod paths;

pub use error::{FigureError, load_scene};
pub use image::{Image, ReadPngError, check_writable};
pub use job::{FigureJob, parse_size};
