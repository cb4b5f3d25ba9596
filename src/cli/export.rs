//! `pivot export SCENE --format F --out FILE`.

use std::path::PathBuf;

use super::choice::choice;
use super::error::CliError;
use super::progress::Bars;
use super::stdout::emit;
use crate::export::ExportFormat;
use crate::jobs::ExportJob;
use crate::scene::{Epoch, Scene};
use crate::sim::model::Strategy;

/// Write the maneuver as CCSDS OEM or AEM (KVN), CZML or binary glTF (docs/exports.md), or as
/// one HTML page that plays it offline in any browser (docs/replay.md).
#[derive(clap::Args)]
pub struct ExportArgs {
    /// Scene file (TOML, see docs/scenes.md; its [export] table places it in time and space).
    scene: PathBuf,
    /// The file format.
    #[arg(long, value_parser = choice::<ExportFormat>())]
    format: ExportFormat,
    /// The file to write (whole or not at all).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Export the closed-loop flight (`pivot simulate`) instead of the plan.
    #[arg(long)]
    closed_loop: bool,
    /// Sample every SECONDS (phase boundaries and both ends are kept); default: the timeline's own
    /// samples. Not with html, which samples the timeline itself.
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    step: Option<f64>,
    /// A campaign scene: the strategy whose whole campaign to export (default: equalised where
    /// the scene lists it, else its first).
    #[arg(long, value_name = "NAME", value_parser = choice::<Strategy>())]
    strategy: Option<Strategy>,
}

/// The UTC of writing: `SOURCE_DATE_EPOCH` (seconds) where set, for reproducible files.
fn creation_date() -> Epoch {
    let from_env = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<i64>().ok());
    let secs = from_env.unwrap_or_else(|| {
        let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH);
        now.map_or(0, |d| d.as_secs() as i64)
    });
    Epoch {
        micros: secs.saturating_mul(1_000_000),
    }
}

pub fn run(args: &ExportArgs) -> Result<(), CliError> {
    let job = ExportJob {
        format: args.format,
        out: args.out.clone(),
        closed_loop: args.closed_loop,
        step: args.step,
        strategy: args.strategy,
        created: creation_date(),
    };
    job.check()?;
    let scene = Scene::load(&args.scene)?;
    emit(&job.run(&scene, &Bars::default())?)
}
