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
use pivot::sim::plan::ManeuverPlan;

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
    #[command(group(clap::ArgGroup::new("output").args(["csv", "json"]).required(true).multiple(true)))]
    Simulate {
        /// Scene file (TOML, see docs/scenes.md).
        scene: PathBuf,
        /// Write the time series as CSV to this file.
        #[arg(long, value_name = "FILE")]
        csv: Option<PathBuf>,
        /// Write the time series as JSON to this file.
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
    },
    /// Run the scene's [campaign]: retargets until a tank reaches its reserve, strategy against
    /// strategy (docs/campaigns.md).
    Campaign(CampaignArgs),
    /// Fly the plan many times with drawn errors ([dispersions], [environment]): fuel, pointing,
    /// tracking and dry tanks as distributions (docs/montecarlo.md).
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Montecarlo(MonteCarloArgs),
    /// Draw the papers' figures as PNG images (cost map, fuel bars, paths, or all of them).
    Figure(pivot::figure::FigureArgs),
    /// Render the maneuver headless (wgpu offscreen) to PNG frames, a still, a GIF or an MP4.
    Render {
        /// Scene file (TOML, see docs/scenes.md).
        scene: PathBuf,
        #[command(flatten)]
        args: RenderArgs,
    },
    /// Write the maneuver as CCSDS OEM or AEM (KVN), CZML or binary glTF (docs/exports.md).
    Export(ExportArgs),
    /// Open the interactive viewer: timeline, orbit camera, live re-planning (needs a display).
    View {
        /// Scene file (TOML, see docs/scenes.md).
        scene: PathBuf,
        #[command(flatten)]
        args: pivot::viewer::ViewArgs,
    },
}

#[derive(clap::Args)]
struct ExportArgs {
    /// Scene file (TOML, see docs/scenes.md; its [export] table places it in time and space).
    scene: PathBuf,
    /// The file format.
    #[arg(long, value_enum)]
    format: pivot::export::ExportFormat,
    /// The file to write (whole or not at all).
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Export the closed-loop flight (`pivot simulate`) instead of the plan.
    #[arg(long)]
    closed_loop: bool,
    /// Sample every SECONDS (phase boundaries and both ends are kept); default: the timeline's own
    /// samples.
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    step: Option<f64>,
    /// A campaign scene: the strategy whose whole campaign to export (default: equalised where
    /// the scene lists it, else its first).
    #[arg(long, value_name = "NAME", value_enum)]
    strategy: Option<Strategy>,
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

#[derive(clap::Args)]
struct MonteCarloArgs {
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

#[derive(Subcommand)]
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

fn plan_scene(scene: &Scene) -> Result<ManeuverPlan, CliError> {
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

/// Streams a report to stdout through a buffer, whole or not at all under SIGINT/SIGTERM (the
/// signals wait until it is written); a closed pipe ends quietly, as in [`emit`].
fn emit_with(
    write: impl FnOnce(&mut std::io::BufWriter<std::io::StdoutLock>) -> serde_json::Result<()>,
) -> Result<(), CliError> {
    let _whole = output::hold_interrupts();
    let mut out = std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock());
    let written = write(&mut out).map_err(std::io::Error::from);
    match written.and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::Stdout(e)),
    }
}

/// `pivot simulate --csv FILE` alone: the rows are written while the run goes (rotation by
/// rotation) and not kept; the summary text comes back.
fn simulate_to_csv(scene: &Scene, plan: &ManeuverPlan, path: &Path) -> Result<String, CliError> {
    let bar = progress(plan.rotations.len(), "simulating");
    let options = scene.simulation_options();
    let mut run = None;
    write_atomic(path, |w| {
        let streamed = report::stream_simulation_csv(plan, &options, &mut |_| bar.inc(1), w)?;
        run = Some(streamed);
        Ok(())
    })?;
    bar.finish_and_clear();
    Ok(run
        .map(|r| report::streamed_simulation_text(&r))
        .unwrap_or_default())
}

