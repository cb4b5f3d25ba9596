//! Rendering a scene headless: its plan (or closed-loop flight, or a campaign's strategy) drawn
//! to PNG frames, a still, an animated GIF or an MP4 through the one draw path in `render`.

use std::path::{Path, PathBuf};

use super::error::{JobError, Opt};
use super::plan::PlanJob;
use super::progress::{Progress, Stage};
use super::render_setup::RenderOverrides;
use crate::limits::{FPS, FRAMES, IMAGE_SIZE, maneuver_time, video_seconds};
use crate::output::{check_dir_writable, write_png_atomic};
use crate::render::{Backend, Renderer, SequenceOptions, render_sequence};
use crate::scene::Scene;
use crate::sim::model::Strategy;
use crate::sim::snapshot::Timeline;
use crate::sim::timeline::{CampaignTimeline, campaign_strategy};

/// `pivot render`: every option overrides the scene's `[render]` table.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderJob {
    /// Folder for frame_0000.png ... (created if missing; checked before rendering).
    pub out: PathBuf,
    pub fps: Option<f64>,
    /// Seconds of video: frames = fps x duration.
    pub duration: Option<f64>,
    pub frames: Option<usize>,
    /// Image size in pixels (width, height).
    pub size: Option<(u32, u32)>,
    /// One still at maneuver time T (s) instead of a sequence: `out`/still.png.
    pub at: Option<f64>,
    pub backend: Backend,
    pub gif: Option<PathBuf>,
    pub mp4: Option<PathBuf>,
    pub azimuth: Option<f64>,
    pub elevation: Option<f64>,
    pub distance: Option<f64>,
    pub fov: Option<f64>,
    pub top: bool,
    pub msaa: bool,
    /// The closed-loop flight instead of the plan.
    pub closed_loop: bool,
    /// A campaign scene: the strategy whose campaign to fly.
    pub strategy: Option<Strategy>,
}

