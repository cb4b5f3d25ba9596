//! The `pivot` command line.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};

use pivot::cli::CliError;
use pivot::output;
use pivot::render_job::{RenderArgs, campaign_timeline, run_render};
use pivot::report;
use pivot::scene::Scene;
use pivot::sim::campaign::Strategy;
use pivot::sim::closed_loop::simulate;

/// Plans, simulates and shows fuel-optimal rotations of spacecraft formations.
///
/// With no command, plans the built-in default scene (JGCD Table 1, 90 degrees, mu = 100), prints
/// the plan and renders it headless into out/.
#[derive(Parser)]
#[command(name = "pivot", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Plan a scene: rotation point, limiting spacecraft, pulse fraction, t_f,min, J and fuel.
    Plan {
        /// Scene file (TOML, see docs/scenes.md).
        scene: PathBuf,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Fly the plan in closed loop (PD tracking, thrust saturation, fuel running out) and write the
    /// time series.
    Simulate {
        /// Scene file (TOML, see docs/scenes.md).
        scene: PathBuf,
        /// Write the time series as CSV to this file.
        #[arg(long, value_name = "FILE", required_unless_present = "json")]
        csv: Option<PathBuf>,
        /// Write the time series as JSON to this file.
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
    },
    /// Run the scene's [campaign]: retargets until a tank reaches its reserve, strategy against
    /// strategy (docs/campaigns.md).
    Campaign(CampaignArgs),
    /// Draw the papers' figures as PNG images (cost map, fuel bars, paths, or all of them).
    Figure(pivot::figure::FigureArgs),
    /// Render the maneuver headless (wgpu offscreen) to PNG frames, a still, a GIF or an MP4.
    Render {
        /// Scene file (TOML, see docs/scenes.md).
        scene: PathBuf,
        #[command(flatten)]
        args: RenderArgs,
    },
    /// Open the interactive viewer: timeline, orbit camera, live re-planning (needs a display).
    View {
        /// Scene file (TOML, see docs/scenes.md).
        scene: PathBuf,
        #[command(flatten)]
        args: pivot::viewer::ViewArgs,
    },
}

#[derive(clap::Args)]
struct CampaignArgs {
    /// Scene file with a [campaign] table (TOML, see docs/scenes.md).
    scene: PathBuf,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
    /// Write one row per strategy, retarget and spacecraft as CSV to this file.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Run only these strategies, in this order (repeatable; default: the scene's).
    #[arg(long = "strategy", value_name = "NAME", value_enum)]
    strategies: Vec<Strategy>,
}

fn io_failure(path: &Path, what: &'static str, e: std::io::Error) -> CliError {
    CliError::Io {
        path: path.to_path_buf(),
        what,
        source: e,
    }
}

fn progress(len: usize, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg} {bar:30} {pos}/{len} [{elapsed_precise}, {eta} left]")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message(what.to_string());
    // Only shown when it takes a while (and stderr is a terminal).
    bar.enable_steady_tick(std::time::Duration::from_millis(250));
    bar
}

fn plan_scene(scene: &Scene) -> Result<pivot::sim::plan::ManeuverPlan, CliError> {
    let bar = progress(scene.rotations.len(), "planning");
    let plan = scene.plan(&mut |_| bar.inc(1));
    bar.finish_and_clear();
    Ok(plan?)
}

/// Writes `path` whole or not at all (a temporary file and a rename), naming it in any error.
fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), CliError> {
    output::write_atomic(path, write).map_err(|e| io_failure(path, "write", e))
}

/// Fails before any work if `path` cannot be written: a device or pipe is opened, a regular
/// file's folder gets a probe file.
fn check_writable(path: &Path) -> Result<(), CliError> {
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file()) {
        let opened = std::fs::OpenOptions::new().write(true).open(path);
        return opened.map(drop).map_err(|e| io_failure(path, "write", e));
    }
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(CliError::NoFolder {
            path: path.to_path_buf(),
            folder: dir.to_path_buf(),
        });
    }
    let probe = output::TempFile::create(&dir.join(".pivot-probe"));
    probe.map(drop).map_err(|e| io_failure(path, "write", e))
}

/// Writes the report to stdout; a closed pipe (`pivot plan x | head`) ends quietly instead of
/// panicking in `print!`.
fn emit(text: &str) -> Result<(), CliError> {
    let _whole = output::hold_interrupts();
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::Stdout(e)),
    }
}