/// `pivot simulate` keeping the samples (for `--json`, which needs them all): the files, then
/// the summary text.
fn simulate_and_write(
    scene: &Scene,
    plan: &ManeuverPlan,
    csv: Option<&Path>,
    json: Option<&Path>,
) -> Result<String, CliError> {
    let bar = progress(plan.rotations.len(), "simulating");
    let result = simulate(plan, &scene.simulation_options(), &mut |_| bar.inc(1));
    bar.finish_and_clear();
    if let Some(p) = csv {
        write_atomic(p, |mut w| report::write_simulation_csv(&result, &mut w))?;
    }
    if let Some(p) = json {
        write_atomic(p, |mut w| {
            report::write_simulation_json(&result, &mut w).map_err(std::io::Error::from)
        })?;
    }
    Ok(report::simulation_text(&result))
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
        if args.closed_loop {
            scene.check_kept_samples()?;
        }
        let plan = plan_scene(&scene)?;
        let timeline = scene.timeline(plan, args.closed_loop);
        run_render(&scene, timeline.as_ref(), args)?
    };
    emit(&done.text)
}

/// The UTC of writing: `SOURCE_DATE_EPOCH` (seconds) where set, for reproducible files.
fn creation_date() -> pivot::scene::Epoch {
    let from_env = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<i64>().ok());
    let secs = from_env.unwrap_or_else(|| {
        let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH);
        now.map_or(0, |d| d.as_secs() as i64)
    });
    pivot::scene::Epoch {
        micros: secs.saturating_mul(1_000_000),
    }
}

/// `pivot export`: the flags and the path checked before any work, the file written atomically.
fn run_export(args: &ExportArgs) -> Result<(), CliError> {
    use pivot::export::{ExportError, Header, Style};
    if let Some(h) = args.step {
        pivot::limits::EXPORT_STEP
            .check(h)
            .map_err(|e| CliError::flag("--step", format!("{h:?}"), format!("allowed: {}", e.0)))?;
    }
    // An output path that cannot be written is bad input to this command, told by its flag.
    check_writable(&args.out).map_err(|e| match e {
        CliError::Io { source, .. } => CliError::flag(
            "--out",
            args.out.display(),
            format!("cannot write: {source}"),
        ),
        CliError::NoFolder { folder, .. } => CliError::flag(
            "--out",
            args.out.display(),
            format!("cannot write: folder {} does not exist", folder.display()),
        ),
        e => e,
    })?;
    let scene = Scene::load(&args.scene)?;
    if args.closed_loop {
        scene.check_kept_samples()?;
    }
    let step_error = |e: ExportError| match e {
        ExportError::Step { .. }
        | ExportError::TooManySamples { .. }
        | ExportError::TooManyStates { .. } => {
            let step = args.step.map(|h| format!("{h:?}"));
            CliError::flag("--step", step.unwrap_or("(not given)".into()), e)
        }
    };
    let (statics, track) = if scene.campaign.is_some() || args.strategy.is_some() {
        let timeline = campaign_timeline(&scene, args.strategy, args.closed_loop)?;
        let track = pivot::export::campaign_track(&scene, &timeline, args.step);
        (pivot::render::SceneStatics::new(&timeline), track)
    } else {
        let plan = plan_scene(&scene)?;
        let statics =
            pivot::render::SceneStatics::new(scene.timeline(plan.clone(), false).as_ref());
        let track = pivot::export::track(&scene, plan, args.closed_loop, args.step);
        (statics, track)
    };
    let track = track.map_err(step_error)?;
    let style = Style {
        colors: statics.colors.clone(),
        point_color: pivot::render::POINT_COLOR,
        axis_color: pivot::render::AXIS_COLOR,
        sphere_radius: f64::from(statics.sphere_radius),
        radius: f64::from(statics.radius),
    };
    let header = Header {
        settings: &scene.export,
        style: &style,
        created: creation_date(),
    };
    write_atomic(&args.out, |w| {
        pivot::export::write(args.format, &track, &header, w)
    })?;
    emit(&format!(
        "{}: {} of {} spacecraft, {} sample times over {:?} s\n",
        args.out.display(),
        args.format,
        track.names.len(),
        track.times.len(),
        track.times.last().copied().unwrap_or(0.0)
    ))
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
                emit_with(|out| report::write_plan_json(&scene, &plan, out))?;
            } else {
                emit(&report::plan_text(&scene, &plan))?;
            }
        }
        Some(Command::Simulate { scene, csv, json }) => {
            for p in csv.iter().chain(json.iter()) {
                check_writable(p)?;
            }
            let scene = Scene::load(&scene)?;
            if json.is_some() || csv.is_none() {
                // `--csv` alone streams: one sample held at a time.
                scene.check_kept_samples()?;
            }
            let plan = plan_scene(&scene)?;
            let text = match (&csv, &json) {
                (Some(p), None) => simulate_to_csv(&scene, &plan, p)?,
                _ => simulate_and_write(&scene, &plan, csv.as_deref(), json.as_deref())?,
            };
            emit(&text)?;
        }
        Some(Command::Campaign(args)) => run_campaign_command(&args)?,
        Some(Command::Export(args)) => run_export(&args)?,
        Some(Command::Montecarlo(args)) => montecarlo::run(&args)?,
        Some(Command::Figure(args)) => {
            let text = pivot::figure::run(&args)?;
            emit(&text)?;
        }
    }
    Ok(())
}

