//! Exporting a scene's maneuver as CCSDS OEM or AEM (KVN), CZML or binary glTF.

use std::path::PathBuf;

use super::error::{JobError, Opt};
use super::files::{check_writable, write_atomic};
use super::plan::PlanJob;
use super::progress::Progress;
use super::render::campaign_timeline;
use crate::export::{ExportError, ExportFormat, Header, Style};
use crate::limits::EXPORT_STEP;
use crate::render::{
    AXIS_COLOR, POINT_COLOR, Replay, SceneStatics, campaign_sample_times, html_page, replay,
};
use crate::scene::{Epoch, Scene};
use crate::sim::model::Strategy;
use crate::sim::snapshot::Timeline;

/// `pivot export`: the file format and path, the flight or the plan, the sampling step and a
/// campaign's strategy.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportJob {
    pub format: ExportFormat,
    pub out: PathBuf,
    pub closed_loop: bool,
    /// Sample every `step` s (phase boundaries and both ends are kept); None: the timeline's
    /// own samples.
    pub step: Option<f64>,
    pub strategy: Option<Strategy>,
    /// The UTC the file says it was written.
    pub created: Epoch,
}

impl ExportJob {
    /// The HTML replay of the plan (or its flight, or a campaign's `strategy`) into `out`.
    pub fn html(out: PathBuf, closed_loop: bool, strategy: Option<Strategy>) -> Self {
        ExportJob {
            format: ExportFormat::Html,
            out,
            closed_loop,
            step: None,
            strategy,
            // A page says nothing about when it was written.
            created: Epoch { micros: 0 },
        }
    }

    /// The options and the path, checked before any work (before the scene is read).
    pub fn check(&self) -> Result<(), JobError> {
        if let Some(h) = self.step {
            EXPORT_STEP.check(h).map_err(|e| {
                JobError::option(Opt::Step, format!("{h:?}"), format!("allowed: {}", e.0))
            })?;
        }
        // An output path that cannot be written is bad input to this job, told by its option.
        check_writable(&self.out).map_err(|e| match e {
            JobError::Io { source, .. } => JobError::option(
                Opt::Out,
                self.out.display(),
                format!("cannot write: {source}"),
            ),
            JobError::NoFolder { folder, .. } => JobError::option(
                Opt::Out,
                self.out.display(),
                format!("cannot write: folder {} does not exist", folder.display()),
            ),
            e => e,
        })
    }

    /// The file of `scene`, written atomically; the line that says what was written comes back.
    pub fn run(&self, scene: &Scene, progress: &dyn Progress) -> Result<String, JobError> {
        self.check()?;
        if self.closed_loop {
            scene.check_kept_samples()?;
        }
        let step_error = |e: ExportError| match e {
            ExportError::Step { .. }
            | ExportError::TooManySamples { .. }
            | ExportError::TooManyStates { .. } => {
                let step = self.step.map(|h| format!("{h:?}"));
                JobError::option(Opt::Step, step.unwrap_or("(not given)".into()), e)
            }
        };
        if self.format == ExportFormat::Html {
            return self.run_replay(scene, progress);
        }
        let (statics, track) = if scene.campaign.is_some() || self.strategy.is_some() {
            let timeline = campaign_timeline(scene, self.strategy, self.closed_loop, progress)?;
            let track = crate::export::campaign_track(scene, &timeline, self.step);
            (SceneStatics::new(&timeline), track)
        } else {
            let plan = PlanJob.run(scene, progress)?;
            let statics = SceneStatics::new(scene.timeline(plan.clone(), false).as_ref());
            let track = crate::export::track(scene, plan, self.closed_loop, self.step);
            (statics, track)
        };
        let track = track.map_err(step_error)?;
        let style = Style {
            colors: statics.colors.clone(),
            point_color: POINT_COLOR,
            axis_color: AXIS_COLOR,
            sphere_radius: f64::from(statics.sphere_radius),
            radius: f64::from(statics.radius),
        };
        let header = Header {
            settings: &scene.export,
            style: &style,
            created: self.created,
        };
        write_atomic(&self.out, |w| {
            crate::export::write(self.format, &track, &header, w)
        })?;
        Ok(format!(
            "{}: {} of {} spacecraft, {} sample times over {:?} s\n",
            self.out.display(),
            self.format,
            track.names.len(),
            track.times.len(),
            track.times.last().copied().unwrap_or(0.0)
        ))
    }

    /// The HTML replay, written atomically.
    fn run_replay(&self, scene: &Scene, progress: &dyn Progress) -> Result<String, JobError> {
        if self.step.is_some() {
            return Err(JobError::option(
                Opt::Step,
                format!("{:?}", self.step.unwrap_or_default()),
                "allowed: not with --format html (the replay samples the timeline itself)",
            ));
        }
        let (page, replay) = replay_page(scene, self.closed_loop, self.strategy, progress)?;
        write_atomic(&self.out, |w| w.write_all(page.as_bytes()))?;
        Ok(format!(
            "{}: html replay of {} spacecraft, {} sample times over {:?} s, {} bytes\n",
            self.out.display(),
            replay.names.len(),
            replay.times.len(),
            replay.duration,
            page.len()
        ))
    }
}

/// The HTML replay of `scene` as a page, and its data: the timeline sampled where the other
/// formats sample it (a campaign's at the renderer's trail samples).
pub fn replay_page(
    scene: &Scene,
    closed_loop: bool,
    strategy: Option<Strategy>,
    progress: &dyn Progress,
) -> Result<(String, Replay), JobError> {
    let replay = if scene.campaign.is_some() || strategy.is_some() {
        let timeline = campaign_timeline(scene, strategy, closed_loop, progress)?;
        let times = campaign_sample_times(&timeline.info().rotation_boundaries);
        replay(&timeline, times)
    } else {
        if closed_loop {
            scene.check_kept_samples()?;
        }
        let plan = PlanJob.run(scene, progress)?;
        let (timeline, times) = crate::export::timeline_samples(scene, plan, closed_loop);
        replay(timeline.as_ref(), times)
    };
    Ok((html_page(&replay), replay))
}
