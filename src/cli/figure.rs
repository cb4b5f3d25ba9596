//! `pivot figure ...`: the clap subcommands, which only turn the flags into a [`FigureJob`] (the
//! figure module itself knows no flags).

use std::path::PathBuf;

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::{Args, Subcommand};

use super::error::CliError;
use super::stdout::emit;
use crate::figure::fuel::Quantity;
use crate::figure::{FigureJob, parse_size};

/// Draw the papers' figures as PNG images.
#[derive(Args, Debug)]
pub struct FigureArgs {
    #[command(subcommand)]
    pub figure: FigureCommand,
}

#[derive(Subcommand, Debug)]
pub enum FigureCommand {
    /// J over the plane perpendicular to the axis (JGCD Figure 4) with the regions D_j, the
    /// infeasible region, the spacecraft, the centre of inverse fuel mass and the optimum.
    Cost {
        /// Scene file (TOML, see docs/scenes.md).
        scene: PathBuf,
        /// PNG file to write.
        #[arg(long, value_name = "FILE.png")]
        out: PathBuf,
        /// Image size in pixels.
        #[arg(long, value_name = "WxH", value_parser = parse_size)]
        size: Option<(u32, u32)>,
        /// Which rotation of the sequence (1-based): the formation and fuel as it starts.
        #[arg(
            long,
            value_name = "K",
            default_value_t = 1,
            allow_hyphen_values = true
        )]
        rotation: usize,
    },
    /// Fuel per spacecraft after the maneuver, several cases side by side (JGCD Figure 6, ACC
    /// Figures 2 and 4), with the totals in the legend.
    Fuel {
        /// Scene files (TOML); each is one case, or one per value of --mu.
        #[arg(required = true, num_args = 1..)]
        scenes: Vec<PathBuf>,
        /// PNG file to write.
        #[arg(long, value_name = "FILE.png")]
        out: PathBuf,
        /// Plan each scene again for each of these weights mu (comma-separated, e.g. 0,100,1e5).
        #[arg(long, value_name = "LIST", value_delimiter = ',', value_parser = parse_mu)]
        mu: Vec<f64>,
        /// Show the fuel left (f(t_f)) or the fuel used.
        #[arg(long, value_parser = show_parser(), default_value_t = Quantity::Left)]
        show: Quantity,
        /// Image size in pixels.
        #[arg(long, value_name = "WxH", value_parser = parse_size)]
        size: Option<(u32, u32)>,
    },
    /// Top view of the trajectories with start (x) and end (o) and the rotation point's path
    /// (ACC Figure 3).
    Paths {
        /// Scene file (TOML).
        scene: PathBuf,
        /// PNG file to write.
        #[arg(long, value_name = "FILE.png")]
        out: PathBuf,
        /// Image size in pixels.
        #[arg(long, value_name = "WxH", value_parser = parse_size)]
        size: Option<(u32, u32)>,
    },
    /// A [campaign] scene: every spacecraft's fuel against the retarget number, one panel per
    /// strategy, the reserve and the first tank to reach it marked, and each strategy's lifetime.
    Campaign {
        /// Scene file with a [campaign] table (TOML, see docs/campaigns.md).
        scene: PathBuf,
        /// PNG file to write.
        #[arg(long, value_name = "FILE.png")]
        out: PathBuf,
        /// Image size in pixels.
        #[arg(long, value_name = "WxH", value_parser = parse_size)]
        size: Option<(u32, u32)>,
    },
    /// Monte Carlo of a scene's [dispersions] (docs/montecarlo.md): histograms of total fuel and
    /// final attitude error (nominal and p95 marked) and box plots of each spacecraft's fuel; for
    /// a [campaign] scene, the lifetime in retargets per strategy and each spacecraft's campaign fuel.
    Montecarlo {
        /// Scene file (TOML).
        scene: PathBuf,
        /// PNG file to write.
        #[arg(long, value_name = "FILE.png")]
        out: PathBuf,
        /// Runs (default: the scene's [dispersions] runs, else 1000).
        #[arg(long, value_name = "N", allow_hyphen_values = true)]
        runs: Option<u64>,
        /// Also the same runs under the centroid, min-fuel and equalised points, one colour each
        /// (not for a [campaign] scene, which flies each of its strategies already).
        #[arg(long)]
        compare: bool,
        /// Image size in pixels.
        #[arg(long, value_name = "WxH", value_parser = parse_size)]
        size: Option<(u32, u32)>,
    },
    /// Every figure of every case the papers show, from the shipped scenes.
    All {
        /// Folder to write the PNGs into (created if missing).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Folder of the shipped scenes.
        #[arg(long, value_name = "DIR", default_value = "scenes")]
        scenes: PathBuf,
    },
}

/// A `--mu` value that is not a weight.
#[derive(Debug, thiserror::Error)]
#[error("'{0}': mu must be a number >= 0 (e.g. 0,100,1e5)")]
pub struct BadMu(String);

fn parse_mu(s: &str) -> Result<f64, BadMu> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(BadMu(s.to_string())),
    }
}

/// `--show`'s values, each with what it shows.
fn show_parser() -> impl TypedValueParser<Value = Quantity> {
    let help = |q: Quantity| match q {
        Quantity::Left => "f(t_f): the fuel left after the maneuver (ACC Figures 2 and 4)",
        Quantity::Used => {
            "f(t_0) - f(t_f): the fuel used (JGCD Figure 6, whose amounts are tiny beside 1 kg)"
        }
    };
    let values = Quantity::ALL
        .iter()
        .map(move |&q| PossibleValue::new(q.as_str()).help(help(q)));
    PossibleValuesParser::new(values).try_map(|s| s.parse::<Quantity>())
}

impl FigureArgs {
    /// The figure the flags ask for.
    pub fn job(&self) -> FigureJob {
        match &self.figure {
            FigureCommand::Cost {
                scene,
                out,
                size,
                rotation,
            } => FigureJob::Cost {
                scene: scene.clone(),
                out: out.clone(),
                size: *size,
                rotation: *rotation,
            },
            FigureCommand::Fuel {
                scenes,
                out,
                mu,
                show,
                size,
            } => FigureJob::Fuel {
                scenes: scenes.clone(),
                out: out.clone(),
                mu: mu.clone(),
                show: *show,
                size: *size,
            },
            FigureCommand::Paths { scene, out, size } => FigureJob::Paths {
                scene: scene.clone(),
                out: out.clone(),
                size: *size,
            },
            FigureCommand::Campaign { scene, out, size } => FigureJob::Campaign {
                scene: scene.clone(),
                out: out.clone(),
                size: *size,
            },
            FigureCommand::Montecarlo {
                scene,
                out,
                runs,
                compare,
                size,
            } => FigureJob::Montecarlo {
                scene: scene.clone(),
                out: out.clone(),
                runs: *runs,
                compare: *compare,
                size: *size,
            },
            FigureCommand::All { out, scenes } => FigureJob::All {
                out: out.clone(),
                scenes: scenes.clone(),
            },
        }
    }
}

/// Runs a figure command and prints the files written.
pub fn run(args: &FigureArgs) -> Result<(), CliError> {
    emit(&args.job().run()?)
}