mod montecarlo {
    use super::*;
    use pivot::limits::{MC_RUNS, MC_SHARDS};
    use pivot::montecarlo_report::{self as mr, CompareEntry, Job, JobHeader};
    use pivot::sim::engine::Dynamics;
    use pivot::sim::model::Model;
    use pivot::sim::montecarlo::campaign::{
        CampaignFlights, fly_campaign_nominal, fly_campaign_runs,
    };
    use pivot::sim::montecarlo::{
        MonteCarloSpec, RunRecord, choice_settings, fly_nominal, fly_runs, shard_range,
    };
    use pivot::sim::plan::ManeuverPlan;

    pub(super) fn run(args: &MonteCarloArgs) -> Result<(), CliError> {
        match (&args.merge, &args.scene) {
            (Some(MonteCarloMerge::Merge { files, json }), _) => merge(files, *json),
            (None, Some(scene)) => fly(args, scene),
            (None, None) => Err(CliError::flag(
                "SCENE",
                "",
                "give a scene file or `merge FILE...`",
            )),
        }
    }

    /// `--shard K/N`: 1 <= K <= N, N in [`MC_SHARDS`].
    fn parse_shard(text: &str) -> Result<(u64, u64), CliError> {
        let bad = |why: String| CliError::flag("--shard", text, why);
        let (k, n) = text
            .split_once('/')
            .and_then(|(k, n)| Some((k.trim().parse::<u64>().ok()?, n.trim().parse::<u64>().ok()?)))
            .ok_or_else(|| bad("expected K/N, two whole numbers, e.g. 1/4".into()))?;
        MC_SHARDS
            .check(n)
            .map_err(|r| bad(format!("N (the number of shards) allowed: {r}")))?;
        if !(1..=n).contains(&k) {
            return Err(bad(format!("K (this shard) allowed: 1 to N ({n})")));
        }
        Ok((k, n))
    }

    /// The flags checked before any work: the shard (if any), runs, the CSV's folder.
    fn check_flags(args: &MonteCarloArgs) -> Result<Option<(u64, u64)>, CliError> {
        let shard = args.shard.as_deref().map(parse_shard).transpose()?;
        if args.compare && shard.is_some() {
            let why = "--compare flies whole jobs only (merge reads no comparison)";
            let value = args.shard.as_deref().unwrap_or("");
            return Err(CliError::flag("--shard", value, why));
        }
        if let Some(r) = args.runs {
            MC_RUNS
                .check(r)
                .map_err(|a| CliError::flag("--runs", r, format!("allowed: {a}")))?;
        }
        if let Some(p) = &args.csv {
            check_writable(p)?;
        }
        Ok(shard)
    }

