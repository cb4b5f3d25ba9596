//! Frame sequences: `frame_0000.png` ... streamed to disk by an encoder thread (bounded channel,
//! flat memory), with an optional animated GIF and MP4 (the files are [`crate::output`]'s work).

use std::path::PathBuf;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use image::RgbaImage;

use super::headless::{PendingFrame, Renderer};
use crate::output::{OutputError, SinkSpec, Sinks};
use crate::render::error::RenderError;
use crate::sim::snapshot::Timeline;

/// How to render a sequence.
#[derive(Clone, Debug, PartialEq)]
pub struct SequenceOptions {
    /// Where `frame_0000.png` ... go; `None`: no PNG frames (GIF/MP4 only, or a benchmark).
    pub out_dir: Option<PathBuf>,
    /// Number of frames (at least 1); frame i shows t = t_start + (t_end - t_start) i / (frames - 1).
    pub frames: usize,
    pub t_start: f64,
    /// `None`: the end of the timeline.
    pub t_end: Option<f64>,
    /// Frames per second of the video (GIF/MP4 timing).
    pub fps: f64,
    /// Animated GIF written in the same run (pure Rust).
    pub gif: Option<PathBuf>,
    /// Width of the GIF (height follows); frames are downscaled for it.
    pub gif_width: u32,
    /// Frame rate of the GIF (every k-th frame is used).
    pub gif_fps: f64,
    /// MP4 written by piping raw frames into `ffmpeg` (must be on the PATH).
    pub mp4: Option<PathBuf>,
    /// Fast PNG compression (about 2 ms a 720p frame) rather than the default (smaller files).
    pub fast_png: bool,
    /// Frames in flight between the renderer and the encoder thread.
    pub queue_depth: usize,
}

impl SequenceOptions {
    /// The files the frames go to.
    fn sinks(&self) -> SinkSpec<'_> {
        SinkSpec {
            out_dir: self.out_dir.as_deref(),
            fast_png: self.fast_png,
            gif: self.gif.as_deref(),
            gif_width: self.gif_width,
            gif_fps: self.gif_fps,
            mp4: self.mp4.as_deref(),
            fps: self.fps,
        }
    }
}

impl Default for SequenceOptions {
    fn default() -> Self {
        Self {
            out_dir: Some(PathBuf::from("out")),
            frames: 120,
            t_start: 0.0,
            t_end: None,
            fps: 30.0,
            gif: None,
            gif_width: 640,
            gif_fps: 15.0,
            mp4: None,
            fast_png: true,
            queue_depth: 3,
        }
    }
}

/// Reported after every frame that was handed to the encoder.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    pub done: usize,
    pub total: usize,
    pub elapsed: Duration,
}

