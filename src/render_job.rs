//! `pivot render` and the default run: a scene's plan (or its closed-loop flight) drawn headless to
//! PNG frames, a still, an animated GIF or an MP4, through the one draw path in `render`.

use std::path::{Path, PathBuf};

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use crate::cli::CliError;
use crate::limits::{FPS, FRAMES, IMAGE_SIZE, SizeError, maneuver_time, video_seconds};
use crate::output::{check_dir_writable, write_png_atomic};
use crate::render::{Backend, Renderer, SequenceOptions, render_sequence};
use crate::render_setup::RenderOverrides;
use crate::scene::Scene;
use crate::sim::campaign::Strategy;
use crate::sim::snapshot::Timeline;
use crate::sim::timeline::{CampaignTimeline, campaign_strategy};

/// Options of `pivot render` (every one overrides the scene's `[render]` table).
#[derive(Args, Debug, Clone)]
pub struct RenderArgs {
    /// Folder for frame_0000.png ... (created if missing; checked before rendering).
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
    /// Frames per second of the video (default 30).
    #[arg(long, allow_hyphen_values = true)]
    pub fps: Option<f64>,
    /// Seconds of video: frames = fps x duration.
    #[arg(
        long,
        value_name = "SECONDS",
        conflicts_with = "frames",
        allow_hyphen_values = true
    )]
    pub duration: Option<f64>,
    /// Number of frames over the whole maneuver (default 120).
    #[arg(long)]
    pub frames: Option<usize>,
    /// Image size, e.g. 1280x720 (default).
    #[arg(long, value_name = "WxH")]
    pub size: Option<String>,
    /// One still at maneuver time T (s) instead of a sequence: writes DIR/still.png.
    #[arg(
        long,
        value_name = "T",
        conflicts_with_all = ["frames", "duration", "gif", "mp4"],
        allow_hyphen_values = true
    )]
    pub at: Option<f64>,
    /// wgpu backend: gl (Mesa EGL, no install), vulkan (lavapipe) or auto.
    #[arg(long, default_value_t = Backend::Auto, value_parser = str::parse::<Backend>)]
    pub backend: Backend,
    /// Also write an animated GIF (pure Rust, 640 px wide, 15 frames/s).
    #[arg(long, value_name = "FILE")]
    pub gif: Option<PathBuf>,
    /// Also write an MP4 by piping the frames into ffmpeg (must be on the PATH).
    #[arg(long, value_name = "FILE")]
    pub mp4: Option<PathBuf>,
    /// Camera azimuth about the rotation axis (degrees).
    #[arg(long, allow_hyphen_values = true)]
    pub azimuth: Option<f64>,
    /// Camera elevation above the plane perpendicular to the axis (degrees).
    #[arg(long, allow_hyphen_values = true)]
    pub elevation: Option<f64>,
    /// Camera distance from the framed centre (m); default: fit the whole maneuver.
    #[arg(long)]
    pub distance: Option<f64>,
    /// Vertical field of view (degrees).
    #[arg(long)]
    pub fov: Option<f64>,
    /// Orthographic top view along the rotation axis.
    #[arg(long)]
    pub top: bool,
    /// 4x MSAA on top of the analytic anti-aliasing (about 3x slower on a software rasteriser).
    #[arg(long)]
    pub msaa: bool,
    /// Draw the closed-loop flight (`pivot simulate`: PD tracking, saturation, tanks running dry)
    /// instead of the plan.
    #[arg(long)]
    pub closed_loop: bool,
    /// A campaign scene: the strategy whose campaign to fly (default: equalised where the scene
    /// lists it, else its first).
    #[arg(long, value_name = "NAME", value_enum)]
    pub strategy: Option<Strategy>,
}

