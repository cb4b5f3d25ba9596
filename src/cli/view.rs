//! `pivot view SCENE`: the interactive window.

use std::path::PathBuf;

use super::error::CliError;
use super::stdout::emit;

/// Open the interactive viewer: timeline, orbit camera, live re-planning (needs a display).
#[derive(clap::Args)]
pub struct ViewCommand {
    /// Scene file (TOML, see docs/scenes.md).
    scene: PathBuf,
    #[command(flatten)]
    args: crate::viewer::ViewArgs,
}

pub fn run(command: &ViewCommand) -> Result<(), CliError> {
    let text = crate::viewer::open(&command.scene, &command.args)?;
    emit(&text)
}