    /// Runs done, runs/s and the time left (shown only on a terminal and after a while).
    fn runs_bar(len: u64) -> ProgressBar {
        let bar = progress(len as usize, "runs");
        bar.set_style(
            ProgressStyle::with_template(
                "{msg} {bar:30} {pos}/{len} [{per_sec}, {elapsed_precise}, {eta} left]",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar
    }

    fn fly(args: &MonteCarloArgs, path: &Path) -> Result<(), CliError> {
        let shard = check_flags(args)?;
        let scene = Scene::load(path)?;
        if scene.campaign.is_some() {
            return fly_campaign(args, &scene, shard);
        }
        let plan = plan_scene(&scene)?;
        let mut spec = scene.montecarlo;
        spec.runs = args.runs.unwrap_or(spec.runs);
        spec.seed = args.seed.unwrap_or(spec.seed);
        let options = scene.simulation_options();
        let nominal = fly_nominal(&plan, &options, spec.dynamics);
        let nominal_free_space = match spec.dynamics {
            Dynamics::Free => nominal.clone(),
            Dynamics::Hill { .. } => fly_nominal(&plan, &options, Dynamics::Free),
        };
        let range = shard.map_or(0..spec.runs, |(k, n)| shard_range(spec.runs, k, n));
        let stop = output::cooperative_stop();
        let bar = runs_bar(range.end - range.start);
        let records = fly_runs(&plan, &options, &spec, range.clone(), stop.flag(), &|| {
            bar.inc(1)
        });
        let compare = match args.compare {
            true => compare(&scene, (&plan, &records), &spec, range.clone(), &stop, &bar)?,
            false => Vec::new(),
        };
        bar.finish_and_clear();
        let job = Job {
            header: JobHeader::new(&scene, spec.seed, spec.runs),
            records,
            nominal,
            nominal_free_space,
            shard,
            compare,
        };
        finish(&job, args.csv.as_deref(), args.json)?;
        interrupted(&stop, job.records.len(), &range)
    }

    /// The CSV (atomic) and the summary on stdout.
    fn finish(job: &Job, csv: Option<&Path>, json: bool) -> Result<(), CliError> {
        if let Some(p) = csv {
            write_atomic(p, |w| mr::write_runs_csv(job, w))?;
        }
        if json {
            let v = mr::job_json(job);
            emit(&(serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"))
        } else if job.compare.is_empty() {
            emit(&mr::job_text(job))
        } else {
            emit(&(mr::job_text(job) + &mr::compare_text(job)))
        }
    }

    /// `--compare`: the scene's runs again under each rotation-point choice (each planned once),
    /// with the same draws: run i's errors depend on (seed, i) alone.
    fn compare(
        scene: &Scene,
        (plan, records): (&ManeuverPlan, &[RunRecord]),
        spec: &MonteCarloSpec,
        range: std::ops::Range<u64>,
        stop: &output::CooperativeStop,
        bar: &ProgressBar,
    ) -> Result<Vec<CompareEntry>, CliError> {
        if scene.plan.model == Model::AccDynamic {
            let why = "needs plan.model \"jgcd\" or \"acc-fixed\": the dynamic point is no choice";
            return Err(CliError::flag(
                "--compare",
                format!("with {}", scene.file),
                why,
            ));
        }
        let mut plans = Vec::new();
        for (strategy, settings) in choice_settings(&scene.plan, &scene.spacecraft) {
            let mut s = scene.clone();
            s.plan = settings;
            plans.push((strategy.as_str(), plan_scene(&s)?));
        }
        bar.set_length(bar.length().unwrap_or(0) * (1 + plans.len() as u64));
        let options = scene.simulation_options();
        let point = |p: &ManeuverPlan| {
            p.rotations
                .first()
                .map_or([0.0; 3], |r| r.rotation_point.into())
        };
        let mut entries = vec![CompareEntry {
            strategy: "scene".into(),
            rotation_point: point(plan),
            records: records.to_vec(),
        }];
        entries.extend(plans.iter().map(|(name, p)| CompareEntry {
            strategy: name.to_string(),
            rotation_point: point(p),
            records: fly_runs(p, &options, spec, range.clone(), stop.flag(), &|| {
                bar.inc(1)
            }),
        }));
        Ok(entries)
    }

    fn merge(files: &[PathBuf], json: bool) -> Result<(), CliError> {
        let (mut plain, mut campaigns) = (Vec::new(), Vec::new());
        for f in files {
            let text = std::fs::read_to_string(f).map_err(|e| io_failure(f, "read", e))?;
            let name = f.display().to_string();
            match mr::parse_any_shard(&name, &text)? {
                mr::AnyShard::Plain(job) => plain.push((name, *job)),
                mr::AnyShard::Campaign(job) => campaigns.push((name, *job)),
            }
            if !plain.is_empty() && !campaigns.is_empty() {
                let why = "mixes campaign and plain shards; merge the shards of one job";
                return Err(CliError::flag("FILE", f.display(), why));
            }
        }
        if campaigns.is_empty() {
            return finish(&mr::merge(plain)?, None, json);
        }
        finish_campaign(&mr::merge_campaign(campaigns)?, None, json)
    }

    /// A scene with `[campaign]`: each strategy's campaign planned once, then every run flies
    /// each strategy's retargets in closed loop with the same drawn errors.
    fn fly_campaign(
        args: &MonteCarloArgs,
        scene: &Scene,
        shard: Option<(u64, u64)>,
    ) -> Result<(), CliError> {
        if args.compare {
            let why = "a campaign flies each of its strategies already; drop --compare";
            return Err(CliError::flag(
                "--compare",
                format!("with {}", scene.file),
                why,
            ));
        }
        let mut spec = scene.montecarlo;
        spec.runs = args.runs.unwrap_or(spec.runs);
        spec.seed = args.seed.unwrap_or(spec.seed);
        let result = scene.run_campaign(None, &|| {})?;
        let flights = CampaignFlights::new(&result, &scene.plan);
        let options = scene.simulation_options();
        let setup = mr::CampaignSetup {
            strategies: result.runs.iter().map(|r| r.strategy.to_string()).collect(),
            nominal_lifetime: flights.flights.iter().map(|f| f.nominal_lifetime).collect(),
            reserve: flights.reserve,
            nominal: fly_campaign_nominal(&flights, &options, spec.dynamics),
        };
        let range = shard.map_or(0..spec.runs, |(k, n)| shard_range(spec.runs, k, n));
        let stop = output::cooperative_stop();
        let bar = runs_bar(range.end - range.start);
        let records = fly_campaign_runs(
            &flights,
            &options,
            &spec,
            range.clone(),
            stop.flag(),
            &|| bar.inc(1),
        );
        bar.finish_and_clear();
        let job = mr::CampaignJob {
            header: mr::campaign_header(scene, spec.seed, spec.runs),
            setup,
            records,
            shard,
        };
        finish_campaign(&job, args.csv.as_deref(), args.json)?;
        interrupted(&stop, job.records.len(), &range)
    }

    /// A job a signal stopped is an error that says how many of its runs it covers.
    fn interrupted(
        stop: &pivot::output::CooperativeStop,
        done: usize,
        range: &std::ops::Range<u64>,
    ) -> Result<(), CliError> {
        match stop.signal() {
            Some(signal) => Err(CliError::Interrupted {
                signal,
                done,
                of: range.end - range.start,
            }),
            None => Ok(()),
        }
    }

    /// The campaign's CSV (atomic) and its summary on stdout.
    fn finish_campaign(
        job: &mr::CampaignJob,
        csv: Option<&Path>,
        json: bool,
    ) -> Result<(), CliError> {
        if let Some(p) = csv {
            write_atomic(p, |w| mr::write_campaign_csv(job, w))?;
        }
        match json {
            true => {
                let v = mr::campaign_json(job);
                emit(&(serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"))
            }
            false => emit(&mr::campaign_text(job)),
        }
    }
}

/// SIGINT and SIGTERM end pivot with 130 and 143, removing its temporary files and keeping
/// every finished one (`output::abandon_and_exit`).
fn end_cleanly_on_signals() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return; // the default handling (no cleanup) is all that is left
    };
    std::thread::spawn(move || {
        for signal in signals.forever() {
            let name = if signal == SIGINT {
                "SIGINT"
            } else {
                "SIGTERM"
            };
            if output::request_stop(signal) {
                let _ = writeln!(
                    std::io::stderr(),
                    "{name}: stopping after the runs in progress (again to stop at once)"
                );
                continue;
            }
            let _ = writeln!(
                std::io::stderr(),
                "interrupted by {name}: unfinished files removed, finished ones kept"
            );
            output::abandon_and_exit(128 + signal);
        }
    });
}

/// A clap error (unknown flag, bad value, missing argument) on one line like every other bad input:
/// its message and hints, without the usage and the pointer to --help.
fn one_line(rendered: &str) -> String {
    let lines = rendered.lines().map(str::trim).filter(|l| !l.is_empty());
    let kept =
        lines.take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"));
    kept.collect::<Vec<_>>().join(" ")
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
    end_cleanly_on_signals();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            let _ = writeln!(std::io::stderr(), "error: {f}");
            ExitCode::from(f.status())
        }
    }
}