impl Default for RenderArgs {
    /// The command line's defaults (`--out out`, `--backend auto`), nothing overridden.
    fn default() -> Self {
        RenderArgs {
            out: PathBuf::from("out"),
            fps: None,
            duration: None,
            frames: None,
            size: None,
            at: None,
            backend: Backend::Auto,
            gif: None,
            mp4: None,
            azimuth: None,
            elevation: None,
            distance: None,
            fov: None,
            top: false,
            msaa: false,
            closed_loop: false,
            strategy: None,
        }
    }
}

impl RenderArgs {
    /// The flags as overrides; a size or backend that cannot be used is named by its flag.
    pub fn overrides(&self) -> Result<RenderOverrides, CliError> {
        let size = match &self.size {
            Some(s) => Some(IMAGE_SIZE.parse(s).map_err(|e| match e {
                SizeError::Form => CliError::flag(
                    "--size",
                    s,
                    format!(
                        "give the image size as WxH, e.g. 1280x720 ({} to {} pixels a side)",
                        IMAGE_SIZE.min.0, IMAGE_SIZE.max.0
                    ),
                ),
                SizeError::Range(_) => CliError::flag("--size", s, e),
            })?),
            None => None,
        };
        Ok(RenderOverrides {
            size,
            azimuth_deg: self.azimuth,
            elevation_deg: self.elevation,
            distance: self.distance,
            fov_deg: self.fov,
            // A flag can only switch the top view on.
            top_view: self.top.then_some(true),
            msaa: Some(self.msaa),
            backend: Some(self.backend),
        })
    }
}

/// What a render job wrote.
pub struct RenderSummary {
    pub text: String,
}

fn frames_for(scene: &Scene, args: &RenderArgs) -> Result<(usize, f64), CliError> {
    let fps = args.fps.or(scene.render.fps).unwrap_or(30.0);
    if !FPS.contains(fps) {
        return Err(CliError::flag("--fps", fps, format!("allowed: {FPS}")));
    }
    let frames = match (args.frames, args.duration) {
        (Some(n), _) => n,
        (None, Some(d)) => {
            let allowed = video_seconds(fps);
            if !allowed.contains(d) {
                return Err(CliError::flag(
                    "--duration",
                    d,
                    format!("allowed: {allowed} at {fps} frames per second"),
                ));
            }
            (fps * d).round().max(1.0) as usize
        }
        (None, None) => scene.render.frames.unwrap_or(120),
    };
    if !FRAMES.contains(frames as u64) {
        return Err(CliError::flag(
            "--frames",
            frames,
            format!("allowed: {FRAMES}"),
        ));
    }
    Ok((frames, fps))
}

