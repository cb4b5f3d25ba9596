//! `pivot campaign SCENE`.

use std::path::PathBuf;

use super::choice::choice;
use super::error::CliError;
use super::progress::Bars;
use super::stdout::{emit, emit_json};
use crate::jobs::CampaignJob;
use crate::report::campaign::{campaign_json, campaign_text};
use crate::scene::Scene;
use crate::sim::model::Strategy;

/// Run the scene's [campaign]: retargets until a tank reaches its reserve, strategy against
/// strategy (docs/campaigns.md).
#[derive(clap::Args)]
pub struct CampaignArgs {
    /// Scene file with a [campaign] table (TOML, see docs/scenes.md).
    scene: PathBuf,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
    /// Write one row per strategy, retarget and spacecraft as CSV to this file.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Run only these strategies, in this order (repeatable; default: the scene's).
    #[arg(long = "strategy", value_name = "NAME", value_parser = choice::<Strategy>())]
    strategies: Vec<Strategy>,
}

pub fn run(args: &CampaignArgs) -> Result<(), CliError> {
    let job = CampaignJob {
        strategies: args.strategies.clone(),
        csv: args.csv.clone(),
    };
    job.check()?;
    let scene = Scene::load(&args.scene)?;
    let result = job.run(&scene, &Bars::default())?;
    match args.json {
        true => emit_json(&campaign_json(&result)),
        false => emit(&campaign_text(&scene, &result)),
    }
}