impl Default for RenderJob {
    /// The command line's defaults (`--out out`, `--backend auto`), nothing overridden.
    fn default() -> Self {
        RenderJob {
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

/// What a render job wrote: the line it prints.
pub struct RenderSummary {
    pub text: String,
}

impl RenderJob {
    /// The options as overrides of the scene's `[render]` table; a size out of range is named.
    pub fn overrides(&self) -> Result<RenderOverrides, JobError> {
        if let Some((w, h)) = self.size
            && !IMAGE_SIZE.contains((w, h))
        {
            let why = format!("allowed: {IMAGE_SIZE}");
            return Err(JobError::option(Opt::Size, format!("{w}x{h}"), why));
        }
        Ok(RenderOverrides {
            size: self.size,
            azimuth_deg: self.azimuth,
            elevation_deg: self.elevation,
            distance: self.distance,
            fov_deg: self.fov,
            // An option can only switch the top view on.
            top_view: self.top.then_some(true),
            msaa: Some(self.msaa),
            backend: Some(self.backend),
        })
    }

    /// What `pivot render SCENE` draws: a campaign scene's strategy, else the plan or its
    /// flight.
    pub fn timeline(
        &self,
        scene: &Scene,
        progress: &dyn Progress,
    ) -> Result<Box<dyn Timeline>, JobError> {
        if scene.campaign.is_some() || self.strategy.is_some() {
            let t = campaign_timeline(scene, self.strategy, self.closed_loop, progress)?;
            return Ok(Box::new(t));
        }
        if self.closed_loop {
            scene.check_kept_samples()?;
        }
        let plan = PlanJob.run(scene, progress)?;
        Ok(scene.timeline(plan, self.closed_loop))
    }

    /// Renders the scene as asked; the folder is checked (and created) before any rendering.
    pub fn run(&self, scene: &Scene, progress: &dyn Progress) -> Result<RenderSummary, JobError> {
        let timeline = self.timeline(scene, progress)?;
        self.run_on(scene, timeline.as_ref(), progress)
    }

    /// Renders `timeline` (the scene's, built by the caller) as asked.
    pub fn run_on(
        &self,
        scene: &Scene,
        timeline: &dyn Timeline,
        progress: &dyn Progress,
    ) -> Result<RenderSummary, JobError> {
        let options = self.overrides()?.options(scene)?;
        let (frames, fps) = self.frames_for(scene)?;
        check_at(self.at, timeline)?;
        self.check_outputs()?;
        let mut renderer = Renderer::new(&options)?;
        if let Some(t) = self.at {
            return render_still(&mut renderer, timeline, t, &self.out);
        }
        let gpu = renderer.gpu_info().to_string();
        let sequence = SequenceOptions {
            out_dir: Some(self.out.clone()),
            frames,
            fps,
            gif: self.gif.clone(),
            mp4: self.mp4.clone(),
            ..SequenceOptions::default()
        };
        progress.begin(Stage::Rendering, Some(frames as u64));
        let report = render_sequence(&mut renderer, timeline, &sequence, &mut |p| {
            progress.set_position(p.done as u64);
            progress.message(format!("{:.1} frames/s", p.fps()));
        });
        progress.end();
        let report = report?;
        let mut text = format!(
            "rendered {} frames ({}x{}, {gpu}) at {:.1} frames/s into {}/frame_0000.png ... frame_{:04}.png\n",
            report.frames,
            options.width,
            options.height,
            report.fps,
            self.out.display(),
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

    fn frames_for(&self, scene: &Scene) -> Result<(usize, f64), JobError> {
        let fps = self.fps.or(scene.render.fps).unwrap_or(30.0);
        if !FPS.contains(fps) {
            return Err(JobError::option(Opt::Fps, fps, format!("allowed: {FPS}")));
        }
        let frames = match (self.frames, self.duration) {
            (Some(n), _) => n,
            (None, Some(d)) => {
                let allowed = video_seconds(fps);
                if !allowed.contains(d) {
                    let why = format!("allowed: {allowed} at {fps} frames per second");
                    return Err(JobError::option(Opt::Duration, d, why));
                }
                (fps * d).round().max(1.0) as usize
            }
            (None, None) => scene.render.frames.unwrap_or(120),
        };
        if !FRAMES.contains(frames as u64) {
            let why = format!("allowed: {FRAMES}");
            return Err(JobError::option(Opt::Frames, frames, why));
        }
        Ok((frames, fps))
    }

    /// The files and folder to write can be written (the folder is created); before any
    /// rendering.
    fn check_outputs(&self) -> Result<(), JobError> {
        for file in self.gif.iter().chain(self.mp4.iter()) {
            check_parent_writable(file)?;
        }
        check_dir_writable(&self.out)?;
        Ok(())
    }
}

/// Why a strategy cannot be asked of a scene without a campaign.
pub(crate) const STRATEGY_WITHOUT_CAMPAIGN: &str =
    "allowed: only with a scene that has a [campaign] table";

/// Why a campaign scene cannot be flown in closed loop.
pub(crate) fn closed_loop_with_campaign(scene: &Scene) -> String {
    format!(
        "allowed: only for a scene without a [campaign] table ({}: its campaign is drawn as planned, not in closed loop)",
        scene.file
    )
}

/// The strategy asked for (or the default) flown through the scene's whole campaign, once:
/// every frame reads this one time line.
pub fn campaign_timeline(
    scene: &Scene,
    strategy: Option<Strategy>,
    closed_loop: bool,
    progress: &dyn Progress,
) -> Result<CampaignTimeline, JobError> {
    let Some(spec) = &scene.campaign else {
        return Err(JobError::option(
            Opt::Strategy,
            strategy.map_or("", |s| s.as_str()),
            STRATEGY_WITHOUT_CAMPAIGN,
        ));
    };
    if closed_loop {
        return Err(JobError::option(
            Opt::ClosedLoop,
            "",
            closed_loop_with_campaign(scene),
        ));
    }
    let strategy = campaign_strategy(spec, strategy)
        .map_err(|e| JobError::option(Opt::Strategy, e.asked, e))?;
    progress.begin(Stage::Campaign(strategy.to_string()), None);
    let timeline = scene.campaign_timeline(strategy, &|| progress.advance(1));
    progress.end();
    Ok(timeline?)
}

/// The still's time lies on the maneuver's clock, 0 to its duration.
pub fn check_at(at: Option<f64>, timeline: &dyn Timeline) -> Result<(), JobError> {
    let Some(t) = at else { return Ok(()) };
    let allowed = maneuver_time(timeline.info().duration());
    if allowed.contains(t) {
        Ok(())
    } else {
        Err(JobError::option(Opt::At, t, format!("allowed: {allowed}")))
    }
}

/// One still at time `t` into `out/still.png`.
fn render_still(
    renderer: &mut Renderer,
    timeline: &dyn Timeline,
    t: f64,
    out: &Path,
) -> Result<RenderSummary, JobError> {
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

fn check_parent_writable(file: &Path) -> Result<(), JobError> {
    let dir = file
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    check_dir_writable(dir).map_err(|source| JobError::Output {
        path: file.to_path_buf(),
        source,
    })
}
