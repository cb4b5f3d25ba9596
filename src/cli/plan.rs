//! `pivot plan SCENE [--json]`.

use std::path::PathBuf;

use super::error::CliError;
use super::progress::Bars;
use super::stdout::{emit, emit_with};
use crate::jobs::PlanJob;
use crate::report;
use crate::scene::Scene;

/// Plan a scene: rotation point, limiting spacecraft, pulse fraction, t_f,min, J and fuel.
#[derive(clap::Args)]
pub struct PlanArgs {
    /// Scene file (TOML, see docs/scenes.md).
    scene: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &PlanArgs) -> Result<(), CliError> {
    let scene = Scene::load(&args.scene)?;
    let plan = PlanJob.run(&scene, &Bars::default())?;
    if args.json {
        emit_with(|out| report::write_plan_json(&scene, &plan, out))
    } else {
        emit(&report::plan_text(&scene, &plan))
    }
}