/// `pivot campaign`: the table (or JSON) on stdout, the CSV written atomically.
fn run_campaign_command(args: &CampaignArgs) -> Result<(), CliError> {
    let (json, csv) = (args.json, args.csv.as_deref());
    let mut strategies = Vec::new();
    for s in &args.strategies {
        if !strategies.contains(s) {
            strategies.push(*s);
        }
    }
    if strategies.contains(&Strategy::Dynamic) {
        return Err(CliError::Flag {
            flag: "--strategy",
            value: "dynamic".into(),
            reason: pivot::sim::campaign::CampaignError::DynamicNotAvailable.to_string(),
        });
    }
    if let Some(p) = csv {
        check_writable(p)?;
    }
    let scene = Scene::load(&args.scene)?;
    let bar = ProgressBar::no_length();
    bar.set_style(
        ProgressStyle::with_template("{msg} {pos} retargets [{elapsed_precise}]")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    bar.set_message("campaign");
    bar.enable_steady_tick(std::time::Duration::from_millis(250));
    let chosen = (!strategies.is_empty()).then_some(&strategies[..]);
    let result = scene.run_campaign(chosen, &|| bar.inc(1));
    bar.finish_and_clear();
    let result = result?;
    if let Some(p) = csv {
        write_atomic(p, |w| {
            pivot::campaign_report::write_campaign_csv(&result, w)
        })?;
    }
    if json {
        let v = pivot::campaign_report::campaign_json(&result);
        emit(&(serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"))
    } else {
        emit(&pivot::campaign_report::campaign_text(&scene, &result))
    }
}

/// `pivot render`: a scene's plan (or its flight), or a campaign scene's strategy.
fn render_command(scene: &Path, args: &RenderArgs) -> Result<(), CliError> {
    let scene = Scene::load(scene)?;
    let done = if scene.campaign.is_some() || args.strategy.is_some() {
        let timeline = campaign_timeline(&scene, args.strategy, args.closed_loop)?;
        run_render(&scene, &timeline, args)?
    } else {
        let plan = plan_scene(&scene)?;
        let timeline = scene.timeline(plan, args.closed_loop);
        run_render(&scene, timeline.as_ref(), args)?
    };
    emit(&done.text)
}

fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        None => {
            let scene = Scene::default_scene();
            let plan = plan_scene(&scene)?;
            emit(&report::plan_text(&scene, &plan))?;
            let args = RenderArgs::default();
            let timeline = scene.timeline(plan, false);
            let done = run_render(&scene, timeline.as_ref(), &args)?;
            emit(&format!("\n{}", done.text))?;
        }
        Some(Command::Render { scene, args }) => render_command(&scene, &args)?,
        Some(Command::View { scene, args }) => {
            let text = pivot::viewer::open(&scene, &args)?;
            emit(&text)?;
        }
        Some(Command::Plan { scene, json }) => {
            let scene = Scene::load(&scene)?;
            let plan = plan_scene(&scene)?;
            if json {
                let v = report::plan_json(&scene, &plan);
                emit(&(serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"))?;
            } else {
                emit(&report::plan_text(&scene, &plan))?;
            }
        }
        Some(Command::Simulate { scene, csv, json }) => {
            for p in csv.iter().chain(json.iter()) {
                check_writable(p)?;
            }
            let scene = Scene::load(&scene)?;
            let plan = plan_scene(&scene)?;
            let bar = progress(plan.rotations.len(), "simulating");
            let result = simulate(&plan, &scene.simulation_options(), &mut |_| bar.inc(1));
            bar.finish_and_clear();
            if let Some(p) = &csv {
                write_atomic(p, |mut w| report::write_simulation_csv(&result, &mut w))?;
            }
            if let Some(p) = &json {
                let v = report::simulation_json(&result);
                write_atomic(p, |w| {
                    serde_json::to_writer(w, &v).map_err(std::io::Error::other)
                })?;
            }
            emit(&report::simulation_text(&result))?;
        }
        Some(Command::Campaign(args)) => run_campaign_command(&args)?,
        Some(Command::Figure(args)) => {
            let text = pivot::figure::run(&args)?;
            emit(&text)?;
        }
    }
    Ok(())
}

/// SIGINT and SIGTERM end pivot with 130 and 143, removing its temporary files and keeping
/// every finished one (`output::abandon_and_exit`).
fn end_cleanly_on_signals() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return; // the default handling (no cleanup) is all that is left
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            let name = if signal == SIGINT {
                "SIGINT"
            } else {
                "SIGTERM"
            };
            let _ = writeln!(
                std::io::stderr(),
                "interrupted by {name}: unfinished files removed, finished ones kept"
            );
            output::abandon_and_exit(128 + signal);
        }
    });
}

fn main() -> ExitCode {
    // Mesa's loaders print "XDG_RUNTIME_DIR is invalid or not set" on headless machines; give them
    // a private one. Sound: nothing else runs yet, so no other thread reads the environment.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        use std::os::unix::fs::DirBuilderExt;
        let dir = std::env::temp_dir().join("pivot-xdg-runtime");
        let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
        if dir.is_dir() {
            unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
        }
    }
    let cli = Cli::parse();
    end_cleanly_on_signals();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            let _ = writeln!(std::io::stderr(), "error: {f}");
            ExitCode::from(f.status())
        }
    }
}
