//! `pivot view SCENE`: the interactive window.

use std::path::PathBuf;

use super::choice::choice;
use super::error::CliError;
use super::stdout::emit;
use crate::render::Backend;
use crate::sim::model::Strategy;
use crate::viewer::{ViewOptions, script_help};

/// Options of `pivot view`.
#[derive(clap::Args, Debug, Clone)]
pub struct ViewArgs {
    /// Run the events of this script and exit (`--help` lists its commands).
    #[arg(long, value_name = "FILE", long_help = script_help())]
    script: Option<PathBuf>,
    /// wgpu backend: gl, vulkan or auto.
    #[arg(long, default_value_t = Backend::Auto, value_parser = str::parse::<Backend>)]
    backend: Backend,
    /// Window size in pixels, WxH.
    #[arg(long, value_name = "WxH", default_value = "1280x800")]
    size: String,
    /// Show the closed-loop flight (`pivot simulate`) instead of the plan.
    #[arg(long)]
    closed_loop: bool,
    /// A campaign scene: the strategy whose campaign to fly (default: equalised where the scene
    /// lists it, else its first); the panel switches it.
    #[arg(long, value_name = "NAME", value_parser = choice::<Strategy>())]
    strategy: Option<Strategy>,
}

/// Open the interactive viewer: timeline, orbit camera, live re-planning (needs a display).
#[derive(clap::Args)]
pub struct ViewCommand {
    /// Scene file (TOML, see docs/scenes.md).
    scene: PathBuf,
    #[command(flatten)]
    args: ViewArgs,
}

pub fn run(command: &ViewCommand) -> Result<(), CliError> {
    let a = &command.args;
    let options = ViewOptions {
        script: a.script.clone(),
        backend: a.backend,
        size: a.size.clone(),
        closed_loop: a.closed_loop,
        strategy: a.strategy,
    };
    emit(&crate::viewer::open(&command.scene, &options)?)
}
