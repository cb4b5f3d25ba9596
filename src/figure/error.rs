//! Why a figure could not be made, shared by every figure.

use std::path::{Path, PathBuf};

use crate::scene::{Scene, SceneError};

/// Why a figure could not be made.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// The scene file is missing or wrong, or it cannot be planned.
    #[error("{0}")]
    Scene(#[from] SceneError),
    /// Cases that cannot be drawn together, or a scene without a rotation.
    #[error("{0}")]
    Input(String),
    /// The scene has no rotation of that (1-based) number.
    #[error(
        "rotation {rotation}: the scene {file} has {count} rotation{} (1 to {count})",
        if *count == 1 { "" } else { "s" }
    )]
    NoSuchRotation {
        rotation: usize,
        file: String,
        count: usize,
    },
    /// The folder of the shipped scenes is not there.
    #[error("{}: no such folder of scenes (the folder holding jgcd-figure4a.toml and the others)", path.display())]
    NoScenes { path: PathBuf },
    /// The image file (or its folder) cannot be written.
    #[error("{path}: cannot write: {message}")]
    Write { path: PathBuf, message: String },
    /// The drawing library failed (should not happen).
    #[error("drawing failed: {0}")]
    Draw(String),
}

/// A drawing library's failure as a figure error.
pub(crate) fn draw_error<E: std::fmt::Display>(e: E) -> FigureError {
    FigureError::Draw(e.to_string())
}

/// Loads a scene, with the error naming the file.
pub fn load_scene(path: &Path) -> Result<Scene, FigureError> {
    Ok(Scene::load(path)?)
}