impl Progress {
    pub fn fps(&self) -> f64 {
        let s = self.elapsed.as_secs_f64();
        if s > 0.0 { self.done as f64 / s } else { 0.0 }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct SequenceReport {
    pub frames: usize,
    pub elapsed: Duration,
    /// Frames per second over the whole run, encoding included.
    pub fps: f64,
    pub first_frame: Option<PathBuf>,
    pub gif: Option<PathBuf>,
    pub mp4: Option<PathBuf>,
}

/// Time of frame `i` of `frames` evenly spread over `[t0, t1]`.
pub fn frame_time(t0: f64, t1: f64, i: usize, frames: usize) -> f64 {
    if frames <= 1 {
        t0
    } else {
        t0 + (t1 - t0) * i as f64 / (frames - 1) as f64
    }
}

/// The times of `frames` frames evenly spread over `[t0, t1]`.
pub fn frame_times(t0: f64, t1: f64, frames: usize) -> Vec<f64> {
    (0..frames).map(|i| frame_time(t0, t1, i, frames)).collect()
}

/// Checks the options of a sequence that do not depend on the device.
fn validate(opts: &SequenceOptions) -> Result<(), RenderError> {
    if opts.frames == 0 {
        return Err(RenderError::InvalidOptions(
            "a sequence needs at least one frame".into(),
        ));
    }
    if !(opts.fps.is_finite() && opts.fps > 0.0) {
        return Err(RenderError::InvalidOptions(format!(
            "fps {} must be positive",
            opts.fps
        )));
    }
    Ok(())
}

/// The sequence's first and last times: `opts`' span, the whole timeline by default.
fn time_span(timeline: &dyn Timeline, opts: &SequenceOptions) -> (f64, f64) {
    let duration = timeline.info().duration();
    let duration = if duration.is_finite() {
        duration.max(0.0)
    } else {
        0.0
    };
    let t1 = opts.t_end.filter(|t| t.is_finite()).unwrap_or(duration);
    let t0 = if opts.t_start.is_finite() {
        opts.t_start
    } else {
        0.0
    };
    (t0, t1)
}

/// The encoder thread's result: its sinks, or the error that stopped it with them.
type EncoderResult = Result<Sinks, Box<(OutputError, Sinks)>>;

/// The encoder thread: writes the frames it receives and sends their images back for reuse.
fn spawn_encoder(
    mut sinks: Sinks,
    rx: mpsc::Receiver<(usize, RgbaImage)>,
    back_tx: mpsc::Sender<RgbaImage>,
) -> Result<std::thread::JoinHandle<EncoderResult>, RenderError> {
    std::thread::Builder::new()
        .name("pivot-encode".into())
        .spawn(move || -> EncoderResult {
            for (i, img) in rx {
                if let Err(e) = sinks.frame(i, &img) {
                    return Err(Box::new((e, sinks)));
                }
                let _ = back_tx.send(img);
            }
            Ok(sinks)
        })
        .map_err(|e| {
            OutputError::Encode {
                what: "frames".into(),
                message: format!("could not start the encoder thread: {e}"),
            }
            .into()
        })
}

/// The render side of a sequence: frames to the encoder through `tx`.
struct Feed<'a> {
    renderer: &'a mut Renderer,
    tx: mpsc::SyncSender<(usize, RgbaImage)>,
    back_rx: mpsc::Receiver<RgbaImage>,
    start: Instant,
}

impl Feed<'_> {
    /// Renders every frame, two in flight: frame i+1 is recorded and submitted before frame i
    /// is read back, so the CPU work of one overlaps the rasterising of the other. Stops at the
    /// first render error (returned) or when the encoder stops (its error comes from its join).
    fn run(
        &mut self,
        timeline: &dyn Timeline,
        (t0, t1, total): (f64, f64, usize),
        progress: &mut dyn FnMut(&Progress),
    ) -> Option<RenderError> {
        let (w, h) = (
            self.renderer.options().width,
            self.renderer.options().height,
        );
        let mut render_err = None;
        let mut pending: Option<(usize, PendingFrame)> = None;
        for i in 0..=total {
            let next = if i < total {
                match self.renderer.submit(timeline, frame_time(t0, t1, i, total)) {
                    Ok(p) => Some((i, p)),
                    Err(e) => {
                        render_err = Some(e);
                        None
                    }
                }
            } else {
                None
            };
            let mut encoder_gone = false;
            if let Some((j, p)) = std::mem::replace(&mut pending, next) {
                let mut img = self
                    .back_rx
                    .try_recv()
                    .unwrap_or_else(|_| RgbaImage::new(w, h));
                if let Err(e) = self.renderer.read_back(p, &mut img) {
                    render_err.get_or_insert(e);
                } else if self.tx.send((j, img)).is_err() {
                    encoder_gone = true;
                } else {
                    progress(&Progress {
                        done: j + 1,
                        total,
                        elapsed: self.start.elapsed(),
                    });
                }
            }
            if render_err.is_some() || encoder_gone {
                break;
            }
        }
        // A frame left in flight after an error is read back into a scratch image.
        if let Some((_, p)) = pending.take() {
            let _ = self.renderer.read_back(p, &mut RgbaImage::new(1, 1));
        }
        render_err
    }
}

/// Renders `opts.frames` frames of `timeline` and streams them to disk. Rendering and encoding
/// run side by side (the encoder on its own thread); memory holds at most `queue_depth + 2`
/// frames. `progress` is called after each frame.
pub fn render_sequence(
    renderer: &mut Renderer,
    timeline: &dyn Timeline,
    opts: &SequenceOptions,
    progress: &mut dyn FnMut(&Progress),
) -> Result<SequenceReport, RenderError> {
    validate(opts)?;
    let (w, h) = (renderer.options().width, renderer.options().height);
    // Fails before rendering anything: unwritable outputs, missing ffmpeg.
    let sinks = Sinks::open(&opts.sinks(), w, h)?;
    let (t0, t1) = time_span(timeline, opts);
    let total = opts.frames;
    // Sampled before the clock starts: the rate is that of the frames, not of the set-up.
    renderer.statics(timeline);
    let (tx, rx) = mpsc::sync_channel::<(usize, RgbaImage)>(opts.queue_depth.max(1));
    // Used images come back to be reused: no allocation per frame.
    let (back_tx, back_rx) = mpsc::channel::<RgbaImage>();
    let start = Instant::now();
    let encoder = spawn_encoder(sinks, rx, back_tx)?;
    let mut feed = Feed {
        renderer,
        tx,
        back_rx,
        start,
    };
    let render_err = feed.run(timeline, (t0, t1, total), progress);
    drop(feed);
    let joined = encoder.join().map_err(|_| OutputError::Encode {
        what: "frames".into(),
        message: "the encoder thread panicked".into(),
    })?;
    let sinks = match joined {
        Ok(s) => s,
        Err(b) => {
            let (e, s) = *b;
            s.abort();
            return Err(e.into());
        }
    };
    if let Some(e) = render_err {
        sinks.abort();
        return Err(e);
    }
    let (gif, mp4) = sinks.finish()?;
    let elapsed = start.elapsed();
    Ok(SequenceReport {
        frames: total,
        elapsed,
        fps: total as f64 / elapsed.as_secs_f64().max(1e-9),
        first_frame: opts.out_dir.as_ref().map(|d| d.join("frame_0000.png")),
        gif,
        mp4,
    })
}
