//! A sequence's animated GIF (pure Rust) and MP4 (frames piped into `ffmpeg`), fed frame by
//! frame beside the PNG files.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex, PoisonError};

use image::RgbaImage;

use super::error::{OutputError, encode_err, io_err};
use super::files::{Latch, TempFile, check_dir_writable, write_png_atomic};
use super::interrupt::{forget_child, pending};

/// The files a sequence of frames goes to; each is optional.
#[derive(Clone, Copy, Debug)]
pub struct SinkSpec<'a> {
    /// Folder of `frame_0000.png` ...
    pub out_dir: Option<&'a Path>,
    pub fast_png: bool,
    /// Animated GIF, `gif_width` wide, at `gif_fps` out of the sequence's `fps`.
    pub gif: Option<&'a Path>,
    pub gif_width: u32,
    pub gif_fps: f64,
    /// MP4 through `ffmpeg`, at `fps`.
    pub mp4: Option<&'a Path>,
    pub fps: f64,
}

/// Looks for `ffmpeg` on the PATH.
pub(crate) fn find_ffmpeg() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("ffmpeg"))
        .find(|p| p.is_file())
}

/// An MP4 being written by `ffmpeg` from raw frames on its stdin.
struct Mp4 {
    child: Child,
    temp: TempFile,
}

fn start_ffmpeg(exe: &Path, path: &Path, (w, h): (u32, u32), fps: f64) -> Result<Mp4, OutputError> {
    let temp = TempFile::reserve(path);
    let mut held = pending();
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
        .arg(&temp.tmp)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| OutputError::Ffmpeg(format!("could not start {}: {e}", exe.display())))?;
    held.children.push(child.id());
    drop(held);
    Ok(Mp4 { child, temp })
}

impl Mp4 {
    fn write(&mut self, img: &RgbaImage) -> Result<(), OutputError> {
        let stdin = self
            .child
            .stdin
            .as_mut()
            .ok_or_else(|| OutputError::Ffmpeg("stdin closed".into()))?;
        stdin
            .write_all(img.as_raw())
            .map_err(|e| OutputError::Ffmpeg(format!("writing frames: {e}")))
    }

    /// Waits for ffmpeg and renames its file; the temporary is removed on any failure.
    fn finish(mut self) -> Result<PathBuf, OutputError> {
        drop(self.child.stdin.take());
        let id = self.child.id();
        let Mp4 { child, temp } = self;
        let out = child.wait_with_output();
        forget_child(id);
        let out = out.map_err(|e| OutputError::Ffmpeg(e.to_string()))?;
        if !out.status.success() {
            return Err(OutputError::Ffmpeg(format!(
                "{}: {}",
                out.status,
                String::from_utf8_lossy(&out.stderr).trim()
            )));
        }
        let path = temp.path.clone();
        temp.commit().map_err(|e| io_err(&path, e))?;
        Ok(path)
    }

    /// Stops ffmpeg; dropping the temporary removes its file.
    fn abort(mut self) {
        drop(self.child.stdin.take());
        let _ = self.child.kill();
        let _ = self.child.wait();
        forget_child(self.child.id());
    }
}

/// An animated GIF being written (every `stride`-th frame, downscaled to `width`).
struct Gif {
    enc: image::codecs::gif::GifEncoder<BufWriter<Latch<File>>>,
    /// The first write error, kept by the writer (the encoder's drop writes the trailer and
    /// drops any error).
    error: Arc<Mutex<Option<std::io::Error>>>,
    temp: TempFile,
    width: u32,
    stride: usize,
    delay_ms: u32,
}

impl Gif {
    fn start(path: &Path, width: u32, fps: f64, gif_fps: f64) -> Result<Gif, OutputError> {
        let (temp, f) = TempFile::create(path).map_err(|e| io_err(path, e))?;
        let error = Arc::new(Mutex::new(None));
        let latch = Latch {
            inner: f,
            error: Arc::clone(&error),
        };
        let mut enc = image::codecs::gif::GifEncoder::new_with_speed(BufWriter::new(latch), 20);
        enc.set_repeat(image::codecs::gif::Repeat::Infinite)
            .map_err(|e| encode_err(path, e))?;
        let gif_fps = if gif_fps.is_finite() && gif_fps > 0.0 {
            gif_fps.min(50.0)
        } else {
            15.0
        };
        let stride = ((fps / gif_fps).round() as usize).max(1);
        let delay_ms = ((1000.0 * stride as f64 / fps.max(1e-3)).round() as u32).clamp(20, 10_000);
        Ok(Gif {
            enc,
            error,
            temp,
            width: width.max(16),
            stride,
            delay_ms,
        })
    }

    fn add(&mut self, i: usize, img: &RgbaImage) -> Result<(), OutputError> {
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
            .map_err(|e| encode_err(&self.temp.path, e))
    }

    /// Writes the trailer and renames the file, unless a write failed.
    fn finish(self) -> Result<PathBuf, OutputError> {
        let Gif {
            enc, error, temp, ..
        } = self;
        drop(enc);
        let path = temp.path.clone();
        let failed = error.lock().unwrap_or_else(PoisonError::into_inner).take();
        if let Some(e) = failed {
            return Err(io_err(&path, e));
        }
        temp.commit().map_err(|e| io_err(&path, e))?;
        Ok(path)
    }
}

/// Where the frames of a sequence go: PNG files, a GIF, an MP4 (each optional).
pub(crate) struct Sinks {
    out_dir: Option<PathBuf>,
    fast_png: bool,
    gif: Option<Gif>,
    mp4: Option<Mp4>,
}

impl Sinks {
    /// Writes frame `i` to every sink.
    pub(crate) fn frame(&mut self, i: usize, img: &RgbaImage) -> Result<(), OutputError> {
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

    /// Closes the GIF and the MP4: (GIF, MP4) paths.
    pub(crate) fn finish(self) -> Result<(Option<PathBuf>, Option<PathBuf>), OutputError> {
        let gif = self.gif.map(Gif::finish).transpose()?;
        let mp4 = self.mp4.map(Mp4::finish).transpose()?;
        Ok((gif, mp4))
    }

    /// Removes the unfinished GIF and MP4.
    pub(crate) fn abort(self) {
        drop(self.gif);
        if let Some(m) = self.mp4 {
            m.abort();
        }
    }
}

impl Sinks {
    /// Opens the sinks `opts` asks for, for `w` x `h` frames. Fails before anything is rendered
    /// where an output is not writable or `ffmpeg` is missing.
    pub(crate) fn open(opts: &SinkSpec<'_>, w: u32, h: u32) -> Result<Sinks, OutputError> {
        if let Some(dir) = opts.out_dir {
            check_dir_writable(dir)?;
        }
        for p in opts.gif.iter().chain(opts.mp4.iter()) {
            let dir = match p.parent() {
                Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                _ => PathBuf::from("."),
            };
            check_dir_writable(&dir)?;
        }
        let ffmpeg = match opts.mp4 {
            Some(_) => Some(find_ffmpeg().ok_or(OutputError::FfmpegMissing)?),
            None => None,
        };
        let gif = match opts.gif {
            Some(p) => Some(Gif::start(p, opts.gif_width, opts.fps, opts.gif_fps)?),
            None => None,
        };
        let mp4 = match (opts.mp4, &ffmpeg) {
            (Some(p), Some(exe)) => Some(start_ffmpeg(exe, p, (w, h), opts.fps)?),
            _ => None,
        };
        Ok(Sinks {
            out_dir: opts.out_dir.map(Path::to_path_buf),
            fast_png: opts.fast_png,
            gif,
            mp4,
        })
    }
}
