//! `pivot montecarlo SCENE` and `pivot montecarlo merge FILE...`.

use std::path::PathBuf;

use super::error::CliError;
use super::progress::Bars;
use super::stdout::{emit, emit_json};
use crate::jobs::{MonteCarloJob, MonteCarloOutcome, Shard, merge_shards};
use crate::output;
use crate::report::montecarlo as mr;
use crate::scene::Scene;

/// Fly the plan many times with drawn errors ([dispersions], [environment]): fuel, pointing,
/// tracking and dry tanks as distributions (docs/montecarlo.md).
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct MonteCarloArgs {
    #[command(subcommand)]
    merge: Option<MonteCarloMerge>,
    /// Scene file (TOML, see docs/scenes.md and docs/montecarlo.md).
    #[arg(required = true)]
    scene: Option<PathBuf>,
    /// Runs (default: the scene's [dispersions] runs, else 1000).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    runs: Option<u64>,
    /// Seed of the draws (default: the scene's [dispersions] seed, else 0).
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    seed: Option<u64>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
    /// Write one row per run as CSV to this file.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Fly only shard K of N: the runs floor((K-1) runs / N) to floor(K runs / N) - 1.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Also fly the same drawn errors under the centroid, min-fuel and equalised rotation points.
    #[arg(long)]
    compare: bool,
}

#[derive(clap::Subcommand)]
enum MonteCarloMerge {
    /// Merge the --json outputs of the shards of one job into that job's summary.
    Merge {
        /// The shards' JSON files.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Print one JSON object instead of the table.
        #[arg(long)]
        json: bool,
    },
}

pub fn run(args: &MonteCarloArgs) -> Result<(), CliError> {
    match (&args.merge, &args.scene) {
        (Some(MonteCarloMerge::Merge { files, json }), _) => report(&merge_shards(files)?, *json),
        (None, Some(scene)) => fly(args, scene),
        (None, None) => Err(CliError::flag(
            "SCENE",
            "",
            "give a scene file or `merge FILE...`",
        )),
    }
}

fn fly(args: &MonteCarloArgs, path: &std::path::Path) -> Result<(), CliError> {
    let job = MonteCarloJob {
        runs: args.runs,
        seed: args.seed,
        shard: args.shard.as_deref().map(Shard::parse).transpose()?,
        compare: args.compare,
        csv: args.csv.clone(),
    };
    job.check()?;
    let scene = Scene::load(path)?;
    let stop = output::cooperative_stop();
    let (outcome, stopped) = job.run(&scene, &stop, &Bars::default())?;
    report(&outcome, args.json)?;
    match stopped {
        Some(e) => Err(e.into()),
        None => Ok(()),
    }
}

/// The summary on stdout: the table (with the comparison, if flown) or one JSON object.
fn report(outcome: &MonteCarloOutcome, json: bool) -> Result<(), CliError> {
    match (outcome, json) {
        (_, true) => emit_json(&mr::outcome_json(outcome)),
        (MonteCarloOutcome::Plain(job), false) if job.compare.is_empty() => {
            emit(&mr::job_text(job))
        }
        (MonteCarloOutcome::Plain(job), false) => {
            emit(&(mr::job_text(job) + &mr::compare_text(job)))
        }
        (MonteCarloOutcome::Campaign(job), false) => emit(&mr::campaign_text(job)),
    }
}