/// Renders `timeline` as asked; the folder is checked (and created) before any rendering.
pub fn run_render(
    scene: &Scene,
    timeline: &dyn Timeline,
    args: &RenderArgs,
) -> Result<RenderSummary, CliError> {
    let options = args.overrides()?.options(scene)?;
    let (frames, fps) = frames_for(scene, args)?;
    check_at(args.at, timeline)?;
    check_outputs(args)?;
    let mut renderer = Renderer::new(&options)?;
    if let Some(t) = args.at {
        return render_still(&mut renderer, timeline, t, &args.out);
    }
    let gpu = renderer.gpu_info().to_string();
    let sequence = SequenceOptions {
        out_dir: Some(args.out.clone()),
        frames,
        fps,
        gif: args.gif.clone(),
        mp4: args.mp4.clone(),
        ..SequenceOptions::default()
    };
    let bar = ProgressBar::new(frames as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "rendering {bar:30} {pos}/{len} frames, {msg} [{elapsed_precise}, {eta} left]",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let report = render_sequence(&mut renderer, timeline, &sequence, &mut |p| {
        bar.set_position(p.done as u64);
        bar.set_message(format!("{:.1} frames/s", p.fps()));
    });
    bar.finish_and_clear();
    let report = report?;
    let mut text = format!(
        "rendered {} frames ({}x{}, {gpu}) at {:.1} frames/s into {}/frame_0000.png ... frame_{:04}.png\n",
        report.frames,
        options.width,
        options.height,
        report.fps,
        args.out.display(),
        report.frames.saturating_sub(1)
    );
    if let Some(g) = &report.gif {
        text += &format!("animated GIF: {}\n", g.display());
    }
    if let Some(m) = &report.mp4 {
        text += &format!("MP4: {}\n", m.display());
    }
    Ok(RenderSummary { text })
}

/// The strategy `--strategy` asks for (or the default) flown through the scene's whole campaign,
/// once: every frame reads this one time line.
pub fn campaign_timeline(
    scene: &Scene,
    strategy: Option<Strategy>,
    closed_loop: bool,
) -> Result<CampaignTimeline, CliError> {
    let Some(spec) = &scene.campaign else {
        return Err(CliError::flag(
            "--strategy",
            strategy.map_or("", |s| s.as_str()),
            "allowed: only with a scene that has a [campaign] table",
        ));
    };
    if closed_loop {
        return Err(crate::scene::SceneError::new(
            &scene.file,
            "campaign",
            "is drawn as planned, not in closed loop; allowed: --closed-loop only for a scene without [campaign]",
        )
        .into());
    }
    let strategy =
        campaign_strategy(spec, strategy).map_err(|e| CliError::flag("--strategy", e.asked, e))?;
    let bar = ProgressBar::no_length();
    bar.set_style(
        ProgressStyle::with_template("{msg} {pos} retargets [{elapsed_precise}]")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    bar.set_message(format!("campaign ({strategy})"));
    let timeline = scene.campaign_timeline(strategy, &|| bar.inc(1));
    bar.finish_and_clear();
    Ok(timeline?)
}

/// `--at` lies on the maneuver's clock, 0 to its duration (also the Python package's `render(t)`).
pub fn check_at(at: Option<f64>, timeline: &dyn Timeline) -> Result<(), CliError> {
    let Some(t) = at else { return Ok(()) };
    let allowed = maneuver_time(timeline.info().duration());
    if allowed.contains(t) {
        Ok(())
    } else {
        Err(CliError::flag("--at", t, format!("allowed: {allowed}")))
    }
}

/// The files and folder to write can be written (the folder is created); before any rendering.
fn check_outputs(args: &RenderArgs) -> Result<(), CliError> {
    for file in args.gif.iter().chain(args.mp4.iter()) {
        check_parent_writable(file)?;
    }
    check_dir_writable(&args.out)?;
    Ok(())
}

/// One still at time `t` into `out/still.png`.
fn render_still(
    renderer: &mut Renderer,
    timeline: &dyn Timeline,
    t: f64,
    out: &Path,
) -> Result<RenderSummary, CliError> {
    let image = renderer.render(timeline, t)?;
    let path = out.join("still.png");
    write_png_atomic(&image, &path, false)?;
    let o = renderer.options();
    Ok(RenderSummary {
        text: format!(
            "rendered t = {t} s of {:.1} s at {}x{} with {}: {}\n",
            timeline.info().duration(),
            o.width,
            o.height,
            renderer.gpu_info(),
            path.display()
        ),
    })
}

fn check_parent_writable(file: &Path) -> Result<(), CliError> {
    let dir = file
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    check_dir_writable(dir).map_err(|source| CliError::Output {
        path: file.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Flags {
        #[command(flatten)]
        args: RenderArgs,
    }

    #[test]
    fn the_default_is_the_command_lines() {
        let parsed = Flags::parse_from(["pivot"]).args;
        assert_eq!(
            format!("{parsed:?}"),
            format!("{:?}", RenderArgs::default())
        );
    }

    #[test]
    fn no_overrides_keep_the_scenes_camera() {
        let scene = Scene::default_scene();
        let a = RenderOverrides::default().options(&scene).unwrap();
        let b = RenderArgs::default()
            .overrides()
            .unwrap()
            .options(&scene)
            .unwrap();
        assert_eq!(a.camera, b.camera);
        assert_eq!((a.width, a.height), (b.width, b.height));
    }
}
