//! Frame sequences: `frame_0000.png` ... streamed to disk by an encoder thread (bounded channel,
//! flat memory), atomic writes, an optional animated GIF and an optional MP4 through `ffmpeg`.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use image::ImageEncoder;
use image::RgbaImage;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};

use super::{RenderError, Renderer};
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

fn io_err(path: &Path, source: std::io::Error) -> RenderError {
    RenderError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Creates `dir` if needed and proves it is writable (a file is created and removed).
pub fn check_dir_writable(dir: &Path) -> Result<(), RenderError> {
    let fail = |source| RenderError::OutDirNotWritable {
        path: dir.to_path_buf(),
        source,
    };
    std::fs::create_dir_all(dir).map_err(fail)?;
    let probe = dir.join(format!(".pivot-write-test-{}", std::process::id()));
    let mut f = File::create(&probe).map_err(fail)?;
    let r = f.write_all(b"ok").and_then(|_| f.sync_all());
    drop(f);
    let _ = std::fs::remove_file(&probe);
    r.map_err(fail)
}

/// A temporary name in the same directory as `path`, with the same extension.
fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

fn encode_png(img: &RgbaImage, w: impl Write, fast: bool) -> image::ImageResult<()> {
    let (c, f) = if fast {
        (CompressionType::Fast, FilterType::Sub)
    } else {
        (CompressionType::Default, FilterType::Adaptive)
    };
    PngEncoder::new_with_quality(w, c, f).write_image(
        img.as_raw(),
        img.width(),
        img.height(),
        image::ExtendedColorType::Rgba8,
    )
}

/// Writes `img` as PNG to `path` atomically: a temporary file in the same directory, then a
/// rename, so that an interrupted run never leaves a truncated PNG.
pub fn write_png_atomic(img: &RgbaImage, path: &Path, fast: bool) -> Result<(), RenderError> {
    let tmp = temp_path(path);
    let result = (|| {
        let f = File::create(&tmp).map_err(|e| io_err(&tmp, e))?;
        let mut w = BufWriter::with_capacity(1 << 20, f);
        encode_png(img, &mut w, fast).map_err(|e| RenderError::Encode {
            what: path.display().to_string(),
            message: e.to_string(),
        })?;
        let f = w.into_inner().map_err(|e| io_err(&tmp, e.into_error()))?;
        drop(f);
        std::fs::rename(&tmp, path).map_err(|e| io_err(path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Looks for `ffmpeg` on the PATH.
pub(crate) fn find_ffmpeg() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("ffmpeg"))
        .find(|p| p.is_file())
}

struct Mp4 {
    child: Child,
    tmp: PathBuf,
    path: PathBuf,
}

fn start_ffmpeg(exe: &Path, path: &Path, w: u32, h: u32, fps: f64) -> Result<Mp4, RenderError> {
    let tmp = temp_path(path);
    let child = Command::new(exe)
        .args([
            "-hide_banner",
            "-loglevel",
            "error",
            "-y",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgba",
        ])
        .args([
            "-s",
            &format!("{w}x{h}"),
            "-framerate",
            &format!("{fps}"),
            "-i",
            "-",
        ])
        .args([
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            "-c:v",
            "libx264",
            "-pix_fmt",
            "yuv420p",
        ])
        .args(["-crf", "18", "-movflags", "+faststart", "-f", "mp4"])
        .arg(&tmp)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| RenderError::Ffmpeg(format!("could not start {}: {e}", exe.display())))?;
    Ok(Mp4 {
        child,
        tmp,
        path: path.to_path_buf(),
    })
}

impl Mp4 {
    fn write(&mut self, img: &RgbaImage) -> Result<(), RenderError> {
        let stdin = self
            .child
            .stdin
            .as_mut()
            .ok_or_else(|| RenderError::Ffmpeg("stdin closed".into()))?;
        stdin
            .write_all(img.as_raw())
            .map_err(|e| RenderError::Ffmpeg(format!("writing frames: {e}")))
    }

    fn finish(mut self) -> Result<PathBuf, RenderError> {
        drop(self.child.stdin.take());
        let out = self
            .child
            .wait_with_output()
            .map_err(|e| RenderError::Ffmpeg(e.to_string()))?;
        if !out.status.success() {
            let _ = std::fs::remove_file(&self.tmp);
            return Err(RenderError::Ffmpeg(format!(
                "exit status {}: {}",
                out.status,
                String::from_utf8_lossy(&out.stderr).trim()
            )));
        }
        std::fs::rename(&self.tmp, &self.path).map_err(|e| io_err(&self.path, e))?;
        Ok(self.path)
    }

    fn abort(mut self) {
        drop(self.child.stdin.take());
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_file(&self.tmp);
    }
}

struct Gif {
    enc: image::codecs::gif::GifEncoder<BufWriter<File>>,
    tmp: PathBuf,
    path: PathBuf,
    width: u32,
    stride: usize,
    delay_ms: u32,
}

impl Gif {
    fn start(path: &Path, width: u32, fps: f64, gif_fps: f64) -> Result<Gif, RenderError> {
        let tmp = temp_path(path);
        let f = File::create(&tmp).map_err(|e| io_err(&tmp, e))?;
        let mut enc = image::codecs::gif::GifEncoder::new_with_speed(BufWriter::new(f), 20);
        enc.set_repeat(image::codecs::gif::Repeat::Infinite)
            .map_err(|e| RenderError::Encode {
                what: path.display().to_string(),
                message: e.to_string(),
            })?;
        let gif_fps = if gif_fps.is_finite() && gif_fps > 0.0 {
            gif_fps.min(50.0)
        } else {
            15.0
        };
        let stride = ((fps / gif_fps).round() as usize).max(1);
        let delay_ms = ((1000.0 * stride as f64 / fps.max(1e-3)).round() as u32).clamp(20, 10_000);
        Ok(Gif {
            enc,
            tmp,
            path: path.to_path_buf(),
            width: width.max(16),
            stride,
            delay_ms,
        })
    }

    fn add(&mut self, i: usize, img: &RgbaImage) -> Result<(), RenderError> {
        if !i.is_multiple_of(self.stride) {
            return Ok(());
        }
        let small = if img.width() > self.width {
            let h = ((img.height() as u64 * self.width as u64) / img.width() as u64).max(1) as u32;
            image::imageops::resize(img, self.width, h, image::imageops::FilterType::Triangle)
        } else {
            img.clone()
        };
        let frame = image::Frame::from_parts(
            small,
            0,
            0,
            image::Delay::from_numer_denom_ms(self.delay_ms, 1),
        );
        self.enc
            .encode_frame(frame)
            .map_err(|e| RenderError::Encode {
                what: self.path.display().to_string(),
                message: e.to_string(),
            })
    }

    fn finish(self) -> Result<PathBuf, RenderError> {
        let Gif { enc, tmp, path, .. } = self;
        drop(enc);
        std::fs::rename(&tmp, &path).map_err(|e| io_err(&path, e))?;
        Ok(path)
    }
}

struct Sinks {
    out_dir: Option<PathBuf>,
    fast_png: bool,
    gif: Option<Gif>,
    mp4: Option<Mp4>,
}

impl Sinks {
    fn frame(&mut self, i: usize, img: &RgbaImage) -> Result<(), RenderError> {
        if let Some(dir) = &self.out_dir {
            write_png_atomic(img, &dir.join(format!("frame_{i:04}.png")), self.fast_png)?;
        }
        if let Some(g) = &mut self.gif {
            g.add(i, img)?;
        }
        if let Some(m) = &mut self.mp4 {
            m.write(img)?;
        }
        Ok(())
    }

    fn finish(self) -> Result<(Option<PathBuf>, Option<PathBuf>), RenderError> {
        let gif = self.gif.map(Gif::finish).transpose()?;
        let mp4 = self.mp4.map(Mp4::finish).transpose()?;
        Ok((gif, mp4))
    }

    fn abort(self) {
        if let Some(g) = self.gif {
            let tmp = g.tmp.clone();
            drop(g);
            let _ = std::fs::remove_file(tmp);
        }
        if let Some(m) = self.mp4 {
            m.abort();
        }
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
    // Fail before rendering anything: unwritable outputs, missing ffmpeg.
    if let Some(dir) = &opts.out_dir {
        check_dir_writable(dir)?;
    }
    for p in opts.gif.iter().chain(opts.mp4.iter()) {
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        check_dir_writable(&dir)?;
    }
    let ffmpeg = match &opts.mp4 {
        Some(_) => Some(find_ffmpeg().ok_or(RenderError::FfmpegMissing)?),
        None => None,
    };
    let (w, h) = (renderer.options().width, renderer.options().height);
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
    let total = opts.frames;

    let gif = match &opts.gif {
        Some(p) => Some(Gif::start(p, opts.gif_width, opts.fps, opts.gif_fps)?),
        None => None,
    };
    let mp4 = match (&opts.mp4, &ffmpeg) {
        (Some(p), Some(exe)) => Some(start_ffmpeg(exe, p, w, h, opts.fps)?),
        _ => None,
    };
    let mut sinks = Sinks {
        out_dir: opts.out_dir.clone(),
        fast_png: opts.fast_png,
        gif,
        mp4,
    };

    let depth = opts.queue_depth.max(1);
    let (tx, rx) = mpsc::sync_channel::<(usize, RgbaImage)>(depth);
    // Used images come back to be reused: no allocation per frame.
    let (back_tx, back_rx) = mpsc::channel::<RgbaImage>();
    let start = Instant::now();
    let encoder = std::thread::Builder::new()
        .name("pivot-encode".into())
        .spawn(move || -> Result<Sinks, Box<(RenderError, Sinks)>> {
            for (i, img) in rx {
                if let Err(e) = sinks.frame(i, &img) {
                    return Err(Box::new((e, sinks)));
                }
                let _ = back_tx.send(img);
            }
            Ok(sinks)
        })
        .map_err(|e| RenderError::Encode {
            what: "frames".into(),
            message: format!("could not start the encoder thread: {e}"),
        })?;

    let mut render_err = None;
    // Two frames in flight: frame i+1 is recorded and submitted before frame i is read back,
    // so the CPU work of one overlaps the rasterising of the other.
    let mut pending: Option<(usize, super::headless::PendingFrame)> = None;
    for i in 0..=total {
        let next = if i < total {
            match renderer.submit(timeline, frame_time(t0, t1, i, total)) {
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
            let mut img = back_rx.try_recv().unwrap_or_else(|_| RgbaImage::new(w, h));
            if let Err(e) = renderer.read_back(p, &mut img) {
                render_err.get_or_insert(e);
            } else if tx.send((j, img)).is_err() {
                // The encoder stopped: its error is reported below.
                encoder_gone = true;
            } else {
                progress(&Progress {
                    done: j + 1,
                    total,
                    elapsed: start.elapsed(),
                });
            }
        }
        if render_err.is_some() || encoder_gone {
            break;
        }
    }
    // A frame left in flight after an error is read back into a scratch image.
    if let Some((_, p)) = pending.take() {
        let _ = renderer.read_back(p, &mut RgbaImage::new(1, 1));
    }
    drop(tx);
    let joined = encoder.join().map_err(|_| RenderError::Encode {
        what: "frames".into(),
        message: "the encoder thread panicked".into(),
    })?;
    let sinks = match joined {
        Ok(s) => s,
        Err(b) => {
            let (e, s) = *b;
            s.abort();
            return Err(e);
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
