//! `pivot simulate SCENE --csv FILE --json FILE`.

use std::path::PathBuf;

use super::error::CliError;
use super::progress::Bars;
use super::stdout::emit;
use crate::jobs::SimulateJob;
use crate::scene::Scene;

/// Fly the plan in closed loop (PD tracking, thrust saturation, fuel running out) and write the
/// time series.
#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("output").args(["csv", "json"]).required(true).multiple(true)))]
pub struct SimulateArgs {
    /// Scene file (TOML, see docs/scenes.md).
    scene: PathBuf,
    /// Write the time series as CSV to this file.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Write the time series as JSON to this file.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
}

pub fn run(args: &SimulateArgs) -> Result<(), CliError> {
    let job = SimulateJob {
        csv: args.csv.clone(),
        json: args.json.clone(),
    };
    job.check()?;
    let scene = Scene::load(&args.scene)?;
    emit(&job.run(&scene, &Bars::default())?)
}
