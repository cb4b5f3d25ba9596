//! The `pivot` command line: one file per command, each parsing its flags (clap) into a job of
//! [`crate::jobs`] and printing its report; [`error`] holds the one error type and every exit
//! status. Only this module knows flag names.

mod campaign;
mod choice;
pub mod error;
mod export;
mod figure;
mod montecarlo;
mod plan;
mod progress;
mod render;
mod signals;
mod simulate;
mod stdout;
mod view;

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub use error::CliError;
pub use render::RenderArgs;

/// Plans, simulates and shows fuel-optimal rotations of spacecraft formations.
///
/// With no command, plans the built-in default scene (JGCD Table 1, 90 degrees, mu = 100), prints
/// the plan and renders it headless into out/.
#[derive(Parser)]
#[command(name = "pivot", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Plan a scene: rotation point, limiting spacecraft, pulse fraction, t_f,min, J and fuel.
    Plan(plan::PlanArgs),
    /// Fly the plan in closed loop (PD tracking, thrust saturation, fuel running out) and write the
    /// time series.
    Simulate(simulate::SimulateArgs),
    /// Run the scene's [campaign]: retargets until a tank reaches its reserve, strategy against
    /// strategy (docs/campaigns.md).
    Campaign(campaign::CampaignArgs),
    /// Fly the plan many times with drawn errors ([dispersions], [environment]): fuel, pointing,
    /// tracking and dry tanks as distributions (docs/montecarlo.md).
    Montecarlo(montecarlo::MonteCarloArgs),
    /// Draw the papers' figures as PNG images (cost map, fuel bars, paths, or all of them).
    Figure(figure::FigureArgs),
    /// Render the maneuver headless (wgpu offscreen) to PNG frames, a still, a GIF or an MP4.
    Render(render::RenderCommand),
    /// Write the maneuver as CCSDS OEM or AEM (KVN), CZML or binary glTF (docs/exports.md), or
    /// an HTML page that plays it in any browser (docs/replay.md).
    Export(export::ExportArgs),
    /// Open the interactive viewer: timeline, orbit camera, live re-planning (needs a display).
    View(view::ViewCommand),
}

fn run(cli: &Cli) -> Result<(), CliError> {
    match &cli.command {
        None => render::run_default(),
        Some(Command::Plan(args)) => plan::run(args),
        Some(Command::Simulate(args)) => simulate::run(args),
        Some(Command::Campaign(args)) => campaign::run(args),
        Some(Command::Montecarlo(args)) => montecarlo::run(args),
        Some(Command::Figure(args)) => figure::run(args),
        Some(Command::Render(args)) => render::run(args),
        Some(Command::Export(args)) => export::run(args),
        Some(Command::View(args)) => view::run(args),
    }
}

/// A clap error (unknown flag, bad value, missing argument) on one line like every other bad input:
/// its message and hints, without the usage and the pointer to --help.
fn one_line(rendered: &str) -> String {
    let lines = rendered.lines().map(str::trim).filter(|l| !l.is_empty());
    let kept =
        lines.take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"));
    kept.collect::<Vec<_>>().join(" ")
}

/// The whole program: the arguments parsed, the command run, its exit status.
pub fn main() -> ExitCode {
    signals::private_runtime_dir();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version, as clap writes them.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let _ = writeln!(std::io::stderr(), "{}", one_line(&e.render().to_string()));
            return ExitCode::from(2);
        }
    };
    signals::end_cleanly_on_signals();
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            let _ = writeln!(std::io::stderr(), "error: {f}");
            ExitCode::from(f.status())
        }
    }
}
