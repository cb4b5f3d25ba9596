//! What the viewer writes: a frame as PNG, the whole maneuver rendered headless (on its own
//! thread, with its progress), and the status line with the frame rate under them.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use egui::{RichText, Ui};

use crate::jobs::{ExportJob, Quiet};
use crate::render::{Backend, RenderOptions, Renderer, SequenceOptions, render_sequence};
use crate::scene::Scene;
use crate::sim::snapshot::Timeline;
use crate::viewer::command::Command;
use crate::viewer::error::ViewerError;

/// Frames of an export of the whole maneuver.
const EXPORT_FRAMES: usize = 120;

/// A headless export of the whole maneuver, on its own thread.
pub(crate) struct Export {
    pub done: Arc<AtomicUsize>,
    pub total: usize,
    pub finished: Arc<AtomicBool>,
    pub result: Arc<Mutex<Option<String>>>,
}

/// The output panel's state.
pub(crate) struct OutputPanel {
    pub export: Option<Export>,
    pub status: String,
    /// Save the 3-D view of the next presented frame as PNG, here.
    pub save_view: Option<PathBuf>,
    /// What the window draws with, and the export renders with.
    pub backend: Backend,
    pub fps: f64,
    /// The window's adapter, in words.
    pub gpu: String,
}

/// Renders the maneuver headless into out/view-export/, counting the frames done in `done`;
/// returns what the status line says.
fn export_frames(
    opts: &RenderOptions,
    timeline: &dyn Timeline,
    done: &AtomicUsize,
) -> Result<String, ViewerError> {
    let out = PathBuf::from("out").join("view-export");
    std::fs::create_dir_all(&out).map_err(ViewerError::io(&out))?;
    let mut r = Renderer::new(opts)?;
    let seq = SequenceOptions {
        out_dir: Some(out.clone()),
        frames: EXPORT_FRAMES,
        ..Default::default()
    };
    let rep = render_sequence(&mut r, timeline, &seq, &mut |p| {
        done.store(p.done, Ordering::Relaxed)
    })?;
    Ok(format!(
        "exported {} frames to {}/ ({:.1} frames/s)",
        rep.frames,
        out.display(),
        rep.fps
    ))
}

impl OutputPanel {
    pub fn new(backend: Backend) -> Self {
        Self {
            export: None,
            status: String::new(),
            save_view: None,
            backend,
            fps: 0.0,
            gpu: String::new(),
        }
    }

    /// Asks for the next frame's 3-D view as PNG, named by the time `t` shown.
    pub fn save_view(&mut self, t: f64) {
        self.save_view = Some(PathBuf::from("out").join(format!("view-t{t:.2}.png")));
    }

    /// Renders the whole `timeline` headless (`render_sequence`) with `opts` into
    /// out/view-export/.
    pub fn start_export(&mut self, opts: RenderOptions, timeline: Arc<dyn Timeline>) {
        self.spawn(EXPORT_FRAMES, move |done| {
            export_frames(&opts, timeline.as_ref(), done).map_err(|e| e.to_string())
        });
    }

    /// Writes the HTML replay of `scene` (`pivot export --format html`) on its own thread.
    pub fn start_replay(&mut self, job: ExportJob, scene: Scene) {
        self.spawn(1, move |_| {
            std::fs::create_dir_all("out").map_err(|e| e.to_string())?;
            job.run(&scene, &Quiet)
                .map(|line| format!("wrote {}", line.trim_end()))
                .map_err(|e| e.to_string())
        });
    }

    /// Runs `work` on its own thread as the export under way, counting steps in its argument.
    fn spawn(
        &mut self,
        total: usize,
        work: impl FnOnce(&AtomicUsize) -> Result<String, String> + Send + 'static,
    ) {
        let export = Export {
            done: Arc::new(AtomicUsize::new(0)),
            total,
            finished: Arc::new(AtomicBool::new(false)),
            result: Arc::new(Mutex::new(None)),
        };
        let (done, finished, result) = (
            export.done.clone(),
            export.finished.clone(),
            export.result.clone(),
        );
        let spawned = std::thread::Builder::new()
            .name("pivot-view-export".into())
            .spawn(move || {
                let msg = work(&done);
                if let Ok(mut m) = result.lock() {
                    *m = Some(msg.unwrap_or_else(|e| format!("export failed: {e}")));
                }
                finished.store(true, Ordering::Release);
            });
        match spawned {
            Ok(_) => self.export = Some(export),
            Err(e) => self.status = format!("export failed: {e}"),
        }
    }

    /// A finished export's message into the status line.
    pub fn poll_export(&mut self) {
        if let Some(ex) = &self.export
            && ex.finished.load(Ordering::Acquire)
        {
            let msg = ex.result.lock().ok().and_then(|mut m| m.take());
            self.status = msg.unwrap_or_default();
            self.export = None;
        }
    }

    /// Saving a frame, the export and its progress, the status line and the frame rate.
    pub fn ui(&mut self, ui: &mut Ui, out: &mut Vec<Command>) {
        ui.horizontal_wrapped(|ui| {
            if ui.button("save frame PNG").clicked() {
                out.push(Command::SaveView);
            }
            let running = self.export.is_some();
            if ui
                .add_enabled(!running, egui::Button::new("export maneuver"))
                .clicked()
            {
                out.push(Command::Export);
            }
            if ui
                .add_enabled(!running, egui::Button::new("export HTML replay"))
                .on_hover_text("one self-contained page that plays the maneuver in any browser")
                .clicked()
            {
                out.push(Command::ExportHtml);
            }
        });
        if let Some(ex) = &self.export {
            let done = ex.done.load(Ordering::Relaxed);
            let text = if ex.total > 1 {
                format!("{done}/{} frames", ex.total)
            } else {
                "writing the replay".to_string()
            };
            ui.add(egui::ProgressBar::new(done as f32 / ex.total.max(1) as f32).text(text));
        }
        self.poll_export();
        if !self.status.is_empty() {
            ui.label(RichText::new(&self.status).small());
        }
        ui.label(
            RichText::new(format!("{:.0} frames/s · {}", self.fps, self.gpu))
                .small()
                .weak(),
        );
    }
}
