//! `pivot render SCENE` and the default run (no command).

use std::path::PathBuf;

use super::choice::choice;
use super::error::CliError;
use super::progress::Bars;
use super::stdout::emit;
use crate::jobs::{PlanJob, RenderJob};
use crate::limits::{IMAGE_SIZE, SizeError};
use crate::render::Backend;
use crate::report;
use crate::scene::Scene;
use crate::sim::model::Strategy;

/// Options of `pivot render` (every one overrides the scene's `[render]` table).
#[derive(clap::Args, Debug, Clone)]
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
    #[arg(long, value_name = "NAME", value_parser = choice::<Strategy>())]
    pub strategy: Option<Strategy>,
}

/// `--size WxH`: the form and the range, told by the flag.
fn image_size(text: &str) -> Result<(u32, u32), CliError> {
    IMAGE_SIZE.parse(text).map_err(|e| match e {
        SizeError::Form => CliError::flag(
            "--size",
            text,
            format!(
                "give the image size as WxH, e.g. 1280x720 ({} to {} pixels a side)",
                IMAGE_SIZE.min.0, IMAGE_SIZE.max.0
            ),
        ),
        SizeError::Range(_) => CliError::flag("--size", text, e),
    })
}

impl RenderArgs {
    /// The flags as a render job.
    pub fn job(&self) -> Result<RenderJob, CliError> {
        Ok(RenderJob {
            out: self.out.clone(),
            fps: self.fps,
            duration: self.duration,
            frames: self.frames,
            size: self.size.as_deref().map(image_size).transpose()?,
            at: self.at,
            backend: self.backend,
            gif: self.gif.clone(),
            mp4: self.mp4.clone(),
            azimuth: self.azimuth,
            elevation: self.elevation,
            distance: self.distance,
            fov: self.fov,
            top: self.top,
            msaa: self.msaa,
            closed_loop: self.closed_loop,
            strategy: self.strategy,
        })
    }
}

/// Render the maneuver headless (wgpu offscreen) to PNG frames, a still, a GIF or an MP4.
#[derive(clap::Args)]
pub struct RenderCommand {
    /// Scene file (TOML, see docs/scenes.md).
    scene: PathBuf,
    #[command(flatten)]
    args: RenderArgs,
}

pub fn run(command: &RenderCommand) -> Result<(), CliError> {
    let scene = Scene::load(&command.scene)?;
    let done = command.args.job()?.run(&scene, &Bars::default())?;
    emit(&done.text)
}

/// No command: the built-in default scene planned, its plan printed and rendered into out/.
pub fn run_default() -> Result<(), CliError> {
    let scene = Scene::default_scene();
    let bars = Bars::default();
    let plan = PlanJob.run(&scene, &bars)?;
    emit(&report::plan_text(&scene, &plan))?;
    let timeline = scene.timeline(plan, false);
    let done = RenderJob::default().run_on(&scene, timeline.as_ref(), &bars)?;
    emit(&format!("\n{}", done.text))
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
    fn the_default_is_the_jobs() {
        let parsed = Flags::parse_from(["pivot"]).args.job().unwrap();
        assert_eq!(parsed, RenderJob::default());
    }

    #[test]
    fn no_overrides_keep_the_scenes_camera() {
        let scene = Scene::default_scene();
        let a = crate::jobs::RenderOverrides::default()
            .options(&scene)
            .unwrap();
        let b = RenderJob::default()
            .overrides()
            .unwrap()
            .options(&scene)
            .unwrap();
        assert_eq!(a.camera, b.camera);
        assert_eq!((a.width, a.height), (b.width, b.height));
    }
}
